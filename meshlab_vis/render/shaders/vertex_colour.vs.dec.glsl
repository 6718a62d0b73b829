// Per-vertex base colour, linear RGBA (decoded from sRGB when the mesh was uploaded, so it
// is interpolated in linear light, as the baker interpolates it).
in vec4 mlvColourMC;
out vec4 mlvColourVSOutput;
