"""The run folder: its layout, atomic writes, hashes, and reading a run back (one module owns it).

``training.train`` writes a run folder; ``evaluation``, ``results``, the CLI, the notebooks and the exercises
read it through this module only::

    runs/touch_seed0/
      state.json              the commit point, renamed into place last: steps, wall time, the TrainConfig,
                              versions, the latest checkpoint ("checkpoint") and the best one ("best"), and
                              how long each log was at that checkpoint (a resume cuts them back to it)
      checkpoints/step_*/     checkpoints (``tactile_tutorial.learn.checkpoints``): only the latest and the best
                              are kept; the best on validation seeds is what evaluation loads
      episodes.csv            one row per training episode: step, object, return, success, every reward term
      validation.csv          validation success per object at each checkpoint
      progress.csv, events.*  SB3's per-update log (CSV, appended across resumes; TensorBoard)
      model_card.json         written by evaluation: command, config, versions, the checkpoint's digest, outcomes

``reproduce`` lays runs out as ``<arm>_seed<k>`` beside ``results.json`` and ``results.md``. A process writing
a folder (a run, a sweep's or reproduce's root) holds its lock (``locked``): a second writer is refused by name.
"""
from __future__ import annotations

import contextlib
import csv
import json
import os
from pathlib import Path

import numpy as np

from tactile_tutorial.learn import records

STATE, CHECKPOINTS, MODEL_CARD = "state.json", "checkpoints", "model_card.json"
EPISODES, VALIDATION, PROGRESS = "episodes.csv", "validation.csv", "progress.csv"
RESULTS_JSON, RESULTS_MD = "results.json", "results.md"
ARMS = ("touch", "no_touch")


def arm_name(touch: bool) -> str:
    return "touch" if touch else "no_touch"


def run_name(touch: bool, seed: int) -> str:
    """Folder name of one run, as ``reproduce`` lays them out: ``touch_seed0``, ``no_touch_seed2``."""
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"seed={seed!r} is invalid: allowed: an integer >= 0")
    return f"{arm_name(touch)}_seed{seed}"


def checkpoint_dir(run_dir: str | Path, which: str = "best") -> Path:
    """The folder of a run's ``"best"`` or latest (``"checkpoint"``) checkpoint, from its ``state.json``."""
    if which not in ("best", "checkpoint"):
        raise ValueError(f"which={which!r} is invalid: allowed: 'best' or 'checkpoint'")
    state = read_state(run_dir)
    if not state.get(which):
        raise FileNotFoundError(f"{Path(run_dir) / STATE} names no {which} checkpoint: the run has not reached "
                                "its first checkpoint")
    return Path(run_dir) / state[which]


def resolve_checkpoint(path: str | Path) -> Path:
    """A checkpoint folder from a run folder (its best) or a checkpoint folder itself."""
    path = Path(path)
    if (path / STATE).exists():
        return checkpoint_dir(path, "best")
    return path


def run_of(checkpoint: str | Path) -> Path:
    """The run folder a checkpoint folder belongs to (``<run>/checkpoints/step_*``)."""
    checkpoint = Path(checkpoint)
    return checkpoint.parent.parent if checkpoint.parent.name == CHECKPOINTS else checkpoint.parent


def drop_unreferenced_checkpoints(run_dir: str | Path, state: dict) -> None:
    """Remove checkpoint folders (and half-written temporaries) that ``state`` does not point at."""
    import shutil

    keep = {Path(state[k]).name for k in ("checkpoint", "best") if state.get(k)}
    folder = Path(run_dir) / CHECKPOINTS
    for path in folder.iterdir() if folder.exists() else ():
        if path.name not in keep:
            shutil.rmtree(path, ignore_errors=True)


RUN_FILES = (STATE, EPISODES, VALIDATION, PROGRESS, MODEL_CARD, "best.zip", "checkpoint.zip",
             "best_vecnormalize.pkl", "vecnormalize.pkl")
"""The files ``train`` (and older versions of it) and evaluation write in a run folder, beside ``checkpoints/``
and TensorBoard's ``events.out.tfevents.*``."""


def foreign_files(run_dir: str | Path) -> list[str]:
    """What a folder holds that no run writes (sorted names): a folder with any is not a run, and ``train``
    never deletes in it. Temporaries of an atomic write (``*.tmp``) and checkpoint folders count as a run's."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        return []
    ours = set(RUN_FILES) | {CHECKPOINTS}
    foreign = [p.name for p in run_dir.iterdir() if p.name not in ours and not p.name.startswith("events.out.tfevents.")
               and not (p.name.endswith(".tmp") and p.name[:-4] in ours)]
    folder = run_dir / CHECKPOINTS
    if folder.is_dir():
        foreign += [f"{CHECKPOINTS}/{p.name}" for p in folder.iterdir()
                    if not (p.is_dir() and (p.name.startswith("step_") or p.name.startswith(".step_")))]
    elif folder.exists():
        foreign.append(CHECKPOINTS)
    return sorted(foreign)


def make_folder(path, parameter: str, create: bool = True) -> Path:
    """``path`` as a folder to write (made with its parents if new, unless ``create`` is False: then only
    checked, so a command refused later leaves no empty folder behind): a named error, naming ``parameter``, for
    an empty path, a path through a file (``/dev/null``, ``FILE/sub``), one that cannot be made or is not
    writable."""
    if not isinstance(path, (str, Path)) or not str(path).strip():
        raise ValueError(f"{_named(parameter, path)} is invalid: allowed: the path of a folder")
    folder = Path(path)
    for parent in [folder, *folder.parents]:
        if parent.exists() and not parent.is_dir():
            raise ValueError(f"{_named(parameter, path)} is invalid: {parent} exists and is not a folder; allowed: "
                             "the path of a folder")
    if not create and not folder.exists():
        return folder
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{_named(parameter, path)}: the folder cannot be made ({exc.strerror or exc})") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"{_named(parameter, path)} is invalid: the folder is not writable")
    return folder


def _named(parameter: str, value) -> str:
    """A parameter and its value as an error names them: ``--out 'x'`` for a flag, ``out_dir='x'`` otherwise."""
    shown = repr(str(value)) if isinstance(value, (str, Path)) else repr(value)
    return f"{parameter} {shown}" if parameter.startswith("--") else f"{parameter}={shown}"


class RunBusy(ValueError):
    """Another process is writing this folder (it holds the folder's lock)."""


@contextlib.contextmanager
def locked(folder: str | Path, what: str = "run folder"):
    """Hold ``folder``'s lock while writing it: an OS lock (``flock``) on the folder itself, so nothing is
    written into it and the kernel frees it when the process ends, a killed one too. A second writer (``train``,
    ``sweep``, ``reproduce``) is refused with ``RunBusy``. The folder must exist. Where the OS has no ``flock``
    (Windows) the lock is a no-op."""
    try:
        import fcntl
    except ImportError:   # pragma: no cover - not on Linux or macOS
        yield
        return
    fd = os.open(folder, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RunBusy(f"{folder} is being written by another process (a train, sweep or reproduce into the "
                          f"same {what}): wait for it to finish or stop it; two writers would mix their logs") from None
        yield
    finally:
        os.close(fd)


def clear_run(run_dir: str | Path) -> None:
    """Delete what ``train`` writes in a run folder (for ``overwrite``), nothing else."""
    import shutil

    run_dir = Path(run_dir)
    for name in RUN_FILES:
        (run_dir / name).unlink(missing_ok=True)
    shutil.rmtree(run_dir / CHECKPOINTS, ignore_errors=True)
    for path in run_dir.glob("events.out.tfevents.*"):
        path.unlink()


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file and a rename: readers never see half a file."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _read_json(run_dir: str | Path, name: str, missing: str):
    """``run_dir/name`` parsed; a named error if it is absent (``missing`` says what to do) or not JSON."""
    path = Path(run_dir) / name
    if not path.exists():
        raise FileNotFoundError(f"{Path(run_dir)} holds no {name}: {missing}")
    return records.read_json(path)


def read_state(run_dir: str | Path) -> dict:
    """A run's ``state.json``, checked against its schema (``records.check_state``); a clear error if the
    folder holds none."""
    state = _read_json(run_dir, STATE, "it is not a run folder written by `python -m tactile_tutorial train`")
    return records.check_state(state, str(Path(run_dir) / STATE))


def read_model_card(run_dir: str | Path) -> dict:
    """A run's ``model_card.json``, checked against its schema (``records.check_card``); a clear error if the
    folder holds none or it is not JSON."""
    card = _read_json(run_dir, MODEL_CARD, "evaluate the run first (`python -m tactile_tutorial results` or `sweep`)")
    return records.check_card(card, str(Path(run_dir) / MODEL_CARD))


def write_model_card(run_dir: str | Path, card: dict) -> None:
    """Write a run's ``model_card.json`` (atomically): the one writer of model cards."""
    atomic_write_text(Path(run_dir) / MODEL_CARD, json.dumps(card, indent=1))


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    """A CSV file as ``{column: array}``: numeric columns as floats (empty cells NaN), the rest as strings."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for key in (rows[0] if rows else {}):
        values = [r[key] for r in rows]
        try:
            out[key] = np.array([float(v) if v != "" else np.nan for v in values])
        except ValueError:
            out[key] = np.array(values)
    return out


def append_csv(path: str | Path, row: dict) -> None:
    """Append one row, writing the header first if the file is new."""
    path = Path(path)
    new = not path.exists()
    with open(path, "a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(row))
        if new:
            writer.writeheader()
        writer.writerow(row)


def count_rows(path: str | Path) -> int:
    """Data rows of a CSV log (lines after the header; 0 for a missing or empty file)."""
    path = Path(path)
    if not path.exists() or not path.stat().st_size:
        return 0
    return max(len(path.read_bytes().splitlines()) - 1, 0)


def keep_rows(path: str | Path, rows: int) -> None:
    """Cut a CSV log back to its header and first ``rows`` data rows (a resume's point), atomically, each line
    with the ending it was written with. By rows, not bytes: the progress log's header may have been rewritten
    with more columns since. A log already that short is not touched."""
    path = Path(path)
    lines = path.read_bytes().splitlines(keepends=True)
    if len(lines) > rows + 1:
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_bytes(b"".join(lines[:rows + 1]))
        os.replace(tmp, path)


def load_logs(run_dir: str | Path) -> dict:
    """``{"episodes", "validation", "progress": {column: array} or None, "state": dict or None, "name", "dir"}``."""
    run_dir = Path(run_dir)
    out = {"name": run_dir.name, "dir": run_dir}
    for key, name in (("episodes", EPISODES), ("validation", VALIDATION), ("progress", PROGRESS)):
        path = run_dir / name
        out[key] = read_csv(path) if path.exists() and path.stat().st_size else None
    out["state"] = read_state(run_dir) if (run_dir / STATE).exists() else None
    return out


def is_complete(logs: dict) -> bool:
    """True when the run reached its ``total_steps`` (its ``state.json`` says so)."""
    state = logs["state"]
    return bool(state) and state["steps"] >= state["config"]["total_steps"]


def find_runs(root: str | Path) -> dict[str, list[Path]]:
    """``{"touch": [...], "no_touch": [...]}``: the run folders ``<arm>_seed<k>`` under ``root`` that hold an
    ``episodes.csv``, sorted by seed."""
    root = Path(root)
    runs = {}
    for arm in ARMS:
        found = [p for p in root.glob(f"{arm}_seed*") if (p / EPISODES).exists()]
        runs[arm] = sorted(found, key=lambda p: int(p.name.rsplit("seed", 1)[1]))
    return runs


def load_runs(checkpoints: str | Path) -> tuple[dict, dict]:
    """``(results, cards)`` from a folder written by ``python -m tactile_tutorial reproduce``.

    ``cards[arm][seed]`` is the run's model card plus ``"dir"`` (its folder). Raises ``FileNotFoundError``
    naming what is missing (no ``results.json``, a seed of ``results["seeds"]`` without its run, card or
    checkpoint) and ``ValueError`` when a checkpoint's sha256 differs from its card's (the file changed after
    it was evaluated): nothing is skipped silently.
    """
    out = Path(checkpoints)
    how = f"run `python -m tactile_tutorial reproduce --out {out}` (or `results --out {out}` if it holds runs)"
    results_path = out / RESULTS_JSON
    if not results_path.exists():
        raise FileNotFoundError(f"{results_path} does not exist: {how}")
    results = json.loads(results_path.read_text())
    cards: dict = {arm: {} for arm in ARMS}
    missing = []
    for arm in ARMS:
        for seed in results["seeds"]:
            run = out / f"{arm}_seed{seed}"
            for name in (STATE, MODEL_CARD):
                if not (run / name).exists():
                    missing.append(str(run / name))
            if (run / MODEL_CARD).exists():
                card = read_model_card(run)
                card["dir"] = run
                cards[arm][seed] = card
    if missing:
        raise FileNotFoundError(f"results.json lists seeds {results['seeds']} but these files are missing: "
                                f"{missing}; {how}")
    for arm in ARMS:
        for seed, card in cards[arm].items():
            if card["arm"] != arm or card["seed"] != seed:
                raise ValueError(f"{card['dir']}/{MODEL_CARD} is for arm {card['arm']!r}, seed {card['seed']}, "
                                 f"not {arm!r}, seed {seed}")
            from tactile_tutorial.learn.checkpoints import verify

            verify(card["dir"] / card["checkpoint"], card["sha256"])  # raises naming the changed file
    return results, cards
