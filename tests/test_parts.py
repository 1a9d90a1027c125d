"""The grasp task's parts, each on its own: schedule, pose noise, reward, observation, sensors, physics,
rollout and recorders, the run folder, statistics and learning curves."""
import json
from pathlib import Path

import numpy as np
import pytest

from tactile_tutorial.grasp import observation
from tactile_tutorial.learn import runs
from tactile_tutorial.grasp.baselines import oracle_policy, planned_pose_policy
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.hand import HandConfig
from tactile_tutorial.grasp.noise import PoseNoise
from tactile_tutorial.grasp.objects import SHAPES
from tactile_tutorial.grasp.physics import GraspPhysics
from tactile_tutorial.grasp.reward import PAPER_CAPS, TERMS, RewardConfig, fingertips_in_contact
from tactile_tutorial.grasp.rollout import as_policy, rollout
from tactile_tutorial.grasp.schedule import PHASES, PhaseSchedule
from tactile_tutorial.touch.sensors import TactileFeatures, TaxelPad, sensor_from_dict


@pytest.fixture(scope="module")
def env():
    return TactileGraspEnv(object=["column", "capsule"])


# ------------------------------------------------------------------------------------------ schedule
def test_the_schedule_names_its_phases_and_their_steps():
    s = PhaseSchedule()
    assert [s.phase_at(t) for t in range(s.total)] == s.phase_of_steps()
    assert s.total == 36 and s.start("probe") == 0 and s.end("probe") == s.start("release") == 11
    assert s.start("lift") == 26 and s.end("lift") == 36 and list(s.steps("recenter")) == [13, 14, 15, 16, 17]
    assert s.phase_at(99) == "lift" and s.progress(s.start("grasp") + 4) == 0.5
    assert s.acts("hand", "recenter") and not s.acts("hand", "lift") and s.acts("fingers", "lift")
    applied = s.applied(["probe", "grasp", "lift"], np.ones((3, 10)))
    assert applied[0].sum() == 0 and applied[1].sum() == 10 and applied[2, :4].sum() == 0 and applied[2, 4:].all()


@pytest.mark.parametrize("kwargs, message", [
    (dict(probe=-1), "probe_steps=-1"), (dict(grasp=0), "grasp_steps=0"), (dict(probe=2.5), "probe_steps=2.5"),
    (dict(hand_phases="recenter"), "hand_phases='recenter'"), (dict(finger_phases=("squeeze",)), "finger_phases"),
])
def test_a_bad_schedule_is_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PhaseSchedule(**kwargs)
    with pytest.raises(ValueError, match="phase='grip'.*probe"):
        PhaseSchedule().start("grip")


# ------------------------------------------------------------------------------------------ pose noise
def test_pose_noise_scales_every_sigma_and_draws_what_it_says():
    noise = PoseNoise(scale=2.0)
    errors = np.array([noise.sample(np.random.default_rng(s), has_yaw=True) for s in range(4000)])
    assert np.allclose(errors.std(axis=0), [0.02, 0.006, 0.006, 0.2], rtol=0.06)
    assert (np.array([noise.sample(np.random.default_rng(s), has_yaw=False) for s in range(5)])[:, 3] == 0).all()
    still = PoseNoise(jitter=0.0).observe(np.ones(4), np.random.default_rng(0))
    assert np.array_equal(still, np.ones(4))


@pytest.mark.parametrize("kwargs, message", [
    (dict(sigma=(0.01, -1, 0)), "pose_noise"), (dict(sigma=(0.01, 0.0)), "pose_noise"),
    (dict(yaw_sigma=np.nan), "yaw_noise=nan"), (dict(scale=-1), "noise_scale=-1"), (dict(jitter="x"), "estimate_jitter"),
])
def test_bad_pose_noise_is_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PoseNoise(**kwargs)


# ------------------------------------------------------------------------------------------ reward
def test_terms_are_raw_times_scale_after_the_cap():
    config = RewardConfig()
    raw = dict(contact=3, hand_displacement=0.01, finger_deviation=0.2, object_position=0.2,
               object_orientation=2.0, lift=0.5, success=1.0)
    terms = config.weigh(raw)
    assert list(terms) == list(TERMS)
    assert terms["contact"] == 3.0 and terms["hand_displacement"] == -0.2
    assert terms["object_position"] == -20 * PAPER_CAPS["object_position"]   # capped at 5 cm
    assert terms["object_orientation"] == -PAPER_CAPS["object_orientation"]
    assert terms["lift"] == 1.0 and terms["success"] == 15.0
    row = np.array([[raw[k] for k in TERMS]])
    assert np.allclose(config.weigh_array(row)[0], list(terms.values()))
    uncapped = RewardConfig(caps={})
    assert uncapped.weigh(raw)["object_position"] == pytest.approx(-4.0)


def test_reward_config_from_json_and_bad_scales():
    assert RewardConfig.from_dict({"success": 5, "caps": {"object_position": 0.1}}).caps["object_position"] == 0.1
    for bad, message in (({"gamma": 1.0}, "unknown keys"), ({"lift": "x"}, "scales\\['lift'\\]"),
                         ({"caps": {"object_position": -1}}, "caps"), ({"contact_threshold": -1}, "threshold")):
        with pytest.raises(ValueError, match=message):
            RewardConfig.from_dict(bad)


def test_fingertips_in_contact_counts_pads_over_the_threshold():
    forces = np.zeros((3, 3, 5))
    forces[0, 1, 1], forces[2] = 0.06, 0.004   # one taxel pressed; 15 taxels each far below, 0.06 N in all
    assert fingertips_in_contact(forces, 0.05) == 2 and fingertips_in_contact(forces, 0.1) == 0


def test_the_env_uses_its_reward_config_and_returns_raw_terms(env):
    episode = rollout(env, oracle_policy, 0, {"object": "column"}, record=("reward_terms", "raw_terms", "rewards"))
    assert np.allclose(env.reward_config.weigh_array(episode["raw_terms"]), episode["reward_terms"], rtol=0, atol=0)
    assert np.allclose(episode["reward_terms"].sum(axis=1), episode["rewards"])
    other = RewardConfig().replace(hand_displacement=-100.0)
    again = rollout(TactileGraspEnv(object="column", reward=other), oracle_policy, 0, record=("reward_terms",))
    assert np.array_equal(other.weigh_array(episode["raw_terms"]), again["reward_terms"])


# ------------------------------------------------------------------------------------------ observation
def test_the_observation_is_its_slices_in_order(env):
    names = [s.name for s in observation.SLICES]
    assert list(env.observation_slices) == names
    no_touch = TactileGraspEnv(object="column", touch=False)
    assert list(no_touch.observation_slices) == [n for n in names if n not in observation.TOUCH_ONLY]
    assert env.observation_spec.size_without_touch() == no_touch.observation_space.shape[0]
    assert "| contact_held (touch only) |" in observation.table()
    obs, _ = env.reset(seed=0)
    held = env.observation_slices["tactile_held"]
    assert not obs[held].any(), "held slices read zeros before the probe's last step"
    assert np.array_equal(obs[env.observation_slices["finger_joints"]], env.physics.finger_angles().astype(np.float32))


# ------------------------------------------------------------------------------------------ sensors
def test_tactile_features_are_the_downsampled_log_readings():
    features = TactileFeatures(stride=2)
    forces = np.random.default_rng(0).random((3, 3, 5))
    assert features.size((3, 5)) == 6
    assert np.array_equal(features.taxels(forces), np.log1p(forces[:, ::2, ::2].reshape(-1) / 0.1))
    contact = features.contact(np.zeros((3, 3, 5)))
    assert contact.shape == (9,) and not contact.any(), "an untouched pad reads centre 0 and no force"
    with pytest.raises(ValueError, match="stride=3"):
        TactileFeatures(stride=3).size((3, 5))
    with pytest.raises(ValueError, match="kind='loud'"):
        TactileFeatures(kind="loud")


def test_a_sensor_design_from_json():
    design = sensor_from_dict({"design": "taxel_pad", "rows": 4, "cols": 4, "pitch": 0.005})
    assert isinstance(design, TaxelPad) and design.shape == (4, 4)
    assert TactileGraspEnv(object="sphere", hand={"sensor": {"rows": 4, "cols": 4, "pitch": 0.005}}).observation_space.shape == (126 - 2 * 45 + 2 * 48,)
    with pytest.raises(ValueError, match="design='gel'.*taxel_pad"):
        sensor_from_dict({"design": "gel"})
    with pytest.raises(ValueError, match="unknown fields \\['row'\\]"):
        sensor_from_dict({"row": 4})


# ------------------------------------------------------------------------------------------ physics
def test_physics_getters_name_the_scene():
    p = GraspPhysics(HandConfig(), SHAPES["sphere"])
    p.reset([0.01, -0.005], 0.0, [0.0, 0.0, -0.05, 0.1])
    assert np.allclose(p.object_position(), [0.01, -0.005, SHAPES["sphere"].rest_height])
    assert np.allclose(p.wrist_pose(), [0.0, 0.0, -0.05, 0.1]) and p.object_height() == pytest.approx(0.0)
    assert p.pad_forces().shape == (3, 3, 5) and p.finger_angles().shape == (6,)
    assert p.skin_bottom() < p.hand_origin[2] - 0.05 and p.warnings() == 0 and p.is_finite()


# ------------------------------------------------------------------------------------------ rollout
def test_one_rollout_records_states_and_transitions(env):
    ep = rollout(env, planned_pose_policy, 3, {"object": "capsule"}, record=True)
    steps = env.max_episode_steps
    assert ep["steps"] == steps and ep["terminated"] and not ep["truncated"]
    assert ep["forces"].shape == (steps + 1, 3, 3, 5) and ep["actions"].shape == (steps, 10)
    assert ep["phases"] == env.schedule.phase_of_steps() and ep["reward_terms"].shape == (steps, len(TERMS))
    assert ep["return"] == pytest.approx(ep["rewards"].sum())
    early = rollout(env, planned_pose_policy, 3, {"object": "capsule"}, stop_at=env.schedule.start("recenter"))
    assert early["steps"] == env.elapsed_steps == env.schedule.start("recenter") and env.phase == "recenter"


def test_a_model_with_predict_is_a_policy_and_anything_else_is_refused():
    class Model:
        def predict(self, obs, deterministic=True):
            return np.ones(10), None

    assert np.array_equal(as_policy(Model())(None, None), np.ones(10))
    with pytest.raises(TypeError, match="policy=3"):
        as_policy(3)


def test_frames_are_recorded_where_asked():
    env = TactileGraspEnv(object="sphere", render_mode="rgb_array")
    ep = rollout(env, planned_pose_policy, 0, frames=[5], record=("object_height",))
    assert list(ep["frame_steps"]) == [0, 5, env.max_episode_steps] and len(ep["frames"]) == 3
    env.close()


# ------------------------------------------------------------------------------------------ run folder
def test_the_run_folder_layout(tmp_path):
    assert runs.run_name(False, 2) == "no_touch_seed2"
    with pytest.raises(FileNotFoundError, match="holds no state.json"):
        runs.read_state(tmp_path)
    runs.atomic_write_text(tmp_path / "state.json", "{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        runs.read_state(tmp_path)
    runs.atomic_write_text(tmp_path / "state.json", json.dumps({"best": "checkpoints/step_000000256"}))
    assert runs.checkpoint_dir(tmp_path) == runs.resolve_checkpoint(tmp_path) == tmp_path / "checkpoints/step_000000256"
    assert runs.run_of(runs.checkpoint_dir(tmp_path)) == tmp_path
    with pytest.raises(FileNotFoundError, match="names no checkpoint checkpoint"):
        runs.checkpoint_dir(tmp_path, "checkpoint")
    runs.append_csv(tmp_path / "v.csv", {"step": 1, "mean": 0.5})
    runs.append_csv(tmp_path / "v.csv", {"step": 2, "mean": 0.7})
    runs.keep_rows(tmp_path / "v.csv", runs.count_rows(tmp_path / "v.csv") - 1)
    assert runs.read_csv(tmp_path / "v.csv")["mean"].tolist() == [0.5]
    assert not list(tmp_path.glob("*.tmp"))


def test_load_runs_refuses_a_changed_checkpoint(tmp_path):
    import shutil

    shipped = runs.find_runs("assets/checkpoints")
    assert [p.name for p in shipped["touch"]] == ["touch_seed0", "touch_seed1", "touch_seed2"]
    for run in shipped["touch"] + shipped["no_touch"]:
        shutil.copytree(run, tmp_path / run.name, ignore=shutil.ignore_patterns("events.*", "episodes.csv"))
    shutil.copy("assets/checkpoints/results.json", tmp_path)
    results, cards = runs.load_runs(tmp_path)
    assert sorted(cards["touch"]) == results["seeds"] == [0, 1, 2]
    best = runs.checkpoint_dir(tmp_path / "touch_seed1")
    with open(best / "policy.pth", "ab") as f:
        f.write(b"changed")
    with pytest.raises(ValueError, match="touch_seed1/checkpoints/step_.*/policy.pth has changed"):
        runs.load_runs(tmp_path)
    (tmp_path / "no_touch_seed2" / "model_card.json").unlink()
    with pytest.raises(FileNotFoundError, match="no_touch_seed2/model_card.json"):
        runs.load_runs(tmp_path)


# ------------------------------------------------------------------------------------------ statistics
def test_statistics_and_curves():
    from tactile_tutorial.learn.learning_curves import binned, locate_phases, moving_average
    from tactile_tutorial.learn.statistics import fit_line, seed_permutation_test

    assert seed_permutation_test([0.9, 0.95, 0.92], [0.5, 0.6, 0.55]) == pytest.approx(0.05)
    assert seed_permutation_test([0.5, 0.6], [0.9, 0.95]) == 1.0
    line = fit_line([0, 1, 2], [1, 3, 5])
    assert line["slope"] == pytest.approx(2) and line["intercept"] == pytest.approx(1) and line["r"] == pytest.approx(1)
    centres, means = binned(np.arange(1, 9), np.arange(1, 9), width=4)
    assert centres.tolist() == [2.0, 6.0] and means.tolist() == [2.5, 6.5]
    assert moving_average([1, np.nan, 3], 3).tolist() == [1.0, 2.0, 3.0]
    steps = np.arange(1, 3001) * 100
    returns = np.clip((steps - 60_000) / 1000, 0, 100) + np.random.default_rng(0).normal(0, 1, len(steps))
    phases = locate_phases(steps, returns)
    assert phases["found"] and 55_000 < phases["exploration_end"] < phases["plateau_start"] < 170_000
    assert not locate_phases(steps, np.random.default_rng(1).normal(0, 1, len(steps)))["found"]


def test_paired_statistics():
    from tactile_tutorial.learn.statistics import bootstrap_interval, mcnemar

    a = np.array([[1, 1, 1, 0, 1, 1], [1, 1, 0, 1, 1, 1]])
    b = np.array([[1, 0, 1, 0, 0, 1], [1, 0, 0, 1, 0, 1]])
    test = mcnemar(a, b)
    assert (test["a_only"], test["b_only"]) == (4, 0) and test["p_exact"] == pytest.approx(1 / 16)
    assert mcnemar(b, a)["p_exact"] == 1.0 and mcnemar(a, a) == {"a_only": 0, "b_only": 0, "p_exact": 1.0}
    low, high = bootstrap_interval(a)
    assert low <= a.mean() <= high <= 1.0
    lo_d, hi_d = bootstrap_interval(a, paired_with=b)
    assert lo_d <= a.mean() - b.mean() <= hi_d and hi_d > 0
    with pytest.raises(ValueError, match="not paired"):
        mcnemar(a, b[:1])
    with pytest.raises(ValueError, match="0/1 outcomes"):
        bootstrap_interval([[0.5]])


def test_the_shipped_runs_paired_comparison_is_mcnemar_on_their_cards():
    from tactile_tutorial.lab.results import paired_comparison

    _, cards = runs.load_runs("assets/checkpoints")
    paired = paired_comparison([c for arm in cards.values() for c in arm.values()])
    shipped = json.loads(Path("assets/checkpoints/results.json").read_text())["paired"]
    assert (paired["a_only"], paired["b_only"]) == (shipped["a_only"], shipped["b_only"])  # the table is its cards'
    assert paired["a_only"] > 5 * paired["b_only"] and paired["p_exact"] < 1e-9          # touch wins, decisively
    assert paired["difference"][0] > 0


def test_a_log_is_cut_back_by_rows_even_after_its_header_grew(tmp_path):
    """progress.csv gains columns after its first row; a resume must cut it by rows, not by its old length."""
    from tactile_tutorial.learn.resume import ProgressCSV

    log = ProgressCSV(tmp_path / "progress.csv")
    log.write({"time/total_timesteps": 256}, {})
    rows_at_checkpoint = runs.count_rows(tmp_path / "progress.csv")
    log.write({"time/total_timesteps": 512, "train/loss": 0.5}, {})   # the header is rewritten here
    log.write({"time/total_timesteps": 768, "train/loss": 0.25}, {})
    runs.keep_rows(tmp_path / "progress.csv", rows_at_checkpoint)
    assert (tmp_path / "progress.csv").read_text() == "time/total_timesteps,train/loss\n256,\n"
    again = ProgressCSV(tmp_path / "progress.csv")
    again.write({"time/total_timesteps": 512, "train/loss": 0.5}, {})
    assert runs.read_csv(tmp_path / "progress.csv")["train/loss"][1] == 0.5


def test_the_convergence_margin_agrees_with_the_criterion():
    from tactile_tutorial.learn.learning_curves import converged_at, convergence_margin

    steps = np.arange(0, 200_000, 100)
    flat = np.where(steps < 80_000, steps / 1000.0, 80.0) + np.random.default_rng(0).normal(0, 0.5, len(steps))
    margin = convergence_margin(steps, flat, window=5_000, smooth=50)
    assert margin["closest"] < 0.05 and converged_at(steps, flat, window=5_000, smooth=50) is not None
    noisy = 2.0 + np.random.default_rng(1).normal(0, 5, len(steps))   # |R| small against its noise
    margin = convergence_margin(steps, noisy, window=20_000, smooth=200)
    assert margin["closest"] > 0.05 and converged_at(steps, noisy) is None
