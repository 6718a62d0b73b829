    // Spot light LIGHT_INDEX (exponent 0, no distance attenuation): what VTK's code computes
    // for it, without its uniform branches, pow(coneDot, 0), 1 / (1 + 0 d + 0 d^2) and a
    // cosine per fragment.
    vertLightDirectionVC = normalize(vertexVC.xyz - lightPositionVCLIGHT_INDEX);
    attenuation = dot(vertLightDirectionVC, lightDirectionVCLIGHT_INDEX) >= mlvConeCos ? 1.0 : 0.0;
