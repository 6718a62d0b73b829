{
  // Blinn bump mapping, stored offsets: rg = (bu, bv) / 2 + 1/2 (times mlvBumpScale);
  // n' = n + bu T + bv B, used as is unless mlvRenormalize (Blinn's small-offset regime).
  vec2 b = (texture(bumpMap, mlvUV * mlvTiles).rg * 2.0 - 1.0) * mlvBumpScale;
  vec3 n = normalVCVSOutput + b.x * mlvTBN[0] + b.y * mlvTBN[1];
  normalVCVSOutput = mlvRenormalize == 1 ? normalize(n) : n;
}
