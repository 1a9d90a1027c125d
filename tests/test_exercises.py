"""Every exercise checker passes its reference solution and rejects the mistakes a student makes.

For each checker in ``tactile_tutorial.exercises``: the reference returns True; each plausible wrong solution
returns False and prints what is wrong; a solution that raises, returns None or returns something that is not
the kind of value asked for returns False without the checker itself raising.
"""
import math

import mujoco
import numpy as np
import pytest

import tactile_tutorial  # noqa: F401  (first: it picks the OpenGL backend before mujoco is used)
from tactile_tutorial.touch.constraints import solref_to_bk
from tactile_tutorial.exercises import (affinity, friction, hand, ppo, reward, sensor_designs, setup, slide_joint,
                                        stats, taxel_array, where_touch_pays)
from tactile_tutorial.grasp.objects import VOLUMES


def _raises(*args, **kwargs):
    raise RuntimeError("not written yet")


def _returns_none(*args, **kwargs):
    return None


def _returns_text(*args, **kwargs):
    return "42"


def _returns_empty(*args, **kwargs):
    return ()


def _returns_words(*args, **kwargs):
    return "TODO"


def _returns_nan(*args, **kwargs):
    return float("nan")


# ------------------------------------------------------------------------- 00: total_touch_force
def _touch(model):
    return model.sensor_type == mujoco.mjtSensor.mjSENS_TOUCH


def _first_contiguous(model, data):
    adr = model.sensor_adr[_touch(model)]
    return float(data.sensordata[adr[0]:adr[0] + len(adr)].sum()) if len(adr) else 0.0


SETUP_WRONG = {
    "sum of all sensordata": lambda m, d: float(d.sensordata.sum()),
    "sensordata indexed by sensor number, not sensor_adr":
        lambda m, d: float(d.sensordata[np.flatnonzero(_touch(m))].sum()),
    "the first n_touch entries of sensordata": lambda m, d: float(d.sensordata[:_touch(m).sum()].sum()),
    "one contiguous run from the first touch address": _first_contiguous,
    "only the first 3x3 pad (9 sensors)": lambda m, d: float(d.sensordata[m.sensor_adr[_touch(m)][:9]].sum()),
    "the number of touch sensors": lambda m, d: float(_touch(m).sum()),
    "force sensors instead of touch sensors":
        lambda m, d: float(d.sensordata[m.sensor_adr[m.sensor_type == mujoco.mjtSensor.mjSENS_FORCE]].sum()),
}


# ------------------------------------------------------------------------------- 01: predict_a1
def _a1(a0, v, r, b, k, d):
    return (1 - d) * a0 - d * (b * v + k * r)


def _no_refsafe(a0, v, r, solref, solimp, dt):
    return _a1(a0, v, r, *solref_to_bk(solref, solimp, r, dt, refsafe=False))


def _k_without_d(a0, v, r, solref, solimp, dt):
    b, k, d = solref_to_bk(solref, solimp, r, dt)
    return _a1(a0, v, r, b, k / d, d)


def _b_without_dmax(a0, v, r, solref, solimp, dt):
    b, k, d = solref_to_bk(solref, solimp, r, dt)
    return _a1(a0, v, r, b * solimp[1], k, d)


def _negative_solref_as_timeconst(a0, v, r, solref, solimp, dt):
    return _a1(a0, v, r, *solref_to_bk(tuple(abs(x) for x in solref), solimp, r, dt))


SLIDE_WRONG = {
    "a_ref with the wrong sign": lambda a0, v, r, sr, si, dt: (
        (1 - (d := solref_to_bk(sr, si, r, dt))[2]) * a0 + d[2] * (d[0] * v + d[1] * r)),
    "no constraint: a1 = a0": lambda a0, v, r, sr, si, dt: a0,
    "d = dmax whatever the penetration": lambda a0, v, r, sr, si, dt: _a1(
        a0, v, r, *solref_to_bk(sr, si, r, dt)[:2], si[1]),
    "d = dmin whatever the penetration": lambda a0, v, r, sr, si, dt: _a1(
        a0, v, r, *solref_to_bk(sr, si, r, dt)[:2], si[0]),
    "no refsafe clamp of the time constant": _no_refsafe,
    "k without the factor d": _k_without_d,
    "b without the 1 / dmax": _b_without_dmax,
    "the direct (negative) solref read as (timeconst, dampratio)": _negative_solref_as_timeconst,
    "|r| instead of r in a_ref": lambda a0, v, r, sr, si, dt: _a1(a0, v, abs(r), *solref_to_bk(sr, si, r, dt)),
    "the impedance at r / 2 (width read as a full width)": lambda a0, v, r, sr, si, dt: _a1(
        a0, v, r, *solref_to_bk(sr, si, r / 2, dt)),
}


# ------------------------------------------------------------------------------ 02: choose_masks
def _masks(**changes):
    masks = affinity.choose_masks_solution()
    masks.update(changes)
    return lambda: masks


AFFINITY_WRONG = {
    "everything (1, 1)": lambda: {kind: (1, 1) for kind in affinity.KINDS},
    "taxels as solid as fingers": _masks(taxel=(1, 1)),
    "the table listens to the taxels' bit": _masks(table=(1, 3)),
    "objects do not listen to each other": _masks(object=(1, 2)),
    "the indenter listens to its own bit": _masks(indenter=(4, 4)),
    "the indenter emits the solid bit": _masks(indenter=(5, 0)),
    "taxels do not listen to the indenter": _masks(taxel=(2, 0)),
    "fingers pass through each other": _masks(finger=(1, 0)),
    "a kind missing": lambda: {k: v for k, v in affinity.choose_masks_solution().items() if k != "indenter"},
    "float masks": lambda: {k: (float(a), float(b)) for k, (a, b) in affinity.choose_masks_solution().items()},
    "bools for masks": lambda: {k: (True, True) for k in affinity.KINDS},
    "a single number per kind": lambda: {k: 1 for k in affinity.KINDS},
    "a list of pairs, not a dict": lambda: list(affinity.choose_masks_solution().values()),
    "a negative mask": _masks(table=(-1, 1)),
}


# -------------------------------------------------------------------------- 03: incline_acceleration
def _sliding(theta, mu, g=9.81):
    return g * (np.sin(theta) - mu * np.cos(theta))


FRICTION_WRONG = {
    "no sticking: always g (sin - mu cos)": _sliding,
    "no friction: g sin": lambda theta, mu, g=9.81: g * np.sin(theta),
    "sin and cos swapped": lambda theta, mu, g=9.81: (
        0.0 if np.tan(theta) <= mu else g * (np.cos(theta) - mu * np.sin(theta))),
    "friction mu g instead of mu g cos": lambda theta, mu, g=9.81: (
        0.0 if np.tan(theta) <= mu else g * (np.sin(theta) - mu)),
    "theta read as degrees": lambda theta, mu, g=9.81: (
        0.0 if np.tan(np.radians(theta)) <= mu else _sliding(np.radians(theta), mu, g)),
    "g ignored (always 9.81)": lambda theta, mu, g=9.81: 0.0 if np.tan(theta) <= mu else _sliding(theta, mu),
    "onset at sin(theta) <= mu": lambda theta, mu, g=9.81: 0.0 if np.sin(theta) <= mu else _sliding(theta, mu, g),
    "an array, not a number": lambda theta, mu, g=9.81: np.array([friction.incline_acceleration_reference(
        theta, mu, g)] * 2),
}


# -------------------------------------------------------------------------- 04: contact_covariance
def _grid(image, pitch):
    rows, cols = image.shape
    y, x = np.meshgrid((np.arange(rows) - (rows - 1) / 2) * pitch, (np.arange(cols) - (cols - 1) / 2) * pitch,
                       indexing="ij")
    return x, y


def _cov(image, pitch, centre=True, normalise=True, swap=False, sxy_sign=1.0, weights=None):
    image = np.asarray(image, dtype=float)
    x, y = _grid(image, pitch)
    if swap:
        x, y = y, x
    w = image if weights is None else weights(image)
    if normalise:
        w = w / w.sum()
    mx, my = ((w * x).sum(), (w * y).sum()) if centre else (0.0, 0.0)
    dx, dy = x - mx, y - my
    sxy = sxy_sign * (w * dx * dy).sum()
    return np.array([[(w * dx * dx).sum(), sxy], [sxy, (w * dy * dy).sum()]])


TAXEL_WRONG = {
    "x and y swapped": lambda im, p: _cov(im, p, swap=True),
    "no centroid subtraction": lambda im, p: _cov(im, p, centre=False),
    "forces not normalised": lambda im, p: _cov(im, p, normalise=False),
    "Sxy with the wrong sign": lambda im, p: _cov(im, p, sxy_sign=-1.0),
    "Sxy left out": lambda im, p: np.diag(np.diag(_cov(im, p))),
    "unweighted (every pressed taxel counts 1)": lambda im, p: _cov(im, p, weights=lambda i: (i > 0) * 1.0),
    "in taxel units (pitch ignored)": lambda im, p: _cov(im, 1.0),
    "np.cov with its default ddof=1": lambda im, p: np.cov(np.stack([c.ravel() for c in _grid(np.asarray(im), p)]),
                                                          aweights=np.asarray(im).ravel()),
    "only the diagonal, as a vector": lambda im, p: np.diag(_cov(im, p)),
}


# ----------------------------------------------------------------------------------- 05: geom_volume
def _volume(geom, size, **overrides):
    return float(overrides.get(geom, VOLUMES[geom])(size))


HAND_WRONG = {
    "sizes read as full sizes": lambda g, s: _volume(g, s, box=lambda s: s[0] * s[1] * s[2],
                                                     cylinder=lambda s: np.pi * s[0] ** 2 * s[1],
                                                     capsule=lambda s: np.pi * s[0] ** 2 * s[1] + 4 / 3 * np.pi
                                                     * s[0] ** 3),
    "a capsule without its caps": lambda g, s: _volume(g, s, capsule=VOLUMES["cylinder"]),
    "a capsule with two whole spheres": lambda g, s: _volume(
        g, s, capsule=lambda s: np.pi * s[0] ** 2 * 2 * s[1] + 8 / 3 * np.pi * s[0] ** 3),
    "a cylinder of length size[1]": lambda g, s: _volume(g, s, cylinder=lambda s: np.pi * s[0] ** 2 * s[1]),
    "an ellipsoid as a sphere of radius size[0]": lambda g, s: _volume(
        g, s, ellipsoid=lambda s: 4 / 3 * np.pi * s[0] ** 3),
    "a box of half-sizes used as sides": lambda g, s: _volume(g, s, box=lambda s: s[0] * s[1] * s[2]),
    "a sphere with 4 pi r^2": lambda g, s: _volume(g, s, sphere=lambda s: 4 * np.pi * s[0] ** 2),
    "in cm^3": lambda g, s: 1e6 * _volume(g, s),
}


# ------------------------------------------------------------------------------ 06: contact_term
T = reward.CONTACT_THRESHOLD


def _pad_sums(forces):
    return np.asarray(forces, dtype=float).sum(axis=(1, 2))


REWARD_WRONG = {
    "single taxels thresholded (any taxel above)": lambda f, b: float(b * np.count_nonzero(
        (np.asarray(f) > T).any(axis=(1, 2)))),
    "at the threshold counts (>=)": lambda f, b: float(b * np.count_nonzero(_pad_sums(f) >= T)),
    "taxels counted, not fingertips": lambda f, b: float(b * np.count_nonzero(np.asarray(f) > T)),
    "one sum over all pads": lambda f, b: float(b * (np.asarray(f).sum() > T)),
    "beta left out": lambda f, b: float(np.count_nonzero(_pad_sums(f) > T)),
    "mean over a pad's taxels, not sum": lambda f, b: float(b * np.count_nonzero(
        np.asarray(f).mean(axis=(1, 2)) > T)),
    "any force at all counts": lambda f, b: float(b * np.count_nonzero(_pad_sums(f) > 0)),
    "per-pad contact flags, not their count": lambda f, b: b * (_pad_sums(f) > T).astype(float),
    "the summed force, not the count": lambda f, b: float(b * _pad_sums(f)[_pad_sums(f) > T].sum()),
}


# ------------------------------------------------------------------------- 07: clipped_surrogate
def _clip(r, eps):
    return np.clip(r, 1 - eps, 1 + eps)


PPO_WRONG = {
    "no min (clipped term only)": lambda r, a, eps: float(np.mean(_clip(r, eps) * a)),
    "no clip": lambda r, a, eps: float(np.mean(r * a)),
    "max instead of min": lambda r, a, eps: float(np.mean(np.maximum(r * a, _clip(r, eps) * a))),
    "eps fixed at 0.2": lambda r, a, eps: float(np.mean(np.minimum(r * a, _clip(r, 0.2) * a))),
    "the loss (minus the objective)": lambda r, a, eps: -float(np.mean(np.minimum(r * a, _clip(r, eps) * a))),
    "sum, not mean": lambda r, a, eps: float(np.sum(np.minimum(r * a, _clip(r, eps) * a))),
    "the advantage clipped, not the ratio": lambda r, a, eps: float(np.mean(np.minimum(r * a, r * _clip(a, eps)))),
    "per-sample values, not their mean": lambda r, a, eps: np.minimum(r * a, _clip(r, eps) * a),
    "clip to [eps, 1 + eps]": lambda r, a, eps: float(np.mean(np.minimum(r * a, np.clip(r, eps, 1 + eps) * a))),
    "a complex number": lambda r, a, eps: complex(ppo.clipped_surrogate_reference(r, a, eps), 1.0),
    "a dict": lambda r, a, eps: {"objective": ppo.clipped_surrogate_reference(r, a, eps)},
}


# ---------------------------------------------------------------------------- 08: wilson_interval
def _wald(k, n, z):
    p = k / n
    half = z * math.sqrt(p * (1 - p) / n)
    return p - half, p + half


STATS_WRONG = {
    "the Wald interval": _wald,
    "z fixed at 1.96": lambda k, n, z: stats.wilson_interval_reference(k, n),
    "Wilson without the z^2 / 4n^2 term": lambda k, n, z: (
        (c := (k / n + z * z / (2 * n)) / (1 + z * z / n)) - (h := z * math.sqrt(k / n * (1 - k / n) / n)
                                                               / (1 + z * z / n)), c + h),
    "Wilson without the 1 / (1 + z^2 / n)": lambda k, n, z: (
        (c := k / n + z * z / (2 * n)) - (h := z * math.sqrt(k / n * (1 - k / n) / n + z * z / (4 * n * n))),
        c + h),
    "Agresti-Coull": lambda k, n, z: (
        (p := (k + z * z / 2) / (m := n + z * z)) - (h := z * math.sqrt(p * (1 - p) / m)), p + h),
    "the Wald interval clipped to [0, 1]": lambda k, n, z: (max(0.0, _wald(k, n, z)[0]), min(1.0, _wald(k, n, z)[1])),
    "(centre, half-width) instead of (low, high)": lambda k, n, z: (
        sum(stats.wilson_interval_reference(k, n, z)) / 2,
        np.diff(stats.wilson_interval_reference(k, n, z))[0] / 2),
    "in percent": lambda k, n, z: tuple(100 * v for v in stats.wilson_interval_reference(k, n, z)),
    "(high, low)": lambda k, n, z: stats.wilson_interval_reference(k, n, z)[::-1],
    "three numbers": lambda k, n, z: (*stats.wilson_interval_reference(k, n, z), 0.95),
    "one number": lambda k, n, z: (stats.wilson_interval_reference(k, n, z)[0],),
}


# ----------------------------------------------------------------------------------------- table
def _reward_reference(forces, beta=1.0):
    return reward.contact_term_reference(forces, beta)


PATCH_WRONG = {
    "Hertz's cube root": lambda F, k, p, R: (3 * F * R / (4 * k / p**2)) ** (1 / 3),
    "the stiffness as the modulus": lambda F, k, p, R: (4 * R * F / (math.pi * k)) ** 0.25,
    "a square root": lambda F, k, p, R: (4 * R * F / (math.pi * k / p**2)) ** 0.5,
    "the sink depth, not the radius": lambda F, k, p, R: math.sqrt(F / (math.pi * k / p**2 * R)),
    "the right radius, as text": lambda F, k, p, R: str(sensor_designs.patch_radius_reference(F, k, p, R)),
    "the right radius, in a list": lambda F, k, p, R: [sensor_designs.patch_radius_reference(F, k, p, R)],
}
def _nearest_level(levels, success, target):
    below = [x for x, y in zip(levels, success) if y <= target]
    return below[0] if below else None


def _last_crossing(levels, success, target):
    found = None
    for (x0, y0), (x1, y1) in zip(zip(levels, success), zip(levels[1:], success[1:])):
        if y0 > target >= y1:
            found = x0 + (y0 - target) / (y0 - y1) * (x1 - x0)
    return found if found is not None or success[0] > target else levels[0]


def _strictly_below(levels, success, target):
    if success[0] < target:
        return levels[0]
    for (x0, y0), (x1, y1) in zip(zip(levels, success), zip(levels[1:], success[1:])):
        if y1 < target:
            return x0 + (y0 - target) / (y0 - y1) * (x1 - x0)
    return None


CROSSING_WRONG = {
    "the nearest level at or below, no interpolation": _nearest_level,
    "the last crossing, not the first": _last_crossing,
    "strictly below the target": _strictly_below,
    "the last level when it never falls": lambda levels, success, target: where_touch_pays.crossing_reference(
        levels, success, target) or levels[-1],
    "rounded to 2 decimals": lambda levels, success, target: None if (
        r := where_touch_pays.crossing_reference(levels, success, target)) is None else round(r, 2),
    "the crossing as text": lambda levels, success, target: str(where_touch_pays.crossing_reference(
        levels, success, target)),
}
CHECKERS = {
    "setup": (setup.check_total_touch_force, setup.total_touch_force_solution, SETUP_WRONG),
    "slide_joint": (slide_joint.check_predict_a1, slide_joint.predict_a1_solution, SLIDE_WRONG),
    "affinity": (affinity.check_choose_masks, affinity.choose_masks_solution, AFFINITY_WRONG),
    "friction": (friction.check_incline_acceleration, friction.incline_acceleration_reference, FRICTION_WRONG),
    "taxel_array": (taxel_array.check_contact_covariance, taxel_array.contact_covariance_reference, TAXEL_WRONG),
    "hand": (hand.check_geom_volume, hand.geom_volume_reference, HAND_WRONG),
    "reward": (reward.check_contact_term, _reward_reference, REWARD_WRONG),
    "ppo": (ppo.check_clipped_surrogate, ppo.clipped_surrogate_reference, PPO_WRONG),
    "stats": (stats.check_wilson_interval, stats.wilson_interval_reference, STATS_WRONG),
    "sensor_designs": (sensor_designs.check_patch_radius, sensor_designs.patch_radius_reference, PATCH_WRONG),
    "where_touch_pays": (where_touch_pays.check_crossing, where_touch_pays.crossing_reference, CROSSING_WRONG),
}
BROKEN = {"raises": _raises, "returns None": _returns_none, "returns text": _returns_text,
          "returns an empty tuple": _returns_empty, "returns words": _returns_words, "returns NaN": _returns_nan}


def test_every_checker_is_in_the_table():
    import pkgutil
    import tactile_tutorial.exercises as package

    modules = {m.name for m in pkgutil.iter_modules(package.__path__)} - {"checking"}  # checking: what checkers share
    assert modules == set(CHECKERS), "a checker module without wrong solutions in this test (or a stale entry)"
    for name, (check, _, wrong) in CHECKERS.items():
        module = __import__(f"tactile_tutorial.exercises.{name}", fromlist=["_"])
        checks = {n for n in dir(module) if n.startswith("check_")}
        assert checks == {check.__name__}, f"{name}: checkers {checks}, the table tests {check.__name__}"
        assert len(wrong) >= 3, f"{name}: at least 3 wrong solutions"


@pytest.mark.parametrize("name", CHECKERS)
def test_reference_passes(name, capsys):
    check, reference, _ = CHECKERS[name]
    assert check(reference) is True
    assert "correct" in capsys.readouterr().out


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # numpy on a wrong formula (0 / 0 for one taxel)
@pytest.mark.parametrize("name, mistake", [(name, mistake) for name, (_, _, wrong) in CHECKERS.items()
                                           for mistake in wrong])
def test_wrong_solution_fails_with_a_message(name, mistake, capsys):
    check, _, wrong = CHECKERS[name]
    assert check(wrong[mistake]) is False, f"{name} accepted the wrong solution '{mistake}'"
    out = capsys.readouterr().out
    assert "not yet" in out and len(out.strip()) > 40, out


@pytest.mark.parametrize("name, broken", [(name, broken) for name in CHECKERS for broken in BROKEN])
def test_broken_solution_fails_without_raising(name, broken, capsys):
    check = CHECKERS[name][0]
    assert check(BROKEN[broken]) is False
    assert "not yet" in capsys.readouterr().out


# ----------------------------------------------------------------------------- targeted hints
HINTS = [
    ("setup", "sensordata indexed by sensor number, not sensor_adr", "sensor_adr"),
    ("setup", "sum of all sensordata", "ALL sensordata"),
    ("taxel_array", "x and y swapped", "swapped"),
    ("taxel_array", "Sxy with the wrong sign", "check Sxy"),
    ("hand", "sizes read as full sizes", "half-sizes"),
    ("hand", "a capsule without its caps", "caps"),
    ("reward", "single taxels thresholded (any taxel above)", "each pad's total"),
    ("reward", "at the threshold counts (>=)", "strictly above"),
    ("reward", "taxels counted, not fingertips", "fingertips, not taxels"),
    ("reward", "one sum over all pads", "not over all pads"),
    ("ppo", "no min (clipped term only)", "take the min"),
    ("ppo", "no clip", "clip the ratio"),
    ("stats", "the Wald interval", "Wald"),
    ("stats", "z fixed at 1.96", "the z you are given"),
    ("where_touch_pays", "the nearest level at or below, no interpolation", "interpolate linearly"),
    ("where_touch_pays", "the last crossing, not the first", "the *first* time"),
    ("where_touch_pays", "the last level when it never falls", "return None"),
    ("where_touch_pays", "strictly below the target", "at or below"),
    ("where_touch_pays", "rounded to 2 decimals", "not rounded"),
    ("where_touch_pays", "the crossing as text", "expected one number"),
    ("sensor_designs", "the right radius, as text", "expected one number"),
]


def test_a_checkers_message_shows_numbers_without_float_noise(capsys):
    assert where_touch_pays.check_crossing(lambda levels, success, target: 0.1 + 0.2) is False
    out = capsys.readouterr().out
    assert "returned 0.3," in out and "0.30000000000000004" not in out


@pytest.mark.parametrize("name, mistake, hint", HINTS)
def test_wrong_solution_gets_its_hint(name, mistake, hint, capsys):
    check, _, wrong = CHECKERS[name]
    assert check(wrong[mistake]) is False
    assert hint in capsys.readouterr().out


def test_setup_cases_separate_sensor_number_from_address():
    """Issue 11: a multi-number sensor comes before the touch sensors, so sensor i's output is not at i."""
    separated = False
    for _, model, _ in setup._cases():
        touch = np.flatnonzero(_touch(model))
        separated |= len(touch) > 0 and not np.array_equal(model.sensor_adr[touch], touch)
    assert separated


def test_contact_term_episode_uses_the_logged_term(capsys):
    """Given an episode, the checker compares with the env's logged contact term, step by step."""
    forces = np.zeros((2, 3, 3, 3))
    forces[1, 0] = 0.1
    assert reward.check_contact_term(_reward_reference, episode_forces=forces, episode_contact=[0.0, 1.0])
    assert not reward.check_contact_term(_reward_reference, episode_forces=forces, episode_contact=[0.0, 2.0])
    assert "step 1" in capsys.readouterr().out

