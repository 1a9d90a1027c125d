"""The robustness contrast's interval (statistics.drop_difference_interval)."""
import numpy as np
import pytest

from tactile_tutorial.learn.statistics import drop_difference_interval


def test_the_drop_difference_interval_sees_which_group_loses_more():
    rng = np.random.default_rng(0)
    clean = (rng.random((3, 400)) < 0.95).astype(float)
    robust = clean * (rng.random((3, 400)) < 0.97)          # loses ~3 points
    fragile = clean * (rng.random((3, 400)) < 0.80)         # loses ~19 points
    low, high = drop_difference_interval(clean, robust, clean, fragile)
    assert 0.08 < low < high < 0.25                            # the robust group loses less, clearly
    low, high = drop_difference_interval(clean, robust, clean, robust)   # the same group twice: no difference
    assert low < 0 < high and abs(low + high) < 0.01
    with pytest.raises(ValueError, match="are not paired"):
        drop_difference_interval(clean, robust[:, :10], clean, fragile)
