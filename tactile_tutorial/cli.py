"""Command line: train one arm, evaluate a checkpoint, or reproduce the whole experiment.

    python -m tactile_tutorial train --touch on --seed 0 --steps 250000 --out runs/touch_seed0
    python -m tactile_tutorial evaluate runs/touch_seed0/best.zip --trials 100
    python -m tactile_tutorial reproduce --seeds 0 1 2 --steps 250000 --out assets/checkpoints
    python -m tactile_tutorial results --out assets/checkpoints     (re-evaluate and re-tabulate only)

``reproduce`` trains every arm and seed (two processes at a time: one per core), evaluates each best
checkpoint on 100 seeded trials per object, writes a model card beside each checkpoint, and writes the
comparison table (``results.json``, ``results.md``) into ``--out``.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import shlex
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from tactile_tutorial.objects import OBJECT_NAMES
from tactile_tutorial.training import ARM_TUNING, arm_name, atomic_write_text, run_name


def _on_off(value: str) -> bool:
    if value not in ("on", "off"):
        raise argparse.ArgumentTypeError(f"--touch {value!r} is invalid: allowed: on, off")
    return value == "on"


_SET_BY_FLAGS = ("touch", "seed", "total_steps", "env_kwargs")
"""TrainConfig fields the train command sets with its own flags, not through --train-kwargs."""


def cmd_train(args) -> None:
    from tactile_tutorial.training import TrainConfig, train

    env_kwargs = json.loads(args.env_kwargs) if args.env_kwargs else {}
    train_kwargs = json.loads(args.train_kwargs) if args.train_kwargs else {}
    allowed = [f for f in TrainConfig.__dataclass_fields__ if f not in _SET_BY_FLAGS]
    unknown = sorted(set(train_kwargs) - set(allowed))
    if unknown:
        raise SystemExit(f"--train-kwargs {args.train_kwargs!r} is invalid: unknown fields {unknown}; allowed: "
                         f"{allowed} (touch, seed, steps and env arguments have their own flags)")
    config = TrainConfig(touch=args.touch, seed=args.seed, total_steps=args.steps, env_kwargs=env_kwargs,
                         **{k: tuple(v) if isinstance(v, list) else v for k, v in train_kwargs.items()})
    train(config, args.out, progress_bar=not args.no_progress)
    print(f"trained {args.out}")



def train_command(config: dict, out) -> str:
    """The ``train`` command line that reproduces a run from its saved config (for its model card)."""
    from tactile_tutorial.training import TrainConfig

    defaults = TrainConfig().to_json()
    changed = {k: v for k, v in config.items() if k not in _SET_BY_FLAGS and v != defaults.get(k)}
    command = (f"python -m tactile_tutorial train --touch {'on' if config['touch'] else 'off'} "
               f"--seed {config['seed']} --steps {config['total_steps']} --out {out}")
    if config.get("env_kwargs"):
        command += f" --env-kwargs {shlex.quote(json.dumps(config['env_kwargs']))}"
    if changed:
        command += f" --train-kwargs {shlex.quote(json.dumps(changed))}"
    return command


def evaluate_run(run_dir: Path, trials: int, objects=OBJECT_NAMES) -> dict:
    """Evaluate a run's best checkpoint on seeds 0..trials-1 per object; write its model card; return it."""
    from tactile_tutorial.evaluation import evaluate, load_policy, success_table
    from tactile_tutorial.grasp_env import TactileGraspEnv

    state = json.loads((run_dir / "state.json").read_text())
    config = state["config"]
    env = TactileGraspEnv(object=list(objects), touch=config["touch"], **config["env_kwargs"])
    checkpoint = run_dir / "best.zip"
    model = load_policy(checkpoint, env)
    started = time.time()
    outcomes = evaluate(model, env, objects, n_trials=trials)
    table = success_table({"run": outcomes})["run"]
    card = {
        "command": train_command(config, run_dir),
        "arm": arm_name(config["touch"]),
        "seed": config["seed"],
        "steps": state["steps"],
        "best_step": state.get("best_step"),
        "best_validation_success": state.get("best_validation"),
        "wall_time_s": round(state["wall_time"], 1),
        "versions": state["versions"],
        "config": config,
        "checkpoint": checkpoint.name,
        "sha256": hashlib.sha256(checkpoint.read_bytes()).hexdigest(),
        "evaluation": {"trials_per_object": trials, "seeds": f"0..{trials - 1}", "deterministic": True,
                       "success": table, "outcomes": {k: [int(x) for x in v] for k, v in outcomes.items()},
                       "wall_time_s": round(time.time() - started, 1)},
    }
    atomic_write_text(run_dir / "model_card.json", json.dumps(card, indent=1))
    return card


def cmd_evaluate(args) -> None:
    from tactile_tutorial.evaluation import evaluate, load_policy, success_table
    from tactile_tutorial.grasp_env import TactileGraspEnv

    checkpoint = Path(args.checkpoint)
    state = checkpoint.parent / "state.json"
    config = json.loads(state.read_text())["config"] if state.exists() else {"touch": True, "env_kwargs": {}}
    touch = config["touch"] if args.touch is None else args.touch
    # the run's own env arguments (an ablation's phases or weights), so the checkpoint meets its own task
    env = TactileGraspEnv(object=list(OBJECT_NAMES), touch=touch, **config.get("env_kwargs", {}))
    import torch

    torch.set_num_threads(1)
    model = load_policy(checkpoint, env)
    table = success_table({"run": evaluate(model, env, OBJECT_NAMES, n_trials=args.trials)})["run"]
    for name, row in table.items():
        print(f"{name:10s} {row['rate']:6.1%}  [{row['low']:.1%}, {row['high']:.1%}]  n={row['n']}")


def cmd_reproduce(args) -> None:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = [(touch, seed) for seed in args.seeds for touch in (True, False)]
    started = time.time()
    running: list[subprocess.Popen] = []
    for touch, seed in jobs:
        run_dir = out / run_name(touch, seed)
        cmd = [sys.executable, "-m", "tactile_tutorial", "train", "--touch", "on" if touch else "off",
               "--seed", str(seed), "--steps", str(args.steps), "--out", str(run_dir), "--no-progress"]
        if ARM_TUNING[touch]:
            cmd += ["--train-kwargs", json.dumps(ARM_TUNING[touch])]
        while len(running) >= args.jobs:
            running = [p for p in running if p.poll() is None]
            time.sleep(2)
        print("started:", " ".join(cmd[1:]), flush=True)
        log = open(run_dir.parent / f"{run_dir.name}.log", "w")
        running.append(subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT))
    for p in running:
        p.wait()
    failed = [j for j in jobs if not (out / run_name(*j) / "best.zip").exists()]
    if failed:
        raise SystemExit(f"training failed for {failed}; see the .log files in {out}")
    args.train_time = time.time() - started
    cmd_results(args)


def _one_thread() -> None:
    import torch

    torch.set_num_threads(1)


def cmd_results(args) -> None:
    """Evaluate every run in ``--out`` plus the scripted baselines and information bounds; write the table."""
    import torch

    torch.set_num_threads(1)  # policy inference is tiny; more threads only contend with the other core
    out = Path(args.out)
    runs = sorted(p for p in out.glob("*_seed*") if (p / "best.zip").exists())
    if not runs:
        raise SystemExit(f"no trained runs (folders *_seed* with best.zip) in {out}")
    started = time.time()
    jobs = max(1, getattr(args, "jobs", 1))
    if jobs == 1:
        cards = [evaluate_run(run, args.trials) for run in runs]
    else:  # one run per process, one process per core: the episodes are independent and seeded
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn"),
                                 initializer=_one_thread) as pool:
            cards = list(pool.map(evaluate_run, runs, [args.trials] * len(runs)))
    eval_time = time.time() - started
    baselines = baseline_rows(args.trials, n_fit=getattr(args, "bound_fit", 600))
    write_results(out, cards, baselines, train_time=getattr(args, "train_time", None),
                  eval_time=eval_time, total_time=time.time() - started)


def baseline_rows(trials: int, n_fit: int = 600) -> dict[str, dict[str, float]]:
    """Scripted floor and ceiling, and each arm's information bound, on the evaluation seeds."""
    from tactile_tutorial.baselines import oracle_policy, planned_pose_policy, success_rate
    from tactile_tutorial.grasp_env import TactileGraspEnv
    from tactile_tutorial.information import information_bound

    env = TactileGraspEnv(object=list(OBJECT_NAMES))
    rows = {"trust the estimate (scripted floor)": success_rate(env, planned_pose_policy, OBJECT_NAMES, trials),
            "oracle (scripted ceiling)": success_rate(env, oracle_policy, OBJECT_NAMES, trials)}
    for touch in (True, False):
        bound = information_bound(touch, n_fit=n_fit, n_eval=trials, object=list(OBJECT_NAMES))
        rows[f"information bound, {'touch' if touch else 'no touch'}"] = bound["success"]
    return rows


def write_results(out: Path, cards: list[dict], baselines: dict, train_time, eval_time, total_time) -> dict:
    """The comparison table across seeds, beside the paper's and the baselines, as JSON and Markdown."""
    from tactile_tutorial.evaluation import PAPER_TABLE, compare_arms, wilson_interval

    results = {"arms": {}, "paper": PAPER_TABLE, "baselines": baselines,
               "train_time_s": None if train_time is None else round(train_time),
               "eval_time_s": round(eval_time), "total_time_s": round(total_time),
               "trials_per_object": cards[0]["evaluation"]["trials_per_object"],
               "seeds": sorted({c["seed"] for c in cards})}
    for arm in ("touch", "no_touch"):
        arm_cards = [c for c in cards if c["arm"] == arm]
        per_object = {}
        for name in OBJECT_NAMES:
            rates = [c["evaluation"]["success"][name]["rate"] for c in arm_cards]
            k = sum(sum(c["evaluation"]["outcomes"][name]) for c in arm_cards)
            n = sum(len(c["evaluation"]["outcomes"][name]) for c in arm_cards)
            per_object[name] = {"mean": float(np.mean(rates)), "sd": float(np.std(rates)), "per_seed": rates,
                                "pooled_ci": wilson_interval(k, n), "k": k, "n": n}
        results["arms"][arm] = per_object
        results.setdefault("runs", {})[arm] = {
            "wall_time_s": [c["wall_time_s"] for c in arm_cards], "best_step": [c["best_step"] for c in arm_cards],
            "steps": [c["steps"] for c in arm_cards], "command": [c["command"] for c in arm_cards]}
    t, nt = results["arms"]["touch"], results["arms"]["no_touch"]
    k_t, n_t = sum(v["k"] for v in t.values()), sum(v["n"] for v in t.values())
    k_n, n_n = sum(v["k"] for v in nt.values()), sum(v["n"] for v in nt.values())
    results["touch_vs_no_touch"] = compare_arms(k_t, n_t, k_n, n_n)
    atomic_write_text(out / "results.json", json.dumps(results, indent=1))
    header = "| | " + " | ".join(OBJECT_NAMES) + " |"
    lines = [f"Success over {results['trials_per_object']} seeded trials per object (seeds 0..."
             f"{results['trials_per_object'] - 1}); PPO rows: mean ± sd over training seeds {results['seeds']}, "
             "best checkpoint by validation seeds.", "", header, "|---" * (len(OBJECT_NAMES) + 1) + "|"]

    def pct(value):
        return "" if value is None else f"{value:.0%}"

    for arm, label in (("touch", "PPO with touch (ours)"), ("no_touch", "PPO without touch (ours)")):
        row = results["arms"][arm]
        lines.append(f"| {label} | " + " | ".join(f"{row[n]['mean']:.1%} ± {row[n]['sd']:.1%}" for n in OBJECT_NAMES) + " |")
    for arm, label in (("touch", "with touch (paper)"), ("no_touch", "without touch (paper)")):
        lines.append(f"| {label} | " + " | ".join(pct(PAPER_TABLE[arm].get(n)) for n in OBJECT_NAMES) + " |")
    for label, row in baselines.items():
        lines.append(f"| {label} | " + " | ".join(pct(row[n]) for n in OBJECT_NAMES) + " |")
    c = results["touch_vs_no_touch"]
    lines.append(f"\nPooled over objects and seeds: touch {k_t}/{n_t}, no touch {k_n}/{n_n}; one-sided Fisher "
                 f"p = {c['p_fisher']:.2g}, two-proportion z = {c['z']:.2f}, p = {c['p_two_proportion']:.2g}.")
    for arm, label in (("touch", "with touch"), ("no_touch", "without touch")):
        runs = results["runs"][arm]
        lines.append(f"Runs {label}: {min(runs['wall_time_s']):.0f}–{max(runs['wall_time_s']):.0f} s of training "
                     f"each (two at a time), best checkpoint at {', '.join(f'{b // 1000}k' if b else 'the last' for b in runs['best_step'])} "
                     f"of {max(runs['steps']) // 1000}k steps.")
    timing = f"Evaluation took {results['eval_time_s']} s"
    if results["train_time_s"] is not None:
        timing = f"Training took {results['train_time_s']} s (two runs at a time); " + timing.lower()
    lines.append(timing + ".")
    atomic_write_text(out / "results.md", "\n".join(lines) + "\n")
    print("\n".join(lines))
    return results


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m tactile_tutorial", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("train", help="train one arm")
    p.add_argument("--touch", type=_on_off, required=True, help="on | off")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=250_000)
    p.add_argument("--out", required=True, help="run folder (resumed if it holds a checkpoint)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--env-kwargs", default="", help='TactileGraspEnv arguments as JSON, for ablations, e.g. '
                   '\'{"hand_phases": ["probe", "release", "recenter", "grasp", "lift"]}\'')
    p.add_argument("--train-kwargs", default="", help='TrainConfig fields as JSON, for tuning, e.g. '
                   '\'{"ent_coef": 0.01, "learning_rate": 1e-4}\'')
    p.set_defaults(func=cmd_train)
    p = sub.add_parser("evaluate", help="evaluate a checkpoint on seeded trials per object")
    p.add_argument("checkpoint")
    p.add_argument("--trials", type=int, default=100)
    p.add_argument("--touch", type=_on_off, default=None, help="on | off (default: from the run's state.json)")
    p.set_defaults(func=cmd_evaluate)
    p = sub.add_parser("reproduce", help="train all arms and seeds, evaluate, write the table")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--steps", type=int, default=250_000)
    p.add_argument("--trials", type=int, default=100)
    p.add_argument("--jobs", type=int, default=2, help="training processes at once (one per core)")
    p.add_argument("--out", default="assets/checkpoints")
    p.set_defaults(func=cmd_reproduce)
    p = sub.add_parser("results", help="evaluate every run in a folder, with baselines; write the table")
    p.add_argument("--trials", type=int, default=100)
    p.add_argument("--bound-fit", type=int, default=600, help="episodes to fit each information bound on")
    p.add_argument("--out", default="assets/checkpoints")
    p.add_argument("--jobs", type=int, default=2, help="evaluation processes at once (one per core)")
    p.set_defaults(func=cmd_results)
    args = parser.parse_args(argv)
    args.func(args)


if __name__ == "__main__":
    main()
