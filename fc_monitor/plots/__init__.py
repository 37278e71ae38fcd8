"""
Figures for people: the Campbell diagram of a sweep and the report of a decision log.

Pure plotting: every function takes arrays or records and returns a matplotlib
figure (Agg canvas, no display) and the data it draws; reading logs and writing
files is the command line's (:mod:`fc_monitor.cli.sweep`, :mod:`fc_monitor.cli.report`).
"""

from fc_monitor.plots.campbell import (
    campbell_data, campbell_figure, CampbellData, energetic_band, level_runs)
from fc_monitor.plots.style import FigureError, LEVEL_COLOURS, png_bytes, save

__all__ = ['campbell_data', 'campbell_figure', 'CampbellData', 'energetic_band',
           'FigureError', 'LEVEL_COLOURS', 'level_runs', 'png_bytes', 'save']
