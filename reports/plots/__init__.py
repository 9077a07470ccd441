"""Figure files: every PNG fuzzytrack writes, through
:func:`~fuzzytrack.reports.plots.figures.save_figure`."""
