{
  // The cookbook's Phong with a texture: the base colour is the ambient and diffuse
  // reflectivity (Kd = Ka = base colour); the specular term keeps its own colour.
  vec3 base = mlvBaseFactor;
#if MLV_BASE_MAP
  base *= texture(baseColorMap, mlvUV * mlvTiles).rgb;
#endif
#if MLV_VERTEX_COLOUR
  base *= mlvColourVSOutput.rgb;
#endif
  diffuseColor *= base;
  ambientColor *= base;
}
