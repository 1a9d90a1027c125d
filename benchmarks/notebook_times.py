"""Run every notebook in fast and in full mode and print the wall time of each, as a Markdown table.

    .venv/bin/python benchmarks/notebook_times.py [--modes fast full] [notebooks/NN_topic.ipynb ...]

Each run executes a copy with nbconvert in the notebook's own folder (as nbmake does); outputs are
discarded. Times include starting the kernel. The README's run-time column comes from this script.
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(notebook: Path, fast: bool) -> float:
    env = {**os.environ, "TACTILE_TUTORIAL_FAST": "1" if fast else "0"}
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "jupyter", "nbconvert", "--to", "notebook", "--execute",
                        "--ExecutePreprocessor.timeout=3600", "--output-dir", tmp, str(notebook)],
                       check=True, env=env, cwd=notebook.parent, capture_output=True)
        return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("notebooks", nargs="*", type=Path)
    parser.add_argument("--modes", nargs="+", default=["fast", "full"], choices=["fast", "full"])
    args = parser.parse_args()
    notebooks = args.notebooks or sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    print("| notebook | " + " | ".join(args.modes) + " |")
    print("|---" * (len(args.modes) + 1) + "|")
    totals = {mode: 0.0 for mode in args.modes}
    for notebook in notebooks:
        times = {mode: run(notebook.resolve(), mode == "fast") for mode in args.modes}
        for mode, seconds in times.items():
            totals[mode] += seconds
        print(f"| {notebook.stem} | " + " | ".join(f"{times[m]:.0f} s" for m in args.modes) + " |", flush=True)
    print("| total | " + " | ".join(f"{totals[m]:.0f} s" for m in args.modes) + " |")


if __name__ == "__main__":
    main()
