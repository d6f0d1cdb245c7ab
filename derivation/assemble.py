"""One assembly of every model: ``assemble(layout, kinematics, wheels, drive)`` (icsus).

A model is put together from swappable components, in the spirit of
``sympy.physics.mechanics.System`` and SymBRiM's parts:

* a layout (:mod:`derivation.layouts`): a list of elements (:mod:`derivation.elements`), each
  with its force, potential and dissipation;
* a kinematics component (:data:`KINEMATICS`): the linear (Taylor, thesis §4) or exact
  (trigonometric) route from the chassis motion to the lever travels, the free bodies and the
  balances; each returns the same :class:`Motion` record;
* a wheel model (:data:`derivation.components.WHEELS`): rigid, or unsprung masses on tyres;
* a drive (:data:`derivation.components.DRIVES`): the chain pull, or the shaft (no load).

:func:`assemble` turns a :class:`Motion` into the :class:`~derivation.state_space.ModelSpec` the
emitter writes: states, first-order form, outputs (the mounts the layout uses, the wheel model's
and the kinematics' own), statics (static loads, the preloads of the one preload solve
:func:`derivation.equations_of_motion.solve_preloads`, the residual moment, and the
kinematics' extra statics). Nothing here branches on a layout's name.

Adding a wheel model is a new :class:`~derivation.components.Wheels` entry and the route's
handling of its states in the kinematics components; adding a kinematics is one function
returning a :class:`Motion` and its entry in :data:`KINEMATICS` (see ``derivation/README.md``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import sympy as sp

from . import equations_of_motion, exact, family, fork, state_space, tyred
from .components import DRIVES, WHEELS, Drive, Wheels
from .layouts import LAYOUTS, Layout, absent_outputs
from .rider import RIDERS, Rider
from .symbols import S

__all__ = ["Motion", "Kinematics", "KINEMATICS", "assemble", "spec"]

SPRING_OUTPUTS = ("F", "delta", "F1", "F2", "delta1", "delta2")
#: The linear-equivalent front names a fork model does not have (no front arm), or has as its own.
FORK_OWN = ("alpha1", "r1", "h1", "L1")


@dataclass(frozen=True)
class Motion:
    """What a kinematics route derives for a layout, wheel model and drive."""

    accelerations: tuple[sp.Expr, ...]  # yddot, thetaddot (, z1ddot, z2ddot)
    R1: sp.Expr  # contact forces, totals
    R2: sp.Expr
    R1_static: sp.Expr
    R2_static: sp.Expr
    springs: dict[str, sp.Expr]  # F, F1_independent, ..., delta2 in the states and inputs
    travels: dict[str, sp.Expr]  # Dh1, Dh2
    preloads: dict[sp.Symbol, sp.Expr]
    residual_moment: sp.Expr
    condition: sp.Expr
    N1: sp.Expr | None = None  # arm loads (tyred wheels)
    N2: sp.Expr | None = None
    kinematic_outputs: dict[str, sp.Expr] = field(default_factory=dict)
    extra_statics: dict[str, tuple[sp.Expr, str, str]] = field(default_factory=dict)


def _linear(layout: Layout, wheels: Wheels, drive: Drive, rider: Rider = RIDERS["rigid"]) -> Motion:
    """The thesis's Taylor kinematics (eqs 1-7), rigid wheels or tyres (stages 1-5), with a
    rigid or a seated rider (:mod:`derivation.rider`)."""
    layout = layout.linearized()  # each element's Taylor expansion where it has one
    if wheels.tyred:
        eq = tyred.derive(layout, drive, rider)
        st = eq.statics
        return Motion(
            accelerations=(eq.yddot, eq.thetaddot, eq.z1ddot, eq.z2ddot, *rider.accelerations()),
            R1=eq.P1,
            R2=eq.P2,
            R1_static=eq.P1_static,
            R2_static=eq.P2_static,
            springs=eq.springs,
            travels=eq.travels,
            preloads=st.preloads,
            residual_moment=st.residual_moment,
            condition=st.condition,
            N1=eq.N1,
            N2=eq.N2,
        )
    eom = equations_of_motion.derive(layout, drive, rider)
    st = eom.statics
    return Motion(
        accelerations=(eom.yddot, eom.thetaddot, *rider.accelerations()),
        R1=eom.R1,
        R2=eom.R2,
        R1_static=st.R1,
        R2_static=st.R2,
        springs=eom.springs,
        travels=eom.travels,
        preloads=st.preloads,
        residual_moment=st.residual_moment,
        condition=st.condition,
    )


def _exact(layout: Layout, wheels: Wheels, drive: Drive, rider: Rider = RIDERS["rigid"]) -> Motion:
    """Exact trigonometry of the chassis on its swingarms (:mod:`derivation.exact`); the rider
    is part of the sprung mass (the seated rider is a linear-kinematics component)."""
    if rider.seated:
        raise NotImplementedError("the seated rider is derived with linear kinematics only")
    eq = exact.derive(layout, wheels.name, drive)
    g = eq.geometry
    extra: dict[str, tuple[sp.Expr, str, str]] = {}
    mapping = exact.linear_equivalent(wheels.name)
    for name in family.GEOMETRY_NAMES:
        if name == "H":
            continue  # H is a parameter of the exact model (the identity map)
        if layout.fork and name in FORK_OWN:
            continue  # the fork has no front arm; its L1 is a parameter (the identity map)
        unit = "rad" if name.startswith("alpha") else "m"
        desc = "equivalent linear-model parameter: " + family.param_description(name)
        extra[name] = (mapping[getattr(S, name)], unit, desc)
    extra["wheelbase_static"] = (
        g.wheelbase.subs(exact.rest_values(wheels.name)),
        "m",
        "wheelbase (contact to contact) at the reference",
    )
    if not wheels.tyred:  # what the linear model drops (README, report)
        gs = exact.geometric_stiffness()
        fk = fork.geometric_stiffness() if layout.fork else None
        loads = {S.R1: eq.R1_static, S.R2: eq.R2_static}
        for key, K in (("lever_arm", gs.lever_arm), ("contact_shift", gs.contact_shift)):
            if fk is None:
                expr = gs.in_exact_parameters(K[1, 1])
                desc = family.PITCH_STIFFNESS_DESC[key]
            else:  # the rear arm's term and the fork's (derivation/fork.py), in its own symbols
                rear = gs.in_exact_parameters(K[1, 1].subs(S.R1, 0))
                expr = rear + getattr(fk, key)[1, 1]
                desc = family.FORK_PITCH_STIFFNESS_DESC[key]
            extra[f"pitch_stiffness_{key}"] = (expr.subs(loads), "N*m/rad", desc)
    acc = (eq.yddot, eq.thetaddot) + ((eq.z1ddot, eq.z2ddot) if wheels.tyred else ())
    return Motion(
        accelerations=acc,
        R1=eq.R1,
        R2=eq.R2,
        R1_static=eq.R1_static,
        R2_static=eq.R2_static,
        springs=eq.springs,
        travels=eq.travels,
        preloads=eq.preloads,
        residual_moment=eq.residual_moment,
        condition=eq.condition,
        N1=eq.N1 if wheels.tyred else None,
        N2=eq.N2 if wheels.tyred else None,
        kinematic_outputs={
            **({} if layout.fork else {"alpha1": g.alpha["front"]}),
            "alpha2": g.alpha["rear"],
            "wheelbase": g.wheelbase,
        },
        extra_statics=extra,
    )


@dataclass(frozen=True)
class Kinematics:
    """A kinematics component: its name and the route that derives a :class:`Motion`."""

    name: str
    motion: Callable[..., Motion]  # (layout, wheels, drive, rider) -> Motion


KINEMATICS: dict[str, Kinematics] = {
    "linear": Kinematics("linear", _linear),
    "exact": Kinematics("exact", _exact),
}


def _outputs(layout: Layout, wheels: Wheels, rider: Rider, m: Motion) -> dict[str, sp.Expr]:
    """The model's outputs in emission order, without the ones the layout does not have."""
    outputs: dict[str, sp.Expr] = {
        "R1": m.R1,
        "R2": m.R2,
        "load_transfer": m.R2 - m.R2_static,
        "F": m.springs["F"],
        "delta": m.springs["delta"],
        "F1": m.springs["F1_independent"],
        "F2": m.springs["F2_independent"],
        "delta1": m.springs["delta1"],
        "delta2": m.springs["delta2"],
        "Dh1": m.travels["Dh1"],
        "Dh2": m.travels["Dh2"],
        # the travels of the end stops (derivation/elements_stop.py): the wheel's, or the fork's
        # along its axis, where its stops act (derivation/fork.py)
        "q1": m.springs["delta1"] if layout.fork else -m.travels["Dh1"],
        "q2": -m.travels["Dh2"],
        "F_stop1": m.springs["F_stop1"],
        "F_stop2": m.springs["F_stop2"],
    }
    if wheels.tyred:
        outputs |= {
            "tyre_deflection1": S.zr1 - S.z1,
            "tyre_deflection2": S.zr2 - S.z2,
            "N1": m.N1,
            "N2": m.N2,
        }
    outputs |= m.kinematic_outputs
    names = ("yddot", "thetaddot") + (("z1ddot", "z2ddot") if wheels.tyred else ())
    names += tuple(f"{n}ddot" for n in rider.states)
    outputs |= dict(zip(names, m.accelerations, strict=True))
    drop = set(absent_outputs(layout))
    return {k: v for k, v in outputs.items() if k not in drop}


def _statics(
    layout: Layout, m: Motion
) -> tuple[dict[str, sp.Expr], dict[str, str], dict[str, str]]:
    """The statics (static loads, preloads, residual moment, extras), their units and texts."""
    statics: dict[str, sp.Expr] = {"R1_static": m.R1_static, "R2_static": m.R2_static}
    statics |= {s.name: e for s, e in m.preloads.items()}
    statics["residual_moment"] = m.residual_moment
    units = {k: "N" for k in statics} | {"residual_moment": "N*m"}
    statics_desc: dict[str, str] = {}
    for name, (expr, unit, desc) in m.extra_statics.items():
        statics[name], units[name], statics_desc[name] = expr, unit, desc
    if layout.fork:
        statics["trail"], units["trail"] = fork.trail(), "m"
        statics_desc["trail"] = (
            "mechanical trail at rest, (rho1 sin(rake) - fork_offset)/cos(rake): the steering axis "
            "meets the ground this far behind the front contact"
        )
    return statics, units, statics_desc


def _texts(
    layout: Layout, kinematics: Kinematics, wheels: Wheels, rider: Rider
) -> tuple[dict[str, str], str, str]:
    """The output descriptions, the title and the docstring of the model."""
    desc = family.descriptions(kinematics.name, wheels.name)
    if layout.fork:
        desc |= family.FORK_DESCRIPTIONS
        if kinematics.name == "exact":
            desc["Dh1"] = family.FORK_EXACT_DH1
    title = family.title(layout, kinematics.name, wheels.name)
    doc = family.doc(layout.name, kinematics.name, wheels.name)
    if rider.seated:
        title += f", {rider.name} rider"
        doc += "\n\nRider: " + rider.description + " (derivation/rider.py)."
    return desc, title, doc


def assemble(
    layout: Layout,
    kinematics: Kinematics,
    wheels: Wheels,
    drive: Drive = DRIVES["chain"],
    rider: Rider = RIDERS["rigid"],
) -> state_space.ModelSpec:
    """The model spec of a layout with a kinematics, a wheel model, a drive and a rider."""
    m = kinematics.motion(layout, wheels, drive, rider)
    outputs = _outputs(layout, wheels, rider, m)
    statics, units, statics_desc = _statics(layout, m)
    states = (*state_space.STATES[:2], *wheels.extra_states, *rider.states)
    velocities = tuple(getattr(S, n + "dot") for n in states)
    xdot = (*velocities, *m.accelerations)
    params = state_space.ordered_parameters(*xdot, *outputs.values(), *statics.values())
    desc, title, doc = _texts(layout, kinematics, wheels, rider)
    return state_space.ModelSpec(
        name=layout.name,
        title=title,
        doc=doc,
        states=tuple(getattr(S, n) for n in (*states, *(n + "dot" for n in states))),
        inputs=tuple(getattr(S, n) for n in state_space.INPUTS),
        parameters=params,
        xdot=xdot,
        outputs=outputs,
        output_units={k: family.UNITS[k] for k in outputs},
        output_descriptions={k: desc[k] for k in outputs},
        statics=statics,
        statics_units=units,
        statics_descriptions=statics_desc,
        equilibrium_condition=m.condition,
    )


def spec(
    layout: str,
    kinematics: str = "linear",
    wheels: str = "rigid",
    drive: str = "chain",
    rider: str = "rigid",
):
    """:func:`assemble` by component names (the registry of :mod:`derivation.generate`)."""
    return assemble(
        LAYOUTS[layout], KINEMATICS[kinematics], WHEELS[wheels], DRIVES[drive], RIDERS[rider]
    )
