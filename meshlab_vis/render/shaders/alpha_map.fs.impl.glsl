// Alpha test: texels below the threshold are cut out. The baker of the shadow pass runs
// this code too, so the cut-out (not the quad) casts the shadow.
if (texture(alphaMap, mlvUV * mlvTiles).r < mlvAlphaThreshold) { discard; }
