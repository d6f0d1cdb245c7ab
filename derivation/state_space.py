"""Stage 5, state space: first-order form x' = f(x, u, p) and the output map y = h(x, u, p).

A model leaving this stage is fully described by ordered symbol lists and expressions, which is
all the emitter needs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from . import equations_of_motion
from .free_bodies import LAYOUTS
from .symbols import S, info

__all__ = [
    "ModelSpec",
    "PARAMETER_ORDER",
    "INPUTS",
    "STATES",
    "TYRED_STATES",
    "from_layout",
    "ordered_parameters",
]

# Canonical parameter order: the thesis's names first (in the order), then icsus's own.
PARAMETER_ORDER = (
    "m",
    "I",
    "g",
    "L1",
    "L2",
    "H",
    "l1",
    "l2",
    "alpha1",
    "alpha2",
    "d1",
    "d2",
    "r1",
    "r2",
    "h2",
    "k",
    "c",
    "h1",
    "k1",
    "c1",
    "k2",
    "c2",
    "m1",
    "m2",
    "kt1",
    "kt2",
    "ct1",
    "ct2",
    "rho1",
    "rho2",
    "xp1",
    "zp1",
    "xp2",
    "zp2",
    "xs2",
    "zs2",
    "rs1",
    "rs2",
    "bump1",
    "bump2",
    "droop1",
    "droop2",
    "kbump1",
    "kbump2",
    "ktop1",
    "ktop2",
    "n_stop",
    "c_rebound",
    "c1_rebound",
    "c2_rebound",
    "v_knee",
    "v_knee1",
    "v_knee2",
    "blowoff",
    "blowoff1",
    "blowoff2",
    "prog",
    "prog1",
    "prog2",
)
STATES = ("y", "theta", "ydot", "thetadot")
TYRED_STATES = ("y", "theta", "z1", "z2", "ydot", "thetadot", "z1dot", "z2dot")
INPUTS = ("Ft2", "Fb1", "Fb2", "zr1", "zr2", "zr1dot", "zr2dot")


@dataclass(frozen=True)
class ModelSpec:
    """Everything the emitter writes for one model."""

    name: str
    title: str
    doc: str
    states: tuple[sp.Symbol, ...]
    inputs: tuple[sp.Symbol, ...]
    parameters: tuple[sp.Symbol, ...]
    xdot: tuple[sp.Expr, ...]
    outputs: dict[str, sp.Expr]  # ordered
    output_units: dict[str, str]
    output_descriptions: dict[str, str]
    statics: dict[str, sp.Expr] = field(default_factory=dict)  # functions of the parameters only
    statics_units: dict[str, str] = field(default_factory=dict)
    statics_descriptions: dict[str, str] = field(default_factory=dict)
    equilibrium_condition: sp.Expr = sp.S.Zero
    # False for equations that no state balances at rest (thesis-as-printed: nothing balances
    # the weight); the numeric side then starts from x0 = 0 and skips the equilibrium
    has_static_equilibrium: bool = True


def ordered_parameters(*exprs: sp.Expr) -> tuple[sp.Symbol, ...]:
    """The parameters that occur in ``exprs``, in canonical order; unknown symbols are an error."""
    free: set[sp.Symbol] = set()
    for e in exprs:
        free |= e.free_symbols
    known = set(TYRED_STATES) | set(INPUTS)
    names = {s.name for s in free} - known
    unknown = sorted(n for n in names if n not in PARAMETER_ORDER)
    if unknown:
        raise ValueError(
            f"expressions contain symbols that are not parameters, states or inputs: {unknown}"
        )
    return tuple(getattr(S, n) for n in PARAMETER_ORDER if n in names)


def _u(name: str) -> str:
    return info(name).unit_str


def from_layout(layout_name: str) -> ModelSpec:
    """The linear rigid-wheel model of a suspension layout (the corrected thesis derivation)."""
    layout = LAYOUTS[layout_name]
    eom = equations_of_motion.derive(layout)
    st = eom.statics
    sp_ = eom.springs
    outputs: dict[str, sp.Expr] = {
        "R1": eom.R1,
        "R2": eom.R2,
        "load_transfer": eom.R2 - st.R2,
        "F": sp_["F"],
        "delta": sp_["delta"],
        "F1": sp_["F1_independent"],
        "F2": sp_["F2_independent"],
        "delta1": sp_["delta1"],
        "delta2": sp_["delta2"],
        "Dh1": eom.travels["Dh1"],
        "Dh2": eom.travels["Dh2"],
        "q1": -eom.travels["Dh1"],
        "q2": -eom.travels["Dh2"],
        "F_stop1": sp_["F_stop1"],
        "F_stop2": sp_["F_stop2"],
        "yddot": eom.yddot,
        "thetaddot": eom.thetaddot,
    }
    units = {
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
        "yddot": "m/s^2",
        "thetaddot": "rad/s^2",
    }
    desc = {
        "R1": "front wheel load, total (static + dynamic)",
        "R2": "rear wheel load, total (static + dynamic)",
        "load_transfer": "load moved onto the rear wheel, R2 - R2_static",
        "F": "interconnection spring-damper force, compressive positive, with preload",
        "delta": "interconnection spring compression from static, -(Ds1 + Ds2)",
        "F1": "front independent spring-damper force, compressive positive, with preload",
        "F2": "rear independent spring-damper force, compressive positive, with preload",
        "delta1": "front independent spring compression from static, -Ds1",
        "delta2": "rear independent spring compression from static, -Ds2",
        "Dh1": "front wheel-station travel, extension positive",
        "Dh2": "rear wheel-station travel, extension positive",
        "q1": "front wheel travel towards the chassis from static, compression positive, -Dh1",
        "q2": "rear wheel travel towards the chassis from static, compression positive, -Dh2",
        "F_stop1": "front end-stop force between wheel and chassis, bump positive, top-out negative",
        "F_stop2": "rear end-stop force between wheel and chassis, bump positive, top-out negative",
        "yddot": "heave acceleration of the centre of mass",
        "thetaddot": "pitch acceleration",
    }
    if not layout.interconnection:
        for key in ("F", "delta"):
            outputs.pop(key), units.pop(key), desc.pop(key)
    if not layout.independent:
        for key in ("F1", "F2", "delta1", "delta2"):
            outputs.pop(key), units.pop(key), desc.pop(key)
    statics: dict[str, sp.Expr] = {"R1_static": st.R1, "R2_static": st.R2}
    statics.update({s.name: e for s, e in st.preloads.items()})
    statics["residual_moment"] = st.residual_moment
    statics_units = {k: "N" for k in statics} | {"residual_moment": "N*m"}
    xdot = (S.ydot, S.thetadot, eom.yddot, eom.thetaddot)
    params = ordered_parameters(*xdot, *outputs.values(), *statics.values())
    return ModelSpec(
        name=layout.name,
        title=f"{layout.name}: {layout.description}",
        doc="",
        states=tuple(getattr(S, n) for n in STATES),
        inputs=tuple(getattr(S, n) for n in INPUTS),
        parameters=params,
        xdot=xdot,
        outputs=outputs,
        output_units=units,
        output_descriptions=desc,
        statics=statics,
        statics_units=statics_units,
        equilibrium_condition=st.condition,
    )
