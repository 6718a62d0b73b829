"""Measurements against references: image error, shadow, UV and bake error."""
