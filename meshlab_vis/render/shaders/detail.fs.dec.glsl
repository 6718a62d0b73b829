// Functions shared by the surface-detail materials (meshlab_vis.render.materials).
// Maps and knobs are arguments, so this file compiles whichever textures a material binds.
// Conventions: maps are sampled at s = uv * tiles (repeat wrap); heights h are in [0, 1]
// with 1 at the top surface; depth k = 1 - h is the relief below the polygon.

// Scales the key light's (light 0's) diffuse and specular terms only: relief self-shadowing.
float mlvKeyLightScale = 1.0;

// Height-field depth below the polygon (0 = top, 1 = deepest) at level 0 of a height map
// bound without mips (the parallax and relief materials bind theirs so). The marches run
// in loops, where implicit derivatives are undefined; and on llvmpipe a level-0 lookup
// into a map without mips is several times cheaper than any lookup into a mipmapped one.
float mlvDepthAt(sampler2D heights, vec2 s)
{
  return 1.0 - textureLod(heights, s, 0.0).r;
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
