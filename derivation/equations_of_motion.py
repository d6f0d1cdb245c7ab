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

from dataclasses import dataclass

import sympy as sp

from . import balances, chain_drive, free_bodies, stops
from .symbols import S

__all__ = ["EquationsOfMotion", "chassis_substitution", "static_equilibrium", "derive"]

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
    R1s, R2s = fb.R1.subs(rest), fb.R2.subs(rest)
    heave = (wb.heave.rhs - wb.heave.lhs).subs({S.R1: R1s, S.R2: R2s, S.yddot: 0}).subs(INPUTS_ZERO)
    pitch = (
        (wb.pitch.rhs - wb.pitch.lhs).subs({S.R1: R1s, S.R2: R2s, S.thetaddot: 0}).subs(INPUTS_ZERO)
    )
    unknowns = list(fb.layout.preloads)
    if len(unknowns) == 2:
        sol = sp.solve([heave, pitch], unknowns, dict=True)
        if len(sol) != 1:
            raise RuntimeError(f"static equilibrium of {fb.layout.name!r} is not unique")
        pre = {s: sp.simplify(sol[0][s]) for s in unknowns}
        condition = sp.S.Zero
    else:  # one preload: heave fixes it, pitch is the solvability condition
        (f0,) = unknowns
        pre = {f0: sp.simplify(sp.solve(heave, f0)[0])}
        condition = sp.factor(sp.simplify(pitch.subs(pre) / pre[f0]))
    residual = sp.simplify(pitch.subs(pre))
    return Statics(
        preloads=pre,
        R1=sp.simplify(R1s.subs(pre)),
        R2=sp.simplify(R2s.subs(pre)),
        residual_moment=residual,
        condition=condition,
    )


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


def derive(layout: free_bodies.Layout) -> EquationsOfMotion:
    """The equations of motion of a layout, with the chain drive (the shaft is its zero case)."""
    fb = chain_drive.free_bodies_with_chain(layout)
    wb = balances.derive()
    st = static_equilibrium(fb, wb)
    sub = chassis_substitution()
    # the contact loads: the arms' plus the end stops' (zero at rest: the static position is
    # off both stops), between wheel and chassis at the contacts (derivation/stops.py)
    R1 = stops.with_stop(fb.R1.subs(st.preloads), 1, S.Dh1)
    R2 = stops.with_stop(fb.R2.subs(st.preloads), 2, S.Dh2)
    heave = sp.Eq(wb.heave.lhs, wb.heave.rhs.subs({S.R1: R1, S.R2: R2}))
    pitch = sp.Eq(wb.pitch.lhs, wb.pitch.rhs.subs({S.R1: R1, S.R2: R2}))
    # both balances are explicit in the accelerations (mass matrix diag(m, I))
    yddot = heave.rhs.subs(sub) / S.m
    thetaddot = pitch.rhs.subs(sub) / S.I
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
    stop = {
        f"F_stop{i}": stops.stop_force(i, stops.wheel_travel(sub[getattr(S, f"Dh{i}")]))
        for i in (1, 2)
    }
    springs |= stop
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
