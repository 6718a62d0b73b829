//VTK::Normal::Impl
  // The lookup runs in a function that cannot see main()'s locals: keep the normal, and
  // two tangents with cross(t1, t2) = normal (once per fragment, not once per light).
  mlvNormalVC = normalVCVSOutput;
  mlvTangent1VC = normalize(cross(abs(mlvNormalVC.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0), mlvNormalVC));
  mlvTangent2VC = cross(mlvNormalVC, mlvTangent1VC);
