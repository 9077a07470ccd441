"""The report's system section for a Sugeno system: its output functions, its input sets."""

from __future__ import annotations

from fuzzytrack.reports.plots.controller import plot_membership
from fuzzytrack.reports.stability.sections.system import consequent_table
from sugeno_systems import paper_like


def test_system_section_pieces(tmp_path) -> None:
    fis = paper_like(1)
    table = consequent_table(fis)
    assert len(table.rows) == len(fis.outputs[0].terms)
    assert table.rows[0][2] == "linear" and table.rows[0][3].endswith("-37.5")
    path = plot_membership(fis, {}, tmp_path / "membership.png")
    assert path.is_file()
