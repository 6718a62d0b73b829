// VTK has normalized normalVCVSOutput and flipped it for back faces above.
vec2 mlvUV = tcoordVCVSOutput;
// Derivatives of the map coordinate, taken here in uniform control flow for the marches.
vec2 mlvDsDx = dFdx(tcoordVCVSOutput * mlvTiles);
vec2 mlvDsDy = dFdy(tcoordVCVSOutput * mlvTiles);
