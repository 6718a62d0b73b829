// Displace before VTK computes positions and normals (its lines are rewritten to use
// mlvVertexMC and mlvNormalMC): p' = p + n (scale (h - midlevel) + bias).
vec4 mlvVertexMC = vertexMC;
vec3 mlvNormalMC = normalMC;
{
  vec2 s = tcoord * mlvTiles;
  vec2 texel = 1.0 / vec2(textureSize(heightMap, 0));
  float h = textureLod(heightMap, s, 0.0).r;
  mlvVertexMC = vec4(vertexMC.xyz + normalMC * (mlvDispScale * (h - mlvMidlevel) + mlvDispBias), 1.0);
  // Normal of the displaced surface from the height field's gradient, per world unit
  // along the tangent T and bitangent B: n' = normalize(n - dh/dt T - dh/db B).
  float hu = textureLod(heightMap, s + vec2(texel.x, 0.0), 0.0).r - textureLod(heightMap, s - vec2(texel.x, 0.0), 0.0).r;
  float hv = textureLod(heightMap, s + vec2(0.0, texel.y), 0.0).r - textureLod(heightMap, s - vec2(0.0, texel.y), 0.0).r;
  vec2 grad = vec2(hu / (2.0 * texel.x), hv / (2.0 * texel.y)) * (mlvTiles * mlvDispScale / mlvWorldPerUV);
  vec3 T = tangentMC4.xyz - normalMC * dot(normalMC, tangentMC4.xyz);
  T = length(T) > 1e-8 ? normalize(T) : vec3(1.0, 0.0, 0.0);
  vec3 B = (tangentMC4.w < 0.0 ? -1.0 : 1.0) * cross(normalMC, T);
  mlvNormalMC = normalize(normalMC - grad.x * T - grad.y * B);
}
