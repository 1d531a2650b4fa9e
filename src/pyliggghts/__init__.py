"""pyliggghts: run LIGGGHTS granular (DEM) decks with a numba contact engine."""

__version__ = "0.1.0"
