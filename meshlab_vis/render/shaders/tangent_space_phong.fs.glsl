specular = specular * specularColor;
{
  // Phong in tangent space: replaces the diffuse and specular sums of VTK's view-space
  // loop above (which still runs: the shadow pass computes factor0 there); VTK then
  // writes ambient + diffuse + specular.
  vec3 n = texture(normalMap, tcoordVCVSOutput * mlvTiles).rgb * 2.0 - 1.0;
  n.xy *= mlvNormalStrength;
  n = normalize(n);
  // A back face is seen through the frame (T, -B, -N).
  if (gl_FrontFacing == false) { n.yz = -n.yz; }
  vec3 l = normalize(mlvKeyTS);
  vec3 e = normalize(mlvEyeTS);
  vec3 f = normalize(mlvFillTS);
  // Distance attenuation and spot cone of light 0, exactly as VTK's lighting computes them.
  float att = 1.0;
  if (lightPositional0 == 1)
  {
    vec3 d = vertexVC.xyz - lightPositionVC0;
    float dist = length(d);
    att = 1.0 / (lightAttenuation0.x + lightAttenuation0.y * dist + lightAttenuation0.z * dist * dist);
    if (lightConeAngle0 < 90.0)
    {
      float c = dot(d / dist, lightDirectionVC0);
      att = c >= cos(radians(lightConeAngle0)) ? att * pow(c, lightExponent0) : 0.0;
    }
  }
  float dfKey = att * max(0.0, dot(n, l));
  float sfKey = dfKey > 0.0 ? att * pow(max(1e-5, dot(reflect(-l, n), e)), specularPower) : 0.0;
  float dfFill = max(0.0, dot(n, f));
  float sfFill = dfFill > 0.0 ? pow(max(1e-5, dot(reflect(-f, n), e)), specularPower) : 0.0;
  vec3 key = lightColor0 * factor0.x;
  diffuse = diffuseColor * (dfKey * key + dfFill * mlvFill);
  specular = specularColor * (sfKey * key + sfFill * mlvFill);
}
