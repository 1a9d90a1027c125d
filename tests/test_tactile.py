import numpy as np
import pytest

import tactile_tutorial as tt
from helpers import pressed_pad, step_checked


def test_reader_infers_shape_and_rejects_unknown_pads():
    model, _ = pressed_pad(tt.TaxelPadConfig(rows=4, cols=5))
    assert tt.TactileReader(model, "pad").shape == (4, 5)
    with pytest.raises(ValueError, match="'thumb'.*\\['pad'\\]"):
        tt.TactileReader(model, "thumb")
    with pytest.raises(ValueError, match="shape \\(6, 5\\)"):
        tt.TactileReader(model, "pad", rows=6, cols=5)


def test_reader_is_row_major_with_rows_along_y():
    """A press at +y lights the last row, a press at +x the last column."""
    config = tt.TaxelPadConfig(rows=5, cols=5)
    model, data = pressed_pad(config, half=0.003)
    reader = tt.TactileReader(model)
    pid = model.body("presser").id
    model.body_pos[pid][:2] = [0.0, 2 * config.pitch]
    step_checked(model, data, 800)
    assert np.unravel_index(reader.read(data).argmax(), (5, 5))[0] == 4
    model.body_pos[pid][:2] = [2 * config.pitch, 0.0]
    data.qpos[:] = 0
    data.qvel[:] = 0
    step_checked(model, data, 800)
    assert np.unravel_index(reader.read(data).argmax(), (5, 5))[1] == 4


def test_downsample_keeps_evenly_spaced_taxels_edges_included():
    image = np.arange(25.0).reshape(5, 5)
    assert np.array_equal(tt.downsample(image, 2), image[[0, 2, 4]][:, [0, 2, 4]])
    assert np.array_equal(tt.downsample(image, 4), image[[0, 4]][:, [0, 4]])
    assert np.array_equal(tt.downsample(image, 1), image)


@pytest.mark.parametrize("stride", [3, 0, -1, 1.5, True])
def test_bad_stride_lists_the_allowed_ones(stride):
    with pytest.raises(ValueError, match="stride"):
        tt.downsample(np.zeros((5, 5)), stride)


def test_stride_error_lists_valid_strides():
    with pytest.raises(ValueError, match=r"allowed strides for this pad: \[1, 2, 4\]"):
        tt.downsample(np.zeros((5, 5)), 3)


def test_transforms():
    image = np.array([[0.0, 0.0005], [0.1, 1.0]])
    assert np.array_equal(tt.transform(image, "binary"), [[0, 0], [1, 1]])
    assert np.allclose(tt.transform(image, "log", scale=0.1), np.log1p(image / 0.1))
    assert np.array_equal(tt.transform(image, "raw"), image)
    with pytest.raises(ValueError, match="kind='sqrt'.*raw"):
        tt.transform(image, "sqrt")


def test_sensor_noise_is_seeded_nonnegative_and_has_the_requested_spread():
    image = np.full((50, 50), 1.0)
    a = tt.add_sensor_noise(image, np.random.default_rng(3), std=0.05)
    b = tt.add_sensor_noise(image, np.random.default_rng(3), std=0.05)
    assert np.array_equal(a, b)
    assert np.std(a - image) == pytest.approx(0.05, rel=0.1)
    assert (tt.add_sensor_noise(np.zeros((9, 9)), np.random.default_rng(0), std=0.1) >= 0).all()
    with pytest.raises(ValueError, match="std=-1"):
        tt.add_sensor_noise(image, np.random.default_rng(0), std=-1)


def test_force_centroid():
    image = np.zeros((3, 3))
    image[1, 2] = 2.0
    centre, total = tt.force_centroid(image, pitch=0.004)
    assert np.allclose(centre, [0.004, 0.0]) and total == 2.0
    assert np.isnan(tt.force_centroid(np.zeros((3, 3)))[0]).all()
