"""Part II of the book, the grasping task (notebooks 05-06).

- ``objects``: the paper's test objects (matched mass and volume); ``hand``: the tactile hand, its fingers and
  fingertip sensor from ``HandConfig``.
- The task's parts: ``physics`` (named getters over the simulation), ``schedule`` (the phases), ``noise`` (pose
  noise, and the tactile sensing conditions), ``observation`` (named slices), ``reward`` (raw terms x scales).
- ``env``: ``TactileGraspEnv``, the task's Gymnasium face, registered here as ``tactile_tutorial/TactileGrasp-v0``.
- ``recording`` and ``rollout``: recorders (Gymnasium wrappers) and the one rollout; ``baselines``: the scripted
  floor and ceiling policies.

It imports the package's basics and ``touch``, never ``learn``.
"""
import gymnasium

from tactile_tutorial.grasp import (baselines, env, hand, noise, objects, observation, physics,  # noqa: F401
                                    recording, reward, rollout, schedule)

ENV_ID = "tactile_tutorial/TactileGrasp-v0"
"""``gymnasium.make(ENV_ID, object="sphere", touch=False)`` after ``import tactile_tutorial``."""

if ENV_ID not in gymnasium.registry:
    # the env ends itself (terminated) at the end of its phase schedule, so no TimeLimit wrapper is added
    gymnasium.register(id=ENV_ID, entry_point="tactile_tutorial.grasp.env:TactileGraspEnv")
