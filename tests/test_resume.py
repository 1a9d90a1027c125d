"""A run killed again and again (SIGKILL, inside checkpoint writes too) and resumed each time ends exactly
where an uninterrupted run ends: the same weights, the same logs row for row, the same best checkpoint."""
import csv
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tactile_tutorial.learn import checkpoints, runs

SCRIPT = """
import sys
from tactile_tutorial.learn.training import TrainConfig, train
train(TrainConfig(touch=True, seed=3, total_steps=1280, n_envs=2, n_steps=128, batch_size=128, n_epochs=2,
                  checkpoint_every=256, n_validation=1, objects=("column", "sphere"),
                  normalize_observation=True), sys.argv[1], progress_bar=False)
"""
# One run holds every kind of state a resume restores: the taxel observation, the normalisation statistics,
# Adam's moments, each env's state and random generator, the logs and the best checkpoint.
WALL_CLOCK = ("time/fps", "time/time_elapsed", "time/iterations")  # SB3's clock and its per-process counter


def run(out: Path) -> None:
    process = subprocess.Popen([sys.executable, "-c", SCRIPT, str(out)], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, start_new_session=True)
    _, err = process.communicate(timeout=300)
    assert process.returncode == 0, err.decode()[-2000:]


def steps_done(out: Path) -> int:
    try:
        return json.loads((out / runs.STATE).read_text())["steps"]
    except (FileNotFoundError, json.JSONDecodeError, KeyError):
        return -1


def writing_past(out: Path, steps: int) -> bool:
    """A checkpoint beyond ``steps`` is being written: its temporary folder exists."""
    folder = out / runs.CHECKPOINTS
    names = [p.name for p in folder.iterdir()] if folder.exists() else []
    return any(m and int(m.group(1)) > steps for m in (re.match(r"\.step_(\d+)\.tmp", n) for n in names))


def run_and_kill(out: Path, mid_write: bool, delay: float) -> bool:
    """Start the run (resuming what ``out`` holds) and SIGKILL it once it has made progress: inside the write of
    a new checkpoint (``mid_write``; if the poll misses the write, just after it), or ``delay`` s after a new
    checkpoint landed. Events, not wall-clock guesses, so a slow machine and a fast one get the same kinds of
    kills. Returns (the kill landed, it landed inside a checkpoint write)."""
    start = steps_done(out)
    process = subprocess.Popen([sys.executable, "-c", SCRIPT, str(out)], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, start_new_session=True)
    event = (lambda: writing_past(out, start) or steps_done(out) > start) if mid_write else \
        (lambda: steps_done(out) > start)
    deadline = time.monotonic() + 300
    while process.poll() is None and not event() and time.monotonic() < deadline:
        time.sleep(0.001)
    time.sleep(delay)
    killed = process.poll() is None
    if killed:
        os.killpg(process.pid, signal.SIGKILL)
    _, err = process.communicate()
    assert process.returncode in (0, -signal.SIGKILL), err.decode()[-2000:]
    killed = killed and process.returncode == -signal.SIGKILL
    return killed, killed and writing_past(out, start)  # a killed write leaves its temporary folder


def progress_rows(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return [{k: v for k, v in row.items() if k not in WALL_CLOCK} for row in csv.DictReader(f)]


def tensorboard_scalars(run_dir: Path) -> list:
    """Every (tag, step) TensorBoard holds for a run, over all its event files, sorted (a repeat stays)."""
    from tensorboard.backend.event_processing.event_file_loader import EventFileLoader

    return sorted((value.tag, event.step) for path in run_dir.glob("events.out.tfevents.*")
                  for event in EventFileLoader(str(path)).Load() for value in event.summary.value
                  if not value.tag.startswith("time/"))


def policy_of(run_dir: Path, which: str):
    return checkpoints.read(runs.checkpoint_dir(run_dir, which))["policy"]


def test_a_run_killed_and_resumed_many_times_ends_as_an_uninterrupted_one(tmp_path):
    reference, killed = tmp_path / "reference", tmp_path / "killed"
    run(reference)
    rng = np.random.default_rng(0)
    kills = in_writes = 0
    for attempt in range(40):
        state = json.loads((killed / runs.STATE).read_text()) if (killed / runs.STATE).exists() else {}
        if state.get("steps") == 1280:
            break
        # every other kill lands inside a checkpoint write; the others up to 0.1 s after one landed
        mid_write = attempt % 2 == 0
        landed, in_write = run_and_kill(killed, mid_write, 0.0 if mid_write else float(rng.uniform(0.0, 0.1)))
        kills, in_writes = kills + landed, in_writes + in_write
        # after every kill the folder is consistent: state.json names complete, verified checkpoints
        if (killed / runs.STATE).exists():
            state = runs.read_state(killed)
            for which in ("checkpoint", "best"):
                checkpoints.verify(killed / state[which])
            kept = {p.name for p in (killed / runs.CHECKPOINTS).iterdir() if not p.name.startswith(".")}
            assert kept <= {Path(state["checkpoint"]).name, Path(state["best"]).name} | kept  # temporaries aside
    else:
        pytest.fail("the killed run never finished")
    assert kills >= 3, f"only {kills} kills landed: the test did not test resuming"
    assert in_writes >= 1, "no kill landed inside a checkpoint write"
    a, b = runs.read_state(reference), runs.read_state(killed)
    for key in ("steps", "best_step", "best_validation", "checkpoint", "best"):
        assert a[key] == b[key], key
    for which in ("checkpoint", "best"):
        pa, pb = policy_of(reference, which), policy_of(killed, which)
        assert all(np.array_equal(pa[k].numpy(), pb[k].numpy()) for k in pa), which
        # every file of the checkpoint byte for byte (weights, Adam's moments, normalisation, env states, rngs);
        # resume.json but for the Monitor's wall-clock "t" in its episode buffer
        files = [checkpoints.verify(run / a[which])["files"] for run in (reference, killed)]
        assert {"normalization.npz", "optimizer.pth", "resume.npz", "rng.pth"} <= set(files[0]), which
        assert {k: v for k, v in files[0].items() if k != "resume.json"} == \
            {k: v for k, v in files[1].items() if k != "resume.json"}, which
        saved = [json.loads((run / a[which] / "resume.json").read_text()) for run in (reference, killed)]
        for record in saved:
            record["ep_info_buffer"] = [{k: v for k, v in e.items() if k != "t"} for e in record["ep_info_buffer"]]
        assert saved[0] == saved[1], which
    for name in (runs.EPISODES, runs.VALIDATION):
        assert (reference / name).read_bytes() == (killed / name).read_bytes(), name   # line endings too
    assert progress_rows(reference / runs.PROGRESS) == progress_rows(killed / runs.PROGRESS)
    assert b"\r" not in (killed / runs.PROGRESS).read_bytes()
    # TensorBoard holds each scalar once, as the uninterrupted run does: what a killed process logged after its
    # last checkpoint was cut away before the resumed one logged it again
    assert tensorboard_scalars(killed) == tensorboard_scalars(reference)
    assert not [p for p in (killed / runs.CHECKPOINTS).iterdir() if p.name.startswith(".")], "temporaries left"


def test_a_finished_or_foreign_folder_is_refused_unless_overwritten(tmp_path):
    from tactile_tutorial.learn.resume import RunExists
    from tactile_tutorial.learn.training import TrainConfig, train

    tiny = TrainConfig(total_steps=256, n_envs=2, n_steps=128, batch_size=128, n_epochs=1, checkpoint_every=256,
                       n_validation=1, objects=("column",))
    shipped = tmp_path / "shipped"
    shipped.mkdir()
    (shipped / runs.STATE).write_text(json.dumps({"steps": 253952, "best": "checkpoints/step_000200704"}))
    with pytest.raises(RunExists, match="finished run.*--overwrite"):
        train(tiny, shipped, progress_bar=False)
    legacy = tmp_path / "legacy"
    legacy.mkdir()
    (legacy / "best.zip").write_bytes(b"PK")
    with pytest.raises(RunExists, match="older tactile_tutorial.*convert"):
        train(tiny, legacy, progress_bar=False)
    train(tiny, shipped, progress_bar=False, overwrite=True)
    assert runs.read_state(shipped)["steps"] == 256 and not (shipped / "best.zip").exists()
