"""A rear monoshock on a rising-rate linkage: the unit works through a rocker and a pull-rod (icsus).

The linkage is a four-bar (Sharp, Evangelou & Limebeer 2004, the GSX-R1000 K1): the frame
(swingarm pivot P to rocker pivot Q), the swingarm (P to the pull-rod eye A), the pull-rod (A to
the rocker's eye B) and the rocker (Q to B); the spring-damper unit runs from the rocker's second
eye C to the frame mount D. The points are parameters, given at the reference position in the
chassis frame (x forward, z up) relative to the swingarm pivot P:

    A = (ms_xa, ms_za) on the swingarm        Q = (ms_xq, ms_zq) rocker pivot, on the chassis
    B = (ms_xb, ms_zb) pull-rod eye, rocker   C = (ms_xc, ms_zc) unit eye, rocker
    D = (ms_xd, ms_zd) unit top mount, on the chassis

The swingarm turns by ``psi`` relative to the chassis (counter-clockwise in that frame positive:
the rear axle behind the pivot drops, the suspension extends). The closure is solved in closed
form (the triangle Q-A-B of the rocker arm |QB| and the pull-rod |AB|): with ``e = A(psi) - Q``,

    cos(beta) = (|QB|**2 + |e|**2 - |AB|**2) / (2 |QB| |e|),
    gamma(psi) = atan2(e0 x e, e0 . e) + sigma (acos(cos beta) - acos(cos beta0)),

``gamma`` the rocker's rotation from the reference and ``sigma`` the side of e0 on which B sits
(the assembly branch of the reference, kept over the travel); the loop does not close where
``|cos beta| > 1``. The unit length is ``l_u(psi) = |C(gamma) - D|`` and its compression from
the reference ``u = l_u(0) - l_u(psi)``.

On the rear mount the element sees the lever-tip compression ``x = -d2 psi`` of the swingarm
(:mod:`derivation.exact`: ``Ds2 = d2 (phi2 - phi20)``). Its potential and dissipation are the
unit's, with the unit's static force ``F_u0`` (the preload) and rate ``ms_k``, damping ``ms_c``:

    V(x) = F_u0 u(x) + ms_k u(x)**2 / 2,        F(x) = dV/dx = (F_u0 + ms_k u) u'(x),
    D(x, v) = ms_c (u'(x) v)**2 / 2,            F_d = dD/dv = ms_c u'(x)**2 v.

The preload symbol is the lever-tip force at the reference, ``F20 = F_u0 u'(0)``, solved by the
static equilibrium as for the other springs. Linear kinematics takes the Taylor expansion of
``V`` and ``D`` at the reference (:meth:`MonoshockUnit.linearized`): the rate
``V''(0) = ms_k u'(0)**2 + F_u0 u''(0)`` (the unit's rate through the motion ratio plus the
geometric term of its preload) and the damping ``ms_c u'(0)**2``; exact kinematics keeps the
closure. :func:`curves` gives the motion ratio and the wheel rate over the wheel travel for
``generated/monoshock.py``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy as sp

from .algebra import Deferred
from .elements import Element
from .symbols import S

__all__ = [
    "Linkage",
    "LINKAGE",
    "UnitLength",
    "unit_length",
    "MonoshockUnit",
    "curves",
    "CURVE_NAMES",
    "PSI",
]

Point = tuple[sp.Expr, sp.Expr]

#: The swingarm's rotation from the reference relative to the chassis (rad, extension positive).
PSI = sp.Symbol("psi", real=True)


def _rot(p: Point, a: sp.Expr) -> Point:
    return (p[0] * sp.cos(a) - p[1] * sp.sin(a), p[0] * sp.sin(a) + p[1] * sp.cos(a))


def _sub(a: Point, b: Point) -> Point:
    return (a[0] - b[0], a[1] - b[1])


def _cross(a: Point, b: Point) -> sp.Expr:
    return a[0] * b[1] - a[1] * b[0]


def _dot(a: Point, b: Point) -> sp.Expr:
    return a[0] * b[0] + a[1] * b[1]


def _norm(a: Point) -> sp.Expr:
    return sp.sqrt(_dot(a, a))


@dataclass(frozen=True)
class Linkage:
    """The rocker and pull-rod four-bar by its points (relative to the swingarm pivot)."""

    A: Point  # pull-rod eye on the swingarm
    Q: Point  # rocker pivot on the chassis
    B: Point  # pull-rod eye on the rocker
    C: Point  # unit eye on the rocker
    D: Point  # unit mount on the chassis

    @property
    def parameters(self) -> tuple[sp.Symbol, ...]:
        return tuple(s for p in (self.A, self.Q, self.B, self.C, self.D) for s in p)

    @property
    def lengths(self) -> dict[str, sp.Expr]:
        """Link lengths of the reference: rocker arm |QB|, pull-rod |AB|, unit |CD| (m)."""
        return {
            "rocker": _norm(_sub(self.B, self.Q)),
            "pull_rod": _norm(_sub(self.B, self.A)),
            "unit": _norm(_sub(self.C, self.D)),
        }

    def closure(self, psi: sp.Expr) -> dict[str, sp.Expr]:
        """``cos_beta`` (the loop closes while |cos_beta| <= 1), the rocker rotation ``gamma``
        and the unit length ``unit_length`` at the swingarm rotation ``psi``."""
        A = _rot(self.A, psi)
        e, e0 = _sub(A, self.Q), _sub(self.A, self.Q)
        rb, rp = self.lengths["rocker"], self.lengths["pull_rod"]
        qb = _sub(self.B, self.Q)

        def cos_beta(v: Point) -> sp.Expr:
            return (rb**2 + _dot(v, v) - rp**2) / (2 * rb * _norm(v))

        side = _cross(e0, qb)
        sigma = side / sp.sqrt(side**2)  # the assembly branch of the reference
        cb = cos_beta(e)
        gamma = sp.atan2(_cross(e0, e), _dot(e0, e)) + sigma * (sp.acos(cb) - sp.acos(cos_beta(e0)))
        C = _rot(_sub(self.C, self.Q), gamma)
        C = (C[0] + self.Q[0], C[1] + self.Q[1])
        return {"cos_beta": cb, "gamma": gamma, "unit_length": _norm(_sub(C, self.D))}


LINKAGE = Linkage(
    A=(S.ms_xa, S.ms_za),
    Q=(S.ms_xq, S.ms_zq),
    B=(S.ms_xb, S.ms_zb),
    C=(S.ms_xc, S.ms_zc),
    D=(S.ms_xd, S.ms_zd),
)


@functools.cache
def _closed_form(order: int) -> sp.Expr:
    """The ``order``-th derivative of the unit length in :data:`PSI` (closed form)."""
    if order == 0:
        return LINKAGE.closure(PSI)["unit_length"]
    # one derivative of the previous order: sympy's n-th derivative in one call runs
    # factor_terms(signsimp(.)) on the whole closed form (seconds a call)
    return sp.diff(_closed_form(order - 1), PSI)


class UnitLength(Deferred):
    """``UnitLength(n, psi, *points)``: the n-th derivative of the unit length at ``psi``.

    One small node through the stages; its closed form (:meth:`Linkage.closure`) is written
    out when the model is emitted (:func:`derivation.algebra.expand_deferred`)."""

    def fdiff(self, argindex: int = 1) -> sp.Expr:
        n, psi, *points = self.args
        if argindex == 2:
            return UnitLength(n + 1, psi, *points)
        return sp.diff(self.expanded(), self.args[argindex - 1])

    def expanded(self) -> sp.Expr:
        n, psi, *points = self.args
        values = dict(zip(LINKAGE.parameters, points, strict=True))
        return _closed_form(int(n)).xreplace({PSI: psi, **values})


def unit_length(psi: sp.Expr, order: int = 0) -> sp.Expr:
    """The unit length (or its ``order``-th derivative in the swingarm rotation) at ``psi``."""
    return UnitLength(sp.Integer(order), psi, *LINKAGE.parameters)


@dataclass(frozen=True)
class MonoshockUnit(Element):
    """The spring-damper unit ``ms_k``, ``ms_c`` through the linkage, on the rear lever.

    ``linear``: the Taylor expansion at the reference of its potential (second order) and
    dissipation (the damping at the reference), the element of the linear kinematics."""

    preload_symbol: sp.Symbol = S.F20
    lever: sp.Symbol = S.d2
    stiffness: sp.Symbol = S.ms_k
    damping: sp.Symbol = S.ms_c
    linear: bool = False

    @property
    def preload(self) -> sp.Symbol:
        return self.preload_symbol

    @property
    def parameters(self) -> tuple[sp.Symbol, ...]:
        return (self.stiffness, self.damping, self.lever, *LINKAGE.parameters)

    def linearized(self) -> MonoshockUnit:
        return MonoshockUnit(
            self.mount, self.preload_symbol, self.lever, self.stiffness, self.damping, True
        )

    # the unit's compression u(x) and its slope u'(x) at the lever-tip compression x
    def compression(self, x: sp.Expr) -> sp.Expr:
        return unit_length(sp.S.Zero) - unit_length(-x / self.lever)

    def _slopes(self) -> tuple[sp.Expr, sp.Expr]:
        """``u'(0)`` and ``u''(0)`` (per metre of lever-tip travel)."""
        xs = sp.Dummy("x")
        u = self.compression(xs)
        d1 = sp.diff(u, xs)
        return d1.subs(xs, 0), sp.diff(d1, xs).subs(xs, 0)

    def _unit_preload(self) -> sp.Expr:
        return self.preload_symbol / self._slopes()[0]

    def potential(self, x: sp.Expr) -> sp.Expr:
        f0, k = self._unit_preload(), self.stiffness
        if self.linear:
            g1, g2 = self._slopes()  # V(0) = 0, V'(0) = F20, V''(0) = k g1**2 + F_u0 g2
            return self.preload_symbol * x + (k * g1**2 + f0 * g2) * x**2 / 2
        u = self.compression(x)
        return f0 * u + k * u**2 / 2

    def spring_force(self, x: sp.Expr) -> sp.Expr:
        f0, k = self._unit_preload(), self.stiffness
        if self.linear:
            g1, g2 = self._slopes()
            return self.preload_symbol + (k * g1**2 + f0 * g2) * x
        xs = sp.Dummy("x")
        slope = sp.diff(self.compression(xs), xs).subs(xs, x)
        return (f0 + k * self.compression(x)) * slope

    def _damping_at(self, x: sp.Expr) -> sp.Expr:
        if self.linear:
            return self.damping * self._slopes()[0] ** 2
        xs = sp.Dummy("x")
        slope = sp.diff(self.compression(xs), xs).subs(xs, x)
        return self.damping * slope**2

    def damper_force_at(self, x: sp.Expr, v: sp.Expr) -> sp.Expr:
        return self._damping_at(x) * v

    def dissipation_at(self, x: sp.Expr, v: sp.Expr) -> sp.Expr:
        return self._damping_at(x) * v**2 / 2


#: What :func:`curves` returns, in order (``generated/monoshock.py``'s ``curves`` outputs).
CURVE_NAMES = (
    "wheel_travel",
    "unit_length",
    "unit_compression",
    "unit_slope",
    "unit_curvature",
    "motion_ratio",
    "motion_ratio_slope",
    "cos_beta",
    "rocker_angle",
    "wheel_rate",
)
CURVE_UNITS = ("m", "m", "m", "m/rad", "m/rad**2", "1", "1/m", "1", "rad", "N/m")
CURVE_DESCRIPTIONS = (
    "wheel travel q2: the rear axle's rise towards the chassis, l2 (sin alpha2 - sin(alpha2 + psi))",
    "unit length |C - D| (eye to eye)",
    "unit compression from the reference, l_u(0) - l_u",
    "du/dpsi: unit compression per swingarm rotation (negative: the unit shortens in bump)",
    "d2u/dpsi2",
    "motion ratio MR = d(unit compression)/d(wheel travel)",
    "d(MR)/d(wheel travel): the rise of the motion ratio",
    "cosine of the rocker's angle in the triangle rocker pivot - pull-rod eyes (|.| <= 1: assembles)",
    "rocker rotation from the reference, counter-clockwise positive",
    "wheel rate d2V/dq2**2 = ms_k MR**2 + (F_u0 + ms_k u) dMR/dq, for the unit's static force F_u0",
)


def curves() -> tuple[tuple[sp.Symbol, ...], tuple[sp.Expr, ...]]:
    """The linkage's curves (:data:`CURVE_NAMES`) as functions of :data:`PSI` and the parameters
    ``(ms_k, l2, alpha2, points...)`` and the unit's static force ``F_u0`` (the last argument).

    The wheel travel is exact in the swingarm angle; ``MR = u'(psi)/q'(psi)``, its slope
    ``(u'' q' - u' q'')/q'**3``; the wheel rate is the second derivative of the unit's potential
    in the wheel travel."""
    f0 = sp.Symbol("F_u0", real=True)
    cl = LINKAGE.closure(PSI)
    lu = cl["unit_length"]
    u = lu.xreplace({PSI: 0}) - lu
    q = S.l2 * (sp.sin(S.alpha2) - sp.sin(S.alpha2 + PSI))
    u1, q1 = sp.diff(u, PSI), sp.diff(q, PSI)
    u2, q2 = sp.diff(u1, PSI), sp.diff(q1, PSI)  # (not diff(., PSI, 2): see _closed_form)
    mr = u1 / q1
    slope = (u2 * q1 - u1 * q2) / q1**3
    rate = S.ms_k * mr**2 + (f0 + S.ms_k * u) * slope
    params = (S.ms_k, S.l2, S.alpha2, *LINKAGE.parameters, f0)
    return params, (q, lu, u, u1, u2, mr, slope, cl["cos_beta"], cl["gamma"], rate)
