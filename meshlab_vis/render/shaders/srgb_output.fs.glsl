// (VTK::TCoord::Impl dropped: the material samples its own textures.) Lighting ran in
// linear light; the colour written is sRGB-encoded (IEC 61966-2-1, the curve of
// meshlab_vis.io.srgb), as the textures it was decoded from and as images are viewed.
{
  vec3 c = clamp(fragOutput0.rgb, 0.0, 1.0);
  fragOutput0.rgb = mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
