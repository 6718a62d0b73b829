// Per-vertex displacement along the normal by a height map (VTK declares the sampler in
// the fragment stage only; one program-wide uniform serves both stages).
in vec4 tangentMC4;
uniform sampler2D heightMap;
