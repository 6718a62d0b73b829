float mlvReliefLod = mlvMipLevel(heightMap, mlvDsDx, mlvDsDy);
vec3 mlvHit = mlvRelief(heightMap, mlvUV, mlvViewTS, mlvPerDepth, mlvTiles, mlvMinSteps, mlvMaxSteps,
                        mlvRefineSteps, mlvReliefLod);
mlvUV = mlvHit.xy;
// Rays that leave the polygon's uv range have no surface there: cut the silhouette.
if (mlvClipUV == 1 && (any(lessThan(mlvUV, vec2(0.0))) || any(greaterThan(mlvUV, vec2(1.0))))) { discard; }
