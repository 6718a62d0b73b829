// Greyscale multiplier of the specular term.
specularColor *= texture(specularMap, mlvUV * mlvTiles).r;
