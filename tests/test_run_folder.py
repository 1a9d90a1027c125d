"""A run folder is never clobbered: one writer at a time (an OS lock a killed process cannot leave stuck), a
folder that is not a run is refused with nothing deleted, a finished run is left byte for byte, a resume state
that does not fit the run is refused by name, and a resumed run's logs keep one line ending and no repeats."""
import hashlib
import json
import shlex
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tactile_tutorial.lab.cli import main
from tactile_tutorial.learn import checkpoints, runs
from tactile_tutorial.learn.resume import RunExists
from tactile_tutorial.learn.training import TrainConfig, train

ROOT = Path(__file__).parents[1]
TINY = dict(total_steps=256, n_envs=2, n_steps=128, batch_size=128, n_epochs=1, checkpoint_every=256,
            n_validation=1, objects=("column",))


def train_args(steps: int, out) -> list[str]:
    """``python -m tactile_tutorial train`` arguments of TINY's run, ``steps`` long, into ``out``."""
    return ["train", "--touch", "on", "--seed", "0", "--steps", str(steps), "--n-envs", "2", "--n-steps", "128",
            "--batch-size", "128", "--n-epochs", "1", "--checkpoint-every", "256", "--n-validation", "1",
            "--objects", "column", "--out", str(out), "--no-progress"]



def tree(folder: Path) -> dict:
    """Every file below ``folder`` with the sha256 of its bytes."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def holder(folder: Path) -> subprocess.Popen:
    """Another process that holds ``folder``'s lock until it is killed."""
    script = ("import sys, time\nfrom tactile_tutorial.learn import runs\nwith runs.locked(sys.argv[1]):\n"
              "    print('held', flush=True)\n    time.sleep(120)\n")
    process = subprocess.Popen([sys.executable, "-c", script, str(folder)], stdout=subprocess.PIPE, text=True)
    assert process.stdout.readline().strip() == "held"
    return process


def test_a_second_writer_is_refused_by_name_and_a_killed_one_leaves_no_stale_lock(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    other = holder(out)
    try:
        with pytest.raises(runs.RunBusy, match="being written by another process"):
            train(TrainConfig(touch=True, seed=0, **TINY), out, progress_bar=False)
        with pytest.raises(SystemExit, match="being written by another process"):
            main(train_args(256, out))
        assert list(out.iterdir()) == []                              # refused before anything was written
    finally:
        other.send_signal(signal.SIGKILL)
        other.wait()
    train(TrainConfig(touch=True, seed=0, **TINY), out, progress_bar=False)   # the kernel freed the lock
    assert runs.read_state(out)["steps"] == 256


def test_two_trains_at_once_one_is_refused_and_the_logs_are_single(tmp_path):
    out = tmp_path / "run"
    command = [sys.executable, "-m", "tactile_tutorial", *train_args(8192, out)]   # ~20 s: the second starts meanwhile
    first = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not (out / runs.EPISODES).exists() and first.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)                                                # the first is training
    second = subprocess.run(command, capture_output=True, text=True, timeout=120)
    _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err[-2000:]
    assert second.returncode == 1 and "being written by another process" in second.stderr, second.stderr[-2000:]
    rows = (out / runs.EPISODES).read_bytes().splitlines()[1:]
    state = runs.read_state(out)
    assert state["steps"] == 8192 and len(rows) == state["logs"][runs.EPISODES] == len(set(rows)) > 0


def test_a_folder_that_is_not_a_run_is_refused_and_nothing_in_it_is_deleted(tmp_path, capsys):
    folder = tmp_path / "mine"
    (folder / "checkpoints").mkdir(parents=True)
    (folder / "notes.txt").write_text("my notes")
    (folder / "checkpoints" / "mine.ckpt").write_text("my own checkpoint")
    (folder / runs.PROGRESS).write_text("my own progress\n")
    before = tree(folder)
    for extra in ([], ["--overwrite"]):
        with pytest.raises(SystemExit, match="is not a run folder: it holds checkpoints/mine.ckpt, notes.txt"):
            main(train_args(256, folder) + extra)
        assert tree(folder) == before
    with pytest.raises(RunExists, match="not a run folder"):
        train(TrainConfig(touch=True, seed=0, **TINY), folder, progress_bar=False, overwrite=True)
    assert tree(folder) == before


@pytest.mark.parametrize("out, message", [
    ("", "--out '' is invalid: allowed: the path of a folder"),
    ("/dev/null", "'/dev/null' is invalid: /dev/null exists and is not a folder"),
    ("{file}/sub", "exists and is not a folder"),
    ("{file}", "exists and is not a folder"),
])
def test_an_out_that_cannot_be_a_folder_is_refused_by_name(tmp_path, out, message):
    file = tmp_path / "a_file"
    file.write_text("x")
    with pytest.raises(SystemExit, match=message.replace("(", r"\(").replace(")", r"\)")):
        main(train_args(256, out.format(file=file)))
    assert file.read_text() == "x"


def test_nothing_to_do_leaves_a_copy_of_a_shipped_run_byte_for_byte(tmp_path, capsys):
    shipped = ROOT / "assets" / "checkpoints" / "touch_seed0"
    copy = tmp_path / "touch_seed0"
    shutil.copytree(shipped, copy)
    before = tree(copy)
    command = shlex.split(runs.read_model_card(copy)["command"])
    assert command[:4] == ["python", "-m", "tactile_tutorial", "train"]
    args = command[3:]
    args[args.index("--out") + 1] = str(copy)
    main(args + ["--no-progress"])
    assert "is complete at 120320 steps: nothing to do" in capsys.readouterr().out
    assert tree(copy) == before                                         # not a byte, not a new file


def reseal(folder: Path, name: str) -> None:
    """Rewrite a checkpoint's manifest digest of ``name`` (what a hostile or careless edit would do)."""
    manifest = json.loads((folder / checkpoints.MANIFEST).read_text())
    manifest["files"][name] = hashlib.sha256((folder / name).read_bytes()).hexdigest()
    (folder / checkpoints.MANIFEST).write_text(json.dumps(manifest))


def test_a_resume_state_of_the_wrong_size_is_refused_by_name(tmp_path):
    out = tmp_path / "run"
    train(TrainConfig(touch=True, seed=0, **TINY), out, progress_bar=False)
    folder = runs.checkpoint_dir(out, "checkpoint")
    extra = json.loads((folder / "resume.json").read_text())
    extra["envs"] = extra["envs"][:1]                                  # 1 of the run's 2 env states
    (folder / "resume.json").write_text(json.dumps(extra))
    reseal(folder, "resume.json")
    with pytest.raises(checkpoints.CheckpointError, match=r"resume.json: envs holds 1 entries for a run of 2 envs"):
        train(TrainConfig(touch=True, seed=0, **{**TINY, "total_steps": 512}), out, progress_bar=False)
    assert runs.read_state(out)["steps"] == 256                        # nothing was trained on it


def test_a_resumed_run_keeps_one_line_ending_per_log(tmp_path):
    out = tmp_path / "run"
    train(TrainConfig(touch=True, seed=0, **TINY), out, progress_bar=False)
    train(TrainConfig(touch=True, seed=0, **{**TINY, "total_steps": 512}), out, progress_bar=False)
    for name, ending in ((runs.EPISODES, b"\r\n"), (runs.VALIDATION, b"\r\n"), (runs.PROGRESS, b"\n")):
        lines = (out / name).read_bytes().splitlines(keepends=True)
        assert len(lines) > 2 and all(line.endswith(ending) and not line[:-len(ending)].endswith(b"\r")
                                      for line in lines), name


def test_a_run_whose_weights_blow_up_writes_no_checkpoint(tmp_path, monkeypatch):
    import torch

    from tactile_tutorial.learn import training

    real = training.build_ppo

    def poisoned(config, verbose):          # a value head gone non-finite: the update spreads it everywhere
        model, *rest = real(config, verbose)
        with torch.no_grad():
            model.policy.value_net.bias.fill_(float("nan"))
        return (model, *rest)

    monkeypatch.setattr(training, "build_ppo", poisoned)
    out = tmp_path / "run"
    with pytest.raises(training.Diverged, match="diverged: the policy's .* hold non-finite values .* no checkpoint was written"):
        train(TrainConfig(touch=True, seed=0, **TINY), out, progress_bar=False)
    assert not (out / runs.STATE).exists()
    assert not (out / runs.CHECKPOINTS).exists() or not any((out / runs.CHECKPOINTS).iterdir())
    with pytest.raises(ValueError, match="TrainConfig.learning_rate=1e[+]38 is invalid"):
        TrainConfig(learning_rate=1e38)


def test_a_refused_command_leaves_no_empty_folder_behind(tmp_path):
    with pytest.raises(SystemExit, match="n_envs=0 is invalid"):
        main(train_args(256, tmp_path / "new") + ["--n-envs", "0"])
    with pytest.raises(SystemExit, match="no finished runs"):
        main(["sweep", str(ROOT / "sweeps" / "tiny.toml"), "--evaluate", "--out", str(tmp_path / "sweep")])
    assert list(tmp_path.iterdir()) == []
