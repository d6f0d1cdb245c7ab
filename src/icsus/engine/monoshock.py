"""The rear monoshock's rising-rate linkage: its curves over the wheel travel and its checks.

The linkage (rocker and pull-rod, a four-bar) is derived in ``derivation/elements_monoshock.py``
and emitted as ``icsus_generated.monoshock``; the ``monoshock`` models carry it on the rear
swingarm. Here the curves are evaluated over the wheel travel (motion ratio, wheel rate), the
travel the unit's length range allows is found, and a set whose linkage cannot assemble over
that travel is refused in one line naming the travel where the loop fails to close.

Conventions: ``psi`` is the rear swingarm's rotation relative to the chassis (rad, extension
positive); the wheel travel ``q2`` is the axle's rise towards the chassis, compression positive
(m), exact in the swingarm angle, ``l2 (sin alpha2 - sin(alpha2 + psi))``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import ParameterError

__all__ = [
    "UNIT_NAMES",
    "RANGE_NAMES",
    "uses_linkage",
    "Linkage",
    "linkage",
    "check_linkage",
    "static_unit_force",
    "static_wheel_rate",
]

#: The unit's rate and damping; the unit's length range (icsus.params.MONOSHOCK_RANGE_NAMES).
UNIT_NAMES = ("ms_k", "ms_c")
RANGE_NAMES = ("ms_lmin", "ms_lmax")
_STEPS = 400  # scan of the swingarm rotation for the closure, per direction
_PSI_MAX = math.pi / 2  # no swingarm turns a quarter turn relative to its chassis


def _generated():
    from .model import generated_module

    return generated_module("monoshock")


def point_names() -> tuple[str, ...]:
    """The linkage's point parameters, ``ms_xa`` ... ``ms_zd``."""
    return tuple(_generated().POINT_NAMES)


def uses_linkage(parameter_names) -> bool:
    """Whether a model's parameters include the linkage (a ``monoshock`` model)."""
    return "ms_xa" in tuple(parameter_names)


@functools.cache
def _mapped(n: int) -> ca.Function:
    return _generated().curves().map(n)


@dataclass(frozen=True)
class Linkage:
    """One set's linkage: the generated curves at its values.

    Attributes
    ----------
    values : tuple of float
        The generated ``curves`` parameters (``ms_k``, ``l2``, ``alpha2``, the points) in
        order; the unit's static force is passed per call.
    """

    values: tuple[float, ...]

    def curves(self, psi, unit_force: float = 0.0) -> dict[str, np.ndarray]:
        """Every curve (``CURVE_NAMES`` of the generated module) at the rotations ``psi``.

        Parameters
        ----------
        psi : array_like
            Swingarm rotations relative to the chassis, rad (extension positive).
        unit_force : float
            The unit's static force F_u0, N (enters the wheel rate only).
        """
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        p = np.tile(np.array([*self.values, float(unit_force)])[:, None], (1, psi.size))
        out = np.array(_mapped(psi.size)(psi[None, :], p))
        return dict(zip(_generated().CURVE_NAMES, out, strict=True))

    def at_travel(self, q, unit_force: float = 0.0) -> dict[str, np.ndarray]:
        """The curves at wheel travels ``q`` (m, compression positive) within the quarter turn."""
        l2, a2 = self.values[1], self.values[2]
        s = np.sin(a2) - np.asarray(q, dtype=float) / l2
        return self.curves(np.arcsin(np.clip(s, -1.0, 1.0)) - a2, unit_force)


def linkage(params: Mapping[str, float]) -> Linkage:
    """The :class:`Linkage` of a parameter set (it must hold ``ms_k``, ``l2``, ``alpha2`` and
    the points)."""
    names = _generated().PARAMETER_NAMES[:-1]
    missing = [n for n in names if n not in params]
    if missing:
        raise ParameterError(f"the monoshock linkage needs {', '.join(missing)}")
    return Linkage(tuple(float(params[n]) for n in names))


def _lengths(params: Mapping[str, float]) -> dict[str, float]:
    gen = _generated()
    out = np.array(gen.lengths()([float(params[n]) for n in gen.POINT_NAMES])).ravel()
    return dict(zip(gen.LENGTH_NAMES, out.tolist(), strict=True))


_LENGTH_WORDS = {
    "rocker": ("the rocker arm |QB|", "ms_xq/ms_zq and ms_xb/ms_zb"),
    "pull_rod": ("the pull-rod |AB|", "ms_xa/ms_za and ms_xb/ms_zb"),
    "unit": ("the unit |CD|", "ms_xc/ms_zc and ms_xd/ms_zd"),
}


def _closes(cb: np.ndarray) -> np.ndarray:
    return np.isfinite(cb) & (np.abs(cb) <= 1.0)


def _end(lk: Linkage, sign: int, target: float, where: str) -> float:
    """The rotation (sign -1: bump, +1: droop) at which the unit length reaches ``target``;
    refuses the travel where the loop stops closing first."""
    psi = sign * np.linspace(0.0, _PSI_MAX, _STEPS + 1)
    c = lk.curves(psi)
    ok = _closes(c["cos_beta"])
    lu = c["unit_length"]
    reached = (lu <= target) if sign < 0 else (lu >= target)
    first_bad = int(np.argmin(ok)) if not ok.all() else None
    first_hit = int(np.argmax(reached)) if reached.any() else None
    if first_bad is not None and (first_hit is None or first_bad <= first_hit):
        lo, hi = psi[first_bad - 1], psi[first_bad]  # closes at lo, not at hi: bisect
        for _ in range(60):
            mid = (lo + hi) / 2
            if _closes(lk.curves([mid])["cos_beta"])[0]:
                lo = mid
            else:
                hi = mid
        q = float(lk.curves([hi])["wheel_travel"][0])
        end = "bump" if sign < 0 else "droop"
        raise ParameterError(
            f"{where}the monoshock linkage does not assemble at rear wheel travel "
            f"q2 = {q:.4g} m (towards full {end}, before the unit reaches "
            f"{'ms_lmin' if sign < 0 else 'ms_lmax'} = {target:.4g} m): the pull-rod cannot reach the rocker"
        )
    if first_hit is None:
        raise ParameterError(
            f"{where}the monoshock unit never reaches {'ms_lmin' if sign < 0 else 'ms_lmax'} = "
            f"{target:.4g} m within a quarter turn of the swingarm"
        )
    lo, hi = psi[first_hit - 1], psi[first_hit]
    for _ in range(60):
        mid = (lo + hi) / 2
        if (lk.curves([mid])["unit_length"][0] - target) * sign >= 0:
            hi = mid
        else:
            lo = mid
    return float(hi)


@dataclass(frozen=True)
class Travel:
    """The linkage's travel: swingarm rotations and wheel travels at the unit's two ends.

    Attributes
    ----------
    psi_bump, psi_droop : float
        Rotations (rad) where the unit is at ``ms_lmin`` / ``ms_lmax``.
    bump, droop : float
        Wheel travel from static to those positions, m (both positive).
    """

    psi_bump: float
    psi_droop: float
    bump: float
    droop: float


def check_linkage(params: Mapping[str, float], where: str = "") -> Travel:
    """Refuse a linkage that cannot work over its travel; return that travel.

    Checked, in one line each: link lengths > 0; ``ms_lmin < ms_lmax`` with the static unit
    length between them; the loop closes at static and over the whole travel from the static
    position until the unit reaches ``ms_lmin`` (bump) and ``ms_lmax`` (droop), the message
    naming the wheel travel (m) where it stops closing; the unit shortens as the wheel rises
    (a motion ratio > 0 at static). ``where`` prefixes the messages (``"--set: "``).

    Raises
    ------
    ParameterError
    """
    values = {
        n: float(params[n])
        for n in (*_generated().PARAMETER_NAMES[:-1], *RANGE_NAMES)
        if n in params
    }
    missing = [n for n in RANGE_NAMES if n not in values]
    if missing:
        raise ParameterError(
            f"{where}the monoshock linkage needs {', '.join(missing)} (the unit's length range)"
        )
    return _check(tuple(sorted(values.items())), where)


@functools.lru_cache(maxsize=256)
def _check(items: tuple[tuple[str, float], ...], where: str) -> Travel:
    params = dict(items)
    for key, length in _lengths(params).items():
        if not length > 0.0:
            what, names = _LENGTH_WORDS[key]
            raise ParameterError(
                f"{where}{what} of the monoshock linkage is {length:.4g} m ({names} coincide): "
                "a link length must be > 0"
            )
    lmin, lmax = params["ms_lmin"], params["ms_lmax"]
    if not lmin < lmax:
        raise ParameterError(f"{where}ms_lmin = {lmin:.4g} m must be below ms_lmax = {lmax:.4g} m")
    lk = linkage(params)
    c0 = lk.curves([0.0])
    l0 = float(c0["unit_length"][0])
    if not lmin < l0 < lmax:
        raise ParameterError(
            f"{where}the monoshock unit's static length {l0:.4g} m lies outside "
            f"ms_lmin..ms_lmax = {lmin:.4g}..{lmax:.4g} m"
        )
    if not float(c0["motion_ratio"][0]) > 0.0:
        raise ParameterError(
            f"{where}the monoshock unit extends as the rear wheel rises (motion ratio "
            f"{float(c0['motion_ratio'][0]):.4g} at static): it cannot carry the load"
        )
    pb, pd = _end(lk, -1, lmin, where), _end(lk, +1, lmax, where)
    q = lk.curves([pb, pd])["wheel_travel"]
    return Travel(psi_bump=pb, psi_droop=pd, bump=float(q[0]), droop=float(-q[1]))


def static_unit_force(model, params: Mapping[str, float]) -> float:
    """The unit's static force F_u0 (N) of a ``monoshock`` model: its lever-tip preload F20 over
    the unit's compression per lever-tip travel, ``F20 d2 / (-du/dpsi)`` at static."""
    from .numeric import parameter_vector

    statics = dict(
        zip(
            model.statics_names,
            np.array(model.statics(parameter_vector(model, params))).ravel(),
            strict=True,
        )
    )
    slope = float(linkage(params).curves([0.0])["unit_slope"][0])
    return float(statics["F20"]) * float(params["d2"]) / -slope


def static_wheel_rate(model, params: Mapping[str, float]) -> float:
    """The rear suspension's wheel rate at static (N/m) of a ``monoshock`` model.

    Exact kinematics: ``d2V/dq2**2`` of the unit's potential in the exact wheel travel,
    ``ms_k MR**2 + F_u0 dMR/dq`` (the generated ``wheel_rate`` curve at ``psi = 0``). Linear
    kinematics: the Taylor rate the linear model carries, ``(ms_k u_psi**2 + F_u0 u_psipsi) /
    (r2 l2 cos(alpha2))`` (the wheel-load change per wheel travel through the lever, eq 9 with
    eq 7), equal to the exact one but for the swingarm's own curvature ``q''(0)``.
    """
    f0 = static_unit_force(model, params)
    c = {k: float(v[0]) for k, v in linkage(params).curves([0.0], f0).items()}
    if model.kinematics == "exact":
        return c["wheel_rate"]
    k = float(params["ms_k"])
    lever = float(params["r2"]) * float(params["l2"]) * math.cos(float(params["alpha2"]))
    return (k * c["unit_slope"] ** 2 + f0 * c["unit_curvature"]) / lever
