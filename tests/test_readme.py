"""The README's library example runs as written, and its two commands are where CI looks for them."""
import re
from pathlib import Path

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


def test_two_commands_are_marked_for_ci():
    for marker in ("<!-- lab-command -->", "<!-- test-command -->"):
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
