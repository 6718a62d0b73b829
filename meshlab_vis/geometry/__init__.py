"""Geometry stages (no VTK rendering or Qt imports): simplify, atlas, tangents, normals."""
