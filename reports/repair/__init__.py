"""The repair's output: the repaired controller's files, both stability reports and the
side-by-side page (:func:`~fuzzytrack.reports.repair.output.write_repair`)."""
