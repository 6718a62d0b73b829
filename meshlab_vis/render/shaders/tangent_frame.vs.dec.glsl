// Tangent-space normal mapping: per-vertex tangent xyz and handedness w.
in vec4 tangentMC4;
out vec4 tangentVCVSOutput;
