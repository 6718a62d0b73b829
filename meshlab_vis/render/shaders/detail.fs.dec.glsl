// Functions shared by the surface-detail materials (meshlab_vis.render.materials).
// Maps and knobs are arguments, so this file compiles whichever textures a material binds.
// Conventions: maps are sampled at s = uv * tiles (repeat wrap); heights h are in [0, 1]
// with 1 at the top surface; depth k = 1 - h is the relief below the polygon.

// Scales the key light's (light 0's) diffuse and specular terms only: relief self-shadowing.
float mlvKeyLightScale = 1.0;

// Height-field depth below the polygon (0 = top, 1 = deepest) at mip level lod: the
// marches below run in loops, where implicit derivatives are undefined, so the level is
// chosen once per fragment (textureLod is also much cheaper than textureGrad on llvmpipe).
float mlvDepthAt(sampler2D heights, vec2 s, float lod)
{
  return 1.0 - textureLod(heights, s, lod).r;
}

// The mip level an ordinary lookup would use, from the map coordinate's derivatives.
float mlvMipLevel(sampler2D map, vec2 dsdx, vec2 dsdy)
{
  vec2 size = vec2(textureSize(map, 0));
  return max(0.0, 0.5 * log2(max(dot(dsdx * size, dsdx * size), dot(dsdy * size, dsdy * size))));
}

// Gradient of the height map per unit of uv (not of s), by central differences one texel
// apart: (dh/du, dh/dv).
vec2 mlvHeightGradient(sampler2D heights, vec2 uv, float tiles)
{
  vec2 texel = 1.0 / vec2(textureSize(heights, 0));
  vec2 s = uv * tiles;
  float hu = texture(heights, s + vec2(texel.x, 0.0)).r - texture(heights, s - vec2(texel.x, 0.0)).r;
  float hv = texture(heights, s + vec2(0.0, texel.y)).r - texture(heights, s - vec2(0.0, texel.y)).r;
  return vec2(hu / (2.0 * texel.x), hv / (2.0 * texel.y)) * tiles;
}

// Parallax mapping: the uv where the view ray meets the height of the texel under uv.
// view: unit vector towards the eye in tangent space; perDepth: uv offset per unit of
// depth k along the surface (depth in world units / world units per uv). With offset
// limiting the offset is not divided by view.z, so it stays bounded at grazing angles.
vec2 mlvParallax(sampler2D heights, vec2 uv, vec3 view, float perDepth, float tiles, int limit)
{
  float k = 1.0 - texture(heights, uv * tiles).r;
  vec2 dir = limit == 1 ? view.xy : view.xy / max(view.z, 1e-3);
  return uv - dir * perDepth * k;
}

// Parallax occlusion / relief mapping: march the view ray down through the height field
// in linear steps (more steps at grazing angles), then refine the crossing by bisection.
// Returns (uv, k) where the ray meets the relief.
vec3 mlvRelief(sampler2D heights, vec2 uv, vec3 view, float perDepth, float tiles,
               float minSteps, float maxSteps, int refine, float lod)
{
  float steps = floor(mix(maxSteps, minSteps, clamp(view.z, 0.0, 1.0)));
  vec2 delta = -view.xy / max(view.z, 0.02) * perDepth;  // uv change from k = 0 to k = 1
  float dk = 1.0 / steps;
  float k = 0.0;
  float kPrev = 0.0;
  float mapK = mlvDepthAt(heights, uv * tiles, lod);
  for (int i = 0; i < int(steps) && k < mapK; ++i)
  {
    kPrev = k;
    k += dk;
    mapK = mlvDepthAt(heights, (uv + delta * k) * tiles, lod);
  }
  // The crossing lies in [kPrev, k]: bisect on the sign of (ray depth - map depth).
  float lo = kPrev;
  float hi = k;
  for (int i = 0; i < refine; ++i)
  {
    float mid = 0.5 * (lo + hi);
    if (mid < mlvDepthAt(heights, (uv + delta * mid) * tiles, lod)) { lo = mid; } else { hi = mid; }
  }
  k = 0.5 * (lo + hi);
  return vec3(uv + delta * k, k);
}

// Self-shadowing of the relief: march from the point (uv, k) up towards the light and
// return 0 if the height field blocks it, 1 if not (with a soft rim of width softness).
// The ray can only be blocked while it is below the map's highest texel (depth topK), so
// the march ends there, in steps of at most 1 / stepsPerDepth: points near the top (most
// of a typical relief) take one or two lookups, deep ones up to stepsPerDepth. It also
// stops once the point is fully shadowed. bias: how far (in depth) the march's hit may lie
// below the true surface; blocking within it is ignored (no self-shadowing "acne").
float mlvReliefShadow(sampler2D heights, vec2 uv, float k, vec3 light, float perDepth, float tiles,
                      float stepsPerDepth, float topK, float bias, float softness, float lod)
{
  if (light.z <= 0.0) { return 0.0; }
  float span = k - topK;
  if (span <= 0.0) { return 1.0; }
  vec2 delta = light.xy / max(light.z, 0.02) * perDepth;  // uv change per unit of rise
  int steps = int(ceil(span * stepsPerDepth));
  float dk = span / float(steps);
  float blocked = 0.0;
  for (int i = 1; i <= steps && blocked < softness; ++i)
  {
    float rise = dk * (float(i) - 0.5);
    blocked = max(blocked, (k - rise) - mlvDepthAt(heights, (uv + delta * rise) * tiles, lod) - bias);
  }
  return 1.0 - clamp(blocked / max(softness, 1e-4), 0.0, 1.0);
}
