"""The results of trained runs: model cards, the scripted baselines and bounds, and the comparison table.

- ``evaluate_run``: a run's best checkpoint on seeds ``0 .. trials - 1`` per object; writes its model card;
- ``baseline_rows``: the scripted floor and ceiling and each arm's information bound on the same seeds;
- ``write_results``: the table across seeds beside the paper's, as ``results.json`` and ``results.md``.

``python -m tactile_tutorial results`` and ``reproduce`` call these.
"""
from __future__ import annotations

import json
import shlex
import time
from pathlib import Path

import numpy as np

from tactile_tutorial import checkpoints, runs
from tactile_tutorial.baselines import oracle_policy, planned_pose_policy
from tactile_tutorial.evaluation import PAPER_TABLE, evaluate, load_policy, success_rates, success_table
from tactile_tutorial.grasp_env import TactileGraspEnv
from tactile_tutorial.information import information_bound
from tactile_tutorial.objects import OBJECT_NAMES
from tactile_tutorial.statistics import bootstrap_interval, compare_arms, mcnemar, wilson_interval
from tactile_tutorial.training import TrainConfig

SET_BY_FLAGS = ("touch", "seed", "total_steps", "env_kwargs")
"""TrainConfig fields the train command sets with its own flags, not through --train-kwargs."""


def train_command(config: dict, out) -> str:
    """The ``train`` command line that reproduces a run from its saved config (for its model card)."""
    defaults = TrainConfig().to_json()
    changed = {k: v for k, v in config.items() if k not in SET_BY_FLAGS and v != defaults.get(k)}
    command = (f"python -m tactile_tutorial train --touch {'on' if config['touch'] else 'off'} "
               f"--seed {config['seed']} --steps {config['total_steps']} --out {out}")
    if config.get("env_kwargs"):
        command += f" --env-kwargs {shlex.quote(json.dumps(config['env_kwargs']))}"
    if changed:
        command += f" --train-kwargs {shlex.quote(json.dumps(changed))}"
    return command


def evaluate_run(run_dir: Path, trials: int, objects=OBJECT_NAMES) -> dict:
    """Evaluate a run's best checkpoint on seeds 0..trials-1 per object; write its model card; return it."""
    state = runs.read_state(run_dir)
    config = state["config"]
    env = TactileGraspEnv(object=list(objects), touch=config["touch"], **config["env_kwargs"])
    checkpoint = runs.checkpoint_dir(run_dir, "best")
    model = load_policy(checkpoint, env)
    started = time.time()
    outcomes = evaluate(model, env, objects, n_trials=trials)
    table = success_table({"run": outcomes})["run"]
    card = {
        "command": train_command(config, run_dir),
        "arm": runs.arm_name(config["touch"]),
        "seed": config["seed"],
        "steps": state["steps"],
        "best_step": state.get("best_step"),
        "best_validation_success": state.get("best_validation"),
        "wall_time_s": round(state["wall_time"], 1),
        "versions": state["versions"],
        "config": config,
        "checkpoint": str(checkpoint.relative_to(run_dir)),
        "sha256": checkpoints.digest(checkpoint),
        "evaluation": {"trials_per_object": trials, "seeds": f"0..{trials - 1}", "deterministic": True,
                       "success": table, "outcomes": {k: [int(x) for x in v] for k, v in outcomes.items()},
                       "wall_time_s": round(time.time() - started, 1)},
    }
    runs.atomic_write_text(run_dir / runs.MODEL_CARD, json.dumps(card, indent=1))
    return card


def baseline_rows(trials: int, n_fit: int = 600) -> dict[str, dict[str, float]]:
    """Scripted floor and ceiling, and each arm's information bound, on the evaluation seeds."""
    env = TactileGraspEnv(object=list(OBJECT_NAMES))
    rows = {"trust the estimate (scripted floor)": success_rates(planned_pose_policy, env, OBJECT_NAMES, trials),
            "oracle (scripted ceiling)": success_rates(oracle_policy, env, OBJECT_NAMES, trials)}
    for touch in (True, False):
        bound = information_bound(touch, n_fit=n_fit, n_eval=trials, object=list(OBJECT_NAMES))
        rows[f"information bound, {'touch' if touch else 'no touch'}"] = bound["success"]
    return rows


def outcome_matrix(arm_cards: list[dict], objects=OBJECT_NAMES) -> np.ndarray:
    """(training runs, evaluation episodes) 0/1 outcomes of one arm's model cards, objects after one another,
    runs in seed order (so two arms' matrices pair episode for episode)."""
    ordered = sorted(arm_cards, key=lambda c: c["seed"])
    return np.array([np.concatenate([c["evaluation"]["outcomes"][o] for o in objects]) for c in ordered], float)


def paired_comparison(cards: list[dict]) -> dict | None:
    """McNemar's test on the discordant episodes and two-level bootstrap intervals (``statistics``), when both
    arms have the same seeds and episodes; None otherwise."""
    by_arm = {arm: [c for c in cards if c["arm"] == arm] for arm in runs.ARMS}
    if sorted(c["seed"] for c in by_arm["touch"]) != sorted(c["seed"] for c in by_arm["no_touch"]) or not by_arm["touch"]:
        return None
    a, b = outcome_matrix(by_arm["touch"]), outcome_matrix(by_arm["no_touch"])
    if a.shape != b.shape:
        return None
    return {**mcnemar(a, b), "touch": bootstrap_interval(a), "no_touch": bootstrap_interval(b),
            "difference": bootstrap_interval(a, paired_with=b)}


def write_results(out: Path, cards: list[dict], baselines: dict, train_time, eval_time, total_time) -> dict:
    """The comparison table across seeds, beside the paper's and the baselines, as JSON and Markdown."""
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
    results["paired"] = paired_comparison(cards)
    runs.atomic_write_text(out / runs.RESULTS_JSON, json.dumps(results, indent=1))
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
                 f"p = {c['p_fisher']:.2g}, two-proportion z = {c['z']:.2f}, p = {c['p_two_proportion']:.2g} (these "
                 "treat the trials as independent; they are not).")
    if results["paired"]:
        pr = results["paired"]
        lines.append(f"Paired over the same evaluation episodes (the arms' runs paired by training seed): touch alone "
                     f"succeeded in {pr['a_only']}, no touch alone in {pr['b_only']}; exact one-sided McNemar p = "
                     f"{pr['p_exact']:.2g}. Two-level bootstrap 95 % intervals (training runs and evaluation seeds "
                     f"resampled): touch {pr['touch'][0]:.1%}–{pr['touch'][1]:.1%}, no touch "
                     f"{pr['no_touch'][0]:.1%}–{pr['no_touch'][1]:.1%}, difference {100 * pr['difference'][0]:+.1f} to "
                     f"{100 * pr['difference'][1]:+.1f} points.")
    for arm, label in (("touch", "with touch"), ("no_touch", "without touch")):
        arm_runs = results["runs"][arm]
        lines.append(f"Runs {label}: {min(arm_runs['wall_time_s']):.0f}–{max(arm_runs['wall_time_s']):.0f} s of training "
                     f"each (two at a time), best checkpoint at {', '.join(f'{b // 1000}k' if b else 'the last' for b in arm_runs['best_step'])} "
                     f"of {max(arm_runs['steps']) // 1000}k steps.")
    timing = f"Evaluation took {results['eval_time_s']} s"
    if results["train_time_s"] is not None:
        timing = f"Training took {results['train_time_s']} s (two runs at a time); " + timing.lower()
    lines.append(timing + ".")
    runs.atomic_write_text(out / runs.RESULTS_MD, "\n".join(lines) + "\n")
    print("\n".join(lines))
    return results


