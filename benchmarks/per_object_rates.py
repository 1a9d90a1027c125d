"""Per-object success of finished runs, read from the outcomes a sweep kept (its ``evaluations.json``), as means
over each arm's runs: what ``sweep --evaluate``'s pooled tables do not show.

    .venv/bin/python benchmarks/per_object_rates.py EVALUATIONS RUN [RUN ...] [--level 1.0]

e.g. the 4 ms check of issue 12 against the shipped 2 ms runs, on the same seeds.SWEEP episodes (docs/lab_log.md#issue-12-a-4-ms-step-keeps-the-shipped-quality-checked-on-validation-and-seedssweep-no-test-table):

    .venv/bin/python benchmarks/per_object_rates.py runs/exp/ts4/evaluations.json runs/exp/ts4/*_seed?
    .venv/bin/python benchmarks/per_object_rates.py assets/sweeps/noise/evaluations.json assets/checkpoints/*_seed?

A run's outcomes are found by its model card's sha256 (clean sensing, at ``--level``).
"""
import argparse
import json
import sys
from pathlib import Path


def per_object(evaluations: dict, run: Path, level: float) -> dict[str, float]:
    card = json.loads((run / "model_card.json").read_text())
    for key, outcomes in evaluations.items():
        kind, sha, at, condition = json.loads(key)[:4]
        if kind == "policy" and sha == card["sha256"] and at == level and condition is None:
            return {name: sum(v) / len(v) for name, v in outcomes.items()}
    sys.exit(f"error: {run}: no clean outcomes at level {level} in the evaluations file (run `sweep --evaluate`)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("evaluations", type=Path, help="a sweep's evaluations.json")
    parser.add_argument("runs", type=Path, nargs="+", help="run folders (each with its model_card.json)")
    parser.add_argument("--level", type=float, default=1.0, help="the evaluation's pose-noise scale (default: 1.0)")
    args = parser.parse_args()
    for path in [args.evaluations, *(r / "model_card.json" for r in args.runs)]:
        if not path.is_file():
            parser.error(f"{path} does not exist")
    evaluations = json.loads(args.evaluations.read_text())
    by_arm: dict[str, list[dict]] = {}
    for run in args.runs:
        arm = json.loads((run / "model_card.json").read_text())["arm"]
        by_arm.setdefault(arm, []).append(per_object(evaluations, run, args.level))
    for arm, rates in by_arm.items():
        names = list(rates[0])
        means = {n: 100 * sum(r[n] for r in rates) / len(rates) for n in names}
        pooled = sum(means.values()) / len(means)
        print(f"{arm} ({len(rates)} runs): " + " / ".join(f"{n} {means[n]:.1f}" for n in names) + f"  (pooled {pooled:.1f} %)")


if __name__ == "__main__":
    main()
