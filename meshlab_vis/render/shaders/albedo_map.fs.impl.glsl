{
  vec3 albedo = texture(albedoMap, mlvUV * mlvTiles).rgb;
  diffuseColor *= albedo;
  ambientColor *= albedo;
}
