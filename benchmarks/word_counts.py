"""Words a reader meets, per notebook: the core path and the optional sections, static and generated.

    .venv/bin/python benchmarks/word_counts.py                 (static markdown only: instant)
    .venv/bin/python benchmarks/word_counts.py --generated     (also executes every notebook in fast mode and counts
                                                                the Markdown its cells print: a few minutes)

A section is optional when its heading ends with ``(optional)``: ``## 6. The time step ... (optional)``. It runs to
the next heading of the same or a higher level, and every cell in it (its code's generated Markdown too) counts as
optional. Notebooks 09 and 10 (the part "beyond the paper") are optional whole. The core path is everything else in
00-08: what reproduces the paper. Words are whitespace-separated tokens of the markdown source (maths and code
spans count as the words they hold).
"""
from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
OPTIONAL_PARTS = ("09", "10")
"""notebooks read only after the core path (beyond the paper): optional whole."""
HEADING = re.compile(r"^(#{2,6})\s+(.*?)\s*$", re.M)
OPTIONAL = re.compile(r"\(optional\)\s*$", re.I)


def words(text: str) -> int:
    return len(text.split())


def cell_flags(cells: list[dict]) -> list[bool]:
    """For every cell, whether it lies in an optional section (a heading ending in ``(optional)``, to the next
    heading of the same or a higher level)."""
    flags, stack = [], []          # stack of (level, optional) for the open headings
    for cell in cells:
        source = "".join(cell["source"])
        if cell["cell_type"] == "markdown":
            for hashes, title in HEADING.findall(source):
                level = len(hashes)
                while stack and stack[-1][0] >= level:
                    stack.pop()
                stack.append((level, bool(OPTIONAL.search(title))))
        flags.append(any(optional for _, optional in stack))
    return flags


def optional_headings(path: Path) -> list[str]:
    """The headings marked ``(optional)``, in order, without the marker."""
    cells = json.loads(Path(path).read_text())["cells"]
    text = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
    return [OPTIONAL.sub("", title).strip() for _, title in HEADING.findall(text) if OPTIONAL.search(title)]


def static_counts(path: Path) -> dict:
    """``{"core": words, "optional": words}`` of a notebook's markdown source."""
    cells = json.loads(Path(path).read_text())["cells"]
    whole = Path(path).name[:2] in OPTIONAL_PARTS
    out = {"core": 0, "optional": 0}
    for cell, optional in zip(cells, cell_flags(cells)):
        if cell["cell_type"] == "markdown":
            out["optional" if optional or whole else "core"] += words("".join(cell["source"]))
    return out


def generated_counts(path: Path) -> dict:
    """``{"core": words, "optional": words}`` of the Markdown a notebook's code cells print (fast mode)."""
    import os

    import nbformat
    from nbclient import NotebookClient

    os.environ.setdefault("TACTILE_TUTORIAL_FAST", "1")
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=1800, kernel_name="python3", resources={"metadata": {"path": str(ROOT / "notebooks")}}).execute()
    cells = json.loads(nbformat.writes(nb))["cells"]
    whole = Path(path).name[:2] in OPTIONAL_PARTS
    out = {"core": 0, "optional": 0}
    for cell, optional in zip(cells, cell_flags(cells)):
        for output in cell.get("outputs", []):
            text = output.get("data", {}).get("text/markdown")
            if text:
                out["optional" if optional or whole else "core"] += words("".join(text))
    return out


def table(rows: dict, generated: bool) -> str:
    head = "| notebook | core (static) | optional (static) |" + (" core (generated) | optional (generated) |" if generated else "")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    totals = [0, 0, 0, 0]
    for name, row in rows.items():
        values = [row["static"]["core"], row["static"]["optional"]]
        if generated:
            values += [row["generated"]["core"], row["generated"]["optional"]]
        totals = [t + v for t, v in zip(totals, values)]
        lines.append(f"| {name} | " + " | ".join(f"{v:,}" for v in values) + " |")
    lines.append("| total | " + " | ".join(f"{v:,}" for v in totals[:len(values)]) + " |")
    return "\n".join(lines)


def core_path_words() -> int:
    """Static words on the core path (00-08, outside optional sections)."""
    return sum(static_counts(p)["core"] for p in NOTEBOOKS)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--generated", action="store_true", help="also execute the notebooks (fast mode) and count "
                        "the Markdown their cells print")
    args = parser.parse_args(argv)
    rows = {}
    for path in NOTEBOOKS:
        rows[path.stem] = {"static": static_counts(path)}
        if args.generated:
            rows[path.stem]["generated"] = generated_counts(path)
    print(table(rows, args.generated))
    print(f"\ncore path (00-08 outside optional sections), static: {core_path_words():,} words")


if __name__ == "__main__":
    main()
