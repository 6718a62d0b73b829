//VTK::Light::Impl
  if (mlvOutputMode == 1)
  {
    // Visibility mask instead of shading: red = mean over the shadow lights of
    // (surface faces the light) * (shadow-map visibility), green = a surface is here.
    fragOutput0 = vec4(mlvVisCount > 0 ? mlvVisSum / float(mlvVisCount) : 1.0, 1.0, 0.0, 1.0);
  }
