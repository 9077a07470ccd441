"""Figure files: every PNG fuzzytrack writes and its SVG copy, through
:func:`~fuzzytrack.reports.plots.figures.save_figure`, in the colours of
:mod:`~fuzzytrack.reports.plots.palette`."""
