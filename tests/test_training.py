import csv
import json

import numpy as np
import pytest

from tactile_tutorial.learn.evaluation import ObservationMismatch, load_policy
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.learn.learning_curves import converged_at
from tactile_tutorial.learn.statistics import compare_arms, wilson_interval
from tactile_tutorial.learn.training import TrainConfig, train

TINY = dict(total_steps=512, n_envs=2, n_steps=128, batch_size=128, n_epochs=1, checkpoint_every=256,
            n_validation=1, objects=("column",))


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    train(TrainConfig(touch=True, seed=0, **TINY), out, progress_bar=False)
    return out


def test_a_run_leaves_checkpoints_logs_and_no_temporary_files(run):
    from tactile_tutorial.learn import checkpoints, runs

    names = {p.name for p in run.iterdir()}
    assert {"checkpoints", "state.json", "episodes.csv", "progress.csv", "validation.csv"} <= names
    assert not [p for p in run.rglob("*") if ".tmp" in p.name or p.suffix in (".zip", ".pkl")]
    state = json.loads((run / "state.json").read_text())
    assert state["steps"] == 512 and state["versions"]["torch"].startswith("2.13.0")
    kept = sorted(p.name for p in (run / "checkpoints").iterdir())
    assert kept == sorted({state["checkpoint"].split("/")[1], state["best"].split("/")[1]})
    manifest = checkpoints.verify(runs.checkpoint_dir(run, "checkpoint"))
    assert set(manifest["files"]) == {"policy.pth", "optimizer.pth", "normalization.npz", "resume.npz",
                                      "resume.json", "rng.pth"} and manifest["step"] == 512
    with open(run / "episodes.csv") as f:
        rows = list(csv.DictReader(f))
    assert rows and {"return", "is_success", "contact", "hand_displacement", "lift", "success"} <= set(rows[0])
    for row in rows:
        terms = sum(float(row[k]) for k in row if k not in ("step", "object", "return", "is_success", "physics_error"))
        assert float(row["return"]) == pytest.approx(terms)


def test_resume_continues_from_the_checkpoint_without_duplicating_log_rows(run):
    before = json.loads((run / "state.json").read_text())["steps"]
    train(TrainConfig(touch=True, seed=0, **{**TINY, "total_steps": 768}), run, progress_bar=False)
    state = json.loads((run / "state.json").read_text())
    assert before == 512 and state["steps"] == 768
    with open(run / "validation.csv") as f:
        steps = [int(r["step"]) for r in csv.DictReader(f)]
    assert steps == sorted(set(steps)) == [256, 512, 768]


def test_resume_refuses_a_different_config(run):
    with pytest.raises(ValueError, match="another config"):
        train(TrainConfig(touch=False, seed=0, **TINY), run, progress_bar=False)


def test_loading_a_checkpoint_into_the_other_arm_says_which_shapes(run):
    with pytest.raises(ObservationMismatch, match=r"\(126,\) \(touch arm\).*\(27,\)"):
        load_policy(run, TactileGraspEnv(object="column", touch=False))
    assert load_policy(run, TactileGraspEnv(object="column", touch=True)) is not None


def test_a_no_touch_checkpoint_is_named_as_such(tmp_path):
    run = tmp_path / "no_touch"
    train(TrainConfig(touch=False, seed=0, **TINY), run, progress_bar=False)
    with pytest.raises(ObservationMismatch, match=r"\(27,\) \(no-touch arm\).*\(126,\).*touch=False"):
        load_policy(run, TactileGraspEnv(object="column", touch=True))


def test_bad_config_is_rejected():
    with pytest.raises(ValueError, match="n_envs=0"):
        TrainConfig(n_envs=0)
    with pytest.raises(ValueError, match="train_noise_scale=0.0.*> 0"):
        TrainConfig(train_noise_scale=0.0)


def test_convergence_criterion():
    steps = np.arange(0, 200_000, 100)
    returns = np.where(steps < 80_000, steps / 1000.0, 80.0) + np.random.default_rng(0).normal(0, 0.5, len(steps))
    at = converged_at(steps, returns, window=5_000, smooth=50)
    assert at is not None and 78_000 <= at <= 90_000
    # still rising by more than 5 % of itself per 20k-step window: never converged
    assert converged_at(steps, steps / 1000.0 + 1, window=20_000, smooth=50) is None
    # the criterion is relative: the same ramp passes once a window's rise is under 5 % of the return
    assert converged_at(steps, steps / 1000.0 + 1, window=5_000, smooth=50) == pytest.approx(100_000, abs=2_000)
    with pytest.raises(ValueError, match="window=500"):
        converged_at(steps, returns, window=500)


def test_statistics():
    low, high = wilson_interval(95, 100)
    assert 0.88 < low < 0.89 and 0.97 < high < 0.98
    assert wilson_interval(100, 100)[1] == 1.0 and wilson_interval(0, 100)[0] == 0.0
    assert compare_arms(95, 100, 80, 100)["p_fisher"] < 0.01
    assert compare_arms(80, 100, 80, 100)["p_fisher"] > 0.5


def test_training_envs_draw_wider_errors_than_validation_and_evaluation():
    from tactile_tutorial.learn.training import make_env

    wide = make_env(TrainConfig(train_noise_scale=1.5))().unwrapped
    default = TactileGraspEnv().pose_noise
    assert np.allclose(wide.pose_noise.position_sigma, 1.5 * default.position_sigma)
    assert np.isclose(wide.pose_noise.scaled_yaw_sigma, 0.15)
    same = make_env(TrainConfig(train_noise_scale=1.0))().unwrapped
    assert np.allclose(same.pose_noise.position_sigma, default.position_sigma)
    # an env argument's own scale multiplies in, and goes through the noise model's validation
    both = make_env(TrainConfig(train_noise_scale=1.5, env_kwargs={"noise_scale": 2.0}))().unwrapped
    assert both.pose_noise.scale == 3.0
    with pytest.raises(ValueError, match="noise_scale=-1.5"):
        make_env(TrainConfig(train_noise_scale=1.5, env_kwargs={"noise_scale": -1.0}))()


def test_validation_gives_every_object_its_own_pose_errors(monkeypatch):
    """A seed fixes the pose error whatever the object: staggered seeds make 4 x n validation episodes hold
    4 x n different errors, so one lucky set of easy draws cannot make every object look easy at once."""
    from tactile_tutorial.learn.evaluation import success_rates
    from tactile_tutorial.seeds import VALIDATION as VALIDATION_SEED, VALIDATION_STAGGER
    from tactile_tutorial.learn.training import validate

    def zero_policy(obs, env):
        return np.zeros(10, np.float32)

    config = TrainConfig(touch=False, objects=("sphere", "column"), n_validation=3)
    seen = []
    original = TactileGraspEnv.reset

    def recording_reset(self, *, seed=None, options=None):
        obs, info = original(self, seed=seed, options=options)
        seen.append((self.object_name, tuple(self.true_pose_error())))
        return obs, info

    monkeypatch.setattr(TactileGraspEnv, "reset", recording_reset)
    validate(zero_policy, config)
    staggered = {error for _, error in seen}
    assert seen[0][1] == tuple(TactileGraspEnv(object="sphere").reset(seed=VALIDATION_SEED)[1]["pose_error"])
    assert VALIDATION_STAGGER >= 25
    seen.clear()
    success_rates(zero_policy, TactileGraspEnv(object=["sphere", "column"], touch=False), config.objects, 3, 100)
    shared = {error for _, error in seen}
    assert len(staggered) == 6 and len(shared) == 3


def test_a_run_on_normalised_observations_loads_as_a_policy_on_raw_ones(tmp_path):
    from tactile_tutorial.learn.evaluation import LearnedPolicy

    train(TrainConfig(touch=False, seed=0, normalize_observation=True, **TINY), tmp_path, progress_bar=False)
    env = TactileGraspEnv(object="column", touch=False)
    policy = load_policy(tmp_path, env)
    assert isinstance(policy, LearnedPolicy) and policy.normalization.norm_obs
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs)
    expected, _ = policy.model.predict(policy.normalization.normalize_obs(obs), deterministic=True)
    assert np.array_equal(action, expected) and np.array_equal(policy(obs, env), expected)
    assert not np.array_equal(policy.model.predict(obs, deterministic=True)[0], expected), "it normalises"


def test_loading_checks_every_file_and_never_unpickles(run, tmp_path):
    """A checkpoint is verified before it is read; a changed byte, a missing file, a wrong digest and an SB3
    zip are each a clear error naming the file; a crafted torch file that would run code is refused."""
    import pickle
    import shutil

    from tactile_tutorial.learn import checkpoints, runs

    env = TactileGraspEnv(object="column", touch=True)
    good = runs.checkpoint_dir(run, "best")
    digest = checkpoints.digest(good)
    load_policy(good, env, expected_digest=digest)
    with pytest.raises(checkpoints.CheckpointError, match="model card says"):
        load_policy(good, env, expected_digest="0" * 64)
    copy = tmp_path / "copy"
    shutil.copytree(good, copy)
    with open(copy / "normalization.npz", "ab") as f:
        f.write(b"x")
    with pytest.raises(checkpoints.CheckpointError, match="normalization.npz has changed"):
        load_policy(copy, env)
    shutil.rmtree(copy)
    shutil.copytree(good, copy)
    (copy / "policy.pth").unlink()
    with pytest.raises(checkpoints.CheckpointError, match="policy.pth is listed.*but missing"):
        load_policy(copy, env)

    class Payload:  # what an attacker puts in a checkpoint: unpickling it runs a command
        def __reduce__(self):
            return (print, ("PWNED",))

    shutil.rmtree(copy)
    shutil.copytree(good, copy)
    (copy / "policy.pth").write_bytes(pickle.dumps({"weights": Payload()}))
    manifest = json.loads((copy / "manifest.json").read_text())
    manifest["files"]["policy.pth"] = checkpoints._sha256(copy / "policy.pth")  # a consistent forgery
    (copy / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(checkpoints.CheckpointError, match="not a weights-only torch file"):
        load_policy(copy, env)
    (tmp_path / "old.zip").write_bytes(b"PK")
    with pytest.raises(checkpoints.CheckpointError, match="SB3 .zip.*convert"):
        load_policy(tmp_path / "old.zip", env)
    with pytest.raises(checkpoints.CheckpointError, match="does not exist"):
        load_policy(tmp_path / "nothing", env)


def test_converting_an_older_run_refuses_a_statistics_file_that_would_run_code(tmp_path):
    import pickle

    from tactile_tutorial.learn import checkpoints

    class Payload:
        def __reduce__(self):
            import os
            return (os.system, ("echo PWNED",))

    (tmp_path / "best_vecnormalize.pkl").write_bytes(pickle.dumps(Payload()))
    import zipfile

    import torch

    with zipfile.ZipFile(tmp_path / "best.zip", "w") as archive:
        with archive.open("policy.pth", "w") as f:
            torch.save({"w": torch.zeros(1)}, f)
    with pytest.raises(checkpoints.CheckpointError, match="names posix.system.*refused"):
        checkpoints.convert_sb3(tmp_path / "best.zip", tmp_path / "best_vecnormalize.pkl", tmp_path / "out", {})
    assert not (tmp_path / "out").exists()


def sb3_zip(path, policy_bytes: bytes | None = None):
    """An SB3-style zip holding ``policy.pth`` (a small state dict, or the raw bytes given)."""
    import io
    import zipfile

    import torch

    if policy_bytes is None:
        buffer = io.BytesIO()
        torch.save({"w": torch.zeros(1)}, buffer)
        policy_bytes = buffer.getvalue()
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("policy.pth", policy_bytes)
    return path


@pytest.mark.parametrize("contents, message", [
    ("dict", "holds a dict, not VecNormalize statistics"),
    ("running_mean_std", "holds a RunningMeanStd, not VecNormalize statistics"),
])
def test_converting_refuses_statistics_of_another_kind_by_name(tmp_path, contents, message):
    import pickle

    from stable_baselines3.common.running_mean_std import RunningMeanStd

    from tactile_tutorial.learn import checkpoints

    stats = {"obs_rms": 1} if contents == "dict" else RunningMeanStd(shape=(3,))
    (tmp_path / "stats.pkl").write_bytes(pickle.dumps(stats))
    with pytest.raises(checkpoints.CheckpointError, match=message):
        checkpoints.convert_sb3(sb3_zip(tmp_path / "best.zip"), tmp_path / "stats.pkl", tmp_path / "out", {})
    assert not (tmp_path / "out").exists()


def test_converting_refuses_a_payload_or_a_zip_bomb_in_policy_pth_unread(tmp_path):
    import pickle

    from tactile_tutorial.learn import checkpoints

    class Payload:
        def __reduce__(self):
            import os
            return (os.system, ("echo PWNED",))

    with pytest.raises(checkpoints.CheckpointError, match="not an SB3 checkpoint zip with a weights-only policy.pth"):
        checkpoints.convert_sb3(sb3_zip(tmp_path / "payload.zip", pickle.dumps(Payload())), None, tmp_path / "out", {})
    bomb = sb3_zip(tmp_path / "bomb.zip", bytes(checkpoints.MAX_WEIGHTS + 1))    # 256 MB of zeros, ~250 KB zipped
    assert bomb.stat().st_size < 2 << 20
    with pytest.raises(checkpoints.CheckpointError, match="policy.pth unpacks to .* bytes; allowed: at most"):
        checkpoints.convert_sb3(bomb, None, tmp_path / "out", {})
    assert not (tmp_path / "out").exists()


def test_converting_a_legacy_state_without_its_best_step_is_refused_by_name(tmp_path):
    from tactile_tutorial.learn.training import convert_run

    (tmp_path / "state.json").write_text(json.dumps({"config": TrainConfig().to_json(), "versions": {}}))
    sb3_zip(tmp_path / "best.zip")
    with pytest.raises(ValueError, match=r"state.json lacks \['best_step'\]"):
        convert_run(tmp_path)
    assert (tmp_path / "best.zip").exists()
