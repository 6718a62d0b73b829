//VTK::Normal::Impl
  // The lookup runs in a function that cannot see main()'s locals: keep the normal.
  mlvNormalVC = normalVCVSOutput;
