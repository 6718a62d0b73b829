{
  vec3 toLight = lightPositional0 == 1 ? lightPositionVC0 - vertexVC.xyz : -lightDirectionVC0;
  vec3 lightTS = normalize(transpose(mlvTBN) * toLight);
  mlvKeyLightScale *= mlvReliefShadow(heightMap, mlvUV, mlvHit.z, lightTS, mlvPerDepth, mlvTiles,
                                      mlvShadowSteps, mlvShadowSoftness, mlvReliefLod);
}
