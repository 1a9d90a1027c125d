"""The paper's soft-constraint equation, computed from MuJoCo's own arrays.

MuJoCo makes every contact and joint limit a *soft* constraint. Along a constraint row, the acceleration
after the constraint force, ``a1``, relates to the acceleration without it, ``a0``, by

    a1 + d (b v + k r) = (1 - d) a0,        a_ref = -b v - k r,

i.e. ``a1 = (1 - d) a0 + d a_ref``: the constraint pulls the motion from where it would go (``a0``) towards a
virtual spring-damper (``a_ref``), with the impedance ``d`` in (0, 1) saying how hard. ``solref`` sets the
spring (``b``, ``k``) and ``solimp`` the impedance ``d`` as a function of the penetration ``r``.

Two details that trip people up (both checked in notebook 01):

- MuJoCo stores ``K = 1 / (dmax^2 timeconst^2 dampratio^2)`` in ``efc_KBIP[:, 0]``; the ``k`` of the equation
  is ``d * K``, as in MuJoCo's documentation. Using the stored ``K`` as ``k`` leaves a ~13 % mismatch.
- MuJoCo does not solve the equation with the exact inverse inertia along the row, ``A = J M^-1 J^T``: its
  regulariser is ``R = (1 - d) / d * Ahat`` with ``Ahat = efc_diagA``, an estimate built once from
  ``body_invweight0`` / ``dof_invweight0`` at ``qpos0``. For a "simple" body (``model.body_simple``, e.g. a
  taxel built by ``pads.py``) that estimate is ``1 / mass`` and ignores joint armature, so armature makes
  ``Ahat > A`` and the contact softer than its ``solimp``. The equation holds exactly (~1e-16) when
  ``Ahat == A`` (for a taxel: no armature) and the row is decoupled from the others (one frictionless contact,
  or a single joint limit).
  Otherwise the exact statements are ``a1 = a0 + A f`` with ``f = efc_force`` and, for a decoupled row, the
  paper's equation with the *effective* impedance ``d_eff = A / (A + R)`` (``exact_impedance``). For
  ``Ahat == A``, ``d_eff == d``.

A slide-joint taxel's own spring (``stiffness``, ``damping`` of the joint) is *not* a constraint: it is a
passive force, already inside ``a0``. The equation describes how the taxel meets the object and its travel
limit.
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from tactile_tutorial.checks import check_array, check_flag, check_model_data, check_number
from tactile_tutorial.touch.pads import check_solimp, check_solref, check_timestep


def impedance(r, solimp) -> np.ndarray:
    """MuJoCo's impedance ``d(r)`` for penetration ``r`` (m), from ``solimp = (dmin, dmax, width, mid, power)``.

    ``d`` rises from ``dmin`` at zero penetration to ``dmax`` at ``|r| >= width`` along a sigmoid made of two
    power curves that meet at ``midpoint``.
    """
    check_solimp("impedance: solimp", solimp, rising=False)
    dmin, dmax, width, mid, power = solimp
    x = np.clip(np.abs(check_array("impedance: r", r, what="penetrations (m)")) / width, 0.0, 1.0)
    if power == 1:
        y = x
    else:
        y = np.where(
            x <= mid,
            x**power / mid ** (power - 1),
            1 - (1 - x) ** power / (1 - mid) ** (power - 1),
        )
    return dmin + y * (dmax - dmin)


def solref_to_bk(solref, solimp, r, timestep: float, refsafe: bool = True) -> tuple[float, float, float]:
    """``(b, k, d)`` of the virtual spring-damper for one constraint row, as MuJoCo computes them.

    - Positive ``solref = (timeconst, dampratio)``: ``b = 2 / (dmax timeconst)``,
      ``k = d / (dmax^2 timeconst^2 dampratio^2)``. With ``refsafe`` (MuJoCo's default) the time constant
      is raised to at least ``2 * timestep``: a spring faster than the integrator can follow would explode.
    - Negative ``solref = (-stiffness, -damping)``: ``b = damping / dmax``, ``k = d stiffness / dmax^2``.
    """
    check_number("solref_to_bk: r", r)
    check_timestep("solref_to_bk: timestep", timestep)
    check_flag("solref_to_bk: refsafe", refsafe)
    check_solref("solref_to_bk: solref", solref)
    d = float(impedance(r, solimp))
    dmax = solimp[1]
    if solref[0] > 0:
        timeconst = max(solref[0], 2 * timestep) if refsafe else solref[0]
        dampratio = solref[1]
        b = 2 / (dmax * timeconst)
        stiff = 1 / (dmax**2 * timeconst**2 * dampratio**2)
    else:
        b = -solref[1] / dmax
        stiff = -solref[0] / dmax**2
    return b, d * stiff, d


@dataclass
class ConstraintDynamics:
    """One entry per active constraint row (``data.nefc`` rows) after ``mj_forward`` or ``mj_step``."""

    a1: np.ndarray
    """constrained acceleration along the row, ``J qacc``."""
    a0: np.ndarray
    """unconstrained acceleration along the row, ``J qacc_smooth``."""
    v: np.ndarray
    """velocity along the row, ``efc_vel``."""
    r: np.ndarray
    """residual (penetration), ``efc_pos - efc_margin``; MuJoCo's friction rows have ``r = 0``."""
    d: np.ndarray
    """impedance, ``efc_KBIP[:, 2]``."""
    b: np.ndarray
    """damping of the reference spring, ``efc_KBIP[:, 1]``."""
    k: np.ndarray
    """stiffness of the reference spring, ``d * efc_KBIP[:, 0]``."""
    aref: np.ndarray
    """reference acceleration as MuJoCo stored it, ``efc_aref``."""
    type: np.ndarray
    """``mjtConstraint`` of each row."""
    force: np.ndarray = None
    """constraint force along the row, ``efc_force``."""
    R: np.ndarray = None
    """MuJoCo's regulariser, ``efc_R = (1 - d) / d * efc_diagA``."""
    diagA: np.ndarray = None
    """MuJoCo's estimate of the row's inverse inertia ``(J M^-1 J^T)_ii``, ``efc_diagA``."""

    @property
    def lhs(self) -> np.ndarray:
        """``a1 + d (b v + k r)``."""
        return self.a1 + self.d * (self.b * self.v + self.k * self.r)

    @property
    def rhs(self) -> np.ndarray:
        """``(1 - d) a0``."""
        return (1 - self.d) * self.a0

    def relative_residual(self, d=None) -> np.ndarray:
        """``|lhs - rhs| / max(|a1|, |a0|)`` per row: ~1e-15 where the equation holds exactly.

        ``d`` replaces the impedance in the equation (e.g. ``exact_impedance(model, data)``); ``b`` and ``k``
        stay MuJoCo's, so ``a_ref = -b v - k r`` is unchanged.
        """
        if d is not None:
            d = check_array("relative_residual: d", d, what="impedances")
            if d.shape not in ((), self.d.shape):
                raise ValueError(f"relative_residual: d of shape {d.shape} is invalid: allowed: one impedance or "
                                 f"one per row, shape {self.d.shape}")
        d = self.d if d is None else d
        lhs = self.a1 + d * (self.b * self.v + self.k * self.r)
        rhs = (1 - d) * self.a0
        scale = np.maximum(np.maximum(np.abs(self.a1), np.abs(self.a0)), 1e-12)
        return np.abs(lhs - rhs) / scale


def constraint_dynamics(model: mujoco.MjModel, data: mujoco.MjData) -> ConstraintDynamics:
    """Evaluate both sides of the paper's equation for every active constraint row of ``data``.

    Call after ``mujoco.mj_forward`` (or a step followed by ``mj_forward``), so ``qacc`` and the ``efc_*``
    arrays describe the same state. Works with dense and sparse Jacobians.
    """
    check_model_data("constraint_dynamics", model, data)
    n = data.nefc
    a1 = np.zeros(n)
    a0 = np.zeros(n)
    if n:
        mujoco.mj_mulJacVec(model, data, a1, data.qacc)
        mujoco.mj_mulJacVec(model, data, a0, data.qacc_smooth)
    kbip = np.array(data.efc_KBIP[:n]).reshape(n, 4)
    d = kbip[:, 2]
    return ConstraintDynamics(
        a1=a1,
        a0=a0,
        v=np.array(data.efc_vel[:n]),
        r=np.array(data.efc_pos[:n]) - np.array(data.efc_margin[:n]),
        d=d,
        b=kbip[:, 1],
        k=d * kbip[:, 0],
        aref=np.array(data.efc_aref[:n]),
        type=np.array(data.efc_type[:n]),
        force=np.array(data.efc_force[:n]),
        R=np.array(data.efc_R[:n]),
        diagA=np.array(data.efc_diagA[:n]),
    )


def constraint_jacobian(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """The constraint Jacobian ``J`` as a dense ``(nefc, nv)`` array, for dense and sparse models alike."""
    check_model_data("constraint_jacobian", model, data)
    n, nv = data.nefc, model.nv
    jac = np.zeros((n, nv))
    if n:
        unit = np.zeros(nv)
        column = np.zeros(n)
        for i in range(nv):
            unit[:] = 0
            unit[i] = 1
            mujoco.mj_mulJacVec(model, data, column, unit)
            jac[:, i] = column
    return jac


def inverse_inertia(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """``A = J M^-1 J^T`` (``nefc x nefc``), exact, including joint armature; ``efc_diagA`` estimates its diagonal.

    Uses MuJoCo's factorised mass matrix (``mj_solveM``), so call it after ``mj_forward``.
    """
    check_model_data("inverse_inertia", model, data)
    jac = constraint_jacobian(model, data)
    if not jac.size:
        return np.zeros((data.nefc, data.nefc))
    minv_jt = np.zeros_like(jac)
    mujoco.mj_solveM(model, data, minv_jt, jac)  # rows of jac are vectors: M x = J_i
    return jac @ minv_jt.T


def exact_impedance(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """``d_eff = A_ii / (A_ii + R_i)`` per row: the impedance MuJoCo's solution actually realises.

    For a row decoupled from the others, ``a1 = (1 - d_eff) a0 + d_eff a_ref`` holds exactly; ``d_eff``
    equals MuJoCo's ``d`` only where ``efc_diagA`` equals the exact ``A_ii``.
    """
    check_model_data("exact_impedance", model, data)
    diag = np.diag(inverse_inertia(model, data))
    return diag / (diag + np.array(data.efc_R[: data.nefc]))


def force_residual(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """``|a1 - (a0 + A f)| / max(|a1|, |a0|)`` per row, with ``f = efc_force``: ~1e-15 for every row.

    This is what the constraint force does, exactly, for coupled rows too.
    """
    check_model_data("force_residual", model, data)
    cd = constraint_dynamics(model, data)
    predicted = cd.a0 + inverse_inertia(model, data) @ cd.force
    scale = np.maximum(np.maximum(np.abs(cd.a1), np.abs(cd.a0)), 1e-12)
    return np.abs(cd.a1 - predicted) / scale
