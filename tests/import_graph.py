"""The imports of the fuzzytrack package, read from its source with :mod:`ast`.

Every ``import`` and ``from ... import`` statement counts, those inside functions
included, and so does every string literal that is exactly the dotted name of one of
the package's modules (what ``importlib.import_module`` is given, directly or through
a table of command modules).  The source files are found from the installed package
(``fuzzytrack.controller.__file__`` and its siblings), wherever ``package-dir`` maps
them.

Run as a script, it prints the graph of subpackages (``--modules`` for the graph of
modules, ``--dot`` for Graphviz text)::

    python tests/import_graph.py
"""

from __future__ import annotations

import argparse
import ast
import importlib
import re
import sys
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "LAYERS",
    "PACKAGE",
    "Import",
    "find_cycles",
    "imports_in_source",
    "layer_of",
    "package_imports",
    "package_modules",
    "subpackage_graph",
    "subpackage_of",
]

#: The import package.
PACKAGE = "fuzzytrack"
#: The layers, lowest first: a module may import from its own layer or those before it.
LAYERS = ("controller", "proofs", "analysis", "reports")

_MODULE_NAME = re.compile(r"fuzzytrack(\.[A-Za-z_][A-Za-z0-9_]*)+")


@dataclass(frozen=True)
class Import:
    """One import of one module.

    Attributes
    ----------
    importer : str
        Dotted name of the importing module.
    line : int
        Line of the statement (or string literal) in the importer's file.
    target : str
        Dotted name of the module imported (for ``from X import y``, ``X.y`` when that
        is a module, else ``X``).
    names : tuple of str
        The names taken by ``from X import ...`` (empty for ``import X`` and strings).
    kind : str
        ``"import"``, ``"from"`` or ``"string"`` (a literal module name).
    """

    importer: str
    line: int
    target: str
    names: tuple[str, ...]
    kind: str

    @property
    def top(self) -> str:
        """The top-level name of the target (``numpy`` of ``numpy.typing``)."""
        return self.target.partition(".")[0]

    def where(self, files: Mapping[str, Path] | None = None) -> str:
        """``module (path:line)``, for failure messages.

        Parameters
        ----------
        files : mapping of str to Path, optional
            Source file of each module; the path is left out without it.

        Returns
        -------
        str
            Where the import stands.
        """
        path = files.get(self.importer) if files else None
        return f"{self.importer} ({path}:{self.line})" if path else f"{self.importer}:{self.line}"


def package_modules() -> dict[str, Path]:
    """Every module of the package and its source file.

    Returns
    -------
    dict of str to Path
        Dotted module name (a package by its own name, not ``.__init__``) -> file.
    """
    modules: dict[str, Path] = {}
    roots = {
        f"{PACKAGE}.{layer}": Path(importlib.import_module(f"{PACKAGE}.{layer}").__file__).parent
        for layer in LAYERS
    }
    for package, root in roots.items():
        for path in sorted(root.rglob("*.py")):
            modules[_module_name(package, path.relative_to(root))] = path
    api_root = Path(importlib.import_module(PACKAGE).__file__).parent
    layer_roots = set(roots.values())
    for path in sorted(api_root.rglob("*.py")):
        if not any(root in path.parents for root in layer_roots):
            modules.setdefault(_module_name(PACKAGE, path.relative_to(api_root)), path)
    return modules


def _module_name(package: str, relative: Path) -> str:
    parts = [package, *relative.with_suffix("").parts]
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports_in_source(
    source: str, module: str, known: Iterable[str], is_package: bool = False
) -> list[Import]:
    """Every import of one module's source.

    Parameters
    ----------
    source : str
        The module's Python source.
    module : str
        Its dotted name (resolves relative imports).
    known : iterable of str
        The package's module names: ``from X import y`` targets ``X.y`` when it is one,
        and only these count as string-literal imports.
    is_package : bool, optional
        Whether the source is a package's ``__init__`` (relative imports resolve from
        the package itself).

    Returns
    -------
    list of Import
        In the order of the source.
    """
    known = set(known)
    base = module.split(".") if is_package else module.split(".")[:-1]
    found: list[Import] = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [Import(module, node.lineno, a.name, (), "import") for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            parent = node.module or ""
            if node.level:
                prefix = base[: len(base) - node.level + 1]
                parent = ".".join([*prefix, parent] if parent else prefix)
            names = tuple(a.name for a in node.names)
            subs = [f"{parent}.{n}" for n in names if f"{parent}.{n}" in known]
            rest = tuple(n for n in names if f"{parent}.{n}" not in known)
            found += [Import(module, node.lineno, sub, (), "from") for sub in subs]
            if rest or not subs:
                found.append(Import(module, node.lineno, parent, rest, "from"))
        elif (
            isinstance(node, ast.Constant)
            and isinstance(node.value, str)
            and _MODULE_NAME.fullmatch(node.value)
            and node.value in known
        ):
            found.append(Import(module, node.lineno, node.value, (), "string"))
    return sorted(found, key=lambda imp: imp.line)


def package_imports(modules: Mapping[str, Path] | None = None) -> list[Import]:
    """Every import of every module of the package.

    Parameters
    ----------
    modules : mapping of str to Path, optional
        Module -> source file; :func:`package_modules` by default.

    Returns
    -------
    list of Import
        By module, in the order of each source.
    """
    modules = package_modules() if modules is None else modules
    found: list[Import] = []
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        found += imports_in_source(path.read_text(encoding="utf-8"), name, modules, is_package)
    return found


def layer_of(module: str) -> str | None:
    """The layer of a module of the package.

    Parameters
    ----------
    module : str
        Dotted module name.

    Returns
    -------
    str or None
        One of :data:`LAYERS`; ``"api"`` for the package itself (``fuzzytrack``,
        ``fuzzytrack.__main__``); None for a module outside the package.
    """
    parts = module.split(".")
    if parts[0] != PACKAGE:
        return None
    return parts[1] if len(parts) > 1 and parts[1] in LAYERS else "api"


def subpackage_of(module: str, packages: Iterable[str]) -> str:
    """The subpackage a module belongs to (a package belongs to itself).

    Parameters
    ----------
    module : str
        Dotted module name.
    packages : iterable of str
        The package's packages (names of ``__init__`` modules).

    Returns
    -------
    str
        ``fuzzytrack.analysis.regions`` of ``fuzzytrack.analysis.regions.certify``.
    """
    packages = set(packages)
    return module if module in packages else module.rpartition(".")[0]


def subpackage_graph(
    imports: Iterable[Import], modules: Mapping[str, Path]
) -> dict[str, dict[str, list[Import]]]:
    """The graph of subpackages: which imports lead from one to another.

    Parameters
    ----------
    imports : iterable of Import
        The package's imports (:func:`package_imports`).
    modules : mapping of str to Path
        Module -> source file (:func:`package_modules`).

    Returns
    -------
    dict
        Importing subpackage -> imported subpackage -> the imports that make the edge.
        Every subpackage is a key; imports within one subpackage and of modules outside
        the package are left out.
    """
    packages = {name for name, path in modules.items() if path.name == "__init__.py"}
    graph: dict[str, dict[str, list[Import]]] = {p: {} for p in sorted(packages)}
    for imp in imports:
        if imp.target not in modules and imp.target not in packages:
            continue
        source = subpackage_of(imp.importer, packages)
        target = subpackage_of(imp.target, packages)
        if source != target:
            graph.setdefault(source, {}).setdefault(target, []).append(imp)
    return graph


def find_cycles(graph: Mapping[str, Iterable[str]]) -> list[list[str]]:
    """The strongly connected components of more than one node (Tarjan).

    Parameters
    ----------
    graph : mapping of str to iterable of str
        Node -> nodes it has an edge to.

    Returns
    -------
    list of list of str
        Each component, sorted; empty when the graph has no cycle between two nodes.
    """
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for succ in graph.get(node, ()):
            if succ not in index:
                visit(succ)
                low[node] = min(low[node], low[succ])
            elif succ in on_stack:
                low[node] = min(low[node], index[succ])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                components.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return components


def _print_graph(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Print the import graph of fuzzytrack.")
    parser.add_argument("--modules", action="store_true", help="modules, not subpackages")
    parser.add_argument("--dot", action="store_true", help="Graphviz text")
    args = parser.parse_args(argv)
    modules = package_modules()
    imports = package_imports(modules)
    if args.modules:
        edges: dict[str, set[str]] = {name: set() for name in modules}
        for imp in imports:
            if imp.target in modules and imp.target != imp.importer:
                edges[imp.importer].add(imp.target)
    else:
        edges = {k: set(v) for k, v in subpackage_graph(imports, modules).items()}
    short = {name: name.removeprefix(f"{PACKAGE}.") for name in edges}
    if args.dot:
        print("digraph fuzzytrack {")
        for node in sorted(edges):
            for target in sorted(edges[node]):
                print(f'  "{short[node]}" -> "{short.get(target, target)}";')
        print("}")
    else:
        for node in sorted(edges):
            targets = ", ".join(short.get(t, t) for t in sorted(edges[node])) or "-"
            print(f"{short[node]} -> {targets}")
    for cycle in find_cycles(edges):
        print("cycle: " + " <-> ".join(short.get(n, n) for n in cycle), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(_print_graph())
