//VTK::Light::Impl
  if (mlvOutputMode == 1)
  {
    // Visibility mask of a shadow-volume layer: red = the light reaches the point (this
    // layer draws only where the stencil count is zero, and the surface must face the
    // light: mlvLightVC is the light's position (w = 1) or direction towards it (w = 0)
    // in view coordinates), green = a surface is here. The ambient layer sets mlvLit 0.
    vec3 toLight = mlvLightVC.w > 0.5 ? mlvLightVC.xyz - vertexVC.xyz : mlvLightVC.xyz;
    float lit = mlvLit == 1 && dot(normalVCVSOutput, toLight) > 0.0 ? 1.0 : 0.0;
    fragOutput0 = vec4(lit, 1.0, 0.0, 1.0);
  }
