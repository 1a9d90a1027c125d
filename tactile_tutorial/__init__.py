"""tactile_tutorial: simulate touch in MuJoCo and learn an adaptive grasp with PPO.

Importing the package first sets ``MUJOCO_GL=egl`` (unless you set it) so that rendering works headless.

Modules, in the order the notebooks meet them:

- ``config``: the fast-mode switch and ``budget(full=..., fast=...)``.
- ``pads``: taxel pads built with ``mujoco.MjSpec``.
- ``tactile``: sensor readings as tactile images; downsampling, transforms, noise.
- ``constraints``: the paper's soft-constraint equation from MuJoCo's arrays.
- ``contacts``: contact affinity, contact forces and friction.
- ``rendering``: headless frames, taxels coloured by force, a rendering check.
- ``objects``: the paper's matched-mass, matched-volume test objects.
- ``hand``: the three-fingered tactile hand (after the Robotiq 3-Finger Gripper).
- ``grasp_env``: the grasping task as a Gymnasium env, registered as ``tactile_tutorial/TactileGrasp-v0``.
- ``baselines``: scripted floor (trust the estimate) and ceiling (oracle) policies.
- ``information``: the information bound, what each arm's observation is worth before any RL.
- ``training``: PPO (stable-baselines3) with checkpoints, resume, logs and the convergence criterion.
- ``evaluation``: seeded evaluation, Wilson intervals, the arms' comparison, the paper's table.
- ``plots``: the notebooks' figures; ``cli``: ``python -m tactile_tutorial train | evaluate | reproduce | results``.
- ``exercises``: checkers for the notebooks' exercises, one module per notebook.
"""
from tactile_tutorial import _gl  # noqa: F401  (must come before anything imports mujoco)
from tactile_tutorial import rendering  # noqa: F401  (lets mediapy find the bundled ffmpeg)
from tactile_tutorial import envs  # noqa: F401  (registers tactile_tutorial/TactileGrasp-v0)
from tactile_tutorial.config import budget, fast_mode
from tactile_tutorial.pads import TaxelPadConfig, add_taxel_pad, configure_for_taxels, pad_spec
from tactile_tutorial.tactile import TactileReader, add_sensor_noise, downsample, force_centroid, transform

__version__ = "0.1.0"
__all__ = [
    "TaxelPadConfig", "TactileReader", "add_sensor_noise", "add_taxel_pad", "budget", "configure_for_taxels",
    "downsample", "fast_mode", "force_centroid", "pad_spec", "transform",
]
