"""Tactile sensing conditions (issue 14): ``TactileGraspEnv(tactile_noise=...)``, a ``noise.TactileNoise``.

Off (the default, or all zeros) the env is exactly as without it; on, each condition does what its docstring
says to the observation and nothing else (the reward, ``info`` and the physics keep the truth), its draws leave
the env's own generator untouched (same seed, same pose error), and an episode repeats exactly.
"""
import json

import numpy as np
import pytest

import tactile_tutorial as tt
from tactile_tutorial.grasp.baselines import oracle_policy, planned_pose_policy
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.noise import TYPICAL_TAXEL_FORCE, TactileNoise
from tactile_tutorial.grasp.rollout import rollout

SCALE = 0.1
"""the log transform's force scale (N): ``TactileFeatures``' default, which the env uses."""
TOUCH = ("tactile", "tactile_held", "contact_held")
ALL = dict(force_sigma=0.3, dead_fraction=0.2, gain_sigma=0.3, delay=1)
RECORD = ["observations", "forces", "rewards", "raw_terms", "phases"]


def wiggle(obs, env):
    """A deterministic policy that moves everything (so the default's check covers the whole action path)."""
    t = env.elapsed_steps
    return (0.4 * np.sin(t + np.arange(env.action_space.shape[0]))).astype(np.float32)


def episode(seed=3, policy=oracle_policy, obj="sphere", **kwargs):
    env = TactileGraspEnv(object=obj, **kwargs)
    out = rollout(env, policy, seed, record=RECORD)
    out["env"] = env
    return out


def part(out, name):
    """One named slice of every recorded observation."""
    return out["observations"][:, out["env"].observation_slices[name]]


def sensed_forces(out):
    """The forces (N) the tactile slice encodes, per recorded step: ``log1p(F / 0.1)`` inverted."""
    return SCALE * np.expm1(part(out, "tactile").astype(float))


def true_forces(out):
    return out["forces"].reshape(len(out["forces"]), -1)


# ------------------------------------------------------------------------------------------------ off
@pytest.mark.parametrize("off", [None, {}, TactileNoise(), {"force_sigma": 0, "dead_fraction": 0.0, "delay": 0}])
def test_off_is_bit_identical_to_an_env_without_the_argument(off):
    plain, quiet = episode(policy=wiggle, obj="paper"), episode(policy=wiggle, obj="paper", tactile_noise=off)
    for key in ("observations", "forces", "rewards", "raw_terms"):
        assert np.array_equal(plain[key], quiet[key]), key
    assert quiet["env"].tactile_episode is None and not quiet["env"].tactile_noise.active
    # no draw from the env's generator, and the state a checkpoint keeps is as before
    assert plain["env"].get_state() == quiet["env"].get_state() and "tactile_noise" not in quiet["env"].get_state()
    # and the observation reads the physics itself
    assert np.array_equal(part(quiet, "tactile"),
                          quiet["env"].tactile_features.taxels(quiet["forces"][:, None]).reshape(
                              len(quiet["forces"]), -1).astype(np.float32))


# ------------------------------------------------------------------------------------- each condition
def test_dead_taxels_read_exactly_zero_all_episode_and_their_fraction_is_the_one_asked():
    out = episode(tactile_noise={"dead_fraction": 0.3})
    dead = out["env"].tactile_episode.dead.reshape(-1)
    assert dead.sum() == round(0.3 * 45)                      # 14 of the 3 x 15 taxels
    assert (part(out, "tactile")[:, dead] == 0).all() and (part(out, "tactile_held")[:, dead] == 0).all()
    assert (true_forces(out)[:, dead] > 0.05).any()            # they were pressed: a dead one hides a touch
    alive = ~dead                                              # the rest read the physics
    assert np.allclose(sensed_forces(out)[:, alive], true_forces(out)[:, alive], rtol=1e-4, atol=1e-6)
    # drawn per episode; nested over levels (the taxels dead at 10 % are among those dead at 20 %)
    env = TactileGraspEnv(object="sphere", tactile_noise={"dead_fraction": 0.3})
    masks = set()
    for seed in range(4):
        env.reset(seed=seed)
        masks.add(env.tactile_episode.dead.tobytes())
    assert len(masks) == 4
    few, more = (TactileNoise(dead_fraction=f).episode(np.random.default_rng(5), (3, 3, 5)).dead for f in (0.1, 0.2))
    assert few.sum() == 4 and more.sum() == 9 and (more[few]).all()
    assert (part(episode(tactile_noise={"dead_fraction": 1.0}), "tactile") == 0).all()


def test_a_gain_error_scales_each_taxels_reading_by_its_own_gain():
    out = episode(tactile_noise={"gain_sigma": 0.3})
    gain = out["env"].tactile_episode.gain.reshape(-1)
    assert np.allclose(sensed_forces(out), true_forces(out) * gain, rtol=1e-4, atol=1e-6)
    assert gain.std() > 0.1 and (gain >= 0).all()
    gains = np.concatenate([TactileNoise(gain_sigma=0.3).episode(np.random.default_rng(s), (3, 3, 5)).gain.ravel()
                            for s in range(200)])
    assert gains.mean() == pytest.approx(1.0, abs=0.01) and gains.std() == pytest.approx(0.3, rel=0.05)


def test_force_noise_has_the_documented_std_on_a_held_press():
    sigma = 0.1 * TYPICAL_TAXEL_FORCE
    # in the env: the taxels pressed well above the noise, in the grasp and the lift of one held object
    out = episode(tactile_noise={"force_sigma": 0.1})
    assert out["info"]["is_success"]
    true, error = true_forces(out), sensed_forces(out) - true_forces(out)
    pressed = true > 4 * sigma
    assert pressed.sum() > 150
    assert error[pressed].std() == pytest.approx(sigma, rel=0.15) and abs(error[pressed].mean()) < 0.2 * sigma
    # the same press read 20000 times: fresh noise every step, std exactly as documented, clipped at 0
    press = out["forces"][np.argmax((true > 4 * sigma).sum(axis=1))].copy()  # the step pressing most taxels hard
    press[-1] = 0.0                                                             # and one untouched pad
    conditions = TactileNoise(force_sigma=0.1).episode(np.random.default_rng(0), press.shape)
    reads = np.array([conditions.sense(press) for _ in range(20000)])
    hard = press > 4 * sigma
    assert hard.any() and (~hard).any() and (reads >= 0).all()
    assert np.allclose(reads[:, hard].std(axis=0), sigma, rtol=0.03)
    assert np.allclose(reads[:, hard].mean(axis=0), press[hard], atol=0.03 * sigma)
    untouched = press == 0                                      # reads max(0, noise): a half-normal
    assert np.allclose(reads[:, untouched].mean(axis=0), sigma / np.sqrt(2 * np.pi), rtol=0.05)


def test_a_delay_of_one_step_shows_the_previous_steps_reading():
    plain, late = episode(), episode(tactile_noise={"delay": 1})
    assert np.array_equal(part(late, "tactile")[1:], part(plain, "tactile")[:-1])
    assert np.array_equal(part(late, "tactile")[0], part(plain, "tactile")[0])  # at the reset: the first reading
    probe_end = plain["env"].schedule.end("probe")                              # held: the step before the probe's end
    assert np.array_equal(part(late, "tactile_held")[-1], part(plain, "tactile")[probe_end - 1])
    others = [s for s in plain["env"].observation_slices if s not in TOUCH]
    for name in others:
        assert np.array_equal(part(late, name), part(plain, name)), name
    # with noise too, the delay delivers the very noisy readings the undelayed env sees, one step late
    noisy, noisy_late = episode(tactile_noise={"force_sigma": 0.3}), episode(tactile_noise={"force_sigma": 0.3,
                                                                                            "delay": 1})
    assert np.array_equal(part(noisy_late, "tactile")[1:], part(noisy, "tactile")[:-1])


# ------------------------------------------------------------------------------ what it leaves alone
def test_the_pose_error_and_the_physics_are_the_same_with_and_without():
    plain = TactileGraspEnv(object="paper")
    noisy = TactileGraspEnv(object="paper", tactile_noise=ALL)
    for seed in range(6):
        _, a = plain.reset(seed=seed)
        _, b = noisy.reset(seed=seed)
        assert a["object"] == b["object"] and np.array_equal(a["pose_error"], b["pose_error"])
        assert plain.np_random.bit_generator.state == noisy.np_random.bit_generator.state
    # under the same actions the physics, the reward and info are the truth's: only the observation changes
    without, under = episode(policy=planned_pose_policy), episode(policy=planned_pose_policy, tactile_noise=ALL)
    for key in ("forces", "rewards", "raw_terms"):
        assert np.array_equal(without[key], under[key]), key
    assert without["info"]["fingertips_in_contact"] == under["info"]["fingertips_in_contact"]
    assert not np.array_equal(part(without, "tactile"), part(under, "tactile"))


def test_the_same_seed_repeats_the_conditions_exactly_and_another_seed_does_not():
    first, again, other = (episode(seed=s, tactile_noise=ALL) for s in (3, 3, 4))
    assert np.array_equal(first["observations"], again["observations"])
    assert not np.array_equal(first["env"].tactile_episode.gain, other["env"].tactile_episode.gain)


def test_the_no_touch_arm_takes_it_and_observes_exactly_what_it_observes_without():
    """Allowed, not refused: a sweep over sensing conditions runs both arms, and the no-touch arm, which has no
    touch slice, is its control (its success under any condition is its success without)."""
    plain, under = episode(touch=False), episode(touch=False, tactile_noise=ALL)
    assert np.array_equal(plain["observations"], under["observations"])
    assert under["env"].tactile_episode is not None


def test_a_checkpointed_env_continues_mid_episode_exactly():
    env, twin = (TactileGraspEnv(object="sphere", tactile_noise=ALL) for _ in range(2))
    env.reset(seed=9)
    for _ in range(6):
        env.step(np.zeros(10))
    state = json.loads(json.dumps(env.get_state()))   # as a checkpoint keeps it
    twin.set_state(state)
    for t in range(10):
        action = np.full(10, 0.2 * np.cos(t))
        assert np.array_equal(env.step(action)[0], twin.step(action)[0])
    with pytest.raises(ValueError, match="saved with tactile noise"):
        TactileGraspEnv(object="sphere").set_state(state)
    with pytest.raises(ValueError, match="saved without tactile noise"):
        env.set_state({k: v for k, v in state.items() if k != "tactile_noise"})


def test_a_dict_is_the_config_and_the_package_exports_it():
    env = TactileGraspEnv(object="sphere", tactile_noise={"force_sigma": 0.2, "delay": 1})
    assert env.tactile_noise == TactileNoise(force_sigma=0.2, delay=1) and tt.TactileNoise is TactileNoise
    assert TactileNoise.from_dict(env.tactile_noise) is env.tactile_noise
