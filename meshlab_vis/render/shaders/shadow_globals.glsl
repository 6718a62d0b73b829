//VTK::Normal::Dec
// Shadow state shared by main() and the shadow-map lookup (a pre-replacement at
// the Normal::Dec tag, so it exists in the camera pass and in the baker's shader alike).
vec3 mlvNormalVC = vec3(0.0, 0.0, 1.0);  // geometric normal, view coordinates, towards the eye
float mlvVisSum = 0.0;                   // sum over shadow lights of facing * visibility
int mlvVisCount = 0;                     // number of shadow lights looked up
