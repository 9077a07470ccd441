"""The test suite's root: tests mirror the package (``tests/controller/``, ``tests/proofs/``,
``tests/analysis/<subpackage>/``, ``tests/reports/<subpackage>/``); tests of the whole
(the API, the layers, the docstrings, output safety, processes, readers) stay here.

The shared helpers live beside this file and are imported by name from any test:
``fis_text`` (small ``.fis`` systems), ``toml_text`` (configurations and sweep specs),
``fuzzy_reference`` and ``engine_reference`` (independent reference computations),
``region_toys`` (toy systems of the region analysis), ``import_graph``.  pytest puts
this folder on ``sys.path`` because it holds this ``conftest.py``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

#: Modules whose tests share no costly fixture and are slow one by one (a whole report, or a
#: report's process, each): pytest-xdist hands their tests to the workers one at a time.
#: Every other module goes to one worker whole, so its module fixtures are built once.
ONE_BY_ONE = frozenset(
    {
        "tests/reports/stability/test_corpus_reports.py",
        "tests/test_output.py",
        "tests/test_processes.py",
    }
)

#: The slowest tests and modules, slowest first, as node-id prefixes (measured with
#: ``pytest -n 0 --durations=0``).  pytest-xdist hands the work out in collection order
#: (``--no-loadscope-reorder``), so the long pieces start first and the two workers end
#: at about the same time; the rest follows in its usual order.
SLOWEST_FIRST = (
    "tests/reports/cli/test_cmd_repair.py",  # one repair with its two reports, for the file
    "tests/reports/cli/test_cmd_report.py::test_report_has_every_section_and_file",  # its group
    "tests/test_output.py::test_the_run_after_a_killed_one_cleans_up_and_replaces_the_report",
    "tests/reports/stability/test_corpus_reports.py::test_a_real_tracking_controller_gets_a",
    "tests/reports/cli/test_cmd_report.py::test_an_uncovered_region_gives_a_complete_report",
    "tests/test_output.py::test_a_killed_report_leaves_the_old_report",
    "tests/test_text_escape.py",
    "tests/test_processes.py",
    "tests/controller/test_engine.py",
    "tests/reports/cli/test_cmd_report.py",
    "tests/analysis/test_speed_policy.py",
    "tests/reports/cli/test_cmd_sweep.py",
    "tests/reports/cli/test_cmd_check_gains.py",
    "tests/reports/cli/test_cmd_simulate.py",
    "tests/reports/cli/test_cmd_region.py",
    "tests/test_readme.py",
)


def _module(item: pytest.Item) -> str:
    """``item``'s module as a path from the repository root (``tests/...py``)."""
    return item.nodeid.split("::", 1)[0]


def _rank(item: pytest.Item) -> int:
    """The place of ``item`` in :data:`SLOWEST_FIRST` (its length when it is not there)."""
    for rank, prefix in enumerate(SLOWEST_FIRST):
        if item.nodeid.startswith(prefix):
            return rank
    return len(SLOWEST_FIRST)


def _unit(item: pytest.Item) -> str:
    """What pytest-xdist hands to one worker with ``item``: its xdist group, or itself."""
    marker = item.get_closest_marker("xdist_group")
    return item.nodeid if marker is None else str(marker.args[0])


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Group every module's tests for ``--dist loadgroup`` (but :data:`ONE_BY_ONE`'s) and
    put the slowest work (:data:`SLOWEST_FIRST`) first.

    The tests of one group stay together and in their order (a group shares module
    fixtures, built once as long as its tests run one after the other); a group is as
    early as its earliest test in :data:`SLOWEST_FIRST`.

    Parameters
    ----------
    config : pytest.Config
        The run's configuration.
    items : list of pytest.Item
        The collected tests, reordered in place.
    """
    for item in items:
        module = _module(item)
        if module not in ONE_BY_ONE and item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(module))
    rank: dict[str, int] = {}
    first: dict[str, int] = {}
    for index, item in enumerate(items):
        unit = _unit(item)
        rank[unit] = min(rank.get(unit, len(SLOWEST_FIRST)), _rank(item))
        first.setdefault(unit, index)
    order = {id(item): index for index, item in enumerate(items)}
    items.sort(key=lambda item: (rank[_unit(item)], first[_unit(item)], order[id(item)]))


@pytest.fixture(scope="session")
def default_report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The quick report of the paper's controller, built once per test process.

    Built by ``fuzzytrack report --quick`` (``--pdf`` too where Chromium is installed).
    Tests read it and change nothing in it; the modules that use it are in the xdist
    group ``default-report``, so one worker builds it.

    Parameters
    ----------
    tmp_path_factory : pytest.TempPathFactory
        The session's temporary folders.

    Returns
    -------
    Path
        The report's folder (``report.json``, ``report.md``, ``report.html``, figures,
        ``report.pdf`` when Chromium is installed).
    """
    from fuzzytrack.reports import browser
    from fuzzytrack.reports.cli.main import main

    out = tmp_path_factory.mktemp("default-report") / "report"
    pdf = ["--pdf"] if browser.find_chromium() is not None else []
    assert main(["report", "--quick", *pdf, "--out", str(out)]) == 0
    return out
