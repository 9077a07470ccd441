"""``python -m fuzzytrack``: the command line, as the ``fuzzytrack`` script runs it."""

import sys

from fuzzytrack.reports.cli.main import main

sys.exit(main())
