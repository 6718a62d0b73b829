mlvUV = mlvParallax(heightMap, mlvUV, mlvViewTS, mlvPerDepth, mlvTiles);
