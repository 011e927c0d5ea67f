"""Bending panels (docs/model.md, "Flexible panels")."""
