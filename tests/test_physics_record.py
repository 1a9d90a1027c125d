"""Every run records the physics step it trained at, so that a change of the default step can never make an old
run look like a run of the new physics (issue 12): its config's ``"physics"``; a record without one is 2 ms x 20."""
import json

import pytest

from tactile_tutorial.grasp import env as grasp_env
from tactile_tutorial.lab import sweeps
from tactile_tutorial.learn.evaluation import PhysicsMismatch, load_policy
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.learn.records import LEGACY_STEP, physics_step, run_env_kwargs
from tactile_tutorial.grasp.hand import HandConfig
from tactile_tutorial.lab.results import train_command
from tactile_tutorial.learn.training import TrainConfig, train
from tactile_tutorial.learn.records import same_run_config

TINY = dict(total_steps=256, n_envs=2, n_steps=128, batch_size=128, n_epochs=1, checkpoint_every=256,
            n_validation=1, objects=("column",))


def legacy(config: TrainConfig) -> dict:
    """A record as runs wrote it before they recorded their physics step."""
    record = config.to_json()
    del record["physics"]
    return record


def test_a_config_records_the_step_its_env_arguments_resolve_to():
    default = HandConfig().timestep
    assert TrainConfig().to_json()["physics"] == {"timestep": default,
                                                  "frame_skip": round(grasp_env.CONTROL_PERIOD / default)}
    assert TrainConfig(env_kwargs={"hand": {"timestep": 0.005}}).to_json()["physics"] == {"timestep": 0.005,
                                                                                          "frame_skip": 8}
    assert physics_step({"hand": {"timestep": 0.004}, "frame_skip": 3}) == {"timestep": 0.004, "frame_skip": 3}
    config = TrainConfig(touch=False, seed=7, net_arch=(64, 64), env_kwargs={"hand": {"timestep": 0.004}})
    assert TrainConfig.from_json(json.loads(json.dumps(config.to_json()))) == config


def test_a_record_without_a_physics_step_is_2_ms_and_meets_its_own_physics():
    old = legacy(TrainConfig(env_kwargs={"noise_scale": 2.0}))
    assert LEGACY_STEP == {"timestep": 0.002, "frame_skip": 20}
    env_kwargs = run_env_kwargs(old)
    assert env_kwargs == {"noise_scale": 2.0, "hand": {"timestep": 0.002}, "frame_skip": 20}
    env = TactileGraspEnv(object="column", **env_kwargs)
    assert (env.hand_config.timestep, env.frame_skip) == (0.002, 20)
    assert physics_step(run_env_kwargs(TrainConfig(env_kwargs={"hand": {"timestep": 0.005}}).to_json())) == {
        "timestep": 0.005, "frame_skip": 8}


def test_runs_of_another_step_are_never_the_same_run():
    at = {ts: TrainConfig(env_kwargs={"hand": {"timestep": ts}}).to_json() for ts in (0.002, 0.004)}
    old = legacy(TrainConfig())
    assert same_run_config(old, at[0.002]) and not same_run_config(old, at[0.004])
    assert same_run_config(at[0.004], at[0.004]) and not same_run_config(at[0.002], at[0.004])
    # an explicit frame_skip is a different control step, so a different run
    assert not same_run_config(at[0.002], TrainConfig(env_kwargs={"hand": {"timestep": 0.002},
                                                                  "frame_skip": 10}).to_json())
    # the sweeps' test (env arguments at their defaults count as absent) sees the same
    assert sweeps.same_config(old, at[0.002]) and not sweeps.same_config(old, at[0.004])
    assert sweeps.same_config(old, {**at[0.002], "env_kwargs": {"hand": {"timestep": 0.002}, "noise_scale": 1.0}})


def test_a_card_command_pins_a_step_that_is_not_the_default_any_more():
    record = {**TrainConfig().to_json(), "physics": {"timestep": 0.005, "frame_skip": 8}}
    if physics_step({}) != record["physics"]:
        assert '--env-kwargs \'{"hand": {"timestep": 0.005}, "frame_skip": 8}\'' in train_command(record, "runs/x")
    current = TrainConfig().to_json()
    assert "--env-kwargs" not in train_command(current, "runs/x") and "physics" not in train_command(current, "x")


def test_resuming_or_loading_at_another_step_is_refused(tmp_path):
    run = tmp_path / "run"
    train(TrainConfig(touch=True, seed=0, env_kwargs={"hand": {"timestep": 0.004}}, **TINY), run, progress_bar=False)
    with pytest.raises(ValueError, match=r"another config \(.*physics: saved \{'timestep': 0.004, 'frame_skip': 10\}, "
                                         r"asked \{'timestep': 0.002, 'frame_skip': 20\}"):
        train(TrainConfig(touch=True, seed=0, env_kwargs={"hand": {"timestep": 0.002}},
                          **{**TINY, "total_steps": 512}), run, progress_bar=False)
    other = TactileGraspEnv(object="column", hand={"timestep": 0.002})
    with pytest.raises(PhysicsMismatch, match=r"trained at a 4 ms step x 10 substeps, but the env steps 2 ms x 20; "
                                              r"build the env with hand=\{'timestep': 0.004\}, frame_skip=10"):
        load_policy(run, other)
    load_policy(run, other, other_physics=True)      # on purpose: allowed
    state = json.loads((run / "state.json").read_text())
    assert state["config"]["physics"] == {"timestep": 0.004, "frame_skip": 10}
    policy = load_policy(run, TactileGraspEnv(object="column", **run_env_kwargs(state["config"])))
    assert callable(policy)


def test_a_run_recorded_without_a_step_resumes_only_at_2_ms(tmp_path):
    run = tmp_path / "run"
    train(TrainConfig(touch=False, seed=0, env_kwargs={"hand": {"timestep": 0.002}}, **TINY), run, progress_bar=False)
    state = json.loads((run / "state.json").read_text())
    state["config"] = {k: v for k, v in state["config"].items() if k != "physics"}
    state["config"]["env_kwargs"] = {}                    # as a run of the old default wrote it
    (run / "state.json").write_text(json.dumps(state))
    with pytest.raises(ValueError, match=r"physics: saved \{'timestep': 0.002, 'frame_skip': 20\}, asked "
                                         r"\{'timestep': 0.004, 'frame_skip': 10\}"):
        train(TrainConfig(touch=False, seed=0, env_kwargs={"hand": {"timestep": 0.004}},
                          **{**TINY, "total_steps": 512}), run, progress_bar=False)
    train(TrainConfig(touch=False, seed=0, env_kwargs={"hand": {"timestep": 0.002}}, **{**TINY, "total_steps": 512}),
          run, progress_bar=False)                        # the same physics: it resumes
    assert json.loads((run / "state.json").read_text())["steps"] == 512


def test_one_table_holds_runs_of_one_step():
    from tactile_tutorial.lab.results import runs_step

    at = {ts: TrainConfig(env_kwargs={"hand": {"timestep": ts}}).to_json() for ts in (0.002, 0.004)}
    assert runs_step([{"config": at[0.004]}, at[0.004]]) == {"timestep": 0.004, "frame_skip": 10}
    assert runs_step([legacy(TrainConfig()), at[0.002]]) == LEGACY_STEP      # an old record is 2 ms
    with pytest.raises(ValueError, match="runs of 2 physics steps .* cannot share one table"):
        runs_step([at[0.002], at[0.004]])
