"""What a run's record means: the one module that reads a recorded config.

A run records its ``TrainConfig`` as JSON (``TrainConfig.to_json``) in ``state.json``, in every checkpoint's
manifest and in its model card. A record is read here and nowhere else:

- ``physics_step(env_kwargs)``: the physics step ``{"timestep": s, "frame_skip": n}`` that env arguments give at
  this version's defaults; a record keeps it under ``"physics"``, so the record still says what the run trained
  at after a default changes. ``recorded_step(record)`` reads it back (``LEGACY_STEP`` for a record older than
  the key).
- ``with_legacy_fields(record)``: a record with every field it predates filled in as it trained
  (``LEGACY_FIELDS``), never with today's default.
- ``run_env_kwargs(record)`` and ``run_env(record)``: the env the run trained in, at its own physics step.
- ``same_run_config(a, b)``: whether two records train the same run.
"""
from __future__ import annotations

import dataclasses

from tactile_tutorial.grasp.env import TactileGraspEnv, control_substeps
from tactile_tutorial.grasp.hand import HandConfig
from tactile_tutorial.grasp.objects import OBJECT_NAMES

LEGACY_STEP = {"timestep": 0.002, "frame_skip": 20}
"""the physics step of a run recorded before runs recorded theirs (no ``"physics"`` in its config): 2 ms x 20
substeps, the only default there was until then."""

LEGACY_FIELDS = {"fold_idle_prefix": False, "mask_ignored_actions": False}
"""fields added after runs were recorded without them, with the value those runs trained with (a run's record
lacks a field it predates): read a record through ``with_legacy_fields``."""


def physics_step(env_kwargs: dict) -> dict:
    """``{"timestep": s, "frame_skip": n}``: the physics step and substeps per control step that these env
    arguments give at this version's defaults (``HandConfig.timestep``, ``grasp.env.control_substeps``)."""
    hand = env_kwargs.get("hand")
    hand = HandConfig() if hand is None else HandConfig.from_dict(hand)
    return {"timestep": float(hand.timestep), "frame_skip": control_substeps(hand.timestep, env_kwargs.get("frame_skip"))}


def recorded_step(record: dict) -> dict:
    """The physics step a recorded config (``TrainConfig.to_json``, e.g. ``state.json``'s) trained at:
    its ``"physics"``, or ``LEGACY_STEP`` for a record written before runs kept it."""
    return dict(record.get("physics") or LEGACY_STEP)


def with_legacy_fields(record: dict) -> dict:
    """A recorded config (``TrainConfig.to_json``) with every field it predates filled in as it trained
    (``LEGACY_FIELDS``)."""
    return {**LEGACY_FIELDS, **record}


def run_env_kwargs(record: dict) -> dict:
    """The env arguments that rebuild a recorded run's env (its config from ``state.json``, a model card or a
    checkpoint): its own, with the physics step it trained at written in (``hand.timestep``, ``frame_skip``),
    so that a run meets its own physics whatever this version's default step is."""
    step = recorded_step(record)
    env = dict(record.get("env_kwargs", {}))
    hand = env.get("hand")
    env["hand"] = (dataclasses.replace(hand, timestep=step["timestep"]) if isinstance(hand, HandConfig)
                   else {**(hand or {}), "timestep": step["timestep"]})
    env["frame_skip"] = step["frame_skip"]
    return env


def run_env(record: dict, objects=OBJECT_NAMES, touch: bool | None = None, **overrides) -> TactileGraspEnv:
    """The env a recorded run trained in (``run_env_kwargs``), over ``objects`` (by default every object, as
    evaluation plays them), observing the taxels as the run did unless ``touch`` says otherwise; ``overrides``
    replace env arguments (a noise level, tactile noise)."""
    touch = record["touch"] if touch is None else touch
    return TactileGraspEnv(object=list(objects), touch=touch, **{**run_env_kwargs(record), **overrides})


def same_run_config(a: dict, b: dict, ignore=()) -> bool:
    """Whether two recorded configs (``TrainConfig.to_json``) train the same run: equal field by field (but
    ``ignore``), their env arguments compared with the physics step each trained at written in
    (``run_env_kwargs``): a record without ``"physics"`` is 2 ms x 20 (``LEGACY_STEP``)."""
    def plain(record: dict) -> dict:
        return {**{k: v for k, v in with_legacy_fields(record).items() if k not in ignore and k != "physics"},
                "env_kwargs": run_env_kwargs(record)}

    return plain(a) == plain(b)
