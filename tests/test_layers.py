"""The package's structure: the layer rule, no cycles between subpackages, controller on numpy.

The layers, lowest first: ``fuzzytrack.controller`` <- ``fuzzytrack.proofs`` <-
``fuzzytrack.analysis`` <- ``fuzzytrack.reports``.  A module imports only from its own
layer or those before it, imports inside functions included; ``fuzzytrack`` itself (the
public API) may import anything, but nothing inside the layers imports its names.  The
imports are read by :mod:`import_graph` (``python tests/import_graph.py`` prints the graph).
"""

from __future__ import annotations

import sys

import pytest
from import_graph import (
    LAYERS,
    find_cycles,
    imports_in_source,
    layer_of,
    package_imports,
    package_modules,
    subpackage_graph,
)

#: Third-party top-level modules the controller may import (besides the standard library).
CONTROLLER_THIRD_PARTY = frozenset({"numpy"})
#: The one controller module that may import more: the compiled kernel's loops, whose
#: import is optional (the engine falls back to numpy without it).
CONTROLLER_OPTIONAL = {"fuzzytrack.controller.kernel_jit": frozenset({"numba"})}


@pytest.fixture(scope="module")
def modules():
    return package_modules()


@pytest.fixture(scope="module")
def imports(modules):
    return package_imports(modules)


def layer_violations(imports, modules) -> list[str]:
    """One line per import that breaks the layer rule, naming the module and line."""
    rank = {layer: i for i, layer in enumerate(LAYERS)}
    found = []
    for imp in imports:
        source, target = layer_of(imp.importer), layer_of(imp.target)
        if source in (None, "api") or target is None:
            continue
        if target == "api":
            found.append(
                f"{imp.where(modules)}: imports {', '.join(imp.names) or imp.target} "
                f"from the package's __init__ ({imp.target})"
            )
        elif rank[target] > rank[source]:
            found.append(
                f"{imp.where(modules)}: {source} imports {imp.target} ({target} is above it)"
            )
    return found


def test_the_package_is_found_with_every_layer(modules):
    layers = {layer_of(name) for name in modules}
    assert layers == {*LAYERS, "api"}
    assert len(modules) > 50  # the whole package, not one folder of it
    assert all(path.is_file() for path in modules.values())


def test_no_module_imports_upward(imports, modules):
    found = layer_violations(imports, modules)
    assert not found, "imports against the layer rule:\n" + "\n".join(found)


def test_no_cycle_between_subpackages(imports, modules):
    graph = subpackage_graph(imports, modules)
    cycles = find_cycles(graph)
    lines = []
    for cycle in cycles:
        lines.append(" <-> ".join(cycle))
        for source in cycle:
            for target in cycle:
                for imp in graph[source].get(target, []):
                    lines.append(f"  {imp.where(modules)}: {source} -> {imp.target}")
    assert not cycles, "import cycles between subpackages:\n" + "\n".join(lines)


def test_controller_imports_only_numpy_and_the_standard_library(imports, modules):
    allowed = CONTROLLER_THIRD_PARTY | set(sys.stdlib_module_names) | {"fuzzytrack"}
    found = [
        f"{imp.where(modules)}: imports {imp.target}"
        for imp in imports
        if layer_of(imp.importer) == "controller"
        and imp.top not in allowed | CONTROLLER_OPTIONAL.get(imp.importer, frozenset())
    ]
    assert not found, "controller imports beyond numpy and the standard library:\n" + "\n".join(
        found
    )


# The checker itself, on made-up sources: each rule must catch what it is for.

KNOWN = {
    "fuzzytrack",
    "fuzzytrack.controller",
    "fuzzytrack.controller.fis",
    "fuzzytrack.analysis",
    "fuzzytrack.analysis.regions",
    "fuzzytrack.analysis.regions.certify",
    "fuzzytrack.analysis.surface",
    "fuzzytrack.analysis.surface.gain",
    "fuzzytrack.reports",
    "fuzzytrack.reports.output",
}

UPWARD = '''\
"""A controller module that reaches up."""
import numpy as np
from fuzzytrack.controller import fis


def late():
    from fuzzytrack.reports.output import write
    import importlib
    return importlib.import_module("fuzzytrack.analysis.surface.gain"), write


from fuzzytrack import __version__
from . import fis as again
'''


def test_the_checker_finds_imports_inside_functions_strings_and_relative_ones():
    found = imports_in_source(UPWARD, "fuzzytrack.controller.tracking", KNOWN)
    targets = [(imp.line, imp.target, imp.kind) for imp in found]
    assert targets == [
        (2, "numpy", "import"),
        (3, "fuzzytrack.controller.fis", "from"),
        (7, "fuzzytrack.reports.output", "from"),
        (8, "importlib", "import"),
        (9, "fuzzytrack.analysis.surface.gain", "string"),
        (12, "fuzzytrack", "from"),
        (13, "fuzzytrack.controller.fis", "from"),
    ]
    violations = layer_violations(found, {})
    assert violations == [
        "fuzzytrack.controller.tracking:7: controller imports fuzzytrack.reports.output "
        "(reports is above it)",
        "fuzzytrack.controller.tracking:9: controller imports fuzzytrack.analysis.surface.gain "
        "(analysis is above it)",
        "fuzzytrack.controller.tracking:12: imports __version__ from the package's __init__ "
        "(fuzzytrack)",
    ]


def test_the_checker_finds_a_cycle_between_subpackages():
    certify = "from fuzzytrack.analysis.surface.gain import g\n"
    gain = "def f():\n    from fuzzytrack.analysis.regions import certify\n"
    found = imports_in_source(certify, "fuzzytrack.analysis.regions.certify", KNOWN)
    found += imports_in_source(gain, "fuzzytrack.analysis.surface.gain", KNOWN)
    leaves = {"fuzzytrack.controller.fis", "fuzzytrack.reports.output"} | {
        imp.importer for imp in found
    }
    files = {name: _FakePath(name not in leaves) for name in KNOWN}
    graph = subpackage_graph(found, files)
    assert find_cycles(graph) == [["fuzzytrack.analysis.regions", "fuzzytrack.analysis.surface"]]
    assert find_cycles({"a": ["b"], "b": ["c"], "c": []}) == []


class _FakePath:
    """Stands in for a source file: a package's is ``__init__.py``."""

    def __init__(self, is_package: bool) -> None:
        self.name = "__init__.py" if is_package else "module.py"
