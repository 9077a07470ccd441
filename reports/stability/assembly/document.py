"""A small document model rendered to Markdown and to self-contained HTML.

A report is a list of :class:`Section` objects, each a title, a one-paragraph
verdict and a list of blocks (:class:`Paragraph`, :class:`Table`,
:class:`Figure`, :class:`Code`, :class:`Math`), and optionally a :class:`Front`:
the overall verdict, shown first.  The same blocks render to Markdown (figures
linked from ``figures/``) and to HTML (figures embedded as base64 data, formulas as
MathML, so the file opens offline with no script).  Appendix sections
(``appendix=True``) come after the others, lettered A, B, ...

Inline text (paragraphs, table cells, captions, verdicts) is Markdown:
``**bold**``, ```code```, ``$...$`` inline mathematics (LaTeX, the subset of
:mod:`~fuzzytrack.reports.stability.assembly.mathml`) and backslash escapes.  In HTML
a formula is read before bold, so ``**`` inside ``$...$`` is never emphasis; an
escaped ``\\$`` and a ``$`` inside a code span stay dollars.  Text a user chose (a
system, variable or term name, a file name) enters it through :func:`literal`, so that
both renderings show it as written: Markdown readers do not turn it into
emphasis, links, math or HTML, and the HTML renderer escapes it.
"""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

from fuzzytrack.reports.stability.assembly.mathml import to_mathml
from fuzzytrack.reports.stability.assembly.tiers import tier_text

__all__ = [
    "Code",
    "Figure",
    "Front",
    "KeyFinding",
    "Math",
    "Paragraph",
    "Section",
    "Table",
    "link_vectors",
    "literal",
    "render_html",
    "render_markdown",
]


@dataclass(frozen=True)
class Paragraph:
    """A paragraph of inline text.

    Attributes
    ----------
    text : str
        Inline text: ``**bold**``, ```code``` spans, ``$...$`` formulas and backslash
        escapes, as in Markdown.
    """

    text: str


@dataclass(frozen=True)
class Table:
    """A table with a header row.

    Attributes
    ----------
    header : tuple of str
        Inline text of each column's head.
    rows : tuple of tuple of str
        Inline text of each cell (a formula cell is ``$...$``), one tuple per row.
    caption : str
        Inline text under the table (none when empty).
    """

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str = ""


@dataclass(frozen=True)
class Figure:
    """A PNG under the report's ``figures/`` folder, with a caption.

    Attributes
    ----------
    filename : str
        The PNG's name inside ``figures/``.
    caption : str
        Inline text: what to see in the figure (its plain text is the image's ``alt``).
    vector : str or None
        The name of its vector copy (SVG) inside ``figures/``, linked beside the caption;
        set by :func:`link_vectors`.
    """

    filename: str
    caption: str
    vector: str | None = None


@dataclass(frozen=True)
class Code:
    """Preformatted text (for example a ``.fis`` file).

    Attributes
    ----------
    text : str
        Shown as written, in a fixed-width font.
    """

    text: str


@dataclass(frozen=True)
class Math:
    """A displayed formula.

    Attributes
    ----------
    latex : str
        LaTeX in the subset of :mod:`~fuzzytrack.reports.stability.assembly.mathml`,
        without ``$`` delimiters; MathML (``display="block"``) in HTML, ``$$...$$`` in
        Markdown.
    """

    latex: str


Block = Paragraph | Table | Figure | Code | Math


@dataclass(frozen=True)
class Section:
    """One report section: its verdict comes first, the evidence after.

    Attributes
    ----------
    key : str
        Identifier used for the HTML anchor and in ``report.json``.
    title : str
        Its heading, plain text.
    verdict : str
        One paragraph, generated from computed results.
    status : {"pass", "fail", "mixed", "info", "undecided"}
        Shown as a badge beside the verdict (``"undecided"``: the analysis could not
        decide, e.g. a section not computed because the system does not allow it).
    blocks : list of Block
        The evidence, in order.
    appendix : bool
        Reference material (listings, versions): rendered after the other sections,
        lettered A, B, ... instead of numbered.
    """

    key: str
    title: str
    verdict: str
    status: str = "info"
    blocks: list[Block] = field(default_factory=list)
    appendix: bool = False


@dataclass(frozen=True)
class KeyFinding:
    """One finding that carries the overall verdict, shown before the contents.

    Attributes
    ----------
    text : str
        Inline text: one sentence with its number(s) and units.
    status : {"pass", "fail", "mixed", "info", "undecided"}
        Its badge.
    tier : str
        How it was established: ``"derived"`` (symbolic), ``"certified"``,
        ``"optimised"``, ``"sampled"``, ``"simulated"``, ``"linearised"``.
    section : str
        The key of the section that holds the evidence (the link's target).
    """

    text: str
    status: str
    tier: str
    section: str


@dataclass(frozen=True)
class Front:
    """The overall verdict, first in the report, before the contents.

    Attributes
    ----------
    verdict : str
        Inline text: is the controller stable as claimed, where, with which guarantee.
    status : {"pass", "fail", "mixed", "info", "undecided"}
        Its badge.
    findings : tuple of KeyFinding
        The five or six findings that carry the verdict.
    changes : tuple of str
        Inline text: what a designer should change.
    """

    verdict: str
    status: str
    findings: tuple[KeyFinding, ...] = ()
    changes: tuple[str, ...] = ()


# --- user text ------------------------------------------------------------------------

#: Characters Markdown (with tables, strikethrough and math) may act on inline.
_MARKDOWN_SPECIAL = re.compile(r"([\\`*_\[\]<>!|$~&#])")


def literal(text: str) -> str:
    """User text as inline document text that renders as written.

    Backslash-escapes every character a Markdown reader could act on inline
    (emphasis ``*`` ``_``, code spans (backticks), links and images ``[`` ``]`` ``!``, HTML
    ``<`` ``>`` ``&``, tables ``|``, math ``$``, strikethrough ``~``, headings
    ``#``, and the backslash itself).  The HTML renderer reads the escapes back.

    Parameters
    ----------
    text : str
        For example a ``.fis`` name or a file path.

    Returns
    -------
    str
        Text to put in a :class:`Paragraph`, a :class:`Table` cell, a caption or a
        verdict, alone or inside a longer sentence (not inside a ```code``` span).
    """
    return _MARKDOWN_SPECIAL.sub(r"\\\1", text)


# --- numbering ---------------------------------------------------------------------------


def _numbered(sections: list[Section]) -> list[tuple[str, Section]]:
    """The sections in reading order with their labels: the body numbered ``1``, ``2``,
    ..., then the appendix lettered ``A``, ``B``, ..."""
    body = [s for s in sections if not s.appendix]
    appendix = [s for s in sections if s.appendix]
    return [(str(i), s) for i, s in enumerate(body, 1)] + [
        (chr(ord("A") + i), s) for i, s in enumerate(appendix)
    ]


def _heading(label: str, section: Section) -> str:
    """A section's heading text: ``3. Title`` or ``Appendix A. Title``."""
    return f"{'Appendix ' if section.appendix else ''}{label}. {section.title}"


def _finding_targets(front: Front, numbered: list[tuple[str, Section]]) -> list[str]:
    """The link text (``section 3``, ``appendix A``) of each key finding."""
    labels = {s.key: f"{'appendix' if s.appendix else 'section'} {label}" for label, s in numbered}
    missing = [f.section for f in front.findings if f.section not in labels]
    if missing:
        raise ValueError(
            f"key findings link to sections not in the report: {', '.join(missing)} "
            f"(the report's sections: {', '.join(labels)})"
        )
    return [labels[f.section] for f in front.findings]


def link_vectors(sections: list[Section], figures: Path) -> list[Section]:
    """``sections`` with each figure linked to its vector copy where one was written.

    Parameters
    ----------
    sections : list of Section
    figures : Path
        The report's ``figures/`` folder: ``name.svg`` beside ``name.png`` is the copy.

    Returns
    -------
    list of Section
        The same sections; a :class:`Figure` whose SVG exists has its ``vector`` set.
    """

    def linked(block: Block) -> Block:
        if not isinstance(block, Figure):
            return block
        svg = Path(block.filename).with_suffix(".svg").name
        return replace(block, vector=svg) if (figures / svg).is_file() else block

    return [replace(s, blocks=[linked(b) for b in s.blocks]) for s in sections]


# --- Markdown ---------------------------------------------------------------------------

#: A ``|`` not already escaped (preceded by an even number of backslashes).
_BARE_PIPE = re.compile(r"(?<!\\)((?:\\\\)*)\|")


def _md_cell(text: str) -> str:
    return _BARE_PIPE.sub(r"\1\\|", text).replace("\n", " ")


def _md_fence(text: str) -> str:
    """A code fence longer than every run of backticks in ``text``."""
    longest = max((len(run) for run in re.findall("`+", text)), default=0)
    return "`" * max(3, longest + 1)


def _md_block(block: Block) -> str:
    if isinstance(block, Paragraph):
        return block.text
    if isinstance(block, Table):
        lines = [
            "| " + " | ".join(_md_cell(h) for h in block.header) + " |",
            "|" + "|".join("---" for _ in block.header) + "|",
        ]
        lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in block.rows]
        text = "\n".join(lines)
        return f"{text}\n\n*{block.caption}*" if block.caption else text
    if isinstance(block, Figure):
        link = f" [SVG](figures/{block.vector})" if block.vector else ""
        return f"![{block.caption}](figures/{block.filename})\n\n*{block.caption}*{link}"
    if isinstance(block, Code):
        fence = _md_fence(block.text)
        return f"{fence}\n{block.text.rstrip()}\n{fence}"
    if isinstance(block, Math):
        return f"$$\n{block.latex}\n$$"
    raise TypeError(f"unknown block {block!r}")


_BADGE = {
    "pass": "PASS",
    "fail": "FAIL",
    "mixed": "MIXED",
    "info": "INFO",
    "undecided": "UNDECIDED",
}


def _md_front(front: Front, numbered: list[tuple[str, Section]]) -> list[str]:
    """The overall verdict, the key findings and the changes, as Markdown blocks."""
    parts = ["## Verdict", f"**[{_BADGE[front.status]}] Overall verdict.** {front.verdict}"]
    if front.findings:
        targets = _finding_targets(front, numbered)
        parts.append(
            "\n".join(
                f"{i}. **[{_BADGE[f.status]}]** {f.text} ({tier_text(f.tier)}; "
                f"[{target}](#{f.section}))"
                for i, (f, target) in enumerate(zip(front.findings, targets, strict=True), 1)
            )
        )
    if front.changes:
        parts += ["**What a designer should change:**", "\n".join(f"- {c}" for c in front.changes)]
    return parts


def _md_contents(numbered: list[tuple[str, Section]]) -> list[str]:
    """The contents: the numbered sections, then the appendix."""
    body = [f"{label}. [{s.title}](#{s.key})" for label, s in numbered if not s.appendix]
    appendix = [f"- {label}. [{s.title}](#{s.key})" for label, s in numbered if s.appendix]
    return ["## Contents", "\n".join(body)] + (
        ["Appendix:", "\n".join(appendix)] if appendix else []
    )


def render_markdown(
    title: str, preamble: str, sections: list[Section], front: Front | None = None
) -> str:
    """The report as Markdown text.

    In reading order: the title, the overall verdict (``front``), the preamble, the
    contents, the sections, the appendix.  Formulas stay ``$...$`` (``$$...$$`` for a
    :class:`Math` block).

    Parameters
    ----------
    title : str
        Plain text.
    preamble : str
        Inline text: what was analysed, how.
    sections : list of Section
        In order; appendix sections are moved after the others.
    front : Front, optional
        The overall verdict; each key finding links to a section of ``sections``.

    Returns
    -------
    str
        The document, ending with a newline.

    Raises
    ------
    ValueError
        When a key finding names a section not in ``sections``.
    """
    numbered = _numbered(sections)
    parts = [f"# {title}"] + ([] if front is None else _md_front(front, numbered))
    parts += [preamble, *_md_contents(numbered)]
    for label, s in numbered:
        parts.append(f'<a id="{s.key}"></a>\n\n## {_heading(label, s)}')
        parts.append(f"**Verdict [{_BADGE[s.status]}].** {s.verdict}")
        parts += [_md_block(b) for b in s.blocks]
    return "\n\n".join(parts) + "\n"


# --- HTML -------------------------------------------------------------------------------

_CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; max-width: 70em;
       margin: 1.2em auto; padding: 0 1.5em; color: #1a1a1a; line-height: 1.5; }
h1 { border-bottom: 2px solid #333; padding-bottom: .2em; margin: 0 0 .5em; font-size: 1.8em; }
h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2.2em; }
.verdict { padding: .8em 1em; border-left: 6px solid #888; background: #f6f6f6; margin: 1em 0; }
.verdict.pass { border-color: #2e7d32; background: #eef7ee; }
.verdict.fail { border-color: #c62828; background: #fbeeee; }
.verdict.mixed { border-color: #ef6c00; background: #fdf3e8; }
.verdict.undecided { border-color: #6a1b9a; background: #f5eef8; }
.badge { display: inline-block; font-weight: bold; font-size: .85em; padding: .1em .5em;
         border-radius: .3em; color: white; background: #888; margin-right: .5em;
         line-height: 1.3; }
.pass > .badge { background: #2e7d32; } .fail > .badge { background: #c62828; }
.mixed > .badge { background: #ef6c00; } .undecided > .badge { background: #6a1b9a; }
.front { margin: 0 0 1em; }
.front .overall { font-size: 1.12em; border-left-width: 10px; padding: .7em 1em;
                  margin: .4em 0 .6em; }
.front .overall > .badge { font-size: 1em; padding: .15em .7em; }
.front h3 { font-size: 1.02em; margin: .6em 0 .2em; }
.findings { margin: .2em 0; padding-left: 2em; }
.findings li { margin: .15em 0; padding-left: .2em; }
.findings li > .badge { font-size: .72em; min-width: 5.2em; text-align: center;
                        margin-right: .4em; vertical-align: .1em; }
.findings .where { color: #555; font-size: .9em; white-space: nowrap; }
.changes { margin: .2em 0; }
.preamble { color: #444; font-size: .9em; margin: .6em 0; }
.table { overflow-x: auto; margin: 1em 0; }
table { border-collapse: collapse; font-size: .92em; }
th, td { border: 1px solid #ccc; padding: .3em .6em; text-align: left; vertical-align: top; }
th { background: #eee; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption, .caption { font-style: italic; color: #444; font-size: .92em; }
pre { background: #f4f4f4; padding: .8em; overflow-x: auto; font-size: .85em; }
code { background: #f4f4f4; padding: 0 .2em; }
math { font-family: "Latin Modern Math", "STIX Two Math", "DejaVu Math TeX Gyre",
       "Cambria Math", math; font-size: 1em; }
.math { margin: .8em 0; padding: .3em 0; overflow-x: auto; overflow-y: hidden;
        text-align: center; }
nav ol { columns: 2; margin: .3em 0; }
nav p { margin: .6em 0 0; font-weight: bold; }
@page { size: A4; margin: 15mm 12mm; }
@media print {
  body { max-width: none; margin: 0; padding: 0; font-size: 10pt; }
  h2, h3 { break-after: avoid; }
  figure, table, .math, .verdict, .findings li { break-inside: avoid; }
  figure img { max-width: 100%; max-height: 22cm; }
  pre { white-space: pre-wrap; overflow: visible; }
  .math, .table { overflow: visible; }
  a { color: inherit; text-decoration: none; }
  .verdict, .badge, th { print-color-adjust: exact; -webkit-print-color-adjust: exact; }
}
"""


#: Inline markup, in the order it is read: a backslash escape, a ```code``` span, a
#: ``$...$`` formula (so ``**`` inside it is not bold), a ``**`` bold delimiter.
_INLINE = re.compile(r"\\([!-/:-@\[-`{-~])|`([^`]*)`|\$((?:\\.|[^\\$])+)\$|\*\*", re.S)


def _inline(text: str, markup: bool = True) -> str:
    """Inline text as escaped HTML: ``**bold**``, ```code```, ``$...$`` formulas (MathML)
    and backslash escapes.

    With ``markup=False`` the same text without tags (for an attribute such as ``alt``):
    a formula as its LaTeX source.
    """
    out, bold, start = [], False, 0
    for match in _INLINE.finditer(text):
        out.append(html.escape(text[start : match.start()]))
        start = match.end()
        escaped, code, formula = match.group(1), match.group(2), match.group(3)
        if escaped is not None:
            out.append(html.escape(escaped))
        elif code is not None:
            out.append(f"<code>{html.escape(code)}</code>" if markup else html.escape(code))
        elif formula is not None:
            out.append(to_mathml(formula) if markup else html.escape(formula))
        elif markup:
            out.append("</strong>" if bold else "<strong>")
            bold = not bold
    out.append(html.escape(text[start:]))
    if bold:
        out.append("</strong>")
    return "".join(out)


#: A table cell that is one formula and nothing else.
_FORMULA_CELL = re.compile(r"\s*\$((?:\\.|[^\\$])+)\$\s*", re.S)


def _html_cell(text: str) -> str:
    """A table cell's inline text as HTML; a cell that is one formula is set in display
    style (full-size fractions)."""
    formula = _FORMULA_CELL.fullmatch(text)
    return to_mathml(formula.group(1), displaystyle=True) if formula else _inline(text)


def _html_block(block: Block, figures: Path) -> str:
    if isinstance(block, Paragraph):
        return f"<p>{_inline(block.text)}</p>"
    if isinstance(block, Table):
        head = "".join(f"<th>{_inline(h)}</th>" for h in block.header)
        body = "".join(
            "<tr>" + "".join(f"<td>{_html_cell(c)}</td>" for c in row) + "</tr>"
            for row in block.rows
        )
        caption = f"<caption class='caption'>{_inline(block.caption)}</caption>"
        return (
            f"<div class='table'><table>{caption if block.caption else ''}<tr>{head}</tr>"
            f"{body}</table></div>"
        )
    if isinstance(block, Figure):
        data = base64.b64encode((figures / block.filename).read_bytes()).decode("ascii")
        alt = _inline(block.caption, markup=False)
        link = (
            f" <a class='vector' href='figures/{html.escape(block.vector)}'>SVG</a>"
            if block.vector
            else ""
        )
        return (
            f'<figure><img alt="{alt}" src="data:image/png;base64,{data}">'
            f"<figcaption>{_inline(block.caption)}{link}</figcaption></figure>"
        )
    if isinstance(block, Code):
        return f"<pre>{html.escape(block.text.rstrip())}</pre>"
    if isinstance(block, Math):
        return f"<div class='math'>{to_mathml(block.latex, display=True)}</div>"
    raise TypeError(f"unknown block {block!r}")


def _html_front(front: Front, numbered: list[tuple[str, Section]]) -> str:
    """The overall verdict box, the key findings and the changes."""
    targets = _finding_targets(front, numbered)
    findings = "".join(
        f"<li class='{f.status}'><span class='badge'>{_BADGE[f.status]}</span>{_inline(f.text)}"
        f" <span class='where'>({_inline(tier_text(f.tier))}; "
        f"<a href='#{f.section}'>{target}</a>)</span></li>"
        for f, target in zip(front.findings, targets, strict=True)
    )
    changes = "".join(f"<li>{_inline(c)}</li>" for c in front.changes)
    return (
        f"<section id='verdict' class='front'>"
        f"<div class='verdict overall {front.status}' data-verdict='overall'>"
        f"<span class='badge'>{_BADGE[front.status]}</span><strong>Overall verdict.</strong> "
        f"{_inline(front.verdict)}</div>"
        + (f"<h3>Key findings</h3><ol class='findings'>{findings}</ol>" if findings else "")
        + (
            f"<h3>What a designer should change</h3><ul class='changes'>{changes}</ul>"
            if changes
            else ""
        )
        + "</section>"
    )


def _html_contents(numbered: list[tuple[str, Section]]) -> str:
    """The contents: the numbered sections, then the lettered appendix."""

    def items(appendix: bool) -> str:
        return "".join(
            f"<li><a href='#{s.key}'>{html.escape(s.title)}</a></li>"
            for _, s in numbered
            if s.appendix == appendix
        )

    appendix = items(True)
    return (
        f"<nav><h2>Contents</h2><ol>{items(False)}</ol>"
        + (f"<p>Appendix</p><ol type='A'>{appendix}</ol>" if appendix else "")
        + "</nav>"
    )


def render_html(
    title: str,
    preamble: str,
    sections: list[Section],
    figures: Path,
    front: Front | None = None,
) -> str:
    """The report as one self-contained HTML page: figures embedded, formulas MathML.

    In reading order: the title, the overall verdict (``front``), the preamble, the
    contents, the sections, the appendix.

    Parameters
    ----------
    title : str
        Plain text.
    preamble : str
        Inline text: what was analysed, how.
    sections : list of Section
        In order; appendix sections are moved after the others.
    figures : pathlib.Path
        The folder holding the figures' PNGs.
    front : Front, optional
        The overall verdict; each key finding links to a section of ``sections``.

    Returns
    -------
    str
        The page, ending with a newline.

    Raises
    ------
    ValueError
        When a formula is outside the LaTeX subset (naming it), or a key finding names a
        section not in ``sections``.
    """
    numbered = _numbered(sections)
    body = []
    for label, s in numbered:
        blocks = "\n".join(_html_block(b, figures) for b in s.blocks)
        body.append(
            f"<section id='{s.key}'><h2>{html.escape(_heading(label, s))}</h2>"
            f"<div class='verdict {s.status}' data-verdict='{s.key}'>"
            f"<span class='badge'>{_BADGE[s.status]}</span>{_inline(s.verdict)}</div>"
            f"{blocks}</section>"
        )
    return (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>"
        f"<h1>{html.escape(title)}</h1>{'' if front is None else _html_front(front, numbered)}"
        f"<p class='preamble'>{_inline(preamble)}</p>"
        f"{_html_contents(numbered)}{''.join(body)}</body></html>\n"
    )
