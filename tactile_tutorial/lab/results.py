"""The results of trained runs: model cards, the baselines, and the comparison tables.

Two seed splits (``seeds``): the paper-style table on seeds ``0 .. trials - 1`` per object, which design
variants were compared on, and the **test** table on seeds from ``seeds.TEST``, which nothing was tuned on.

- ``evaluate_run``: a run's best checkpoint on both splits; writes its model card;
- ``baseline_row``: one baseline (the scripted floor or ceiling, or an arm's decoder) on a split's seeds;
- ``write_results``: the tables across seeds beside the paper's, as ``results.json`` and ``results.md``.

``python -m tactile_tutorial results`` and ``reproduce`` call these.
"""
from __future__ import annotations

import json
import shlex
import time
from pathlib import Path

import numpy as np

from tactile_tutorial import seeds
from tactile_tutorial.grasp.baselines import oracle_policy, planned_pose_policy
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.objects import OBJECT_NAMES
from tactile_tutorial.learn import checkpoints, records, runs
from tactile_tutorial.learn.evaluation import PAPER_TABLE, evaluate_many, load_policy, success_rates, success_table
from tactile_tutorial.learn.information import decoder_baseline
from tactile_tutorial.learn.records import with_legacy_fields
from tactile_tutorial.learn.statistics import bootstrap_interval, compare_arms, pair_by_seed, paired_summary, wilson_interval
from tactile_tutorial.learn.training import TrainConfig

SET_BY_FLAGS = ("touch", "seed", "total_steps", "env_kwargs")
"""TrainConfig fields the train command sets with its own flags, not through --train-kwargs."""


def train_command(config: dict, out) -> str:
    """The ``train`` command line that reproduces a run from its saved config (for its model card)."""
    defaults, config = TrainConfig().to_json(), with_legacy_fields(config)   # a field the run predates: as it trained
    changed = {k: v for k, v in config.items() if k not in SET_BY_FLAGS and k != "physics" and v != defaults.get(k)}
    command = (f"python -m tactile_tutorial train --touch {'on' if config['touch'] else 'off'} "
               f"--seed {config['seed']} --steps {config['total_steps']} --out {out}")
    env_kwargs = config.get("env_kwargs", {})
    if records.physics_step(env_kwargs) != records.recorded_step(config):
        env_kwargs = records.run_env_kwargs(config)   # trained at a step that is no longer the default: pin it
    if env_kwargs:
        command += f" --env-kwargs {shlex.quote(json.dumps(env_kwargs))}"
    if changed:
        command += f" --train-kwargs {shlex.quote(json.dumps(changed))}"
    return command


def split_record(outcomes: dict[str, list[bool]], trials: int, first_seed: int, wall_time: float) -> dict:
    """A model card's record of one split: its seeds, the success table and the outcomes, and the wall time."""
    return {"trials_per_object": trials, "seeds": seeds.describe(first_seed, trials), "deterministic": True,
            "success": success_table({"run": outcomes})["run"],
            "outcomes": {k: [int(x) for x in v] for k, v in outcomes.items()},
            "wall_time_s": round(wall_time, 1)}


def training_card(run_dir: Path, command_dir: Path | None = None) -> dict:
    """The model card's training part, from a finished run's state: the command that reproduces it (its ``--out``
    is ``command_dir``, by default the run's folder), the arm, seed, steps, best step and validation, wall time,
    versions, config, and the best checkpoint with its sha256."""
    state = runs.read_state(run_dir)
    config = state["config"]
    checkpoint = runs.checkpoint_dir(run_dir, "best")
    return {
        "command": train_command(config, command_dir or run_dir),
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
    }


SCRIPTED = {"floor": planned_pose_policy, "oracle": oracle_policy}
"""the scripted baselines by kind (``BASELINES``' values): they read the env, not the observation."""


def score_together(players: dict[str, tuple], touch: bool, env_kwargs: dict, object: str, trials: int,
                   first_seed: int) -> tuple[dict[str, list[bool]], float]:
    """One task of ``scoring_tasks``: on one env, one object and one split's seeds, every player at once
    (``evaluation.evaluate_many``: each episode's idle prefix played once). ``players``: ``{label: (checkpoint,
    sha256)}`` of trained runs, or ``{label: ("scripted", kind)}``. Returns the outcomes by label and the wall time."""
    started = time.time()
    env = TactileGraspEnv(object=list(OBJECT_NAMES), touch=touch, **env_kwargs)
    policies = {label: SCRIPTED[b] if a == "scripted" else load_policy(a, env, expected_digest=b)
                for label, (a, b) in players.items()}
    outcomes = evaluate_many(policies, env, [object], n_trials=trials, seed=first_seed)
    return {label: wins[object] for label, wins in outcomes.items()}, time.time() - started


def scoring_tasks(run_dirs: list[Path], trials: int, objects=OBJECT_NAMES, test_trials: int = 0,
                  scripted: dict | None = None, physics: dict | None = None):
    """The evaluation of trained runs (their best checkpoints on the paper-style seeds and, with ``test_trials``,
    the test seeds) and of scripted baselines (``scripted``: ``{"evaluation" | "test": [labels of BASELINES]}``,
    played at ``physics``), as independent tasks for ``parallel.map_tasks``: one per env, split and object, each
    playing every run and baseline of that env together. Returns ``(tasks, assemble)``; ``assemble(done)`` writes
    each run's model card and returns ``(cards, {split: {label: rates}})``.

    Runs whose envs are built with the same arguments share a task (the three seeds of an arm), and so do the
    scripted baselines when the touch runs' env is theirs; every outcome is the one ``evaluate`` gives."""
    scripted = scripted or {}
    splits = {"evaluation": (trials, seeds.EVALUATION)}
    if test_trials or scripted.get("test"):
        splits["test"] = (test_trials or trials, seeds.TEST)
    run_splits = ("evaluation", "test") if test_trials else ("evaluation",)
    cards = [training_card(run) for run in run_dirs]
    groups: dict[str, dict] = {}

    def group(touch: bool, env_kwargs: dict) -> dict:
        key = json.dumps([touch, env_kwargs], sort_keys=True)
        return groups.setdefault(key, {"touch": touch, "env_kwargs": env_kwargs,
                                       **{split: {} for split in splits}})

    for run, card in zip(run_dirs, cards):
        g = group(card["config"]["touch"], records.run_env_kwargs(card["config"]))
        for split in run_splits:
            g[split][str(run)] = (str(run / card["checkpoint"]), card["sha256"])
    step = {} if physics is None else records.run_env_kwargs({"physics": physics})
    for split, labels in scripted.items():
        for label in labels:
            group(True, step)[split][label] = ("scripted", BASELINES[label])
    planned = [((score_together, (g[split], g["touch"], g["env_kwargs"], name, n, first)), (split, name))
               for g in groups.values() for split, (n, first) in splits.items() if g[split] for name in objects]
    planned.sort(key=lambda t: -t[0][1][4] * len(t[0][1][0]))   # the longest first: two processes end together
    tasks, where = [t for t, _ in planned], [w for _, w in planned]

    def assemble(done: list) -> tuple[list[dict], dict]:
        outcomes, spent = {}, {}
        for (split, name), (per_label, seconds) in zip(where, done):
            for label, wins in per_label.items():
                outcomes.setdefault((split, label), {})[name] = wins
                spent[(split, label)] = spent.get((split, label), 0.0) + seconds / len(per_label)
        for run, card in zip(run_dirs, cards):
            previous = runs.read_model_card(run) if (run / runs.MODEL_CARD).exists() else {}
            for split in run_splits:
                n, first = splits[split]
                wins = outcomes[(split, str(run))]
                card[split] = split_record({o: wins[o] for o in objects}, n, first, spent[(split, str(run))])
            if not test_trials and "test" in previous and previous.get("sha256") == card["sha256"]:
                card["test"] = previous["test"]  # this checkpoint's one test evaluation, kept (not scored again)
            runs.write_model_card(run, card)
        rows = {split: {label: {o: float(np.mean(outcomes[(split, label)][o])) for o in objects}
                        for label in labels} for split, labels in scripted.items()}
        return cards, rows

    return tasks, assemble


def evaluate_run(run_dir: Path, trials: int, objects=OBJECT_NAMES, test_trials: int = 0) -> dict:
    """Evaluate a run's best checkpoint on the paper-style seeds (``trials`` per object) and, if
    ``test_trials``, on the test seeds; write its model card; return it."""
    tasks, assemble = scoring_tasks([Path(run_dir)], trials, objects, test_trials)
    return assemble([f(*a) for f, a in tasks])[0][0]


BASELINES = {
    "trust the estimate (scripted floor)": "floor",
    "oracle (scripted ceiling)": "oracle",
    "decoder baseline (k-NN), touch": "decoder_touch",
    "decoder baseline (k-NN), no touch": "decoder_no_touch",
}
"""The baseline rows of the tables, by label: the scripted floor (close at the noisy estimate) and ceiling (move
to the true pose first), and each arm's decoder (``information.decoder_baseline``: re-centre once on a
nearest-neighbour decoding of that arm's observation; a baseline, not a bound)."""


def baseline_row(label: str, trials: int, first_seed: int = seeds.EVALUATION, n_fit: int = 600,
                 physics: dict | None = None) -> dict[str, float]:
    """Success per object of the baseline ``label`` (a key of ``BASELINES``) on ``trials`` seeds per object, at
    the physics step ``physics`` (``{"timestep", "frame_skip"}``, the runs' ``records.recorded_step``;
    None: this version's default)."""
    if label not in BASELINES:
        raise ValueError(f"baseline_row: label={label!r} is invalid: allowed: one of {list(BASELINES)}")
    kind = BASELINES[label]
    step = {} if physics is None else records.run_env_kwargs({"physics": physics})
    if kind.startswith("decoder"):
        return decoder_baseline(kind == "decoder_touch", n_fit=n_fit, n_eval=trials, seed=first_seed,
                                object=list(OBJECT_NAMES), **step)["success"]
    env = TactileGraspEnv(object=list(OBJECT_NAMES), **step)
    return success_rates(SCRIPTED[kind], env, OBJECT_NAMES, trials, seed=first_seed)


TEST_BASELINES = ("trust the estimate (scripted floor)", "oracle (scripted ceiling)")
"""The baselines the test table carries: the scripted floor and ceiling. The decoders are left out there (each
fits and plays another 3,000 episodes); the paper-style table has them."""


def outcome_matrix(arm_cards: list[dict], objects=OBJECT_NAMES, split: str = "evaluation") -> np.ndarray:
    """(training runs, evaluation episodes) 0/1 outcomes of one arm's model cards on a split, objects after one
    another, runs in seed order (so two arms' matrices pair episode for episode)."""
    ordered = sorted(arm_cards, key=lambda c: c["seed"])
    return np.array([outcome_row(c, objects, split) for c in ordered], float)


def outcome_row(card: dict, objects=OBJECT_NAMES, split: str = "evaluation") -> np.ndarray:
    """One model card's 0/1 outcomes on a split, objects after one another."""
    return np.concatenate([card[split]["outcomes"][o] for o in objects]).astype(float)


def paired_comparison(cards: list[dict], split: str = "evaluation") -> dict | None:
    """McNemar's test on the discordant episodes and two-level bootstrap intervals (``statistics``), when both
    arms have the same seeds and episodes; None otherwise."""
    by_arm = {arm: {c["seed"]: outcome_row(c, split=split) for c in cards if c["arm"] == arm} for arm in runs.ARMS}
    if set(by_arm["touch"]) != set(by_arm["no_touch"]) or not by_arm["touch"] or \
            len({row.shape for arm in runs.ARMS for row in by_arm[arm].values()}) != 1:
        return None
    _, a, b = pair_by_seed(by_arm["touch"], by_arm["no_touch"])
    summary = paired_summary(a, b)
    return {**{k: summary[k] for k in ("a_only", "b_only", "p_exact")}, "touch": summary["a"],
            "no_touch": summary["b"], "difference": summary["difference"]}


def arm_summary(cards: list[dict], split: str) -> dict:
    """Per object, for one arm's model cards on one split (``"evaluation"`` or ``"test"``): the mean over
    training runs, their sd and per-run rates, the pooled Wilson interval and the two-level bootstrap interval
    (runs and seeds resampled), with the pooled counts."""
    per_object = {}
    for name in OBJECT_NAMES:
        rates = [c[split]["success"][name]["rate"] for c in cards]
        k = sum(sum(c[split]["outcomes"][name]) for c in cards)
        n = sum(len(c[split]["outcomes"][name]) for c in cards)
        per_object[name] = {"mean": float(np.mean(rates)), "sd": float(np.std(rates)), "per_seed": rates,
                            "pooled_ci": wilson_interval(k, n), "k": k, "n": n,
                            "bootstrap_ci": bootstrap_interval(outcome_matrix(cards, (name,), split))}
    return per_object


def pooled_counts(arms: dict) -> tuple[int, int, int, int]:
    """Successes and trials of each arm pooled over objects and runs: ``(k_touch, n_touch, k_no, n_no)``."""
    return tuple(sum(v[key] for v in arms[arm].values()) for arm in ("touch", "no_touch") for key in ("k", "n"))


def pooled_comparisons(arms: dict, cards: list[dict], split: str) -> tuple[dict, dict | None]:
    """The unpaired pooled comparison (``compare_arms``) and the paired one (``paired_comparison``)."""
    return compare_arms(*pooled_counts(arms)), paired_comparison(cards, split)


def paired_sentence(pr: dict) -> str:
    return (f"Paired over the same evaluation episodes (the arms' runs paired by training seed): touch alone "
            f"succeeded in {pr['a_only']}, no touch alone in {pr['b_only']}; exact one-sided McNemar p = "
            f"{pr['p_exact']:.2g}. Two-level bootstrap 95 % intervals (training runs and evaluation seeds "
            f"resampled): touch {pr['touch'][0]:.1%}–{pr['touch'][1]:.1%}, no touch "
            f"{pr['no_touch'][0]:.1%}–{pr['no_touch'][1]:.1%}, difference {100 * pr['difference'][0]:+.1f} to "
            f"{100 * pr['difference'][1]:+.1f} points.")


def runs_step(cards_or_configs: list[dict]) -> dict:
    """The one physics step a set of runs trained at (their model cards' or states' ``config``, through
    ``records.recorded_step``); raises ``ValueError`` naming the steps if they differ: runs of two steps
    are two experiments, not one table."""
    configs = [c.get("config", c) for c in cards_or_configs]
    steps = {json.dumps(records.recorded_step(c), sort_keys=True) for c in configs}
    if len(steps) != 1:
        raise ValueError(f"runs of {len(steps)} physics steps ({', '.join(sorted(steps))}) cannot share one table: "
                         "allowed: runs of one step in a folder (each run's state.json records its own)")
    return json.loads(steps.pop())


def write_results(out: Path, cards: list[dict], baselines: dict, train_time, eval_time, total_time,
                  test_baselines: dict | None = None) -> dict:
    """The comparison tables across seeds, beside the paper's and the baselines, as JSON and Markdown: the
    paper-style table, and the test table when every card has a ``test`` evaluation. Every card must share one
    physics step (``runs_step``); the baselines were played at it."""
    physics = runs_step(cards)
    results = {"arms": {}, "paper": PAPER_TABLE, "baselines": baselines, "physics": physics,
               "train_time_s": None if train_time is None else round(train_time),
               "eval_time_s": round(eval_time), "total_time_s": round(total_time),
               "trials_per_object": cards[0]["evaluation"]["trials_per_object"],
               "seeds": sorted({c["seed"] for c in cards})}
    by_arm = {arm: [c for c in cards if c["arm"] == arm] for arm in ("touch", "no_touch")}
    for arm, arm_cards in by_arm.items():
        results["arms"][arm] = arm_summary(arm_cards, "evaluation")
        results.setdefault("runs", {})[arm] = {
            "wall_time_s": [c["wall_time_s"] for c in arm_cards], "best_step": [c["best_step"] for c in arm_cards],
            "steps": [c["steps"] for c in arm_cards], "command": [c["command"] for c in arm_cards]}
    results["touch_vs_no_touch"], results["paired"] = pooled_comparisons(results["arms"], cards, "evaluation")
    if all("test" in c for c in cards) and len({c["test"]["seeds"] for c in cards}) == 1:
        test = {"trials_per_object": cards[0]["test"]["trials_per_object"], "seeds": cards[0]["test"]["seeds"],
                "arms": {arm: arm_summary(arm_cards, "test") for arm, arm_cards in by_arm.items()},
                "baselines": test_baselines or {}}
        test["touch_vs_no_touch"], test["paired"] = pooled_comparisons(test["arms"], cards, "test")
        results["test"] = test
    runs.atomic_write_text(out / runs.RESULTS_JSON, json.dumps(results, indent=1))
    k_t, n_t, k_n, n_n = pooled_counts(results["arms"])
    header = "| | " + " | ".join(OBJECT_NAMES) + " |"
    lines = [f"Success over {results['trials_per_object']} seeded trials per object (seeds 0..."
             f"{results['trials_per_object'] - 1}, the paper-style table: design variants were compared on these "
             f"seeds); PPO rows: mean ± sd over training seeds {results['seeds']}, best checkpoint by validation "
             f"seeds. Physics: a {1000 * physics['timestep']:g} ms step, {physics['frame_skip']} per control step, "
             "for the runs and the baselines.", "", header, "|---" * (len(OBJECT_NAMES) + 1) + "|"]

    def pct(value):
        return "" if value is None else f"{value:.0%}"

    for arm, label in (("touch", "PPO with touch (ours)"), ("no_touch", "PPO without touch (ours)")):
        row = results["arms"][arm]
        lines.append(f"| {label} | " + " | ".join(f"{row[n]['mean']:.1%} ± {row[n]['sd']:.1%}" for n in OBJECT_NAMES) + " |")
    for arm, label in (("touch", "with touch (paper)"), ("no_touch", "without touch (paper)")):
        lines.append(f"| {label} | " + " | ".join(pct(PAPER_TABLE[arm].get(n)) for n in OBJECT_NAMES) + " |")
    for label, row in baselines.items():
        lines.append(f"| {label} | " + " | ".join(pct(row[n]) for n in OBJECT_NAMES) + " |")
    lines.append("\nPer object, two-level bootstrap 95 % intervals of the PPO rows (training runs and evaluation seeds "
                 "resampled): " + "; ".join(
                     f"{label} " + ", ".join(f"{n} {results['arms'][arm][n]['bootstrap_ci'][0]:.1%}–"
                                             f"{results['arms'][arm][n]['bootstrap_ci'][1]:.1%}" for n in OBJECT_NAMES)
                     for arm, label in (("touch", "touch"), ("no_touch", "no touch"))) + ".")
    c = results["touch_vs_no_touch"]
    lines.append(f"\nPooled over objects and seeds: touch {k_t}/{n_t}, no touch {k_n}/{n_n}; one-sided Fisher "
                 f"p = {c['p_fisher']:.2g}, two-proportion z = {c['z']:.2f}, p = {c['p_two_proportion']:.2g} (these "
                 "treat the trials as independent; they are not).")
    if results["paired"]:
        lines.append(paired_sentence(results["paired"]))
    if "test" in results:
        lines += markdown_test_table(results["test"])
    elif any("test" in c for c in cards):
        lines.append("\nNo test table: not every run's model card holds a test evaluation on the same seeds "
                     "(`results --test-trials N` scores them).")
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


def markdown_test_table(test: dict) -> list[str]:
    """The Markdown lines of the test table (``write_results``'s ``results["test"]``)."""
    first = test["seeds"].split("..")[0]
    lines = ["", f"**Test table**: {test['trials_per_object']} seeded trials per object on seeds {test['seeds']} "
             f"(`seeds.TEST`), fixed before any run was scored on them and never used for a design choice, "
             "training or validation. PPO rows: mean over the training seeds with a two-level bootstrap 95 % "
             "interval (training runs and evaluation seeds resampled).", "",
             "| | " + " | ".join(OBJECT_NAMES) + " |", "|---" * (len(OBJECT_NAMES) + 1) + "|"]
    for arm, label in (("touch", "PPO with touch (ours)"), ("no_touch", "PPO without touch (ours)")):
        row = test["arms"][arm]
        lines.append(f"| {label} | " + " | ".join(
            f"{row[n]['mean']:.1%} ({row[n]['bootstrap_ci'][0]:.1%}–{row[n]['bootstrap_ci'][1]:.1%})"
            for n in OBJECT_NAMES) + " |")
    for label, row in test["baselines"].items():
        lines.append(f"| {label} | " + " | ".join(f"{row[n]:.1%}" for n in OBJECT_NAMES) + " |")
    k_t, n_t, k_n, n_n = pooled_counts(test["arms"])
    lines.append(f"\nPooled on the test seeds (from {first}): touch {k_t}/{n_t}, no touch {k_n}/{n_n}; one-sided "
                 f"Fisher p = {test['touch_vs_no_touch']['p_fisher']:.2g} (unpaired).")
    if test["paired"]:
        lines.append(paired_sentence(test["paired"]))
    return lines
