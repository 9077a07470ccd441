"""MATLAB ``.fis`` files (Mamdani and Sugeno): read and write.

The format is MATLAB's classic text format, as FuzzyLite also writes it::

    [System]
    Name='tipper'
    Type='mamdani'
    NumInputs=2
    ...
    [Input1]
    Name='service'
    Range=[0 10]
    NumMFs=3
    MF1='poor':'gaussmf',[1.5 0]
    ...
    [Rules]
    1 1, 1 (1) : 2

A rule line lists the term index of each input (0 = don't care, negative =
NOT), a comma, the term index of each output, the weight in parentheses, and
after the colon the connective (1 = AND, 2 = OR).

``Type='sugeno'`` files give a :class:`~fuzzytrack.controller.sugeno.Sugeno`
system.  Their output MFs are ``'constant'`` with one parameter ``[c]`` or
``'linear'`` with one coefficient per input and then the constant
``[a_1 ... a_n c]``; ``DefuzzMethod`` is ``'wtaver'`` or ``'wtsum'``.
``ImpMethod`` and ``AggMethod`` are read and written back (MATLAB writes
``'prod'`` and ``'sum'``, the defaults when they are absent) but do not enter
the inference, as in MATLAB.  The input MFs are those of a Mamdani file.

Every problem is reported as :class:`~fuzzytrack.controller.errors.FisError` naming the
file, the line and what was expected, quoting at most a short excerpt of the
line.  A key given twice in one section (two ``Range=`` lines, two ``MF1=``)
is an error, as is a section given twice.  Limits: a file is at most
:data:`MAX_FIS_BYTES` bytes (a larger one, or one that is not a regular file,
is refused before it is read); section and ``MFk`` numbers have at most
:data:`MAX_NUMBER_DIGITS` digits.  Reading is linear in the file's length.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from fuzzytrack.controller.defuzz import DEFUZZIFIERS
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.norms import AGG_METHODS, AND_METHODS, IMP_METHODS, OR_METHODS
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.sugeno import (
    CONSEQUENT_SHAPES,
    SUGENO_DEFUZZ_METHODS,
    Consequent,
    FuzzySystem,
    Sugeno,
    SugenoOutput,
    check_consequent,
)
from fuzzytrack.controller.textfile import excerpt, names, read_limited
from fuzzytrack.controller.variable import Term, Variable

__all__ = [
    "METHOD_CHOICES",
    "format_fis",
    "parse_fis",
    "read_fis",
    "write_fis",
]

_WORD = re.compile(r"\w+")
_MF = re.compile(r"'([^']*)'\s*:\s*'([^']*)'\s*,\s*\[([^\]]*)\]")
_RULE_ENTRIES = re.compile(r"[-\d.\s]+")
_RULE_WEIGHT = re.compile(r"[-+\d.eE]+")
_DIGITS = "0123456789"

#: Largest ``.fis`` file read [bytes]; a larger one is refused before it is read.
MAX_FIS_BYTES = 10_000_000
#: Most digits of a section or ``MFk`` number (no file has a billion variables or terms).
MAX_NUMBER_DIGITS = 9

#: The names each method of the ``[System]`` section may take.
METHOD_CHOICES: dict[str, tuple[str, ...]] = {
    "AndMethod": AND_METHODS,
    "OrMethod": OR_METHODS,
    "ImpMethod": IMP_METHODS,
    "AggMethod": AGG_METHODS,
    "DefuzzMethod": tuple(DEFUZZIFIERS),
}

_SYSTEM_DEFAULTS = {
    "AndMethod": "min",
    "OrMethod": "max",
    "ImpMethod": "min",
    "AggMethod": "max",
    "DefuzzMethod": "centroid",
}
#: MATLAB's defaults for a Sugeno system (``sugfis``).
_SUGENO_DEFAULTS = {
    "AndMethod": "prod",
    "OrMethod": "probor",
    "ImpMethod": "prod",
    "AggMethod": "sum",
    "DefuzzMethod": "wtaver",
}
#: The names each method of a Sugeno ``[System]`` section may take.
_SUGENO_CHOICES = METHOD_CHOICES | {"DefuzzMethod": SUGENO_DEFUZZ_METHODS}


@dataclass
class _Section:
    kind: str
    number: int
    line: int
    values: dict[str, tuple[str, int]] = field(default_factory=dict)
    mfs: dict[int, tuple[str, int]] = field(default_factory=dict)
    rules: list[tuple[str, int]] = field(default_factory=list)

    @property
    def label(self) -> str:
        return f"[{self.kind}{self.number or ''}]"


def _strip_comment(text: str) -> str:
    """Drop a trailing ``#`` or ``%`` comment that is not inside quotes."""
    quoted = False
    for i, ch in enumerate(text):
        if ch == "'":
            quoted = not quoted
        elif ch in "#%" and not quoted:
            return text[:i]
    return text


def _small_number(digits: str, what: str, path: str, line: int) -> int:
    """The value of a string of ASCII digits of at most :data:`MAX_NUMBER_DIGITS`."""
    if len(digits) > MAX_NUMBER_DIGITS:
        raise FisError(
            f"{what} number {excerpt(digits, 20, quote=False)} is too large "
            f"(at most {MAX_NUMBER_DIGITS} digits)",
            path,
            line,
        )
    return int(digits)


def _header(line: str, path: str, number: int) -> _Section | None:
    """The section that ``line`` opens (``[System]``, ``[Input2]``, ...), or None."""
    if not (line.startswith("[") and line.endswith("]")):
        return None
    inner = line[1:-1]
    kind = inner.rstrip(_DIGITS) or inner[:1]
    index = inner[len(kind) :]
    if not _WORD.fullmatch(kind):
        return None
    if kind not in ("System", "Input", "Output", "Rules"):
        raise FisError(
            f"unknown section {excerpt(line, quote=False)} "
            "(expected [System], [InputN], [OutputN] or [Rules])",
            path,
            number,
        )
    return _Section(kind, _small_number(index, "section", path, number) if index else 0, number)


def _store(section: _Section, key: str, value: str, path: str, number: int) -> None:
    """Record ``key=value`` in its section; a key given twice is an error."""
    if key.startswith("MF") and len(key) > 2 and not key[2:].strip(_DIGITS):
        table: dict = section.mfs
        slot: str | int = _small_number(key[2:], "MF", path, number)
    else:
        table, slot = section.values, key
    if slot in table:
        raise FisError(
            f"{excerpt(key, quote=False)}= is given twice in {section.label} "
            f"(lines {table[slot][1]} and {number})",
            path,
            number,
        )
    table[slot] = (value, number)


def _sections(text: str, path: str) -> list[_Section]:
    sections: list[_Section] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw).strip()
        if not line:
            continue
        head = _header(line, path, number)
        if head is not None:
            sections.append(head)
            continue
        if not sections:
            raise FisError(
                f"expected a section header such as [System], got {excerpt(line)}", path, number
            )
        current = sections[-1]
        if current.kind == "Rules":
            current.rules.append((line, number))
            continue
        key, equals, value = line.partition("=")
        key = key.rstrip()
        if not equals or not _WORD.fullmatch(key):
            raise FisError(f"expected 'Key=value', got {excerpt(line)}", path, number)
        _store(current, key, value.strip(), path, number)
    return sections


def _string(value: str, line: int, key: str, path: str) -> str:
    if len(value) >= 2 and value[0] == value[-1] == "'":
        return value[1:-1]
    raise FisError(
        f"{key} must be a quoted string like {key}='...', got {excerpt(value)}", path, line
    )


def _number(value: str, line: int, key: str, path: str) -> float:
    try:
        return float(value)
    except ValueError:
        raise FisError(f"{key} must be a number, got {excerpt(value)}", path, line) from None


def _count(value: str, line: int, key: str, path: str) -> int:
    number = _number(value, line, key, path)
    if not math.isfinite(number) or number != int(number) or number < 0:
        raise FisError(
            f"{key} must be a non-negative whole number, got {excerpt(value)}", path, line
        )
    return int(number)


def _vector(value: str, line: int, key: str, path: str) -> list[float]:
    body = value.strip()
    if not (body.startswith("[") and body.endswith("]")):
        raise FisError(
            f"{key} must be a bracketed list like [0 1], got {excerpt(value)}", path, line
        )
    parts = body[1:-1].replace(",", " ").split()
    return [_number(p, line, key, path) for p in parts]


def _require(section: _Section, key: str, path: str) -> tuple[str, int]:
    if key not in section.values:
        raise FisError(f"section {section.label} has no {key}= line", path, section.line)
    return section.values[key]


def _variable(section: _Section, path: str, sugeno_inputs: int | None = None) -> Variable:
    """The variable of an ``[InputN]``/``[OutputN]`` section; with ``sugeno_inputs`` (the
    system's number of inputs) an output of a Sugeno system, whose MFs are
    :class:`~fuzzytrack.controller.sugeno.Consequent` functions."""
    label = f"{section.kind.lower()} {section.number}"
    name = _string(*_require(section, "Name", path), "Name", path)
    range_value, range_line = _require(section, "Range", path)
    bounds = _vector(range_value, range_line, "Range", path)
    if len(bounds) != 2:
        raise FisError(
            f"Range of {label} needs two numbers [lo hi], got {excerpt(str(bounds), quote=False)}",
            path,
            range_line,
        )
    num_value, num_line = _require(section, "NumMFs", path)
    num_mfs = _count(num_value, num_line, "NumMFs", path)
    if len(section.mfs) != num_mfs or sorted(section.mfs) != list(range(1, num_mfs + 1)):
        defined = excerpt(str(sorted(section.mfs)), quote=False) if section.mfs else "(none)"
        raise FisError(
            f"{label} ({excerpt(name)}) declares NumMFs={num_mfs} but defines MF{defined}",
            path,
            num_line,
        )
    terms = []
    for k in range(1, num_mfs + 1):
        text, line = section.mfs[k]
        mf = _MF.fullmatch(text)
        if not mf:
            raise FisError(
                f"MF{k} must look like 'name':'trimf',[a b c], got {excerpt(text)}", path, line
            )
        if sugeno_inputs is not None and mf.group(2) not in CONSEQUENT_SHAPES:
            raise FisError(
                f"{label} ({excerpt(name)}), MF{k}: {excerpt(mf.group(2))} is not a Sugeno "
                f"output function (choose one of {', '.join(CONSEQUENT_SHAPES)})",
                path,
                line,
            )
        if sugeno_inputs is None and section.kind == "Output" and mf.group(2) in CONSEQUENT_SHAPES:
            raise FisError(
                f"{label} ({excerpt(name)}), MF{k}: {mf.group(2)} is a Sugeno output function, "
                "but the system's Type is 'mamdani' (write Type='sugeno')",
                path,
                line,
            )
        params = [_number(p, line, f"MF{k}", path) for p in mf.group(3).replace(",", " ").split()]
        try:
            if sugeno_inputs is None:
                terms.append(Term(mf.group(1), mf.group(2), tuple(params)))
            else:
                term = Consequent(mf.group(1), mf.group(2), tuple(params))
                check_consequent(term, sugeno_inputs, name)
                terms.append(term)
        except FisError as exc:
            raise FisError(f"{label} ({excerpt(name)}), MF{k}: {exc}", path, line) from None
    try:
        if sugeno_inputs is not None:
            return SugenoOutput(name, bounds[0], bounds[1], tuple(terms))
        return Variable(name, bounds[0], bounds[1], tuple(terms))
    except FisError as exc:
        raise FisError(str(exc), path, range_line) from None


def _split_rule(text: str) -> tuple[str, str, str, str] | None:
    """``(inputs, outputs, weight, connective)`` of ``"1 2, 1 (1) : 1"``, or None.

    Split on the separators (no backtracking: linear in the line's length).
    """
    head, colon, connective = text.partition(":")
    head, connective = head.strip(), connective.strip()
    if not (colon and head.endswith(")") and connective.isascii() and connective.isdigit()):
        return None
    terms, paren, weight = head[:-1].partition("(")
    ins, comma, outs = terms.partition(",")
    ins, outs, weight = ins.strip(), outs.strip(), weight.strip()
    if not (paren and comma and ins and outs and weight):
        return None
    if not (
        _RULE_ENTRIES.fullmatch(ins)
        and _RULE_ENTRIES.fullmatch(outs)
        and _RULE_WEIGHT.fullmatch(weight)
    ):
        return None
    return ins, outs, weight, connective


def _index(token: str, line: int, where: str, variable: Variable, path: str) -> int:
    """A rule's term index: a whole number, at most the variable's term count in size."""
    value = _number(token, line, "rule", path)
    whole = math.isfinite(value) and value == int(value)
    if whole and abs(value) <= len(variable.terms):
        return int(value)
    if whole or token.lstrip("-").isdigit():
        term = str(abs(int(value))) if whole else excerpt(token.lstrip("-"), 20, quote=False)
        raise FisError(
            f"{where} ({excerpt(variable.name)}) names term {term}, "
            f"but it has only {len(variable.terms)} terms",
            path,
            line,
        )
    raise FisError(f"rule term indices must be whole numbers, got {excerpt(token)}", path, line)


def _rule(
    text: str,
    line: int,
    number: int,
    inputs: tuple[Variable, ...],
    outputs: tuple[Variable, ...],
    path: str,
) -> Rule:
    parts = _split_rule(text)
    if parts is None:
        raise FisError(
            "a rule must look like '1 2, 1 (1) : 1' (input terms, output terms, "
            f"(weight), connective), got {excerpt(text)}",
            path,
            line,
        )
    ins, outs, weight_text, connective_text = parts
    ins_tokens, outs_tokens = ins.split(), outs.split()
    if len(ins_tokens) != len(inputs) or len(outs_tokens) != len(outputs):
        raise FisError(
            f"rule has {len(ins_tokens)} input and {len(outs_tokens)} output entries, "
            f"the system has {len(inputs)} inputs and {len(outputs)} outputs",
            path,
            line,
        )
    antecedent, consequent = (
        tuple(
            _index(token, line, f"rule {number}: {kind} {k}", var, path)
            for k, (token, var) in enumerate(zip(tokens, variables, strict=True), start=1)
        )
        for kind, tokens, variables in (
            ("input", ins_tokens, inputs),
            ("output", outs_tokens, outputs),
        )
    )
    connective = {"1": "and", "2": "or"}.get(connective_text)
    if connective is None:
        raise FisError(
            f"rule connective must be 1 (AND) or 2 (OR), got {excerpt(connective_text)}",
            path,
            line,
        )
    weight = _number(weight_text, line, "rule weight", path)
    try:
        return Rule(antecedent, consequent, weight, connective)
    except FisError as exc:
        raise FisError(str(exc), path, line) from None


def parse_fis(text: str, path: str = "<string>") -> FuzzySystem:
    """Parse the text of a MATLAB ``.fis`` file into a
    :class:`~fuzzytrack.controller.engine.Mamdani` or
    :class:`~fuzzytrack.controller.sugeno.Sugeno` system (by its ``Type``).

    Parameters
    ----------
    text : str
        The file's content.
    path : str
        Name used in error messages.

    Returns
    -------
    Mamdani or Sugeno
        The system.

    Raises
    ------
    FisError
        Naming the file, the line and what was expected.
    """
    sections = _sections(text, path)
    systems = [s for s in sections if s.kind == "System"]
    if len(systems) != 1:
        raise FisError(f"expected exactly one [System] section, found {len(systems)}", path, 1)
    system = systems[0]
    kind_value, kind_line = system.values.get("Type", ("'mamdani'", system.line))
    kind = _string(kind_value, kind_line, "Type", path).lower()
    if kind not in ("mamdani", "sugeno"):
        raise FisError(
            f"only Type='mamdani' and Type='sugeno' systems are supported, got {excerpt(kind)}",
            path,
            kind_line,
        )
    sugeno = kind == "sugeno"
    n_in = _count(*_require(system, "NumInputs", path), "NumInputs", path)
    n_out = _count(*_require(system, "NumOutputs", path), "NumOutputs", path)
    n_rules_value, n_rules_line = _require(system, "NumRules", path)
    n_rules = _count(n_rules_value, n_rules_line, "NumRules", path)

    def variables(kind: str, count: int, sugeno_inputs: int | None = None) -> tuple[Variable, ...]:
        found: dict[int, _Section] = {}
        for s in sections:
            if s.kind == kind and s.number in found:
                raise FisError(f"section [{kind}{s.number}] appears twice", path, s.line)
            if s.kind == kind:
                found[s.number] = s
        if len(found) != count or sorted(found) != list(range(1, count + 1)):
            raise FisError(
                f"NumInputs/NumOutputs declares {count} {kind.lower()}s but the file has "
                f"sections [{names((f'[{kind}{k}]' for k in sorted(found)), quote=True)}]",
                path,
                system.line,
            )
        return tuple(_variable(found[k], path, sugeno_inputs) for k in range(1, count + 1))

    inputs = variables("Input", n_in)
    outputs = variables("Output", n_out, n_in if sugeno else None)
    rule_sections = [s for s in sections if s.kind == "Rules"]
    if len(rule_sections) != 1:
        raise FisError(f"expected one [Rules] section, found {len(rule_sections)}", path, 1)
    rule_lines = rule_sections[0].rules
    if len(rule_lines) != n_rules:
        raise FisError(
            f"NumRules={n_rules} but the [Rules] section has {len(rule_lines)} rules",
            path,
            n_rules_line,
        )
    rules = tuple(
        _rule(text, line, number, inputs, outputs, path)
        for number, (text, line) in enumerate(rule_lines, start=1)
    )
    methods = {}
    defaults, choices = (_SUGENO_DEFAULTS, _SUGENO_CHOICES) if sugeno else (
        _SYSTEM_DEFAULTS, METHOD_CHOICES)  # fmt: skip
    for key, default in defaults.items():
        value, line = system.values.get(key, (f"'{default}'", system.line))
        method = _string(value, line, key, path)
        if method not in choices[key]:
            raise FisError(
                f"{key} {excerpt(method)} is not supported{' for a Sugeno system' * sugeno} "
                f"(choose one of {', '.join(choices[key])})",
                path,
                line,
            )
        methods[key] = (method, line)
    name = _string(*system.values.get("Name", ("'fis'", system.line)), "Name", path)
    try:
        return (Sugeno if sugeno else Mamdani)(
            inputs=inputs,
            outputs=outputs,
            rules=rules,
            and_method=methods["AndMethod"][0],
            or_method=methods["OrMethod"][0],
            imp_method=methods["ImpMethod"][0],
            agg_method=methods["AggMethod"][0],
            defuzz_method=methods["DefuzzMethod"][0],
            name=name,
        )
    except FisError as exc:
        line = next(
            (ln for key, (_, ln) in methods.items() if str(exc).startswith(f"{key} ")),
            next(
                (
                    ln
                    for number, (_, ln) in enumerate(rule_lines, start=1)
                    if str(exc).startswith(f"rule {number}:")
                ),
                system.line,
            ),
        )
        raise FisError(str(exc), path, line) from None


def read_fis(path: str | Path) -> FuzzySystem:
    """Read a MATLAB ``.fis`` file (UTF-8; an undecodable byte reads as U+FFFD).

    Parameters
    ----------
    path : str or Path
        The ``.fis`` file.

    Returns
    -------
    Mamdani or Sugeno
        The system.

    Raises
    ------
    FisError
        If the file cannot be read, is not a regular file, is larger than
        :data:`MAX_FIS_BYTES` (checked before reading), or is malformed
        (naming the file and line).
    """
    data = read_limited(path, MAX_FIS_BYTES, lambda reason: FisError(reason, str(path)))
    return parse_fis(data.decode("utf-8", errors="replace"), str(path))


def _fmt(value: float) -> str:
    """Shortest text that reads back as the same float."""
    if math.isfinite(value) and value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def _variable_lines(kind: str, number: int, var: Variable) -> list[str]:
    lines = [
        f"[{kind}{number}]",
        f"Name='{var.name}'",
        f"Range=[{_fmt(var.lo)} {_fmt(var.hi)}]",
        f"NumMFs={len(var.terms)}",
    ]
    for k, term in enumerate(var.terms, start=1):
        params = " ".join(_fmt(p) for p in term.params)
        lines.append(f"MF{k}='{term.name}':'{term.shape}',[{params}]")
    return [*lines, ""]


def format_fis(fis: FuzzySystem) -> str:
    """The MATLAB ``.fis`` text of a system; :func:`parse_fis` reads it back to an equal one.

    Parameters
    ----------
    fis : Mamdani or Sugeno
        The system.

    Returns
    -------
    str
        The ``.fis`` text.
    """
    lines = [
        "[System]",
        f"Name='{fis.name}'",
        f"Type='{'sugeno' if isinstance(fis, Sugeno) else 'mamdani'}'",
        "Version=2.0",
        f"NumInputs={len(fis.inputs)}",
        f"NumOutputs={len(fis.outputs)}",
        f"NumRules={len(fis.rules)}",
        f"AndMethod='{fis.and_method}'",
        f"OrMethod='{fis.or_method}'",
        f"ImpMethod='{fis.imp_method}'",
        f"AggMethod='{fis.agg_method}'",
        f"DefuzzMethod='{fis.defuzz_method}'",
        "",
    ]
    for k, var in enumerate(fis.inputs, start=1):
        lines += _variable_lines("Input", k, var)
    for k, var in enumerate(fis.outputs, start=1):
        lines += _variable_lines("Output", k, var)
    lines.append("[Rules]")
    for rule in fis.rules:
        ins = " ".join(str(a) for a in rule.antecedent)
        outs = " ".join(str(c) for c in rule.consequent)
        connective = 1 if rule.connective == "and" else 2
        lines.append(f"{ins}, {outs} ({_fmt(rule.weight)}) : {connective}")
    return "\n".join(lines) + "\n"


def write_fis(fis: FuzzySystem, path: str | Path) -> None:
    """Write a system as a MATLAB ``.fis`` file.

    Parameters
    ----------
    fis : Mamdani or Sugeno
        The system.
    path : str or Path
        The file written (UTF-8).
    """
    Path(path).write_text(format_fis(fis), encoding="utf-8")
