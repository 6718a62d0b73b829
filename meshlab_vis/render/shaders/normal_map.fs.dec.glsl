//VTK::Normal::Dec
in vec4 tangentVCVSOutput;
