// On llvmpipe a fragment shader runs on groups of pixels in lock-step: every side of a
// branch runs for the whole group, and a loop runs until its last pixel is done, checking
// at the end of each pass. So the marches below are do-while loops (a loop that tests
// first pays one more pass, lookups included, when the group leaves it) and the
// refinement count is compiled in (MLV_REFINE_STEPS: unrolled, no loop at all).

// Parallax occlusion / relief mapping: march the view ray down through the height field
// in linear steps (more steps at grazing angles: from minSteps at normal incidence to
// maxSteps edge-on) until it is below the map, halve the bracket around the crossing
// MLV_REFINE_STEPS times, then take the crossing of the ray with the straight line
// between the map's depths at the bracket's ends (one interpolation, no lookup).
// Returns (uv, k) where the ray meets the relief.
vec3 mlvRelief(sampler2D heights, vec2 uv, vec3 view, float perDepth, float tiles,
               float minSteps, float maxSteps)
{
  int steps = int(mix(maxSteps, minSteps, clamp(view.z, 0.0, 1.0)));
  vec2 delta = -view.xy / max(view.z, 0.02) * perDepth;  // uv change from k = 0 to k = 1
  float dk = 1.0 / float(steps);
  // f = ray depth - map depth: below 0 while the ray is above the relief. The last step
  // reaches k = 1, never above the map, so the march ends with fPrev <= 0 <= f.
  float k = 0.0;
  float f = -mlvDepthAt(heights, uv * tiles);
  float kPrev;
  float fPrev;
  int i = 0;
  do
  {
    kPrev = k;
    fPrev = f;
    k = float(++i) * dk;
    f = k - mlvDepthAt(heights, (uv + delta * k) * tiles);
  } while (fPrev < 0.0 && f < 0.0 && i < steps);
  for (int j = 0; j < MLV_REFINE_STEPS; ++j)
  {
    float mid = 0.5 * (kPrev + k);
    float fMid = mid - mlvDepthAt(heights, (uv + delta * mid) * tiles);
    if (fMid < 0.0) { kPrev = mid; fPrev = fMid; } else { k = mid; f = fMid; }
  }
  // (At a texel on the top, fPrev = 0: the crossing is kPrev = 0.)
  k = kPrev + (k - kPrev) * clamp(fPrev / min(fPrev - f, -1e-6), 0.0, 1.0);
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
                      float stepsPerDepth, float topK, float bias, float softness)
{
  if (light.z <= 0.0) { return 0.0; }
  float span = k - topK;
  if (span <= 0.0) { return 1.0; }
  vec2 delta = light.xy / max(light.z, 0.02) * perDepth;  // uv change per unit of rise
  int steps = int(ceil(span * stepsPerDepth));
  float dk = span / float(steps);
  float blocked = 0.0;
  int i = 0;
  do
  {
    float rise = dk * (float(++i) - 0.5);
    blocked = max(blocked, (k - rise) - mlvDepthAt(heights, (uv + delta * rise) * tiles) - bias);
  } while (i < steps && blocked < softness);
  return 1.0 - clamp(blocked / max(softness, 1e-4), 0.0, 1.0);
}
