"""Shapes a deck defines in space: regions (block, cylinder, sphere) and lattices."""
