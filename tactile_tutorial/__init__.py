"""tactile_tutorial: simulate touch in MuJoCo and learn an adaptive grasp with PPO.

Importing the package first sets ``MUJOCO_GL=egl`` (unless you set it) so that rendering works headless.

The library's folders are the book's parts (``README.md``, "Layout", draws the tree):

- ``touch``: the taxel in MuJoCo (notebooks 01-04): pads, tactile images, the constraint equation, contacts,
  sensor designs and their fidelity rig.
- ``grasp``: the grasping task (05-06): objects, the hand, the task's parts and ``TactileGraspEnv``, registered as
  ``tactile_tutorial/TactileGrasp-v0``; the one ``rollout``; scripted baselines.
- ``learn``: learning to grasp and the paper's experiment (07-08): PPO training, run records, checkpoints,
  evaluation, statistics, learning curves, the decoder baseline.
- ``show``: rendering and plots.
- ``lab``: the experiment machinery (the CLI, results tables, sweeps, worker pools), which nothing above imports.

Beside them the basics: ``config`` (the fast-mode switch, ``budget``), ``checks`` (argument checks), ``seeds``
(every seed range), ``extras`` (optional dependencies), and ``exercises`` (the notebooks' checkers).
Each imports only what is above it in this list's order (basics < touch < show < grasp < learn < lab).
"""
import importlib.abc
import sys

from tactile_tutorial import _gl  # noqa: F401  (must come before anything imports mujoco)
from tactile_tutorial import show  # noqa: F401  (show.rendering lets mediapy find the bundled ffmpeg)
from tactile_tutorial import touch, grasp, learn  # noqa: F401  (grasp registers tactile_tutorial/TactileGrasp-v0)
from tactile_tutorial.config import budget, fast_mode
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.hand import HandConfig
from tactile_tutorial.grasp.noise import TactileNoise
from tactile_tutorial.touch.pads import TaxelPadConfig, add_taxel_pad, configure_for_taxels, pad_spec
from tactile_tutorial.touch.tactile import TactileReader, add_sensor_noise, downsample, force_centroid, transform

__version__ = "0.2.0"
__all__ = [
    "HandConfig", "TactileGraspEnv", "TactileNoise", "TaxelPadConfig", "TactileReader", "add_sensor_noise",
    "add_taxel_pad", "budget", "configure_for_taxels", "downsample", "fast_mode", "force_centroid", "pad_spec",
    "transform",
]

MOVED = {
    "pads": "touch.pads", "tactile": "touch.tactile", "constraints": "touch.constraints",
    "contacts": "touch.contacts", "sensors": "touch.sensors", "fidelity": "touch.fidelity",
    "objects": "grasp.objects", "hand": "grasp.hand", "physics": "grasp.physics", "schedule": "grasp.schedule",
    "noise": "grasp.noise", "observation": "grasp.observation", "reward": "grasp.reward", "grasp_env": "grasp.env",
    "envs": "grasp", "baselines": "grasp.baselines", "rollout": "grasp.rollout", "recording": "grasp.recording",
    "training": "learn.training", "evaluation": "learn.evaluation", "statistics": "learn.statistics",
    "learning_curves": "learn.learning_curves", "information": "learn.information",
    "checkpoints": "learn.checkpoints", "runs": "learn.runs", "sensor_comparison": "learn.sensor_comparison",
    "rendering": "show.rendering", "plots": "show.plots", "results": "lab.results", "sweeps": "lab.sweeps",
    "cli": "lab.cli", "parallel": "lab.parallel",
}
"""the flat modules of version 0.1 and where each lives since 0.2 (an old import fails with this path named)."""


def moved_message(old: str) -> str:
    part, _, name = MOVED[old].rpartition(".")
    example = f"from tactile_tutorial.{part} import {name}" if part else f"import tactile_tutorial.{name}"
    return (f"tactile_tutorial.{old} moved in tactile_tutorial 0.2: import tactile_tutorial.{MOVED[old]} instead "
            f"(`{example}`; README.md, \"Layout\", lists every module)")


class _MovedModules(importlib.abc.MetaPathFinder):
    """Refuses ``import tactile_tutorial.<old flat module>`` with an ``ImportError`` that names the new path."""

    def find_spec(self, fullname, path=None, target=None):
        package, _, old = fullname.partition(".")
        if package == __name__ and old in MOVED:
            raise ImportError(moved_message(old), name=fullname)  # not ModuleNotFoundError: `from tactile_tutorial import old` would hide it
        return None


if not any(isinstance(finder, _MovedModules) for finder in sys.meta_path):
    sys.meta_path.insert(0, _MovedModules())


def __getattr__(name: str):
    if name in MOVED:
        raise AttributeError(moved_message(name))
    raise AttributeError(f"module 'tactile_tutorial' has no attribute {name!r}")
