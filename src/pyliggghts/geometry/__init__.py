"""Shapes a deck defines in space: regions (block, cylinder, sphere, mesh/tet), lattices and triangle meshes."""
