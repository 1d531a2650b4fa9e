"""Triangle-mesh walls in the run loop: the mesh fixes (mesh_fixes.py) and their compiled
sphere–triangle contacts (mesh_contact.py, imported only when a run has a mesh wall). Built on
the engine (its fix protocol and wall contact law); the engine does not import this package."""
