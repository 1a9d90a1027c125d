"""Sweeps: a grid of training runs (arms x seeds x env options), run locally or on a Ray cluster, then evaluated.

A sweep is a small TOML file (``sweeps/noise.toml``)::

    steps = 250000                      # every run's budget
    [grid]                              # every combination is one run
    touch = [true, false]
    seed = [0, 1, 2]
    noise_scale = [0.5, 1.0, 2.0]       # an env argument (TactileGraspEnv) or a TrainConfig field
    [env]                               # fixed env arguments of every run
    [train]                             # fixed TrainConfig fields of every run
    [evaluate]                          # what ``sweep --evaluate`` scores every finished run on
    noise_scales = [0.25, 0.5, 1.0, 2.0, 3.0]
    trials = 100

``expand`` turns it into ``RunSpec``s, each the existing ``training.train`` path with the arm's own tuning
(``training.ARM_TUNING``) into ``<root>/<name>``. ``run`` trains what is not finished: a run whose folder holds a
finished ``state.json`` and a model card naming its best checkpoint's sha256 is skipped, so a killed sweep
resumes (an interrupted run resumes from its checkpoint). Backends:

- ``"local"`` (the default; needs nothing running): a process pool, one training process per core;
- ``"ray"``: each run a Ray task with one CPU (``ray.init(address=...)``: ``"auto"`` or ``"HOST:PORT"`` joins
  a cluster started with ``ray start --head``; None starts a local instance). The workers write the run folders
  where ``root`` points, so on a cluster ``root`` must be a shared file system; ``return_folders=True`` sends
  each run folder back to the driver instead (as a tar archive), for clusters without one.

Seeds: training and validation as every run (``seeds.TRAINING``, ``seeds.VALIDATION``); ``evaluate`` scores on
``seeds.SWEEP`` (never used by a run, a design choice or another table).
"""
from __future__ import annotations

import dataclasses
import io
import itertools
import json
import tarfile
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from tactile_tutorial import checkpoints, runs, seeds
from tactile_tutorial.checks import check_choice, check_number, shown
from tactile_tutorial.training import ARM_TUNING, TrainConfig

BACKENDS = ("local", "ray")
SECTIONS = {"steps", "grid", "env", "train", "evaluate", "name"}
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
    """A parsed sweep file: ``runs`` (the expanded grid) and the ``evaluate`` section."""

    name: str
    runs: tuple[RunSpec, ...]
    evaluate: dict
    grid: dict


def _value_name(value) -> str:
    return json.dumps(value, sort_keys=True).replace('"', "").replace(" ", "") if isinstance(value, (dict, list)) \
        else str(value)


def expand(config: dict, name: str = "sweep") -> Sweep:
    """A ``Sweep`` from a parsed TOML dict (``load`` reads the file). Raises ``ValueError`` naming the key."""
    unknown = sorted(set(config) - SECTIONS)
    if unknown:
        raise ValueError(f"sweep {name!r}: unknown keys {unknown}; allowed: {sorted(SECTIONS)}")
    steps = config.get("steps", TrainConfig().total_steps)
    check_number(f"sweep {name!r}: steps", steps, low=1, integer=True)
    grid = dict(config.get("grid", {}))
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"sweep {name!r}: grid.{key}={shown(values)} is invalid: allowed: a non-empty list")
    grid.setdefault("touch", [True, False])
    grid.setdefault("seed", [0])
    for touch in grid["touch"]:
        if not isinstance(touch, bool):
            raise ValueError(f"sweep {name!r}: grid.touch value {shown(touch)} is invalid: allowed: true or false")
    env, train = dict(config.get("env", {})), dict(config.get("train", {}))
    unknown = sorted(set(train) - TRAIN_FIELDS)
    if unknown:
        raise ValueError(f"sweep {name!r}: train keys {unknown} are invalid: allowed: the TrainConfig fields "
                         f"{sorted(TRAIN_FIELDS)} (touch and seed belong in [grid], the budget in steps)")
    keys = list(grid)
    specs, names, checked = [], set(), set()
    for combo in itertools.product(*(grid[k] for k in keys)):
        point = dict(zip(keys, combo))
        env_kwargs, train_kwargs = dict(env), dict(train)
        for key, value in point.items():
            if key not in RESERVED:
                (train_kwargs if key in TRAIN_FIELDS else env_kwargs)[key] = value
        label = "_".join([runs.run_name(point["touch"], point["seed"])]
                         + [f"{k}{_value_name(v)}" for k, v in point.items() if k not in RESERVED and len(grid[k]) > 1])
        spec = RunSpec(point["touch"], point["seed"], steps, env_kwargs, train_kwargs, label)
        try:
            spec.config()
            key = json.dumps(env_kwargs, sort_keys=True)
            if key not in checked:            # the env arguments too, before anything trains (once per set)
                from tactile_tutorial.grasp_env import TactileGraspEnv

                TactileGraspEnv(**env_kwargs).close()
                checked.add(key)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"sweep {name!r}: run {label}: {exc}") from None
        if label in names:
            repeated = sorted(k for k in keys if len(grid[k]) != len({json.dumps(v, sort_keys=True) for v in grid[k]}))
            raise ValueError(f"sweep {name!r}: two runs would share the folder {label!r}: grid "
                             f"{', '.join(f'{k}={shown(grid[k])}' for k in repeated)} repeats a value; allowed: "
                             "distinct values per key")
        names.add(label)
        specs.append(spec)
    sweep = Sweep(config.get("name", name), tuple(specs), dict(config.get("evaluate", {})), grid)
    _evaluation_plan(sweep)           # a bad evaluate section is refused before anything trains
    return sweep


def load(path: str | Path) -> Sweep:
    """Read and expand a sweep file (TOML)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"sweep file {str(path)!r} does not exist (see sweeps/ for examples)")
    try:
        config = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"sweep file {path} is not valid TOML: {exc}") from None
    return expand(config, name=path.stem)


def finished(spec: RunSpec, root: str | Path) -> bool:
    """Whether ``root/<name>`` holds this run finished: its state at the budget with the same config, and a model
    card naming the sha256 of the best checkpoint it points at."""
    run = Path(root) / spec.name
    if not (run / runs.STATE).exists() or not (run / runs.MODEL_CARD).exists():
        return False
    state = runs.read_state(run)
    card = json.loads((run / runs.MODEL_CARD).read_text())
    if state.get("steps", 0) < spec.steps or state.get("config") != spec.config().to_json():
        return False
    best = runs.checkpoint_dir(run, "best")
    return best.exists() and card.get("sha256") == checkpoints.digest(best)


def train_one(spec: RunSpec, root: str | Path, command_root: str | Path | None = None) -> dict:
    """Train (or resume) one run into ``root/<name>`` and write its model card (``results.training_card``; its
    command names ``command_root/<name>``, by default the folder itself); returns the summary line's numbers."""
    from tactile_tutorial import training
    from tactile_tutorial.results import training_card

    run = Path(root) / spec.name
    started = time.time()
    if not finished(spec, root):
        import contextlib

        # what training prints (warnings, SB3's messages) goes to <root>/<name>.log, beside the run folder
        with open(Path(root) / f"{spec.name}.log", "a") as log, contextlib.redirect_stdout(log), \
                contextlib.redirect_stderr(log):
            print(f"training {spec.name}: {results_command(spec, command_root or root)}", flush=True)
            training.train(spec.config(), run, progress_bar=False)
            print(f"trained {run}", flush=True)
        card = training_card(run, Path(command_root) / spec.name if command_root else None)
        runs.atomic_write_text(run / runs.MODEL_CARD, json.dumps(card, indent=1))
        return summarize(spec, root, started, trained=True)
    return summarize(spec, root, started, trained=False)


def summarize(spec: RunSpec, root: str | Path, started: float, trained: bool) -> dict:
    """A finished run's progress-line numbers, from its model card; ``trained``: whether this call trained it."""
    card = json.loads((Path(root) / spec.name / runs.MODEL_CARD).read_text())
    return {"name": spec.name, "arm": card["arm"], "seed": spec.seed, "steps": card["steps"],
            "steps_per_s": card["steps"] / max(card["wall_time_s"], 1e-9),
            "best_validation": card["best_validation_success"], "wall_time_s": card["wall_time_s"],
            "this_call_s": round(time.time() - started, 1), "trained": trained}


def results_command(spec: RunSpec, root: str | Path) -> str:
    """The ``train`` command line that trains ``spec`` into ``root/<name>`` (for its log)."""
    from tactile_tutorial.results import train_command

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
        return_folders: bool = False, log=print) -> list[dict]:
    """Train every run of ``sweep`` not yet finished in ``root`` (finished ones are skipped here, before anything
    is sent anywhere); one progress line per run, "(finished before)" for those. Returns the summaries in the
    sweep's order (``"trained"``: whether this call trained the run)."""
    from tactile_tutorial.parallel import completed

    check_choice("run: backend", backend, list(BACKENDS))
    check_number("run: jobs", jobs, low=1, integer=True)
    named = str(root)                    # the model cards' commands name the folder as it was given
    root = Path(root).resolve()          # workers (Ray's on other machines too) must not depend on a cwd
    root.mkdir(parents=True, exist_ok=True)
    specs = list(sweep.runs)
    done = [finished(spec, root) for spec in specs]
    todo = [spec for spec, ready in zip(specs, done) if not ready]
    summaries: dict[str, dict] = {}
    for spec, ready in zip(specs, done):
        if ready:
            summaries[spec.name] = summarize(spec, root, time.time(), trained=False)
            log(progress_line(summaries[spec.name], len(summaries), len(specs)) + " (finished before)")
    if backend == "local":
        for k, summary in completed([(train_one, (spec, str(root), named)) for spec in todo], jobs):
            summaries[summary["name"]] = summary
            log(progress_line(summary, len(summaries), len(specs)))
    elif todo:
        from tactile_tutorial.extras import require

        ray = require("ray", purpose="the Ray backend of sweeps")
        if not ray.is_initialized():
            ray.init(address=address, include_dashboard=False, log_to_driver=False)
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


# ------------------------------------------------------------------------------------------- evaluation

EVALUATE_KEYS = {"noise_scales", "trials", "objects", "conditions"}


def _evaluation_plan(sweep: Sweep) -> dict:
    plan = {"noise_scales": [1.0], "trials": 100, "objects": None, "conditions": {}, **sweep.evaluate}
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
    from tactile_tutorial.noise import TactileNoise
    from tactile_tutorial.objects import OBJECT_NAMES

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
                                        or not set(plan["objects"]) <= set(OBJECT_NAMES) or not plan["objects"]):
        raise ValueError(f"sweep {sweep.name!r}: evaluate.objects={shown(plan['objects'])} is invalid: allowed: a "
                         f"non-empty list of {list(OBJECT_NAMES)}")
    return plan


def evaluate_run_at(run_dir: str, noise_scale: float, trials: int, objects: list, tactile_noise: dict | None) -> dict:
    """A finished run's best checkpoint on ``trials`` seeds per object from ``seeds.SWEEP`` at ``noise_scale`` (and
    optionally a tactile sensing condition): ``{object: [outcomes]}``."""
    from tactile_tutorial.evaluation import evaluate, load_policy
    from tactile_tutorial.grasp_env import TactileGraspEnv

    from tactile_tutorial.parallel import one_thread

    one_thread()
    run = Path(run_dir)
    state = runs.read_state(run)
    card = json.loads((run / runs.MODEL_CARD).read_text())
    config = state["config"]
    env_kwargs = {**config["env_kwargs"], "noise_scale": noise_scale}
    if tactile_noise is not None:
        env_kwargs["tactile_noise"] = tactile_noise
    env = TactileGraspEnv(object=list(objects), touch=config["touch"], **env_kwargs)
    model = load_policy(run / card["checkpoint"], env, expected_digest=card["sha256"])
    return evaluate(model, env, list(objects), n_trials=trials, seed=seeds.SWEEP)


def _group(spec: RunSpec, sweep: Sweep) -> str:
    """The run's grid point without its arm and seed: the runs a curve averages over."""
    parts = [f"{k}={_value_name(v)}" for k, v in {**spec.env_kwargs, **spec.train_kwargs}.items()
             if k in sweep.grid and len(sweep.grid[k]) > 1]
    return ", ".join(parts) or "all"


def evaluate(sweep: Sweep, root: str | Path, jobs: int = 2, log=print) -> dict:
    """Score every finished run at every evaluation level (and sensing condition, touch runs only), on the same
    ``seeds.SWEEP`` seeds; write ``results.json`` and ``results.md`` into ``root`` atomically; return the results.

    Per arm, training group (the grid point without arm and seed), condition and evaluation level: the pooled
    success with its Wilson interval and the per-seed means; per group pair (touch against no touch), the
    advantage with its two-level bootstrap interval and McNemar's paired p-value."""
    import numpy as np

    from tactile_tutorial.objects import OBJECT_NAMES
    from tactile_tutorial.parallel import map_tasks
    from tactile_tutorial.statistics import paired_summary, wilson_interval

    plan = _evaluation_plan(sweep)
    root = Path(root)
    objects = list(plan["objects"] or OBJECT_NAMES)
    conditions = {"clean": None, **plan["conditions"]}     # "clean" is refused as a condition's name
    done = [s for s in sweep.runs if finished(s, root)]
    if not done:
        raise FileNotFoundError(f"no finished runs of sweep {sweep.name!r} in {root}: run `sweep` first")
    jobs_list = [(s, level, label) for s in done for level in plan["noise_scales"] for label in conditions
                 if label == "clean" or s.touch]
    started = time.time()
    outcomes = map_tasks([(evaluate_run_at, (str(root / s.name), level, plan["trials"], objects, conditions[label]))
                          for s, level, label in jobs_list], jobs)
    table: dict = {}
    for (spec, level, label), result in zip(jobs_list, outcomes):
        cell = table.setdefault(runs.arm_name(spec.touch), {}).setdefault(_group(spec, sweep), {}) \
            .setdefault(label, {}).setdefault(str(level), {"seeds": [], "outcomes": []})
        cell["seeds"].append(spec.seed)
        cell["outcomes"].append(np.concatenate([np.asarray(result[o], dtype=float) for o in objects]))
    curves, advantage = {}, {}
    for arm, groups in table.items():
        for group, by_condition in groups.items():
            for label, levels in by_condition.items():
                for level, cell in levels.items():
                    matrix = np.array(cell["outcomes"])
                    k, n = int(matrix.sum()), matrix.size
                    low, high = wilson_interval(k, n)
                    curves.setdefault(arm, {}).setdefault(group, {}).setdefault(label, {})[level] = {
                        "success": k / n, "low": low, "high": high, "n": n, "seeds": cell["seeds"],
                        "per_seed": matrix.mean(axis=1).tolist()}
    for group, by_condition in table.get("touch", {}).items():
        other = table.get("no_touch", {}).get(group, {}).get("clean", {})
        for level, cell in by_condition["clean"].items():
            if level not in other:
                continue
            touch = dict(zip(cell["seeds"], cell["outcomes"]))
            no_touch = dict(zip(other[level]["seeds"], other[level]["outcomes"]))
            common = sorted(set(touch) & set(no_touch))          # runs paired by training seed
            if not common:
                continue
            a, b = np.array([touch[k] for k in common]), np.array([no_touch[k] for k in common])
            paired = paired_summary(a, b)
            advantage.setdefault(group, {})[level] = {
                "seeds": common, "difference": float(a.mean() - b.mean()), "low": paired["difference"][0],
                "high": paired["difference"][1], "p_mcnemar": paired["p_exact"], "touch_only": paired["a_only"],
                "no_touch_only": paired["b_only"]}
    results = {"sweep": sweep.name, "grid": sweep.grid, "objects": objects, "trials_per_object": plan["trials"],
               "seeds": seeds.describe(seeds.SWEEP, plan["trials"]), "noise_scales": plan["noise_scales"],
               "conditions": {k: v for k, v in conditions.items()}, "runs": [s.name for s in done],
               "missing": [s.name for s in sweep.runs if s not in done], "curves": curves, "advantage": advantage,
               "eval_time_s": round(time.time() - started, 1)}
    runs.atomic_write_text(root / runs.RESULTS_JSON, json.dumps(results, indent=1))
    runs.atomic_write_text(root / runs.RESULTS_MD, markdown(results))
    log(f"evaluated {len(done)} runs at {len(plan['noise_scales'])} levels in {results['eval_time_s']:.0f} s; "
        f"wrote {root / runs.RESULTS_JSON} and {runs.RESULTS_MD}")
    return results


def markdown(results: dict) -> str:
    """``results.md``: the success table per arm, group and condition across levels, and the advantage."""
    levels = [str(level) for level in results["noise_scales"]]
    lines = [f"# Sweep {results['sweep']}", "",
             f"{len(results['runs'])} runs; {results['trials_per_object']} trials per object ({', '.join(results['objects'])}) "
             f"on seeds {results['seeds']} per evaluation level (pose-noise scale x the env's noise).", ""]
    if results["missing"]:
        lines += [f"Not finished yet (not in the table): {', '.join(results['missing'])}.", ""]
    lines += ["| arm | trained at | condition | " + " | ".join(f"x{l}" for l in levels) + " |",
              "|---" * (3 + len(levels)) + "|"]
    for arm, groups in results["curves"].items():
        for group, by_condition in groups.items():
            for label, row in by_condition.items():
                cells = [f"{100 * row[l]['success']:.1f} % [{100 * row[l]['low']:.0f}, {100 * row[l]['high']:.0f}]"
                         if l in row else "" for l in levels]
                lines.append(f"| {arm} | {group} | {label} | " + " | ".join(cells) + " |")
    if results["advantage"]:
        lines += ["", "Touch minus no touch (clean sensing; 95 % two-level bootstrap interval; McNemar's one-sided p):", "",
                  "| trained at | " + " | ".join(f"x{l}" for l in levels) + " |", "|---" * (1 + len(levels)) + "|"]
        for group, row in results["advantage"].items():
            cells = [f"{100 * row[l]['difference']:+.1f} [{100 * row[l]['low']:+.1f}, {100 * row[l]['high']:+.1f}], "
                     f"p = {row[l]['p_mcnemar']:.2g}" if l in row else "" for l in levels]
            lines.append(f"| {group} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
