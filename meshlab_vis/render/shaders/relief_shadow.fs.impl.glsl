// Only where the key light reaches the fragment: inside its cone (a spot light) and on the
// side of the polygon it faces (checked in mlvReliefShadow).
{
  vec3 toLight = lightPositional0 == 1 ? lightPositionVC0 - vertexVC.xyz : -lightDirectionVC0;
  bool lit = lightPositional0 == 0 || lightConeAngle0 >= 90.0
             || dot(normalize(-toLight), lightDirectionVC0) >= cos(radians(lightConeAngle0));
  if (lit)
  {
    vec3 lightTS = normalize(transpose(mlvTBN) * toLight);
    mlvKeyLightScale *= mlvReliefShadow(heightMap, mlvUV, mlvHit.z, lightTS, mlvPerDepth, mlvTiles,
                                        mlvShadowSteps, mlvTopDepth, mlvShadowBias, mlvShadowSoftness);
  }
}
