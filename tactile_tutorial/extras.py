"""Optional dependencies: import one, or say exactly how to install it.

``pip install tactile_tutorial`` installs only the light core (MuJoCo, NumPy, Gymnasium, Matplotlib, mediapy,
imageio-ffmpeg, SciPy): enough for the pads, the sensors, rendering, the grasping env, the baselines and the
statistics. Training and evaluating PPO needs the ``train`` extra (stable-baselines3, torch, TensorBoard, and
tqdm with rich for the progress bar), declared in ``pyproject.toml``. The modules that need it import it
lazily, through :func:`require`, so that the core stays importable without it and a missing package fails
with a message that names the package, what it is for and the command that installs it, instead of a bare
``ModuleNotFoundError``::

    from tactile_tutorial.extras import require

    sb3 = require("stable_baselines3", purpose="training PPO")
    PPO = sb3.PPO

This module imports nothing outside the standard library.
"""
from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["EXTRAS", "PURPOSES", "MissingExtra", "install_command", "require"]

# Which extra provides which top-level module (for the message; ``require`` accepts any module).
EXTRAS: dict[str, str] = {
    "stable_baselines3": "train",
    "torch": "train",
    "tensorboard": "train",
    "tqdm": "train",
    "rich": "train",
    "jupyterlab": "notebooks",
    "ipykernel": "notebooks",
    "pytest": "dev",
    "nbmake": "dev",
    "nbformat": "dev",
    "nbclient": "dev",
    "ray": "cluster",
}

PINNED_COMMAND = "pip install -r environment.txt"

# What each extra is for, when the caller does not say.
PURPOSES: dict[str, str] = {
    "train": "training and evaluating PPO policies",
    "notebooks": "running the notebooks",
    "dev": "running the tests",
    "cluster": "running sweeps on a Ray cluster (sweep --backend ray)",
}


class MissingExtra(ImportError):
    """An optional dependency is not installed.

    ``name`` is the missing module, ``extra`` the extra that provides it, ``command`` the pip command that
    installs that extra and ``purpose`` what the module is needed for.
    """

    def __init__(self, message: str = "", *, name: str | None = None, extra: str = "train", purpose: str = ""):
        super().__init__(message, name=name)
        self.extra = extra
        self.purpose = purpose
        self.command = install_command(extra)


def install_command(extra: str) -> str:
    """The command that installs ``extra``: ``pip install "tactile_tutorial[train]"`` for ``"train"``."""
    return f'pip install "tactile_tutorial[{extra}]"'


def require(module: str, extra: str | None = None, purpose: str | None = None) -> ModuleType:
    """Import ``module`` and return it; if it is not installed, raise :class:`MissingExtra` saying how to get it.

    ``extra`` is the extra of ``pyproject.toml`` that provides it (by default the one :data:`EXTRAS` names, else
    ``"train"``); ``purpose`` says what it is needed for, e.g. ``"training PPO"``. ``MissingExtra`` is raised
    when the top-level package of ``module`` is not installed, or when it is but one of the extras' packages
    that it imports is not (stable_baselines3 without torch). Anything else missing (a submodule of an
    installed package, a package no extra provides) is a broken or mismatched install, not a missing extra,
    and its ``ModuleNotFoundError`` propagates unchanged.
    """
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as error:
        missing, top = error.name or "", module.split(".", 1)[0]
        own = missing == top
        if not (own or missing in EXTRAS):
            raise  # a submodule of an installed package, or a package no extra provides: a broken install
        extra = (extra or EXTRAS.get(top, "train")) if own else EXTRAS[missing]
        purpose = purpose or PURPOSES.get(extra, f"the {extra!r} extra's features")
        needed_by = "" if own else f" (imported by {module!r})"
        message = (
            f"tactile_tutorial needs the Python package {missing!r}{needed_by} for {purpose}, and it is not "
            f"installed. It comes with tactile_tutorial's {extra!r} extra:\n"
            f"    {install_command(extra)}\n"
            f"(in a clone of the repository: pip install \".[{extra}]\"), or, with the exact versions the project "
            f"is tested with, from the repository's root:\n"
            f"    {PINNED_COMMAND}"
        )
        raise MissingExtra(message, name=missing, extra=extra, purpose=purpose) from error
