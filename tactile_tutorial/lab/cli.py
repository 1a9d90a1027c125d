"""Command line: train one arm, evaluate a checkpoint, or reproduce the whole experiment.

    python -m tactile_tutorial train --touch on --seed 0 --steps 120000 --out runs/touch_seed0
    python -m tactile_tutorial evaluate runs/touch_seed0 --trials 100
    python -m tactile_tutorial reproduce --seeds 0 1 2 --steps 120000 --out assets/checkpoints
    python -m tactile_tutorial results --out assets/checkpoints     (re-evaluate and re-tabulate only)
    python -m tactile_tutorial sweep sweeps/noise.toml [--backend ray --address auto] [--evaluate]

``train`` has one flag per ``TrainConfig`` field (``--n-envs 4``, ``--net-arch 64 64``, ``--objects column
sphere``, ``--normalize-observation`` / ``--no-normalize-observation``), each documented by the field's own
docstring (``train --help``); ``--env-kwargs`` takes ``TactileGraspEnv`` arguments as JSON, a ``hand``
(``HandConfig`` fields) and a ``reward`` (term scales by name) included. ``evaluate`` reads the arm and the
env arguments from the run's ``state.json``.

``reproduce`` trains every arm and seed (a sweep over its own grid, ``sweeps.run``: two processes at a time, one
per core; finished runs are kept, interrupted ones resumed), evaluates each best
checkpoint on 100 seeded trials per object (the paper-style table) and on 500 per object of the test seeds
(``seeds.TEST``, never tuned on), writes a model card beside each checkpoint, and writes the comparison
tables (``results.json``, ``results.md``) into ``--out``. ``sweep`` trains and evaluates any grid of runs
(``tactile_tutorial.lab.sweeps``).
"""
from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import json
import math
import re
import time
import typing
from pathlib import Path

from tactile_tutorial import seeds
from tactile_tutorial.extras import MissingExtra
from tactile_tutorial.grasp.objects import OBJECT_NAMES
from tactile_tutorial.lab.parallel import map_tasks, one_thread
from tactile_tutorial.lab.results import (BASELINES, SET_BY_FLAGS, TEST_BASELINES, baseline_row, runs_step,
                                          scoring_tasks, write_results)
from tactile_tutorial.learn import records, runs, training
from tactile_tutorial.learn.information import MIN_FIT
from tactile_tutorial.learn.resume import check_only_run_files
from tactile_tutorial.learn.training import TrainConfig

PROG = "python -m tactile_tutorial"


# ---------------------------------------------------------------------------------------------- value types

def _on_off(value: str) -> bool:
    if value not in ("on", "off"):
        raise argparse.ArgumentTypeError(f"--touch {value!r} is invalid: allowed: on, off")
    return value == "on"


def _int_at_least(low: int, high: int | None = None):
    """An argparse type: an integer >= ``low`` (and <= ``high``; argparse names the flag in its error)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid int value: {text!r}") from None
        if value < low or (high is not None and value > high):
            allowed = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"
            raise argparse.ArgumentTypeError(f"{text!r} is invalid: allowed: {allowed}")
        return value

    return parse


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid float value: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: allowed: a finite number")
    return value


def _json_value(text: str):
    """An argparse type: any JSON value (argparse prefixes the flag's name to the error)."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise argparse.ArgumentTypeError(f"{text!r} is not valid JSON ({exc})") from None


def _json_object(text: str) -> dict:
    """An argparse type: a JSON object (argparse prefixes the flag's name to the error)."""
    value = _json_value(text)
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: allowed: a JSON object {{\"name\": value, ...}}")
    return value


# ------------------------------------------------------------------------ train flags from TrainConfig's fields

def field_docstrings(cls) -> dict[str, str]:
    """``{field: docstring}`` of a dataclass whose fields each have a string literal right below them, read
    from its source with ``ast`` (whitespace collapsed); ``{}`` if the source cannot be read."""
    try:
        tree = ast.parse(inspect.getsource(inspect.getmodule(cls)))
    except (OSError, TypeError, SyntaxError):
        return {}
    classes = [n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls.__name__]
    classes = classes or [n for n in ast.walk(tree) if isinstance(n, ast.ClassDef) and n.name == cls.__name__]
    if not classes:
        return {}
    body = classes[0].body
    docs = {}
    for statement, following in zip(body, body[1:]):
        if (isinstance(statement, ast.AnnAssign) and isinstance(statement.target, ast.Name)
                and isinstance(following, ast.Expr) and isinstance(following.value, ast.Constant)
                and isinstance(following.value.value, str)):
            docs[statement.target.id] = " ".join(inspect.cleandoc(following.value.value).split())
    return docs


@dataclasses.dataclass(frozen=True)
class _Kind:
    """What a field holds, read from its annotation (or its default): ``bool``, ``int``, ``float``, ``str``,
    ``tuple`` of ``item`` (one of those), ``dict``, or ``json`` (anything else: given as JSON)."""

    name: str
    item: str | None = None

    def describe(self) -> str:
        if self.name == "tuple":
            return "a list of " + {"bool": "true or false values", "int": "integers", "float": "finite numbers",
                                   "str": "strings"}[self.item]
        return {"bool": "true or false", "int": "an integer", "float": "a finite number", "str": "a string",
                "dict": "a JSON object", "json": "a JSON value"}[self.name]


_SCALARS = {bool: "bool", int: "int", float: "float", str: "str"}


def _kind(annotation, default) -> _Kind:
    if annotation in _SCALARS:
        return _Kind(_SCALARS[annotation])
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is tuple and len(args) == 2 and args[1] is Ellipsis and args[0] in _SCALARS:
        return _Kind("tuple", _SCALARS[args[0]])
    if annotation is dict or origin is dict:
        return _Kind("dict")
    # an annotation this does not read (a string that did not resolve, a Union, ...): go by the default
    if type(default) in _SCALARS:
        return _Kind(_SCALARS[type(default)])
    if isinstance(default, tuple) and default and len({type(v) for v in default}) == 1 \
            and type(default[0]) in _SCALARS:
        return _Kind("tuple", _SCALARS[type(default[0])])
    if isinstance(default, dict):
        return _Kind("dict")
    return _Kind("json")


def _default(f: dataclasses.Field):
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return None


def _config_fields() -> dict[str, tuple[_Kind, object]]:
    """``{field: (kind, default)}`` of every ``TrainConfig`` field, in declaration order."""
    try:
        hints = typing.get_type_hints(TrainConfig)
    except Exception:  # an annotation that does not evaluate here: fall back to the defaults' types
        hints = {}
    out = {}
    for f in dataclasses.fields(TrainConfig):
        default = _default(f)
        out[f.name] = (_kind(hints.get(f.name, f.type), default), default)
    return out


def flag(name: str) -> str:
    """The train flag that sets a ``TrainConfig`` field: ``n_envs`` -> ``--n-envs``, ``total_steps`` -> ``--steps``."""
    return "--steps" if name == "total_steps" else "--" + name.replace("_", "-")


FIELD_FLAGS = {name: flag(name) for name in _config_fields() if name not in SET_BY_FLAGS}
"""``{TrainConfig field: train flag}`` of the generated flags: every field but those with a dedicated flag."""

_DEST = "field__"  # the generated flags' argparse destinations, apart from the dedicated flags'


def _shown(value) -> str:
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, tuple):
        return " ".join(str(v) for v in value)
    if isinstance(value, dict):
        return json.dumps(value)
    return str(value)


def _help(name: str, docs: dict, default=dataclasses.MISSING) -> str:
    text = docs.get(name) or f"TrainConfig.{name}"
    if default is not dataclasses.MISSING:
        text += f" (default: {_shown(default)})"
    return text.replace("%", "%%")  # argparse %-formats help strings


_ARG_TYPES = {"int": int, "float": _finite_float, "str": str}


def _add_field_flags(parser: argparse.ArgumentParser) -> None:
    """One flag per ``TrainConfig`` field not in ``SET_BY_FLAGS``, typed by the field, helped by its docstring.

    Their default is ``SUPPRESS``: only the flags given reach ``TrainConfig``, which keeps its own defaults.
    """
    docs = field_docstrings(TrainConfig)
    group = parser.add_argument_group("TrainConfig fields (each flag's default is the field's)")
    for name, (kind, default) in _config_fields().items():
        if name not in FIELD_FLAGS:
            continue
        common = dict(dest=_DEST + name, default=argparse.SUPPRESS, help=_help(name, docs, default))
        if kind.name == "bool":
            group.add_argument(FIELD_FLAGS[name], action=argparse.BooleanOptionalAction, **common)
        elif kind.name == "tuple":
            group.add_argument(FIELD_FLAGS[name], nargs="+", type=_ARG_TYPES.get(kind.item, str),
                               metavar={"int": "N", "float": "X"}.get(kind.item, "NAME"), **common)
        elif kind.name in ("dict", "json"):
            group.add_argument(FIELD_FLAGS[name], type=_json_object if kind.name == "dict" else _json_value,
                               metavar="JSON", **common)
        else:
            group.add_argument(FIELD_FLAGS[name], type=_ARG_TYPES[kind.name], metavar=name.upper(), **common)


def _from_json(name: str, kind: _Kind, value):
    """A ``--train-kwargs`` value as the field's type (a list as a tuple, an int as a float); ``None`` if it is
    not one."""
    def scalar(k: str, v):
        if k == "bool":
            return v if isinstance(v, bool) else None
        if k == "int":
            return v if isinstance(v, int) and not isinstance(v, bool) else None
        if k == "float":
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            return float(v) if ok else None
        return v if isinstance(v, str) else None

    if kind.name == "tuple":
        if not isinstance(value, (list, tuple)):
            return None
        items = [scalar(kind.item, v) for v in value]
        return None if any(v is None for v in items) else tuple(items)
    if kind.name == "dict":
        return value if isinstance(value, dict) else None
    if kind.name == "json":
        return value
    return scalar(kind.name, value)


def _fail(message: str) -> typing.NoReturn:
    raise SystemExit(f"error: {message}")


def config_from_args(args) -> TrainConfig:
    """The ``TrainConfig`` the train command's arguments ask for; ``SystemExit`` naming the flag otherwise."""
    fields = _config_fields()
    source: dict[str, str] = {}  # field -> the flag that set it, for the errors
    values: dict = {}
    train_kwargs = args.train_kwargs or {}
    allowed = list(FIELD_FLAGS)
    unknown = sorted(set(train_kwargs) - set(allowed))
    if unknown:
        _fail(f"--train-kwargs {json.dumps(train_kwargs)!r} is invalid: unknown fields {unknown}; allowed: "
              f"{allowed} (touch, seed, steps and env arguments have their own flags)")
    for name, value in train_kwargs.items():
        kind = fields[name][0]
        converted = _from_json(name, kind, value)
        if converted is None:
            _fail(f"--train-kwargs: {name}={value!r} is invalid: allowed: {kind.describe()} (like {FIELD_FLAGS[name]})")
        values[name], source[name] = converted, "--train-kwargs"
    for name, option in FIELD_FLAGS.items():
        if hasattr(args, _DEST + name):
            value = getattr(args, _DEST + name)
            value = tuple(value) if isinstance(value, list) else value
            if name in values and values[name] != value:
                _fail(f"{option} and --train-kwargs both set {name} ({_shown(value)!r} and {_shown(values[name])!r}): "
                      "give it once")
            values[name], source[name] = value, option
    source.update(touch="--touch", seed="--seed", total_steps="--steps", env_kwargs="--env-kwargs")
    env_kwargs = args.env_kwargs or {}
    _check_env_kwargs(env_kwargs)
    try:
        config = TrainConfig(touch=args.touch, seed=args.seed, total_steps=args.steps, env_kwargs=env_kwargs,
                             **values)
    except ValueError as exc:
        named = re.match(r"TrainConfig\.(\w+)", str(exc))
        option = source.get(named.group(1), "") if named else ""
        _fail(f"{option + ': ' if option else ''}{exc}")
    _check_env(config)
    return config


_ENV_SET_BY_FLAGS = {"object": "--objects", "touch": "--touch"}


def _check_env_kwargs(env_kwargs: dict) -> None:
    from tactile_tutorial.grasp.env import TactileGraspEnv

    for key, option in _ENV_SET_BY_FLAGS.items():
        if key in env_kwargs:
            _fail(f"--env-kwargs: {key!r} is set by {option}, not through the env arguments")
    parameters = inspect.signature(TactileGraspEnv.__init__).parameters
    if not any(p.kind is p.VAR_KEYWORD for p in parameters.values()):
        allowed = [p for p in parameters if p != "self" and p not in _ENV_SET_BY_FLAGS]
        unknown = sorted(set(env_kwargs) - set(allowed))
        if unknown:
            _fail(f"--env-kwargs: unknown TactileGraspEnv arguments {unknown}; allowed: {allowed}")


def _check_env(config: TrainConfig) -> None:
    """Build the run's env once, so that a bad env argument fails now, named, not in the first rollout."""
    from tactile_tutorial.grasp.env import TactileGraspEnv

    try:
        env = TactileGraspEnv(object=list(config.objects), touch=config.touch, **config.env_kwargs)
    except (ValueError, TypeError) as exc:
        _fail(f"--env-kwargs {json.dumps(config.env_kwargs)!r} is invalid: {exc}")
    env.close()


# -------------------------------------------------------------------------------------------------- commands

def cmd_train(args) -> None:
    config = config_from_args(args)
    out = runs.make_folder(args.out, "--out", create=False)    # train makes it, once nothing refused the command
    state = runs.read_state(out) if (out / runs.STATE).exists() and not args.overwrite else None
    complete = bool(state and state.get("checkpoint") and state.get("steps", 0) >= config.total_steps)
    if complete:
        print(f"{out} is complete at {state['steps']} steps: nothing to do (a larger --steps extends it, "
              "--overwrite trains it again)")
    elif state and state.get("checkpoint"):
        print(f"resuming {out} from its checkpoint at step {state['steps']}", flush=True)
    training.train(config, args.out, progress_bar=not args.no_progress, overwrite=args.overwrite)  # checks the config
    if not complete:
        print(f"trained {args.out}")


def cmd_convert(args) -> None:
    """Convert run folders of an older version (SB3 zips) into this version's checkpoints, in place."""
    for run in args.runs:
        print(f"converted {run}: {training.convert_run(run)}")


def cmd_evaluate(args) -> None:
    from tactile_tutorial.learn.evaluation import evaluate, load_policy, success_table

    checkpoint = runs.resolve_checkpoint(args.checkpoint)  # a run folder: its best checkpoint
    if not checkpoint.exists():
        raise FileNotFoundError(f"checkpoint {str(checkpoint)!r} does not exist")
    if checkpoint.is_dir() and checkpoint.parent.name != runs.CHECKPOINTS and not (checkpoint / "manifest.json").exists():
        raise FileNotFoundError(f"{checkpoint} is neither a run folder (it holds no {runs.STATE}) nor a checkpoint "
                                "folder (it holds no manifest.json)")
    run_dir = runs.run_of(checkpoint)
    try:
        state = runs.read_state(run_dir)
    except FileNotFoundError as exc:
        raise FileNotFoundError(f"{exc}. evaluate reads the run's arm and env arguments from its {runs.STATE}: "
                                "give a run folder `train` wrote (e.g. runs/touch_seed0) or a checkpoint in its "
                                f"{runs.CHECKPOINTS}/ folder") from None
    config = state["config"]
    if args.touch is not None and args.touch != config["touch"]:
        _fail(f"--touch {'on' if args.touch else 'off'} disagrees with {run_dir / runs.STATE}, whose run "
              f"was trained with touch {'on' if config['touch'] else 'off'}")
    # the run's own env arguments (an ablation's phases, pads or rewards), so the checkpoint meets its own task
    env = records.run_env(config)
    # a model card names the digest its checkpoint was evaluated with
    card = runs.read_model_card(run_dir) if (run_dir / runs.MODEL_CARD).exists() else {}
    expected = card.get("sha256") if run_dir / card.get("checkpoint", "") == checkpoint else None
    model = load_policy(checkpoint, env, expected_digest=expected)
    one_thread()
    table = success_table({"run": evaluate(model, env, OBJECT_NAMES, n_trials=args.trials)})["run"]
    print(f"{checkpoint} ({'digest checked against ' + str(run_dir / runs.MODEL_CARD) if expected else 'no model card: digest not checked'})")
    for name, row in table.items():
        print(f"{name:10s} {row['rate']:6.1%}  [{row['low']:.1%}, {row['high']:.1%}]  n={row['n']}")


REPRODUCE_TEST_TRIALS = 500  # test-seed trials per object that reproduce scores its new runs on


def cmd_reproduce(args) -> None:
    """The shipped experiment as a sweep over its own grid (both arms x ``--seeds``, ``sweeps.run`` on the local
    backend), then ``results``. Finished runs are kept (``--overwrite`` retrains them), interrupted ones resume."""
    from tactile_tutorial.lab import sweeps

    duplicates = sorted({s for s in args.seeds if args.seeds.count(s) > 1})
    if duplicates:
        _fail(f"--seeds {' '.join(map(str, args.seeds))} is invalid: seeds {duplicates} repeat (each seed trains "
              "one run folder per arm)")
    try:   # a bad --steps fails here, naming the flag, not in every training process
        sweep = sweeps.expand({"steps": args.steps, "grid": {"touch": [True, False], "seed": list(args.seeds)}},
                              name="reproduce")
    except ValueError as exc:
        _fail(f"--steps: {exc}")
    out = runs.make_folder(args.out, "--out")
    if args.overwrite:
        for spec in sweep.runs:
            check_only_run_files(out / spec.name, "--overwrite")
            runs.clear_run(out / spec.name)
            (out / f"{spec.name}.log").unlink(missing_ok=True)   # its log goes with it
    started = time.time()
    summaries = sweeps.run(sweep, out, backend="local", jobs=args.jobs, log=lambda line: print(line, flush=True))
    args.train_time = time.time() - started
    if args.test_trials is None:   # a new set of runs gets its one evaluation on the test seeds; kept runs keep theirs
        args.test_trials = REPRODUCE_TEST_TRIALS if any(s["trained"] for s in summaries) else 0
    cmd_results(args)


def cmd_results(args) -> None:
    """Evaluate every run in ``--out`` on the paper-style and the test seeds, plus the baselines; write the
    tables. ``--out`` is locked meanwhile (``runs.locked``): a second writer is refused."""
    out = Path(args.out)
    if not out.is_dir():
        _fail(f"--out {str(out)!r} is invalid: allowed: a folder of trained runs (folders *_seed* with a {runs.STATE})")
    with runs.locked(out, "results folder"):
        _results(args, out)


def _results(args, out: Path) -> None:
    if getattr(args, "tabulate", False):
        return tabulate(out)
    if args.test_trials is None:
        args.test_trials = 0  # keep each model card's test evaluation of the same checkpoint
    one_thread()
    found = sorted(p for p in out.glob("*_seed*") if (p / runs.STATE).exists())
    if not found:
        _fail(f"no trained runs (folders *_seed* with a {runs.STATE}) in {out}")
    physics = _one_step(out, [runs.read_state(run)["config"] for run in found])   # the baselines play it
    started = time.time()
    # independent, seeded jobs: the decoders first (the longest), then the runs and the scripted baselines, per env,
    # split and object, each task playing every run and baseline of its env together (results.scoring_tasks)
    decoders = [label for label in BASELINES if BASELINES[label].startswith("decoder")]
    scripted = {"evaluation": [label for label in BASELINES if label not in decoders]}
    if args.test_trials:
        scripted["test"] = list(TEST_BASELINES)
    scoring, assemble = scoring_tasks(found, args.trials, OBJECT_NAMES, args.test_trials, scripted, physics)
    tasks = [(baseline_row, (label, args.trials, seeds.EVALUATION, args.decoder_fit, physics)) for label in decoders]
    done = map_tasks(tasks + scoring, args.jobs)
    cards, rows = assemble(done[len(tasks):])
    baselines = {label: {**rows["evaluation"], **dict(zip(decoders, done[:len(tasks)]))}[label] for label in BASELINES}
    if args.test_trials:
        test_baselines = {label: rows["test"][label] for label in TEST_BASELINES}
    else:  # the cards keep their test evaluations: keep the baselines scored on the same test seeds with them
        test_baselines = _previous_test_baselines(out, cards)
    eval_time = time.time() - started
    train_time = getattr(args, "train_time", None)    # reproduce's training, when it trained
    write_results(out, cards, baselines, train_time=train_time, eval_time=eval_time,
                  total_time=(train_time or 0) + time.time() - started, test_baselines=test_baselines)


def _one_step(out: Path, cards_or_configs: list[dict]) -> dict:
    """The one physics step the runs in ``out`` trained at (``results.runs_step``), or exit naming the folder."""
    try:
        return runs_step(cards_or_configs)
    except ValueError as exc:
        _fail(f"--out {out}: {exc}")


def _previous_test_baselines(out: Path, cards: list[dict]) -> dict | None:
    """The last ``results`` run's test-seed baselines, if they were scored on the seeds the cards' kept test
    evaluations use (else ``None``: the test table is then written without baseline rows)."""
    path = out / runs.RESULTS_JSON
    before = json.loads(path.read_text()) if path.exists() else {}
    previous = before.get("test", {})
    same = [(c["test"]["seeds"], c["test"]["trials_per_object"]) for c in cards if "test" in c]
    # the step its baselines played (a results.json without "physics" is as old as the 2 ms runs)
    if previous.get("baselines") and same and set(same) == {(previous["seeds"], previous["trials_per_object"])} \
            and records.recorded_step(before) == runs_step(cards):
        return previous["baselines"]
    return None


SWEEP_FIGURE = "results.png"
"""The figure ``sweep --evaluate`` draws for a sweep over noise levels (``sweep_plots.where_touch_pays``)."""


def write_sweep_figure(results: dict, path: Path) -> None:
    """``sweep_plots.where_touch_pays`` for a sweep's results, written atomically (a temporary file renamed)."""
    import os

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tactile_tutorial.lab.sweep_plots import where_touch_pays

    fig = where_touch_pays(results, title=f"Sweep {results['sweep']}: {len(results['runs'])} runs, "
                                          f"{results['trials_per_object']} trials per object and level")
    partial = path.with_name(path.name + ".partial.png")
    fig.savefig(partial, dpi=110)
    plt.close(fig)
    os.replace(partial, path)


def cmd_sweep(args) -> None:
    from tactile_tutorial.lab import sweeps

    sweep = sweeps.load(args.file)
    out = runs.make_folder(args.out if args.out is not None else Path("assets") / "sweeps" / Path(args.file).stem,
                           "--out", create=False)               # sweep makes it; --evaluate never does
    if args.evaluate:
        results = sweeps.score(sweep, out, jobs=args.jobs)
        if len(results["noise_scales"]) > 1 and results["advantage"]:
            write_sweep_figure(results, out / SWEEP_FIGURE)
            print(f"wrote {out / SWEEP_FIGURE}", flush=True)
        return
    print(f"sweep {sweep.name}: {len(sweep.runs)} runs in {out} ({args.backend})", flush=True)
    sweeps.run(sweep, out, backend=args.backend, jobs=args.jobs, address=args.address,
               return_folders=args.return_folders, log=lambda line: print(line, flush=True), overwrite=args.overwrite)


def tabulate(out: Path) -> None:
    """Rewrite the tables from the model cards (each checked against its checkpoint) and the baselines of the last
    ``results`` run, evaluating nothing: for a change to the tables' statistics or layout."""
    previous, cards = runs.load_runs(out)
    cards = [c for arm in cards.values() for c in arm.values()]
    physics = _one_step(out, cards)
    played = records.recorded_step(previous)   # the baselines' step (absent: as old as the 2 ms runs)
    if played != physics:
        _fail(f"--out {out}: its baselines were played at {played}, its runs trained at {physics}: run `results` "
              "(without --tabulate) to play the baselines again")
    train_time = previous.get("train_time_s")
    write_results(out, cards, previous["baselines"], train_time=train_time, eval_time=previous["eval_time_s"],
                  total_time=(train_time or 0) + previous["eval_time_s"],
                  test_baselines=previous.get("test", {}).get("baselines"))


# ---------------------------------------------------------------------------------------------------- parser

def _results_options() -> argparse.ArgumentParser:
    """The options of the results step, shared by ``results`` and ``reproduce`` (which ends with it)."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--trials", type=_int_at_least(1, len(seeds.RANGES["EVALUATION"])), default=100,
                   help="evaluation trials per object, on seeds 0..trials-1 (default: 100)")
    p.add_argument("--decoder-fit", type=_int_at_least(MIN_FIT, len(seeds.RANGES["DECODER_FIT"])), default=600,
                   help="episodes to fit each arm's decoder baseline on (default: 600)")
    p.add_argument("--test-trials", type=_int_at_least(0, 1_000_000), default=None,
                   help=f"trials per object on the test seeds (from {seeds.TEST}, never tuned on: score them once "
                        "per set of runs); 0 keeps each model card's test evaluation of the same checkpoint "
                        f"(default: 0 for results, {REPRODUCE_TEST_TRIALS} for reproduce, which trains a new set)")
    p.add_argument("--jobs", type=_int_at_least(1), default=2,
                   help="processes at once, one per core: training runs (reproduce), then evaluations (default: 2)")
    p.add_argument("--out", default="assets/checkpoints",
                   help="folder of the runs <arm>_seed<k> and of results.json, results.md "
                        "(default: assets/checkpoints)")
    return p


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    fields = _config_fields()
    docs = field_docstrings(TrainConfig)

    p = sub.add_parser("train", help="train one arm", description="Train one arm into a run folder (resumed if it "
                       "holds a checkpoint). Every TrainConfig field has its flag.")
    p.add_argument("--touch", type=_on_off, required=True, metavar="{on,off}", help="on | off: " + _help("touch", docs))
    p.add_argument("--seed", type=_int_at_least(0), default=fields["seed"][1], help=_help("seed", docs, fields["seed"][1]))
    p.add_argument("--steps", type=_int_at_least(1), default=fields["total_steps"][1],
                   help=_help("total_steps", docs, fields["total_steps"][1]))
    p.add_argument("--out", required=True, help="run folder (resumed if it holds a checkpoint)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--overwrite", action="store_true", help="replace a finished, shipped or older run in --out "
                   "(without it such a folder is refused; an interrupted run is always resumed)")
    p.add_argument("--env-kwargs", type=_json_object, default=None, metavar="JSON",
                   help=_help("env_kwargs", docs) + ' As JSON, e.g. \'{"hand_phases": ["probe", "release", '
                   '"recenter", "grasp", "lift"]}\', a pad \'{"hand": {"sensor": {"design": "taxel_pad", "rows": 3, '
                   '"cols": 5, "pitch": 0.0045}}}\' or reward scales \'{"reward": {"hand_displacement": -5.0}}\'.')
    p.add_argument("--train-kwargs", type=_json_object, default=None, metavar="JSON",
                   help='TrainConfig fields as JSON, as the field flags below set them (for scripts), e.g. '
                   '\'{"ent_coef": 0.01, "learning_rate": 1e-4}\'')
    _add_field_flags(p)
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("evaluate", help="evaluate a checkpoint on seeded trials per object")
    p.add_argument("checkpoint", help=f"a run folder (its best checkpoint; its {runs.STATE} gives the arm and the "
                   f"env arguments), or a checkpoint folder in its {runs.CHECKPOINTS}/")
    p.add_argument("--trials", type=_int_at_least(1, len(seeds.RANGES["EVALUATION"])), default=100,
                   help="trials per object, on seeds 0..trials-1 (default: 100)")
    p.add_argument("--touch", type=_on_off, default=None, metavar="{on,off}",
                   help=f"on | off: checked against the run's {runs.STATE} (the arm is read from it)")
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser("convert", help="convert run folders of an older version (SB3 .zip checkpoints) in place")
    p.add_argument("runs", nargs="+", help="run folders holding best.zip (+ best_vecnormalize.pkl) from an older version; nothing in them "
                   "is executed: only weights and allow-listed statistics are read")
    p.set_defaults(func=cmd_convert)

    results_options = _results_options()
    p = sub.add_parser("reproduce", parents=[results_options],
                       help="train all arms and seeds, evaluate, write the table")
    p.add_argument("--seeds", type=_int_at_least(0), nargs="+", default=[0, 1, 2],
                   help="training seeds, each trains both arms (default: 0 1 2)")
    p.add_argument("--steps", type=_int_at_least(1), default=fields["total_steps"][1],
                   help=f"environment steps per run (default: {fields['total_steps'][1]})")
    p.add_argument("--overwrite", action="store_true", help="retrain runs whose folders hold finished or shipped "
                   "runs (without it those are kept and only evaluated; interrupted runs are resumed)")
    p.set_defaults(func=cmd_reproduce)
    p = sub.add_parser("results", parents=[results_options],
                       help="evaluate every run in a folder, with baselines; write the table")
    p.add_argument("--tabulate", action="store_true", help="evaluate nothing: rewrite the table from the model "
                   "cards (checked against their checkpoints) and the last run's baselines and times")
    p.set_defaults(func=cmd_results)
    p = sub.add_parser("sweep", help="train a grid of runs (locally or on a Ray cluster); --evaluate scores them",
                       description="Train every run of a sweep file (sweeps/*.toml: arms x seeds x env options) that "
                       "is not finished in --out (a killed sweep resumes), then, with --evaluate, score what has "
                       "finished at every evaluation level and write results.json and results.md.")
    p.add_argument("file", help="the sweep file (TOML), e.g. sweeps/noise.toml")
    p.add_argument("--out", default=None, help="the sweep's folder (default: assets/sweeps/<file's name>)")
    p.add_argument("--backend", choices=["local", "ray"], default="local",
                   help="local: a process pool on this machine (default); ray: Ray tasks, one CPU each")
    p.add_argument("--address", default=None, help="with --backend ray: a cluster's HOST:PORT or 'auto' "
                   "(default: start a local Ray instance)")
    p.add_argument("--return-folders", action="store_true", help="with --backend ray: send each run folder back "
                   "to this machine (for a cluster without a shared file system)")
    p.add_argument("--jobs", type=_int_at_least(1), default=2, help="local processes at once, one per core (default: 2)")
    p.add_argument("--evaluate", action="store_true", help="train nothing: score every finished run and write the "
                   "tables")
    p.add_argument("--overwrite", action="store_true", help="train again, from the start, runs kept without their "
                   "checkpoints (the sweep folders in assets/sweeps); without it they are refused, as train refuses them")
    p.set_defaults(func=cmd_sweep)
    parser.commands = sub.choices  # {command: its parser}, for command_parsers
    return parser


def command_parsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """``{command: its parser}`` of a ``build_parser()`` parser."""
    return dict(parser.commands)


def main(argv=None) -> None:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except (ValueError, FileNotFoundError, MissingExtra) as exc:  # bad input the library named: no traceback
        raise SystemExit(f"error: {exc}") from None
    except OSError as exc:        # the file system said no (a read-only folder, a full disk, a name too long)
        where = f"{exc.filename}: " if exc.filename else ""
        raise SystemExit(f"error: {where}{exc.strerror or exc} ({type(exc).__name__})") from None


if __name__ == "__main__":
    main()
