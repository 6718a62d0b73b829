    // Directional light LIGHT_INDEX: what VTK's code computes for it, without the uniform
    // branch (a software rasterizer runs both sides).
    vertLightDirectionVC = lightDirectionVCLIGHT_INDEX;
    attenuation = 1.0;
