"""The stability report (:func:`~fuzzytrack.reports.stability.report.build_report`)."""
