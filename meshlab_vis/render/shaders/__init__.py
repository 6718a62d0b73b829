"""GLSL snippets injected into VTK's shaders (one file per replacement)."""
