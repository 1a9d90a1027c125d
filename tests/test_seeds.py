"""The seed ranges do not overlap, every use stays in its own range, and the code uses the named ranges."""
import re
from pathlib import Path

import pytest

from tactile_tutorial import seeds
from tactile_tutorial.grasp.objects import OBJECT_NAMES
from tactile_tutorial.learn.training import TrainConfig

PACKAGE = Path(__file__).parents[1] / "tactile_tutorial"


def test_the_ranges_tile_the_seeds_without_overlap():
    ordered = list(seeds.RANGES.values())
    assert ordered[0].start == 0
    for a, b in zip(ordered, ordered[1:]):
        assert a.stop == b.start and len(a) > 0
    assert seeds.TEST == seeds.RANGES["TEST"].start == 10_000_000


def test_default_uses_stay_in_their_ranges():
    config = TrainConfig()
    last_validation = (seeds.VALIDATION + (len(OBJECT_NAMES) - 1) * seeds.VALIDATION_STAGGER
                       + TrainConfig.__dataclass_fields__["n_validation"].default - 1)
    assert last_validation in seeds.RANGES["VALIDATION"]
    # the largest seed and validation count a TrainConfig accepts stay in range too
    assert seeds.inside("TRAINING", seeds.TRAINING + 1000 * 999, config.n_envs)
    assert seeds.VALIDATION + 94 * seeds.VALIDATION_STAGGER + seeds.VALIDATION_STAGGER - 1 in seeds.RANGES["VALIDATION"]  # 95 objects
    with pytest.raises(ValueError, match="TrainConfig.seed=1000 is invalid"):
        TrainConfig(seed=1000)
    with pytest.raises(ValueError, match="TrainConfig.n_validation=10001 is invalid"):
        TrainConfig(n_validation=seeds.VALIDATION_STAGGER + 1)
    assert seeds.inside("DECODER_FIT", seeds.DECODER_FIT, 600)
    assert seeds.inside("TEST", seeds.TEST, 500) and not seeds.overlaps("TEST", 0, 50_000)


def test_inside_and_overlaps():
    assert seeds.inside("EVALUATION", 0, 100) and not seeds.inside("EVALUATION", 49_990, 20)
    assert seeds.overlaps("VALIDATION", 49_990, 20) and not seeds.overlaps("VALIDATION", 0, 100)
    assert not seeds.overlaps("TEST", seeds.TEST, 0) and seeds.describe(5, 3) == "5..7"


def test_the_decoder_refuses_to_be_scored_on_its_own_fitting_seeds():
    from tactile_tutorial.learn.information import decoder_baseline

    with pytest.raises(ValueError, match="decoder_baseline: seed=2000000 is invalid: allowed: evaluation seeds "
                                         "outside the fitting range"):
        decoder_baseline(True, n_fit=5, n_eval=1, seed=seeds.DECODER_FIT)


def test_no_module_spells_a_seed_range_as_a_number():
    """A range's first seed is written once, in seeds.py: others use the name (10**6 + ..., 50_000 ...)."""
    spelled = re.compile(r"seed\w*\s*[=+(,]\s*(?:10\s*\*\*\s*\d|\d[\d_]{4,})", re.I)
    offenders = [f"{path.name}: {line.strip()}" for path in PACKAGE.rglob("*.py") if path.name != "seeds.py"
                 for line in path.read_text().splitlines() if spelled.search(line)]
    assert not offenders, offenders
