"""The README's commands and its Python API example are true."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _section(title: str) -> str:
    text = README.read_text(encoding="utf-8")
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## )", text, flags=re.M | re.S)
    assert match, f"README has no section {title!r}"
    return match.group(1)


def test_the_python_api_example_runs_and_draws_its_figures(tmp_path):
    blocks = re.findall(r"```python\n(.*?)```", _section("Python API"), flags=re.S)
    assert len(blocks) == 1
    env = os.environ | {"MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, "-c", blocks[0]], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[1] == "positive 'dtheta' turns left: its 'left' terms lie at positive values"
    assert lines[2] == "k > 0 everywhere: False"
    assert "lambda =" in lines[3]
    for name in ("paper.fis", "gain_map.png", "region.png", "circle.png"):
        assert (tmp_path / name).stat().st_size > 1000, name


@pytest.mark.parametrize("needle", ["fuzzytrack report", "pytest -q"])
def test_the_two_commands_are_there(needle):
    commands = re.findall(r"```sh\n(.*?)```", _section("Two commands"), flags=re.S)
    assert any(needle in c for c in commands)
