{
  // Object-space map: rgb = n / 2 + 1/2 in model coordinates; no tangent frame needed.
  vec3 mapped = normalize(texture(normalMap, mlvUV * mlvTiles).rgb * 2.0 - 1.0);
  normalVCVSOutput = normalize(normalMatrix * mapped);
  if (gl_FrontFacing == false) { normalVCVSOutput = -normalVCVSOutput; }
}
