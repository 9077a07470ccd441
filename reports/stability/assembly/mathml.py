"""A LaTeX subset converted to presentation MathML, for the report's HTML.

Chromium renders MathML natively, so a formula typeset this way needs no script,
font download or network: the report stays one offline file (stretched fences and
accents need a font with OpenType MATH tables, such as Latin Modern Math, STIX Two
Math, DejaVu Math TeX Gyre or Cambria Math; the report's style sheet names them).
The subset:

- letters (each one identifier, as in TeX: ``sat`` is three; a multi-letter name is
  ``\\operatorname{sat}``), digits (``1.04`` one number), operators
  ``+ - = < > / ( ) [ ] | , . ' ! * : ; ?``;
- scripts ``^{}`` and ``_{}`` (or one character), Greek letters (``\\alpha`` ...
  ``\\Omega``, upper case upright), ``\\frac{}{}``, ``\\sqrt{}``, ``\\sqrt[]{}``,
  accents ``\\dot \\ddot \\hat \\bar \\tilde \\vec \\overline``, fences
  ``\\left X ... \\right Y``;
- ``\\operatorname{}``, ``\\mathrm{}``, ``\\text{}``, named functions (``\\sin``,
  ``\\max``, ``\\sup``, ...), relations and symbols (``\\le``, ``\\in``, ``\\to``,
  ``\\infty``, ...), spaces ``\\, \\: \\; \\  \\quad \\qquad \\!``;
- what sympy's ``latex()`` prints for the derivation's expressions: the ``aligned``,
  ``matrix`` (``pmatrix`` ...) and ``cases`` environments, ``\\pmod{}``,
  ``\\xrightarrow{}``.

Anything outside it (an unknown command, an unbalanced brace) raises a
:class:`ValueError` naming the formula: it is a programming error of the report,
which tests must catch.

The converter is a tokenizer (:func:`tokenize`) and a recursive-descent parser
whose functions take the token list and a position and return the MathML of what
they read with the next position.
"""

from __future__ import annotations

import html
import re
from typing import NamedTuple

__all__ = ["Token", "to_mathml", "tokenize"]


class Token(NamedTuple):
    """One token of a formula.

    Attributes
    ----------
    kind : str
        ``"cmd"`` (``value`` is the name without the backslash), ``"text"``
        (a ``\\text``-like command: ``value`` is the command, ``arg`` its raw
        argument), ``"digit"``, ``"letter"``, ``"op"`` (an operator character),
        ``"char"`` (a non-ASCII character), or the character itself for
        ``{ } ^ _ & ~``.
    value : str
    pos : int
        Offset of the token in the formula (characters).
    arg : str
        The raw argument of a ``"text"`` token, else ``""``.
    """

    kind: str
    value: str
    pos: int
    arg: str = ""


# --- vocabulary -------------------------------------------------------------------------

_GREEK_LOWER = {
    "alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "epsilon": "ϵ",
    "varepsilon": "ε", "zeta": "ζ", "eta": "η", "theta": "θ", "vartheta": "ϑ",
    "iota": "ι", "kappa": "κ", "lambda": "λ", "mu": "μ", "nu": "ν", "xi": "ξ",
    "pi": "π", "rho": "ρ", "sigma": "σ", "tau": "τ", "upsilon": "υ", "phi": "ϕ",
    "varphi": "φ", "chi": "χ", "psi": "ψ", "omega": "ω",
}  # fmt: skip
_GREEK_UPPER = {
    "Gamma": "Γ", "Delta": "Δ", "Theta": "Θ", "Lambda": "Λ", "Xi": "Ξ", "Pi": "Π",
    "Sigma": "Σ", "Upsilon": "Υ", "Phi": "Φ", "Psi": "Ψ", "Omega": "Ω",
}  # fmt: skip
#: Named functions, set upright with a thin space before an argument not in parentheses.
_FUNCTIONS = frozenset(
    "sin cos tan cot sec csc arcsin arccos arctan sinh cosh tanh coth exp log ln "
    "arg deg dim ker".split()
)
#: Functions whose subscript goes under them in a displayed formula.
_LIMITS = frozenset("max min sup inf lim det gcd Pr".split())
#: Ordinary symbols (identifiers).
_ORDINARY = {
    "infty": "∞", "partial": "∂", "emptyset": "∅", "varnothing": "∅", "nabla": "∇",
    "ell": "ℓ", "hbar": "ℏ", "prime": "′", "%": "%", "_": "_", "#": "#", "&": "&",
    "$": "$",
}  # fmt: skip
#: Operators and relations.
_OPERATORS = {
    "cdot": "⋅", "times": "×", "div": "÷", "le": "≤", "leq": "≤", "ge": "≥",
    "geq": "≥", "ne": "≠", "neq": "≠", "approx": "≈", "equiv": "≡", "sim": "∼",
    "simeq": "≃", "propto": "∝", "ll": "≪", "gg": "≫", "to": "→", "rightarrow": "→",
    "leftarrow": "←", "Rightarrow": "⇒", "Leftarrow": "⇐", "Leftrightarrow": "⇔",
    "iff": "⟺", "implies": "⟹", "mapsto": "↦", "in": "∈", "notin": "∉", "ni": "∋",
    "subset": "⊂", "supset": "⊃", "subseteq": "⊆", "supseteq": "⊇", "cup": "∪",
    "cap": "∩", "setminus": "∖", "pm": "±", "mp": "∓", "wedge": "∧", "land": "∧",
    "vee": "∨", "lor": "∨", "neg": "¬", "lnot": "¬", "forall": "∀", "exists": "∃",
    "circ": "∘", "ast": "∗", "mid": "∣", "ldots": "…", "cdots": "⋯", "dots": "…",
    "vdots": "⋮", "{": "{", "}": "}", "|": "‖", "lceil": "⌈", "rceil": "⌉",
    "lfloor": "⌊", "rfloor": "⌋", "langle": "⟨", "rangle": "⟩", "vert": "|",
    "Vert": "‖", "lvert": "|", "rvert": "|", "lVert": "‖", "rVert": "‖",
}  # fmt: skip
#: Spaces, in em (TeX's thin, medium, thick space, quad...).
_SPACES = {
    ",": 0.1667, ":": 0.2222, ">": 0.2222, ";": 0.2778, " ": 0.25, "quad": 1.0,
    "qquad": 2.0, "!": -0.1667,
}  # fmt: skip
#: Accents: the character set over the argument.
_ACCENTS = {
    "dot": "˙", "ddot": "¨", "hat": "^", "widehat": "^", "bar": "¯", "overline": "¯",
    "tilde": "~", "widetilde": "~", "vec": "→", "check": "ˇ", "breve": "˘",
}  # fmt: skip
#: Commands whose braced argument is read as raw text.
_TEXT_COMMANDS = frozenset({"text", "textrm", "mbox", "mathrm", "operatorname"})
#: Fixed-size delimiters, ``\big|`` and the like: their height [em], as in TeX.
_BIG = {
    name + side: size
    for name, size in (("big", 1.2), ("Big", 1.8), ("bigg", 2.4), ("Bigg", 3.0))
    for side in ("", "l", "r", "m")
}
#: Delimiters ``\left`` and ``\right`` accept (``.`` is none).
_FENCE_OPS = frozenset("()[]|./")
_FENCE_CMDS = frozenset(
    "{ } | lceil rceil lfloor rfloor langle rangle vert Vert lvert rvert lVert rVert".split()
)
#: Operator characters, as written in the formula -> as shown.
_OP_CHARS = {"-": "−", "*": "∗", "'": "′"} | {c: c for c in "+=<>/()[]|,.!:;?"}
#: Attributes of operator characters that TeX sets as ordinary symbols: parentheses and
#: brackets do not stretch outside ``\\left`` ... ``\\right``; a bar or a slash has no space
#: around it.
_ORDINARY_OPS = {c: {"stretchy": "false"} for c in "()[]"} | {
    c: {"stretchy": "false", "lspace": "0", "rspace": "0"} for c in "|/"
}
#: Environments: their kind (alignment of the columns, fences around them).
_ENVIRONMENTS = {
    "aligned": ("aligned", "", ""), "align": ("aligned", "", ""),
    "align*": ("aligned", "", ""), "split": ("aligned", "", ""),
    "gathered": ("center", "", ""), "matrix": ("center", "", ""),
    "pmatrix": ("center", "(", ")"), "bmatrix": ("center", "[", "]"),
    "Bmatrix": ("center", "{", "}"), "vmatrix": ("center", "|", "|"),
    "cases": ("cases", "{", ""),
}  # fmt: skip
#: Environments set in display style (full-size fractions), as in TeX.
_DISPLAYED = frozenset({"aligned", "align", "align*", "split", "gathered"})
#: Escapes allowed inside ``\text{...}``.
_TEXT_ESCAPES = re.compile(r"\\([{}_%$&# ])")
#: Tokens that end an expression (a group, a fence, a cell, a row, an environment).
_STOPS = frozenset({("}", "}"), ("cmd", "right"), ("&", "&"), ("cmd", "\\"), ("cmd", "end")})

# --- tokenizer --------------------------------------------------------------------------

_TOKEN = re.compile(r"\\(?P<cmd>[A-Za-z]+|[^A-Za-z])|(?P<ws>\s+)|(?P<other>.)", re.S)


def _braced_raw(latex: str, start: int) -> tuple[str, int]:
    """The raw text of the balanced ``{...}`` at ``latex[start:]`` (after spaces) and the
    offset after it."""
    i = start
    while i < len(latex) and latex[i].isspace():
        i += 1
    if i >= len(latex) or latex[i] != "{":
        raise ValueError(f"a braced argument expected at position {start}")
    depth, j = 0, i
    while j < len(latex):
        char = latex[j]
        if char == "\\":
            j += 2
            continue
        depth += {"{": 1, "}": -1}.get(char, 0)
        if depth == 0:
            return latex[i + 1 : j], j + 1
        j += 1
    raise ValueError(f"unbalanced braces: the '{{' at position {i} is never closed")


def _char_token(char: str, pos: int) -> Token:
    if char in "{}^_&~":
        return Token(char, char, pos)
    if char.isascii() and char.isdigit():
        return Token("digit", char, pos)
    if char.isascii() and char.isalpha():
        return Token("letter", char, pos)
    if char in _OP_CHARS:
        return Token("op", char, pos)
    if not char.isascii():
        return Token("letter" if char.isalpha() else "char", char, pos)
    raise ValueError(f"the character {char!r} at position {pos} is not in the LaTeX subset")


def tokenize(latex: str) -> list[Token]:
    """The tokens of a LaTeX formula (spaces dropped, ``\\text`` arguments kept raw).

    Parameters
    ----------
    latex : str
        A formula in the report's LaTeX subset, without ``$`` delimiters.

    Returns
    -------
    list of Token

    Raises
    ------
    ValueError
        For a character outside the subset (``#``, ``%``, ``$``, ...), a lone
        backslash, or a ``\\text``-like command without a balanced braced argument.
    """
    tokens: list[Token] = []
    pos = 0
    while pos < len(latex):
        match = _TOKEN.match(latex, pos)
        cmd = match.group("cmd")
        if cmd in _TEXT_COMMANDS:
            arg, end = _braced_raw(latex, match.end())
            tokens.append(Token("text", cmd, pos, arg))
            pos = end
            continue
        if cmd is not None:
            tokens.append(Token("cmd", cmd, pos))
        elif match.group("other") is not None:
            tokens.append(_char_token(match.group("other"), pos))
        pos = match.end()
    return tokens


# --- MathML elements --------------------------------------------------------------------


def _el(tag: str, content: str, **attrs: str) -> str:
    attributes = "".join(f' {k}="{v}"' for k, v in attrs.items())
    return f"<{tag}{attributes}>{content}</{tag}>"


def _text(text: str) -> str:
    return html.escape(text, quote=False)


def _row(items: list[str]) -> str:
    """One element for a list of elements (an ``mrow`` unless there is exactly one)."""
    return items[0] if len(items) == 1 else _el("mrow", "".join(items))


def _mo(char: str, **attrs: str) -> str:
    return _el("mo", _text(char), **attrs)


def _mspace(em: float) -> str:
    return f'<mspace width="{em:g}em"></mspace>'


def _mtext(text: str) -> str:
    """Text; its leading and trailing spaces kept (MathML trims plain spaces)."""
    stripped = text.strip(" ")
    lead = len(text) - len(text.lstrip(" "))
    trail = len(text) - len(text.rstrip(" ")) if stripped else 0
    return _el("mtext", "\u00a0" * lead + _text(stripped) + "\u00a0" * trail)


# --- parser -----------------------------------------------------------------------------


def _at(tokens: list[Token], i: int) -> Token | None:
    return tokens[i] if i < len(tokens) else None


def _is(token: Token | None, kind: str, value: str | None = None) -> bool:
    return token is not None and token.kind == kind and (value is None or token.value == value)


def _expression(tokens: list[Token], i: int, display: bool) -> tuple[list[str], int]:
    """The atoms up to a stop token (``}``, ``\\right``, ``&``, ``\\\\``, ``\\end``) or the
    end; the position of the stop token."""
    items: list[str] = []
    while i < len(tokens) and (tokens[i].kind, tokens[i].value) not in _STOPS:
        atom, i = _atom(tokens, i, display)
        items += atom
    return items, i


def _group(tokens: list[Token], i: int, display: bool) -> tuple[str, int]:
    """A ``{...}`` group starting at ``tokens[i]``, as one element."""
    items, j = _expression(tokens, i + 1, display)
    if not _is(_at(tokens, j), "}"):
        found = _at(tokens, j)
        where = "the end" if found is None else f"'\\{found.value}' at position {found.pos}"
        raise ValueError(
            f"unbalanced braces: the '{{' at position {tokens[i].pos} is closed by {where}"
        )
    return (_row(items) if items else "<mrow></mrow>"), j + 1


def _argument(tokens: list[Token], i: int, display: bool) -> tuple[str, int]:
    """A command's or a script's argument: a group or one token (one digit, as in TeX)."""
    token = _at(tokens, i)
    if token is None:
        raise ValueError("an argument expected at the end of the formula")
    if token.kind == "{":
        return _group(tokens, i, display)
    if token.kind == "digit":
        return _el("mn", token.value), i + 1
    if token.kind in ("}", "^", "_", "&") or (token.kind, token.value) in _STOPS:
        raise ValueError(f"an argument expected at position {token.pos}, not {token.value!r}")
    items, j, _ = _primary(tokens, i, display)
    return _row(items), j


def _number(tokens: list[Token], i: int) -> tuple[str, int]:
    """Consecutive digits, with a decimal point between digits, as one ``mn``."""
    j = i
    while _is(_at(tokens, j), "digit") or (
        _is(_at(tokens, j), "op", ".") and j > i and _is(_at(tokens, j + 1), "digit")
    ):
        j += 1
    return _el("mn", "".join(t.value for t in tokens[i:j])), j


def _text_token(token: Token, display: bool) -> tuple[list[str], str]:
    """A ``\\text``-like command: its elements and its kind (``"fn"`` or ``"ord"``)."""
    if token.value in ("text", "textrm", "mbox"):
        unknown = re.search(r"\\(?![{}_%$&# ])", token.arg)
        if unknown:
            raise ValueError(
                f"a backslash inside \\{token.value}{{...}} at position {token.pos}: only "
                "\\{ \\} \\_ \\% \\$ \\& \\# and '\\ ' are allowed there"
            )
        return [_mtext(_TEXT_ESCAPES.sub(r"\1", token.arg))], "ord"
    if "\\" in token.arg or "{" in token.arg:
        items, _ = _expression(tokenize(token.arg), 0, display)
        return items, "ord"
    name = token.arg.strip()
    if not name:
        return [], "ord"
    if token.value == "operatorname":
        return [_el("mi", _text(name))], "fn"
    if len(name) == 1:
        return [_el("mi", _text(name), mathvariant="normal")], "ord"
    return [_el("mi", _text(name))] if name.isalpha() else [_mtext(name)], "ord"


def _fence(tokens: list[Token], i: int, side: str) -> tuple[str, int]:
    """The delimiter after ``\\left`` or ``\\right`` (``side``) at ``tokens[i]``."""
    token = _at(tokens, i)
    if _is(token, "op") and token.value in _FENCE_OPS:
        char = "" if token.value == "." else token.value
    elif _is(token, "cmd") and token.value in _FENCE_CMDS:
        char = _OPERATORS[token.value]
    else:
        where = "the end" if token is None else f"position {token.pos}"
        raise ValueError(f"a delimiter expected after \\{side} at {where}")
    mo = _mo(char, fence="true", stretchy="true") if char else ""
    return mo, i + 1


def _left_right(tokens: list[Token], i: int, display: bool) -> tuple[str, int]:
    """``\\left X ... \\right Y`` starting at ``tokens[i]`` (the ``\\left``)."""
    opening, j = _fence(tokens, i + 1, "left")
    inner, j = _expression(tokens, j, display)
    if not _is(_at(tokens, j), "cmd", "right"):
        raise ValueError(f"the \\left at position {tokens[i].pos} has no \\right")
    closing, j = _fence(tokens, j + 1, "right")
    return _el("mrow", opening + "".join(inner) + closing), j


def _env_name(tokens: list[Token], i: int) -> tuple[str, int]:
    """The ``{name}`` after ``\\begin`` or ``\\end`` at ``tokens[i]``."""
    if not _is(_at(tokens, i), "{"):
        raise ValueError(f"an environment name expected at position {tokens[i - 1].pos}")
    j = i + 1
    while j < len(tokens) and tokens[j].kind in ("letter", "op"):
        j += 1
    if not _is(_at(tokens, j), "}"):
        raise ValueError(f"an unterminated environment name at position {tokens[i].pos}")
    return "".join(t.value for t in tokens[i + 1 : j]), j + 1


def _cell_style(kind: str, column: int) -> str:
    """The style of a table cell: TeX's alignment and spacing of the environment."""
    if kind == "aligned":
        return "text-align:right;padding-right:0" if column % 2 == 0 else (
            "text-align:left;padding-left:0"
        )  # fmt: skip
    if kind == "cases":
        return "text-align:left;padding-left:0;padding-right:1em"
    return "text-align:center"


def _environment(tokens: list[Token], i: int, display: bool) -> tuple[str, int]:
    """``\\begin{name} ... \\end{name}`` starting at ``tokens[i]``: an ``mtable``."""
    name, j = _env_name(tokens, i + 1)
    if name not in _ENVIRONMENTS:
        raise ValueError(f"unknown environment {name!r} at position {tokens[i].pos}")
    kind, left, right = _ENVIRONMENTS[name]
    rows: list[list[str]] = [[]]
    while True:
        cell, j = _expression(tokens, j, display)
        rows[-1].append("".join(cell))
        token = _at(tokens, j)
        if token is None or token.kind == "}" or _is(token, "cmd", "right"):
            raise ValueError(f"the \\begin{{{name}}} at position {tokens[i].pos} has no \\end")
        if token.kind == "cmd" and token.value == "\\":
            rows.append([])
        elif token.kind == "cmd" and token.value == "end":
            end, j = _env_name(tokens, j + 1)
            if end != name:
                raise ValueError(f"\\begin{{{name}}} ended by \\end{{{end}}}")
            break
        j += 1
    if rows[-1] == [""] and len(rows) > 1:
        rows.pop()
    body = "".join(
        "<mtr>"
        + "".join(
            f'<mtd style="{_cell_style(kind, c)}">{cell}</mtd>' for c, cell in enumerate(row)
        )
        + "</mtr>"
        for row in rows
    )
    table = _el("mtable", body, displaystyle="true") if name in _DISPLAYED else _el("mtable", body)
    fences = [_mo(left, stretchy="true")] if left else []
    fences_after = [_mo(right, stretchy="true")] if right else []
    return _row([*fences, table, *fences_after]), j


def _command(tokens: list[Token], i: int, display: bool) -> tuple[list[str], int, str]:
    """A command at ``tokens[i]``: its elements, the next position, its kind."""
    name = tokens[i].value
    if name in _GREEK_LOWER:
        return [_el("mi", _GREEK_LOWER[name])], i + 1, "ord"
    if name in _GREEK_UPPER:
        return [_el("mi", _GREEK_UPPER[name], mathvariant="normal")], i + 1, "ord"
    if name in _FUNCTIONS or name in _LIMITS:
        return [_el("mi", name)], i + 1, "limit" if name in _LIMITS else "fn"
    if name in _ORDINARY:
        return [_el("mi", _text(_ORDINARY[name]))], i + 1, "ord"
    if name in _OPERATORS:
        bar = name in ("|", "vert", "Vert", "lvert", "rvert", "lVert", "rVert")
        plain = _ORDINARY_OPS["|"] if bar else {"stretchy": "false"}
        return [_mo(_OPERATORS[name], **(plain if name in _FENCE_CMDS else {}))], i + 1, "ord"
    if name in _SPACES:
        return [_mspace(_SPACES[name])], i + 1, "ord"
    if name in _ACCENTS:
        base, j = _argument(tokens, i + 1, display)
        return [_el("mover", base + _mo(_ACCENTS[name]), accent="true")], j, "ord"
    if name in ("frac", "dfrac", "tfrac"):
        numerator, j = _argument(tokens, i + 1, display)
        denominator, j = _argument(tokens, j, display)
        return [_el("mfrac", numerator + denominator)], j, "ord"
    if name == "sqrt":
        if _is(_at(tokens, i + 1), "op", "["):
            index, j = _expression_until_bracket(tokens, i + 2, display)
            radicand, j = _argument(tokens, j, display)
            return [_el("mroot", radicand + index)], j, "ord"
        radicand, j = _argument(tokens, i + 1, display)
        return [_el("msqrt", radicand)], j, "ord"
    if name == "left":
        row, j = _left_right(tokens, i, display)
        return [row], j, "ord"
    if name in _BIG:
        char, j = _fence(tokens, i + 1, name)
        size = f"{_BIG[name]:g}em"
        return [char.replace("<mo ", f'<mo minsize="{size}" maxsize="{size}" ', 1)], j, "ord"
    if name == "begin":
        table, j = _environment(tokens, i, display)
        return [table], j, "ord"
    if name == "pmod":
        modulus, j = _argument(tokens, i + 1, display)
        return [_mspace(1.0), _mo("("), _el("mi", "mod"), _mspace(0.3333), modulus,
                _mo(")")], j, "ord"  # fmt: skip
    if name == "xrightarrow":
        label, j = _argument(tokens, i + 1, display)
        return [_el("mover", _mo("→", stretchy="true") + label)], j, "ord"
    raise ValueError(f"unknown command \\{name} at position {tokens[i].pos}")


def _expression_until_bracket(tokens: list[Token], i: int, display: bool) -> tuple[str, int]:
    """The optional ``[...]`` argument of ``\\sqrt`` from ``tokens[i]`` (after the ``[``)."""
    j = i
    while j < len(tokens) and not _is(tokens[j], "op", "]"):
        j += 1
    if j == len(tokens):
        raise ValueError(f"the '[' at position {tokens[i - 1].pos} is never closed")
    items, _ = _expression(tokens[i:j], 0, display)
    return _row(items) if items else "<mrow></mrow>", j + 1


def _primary(tokens: list[Token], i: int, display: bool) -> tuple[list[str], int, str]:
    """The base of an atom: its elements, the next position and its kind (``"ord"``,
    ``"fn"`` a function name, ``"limit"`` a function taking limits)."""
    token = tokens[i]
    if token.kind == "{":
        group, j = _group(tokens, i, display)
        return [group], j, "ord"
    if token.kind == "}":
        raise ValueError(f"unbalanced braces: a '}}' at position {token.pos} closes nothing")
    if token.kind == "digit":
        number, j = _number(tokens, i)
        return [number], j, "ord"
    if token.kind == "letter":
        return [_el("mi", _text(token.value))], i + 1, "ord"
    if token.kind == "op":
        return [_mo(_OP_CHARS[token.value], **_ORDINARY_OPS.get(token.value, {}))], i + 1, "ord"
    if token.kind == "char":
        return [_mo(token.value)], i + 1, "ord"
    if token.kind == "~":
        return [_mspace(_SPACES[" "])], i + 1, "ord"
    if token.kind == "text":
        items, kind = _text_token(token, display)
        return items, i + 1, kind
    if token.kind == "cmd":
        return _command(tokens, i, display)
    raise ValueError(f"{token.value!r} at position {token.pos} has nothing to attach to")


#: Tokens after a function name that need no thin space before them.
_OPENERS = frozenset({("op", "("), ("op", "["), ("cmd", "left"), ("{", "{"), ("^", "^"),
                      ("_", "_")})  # fmt: skip


def _scripts(tokens: list[Token], i: int, display: bool) -> tuple[dict[str, str], int]:
    """The ``^`` and ``_`` scripts from ``tokens[i]``: ``{"^": ..., "_": ...}``."""
    scripts: dict[str, str] = {}
    while _is(_at(tokens, i), "^") or _is(_at(tokens, i), "_"):
        mark = tokens[i].kind
        if mark in scripts:
            kind = "superscript" if mark == "^" else "subscript"
            raise ValueError(f"a double {kind} at position {tokens[i].pos}")
        scripts[mark], i = _argument(tokens, i + 1, display)
    return scripts, i


def _atom(tokens: list[Token], i: int, display: bool) -> tuple[list[str], int]:
    """A primary with its scripts (``x_{k+1}^2``), and a thin space after a function."""
    if tokens[i].kind in ("^", "_"):
        items, j, kind = ["<mrow></mrow>"], i, "ord"
    else:
        items, j, kind = _primary(tokens, i, display)
    scripts, j = _scripts(tokens, j, display)
    if scripts:
        base, sub, sup = _row(items), scripts.get("_"), scripts.get("^")
        under = kind == "limit" and display
        if sub is not None and sup is not None:
            items = [_el("munderover" if under else "msubsup", base + sub + sup)]
        elif sub is not None:
            items = [_el("munder" if under else "msub", base + sub)]
        else:
            items = [_el("msup", base + sup)]
    token = _at(tokens, j)
    if kind != "ord" and token is not None and (token.kind, token.value) not in _OPENERS:
        items = [*items, _mspace(_SPACES[","])]
    return items, j


def to_mathml(latex: str, display: bool = False, displaystyle: bool = False) -> str:
    """A LaTeX formula as a presentation MathML ``<math>`` element.

    Parameters
    ----------
    latex : str
        A formula in the report's LaTeX subset (see the module docstring), without
        ``$`` delimiters, e.g. ``r"\\Omega_F = k(d, \\varphi)\\,\\varphi"``.
    display : bool
        A displayed formula (``display="block"``: centred, limits under ``\\sup``)
        rather than one inside a line of text.
    displaystyle : bool
        For a formula inside a line (``display=False``): set it as a displayed one
        (full-size fractions, limits under ``\\sup``), e.g. alone in a table cell.

    Returns
    -------
    str
        The ``<math>`` element, its text escaped for HTML.

    Raises
    ------
    ValueError
        Naming the formula and the reason: a command or character outside the subset,
        unbalanced braces, a ``\\left`` without ``\\right``, a double script...
    """
    try:
        tokens = tokenize(latex)
        items, i = _expression(tokens, 0, display or displaystyle)
        if i < len(tokens):
            token = tokens[i]
            name = f"\\{token.value}" if token.kind == "cmd" else token.value
            what = (
                "unbalanced braces: a '}' that closes nothing"
                if token.kind == "}"
                else f"'{name}' outside its group or environment"
            )
            raise ValueError(f"{what} at position {token.pos}")
    except ValueError as error:
        raise ValueError(f"cannot typeset the formula {latex!r}: {error}") from None
    content = _row(items) if items else ""
    if display:
        return _el("math", content, display="block")
    return _el("math", content, displaystyle="true") if displaystyle else _el("math", content)
