// Parallax mapping: the uv where the view ray meets the height of the texel under uv.
// view: unit vector towards the eye in tangent space; perDepth: uv offset per unit of
// depth k along the surface (depth in world units / world units per uv). With offset
// limiting (MLV_OFFSET_LIMIT 1) the offset is not divided by view.z, so it stays bounded
// at grazing angles.
vec2 mlvParallax(sampler2D heights, vec2 uv, vec3 view, float perDepth, float tiles)
{
  float k = mlvDepthAt(heights, uv * tiles);
#if MLV_OFFSET_LIMIT
  vec2 dir = view.xy;
#else
  vec2 dir = view.xy / max(view.z, 1e-3);
#endif
  return uv - dir * perDepth * k;
}
