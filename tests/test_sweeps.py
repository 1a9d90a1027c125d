"""Sweeps: a grid file expands to runs, the local backend trains them (a killed sweep resumes, a
finished run is skipped), the Ray backend on a head started by `ray start` gives the same run folders, and
``evaluate`` writes the tables from whatever has finished."""
import json
import os
import shutil
import time
import tomllib
from pathlib import Path

os.environ.setdefault("TACTILE_TUTORIAL_FAST", "1")

import tactile_tutorial  # noqa: E402, F401
import pytest  # noqa: E402

from tactile_tutorial.learn import runs  # noqa: E402
from tactile_tutorial import seeds
from tactile_tutorial.lab import sweeps
from tactile_tutorial.lab.cli import main  # noqa: E402

ROOT = Path(__file__).parents[1]
TINY = ROOT / "sweeps" / "tiny.toml"
TINY_FILE = tomllib.loads(TINY.read_text())


def test_the_grid_expands_to_one_named_run_per_point_with_the_arms_tuning():
    sweep = sweeps.expand({"steps": 8192, "grid": {"touch": [True, False], "seed": [0, 1], "noise_scale": [0.5, 2.0],
                                                   "train_noise_scale": [1.0]},
                           "env": {"probe_steps": 11}, "train": {"n_validation": 5}}, name="t")
    assert len(sweep.runs) == 8
    names = [s.name for s in sweep.runs]
    assert len(set(names)) == 8 and "touch_seed1_noise_scale2.0" in names and "no_touch_seed0_noise_scale0.5" in names
    spec = next(s for s in sweep.runs if s.name == "no_touch_seed1_noise_scale2.0")
    config = spec.config()
    assert config.env_kwargs == {"probe_steps": 11, "noise_scale": 2.0}       # env argument -> env_kwargs
    assert config.train_noise_scale == 1.0 and config.n_validation == 5       # TrainConfig field -> the config
    assert config.normalize_observation is True                               # the no-touch arm's own tuning
    assert config.total_steps == 8192 and not config.touch and config.seed == 1


@pytest.mark.parametrize("config, message", [
    ({"grid": {"seed": 3}}, "grid.seed=3 is invalid: allowed: a non-empty list"),
    ({"grid": {"touch": ["yes"]}}, "grid.touch value 'yes' is invalid"),
    ({"grid": {"noise_scale": [-1.0]}}, "run touch_seed0: "),
    ({"grid": {"probe_stepz": [3]}}, "run touch_seed0: "),
    ({"train": {"n_envz": 3}}, "train keys ['n_envz'] are invalid: allowed: the TrainConfig fields"),
    ({"steps": 0}, "steps=0 is invalid"),
    ({"seeds": [1]}, "unknown keys ['seeds']"),
    ({"grid": {"seed": [0, 0]}}, "two runs would share the folder"),
])
def test_a_bad_sweep_is_refused_naming_the_key(config, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        sweeps.expand(config, name="bad")


def test_a_bad_sweep_file_is_refused_by_the_cli(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("steps = [\n")
    with pytest.raises(SystemExit, match="is not valid TOML"):
        main(["sweep", str(bad), "--out", str(tmp_path / "out")])
    with pytest.raises(SystemExit, match="does not exist"):
        main(["sweep", str(tmp_path / "missing.toml")])
    with pytest.raises(SystemExit, match="no finished runs"):
        main(["sweep", str(TINY), "--out", str(tmp_path / "empty"), "--evaluate"])


def outcomes_of(folder: Path) -> dict:
    """What a run folder's training produced that must not depend on where it ran."""
    out = {}
    for run in sorted(p for p in folder.iterdir() if (p / runs.STATE).exists()):
        card = json.loads((run / runs.MODEL_CARD).read_text())
        out[run.name] = {"validation": (run / runs.VALIDATION).read_text(), "best_step": card["best_step"],
                         "steps": card["steps"], "config": card["config"]}
    return out


@pytest.fixture(scope="module")      # trained once: the suite runs each file in one worker (--dist loadfile)
def local_sweep(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweep") / "tiny"
    lines = []
    summaries = sweeps.run(sweeps.load(TINY), root, backend="local", jobs=2, log=lines.append)
    return root, summaries, lines


def test_the_local_backend_trains_every_run_with_a_model_card_and_a_progress_line(local_sweep):
    root, summaries, lines = local_sweep
    sweep = sweeps.load(TINY)
    assert [s["name"] for s in summaries] == [s.name for s in sweep.runs] == ["touch_seed0", "no_touch_seed0"]
    assert len(lines) == 2 and all("steps/s" in line and "best validation" in line for line in lines)
    assert lines[-1].startswith("[" + "#" * 20 + "] 2/2")
    for spec in sweep.runs:
        assert sweeps.finished(spec, root)
        card = json.loads((root / spec.name / runs.MODEL_CARD).read_text())
        assert card["steps"] >= TINY_FILE["steps"] and card["sha256"] and card["command"].startswith("python -m tactile_tutorial train")
        assert f"--out {root / spec.name} " in card["command"] + " "          # the folder as the sweep was given it


def test_a_finished_sweep_is_skipped_and_a_killed_one_resumes(local_sweep, tmp_path):
    root, _, _ = local_sweep
    sweep = sweeps.load(TINY)
    again = sweeps.run(sweep, root, backend="local", jobs=1, log=lambda line: None)
    assert all(s["this_call_s"] < 5 for s in again)                      # nothing trained again
    copy = tmp_path / "tiny"
    shutil.copytree(root, copy)
    (copy / "no_touch_seed0" / runs.MODEL_CARD).unlink()                 # killed before its card landed
    shutil.rmtree(copy / "touch_seed0")                                  # killed before it started
    assert [sweeps.finished(s, copy) for s in sweep.runs] == [False, False]
    sweeps.run(sweep, copy, backend="local", jobs=1, log=lambda line: None)
    assert outcomes_of(copy) == outcomes_of(root)                        # the same runs, bit for bit


def test_evaluate_writes_the_tables_from_what_has_finished(local_sweep, tmp_path):
    root, _, _ = local_sweep
    partial = tmp_path / "partial"
    shutil.copytree(root, partial)
    shutil.rmtree(partial / "no_touch_seed0")
    results = sweeps.score(sweeps.load(TINY), partial, jobs=1, log=lambda line: None)
    assert results["missing"] == ["no_touch_seed0"] and results["advantage"] == {}
    full = sweeps.score(sweeps.load(TINY), root, jobs=2, log=lambda line: None)
    on_disk = json.loads((root / runs.RESULTS_JSON).read_text())
    assert on_disk["curves"] == json.loads(json.dumps(full["curves"]))
    assert full["seeds"] == seeds.describe(seeds.SWEEP, 4)
    for arm in ("touch", "no_touch"):
        for level in ("1.0", "2.0"):
            cell = full["curves"][arm]["all"]["clean"][level]
            assert cell["n"] == 2 * 4 and cell["low"] <= cell["success"] <= cell["high"]
    assert set(full["advantage"]["all"]) == {"1.0", "2.0"}
    assert "| touch | all | clean |" in (root / runs.RESULTS_MD).read_text()


@pytest.fixture
def ray_head(tmp_path):
    """A Ray head started by ``ray start --head`` on 127.0.0.1 (as the README's recipe starts one, token
    authentication and all), stopped at the end; yields its address."""
    ray = pytest.importorskip("ray")
    import socket
    import subprocess
    import sys

    with socket.socket() as probe:                 # a free port
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    ray_cli = str(Path(sys.executable).parent / "ray")
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}
    started = subprocess.run([ray_cli, "start", "--head", "--node-ip-address", "127.0.0.1", "--port", str(port),
                              "--num-cpus", "2", "--include-dashboard", "false", "--disable-usage-stats"],
                             capture_output=True, text=True, timeout=180, env=env)
    assert started.returncode == 0, started.stdout[-2000:] + started.stderr[-2000:]
    try:
        yield f"127.0.0.1:{port}"
    finally:
        if ray.is_initialized():
            ray.shutdown()
        subprocess.run([ray_cli, "stop", "--force"], capture_output=True, timeout=120, env=env)


def test_the_readmes_ray_recipe_on_a_head_started_by_ray_start_gives_the_local_backends_runs(local_sweep, ray_head,
                                                                                            tmp_path):
    """As the README says: `ray start --head`, then `sweep ... --backend ray --address HOST:PORT`, nothing else set
    (the head's token authentication is found in ~/.ray/auth_token); with and without --return-folders."""
    import subprocess
    import sys

    root, _, _ = local_sweep
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}
    returned = tmp_path / "returned"        # the folders sent back, as on a cluster without a shared file system
    for out, extra in ((tmp_path / "tiny", []), (returned, ["--return-folders"])):
        if extra:
            shutil.copytree(tmp_path / "tiny", returned)
            shutil.rmtree(returned / "touch_seed0")
        done = subprocess.run([sys.executable, "-m", "tactile_tutorial", "sweep", str(TINY), "--out", str(out),
                               "--backend", "ray", "--address", ray_head, *extra],
                              capture_output=True, text=True, timeout=600, env=env)
        assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
        assert outcomes_of(out) == outcomes_of(root)
    assert "(finished before)" in done.stdout and "2/2 touch_seed0" in done.stdout   # the second trained one run


def test_an_address_where_nothing_answers_is_named_at_once(tmp_path):
    pytest.importorskip("ray")
    started = time.monotonic()
    with pytest.raises(ValueError, match=r"--address 127.0.0.1:1: nothing answers there"):
        sweeps.run(sweeps.load(TINY), tmp_path / "tiny", backend="ray", address="127.0.0.1:1", log=lambda line: None)
    assert time.monotonic() - started < 60
    with pytest.raises(ValueError, match=r"--address 'nowhere' is invalid: allowed: HOST:PORT"):
        sweeps.run(sweeps.load(TINY), tmp_path / "tiny", backend="ray", address="nowhere", log=lambda line: None)


def test_an_include_folder_stands_for_the_grid_points_it_already_holds(local_sweep, tmp_path):
    root, _, _ = local_sweep
    tiny = sweeps.load(TINY)
    config = {"steps": TINY_FILE["steps"], "grid": {"touch": [True], "seed": [0], "noise_scale": [1.0, 2.0]},
              "train": TINY_FILE["train"], "include": [str(root)]}
    where = sweeps.locate(sweeps.expand(config, name="inc"), tmp_path / "elsewhere")
    # noise_scale 1.0 is the env's default: the tiny sweep's touch run (env_kwargs {}) is that grid point
    assert where == {"touch_seed0_noise_scale1.0": root / "touch_seed0"}
    assert sweeps.same_config({"env_kwargs": {"noise_scale": 1.0}}, {"env_kwargs": {}})
    assert not sweeps.same_config({"env_kwargs": {"noise_scale": 2.0}}, {"env_kwargs": {}})
    with pytest.raises(FileNotFoundError, match="include folder 'nowhere' does not exist"):
        sweeps.locate(sweeps.expand({**config, "include": ["nowhere"]}, name="inc"), tmp_path)
    with pytest.raises(ValueError, match="include=3 is invalid"):
        sweeps.expand({**config, "include": 3}, name="inc")
    assert [s.name for s in tiny.runs] == list(sweeps.locate(tiny, root))


def test_evaluate_keeps_its_outcomes_scores_baselines_and_contrasts_groups(local_sweep, tmp_path):
    root, _, _ = local_sweep
    # two groups holding the same policy (n_validation changes nothing a checkpoint holds): every contrast is 0
    folder = tmp_path / "pair"
    folder.mkdir()
    for n in (2, 3):
        shutil.copytree(root / "touch_seed0", folder / f"touch_seed0_n_validation{n}")
        state = json.loads((folder / f"touch_seed0_n_validation{n}" / runs.STATE).read_text())
        state["config"]["n_validation"] = n
        (folder / f"touch_seed0_n_validation{n}" / runs.STATE).write_text(json.dumps(state))
    config = {"steps": TINY_FILE["steps"], "grid": {"touch": [True], "seed": [0], "n_validation": [2, 3]},
              "train": {k: v for k, v in TINY_FILE["train"].items() if k != "n_validation"},
              "evaluate": {"noise_scales": [1.0], "trials": 3, "objects": ["sphere"], "baselines": ["floor", "oracle"],
                           "compare": "n_validation=2", "conditions": {"dead_30": {"dead_fraction": 0.3}}}}
    sweep = sweeps.expand(config, name="pair")
    first = sweeps.score(sweep, folder, jobs=1, log=lambda line: None)
    # the second group's checkpoint has the same sha256: its outcomes come from evaluations.json
    assert first["evaluated_now"] == 2 + 2
    row = first["contrasts"]["touch"]["n_validation=3 vs n_validation=2"]
    assert row["clean"]["1.0"]["difference"] == 0 and row["clean"]["1.0"]["p_mcnemar"] == 1.0
    assert row["dead_30"]["1.0"]["drop_difference"] == [0.0, 0.0] or row["dead_30"]["1.0"]["drop_difference"] == (0.0, 0.0)
    floor, oracle = first["baselines"]["floor"]["1.0"], first["baselines"]["oracle"]["1.0"]
    assert floor["n"] == 3 and 0 <= floor["probe_touched"] <= 1 and oracle["low"] <= oracle["success"] <= oracle["high"]
    again = sweeps.score(sweep, folder, jobs=1, log=lambda line: None)
    assert again["evaluated_now"] == 0 and again["curves"] == first["curves"]
    assert again["eval_time_s"] == first["eval_time_s"] > 0          # the time of the evaluations, kept
    text = (folder / runs.RESULTS_MD).read_text()
    assert "| baseline: oracle | | clean |" in text and "n_validation=3 vs n_validation=2" in text
    with pytest.raises(ValueError, match="evaluate.compare='seed' is invalid"):
        sweeps.expand({**config, "evaluate": {"compare": "seed"}}, name="pair")
    with pytest.raises(ValueError, match=r"evaluate.baselines=\['flor'\] is invalid"):
        sweeps.expand({**config, "evaluate": {"baselines": ["flor"]}}, name="pair")


def test_further_grids_add_runs_and_name_them_by_what_varies():
    config = {"grid": {"touch": [True], "seed": [0, 1, 2], "tactile_stride": [1, 2]},
              "also": [{"touch": [True], "seed": [0, 1, 2], "tactile_stride": [1],
                        "tactile_noise": [{"force_sigma": 0.25, "dead_fraction": 0.1, "gain_sigma": 0.25}]}]}
    sweep = sweeps.expand(config, name="sensing")
    names = [s.name for s in sweep.runs]
    assert len(names) == 9 and "touch_seed2_tactile_stride2" in names
    noisy = [s for s in sweep.runs if "tactile_noise" in s.env_kwargs]
    assert len(noisy) == 3 and noisy[0].name == "touch_seed0_tactile_stride1_tactile_noise-dead_fraction0.1-force_sigma0.25-gain_sigma0.25"
    assert sweep.varied == ("tactile_stride", "tactile_noise")
    assert sweep.groups[:2] == ["tactile_stride=1", "tactile_stride=2"] and len(sweep.groups) == 3
    shipped = sweeps.load(ROOT / "sweeps" / "sensing.toml")
    shipped_names = [s.name for s in shipped.runs]          # the shipped file is this grid and one more noise mix
    assert set(names) < set(shipped_names) and len(shipped_names) == 15 and len(shipped.groups) == 5
    assert "touch_seed0_tactile_stride1_tactile_noise-dead_fraction0.1-force_sigma0.1-gain_sigma0.25" in shipped_names
    with pytest.raises(ValueError, match="two runs would share the folder"):
        sweeps.expand({"grid": {"seed": [0]}, "also": [{"seed": [0]}]}, name="twice")
    with pytest.raises(ValueError, match=r"also\[0\].seed=1 is invalid"):
        sweeps.expand({"also": [{"seed": 1}]}, name="bad")
    with pytest.raises(ValueError, match="evaluate.compare='stride=3' is invalid: allowed: one of the sweep's groups"):
        sweeps.expand({"grid": {"tactile_stride": [1, 2]}, "evaluate": {"compare": "stride=3"}}, name="bad")


def test_the_cli_evaluates_and_draws_the_sweeps_figure(local_sweep, tmp_path, capsys):
    root, _, _ = local_sweep
    copy = tmp_path / "tiny"
    shutil.copytree(root, copy)
    main(["sweep", str(TINY), "--out", str(copy), "--evaluate", "--jobs", "1"])
    figure = copy / "results.png"
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and not list(copy.glob("*.partial*"))
    assert f"wrote {figure}" in capsys.readouterr().out


def test_a_sweep_shipped_without_checkpoints_is_tabulated_from_its_kept_outcomes(local_sweep, tmp_path):
    root, _, _ = local_sweep
    copy = tmp_path / "tiny"
    shutil.copytree(root, copy)
    tiny = sweeps.load(TINY)
    scored = sweeps.score(tiny, copy, jobs=1, log=lambda line: None)
    for spec in tiny.runs:
        shutil.rmtree(copy / spec.name / "checkpoints")                 # what git ships of a sweep
        assert not sweeps.finished(spec, copy) and sweeps.trained_without_checkpoint(spec, copy / spec.name)
    again = sweeps.score(tiny, copy, jobs=1, log=lambda line: None)
    assert again["evaluated_now"] == 0 and again["curves"] == scored["curves"] and again["missing"] == []
    (copy / sweeps.EVALUATIONS).unlink()
    with pytest.raises(FileNotFoundError, match="their checkpoints are not there"):
        sweeps.score(tiny, copy, jobs=1, log=lambda line: None)
    before = {p: p.read_bytes() for p in copy.rglob("*") if p.is_file()}
    with pytest.raises(ValueError, match=r"2 run\(s\) in .* are kept without their checkpoints .*pass --overwrite"):
        sweeps.run(tiny, copy, backend="local", jobs=2, log=lambda line: None)  # as train refuses them
    assert {p: p.read_bytes() for p in copy.rglob("*") if p.is_file()} == before
    sweeps.run(tiny, copy, backend="local", jobs=2, log=lambda line: None, overwrite=True)   # trained again, whole
    assert outcomes_of(copy) == outcomes_of(root) and all(sweeps.finished(s, copy) for s in tiny.runs)


def test_clean_sensing_at_evaluation_is_clean_for_a_run_trained_with_noisy_sensors(local_sweep, tmp_path, monkeypatch):
    from tactile_tutorial.learn import records

    root, _, _ = local_sweep
    run = tmp_path / "noisy"
    shutil.copytree(root / "touch_seed0", run)
    state = json.loads((run / runs.STATE).read_text())
    state["config"]["env_kwargs"] = {"tactile_noise": {"dead_fraction": 0.1}}
    (run / runs.STATE).write_text(json.dumps(state))
    built = []

    class Stop(Exception):
        pass

    def record(**kwargs):
        built.append(kwargs)
        raise Stop

    monkeypatch.setattr(records, "TactileGraspEnv", record)
    for condition in (None, {"force_sigma": 0.5}):
        with pytest.raises(Stop):
            sweeps.evaluate_run_at(str(run), 1.0, 2, ["sphere"], condition)
    assert [b["tactile_noise"] for b in built] == [None, {"force_sigma": 0.5}]   # replaced, never the training noise


@pytest.mark.parametrize("path", sorted((ROOT / "sweeps").glob("*.toml")), ids=lambda p: p.name)
def test_every_shipped_sweep_file_expands_and_says_how_to_run_it(path):
    """Every file in sweeps/ is a valid sweep at this version (its runs' configs and env arguments build), and its
    comment names the command that trains it."""
    sweep = sweeps.load(path)
    assert sweep.runs and len({s.name for s in sweep.runs}) == len(sweep.runs)
    assert f"sweep sweeps/{path.name}" in path.read_text()
