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
- ``read_json(path)``: a record read bounded (``read_bounded``: a regular file of at most ``MAX_RECORD``
  bytes, so a link to ``/dev/zero`` or a huge file is refused, not read).
- ``check_state``, ``check_card``, ``check_manifest``: a run's ``state.json``, ``model_card.json`` and a
  checkpoint's ``manifest.json`` against their schemas, where they are read (``runs.read_state``,
  ``runs.read_model_card``, ``checkpoints.verify``): a file of the wrong shape is refused naming the file and the
  field, before anything uses it (or allocates what it asks for: ``net_arch`` is bounded by ``MAX_LAYER``).
"""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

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


# ------------------------------------------------------------------------------------------------ schemas

MAX_RECORD = 16 << 20
"""bytes a run's JSON record may hold (a shipped model card, the largest, holds under 300 KB)."""


def read_bounded(path: str | Path, limit: int = MAX_RECORD) -> bytes:
    """A file's bytes, refused by name if it is not a regular file (a device, ``/dev/zero`` behind a link) or
    holds more than ``limit`` bytes: a record is read whole only when it is of a record's size."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path} is invalid: allowed: a regular file (it is {'a folder' if path.is_dir() else 'not a file'})")
    with open(path, "rb") as f:
        data = f.read(limit + 1)
    if len(data) > limit:
        raise ValueError(f"{path} is invalid: over {limit} bytes; allowed: a record of at most {limit} bytes")
    return data


def read_json(path: str | Path, limit: int = MAX_RECORD):
    """A JSON file, bounded (``read_bounded``), or a named error if it is not JSON."""
    try:
        return json.loads(read_bounded(path, limit))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path} is not valid JSON ({exc})") from None



class RecordError(ValueError):
    """A run's record (``state.json``, ``model_card.json``, a checkpoint's ``manifest.json``) that is not of its
    schema; the message names the file and the field."""


MAX_LAYER, MAX_LAYERS = 4096, 8
"""the widest hidden layer and the most layers a ``net_arch`` may ask for (the shipped runs: 2 x 128; the
bounds keep a policy near 120 M parameters at most, so a doctored file cannot make torch allocate gigabytes)."""
LOG_STD_RANGE = (-20.0, 2.0)
"""``log_std_init`` a policy may start from: exp(2) = 7.4 is already a standard deviation seven times the action
range [-1, 1]; beyond it sampled actions and their log-probabilities overflow."""


def _int(low=0, high=None):
    return (lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= low and (high is None or v <= high),
            f"an integer >= {low}" + (f" and <= {high}" if high is not None else ""))


def _number(low=-math.inf, high=math.inf):
    return (lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and low <= v <= high,
            "a finite number" + (f" in [{low:g}, {high:g}]" if math.isfinite(low) or math.isfinite(high) else ""))


def _of(kind, what):
    return (lambda v: isinstance(v, kind) and not isinstance(v, bool), what)


def _list_of(item, what, low=1, high=None):
    check, _ = item
    return (lambda v: isinstance(v, list) and low <= len(v) <= (high or len(v)) and all(check(x) for x in v), what)


def _optional(rule):
    check, what = rule
    return (lambda v: v is None or check(v), f"{what}, or null")


_CHECKPOINT_PATH = (lambda v: isinstance(v, str) and v.startswith("checkpoints/step_") and "/" not in v[12:]
                    and ".." not in v, "a checkpoint folder of the run, 'checkpoints/step_...'")
_SHA256 = (lambda v: isinstance(v, str) and len(v) == 64 and all(c in "0123456789abcdef" for c in v),
           "a sha256: 64 hexadecimal digits")
_COUNTS = (lambda v: isinstance(v, dict) and all(isinstance(k, str) and _int()[0](n) for k, n in v.items()),
           "an object of names to integers >= 0")

CONFIG_SCHEMA = {
    "touch": (False, (lambda v: isinstance(v, bool), "true or false")),
    "seed": (False, _int()),
    "total_steps": (False, _int(1)),
    "n_envs": (False, _int(1, 1024)),
    "net_arch": (False, _list_of(_int(1, MAX_LAYER), f"a list of 1 to {MAX_LAYERS} layer widths, each 1 to {MAX_LAYER}",
                                 1, MAX_LAYERS)),
    "log_std_init": (False, _number(*LOG_STD_RANGE)),
    "env_kwargs": (False, _of(dict, "an object of env arguments")),
}
"""the kinds of the recorded ``TrainConfig`` fields a reader uses (the rest is checked by ``TrainConfig`` when a
run is trained); a checkpoint's manifest must hold the ones its policy is rebuilt from (``POLICY_FIELDS``)."""
POLICY_FIELDS = ("net_arch", "log_std_init")

STATE_SCHEMA = {
    "steps": (False, _int()),
    "config": (False, _of(dict, "the run's TrainConfig as an object")),
    "checkpoint": (False, _optional(_CHECKPOINT_PATH)),
    "best": (False, _optional(_CHECKPOINT_PATH)),
    "best_step": (False, _int()),
    "best_validation": (False, _number()),
    "wall_time": (False, _number(0.0)),
    "logs": (False, _COUNTS),
    "tensorboard": (False, _COUNTS),
    "versions": (False, _of(dict, "an object of package versions")),
}

CARD_SCHEMA = {
    "arm": (True, (lambda v: v in ("touch", "no_touch"), "'touch' or 'no_touch'")),
    "seed": (True, _int()),
    "steps": (True, _int()),
    "checkpoint": (True, _CHECKPOINT_PATH),
    "sha256": (True, _SHA256),
    "config": (True, _of(dict, "the run's TrainConfig as an object")),
    "evaluation": (False, _of(dict, "an object")),
    "test": (False, _of(dict, "an object")),
}

MANIFEST_SCHEMA = {
    "step": (True, _int()),
    "config": (True, _of(dict, "the run's TrainConfig as an object")),
    "observation_shape": (True, _list_of(_int(1, 1 << 16), "a list of 1 to 3 sizes, each 1 to 65536", 1, 3)),
    "action_shape": (True, _list_of(_int(1, 1 << 10), "a list of one size, 1 to 1024", 1, 1)),
    "files": (True, (lambda v: isinstance(v, dict) and all(isinstance(k, str) and _SHA256[0](d) for k, d in v.items()),
                     "an object of file names to sha256 digests")),
}


def check_fields(record, schema: dict, where: str) -> dict:
    """``record`` if it is a JSON object holding ``schema``'s fields ({field: (required, (check, allowed))}), each
    of its kind; else ``RecordError`` naming ``where`` (the file), the field, its value and what is allowed."""
    if not isinstance(record, dict):
        raise RecordError(f"{where} is invalid: allowed: a JSON object, not a {type(record).__name__}")
    for name, (required, (check, allowed)) in schema.items():
        if name not in record:
            if required:
                raise RecordError(f"{where}: {name} is missing; allowed: {allowed}")
        elif not check(record[name]):
            raise RecordError(f"{where}: {name}={_short(record[name])} is invalid: allowed: {allowed}")
    return record


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def check_config(config, where: str, required=()) -> dict:
    """A recorded ``TrainConfig`` (``config`` of a state, card or manifest) against ``CONFIG_SCHEMA``, holding
    the ``required`` fields."""
    schema = {name: (name in required, rule) for name, (_, rule) in CONFIG_SCHEMA.items()}
    return check_fields(config, schema, f"{where}: config")


def check_state(state, where: str) -> dict:
    """A run's ``state.json`` against ``STATE_SCHEMA`` (and its config); ``where`` names the file."""
    check_fields(state, STATE_SCHEMA, where)
    if "config" in state:                          # every recorded TrainConfig names its arm
        check_config(state["config"], where, ("touch",))
    return state


def check_card(card, where: str) -> dict:
    """A run's ``model_card.json`` against ``CARD_SCHEMA`` (and its config)."""
    check_fields(card, CARD_SCHEMA, where)
    check_config(card["config"], where, ("touch",))
    return card


def check_manifest(manifest, where: str) -> dict:
    """A checkpoint's ``manifest.json`` against ``MANIFEST_SCHEMA`` (and its config)."""
    check_fields(manifest, MANIFEST_SCHEMA, where)
    check_config(manifest["config"], where, POLICY_FIELDS)
    return manifest
