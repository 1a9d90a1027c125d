"""Write ``docs/bad_inputs.md`` from the table of bad inputs in ``tests/test_bad_inputs.py``.

    .venv/bin/python tests/bad_inputs_table.py

Runs every case (fast mode), classifies it (named error / raw traceback / silent result / hang), writes the
document and prints the totals. Exits 1 if a case outside the files another change owns is not refused by name.
"""
import os
import sys
from pathlib import Path

os.environ.setdefault("TACTILE_TUTORIAL_FAST", "1")
sys.path.insert(0, str(Path(__file__).parent))

import test_bad_inputs as table  # noqa: E402


def main() -> int:
    outcomes = table.all_outcomes()
    table.DOC.write_text(table.markdown(outcomes))
    counts = {kind: sum(o.kind == kind for o in outcomes.values()) for kind in table.KINDS}
    print(f"wrote {table.DOC.relative_to(table.ROOT)}: {len(outcomes)} tried, " +
          ", ".join(f"{n} {kind}" for kind, n in counts.items()))
    failing = [c for c in table.CASES if not c.owner and outcomes[c.what].kind != "named"]
    for case in failing:
        print(f"  not refused by name: {case.what}: {outcomes[case.what].kind}: {outcomes[case.what].error}")
    return 1 if failing else 0


if __name__ == "__main__":
    sys.exit(main())
