//VTK::Light::Impl
  if (mlvOutputMode == 1)
  {
    // Visibility mask of the ambient layer: no light here (red 0), a surface (green 1).
    fragOutput0 = vec4(0.0, 1.0, 0.0, 1.0);
  }
