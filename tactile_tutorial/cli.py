"""Command line: train one arm, evaluate a checkpoint, or reproduce the whole experiment.

    python -m tactile_tutorial train --touch on --seed 0 --steps 300000 --out runs/touch_seed0
    python -m tactile_tutorial evaluate runs/touch_seed0/best.zip --trials 100
    python -m tactile_tutorial reproduce --seeds 0 1 2 --steps 300000 --out assets/checkpoints

``reproduce`` trains every arm and seed (two processes at a time: one per core), evaluates each best
checkpoint on 100 seeded trials per object, writes a model card beside each checkpoint, and writes the
comparison table (``results.json``, ``results.md``) into ``--out``.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from tactile_tutorial.objects import OBJECT_NAMES


def _on_off(value: str) -> bool:
    if value not in ("on", "off"):
        raise argparse.ArgumentTypeError(f"--touch {value!r} is invalid: allowed: on, off")
    return value == "on"


def cmd_train(args) -> None:
    from tactile_tutorial.training import TrainConfig, train

    env_kwargs = json.loads(args.env_kwargs) if args.env_kwargs else {}
    config = TrainConfig(touch=args.touch, seed=args.seed, total_steps=args.steps, env_kwargs=env_kwargs)
    train(config, args.out, progress_bar=not args.no_progress)
    print(f"trained {args.out}")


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
        "command": f"python -m tactile_tutorial train --touch {'on' if config['touch'] else 'off'} "
                   f"--seed {config['seed']} --steps {config['total_steps']} --out {run_dir}",
        "arm": "touch" if config["touch"] else "no_touch",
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
    tmp = run_dir / "model_card.json.tmp"
    tmp.write_text(json.dumps(card, indent=1))
    os.replace(tmp, run_dir / "model_card.json")
    return card


def cmd_evaluate(args) -> None:
    from tactile_tutorial.evaluation import evaluate, load_policy, success_table
    from tactile_tutorial.grasp_env import TactileGraspEnv

    checkpoint = Path(args.checkpoint)
    touch = args.touch
    if touch is None:
        state = checkpoint.parent / "state.json"
        touch = json.loads(state.read_text())["config"]["touch"] if state.exists() else True
    env = TactileGraspEnv(object=list(OBJECT_NAMES), touch=touch)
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
        run_dir = out / f"{'touch' if touch else 'no_touch'}_seed{seed}"
        cmd = [sys.executable, "-m", "tactile_tutorial", "train", "--touch", "on" if touch else "off",
               "--seed", str(seed), "--steps", str(args.steps), "--out", str(run_dir), "--no-progress"]
        while len(running) >= args.jobs:
            running = [p for p in running if p.poll() is None]
            time.sleep(2)
        print("started:", " ".join(cmd[1:]), flush=True)
        log = open(run_dir.parent / f"{run_dir.name}.log", "w")
        running.append(subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT))
    for p in running:
        p.wait()
    failed = [j for j in jobs if not (out / f"{'touch' if j[0] else 'no_touch'}_seed{j[1]}" / "best.zip").exists()]
    if failed:
        raise SystemExit(f"training failed for {failed}; see the .log files in {out}")
    train_time = time.time() - started
    cards = [evaluate_run(out / f"{'touch' if t else 'no_touch'}_seed{s}", args.trials) for t, s in jobs]
    write_results(out, cards, train_time=train_time, total_time=time.time() - started)


def write_results(out: Path, cards: list[dict], train_time: float, total_time: float) -> dict:
    """The comparison table across seeds, beside the paper's, as JSON and Markdown."""
    from tactile_tutorial.evaluation import PAPER_TABLE, compare_arms, wilson_interval

    results = {"arms": {}, "paper": PAPER_TABLE, "train_time_s": round(train_time), "total_time_s": round(total_time)}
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
    t, nt = results["arms"]["touch"], results["arms"]["no_touch"]
    k_t, n_t = sum(v["k"] for v in t.values()), sum(v["n"] for v in t.values())
    k_n, n_n = sum(v["k"] for v in nt.values()), sum(v["n"] for v in nt.values())
    results["touch_vs_no_touch"] = compare_arms(k_t, n_t, k_n, n_n)
    tmp = out / "results.json.tmp"
    tmp.write_text(json.dumps(results, indent=1))
    os.replace(tmp, out / "results.json")
    lines = ["| object | touch (ours) | no touch (ours) | touch (paper) | no touch (paper) |", "|---|---|---|---|---|"]
    for name in OBJECT_NAMES:
        paper_t = PAPER_TABLE["touch"].get(name)
        paper_n = PAPER_TABLE["no_touch"].get(name)
        lines.append(f"| {name} | {t[name]['mean']:.1%} ± {t[name]['sd']:.1%} | {nt[name]['mean']:.1%} ± "
                     f"{nt[name]['sd']:.1%} | {'' if paper_t is None else f'{paper_t:.0%}'} | "
                     f"{'' if paper_n is None else f'{paper_n:.0%}'} |")
    c = results["touch_vs_no_touch"]
    lines.append(f"\nPooled: touch {k_t}/{n_t}, no touch {k_n}/{n_n}; one-sided Fisher p = {c['p_fisher']:.2g}, "
                 f"two-proportion p = {c['p_two_proportion']:.2g}.")
    (out / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return results


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m tactile_tutorial", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("train", help="train one arm")
    p.add_argument("--touch", type=_on_off, required=True, help="on | off")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=300_000)
    p.add_argument("--out", required=True, help="run folder (resumed if it holds a checkpoint)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--env-kwargs", default="", help='TactileGraspEnv arguments as JSON, for ablations, e.g. '
                   '\'{"hand_phases": ["probe", "release", "recenter", "grasp", "lift"]}\'')
    p.set_defaults(func=cmd_train)
    p = sub.add_parser("evaluate", help="evaluate a checkpoint on seeded trials per object")
    p.add_argument("checkpoint")
    p.add_argument("--trials", type=int, default=100)
    p.add_argument("--touch", type=_on_off, default=None, help="on | off (default: from the run's state.json)")
    p.set_defaults(func=cmd_evaluate)
    p = sub.add_parser("reproduce", help="train all arms and seeds, evaluate, write the table")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--steps", type=int, default=300_000)
    p.add_argument("--trials", type=int, default=100)
    p.add_argument("--jobs", type=int, default=2, help="training processes at once (one per core)")
    p.add_argument("--out", default="assets/checkpoints")
    p.set_defaults(func=cmd_reproduce)
    args = parser.parse_args(argv)
    args.func(args)


if __name__ == "__main__":
    main()
