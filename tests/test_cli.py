import json

import pytest

from tactile_tutorial.cli import main
from tactile_tutorial.training import TrainConfig, train

TINY = dict(total_steps=256, n_envs=2, n_steps=128, batch_size=128, n_epochs=1, checkpoint_every=256,
            n_validation=1, objects=("column",))


def test_results_evaluates_runs_writes_model_cards_and_the_table(tmp_path):
    for touch in (True, False):
        train(TrainConfig(touch=touch, seed=0, **TINY), tmp_path / f"{'touch' if touch else 'no_touch'}_seed0",
              progress_bar=False)
    main(["results", "--out", str(tmp_path), "--trials", "2", "--bound-fit", "20"])
    card = json.loads((tmp_path / "touch_seed0" / "model_card.json").read_text())
    assert card["arm"] == "touch" and len(card["sha256"]) == 64 and card["steps"] == 256
    assert card["command"].startswith("python -m tactile_tutorial train --touch on --seed 0")
    assert set(card["evaluation"]["success"]) == {"column", "capsule", "ellipsoid", "sphere", "cuboid"}
    results = json.loads((tmp_path / "results.json").read_text())
    assert {"touch", "no_touch"} == set(results["arms"]) and "p_fisher" in results["touch_vs_no_touch"]
    table = (tmp_path / "results.md").read_text()
    assert "PPO with touch (ours)" in table and "oracle (scripted ceiling)" in table and "95%" in table
    # the same seeds give the same table, exactly
    main(["results", "--out", str(tmp_path), "--trials", "2", "--bound-fit", "20"])
    again = json.loads((tmp_path / "results.json").read_text())
    assert again["arms"] == results["arms"] and again["baselines"] == results["baselines"]


def test_bad_touch_value_is_rejected(capsys):
    with pytest.raises(SystemExit):
        main(["train", "--touch", "maybe", "--out", "x"])
    assert "--touch 'maybe' is invalid: allowed: on, off" in capsys.readouterr().err


def test_a_model_card_command_reproduces_the_config(tmp_path, monkeypatch):
    """The card's command, parsed again, gives back the saved config: tuning and env arguments included."""
    import shlex

    import tactile_tutorial.training as training
    from tactile_tutorial.cli import train_command

    config = TrainConfig(touch=False, seed=3, total_steps=1000, ent_coef=0.01, net_arch=(64, 64),
                         env_kwargs={"probe_steps": 8}).to_json()
    seen = {}
    monkeypatch.setattr(training, "train", lambda cfg, out, progress_bar=True: seen.update(config=cfg.to_json()))
    main(shlex.split(train_command(config, tmp_path / "run"))[3:])   # without "python -m tactile_tutorial"
    assert seen["config"] == config


def test_unknown_train_kwargs_are_named(capsys):
    with pytest.raises(SystemExit, match="unknown fields \\['lr'\\].*'learning_rate'"):
        main(["train", "--touch", "on", "--out", "x", "--train-kwargs", '{"lr": 0.1}'])
