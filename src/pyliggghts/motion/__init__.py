"""Fixes that change forces or prescribe motion (addforce, setforce, aveforce, lineforce,
planeforce, viscous scale, spring, spring/self, buoyancy, momentum, nve/limit, nve/noforce,
move): their deck words (styles.py), the fixes under the engine's fix protocol (fixes.py)
and their per-atom loops (kernels.py, numba, imported only when a deck uses one)."""
