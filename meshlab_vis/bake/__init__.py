"""Baking maps from a high-resolution mesh onto a low-poly mesh's texture atlas."""
