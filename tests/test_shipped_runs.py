"""The shipped runs still give their model cards' outcomes, episode for episode, on the current code: a
sample per run and object (up to two of the failures the card lists, and a success)."""
import json
from pathlib import Path

import pytest

from tactile_tutorial.learn import runs
from tactile_tutorial.learn.evaluation import evaluate, load_policy
from tactile_tutorial.grasp.env import TactileGraspEnv

SHIPPED = Path(__file__).parents[1] / "assets" / "checkpoints"
RUNS = sorted(p.name for p in SHIPPED.glob("*_seed*") if p.is_dir())


def sample(outcomes):
    failures = [s for s, ok in enumerate(outcomes) if not ok][:2]
    successes = [s for s, ok in enumerate(outcomes) if ok][:1]
    return failures + successes


@pytest.mark.parametrize("name", RUNS)
def test_a_shipped_run_reproduces_its_model_card(name):
    run = SHIPPED / name
    card = json.loads((run / runs.MODEL_CARD).read_text())
    assert run / card["checkpoint"] == runs.checkpoint_dir(run, "best")
    config = card["config"]
    env = TactileGraspEnv(object="all", touch=config["touch"], **config["env_kwargs"])
    policy = load_policy(run / card["checkpoint"], env, expected_digest=card["sha256"])  # verified before read
    for obj, outcomes in card["evaluation"]["outcomes"].items():
        for seed in sample(outcomes):
            got = evaluate(policy, env, [obj], n_trials=1, seed=seed)[obj][0]
            assert got == bool(outcomes[seed]), f"{name}, {obj}, seed {seed}: {got}, card says {outcomes[seed]}"


def test_every_run_is_sampled_and_ships_no_pickles():
    assert len(RUNS) == 6
    assert not [p for p in SHIPPED.rglob("*") if p.suffix in (".zip", ".pkl")], "shipped files that unpickle"


@pytest.mark.parametrize("name", ["touch_seed0", "no_touch_seed0"])
def test_a_learned_policys_call_is_sb3s_deterministic_predict_bit_for_bit(name):
    """``LearnedPolicy.__call__`` skips SB3's ``predict`` wrapping for speed; on the observations of real episodes
    (the no-touch arm's normalised first) it gives exactly ``predict(obs, deterministic=True)``'s actions."""
    import numpy as np

    from tactile_tutorial.grasp.rollout import rollout

    run = SHIPPED / name
    config = json.loads((run / runs.MODEL_CARD).read_text())["config"]
    env = TactileGraspEnv(object="all", touch=config["touch"], **config["env_kwargs"])
    policy = load_policy(run, env)
    observations = np.concatenate([rollout(env, policy, seed, record=["observations"])["observations"]
                                   for seed in range(4)])
    assert len(observations) > 100
    for obs in observations:
        expected = policy.predict(obs, deterministic=True)[0]
        assert np.array_equal(policy(obs, env), expected) and policy(obs, env).dtype == expected.dtype
    batch = policy.predict(observations[:7], deterministic=True)[0]
    assert batch.shape == (7, *env.action_space.shape) and np.array_equal(policy(observations[:7]), batch)
