{
  // Decode the linear, OpenGL-convention (+Y) tangent-space map: n = 2 rgb - 1.
  vec3 mapped = texture(normalMap, mlvUV * mlvTiles).rgb * 2.0 - 1.0;
  mapped.xy *= mlvNormalStrength;
  normalVCVSOutput = normalize(mlvTBN * mapped);
}
