"""PPO learns only from actions the env applies (``TrainConfig.fold_idle_prefix``, ``mask_ignored_actions``): the
training envs play the idle prefix inside ``reset``; an action's log-probability counts only the entries the env
applies in its phase; runs recorded before these fields existed read as they trained (``LEGACY_FIELDS``)."""
import numpy as np
import pytest

torch = pytest.importorskip("torch")

from tactile_tutorial.learn import records, training  # noqa: E402
from tactile_tutorial.learn.evaluation import load_policy  # noqa: E402
from tactile_tutorial.grasp.env import TactileGraspEnv  # noqa: E402
from tactile_tutorial.lab.results import train_command  # noqa: E402
from tactile_tutorial.grasp.rollout import idle_policy, rollout  # noqa: E402
from tactile_tutorial.grasp.schedule import PHASES  # noqa: E402
from tactile_tutorial.learn.records import same_run_config  # noqa: E402
from tactile_tutorial.learn.training import (IdlePrefixInReset, TrainConfig, applied_actions,  # noqa: E402
                                             applied_actions_policy)

TINY = dict(total_steps=512, n_envs=2, n_steps=128, batch_size=128, n_epochs=1, checkpoint_every=512,
            n_validation=1, objects=("column",))


def test_the_folded_reset_is_the_whole_episode_at_its_first_acting_step():
    folded, whole = IdlePrefixInReset(TactileGraspEnv(object="sphere")), TactileGraspEnv(object="sphere")
    obs, _ = folded.reset(seed=4)
    ref = rollout(whole, idle_policy, 4, stop_at=whole.schedule.idle_steps, keep_state=True)
    assert folded.unwrapped.phase == "recenter" and folded.unwrapped.elapsed_steps == 13
    assert np.array_equal(obs, ref["observation"]) and folded.unwrapped.get_state() == ref["state"]
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, _ = folded.step(np.zeros(folded.action_space.shape))
        steps, done = steps + 1, terminated or truncated
    assert steps == 23


def _policy(env):
    space = env.observation_space
    return applied_actions_policy()(space, env.action_space, lambda _: 1e-3, net_arch=[16, 16], log_std_init=-1.0,
                                    **applied_actions(env))


def test_the_log_probability_counts_the_applied_entries_only():
    env = TactileGraspEnv(object="sphere")
    policy = _policy(env)
    obs, phases = [env.reset(seed=2)[0]], [env.phase]
    while len(obs) < env.schedule.total:
        obs.append(env.step(np.zeros(env.action_space.shape))[0])
        phases.append(env.phase)
    obs = torch.as_tensor(np.array(obs))
    with torch.no_grad():
        actions, _, log_prob = policy(obs)
        _, again, _ = policy.evaluate_actions(obs, actions)
    assert torch.allclose(log_prob, again)
    per_entry = policy.get_distribution(obs).distribution.log_prob(actions).detach()
    for k, phase in enumerate(phases):
        applied = [i for i in range(actions.shape[1]) if env.schedule.acts("hand" if i < 4 else "fingers", phase)]
        assert float(log_prob[k]) == pytest.approx(float(per_entry[k, applied].sum()) if applied else 0.0, abs=1e-5)
    assert (log_prob[:13] == 0).all() and (log_prob[13:] != 0).all()
    # a normalised observation shows the same phase (the hot entry is the only positive one)
    mean, std = obs.mean(dim=0), obs.std(dim=0) + 1e-4
    assert torch.equal(policy._mask((obs - mean) / std), policy._mask(obs))
    where = applied_actions(env)
    assert where["phase"] == (env.observation_spec.positions["phase"].start,
                              env.observation_spec.positions["phase"].start + len(PHASES))


def test_a_folded_masked_run_trains_and_loads_as_a_plain_policy(tmp_path):
    config = TrainConfig(**TINY)
    assert config.fold_idle_prefix and config.mask_ignored_actions
    model = training.train(config, tmp_path / "run", progress_bar=False)
    assert type(model.policy).__name__ == "AppliedActionsPolicy"
    episodes = (tmp_path / "run" / "episodes.csv").read_text().splitlines()
    assert len(episodes) > 1
    policy = load_policy(tmp_path / "run", TactileGraspEnv(object="column"))
    assert type(policy.model).__name__ == "ActorCriticPolicy"
    assert rollout(TactileGraspEnv(object="column"), policy, 0)["steps"] == 36   # evaluation: whole episodes


def test_a_record_without_the_fields_trained_without_them():
    record = TrainConfig(fold_idle_prefix=False, mask_ignored_actions=False).to_json()
    old = {k: v for k, v in record.items() if k not in records.LEGACY_FIELDS}
    assert TrainConfig.from_json(old) == TrainConfig.from_json(record)
    assert not TrainConfig.from_json(old).fold_idle_prefix
    assert same_run_config(old, record) and not same_run_config(old, TrainConfig().to_json())
    command = train_command({**old, "seed": 0}, "runs/x")
    assert '"fold_idle_prefix": false' in command and '"mask_ignored_actions": false' in command
    assert "fold_idle_prefix" not in train_command(TrainConfig().to_json(), "runs/x")
    with pytest.raises(ValueError, match="TrainConfig.fold_idle_prefix=1 is invalid"):
        TrainConfig(fold_idle_prefix=1)
