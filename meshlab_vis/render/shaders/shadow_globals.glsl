//VTK::Normal::Dec
// Shadow state shared by main() and the shadow-map lookup (a pre-replacement of the
// normal declarations, so it exists in the camera pass and in the baker's shader alike;
// no VTK tag may appear in this comment: VTK would substitute it).
vec3 mlvNormalVC = vec3(0.0, 0.0, 1.0);  // geometric normal, view coordinates, towards the eye
vec3 mlvTangent1VC = vec3(1.0, 0.0, 0.0);  // two tangents of the surface, cross(t1, t2) = normal
vec3 mlvTangent2VC = vec3(0.0, 1.0, 0.0);
float mlvVisSum = 0.0;                   // sum over shadow lights of facing * visibility
int mlvVisCount = 0;                     // number of shadow lights looked up
