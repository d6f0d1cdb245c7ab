"""Tyred wheels for the linear models: unsprung masses on tyre springs (icsus; the thesis has rigid wheels).

Each wheel centre i has a mass ``m_i`` moving vertically by ``z_i`` from static equilibrium and
stands on a tyre of radial stiffness ``kt_i`` and damping ``ct_i`` over the road height ``zr_i``.
The swingarm free bodies of :mod:`derivation.free_bodies` are unchanged: the force they give,
``R_i = F_i d_i/r_i + ...``, is now the vertical force ``N_i`` the swingarm carries between the
wheel and the chassis (it is the pivot reaction of the massless arm). Newton's law of each wheel
free body (tyre force up, weight and arm force down) adds two equations; the chassis balances are
those of :mod:`derivation.balances` with ``N_i`` for ``R_i``. The travels become
``Dh_i = y_i - z_i`` (chassis station above the wheel centre), and the tyre force is

    P_i = P_i0 + kt_i (zr_i - z_i) + ct_i (zr_i' - z_i'),    P_i0 = N_i0 + m_i g,

with ``N_i0`` the static arm load. The contact is unilateral, ``max(0, P_i)``, as in the exact
model (:mod:`derivation.exact`): a tyre unloaded to zero leaves the road. The end stops of
:mod:`derivation.elements_stop` act between each wheel and the chassis beside the arm load ``N_i``.

Whole-machine longitudinal inertia (:func:`longitudinal_inertia`): a traction or brake force
accelerates the whole machine, ``a = (Ft2 - Fb1 - Fb2)/(m + m1 + m2)`` (the surge balance of all
bodies, solved by sympy), and every body carries its own d'Alembert force ``-m_b a`` at its own
height. The sprung mass's acts at its centre of mass (no pitching moment about it); each unsprung
mass's acts at its axle, ``rho_i`` above the ground, and enters both the moment balance of its
swingarm about the pivot (the axle is on the arm: it changes the anti-squat and anti-dive
reactions) and the chassis pitch balance. The steady pitching moment is then
``a (m H + m1 rho1 + m2 rho2) = (Ft2 - Fb1 - Fb2) H_total``, ``H_total`` the combined centre-of-mass
height. Forward speed is still not a state; the axle's small horizontal motion relative to the
chassis carries no inertia. With ``m1 = m2 = 0`` this reduces to the rigid-wheel reading, in which
the sprung mass alone reacts the drive force at ``H``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import sympy as sp

from . import balances, equations_of_motion, free_bodies
from .algebra import Ramp, linear_root
from .algebra import substitute as put
from .components import DRIVES, Drive
from .rider import RIDERS, Rider, solve_accelerations
from .symbols import S

__all__ = [
    "TyredEquations",
    "LongitudinalInertia",
    "chassis_substitution",
    "longitudinal_inertia",
    "wheel_balance",
    "derive",
]


def chassis_substitution() -> dict[sp.Symbol, sp.Expr]:
    """Eqs 33-35 with tyres: the travels are the chassis stations relative to the wheel centres."""
    y1 = S.y - S.L1 * S.theta
    y2 = S.y + S.L2 * S.theta
    y1dot = S.ydot - S.L1 * S.thetadot
    y2dot = S.ydot + S.L2 * S.thetadot
    return {
        S.Dh1: y1 - S.z1,
        S.Dh2: y2 - S.z2,
        S.Dh1dot: y1dot - S.z1dot,
        S.Dh2dot: y2dot - S.z2dot,
    }


def wheel_balance(
    mass: sp.Symbol, tyre_force: sp.Expr, arm_force: sp.Expr, zddot: sp.Symbol
) -> sp.Expr:
    """Newton's law of one wheel (vertical forces: tyre up, weight and arm load down), solved for zddot."""
    P, N = sp.Dummy("P"), sp.Dummy("N")  # solved with placeholders: the balance is linear in zddot
    forces = [P, -mass * S.g, -N]
    sol = linear_root(sp.Eq(mass * zddot, sp.Add(*forces)), zddot)
    return put(sol, {P: tyre_force, N: arm_force})


@dataclass(frozen=True)
class LongitudinalInertia:
    """The unsprung masses' longitudinal d'Alembert forces and the machine's acceleration."""

    acceleration: sp.Expr  # a = xddot of every body, from the surge balance of the whole machine
    arm_loads: dict[str, list[free_bodies.Load]]  # at the axle, relative to the pivot
    body_loads: list[free_bodies.Load]  # at the axles, relative to the sprung centre of mass


def _unsprung_dalembert(points: dict[int, tuple[sp.Expr, sp.Expr]]) -> list[free_bodies.Load]:
    """``-m_i xddot`` (horizontal) at the axle point of each unsprung mass."""
    return [(points[i], (-getattr(S, f"m{i}") * S.xddot, sp.S.Zero)) for i in (1, 2)]


def longitudinal_inertia(
    axle_from_pivot: dict[int, tuple[sp.Expr, sp.Expr]] | None = None,
    axle_from_com: dict[int, tuple[sp.Expr, sp.Expr]] | None = None,
) -> LongitudinalInertia:
    """Whole-machine surge: the acceleration and the d'Alembert loads of the unsprung masses.

    The axle positions default to the linear model's (the static geometry: the axle ``rho_i``
    above the contact, which lies ``r_i`` from the pivot and ``L_i`` from the centre of mass); the
    exact model passes its current positions. The loads hold ``S.xddot``; substitute
    ``acceleration`` for it.
    """
    if axle_from_pivot is None:
        axle_from_pivot = {1: (S.r1, S.rho1 - S.h1), 2: (-S.r2, S.rho2 - S.h2)}
    if axle_from_com is None:
        axle_from_com = {1: (S.L1, S.rho1 - S.H), 2: (-S.L2, S.rho2 - S.H)}
    body = _unsprung_dalembert(axle_from_com)
    surge = balances.derive(body).surge  # m xddot = Ft2 - Fb1 - Fb2 - (m1 + m2) xddot
    a = linear_root(surge, S.xddot)
    arm = _unsprung_dalembert(axle_from_pivot)
    return LongitudinalInertia(
        acceleration=sp.factor(a), arm_loads={"front": arm[:1], "rear": arm[1:]}, body_loads=body
    )


@dataclass(frozen=True)
class TyredEquations:
    layout: free_bodies.Layout
    yddot: sp.Expr
    thetaddot: sp.Expr
    z1ddot: sp.Expr
    z2ddot: sp.Expr
    P1: sp.Expr  # tyre contact forces, totals
    P2: sp.Expr
    N1: sp.Expr  # swingarm (pivot) loads, totals
    N2: sp.Expr
    P1_static: sp.Expr
    P2_static: sp.Expr
    springs: dict[str, sp.Expr]
    travels: dict[str, sp.Expr]
    statics: equations_of_motion.Statics


def tyre_force(static: sp.Expr, kt: sp.Symbol, ct: sp.Symbol, i: int) -> sp.Expr:
    """Static load plus the tyre spring and damper acting on the deflection zr_i - z_i."""
    zr, zrd = getattr(S, f"zr{i}"), getattr(S, f"zr{i}dot")
    z, zd = getattr(S, f"z{i}"), getattr(S, f"z{i}dot")
    return static + kt * (zr - z) + ct * (zrd - zd)


def derive(
    layout: free_bodies.Layout, drive: Drive = DRIVES["chain"], rider: Rider = RIDERS["rigid"]
) -> TyredEquations:
    """The linear tyred equations of a layout with a drive and a rider (:mod:`derivation.rider`)."""
    inertia = longitudinal_inertia()
    acc = {S.xddot: inertia.acceleration}
    fb = drive.free_bodies(layout, inertia.arm_loads)
    fb = replace(fb, R1=fb.R1.subs(acc), R2=fb.R2.subs(acc))
    wb = balances.derive(inertia.body_loads)
    wb = replace(wb, heave=wb.heave.subs(acc), pitch=wb.pitch.subs(acc), surge=wb.surge.subs(acc))
    st = equations_of_motion.static_equilibrium(fb, wb)  # the arm loads at rest are the rigid ones
    sub = chassis_substitution()
    N1 = fb.R1.subs(st.preloads).subs(sub)
    N2 = fb.R2.subs(st.preloads).subs(sub)
    # the end stops act between each wheel and the chassis beside the arm (elements_stop.py)
    W1 = layout.with_wheel_stop(1, N1, sub[S.Dh1])
    W2 = layout.with_wheel_stop(2, N2, sub[S.Dh2])
    if rider.seated:  # the seat load holds the accelerations: the balances are solved jointly
        wr = balances.derive([*inertia.body_loads, *rider.body_loads()])
        heave = wr.heave.rhs.subs(acc).subs({S.R1: W1, S.R2: W2})
        pitch = wr.pitch.rhs.subs(acc).subs({S.R1: W1, S.R2: W2})
        yddot, thetaddot = solve_accelerations(heave, pitch)
    else:
        yddot = wb.heave.rhs.subs({S.R1: W1, S.R2: W2}) / S.m
        thetaddot = wb.pitch.rhs.subs({S.R1: W1, S.R2: W2}) / S.I
    P1s = st.R1 + S.m1 * S.g
    P2s = st.R2 + S.m2 * S.g
    # unilateral contact: the tyre pushes, never pulls; a tyre unloaded to zero leaves the road
    P1 = Ramp(tyre_force(P1s, S.kt1, S.ct1, 1))
    P2 = Ramp(tyre_force(P2s, S.kt2, S.ct2, 2))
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
        for i in (1, 2)
    }
    return TyredEquations(
        layout=layout,
        yddot=yddot,
        thetaddot=thetaddot,
        z1ddot=wheel_balance(S.m1, P1, W1, S.z1ddot),
        z2ddot=wheel_balance(S.m2, P2, W2, S.z2ddot),
        P1=P1,
        P2=P2,
        N1=N1,
        N2=N2,
        P1_static=P1s,
        P2_static=P2s,
        springs=springs,
        travels={"Dh1": sub[S.Dh1], "Dh2": sub[S.Dh2]},
        statics=st,
    )
