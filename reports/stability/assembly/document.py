"""A small document model rendered to Markdown and to self-contained HTML.

A report is a list of :class:`Section` objects, each a title, a one-paragraph
verdict and a list of blocks (:class:`Paragraph`, :class:`Table`,
:class:`Figure`, :class:`Code`, :class:`Math`).  The same blocks render to
Markdown (figures linked from ``figures/``) and to HTML (figures embedded as
base64 data, so the file opens offline).

Inline text (paragraphs, table cells, captions, verdicts) is Markdown:
``**bold**``, ```code```, ``$...$`` inline mathematics (LaTeX) and backslash
escapes.  Text a user chose (a system,
variable or term name, a file name) enters it through :func:`literal`, so that
both renderings show it as written: Markdown readers do not turn it into
emphasis, links, math or HTML, and the HTML renderer escapes it.
"""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass, field
from pathlib import Path


@dataclass(frozen=True)
class Paragraph:
    """Inline text: ``**bold**``, ``code`` spans and backslash escapes as in Markdown."""

    text: str


@dataclass(frozen=True)
class Table:
    """A table with a header row; cells are strings."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str = ""


@dataclass(frozen=True)
class Figure:
    """A PNG under the report's ``figures/`` folder, with a caption."""

    filename: str
    caption: str


@dataclass(frozen=True)
class Code:
    """Preformatted text (for example a ``.fis`` file)."""

    text: str


@dataclass(frozen=True)
class Math:
    """A displayed LaTeX formula."""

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
    verdict : str
        One paragraph, generated from computed results.
    status : {"pass", "fail", "mixed", "info", "undecided"}
        Shown as a badge beside the verdict (``"undecided"``: the analysis could not
        decide, e.g. a section not computed because the system does not allow it).
    blocks : list of Block
    """

    key: str
    title: str
    verdict: str
    status: str = "info"
    blocks: list[Block] = field(default_factory=list)
    #: An appendix (reference material: listings, versions) comes after the sections.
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
        return f"![{block.caption}](figures/{block.filename})\n\n*{block.caption}*"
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


def _md_front(front: Front) -> list[str]:
    parts = ["## Verdict", f"**[{_BADGE[front.status]}]** {front.verdict}"]
    parts += (
        [
            "\n".join(
                f"{i}. **[{_BADGE[f.status]}]** {f.text} ({f.tier}; [evidence](#{f.section}))"
                for i, f in enumerate(front.findings, 1)
            )
        ]
        if front.findings
        else []
    )
    if front.changes:
        parts.append(
            "What a designer should change:\n\n" + "\n".join(f"- {c}" for c in front.changes)
        )
    return parts


def render_markdown(
    title: str, preamble: str, sections: list[Section], front: Front | None = None
) -> str:
    """The report as Markdown text: the overall verdict (``front``), the contents, the
    sections."""
    parts = [f"# {title}"] + (_md_front(front) if front is not None else [])
    parts += [preamble, "## Contents"]
    parts.append("\n".join(f"{i}. [{s.title}](#{s.key})" for i, s in enumerate(sections, 1)))
    for i, s in enumerate(sections, 1):
        parts.append(f'<a id="{s.key}"></a>\n\n## {i}. {s.title}')
        parts.append(f"**Verdict [{_BADGE[s.status]}].** {s.verdict}")
        parts += [_md_block(b) for b in s.blocks]
    return "\n\n".join(parts) + "\n"


# --- HTML -------------------------------------------------------------------------------

_CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; max-width: 70em;
       margin: 2em auto; padding: 0 1.5em; color: #1a1a1a; line-height: 1.5; }
h1 { border-bottom: 2px solid #333; padding-bottom: .3em; }
h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2.2em; }
.verdict { padding: .8em 1em; border-left: 6px solid #888; background: #f6f6f6; margin: 1em 0; }
.verdict.pass { border-color: #2e7d32; background: #eef7ee; }
.verdict.fail { border-color: #c62828; background: #fbeeee; }
.verdict.mixed { border-color: #ef6c00; background: #fdf3e8; }
.verdict.undecided { border-color: #6a1b9a; background: #f5eef8; }
.badge { font-weight: bold; font-size: .85em; padding: .1em .5em; border-radius: .3em;
         color: white; background: #888; margin-right: .5em; }
.pass .badge { background: #2e7d32; } .fail .badge { background: #c62828; }
.mixed .badge { background: #ef6c00; } .undecided .badge { background: #6a1b9a; }
table { border-collapse: collapse; margin: 1em 0; font-size: .92em; }
th, td { border: 1px solid #ccc; padding: .3em .6em; text-align: left; vertical-align: top; }
th { background: #eee; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption, .caption { font-style: italic; color: #444; font-size: .92em; }
pre { background: #f4f4f4; padding: .8em; overflow-x: auto; font-size: .85em; }
code { background: #f4f4f4; padding: 0 .2em; }
.math { font-family: "Latin Modern Math", "STIX Two Math", serif; overflow-x: auto;
        background: #fafafa; padding: .4em .8em; }
nav ol { columns: 2; }
"""


#: Inline markup: a backslash escape, a ```code``` span, a ``**`` bold delimiter.
_INLINE = re.compile(r"\\([!-/:-@\[-`{-~])|`([^`]*)`|\*\*")


def _inline(text: str, markup: bool = True) -> str:
    """Inline text as escaped HTML: ``**bold**``, ```code``` and backslash escapes.

    With ``markup=False`` the same text without tags (for an attribute such as ``alt``).
    """
    out, bold, start = [], False, 0
    for match in _INLINE.finditer(text):
        out.append(html.escape(text[start : match.start()]))
        start = match.end()
        escaped, code = match.group(1), match.group(2)
        if escaped is not None:
            out.append(html.escape(escaped))
        elif code is not None:
            out.append(f"<code>{html.escape(code)}</code>" if markup else html.escape(code))
        elif markup:
            out.append("</strong>" if bold else "<strong>")
            bold = not bold
    out.append(html.escape(text[start:]))
    if bold:
        out.append("</strong>")
    return "".join(out)


def _html_block(block: Block, figures: Path) -> str:
    if isinstance(block, Paragraph):
        return f"<p>{_inline(block.text)}</p>"
    if isinstance(block, Table):
        head = "".join(f"<th>{_inline(h)}</th>" for h in block.header)
        body = "".join(
            "<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in row) + "</tr>" for row in block.rows
        )
        caption = f"<caption class='caption'>{_inline(block.caption)}</caption>"
        return f"<table>{caption if block.caption else ''}<tr>{head}</tr>{body}</table>"
    if isinstance(block, Figure):
        data = base64.b64encode((figures / block.filename).read_bytes()).decode("ascii")
        alt = _inline(block.caption, markup=False)
        return (
            f'<figure><img alt="{alt}" src="data:image/png;base64,{data}">'
            f"<figcaption>{_inline(block.caption)}</figcaption></figure>"
        )
    if isinstance(block, Code):
        return f"<pre>{html.escape(block.text.rstrip())}</pre>"
    if isinstance(block, Math):
        return f"<div class='math'>{html.escape(block.latex)}</div>"
    raise TypeError(f"unknown block {block!r}")


def _html_front(front: Front) -> str:
    findings = "".join(
        f"<li class='{f.status}'><span class='badge'>{_BADGE[f.status]}</span>{_inline(f.text)}"
        f" ({html.escape(f.tier)}; <a href='#{f.section}'>evidence</a>)</li>"
        for f in front.findings
    )
    changes = "".join(f"<li>{_inline(c)}</li>" for c in front.changes)
    return (
        f"<section id='verdict'><div class='verdict {front.status}' data-verdict='overall'>"
        f"<span class='badge'>{_BADGE[front.status]}</span>{_inline(front.verdict)}</div>"
        + (f"<ol class='findings'>{findings}</ol>" if findings else "")
        + (f"<p>What a designer should change:</p><ul>{changes}</ul>" if changes else "")
        + "</section>"
    )


def render_html(
    title: str,
    preamble: str,
    sections: list[Section],
    figures: Path,
    front: Front | None = None,
) -> str:
    """The report as one self-contained HTML page (figures embedded): the overall
    verdict (``front``), the contents, the sections."""
    nav = "".join(f"<li><a href='#{s.key}'>{html.escape(s.title)}</a></li>" for s in sections)
    body = []
    for i, s in enumerate(sections, 1):
        blocks = "\n".join(_html_block(b, figures) for b in s.blocks)
        body.append(
            f"<section id='{s.key}'><h2>{i}. {html.escape(s.title)}</h2>"
            f"<div class='verdict {s.status}' data-verdict='{s.key}'>"
            f"<span class='badge'>{_BADGE[s.status]}</span>{_inline(s.verdict)}</div>"
            f"{blocks}</section>"
        )
    return (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>"
        f"<h1>{html.escape(title)}</h1>{'' if front is None else _html_front(front)}"
        f"<p>{_inline(preamble)}</p>"
        f"<nav><h2>Contents</h2><ol>{nav}</ol></nav>{''.join(body)}</body></html>\n"
    )
