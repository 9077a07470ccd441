"""Formulas as mathematics: the LaTeX subset to MathML, and the document around it.

The converter (:mod:`fuzzytrack.reports.stability.assembly.mathml`) is checked on the
structure of its MathML, construct by construct, on its refusals, and on every formula
the derivation check and a closed loop print.  The document renderer is checked for
what reaches the reader: ``$...$`` typeset in HTML and kept in Markdown, ``**`` inside
a formula never bold, escaped and code-span dollars literal, the overall verdict before
the contents, the appendix after the sections, lettered.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path

import pytest
from fuzzytrack.controller.config import default_config
from fuzzytrack.proofs.check import verify_derivation
from fuzzytrack.proofs.closed_loop import closed_loop
from fuzzytrack.reports.stability.assembly.document import (
    Figure,
    Front,
    KeyFinding,
    Math,
    Paragraph,
    Section,
    Table,
    literal,
    render_html,
    render_markdown,
)
from fuzzytrack.reports.stability.assembly.mathml import to_mathml, tokenize


def _tree(latex: str, display: bool = False) -> ET.Element:
    """The ``<math>`` element of a formula, parsed (it must be well-formed XML)."""
    root = ET.fromstring(to_mathml(latex, display))
    assert root.tag == "math"
    return root


def _only(element: ET.Element) -> ET.Element:
    """The one child of an element."""
    assert len(element) == 1, ET.tostring(element, encoding="unicode")
    return element[0]


def _shape(element: ET.Element) -> str:
    """An element's structure as text: ``mfrac(mi:a,mi:b)``."""
    own = f"{element.tag}:{element.text}" if element.text and len(element) == 0 else element.tag
    return own + (f"({','.join(_shape(c) for c in element)})" if len(element) else "")


# --- the converter ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("latex", "shape"),
    [
        (r"\frac{a}{b}", "mfrac(mi:a,mi:b)"),
        (r"\frac12", "mfrac(mn:1,mn:2)"),
        ("d_s", "msub(mi:d,mi:s)"),
        ("x^2", "msup(mi:x,mn:2)"),
        ("x^23", "mrow(msup(mi:x,mn:2),mn:3)"),  # one digit is the script, as in TeX
        ("x_{k+1}^{2}", "msubsup(mi:x,mrow(mi:k,mo:+,mn:1),mn:2)"),
        ("x^{2}_{k}", "msubsup(mi:x,mi:k,mn:2)"),
        ("1.04", "mn:1.04"),
        ("sat", "mrow(mi:s,mi:a,mi:t)"),  # plain letters are single identifiers
        (r"\operatorname{sat}", "mi:sat"),
        (r"\mathrm{m}", "mi:m"),
        (r"\varphi", "mi:φ"),
        (r"\Omega_F", "msub(mi:Ω,mi:F)"),
        (r"\sqrt{x}", "msqrt(mi:x)"),
        (r"\sqrt[3]{x}", "mroot(mi:x,mn:3)"),
        (r"\dot{W}", "mover(mi:W,mo:˙)"),
        (r"\ddot d", "mover(mi:d,mo:¨)"),
        (r"\hat{\nu}_{T}", "msub(mover(mi:ν,mo:^),mi:T)"),
        (r"\bar{x}", "mover(mi:x,mo:¯)"),
        (r"\tilde{x}", "mover(mi:x,mo:~)"),
        (r"a - b \le c", "mrow(mi:a,mo:−,mi:b,mo:≤,mi:c)"),
        (r"a \cdot b \times c", "mrow(mi:a,mo:⋅,mi:b,mo:×,mi:c)"),
        (r"x \in \{1\}", "mrow(mi:x,mo:∈,mo:{,mn:1,mo:})"),
        (r"a \to \infty", "mrow(mi:a,mo:→,mi:∞)"),
        (r"\left( x \right]", "mrow(mo:(,mi:x,mo:])"),
        (r"\left\{ x \right.", "mrow(mo:{,mi:x)"),
        (r"\left|{x}\right|", "mrow(mo:|,mi:x,mo:|)"),
        (r"\sin \theta", "mrow(mi:sin,mspace,mi:θ)"),
        (r"\cos{\left(\theta \right)}", "mrow(mi:cos,mrow(mo:(,mi:θ,mo:)))"),
        (r"\operatorname{atan2}(y, x)", "mrow(mi:atan2,mo:(,mi:y,mo:,,mi:x,mo:))"),
        (r"\text{ for all } x", "mrow(mtext:\u00a0for all\u00a0,mi:x)"),
        (r"a\,b\;c\quad d", "mrow(mi:a,mspace,mi:b,mspace,mi:c,mspace,mi:d)"),
        ("b^* < W", "mrow(msup(mi:b,mo:∗),mo:<,mi:W)"),
        ("{}^2", "msup(mrow,mn:2)"),
    ],
)
def test_each_construct_has_its_mathml_structure(latex, shape):
    assert _shape(_only(_tree(latex))) == shape


def test_spaces_have_their_tex_widths():
    widths = [e.get("width") for e in _tree(r"a\,b\:c\;d\ e\quad f\qquad g\!h").iter("mspace")]
    assert widths == ["0.1667em", "0.2222em", "0.2778em", "0.25em", "1em", "2em", "-0.1667em"]


def test_upright_letters_are_marked_normal():
    assert _only(_tree(r"\Omega")).get("mathvariant") == "normal"  # upright capital Greek
    assert _only(_tree(r"\mathrm{m}")).get("mathvariant") == "normal"
    assert _only(_tree(r"\omega")).get("mathvariant") is None  # italic, as in TeX


def test_fences_stretch_and_plain_parentheses_do_not():
    fenced = _tree(r"\left(\frac{a}{b}\right)").iter("mo")
    assert all(mo.get("stretchy") == "true" for mo in fenced)
    plain = [mo for mo in _tree(r"(\frac{a}{b})").iter("mo")]
    assert plain and all(mo.get("stretchy") == "false" for mo in plain)


def test_bars_and_slashes_have_no_space_around_them():
    for latex in ("|d - d_s| < 1", r"\|r\| = 1", r"\lvert x \rvert", "a/b"):
        ops = [mo for mo in _tree(latex).iter("mo") if mo.text in ("|", "‖", "/")]
        assert ops and all(mo.get("lspace") == mo.get("rspace") == "0" for mo in ops), latex


def test_display_formulas_are_blocks_with_limits_under():
    block = _tree(r"\sup_{x} f", display=True)
    assert block.get("display") == "block"
    assert _only(block)[0].tag == "munder"
    inline = _tree(r"\sup_{x} f")
    assert inline.get("display") is None and _only(inline)[0].tag == "msub"


def test_aligned_and_cases_are_tables():
    aligned = _only(_tree(r"\begin{aligned} a &= b \\ c &= d \end{aligned}"))
    assert aligned.tag == "mtable" and [len(row) for row in aligned] == [2, 2]
    assert "text-align:right" in aligned[0][0].get("style")
    assert aligned.get("displaystyle") == "true"  # as TeX sets aligned equations
    cases = _only(
        _tree(r"f = \begin{cases} 1 & \text{for}\: x > 0 \\0 & \text{otherwise} \end{cases}")
    )
    brace, table = cases[2]
    assert brace.text == "{" and table.tag == "mtable" and len(table) == 2
    assert table.get("displaystyle") is None
    matrix = _only(_tree(r"\left[\begin{matrix}a & b\\c & d\end{matrix}\right]"))
    assert [len(row) for row in matrix[1]] == [2, 2]


def test_text_content_is_escaped():
    text = to_mathml(r"a < b \text{ if x & y < z }")
    assert "&lt;" in text and "<b" not in text and "& y" not in text
    assert ET.fromstring(to_mathml(r"\text{x \{y\} \& z}")).find("mtext").text == "x {y} & z"


@pytest.mark.parametrize(
    ("latex", "reason"),
    [
        (r"\foo x", r"unknown command \\foo"),
        (r"\mathbf{x}", r"unknown command \\mathbf"),
        (r"\frac{a}{b", "unbalanced braces"),
        (r"a}", "unbalanced braces"),
        (r"\text{a", "unbalanced braces"),
        (r"\left( x", r"has no \\right"),
        (r"x \right)", r"'\\right' outside"),
        (r"\begin{aligned} a \end{cases}", r"ended by \\end\{cases\}"),
        (r"\begin{tabular} a \end{tabular}", "unknown environment 'tabular'"),
        ("x^2^3", "double superscript"),
        ("a & b", "'&' outside"),
        (r"a \\ b", r"'\\\\' outside"),
        ("50 %", "character '%'"),
        ("a \\", r"character '\\\\'"),
        (r"\frac{a}", "argument expected"),
        (r"\text{\alpha}", r"a backslash inside \\text"),
    ],
)
def test_outside_the_subset_is_a_clear_error(latex, reason):
    with pytest.raises(ValueError, match=reason) as error:
        to_mathml(latex)
    assert repr(latex) in str(error.value)  # the message names the formula


def test_tokens_keep_their_positions():
    tokens = tokenize(r"d_s + \text{a b}")
    assert [(t.kind, t.value, t.pos) for t in tokens][:4] == [
        ("letter", "d", 0), ("_", "_", 1), ("letter", "s", 2), ("op", "+", 4),
    ]  # fmt: skip
    assert tokens[-1].kind == "text" and tokens[-1].arg == "a b"


def _latex_fields(doc, key: str = "") -> list[str]:
    """The LaTeX strings of a proofs document: printed and derived expressions, each
    formula of a closed loop, and the corrected statement's formulas."""
    if isinstance(doc, dict):
        return [s for k, v in doc.items() for s in _latex_fields(v, k)]
    if isinstance(doc, list):
        return [s for v in doc for s in _latex_fields(v, key)]
    return [doc] if isinstance(doc, str) and key in _LATEX_KEYS else []


_LATEX_KEYS = {
    "printed", "derived", "latex", "candidate", "velocity_rule", "wdot", "wdot_worst_box",
    "wdot_worst_disc", "k_required", "distance_band", "level_min", "level_max", "conditions",
}  # fmt: skip


def test_every_formula_of_the_derivation_and_the_closed_loop_converts():
    formulas = _latex_fields(verify_derivation().to_dict())
    formulas += _latex_fields(closed_loop(default_config().controller).to_dict())
    assert len(formulas) > 100
    for latex in formulas:
        for display in (False, True):
            text = "".join(ET.fromstring(to_mathml(latex, display)).itertext())
            assert "\\" not in text, latex  # no raw LaTeX left


# --- the document -----------------------------------------------------------------------


class _Page(HTMLParser):
    """The start tags (in order, with attributes) and the text of an HTML page."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.text: list[str] = []

    def handle_starttag(self, tag, attrs) -> None:
        self.tags.append((tag, dict(attrs)))

    def handle_data(self, data) -> None:
        self.text.append(data)


def _page(page: str) -> _Page:
    parser = _Page()
    parser.feed(page)
    return parser


def _html(*blocks, verdict: str = "v") -> str:
    return render_html("t", "", [Section("s", "S", verdict, blocks=list(blocks))], Path("."))


def test_inline_formulas_are_mathml_in_html_and_latex_in_markdown():
    text = r"Where $\dot W < 0$ and $d_s$ = 2 m."
    page = _html(Paragraph(text))
    assert page.count("<math>") == 2 and "<math display" not in page
    assert "$" not in "".join(_page(page).text)
    md = render_markdown("t", "", [Section("s", "S", "v", blocks=[Paragraph(text)])])
    assert text in md


def test_python_powers_inside_a_formula_are_never_bold():
    page = _html(Paragraph("**A** $x**2 + y**3$ and **B**"))
    assert page.count("<strong>") == 2
    assert re.search(r"<strong>A</strong> <math>.*</math> and <strong>B</strong>", page)
    math = page[page.index("<math>") : page.index("</math>")]
    assert "strong" not in math and math.count("∗") == 4


def test_escaped_dollars_and_dollars_in_code_stay_dollars():
    page = _html(Paragraph(r"costs \$5 or \$6, `x = $a$` and " + literal("$b$")))
    assert "<math" not in page
    text = "".join(_page(page).text)
    assert "costs $5 or $6, x = $a$ and $b$" in text
    assert "<code>x = $a$</code>" in page


def test_a_formula_outside_the_subset_fails_the_rendering():
    with pytest.raises(ValueError, match=r"'\\\\Foo'"):
        _html(Paragraph(r"see $\Foo$"))


def test_math_blocks_and_formula_cells():
    cells = ((r"$d_s$", r"about $\frac{1}{2}$ m", r" $\sup_x f$ "),)
    blocks = [Math(r"W = \frac{\varphi^2}{2}"), Table(("a", "b", "c"), cells)]
    page = _html(*blocks)
    assert "<div class='math'><math display=\"block\"><mrow><mi>W</mi>" in page
    # a cell that is one formula is set in display style, one with text around it inline
    assert '<td><math displaystyle="true"><msub><mi>d</mi><mi>s</mi></msub></math></td>' in page
    assert "<td>about <math><mfrac>" in page
    assert '<td><math displaystyle="true"><mrow><munder><mi>sup</mi>' in page
    md = render_markdown("t", "", [Section("s", "S", "v", blocks=blocks)])
    assert "$$\nW = \\frac{\\varphi^2}{2}\n$$" in md and "| $d_s$ | about $" in md


def test_a_figures_alt_text_is_plain(tmp_path):
    (tmp_path / "f.png").write_bytes(b"\x89PNG")
    caption = r"The set $b^* < W$ is **here**, `code`"
    page = render_html("t", "", [Section("s", "S", "v", blocks=[Figure("f.png", caption)])],
                       tmp_path)  # fmt: skip
    img = next(attrs for tag, attrs in _page(page).tags if tag == "img")
    assert img["alt"] == "The set b^* < W is here, code"
    assert "<figcaption>The set <math>" in page


# --- the front and the appendix ---------------------------------------------------------

_SECTIONS = [
    Section("fis", "The fuzzy system", "listing", appendix=True),
    Section("regions", "Regions", "r", "fail"),
    Section("versions", "Software versions", "versions", appendix=True),
    Section("sim", "Simulation", "s", "pass"),
]
_FRONT = Front(
    "Not stable as claimed: $\\dot W < 0$ fails.",
    "fail",
    (
        KeyFinding("Sector fails on $12.5$ % of the domain.", "fail", "sampled", "sim"),
        KeyFinding("Region certified.", "pass", "certified", "regions"),
        KeyFinding("Listing.", "info", "derived", "versions"),
    ),
    ("Make $k(d, \\varphi) > 0$ everywhere.",),
)


def test_appendix_comes_after_the_sections_lettered():
    page = render_html("t", "", _SECTIONS, Path("."))
    ids = [a["id"] for tag, a in _page(page).tags if tag == "section"]
    assert ids == ["regions", "sim", "fis", "versions"]
    headings = re.findall(r"<h2>([^<]*)</h2>", page)
    assert headings == ["Contents", "1. Regions", "2. Simulation", "Appendix A. The fuzzy system",
                        "Appendix B. Software versions"]  # fmt: skip
    nav = page[page.index("<nav>") : page.index("</nav>")]
    assert re.findall(r"href='#(\w+)'", nav) == ids and "<ol type='A'>" in nav
    md = render_markdown("t", "", _SECTIONS)
    assert re.findall(r"^## (.*)$", md, flags=re.M) == headings
    contents = md[md.index("## Contents") : md.index('<a id="regions">')]
    assert re.findall(r"^(?:- )?(\S+) \[", contents, flags=re.M) == ["1.", "2.", "A.", "B."]
    assert "- A. [The fuzzy system](#fis)\n- B. [Software versions](#versions)" in contents


def test_the_front_comes_before_the_contents_with_its_links():
    page = render_html("t", "pre", _SECTIONS, Path("."), _FRONT)
    assert page.index("data-verdict='overall'") < page.index("<nav>") < page.index("id='regions'")
    assert page.index("</section>") < page.index("<p class='preamble'>pre</p>")
    front = page[page.index("id='verdict'") : page.index("<nav>")]
    assert re.findall(r"<a href='#(\w+)'>([^<]*)</a>", front) == [
        ("sim", "section 2"), ("regions", "section 1"), ("versions", "appendix B"),
    ]  # fmt: skip
    assert front.count("<span class='badge'>") == 4 and front.count("<math>") == 3
    assert "<strong>sampled</strong> (a grid: evidence, not proof)" in front
    assert "What a designer should change" in front
    md = render_markdown("t", "pre", _SECTIONS, _FRONT)
    assert md.index("**[FAIL] Overall verdict.**") < md.index("## Contents")
    assert "(**certified** (interval branch and bound: a proof); [section 1](#regions))" in md
    assert md.index("[appendix B](#versions)") < md.index("pre") < md.index("## Contents")


def test_a_finding_linking_to_no_section_is_an_error():
    front = Front("v", "fail", (KeyFinding("x", "fail", "sampled", "nowhere"),))
    for render in (
        lambda: render_html("t", "", _SECTIONS, Path("."), front),
        lambda: render_markdown("t", "", _SECTIONS, front),
    ):
        with pytest.raises(ValueError, match="nowhere"):
            render()


def test_a_figure_links_its_vector_copy_only_where_one_was_written(tmp_path):
    from fuzzytrack.reports.stability.assembly.document import Figure, link_vectors

    png = b"\x89PNG\r\n\x1a\n"
    (tmp_path / "a.png").write_bytes(png)
    (tmp_path / "a.svg").write_text("<svg/>")
    (tmp_path / "b.png").write_bytes(png)
    sections = [Section("s", "S", "v", blocks=[Figure("a.png", "A."), Figure("b.png", "B.")])]
    linked = link_vectors(sections, tmp_path)
    assert [f.vector for f in linked[0].blocks] == ["a.svg", None]
    md = render_markdown("t", "", linked)
    assert "*A.* [SVG](figures/a.svg)" in md and "figures/b.svg" not in md
    page = render_html("t", "", linked, tmp_path)
    assert "href='figures/a.svg'" in page and "figures/b.svg" not in page


def test_big_delimiters_have_a_fixed_size_and_need_a_delimiter():
    mo = ET.fromstring(to_mathml(r"\dot{\varphi}\big|_{d = d_s}")).find(".//msub/mo")
    assert mo is not None and mo.text == "|"
    assert mo.get("minsize") == mo.get("maxsize") == "1.2em"
    assert ET.fromstring(to_mathml(r"\Bigl( x \Bigr)")).find(".//mo").get("maxsize") == "1.8em"
    with pytest.raises(ValueError, match="delimiter expected after \\\\big"):
        to_mathml(r"\big x")
