"""Names are text: user strings reach figures, Markdown and HTML literally.

A valid ``.fis`` may name its system, variables and terms with characters that
matplotlib (``$...$`` is mathtext), Markdown (``*``, ``_``, ``<b>``, ``|``,
``[``) or HTML would interpret.  Each medium has one escaping helper
(:func:`fuzzytrack.reports.plots.figures.plain_text`,
:func:`fuzzytrack.reports.stability.assembly.document.literal`, and the
HTML renderer's escaping); the report must print such names as written.
"""

from __future__ import annotations

import io
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.fis import format_fis
from fuzzytrack.reports.cli.main import main
from fuzzytrack.reports.plots.figures import plain_text
from fuzzytrack.reports.stability.assembly.document import (
    Code,
    Paragraph,
    Section,
    Table,
    literal,
    render_html,
    render_markdown,
)

#: Names the renamed paper system uses: each is something one of the media interprets
#: (``$x_$`` is even invalid mathtext).
SYSTEM = "$x_$ *bold* <b>sys</b> _a_ |p|"
INPUTS = ("$q$ <b>dist</b>", "*phi* _a_ |")
OUTPUT = "`steer` [x](y) & $z$"
TERMS = {"near": "$x$", "far": "*bold*", "middle": "<b>m</b>", "rb": "_a_", "lb": "|"}
NAMES = (SYSTEM, *INPUTS, OUTPUT, *TERMS.values())
#: Program text that is plain too: a sympy expression in a proof note.
EXPRESSION = "-k*phi**2 + c**2 <= a_b"


def _nasty_fis(folder: Path) -> Path:
    """The paper's system with every name replaced by one of :data:`NAMES`."""
    text = format_fis(default_config().fis)
    renames = {
        "Name='paper'": f"Name='{SYSTEM}'",
        "Name='d'": f"Name='{INPUTS[0]}'",
        "Name='phi'": f"Name='{INPUTS[1]}'",
        "Name='dtheta'": f"Name='{OUTPUT}'",
        **{f"'{old}':": f"'{new}':" for old, new in TERMS.items()},
    }
    for old, new in renames.items():
        assert old in text, old
        text = text.replace(old, new)
    path = folder / "sys_$x$_*b*.fis"
    path.write_text(text, encoding="utf-8")
    return path


class _Tags(HTMLParser):
    """The start tags and the text of an HTML page."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: set[str] = set()
        self.text: list[str] = []

    def handle_starttag(self, tag, attrs) -> None:
        self.tags.add(tag)

    def handle_data(self, data) -> None:
        self.text.append(data)


def _parse(page: str) -> _Tags:
    parser = _Tags()
    parser.feed(page)
    return parser


def _outside_code(md: str) -> str:
    """Markdown with fenced code blocks removed (their content is literal by definition)."""
    return re.sub(r"^(`{3,})[^\n]*\n.*?^\1\s*$", "", md, flags=re.S | re.M)


#: Markup a Markdown reader would act on, when not preceded by a backslash.
UNESCAPED = re.compile(r"(?<!\\)(\$(x_?|q|z)\$|\*bold\*|\*phi\*(?!\*)|<b>|_a_|`steer`|\[x\])")


# --- the helpers -----------------------------------------------------------------------


def _pixels(text: str, parse_math: bool) -> np.ndarray:
    fig = plt.figure(figsize=(3, 0.5), dpi=72)
    fig.text(0.02, 0.3, text, parse_math=parse_math)
    buf = io.BytesIO()
    fig.savefig(buf, format="rgba", dpi=72)
    plt.close(fig)
    return np.frombuffer(buf.getvalue(), dtype=np.uint8)


@pytest.mark.parametrize(
    "text", ["$x$", "a $5 b", r"\alpha $\beta$", r"a\$b$", "50 % of $", "plain"]
)
def test_plain_text_draws_what_is_written(text):
    # parse_math=False draws the characters as they are: the reference
    assert np.array_equal(_pixels(plain_text(text), True), _pixels(text, False))


def test_plain_text_survives_mathtext_around_it():
    fig = plt.figure()
    fig.suptitle(r"$\Omega_F$ of '" + plain_text("$x$ $") + "'")
    fig.savefig(io.BytesIO(), format="png")
    plt.close(fig)


@pytest.mark.parametrize("name", (*NAMES, EXPRESSION))
def test_literal_is_shown_as_written_in_html(name):
    page = render_html("t", "", [Section("s", "S", literal(name), blocks=[
        Paragraph(f"A **bold** word and {literal(name)} with `code`."),
        Table(("name",), ((literal(name),),)),
    ])], Path("."))  # fmt: skip
    parsed = _parse(page)
    assert parsed.tags <= {"html", "head", "meta", "title", "style", "body", "h1", "p", "nav",
                           "h2", "ol", "li", "a", "section", "div", "span", "strong", "code",
                           "table", "tr", "th", "td"}  # fmt: skip
    text = "".join(parsed.text)
    assert text.count(name) == 3, text
    assert "A bold word" in text and "\\" not in text.replace(name, "")


@pytest.mark.parametrize("name", NAMES)
def test_literal_escapes_markdown(name):
    md = render_markdown("t", "", [Section("s", "S", literal(name), blocks=[
        Paragraph(literal(name)), Table(("name",), ((literal(name),),)),
    ])])  # fmt: skip
    assert not UNESCAPED.search(md), md
    # every table row keeps its one column: pipes in the name are escaped
    rows = [line for line in md.splitlines() if line.startswith("| ")]
    assert all(len(re.findall(r"(?<!\\)\|", row)) == 2 for row in rows), rows


def test_code_block_fence_is_longer_than_any_backtick_run():
    md = render_markdown("t", "", [Section("s", "S", "v", blocks=[Code("a ``` b\n````")])])
    fence = re.search(r"^(`+)\n", md, flags=re.M).group(1)
    assert len(fence) > 4 and md.count(fence + "\n") == 2


# --- a whole report --------------------------------------------------------------------


def test_report_prints_names_literally(tmp_path):
    fis = _nasty_fis(tmp_path)
    out = tmp_path / "report"
    assert main(["report", "--quick", "--fis", str(fis), "--out", str(out)]) == 0
    pngs = sorted((out / "figures").glob("*.png"))
    assert pngs and all(p.stat().st_size > 1000 for p in pngs)
    assert "membership.png" in {p.name for p in pngs}

    md = (out / "report.md").read_text(encoding="utf-8")
    prose = _outside_code(md)
    assert not UNESCAPED.search(prose), UNESCAPED.search(prose)
    for name in NAMES:
        assert literal(name) in prose, name

    parsed = _parse((out / "report.html").read_text(encoding="utf-8"))
    assert not parsed.tags & {"b", "em", "i"}
    text = "".join(parsed.text)
    for name in NAMES:
        assert name in text, name
    assert str(fis) in text
    assert "**" not in text  # no stray bold delimiter or Python power reaches the reader

    doc = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert doc["sections"]["system"]["fis"]["name"] == SYSTEM
