"""Chain drive (icsus stage; the thesis assumes the drive torque is reacted by the swingarm).

With a chain, the rear wheel is driven by the tension ``Tc`` of the upper chain run, which pulls
the rear sprocket (radius ``rs2``, on the axle) towards the engine sprocket (radius ``rs1``, centre
``xs2``, ``zs2`` from the rear swingarm pivot, x forward, y up). This stage derives, by sympy and
from the geometry alone:

* the upper chain run: the outer tangent of the two sprocket circles on their upper side;
* the chain tension from the wheel's moment balance about the axle (traction ``Ft2`` at the
  contact, ``rho2`` below the axle);
* the moment balance of the rear swingarm with its wheel about the pivot, now with the chain pull
  acting along the chain line, solved for the wheel load ``R2`` as in :mod:`derivation.free_bodies`;
* the anti-squat ratio: the share of the steady load transfer ``Ft2*Hg/(L1+L2)`` that the drive
  forces' moment about the pivot carries without changing the spring force. ``Hg`` is the whole
  machine's centre-of-mass height, ``(m H + m1 rho1 + m2 rho2)/(m + m1 + m2)`` with the unsprung
  masses at their axles, as the textbooks take it (:data:`CITATION`) and as the tyred models'
  steady load transfer is (:func:`derivation.tyred.longitudinal_inertia`).

The anti-squat ratio is checked in ``tests/test_chain_drive.py`` against the closed-form squat
ratio tan(tau)/tan(sigma) of the graphical construction (:data:`CITATION`): the squat line runs
from the rear contact through the intersection of the chain line with the swingarm line (pivot to
axle), tan(sigma) = Hg/(L1+L2).

Every corrected generated model uses this stage through the chain drive component
(:data:`derivation.components.DRIVES`): :func:`pull` at the reference geometry for the linear
models, at the current configuration for the exact ones.
The shaft drive of :mod:`derivation.free_bodies` (the thesis's assumption) is its zero case: with
the engine sprocket a point at the pivot (xs2 = zs2 = rs1 = 0) the upper run is the tangent from
the rear sprocket through the pivot and exerts no moment about it.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace

import sympy as sp

from . import balances, free_bodies
from .algebra import linear_root
from .symbols import S

__all__ = [
    "CITATION",
    "ChainDrive",
    "Pull",
    "upper_run",
    "tension",
    "pull",
    "derive",
    "anti_squat",
    "anti_dive",
    "anti_squat_shaft",
]


def _cross(a: tuple[sp.Expr, sp.Expr], b: tuple[sp.Expr, sp.Expr]) -> sp.Expr:
    return a[0] * b[1] - a[1] * b[0]


Point = tuple[sp.Expr, sp.Expr]

#: The one citation of the squat ratio (checkup, README and tests use it). The section and page
#: in Cossalter could not be verified from the sources at hand; Foale's chapter is from the
#: book's table of contents.
CITATION = (
    "Cossalter, Motorcycle Dynamics, 2nd ed. (2006), squat ratio tan(tau)/tan(sigma) "
    "(section and page not verified); Foale, Motorcycle Handling and Chassis Design (2002), "
    "ch. 9 'Squat and dive', chain drive"
)


_BETA = sp.Symbol("chain_beta", real=True)  # placeholder of the run's angle while solving


def upper_run(axle: Point | None = None, engine: Point | None = None) -> dict[str, Point]:
    """The upper chain run in the rear-pivot frame: tangent points, direction, unit normal.

    For the circles (A, rs1) round the engine sprocket and (B, rs2) round the axle, the outer
    tangent on the upper side leaves the line of centres D = A - B at the angle
    asin((rs2 - rs1)/|D|) below it: its direction is u = (cos beta, sin beta) with
    beta = atan2(D) - asin((rs2 - rs1)/|D|), its unit normal n = u turned +90 deg (upward), and
    it touches the circles at B + rs2 n and A + rs1 n (then n.A + rs1 = n.B + rs2 holds).
    The entries hold the placeholder ``chain_beta`` for beta; ``"angle"`` is its expression.

    ``axle`` and ``engine`` are the positions of the two sprocket centres relative to the pivot
    (x forward, y up); by default the linear model's reference geometry, the axle ``r2`` behind
    and ``h2 - rho2`` below the pivot and the engine sprocket at ``(xs2, zs2)``. The exact model
    passes the current positions (the engine sprocket turns with the chassis pitch).
    """
    bx, by = axle if axle is not None else (-S.r2, S.rho2 - S.h2)
    ax, az = engine if engine is not None else (S.xs2, S.zs2)
    dx, dy = ax - bx, az - by
    beta = sp.atan2(dy, dx) - sp.asin((S.rs2 - S.rs1) / sp.sqrt(dx**2 + dy**2))
    u = (sp.cos(_BETA), sp.sin(_BETA))
    n = (-u[1], u[0])
    return {
        "axle": (bx, by),
        "normal": n,
        "direction": u,
        "rear_tangent": (bx + S.rs2 * n[0], by + S.rs2 * n[1]),
        "engine_tangent": (ax + S.rs1 * n[0], az + S.rs1 * n[1]),
        "angle": (beta, sp.S.Zero),
    }


def _at(run: dict[str, Point], expr: sp.Expr) -> sp.Expr:
    """``expr`` with the run's angle put in for the placeholder."""
    return expr.subs(_BETA, run["angle"][0])


def tension(run: dict[str, Point], contact: Point | None = None) -> sp.Expr:
    """The chain tension Tc from the rear wheel's moment balance about its axle.

    The traction ``Ft2`` acts at the contact (by default ``rho2`` below the axle), the chain pull
    ``Tc u`` at the rear tangent point; the brake torque is reacted by the caliper on the arm (as
    in :mod:`derivation.free_bodies`), so ``Fb2`` does not load the chain, and the unsprung mass's
    d'Alembert force acts at the axle (no moment about it). ``trigsimp`` applies |u| = 1.
    """
    bx, by = run["axle"]
    cx, cy = contact if contact is not None else (bx, by - S.rho2)
    ux, uy = run["direction"]
    qx, qy = run["rear_tangent"]
    wheel = _cross((cx - bx, cy - by), (S.Ft2, 0)) + _cross(
        (qx - bx, qy - by), (S.Tc * ux, S.Tc * uy)
    )
    return _at(run, linear_root(sp.trigsimp(wheel), S.Tc))


@dataclass(frozen=True)
class Pull:
    """The chain's load on the rear swingarm with its wheel, as free-body loads.

    ``loads`` are ``(point, force)`` relative to the pivot in placeholder symbols, so that the
    solves of the free bodies stay small: the pull ``Tc u`` moved to the axle and, for the
    moment its move leaves, an equal and opposite pair ``(0, -/+ M)`` at ``(-/+ 1/2, 0)`` (a
    couple of moment ``M`` = the moment of ``Tc u`` at the tangent point about the axle, no net
    force). ``values`` maps the placeholders to their expressions. ``reaction`` is the force on
    the chassis at the engine tangent point (relative to the pivot).
    """

    loads: list[tuple[Point, Point]]
    values: dict[sp.Symbol, sp.Expr]
    reaction: tuple[Point, Point]
    run: dict[str, Point]
    tension: sp.Expr


_PLACEHOLDERS = tuple(sp.Symbol(f"chain_{n}", real=True) for n in ("bx", "by", "fx", "fy", "M"))


def pull(
    axle: Point | None = None, engine: Point | None = None, contact: Point | None = None
) -> Pull:
    """The chain pull on the rear arm + wheel for the sprocket positions (see :func:`upper_run`);
    computed once per process and positions (a pure function of them)."""
    pl = _pull(
        None if axle is None else tuple(axle),
        None if engine is None else tuple(engine),
        None if contact is None else tuple(contact),
    )
    return replace(pl, loads=list(pl.loads), values=dict(pl.values), run=dict(pl.run))


@functools.cache
def _pull(axle: Point | None, engine: Point | None, contact: Point | None) -> Pull:
    run = upper_run(axle, engine)
    tc = tension(run, contact)
    bx, by, fx, fy, M = _PLACEHOLDERS
    ux, uy = run["direction"]
    qx, qy = run["rear_tangent"]
    ax_, ay_ = run["axle"]
    couple = sp.trigsimp(_cross((qx - ax_, qy - ay_), (ux, uy)))  # per unit tension
    values = {
        bx: ax_,
        by: ay_,
        fx: tc * _at(run, ux),
        fy: tc * _at(run, uy),
        M: tc * _at(run, couple),
    }
    half = sp.Rational(1, 2)
    loads = [((bx, by), (fx, fy)), ((half, 0), (0, M)), ((-half, 0), (0, -M))]
    ex, ey = run["engine_tangent"]
    return Pull(
        loads=loads,
        values=values,
        reaction=((_at(run, ex), _at(run, ey)), (-values[fx], -values[fy])),
        run={k: tuple(_at(run, c) for c in v) for k, v in run.items()},
        tension=tc,
    )


@dataclass(frozen=True)
class ChainDrive:
    """The rear swingarm with a chain drive, solved."""

    tension: sp.Expr  # Tc in terms of Ft2 (wheel moment balance about the axle)
    moment: sp.Eq  # arm + wheel moment balance about the pivot
    wheel_load: sp.Expr  # R2 solved from it (compare free_bodies.swingarm_balances()["rear"])
    run: dict[str, Point]


def derive() -> ChainDrive:
    """Wheel and swingarm balances with the chain pull along the upper run (reference geometry)."""
    pl = pull()
    rear = free_bodies.swingarm_balances({"rear": pl.loads})["rear"]
    return ChainDrive(
        tension=pl.tension,
        moment=rear.moment.subs(pl.values),
        wheel_load=rear.wheel_load.subs(pl.values),
        run=pl.run,
    )


def _load_transfer(wheel: sp.Symbol, force: sp.Symbol) -> sp.Expr:
    """d(wheel load)/d(force) in steady motion (no heave or pitch acceleration) of the whole
    machine with only ``force`` of the drive and brake forces acting: the sprung mass and the
    unsprung masses, whose d'Alembert forces act at their axles (the tyred models' balance), so
    the transfer is ``force*Hg/(L1+L2)`` with ``Hg`` the whole machine's centre-of-mass height."""
    from . import tyred  # tyred builds on this module

    inertia = tyred.longitudinal_inertia()
    wb = balances.derive(inertia.body_loads)
    others = {f: 0 for f in (S.Ft2, S.Fb1, S.Fb2) if f != force}
    acc = {S.xddot: inertia.acceleration.subs(others)}
    steady = {S.yddot: 0, S.thetaddot: 0, **others}
    wb = type(wb)(*(sp.Eq(e.lhs, e.rhs.subs(acc)) for e in (wb.heave, wb.surge, wb.pitch)))
    sol = sp.solve(
        [(wb.heave.rhs - wb.heave.lhs).subs(steady), (wb.pitch.rhs - wb.pitch.lhs).subs(steady)],
        [S.R1, S.R2],
        dict=True,
    )[0]
    return sp.simplify(sp.diff(sol[wheel], force))


def _ratio(wheel_load: sp.Expr) -> sp.Expr:
    """Anti-squat ratio of a solved rear wheel load R2(F2, Ft2): the drive's share of the transfer.

    At fixed spring force F2, traction raises R2 by dR2/dFt2 through the drive forces' moment about
    the pivot; the steady load transfer of the whole machine raises it by Ft2*Hg/(L1+L2). Their
    ratio is the share of the transfer that needs no change of the spring force (1 = no squat,
    > 1 the rear extends): tan(tau)/tan(sigma) of the squat-line construction.
    """
    return sp.diff(wheel_load, S.Ft2) / _load_transfer(S.R2, S.Ft2)


def anti_squat() -> sp.Expr:
    """The chain-drive anti-squat ratio in the geometry's symbols."""
    return _ratio(derive().wheel_load)


def anti_dive() -> sp.Expr:
    """Anti-dive ratio of the front arm under the front brake: the share of the steady load
    transfer ``Fb1*Hg/(L1+L2)`` of the whole machine onto the front wheel that the brake force's moment about the pivot
    carries at fixed spring force (the caliper on the arm; 1 = no dive)."""
    front = free_bodies.swingarm_balances()["front"].wheel_load
    return sp.simplify(sp.diff(front, S.Fb1) / _load_transfer(S.R1, S.Fb1))


def anti_squat_shaft() -> sp.Expr:
    """The anti-squat ratio of the shaft-drive assumption of :mod:`derivation.free_bodies`."""
    return _ratio(free_bodies.swingarm_balances()["rear"].wheel_load)
