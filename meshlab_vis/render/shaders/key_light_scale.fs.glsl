lightColor0 * mlvKeyLightScale);
