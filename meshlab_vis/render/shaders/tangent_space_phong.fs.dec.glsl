in vec3 mlvKeyTS;
in vec3 mlvFillTS;
in vec3 mlvEyeTS;
// Key-light shadow factor. With a shadow pass VTK declares a local vec2 factor0 in main()
// (the shadow lookup of light 0), which hides this global; without one this stays 1.
vec2 factor0 = vec2(1.0);
