"""The model family's state-space specs: tyred wheels and exact kinematics for every layout (icsus).

Builds :class:`derivation.state_space.ModelSpec` objects for ``(layout, kinematics, wheels)`` with
kinematics in {"linear", "exact"} and wheels in {"rigid", "tyred"} (linear/rigid is
:func:`derivation.state_space.from_layout`). Positions come first in the state, then velocities.
"""

from __future__ import annotations

import sympy as sp

from . import exact, state_space, tyred
from .free_bodies import LAYOUTS, Layout
from .symbols import S

__all__ = ["spec", "doc", "GEOMETRY_NAMES"]

GEOMETRY_NAMES = ("alpha1", "alpha2", "r1", "r2", "h1", "h2", "L1", "L2", "H")

_UNITS = {
    "R1": "N",
    "R2": "N",
    "load_transfer": "N",
    "F": "N",
    "delta": "m",
    "F1": "N",
    "F2": "N",
    "delta1": "m",
    "delta2": "m",
    "Dh1": "m",
    "Dh2": "m",
    "q1": "m",
    "q2": "m",
    "F_stop1": "N",
    "F_stop2": "N",
    "tyre_deflection1": "m",
    "tyre_deflection2": "m",
    "N1": "N",
    "N2": "N",
    "alpha1": "rad",
    "alpha2": "rad",
    "wheelbase": "m",
    "yddot": "m/s^2",
    "thetaddot": "rad/s^2",
    "z1ddot": "m/s^2",
    "z2ddot": "m/s^2",
}


def _descriptions(kin: str, wheels: str) -> dict[str, str]:
    contact = "tyre contact force" if wheels == "tyred" else "wheel load (vertical contact force)"
    d = {
        "R1": f"front {contact}, total (static + dynamic)",
        "R2": f"rear {contact}, total (static + dynamic)",
        "load_transfer": "load moved onto the rear wheel, R2 - R2_static",
        "F": "interconnection spring-damper force, compressive positive, with preload",
        "delta": "interconnection spring compression from static, -(Ds1 + Ds2)",
        "F1": "front independent spring-damper force, compressive positive, with preload",
        "F2": "rear independent spring-damper force, compressive positive, with preload",
        "delta1": "front independent spring compression from static, -Ds1",
        "delta2": "rear independent spring compression from static, -Ds2",
        "Dh1": "front chassis height change above the wheel centre, extension positive",
        "Dh2": "rear chassis height change above the wheel centre, extension positive",
        "q1": "front wheel travel towards the chassis from static, compression positive, -Dh1",
        "q2": "rear wheel travel towards the chassis from static, compression positive, -Dh2",
        "F_stop1": "front end-stop force between wheel and chassis, bump positive, top-out negative",
        "F_stop2": "rear end-stop force between wheel and chassis, bump positive, top-out negative",
        "tyre_deflection1": "front tyre compression from static, zr1 - z1",
        "tyre_deflection2": "rear tyre compression from static, zr2 - z2",
        "N1": "vertical load the front swingarm carries between wheel and chassis, total",
        "N2": "vertical load the rear wheel passes to the sprung side (arm and chain), total",
        "alpha1": "front swingarm angle to the ground, exact",
        "alpha2": "rear swingarm angle to the ground, exact",
        "wheelbase": "horizontal distance between the front and rear contacts",
        "yddot": "heave acceleration of the centre of mass",
        "thetaddot": "pitch acceleration",
        "z1ddot": "front wheel-centre vertical acceleration",
        "z2ddot": "rear wheel-centre vertical acceleration",
    }
    if kin == "exact":
        d["Dh1"] = "front pivot height change above the axle, l1 (sin alpha1 - sin alpha1_0)"
        d["Dh2"] = "rear pivot height change above the axle, l2 (sin alpha2 - sin alpha2_0)"
    return d


def _prune(layout: Layout, outputs: dict[str, sp.Expr]) -> dict[str, sp.Expr]:
    drop = set()
    if not layout.interconnection:
        drop |= {"F", "delta"}
    if not layout.independent:
        drop |= {"F1", "F2", "delta1", "delta2"}
    return {k: v for k, v in outputs.items() if k not in drop}


PITCH_STIFFNESS_DESC = {
    "lever_arm": (
        "pitch stiffness the linear model drops (1 of 2): static wheel loads through lever arms "
        "r_i = l_i cos(alpha_i) that change with the arm angle, dR_i = R_i0 tan(alpha_i) dalpha_i"
    ),
    "contact_shift": (
        "pitch stiffness the linear model drops (2 of 2): moment of the static wheel loads about "
        "the centre of mass as the contact points move horizontally, R_i0 dX_i"
    ),
}

_LAYOUT_MODES = {
    "interconnected": (
        "The interconnection spring sees only beta1*Dh1 + beta2*Dh2, so the suspension has one\n"
        "zero-stiffness combination of the wheel-station travels; under the pitch-free equilibrium\n"
        "condition it is pure pitch, which then has no restoring stiffness"
    ),
    "conventional": (
        "Independent front and rear spring-dampers k1, c1 and k2, c2 give the usual bounce and pitch\n"
        "modes of the sprung mass"
    ),
    "hybrid": (
        "Independent spring-dampers carry the static load and the interconnection k, c adds\n"
        "stiffness to the bounce-like combination only; pitch is restrained by k1, k2 alone"
    ),
}


def doc(layout_name: str, kin: str, wheels: str) -> str:
    """Notebook-ready description of a family member: what it is, its modes, its assumptions."""
    parts = [
        f"{layout_name} layout, {kin} kinematics, {wheels} wheels.",
        _LAYOUT_MODES[layout_name] + ".",
    ]
    if wheels == "tyred":
        parts.append(
            "Tyred wheels: unsprung masses m1, m2 move vertically (z1, z2) on tyre springs kt1, kt2\n"
            "and dampers ct1, ct2 over the road heights zr1, zr2; the wheel travels are\n"
            "Dh_i = y_i - z_i and R1, R2 are the tyre contact forces (totals). Two wheel-hop modes\n"
            "(each unsprung mass bouncing between its tyre and suspension, typically 10-20 Hz) join\n"
            "the sprung-mass modes. Under drive and brake forces the whole machine accelerates,\n"
            "a = (Ft2 - Fb1 - Fb2)/(m + m1 + m2), and each unsprung mass's d'Alembert force -m_i a\n"
            "acts at its axle (rho_i above the ground), on its swingarm and on the chassis pitch."
            + (
                " The linear model's tyre contact is bilateral (R_i may go negative)."
                if kin == "linear"
                else " The contact is unilateral: a tyre that unloads to zero leaves the ground."
            )
        )
    if kin == "exact":
        parts.append(
            "Exact kinematics: planar chassis with the swingarm pivots at (xp_i, zp_i) from the\n"
            "centre of mass, massless swingarms of length l_i at the exact angle\n"
            "alpha_i = asin((pivot height - axle height)/l_i), wheels of radius rho_i on locally\n"
            "flat ground; the springs see the swingarm angle relative to the chassis\n"
            "(Ds_i = d_i * change of that angle), lever arms and contact positions are the current\n"
            "ones, so large pitch and travel are handled and the wheelbase change is an output.\n"
            "The rear wheel is driven by the chain's upper run at the current configuration (the\n"
            "engine sprocket turns with the chassis; the shaft drive is its zero case), brake\n"
            "torques are reacted by the swingarms; forward speed is constant (not a state);\n"
            "drive and brake forces are prescribed inputs. The reference configuration (level,\n"
            "centre of mass at height H) is the static equilibrium; statics() also returns the\n"
            "equivalent linear-model parameters alpha_i, r_i, h_i, L_i, H of this geometry. Its\n"
            "linearization equals the linear model with those parameters except for two geometric\n"
            "stiffness terms of the static wheel loads: the lever arms r_i = l_i cos(alpha_i)\n"
            "change with the arm angle (dR_i = R_i0 tan(alpha_i) dalpha_i) and the contact points\n"
            "shift horizontally (R_i0 dX_i about the centre of mass); statics() returns both\n"
            "pitch-stiffness shares (pitch_stiffness_lever_arm, pitch_stiffness_contact_shift)."
        )
    else:
        parts.append(
            "Linear (Taylor) kinematics of eqs 1-7, massless swingarms, small pitch; the chain\n"
            "pull on the rear arm at the reference geometry (the shaft drive is its zero case)."
        )
    return "\n".join(parts)


def _statics(spec_statics: dict[str, sp.Expr], preloads: dict, residual: sp.Expr) -> dict:
    out = dict(spec_statics)
    out.update({s.name: e for s, e in preloads.items()})
    out["residual_moment"] = residual
    return out


def spec(layout_name: str, kin: str, wheels: str) -> state_space.ModelSpec:
    """The model spec of one family member."""
    if (kin, wheels) == ("linear", "rigid"):
        return state_space.from_layout(layout_name)
    layout = LAYOUTS[layout_name]
    desc = _descriptions(kin, wheels)
    statics_desc: dict[str, str] = {}
    if kin == "linear":  # tyred
        eq = tyred.derive(layout)
        st = eq.statics
        sp_ = eq.springs
        outputs = {
            "R1": eq.P1,
            "R2": eq.P2,
            "load_transfer": eq.P2 - eq.P2_static,
            "F": sp_["F"],
            "delta": sp_["delta"],
            "F1": sp_["F1_independent"],
            "F2": sp_["F2_independent"],
            "delta1": sp_["delta1"],
            "delta2": sp_["delta2"],
            "Dh1": eq.travels["Dh1"],
            "Dh2": eq.travels["Dh2"],
            "q1": -eq.travels["Dh1"],
            "q2": -eq.travels["Dh2"],
            "F_stop1": sp_["F_stop1"],
            "F_stop2": sp_["F_stop2"],
            "tyre_deflection1": S.zr1 - S.z1,
            "tyre_deflection2": S.zr2 - S.z2,
            "N1": eq.N1,
            "N2": eq.N2,
            "yddot": eq.yddot,
            "thetaddot": eq.thetaddot,
            "z1ddot": eq.z1ddot,
            "z2ddot": eq.z2ddot,
        }
        statics = _statics(
            {"R1_static": eq.P1_static, "R2_static": eq.P2_static}, st.preloads, st.residual_moment
        )
        condition = st.condition
        xdot = (S.z1dot, S.z2dot)
        accel = (eq.yddot, eq.thetaddot, eq.z1ddot, eq.z2ddot)
    else:
        eq = exact.derive(layout, wheels)
        sp_ = eq.springs
        g = eq.geometry
        outputs = {
            "R1": eq.R1,
            "R2": eq.R2,
            "load_transfer": eq.R2 - eq.R2_static,
            "F": sp_["F"],
            "delta": sp_["delta"],
            "F1": sp_["F1_independent"],
            "F2": sp_["F2_independent"],
            "delta1": sp_["delta1"],
            "delta2": sp_["delta2"],
            "Dh1": eq.travels["Dh1"],
            "Dh2": eq.travels["Dh2"],
            "q1": -eq.travels["Dh1"],
            "q2": -eq.travels["Dh2"],
            "F_stop1": sp_["F_stop1"],
            "F_stop2": sp_["F_stop2"],
        }
        if wheels == "tyred":
            outputs |= {
                "tyre_deflection1": S.zr1 - S.z1,
                "tyre_deflection2": S.zr2 - S.z2,
                "N1": eq.N1,
                "N2": eq.N2,
            }
        outputs |= {
            "alpha1": g.alpha["front"],
            "alpha2": g.alpha["rear"],
            "wheelbase": g.wheelbase,
            "yddot": eq.yddot,
            "thetaddot": eq.thetaddot,
        }
        if wheels == "tyred":
            outputs |= {"z1ddot": eq.z1ddot, "z2ddot": eq.z2ddot}
        statics = _statics(
            {"R1_static": eq.R1_static, "R2_static": eq.R2_static}, eq.preloads, eq.residual_moment
        )
        mapping = exact.linear_equivalent(wheels)
        for name in GEOMETRY_NAMES:
            if name == "H":
                continue  # H is a parameter of the exact model (the identity map)
            statics[name] = mapping[getattr(S, name)]
            statics_desc[name] = "equivalent linear-model parameter: " + _param_desc(name)
        statics["wheelbase_static"] = g.wheelbase.subs(exact._rest(wheels))
        statics_desc["wheelbase_static"] = "wheelbase (contact to contact) at the reference"
        if wheels == "rigid":  # what the linear model drops, term by term (README, report)
            gs = exact.geometric_stiffness()
            loads = {S.R1: eq.R1_static, S.R2: eq.R2_static}
            for key, K in (("lever_arm", gs.lever_arm), ("contact_shift", gs.contact_shift)):
                name = f"pitch_stiffness_{key}"
                statics[name] = gs.in_exact_parameters(K[1, 1]).subs(loads)
                statics_desc[name] = PITCH_STIFFNESS_DESC[key]
        condition = eq.condition
        if wheels == "tyred":
            xdot = (S.z1dot, S.z2dot)
            accel = (eq.yddot, eq.thetaddot, eq.z1ddot, eq.z2ddot)
        else:
            xdot = ()
            accel = (eq.yddot, eq.thetaddot)
    outputs = _prune(layout, outputs)
    if wheels == "tyred":
        states = tuple(getattr(S, n) for n in state_space.TYRED_STATES)
        xdot = (S.ydot, S.thetadot, *xdot, *accel)
    else:
        states = tuple(getattr(S, n) for n in state_space.STATES)
        xdot = (S.ydot, S.thetadot, *accel)
    statics_units = {k: "N" for k in statics} | {"residual_moment": "N*m"}
    for name in (*GEOMETRY_NAMES, "wheelbase_static"):
        if name in statics:
            statics_units[name] = "rad" if name.startswith("alpha") else "m"
    for name in statics:
        if name.startswith("pitch_stiffness_"):
            statics_units[name] = "N*m/rad"
    params = state_space.ordered_parameters(*xdot, *outputs.values(), *statics.values())
    return state_space.ModelSpec(
        name=layout.name,
        title=f"{layout.name} ({kin} kinematics, {wheels} wheels): {layout.description}",
        doc=doc(layout_name, kin, wheels),
        states=states,
        inputs=tuple(getattr(S, n) for n in state_space.INPUTS),
        parameters=params,
        xdot=xdot,
        outputs=outputs,
        output_units={k: _UNITS[k] for k in outputs},
        output_descriptions={k: desc[k] for k in outputs},
        statics=statics,
        statics_units=statics_units,
        statics_descriptions=statics_desc,
        equilibrium_condition=condition,
    )


def _param_desc(name: str) -> str:
    from .symbols import info

    return info(name).description
