"""The house rules that code review alone would let slip: no module reads another object's private state,
imports flow one way (no circle), and exercises/ holds checkers only."""
import ast
import json
import re
from pathlib import Path

ROOT = Path(__file__).parents[1]
PACKAGE = ROOT / "tactile_tutorial"
STRINGS = re.compile(r"\"[^\"]*\"|'[^']*'")
ALLOWED = {("tactile_tutorial/learn/resume.py", f"model.{name}") for name in ("_last_obs", "_last_episode_starts",
                                                                         "_n_updates")}
"""SB3 keeps a run's place in its rollout stream in these and offers no public API to restore it:
``learn.resume``'s ``snapshot``/``restore`` are the one place that touches them, so a resumed run continues exactly."""
PRIVATE = re.compile(r"(?<![\w.])(?!self\b|cls\b)([A-Za-z_]\w*(?:\.\w+)*)\.(_[a-z]\w*)\b")


def sources():
    for path in sorted(PACKAGE.rglob("*.py")) + sorted((ROOT / "benchmarks").glob("*.py")):
        yield str(path.relative_to(ROOT)), path.read_text()
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        cells = json.loads(path.read_text())["cells"]
        yield str(path.relative_to(ROOT)), "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")


def test_no_code_reads_another_objects_private_attributes():
    offenders = []
    for name, text in sources():
        for line in text.splitlines():
            code = STRINGS.sub('""', line).split("#")[0]
            for base, attribute in PRIVATE.findall(code):
                if base.split(".")[0] in ("np", "mujoco", "os", "sys"):
                    continue
                if (name, f"{base}.{attribute}") not in ALLOWED:
                    offenders.append(f"{name}: {base}.{attribute}")
    assert not offenders, offenders


def module_imports():
    graph = {}
    for path in PACKAGE.rglob("*.py"):
        module = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
        targets = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("tactile_tutorial"):
                for alias in node.names:
                    sub = f"{node.module}.{alias.name}"
                    targets.add(sub if (ROOT / (sub.replace(".", "/") + ".py")).exists() else node.module)
            elif isinstance(node, ast.Import):
                targets |= {a.name for a in node.names if a.name.startswith("tactile_tutorial")}
        graph[module] = targets - {module}
    return graph


def test_imports_flow_one_way():
    graph = module_imports()
    graph.pop("tactile_tutorial")  # the package's face hands names on; it imports, nothing imports it back
    cycles, state = [], {}

    def visit(node, stack):
        state[node] = "open"
        for target in graph.get(node, ()):
            if target == "tactile_tutorial":
                continue
            if state.get(target) == "open":
                cycles.append(stack[stack.index(target):] + [target])
            elif target not in state:
                visit(target, stack + [target])
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    assert not cycles, cycles
    # the layers the README names: the env below evaluation below training below the lab's machinery
    order = ["grasp.env", "learn.evaluation", "learn.training", "lab.results", "lab.sweeps", "lab.cli"]
    for low, high in zip(order, order[1:]):
        assert f"tactile_tutorial.{low}" not in _reach(graph, f"tactile_tutorial.{low}") - {f"tactile_tutorial.{low}"}
        assert f"tactile_tutorial.{high}" not in _reach(graph, f"tactile_tutorial.{low}"), (low, high)


PARTS = ["basics", "touch", "show", "grasp", "learn", "exercises", "lab"]
"""the package's parts, lowest first: a module imports its own part and the parts below it, never one above
(``basics`` are the top-level modules: ``config``, ``checks``, ``seeds``, ``extras``, ``_gl``)."""


def part_of(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in PARTS else "basics"


def test_the_parts_import_downwards_only_and_nothing_imports_the_lab():
    graph = module_imports()
    face = graph.pop("tactile_tutorial")
    assert not any(part_of(t) == "lab" for t in face), f"the package's face imports the lab: {sorted(face)}"
    graph.pop("tactile_tutorial.__main__")   # `python -m tactile_tutorial` is the lab's command line
    upward = sorted(f"{m} -> {t}" for m, targets in graph.items() for t in targets if t != "tactile_tutorial"
                    and PARTS.index(part_of(t)) > PARTS.index(part_of(m)))
    assert not upward, upward
    assert {part_of(m) for m in graph} == set(PARTS), "every part holds modules"


def test_only_the_experiment_notebooks_import_the_lab():
    importers = []
    for name, text in sources():
        if name.startswith("notebooks/") and re.search(r"^\s*(from|import) tactile_tutorial\.lab\b", text, re.M):
            importers.append(Path(name).name[:2])
    assert set(importers) <= {"08", "10"}, importers


def test_an_old_flat_module_path_names_its_new_home():
    import importlib

    import tactile_tutorial

    for old, new in tactile_tutorial.MOVED.items():
        assert importlib.util.find_spec(f"tactile_tutorial.{new}") is not None, new
        for attempt in (lambda: importlib.import_module(f"tactile_tutorial.{old}"),
                        lambda: exec(f"from tactile_tutorial import {old}", {})):
            try:
                attempt()
            except ImportError as error:
                assert f"import tactile_tutorial.{new} instead" in str(error), error
            else:
                raise AssertionError(f"tactile_tutorial.{old} still imports")


def _reach(graph, start):
    seen, todo = set(), [start]
    while todo:
        node = todo.pop()
        for target in graph.get(node, ()):
            if target not in seen:
                seen.add(target)
                todo.append(target)
    return seen


def test_exercises_hold_checkers_only():
    for path in (PACKAGE / "exercises").glob("*.py"):
        if path.name == "checking.py":
            continue  # the checkers' shared machinery: report, compare, run_cases, scalar_judgement
        tree = ast.parse(path.read_text())
        classes = [n.name for n in tree.body if isinstance(n, ast.ClassDef)]
        assert not classes, f"{path.name} defines {classes}: analysis code belongs in the library"
        public = [n.name for n in tree.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")]
        for name in public:
            assert name.startswith("check_") or name.endswith(("_reference", "_solution")) or name in (
                "required_matrix", "mujoco_volume"), f"{path.name}: {name} is not a checker or a reference"
