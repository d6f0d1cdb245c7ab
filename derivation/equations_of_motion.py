"""Stage 4, equations of motion in (y, theta) (thesis §4, eqs 22-37).

The wheel loads of the free-body stage go into the whole-body balances (eqs 22-24, 31-32); the
travels are then expressed through the chassis coordinates, eqs 33-35:

    y1 = y - L1*theta,   y2 = y + L2*theta,   Dh_i = y_i - zr_i,

with ``zr_i`` the road height under wheel i (zero in the thesis). Preloads come from static
equilibrium (x = 0, all inputs 0), solved here by sympy; for the interconnected layout one preload
cannot balance both heave and pitch unless ``d1*L1/r1 = d2*L2/r2``, and the residual pitching moment
is kept as an explicit expression so the numeric side can refuse a geometry without equilibrium.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp

from . import balances, free_bodies
from .algebra import substitute as put
from .components import DRIVES, Drive
from .elements_stop import END_STOPS
from .rider import RIDERS, Rider, solve_accelerations
from .symbols import S

__all__ = [
    "EquationsOfMotion",
    "chassis_substitution",
    "static_equilibrium",
    "solve_preloads",
    "derive",
]

INPUTS_ZERO = {S.Ft2: 0, S.Fb1: 0, S.Fb2: 0, S.zr1: 0, S.zr2: 0, S.zr1dot: 0, S.zr2dot: 0}


def chassis_substitution() -> dict[sp.Symbol, sp.Expr]:
    """Eqs 33-35 with road input: the wheel-station travels in terms of (y, theta) and the road."""
    y1 = S.y - S.L1 * S.theta
    y2 = S.y + S.L2 * S.theta
    y1dot = S.ydot - S.L1 * S.thetadot
    y2dot = S.ydot + S.L2 * S.thetadot
    return {
        S.Dh1: y1 - S.zr1,
        S.Dh2: y2 - S.zr2,
        S.Dh1dot: y1dot - S.zr1dot,
        S.Dh2dot: y2dot - S.zr2dot,
    }


@dataclass(frozen=True)
class Statics:
    """Static equilibrium of a layout."""

    preloads: dict[sp.Symbol, sp.Expr]  # preload symbol -> expression in the parameters
    R1: sp.Expr  # static wheel loads
    R2: sp.Expr
    residual_moment: sp.Expr  # pitching moment left unbalanced at rest (0 when equilibrium exists)
    condition: sp.Expr  # expression that must vanish for a pitch-free equilibrium (0 if always)


def static_equilibrium(fb: free_bodies.FreeBodies, wb: balances.WholeBody) -> Statics:
    """Solve the preloads from the balances at rest (x = 0, inputs 0)."""
    rest = {**{s: 0 for s in (S.Dh1, S.Dh2, S.Dh1dot, S.Dh2dot)}, **INPUTS_ZERO}
    R1s, R2s = put(fb.R1, rest), put(fb.R2, rest)
    heave = (wb.heave.rhs - wb.heave.lhs).subs({S.R1: R1s, S.R2: R2s, S.yddot: 0}).subs(INPUTS_ZERO)
    pitch = (
        (wb.pitch.rhs - wb.pitch.lhs).subs({S.R1: R1s, S.R2: R2s, S.thetaddot: 0}).subs(INPUTS_ZERO)
    )
    pre, condition, residual = solve_preloads(heave, pitch, fb.layout.preloads, fb.layout.name)
    return Statics(
        preloads=pre,
        R1=sp.factor(R1s.subs(pre)),
        R2=sp.factor(R2s.subs(pre)),
        residual_moment=residual,
        condition=condition,
    )


def solve_preloads(
    heave: sp.Expr,
    pitch: sp.Expr,
    unknowns: tuple[sp.Symbol, ...],
    name: str,
    tidy: Callable[[sp.Expr], sp.Expr] = sp.factor,
) -> tuple[dict[sp.Symbol, sp.Expr], sp.Expr, sp.Expr]:
    """The preloads from the static balances (heave and pitch residuals at rest), for every route.

    Both balances are linear in the preloads. With two preloads both are solved; with one, heave
    fixes it and the pitch residual divided by it is the solvability condition (the
    interconnected layout's ``d1*L1/r1 = d2*L2/r2``). Returns the preloads, the condition (0 when
    always solvable) and the pitch moment left at rest (0 with two preloads: the solve is exact);
    each in the ``tidy`` form: sympy's ``factor`` (the linear models' readable forms), or a cheaper
    one where nobody reads the form (the exact kinematics' trigonometric terms: ``together``, a
    twentieth of ``factor``'s cost there). Whether the preloads are unique is decided by ``cancel``
    of the determinant, which is zero exactly when the determinant is.
    """
    pre, condition, residual = _solve_preloads(heave, pitch, tuple(unknowns), name, tidy)
    return dict(pre), condition, residual


@functools.lru_cache(maxsize=256)  # pure: the linear rigid, tyred and seated models share theirs
def _solve_preloads(heave, pitch, unknowns, name, tidy):
    unknowns = list(unknowns)
    eqs = [heave, pitch] if len(unknowns) == 2 else [heave]
    if len(unknowns) not in (1, 2):
        raise RuntimeError(f"static equilibrium of {name!r}: {len(unknowns)} preloads")
    A, b = sp.linear_eq_to_matrix(eqs, unknowns)
    if sp.cancel(A.det()) == 0:
        raise RuntimeError(f"static equilibrium of {name!r} is not unique")
    pre = {s: tidy(v) for s, v in zip(unknowns, A.LUsolve(b), strict=True)}
    if len(unknowns) == 2:
        return pre, sp.S.Zero, sp.S.Zero
    residual = tidy(pitch.subs(pre))
    return pre, tidy(residual / pre[unknowns[0]]), residual


@dataclass(frozen=True)
class EquationsOfMotion:
    layout: free_bodies.Layout
    yddot: sp.Expr  # heave acceleration, eq 36 counterpart
    thetaddot: sp.Expr  # pitch acceleration, eq 37 counterpart
    R1: sp.Expr  # total wheel loads in (y, theta, inputs)
    R2: sp.Expr
    springs: dict[str, sp.Expr]  # spring forces and compressions in (y, theta, inputs)
    travels: dict[str, sp.Expr]  # Dh1, Dh2
    statics: Statics
    heave_balance: sp.Eq  # m*yddot = ... in Dh form (eq 24/29 counterpart)
    pitch_balance: sp.Eq  # I*thetaddot = ... in Dh form (eq 32 counterpart)


def derive(
    layout: free_bodies.Layout, drive: Drive = DRIVES["chain"], rider: Rider = RIDERS["rigid"]
) -> EquationsOfMotion:
    """The equations of motion of a layout with a drive (the chain's zero case is the shaft)
    and a rider (:mod:`derivation.rider`; the seated one adds its load at the seat point)."""
    fb = drive.free_bodies(layout)
    wb = balances.derive()
    st = static_equilibrium(fb, wb)
    sub = chassis_substitution()
    # the contact loads: the arms' plus the end stops' (zero at rest: the static position is
    # off both stops), between wheel and chassis at the contacts (derivation/elements_stop.py)
    R1 = layout.with_wheel_stop(1, fb.R1.subs(st.preloads), S.Dh1)
    R2 = layout.with_wheel_stop(2, fb.R2.subs(st.preloads), S.Dh2)
    heave = sp.Eq(wb.heave.lhs, wb.heave.rhs.subs({S.R1: R1, S.R2: R2}))
    pitch = sp.Eq(wb.pitch.lhs, wb.pitch.rhs.subs({S.R1: R1, S.R2: R2}))
    if rider.seated:  # the seat load holds the accelerations: the balances are solved jointly
        wr = balances.derive(rider.body_loads())
        rl = {S.R1: R1, S.R2: R2}
        yddot, thetaddot = solve_accelerations(
            put(wr.heave.rhs.subs(rl), sub), put(wr.pitch.rhs.subs(rl), sub)
        )
    else:  # both balances are explicit in the accelerations (mass matrix diag(m, I))
        yddot = put(heave.rhs, sub) / S.m
        thetaddot = put(pitch.rhs, sub) / S.I
    sf = fb.springs
    springs = {
        name: getattr(sf, name).subs(st.preloads).subs(sub)
        for name in (
            "F",
            "F1",
            "F2",
            "F1_independent",
            "F2_independent",
            "delta",
            "delta1",
            "delta2",
        )
    }
    springs |= {
        f"F_stop{i}": layout.stop_force(i, sub[getattr(S, f"Dh{i}")], springs[f"delta{i}"])
        for i in END_STOPS
    }
    return EquationsOfMotion(
        layout=layout,
        yddot=yddot,
        thetaddot=thetaddot,
        R1=R1.subs(sub),
        R2=R2.subs(sub),
        springs=springs,
        travels={"Dh1": sub[S.Dh1], "Dh2": sub[S.Dh2]},
        statics=st,
        heave_balance=heave,
        pitch_balance=pitch,
    )
