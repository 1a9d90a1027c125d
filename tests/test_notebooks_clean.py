"""Notebooks are committed without outputs and follow docs/notebook_style.md."""
import re
from pathlib import Path

import nbformat
import pytest

NOTEBOOKS = sorted((Path(__file__).parents[1] / "notebooks").glob("[0-9][0-9]_*.ipynb"))
REQUIRED = ["Objectives", "Prerequisites", "Run time", "**Question", "**Answer", "Recap"]


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 1


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_committed_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    dirty = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and (c.outputs or c.execution_count)]
    assert not dirty, f"{path.name}: cells {dirty} have outputs; clear them before committing"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_follows_the_notebook_shape(path):
    nb = nbformat.read(path, as_version=4)
    text = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    missing = [word for word in REQUIRED if word not in text]
    assert not missing, f"{path.name} lacks {missing}"
    solutions = [c for c in nb.cells if "solution" in c.metadata.get("tags", [])]
    assert solutions and all(c.metadata["jupyter"]["source_hidden"] for c in solutions)
    assert any("assert" in c.source for c in solutions), "a solution cell asserts its checker passes"
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "import tactile_tutorial" in code.split("import mujoco")[0], "import tactile_tutorial before mujoco"
    sets_gl = re.search(r"environ\[.MUJOCO_GL.\]\s*=|setdefault\(\s*.MUJOCO_GL|%env\s+MUJOCO_GL|putenv", code)
    assert not sets_gl, "never set MUJOCO_GL in a cell: the package sets it before mujoco is imported"
