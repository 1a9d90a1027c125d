import re

import gymnasium
import numpy as np
import pytest

import tactile_tutorial as tt
from tactile_tutorial.grasp.baselines import oracle_policy, planned_pose_policy
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.rollout import rollout


@pytest.fixture(scope="module")
def env():
    return TactileGraspEnv(object="all")


@pytest.fixture(scope="module")
def env_no_touch():
    return TactileGraspEnv(object="all", touch=False)


def test_registered_and_made_by_id():
    made = gymnasium.make(tt.grasp.ENV_ID, object="sphere", touch=False)
    assert made.observation_space.shape == (27,)
    made.close()


def test_docstring_tables_match_the_spaces(env, env_no_touch):
    doc = TactileGraspEnv.__doc__
    n = len(env.hand_config.fingers)
    assert "Box(-1, 1, (4 + 2 n,), float32)" in doc and env.action_space.shape == (4 + 2 * n,)
    obs_table = doc.split("## Observation Space")[1].split("n is the number")[0]
    rows = re.findall(r"^\s*\| (\w+) (\(touch only\) )?\|[^|]*\| ([^|]+?) \|\s*$", obs_table, re.M)
    k = int(np.prod(env.hand_config.sensor.shape))
    rows = [row for row in rows if row[0] != "slice"]  # the header
    sizes = {name: eval(size.replace("x", "*"), {"k": k, "n": n}) for name, _, size in rows}
    touch_only = {name for name, flag, _ in rows if flag}
    assert sizes == {n: s.stop - s.start for n, s in env.observation_slices.items()}
    assert sum(sizes.values()) == env.observation_space.shape[0]
    assert sum(v for n, v in sizes.items() if n not in touch_only) == env_no_touch.observation_space.shape[0]
    action_rows = doc.split("## Action Space")[1].split("## Observation Space")[0]
    assert "| 4- |" in action_rows and "| 0-2 |" in action_rows and "| 3 |" in action_rows


def test_passes_gymnasium_and_sb3_env_checkers():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    check_env(TactileGraspEnv(object="sphere"), skip_render_check=True)
    sb3_check_env(TactileGraspEnv(object="cuboid", touch=False))


def test_reward_is_the_sum_of_its_named_terms_every_step(env):
    env.reset(seed=3, options={"object": "capsule"})
    names = {"contact", "hand_displacement", "finger_deviation", "object_position", "object_orientation",
             "lift", "success"}
    rng = np.random.default_rng(0)
    done = False
    while not done:
        _, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 10))
        assert set(info["reward_terms"]) == set(info["raw_terms"]) == names
        assert reward == pytest.approx(sum(info["reward_terms"].values()), abs=1e-12)
        assert info["reward_terms"] == env.reward_config.weigh(info["raw_terms"])
        done = terminated or truncated


def test_same_seed_same_observations(env):
    def rollout():
        obs, _ = env.reset(seed=11)
        out = [obs]
        for t in range(env.max_episode_steps):
            obs, *_ = env.step(np.full(10, 0.3 * np.sin(t)))
            out.append(obs)
        return np.array(out)

    assert np.array_equal(rollout(), rollout())


def test_touch_arm_sees_everything_the_no_touch_arm_sees_plus_touch(env, env_no_touch):
    a, _ = env.reset(seed=5)
    b, _ = env_no_touch.reset(seed=5)
    assert np.array_equal(a[: b.shape[0]], b)
    for _ in env.schedule.steps("probe"):
        a, *_ = env.step(np.zeros(10))
        b, *_ = env_no_touch.step(np.zeros(10))
    assert np.array_equal(a[: b.shape[0]], b)
    assert a[env.observation_slices["tactile_held"]].any(), "the probe's readings are held"
    held = env.observation_slices["finger_joints_held"]
    assert np.array_equal(b[held], b[env.observation_slices["finger_joints"]]), "both arms hold the joints"
    for _ in env.schedule.steps("release"):
        b, *_ = env_no_touch.step(np.zeros(10))
    assert not np.allclose(b[held], b[env.observation_slices["finger_joints"]]), "released, the hold stays"


def test_hold_joints_false_is_the_ablation():
    env = TactileGraspEnv(object="sphere", touch=False, hold_joints=False)
    assert "finger_joints_held" not in env.observation_slices and env.observation_space.shape == (21,)


def test_episode_terminates_at_the_end_of_the_schedule_and_is_never_truncated(env):
    env.reset(seed=0)
    for t in range(env.max_episode_steps):
        _, _, terminated, truncated, info = env.step(np.zeros(10))
        assert terminated == (t == env.max_episode_steps - 1) and not truncated
    assert "is_success" in info


def test_physics_blow_up_ends_the_episode_with_a_flag_instead_of_crashing(env):
    env.reset(seed=0)
    env.unwrapped.data.qvel[:] = 1e12
    _, reward, terminated, truncated, info = env.step(np.zeros(10))
    assert terminated and not truncated and info["physics_error"] and reward == 0.0
    env.reset(seed=1)  # and the env is usable again
    _, _, _, _, info = env.step(np.zeros(10))
    assert not info["physics_error"]


BAD = [
    (dict(object="cone"), "object='cone'.*column"),
    (dict(pose_noise=(-0.01, 0, 0)), "pose_noise"),
    (dict(tactile_stride=3), "stride=3.*\\[1, 2\\]"),
    (dict(probe_gain=0.0), "probe_gain=0.0"),
    (dict(grasp_steps=0), "grasp_steps=0"),
    (dict(render_mode="human"), "render_mode='human'"),
    (dict(yaw_noise=-1), "yaw_noise=-1"),
    (dict(reward={"gamma": 5.0}), "unknown keys \\['gamma'\\].*'hand_displacement'"),
    (dict(reward=5.0), "reward=5.0.*RewardConfig"),
    (dict(touch="no"), "touch='no'.*True or False"),
    (dict(success_height=-1), "success_height=-1"),
    (dict(max_hand_step=-1), "max_hand_step=-1"),
    (dict(max_hand_step=float("nan")), "max_hand_step=nan"),
    (dict(frame_skip=2.5), "frame_skip=2.5.*integer"),
    (dict(lift_height=float("nan")), "lift_height=nan"),
    (dict(reward={"contact": float("nan")}), "contact.*nan"),
    (dict(hand={"finger_kp": float("nan")}), "finger_kp=nan"),
    (dict(hand={"fingerkp": 1.0}), "hand=.*fingerkp"),
    (dict(pose_noise=("a", 0, 0)), "pose_noise"),
    (dict(noise_scale=-1), "noise_scale=-1"),
    (dict(hand_phases=("grip",)), "hand_phases"),
]


@pytest.mark.parametrize("kwargs, message", BAD, ids=[str(k) for k, _ in BAD])
def test_bad_arguments_say_what_is_allowed(kwargs, message):
    with pytest.raises(ValueError, match=message):
        TactileGraspEnv(**kwargs)


def test_reward_scales_from_json_are_the_config():
    """The CLI's ``--env-kwargs`` is JSON, so a dict of term scales must mean the same as the RewardConfig."""
    from tactile_tutorial.grasp.reward import RewardConfig

    env = TactileGraspEnv(object="sphere", reward={"hand_displacement": -5.0})
    assert env.reward_config == RewardConfig().replace(hand_displacement=-5.0)
    assert env.reward_config.scales["contact"] == RewardConfig().scales["contact"]


def test_render_shows_taxels_coloured_by_force():
    env = TactileGraspEnv(object="cuboid", render_mode="rgb_array")
    env.reset(seed=0)
    for _ in env.schedule.steps("probe"):
        env.step(np.zeros(10))
    frame = env.render()
    assert frame.shape == (360, 480, 3) and frame.std() > 5
    rgba = env.unwrapped.model.geom_rgba
    taxels = [g for g in range(env.unwrapped.model.ngeom) if "_taxel_" in (env.unwrapped.model.geom(g).name)]
    assert (rgba[taxels, 1] < 0.8).any(), "pressed taxels are recoloured"
    env.close()


def test_oracle_lifts_where_trusting_the_estimate_fails(env):
    # a 2.5 cm error across the pads: the planned grasp misses the column, the oracle re-centres
    options = {"object": "column", "pose_error": [0.025, 0.0, 0.0, 0.0]}
    assert not rollout(env, planned_pose_policy, 0, options)["info"]["is_success"]
    result = rollout(env, oracle_policy, 0, options)["info"]
    assert result["is_success"] and result["object_height"] > 0.05


@pytest.mark.parametrize("clearance, touches_table", [(0.005, False), (None, True)])
def test_the_workspace_limit_keeps_the_pads_off_the_table(clearance, touches_table):
    """A hand driven straight down stops above the table; without the limit its taxels press into it."""
    env = TactileGraspEnv(object="capsule", table_clearance=clearance,
                          hand_phases=("probe", "release", "recenter", "grasp", "lift"))
    env.reset(seed=0)
    m, d, table = env.model, env.data, env.model.geom("table").id
    down = np.zeros(10, np.float32)
    down[2] = -1.0
    touched = False
    for _ in range(15):  # probe, release and recenter: the fingers are open, only the hand moves down
        env.step(down)
        for c in d.contact[:d.ncon]:
            other = c.geom2 if c.geom1 == table else c.geom1 if c.geom2 == table else None
            touched |= other is not None and m.body(m.geom_bodyid[other]).name.startswith(
                tuple(f"{f}_pad" for f in ("thumb", "finger_b", "finger_c")))
    assert touched == touches_table


def test_step_rejects_bad_actions_and_steps_outside_an_episode():
    env = TactileGraspEnv(object="sphere")
    with pytest.raises(RuntimeError, match="before reset"):
        env.step(np.zeros(10))
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(3,\).*\(10,\)"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full(10, np.nan))
    with pytest.raises(ValueError, match="action="):
        env.step("left")
    for _ in range(env.max_episode_steps):
        env.step(np.zeros(10))
    with pytest.raises(RuntimeError, match="after the episode ended"):
        env.step(np.zeros(10))


@pytest.mark.parametrize("error", [[np.nan, 0, 0, 0], [0.01, 0, 0], "big"])
def test_a_bad_pose_error_option_is_named(error):
    with pytest.raises(ValueError, match="pose_error"):
        TactileGraspEnv(object="sphere").reset(seed=0, options={"pose_error": error})


def test_forced_pose_errors_take_effect_and_the_oracle_grasps_through_them():
    """``evaluation.evaluate_errors`` forces each ``pose_error_grid`` error at reset: trusting the estimate grasps
    the sphere at no error and misses it 30 mm off across the pads, the oracle lifts it from both, and the probe
    feels less of a sphere it closes beside."""
    from tactile_tutorial.learn.evaluation import evaluate_errors, pose_error_grid

    grid = pose_error_grid([0.0, 0.030], 1, spread=0.0)
    assert grid.shape == (2, 2, 1, 4) and np.array_equal(grid[1, :, 0, 0], [0.030, -0.030])
    env = TactileGraspEnv(object=["sphere"])
    trusting = evaluate_errors(planned_pose_policy, env, "sphere", grid)
    oracle, probe = evaluate_errors(oracle_policy, env, "sphere", grid, probe_force=True)
    assert trusting.shape == oracle.shape == probe.shape == (2, 2, 1)
    assert trusting[0].all() and not trusting[1].any()
    assert oracle.all()
    assert probe[1].max() < probe[0].min()


def test_the_oracle_recenter_swap_replaces_only_the_recenter_hand_actions():
    from tactile_tutorial.grasp.baselines import oracle_policy, with_oracle_recenter
    from tactile_tutorial.grasp.rollout import idle_policy, rollout

    env = TactileGraspEnv(object="sphere")
    swapped = rollout(env, with_oracle_recenter(idle_policy), 5, {"object": "sphere"}, record=["actions"])
    oracle = rollout(env, oracle_policy, 5, {"object": "sphere"}, record=["actions"])
    # the oracle acts only in the recenter phase: with the idle policy elsewhere, the swap is the oracle
    assert np.array_equal(swapped["actions"], oracle["actions"]) and np.abs(oracle["actions"]).sum() > 0
    with pytest.raises(TypeError, match="with_oracle_recenter: policy=3 is invalid"):
        with_oracle_recenter(3)
