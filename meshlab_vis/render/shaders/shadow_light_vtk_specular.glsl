    sf = sign(df)*attenuation*pow( max(1e-5, dot( reflect(vertLightDirectionVC, normalVCVSOutput), normalize(-vertexVC.xyz))), specularPower);
