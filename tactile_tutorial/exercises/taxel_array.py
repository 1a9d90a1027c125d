"""Checker for notebook 04 (the taxel array): the contact's second moments from a tactile image."""
from __future__ import annotations

import numpy as np

from tactile_tutorial.exercises.checking import run_cases


def contact_covariance_reference(image, pitch: float = 1.0) -> np.ndarray:
    """Force-weighted 2x2 covariance of the taxel positions, ``[[Sxx, Sxy], [Sxy, Syy]]`` in units of ``pitch`` squared.

    Positions as in ``tt.force_centroid``: column ``j`` at ``x = (j - (cols - 1) / 2) * pitch``, row ``i``
    at ``y = (i - (rows - 1) / 2) * pitch``; weights are the taxel forces divided by their sum. Its
    eigenvectors are the contact's principal axes, its eigenvalues the squared spreads along them.
    """
    image = np.asarray(image, dtype=float)
    rows, cols = image.shape
    w = image / image.sum()
    y, x = np.meshgrid((np.arange(rows) - (rows - 1) / 2) * pitch,
                       (np.arange(cols) - (cols - 1) / 2) * pitch, indexing="ij")
    mx, my = (w * x).sum(), (w * y).sum()
    dx, dy = x - mx, y - my
    sxy = (w * dx * dy).sum()
    return np.array([[(w * dx * dx).sum(), sxy], [sxy, (w * dy * dy).sum()]])


def _cases():
    """Named (image, pitch) cases: each tests one thing a wrong answer tends to get wrong."""
    rng = np.random.default_rng(4)
    row_line = np.zeros((5, 5))
    row_line[2, :] = 1.0                       # spread along x only: Sxx > 0, Syy = 0
    column_line = row_line.T.copy()            # spread along y only: catches swapped x and y
    offset_pair = np.zeros((5, 7))
    offset_pair[1, 5], offset_pair[1, 6] = 2.0, 1.0   # off-centre: catches a missing centroid subtraction
    diagonal = np.eye(4) * 0.3                 # catches a missing or wrong-signed Sxy
    return {
        "a line along a row (pitch 1)": (row_line, 1.0),
        "a line along a column (pitch 4 mm)": (column_line, 0.004),
        "two unequal taxels off-centre on a 5x7 pad": (offset_pair, 0.004),
        "a diagonal line": (diagonal, 0.002),
        "a random 3x3 image": (rng.random((3, 3)), 0.004),
        "a random 6x4 image (not square)": (rng.random((6, 4)) ** 3, 0.005),
        "a single taxel (no spread)": (np.pad([[0.5]], 2), 0.004),
    }


def check_contact_covariance(fn) -> bool:
    """Compare ``fn(image, pitch)`` with the reference on lines, spots, a diagonal and random images."""
    def judge(name, args, got):
        image, pitch = args
        want = contact_covariance_reference(image, pitch)
        if got is None or isinstance(got, (str, bytes)):
            return f"returned {got!r}, expected a (2, 2) matrix"
        got = np.asarray(got, dtype=float)
        if got.shape != (2, 2):
            return f"returned shape {got.shape}, expected a (2, 2) matrix"
        if np.allclose(got, want, rtol=1e-6, atol=1e-12 * pitch**2):
            return None
        hint = ""
        if np.allclose(got[::-1, ::-1], want, rtol=1e-6, atol=1e-12 * pitch**2):
            hint = " (x and y swapped? x runs along columns j, y along rows i)"
        elif np.allclose(np.diag(got), np.diag(want), rtol=1e-6, atol=1e-12 * pitch**2):
            hint = " (the diagonal is right: check Sxy)"
        return (f"got {np.round(got / pitch**2, 4).tolist()} pitch^2, expected "
                f"{np.round(want / pitch**2, 4).tolist()} pitch^2{hint}")

    return run_cases("contact_covariance", _cases(),
                        lambda image, pitch: fn(image.copy(), pitch), judge)
