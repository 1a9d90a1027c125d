"""Sweeps: a grid of training runs (arms x seeds x env options), run locally or on a Ray cluster, then evaluated.

A sweep is a small TOML file (``sweeps/noise.toml``)::

    steps = 120000                      # every run's budget
    include = ["assets/checkpoints"]    # folders of finished runs that stand for grid points (optional)
    [grid]                              # every combination is one run
    touch = [true, false]
    seed = [0, 1, 2]
    noise_scale = [0.5, 1.0, 2.0]       # an env argument (TactileGraspEnv) or a TrainConfig field
    [[also]]                            # further grids, each expanded like [grid] and added (optional)
    touch = [true]
    seed = [0]
    tactile_noise = [{dead_fraction = 0.1}]
    [env]                               # fixed env arguments of every run
    [train]                             # fixed TrainConfig fields of every run
    [evaluate]                          # what ``sweep --evaluate`` scores every finished run on
    noise_scales = [0.25, 0.5, 1.0, 2.0, 3.0]
    trials = 100
    baselines = ["floor", "oracle"]     # scripted and decoder baselines at every level (optional)
    compare = "noise_scale=1.0"         # the group every other group is contrasted with (optional)
    [evaluate.conditions]               # tactile sensing conditions (TactileNoise), touch runs only (optional)
    dead_30 = {dead_fraction = 0.3}

``expand`` turns it into ``RunSpec``s, each the existing ``training.train`` path with the arm's own tuning
(``training.ARM_TUNING``) into ``<root>/<name>``. ``run`` trains what is not finished: a run whose folder holds a
finished ``state.json`` and a model card naming its best checkpoint's sha256 is skipped, so a killed sweep
resumes (an interrupted run resumes from its checkpoint). A grid point whose run already exists elsewhere is found in
the ``include`` folders (a top-level key, before the tables): a finished run there with the same config (env
arguments at their defaults count as absent; the physics step each run records is part of it) stands for it and
is not trained again (``locate``). Backends:

- ``"local"`` (the default; needs nothing running): a process pool, one training process per core;
- ``"ray"``: each run a Ray task with one CPU (``ray.init(address=...)``: ``"auto"`` or ``"HOST:PORT"`` joins
  a cluster started with ``ray start --head``; None starts a local instance). The workers write the run folders
  where ``root`` points, so on a cluster ``root`` must be a shared file system; ``return_folders=True`` sends
  each run folder back to the driver instead (as a tar archive), for clusters without one.

Seeds: training and validation as every run (``seeds.TRAINING``, ``seeds.VALIDATION``); ``evaluate`` scores on
``seeds.SWEEP`` (never used by a run, a design choice or another table). Every evaluation's outcomes are kept in
``<root>/evaluations.json`` (keyed by the checkpoint's sha256, the level, the condition and the seeds), so a
second ``evaluate`` scores only what is new.
"""
from __future__ import annotations

import dataclasses
import inspect
import io
import itertools
import json
import tarfile
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from tactile_tutorial import seeds
from tactile_tutorial.checks import check_choice, check_number, shown
from tactile_tutorial.learn import checkpoints, records, runs, training
from tactile_tutorial.learn.statistics import drop_difference_interval, pair_by_seed, paired_summary, success_cell
from tactile_tutorial.learn.resume import RunExists
from tactile_tutorial.learn.training import ARM_TUNING, TrainConfig

BACKENDS = ("local", "ray")
SECTIONS = {"steps", "grid", "also", "env", "train", "evaluate", "name", "include"}
RESERVED = ("touch", "seed")
TRAIN_FIELDS = {f.name for f in dataclasses.fields(TrainConfig)} - {"touch", "seed", "total_steps", "env_kwargs"}


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: the arm, the seed, the budget and the env and TrainConfig arguments; ``name`` is its
    folder (the arm, the seed and the grid's other values)."""

    touch: bool
    seed: int
    steps: int
    env_kwargs: dict = field(default_factory=dict)
    train_kwargs: dict = field(default_factory=dict)
    name: str = ""

    def config(self) -> TrainConfig:
        return TrainConfig(touch=self.touch, seed=self.seed, total_steps=self.steps, env_kwargs=dict(self.env_kwargs),
                           **{**ARM_TUNING[self.touch], **self.train_kwargs})


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep file: ``runs`` (the expanded grids), the ``evaluate`` section, the ``include`` folders, and
    ``varied``: the keys whose value differs between runs besides the arm and the seed (they name the runs and
    their groups)."""

    name: str
    runs: tuple[RunSpec, ...]
    evaluate: dict
    grid: dict
    include: tuple[str, ...] = ()
    also: tuple[dict, ...] = ()
    varied: tuple[str, ...] = ()
    env: dict = field(default_factory=dict)
    """the fixed env arguments of every run (``[env]``): the baselines play in them too."""

    @property
    def groups(self) -> list[str]:
        """The training groups (a run's varied values without its arm and seed), in the runs' order."""
        return list(dict.fromkeys(group_of(spec, self.varied) for spec in self.runs))


def group_of(spec: RunSpec, varied) -> str:
    """The run's grid point without its arm and seed, as ``"key=value, ..."`` over the ``varied`` keys (``"all"``
    when none vary): the runs a curve averages over."""
    point = {**spec.env_kwargs, **spec.train_kwargs}
    return ", ".join(f"{k}={_value_name(point[k])}" for k in varied if k in point) or "all"


def _value_name(value) -> str:
    return json.dumps(value, sort_keys=True).replace('"', "").replace(" ", "") if isinstance(value, (dict, list)) \
        else str(value)


def _folder_value(value) -> str:
    """A grid value as part of a folder name: no quotes, braces, colons or commas (a shell and every file system
    take it as it is): ``{dead_fraction = 0.1}`` is ``-dead_fraction0.1``."""
    if isinstance(value, dict):
        return "".join(f"-{k}{_folder_value(v)}" for k, v in sorted(value.items()))
    if isinstance(value, list):
        return "".join(f"-{_folder_value(v)}" for v in value)
    return str(value)


def expand(config: dict, name: str = "sweep") -> Sweep:
    """A ``Sweep`` from a parsed TOML dict (``load`` reads the file). Raises ``ValueError`` naming the key."""
    unknown = sorted(set(config) - SECTIONS)
    if unknown:
        raise ValueError(f"sweep {name!r}: unknown keys {unknown}; allowed: {sorted(SECTIONS)}")
    steps = config.get("steps", TrainConfig().total_steps)
    check_number(f"sweep {name!r}: steps", steps, low=1, integer=True)
    grid = dict(config.get("grid", {}))
    also = config.get("also", [])
    if not isinstance(also, list) or not all(isinstance(g, dict) for g in also):
        raise ValueError(f"sweep {name!r}: also={shown(also)} is invalid: allowed: a list of grid tables ([[also]])")
    grids = [grid, *(dict(g) for g in also)]
    for where, g in zip(["grid", *(f"also[{k}]" for k in range(len(also)))], grids):
        for key, values in g.items():
            if not isinstance(values, list) or not values:
                raise ValueError(f"sweep {name!r}: {where}.{key}={shown(values)} is invalid: allowed: a non-empty list")
        g.setdefault("touch", [True, False])
        g.setdefault("seed", [0])
        for touch in g["touch"]:
            if not isinstance(touch, bool):
                raise ValueError(f"sweep {name!r}: {where}.touch value {shown(touch)} is invalid: allowed: true or false")
    env, train = dict(config.get("env", {})), dict(config.get("train", {}))
    owned = sorted({"touch", "object"} & set(env)) + sorted({"object"} & {k for g in grids for k in g})
    if owned:
        raise ValueError(f"sweep {name!r}: {owned} in [env] or a grid is invalid: allowed: touch in a grid (the arm), "
                         "the objects as a TrainConfig field in [train] (objects = [...])")
    unknown = sorted(set(train) - TRAIN_FIELDS)
    if unknown:
        raise ValueError(f"sweep {name!r}: train keys {unknown} are invalid: allowed: the TrainConfig fields "
                         f"{sorted(TRAIN_FIELDS)} (touch and seed belong in [grid], the budget in steps)")
    points = [dict(zip(g, combo)) for g in grids for combo in itertools.product(*g.values())]
    keys = list(dict.fromkeys(k for g in grids for k in g if k not in RESERVED))
    # a key varies when two runs differ in it (or only some runs set it): it names the runs and their groups
    varied = tuple(k for k in keys if len({json.dumps(p.get(k, "<unset>"), sort_keys=True) for p in points}) > 1)
    specs, names, checked = [], set(), set()
    for point in points:
        env_kwargs, train_kwargs = dict(env), dict(train)
        for key, value in point.items():
            if key not in RESERVED:
                (train_kwargs if key in TRAIN_FIELDS else env_kwargs)[key] = value
        label = "_".join([runs.run_name(point["touch"], point["seed"])]
                         + [f"{k}{_folder_value(point[k])}" for k in varied if k in point])
        spec = RunSpec(point["touch"], point["seed"], steps, env_kwargs, train_kwargs, label)
        try:
            spec.config()
            key = json.dumps(env_kwargs, sort_keys=True)
            if key not in checked:            # the env arguments too, before anything trains (once per set)
                from tactile_tutorial.grasp.env import TactileGraspEnv

                TactileGraspEnv(**env_kwargs).close()
                checked.add(key)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"sweep {name!r}: run {label}: {exc}") from None
        if label in names:
            raise ValueError(f"sweep {name!r}: two runs would share the folder {label!r}: a grid repeats a value, or "
                             "two grids hold the same point; allowed: distinct values per key and disjoint grids")
        if len(f"{label}.log".encode()) > MAX_NAME:       # the run's folder and its log beside it
            raise ValueError(f"sweep {name!r}: run {label[:60]}...: its folder name is {len(label.encode())} bytes "
                             f"long; allowed: at most {MAX_NAME - 4} (a file system's limit): shorten the varied "
                             "values, or split the grid")
        names.add(label)
        specs.append(spec)
    include = config.get("include", [])
    if not isinstance(include, list) or not all(isinstance(folder, str) and folder for folder in include):
        raise ValueError(f"sweep {name!r}: include={shown(include)} is invalid: allowed: a list of folders holding "
                         "finished runs, e.g. [\"assets/checkpoints\"]")
    sweep = Sweep(config.get("name", name), tuple(specs), dict(config.get("evaluate", {})), grid, tuple(include),
                  tuple(grids[1:]), varied, env)
    _evaluation_plan(sweep)           # a bad evaluate section is refused before anything trains
    return sweep


MAX_NAME = 255
"""bytes a file name may hold on common file systems (ext4, APFS, NTFS)."""
MAX_SWEEP_FILE = 1 << 20
"""bytes a sweep file may hold (the shipped ones hold under 3 KB)."""


def load(path: str | Path) -> Sweep:
    """Read and expand a sweep file (TOML)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"sweep file {str(path)!r} does not exist (see sweeps/ for examples)")
    if not path.is_file():
        raise ValueError(f"sweep file {str(path)!r} is invalid: it is {'a folder' if path.is_dir() else 'not a file'}; "
                         "allowed: a TOML file such as sweeps/noise.toml")
    if path.stat().st_size > MAX_SWEEP_FILE:
        raise ValueError(f"sweep file {str(path)!r} is invalid: {path.stat().st_size} bytes; allowed: at most "
                         f"{MAX_SWEEP_FILE} (a sweep file is a few lines of TOML)")
    try:
        config = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"sweep file {path} is not valid TOML: {exc}") from None
    return expand(config, name=path.stem)


def _env_defaults() -> dict:
    from tactile_tutorial.grasp.env import TactileGraspEnv

    defaults = {k: p.default for k, p in inspect.signature(TactileGraspEnv.__init__).parameters.items()
                if p.default is not inspect.Parameter.empty}
    return json.loads(json.dumps(defaults, default=str))      # as a config holds them: tuples are lists


def same_config(a: dict, b: dict) -> bool:
    """Whether two runs' configs (``TrainConfig.to_json()``) train the same run: equal, each with the physics
    step it trained at written in (``records.same_run_config``: a record without one is 2 ms), and env
    arguments at the env's defaults counted as absent (``{"noise_scale": 1.0}`` is ``{}``)."""
    defaults = _env_defaults()

    def plain(config: dict) -> dict:
        env = {k: v for k, v in config.get("env_kwargs", {}).items() if not (k in defaults and defaults[k] == v)}
        return {**config, "env_kwargs": env}

    return records.same_run_config(plain(a), plain(b))


def finished_at(spec: RunSpec, run: str | Path) -> bool:
    """Whether the folder ``run`` holds this run finished: its state at the budget with the same config
    (``same_config``), and a model card naming the sha256 of the best checkpoint it points at."""
    run = Path(run)
    if not (run / runs.STATE).exists() or not (run / runs.MODEL_CARD).exists():
        return False
    state = runs.read_state(run)
    card = runs.read_model_card(run)
    if state.get("steps", 0) < spec.steps or not same_config(state.get("config", {}), spec.config().to_json()):
        return False
    best = runs.checkpoint_dir(run, "best")
    return best.exists() and card.get("sha256") == checkpoints.digest(best)


def trained_without_checkpoint(spec: RunSpec, run: str | Path) -> bool:
    """Whether ``run`` holds this run trained to its budget (state and model card, same config) with its
    checkpoints left out, as the sweep folders in assets/sweeps are: ``evaluate`` can still tabulate it from the outcomes kept in
    ``evaluations.json`` (keyed by the card's sha256), but nothing can score it anew."""
    run = Path(run)
    if not (run / runs.STATE).exists() or not (run / runs.MODEL_CARD).exists() or (run / "checkpoints").exists():
        return False
    state = runs.read_state(run)
    return state.get("steps", 0) >= spec.steps and same_config(state.get("config", {}), spec.config().to_json())


def finished(spec: RunSpec, root: str | Path) -> bool:
    """Whether ``root/<name>`` holds this run finished (``finished_at``)."""
    return finished_at(spec, Path(root) / spec.name)


def locate(sweep: Sweep, root: str | Path) -> dict[str, Path]:
    """``{run name: folder}`` for every finished run of the sweep: ``root/<name>``, or else a finished run of the
    same config in one of the ``include`` folders (a folder that is a run, or holds runs)."""
    candidates = []
    for entry in sweep.include:
        folder = Path(entry)
        if not folder.is_dir():
            raise FileNotFoundError(f"sweep {sweep.name!r}: include folder {entry!r} does not exist; allowed: "
                                    "folders holding finished runs (paths from where the command runs)")
        candidates += [folder] if (folder / runs.STATE).exists() else \
            sorted(p for p in folder.iterdir() if (p / runs.STATE).exists())
    where = {}
    for spec in sweep.runs:
        for folder in [Path(root) / spec.name, *candidates]:
            if finished_at(spec, folder):
                where[spec.name] = folder
                break
    return where


def train_one(spec: RunSpec, root: str | Path, command_root: str | Path | None = None) -> dict:
    """Train (or resume) one run into ``root/<name>`` and write its model card (``results.training_card``; its
    command names ``command_root/<name>``, by default the folder itself); returns the summary line's numbers."""
    from tactile_tutorial.lab.results import training_card

    run = Path(root) / spec.name
    started = time.time()
    if not finished(spec, root):
        import contextlib

        # what training prints (warnings, SB3's messages) goes to <root>/<name>.log, beside the run folder
        with open(Path(root) / f"{spec.name}.log", "a") as log, contextlib.redirect_stdout(log), \
                contextlib.redirect_stderr(log):
            print(f"training {spec.name}: {results_command(spec, command_root or root)}", flush=True)
            training.train(spec.config(), run, progress_bar=False)
            print(f"trained {spec.name}", flush=True)        # not the folder: it would name this machine's path
        card = training_card(run, Path(command_root) / spec.name if command_root else None)
        runs.write_model_card(run, card)
        return summarize(spec, run, started, trained=True)
    return summarize(spec, run, started, trained=False)


def summarize(spec: RunSpec, run: str | Path, started: float, trained: bool) -> dict:
    """A finished run's progress-line numbers, from the model card in its folder ``run``; ``trained``: whether
    this call trained it."""
    card = runs.read_model_card(run)
    return {"name": spec.name, "arm": card["arm"], "seed": spec.seed, "steps": card["steps"],
            "steps_per_s": card["steps"] / max(card["wall_time_s"], 1e-9),
            "best_validation": card["best_validation_success"], "wall_time_s": card["wall_time_s"],
            "this_call_s": round(time.time() - started, 1), "trained": trained}


def results_command(spec: RunSpec, root: str | Path) -> str:
    """The ``train`` command line that trains ``spec`` into ``root/<name>`` (for its log)."""
    from tactile_tutorial.lab.results import train_command

    return train_command(spec.config().to_json(), Path(root) / spec.name)


def _train_returning_folder(spec: RunSpec, root: str, command_root: str) -> tuple[dict, bytes]:
    """A Ray task for clusters without a shared file system: train into a folder of the worker's own and send it
    back as a tar archive; its card's command names the driver's folder. (The run cannot resume on the worker:
    an interrupted one starts again; a finished one is never sent, the driver skips it.)"""
    import tempfile

    with tempfile.TemporaryDirectory() as scratch:
        summary = train_one(spec, scratch, command_root=command_root)
        buffer = io.BytesIO()
        with tarfile.open(fileobj=buffer, mode="w:gz") as tar:
            tar.add(Path(scratch) / spec.name, arcname=spec.name)
    return summary, buffer.getvalue()


def progress_line(summary: dict, done: int, total: int) -> str:
    bar = "#" * round(20 * done / total)
    return (f"[{bar:20s}] {done}/{total} {summary['name']}: {summary['arm']} seed {summary['seed']}, "
            f"{summary['steps_per_s']:.0f} steps/s, best validation {summary['best_validation']:.2f}, "
            f"{summary['wall_time_s']:.0f} s")


def run(sweep: Sweep, root: str | Path, backend: str = "local", jobs: int = 2, address: str | None = None,
        return_folders: bool = False, log=print, overwrite: bool = False) -> list[dict]:
    """Train every run of ``sweep`` not yet finished in ``root`` (finished ones are skipped here, before anything
    is sent anywhere); one progress line per run, "(finished before)" for those. Returns the summaries in the
    sweep's order (``"trained"``: whether this call trained the run). A run kept without its checkpoints (as the
    sweep folders in assets/sweeps are) is refused, as ``train`` refuses it, unless ``overwrite``: then it is trained again from
    the start. ``root`` is locked while the sweep writes it (``runs.locked``)."""
    check_choice("run: backend", backend, list(BACKENDS))      # before the folder is made
    check_number("run: jobs", jobs, low=1, integer=True)
    root = runs.make_folder(root, "root")
    with runs.locked(root, "sweep folder"):
        return _run(sweep, root, backend, jobs, address, return_folders, log, overwrite)


def _run(sweep, root, backend, jobs, address, return_folders, log, overwrite) -> list[dict]:
    from tactile_tutorial.lab.parallel import as_finished

    named = str(root)                    # the model cards' commands name the folder as it was given
    root = Path(root).resolve()          # workers (Ray's on other machines too) must not depend on a cwd
    specs = list(sweep.runs)
    where = locate(sweep, root)
    todo = [spec for spec in specs if spec.name not in where]
    kept = [spec.name for spec in todo if trained_without_checkpoint(spec, root / spec.name)]
    if kept and not overwrite:
        raise RunExists(f"sweep {sweep.name!r}: {len(kept)} run(s) in {named} are kept without their checkpoints "
                        f"({', '.join(kept[:3])}{' ...' if len(kept) > 3 else ''}): `sweep --evaluate` tabulates them "
                        "from evaluations.json; pass --overwrite (overwrite=True) to train them again from the start")
    for name in kept:
        runs.clear_run(root / name)
    summaries: dict[str, dict] = {}
    for spec in specs:
        if spec.name in where:
            summaries[spec.name] = summarize(spec, where[spec.name], time.time(), trained=False)
            found = "finished before" if where[spec.name] == root / spec.name else f"included: {where[spec.name]}"
            log(progress_line(summaries[spec.name], len(summaries), len(specs)) + f" ({found})")
    if backend == "local":
        for k, summary in as_finished([(train_one, (spec, str(root), named)) for spec in todo], jobs):
            summaries[summary["name"]] = summary
            log(progress_line(summary, len(summaries), len(specs)))
    elif todo:
        from tactile_tutorial.extras import require

        ray_auth_mode(address)             # before ray is imported: Ray reads the mode then
        ray = require("ray", purpose="the Ray backend of sweeps")
        if not ray.is_initialized():
            connect_ray(ray, address)
        task = ray.remote(num_cpus=1)(_train_returning_folder if return_folders else train_one)
        pending = {task.remote(spec, str(root), named): spec for spec in todo}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            spec = pending.pop(ready[0])
            result = ray.get(ready[0])
            if return_folders:
                result, archive = result
                with tarfile.open(fileobj=io.BytesIO(archive), mode="r:gz") as tar:
                    tar.extractall(root, filter="data")
            summaries[spec.name] = result
            log(progress_line(result, len(summaries), len(specs)))
    return [summaries[spec.name] for spec in specs]


RAY_CONNECT_S = 10.0
"""seconds ``connect_ray`` waits for a cluster's address to answer before it names the problem."""


def ray_auth_mode(address: str | None) -> None:
    """A head started by ``ray start --head`` (Ray 2.59 and later) uses token authentication: it writes its token
    to ``~/.ray/auth_token``, and a client must run with ``RAY_AUTH_MODE=token`` and that token (the file,
    ``RAY_AUTH_TOKEN`` or ``RAY_AUTH_TOKEN_PATH``). Where a cluster's address is given, a token is at hand and the
    mode is unset, set the mode to token, so the README's recipe runs as written. Ray reads the mode when it is
    imported: call this first. On a cluster of several machines, every node and the machine starting the sweep
    need the head's token (copy ``~/.ray/auth_token``) and the same mode."""
    import os

    token = os.environ.get("RAY_AUTH_TOKEN") or os.environ.get("RAY_AUTH_TOKEN_PATH") or \
        (Path.home() / ".ray" / "auth_token").exists()
    if address is not None and token and "RAY_AUTH_MODE" not in os.environ:
        os.environ["RAY_AUTH_MODE"] = "token"


def connect_ray(ray, address: str | None) -> None:
    """``ray.init`` on the cluster at ``address`` ("HOST:PORT" or "auto"; None starts a local instance), or a
    named error (``ray_auth_mode`` says what a head started by ``ray start`` wants). An address where nothing
    answers fails within ``RAY_CONNECT_S`` seconds, naming it."""
    import os
    import socket

    if address not in (None, "auto"):
        host, _, port = str(address).rpartition(":")
        if not host or not port.isdigit():
            raise ValueError(f"--address {address!r} is invalid: allowed: HOST:PORT of a Ray head (e.g. "
                             "127.0.0.1:6379) or 'auto'")
        try:
            socket.create_connection((host, int(port)), timeout=RAY_CONNECT_S).close()
        except OSError as exc:
            raise ValueError(f"--address {address}: nothing answers there ({exc.strerror or exc}); start the head "
                             f"with `ray start --head --port {port}` or give its address as `ray start` printed it") from None
    try:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    except Exception as exc:      # Ray's AuthenticationError, ConnectionError, RuntimeError, ...: named, not raw
        mode = os.environ.get("RAY_AUTH_MODE", "unset")
        raise ValueError(f"--address {address}: Ray could not connect ({type(exc).__name__}: {str(exc)[:300]}); "
                         f"RAY_AUTH_MODE is {mode}. A head started by `ray start --head` wants token "
                         "authentication: run the sweep with RAY_AUTH_MODE=token (set before ray is imported) and "
                         "the head's token (~/.ray/auth_token, copied to this machine, or RAY_AUTH_TOKEN)") from None


# ------------------------------------------------------------------------------------------- evaluation

EVALUATE_KEYS = {"noise_scales", "trials", "objects", "conditions", "baselines", "compare"}
BASELINE_KINDS = ("floor", "oracle", "decoder_touch", "decoder_no_touch")
"""The baselines ``evaluate`` can score at every level (``results.BASELINES``' kinds): the scripted floor (close
at the noisy estimate; it also records whether the probe touched anything), the oracle (move to the true pose:
what the recenter window allows with perfect information), and each arm's decoder (fit at that level)."""
EVALUATIONS = "evaluations.json"


def _evaluation_plan(sweep: Sweep) -> dict:
    plan = {"noise_scales": [1.0], "trials": 100, "objects": None, "conditions": {}, "baselines": [],
            "compare": None, **sweep.evaluate}
    unknown = sorted(set(sweep.evaluate) - EVALUATE_KEYS)
    if unknown:
        raise ValueError(f"sweep {sweep.name!r}: evaluate keys {unknown} are unknown; allowed: {sorted(EVALUATE_KEYS)}")
    check_number(f"sweep {sweep.name!r}: evaluate.trials", plan["trials"], low=1,
                 high=len(seeds.RANGES["SWEEP"]) // 10, integer=True)
    if not isinstance(plan["noise_scales"], list) or not plan["noise_scales"]:
        raise ValueError(f"sweep {sweep.name!r}: evaluate.noise_scales={shown(plan['noise_scales'])} is invalid: "
                         "allowed: a non-empty list of numbers")
    for level in plan["noise_scales"]:
        check_number(f"sweep {sweep.name!r}: evaluate.noise_scales value", level, low=0, low_open=True, high=10)
    plan["noise_scales"] = [float(level) for level in plan["noise_scales"]]   # one key per level: "1.0", not "1"
    if len(set(plan["noise_scales"])) != len(plan["noise_scales"]):
        raise ValueError(f"sweep {sweep.name!r}: evaluate.noise_scales={shown(sweep.evaluate['noise_scales'])} is "
                         "invalid: allowed: distinct levels (1 and 1.0 are one level)")
    from tactile_tutorial.grasp.noise import TactileNoise
    from tactile_tutorial.grasp.objects import OBJECT_NAMES

    if not isinstance(plan["conditions"], dict):
        raise ValueError(f"sweep {sweep.name!r}: evaluate.conditions={shown(plan['conditions'])} is invalid: allowed: "
                         "a table of named TactileNoise settings, e.g. {force_20 = {force_sigma = 0.2}}")
    if "clean" in plan["conditions"]:
        raise ValueError(f"sweep {sweep.name!r}: evaluate.conditions.clean is invalid: allowed: any other name "
                         "(clean sensing is always evaluated, as 'clean')")
    for label, condition in plan["conditions"].items():
        try:
            if not isinstance(condition, dict):
                raise ValueError(f"{shown(condition)} is not a table of TactileNoise fields")
            TactileNoise(**condition)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"sweep {sweep.name!r}: evaluate.conditions.{label}: {exc}") from None
    if plan["objects"] is not None and (not isinstance(plan["objects"], list)
                                        or not all(isinstance(o, str) for o in plan["objects"])
                                        or not set(plan["objects"]) <= set(OBJECT_NAMES) or not plan["objects"]):
        raise ValueError(f"sweep {sweep.name!r}: evaluate.objects={shown(plan['objects'])} is invalid: allowed: a "
                         f"non-empty list of {list(OBJECT_NAMES)}")
    if not isinstance(plan["baselines"], list) or not all(isinstance(b, str) for b in plan["baselines"]) \
            or not set(plan["baselines"]) <= set(BASELINE_KINDS):
        raise ValueError(f"sweep {sweep.name!r}: evaluate.baselines={shown(plan['baselines'])} is invalid: allowed: "
                         f"a list of {list(BASELINE_KINDS)}")
    if plan["compare"] is not None and plan["compare"] not in sweep.groups:
        raise ValueError(f"sweep {sweep.name!r}: evaluate.compare={shown(plan['compare'])} is invalid: allowed: one "
                         f"of the sweep's groups {sweep.groups}")
    return plan


def evaluate_run_at(run_dir: str, noise_scale: float, trials: int, objects: list, tactile_noise: dict | None) -> dict:
    """A finished run's best checkpoint on ``trials`` seeds per object from ``seeds.SWEEP`` at ``noise_scale``, with
    the tactile sensing condition ``tactile_noise`` (None: clean sensors, also for a run trained with noisy ones):
    ``{object: [outcomes]}``."""
    from tactile_tutorial.lab.parallel import one_thread
    from tactile_tutorial.learn.evaluation import evaluate, load_policy

    one_thread()
    run = Path(run_dir)
    state = runs.read_state(run)
    card = runs.read_model_card(run)
    config = state["config"]
    # the condition replaces whatever sensing the run trained with: "clean" (None) is no tactile noise at all
    env = records.run_env(config, objects, noise_scale=noise_scale, tactile_noise=tactile_noise)
    model = load_policy(run / card["checkpoint"], env, expected_digest=card["sha256"])
    return evaluate(model, env, list(objects), n_trials=trials, seed=seeds.SWEEP)


def probe_touched(episode: dict) -> bool:
    """Whether any taxel read a force during the probe of a recorded episode (``record=["forces", "phases"]``):
    a probe that misses the pads sees nothing, and then touch cannot help."""
    import numpy as np

    forces, phases = np.asarray(episode["forces"])[1:], np.asarray(episode["phases"])
    return bool((forces[phases == "probe"] > 0).any())


def evaluate_baseline_at(kind: str, noise_scale: float, trials: int, objects: list, env: dict | None = None) -> dict:
    """A baseline (``BASELINE_KINDS``) at ``noise_scale`` on the sweep's seeds: ``{"success": {object: k}, "n"}``
    (successes of ``trials``), and for the floor ``"probe_touched": {object: k}`` too; ``env``: the sweep's fixed
    env arguments (its ``[env]``), so the baselines play the runs' task."""
    from tactile_tutorial.grasp.baselines import oracle_policy, planned_pose_policy
    from tactile_tutorial.grasp.env import TactileGraspEnv
    from tactile_tutorial.grasp.rollout import rollout
    from tactile_tutorial.learn.information import decoder_baseline

    check_choice("evaluate_baseline_at: kind", kind, list(BASELINE_KINDS))
    if kind.startswith("decoder"):
        rates = decoder_baseline(kind == "decoder_touch", n_eval=trials, seed=seeds.SWEEP,
                                 **{**(env or {}), "object": list(objects), "noise_scale": noise_scale})["success"]
        return {"success": {o: int(round(rates[o] * trials)) for o in objects}, "n": trials}
    env = TactileGraspEnv(**{**(env or {}), "object": list(objects), "noise_scale": noise_scale})
    policy = planned_pose_policy if kind == "floor" else oracle_policy
    success, touched = {}, {}
    for name in objects:
        episodes = [rollout(env, policy, s, {"object": name}, record=["forces", "phases"] if kind == "floor" else ())
                    for s in range(seeds.SWEEP, seeds.SWEEP + trials)]
        success[name] = sum(bool(e["info"]["is_success"]) for e in episodes)
        touched[name] = sum(probe_touched(e) for e in episodes) if kind == "floor" else None
    return {"success": success, "n": trials, **({"probe_touched": touched} if kind == "floor" else {})}


def _cache_key(*parts) -> str:
    return json.dumps(parts, sort_keys=True, separators=(",", ":"))


def score(sweep: Sweep, root: str | Path, jobs: int = 2, log=print) -> dict:
    """Score every finished run at every evaluation level (and sensing condition, touch runs only), and the
    baselines at every level, on the same ``seeds.SWEEP`` seeds; write ``results.json`` and ``results.md`` into
    ``root`` atomically; return the results. Outcomes already in ``root/evaluations.json`` are not played again
    (each new one is added to it as it finishes, so an interrupted evaluation keeps what it did). A run trained but
    shipped without its checkpoints (``trained_without_checkpoint``) is tabulated from those kept outcomes.

    Per arm, training group (the grid point without arm and seed), condition and evaluation level: the pooled
    success with its Wilson interval and the per-seed means; per group (touch against no touch), the advantage
    with its two-level bootstrap interval and McNemar's paired p-value; with ``compare``, per arm, condition and
    level, each group against the ``compare`` group, and the difference of their drops from clean sensing.
    The three steps: ``_score_jobs`` plans what to play, ``_play`` plays what ``evaluations.json`` lacks, and
    ``_tabulate`` turns the outcomes into the tables. ``root`` is locked while it is written (``runs.locked``)."""
    plan = _evaluation_plan(sweep)
    root = runs.make_folder(root, "root", create=False)
    if not root.is_dir():
        raise FileNotFoundError(f"no finished runs of sweep {sweep.name!r} in {root}: run `sweep` first")
    with runs.locked(root, "sweep folder"):
        return _score(sweep, plan, root, jobs, log)


def _score(sweep: Sweep, plan: dict, root: Path, jobs: int, log) -> dict:
    from tactile_tutorial.grasp.objects import OBJECT_NAMES

    objects = list(plan["objects"] or OBJECT_NAMES)
    conditions = {"clean": None, **plan["conditions"]}     # "clean" is refused as a condition's name
    where = locate(sweep, root)
    kept = {s.name for s in sweep.runs if s.name not in where and trained_without_checkpoint(s, root / s.name)}
    where.update({name: root / name for name in kept})
    done = [s for s in sweep.runs if s.name in where]
    if not done:
        raise FileNotFoundError(f"no finished runs of sweep {sweep.name!r} in {root}: run `sweep` first")
    cache_path = root / EVALUATIONS
    cache = json.loads(cache_path.read_text()) if cache_path.exists() else {}
    # eval_time_s sums the calls that scored something new since the outcomes began (kept across calls)
    previous = root / runs.RESULTS_JSON
    spent_before = json.loads(previous.read_text()).get("eval_time_s", 0.0) if cache and previous.exists() else 0.0
    cards = {s.name: runs.read_model_card(where[s.name]) for s in done}
    keys, tasks, needs = _score_jobs(sweep, plan, done, where, cards, objects, conditions)
    todo = [(key, task) for key, task in tasks.items() if key not in cache]
    unscorable = sorted({needs[key] for key, _ in todo if needs.get(key) in kept})
    if unscorable:
        raise FileNotFoundError(f"sweep {sweep.name!r}: runs {unscorable} in {root} were trained but their checkpoints "
                                f"are not there and {EVALUATIONS} lacks outcomes this evaluation needs: train them "
                                "again with `sweep` (the same command rebuilds the same runs), then evaluate")
    started = time.time()
    _play(todo, cache, cache_path, jobs)
    curves, advantage, contrasts, baselines = _tabulate(plan, done, sweep.varied, keys, cache, objects, conditions)
    results = {"sweep": sweep.name, "grid": sweep.grid, "also": list(sweep.also), "objects": objects, "trials_per_object": plan["trials"],
               "seeds": seeds.describe(seeds.SWEEP, plan["trials"]), "noise_scales": plan["noise_scales"],
               "conditions": {k: v for k, v in conditions.items()}, "runs": [s.name for s in done],
               "included": {s.name: str(where[s.name]) for s in done if where[s.name] != root / s.name},
               "missing": [s.name for s in sweep.runs if s not in done], "curves": curves, "advantage": advantage,
               "compare": plan["compare"], "contrasts": contrasts, "baselines": baselines,
               "eval_time_s": round(spent_before + (time.time() - started if todo else 0.0), 1), "evaluated_now": len(todo),
               "train_wall_time_s": {name: card["wall_time_s"] for name, card in cards.items()}}
    runs.atomic_write_text(root / runs.RESULTS_JSON, json.dumps(results, indent=1))
    runs.atomic_write_text(root / runs.RESULTS_MD, markdown(results))
    log(f"evaluated {len(done)} runs at {len(plan['noise_scales'])} levels ({len(todo)} new evaluations, "
        f"{time.time() - started:.0f} s); wrote {root / runs.RESULTS_JSON} and {runs.RESULTS_MD}")
    return results


def _score_jobs(sweep: Sweep, plan: dict, done: list, where: dict, cards: dict, objects: list,
                conditions: dict) -> tuple:
    """What ``score`` plays: ``(keys, tasks, needs)``. ``keys(kind, ...)`` is the ``evaluations.json`` key of one
    outcome (a run by its checkpoint's digest, or a baseline), ``tasks`` maps each key to its task for
    ``parallel.as_finished``, ``needs`` a run's key to the run it scores."""
    # the baselines play the sweep's [env] with its physics step written in: their kept outcomes name the step
    played = records.run_env_kwargs({"env_kwargs": sweep.env, "physics": records.physics_step(sweep.env)})
    digests = {name: card["sha256"] for name, card in cards.items()}

    def keys(kind: str, name_or_kind: str, level: float, condition=None) -> str:
        if kind == "policy":
            return _cache_key("policy", digests[name_or_kind], level, condition, plan["trials"], objects, seeds.SWEEP)
        return _cache_key("baseline", name_or_kind, level, plan["trials"], objects, seeds.SWEEP, played)

    tasks, needs = {}, {}
    for s in done:
        for level in plan["noise_scales"]:
            for label in conditions:
                if label == "clean" or s.touch:
                    key = keys("policy", s.name, level, conditions[label])
                    tasks[key] = (evaluate_run_at, (str(where[s.name]), level, plan["trials"], objects,
                                                    conditions[label]))
                    needs[key] = s.name
    for kind in plan["baselines"]:
        for level in plan["noise_scales"]:
            tasks[keys("baseline", kind, level)] = (evaluate_baseline_at, (kind, level, plan["trials"], objects, played))
    return keys, tasks, needs


def _play(todo: list, cache: dict, cache_path: Path, jobs: int) -> None:
    """Play ``todo`` (``(key, task)`` pairs) on ``jobs`` processes, adding each outcome to ``cache`` and writing
    ``evaluations.json`` as each finishes, so an interrupted evaluation keeps what it did."""
    from tactile_tutorial.lab.parallel import as_finished

    for k, result in as_finished([task for _, task in todo], jobs):
        cache[todo[k][0]] = result
        runs.atomic_write_text(cache_path, json.dumps(cache, separators=(",", ":")))


def _tabulate(plan: dict, done: list, varied, keys, cache: dict, objects: list, conditions: dict) -> tuple:
    """``score``'s tables from the outcomes: ``(curves, advantage, contrasts, baselines)``."""
    import numpy as np

    table: dict = {}
    for s in done:
        for level in plan["noise_scales"]:
            for label in conditions:
                if label != "clean" and not s.touch:
                    continue
                result = cache[keys("policy", s.name, level, conditions[label])]
                cell = table.setdefault(runs.arm_name(s.touch), {}).setdefault(group_of(s, varied), {}) \
                    .setdefault(label, {}).setdefault(str(level), {"seeds": [], "outcomes": []})
                cell["seeds"].append(s.seed)
                cell["outcomes"].append(np.concatenate([np.asarray(result[o], dtype=float) for o in objects]))
    curves, advantage, baselines = {}, {}, {}
    for arm, groups in table.items():
        for group, by_condition in groups.items():
            for label, levels in by_condition.items():
                for level, cell in levels.items():
                    matrix = np.array(cell["outcomes"])
                    curves.setdefault(arm, {}).setdefault(group, {}).setdefault(label, {})[level] = {
                        **success_cell(int(matrix.sum()), matrix.size), "seeds": cell["seeds"],
                        "per_seed": matrix.mean(axis=1).tolist()}
    for group, by_condition in table.get("touch", {}).items():
        other = table.get("no_touch", {}).get(group, {}).get("clean", {})
        for level, cell in by_condition["clean"].items():
            row = _paired(cell, other[level]) if level in other else None
            if row is not None:
                row["touch_only"], row["no_touch_only"] = row.pop("a_only"), row.pop("b_only")
                advantage.setdefault(group, {})[level] = row
    for kind in plan["baselines"]:
        for level in plan["noise_scales"]:
            result = cache[keys("baseline", kind, level)]
            n = result["n"] * len(objects)
            entry = {**success_cell(sum(result["success"].values()), n),
                     "per_object": {o: result["success"][o] / result["n"] for o in objects}}
            if "probe_touched" in result:
                entry["probe_touched"] = sum(result["probe_touched"].values()) / n
            baselines.setdefault(kind, {})[str(level)] = entry
    return curves, advantage, _contrasts(table, plan["compare"]), baselines


def _paired(cell_a: dict, cell_b: dict) -> dict | None:
    """Two cells of one level (``{"seeds", "outcomes"}``), their runs paired by training seed: the difference,
    its two-level bootstrap interval and McNemar's one-sided p; None if no seed is in both."""
    common, a, b = pair_by_seed(dict(zip(cell_a["seeds"], cell_a["outcomes"])),
                                dict(zip(cell_b["seeds"], cell_b["outcomes"])))
    if not common:
        return None
    summary = paired_summary(a, b)
    return {"seeds": common, "difference": float(a.mean() - b.mean()), "low": summary["difference"][0],
            "high": summary["difference"][1], "p_mcnemar": summary["p_exact"], "a_only": summary["a_only"],
            "b_only": summary["b_only"]}


def _contrasts(table: dict, reference: str | None) -> dict:
    """Per arm, condition and level, each group against the ``reference`` group (``evaluate.compare``), and for a
    sensing condition the difference of the two groups' drops from clean sensing."""
    import numpy as np

    contrasts = {}
    for arm, groups in table.items():
        if reference is None or reference not in groups:
            continue
        for group, by_condition in groups.items():
            if group == reference:
                continue
            for label, levels in by_condition.items():
                for level, cell in levels.items():
                    base = groups[reference].get(label, {}).get(level)
                    row = _paired(cell, base) if base else None
                    if row is None:
                        continue
                    clean_a, clean_b = by_condition["clean"].get(level), groups[reference]["clean"].get(level)
                    if label != "clean" and clean_a and clean_b:
                        def pick(c: dict, common=tuple(row["seeds"])) -> np.ndarray:
                            return np.array([dict(zip(c["seeds"], c["outcomes"]))[k] for k in common])

                        row["drop"] = float((pick(cell) - pick(clean_a)).mean())
                        row["reference_drop"] = float((pick(base) - pick(clean_b)).mean())
                        row["drop_difference"] = drop_difference_interval(pick(clean_a), pick(cell), pick(clean_b),
                                                                          pick(base))
                    contrasts.setdefault(arm, {}).setdefault(f"{group} vs {reference}", {}) \
                        .setdefault(label, {})[level] = row
    return contrasts


def markdown(results: dict) -> str:
    """``results.md``: the success table per arm, group and condition across levels, the baselines, the
    advantage, and the contrasts of ``compare``."""
    levels = [str(level) for level in results["noise_scales"]]

    def header(first: str) -> list[str]:
        return [f"| {first} | " + " | ".join(f"x{l}" for l in levels) + " |", "|---" * (1 + len(levels)) + "|"]

    def signed(row: dict) -> str:
        return (f"{100 * row['difference']:+.1f} [{100 * row['low']:+.1f}, {100 * row['high']:+.1f}], "
                f"p = {row['p_mcnemar']:.2g}")

    lines = [f"# Sweep {results['sweep']}", "",
             f"{len(results['runs'])} runs; {results['trials_per_object']} trials per object ({', '.join(results['objects'])}) "
             f"on seeds {results['seeds']} per evaluation level (pose-noise scale x the env's noise).", ""]
    walls = results.get("train_wall_time_s", {})
    trained_here = [v for k, v in walls.items() if k not in results.get("included", {})]
    if trained_here:
        lines += [f"Training ({len(trained_here)} runs of this sweep, their model cards' wall times): "
                  f"{min(trained_here) / 60:.1f} to {max(trained_here) / 60:.1f} min per run, "
                  f"{sum(trained_here) / 3600:.1f} h of runs in all.", ""]
    if results.get("eval_time_s"):
        lines += [f"Evaluation: {results['eval_time_s'] / 60:.0f} min of wall time, summed over the calls that scored "
                  "something new.", ""]
    if results.get("included"):
        lines += [f"Runs found in the include folders (not trained by this sweep): "
                  f"{', '.join(f'{k} = {v}' for k, v in results['included'].items())}.", ""]
    if results["missing"]:
        lines += [f"Not finished yet (not in the table): {', '.join(results['missing'])}.", ""]
    lines += ["Success, pooled over seeds and objects [95 % Wilson interval]:", "",
              "| arm | trained at | condition | " + " | ".join(f"x{l}" for l in levels) + " |",
              "|---" * (3 + len(levels)) + "|"]
    for arm, groups in results["curves"].items():
        for group, by_condition in groups.items():
            for label, row in by_condition.items():
                cells = [f"{100 * row[l]['success']:.1f} % [{100 * row[l]['low']:.0f}, {100 * row[l]['high']:.0f}]"
                         if l in row else "" for l in levels]
                lines.append(f"| {arm} | {group} | {label} | " + " | ".join(cells) + " |")
    for kind, row in results.get("baselines", {}).items():
        cells = [f"{100 * row[l]['success']:.1f} % [{100 * row[l]['low']:.0f}, {100 * row[l]['high']:.0f}]"
                 if l in row else "" for l in levels]
        lines.append(f"| baseline: {kind} | | clean | " + " | ".join(cells) + " |")
    floor = results.get("baselines", {}).get("floor", {})
    if floor:
        lines += ["", "Share of the scripted floor's episodes whose probe touched a pad at all:", "", *header("probe"),
                  "| touched | " + " | ".join(f"{100 * floor[l]['probe_touched']:.1f} %" if l in floor else ""
                                             for l in levels) + " |"]
    if results["advantage"]:
        lines += ["", "Touch minus no touch (clean sensing; 95 % two-level bootstrap interval; McNemar's one-sided p):",
                  "", *header("trained at")]
        for group, row in results["advantage"].items():
            lines.append(f"| {group} | " + " | ".join(signed(row[l]) if l in row else "" for l in levels) + " |")
    for arm, pairs in results.get("contrasts", {}).items():
        for pair, by_condition in pairs.items():
            lines += ["", f"{arm}: {pair} (success difference; for a condition, then the difference of the drops from "
                      "clean sensing, with its two-level bootstrap interval):", "", *header("condition")]
            for label, row in by_condition.items():
                cells = []
                for l in levels:
                    if l not in row:
                        cells.append("")
                        continue
                    cell = signed(row[l])
                    if "drop_difference" in row[l]:
                        low, high = row[l]["drop_difference"]
                        cell += (f"; drops {100 * row[l]['drop']:+.1f} vs {100 * row[l]['reference_drop']:+.1f}, "
                                 f"difference [{100 * low:+.1f}, {100 * high:+.1f}]")
                    cells.append(cell)
                lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
