"""Notebook 08 (the comparative experiment): load the shipped runs, record what a policy does at the decision
point, a seed-level permutation test, and the exercise's checker (the Wilson score interval).

- ``load_runs`` reads ``results.json`` and every run's ``model_card.json`` and refuses a missing run or a
  checkpoint whose sha256 is not the one its card was evaluated with;
- ``DecisionRecorder`` wraps a ``TactileGraspEnv`` for ``evaluation.evaluate`` (the same code path) and keeps,
  per episode, the hand correction the grasp needed at the decision point and the one the policy made;
- ``ScriptedModel`` gives a scripted ``policy(obs, env)`` the ``predict`` method ``evaluate`` calls;
- ``record_episode`` replays one seeded episode with frames and pad images, for videos;
- ``seed_permutation_test``: the exact one-sided test on per-seed success rates;
- ``check_wilson_interval``: the exercise, against ``evaluation.wilson_interval``.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
from pathlib import Path

import numpy as np

from tactile_tutorial.evaluation import wilson_interval
from tactile_tutorial.exercises._check import _report
from tactile_tutorial.grasp_env import PHASES, TactileGraspEnv

ARMS = ("touch", "no_touch")
RECENTER, GRASP = PHASES.index("recenter"), PHASES.index("grasp")


def sha256(path: str | Path) -> str:
    """Hex sha256 of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def load_runs(checkpoints: str | Path) -> tuple[dict, dict]:
    """``(results, cards)`` from a folder written by ``python -m tactile_tutorial reproduce``.

    ``cards[arm][seed]`` is the run's model card plus ``"dir"`` (its folder). Raises ``FileNotFoundError``
    naming what is missing (no ``results.json``, a seed of ``results["seeds"]`` without its run, card or
    checkpoint) and ``ValueError`` when a checkpoint's sha256 differs from its card's (the file changed after
    it was evaluated): nothing is skipped silently.
    """
    out = Path(checkpoints)
    how = f"run `python -m tactile_tutorial reproduce --out {out}` (or `results --out {out}` if it holds runs)"
    results_path = out / "results.json"
    if not results_path.exists():
        raise FileNotFoundError(f"{results_path} does not exist: {how}")
    results = json.loads(results_path.read_text())
    cards: dict = {arm: {} for arm in ARMS}
    missing = []
    for arm in ARMS:
        for seed in results["seeds"]:
            run = out / f"{arm}_seed{seed}"
            for name in ("best.zip", "model_card.json"):
                if not (run / name).exists():
                    missing.append(str(run / name))
            if (run / "model_card.json").exists():
                card = json.loads((run / "model_card.json").read_text())
                card["dir"] = run
                cards[arm][seed] = card
    if missing:
        raise FileNotFoundError(f"results.json lists seeds {results['seeds']} but these files are missing: "
                                f"{missing}; {how}")
    for arm in ARMS:
        for seed, card in cards[arm].items():
            if card["arm"] != arm or card["seed"] != seed:
                raise ValueError(f"{card['dir']}/model_card.json is for arm {card['arm']!r}, seed {card['seed']}, "
                                 f"not {arm!r}, seed {seed}")
            got = sha256(card["dir"] / card["checkpoint"])
            if got != card["sha256"]:
                raise ValueError(f"{card['dir'] / card['checkpoint']} has sha256 {got[:12]}... but its model card "
                                 f"was evaluated on {card['sha256'][:12]}...: the checkpoint changed after "
                                 f"evaluation; {how}")
    return results, cards


class ScriptedModel:
    """A scripted ``policy(obs, env) -> action`` with the ``predict`` method of an SB3 model."""

    def __init__(self, policy, env):
        self.policy, self.env = policy, env

    def predict(self, obs, deterministic: bool = True):
        return self.policy(obs, self.env), None


class DecisionRecorder:
    """``env`` for ``evaluate`` that also records, per episode, what happens at the decision point.

    Everything is forwarded to the wrapped env (the episodes are the same, bit for bit); after each step the
    recorder reads, without changing anything:

    - ``needed``: ``env.grasp_correction_to_truth()`` (x, y, z, yaw) at the first recenter step, the hand
      correction that would put the planned grasp on the object (the probe may have nudged it);
    - ``made``: ``env._hand_correction`` after the last recenter step, the correction the policy made;
    - ``success``: ``info["is_success"]`` at the end.

    ``records`` is a list of dicts with ``object``, ``seed``, ``needed``, ``made``, ``success``.
    """

    def __init__(self, env: TactileGraspEnv):
        self.env = env
        self.records: list[dict] = []
        self._decision = sum(env.phase_lengths[:RECENTER])
        self._after = sum(env.phase_lengths[:GRASP])

    def __getattr__(self, name):
        return getattr(self.env, name)

    def reset(self, *, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.records.append({"object": info["object"], "seed": seed, "needed": None, "made": None,
                             "success": None})
        self._check(self.records[-1])
        return obs, info

    def _check(self, record):
        if self.env._step == self._decision:
            record["needed"] = self.env.grasp_correction_to_truth()
        if self.env._step == self._after:
            record["made"] = self.env._hand_correction.copy()

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        record = self.records[-1]
        self._check(record)
        if terminated or truncated:
            record["success"] = bool(info["is_success"])
        return obs, reward, terminated, truncated, info

    def arrays(self, objects=None):
        """``(needed, made, success, names)`` as arrays over the complete records (of ``objects`` if given)."""
        keep = [r for r in self.records if r["made"] is not None and (objects is None or r["object"] in objects)]
        return (np.array([r["needed"] for r in keep]), np.array([r["made"] for r in keep]),
                np.array([r["success"] for r in keep]), [r["object"] for r in keep])


def record_episode(env: TactileGraspEnv, model, seed: int, object: str, pose_error=None) -> dict:
    """One deterministic episode of ``model`` (seed, object, optional forced pose error) with a frame and the
    three pads' force images at every step (``env`` needs ``render_mode="rgb_array"``).

    Every array has one entry after the reset and one after each step: ``frames`` (list of RGB), ``forces``
    ((steps + 1, 3, rows, cols) N), ``phase`` (the phase of the step that led there; 0 at the reset),
    ``correction`` (``env._hand_correction``, (steps + 1, 4)), ``height`` (object above its rest, m). Also
    ``success``, ``pose_error``, and the ``needed``/``made`` corrections as ``DecisionRecorder`` defines them.
    """
    recorder = DecisionRecorder(env)
    options = {"object": object}
    if pose_error is not None:
        options["pose_error"] = list(pose_error)
    obs, info = recorder.reset(seed=seed, options=options)
    frames, forces, phase = [env.render()], [env.pad_forces()], [0]
    correction, height = [env._hand_correction.copy()], [env.object_height()]
    done = False
    while not done:
        phase.append(int(env.phase_of_step[env._step]))
        action, _ = model.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = recorder.step(action)
        frames.append(env.render())
        forces.append(env.pad_forces())
        correction.append(env._hand_correction.copy())
        height.append(env.object_height())
        done = terminated or truncated
    record = recorder.records[-1]
    return {"frames": frames, "forces": np.array(forces), "phase": np.array(phase), "success": record["success"],
            "correction": np.array(correction), "height": np.array(height), "pose_error": info["pose_error"],
            "needed": record["needed"], "made": record["made"]}


def fit_line(x, y) -> dict:
    """Least-squares ``y = slope x + intercept`` and Pearson's correlation ``r`` (nan if x or y is constant)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    slope, intercept = np.polyfit(x, y, 1) if np.ptp(x) > 0 else (np.nan, np.nan)
    r = np.corrcoef(x, y)[0, 1] if np.std(x) > 0 and np.std(y) > 0 else np.nan
    return {"slope": float(slope), "intercept": float(intercept), "r": float(r)}


def seed_permutation_test(rates_a, rates_b) -> float:
    """Exact one-sided p-value that arm a's per-seed rates beat arm b's by chance (difference of means).

    Under the null hypothesis the arm labels are exchangeable across the trained seeds; the p-value is the
    fraction of the ``C(n_a + n_b, n_a)`` relabellings whose difference is at least the observed one. With
    3 seeds per arm the smallest possible p is 1/20 = 0.05: seeds, not trials, limit what can be claimed
    about *training* with touch.
    """
    a, b = np.asarray(rates_a, dtype=float), np.asarray(rates_b, dtype=float)
    pooled = np.concatenate([a, b])
    observed = a.mean() - b.mean()
    count = total = 0
    for picks in itertools.combinations(range(len(pooled)), len(a)):
        mask = np.zeros(len(pooled), dtype=bool)
        mask[list(picks)] = True
        total += 1
        count += pooled[mask].mean() - pooled[~mask].mean() >= observed - 1e-12
    return count / total


# ------------------------------------------------------------------------------------------------ exercise
def wilson_interval_reference(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The reference: ``tactile_tutorial.evaluation.wilson_interval``."""
    return wilson_interval(successes, n, z)


def _wald(successes, n, z=1.959964):
    p = successes / n
    half = z * math.sqrt(p * (1 - p) / n)
    return p - half, p + half


def check_wilson_interval(fn) -> bool:
    """Compare ``fn(successes, n, z)`` with ``evaluation.wilson_interval`` near 0 %, 50 % and 100 % and at
    several n and z; says so when the answer is the Wald interval instead."""
    cases = [(0, 10, 1.959964), (10, 10, 1.959964), (100, 100, 1.959964), (0, 100, 1.959964),
             (5, 10, 1.959964), (93, 100, 1.959964), (1, 3, 1.959964), (250, 300, 1.959964),
             (97, 100, 2.575829), (40, 50, 1.0)]
    failures = []
    for k, n, z in cases:
        want = wilson_interval(k, n, z)
        try:
            got = tuple(float(v) for v in fn(k, n, z))
        except Exception as exc:  # the reader's code may raise anything; report it, do not crash
            failures.append(f"wilson_interval({k}, {n}, z={z:g}) raised {type(exc).__name__}: {exc}")
            continue
        if len(got) != 2 or not np.allclose(got, want, rtol=1e-6, atol=1e-9):
            hint = ""
            if len(got) == 2 and np.allclose(got, _wald(k, n, z), atol=1e-9):
                hint = " (that is the Wald interval p +/- z sqrt(p(1-p)/n): it collapses to a point at 0 and n)"
            elif len(got) == 2 and np.allclose(got, wilson_interval(k, n, 1.959964), atol=1e-9):
                hint = " (use the z you are given, not always 1.96)"
            failures.append(f"wilson_interval({k}, {n}, z={z:g}) returned ({got[0]:.4f}, {got[-1]:.4f}), "
                            f"expected ({want[0]:.4f}, {want[1]:.4f}){hint}")
    return _report("wilson_interval", failures)
