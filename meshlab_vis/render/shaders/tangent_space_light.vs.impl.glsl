{
  vec3 n = normalize(normalMatrix * normalMC);
  vec3 t = normalMatrix * tangentMC4.xyz;
  t = t - n * dot(n, t);
  t = length(t) > 1e-8 ? normalize(t) : vec3(1.0, 0.0, 0.0);
  vec3 b = (tangentMC4.w < 0.0 ? -1.0 : 1.0) * cross(n, t);
  mat3 toTangent = transpose(mat3(t, b, n));
  vec3 p = (MCVCMatrix * vertexMC).xyz;
  mlvKeyTS = toTangent * ((MCVCMatrix * vec4(mlvKeyLightMC, 1.0)).xyz - p);
  mlvFillTS = toTangent * vec3(0.0, 0.0, 1.0);  // VTK's camera light shines along -z (view)
  mlvEyeTS = toTangent * (-p);
}
