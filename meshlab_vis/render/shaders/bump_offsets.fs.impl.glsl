{
  // Blinn bump mapping, stored offsets: rg = (bu, bv) / 2 + 1/2 (times mlvBumpScale);
  // n' = n + bu T + bv B, used as is unless MLV_RENORMALIZE (Blinn's small-offset regime).
  vec2 b = (texture(bumpMap, mlvUV * mlvTiles).rg * 2.0 - 1.0) * mlvBumpScale;
  vec3 n = normalVCVSOutput + b.x * mlvTBN[0] + b.y * mlvTBN[1];
#if MLV_RENORMALIZE
  n = normalize(n);
#endif
  normalVCVSOutput = n;
}
