"""Benchmark (not a test): the .fis reader on the lines it once took hours on.

Run ``python tests/bench_readers.py``: it prints the seconds each pathological
input of ``tests/controller/test_fis.py`` takes to be refused (a million
characters each) and exits 1 if one takes longer than ``--bound`` seconds
(default 5, generous for a reader linear in its input).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "controller"))

from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.fis import parse_fis
from test_fis import PATHOLOGICAL


def main() -> int:
    """Time every pathological input; the exit status says whether all were within the bound."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bound", type=float, default=5.0, help="seconds per input (5)")
    bound = parser.parse_args().bound
    slow = 0
    for name, text, _ in PATHOLOGICAL:
        start = time.perf_counter()
        try:
            parse_fis(text, "bad.fis")
        except FisError:
            pass
        seconds = time.perf_counter() - start
        slow += seconds > bound
        print(f"{name:32s} {len(text):>9d} characters  {seconds:7.3f} s")
    return 1 if slow else 0


if __name__ == "__main__":
    sys.exit(main())
