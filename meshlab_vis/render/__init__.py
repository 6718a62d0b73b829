"""Rendering with PyVista/VTK: GLSL materials, shadows, off-screen views.

All VTK rendering imports go through :mod:`meshlab_vis.render._vtk`.
"""
