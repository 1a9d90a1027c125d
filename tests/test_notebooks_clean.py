"""Notebooks are committed without outputs and follow docs/notebook_style.md."""
import json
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


DIARY = re.compile(r"(?i)\bissues? \d+|\bissue's\b|\bwhen this was written\b|\bat the time of writing\b"
                   r"|\b(?:other|another) (?:jobs?|tests?|runs?) (?:shared|ran|running|were running)\b"
                   r"|\bsharing the cores\b|\bwould fail rather than go stale\b|\bused to be the shipped\b"
                   r"|\brather than go stale\b"
                   r"|\bthe shipped runs had then\b|\buntil issue\b|\bbefore issue\b")
"""the lab's diary: issue numbers, when a sentence was written, what else ran on the machine, developer notes.
A notebook speaks to a learner; the history is in docs/lab_log.md. (A reference to another project's issue,
"MuJoCo issue 1922", is a citation, not the diary.)"""


def diary_lines(text: str) -> list[str]:
    """The diary's phrases in ``text`` (a phrase broken over two lines counts too), with their context."""
    flat = re.sub(r"MuJoCo issue \d+", "", " ".join(text.split()))
    return [flat[max(0, m.start() - 40):m.end() + 40] for m in DIARY.finditer(flat)]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_a_notebook_keeps_no_lab_diary(path):
    cells = json.loads(path.read_text())["cells"]
    found = [f"cell {i}: {line}" for i, cell in enumerate(cells) for line in diary_lines("".join(cell["source"]))]
    assert not found, found


SWEEP_FILES = sorted((Path(__file__).parents[1] / "sweeps").glob("*.toml"))


@pytest.mark.parametrize("path", SWEEP_FILES, ids=lambda p: p.name)
def test_a_sweep_file_keeps_no_lab_diary(path):
    """Notebook 10 prints the sweep files: their comments say what a run is, not when it was decided."""
    assert not diary_lines(path.read_text())


def test_the_diary_check_finds_the_diary():
    for sentence in ("The runs shipped before issue 12 trained on every step", "In the shipped runs (when this was "
                     "written) the climb", "The PPO wall times were taken while other jobs shared the two cores",
                     "The issue's bar for the paper's mesh taxels", "the six runs that used to be the shipped ones",
                     "this cell would fail\nrather than go stale"):
        assert diary_lines(sentence), sentence
    assert not diary_lines("the weakness every MuJoCo tactile user meets (MuJoCo issue 1922)")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_tt_name_a_notebook_mentions_exists(path):
    """Prose and code alike: ``tt.X`` names a name the package exports (a module that moved to a part, such as
    ``tt.rendering``, is not one: the notebook imports it from its part)."""
    import tactile_tutorial

    text = "\n".join("".join(cell["source"]) for cell in json.loads(path.read_text())["cells"])
    missing = sorted({name for name in re.findall(r"\btt\.([A-Za-z_]\w*)", text) if not hasattr(tactile_tutorial, name)})
    assert not missing, missing


README = (Path(__file__).parents[1] / "README.md").read_text()


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_a_notebooks_run_time_is_the_readmes(path):
    """One measurement (`benchmarks/notebook_times.py`), stated the same in the notebook and in the README."""
    header = "".join(json.loads(path.read_text())["cells"][0]["source"])
    said = re.search(r"\*\*Run time\*\*: about (\d+ (?:s|min)) in fast mode and (\d+ (?:s|min)) in full mode", header)
    row = re.search(rf"\n\| {path.name[:2]} \| .*\| ([^|]*) \|\n", README)
    assert said and row, "the notebook's run-time line or its README row is missing"
    assert f"{said.group(1)} / {said.group(2)}" == row.group(1).strip()


# ------------------------------------------------------------------------- the parts and the core path
import ast
import importlib.util
import sys

_spec = importlib.util.spec_from_file_location("word_counts", Path(__file__).parents[1] / "benchmarks" / "word_counts.py")
word_counts = importlib.util.module_from_spec(_spec)
sys.modules["word_counts"] = word_counts
_spec.loader.exec_module(word_counts)

PARTS = {"00": "**Start here**", "01": "**Part I · The taxel in MuJoCo**", "02": "**Part I · The taxel in MuJoCo**",
         "03": "**Part I · The taxel in MuJoCo**", "04": "**Part I · The taxel in MuJoCo**",
         "05": "**Part II · The grasping task**", "06": "**Part II · The grasping task**",
         "07": "**Part III · Learning to grasp: the paper's experiment**",
         "08": "**Part III · Learning to grasp: the paper's experiment**",
         "09": "**Part IV · Beyond the paper**", "10": "**Part IV · Beyond the paper**"}
"""the part each notebook belongs to, as its first cell names it (docs/notebook_style.md, "The parts")."""
CORE_PATH_WORDS = 16_000
"""at most this many static words on the core path (00-08 outside optional sections; 30,528 before the parts were
marked, 15,373 after): a bound that keeps the path a student reads from growing back unnoticed."""


def test_every_notebook_has_a_part():
    assert sorted(PARTS) == sorted(p.name[:2] for p in NOTEBOOKS)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_the_first_cell_names_the_part_and_the_optional_sections(path):
    cells = json.loads(path.read_text())["cells"]
    header = "".join(cells[0]["source"])
    part_line = next((line for line in header.split("\n\n") if PARTS[path.name[:2]] in line), None)
    assert part_line, f"{path.name}: the first cell does not name its part {PARTS[path.name[:2]]}"
    for title in word_counts.optional_headings(path):
        number = re.match(r"(\d+(?:\.\d+)?b?)\.?\s", title)
        if number:                                   # a numbered optional section is listed in the part line
            assert f"§{number.group(1)}" in part_line, f"{path.name}: optional §{number.group(1)} not in {part_line!r}"


def _names(source: str) -> tuple[set, set]:
    """(defined, used) top-level names of a code cell (magics and shell lines dropped)."""
    source = "\n".join(line for line in source.splitlines() if not line.lstrip().startswith(("%", "!")))
    tree = ast.parse(source)
    defined, used = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            (defined if isinstance(node.ctx, (ast.Store, ast.Del)) else used).add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            defined.add(node.name)
            defined.update(a.arg for a in ast.walk(node.args) if isinstance(a, ast.arg))
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            defined.update((a.asname or a.name).split(".")[0] for a in node.names)
        elif isinstance(node, ast.arg):
            defined.add(node.arg)
    return defined, used


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_the_core_path_runs_without_the_optional_sections(path):
    """A reader who skips every optional section can run the rest: no core cell uses a name that only an optional
    cell defines."""
    cells = json.loads(path.read_text())["cells"]
    flags = word_counts.cell_flags(cells)
    code = [("".join(c["source"]), optional) for c, optional in zip(cells, flags) if c["cell_type"] == "code"]
    core_defined = set().union(*(_names(s)[0] for s, optional in code if not optional))
    only_optional = set().union(*(_names(s)[0] for s, optional in code if optional)) - core_defined
    needs = {name for s, optional in code if not optional for name in _names(s)[1] & only_optional}
    assert not needs, f"{path.name}: core cells use {sorted(needs)}, defined only in optional sections"


def test_the_core_path_stays_short():
    words = word_counts.core_path_words()
    assert words <= CORE_PATH_WORDS, f"the core path holds {words:,} words; the bound is {CORE_PATH_WORDS:,}"


def test_the_readme_states_the_core_path_words():
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    stated = re.search(r"about ([\d,]+) words of prose", readme)
    assert stated, "the README's notebooks section states the core path's words"
    stated, words = int(stated.group(1).replace(",", "")), word_counts.core_path_words()
    assert abs(stated - words) <= 150, f"the README says about {stated:,}; benchmarks/word_counts.py counts {words:,}"
