{
  // Baked lighting on the atlas uv (never tiled): the result of the lighting below is
  // linear in these three colours, so scaling them multiplies the lit colour.
  vec3 baked = mix(vec3(1.0), texture(lightMap, tcoordVCVSOutput).rgb, mlvLightMapStrength);
  ambientColor *= baked;
  diffuseColor *= baked;
  specularColor *= baked;
}
