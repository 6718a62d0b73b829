//VTK::Normal::Impl
{
  // VTK has normalized normalVCVSOutput and flipped it for back faces above.
  // Frame as the baker builds it (meshlab_vis.geometry.tangents.fragment_frame):
  // N = normalize(n), T = normalize(t - N (N.t)), B = sign(w) cross(N, T).
  vec3 frameN = normalVCVSOutput;
  vec3 frameT = tangentVCVSOutput.xyz - frameN * dot(frameN, tangentVCVSOutput.xyz);
  frameT = length(frameT) > 1e-8 ? normalize(frameT) : vec3(1.0, 0.0, 0.0);
  vec3 frameB = (tangentVCVSOutput.w < 0.0 ? -1.0 : 1.0) * cross(frameN, frameT);
  // Decode the linear, OpenGL-convention (+Y) map: n = 2 rgb - 1.
  vec3 mapped = texture(normalMap, tcoordVCVSOutput).rgb * 2.0 - 1.0;
  mapped.xy *= normalStrength;
  normalVCVSOutput = normalize(mapped.x * frameT + mapped.y * frameB + mapped.z * frameN);
}
