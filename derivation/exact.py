"""Exact kinematics: a planar chassis on swingarms with exact trigonometry (icsus; thesis §3-4 linearize).

Geometry and assumptions (stated once, for the exact models and their docstrings):

* The chassis is a planar rigid body: its centre of mass is at height ``H + y`` above the flat
  ground (``y`` from the reference configuration), pitch ``theta`` positive front down. Chassis frame:
  x forward, z up. Its forward motion is not a degree of freedom (constant speed, as in the thesis);
  moments are taken about the centre of mass, so the surge balance does not enter pitch.
* Swingarm i is massless, of length ``l_i``, pivoted at the chassis point ``(xp_i, zp_i)``
  relative to the centre of mass; the front arm leads (axle ahead of the pivot), the rear arm
  trails. Its angle to the ground is exact: ``alpha_i = asin((Z_pivot_i - Z_axle_i)/l_i)``, with the
  axle at ``rho_i + zr_i`` (rigid wheel of radius ``rho_i`` on road height ``zr_i``) or at
  ``rho_i + z_i`` (tyred wheel: ``rho_i`` is the loaded radius at rest, ``z_i`` the wheel-centre
  heave). The contact lies directly below the axle (the road is locally flat).
* Spring deflection: the spring-dampers are mounted on the chassis (independent ones) or between the
  two levers (the interconnection), so their length depends on the swingarm angle RELATIVE TO THE
  CHASSIS, ``phi_1 = alpha_1 - theta`` (front) and ``phi_2 = alpha_2 + theta`` (rear), not on the
  absolute angle. The lever tip travels the arc ``Ds_i = d_i (phi_i - phi_i0)`` exactly (eq 4 is
  exact in the angle; only eq 3 linearizes). This choice makes the linear model's wheel station the
  AXLE: linearizing gives ``Ds_i = beta_i (y -+ L_i theta - zr_i)`` with ``L_1 = xp_1 + l_1 cos alpha_1``,
  the horizontal distance from the centre of mass to the axle (with the absolute angle it would be
  the pivot's ``xp_1``, and pitch would not load the spring through the arm's own rotation).
* The swingarm free bodies are those of :mod:`derivation.free_bodies` with the exact, current
  contact position relative to the pivot: ``r_i = l_i cos alpha_i`` and ``h_i = Z_pivot_i - zr_i``;
  the whole-body balances take the exact, current contact positions relative to the centre of mass.
  Wheel torques are reacted by the swingarm (as in the linear model); drive and brake forces are
  prescribed inputs and are not cut off when a tyre lifts.
* Tyred: the wheel centre moves vertically only (its small horizontal motion relative to the
  chassis carries no inertia); the tyre force is unilateral, ``P_i = max(0, P_i0 + kt_i (zr_i - z_i)
  + ct_i (zr_i' - z_i'))``: a tyre that unloads to zero leaves the ground.
  The whole machine accelerates under the drive and brake forces, ``a = (Ft2 - Fb1 - Fb2)/(m + m1
  + m2)``, and each unsprung mass's d'Alembert force ``-m_i a`` acts at its current axle position,
  on its swingarm and in the whole-body pitch balance (:func:`derivation.tyred.longitudinal_inertia`).
* Reference configuration: y = theta = 0 (level chassis, centre of mass at H), wheel centres at rest;
  preloads are solved so that it is a static equilibrium (the interconnected layout needs the
  condition ``d1 L1/r1 = d2 L2/r2`` in the mapped parameters, as in the linear model).

The equivalent linear-model parameters (``linear_equivalent``) are READ OFF this geometry at the
reference configuration, and the linearization of this model about it is compared with the linear
model in ``tests/test_family.py``: everything agrees except a geometric stiffness of the preloads
acting through the changing lever arms, which is quantified there.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy as sp

from . import fork, free_bodies
from .algebra import Ramp
from .algebra import substitute as put
from .components import DRIVES, Drive
from .symbols import S

__all__ = [
    "ExactGeometry",
    "geometry",
    "linear_equivalent",
    "ExactEquations",
    "derive",
    "time_derivative",
    "GeometricStiffness",
    "geometric_stiffness",
]

INPUTS_ZERO = {S.Ft2: 0, S.Fb1: 0, S.Fb2: 0, S.zr1: 0, S.zr2: 0, S.zr1dot: 0, S.zr2dot: 0}
_RATES = {
    S.y: S.ydot,
    S.theta: S.thetadot,
    S.z1: S.z1dot,
    S.z2: S.z2dot,
    S.zr1: S.zr1dot,
    S.zr2: S.zr2dot,
}


def time_derivative(expr: sp.Expr) -> sp.Expr:
    """Total time derivative along the states and road inputs (chain rule)."""
    return sp.Add(*[sp.diff(expr, q) * qd for q, qd in _RATES.items()])


def rest_values(wheels: str) -> dict[sp.Symbol, int]:
    rest = {S.y: 0, S.theta: 0, S.ydot: 0, S.thetadot: 0, **INPUTS_ZERO}
    if wheels == "tyred":
        rest |= {S.z1: 0, S.z2: 0, S.z1dot: 0, S.z2dot: 0}
    return rest


@dataclass(frozen=True)
class ExactGeometry:
    """Positions (x relative to the centre of mass, z absolute above the flat ground) and angles."""

    pivot: dict[str, tuple[sp.Expr, sp.Expr]]  # "front"/"rear" -> (x rel. CoM, Z)
    axle: dict[str, tuple[sp.Expr, sp.Expr]]
    contact: dict[str, tuple[sp.Expr, sp.Expr]]
    alpha: dict[str, sp.Expr]  # absolute swingarm angle to the ground
    alpha0: dict[str, sp.Expr]  # at the reference configuration
    phi: dict[str, sp.Expr]  # swingarm angle relative to the chassis
    wheelbase: sp.Expr  # horizontal distance between the contacts


def geometry(
    wheels: str, angles: dict[str, sp.Symbol] | None = None, front: str = "swingarm"
) -> ExactGeometry:
    """Exact positions of pivots, axles and contacts for rigid or tyred wheels.

    With ``angles`` (``{"front": a1, "rear": a2}``) the positions are written in those placeholder
    swingarm angles instead of their ``asin`` expressions (``alpha`` still holds the expressions),
    which keeps the solves of :func:`derive` small. With ``front="fork"`` the front is the
    telescopic fork of :mod:`derivation.fork`: its axle and contact, no front pivot, angle or
    ``phi``.
    """
    th, Zc = S.theta, S.H + S.y
    out: dict[str, dict] = {"pivot": {}, "axle": {}, "contact": {}, "alpha": {}, "alpha0": {}}
    if front == "fork":
        fg = fork.geometry(wheels)
        out["axle"]["front"], out["contact"]["front"] = fg.axle, fg.contact
    arms = (("rear", 2, -1),) if front == "fork" else (("front", 1, 1), ("rear", 2, -1))
    for side, i, sgn in arms:
        xp, zp = getattr(S, f"xp{i}"), getattr(S, f"zp{i}")
        l, rho = getattr(S, f"l{i}"), getattr(S, f"rho{i}")
        zr = getattr(S, f"zr{i}")
        base = zr if wheels == "rigid" else getattr(S, f"z{i}")
        # chassis rotation by theta, front down: body (x, z) -> (x cos + z sin, -x sin + z cos)
        Xp = xp * sp.cos(th) + zp * sp.sin(th)
        Zp = Zc - xp * sp.sin(th) + zp * sp.cos(th)
        Za = rho + base
        alpha = sp.asin((Zp - Za) / l)  # exact: the pivot height above the axle is l sin(alpha)
        alpha0 = sp.asin((S.H + zp - rho) / l)
        a = alpha if angles is None else angles[side]
        Xa = Xp + sgn * l * sp.cos(a)
        out["pivot"][side] = (Xp, Zp)
        out["axle"][side] = (Xa, Za)
        out["contact"][side] = (Xa, zr)
        out["alpha"][side] = alpha
        out["alpha0"][side] = alpha0
    a = out["alpha"] if angles is None else angles
    phi = {"rear": a["rear"] + th}
    if front != "fork":
        phi["front"] = a["front"] - th
    return ExactGeometry(
        pivot=out["pivot"],
        axle=out["axle"],
        contact=out["contact"],
        alpha=out["alpha"],
        alpha0=out["alpha0"],
        phi=phi,
        wheelbase=out["contact"]["front"][0] - out["contact"]["rear"][0],
    )


def linear_equivalent(wheels: str = "rigid") -> dict[sp.Symbol, sp.Expr]:
    """The linear model's geometric parameters read off the exact geometry at the reference configuration.

    ``alpha_i`` is the swingarm angle, ``r_i`` / ``h_i`` the horizontal / vertical distance from the
    pivot to the contact (the arms of the free bodies, Figs 3.3-3.4), ``L_i`` the horizontal distance
    from the centre of mass to the contact and ``H`` the centre-of-mass height above the contacts.
    Computed once per process and wheel model (a pure function of the symbols).
    """
    return dict(_linear_equivalent(wheels))


@functools.cache
def _linear_equivalent(wheels: str) -> dict[sp.Symbol, sp.Expr]:
    g = geometry(wheels)
    rest = rest_values(wheels)
    (xp1, zp1), (xp2, zp2) = g.pivot["front"], g.pivot["rear"]
    (xc1, zc1), (xc2, zc2) = g.contact["front"], g.contact["rear"]
    Zc = S.H + S.y
    raw = {
        S.alpha1: g.alpha["front"],
        S.alpha2: g.alpha["rear"],
        S.r1: xc1 - xp1,
        S.r2: xp2 - xc2,
        S.h1: zp1 - zc1,
        S.h2: zp2 - zc2,
        S.L1: xc1,
        S.L2: -xc2,
        S.H: Zc - zc1,
    }
    return {k: sp.simplify(v.subs(rest)) for k, v in raw.items()}


def _drive_loads(g: ExactGeometry, drive: Drive) -> tuple[list, dict]:
    """The drive's loads at the current configuration: the axle and contact move with the rear
    arm, the engine sprocket ``(xs2, zs2)`` from the pivot is fixed in the chassis and turns with it."""
    th = S.theta
    (Xp, Zp), (Xa, Za), (Xc, Zcon) = g.pivot["rear"], g.axle["rear"], g.contact["rear"]
    engine = (S.xs2 * sp.cos(th) + S.zs2 * sp.sin(th), -S.xs2 * sp.sin(th) + S.zs2 * sp.cos(th))
    return drive.rear_loads((Xa - Xp, Za - Zp), engine, (Xc - Xp, Zcon - Zp))


@dataclass(frozen=True)
class ExactEquations:
    layout: free_bodies.Layout
    wheels: str
    geometry: ExactGeometry
    yddot: sp.Expr
    thetaddot: sp.Expr
    z1ddot: sp.Expr | None
    z2ddot: sp.Expr | None
    R1: sp.Expr  # contact loads, totals (rigid: arm loads; tyred: tyre forces)
    R2: sp.Expr
    N1: sp.Expr  # swingarm loads
    N2: sp.Expr
    R1_static: sp.Expr
    R2_static: sp.Expr
    springs: dict[str, sp.Expr]
    travels: dict[str, sp.Expr]
    preloads: dict[sp.Symbol, sp.Expr]
    residual_moment: sp.Expr
    condition: sp.Expr


def _pitch_moment(loads: list[tuple[tuple[sp.Expr, sp.Expr], tuple[sp.Expr, sp.Expr]]]) -> sp.Expr:
    """I*thetaddot of the planar loads (point rel. CoM, force); theta is clockwise (front down)."""
    return -sp.Add(*[p[0] * f[1] - p[1] * f[0] for p, f in loads])


# placeholders of the swingarm angles while solving (shared, so the drive's pull is computed once)
_ANGLES = {"front": sp.Dummy("alpha1"), "rear": sp.Dummy("alpha2")}
_ANGLES0 = {"front": sp.Dummy("alpha1_0"), "rear": sp.Dummy("alpha2_0")}


def _lever_travels(
    g: ExactGeometry, fg: fork.ForkGeometry | None
) -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr]:
    """The lever travels Δs_1, Δs_2 (extension positive) and their rates, in the placeholders."""
    A, A0 = _ANGLES, _ANGLES0
    ds, dsdot = [], []
    for side, i in (("front", 1), ("rear", 2)):
        if side not in g.alpha:  # the fork: its travel along the axis, extension positive
            ds.append(-fg.compression)
            dsdot.append(-time_derivative(fg.compression))
            continue
        l, d = getattr(S, f"l{i}"), getattr(S, f"d{i}")
        ds.append(d * (g.phi[side] - A0[side]))
        # sin(A) l = Z_pivot - Z_axle, differentiated: cos(A) l A' = (Z_pivot - Z_axle)'
        height = g.pivot[side][1] - g.axle[side][1]
        adot = time_derivative(height) / (l * sp.cos(A[side]))
        phidot = adot - S.thetadot if side == "front" else adot + S.thetadot
        dsdot.append(d * phidot)
    return ds[0], ds[1], dsdot[0], dsdot[1]


def _surge_inertia(g: ExactGeometry, wheels: str) -> tuple[dict, list, dict]:
    """The surge acceleration, the chassis's and the arms' d'Alembert loads (none when rigid)."""
    from .tyred import longitudinal_inertia

    if wheels != "tyred":
        return {}, [], {}
    # whole-machine surge: the unsprung masses' d'Alembert forces at the axles
    Zc = S.H + S.y
    sides = (("front", 1), ("rear", 2))
    inertia = longitudinal_inertia(
        {  # the fork's lower legs balance forces along the axis: the point enters nothing
            i: (g.axle[s][0] - g.pivot[s][0], g.axle[s][1] - g.pivot[s][1])
            if s in g.pivot
            else (0, 0)
            for s, i in sides
        },
        {i: (g.axle[s][0], g.axle[s][1] - Zc) for s, i in sides},
    )
    acc = {S.xddot: inertia.acceleration}
    body_loads = [(p, (put(f[0], acc), f[1])) for p, f in inertia.body_loads]
    return acc, body_loads, inertia.arm_loads


def _wheel_loads(
    g: ExactGeometry,
    fg: fork.ForkGeometry | None,
    springs: free_bodies.SpringForces,
    arm_loads: dict,
    drive_values: dict,
    acc: dict,
) -> tuple[dict[int, sp.Expr], dict[int, sp.Expr]]:
    """The wheel loads from the arms' (or the fork's) balances, and each arm's unit stop load."""
    arms = free_bodies.swingarm_balances(arm_loads)
    loads, stop_load = {}, {}
    for side, i, Fi in (("front", 1, springs.F1), ("rear", 2, springs.F2)):
        if side not in g.pivot:  # the fork's lower legs along the current axis (fork.py)
            ground = [(g.contact[side], (-S.Fb1, S.R1)), *arm_loads.get(side, [])]
            loads[i] = put(fork.axial_wheel_load(fg.axis, Fi, ground, S.R1), acc)
            continue
        Xp, Zp = g.pivot[side]
        Xc, Zcon = g.contact[side]
        sgn = 1 if i == 1 else -1
        arm = {
            getattr(S, f"r{i}"): sgn * (Xc - Xp),
            getattr(S, f"h{i}"): Zp - Zcon,
            getattr(S, f"F{i}"): Fi,
        }
        loads[i] = put(put(put(arms[side].wheel_load, arm), drive_values), acc)
        # the contact load of a unit compressive lever force (the arm balance is linear in F_i):
        # what an end stop's torque about the pivot adds, as the springs' does
        lever_force = getattr(S, f"F{i}")
        stop_load[i] = put(put(sp.diff(arms[side].wheel_load, lever_force), arm), drive_values)
    return loads, stop_load


def _balances(
    g: ExactGeometry, body_loads: list, N1: sp.Expr, N2: sp.Expr
) -> tuple[sp.Expr, sp.Expr]:
    """The whole body's heave force and pitch moment with the wheel loads ``N1``, ``N2``."""
    G = S.m * S.g
    Zc = S.H + S.y
    pts = {
        1: (g.contact["front"][0], g.contact["front"][1] - Zc),
        2: (g.contact["rear"][0], g.contact["rear"][1] - Zc),
    }
    heave = N1 + N2 - G
    pitch = _pitch_moment(
        [(pts[1], (-S.Fb1, N1)), (pts[2], (S.Ft2 - S.Fb2, N2)), ((0, 0), (0, -G))] + body_loads
    )
    return heave, pitch


def _stopped_wheel_loads(
    layout: free_bodies.Layout,
    g: ExactGeometry,
    fg: fork.ForkGeometry | None,
    N: tuple[sp.Expr, sp.Expr],
    stop_load: dict[int, sp.Expr],
    back: dict,
    pre: dict,
) -> tuple[dict[str, sp.Expr], dict[int, sp.Expr], dict[int, sp.Expr]]:
    """The exact wheel travels ``Dh_i``, the arms' stop forces and the wheel loads with them."""
    # exact wheel travels and the end stops (zero at rest: the static position is off both
    # stops; derivation/elements_stop.py). The stop sits in the suspension, as the springs do:
    # the travel is the axle's displacement along the chassis's own vertical, Dh_i = l_i (sin
    # phi_i - sin phi_i0), from the swingarm angle RELATIVE TO THE CHASSIS (the ground-frame
    # height change l_i (sin alpha_i - sin alpha_i0) also moves with the chassis's pitch alone, so
    # stops on it let a pitching chassis rotate through them about its close-set pivots). Its
    # force acts as a torque F_stop_i l_i cos(phi_i) between arm and chassis, i.e. the lever force
    # F_stop_i l_i cos(phi_i)/d_i of equal virtual work (dq_i = -l_i cos(phi_i) dphi_i), on the
    # arm's balance like the springs'; linearized it is the vertical F_stop_i at the contact.
    dh, stop, W = {}, {}, {}
    for side, i in (("front", 1), ("rear", 2)):
        if side not in g.alpha:  # the fork: the reference axle point above the axle; its
            # stops act along the fork's axis (an AxisStop in the fork mount's force)
            dh[f"Dh{i}"] = fg.travel
            W[i] = layout.with_wheel_stop(i, N[i - 1], dh[f"Dh{i}"])
            continue
        l, d = getattr(S, f"l{i}"), getattr(S, f"d{i}")
        dh[f"Dh{i}"] = put(l * (sp.sin(g.phi[side]) - sp.sin(_ANGLES0[side])), back)
        e = layout.wheel_stops[i]
        stop[i] = e.force(e.travel(dh[f"Dh{i}"]))
        torque_arm = put(l * sp.cos(g.phi[side]), back)
        W[i] = N[i - 1] + (put(put(stop_load[i], back), pre) / d) * torque_arm * stop[i]
    return dh, stop, W


def _contacts(
    wheels: str, W1: sp.Expr, W2: sp.Expr, N1_static: sp.Expr, N2_static: sp.Expr
) -> tuple[sp.Expr, ...]:
    """``R1, R2, R1_static, R2_static, z1ddot, z2ddot``: the contact forces, the wheels' motion."""
    from .tyred import tyre_force, wheel_balance

    if wheels != "tyred":
        return W1, W2, N1_static, N2_static, None, None
    R1_static = N1_static + S.m1 * S.g
    R2_static = N2_static + S.m2 * S.g
    R1 = Ramp(tyre_force(R1_static, S.kt1, S.ct1, 1))  # unilateral contact
    R2 = Ramp(tyre_force(R2_static, S.kt2, S.ct2, 2))
    z1ddot = wheel_balance(S.m1, R1, W1, S.z1ddot)
    z2ddot = wheel_balance(S.m2, R2, W2, S.z2ddot)
    return R1, R2, R1_static, R2_static, z1ddot, z2ddot


def derive(
    layout: free_bodies.Layout, wheels: str = "rigid", drive: Drive = DRIVES["chain"]
) -> ExactEquations:
    """Exact equations of motion by the force/moment route (swingarm free bodies + whole body)."""
    from .equations_of_motion import solve_preloads

    # the swingarm angles are carried as placeholders A_i (reference A0_i) and replaced by their
    # asin expressions at the end: the solves stay small and nothing is simplified by hand
    A, A0 = _ANGLES, _ANGLES0
    g = geometry(wheels, A, layout.front)
    back = {A[k]: g.alpha[k] for k in g.alpha} | {A0[k]: g.alpha0[k] for k in g.alpha}
    rest = rest_values(wheels) | {A[k]: A0[k] for k in g.alpha}
    fg = fork.geometry(wheels) if layout.fork else None
    springs = free_bodies.spring_forces(layout, _lever_travels(g, fg))
    drive_loads, drive_values = _drive_loads(g, drive)
    acc, body_loads, arm_loads = _surge_inertia(g, wheels)
    # the chain pull on the rear arm and wheel; its reaction on the engine sprocket is internal
    # to the free body of the whole balances (chassis, arms and wheels), so it enters there as
    # the changed wheel load alone
    arm_loads = arm_loads | {"rear": [*arm_loads.get("rear", []), *drive_loads]}
    loads, stop_load = _wheel_loads(g, fg, springs, arm_loads, drive_values, acc)
    # static equilibrium at the reference configuration: solve the preloads
    N1s, N2s = put(loads[1], rest), put(loads[2], rest)
    heave0, pitch0 = (put(e, rest) for e in _balances(g, body_loads, N1s, N2s))
    pre, condition, residual = solve_preloads(
        heave0, pitch0, layout.preloads, layout.name, tidy=sp.together
    )
    pre = {k: put(v, back) for k, v in pre.items()}
    condition = put(condition, back)
    residual = put(residual, back)
    N1 = put(put(loads[1], back), pre)
    N2 = put(put(loads[2], back), pre)
    N1_static = sp.together(put(put(N1s, back), pre))
    N2_static = sp.together(put(put(N2s, back), pre))
    dh, stop, W = _stopped_wheel_loads(layout, g, fg, (N1, N2), stop_load, back, pre)
    heave, pitch = _balances(g, body_loads, W[1], W[2])
    heave, pitch = put(heave, back), put(pitch, back)
    R1, R2, R1_static, R2_static, z1ddot, z2ddot = _contacts(
        wheels, W[1], W[2], N1_static, N2_static
    )
    names = ("F", "F1", "F2", "F1_independent", "F2_independent", "delta", "delta1", "delta2")
    spring_out = {n: put(put(getattr(springs, n), back), pre) for n in names}
    spring_out |= {
        f"F_stop{i}": stop[i]
        if i in stop
        else layout.stop_force(i, dh[f"Dh{i}"], spring_out[f"delta{i}"])
        for i in (1, 2)
    }
    return ExactEquations(
        layout=layout,
        wheels=wheels,
        geometry=geometry(wheels, front=layout.front),
        yddot=heave / S.m,
        thetaddot=pitch / S.I,
        z1ddot=z1ddot,
        z2ddot=z2ddot,
        R1=R1,
        R2=R2,
        N1=N1,
        N2=N2,
        R1_static=R1_static,
        R2_static=R2_static,
        springs=spring_out,
        travels=dh,
        preloads=pre,
        residual_moment=residual,
        condition=condition,
    )


@dataclass(frozen=True)
class GeometricStiffness:
    """What the exact rigid-wheel model's linearization has and the linear (Taylor) model drops.

    Both are stiffness matrices ``K`` (``M qddot + C qdot + K q = ...``) in the coordinates
    ``(y, theta)``, rows heave (N/m, N/rad) and pitch (N*m/m, N*m/rad), in terms of the static
    wheel loads ``R1``, ``R2`` (the symbols stand for ``R1_static``, ``R2_static`` here):

    * ``lever_arm``: the wheel load of a massless arm is ``R_i = F_i d_i/r_i`` with the current
      lever ``r_i = l_i cos(alpha_i)``, so a rotation of the arm changes it by
      ``dR_i = R_i0 tan(alpha_i) d alpha_i`` at constant spring force; it enters the heave balance
      and, through the contact's arm ``x_i``, the pitch balance;
    * ``contact_shift``: the contact points move horizontally, ``x_i = X_pivot_i +- l_i cos(alpha_i)``,
      so the static load's moment about the centre of mass changes by ``R_i0 dX_i``; pitch only.

    The linear model keeps ``r_i`` and ``L_i`` constant; everything else of the two linearizations
    is the same under :func:`linear_equivalent` (``tests/test_exact_linearization.py``). The
    expressions use the equivalent linear-model parameters: ``alpha_i`` for the reference angle
    ``asin((H + zp_i - rho_i)/l_i)``, ``r_i = l_i cos(alpha_i)`` and the pivot height above the
    ground ``h_i = rho_i + l_i sin(alpha_i)``, the contacts ``L_i`` ahead of / behind the centre of
    mass; ``xp_i`` is the pivot's distance ahead of the centre of mass. :meth:`in_exact_parameters` turns them back into the exact model's own parameters.
    """

    lever_arm: sp.Matrix
    contact_shift: sp.Matrix
    dalpha: dict[str, tuple[sp.Expr, sp.Expr]]  # d alpha_i/d(y, theta) at the reference
    dx_contact: dict[str, tuple[sp.Expr, sp.Expr]]  # d x_i/d(y, theta) at the reference

    @property
    def total(self) -> sp.Matrix:
        return self.lever_arm + self.contact_shift

    @staticmethod
    def in_exact_parameters(e: sp.Expr) -> sp.Expr:
        """Substitute the exact geometry for the equivalent linear-model parameters in ``e``."""
        mapping = linear_equivalent("rigid")
        names = (S.alpha1, S.alpha2, S.r1, S.r2, S.h1, S.h2, S.L1, S.L2)
        return e.subs({k: mapping[k] for k in names})


@functools.cache
def geometric_stiffness() -> GeometricStiffness:
    """The two geometric stiffness terms of the exact rigid-wheel models at the reference, in closed
    form (computed once per process; the matrices are immutable)."""
    g = geometry("rigid")
    rest = rest_values("rigid")
    coords = (S.y, S.theta)
    # readable form: the reference angles alpha_i0 = asin((H + zp_i - rho_i)/l_i) as the symbols
    # alpha_i (|alpha_i| < pi/2, so sqrt(1 - sin^2) = cos), r_i = l_i cos(alpha_i), and the pivot
    # height above the ground h_i = rho_i + l_i sin(alpha_i)
    angle = {
        getattr(S, f"zp{i}"): getattr(S, f"l{i}") * sp.sin(getattr(S, f"alpha{i}"))
        - S.H
        + getattr(S, f"rho{i}")
        for i in (1, 2)
    }
    short = {S.l1 * sp.cos(S.alpha1): S.r1, S.l2 * sp.cos(S.alpha2): S.r2}
    short |= {
        getattr(S, f"l{i}") * sp.sin(getattr(S, f"alpha{i}")): getattr(S, f"h{i}")
        - getattr(S, f"rho{i}")
        for i in (1, 2)
    }

    # sqrt(1 - sin^2 alpha_i) = cos(alpha_i) written in directly: simplify found it, with an Abs
    # to drop, in two more passes over the larger forms (a second of the derivation)
    cos = {
        sp.Pow(1 - sp.sin(a) ** 2, sp.Rational(k, 2)): sp.cos(a) ** k
        for a in (S.alpha1, S.alpha2)
        for k in (1, -1)
    }

    def readable(e: sp.Expr) -> sp.Expr:
        return sp.simplify(sp.expand(e.subs(angle).xreplace(cos)).subs(short))

    lever = sp.zeros(2, 2)
    shift = sp.zeros(2, 2)
    dalpha, dx = {}, {}
    for side, R0, x0 in (("front", S.R1, S.L1), ("rear", S.R2, -S.L2)):  # x0: contact rel. CoM
        a0 = getattr(S, "alpha1" if side == "front" else "alpha2")
        da = tuple(readable(sp.diff(g.alpha[side], q).subs(rest)) for q in coords)
        dxc = tuple(readable(sp.diff(g.contact[side][0], q).subs(rest)) for q in coords)
        dalpha[side], dx[side] = da, dxc
        for j in range(2):
            dR = R0 * sp.tan(a0) * da[j]  # lever-arm change at constant spring force
            lever[0, j] += -dR  # heave: m yddot = R1 + R2 - G, K = -d(force)/dq
            lever[1, j] += x0 * dR  # pitch: I thetaddot = -sum x_i R_i
            shift[1, j] += R0 * dxc[j]
    return GeometricStiffness(sp.ImmutableMatrix(lever), sp.ImmutableMatrix(shift), dalpha, dx)
