// The base colour (diffuse reflectivity, linear RGB) of the fragment, from a factor, a
// base-colour map (an sRGB texture: the GPU decodes it to linear light before filtering)
// and the interpolated vertex colour, as many of them as the material binds.
#if MLV_VERTEX_COLOUR
in vec4 mlvColourVSOutput;
#endif
