"""Issue 12: the shipped PPO policies with one decision, the recenter's size, made by a supervised decoder.

    .venv/bin/python benchmarks/decoded_recenter.py play --split sweep --arm touch        # one arm, one seed set
    .venv/bin/python benchmarks/decoded_recenter.py play --split evaluation --arm no_touch
    .venv/bin/python benchmarks/decoded_recenter.py table --split evaluation               # both arms' tables

PPO with this recipe does not learn how far to re-centre past ~24 mm of error (``benchmarks/tail_wall.py``), though
its observation holds the answer and the rest of its grasp works when the oracle makes that one move. So here each
shipped run keeps every action but the hand's x and y in the recenter phase, which the decoder baseline's k-NN makes
instead (``information.RecenterController(model, base=policy)``: the same decoder, fitted the same way, as the
``decoder baseline (k-NN)`` rows of the results: 600 episodes from ``seeds.DECODER_FIT``, one fit per arm on that
arm's own observation). A method change, not the paper's: the decoder learns from the true pose, which a simulator
gives and a robot does not (a teacher for one decision).

``play`` evaluates the composed policies of one arm's runs (``assets/checkpoints``, or ``--runs``) on one seed set:
``sweep`` (``seeds.SWEEP``, where the composition was chosen), ``evaluation`` (seeds 0..99, the paper-style table) or
``test`` (``seeds.TEST``, 500 per object, played once). It writes ``OUT/<split>_<arm>.json`` (default OUT:
``assets/decoded_recenter``). ``table`` prints both arms (or the one played) from those files beside the runs' own outcomes on the same
seeds (their model cards; for ``sweep``, which the cards do not hold, ``play`` plays the runs alone too): per object the mean over training seeds
and the two-level bootstrap interval, and McNemar's paired test for touch against no touch, and for each arm
composed against alone; and writes it to ``OUT/<split>.md`` (the README quotes them).
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import tactile_tutorial  # noqa: F401  (MUJOCO_GL before mujoco)
from tactile_tutorial.learn import runs
from tactile_tutorial import seeds
from tactile_tutorial.learn.evaluation import evaluate_many, load_policy
from tactile_tutorial.learn.records import run_env
from tactile_tutorial.learn.information import NearestNeighbours, RecenterController, decision_point_dataset, informative_columns
from tactile_tutorial.grasp.objects import OBJECT_NAMES
from tactile_tutorial.lab.parallel import one_thread
from tactile_tutorial.lab.results import arm_summary, outcome_matrix, split_record, training_card
from tactile_tutorial.learn.statistics import paired_summary

ROOT = Path(__file__).resolve().parents[1]
SPLITS = {"sweep": (seeds.SWEEP, 100), "evaluation": (seeds.EVALUATION, 100), "test": (seeds.TEST, 500)}
"""seed set: (first seed, trials per object). The cards' own splits are named "evaluation" and "test"."""
N_FIT = 600


def arm_runs(root: Path, arm: str) -> list[Path]:
    found = runs.find_runs(root).get(arm, [])
    if not found:
        sys.exit(f"--runs={root} holds no {arm} runs: allowed: a folder of runs (as assets/checkpoints)")
    return sorted(found, key=lambda r: runs.read_state(r)["config"]["seed"])


def cmd_play(args):
    one_thread()
    first, trials = SPLITS[args.split]
    trials = args.trials or trials
    found = arm_runs(Path(args.runs), args.arm)
    config = runs.read_state(found[0])["config"]
    env = run_env(config)
    started = time.time()
    X, Y, _ = decision_point_dataset(env, N_FIT, seed=seeds.DECODER_FIT)
    decoder = NearestNeighbours.fit(X, Y, informative_columns(env))
    # every run's composed policy (and, where its card holds no outcomes on these seeds, the run alone) plays the
    # same episodes, each episode's idle prefix once (evaluation.evaluate_many: the outcomes are evaluate's)
    cards, players = [], {}
    for run in found:
        # a run no `results` has scored yet: its best checkpoint by validation, as its model card would name it
        card = json.loads((run / runs.MODEL_CARD).read_text()) if (run / runs.MODEL_CARD).exists() else training_card(run)
        policy = load_policy(run / card["checkpoint"], env, expected_digest=card["sha256"])
        players[(run.name, args.split)] = RecenterController(decoder, base=policy)
        if args.split not in card:   # the model card holds no outcomes on these seeds: the run alone too
            players[(run.name, "alone")] = policy
        cards.append({"arm": args.arm, "seed": card["seed"], "run": run.name, "sha256": card["sha256"]})
    playing = time.time()
    outcomes = evaluate_many(players, env, list(OBJECT_NAMES), trials, first)
    share = (time.time() - playing) / len(players)
    for card in cards:
        for key in (args.split, "alone"):
            if (card["run"], key) in players:
                card[key] = split_record(outcomes[card["run"], key], trials, first, share)
        rates = card[args.split]["success"]
        print(f"{card['run']}: " + " / ".join(f"{100 * rates[o]['rate']:.1f}" for o in OBJECT_NAMES), flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs.atomic_write_text(out / f"{args.split}_{args.arm}.json", json.dumps(
        {"split": args.split, "trials_per_object": trials, "n_fit": N_FIT, "wall_time_s": round(time.time() - started),
         "cards": cards}, indent=1))


def _load(out: Path, split: str, arm: str) -> list[dict]:
    path = out / f"{split}_{arm}.json"
    if not path.exists():
        sys.exit(f"{path} is missing: run `decoded_recenter.py play --split {split} --arm {arm}` first")
    return json.loads(path.read_text())["cards"]


def _row(label: str, summary: dict) -> str:
    return f"| {label} | " + " | ".join(
        f"{100 * summary[o]['mean']:.1f} ({100 * summary[o]['bootstrap_ci'][0]:.1f}–"
        f"{100 * summary[o]['bootstrap_ci'][1]:.1f})" for o in OBJECT_NAMES) + " |"


def _paired(label: str, a: np.ndarray, b: np.ndarray) -> str:
    s = paired_summary(a, b)
    return (f"- {label}: {100 * a.mean():.1f} % against {100 * b.mean():.1f} % pooled; first alone {s['a_only']}, "
            f"second alone {s['b_only']}, exact one-sided McNemar p = {s['p_exact']:.2g}; difference "
            f"{100 * s['difference'][0]:+.1f} to {100 * s['difference'][1]:+.1f} points (two-level bootstrap 95 %)")


def cmd_table(args):
    out, split = Path(args.out), args.split
    played = [arm for arm in runs.ARMS if (out / f"{split}_{arm}.json").exists()] or list(runs.ARMS)
    composed = {arm: _load(out, split, arm) for arm in played}   # one arm alone: no touch-against-no-touch test
    own = {}
    if all("alone" in c for arm in composed for c in composed[arm]):
        own = {arm: [{"seed": c["seed"], split: c["alone"]} for c in composed[arm]] for arm in composed}
    else:
        for arm in composed:
            cards = [json.loads((Path(args.runs) / Path(c["run"]).name / runs.MODEL_CARD).read_text())
                     for c in composed[arm]]
            if [c["sha256"] for c in cards] != [c["sha256"] for c in composed[arm]]:
                sys.exit(f"the {arm} runs changed since they were played: run `play` again")
            own[arm] = cards
    first, _ = SPLITS[split]
    trials = composed[played[0]][0][split]["trials_per_object"]
    held = {c[split]["trials_per_object"] for arm in own for c in own[arm]} | {
        c[split]["trials_per_object"] for arm in composed for c in composed[arm]}
    if len(held) > 1:
        sys.exit(f"the {split} outcomes hold {sorted(held)} trials per object (played and in the model cards): "
                 f"allowed: one number; play with --trials {max(held)}")
    lines = [f"Success on {trials} seeds per object from {first} (`{split}`), mean over training seeds "
             f"{sorted(c['seed'] for c in composed[played[0]])} (two-level bootstrap 95 %), %:", "",
             "| | " + " | ".join(OBJECT_NAMES) + " |", "|---" + "|---" * len(OBJECT_NAMES) + "|"]
    labels = {"touch": "with touch", "no_touch": "without touch"}
    for arm in played:
        if arm in own:
            lines.append(_row(f"PPO {labels[arm]}, alone", arm_summary(own[arm], split)))
        lines.append(_row(f"PPO {labels[arm]}, decoded recenter", arm_summary(composed[arm], split)))
    lines.append("")
    m = {arm: outcome_matrix(composed[arm], split=split) for arm in played}
    if len(played) == 2:
        lines.append(_paired("decoded recenter, touch against no touch", m["touch"], m["no_touch"]))
    for arm in own:
        lines.append(_paired(f"{labels[arm]}, decoded recenter against alone", m[arm], outcome_matrix(own[arm], split=split)))
    runs.atomic_write_text(out / f"{split}.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    for name in ("play", "table"):
        p = sub.add_parser(name)
        p.add_argument("--split", choices=sorted(SPLITS), required=True)
        p.add_argument("--out", default=str(ROOT / "assets" / "decoded_recenter"))
        p.add_argument("--runs", default=str(ROOT / "assets" / "checkpoints"))
        if name == "play":
            p.add_argument("--arm", choices=runs.ARMS, required=True)
            p.add_argument("--trials", type=int, default=None, help="per object (default: the split's)")
    args = parser.parse_args()
    if args.command == "play" and args.trials is not None and args.trials < 1:
        sys.exit(f"--trials={args.trials} is invalid: allowed: an integer >= 1")
    try:
        {"play": cmd_play, "table": cmd_table}[args.command](args)
    except (FileNotFoundError, ValueError) as exc:
        sys.exit(f"decoded_recenter.py {args.command}: {exc}")


if __name__ == "__main__":
    main()
