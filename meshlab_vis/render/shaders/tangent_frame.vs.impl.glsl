// The tangent is a direction on the surface: normalMatrix (the inverse transpose of the
// model-view) equals the model-view's rotation for the rigid cameras used here.
tangentVCVSOutput = vec4(normalMatrix * tangentMC4.xyz, tangentMC4.w);
