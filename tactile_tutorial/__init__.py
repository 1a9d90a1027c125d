"""tactile_tutorial: simulate touch in MuJoCo and learn an adaptive grasp with PPO.

Importing the package first sets ``MUJOCO_GL=egl`` (unless you set it) so that rendering works headless.

Modules, in the order the notebooks meet them (``README.md`` lists them all, by layer):

- ``config``: the fast-mode switch and ``budget(full=..., fast=...)``; ``checks``: argument checks.
- ``pads``: taxel pads built with ``mujoco.MjSpec``; ``tactile``: sensor readings as tactile images.
- ``constraints``, ``contacts``: the paper's soft-constraint equation; contact affinity, forces, friction.
- ``rendering``, ``plots``: headless frames and taxels coloured by force; the notebooks' figures.
- ``sensors``: fingertip sensor designs, registered by name, and the features a policy reads; ``fidelity``: the
  standard indenter rig every design is scored on; ``sensor_comparison``: the designs' fidelity, cost and worth
  (notebook 09).
- ``objects``, ``hand``: the paper's test objects; the tactile hand (fingers and sensor from ``HandConfig``).
- The grasp task's parts: ``physics`` (named getters), ``schedule`` (phases), ``noise`` (pose noise, and the
  tactile sensing conditions ``TactileNoise``), ``observation`` (named slices), ``reward`` (raw terms x
  scales); ``grasp_env``, its Gymnasium face, registered as ``tactile_tutorial/TactileGrasp-v0``.
- ``recording``, ``rollout``: recorders (Gymnasium wrappers) and the one rollout; ``baselines``: scripted
  floor and ceiling policies.
- ``runs``: the run folder; ``seeds``: every seed range; ``statistics``; ``evaluation``: seeded evaluation,
  loading a trained policy; ``information``: the decoder baseline; ``learning_curves``: the paper's training
  phases and criterion.
- ``training``: PPO (stable-baselines3); ``results``: model cards and the tables; ``parallel``: seeded jobs in
  worker processes; ``sweeps``: grids of runs, locally or on Ray; ``cli``:
  ``python -m tactile_tutorial train | evaluate | reproduce | results | sweep``; ``extras``: optional dependencies.
- ``exercises``: checkers for the notebooks' exercises, one module per notebook.
"""
from tactile_tutorial import _gl  # noqa: F401  (must come before anything imports mujoco)
from tactile_tutorial import rendering  # noqa: F401  (lets mediapy find the bundled ffmpeg)
from tactile_tutorial import envs  # noqa: F401  (registers tactile_tutorial/TactileGrasp-v0)
from tactile_tutorial.config import budget, fast_mode
from tactile_tutorial.noise import TactileNoise
from tactile_tutorial.pads import TaxelPadConfig, add_taxel_pad, configure_for_taxels, pad_spec
from tactile_tutorial.tactile import TactileReader, add_sensor_noise, downsample, force_centroid, transform

__version__ = "0.1.0"
__all__ = [
    "TactileNoise", "TaxelPadConfig", "TactileReader", "add_sensor_noise", "add_taxel_pad", "budget",
    "configure_for_taxels", "downsample", "fast_mode", "force_centroid", "pad_spec", "transform",
]
