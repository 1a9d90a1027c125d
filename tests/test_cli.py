import dataclasses
from pathlib import Path
import json
import shlex

import pytest

import tactile_tutorial.learn.training as training
from tactile_tutorial.lab import cli
from tactile_tutorial.learn import runs
from tactile_tutorial.lab.cli import FIELD_FLAGS, build_parser, command_parsers, field_docstrings, main
from tactile_tutorial.lab.results import SET_BY_FLAGS, train_command
from tactile_tutorial.learn.training import TrainConfig, train

TINY = dict(total_steps=256, n_envs=2, n_steps=128, batch_size=128, n_epochs=1, checkpoint_every=256,
            n_validation=1, objects=("column",))


@pytest.fixture
def captured(monkeypatch):
    """``training.train`` replaced by one that records the config it was given instead of training."""
    seen = {}

    def fake_train(config, out, progress_bar=True, overwrite=False):
        seen.update(config=config, out=out, progress_bar=progress_bar, overwrite=overwrite)

    monkeypatch.setattr(training, "train", fake_train)
    return seen


def error_of(argv, capsys) -> str:
    """What the user sees when ``main(argv)`` refuses: argparse's message on stderr, or the SystemExit's."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code not in (0, None), "the command should have failed"
    message = capsys.readouterr().err + (exc.value.code if isinstance(exc.value.code, str) else "")
    assert "Traceback" not in message
    return message


def test_results_evaluates_runs_writes_model_cards_and_the_table(tmp_path):
    for touch in (True, False):
        train(TrainConfig(touch=touch, seed=0, **TINY), tmp_path / f"{'touch' if touch else 'no_touch'}_seed0",
              progress_bar=False)
    main(["results", "--out", str(tmp_path), "--trials", "2", "--decoder-fit", "20", "--test-trials", "3", "--jobs", "1"])
    card = json.loads((tmp_path / "touch_seed0" / "model_card.json").read_text())
    assert card["arm"] == "touch" and len(card["sha256"]) == 64 and card["steps"] == 256
    assert card["command"].startswith("python -m tactile_tutorial train --touch on --seed 0")
    assert set(card["evaluation"]["success"]) == {"column", "capsule", "ellipsoid", "sphere", "cuboid"}
    results = json.loads((tmp_path / "results.json").read_text())
    assert {"touch", "no_touch"} == set(results["arms"]) and "p_fisher" in results["touch_vs_no_touch"]
    table = (tmp_path / "results.md").read_text()
    assert "PPO with touch (ours)" in table and "oracle (scripted ceiling)" in table and "95%" in table
    # the test table: every card holds the test seeds' outcomes, the table their bootstrap intervals
    assert card["test"]["seeds"] == "10000000..10000002" and len(card["test"]["outcomes"]["sphere"]) == 3
    assert card["evaluation"]["seeds"] == "0..1"
    assert "**Test table**: 3 seeded trials per object on seeds 10000000..10000002" in table
    assert set(results["test"]["baselines"]) == {"trust the estimate (scripted floor)", "oracle (scripted ceiling)"}
    low, high = results["test"]["arms"]["touch"]["sphere"]["bootstrap_ci"]
    assert 0 <= low <= results["test"]["arms"]["touch"]["sphere"]["mean"] <= high <= 1
    # the same seeds give the same table, exactly
    main(["results", "--out", str(tmp_path), "--trials", "2", "--decoder-fit", "20", "--test-trials", "3", "--jobs", "1"])
    again = json.loads((tmp_path / "results.json").read_text())
    assert again["arms"] == results["arms"] and again["baselines"] == results["baselines"]
    assert again["test"] == results["test"]
    # without --test-trials, results keeps each card's one test evaluation of the same checkpoint
    main(["results", "--out", str(tmp_path), "--trials", "2", "--decoder-fit", "20", "--jobs", "1"])
    kept = json.loads((tmp_path / "touch_seed0" / "model_card.json").read_text())
    assert kept["test"]["outcomes"] == card["test"]["outcomes"]
    assert json.loads((tmp_path / "results.json").read_text())["test"]["arms"] == results["test"]["arms"]
    # --tabulate rewrites both tables from the cards (and the last run's times), evaluating nothing
    table = (tmp_path / "results.md").read_text()
    main(["results", "--out", str(tmp_path), "--tabulate"])
    assert (tmp_path / "results.md").read_text() == table


def test_bad_touch_value_is_rejected(capsys):
    with pytest.raises(SystemExit):
        main(["train", "--touch", "maybe", "--out", "x"])
    assert "--touch 'maybe' is invalid: allowed: on, off" in capsys.readouterr().err


def test_a_model_card_command_reproduces_the_config(tmp_path, captured):
    """The card's command, parsed again, gives back the saved config: tuning and env arguments included."""
    config = TrainConfig(touch=False, seed=3, total_steps=1000, ent_coef=0.01, net_arch=(64, 64),
                         objects=("column", "sphere"), normalize_observation=True,
                         env_kwargs={"probe_steps": 8}).to_json()
    main(shlex.split(train_command(config, tmp_path / "run"))[3:])   # without "python -m tactile_tutorial"
    assert captured["config"].to_json() == config


def test_unknown_train_kwargs_are_named(capsys):
    with pytest.raises(SystemExit, match="unknown fields \\['lr'\\].*'learning_rate'"):
        main(["train", "--touch", "on", "--out", "x", "--train-kwargs", '{"lr": 0.1}'])


# ------------------------------------------------------------------------------- flags from TrainConfig's fields

def train_parser():
    return command_parsers(build_parser())["train"]


def test_the_generated_flags_cover_every_field_but_those_with_dedicated_flags():
    fields = {f.name for f in dataclasses.fields(TrainConfig)}
    assert set(SET_BY_FLAGS) <= fields
    assert set(FIELD_FLAGS) == fields - set(SET_BY_FLAGS)
    options = train_parser()._option_string_actions
    for name, option in FIELD_FLAGS.items():
        assert option == "--" + name.replace("_", "-") and option in options, name
    for option in ("--touch", "--seed", "--steps", "--out", "--no-progress", "--env-kwargs", "--train-kwargs",
                   "--normalize-observation", "--no-normalize-observation", "--no-normalize-reward"):
        assert option in options, option


def test_each_flag_is_helped_by_its_fields_docstring():
    docs = field_docstrings(TrainConfig)
    assert set(docs) == {f.name for f in dataclasses.fields(TrainConfig)}, "every field has a docstring"
    assert docs["n_envs"] == "DummyVecEnv size: batches policy inference; SubprocVecEnv never paid on 2 cores."
    assert docs["total_steps"].startswith("PPO's steps (rounded up to whole rollouts: 120,320)")
    assert docs["total_steps"].endswith("(docs/why.md#notebook-07-ppo-training).") and "\n" not in docs["total_steps"]
    options = train_parser()._option_string_actions
    for name, option in {**FIELD_FLAGS, "seed": "--seed", "total_steps": "--steps",
                         "env_kwargs": "--env-kwargs"}.items():
        assert options[option].help.replace("%%", "%").startswith(docs[name]), name


def test_field_docstrings_pair_each_field_with_the_string_below_it():
    @dataclasses.dataclass
    class Example:
        a: int = 1
        """the first."""
        b: int = 2
        c: str = "x"
        """the third,
        on two lines."""
        d = 4
        """not a field."""

        def method(self):
            """not a field either."""

    assert field_docstrings(Example) == {"a": "the first.", "c": "the third, on two lines."}


def test_train_help_renders(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["train", "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for option in FIELD_FLAGS.values():
        assert option in out
    assert "5 % of the episodes" in " ".join(out.split())  # a docstring's % survives argparse's formatting


def test_the_module_docstring_keeps_the_example_commands(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    for command in ("train --touch on --seed 0 --steps 120000 --out runs/touch_seed0",
                    "evaluate runs/touch_seed0 --trials 100",
                    "reproduce --seeds 0 1 2 --steps 120000 --out assets/checkpoints",
                    "results --out assets/checkpoints"):
        assert f"python -m tactile_tutorial {command}" in out


def test_field_flags_build_the_config(captured):
    main(["train", "--touch", "off", "--seed", "4", "--steps", "3000", "--out", "runs/x", "--no-progress",
          "--n-envs", "2", "--learning-rate", "1e-4", "--net-arch", "64", "32", "--objects", "column", "sphere",
          "--normalize-observation", "--no-normalize-reward"])
    config = captured["config"]
    assert config == TrainConfig(touch=False, seed=4, total_steps=3000, n_envs=2, learning_rate=1e-4,
                                 net_arch=(64, 32), objects=("column", "sphere"), normalize_observation=True,
                                 normalize_reward=False)
    assert captured["out"] == "runs/x" and captured["progress_bar"] is False


def test_unset_flags_keep_the_configs_defaults(captured):
    main(["train", "--touch", "on", "--out", "x"])
    assert captured["config"] == TrainConfig(touch=True)


def test_train_kwargs_still_set_fields_and_agree_with_the_flags(captured, capsys):
    main(["train", "--touch", "off", "--out", "x", "--train-kwargs", json.dumps(training.ARM_TUNING[False])])
    assert captured["config"] == TrainConfig(touch=False, **training.ARM_TUNING[False])
    main(["train", "--touch", "on", "--out", "x", "--train-kwargs", '{"net_arch": [32], "learning_rate": 1}',
          "--net-arch", "32"])
    assert captured["config"].net_arch == (32,) and captured["config"].learning_rate == 1.0
    message = error_of(["train", "--touch", "on", "--out", "x", "--train-kwargs", '{"n_envs": 4}',
                        "--n-envs", "2"], capsys)
    assert "--n-envs and --train-kwargs both set n_envs" in message


def test_env_kwargs_pass_a_hand_and_reward_scales_to_the_env(captured):
    from tactile_tutorial.grasp.env import TactileGraspEnv

    env_kwargs = {"hand": {"sensor": {"design": "taxel_pad", "rows": 4, "cols": 6, "pitch": 0.004}},
                  "reward": {"hand_displacement": -5.0}}
    main(["train", "--touch", "on", "--out", "x", "--env-kwargs", json.dumps(env_kwargs)])
    config = captured["config"]
    assert config.env_kwargs == env_kwargs
    env = TactileGraspEnv(**config.env_kwargs)
    pad = env.hand_config.sensor.config
    assert (pad.rows, pad.cols, pad.pitch) == (4, 6, 0.004)
    assert env.reward_config.scales["hand_displacement"] == -5.0
    default = TactileGraspEnv()
    assert env.observation_space.shape != default.observation_space.shape  # the 4x6 pads are observed


# --------------------------------------------------------------------------------- bad input names its flag

TRAIN = ["train", "--touch", "on", "--out", "x"]


@pytest.mark.parametrize("argv, expected", [
    (TRAIN + ["--env-kwargs", '{"probe_steps": 8'], ["--env-kwargs", "not valid JSON", "Expecting"]),
    (TRAIN + ["--train-kwargs", "{'ent_coef': 0.01}"], ["--train-kwargs", "not valid JSON", "double quotes"]),
    (TRAIN + ["--env-kwargs", "[1, 2]"], ["--env-kwargs", "allowed: a JSON object"]),
    (TRAIN + ["--learning-rate", "fast"], ["argument --learning-rate: invalid float value: 'fast'"]),
    (TRAIN + ["--gamma", "nan"], ["argument --gamma: 'nan' is invalid: allowed: a finite number"]),
    (TRAIN + ["--n-envs", "two"], ["argument --n-envs: invalid int value: 'two'"]),
    (TRAIN + ["--n-envs", "0"], ["--n-envs: TrainConfig.n_envs=0 is invalid"]),
    (TRAIN + ["--train-noise-scale", "-1"], ["--train-noise-scale: TrainConfig.train_noise_scale=-1.0 is invalid"]),
    (TRAIN + ["--train-kwargs", '{"n_steps": 0}'], ["--train-kwargs: TrainConfig.n_steps=0 is invalid"]),
    (TRAIN + ["--train-kwargs", '{"learning_rate": "fast"}'], ["--train-kwargs: learning_rate='fast' is invalid",
                                                               "a finite number"]),
    (TRAIN + ["--train-kwargs", '{"net_arch": 64}'], ["--train-kwargs: net_arch=64 is invalid", "a list of integers"]),
    (TRAIN + ["--train-kwargs", '{"seed": 1}'], ["--train-kwargs", "unknown fields ['seed']", "their own flags"]),
    (TRAIN + ["--objects", "banana"], ["--objects: TrainConfig.objects=['banana'] is invalid", "column"]),
    (TRAIN + ["--env-kwargs", '{"probe_stepz": 8}'], ["--env-kwargs: unknown TactileGraspEnv arguments ['probe_stepz']",
                                                      "probe_steps"]),
    (TRAIN + ["--env-kwargs", '{"touch": false}'], ["--env-kwargs: 'touch' is set by --touch"]),
    (TRAIN + ["--env-kwargs", '{"probe_steps": -3}'], ["--env-kwargs", "probe_steps=-3 is invalid"]),
    (TRAIN + ["--env-kwargs", '{"reward": {"hand_displacment": -5}}'], ["--env-kwargs", "unknown keys ['hand_displacment']"]),
    (TRAIN + ["--env-kwargs", '{"hand": {"sensor": {"design": "nope"}}}'], ["--env-kwargs", "design='nope'"]),
    (TRAIN + ["--seed", "1.5"], ["argument --seed: invalid int value: '1.5'"]),
    (TRAIN + ["--seed", "-1"], ["argument --seed: '-1' is invalid: allowed: an integer >= 0"]),
    (TRAIN + ["--steps", "0"], ["argument --steps: '0' is invalid: allowed: an integer >= 1"]),
    (["evaluate", "x.zip", "--trials", "0"], ["argument --trials: '0' is invalid: allowed: an integer in [1, 50000]"]),
    (["reproduce", "--trials", "-5"], ["argument --trials: '-5' is invalid"]),
    (["results", "--trials", "0"], ["argument --trials: '0' is invalid"]),
    (["reproduce", "--jobs", "0"], ["argument --jobs: '0' is invalid: allowed: an integer >= 1"]),
    (["results", "--jobs", "0"], ["argument --jobs: '0' is invalid"]),
    (["results", "--decoder-fit", "4"], ["argument --decoder-fit: '4' is invalid: allowed: an integer in [5, "]),
    (["results", "--test-trials", "-1"], ["argument --test-trials: '-1' is invalid: allowed: an integer in [0, 1000000]"]),
    (["results", "--trials", "50001"], ["argument --trials: '50001' is invalid: allowed: an integer in [1, 50000]"]),
    (["reproduce", "--decoder-fit", "0"], ["argument --decoder-fit: '0' is invalid"]),
    (["reproduce", "--seeds", "0", "1.5"], ["argument --seeds: invalid int value: '1.5'"]),
    (["reproduce", "--seeds", "0", "0"], ["--seeds 0 0 is invalid: seeds [0] repeat"]),
    (["reproduce", "--steps", "0"], ["argument --steps: '0' is invalid"]),
])
def test_bad_input_exits_with_a_message_naming_the_flag(argv, expected, capsys, captured, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # nothing a refused command might write lands in the checkout
    message = error_of(argv, capsys)
    for part in expected:
        assert part in message, (part, message)
    assert "config" not in captured, "nothing was trained"


def test_evaluate_needs_the_runs_state(tmp_path, capsys):
    run = tmp_path / "loose"
    (run / "checkpoints" / "step_000000256").mkdir(parents=True)
    message = error_of(["evaluate", str(run / "checkpoints" / "step_000000256")], capsys)
    assert message.startswith("error: ") and str(run) in message and "state.json" in message
    assert "evaluate reads the run's arm and env arguments" in message
    message = error_of(["evaluate", str(tmp_path / "missing")], capsys)
    assert "missing" in message and "does not exist" in message
    # a --touch that disagrees with the run's own arm is refused before anything loads
    (run / "state.json").write_text(json.dumps({"config": {"touch": True, "env_kwargs": {}},
                                                "best": "checkpoints/step_000000256"}))
    message = error_of(["evaluate", str(run), "--touch", "off"], capsys)
    assert "--touch off disagrees with" in message and "touch on" in message


def test_results_without_state_is_a_one_line_error(tmp_path, capsys):
    (tmp_path / "touch_seed0").mkdir()
    (tmp_path / "touch_seed0" / "episodes.csv").write_text("")
    message = error_of(["results", "--out", str(tmp_path), "--jobs", "1"], capsys)
    assert message.startswith("error: ") and "state.json" in message and str(tmp_path) in message


def test_library_value_errors_reach_the_user_as_one_line(monkeypatch, capsys):
    def refuse(config, out, progress_bar=True, overwrite=False):
        raise ValueError(f"{out} holds a run with another config")

    monkeypatch.setattr(training, "train", refuse)
    assert error_of(TRAIN, capsys) == "error: x holds a run with another config"


# ---------------------------------------------------------------------------------------------- reproduce

def test_reproduce_accepts_every_option_of_results():
    parsers = command_parsers(build_parser())
    options = {o for a in parsers["results"]._actions for o in a.option_strings}
    assert {"--trials", "--decoder-fit", "--test-trials", "--jobs", "--out"} <= options
    # --tabulate evaluates nothing: it only re-tabulates finished runs, which reproduce has just evaluated
    assert options - {"--tabulate"} <= {o for a in parsers["reproduce"]._actions for o in a.option_strings}


def test_reproduce_trains_every_arm_and_seed_then_passes_its_options_to_results(tmp_path, monkeypatch):
    """reproduce is a sweep over its own grid: both arms x --seeds, each with its arm's tuning, then results."""
    from tactile_tutorial.lab import sweeps

    trained, seen = [], {}

    def fake_train_one(spec, root, command_root=None):
        trained.append(spec)
        return {"name": spec.name, "arm": runs.arm_name(spec.touch), "seed": spec.seed, "steps": spec.steps,
                "steps_per_s": 1.0, "best_validation": 0.5, "wall_time_s": 1.0, "this_call_s": 0.0, "trained": True}

    monkeypatch.setattr(sweeps, "train_one", fake_train_one)
    monkeypatch.setattr(cli, "cmd_results", lambda args: seen.update(vars(args)))
    out = tmp_path / "checkpoints"
    main(["reproduce", "--seeds", "0", "1", "--steps", "2048", "--trials", "7", "--decoder-fit", "30",
          "--jobs", "1", "--out", str(out)])
    assert sorted(s.name for s in trained) == ["no_touch_seed0", "no_touch_seed1", "touch_seed0", "touch_seed1"]
    for spec in trained:
        config = spec.config()
        assert config.total_steps == 2048
        tuned = training.ARM_TUNING[spec.touch]
        assert all(getattr(config, k) == v for k, v in tuned.items())           # each arm's own tuning
        assert config.normalize_observation == (not spec.touch)
    assert (seen["trials"], seen["decoder_fit"], seen["jobs"], seen["out"]) == (7, 30, 1, str(out))
    assert seen["test_trials"] == 500   # a new set of runs gets its one test evaluation
    assert seen["train_time"] >= 0


def test_reproduce_keeps_finished_runs_and_does_not_score_their_test_seeds_again(tmp_path, monkeypatch):
    from tactile_tutorial.lab import sweeps

    trained, seen = [], {}
    monkeypatch.setattr(sweeps, "locate", lambda sweep, root: {s.name: Path(root) / s.name for s in sweep.runs})  # all there
    monkeypatch.setattr(sweeps, "train_one", lambda *args, **kwargs: trained.append(args))
    monkeypatch.setattr(sweeps, "summarize", lambda spec, root, started, trained: {
        "name": spec.name, "arm": runs.arm_name(spec.touch), "seed": spec.seed, "steps": spec.steps,
        "steps_per_s": 1.0, "best_validation": 0.5, "wall_time_s": 1.0, "this_call_s": 0.0, "trained": trained})
    monkeypatch.setattr(cli, "cmd_results", lambda args: seen.update(vars(args)))
    main(["reproduce", "--seeds", "0", "--jobs", "1", "--out", str(tmp_path)])
    assert seen["test_trials"] == 0     # the kept runs keep their one test evaluation
    assert trained == []                # and nothing trains


def test_train_on_a_complete_run_says_so_and_nothing_else(tmp_path, capsys):
    run = tmp_path / "touch_seed0"
    main(["train", "--touch", "on", "--seed", "0", "--steps", "256", "--out", str(run), "--no-progress",
          "--n-envs", "2", "--n-steps", "128", "--batch-size", "128", "--n-epochs", "1", "--checkpoint-every", "256",
          "--n-validation", "1", "--objects", "column"])
    assert f"trained {run}" in capsys.readouterr().out
    main(["train", "--touch", "on", "--seed", "0", "--steps", "256", "--out", str(run), "--no-progress",
          "--n-envs", "2", "--n-steps", "128", "--batch-size", "128", "--n-epochs", "1", "--checkpoint-every", "256",
          "--n-validation", "1", "--objects", "column"])
    again = capsys.readouterr().out
    assert "is complete at 256 steps: nothing to do" in again and "trained" not in again
