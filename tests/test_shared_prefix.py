"""Evaluating several policies at once (``evaluation.evaluate_many``): each episode's idle prefix (the probe and the
release, where the env ignores every action) is played once and continued by every policy from its state, and
every outcome, return and final observation is the one a rollout from the reset gives."""
from pathlib import Path

import numpy as np
import pytest

from tactile_tutorial.learn import records
from tactile_tutorial.learn import runs
from tactile_tutorial.grasp.baselines import oracle_policy, planned_pose_policy
from tactile_tutorial.learn.evaluation import evaluate, evaluate_many, load_policy
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.rollout import idle_policy, rollout
from tactile_tutorial.grasp.schedule import PhaseSchedule

SHIPPED = Path(__file__).parents[1] / "assets" / "checkpoints"


def test_the_idle_prefix_is_the_probe_and_the_release():
    s = PhaseSchedule()
    assert s.idle_steps == s.start("recenter") == s.probe + s.release == 13
    assert PhaseSchedule(hand_phases=("probe", "grasp")).idle_steps == 0          # a policy that acts from the start
    assert PhaseSchedule(hand_phases=("grasp",), finger_phases=("lift",)).idle_steps == s.start("grasp")
    assert PhaseSchedule(probe=0, release=0).idle_steps == 0


def test_no_action_changes_the_idle_prefix():
    """The premise: wild actions in the probe and the release leave the episode's state exactly as zeros do."""
    env = TactileGraspEnv(object="sphere")
    rng = np.random.default_rng(3)
    wild = lambda obs, env: rng.uniform(-1, 1, env.action_space.shape)   # noqa: E731
    a = rollout(env, wild, 11, stop_at=env.schedule.idle_steps, keep_state=True)
    b = rollout(env, idle_policy, 11, stop_at=env.schedule.idle_steps, keep_state=True)
    assert a["state"] == b["state"] and a["return"] == b["return"]
    assert np.array_equal(a["observation"], b["observation"])
    # one step past it the actions act: the states part
    c = rollout(env, wild, 11, stop_at=env.schedule.idle_steps + 1, keep_state=True)
    d = rollout(env, idle_policy, 11, stop_at=env.schedule.idle_steps + 1, keep_state=True)
    assert c["state"]["physics"] != d["state"]["physics"]


def test_a_continued_episode_is_the_episode_from_the_reset():
    config = runs.read_state(SHIPPED / "touch_seed0")["config"]
    env = records.run_env(config, touch=True)
    policy = load_policy(SHIPPED / "touch_seed0", env)
    for s, name in [(0, "sphere"), (5, "column"), (9, "ellipsoid")]:
        whole = rollout(env, policy, s, {"object": name})
        start = rollout(env, idle_policy, s, {"object": name}, stop_at=env.schedule.idle_steps, keep_state=True)
        rollout(env, oracle_policy, 100 + s, {"object": "cuboid"})      # the env is used in between
        rest = rollout(env, policy, start=start)
        assert rest["return"] == whole["return"] and rest["steps"] == whole["steps"] == env.schedule.total
        assert np.array_equal(rest["observation"], whole["observation"])
        assert rest["info"]["is_success"] == whole["info"]["is_success"]


def test_evaluate_many_gives_every_policy_its_own_outcomes():
    config = runs.read_state(SHIPPED / "touch_seed1")["config"]
    env = records.run_env(config, touch=True)
    policies = {"ppo": load_policy(SHIPPED / "touch_seed1", env), "floor": planned_pose_policy,
                "oracle": oracle_policy}
    together = evaluate_many(policies, env, ["sphere", "column"], n_trials=4, seed=20)
    alone = {label: evaluate(p, env, ["sphere", "column"], n_trials=4, seed=20) for label, p in policies.items()}
    assert together == alone
    assert together["floor"] != together["oracle"]     # the policies did differ after the prefix
    with pytest.raises(ValueError, match="policies=\\[\\] is invalid"):
        evaluate_many([], env, ["sphere"])
