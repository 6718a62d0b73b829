in vec4 tangentVCVSOutput;

// The tangent frame as the baker builds it (meshlab_vis.geometry.tangents.fragment_frame):
// N = normalize(n), T = normalize(t - N (N.t)), B = sign(w) cross(N, T); columns T, B, N.
mat3 mlvTangentFrame(vec3 n, vec4 t)
{
  vec3 T = t.xyz - n * dot(n, t.xyz);
  T = length(T) > 1e-8 ? normalize(T) : vec3(1.0, 0.0, 0.0);
  vec3 B = (t.w < 0.0 ? -1.0 : 1.0) * cross(n, T);
  return mat3(T, B, n);
}
