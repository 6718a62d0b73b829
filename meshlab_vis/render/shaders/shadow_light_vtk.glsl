    attenuation = 1.0;
    if (lightPositionalLIGHT_INDEX == 0) {
      vertLightDirectionVC = lightDirectionVCLIGHT_INDEX; }
    else {
      vertLightDirectionVC = vertexVC.xyz - lightPositionVCLIGHT_INDEX;
      float distanceVC = length(vertLightDirectionVC);
      vertLightDirectionVC = normalize(vertLightDirectionVC);
      attenuation = 1.0 /
        (lightAttenuationLIGHT_INDEX.x
         + lightAttenuationLIGHT_INDEX.y * distanceVC
         + lightAttenuationLIGHT_INDEX.z * distanceVC * distanceVC);
      // cone angle is less than 90 for a spot light
      if (lightConeAngleLIGHT_INDEX < 90.0) {
        float coneDot = dot(vertLightDirectionVC, lightDirectionVCLIGHT_INDEX);
        // if inside the cone
        if (coneDot >= cos(radians(lightConeAngleLIGHT_INDEX))) {
          attenuation = attenuation * pow(coneDot, lightExponentLIGHT_INDEX); }
        else {
          attenuation = 0.0; }
        }
      }
