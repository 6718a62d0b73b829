vec3 mlvHit = mlvRelief(heightMap, mlvUV, mlvViewTS, mlvPerDepth, mlvTiles, mlvMinSteps, mlvMaxSteps);
mlvUV = mlvHit.xy;
#if MLV_CLIP_UV
// Rays that leave the polygon's uv range have no surface there: cut the silhouette.
if (any(lessThan(mlvUV, vec2(0.0))) || any(greaterThan(mlvUV, vec2(1.0)))) { discard; }
#endif
