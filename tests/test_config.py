import pytest

import tactile_tutorial as tt


@pytest.mark.parametrize("value, fast", [("1", True), ("true", True), ("0", False), ("", False), ("off", False)])
def test_fast_mode_switch(monkeypatch, value, fast):
    monkeypatch.setenv("TACTILE_TUTORIAL_FAST", value)
    assert tt.fast_mode() is fast
    assert tt.budget(full=100, fast=10) == (10 if fast else 100)


def test_fast_mode_rejects_unknown_values(monkeypatch):
    monkeypatch.setenv("TACTILE_TUTORIAL_FAST", "maybe")
    with pytest.raises(ValueError, match="TACTILE_TUTORIAL_FAST='maybe'"):
        tt.fast_mode()


def test_budget_says_which_value_it_took(monkeypatch, capsys):
    monkeypatch.setenv("TACTILE_TUTORIAL_FAST", "1")
    tt.budget(full=2000, fast=200, name="n_steps")
    assert "n_steps = 200  (fast mode; full value 2000)" in capsys.readouterr().out


def test_rendering_works_headless():
    from tactile_tutorial.show.rendering import check_rendering

    assert check_rendering()
