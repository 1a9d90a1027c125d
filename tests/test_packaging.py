"""What `pip install .` promises: every import the package makes is declared in pyproject.toml (the ones at a
module's top level by the core, so that `import tactile_tutorial` and everything it can import work without
any extra), the pinned environment.txt satisfies those declarations, and a missing optional package fails
with `extras.MissingExtra`, naming the package, its extra and the command that installs it.

The files are read at test time, so a module added to the package is checked as soon as it exists."""
import ast
import functools
import importlib.metadata
import re
import sys
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

from tactile_tutorial import extras
from tactile_tutorial.extras import MissingExtra, require

ROOT = Path(__file__).parents[1]
PACKAGE = ROOT / "tactile_tutorial"
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]

# Import names whose distribution is named differently, for when the distribution is not installed here
# (importlib.metadata.packages_distributions() covers the installed ones).
DISTRIBUTION_OF = {
    "imageio_ffmpeg": "imageio-ffmpeg", "stable_baselines3": "stable-baselines3", "PIL": "pillow",
    "IPython": "ipython", "yaml": "pyyaml", "sklearn": "scikit-learn", "cv2": "opencv-python",
}


def requirement_names(requirements: list[str]) -> set[str]:
    """Canonical distribution names of requirement strings, without this package's own self-references."""
    names = {canonicalize_name(Requirement(r).name) for r in requirements}
    return names - {canonicalize_name(PROJECT["name"])}


CORE = requirement_names(PROJECT["dependencies"])
EXTRAS = {extra: requirement_names(reqs) for extra, reqs in PROJECT["optional-dependencies"].items()}
DECLARED = CORE.union(*EXTRAS.values())


@functools.cache
def installed_distributions() -> dict[str, list[str]]:
    return importlib.metadata.packages_distributions()


def distributions(module: str) -> set[str]:
    """The canonical names of the distributions that can provide top-level module ``module``."""
    installed = installed_distributions().get(module, [])
    return {canonicalize_name(d) for d in installed} | {canonicalize_name(DISTRIBUTION_OF.get(module, module))}


def _guarded(handlers: list[ast.ExceptHandler]) -> bool:
    """Whether a try's handlers catch a failed import (the import inside it is optional)."""
    for handler in handlers:
        names = handler.type.elts if isinstance(handler.type, ast.Tuple) else [handler.type]
        if handler.type is None or any(isinstance(n, ast.Name) and n.id in
                                       ("ImportError", "ModuleNotFoundError", "Exception") for n in names):
            return True
    return False


def imports(tree: ast.Module, top_level_only: bool) -> set[str]:
    """Top-level module names of the absolute imports in ``tree``.

    With ``top_level_only``, only those that run when the module is imported: not inside a function (a lazy
    import) unless the module calls that function at its top level (``rendering`` calls
    ``use_bundled_ffmpeg()``, which imports imageio_ffmpeg), and not inside a ``try`` that catches
    ``ImportError`` (an optional one). Class bodies and module-level ``if`` blocks run at import, so their
    imports count."""
    functions = {node.name: node for node in tree.body if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))}
    found, entered = set(), set()

    def visit(node: ast.AST) -> None:
        if top_level_only and isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            return
        if top_level_only and isinstance(node, ast.Try) and _guarded(node.handlers):
            for child in node.orelse + node.finalbody:  # these run whether or not the guarded import failed
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
        elif (top_level_only and isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
              and node.func.id in functions and node.func.id not in entered):
            entered.add(node.func.id)  # a function the module runs while it is imported
            for statement in functions[node.func.id].body:
                visit(statement)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def third_party(names: set[str]) -> set[str]:
    return {n for n in names if n not in sys.stdlib_module_names and n not in ("__future__", "tactile_tutorial")}


def package_files() -> list[Path]:
    files = sorted(PACKAGE.rglob("*.py"))
    assert len(files) > 10, "the package's modules were not found"
    return files


def undeclared(top_level_only: bool, allowed: set[str]) -> dict[str, set[str]]:
    """{file: third-party modules it imports that no distribution in ``allowed`` provides}."""
    problems = {}
    for path in package_files():
        tree = ast.parse(path.read_text(), filename=str(path))
        missing = {m for m in third_party(imports(tree, top_level_only)) if not distributions(m) & allowed}
        if missing:
            problems[str(path.relative_to(ROOT))] = missing
    return problems


def test_every_top_level_import_is_a_core_dependency():
    """`import tactile_tutorial` (and of any of its modules) works with `pip install .` alone, no extra."""
    assert undeclared(top_level_only=True, allowed=CORE) == {}, (
        "these modules are imported at the top level of a package file but are not in pyproject.toml's "
        "[project] dependencies: declare them there, or import them lazily with tactile_tutorial.extras.require")


def test_every_import_anywhere_is_declared_by_the_core_or_an_extra():
    assert undeclared(top_level_only=False, allowed=DECLARED) == {}, (
        "these modules are imported (lazily) by a package file but pyproject.toml declares them nowhere")


def test_the_core_is_the_light_set_and_training_is_an_extra():
    assert CORE >= {"mujoco", "numpy", "gymnasium", "matplotlib", "mediapy", "imageio-ffmpeg", "scipy"}
    assert not CORE & {"torch", "stable-baselines3", "tensorboard", "jupyterlab"}, "the core must stay light"
    assert EXTRAS["train"] >= {"stable-baselines3", "torch", "tensorboard", "tqdm", "rich"}
    # the notebooks train and load policies, and the tests run the notebooks
    assert "tactile_tutorial[train]" in PROJECT["optional-dependencies"]["notebooks"]
    assert "tactile_tutorial[notebooks]" in PROJECT["optional-dependencies"]["dev"]


def test_torch_in_the_train_extra_is_the_tested_cpu_release():
    """A range could pick a later release whose default wheel pulls GBs of CUDA libraries."""
    (torch,) = [Requirement(r) for r in PROJECT["optional-dependencies"]["train"] if r.startswith("torch")]
    assert str(torch.specifier) == "==2.13.0"
    assert torch.specifier.contains("2.13.0+cpu")


def test_environment_txt_pins_satisfy_the_declared_bounds():
    pins = {}
    for line in (ROOT / "environment.txt").read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line and not line.startswith("-"):
            requirement = Requirement(line)
            (spec,) = requirement.specifier
            assert spec.operator == "==", line
            pins[canonicalize_name(requirement.name)] = spec.version
    assert "-e ." in (ROOT / "environment.txt").read_text().splitlines()
    declared = PROJECT["dependencies"] + [r for reqs in PROJECT["optional-dependencies"].values() for r in reqs]
    for text in declared:
        requirement = Requirement(text)
        name = canonicalize_name(requirement.name)
        if name == canonicalize_name(PROJECT["name"]):
            continue
        assert name in pins, f"{text} is declared in pyproject.toml but not pinned in environment.txt"
        assert requirement.specifier.contains(pins[name], prereleases=True), (
            f"environment.txt pins {name}=={pins[name]}, outside pyproject.toml's {text}")


# --- extras.require --------------------------------------------------------------------------------------


def test_require_returns_an_installed_module():
    import json

    assert require("json") is json
    assert require("numpy.linalg").__name__ == "numpy.linalg"


def test_require_of_a_missing_module_says_what_to_install():
    with pytest.raises(MissingExtra) as caught:
        require("no_such_module_xyz", purpose="testing the message")
    error = caught.value
    message = str(error)
    assert isinstance(error, ImportError)
    assert "'no_such_module_xyz'" in message and "testing the message" in message
    assert "'train' extra" in message
    assert 'pip install "tactile_tutorial[train]"' in message
    assert "pip install -r environment.txt" in message
    assert (error.name, error.extra, error.command) == (
        "no_such_module_xyz", "train", 'pip install "tactile_tutorial[train]"')
    assert isinstance(error.__cause__, ModuleNotFoundError)


def test_require_names_the_extra_asked_for():
    with pytest.raises(MissingExtra, match=re.escape('pip install "tactile_tutorial[notebooks]"')):
        require("no_such_module_xyz.sub", extra="notebooks")


class Uninstalled:
    """A meta-path finder that makes top-level packages look not installed, as in a core-only install."""

    def __init__(self, *names: str):
        self.names = set(names)

    def find_spec(self, name, path=None, target=None):
        top = name.split(".")[0]
        if top in self.names:
            raise ModuleNotFoundError(f"No module named {top!r}", name=top)
        return None


def uninstall(monkeypatch, *names: str) -> None:
    for loaded in [m for m in sys.modules if m.split(".")[0] in names]:
        monkeypatch.delitem(sys.modules, loaded)
    monkeypatch.setattr(sys, "meta_path", [Uninstalled(*names), *sys.meta_path])


def test_a_core_only_install_gets_missing_extra_for_stable_baselines3(monkeypatch):
    uninstall(monkeypatch, "stable_baselines3")
    with pytest.raises(ModuleNotFoundError):
        import stable_baselines3  # noqa: F401  (the simulation works)
    with pytest.raises(MissingExtra) as caught:
        require("stable_baselines3.common.monitor")
    assert caught.value.name == "stable_baselines3" and caught.value.extra == "train"
    assert "training and evaluating PPO" in str(caught.value)


def test_an_extra_missing_beneath_an_installed_package_is_named(monkeypatch, tmp_path):
    (tmp_path / "fake_rl_xyz.py").write_text("import torch\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    uninstall(monkeypatch, "torch")
    with pytest.raises(MissingExtra, match=r"'torch' \(imported by 'fake_rl_xyz'\)") as caught:
        require("fake_rl_xyz")
    assert caught.value.extra == extras.EXTRAS["torch"] == "train"
    monkeypatch.delitem(sys.modules, "fake_rl_xyz", raising=False)


def test_a_broken_install_is_not_disguised_as_a_missing_extra(monkeypatch, tmp_path):
    (tmp_path / "fake_broken_xyz.py").write_text("import no_such_dependency_xyz\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(ModuleNotFoundError) as caught:
        require("fake_broken_xyz")
    assert not isinstance(caught.value, MissingExtra)
    monkeypatch.delitem(sys.modules, "fake_broken_xyz", raising=False)
    with pytest.raises(ModuleNotFoundError) as caught:
        require("numpy.no_such_submodule_xyz")
    assert not isinstance(caught.value, MissingExtra)


def test_extras_imports_only_the_standard_library():
    tree = ast.parse((PACKAGE / "extras.py").read_text())
    assert third_party(imports(tree, top_level_only=False)) == set()
