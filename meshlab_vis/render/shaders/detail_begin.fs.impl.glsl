// VTK has normalized normalVCVSOutput and flipped it for back faces above.
vec2 mlvUV = tcoordVCVSOutput;
