mat3 mlvTBN = mlvTangentFrame(normalVCVSOutput, tangentVCVSOutput);
// Unit vector towards the eye in tangent space (the eye is the origin of view coordinates).
vec3 mlvViewTS = normalize(transpose(mlvTBN) * (cameraParallel == 1 ? vec3(0.0, 0.0, 1.0) : -vertexVC.xyz));
