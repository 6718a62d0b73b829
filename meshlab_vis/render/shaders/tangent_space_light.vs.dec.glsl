// Classic tangent-space normal mapping: the vertex stage moves the light and eye
// directions into the tangent frame; the fragment stage shades there.
in vec4 tangentMC4;
out vec3 mlvKeyTS;   // towards the key light (not normalized: exact on planar faces)
out vec3 mlvFillTS;  // towards the camera fill light
out vec3 mlvEyeTS;   // towards the eye
