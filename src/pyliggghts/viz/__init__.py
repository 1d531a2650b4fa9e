"""Pictures of outputs (matplotlib, an optional extra): thermo plots and difference plots.

Readers (io/) never import this package; it reads what io/ and tools/compare.py produce."""

from pyliggghts.viz.difference import PlotUnavailable, plot_report
from pyliggghts.viz.thermo import plot_thermo

__all__ = ["PlotUnavailable", "plot_report", "plot_thermo"]
