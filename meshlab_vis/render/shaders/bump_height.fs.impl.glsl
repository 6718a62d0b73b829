{
  // Blinn bump mapping from a height field: world height = mlvDepth * h, and
  // (bu, bv) = -grad h along T and B, by finite differences of the map.
  vec2 b = -mlvHeightGradient(heightMap, mlvUV, mlvTiles) * (mlvBumpScale * mlvDepth / mlvWorldPerUV);
  vec3 n = normalVCVSOutput + b.x * mlvTBN[0] + b.y * mlvTBN[1];
#if MLV_RENORMALIZE
  n = normalize(n);
#endif
  normalVCVSOutput = n;
}
