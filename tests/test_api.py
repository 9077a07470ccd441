"""Tests of the public API, ``import fuzzytrack as ft``."""

from __future__ import annotations

import inspect
import subprocess
import sys

import pytest

import fuzzytrack as ft


@pytest.mark.parametrize("name", [n for n in ft.__all__ if n != "__version__"])
def test_every_public_name_resolves_and_is_documented(name):
    value = getattr(ft, name)
    assert value.__name__ == name
    assert inspect.getdoc(value), f"ft.{name} has no docstring"
    module = sys.modules[value.__module__]
    assert name in getattr(module, "__all__", [name]), f"{value.__module__}.__all__ lacks {name}"


def test_an_unknown_name_is_an_attribute_error_naming_it():
    with pytest.raises(AttributeError, match="no attribute 'check_gainz'"):
        ft.check_gainz  # noqa: B018


def test_dir_lists_the_api():
    assert set(ft.__all__) <= set(dir(ft))


def test_importing_the_package_imports_none_of_the_science():
    code = "import sys, fuzzytrack; print(sorted({'numpy', 'sympy', 'scipy'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_version_is_a_string():
    assert isinstance(ft.__version__, str) and ft.__version__
