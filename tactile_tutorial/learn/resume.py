"""What a checkpoint keeps so that a killed run continues exactly, and which run folders ``train`` may resume.

``train`` (``learn.training``) checkpoints every ``TrainConfig.checkpoint_every`` steps. Beyond the weights, Adam
and the normalisation statistics, a run continues *exactly* only if it also gets back its place in SB3's stream
of rollouts (the last observations, the update count), every training env's physics and RNG mid-episode, the
torch, numpy and Python RNGs, the episode sums not yet logged and SB3's pending log values. ``snapshot`` and
``restore`` are the one place that reads and writes them; ``resumable_state`` decides what a folder holds.
"""
from __future__ import annotations

import os
import random
from collections import deque
from pathlib import Path

import numpy as np

from tactile_tutorial.extras import require
from tactile_tutorial.learn import runs
from tactile_tutorial.learn.records import recorded_step, same_run_config

STATS_WINDOW = 100
"""episodes SB3 averages its rollout/* log over (its default)."""


class RunExists(ValueError):
    """``train`` was pointed at a folder that holds a run it must not overwrite."""


def resumable_state(out: Path) -> dict | None:
    """The state of a run folder that can be resumed, None for an empty or new folder; refuses the rest."""
    legacy = [n for n in ("best.zip", "checkpoint.zip") if (out / n).exists()]
    if legacy:
        raise RunExists(f"{out} holds a run written by an older tactile_tutorial ({', '.join(legacy)}: SB3 zips, "
                        "which unpickle on load); convert it with `python -m tactile_tutorial convert "
                        f"{out}`, or train into a new folder, or pass overwrite=True (--overwrite) to start again")
    if not (out / runs.STATE).exists():
        if (out / runs.MODEL_CARD).exists():
            raise RunExists(f"{out} holds a model card but no {runs.STATE}: it is not a run this version can "
                            "resume; use a new folder or pass overwrite=True (--overwrite)")
        check_only_run_files(out, "train")
        runs.clear_run(out)  # logs of a run killed before its first checkpoint: nothing was committed
        return None
    state = runs.read_state(out)
    if not state.get("checkpoint") or "config" not in state:
        raise RunExists(f"{out} holds a finished run without a resumable checkpoint (a shipped or converted run); "
                        "use a new folder, or pass overwrite=True (--overwrite) to replace it")
    return state


def check_only_run_files(out: Path, what: str) -> None:
    """Refuse to write (``train``) or clear (``overwrite``) a folder holding files no run writes: it is not a run
    folder, and nothing in it is deleted."""
    foreign = runs.foreign_files(out)
    if foreign:
        shown = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5 else "")
        raise RunExists(f"{out} is not a run folder: it holds {shown}, which no run writes; {what} would "
                        "delete in it, so it is refused: train into a new or empty folder")


def cut_logs(out: Path, saved: dict) -> None:
    """Cut a resumed run's logs back to its checkpoint: each CSV to the rows it had then (``state["logs"]``),
    each TensorBoard file to its size then, and the TensorBoard files begun since removed (runs recorded before
    ``state["tensorboard"]`` keep theirs as they are)."""
    for name, rows in saved["logs"].items():
        if (out / name).exists():
            runs.keep_rows(out / name, rows)
    sizes = saved.get("tensorboard")
    if sizes is None:
        return
    for path in out.glob("events.out.tfevents.*"):
        if path.name not in sizes:
            path.unlink()
        elif path.stat().st_size > sizes[path.name]:
            os.truncate(path, sizes[path.name])


def tensorboard_sizes(out: Path, logger) -> dict:
    """The size of each TensorBoard file of ``out`` after flushing ``logger``'s writers: where ``cut_logs`` cuts
    them back to (SB3 flushes after every record it writes, so a size is always at a record's end)."""
    for output in logger.output_formats:
        if hasattr(output, "writer") and hasattr(output.writer, "flush"):
            output.writer.flush()
    return {p.name: p.stat().st_size for p in sorted(out.glob("events.out.tfevents.*"))}


def check_same_run(out: Path, saved: dict, asked: dict) -> None:
    """Refuse to resume ``saved`` (a run's state) with another recorded config ``asked``, naming the fields that
    differ; only ``total_steps`` may change (a longer run extends it)."""
    if same_run_config(saved["config"], asked, ignore=("total_steps",)):
        return
    before = {**saved["config"], "physics": recorded_step(saved["config"])}   # an old record is 2 ms
    differ = {k: (before.get(k), asked.get(k)) for k in sorted(set(asked) | set(before))
              if k != "total_steps" and before.get(k) != asked.get(k)}
    raise ValueError(f"{out} holds a run with another config ({', '.join(f'{k}: saved {a!r}, asked {b!r}' for k, (a, b) in differ.items())}); "
                     "use a new folder, the same config (only total_steps may change), or overwrite=True (--overwrite)")


def scalar_json(value):
    """A logger value as ``[type, value]``, so it is written back to progress.csv with the same text."""
    kind = type(value).__name__ if isinstance(value, np.generic) else ("int" if isinstance(value, int) else "float")
    return [kind, value.item() if isinstance(value, np.generic) else value]


def scalar(pair):
    """The logger value ``scalar_json`` recorded, of its own type."""
    kind, value = pair
    return getattr(np, kind)(value) if kind not in ("int", "float") else (int(value) if kind == "int" else float(value))


class ProgressCSV:
    """SB3's per-update log as ``progress.csv``, *appended* (SB3's own CSV writer erases the file when it
    opens it, so a resumed run lost its history). New keys rewrite the header (sorted, so the columns are the
    same in every process); values are written as SB3 writes them."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.keys = self.path.read_text().split("\n", 1)[0].split(",") if self.path.exists() and \
            self.path.stat().st_size else []

    def write(self, key_values, key_excluded, step=0):
        values = {k: v for k, v in key_values.items() if "csv" not in (key_excluded.get(k) or ())}
        extra = sorted(set(values) - set(self.keys))
        if extra:
            lines = self.path.read_text().splitlines()[1:] if self.path.exists() else []
            self.keys += extra
            runs.atomic_write_text(self.path, "".join(line + "\n" for line in
                                                      [",".join(self.keys)] + [row + "," * len(extra) for row in lines]))
        cells = []
        for key in self.keys:
            value = values.get(key)
            cells.append('"' + value.replace('"', '""') + '"' if isinstance(value, str) else
                         "" if value is None else str(value))
        with open(self.path, "a") as f:
            f.write(",".join(cells) + "\n")

    def close(self):
        pass


def restore_pending_log(logger, pending: dict) -> None:
    """Put the last update's ``train/*`` values, not yet dumped when the checkpoint was taken, back in SB3's logger."""
    for key, pair in pending.get("values", {}).items():
        logger.name_to_value[key] = scalar(pair)
        if key in pending["counts"]:
            logger.name_to_count[key] = pending["counts"][key]
        if key in pending["excluded"]:
            logger.name_to_excluded[key] = tuple(pending["excluded"][key] or ())


# SB3 keeps a run's place in its stream of rollouts in attributes it offers no public API for; these two
# functions are the one place that reads and writes them (the rest of the package never touches SB3's state).
def snapshot(model, base_envs, sums) -> tuple[dict, dict]:
    """What a resumed run needs beyond the weights: arrays (``resume.npz``) and JSON (``resume.json``)."""
    kind, keys, pos, has_gauss, gauss = np.random.get_state()
    arrays = {"last_obs": np.asarray(model._last_obs), "last_episode_starts": np.asarray(model._last_episode_starts),
              "numpy_keys": keys}
    logger = model.logger
    extra = {"num_timesteps": int(model.num_timesteps), "n_updates": int(model._n_updates),
             "numpy_rng": [kind, int(pos), int(has_gauss), float(gauss)], "python_rng": _jsonable(random.getstate()),
             "envs": [monitor.unwrapped.get_state() for monitor in base_envs],
             "monitor_rewards": [[float(r) for r in monitor.rewards] for monitor in base_envs],
             "episode_sums": sums, "ep_info_buffer": [{k: float(v) for k, v in e.items()} for e in model.ep_info_buffer],
             "ep_success_buffer": [bool(v) for v in model.ep_success_buffer],
             "logger": {"values": {k: scalar_json(v) for k, v in logger.name_to_value.items()},
                        "counts": dict(logger.name_to_count), "excluded": dict(logger.name_to_excluded)}}
    return arrays, extra


def restore(model, vecnorm, base_envs, saved, folder: Path) -> tuple[list, dict]:
    """Continue ``model`` from the checkpoint ``folder`` read with ``checkpoints.read(..., resume=True)`` (into
    ``saved``); returns the episode sums not yet logged and the pending log values (``restore_pending_log``).
    A checkpoint whose resume state does not fit the run (another number of envs) is refused by name."""
    torch = require("torch", purpose="resuming training")
    check_resume_state(saved, len(base_envs), folder)
    model.policy.load_state_dict(saved["policy"])
    model.policy.optimizer.load_state_dict(saved["optimizer"])
    if vecnorm is not None:
        saved["normalization"].restore(vecnorm)
    extra, arrays = saved["resume_json"], saved["resume_arrays"]
    model.num_timesteps, model._n_updates = extra["num_timesteps"], extra["n_updates"]
    model._last_obs, model._last_episode_starts = arrays["last_obs"], arrays["last_episode_starts"]
    for monitor, env_state, rewards in zip(base_envs, extra["envs"], extra["monitor_rewards"]):
        monitor.unwrapped.set_state(env_state)
        monitor.rewards, monitor.needs_reset = list(rewards), False
    model.ep_info_buffer = deque(extra["ep_info_buffer"], maxlen=STATS_WINDOW)
    model.ep_success_buffer = deque(extra["ep_success_buffer"], maxlen=STATS_WINDOW)
    kind, pos, has_gauss, gauss = extra["numpy_rng"]
    np.random.set_state((kind, arrays["numpy_keys"], pos, has_gauss, gauss))
    random.setstate(_tupled(extra["python_rng"]))
    torch.set_rng_state(saved["rng"]["torch"])
    return extra["episode_sums"], extra["logger"]


def check_resume_state(saved: dict, n_envs: int, folder: Path) -> None:
    """Refuse a checkpoint's resume state that is not one state per training env (``n_envs``) of the shapes
    ``snapshot`` writes, naming the file and the field."""
    from tactile_tutorial.learn.checkpoints import CheckpointError

    extra, arrays = saved["resume_json"], saved["resume_arrays"]
    if not isinstance(extra, dict):
        raise CheckpointError(f"{folder / 'resume.json'} is invalid: allowed: a JSON object, not {type(extra).__name__}")
    for key in ("envs", "monitor_rewards", "episode_sums"):
        if not isinstance(extra.get(key), list) or len(extra[key]) != n_envs:
            found = len(extra[key]) if isinstance(extra.get(key), list) else repr(extra.get(key))[:40]
            raise CheckpointError(f"{folder / 'resume.json'}: {key} holds {found} entries for a run of {n_envs} "
                                  "envs (n_envs): the checkpoint is not this run's; resume from another checkpoint "
                                  "or train again with overwrite")
    for key in ("last_obs", "last_episode_starts"):
        if key not in arrays or len(arrays[key]) != n_envs:
            raise CheckpointError(f"{folder / 'resume.npz'}: {key} is not one row per env of {n_envs} (n_envs)")
    for key in ("num_timesteps", "n_updates"):
        if not isinstance(extra.get(key), int) or isinstance(extra.get(key), bool) or extra[key] < 0:
            raise CheckpointError(f"{folder / 'resume.json'}: {key}={extra.get(key)!r} is invalid: allowed: an "
                                  "integer >= 0")


def _jsonable(value):
    return [_jsonable(v) for v in value] if isinstance(value, (tuple, list)) else value


def _tupled(value):
    return tuple(_tupled(v) for v in value) if isinstance(value, list) else value
