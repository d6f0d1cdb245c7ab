"""The thesis's hub-centre steering linkage (§6, Figs 5.1-5.3) and mobile variants, in named stages.

Stages, one function each: :func:`geometry` (points and axes) -> :func:`loop_closure` (one
constraint per closed rod) -> :func:`solution` (the wheel steer angle delta(phi_h, a1) and what
follows from it: trail, caster, transmission angles) -> :func:`linearization` (the implicit-function
derivatives, and their Taylor values about straight-ahead at static ride height).
:func:`constraints` holds every rigid rod (a pair's second rod too) for the mobility count by
Jacobian rank, :func:`gruebler` the Kutzbach-Gruebler count from :func:`bodies_and_joints`.

Frame: the chassis, origin at the static front axle centre, x forward, y left, z up, chassis level
(no pitch). Every point is given at its straight-ahead, static-ride-height position; bodies move
from there by rotations:

* the handlebar turns by ``phi_h`` about the chassis-fixed head axis;
* the front swingarm turns about its pivot (a transverse axis, ``l1`` behind and above the axle at
  the static swingarm angle ``alpha1``) to the instantaneous angle ``a1``; the relay (bracket) is
  fixed in the swingarm;
* the hub carrier (which holds the kingpin) is joined to the swingarm's end at the static axle
  centre: fixed in the swingarm (``arm``) or turning there by ``theta_c``, held by an upper link
  (``parallelogram``);
* the relay turns by ``psi`` about its axis; the hub turns by ``delta`` about the kingpin.

Angles are positive counter-clockwise seen from above (a left turn). Rod lengths are those at the
static position, so every geometry assembles there. A rod stage is a single rod or, as in the
thesis's four-rod arrangement, a mirrored pair (the second rod is the first mirrored in the
symmetry plane y = 0). A pair over-constrains its stage: the loop is closed on the first rod and the
length mismatch of the second is an output (zero only for a mirror-compatible geometry). With a
ball-and-slider end (``slider-pair``) the second rod's ball at the relay slides by ``s1`` / ``s2``
on a pin fixed in the relay along the rod's static direction; the closure solves the slides with
the other unknowns, and virtual work on a slide says that the rod carries no force.

No number lives here.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.physics import units as u

from .algebra import substitute as put
from .symbols import TABLE as SUSPENSION_TABLE
from .symbols import SymbolInfo

__all__ = [
    "STEERING_TABLE",
    "LAYOUTS",
    "Layout",
    "Geometry",
    "geometry",
    "loop_closure",
    "solution",
    "linearization",
    "constraints",
    "bodies_and_joints",
    "gruebler",
    "spec",
    "verification_section",
]

_m, _rad, _N = u.meter, u.radian, u.newton
_EQ = "§6 Fig 5.3"  # the thesis's sketch; it gives no equations or dimensions

_ENTRIES: list[tuple[str, str, sp.Expr, str, str, str]] = [
    # name, description, unit, thesis reference, latex, kind
    (
        "phi_h",
        "handlebar angle from straight ahead, positive to the left",
        _rad,
        _EQ,
        r"\varphi_h",
        "input",
    ),
    (
        "a1",
        "instantaneous front swingarm angle to the ground (alpha1 at static ride height)",
        _rad,
        _EQ,
        "a_1",
        "input",
    ),
    (
        "psi",
        "relay (bracket) rotation about its axis, positive to the left",
        _rad,
        _EQ,
        r"\psi",
        "state",
    ),
    (
        "delta",
        "wheel steer angle about the kingpin, positive to the left",
        _rad,
        _EQ,
        r"\delta",
        "state",
    ),
    (
        "hb_x",
        "steering head (handlebar) axis: x of its point in the symmetry plane",
        _m,
        _EQ,
        "x_h",
        "parameter",
    ),
    (
        "hb_z",
        "steering head (handlebar) axis: z of its point in the symmetry plane",
        _m,
        _EQ,
        "z_h",
        "parameter",
    ),
    (
        "hb_rake",
        "steering head (handlebar) axis angle from vertical, top tilted back",
        _rad,
        _EQ,
        r"\epsilon_h",
        "parameter",
    ),
    ("b_x", "handlebar arm's tie-rod joint, x at straight ahead", _m, _EQ, "x_b", "parameter"),
    (
        "b_y",
        "handlebar arm's tie-rod joint, y at straight ahead (left positive)",
        _m,
        _EQ,
        "y_b",
        "parameter",
    ),
    ("b_z", "handlebar arm's tie-rod joint, z at straight ahead", _m, _EQ, "z_b", "parameter"),
    (
        "rl_x",
        "relay (bracket) axis on the swingarm: x of its point in the symmetry plane, static",
        _m,
        _EQ,
        "x_r",
        "parameter",
    ),
    (
        "rl_z",
        "relay (bracket) axis on the swingarm: z of its point in the symmetry plane, static",
        _m,
        _EQ,
        "z_r",
        "parameter",
    ),
    (
        "rl_tilt",
        "relay axis angle from vertical at static ride height, top tilted back",
        _rad,
        _EQ,
        r"\epsilon_r",
        "parameter",
    ),
    (
        "d_x",
        "relay input joint (rod from the handlebar), x at straight ahead, static",
        _m,
        _EQ,
        "x_d",
        "parameter",
    ),
    (
        "d_y",
        "relay input joint (rod from the handlebar), y at straight ahead, static",
        _m,
        _EQ,
        "y_d",
        "parameter",
    ),
    (
        "d_z",
        "relay input joint (rod from the handlebar), z at straight ahead, static",
        _m,
        _EQ,
        "z_d",
        "parameter",
    ),
    (
        "e_x",
        "relay output joint (rod to the hub carrier), x at straight ahead, static",
        _m,
        _EQ,
        "x_e",
        "parameter",
    ),
    (
        "e_y",
        "relay output joint (rod to the hub carrier), y at straight ahead, static",
        _m,
        _EQ,
        "y_e",
        "parameter",
    ),
    (
        "e_z",
        "relay output joint (rod to the hub carrier), z at straight ahead, static",
        _m,
        _EQ,
        "z_e",
        "parameter",
    ),
    (
        "kp_caster",
        "kingpin angle from vertical at static ride height (caster), top tilted back",
        _rad,
        _EQ,
        r"\epsilon",
        "parameter",
    ),
    (
        "kp_offset",
        "kingpin offset: perpendicular distance of the axle centre ahead of the kingpin axis (as a fork offset)",
        _m,
        _EQ,
        "e_k",
        "parameter",
    ),
    (
        "f_x",
        "hub-carrier (knuckle) arm's tie-rod joint, x at straight ahead, static",
        _m,
        _EQ,
        "x_f",
        "parameter",
    ),
    (
        "f_y",
        "hub-carrier (knuckle) arm's tie-rod joint, y at straight ahead, static",
        _m,
        _EQ,
        "y_f",
        "parameter",
    ),
    (
        "f_z",
        "hub-carrier (knuckle) arm's tie-rod joint, z at straight ahead, static",
        _m,
        _EQ,
        "z_f",
        "parameter",
    ),
    (
        "theta_c",
        "hub carrier (upright) pitch from its static attitude on a parallelogram carrier, "
        "positive turning its top forward (the sense of an increasing swingarm angle a1)",
        _rad,
        "icsus",
        r"\theta_c",
        "state",
    ),
    (
        "s1",
        "slide of the mirrored handlebar-relay rod's ball at the relay along its pin (fixed in "
        "the relay along the rod's static direction; ball-and-slider end), from static",
        _m,
        "icsus",
        "s_1",
        "state",
    ),
    (
        "s2",
        "slide of the mirrored relay-knuckle rod's ball at the relay along its pin (fixed in "
        "the relay along the rod's static direction; ball-and-slider end), from static",
        _m,
        "icsus",
        "s_2",
        "state",
    ),
    (
        "ua_x",
        "parallelogram carrier: upper arm's chassis pivot, x from the lower arm's pivot",
        _m,
        "icsus",
        "x_{ua}",
        "parameter",
    ),
    (
        "ua_z",
        "parallelogram carrier: upper arm's chassis pivot, z from the lower arm's pivot",
        _m,
        "icsus",
        "z_{ua}",
        "parameter",
    ),
    (
        "uj_x",
        "parallelogram carrier: upper arm's joint on the hub carrier, x from the axle centre, static",
        _m,
        "icsus",
        "x_{uj}",
        "parameter",
    ),
    (
        "uj_z",
        "parallelogram carrier: upper arm's joint on the hub carrier, z from the axle centre, static",
        _m,
        "icsus",
        "z_{uj}",
        "parameter",
    ),
    (
        "travel_bump",
        "front wheel travel from static ride height into bump (axle up), range of the analysis",
        _m,
        "icsus",
        "s_b",
        "range",
    ),
    (
        "travel_droop",
        "front wheel travel from static ride height into droop (axle down), range of the analysis",
        _m,
        "icsus",
        "s_d",
        "range",
    ),
    (
        "steer_lock",
        "wheel steer angle about the kingpin at the handlebar stops, static ride height, each side",
        _rad,
        "icsus",
        r"\delta_{lock}",
        "range",
    ),
]

STEERING_TABLE: dict[str, SymbolInfo] = {
    e[0]: SymbolInfo(name=e[0], description=e[1], unit=e[2], equation=e[3], latex=e[4], kind=e[5])
    for e in _ENTRIES
}
# shared with the suspension models: the front swingarm and the wheel
for _n in ("l1", "alpha1", "rho1"):
    STEERING_TABLE[_n] = SUSPENSION_TABLE[_n]


def _sym(name: str) -> sp.Symbol:
    return STEERING_TABLE[name].symbol


def _vec(*names: str) -> sp.Matrix:
    return sp.Matrix([_sym(n) if isinstance(n, str) else n for n in names])


def _rotate(v: sp.Matrix, axis: sp.Matrix, angle: sp.Expr) -> sp.Matrix:
    """Rodrigues: ``v`` turned by ``angle`` about the unit vector ``axis`` through the origin."""
    c, s = sp.cos(angle), sp.sin(angle)
    return v * c + axis.cross(v) * s + axis * (axis.dot(v)) * (1 - c)


def _about(x: sp.Matrix, centre: sp.Matrix, axis: sp.Matrix, angle: sp.Expr) -> sp.Matrix:
    return centre + _rotate(x - centre, axis, angle)


def _tilted(angle: sp.Expr) -> sp.Matrix:
    """Unit vector up, its top tilted back by ``angle`` from vertical."""
    return sp.Matrix([-sp.sin(angle), 0, sp.cos(angle)])


_Y = sp.Matrix([0, 1, 0])
_Z = sp.Matrix([0, 0, 1])


@dataclass(frozen=True)
class Layout:
    """A linkage topology: the chain of bodies from the handlebar to the hub carrier."""

    name: str
    title: str
    relay: bool  # handlebar -> relay -> hub carrier (else handlebar -> hub carrier)
    paired: bool  # each rod stage a mirrored pair (the thesis's four rods)
    slider: bool = False  # the pair's second rod ends at the relay in a ball sliding on a pin
    carrier: str = "arm"  # "arm": kingpin fixed in the swingarm; "parallelogram": two arms


LAYOUTS: dict[str, Layout] = {
    "four-rod": Layout(
        "four-rod",
        "the thesis's arrangement (§6, Fig 5.3): two tie-rod pairs, handlebar -> bracket on the "
        "swingarm -> hub carrier; over-constrained (each pair's second rod is redundant)",
        relay=True,
        paired=True,
    ),
    "single-rod": Layout(
        "single-rod",
        "hub-centre layout with one tie rod from the handlebar arm to the hub carrier's arm "
        "(Bimota Tesi / Vyrus style, Figs 5.1-5.2)",
        relay=False,
        paired=False,
    ),
    "relay-rod": Layout(
        "relay-rod",
        "the thesis's chain with one rod per stage: handlebar -> bracket on the swingarm -> hub "
        "carrier, kingpin in the swingarm",
        relay=True,
        paired=False,
    ),
    "slider-pair": Layout(
        "slider-pair",
        "the thesis's two pairs, each pair's second rod ending at the bracket in a ball that "
        "slides on a pin along the rod (ball-and-slider end), kingpin in the swingarm",
        relay=True,
        paired=True,
        slider=True,
    ),
    "parallelogram": Layout(
        "parallelogram",
        "one rod per stage (handlebar -> bracket on the lower arm -> hub carrier) with the hub "
        "carrier on two arms (the front swingarm and an upper link), so the kingpin keeps its caster",
        relay=True,
        paired=False,
        carrier="parallelogram",
    ),
}


@dataclass(frozen=True)
class Geometry:
    """Stage 1: every point and axis at a configuration (q, u) as sympy expressions."""

    layout: Layout
    q: tuple[sp.Symbol, ...]  # unknown body angles and slides, delta among them
    u: tuple[sp.Symbol, ...]  # (phi_h, a1)
    points: dict[str, sp.Matrix]  # named points at (q, u)
    static: dict[str, sp.Matrix]  # the same points at the static straight-ahead position
    rods: tuple[tuple[str, str, str], ...]  # (rod name, start point, end point), first of a pair
    mirrors: tuple[tuple[str, str, str], ...]  # the mirrored second rods of pairs
    links: tuple[tuple[str, str, str], ...]  # other rigid links of the carrier (upper arm)
    closed: tuple[tuple[str, str, str], ...]  # the rods the loop is closed on (one row each)
    kingpin_axis: sp.Matrix  # unit vector at (q, u)
    wheel_axis: sp.Matrix  # unit spin axis at (q, u)
    # output joint of each stage: (rod name, joint, body axis point, body axis direction)
    outputs_of_rods: tuple[tuple[str, str, str, sp.Matrix], ...]

    @property
    def every_rod(self) -> tuple[tuple[str, str, str], ...]:
        """Every rigid rod and link: the constraints whose Jacobian rank gives the mobility."""
        return (*self.rods, *self.mirrors, *self.links)


@dataclass(frozen=True)
class _Chain:
    """The front end's bodies at a configuration: the swingarm turned about its pivot, the hub
    carrier on the swingarm's end, the hub steered about the kingpin (:func:`geometry`)."""

    axle: sp.Matrix  # the static axle centre, the frame's origin
    pivot: sp.Matrix  # the swingarm's pivot
    dalpha: sp.Expr  # R_y(dalpha) takes the swingarm from alpha1 to a1
    joint: sp.Matrix  # the carrier's joint on the swingarm's end
    pitch: sp.Expr  # the carrier's pitch
    kingpin: sp.Matrix  # the static kingpin point
    kingpin_dir: sp.Matrix  # the static kingpin direction

    def swingarm(self, x: sp.Matrix) -> sp.Matrix:
        """The point ``x`` of the swingarm at the configuration."""
        return _about(x, self.pivot, _Y, self.dalpha)

    def carrier(self, x: sp.Matrix) -> sp.Matrix:
        """The point ``x`` of the hub carrier at the configuration."""
        return self.joint + _rotate(x - self.axle, _Y, self.pitch)

    def hub(self, x: sp.Matrix) -> sp.Matrix:
        """The point ``x`` of the hub: steered about the static kingpin, then the carrier."""
        return self.carrier(_about(x, self.kingpin, self.kingpin_dir, _sym("delta")))


def _chain(para: bool) -> _Chain:
    """The front end's chain of bodies, with a parallelogram carrier's own pitch or the arm's."""
    axle0 = sp.zeros(3, 1)
    l1, alpha1 = _sym("l1"), _sym("alpha1")
    pivot = sp.Matrix([-l1 * sp.cos(alpha1), 0, l1 * sp.sin(alpha1)])
    dalpha = _sym("a1") - alpha1
    eps = _sym("kp_caster")
    return _Chain(
        axle=axle0,
        pivot=pivot,
        dalpha=dalpha,
        joint=_about(axle0, pivot, _Y, dalpha),
        pitch=_sym("theta_c") if para else dalpha,
        kingpin=axle0 - _sym("kp_offset") * sp.Matrix([sp.cos(eps), 0, sp.sin(eps)]),
        kingpin_dir=_tilted(_sym("kp_caster")),
    )


def _coordinates(layout: Layout) -> list[sp.Symbol]:
    """The unknown body angles and slides of a layout: relay, steer, carrier pitch, slides."""
    q: list[sp.Symbol] = [_sym("psi")] if layout.relay else []
    q.append(_sym("delta"))
    if layout.carrier == "parallelogram":
        q.append(_sym("theta_c"))
    if layout.slider:
        q += [_sym("s1"), _sym("s2")] if layout.relay else [_sym("s1")]
    return q


def _upper_link(chain: _Chain) -> tuple[dict[str, sp.Matrix], dict[str, sp.Matrix]]:
    """A parallelogram carrier's static points and points at the configuration."""
    static = {
        "carrier": chain.axle,
        "upper_pivot": chain.pivot + _vec("ua_x", 0, "ua_z"),
        "upper_joint": chain.axle + _vec("uj_x", 0, "uj_z"),
    }
    pts = {
        "carrier": chain.joint,
        "upper_pivot": static["upper_pivot"],
        "upper_joint": chain.carrier(static["upper_joint"]),
    }
    return static, pts


def _relay(chain: _Chain) -> tuple[dict, dict, tuple, list]:
    """A relay layout's static points, points at the configuration, rods and first output."""
    psi = _sym("psi")
    rl_axis0 = _tilted(_sym("rl_tilt"))
    rl0 = _vec("rl_x", 0, "rl_z")
    static = {"relay": rl0, "d": _vec("d_x", "d_y", "d_z"), "e": _vec("e_x", "e_y", "e_z")}
    pts = {"relay": chain.swingarm(rl0)}
    for n in ("d", "e"):
        pts[n] = chain.swingarm(_about(static[n], rl0, rl_axis0, psi))
    rods = (("handlebar-relay", "b", "d"), ("relay-knuckle", "e", "f"))
    outs = [("handlebar-relay", "d", "relay", _rotate(rl_axis0, _Y, chain.dalpha))]
    return static, pts, rods, outs


def _mirrored(
    layout: Layout, chain: _Chain, rods: tuple, static: dict, movers: dict
) -> tuple[dict, dict, list]:
    """A paired layout's mirrored rods: their static points, their points at the configuration
    (a slider's ball moved along its pin) and the rods."""
    mirror = sp.diag(1, -1, 1)
    rl_axis0 = _tilted(_sym("rl_tilt"))
    slides = dict(zip(("d", "e"), (_sym("s1"), _sym("s2")), strict=False))
    static_m, pts_m, mirrors = {}, {}, []
    for name, a, b in rods:
        for n in (a, b):
            static_m[n + "m"] = mirror * static[n]
            pts_m[n + "m"] = movers[n](static_m[n + "m"])
        if layout.slider:  # the relay end's ball slides on a pin fixed in the relay,
            # along the rod's static direction
            n = a if a in slides else b
            r0 = static_m[b + "m"] - static_m[a + "m"]
            pin = _rotate(_rotate(r0 / _length(r0), rl_axis0, _sym("psi")), _Y, chain.dalpha)
            pts_m[n + "m"] = pts_m[n + "m"] + slides[n] * pin
        mirrors.append((name + " (mirrored)", a + "m", b + "m"))
    return static_m, pts_m, mirrors


def geometry(layout: Layout) -> Geometry:
    """Points and axes of the linkage at a general configuration.

    The hub carrier is a body joined to the front swingarm's end (the static axle centre). On an
    ``arm`` carrier it is fixed in the swingarm, so it pitches with it by a1 - alpha1; on a
    ``parallelogram`` carrier it turns on the swingarm's end by its own pitch ``theta_c``, held
    by an upper link (ball ends) from the chassis point ``pivot + (ua_x, 0, ua_z)`` to the carrier
    point ``axle + (uj_x, 0, uj_z)``; with ua = uj the four points form a parallelogram and
    theta_c = 0 at every travel (a curvilinear translation: the kingpin keeps its caster).
    """
    phi, a1, delta, psi = _sym("phi_h"), _sym("a1"), _sym("delta"), _sym("psi")
    para = layout.carrier == "parallelogram"
    chain = _chain(para)
    hb = _vec("hb_x", 0, "hb_z")
    hb_axis = _tilted(_sym("hb_rake"))
    static = {
        "pivot": chain.pivot,
        "axle": chain.axle,
        "kingpin": chain.kingpin,
        "head": hb,
        "b": _vec("b_x", "b_y", "b_z"),
        "f": _vec("f_x", "f_y", "f_z"),
    }
    pts = {
        "pivot": chain.pivot,
        "axle": chain.hub(chain.axle),
        "kingpin": chain.carrier(chain.kingpin),
        "head": hb,
        "b": _about(static["b"], hb, hb_axis, phi),
        "f": chain.hub(static["f"]),
    }
    links: list[tuple[str, str, str]] = []
    if para:
        upper_static, upper_pts = _upper_link(chain)
        static |= upper_static
        pts |= upper_pts
        links.append(("upper-arm", "upper_pivot", "upper_joint"))
    if layout.relay:
        relay_static, relay_pts, rods, outs = _relay(chain)
        static |= relay_static
        pts |= relay_pts
    else:
        rods, outs = (("handlebar-knuckle", "b", "f"),), []
    kp_axis = _rotate(chain.kingpin_dir, _Y, chain.pitch)
    outs.append((rods[-1][0], "f", "kingpin", kp_axis))
    movers = {
        "b": lambda x: _about(x, hb, hb_axis, phi),
        "f": chain.hub,
    }
    if layout.relay:
        rl_axis0 = _tilted(_sym("rl_tilt"))
        movers["d"] = movers["e"] = lambda x: chain.swingarm(
            _about(x, static["relay"], rl_axis0, psi)
        )
    mirrors = []
    if layout.paired:
        mirrored_static, mirrored_pts, mirrors = _mirrored(layout, chain, rods, static, movers)
        static |= mirrored_static
        pts |= mirrored_pts
    closed = (*rods, *(mirrors if layout.slider else ()), *links)
    wheel = _rotate(_rotate(_Y, chain.kingpin_dir, delta), _Y, chain.pitch)
    return Geometry(
        layout=layout,
        q=tuple(_coordinates(layout)),
        u=(phi, a1),
        points=pts,
        static=static,
        rods=rods,
        mirrors=tuple(mirrors),
        links=tuple(links),
        closed=closed,
        kingpin_axis=kp_axis,
        wheel_axis=wheel,
        outputs_of_rods=tuple(outs),
    )


def _length(x: sp.Matrix) -> sp.Expr:
    return sp.sqrt(x.dot(x))


def _rod_residual(g: Geometry, a: str, b: str) -> sp.Expr:
    """(|r|**2 - L**2) / (2 L) in metres, L the static length: zero where the rod fits."""
    r = g.points[b] - g.points[a]
    r0 = g.static[b] - g.static[a]
    L2 = r0.dot(r0)
    return (r.dot(r) - L2) / (2 * sp.sqrt(L2))


def loop_closure(g: Geometry) -> list[sp.Expr]:
    """Stage 2: one constraint per closed rod, in metres: (|r|**2 - L**2) / (2 L), L static.

    The closed rods are the first rod of each stage, the slider rods (their slide is an unknown)
    and the carrier's upper link; an over-constrained pair's second rod is left out and its
    length mismatch is an output.
    """
    return [_rod_residual(g, a, b) for _, a, b in g.closed]


def constraints(g: Geometry) -> list[sp.Expr]:
    """Every rigid rod's constraint (the pairs' second rods too), for the mobility count."""
    return [_rod_residual(g, a, b) for _, a, b in g.every_rod]


@dataclass(frozen=True)
class Joint:
    """A joint of the Kutzbach-Gruebler count: the bodies it joins and its freedoms."""

    name: str
    bodies: tuple[str, str]
    freedoms: int  # 1 revolute, 3 spherical, 4 ball on a slider pin


def bodies_and_joints(layout: Layout) -> tuple[tuple[str, ...], tuple[Joint, ...], int]:
    """The bodies (chassis first), the joints and the idle freedoms (a rod's spin between balls)."""
    bodies = ["chassis", "handlebar", "swingarm", "hub"]
    joints = [
        Joint("steering head", ("chassis", "handlebar"), 1),
        Joint("swingarm pivot", ("chassis", "swingarm"), 1),
    ]
    carrier = "swingarm"
    if layout.carrier == "parallelogram":
        bodies += ["carrier", "upper-arm"]
        joints += [
            Joint("carrier on the swingarm", ("swingarm", "carrier"), 1),
            Joint("upper arm, chassis ball", ("chassis", "upper-arm"), 3),
            Joint("upper arm, carrier ball", ("upper-arm", "carrier"), 3),
        ]
        carrier = "carrier"
    joints.append(Joint("kingpin", (carrier, "hub"), 1))
    idle = 1 if layout.carrier == "parallelogram" else 0
    stages = [("handlebar", "relay"), ("relay", "hub")] if layout.relay else [("handlebar", "hub")]
    if layout.relay:
        bodies.append("relay")
        joints.append(Joint("relay axis", ("swingarm", "relay"), 1))
    for a, b in stages:
        for k in range(2 if layout.paired else 1):
            rod = f"rod {a}-{b}" + (" (mirrored)" if k else "")
            bodies.append(rod)
            slide = bool(k) and layout.slider  # a second rod's relay end is the slider
            joints.append(Joint(f"{rod} at {a}", (a, rod), 4 if slide and a == "relay" else 3))
            joints.append(Joint(f"{rod} at {b}", (rod, b), 4 if slide and b == "relay" else 3))
            idle += 1
    return tuple(bodies), tuple(joints), idle


def gruebler(layout: Layout) -> int:
    """Kutzbach-Gruebler mobility: 6 (n - 1) - sum(6 - f) - idle freedoms."""
    bodies, joints, idle = bodies_and_joints(layout)
    return 6 * (len(bodies) - 1) - sum(6 - j.freedoms for j in joints) - idle


def _rod_length(g: Geometry, a: str, b: str) -> tuple[sp.Expr, sp.Expr]:
    return _length(g.points[b] - g.points[a]), _length(g.static[b] - g.static[a])


def solution(g: Geometry) -> dict[str, sp.Expr]:
    """Stage 3: what follows from a closed configuration (q, u): the quantities a designer reads.

    ``delta`` itself is the unknown solved (numerically, by Newton) from :func:`loop_closure`.
    """
    l1, alpha1, a1 = _sym("l1"), _sym("alpha1"), _sym("a1")
    out: dict[str, sp.Expr] = {"delta": _sym("delta")}
    out["travel"] = l1 * (sp.sin(alpha1) - sp.sin(a1))
    k = g.kingpin_axis
    out["caster"] = sp.atan2(-k[0], k[2])
    # contact point: lowest point of the wheel disc of radius rho1 (no lean)
    w = g.wheel_axis
    down = _Z - w * w.dot(_Z)
    contact = g.points["axle"] - _sym("rho1") * down / _length(down)
    kp = g.points["kingpin"]
    t = (contact[2] - kp[2]) / k[2]
    ground = kp + k * t
    heading = w.cross(_Z)
    out["trail"] = (ground - contact).dot(heading) / _length(heading)
    for name, joint, centre, axis in g.outputs_of_rods:
        start = [a for n, a, b in g.rods if n == name][0]
        rod = g.points[joint] - g.points[start]
        arm = g.points[joint] - g.points[centre]
        tangent = axis.cross(arm)
        out[f"transmission[{name}]"] = sp.asin(
            sp.Abs(rod.dot(tangent)) / (_length(rod) * _length(tangent))
        )
    closed = {n for n, _, _ in g.closed}
    for name, a, b in g.mirrors:
        if name not in closed:
            now, static = _rod_length(g, a, b)
            out[f"mismatch[{name}]"] = now - static
    return out


def linearization(
    g: Geometry, closure: list[sp.Expr], sol: dict[str, sp.Expr]
) -> dict[str, sp.Expr]:
    """Stage 4: derivatives along the closed linkage by the implicit function theorem.

    With F(q, u) = 0: dq/du = -F_q^-1 F_u. Travel s replaces a1 by ds/da1 = -l1 cos(a1). The rod
    forces (tension positive) for a handlebar torque T follow from virtual work with massless
    rods and the road's moment M about the kingpin reacting: F_q^T f = -M e_delta and
    T = F_phi^T f, so M = T * (d delta / d phi_h)**-1 and f = -F_q^-T e_delta T / (d delta / d phi_h);
    they are given per N*m of T. A slider rod's slide is one of q, so its row of F_q^T f = ...
    says that it carries no force.
    """
    q = sp.Matrix(g.q)
    F = sp.Matrix(closure)
    Fq = F.jacobian(q)
    Fu = F.jacobian(sp.Matrix(g.u))
    idx = list(g.q).index(_sym("delta"))
    dq = _solve(Fq, -Fu)
    ds_da = -_sym("l1") * sp.cos(_sym("a1"))
    ratio = dq[idx, 0]
    out = {"steering_ratio": ratio, "bump_steer": dq[idx, 1] / ds_da}
    for name in ("trail", "caster"):
        expr = sol[name]
        grad_q = sp.Matrix([expr]).jacobian(q)
        grad_u = sp.Matrix([expr]).jacobian(sp.Matrix(g.u))
        total = grad_u + grad_q * dq
        out[f"d{name}_dphi"] = total[0, 0]
        out[f"d{name}_ds"] = total[0, 1] / ds_da
    e = sp.zeros(len(g.q), 1)
    e[idx] = 1
    forces = -_solve(Fq.T, e) / ratio
    for i, (name, _, _) in enumerate(g.closed):
        out[f"force[{name}]"] = forces[i]
    return out


def _solve(A: sp.Matrix, B: sp.Matrix) -> sp.Matrix:
    """A**-1 B without simplification (closed forms for 1x1 and 2x2, else LU)."""
    if A.shape == (1, 1):
        return B / A[0, 0]
    if A.shape == (2, 2):
        det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
        return sp.Matrix([[A[1, 1], -A[0, 1]], [-A[1, 0], A[0, 0]]]) * B / det
    return A.LUsolve(B)


OUTPUT_UNITS = {
    "delta": "rad",
    "travel": "m",
    "caster": "rad",
    "trail": "m",
    "steering_ratio": "1",
    "bump_steer": "rad/m",
    "dtrail_dphi": "m/rad",
    "dtrail_ds": "1",
    "dcaster_dphi": "1",
    "dcaster_ds": "rad/m",
}
OUTPUT_DESCRIPTIONS = {
    "delta": "wheel steer angle about the kingpin",
    "travel": "front wheel travel from static ride height, positive in bump (axle up)",
    "caster": "kingpin angle from vertical in the chassis's side view",
    "trail": "mechanical trail: kingpin's ground point ahead of the contact, along the wheel heading",
    "steering_ratio": "d delta / d phi_h along the closed linkage",
    "bump_steer": "d delta / d travel along the closed linkage",
    "dtrail_dphi": "d trail / d phi_h",
    "dtrail_ds": "d trail / d travel",
    "dcaster_dphi": "d caster / d phi_h",
    "dcaster_ds": "d caster / d travel",
}


@dataclass(frozen=True)
class SteeringSpec:
    """Everything the generator emits for one layout."""

    layout: Layout
    q: tuple[sp.Symbol, ...]
    u: tuple[sp.Symbol, ...]
    parameters: tuple[sp.Symbol, ...]
    closure: list[sp.Expr]
    constraints: list[sp.Expr]
    outputs: dict[str, sp.Expr]
    ratios: dict[str, sp.Expr]
    taylor: dict[str, sp.Expr]
    point_names: tuple[str, ...]
    points: list[sp.Expr]
    rods: tuple[tuple[str, str, str], ...]
    mirrors: tuple[tuple[str, str, str], ...]
    links: tuple[tuple[str, str, str], ...]
    closed: tuple[tuple[str, str, str], ...]
    every_rod: tuple[tuple[str, str, str], ...]
    gruebler: int


def spec(layout_name: str) -> SteeringSpec:
    """All stages for one layout, with the static straight-ahead Taylor values."""
    lay = LAYOUTS[layout_name]
    g = geometry(lay)
    closure = loop_closure(g)
    cons = constraints(g)
    sol = solution(g)
    lin = linearization(g, closure, sol)
    at0 = {s: 0 for s in g.q}
    at0.update({_sym("phi_h"): 0, _sym("a1"): _sym("alpha1")})
    taylor = {"trail": sol["trail"], "caster": sol["caster"], **lin}
    taylor = {k: put(v, at0) for k, v in taylor.items()}
    names = tuple(sorted(g.points))
    pts = [c for n in names for c in g.points[n]]
    used = set().union(
        *(sp.sympify(e).free_symbols for e in [*closure, *cons, *sol.values(), *lin.values(), *pts])
    )
    used -= set(g.q) | set(g.u)
    order = [s for s in (STEERING_TABLE[n].symbol for n in STEERING_TABLE) if s in used]
    return SteeringSpec(
        layout=lay,
        q=g.q,
        u=g.u,
        parameters=tuple(order),
        closure=closure,
        constraints=cons,
        outputs=sol,
        ratios=lin,
        taylor=taylor,
        point_names=names,
        points=pts,
        rods=g.rods,
        mirrors=g.mirrors,
        links=g.links,
        closed=g.closed,
        every_rod=g.every_rod,
        gruebler=gruebler(lay),
    )


def paired_jacobian_at_static(layout_name: str = "four-rod") -> dict[str, sp.Matrix]:
    """The Jacobian of every rod's constraint over (phi_h, a1, q) at static straight-ahead.

    For the thesis's mirrored pairs each second rod's row is its first rod's row with the
    steering columns (phi_h, psi, delta) negated, so the rows sum to twice the travel column:
    returned as ``jacobian``, ``mirror_rule`` (diag(-1, 1, -1, -1)) and the travel entries
    ``travel_column`` of the first rods.
    """
    g = geometry(LAYOUTS[layout_name])
    coords = sp.Matrix([*g.u, *g.q])
    at0 = {s: 0 for s in g.q}
    at0.update({_sym("phi_h"): 0, _sym("a1"): _sym("alpha1")})
    J = sp.Matrix(constraints(g)).jacobian(coords).subs(at0)
    rule = sp.diag(*[1 if c == _sym("a1") else -1 for c in coords])
    return {"jacobian": J, "mirror_rule": rule, "coords": coords, "n_first": len(g.rods)}


def verification_section() -> list[str]:
    """Markdown for generated/VERIFICATION.md: the thesis's Fig 5.3 linkage is over-constrained."""
    rows = []
    for name, lay in LAYOUTS.items():
        g = geometry(lay)
        n_c, n_r = len(g.u) + len(g.q), len(g.every_rod)
        rows.append(
            f"| `{name}` | {n_c} | {n_r} | {n_c - n_r} | {gruebler(lay)} | "
            f"{'yes' if lay.carrier == 'parallelogram' else 'no (kingpin in the swingarm)'} |"
        )
    jac = paired_jacobian_at_static()
    J, rule, n = jac["jacobian"], jac["mirror_rule"], jac["n_first"]
    holds = all(
        sp.simplify(J[n + i, k] - J[i, k] * rule[k, k]) == 0
        for i in range(n)
        for k in range(J.shape[1])
    )
    ia1 = list(jac["coords"]).index(_sym("a1"))
    travel = [sp.simplify(J[i, ia1]) for i in range(n)]
    names = [r[0] for r in geometry(LAYOUTS["four-rod"]).rods]
    out = [
        "## §6's steering (Fig 5.3): the four-rod linkage is over-constrained",
        "",
        "The thesis draws two tie-rod pairs: handlebar -> bracket on the front swingarm -> hub",
        "carrier, each pair a mirror image (`derivation/steering.py`, layout `four-rod`). A",
        "mechanism that steers and rides needs two degrees of freedom (handlebar and travel). The",
        "count of coordinates (phi_h, a1 and the body angles and slides q) minus rigid rods, and",
        "the Kutzbach-Gruebler count of bodies and joints (`bodies_and_joints`), per layout:",
        "",
        "| layout | coordinates | rigid rods | coordinates - rods | Kutzbach-Gruebler | caster constant |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        "At static straight-ahead each mirrored rod's Jacobian row equals its first rod's row with",
        "the steering columns (phi_h, psi, delta) negated: "
        + (
            "**holds** (sympy simplifies every difference to zero)"
            if holds
            else "**does not hold**"
        )
        + ". So the two rows of a pair add up to a vector along the a1",
        "column alone, and the four rows span at most three directions: the rank is at most 3 of",
        "4, the first-order freedom is the steer, and the travel a1 is locked unless the first",
        "rods' travel entries all vanish:",
        "",
        *(
            f"- {nm}: `d F / d a1 = {sp.sstr(t)}`"
            + (
                " (identically zero: both its ends ride on the swingarm)"
                if t == 0
                else " (zero only when the rod's line passes through the swingarm pivot axis in"
                " side view)"
            )
            for nm, t in zip(names, travel, strict=True)
        ),
        "",
        "Away from static the symmetry is gone and the rank is 4 of 4: with rigid rods the",
        "thesis's linkage is a structure, and with the loop closed on the first rods the mirrored",
        "rods must change length. `icsus steering --layout four-rod` computes that mismatch on a",
        "parameter set (the report tabulates it); the layouts `relay-rod` (one rod per stage),",
        "`slider-pair` (each second rod ends on a ball that slides on a pin along the rod, so it",
        "carries no load) and `parallelogram` (one rod per stage, hub carrier on two arms) have",
        "mobility 2.",
    ]
    return out
