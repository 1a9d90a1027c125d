"""The README's library example runs as written, and its three commands are where CI looks for them."""
import re
from pathlib import Path

import pytest

README = (Path(__file__).parents[1] / "README.md").read_text()


def test_library_example_runs():
    block = re.search(r"## Use the library in your own code\n\n```python\n(.*?)```", README, re.S).group(1)
    namespace = {}
    exec(compile(block, "README.md", "exec"), namespace)
    assert namespace["image"].shape == (5, 5) and namespace["observation"].shape == (3, 3)
    assert namespace["total"] > 0.5, "the ball rests on the pad and presses it with about its weight"


def test_env_example_runs():
    blocks = re.findall(r"```python\n(.*?)```", README, re.S)
    assert len(blocks) >= 2
    namespace = {}
    exec(compile(blocks[1], "README.md", "exec"), namespace)
    assert namespace["ceiling"]["sphere"] >= namespace["floor"]["sphere"]
    assert set(namespace["info"]["reward_terms"]) >= {"contact", "hand_displacement", "finger_deviation"}


def test_three_commands_are_marked_for_ci():
    for marker in ("<!-- lab-command -->", "<!-- test-command -->", "<!-- book-command -->"):
        after = README.split(marker, 1)[1]
        assert after.lstrip().startswith("```bash\n"), marker


def test_results_in_the_readme_are_the_shipped_results_md():
    """The README quotes the table that `python -m tactile_tutorial results` wrote, verbatim."""
    shipped = (Path(__file__).parents[1] / "assets" / "checkpoints" / "results.md").read_text().strip()
    quoted = README.split("<!-- results -->", 1)[1].split("<!-- /results -->", 1)[0].strip()
    assert quoted == shipped


def test_the_test_table_sentence_is_the_shipped_results():
    """The README's sentence about the test table quotes results.json's test rows and paired test."""
    import json

    results = json.loads((Path(__file__).parents[1] / "assets" / "checkpoints" / "results.json").read_text())
    test = results["test"]

    def rates(arm):
        return "/".join(f"{100 * row['mean']:.1f}".removesuffix(".0") for row in test["arms"][arm].values())

    expected = (f"touch {rates('touch')} %,\n  no touch {rates('no_touch')} %; touch alone succeeded in "
                f"{test['paired']['a_only']} paired episodes, no touch alone in {test['paired']['b_only']}\n  "
                f"(McNemar p = {test['paired']['p_exact']:.2g}), a difference of "
                f"{100 * test['paired']['difference'][0]:+.1f} to {100 * test['paired']['difference'][1]:+.1f} points")
    assert expected in README, expected


def test_the_bad_input_count_is_the_documents():
    doc = (Path(__file__).parents[1] / "docs" / "bad_inputs.md").read_text()
    tried = re.search(r"\*\*Totals\*\* \(library and CLI\): (\d+) tried", doc).group(1)
    assert f"lists the {tried} bad inputs tried" in README


def test_the_sweep_advantage_in_the_readme_is_the_shipped_results_md():
    """The README quotes the noise sweep's advantage table as `sweep --evaluate` wrote it, verbatim."""
    shipped = (Path(__file__).parents[1] / "assets" / "sweeps" / "noise" / "results.md").read_text()
    quoted = README.split("<!-- sweep-advantage -->", 1)[1].split("<!-- /sweep-advantage -->", 1)[0].strip()
    assert quoted.startswith("Touch minus no touch") and quoted in shipped
    runs = re.search(r"(\d+) runs of this sweep, their model cards' wall times\): ([\d.]+) to ([\d.]+) min per run, "
                     r"([\d.]+) h of runs", shipped)
    evaluation = re.search(r"Evaluation: (\d+) min of wall time", shipped)
    assert runs and evaluation, "results.md states the sweep's times"
    n, fastest, slowest, hours = runs.groups()             # the times the README states come from it
    assert (f"the noise sweep's {n} new runs" in README and f"took {fastest} to {slowest} minutes each ({hours} hours"
            in " ".join(README.split()) and f"its evaluation {evaluation.group(1)} minutes" in " ".join(README.split()))


def test_the_shipped_sweep_is_small_in_git():
    """The README says the noise sweep's folder is about 1 MB in git: its cards, logs and outcomes, no checkpoints."""
    import subprocess

    root = Path(__file__).parents[1]
    listed = subprocess.run(["git", "ls-files", "assets/sweeps/noise"], cwd=root, capture_output=True, text=True)
    files = [root / name for name in listed.stdout.split()]
    if not files:
        pytest.skip("not a git checkout")
    assert sum(f.stat().st_size for f in files) < 1_100_000 and not any("checkpoints" in f.parts for f in files)
    assert "about 1 MB in git" in README


def test_what_this_shows_quotes_the_shipped_paper_style_table():
    """The first bullets of "What this shows" quote results.json's paper-style rows and paired test."""
    import json
    import re

    results = json.loads((Path(__file__).parents[1] / "assets" / "checkpoints" / "results.json").read_text())
    flat = re.sub(r"\s+", " ", README)
    arms, paired = results["arms"], results["paired"]
    pooled = {arm: sum(v["k"] for v in arms[arm].values()) / sum(v["n"] for v in arms[arm].values()) for arm in arms}
    assert f"Pooled over objects and seeds, {100 * pooled['touch']:.1f} % against {100 * pooled['no_touch']:.1f} %" in flat
    assert (f"touch alone succeeded in {paired['a_only']} of them, no touch alone in {paired['b_only']} (exact McNemar "
            f"p = {paired['p_exact']:.2g}); the two-level bootstrap puts the difference at "
            f"{100 * paired['difference'][0]:+.1f} to {100 * paired['difference'][1]:+.1f} points") in flat
    lowest = min(arms["touch"], key=lambda o: arms["touch"][o]["mean"])
    seeds_ = "/".join(f"{100 * r:.0f}" for r in arms["touch"][lowest]["per_seed"])
    assert f"(lowest: the {lowest}, {100 * arms['touch'][lowest]['mean']:.1f} %, seeds {seeds_})" in flat
    per_seed = {arm: [sum(v["per_seed"][i] for v in arms[arm].values()) for i in range(3)] for arm in arms}
    assert "Every touch seed beat every no-touch seed" in flat and min(per_seed["touch"]) > max(per_seed["no_touch"])


def test_the_decoded_recenter_tables_in_the_readme_are_the_shipped_ones():
    """The README quotes `benchmarks/decoded_recenter.py table`'s outputs for the paper-style and the test seeds,
    verbatim, and the tables' files hold what the outcomes behind them say."""
    import json

    import numpy as np

    from tactile_tutorial.grasp.objects import OBJECT_NAMES

    root = Path(__file__).parents[1] / "assets" / "decoded_recenter"
    quoted = README.split("<!-- decoded-recenter -->", 1)[1].split("<!-- /decoded-recenter -->", 1)[0]
    for split in ("evaluation", "test"):
        table = (root / f"{split}.md").read_text().strip()
        assert table in quoted, split
        cards = json.loads((root / f"{split}_touch.json").read_text())["cards"]
        row = next(line for line in table.splitlines() if line.startswith("| PPO with touch, decoded recenter"))
        for i, name in enumerate(OBJECT_NAMES):
            mean = np.mean([np.mean(c[split]["outcomes"][name]) for c in cards])
            cell = row.split(" | ")[1 + i]
            assert cell.startswith(f"{100 * mean:.1f} ("), (split, name, cell)


def test_the_large_noise_numbers_in_the_readme_are_the_diagnosis():
    """The README's 3x numbers come from benchmarks/large_noise_diagnosis.py's file, which notebook 10 reads."""
    import json

    import numpy as np

    diag = json.loads((Path(__file__).parents[1] / "assets" / "sweeps" / "noise" / "diagnosis.json").read_text())
    row = diag["levels"]["3.0"]
    pooled = {v: np.mean([np.mean(np.concatenate([r[v][o] for o in diag["objects"]])) for r in row["runs"].values()])
              for v in ("own", "oracle_recenter")}
    assert (f"lifts the touch policies from {100 * pooled['own']:.1f} % to {100 * pooled['oracle_recenter']:.1f} %"
            in " ".join(README.split()))
