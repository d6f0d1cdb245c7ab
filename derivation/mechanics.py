"""An independent route: Lagrange's equations with sympy.physics.mechanics (icsus cross-check).

The force/moment route of ``free_bodies`` -> ``balances`` (and :mod:`derivation.exact`) is derived a
second time from energies: kinetic energy of the chassis (and the unsprung masses), the spring
potentials of the layout's elements (:meth:`derivation.elements.Element.potential`, preload
included, e.g. ``F0*delta + k*delta**2/2``), gravity, their Rayleigh dissipation (e.g.
``c*deltadot**2/2``) and the generalized forces of the traction/brake forces from the virtual work of
their contact points (points of the swingarm, ``v2pt_theory``); with tyred wheels the surge row
gives the machine's acceleration and each unsprung mass's d'Alembert force ``-m_i Xddot`` does
virtual work at its arm's axle; the tyre pushes and never pulls, ``max(0, .)``, as in the force
route. The end stops of :mod:`derivation.elements_stop` enter as potentials of the wheel travels.
A telescopic-fork front (a layout whose ``front`` is ``"fork"``) is written here from the frames
(:func:`_fork_front`): the axle slides on an axis fixed in the chassis, the fork's elements (its
end stops among them) are potentials and dissipations of the slider travel, and the brake force
does virtual work at the contact as a point of the lower legs, which turn with the chassis.
Preloads (and static tyre loads) are
solved from this route's own static equilibrium. Tests compare the two routes; the mechanics
derivation is kept out of ``make derive`` (tests only), the emitted models come from the faster
force route.

The linear route uses the thesis's kinematics (eqs 3-4, 33-35); there the horizontal lever arm
``r_i`` of the free bodies does not exist: virtual work through the swingarm rotation fixes it to
``l_i cos(alpha_i)``. :func:`conservative_condition` states this.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.physics import mechanics as me

from . import free_bodies, kinematics
from .algebra import linear_root
from .elements import MOUNTS
from .elements_stop import END_STOPS
from .symbols import S

__all__ = ["LagrangeModel", "derive", "conservative_condition", "element_energies"]


@dataclass(frozen=True)
class LagrangeModel:
    """Equations ``residual(qddot, qdot, q, u) = 0`` in table symbols (surge row removed)."""

    coordinates: tuple[sp.Symbol, ...]  # y, theta (, z1, z2)
    velocities: tuple[sp.Symbol, ...]
    accelerations: tuple[sp.Symbol, ...]
    residual: sp.Matrix  # d/dt dL/dqdot - dL/dq + dD/dqdot - Q
    statics: dict[sp.Symbol, sp.Expr]  # preloads and static tyre loads of this route
    residual_moment: sp.Expr  # pitch residual at rest (interconnected: the equilibrium condition)


def conservative_condition(layout: free_bodies.Layout | None = None) -> dict[str, sp.Expr]:
    """Expressions that vanish iff the force route equals the Lagrange route (a potential exists).

    The free body gives a lever ratio ``dR_i/dF_i = d_i/r_i``; virtual work through the swingarm
    gives ``dDs_i/dDh_i = beta_i = d_i/(l_i cos alpha_i)`` (eq 4). Equal iff ``r_i = l_i cos alpha_i``.
    """
    arms = free_bodies.swingarm_balances()
    kin = kinematics.derive()
    out = {}
    for side, i in (("front", 1), ("rear", 2)):
        r = getattr(S, f"r{i}")
        ratio = sp.diff(arms[side].wheel_load, getattr(S, f"F{i}"))
        (r_cons,) = sp.solve(sp.Eq(ratio, kin[side].beta), r)
        out[side] = r - r_cons
    return out


def element_energies(layout: free_bodies.Layout, ds1: sp.Expr, ds2: sp.Expr):
    """Potential and Rayleigh dissipation of the layout's elements (preloads included), from the
    same element list as the force route but through their energies, and the preloads."""
    t = me.dynamicsymbols._t
    V, D = sp.S.Zero, sp.S.Zero
    for e in layout.elements:
        x = MOUNTS[e.mount].travel(ds1, ds2)
        V += e.potential(x)
        D += e.dissipation_at(x, sp.diff(x, t))
    return V, D, list(layout.preloads)


def _chain_forces(N, B, pivot, axle, contact, arm) -> list:
    """The chain pull as two forces whose virtual work enters Lagrange's equations.

    Written here from the angles of the run, independently of :mod:`derivation.chain_drive`: the
    engine sprocket (centre ``xs2, zs2`` from the pivot in the chassis frame, radius ``rs1``) and
    the rear sprocket (on the axle, ``rs2``) have the outer tangent at the angle
    ``beta = atan2(D) - asin((rs2 - rs1)/|D|)`` (``D`` from the axle to the engine sprocket); its
    normal ``n`` points up from the run. The tension follows from the free-spinning wheel's moment
    balance, ``Tc rs2 = Ft2 * (axle height above the contact)``; the force ``Tc u`` acts on the
    rear sprocket's tangent point (moving with the arm: the wheel's spin does no net work, its
    moment balance holds), ``-Tc u`` on the engine sprocket's (moving with the chassis).
    """
    E0 = pivot.locatenew("S2", S.xs2 * B.x + S.zs2 * B.z)  # engine sprocket centre
    D = E0.pos_from(axle)
    dx, dz = D.dot(N.x), D.dot(N.z)
    beta = sp.atan2(dz, dx) - sp.asin((S.rs2 - S.rs1) / sp.sqrt(dx**2 + dz**2))
    u = sp.cos(beta) * N.x + sp.sin(beta) * N.z
    n = -sp.sin(beta) * N.x + sp.cos(beta) * N.z
    tension = S.Ft2 * axle.pos_from(contact).dot(N.z) / S.rs2
    Q = pivot.locatenew("Q2", axle.pos_from(pivot) + S.rs2 * n)
    Q.v2pt_theory(pivot, N, arm)  # instantaneously a point of the arm
    E = pivot.locatenew("E2", E0.pos_from(pivot) + S.rs1 * n)
    E.v2pt_theory(pivot, N, B)  # instantaneously a point of the chassis
    return [(Q, tension * u), (E, -tension * u)]


def _fork_front(N, O, G, B, y, th, base, zr, kinematics_: str):
    """The telescopic fork's axle, contact, slider travel and wheel travel (compression positive).

    Written from the frames, independently of :mod:`derivation.fork`: the slider axis is fixed in
    the chassis, ``-sin(rake) B.x + cos(rake) B.z`` (upwards, top tilted back), through the
    chassis point ``Q`` where the axle sits at the reference (``L1`` ahead of the centre of mass,
    ``rho1`` above the ground). The axle is ``Q + s*axis``: with exact kinematics ``s`` keeps it
    at ``rho1 + base`` above the ground (rigid wheel: the road, tyred: the wheel's own height),
    with linear kinematics it is the first-order travel ``s = -(y - L1 theta - base)/cos(rake)``
    along the axis at rest. The lower legs and wheel translate along the slider and turn with the
    chassis, so the contact below the axle is a point of the frame ``B`` (``v2pt_theory``): the
    brake force's virtual work goes through the slider and the bushings do none.
    """
    axis = -sp.sin(S.rake) * B.x + sp.cos(S.rake) * B.z
    Q = G.locatenew("Q1", S.L1 * B.x + (S.rho1 - S.H) * B.z)
    if kinematics_ == "exact":
        s = (S.rho1 + base - Q.pos_from(O).dot(N.z)) / axis.dot(N.z)
        wheel_travel = S.rho1 + base - Q.pos_from(O).dot(N.z)  # the axle towards the point Q
    else:
        dh = y - S.L1 * th - base  # eqs 33-35
        s = -dh / sp.cos(S.rake)
        wheel_travel = -dh
    W = Q.locatenew("Ax1", s * axis)
    W.set_vel(N, W.pos_from(O).dt(N))
    # the contact: below the axle on the road (exact), rho1 below it in the chassis (linear)
    C = W.locatenew("C1", -(S.rho1 + base - zr) * N.z if kinematics_ == "exact" else -S.rho1 * B.z)
    C.v2pt_theory(W, N, B)
    # the slider's extension (the Ds1 of the mounts, extension positive) and the wheel travel
    return W, C, -s, wheel_travel


def _seated_rider(N, O, G, B, y_r):
    """The seated rider's split of the sprung body (derivation/rider.py), from body properties.

    The chassis keeps ``m - m_r`` with its centre of mass where chassis and upper body together
    have theirs at ``G``, and the pitch inertia about it that makes up ``I`` with the upper body
    a point at the seat; the upper body is a particle carried fore and aft with the seat point
    and moving vertically by ``y_r`` from static on the seat spring (potential with a preload
    of its own, ``Fr_static``, solved from this route's statics) and damper. Returns the bodies,
    the potential, the dissipation and the preload unknown.
    """
    t = me.dynamicsymbols._t
    mc = S.m - S.m_r
    xc, zc = -S.m_r * S.x_seat / mc, -S.m_r * S.z_seat / mc
    Ic = S.I - S.m_r * (S.x_seat**2 + S.z_seat**2) - mc * (xc**2 + zc**2)
    Gc = G.locatenew("Gc", xc * B.x + zc * B.z)
    Gc.v2pt_theory(G, N, B)
    chassis = me.RigidBody("chassis", Gc, B, mc, (me.inertia(B, 0, Ic, 0), Gc))
    seat = G.locatenew("Seat", S.x_seat * B.x + S.z_seat * B.z)
    seat.v2pt_theory(G, N, B)
    height = S.H + S.z_seat
    upper = O.locatenew("Rider", seat.pos_from(O).dot(N.x) * N.x + (height + y_r) * N.z)
    upper.set_vel(N, upper.pos_from(O).dt(N))
    rider = me.Particle("rider", upper, S.m_r)
    k_r = S.m_r * (2 * sp.pi * S.f_r) ** 2
    c_r = 2 * S.zeta_r * sp.sqrt(k_r * S.m_r)
    compression = seat.pos_from(O).dot(N.z) - height - y_r  # seat up, rider down: compressed
    preload = sp.Symbol("Fr_static", real=True)
    V = preload * compression + k_r * compression**2 / 2
    V += mc * S.g * Gc.pos_from(O).dot(N.z) + S.m_r * S.g * (height + y_r)
    D = c_r * sp.diff(compression, t) ** 2 / 2
    return [chassis, rider], V, D, preload


def _drop_vanishing(expr: sp.Expr, accelerations) -> sp.Expr:
    """``expr`` (linear in ``accelerations``) without the terms whose coefficient simplifies to
    zero; a coefficient that does not vanish stays (and the checks below catch it)."""
    for a in accelerations:
        coeff = sp.diff(expr, a)
        if coeff != 0 and sp.cancel(sp.expand(coeff)) == 0:
            expr = expr.xreplace({a: sp.S.Zero})
    return expr


def _swingarm_exact(N, O, G, B, th, base, zr, i: int, sgn: int):
    """The exact swingarm ``i``: its axle, pivot, arm frame, contact, lever and wheel travels."""
    xp, zp = getattr(S, f"xp{i}"), getattr(S, f"zp{i}")
    l, rho, d = getattr(S, f"l{i}"), getattr(S, f"rho{i}"), getattr(S, f"d{i}")
    P = G.locatenew(f"P{i}", xp * B.x + zp * B.z)
    P.v2pt_theory(G, N, B)
    height = P.pos_from(O).dot(N.z) - rho - base  # pivot above the axle = l sin(alpha)
    alpha = sp.asin(height / l)
    alpha0 = sp.asin((S.H + zp - rho) / l)
    A = N.orientnew(f"A{i}", "Axis", (sgn * alpha, N.y))
    W = P.locatenew(f"Ax{i}", sgn * l * A.x)
    W.v2pt_theory(P, N, A)
    C = P.locatenew(f"C{i}", sgn * l * A.x - (rho + base - zr) * N.z)
    C.v2pt_theory(P, N, A)
    ds = d * (alpha - sgn * th - alpha0)  # relative angle phi_i - phi_i0
    # exact wheel travel, compression positive: the axle towards the chassis along the
    # chassis's vertical, from the arm's angle relative to the chassis (derivation.exact)
    travel = -l * (sp.sin(alpha - sgn * th) - sp.sin(alpha0))
    return W, P, A, C, ds, travel


def _swingarm_linear(N, G, B, kin, dh, i: int, sgn: int):
    """The linear-kinematics swingarm ``i`` (the kinematics ``kin`` of its side, the wheel travel
    ``dh`` of eqs 33-35): its axle, pivot, arm frame, contact, lever and wheel travels."""
    l, a0 = getattr(S, f"l{i}"), getattr(S, f"alpha{i}")
    h, L = getattr(S, f"h{i}"), getattr(S, f"L{i}")
    phi = kin.dalpha_of_dh.subs(getattr(S, f"Dh{i}"), dh)  # eq 3
    ds = kin.ds_of_dh.subs(getattr(S, f"Dh{i}"), dh)  # eq 4
    rx = l * sp.cos(a0)  # horizontal pivot-to-contact distance of the kinematics
    P = G.locatenew(f"P{i}", sgn * (L - rx) * B.x + (h - S.H) * B.z)
    P.v2pt_theory(G, N, B)
    A = B.orientnew(f"A{i}", "Axis", (sgn * phi, B.y))
    W = P.locatenew(f"Ax{i}", sgn * rx * A.x - (h - getattr(S, f"rho{i}")) * A.z)
    W.v2pt_theory(P, N, A)
    C = P.locatenew(f"C{i}", sgn * rx * A.x - h * A.z)
    C.v2pt_theory(P, N, A)
    return W, P, A, C, ds, -dh


def _wheel_points(layout, kinematics_: str, N, O, G, B, y, th, base, zr):
    """The axles, pivots, arm frames, contacts, lever travels and wheel travels by wheel."""
    axles, pivots, arms, contacts, ds, travel = {}, {}, {}, {}, {}, {}
    fork_front = getattr(layout, "front", "swingarm") == "fork"
    if fork_front:  # the telescopic fork: its slider written here from the frames (docstring)
        axles[1], contacts[1], ds[1], travel[1] = _fork_front(
            N, O, G, B, y, th, base[1], zr[1], kinematics_
        )
    if kinematics_ != "exact":
        kin = kinematics.derive()
        dh = {1: y - S.L1 * th - base[1], 2: y + S.L2 * th - base[2]}  # eqs 33-35
    for i, sgn, side in ((1, 1, "front"), (2, -1, "rear")):
        if i in axles:
            continue
        if kinematics_ == "exact":
            parts = _swingarm_exact(N, O, G, B, th, base[i], zr[i], i, sgn)
        else:
            parts = _swingarm_linear(N, G, B, kin[side], dh[i], i, sgn)
        axles[i], pivots[i], arms[i], contacts[i], ds[i], travel[i] = parts
    return axles, pivots, arms, contacts, ds, travel


def _tyre_wheels(N, O, X, wheel_heights: dict, zr: dict, axles: dict):
    """The tyred wheels' particles, their potential, the static tyre loads (unknowns of the
    statics) and the tyre and surge forces on them."""
    t = me.dynamicsymbols._t
    bodies, V, unknowns, forces = [], sp.S.Zero, [], []
    for i, z in wheel_heights.items():
        W = O.locatenew(f"W{i}", z * N.z)  # vertical motion only (module docstring)
        W.set_vel(N, z.diff(t) * N.z)
        mi = getattr(S, f"m{i}")
        bodies.append(me.Particle(f"wheel{i}", W, mi))
        V += mi * S.g * z
        Ps = sp.Symbol(f"P{i}_static", positive=True)  # a loaded tyre: max(0, Ps) = Ps at rest
        unknowns.append(Ps)
        kt, ct = getattr(S, f"kt{i}"), getattr(S, f"ct{i}")
        tyre = sp.Max(0, Ps + kt * (zr[i] - z) + ct * (zr[i].diff(t) - z.diff(t)))
        forces.append((W, tyre * N.z))
        # the wheel rides on its arm: its surge d'Alembert force acts at the arm's axle
        forces.append((axles[i], -mi * X.diff(t, 2) * N.x))
    return bodies, V, unknowns, forces


def _in_table_symbols(eom, q, X, zr, tyred: bool, seated: bool):
    """The equations but the surge row in the table's symbols, the surge eliminated, with the
    table's coordinates, velocities and accelerations."""
    t = me.dynamicsymbols._t
    names = ["y", "theta"] + (["z1", "z2"] if tyred else []) + (["y_r"] if seated else [])
    qs = [getattr(S, n) for n in names]
    qds = [getattr(S, n + "dot") for n in names]
    qdds = [getattr(S, n + "ddot") for n in names]
    Xdd = sp.Symbol("Xddot", real=True)
    sub = {X.diff(t, 2): Xdd, X.diff(t): sp.Symbol("Xdot", real=True)}
    for qi, sd, sdd in zip(q[1:], qds, qdds, strict=True):
        sub |= {qi.diff(t, 2): sdd, qi.diff(t): sd}
    sub |= {zr[1].diff(t): S.zr1dot, zr[2].diff(t): S.zr2dot}
    sub2 = {qi: s_ for qi, s_ in zip(q[1:], qs, strict=True)} | {zr[1]: S.zr1, zr[2]: S.zr2}
    sub2[X] = sp.Symbol("X", real=True)
    # xreplace: the dynamic symbols and their derivatives are replaced structurally (the highest
    # derivative matches first), the same as subs and far cheaper on these expressions
    res = eom[1:, :].xreplace(sub).xreplace(sub2)
    surge = eom[0, 0].xreplace(sub).xreplace(sub2)
    if seated:  # the split body's fore-aft terms cancel (m_c x_c + m_r x_seat = 0): say so
        surge = _drop_vanishing(surge, qdds)
        res = res.applyfunc(lambda e: _drop_vanishing(e, [Xdd]))
    if tyred:  # the surge row gives the machine's acceleration; it drives the other rows
        xdd = linear_root(surge, Xdd)
        if xdd.has(*qdds):
            raise RuntimeError("heave/pitch accelerations enter the surge balance")
        res = res.xreplace({Xdd: xdd})
    if res.has(Xdd):
        raise RuntimeError("surge couples into the heave/pitch equations")
    return res, qs, qds, qdds


def _solve_statics(res, states: list, unknowns: list) -> tuple[dict, sp.Expr]:
    """The static preloads and tyre loads at rest (``states`` and inputs zero), and the residual
    pitch moment (zero when the pitch row is solved too)."""
    rest = {s_: 0 for s_ in states} | {
        S.zr1: 0,
        S.zr2: 0,
        S.zr1dot: 0,
        S.zr2dot: 0,
        S.Ft2: 0,
        S.Fb1: 0,
        S.Fb2: 0,
    }
    static_eqs = list(res.xreplace({k: sp.S.Zero for k in rest}))
    pitch_row = static_eqs.pop(1)  # theta row
    if len(unknowns) == len(static_eqs) + 1:  # two preloads: pitch is solvable too
        static_eqs.append(pitch_row)
        pitch_row = None
    Amat, bvec = sp.linear_eq_to_matrix(static_eqs, unknowns)  # linear in preloads and tyre loads
    if Amat.rank() != len(unknowns):
        raise RuntimeError("the Lagrange route's static equilibrium is not unique")
    statics = dict(zip(unknowns, Amat.LUsolve(bvec), strict=True))
    residual_moment = sp.S.Zero if pitch_row is None else pitch_row.xreplace(statics)
    return statics, residual_moment


def derive(
    layout: free_bodies.Layout,
    kinematics_: str = "linear",
    wheels: str = "rigid",
    rider: str = "rigid",
) -> LagrangeModel:
    """Lagrange's equations of a layout (linear or exact kinematics, rigid or tyred wheels, a
    rigid or a seated rider)."""
    if kinematics_ == "linear":  # the elements of the linear kinematics (Element.linearized)
        layout = layout.linearized()
    t = me.dynamicsymbols._t
    X, y, th = me.dynamicsymbols("X y theta")
    zr1, zr2 = me.dynamicsymbols("zr1 zr2")
    q = [X, y, th]
    tyred = wheels == "tyred"
    if tyred:
        z1, z2 = me.dynamicsymbols("z1 z2")
        q += [z1, z2]
        base = {1: z1, 2: z2}
    else:
        base = {1: zr1, 2: zr2}
    zr = {1: zr1, 2: zr2}
    N = me.ReferenceFrame("N")  # x forward, z up; y to the left, so +theta about y = front down
    O = me.Point("O")
    O.set_vel(N, 0)
    B = N.orientnew("B", "Axis", (th, N.y))
    G = O.locatenew("G", X * N.x + (S.H + y) * N.z)
    G.set_vel(N, G.pos_from(O).dt(N))
    seated = rider == "seated"
    if seated:
        y_r = me.dynamicsymbols("y_r")
        q += [y_r]
        bodies, V, D_rider, rider_preload = _seated_rider(N, O, G, B, y_r)
    else:
        chassis = me.RigidBody("chassis", G, B, S.m, (me.inertia(B, 0, S.I, 0), G))
        bodies = [chassis]
        V = S.m * S.g * (S.H + y)
        D_rider = sp.S.Zero
    axles, pivots, arms, contacts, ds, travel = _wheel_points(
        layout, kinematics_, N, O, G, B, y, th, base, zr
    )
    Vs, D, pre = element_energies(layout, ds[1], ds[2])
    V += Vs
    D += D_rider
    # the end stops at the wheels (the fork's act along its axis: an element of the layout above)
    stops = getattr(layout, "wheel_stops", END_STOPS)
    V += sp.Add(*[e.potential(travel[i]) for i, e in stops.items()])
    forces = [(contacts[1], -S.Fb1 * N.x), (contacts[2], (S.Ft2 - S.Fb2) * N.x)]
    forces += _chain_forces(N, B, pivots[2], axles[2], contacts[2], arms[2])
    unknowns = list(pre) + ([rider_preload] if seated else [])
    if tyred:
        wheel_bodies, V_wheels, tyre_loads, tyre_forces = _tyre_wheels(N, O, X, base, zr, axles)
        bodies += wheel_bodies
        V += V_wheels
        unknowns += tyre_loads
        forces += tyre_forces
    Lag = me.Lagrangian(N, *bodies) - V
    lm = me.LagrangesMethod(Lag, q, forcelist=forces, frame=N)
    eom = lm.form_lagranges_equations()
    eom = eom + sp.Matrix([sp.diff(D, qi.diff(t)) for qi in q])
    res, qs, qds, qdds = _in_table_symbols(eom, q, X, zr, tyred, seated)
    statics, residual_moment = _solve_statics(res, [*qs, *qds, *qdds], unknowns)
    return LagrangeModel(
        coordinates=tuple(qs),
        velocities=tuple(qds),
        accelerations=tuple(qdds),
        residual=res.xreplace(statics),
        statics=statics,
        residual_moment=residual_moment,
    )
