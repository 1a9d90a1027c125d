"""The per-step shortcuts of issue 12 give what the long way gives (docs/lab_log.md, "the same episodes with less
Python"): the plain-number path of ``check_number``, the finger gain written only when it changes, the shallow copy
of a vector env's infos and the premise it rests on; the tactile read of any batch of pad images."""
import copy

import numpy as np
import pytest

from tactile_tutorial.checks import check_number
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.reward import fingertips_in_contact
from tactile_tutorial.learn.training import ShallowInfos


@pytest.mark.parametrize("value, kwargs", [(3, {"integer": True, "low": 1}), (2.5, {"low": 0}), (0.0, {"low": 0}),
                                           (np.float32(1.5), {}), (np.int64(7), {"integer": True}), (10, {"high": 10})])
def test_check_number_accepts_what_it_accepted(value, kwargs):
    check_number("x", value, **kwargs)


@pytest.mark.parametrize("value, kwargs", [(2.5, {"integer": True}), (float("nan"), {}), (float("inf"), {}),
                                           (-float("inf"), {}), (True, {}), (np.bool_(True), {}), ("3", {}),
                                           (0, {"low": 0, "low_open": True}), (11, {"high": 10}),
                                           (np.float64("nan"), {})])
def test_check_number_refuses_what_it_refused(value, kwargs):
    with pytest.raises(ValueError, match=r"x=.* is invalid: allowed:"):
        check_number("x", value, **kwargs)


def test_the_finger_gain_follows_every_change_and_only_the_model_holds_it():
    env = TactileGraspEnv(object="sphere")
    env.reset(seed=3)
    p = env.physics
    full = p.model.actuator_gainprm[:, 0].copy()
    for fraction in (0.25, 0.25, 1.0, 0.5, 1.0):
        p.set_finger_gain(fraction)
        gains = p.model.actuator_gainprm[:, 0]
        changed = ~np.isclose(gains, full)
        assert (changed.any() if fraction != 1.0 else not changed.any())
        np.testing.assert_allclose(gains[changed], full[changed] * fraction)
        np.testing.assert_allclose(p.model.actuator_biasprm[changed, 1], -full[changed] * fraction)


def test_a_probe_then_a_grasp_sets_the_probe_gain_then_the_full_one():
    env = TactileGraspEnv(object="sphere")
    env.reset(seed=5)
    full = env.physics.model.actuator_gainprm[:, 0].copy()
    env.step(np.zeros(env.action_space.shape))       # a probe step: the fingers at probe_gain
    probe = env.physics.model.actuator_gainprm[:, 0].copy()
    assert (probe < full - 1e-9).any()
    while env.phase == "probe":
        env.step(np.zeros(env.action_space.shape))
    env.step(np.zeros(env.action_space.shape))       # the release: full gain again
    np.testing.assert_array_equal(env.physics.model.actuator_gainprm[:, 0], full)


def test_the_contact_count_is_the_per_pad_sum_over_the_threshold():
    rng = np.random.default_rng(0)
    for _ in range(200):
        forces = rng.random((3, 5, 3)) * rng.integers(0, 2, (3, 5, 3)) * rng.random()
        threshold = float(rng.random() * 2)
        expected = sum(float(pad.sum()) > threshold for pad in forces)
        assert fingertips_in_contact(forces, threshold) == expected
    assert fingertips_in_contact(np.array([0.5, 2.0, 3.0]), 1.0) == 2      # one total per pad


def test_each_step_returns_new_infos_so_a_shallow_copy_is_safe():
    env = TactileGraspEnv(object="capsule")
    env.reset(seed=1)
    infos = [env.step(np.zeros(env.action_space.shape))[4] for _ in range(3)]
    for a, b in zip(infos, infos[1:]):
        assert a is not b
        for key, value in a.items():
            if isinstance(value, (dict, np.ndarray)):
                assert value is not b[key], key        # nothing mutable is shared between steps' infos
    buffer = ShallowInfos(infos)
    copied = copy.deepcopy(buffer)
    assert type(copied) is list and copied == infos and all(c is i for c, i in zip(copied, infos))
    copied[0] = {}
    assert buffer[0] is infos[0]                       # the copy is a new list


def test_the_tactile_read_takes_any_pad_images_and_refuses_what_downsample_refuses():
    from tactile_tutorial.touch.sensors import TactileFeatures
    from tactile_tutorial.touch.tactile import downsample, transform

    forces = np.random.default_rng(2).random((3, 5, 3)) * 2
    features = TactileFeatures()
    np.testing.assert_array_equal(features.taxels(forces), transform(downsample(forces, 1).reshape(-1), "log"))
    np.testing.assert_array_equal(features.taxels(forces[None]), features.taxels(forces))   # a batch, flattened
    np.testing.assert_array_equal(features.taxels(forces[0]), transform(forces[0].reshape(-1), "log"))   # one pad
    for bad in (forces.reshape(-1), np.array([["a"]]), 3.0):
        with pytest.raises(ValueError, match=r"downsample: image of shape .* is invalid: allowed: an array of numbers"):
            features.taxels(bad)
