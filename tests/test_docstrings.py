"""Docstrings of the public names: every name in a module's ``__all__`` is documented.

For each module of the package that defines ``__all__`` (so the check grows as
modules gain one), each function and class listed there that the package defines:

- has a docstring;
- when its signature has parameters (``self`` and ``cls`` aside), has a numpydoc
  ``Parameters`` section naming each of them (``*args`` / ``**kwargs`` with or
  without their stars); a dataclass may name its fields under ``Attributes``
  instead, as numpydoc documents a class's attributes;
- when it returns something other than None (by its annotation, or without one by a
  ``return`` of a value or a ``yield`` in its body), has a ``Returns`` or ``Yields``
  section; a generator of None (a context manager's body, ``Iterator[None]``) returns
  nothing.

Constants cannot carry a docstring and are not checked.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import re
import textwrap
from collections.abc import Callable, Iterator

import pytest
from import_graph import package_modules

_SECTION = re.compile(r"^(\s*)([A-Z][A-Za-z ]+)\n\1-{3,}\s*$", re.MULTILINE)
_NO_VALUE = {"None", "NoReturn", "Never"}
#: A generator of nothing (a context manager's body) returns nothing a caller uses.
_YIELDS_NOTHING = re.compile(r"(Iterator|Generator)\[None\b")


def sections(doc: str) -> dict[str, str]:
    """The numpydoc sections of a docstring: title -> body text."""
    doc = inspect.cleandoc(doc)
    heads = list(_SECTION.finditer(doc))
    ends = [head.start() for head in heads[1:]] + [len(doc)] if heads else []
    return {
        head.group(2).strip(): doc[head.end() : end] for head, end in zip(heads, ends, strict=True)
    }


def documented_names(body: str) -> set[str]:
    """The names a Parameters (or Attributes) section documents, stars stripped."""
    body = textwrap.dedent(body.strip("\n"))
    names: set[str] = set()
    for line in body.splitlines():
        if line and not line[0].isspace():
            head = line.split(" : ", 1)[0].rstrip(":").strip()
            names.update(n.strip().lstrip("\\*").lstrip("*") for n in head.split(","))
    return names


def _own_body_returns_value(func: Callable) -> bool:
    """Whether the function's own body returns a value or yields (its source read)."""
    try:
        source = textwrap.dedent(inspect.getsource(func))
    except (OSError, TypeError):
        return False
    tree = ast.parse(source).body[0]
    todo = list(ast.iter_child_nodes(tree))
    while todo:
        node = todo.pop()
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda | ast.ClassDef):
            continue
        if isinstance(node, ast.Yield | ast.YieldFrom):
            return True
        if isinstance(node, ast.Return) and node.value is not None:
            if not (isinstance(node.value, ast.Constant) and node.value.value is None):
                return True
        todo.extend(ast.iter_child_nodes(node))
    return False


def returns_value(func: Callable) -> bool:
    """Whether a function returns something other than None."""
    annotation = inspect.signature(func).return_annotation
    if annotation is inspect.Signature.empty:
        return _own_body_returns_value(inspect.unwrap(func))
    if annotation is None or annotation is type(None):
        return False
    text = str(annotation).removeprefix("typing.")
    return text not in _NO_VALUE and not _YIELDS_NOTHING.match(text)


def _parameters(obj: Callable) -> list[str]:
    """Names of the parameters to document (``self``/``cls`` aside), stars kept."""
    if inspect.isclass(obj) and not inspect.isfunction(getattr(obj, "__init__", None)):
        return []  # __init__ of a builtin base (an exception class): nothing of its own
    try:
        signature = inspect.signature(obj)
    except (TypeError, ValueError):
        return []
    names = []
    for p in signature.parameters.values():
        if p.name in ("self", "cls"):
            continue
        prefix = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "")
        names.append(prefix + p.name)
    return names


def docstring_problems(obj: Callable) -> list[str]:
    """What the docstring of a public function or class lacks (empty when nothing).

    Parameters
    ----------
    obj : callable
        A function or a class.

    Returns
    -------
    list of str
        One line per problem.
    """
    doc = obj.__doc__ if inspect.isclass(obj) else inspect.getdoc(obj)
    if (
        inspect.isclass(obj)
        and dataclasses.is_dataclass(obj)
        and doc
        and doc.startswith(f"{obj.__name__}(")
    ):
        doc = None  # the signature dataclasses writes in place of a missing docstring
    if not doc or not doc.strip():
        return ["no docstring"]
    found = sections(doc)
    problems = []
    params = _parameters(obj)
    if params:
        titles = ["Parameters"]
        if inspect.isclass(obj) and dataclasses.is_dataclass(obj):
            titles.append("Attributes")
        named = set().union(*(documented_names(found[t]) for t in titles if t in found))
        if not any(t in found for t in titles):
            problems.append(f"no {' or '.join(titles)} section (parameters: {', '.join(params)})")
        else:
            missing = [p for p in params if p.lstrip("*") not in named]
            if missing:
                problems.append(f"parameters not documented: {', '.join(missing)}")
    if not inspect.isclass(obj) and returns_value(obj):
        if "Returns" not in found and "Yields" not in found:
            problems.append("returns a value but has no Returns or Yields section")
    return problems


def _modules_with_all() -> list[str]:
    names = []
    for name, path in package_modules().items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in tree.body:
            targets = node.targets if isinstance(node, ast.Assign) else []
            if isinstance(node, ast.AnnAssign):
                targets = [node.target]
            if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
                names.append(name)
                break
    return sorted(names)


MODULES = _modules_with_all()


def _public_objects(module_name: str) -> Iterator[tuple[str, Callable]]:
    module = importlib.import_module(module_name)
    for name in module.__all__:
        obj = getattr(module, name)
        target = inspect.unwrap(obj) if callable(obj) else obj
        if not (inspect.isclass(target) or inspect.isfunction(target)):
            continue  # constants, type aliases, instances: no docstring of their own
        if not (getattr(target, "__module__", None) or "").startswith("fuzzytrack"):
            continue  # a name from another library (sympy's, numpy's)
        yield name, obj


def test_the_modules_of_the_controller_and_the_proofs_are_checked():
    for layer in ("controller", "proofs"):
        assert any(m.startswith(f"fuzzytrack.{layer}.") for m in MODULES), layer
    assert "fuzzytrack.controller.engine" in MODULES


@pytest.mark.parametrize("module_name", MODULES)
def test_public_names_are_documented(module_name):
    module = importlib.import_module(module_name)
    assert module.__doc__ and module.__doc__.strip(), f"{module_name} has no docstring"
    assert all(hasattr(module, n) for n in module.__all__), "__all__ names a missing name"
    failures = [
        f"{module_name}.{name}: {problem}"
        for name, obj in _public_objects(module_name)
        for problem in docstring_problems(obj)
    ]
    assert not failures, "\n".join(failures)


# The checker itself, on made-up functions: it must fail where documentation is missing.


def _documented(x: float, ys: list[float], *args: float, scale: float = 1.0, **kwargs) -> float:
    """A made-up function.

    Parameters
    ----------
    x : float
        A value.
    ys : list of float
        Values.
    *args : float
        More values.
    scale : float, optional
        A factor.
    **kwargs
        Anything else.

    Returns
    -------
    float
        The scaled value.
    """
    return x * scale


def _undocumented_parameter(x: float, extra: int = 0) -> None:
    """A made-up function.

    Parameters
    ----------
    x : float
        A value.
    """


def _no_returns(x, y):
    """A made-up function.

    Parameters
    ----------
    x, y : float
        Values.
    """
    return x + y


def _no_sections(x):
    """A made-up function that names nothing."""


@dataclasses.dataclass
class _Fields:
    """A made-up record.

    Attributes
    ----------
    a : float
        A value [m].
    """

    a: float
    b: float = 0.0


@dataclasses.dataclass
class _NoDocstring:
    a: float


def test_the_checker_accepts_a_documented_function():
    assert docstring_problems(_documented) == []


def test_the_checker_fails_on_missing_documentation():
    assert docstring_problems(_undocumented_parameter) == ["parameters not documented: extra"]
    assert docstring_problems(_no_returns) == [
        "returns a value but has no Returns or Yields section"
    ]
    assert docstring_problems(_no_sections) == ["no Parameters section (parameters: x)"]
    assert docstring_problems(_Fields) == ["parameters not documented: b"]
    assert docstring_problems(_NoDocstring) == ["no docstring"]
