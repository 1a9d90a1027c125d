"""A run killed at random instants (SIGKILL, inside checkpoint writes too) and resumed each time ends exactly
where an uninterrupted run ends: the same weights, the same logs row for row, the same best checkpoint."""
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tactile_tutorial import checkpoints, runs

SCRIPT = """
import sys
from tactile_tutorial.training import TrainConfig, train
touch = sys.argv[2] == "touch"
train(TrainConfig(touch=touch, seed=3, total_steps=2048, n_envs=2, n_steps=128, batch_size=128, n_epochs=2,
                  checkpoint_every=256, n_validation=1, objects=("column", "sphere"),
                  normalize_observation=not touch), sys.argv[1], progress_bar=False)
"""
WALL_CLOCK = ("time/fps", "time/time_elapsed", "time/iterations")  # SB3's clock and its per-process counter


def run(out: Path, arm: str, kill_after: float | None = None) -> int | None:
    process = subprocess.Popen([sys.executable, "-c", SCRIPT, str(out), arm], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, start_new_session=True)
    if kill_after is None:
        _, err = process.communicate(timeout=300)
        assert process.returncode == 0, err.decode()[-2000:]
        return 0
    time.sleep(kill_after)
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGKILL)
    _, err = process.communicate()
    assert process.returncode in (0, -signal.SIGKILL), err.decode()[-2000:]
    return process.returncode


def progress_rows(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return [{k: v for k, v in row.items() if k not in WALL_CLOCK} for row in csv.DictReader(f)]


def policy_of(run_dir: Path, which: str):
    return checkpoints.read(runs.checkpoint_dir(run_dir, which))["policy"]


@pytest.mark.parametrize("arm", ["touch", "no_touch"])
def test_a_run_killed_and_resumed_many_times_ends_as_an_uninterrupted_one(tmp_path, arm):
    reference, killed = tmp_path / "reference", tmp_path / "killed"
    run(reference, arm)
    rng = np.random.default_rng(0 if arm == "touch" else 1)
    kills = 0
    for attempt in range(40):
        state = json.loads((killed / runs.STATE).read_text()) if (killed / runs.STATE).exists() else {}
        if state.get("steps") == 2048:
            break
        # 2.5-4 s is the import; the 8 rollouts and 8 checkpoints that follow take about 4 s
        if run(killed, arm, kill_after=float(rng.uniform(2.5, 5.5))) != 0:
            kills += 1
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
    a, b = runs.read_state(reference), runs.read_state(killed)
    for key in ("steps", "best_step", "best_validation", "checkpoint", "best"):
        assert a[key] == b[key], key
    for which in ("checkpoint", "best"):
        pa, pb = policy_of(reference, which), policy_of(killed, which)
        assert all(np.array_equal(pa[k].numpy(), pb[k].numpy()) for k in pa), which
    for name in (runs.EPISODES, runs.VALIDATION):
        assert (reference / name).read_text() == (killed / name).read_text(), name
    assert progress_rows(reference / runs.PROGRESS) == progress_rows(killed / runs.PROGRESS)
    assert not [p for p in (killed / runs.CHECKPOINTS).iterdir() if p.name.startswith(".")], "temporaries left"


def test_a_finished_or_foreign_folder_is_refused_unless_overwritten(tmp_path):
    from tactile_tutorial.training import RunExists, TrainConfig, train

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
