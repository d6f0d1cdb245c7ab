"""Write everything in ``generated/``: one CasADi module per model, the catalogue, the verification report.

Usage: ``python -m derivation.generate [OUTDIR]`` (default ``generated``) derives afresh, without
the cache. ``make derive`` and ``make check-derived`` go through :mod:`derivation.cache`, which
runs :func:`derive` once per change of ``derivation/``.
"""

from __future__ import annotations

import concurrent.futures
import json
import multiprocessing
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

import sympy as sp

from . import (
    assemble,
    chain_drive,
    emit_casadi,
    exact,
    state_space,
    steering,
    thesis,
    thesis_figures,
    verify,
)
from .assemble import KINEMATICS
from .components import WHEELS
from .layouts import LAYOUTS
from .symbols import TABLE, S, info

GENERATOR = "derivation/generate.py"

# (public name, kinematics, wheels) -> builder of the model spec. Other stages register here.
ModelBuilder = Callable[[], state_space.ModelSpec]
REGISTRY: dict[tuple[str, str, str], ModelBuilder] = {}


def register(
    name: str, kinematics: str = "linear", wheels: str = "rigid"
) -> Callable[[ModelBuilder], ModelBuilder]:
    def deco(fn: ModelBuilder) -> ModelBuilder:
        REGISTRY[(name, kinematics, wheels)] = fn
        return fn

    return deco


# every layout with every kinematics and wheel model, the chain drive (the shaft its zero case)
for _layout in sorted(LAYOUTS):
    for _kin in sorted(KINEMATICS):
        for _wheels in sorted(WHEELS):
            register(_layout, _kin, _wheels)(
                lambda _l=_layout, _k=_kin, _w=_wheels: assemble.spec(_l, _k, _w, "chain")
            )


# the seated rider (derivation/rider.py): only the variants its routes use (ride, frf, modes,
# simulate with linear kinematics), the thesis's layouts with both wheel models
SEATED: dict[tuple[str, str, str], ModelBuilder] = {
    (_layout, "linear", _wheels): (
        lambda _l=_layout, _w=_wheels: assemble.spec(_l, "linear", _w, "chain", "seated")
    )
    for _layout in ("conventional", "hybrid", "interconnected")  # the thesis's three layouts
    for _wheels in sorted(WHEELS)
}


@register("thesis-as-printed")
def thesis_as_printed() -> state_space.ModelSpec:
    """Eqs 36-37 exactly as printed (the only reading: I for the printed y in front of theta-ddot)."""
    yddot, thetaddot = thesis.as_printed_equations_of_motion()
    y1 = S.y - S.L1 * S.theta
    y2 = S.y + S.L2 * S.theta
    y1d = S.ydot - S.L1 * S.thetadot
    y2d = S.ydot + S.L2 * S.thetadot
    ds = {
        S.Ds1: thesis.TRANSCRIPTION["25"].eq.rhs,
        S.Ds2: thesis.TRANSCRIPTION["26"].eq.rhs,
        S.Ds1dot: thesis.TRANSCRIPTION["27"].eq.rhs,
        S.Ds2dot: thesis.TRANSCRIPTION["28"].eq.rhs,
    }
    dh = {S.Dh1: y1, S.Dh2: y2, S.Dh1dot: y1d, S.Dh2dot: y2d}  # eq 35
    R1 = thesis.TRANSCRIPTION["19"].eq.rhs.subs(ds).subs(dh)
    R2 = thesis.TRANSCRIPTION["20"].eq.rhs.subs(ds).subs(dh)
    F = thesis.TRANSCRIPTION["16"].eq.rhs.subs(ds).subs(dh)
    outputs = {
        "R1": R1,
        "R2": R2,
        "load_transfer": R2 - R2.subs({S.y: 0, S.theta: 0, S.ydot: 0, S.thetadot: 0, S.Ft2: 0}),
        "F": F,
        "delta": -(S.Ds1 + S.Ds2).subs(ds).subs(dh),
        "Dh1": y1,
        "Dh2": y2,
        "yddot": yddot,
        "thetaddot": thetaddot,
    }
    units = {
        "R1": "N",
        "R2": "N",
        "load_transfer": "N",
        "F": "N",
        "delta": "m",
        "Dh1": "m",
        "Dh2": "m",
        "yddot": "m/s^2",
        "thetaddot": "rad/s^2",
    }
    desc = {
        "R1": "front wheel load, eq 19 as printed (no static load)",
        "R2": "rear wheel load, eq 20 as printed (no static load)",
        "load_transfer": "R2 minus its value at rest",
        "F": "interconnection force, eq 16 as printed",
        "delta": "interconnection compression -(Ds1 + Ds2), eqs 25-26",
        "Dh1": "front travel y1, eqs 33 and 35",
        "Dh2": "rear travel y2, eqs 34 and 35",
        "yddot": "heave acceleration, eq 36 as printed",
        "thetaddot": "pitch acceleration, eq 37 as printed (I read for the printed y)",
    }
    rest = {S.y: 0, S.theta: 0, S.ydot: 0, S.thetadot: 0, S.Ft2: 0}
    statics = {
        "R1_static": R1.subs(rest),
        "R2_static": R2.subs(rest),
        "residual_force": (S.m * yddot).subs(rest),
        "residual_moment": (S.I * thetaddot).subs(rest),
    }
    xdot = (S.ydot, S.thetadot, yddot, thetaddot)
    params = state_space.ordered_parameters(*xdot, *outputs.values(), *statics.values())
    return state_space.ModelSpec(
        name="thesis-as-printed",
        title="thesis-as-printed: eqs (36)-(37) exactly as printed",
        doc="",
        states=tuple(getattr(S, n) for n in state_space.STATES),
        inputs=(S.Ft2,),
        parameters=params,
        xdot=xdot,
        outputs=outputs,
        output_units=units,
        output_descriptions=desc,
        statics=statics,
        statics_units={
            "R1_static": "N",
            "R2_static": "N",
            "residual_force": "N",
            "residual_moment": "N*m",
        },
        # eqs 36-37 as printed carry no preload: the weight is unbalanced at rest
        has_static_equilibrium=False,
    )


MODEL_DOCS = {
    "thesis-as-printed": (
        "The thesis's equations (36)-(37) exactly as printed, so its Simulink runs can be reproduced.\n"
        "As printed, the spring and damper terms carry the wrong sign (a compressed spring pulls the\n"
        "chassis further down), the heave equation's second term has l1 for l2, the substitution of\n"
        "Delta s into eq 29 drops a lever ratio (eqs 29, 32, 36, 37 are dimensionally inconsistent),\n"
        "and no preload balances the weight G. The model therefore falls under gravity and diverges:\n"
        "see generated/VERIFICATION.md."
    ),
    "interconnected": (
        "The thesis concept, derived correctly: one spring-damper k, c between the front and rear\n"
        "swingarm levers (eq 16), linear Taylor kinematics (eqs 1-7), massless swingarms and rigid\n"
        "wheels. Its stiffness matrix has rank one: only the combination beta1*Dh1 + beta2*Dh2 of the\n"
        "wheel travels compresses the spring, so one coordinate combination has zero stiffness. When\n"
        "the pitch-free static equilibrium condition d1*L1/r1 = d2*L2/r2 holds, that combination is\n"
        "pure pitch: the motorcycle has a heave mode and a rigid-body pitch mode, and a constant\n"
        "pitching moment (traction, braking) makes theta grow like M*t**2/(2*I)."
    ),
    "conventional": (
        "Today's motorcycle: independent spring-dampers k1, c1 on the front lever and k2, c2 on the\n"
        "rear lever, each seeing d_i*Dalpha_i and acting through d_i exactly as the interconnection\n"
        "does in eqs 9-18. It has two oscillatory modes (bounce and pitch)."
    ),
    "hybrid": (
        "Independent front/rear spring-dampers plus the interconnection k, c (the arrangement of\n"
        "Moreno Ramirez et al., thesis section 2.2). The independent springs carry the static load;\n"
        "the interconnection spring is assembled at its free length. With k = c = 0 it is the\n"
        "conventional layout; with k1 = c1 = k2 = c2 = 0 it is the interconnected layout (whose\n"
        "preload then sits in the interconnection)."
    ),
    "conventional-fork": (
        "The machines people ride (the thesis's Fig 2.1): a telescopic fork in front, whose wheel\n"
        "slides along the fork axis at the rake from the vertical, with the fork spring-damper\n"
        "k_fork, c_fork and the fork's end stops acting along that axis and the bushings carrying\n"
        "the normal force (derivation/fork.py); the rear as the conventional layout's. The front\n"
        "wheel rate is k_fork/cos(rake)**2, and the brake force at the contact loads the fork along\n"
        "its axis, R1 = (F1 - Fb1 sin(rake))/cos(rake): braking compresses the fork beyond the load\n"
        "transfer (brake dive). It has two oscillatory modes (bounce and pitch)."
    ),
    "monoshock": (
        "The conventional front spring-damper k1, c1 and a rear monoshock: the unit ms_k, ms_c\n"
        "works through a rocker and a pull-rod (the four-bar of derivation/elements_monoshock.py,\n"
        "the GSX-R1000 linkage of Sharp, Evangelou & Limebeer 2004). This linear model takes the\n"
        "Taylor expansion at static: the rear lever rate ms_k*u'(0)**2 + F_u0*u''(0) (the unit's\n"
        "rate through the motion ratio plus the geometric term of its preload) and the damping\n"
        "ms_c*u'(0)**2; the exact models keep the closure of the linkage."
    ),
    "monoshock-fork": (
        "The machine of Sharp, Evangelou & Limebeer (2004), the built-in gsxr1000: the telescopic\n"
        "fork of conventional-fork in front (k_fork, c_fork and its end stops along the axis at the\n"
        "rake; wheel rate k_fork/cos(rake)**2) and the rear monoshock of the monoshock layout (the\n"
        "unit ms_k, ms_c through the rocker and pull-rod four-bar; linear: its Taylor expansion at\n"
        "static, exact: the closure)."
    ),
}


def module_name(name: str, kinematics: str, wheels: str, rider: str = "rigid") -> str:
    base = f"{name.replace('-', '_')}__{kinematics}__{wheels}"
    return base if rider == "rigid" else f"{base}__{rider}"


def _symbol_entry(name: str) -> dict[str, str]:
    i = info(name)
    return {"description": i.description, "unit": i.unit_str, "equation": i.equation}


def _preamble(spec: state_space.ModelSpec, kin: str, wheels: str, rider: str = "rigid") -> str:
    symbols = {}
    for s in (*spec.states, *spec.inputs, *spec.parameters):
        symbols[s.name] = _symbol_entry(s.name)
    for name, unit in spec.output_units.items():
        eqn = TABLE[name].equation if name in TABLE else "icsus"
        symbols.setdefault(
            name, {"description": spec.output_descriptions[name], "unit": unit, "equation": eqn}
        )
    for name, unit in spec.statics_units.items():
        symbols.setdefault(
            name,
            {
                "description": spec.statics_descriptions.get(
                    name, f"static equilibrium quantity {name}"
                ),
                "unit": unit,
                "equation": "icsus",
            },
        )
    doc = spec.doc or MODEL_DOCS.get(spec.name, "")
    cond = sp.sstr(spec.equilibrium_condition)
    lines = [
        f"NAME = {spec.name!r}",
        f"KINEMATICS = {kin!r}",
        f"WHEELS = {wheels!r}",
        *([f"RIDER = {rider!r}"] if rider != "rigid" else []),
        f"TITLE = {spec.title!r}",
        f"DOC = {doc!r}",
        f"STATE_NAMES = {tuple(s.name for s in spec.states)!r}",
        f"INPUT_NAMES = {tuple(s.name for s in spec.inputs)!r}",
        f"PARAMETER_NAMES = {tuple(s.name for s in spec.parameters)!r}",
        f"OUTPUT_NAMES = {tuple(spec.outputs)!r}",
        f"OUTPUT_UNITS = {dict(spec.output_units)!r}",
        f"STATICS_NAMES = {tuple(spec.statics)!r}",
        f"EQUILIBRIUM_CONDITION = {cond!r}",
        f"HAS_STATIC_EQUILIBRIUM = {bool(spec.has_static_equilibrium)!r}",
        f"SYMBOLS = {symbols!r}",
    ]
    return "\n".join(lines) + "\n"


def model_module(
    spec: state_space.ModelSpec,
    kin: str,
    wheels: str,
    versions: dict[str, str],
    rider: str = "rigid",
) -> str:
    x, u, p = spec.states, spec.inputs, spec.parameters
    functions = [
        (
            "ode",
            [("x", x), ("u", u), ("p", p)],
            "xdot",
            list(spec.xdot),
            "State derivative xdot = f(x, u, p).",
        ),
        (
            "outputs",
            [("x", x), ("u", u), ("p", p)],
            "out",
            list(spec.outputs.values()),
            "Outputs in OUTPUT_NAMES order.",
        ),
        (
            "statics",
            [("p", p)],
            "static",
            list(spec.statics.values()),
            "Static quantities in STATICS_NAMES order.",
        ),
    ]
    return emit_casadi.emit_module(
        generator=GENERATOR,
        description=f"Model {spec.name!r} ({kin} kinematics, {wheels} wheels"
        + (f", {rider} rider" if rider != "rigid" else "")
        + f"): {spec.title}.",
        preamble=_preamble(spec, kin, wheels, rider),
        functions=functions,
        versions=versions,
    )


def readings_module(versions: dict[str, str]) -> str:
    """The readings of the thesis's §5 runs (derivation/thesis_figures.py) as CasADi functions."""
    rs = thesis_figures.readings()
    states = tuple(getattr(S, n) for n in state_space.STATES)
    params = state_space.ordered_parameters(*[e for r in rs for e in r.xdot])
    preamble = "\n".join(
        [
            f"STATE_NAMES = {tuple(s.name for s in states)!r}",
            "INPUT_NAMES = ('Ft2',)",
            f"PARAMETER_NAMES = {tuple(s.name for s in params)!r}",
            f"READINGS = {tuple((r.name, r.description) for r in rs)!r}",
            f"STATEMENTS = {thesis_figures.STATEMENTS!r}",
        ]
    )
    functions = [
        (
            "ode_" + r.name.replace("-", "_"),
            [("x", states), ("u", (S.Ft2,)), ("p", params)],
            "xdot",
            list(r.xdot),
            f"State derivative of the reading {r.name!r}: {r.description}.",
        )
        for r in rs
    ]
    return emit_casadi.emit_module(
        generator=GENERATOR,
        description="Readings of the thesis's §5 runs (Figs 4.2-4.5), from derivation/thesis_figures.py.",
        preamble=preamble,
        functions=functions,
        versions=versions,
    )


def drive_module(versions: dict[str, str]) -> str:
    """Anti-squat (chain drive, the shaft its zero case) and anti-dive, from derivation/chain_drive.py."""
    ratios = {"anti_squat": chain_drive.anti_squat(), "anti_dive": chain_drive.anti_dive()}
    docs = {
        "anti_squat": "Anti-squat ratio of the rear arm with the chain drive, whole-machine CoM (1 = no squat).",
        "anti_dive": "Anti-dive ratio of the front arm under the front brake, whole-machine CoM (1 = no dive).",
    }
    functions, names = [], {}
    for name, expr in ratios.items():
        params = state_space.ordered_parameters(expr)
        names[name] = tuple(s.name for s in params)
        functions.append((name, [("p", params)], "ratio", [expr], docs[name]))
    return emit_casadi.emit_module(
        generator=GENERATOR,
        description="Anti-squat and anti-dive ratios of the geometry, from derivation/chain_drive.py.",
        preamble=f"PARAMETER_NAMES = {names!r}\nCITATION = {chain_drive.CITATION!r}",
        functions=functions,
        versions=versions,
    )


def versions() -> dict[str, str]:
    return {pkg: metadata.version(pkg) for pkg in ("sympy", "casadi", "ruff")}


def catalogue_module(
    entries: list[tuple[tuple[str, str, str], str]],
    seated: list[tuple[tuple[str, str, str], str]] = (),
) -> str:
    body = (
        '"""Catalogue of the generated models: (name, kinematics, wheels) -> module name;\n'
        'SEATED: the same key -> the module of that model with a seated rider."""\n\n'
        "from __future__ import annotations\n\n"
        f"CATALOGUE = {dict(entries)!r}\n"
        f"SEATED = {dict(seated)!r}\n"
    )
    body = emit_casadi.format_code(body)
    return (
        f"# Generated by {GENERATOR}.\n# Do not edit by hand; run `make derive`.\n"
        f"# Body fingerprint (sha256): {emit_casadi.fingerprint(body)}\n" + body
    )


def parameters_module() -> str:
    """``PARAMETERS``: description, SI unit and thesis equation of every parameter and input of
    the symbol table, the one source of the parameter metadata of ``icsus.params``."""
    rows = {
        n: {"description": t.description, "unit": t.unit_str, "equation": t.equation}
        for n, t in sorted(TABLE.items())
        if t.kind in ("parameter", "input")
    }
    body = (
        '"""Parameter and input metadata from derivation/symbols.py: name -> description, SI unit,\n'
        'thesis equation. icsus.params reads its descriptions and units from here."""\n\n'
        "from __future__ import annotations\n\n"
        f"PARAMETERS = {rows!r}\n"
    )
    body = emit_casadi.format_code(body)
    return (
        f"# Generated by {GENERATOR}.\n# Do not edit by hand; run `make derive`.\n"
        f"# Body fingerprint (sha256): {emit_casadi.fingerprint(body)}\n" + body
    )


def _figures_section() -> list[str]:
    """§5's sentences about Figs 4.2-4.5 and the readings they are tested against."""
    out = [
        "## §5's figures: which reading of the equations could have drawn them",
        "",
        "The thesis publishes no parameters, so Figs 4.2-4.5 cannot be redrawn; what it says about",
        "them can be tested. Each sentence below is tested by the stated criterion against every",
        "reading of the equations, from rest under a traction step (`derivation/thesis_figures.py`",
        "builds the readings; `generated/thesis_readings.py` holds them as CasADi functions). The",
        "verdicts need numbers: `icsus verify --figures` computes them on the built-in `sport` set,",
        "and the report's section 3 tabulates them.",
        "",
        "| figure | §5 says | tested as |",
        "|---|---|---|",
    ]
    for _key, fig, quote, criterion in thesis_figures.STATEMENTS:
        cell = criterion.replace("|", "\\|")  # a literal | would split the table cell
        out.append(f"| {fig} | \u201c{quote}\u201d | {cell} |")
    out += ["", "| reading | what it is | pitch equation |", "|---|---|---|"]
    for r in thesis_figures.readings():
        out.append(f"| `{r.name}` | {r.description} | `thetaddot = {sp.sstr(r.xdot[3])}` |")
    return out


def _verification_intro() -> list[str]:
    """The opening lines of VERIFICATION.md: the title, what the statuses mean, the conventions."""
    return [
        "<!-- Generated by derivation/generate.py. Do not edit by hand; run `make derive`. -->",
        "# Verification of the thesis's equations (1)-(37)",
        "",
        "Each equation of the thesis (§4) is transcribed exactly as printed (`derivation/thesis.py`) and",
        "compared by sympy with the derivation of the same concept (`derivation/`, the `interconnected`",
        "layout). Statuses: **identical** (the difference simplifies to zero), **equivalent** (zero after",
        "the stated substitution: the thesis has no brakes and a flat road, and eq 35 sets Δh_i = y_i),",
        "**differs** (with the residual, thesis minus derived). Dimensions use sympy.physics.units (SI)",
        "with full exponents, negative ones included (a force is kg·m·s⁻², a stiffness kg·s⁻², a damping",
        "coefficient kg·s⁻¹), so a stiffness in place of a damping coefficient, a velocity in place of a",
        "displacement, a lost mass or a lost lever length is caught. An equation whose dimension cannot be",
        "found (an unknown symbol, a function of a dimensioned argument) is reported as **undetermined**.",
        "",
        "## Conventions",
        "",
        "y is up, G = m g acts down, θ is positive when the front goes down (eqs 33-34). Δh_i is the change",
        "of chassis height above wheel i at the wheel station, positive in **extension** (eq 1 makes h a",
        "height, eq 35 sets y_i = Δh_i). Δα_i and Δs_i = d_i Δα_i are positive in extension too, so the",
        "interconnection spring is **compressed** by δ = -(Δs_1 + Δs_2). Spring forces F, F_1, F_2 are",
        "compressive (eq 9: R_1 = F_1 d_1 / r_1). F_0 is the static preload, which the thesis omits.",
        "",
    ]


def _verification_summary(records: list[verify.Record]) -> list[str]:
    """The summary section of VERIFICATION.md: the counts and the table of every equation."""
    counts = {
        s: sum(r.status == s for r in records) for s in ("identical", "equivalent", "differs")
    }
    bad_dims = [r.equation for r in records if r.dimension_status == "inconsistent"]
    unknown_dims = [r.equation for r in records if r.dimension_status == "undetermined"]
    broken_steps = [r.equation for r in records if r.follows_from_thesis is False]
    out = [
        "## Summary",
        "",
        f"- {len(records)} printed equations: {counts['identical']} identical, {counts['equivalent']} "
        f"equivalent, {counts['differs']} differ.",
        f"- Dimensionally inconsistent as printed: {', '.join(f'({e})' for e in bad_dims) or 'none'}.",
        f"- Dimension undetermined: {', '.join(f'({e})' for e in unknown_dims) or 'none'}.",
        f"- Steps that do not follow from the thesis's own preceding equations (where an error enters): "
        f"{', '.join(f'({e})' for e in broken_steps) or 'none'}.",
        "",
        "| eq | status | dimensions (thesis) | units (thesis) | follows from thesis | substitution |",
        "|---|---|---|---|---|---|",
    ]
    for r in records:
        dims = (
            r.dimension_status
            if r.dimension_status == "consistent"
            else f"**{r.dimension_status}**"
        )
        step = {True: "yes", False: "**no**", None: "-"}[r.follows_from_thesis]
        out.append(
            f"| ({r.equation}) | {r.status} | {dims} | {r.dimensions_thesis} | {step} "
            f"| {r.substitution or '-'} |"
        )
    return out


def _verification_equation(r: verify.Record) -> list[str]:
    """The lines of one equation's section of VERIFICATION.md, its closing blank line included."""
    out = [
        f"### ({r.equation}) — {r.status}",
        "",
        f"- thesis (as printed): $${r.thesis_latex}$$",
        f"- thesis (transcribed): `{r.thesis}`",
        f"- derived: `{r.derived}`",
        f"- status: **{r.status}**" + (f" after {r.substitution}" if r.substitution else ""),
        f"- residual (thesis - derived): `{r.residual}`",
        f"- dimensions, thesis: {r.dimension_status} ({r.dimensions_thesis});"
        f" derived: {r.derived_dimension_status} ({r.dimensions_derived})",
    ]
    if r.thesis_step:
        ok = {True: "holds", False: "does NOT hold", None: "-"}[r.follows_from_thesis]
        out.append(f"- the thesis's own step {r.thesis_step}: {ok}")
    if r.reading:
        out.append(f"- reading: {r.reading}")
    if r.note:
        out.append(f"- note: {r.note}")
    out.append("")
    return out


def verification_markdown(
    records: list[verify.Record],
    figures: list[str] | None = None,
    steering_section: list[str] | None = None,
) -> str:
    """generated/VERIFICATION.md; ``figures`` and ``steering_section`` are :func:`_figures_section`
    and :func:`steering.verification_section` when they were computed elsewhere (a worker)."""
    figures = _figures_section() if figures is None else figures
    steering_section = (
        steering.verification_section() if steering_section is None else steering_section
    )
    out = [*_verification_intro(), *_verification_summary(records)]
    out += ["", *figures, "", *steering_section]
    out += ["", "## Equation by equation", ""]
    for r in records:
        out += _verification_equation(r)
    return "\n".join(out)


def models_markdown(
    specs: list[tuple[tuple[str, ...], state_space.ModelSpec]],
    linearization: list[str] | None = None,
) -> str:
    """One reference page per model, built from its symbol table."""
    out = [
        "<!-- Generated by derivation/generate.py. Do not edit by hand; run `make derive`. -->",
        "# Model reference",
        "",
        "Built from each model's symbol table: symbol, meaning, SI unit and the thesis equation that",
        "introduces it (`icsus` marks symbols the thesis does not have).",
        "",
        "| model | kinematics | wheels | states | inputs | parameters |",
        "|---|---|---|---|---|---|",
    ]

    def label(key: tuple[str, ...]) -> tuple[str, str, str, str, str]:
        name, kin, wheels = key[:3]
        rider = key[3] if len(key) > 3 else "rigid"
        anchor = module_name(name, kin, wheels, rider).replace("_", "-")
        extra = "" if rider == "rigid" else f", rider={rider!r}"
        return name, kin, wheels + ("" if rider == "rigid" else f", {rider} rider"), anchor, extra

    for key, spec in specs:
        name, kin, wheels, anchor, _ = label(key)
        out.append(
            f"| [{name}](#{anchor}) | {kin} | {wheels} | {len(spec.states)} "
            f"| {len(spec.inputs)} | {len(spec.parameters)} |"
        )
    for key, spec in specs:
        name, kin, _, anchor, extra = label(key)
        out += [
            "",
            f"## {anchor}",
            "",
            f"`icsus.model({name!r}, kinematics={kin!r}, wheels={key[2]!r}{extra})` — {spec.title}",
            "",
        ]
        seated = len(key) > 3
        out += [
            line
            for line in (spec.doc if seated else MODEL_DOCS.get(spec.name, spec.doc)).splitlines()
        ]
        for title, syms in (
            ("States", spec.states),
            ("Inputs", spec.inputs),
            ("Parameters", spec.parameters),
        ):
            out += [
                "",
                f"**{title}**",
                "",
                "| symbol | meaning | unit | thesis eq |",
                "|---|---|---|---|",
            ]
            for sym in syms:
                e = _symbol_entry(sym.name)
                out.append(f"| `{sym.name}` | {e['description']} | {e['unit']} | {e['equation']} |")
        out += ["", "**Outputs**", "", "| output | meaning | unit |", "|---|---|---|"]
        for o, unit in spec.output_units.items():
            out.append(f"| `{o}` | {spec.output_descriptions[o]} | {unit} |")
    out += linearization_markdown() if linearization is None else linearization
    return "\n".join(out) + "\n"


def linearization_markdown() -> list[str]:
    """The two geometric stiffness terms the linear model drops, in closed form (exact, rigid)."""
    gs = exact.geometric_stiffness()
    rows = (("heave", 0), ("pitch", 1))
    cols = (("y", 0), ("theta", 1))

    def derivatives(what: str, d: dict[str, tuple[sp.Expr, sp.Expr]]) -> str:
        sides = (("front", 1), ("rear", 2))
        parts = [f"{what}_{i}/d{c} = `{sp.sstr(d[s][j])}`" for s, i in sides for c, j in cols]
        return ", ".join(parts) + "."

    out = [
        "",
        "## Linearization of the exact models",
        "",
        "At the reference configuration the exact rigid-wheel models linearize to the linear model",
        "with the equivalent parameters (alpha_i, r_i = l_i cos alpha_i, h_i, L_i, H; the `statics`",
        "of each exact model) plus two stiffness terms of the static wheel loads R1, R2",
        "(`derivation.exact.geometric_stiffness`, `tests/test_exact_linearization.py`). Entries of",
        "K in M q'' + C q' + K q = ..., rows heave (force) and pitch (moment), columns y and theta;",
        "xp_i is the pivot's distance ahead of the centre of mass.",
        "",
        "1. Lever arm: R_i = F_i d_i/r_i with r_i = l_i cos alpha_i, so at constant spring force",
        "   dR_i = R_i0 tan(alpha_i) dalpha_i, with " + derivatives("dalpha", gs.dalpha),
        "2. Contact shift: the contacts move horizontally, and the static loads' moment about the",
        "   centre of mass changes by R_i0 dX_i, with " + derivatives("dX", gs.dx_contact),
        "",
        "| term | row | column | K entry |",
        "|---|---|---|---|",
    ]
    for name, M in (("lever arm", gs.lever_arm), ("contact shift", gs.contact_shift)):
        for r, i in rows:
            for c, j in cols:
                out.append(f"| {name} | {r} | {c} | `{sp.sstr(M[i, j])}` |")
    out += [
        "",
        "The pitch entries are the statics `pitch_stiffness_lever_arm` and",
        "`pitch_stiffness_contact_shift` of every exact rigid-wheel model.",
    ]
    return out


STEERING_SOLVER = '''

def solver() -> ca.Function:
    """Newton on the loop closure (AD Jacobian): (q0 guess, [u; p]) -> q with closure(q, u, p) = 0."""
    nq, nu, n_p = len(Q_NAMES), len(U_NAMES), len(PARAMETER_NAMES)
    q = ca.SX.sym("q", nq)
    up = ca.SX.sym("up", nu + n_p)
    res = closure()(q, up[:nu], up[nu:])
    g = ca.Function("g", [q, up], [res], ["q", "up"], ["res"])
    opts = {"abstol": 1e-14, "abstolStep": 1e-15, "max_iter": 50, "error_on_fail": False}
    return ca.rootfinder("solve", "newton", g, opts)
'''


def steering_module(spec: steering.SteeringSpec, versions: dict[str, str]) -> str:
    """One CasADi module per steering layout: closure, solver, outputs, ratios, Taylor values."""
    q, u, p = spec.q, spec.u, spec.parameters
    table = steering.STEERING_TABLE
    symbols = {
        s.name: {
            "description": table[s.name].description,
            "unit": table[s.name].unit_str,
            "equation": table[s.name].equation,
        }
        for s in (*q, *u, *p)
    }
    ranges = tuple(n for n, e in table.items() if e.kind == "range")
    for n in ranges:
        symbols[n] = {
            "description": table[n].description,
            "unit": table[n].unit_str,
            "equation": table[n].equation,
        }
    lines = [
        f"NAME = {spec.layout.name!r}",
        f"TITLE = {spec.layout.title!r}",
        f"Q_NAMES = {tuple(s.name for s in q)!r}",
        f"U_NAMES = {tuple(s.name for s in u)!r}",
        f"PARAMETER_NAMES = {tuple(s.name for s in p)!r}",
        f"RANGE_NAMES = {ranges!r}",
        f"CARRIER = {spec.layout.carrier!r}",
        f"RODS = {spec.rods!r}",
        f"MIRRORED_RODS = {spec.mirrors!r}",
        f"LINKS = {spec.links!r}",
        f"CLOSED_RODS = {spec.closed!r}",
        f"CONSTRAINT_RODS = {spec.every_rod!r}",
        f"GRUEBLER = {spec.gruebler!r}",
        f"OUTPUT_NAMES = {tuple(spec.outputs)!r}",
        f"RATIO_NAMES = {tuple(spec.ratios)!r}",
        f"TAYLOR_NAMES = {tuple(spec.taylor)!r}",
        f"POINT_NAMES = {spec.point_names!r}",
        f"OUTPUT_UNITS = {steering.OUTPUT_UNITS!r}",
        f"OUTPUT_DESCRIPTIONS = {steering.OUTPUT_DESCRIPTIONS!r}",
        f"SYMBOLS = {symbols!r}",
    ]
    qup = [("q", q), ("u", u), ("p", p)]
    functions = [
        (
            "closure",
            qup,
            "res",
            spec.closure,
            "Loop-closure residual per rod, m (zero when closed).",
        ),
        (
            "constraints",
            qup,
            "res",
            spec.constraints,
            "Residual of every rigid rod in CONSTRAINT_RODS order, m (the mobility count's).",
        ),
        ("outputs", qup, "out", list(spec.outputs.values()), "Outputs in OUTPUT_NAMES order."),
        ("ratios", qup, "lin", list(spec.ratios.values()), "Derivatives in RATIO_NAMES order."),
        ("taylor", [("p", p)], "lin0", list(spec.taylor.values()), "Static straight-ahead values."),
        ("points", qup, "xyz", spec.points, "Joint coordinates, x y z per POINT_NAMES entry."),
    ]
    return emit_casadi.emit_module(
        generator=GENERATOR,
        description=f"Steering linkage {spec.layout.name!r}: {spec.layout.title}.",
        preamble="\n".join(lines) + "\n" + STEERING_SOLVER,
        functions=functions,
        versions=versions,
    )


def monoshock_module(versions: dict[str, str]) -> str:
    """The rear monoshock linkage's curves over the swingarm rotation (icsus.engine.monoshock)."""
    from . import elements_monoshock as ms

    params, exprs = ms.curves()
    points = ms.LINKAGE.parameters
    lengths = ms.LINKAGE.lengths
    lines = [
        f"PARAMETER_NAMES = {tuple(s.name for s in params)!r}",
        f"POINT_NAMES = {tuple(s.name for s in points)!r}",
        f"CURVE_NAMES = {ms.CURVE_NAMES!r}",
        f"CURVE_UNITS = {dict(zip(ms.CURVE_NAMES, ms.CURVE_UNITS, strict=True))!r}",
        f"CURVE_DESCRIPTIONS = {dict(zip(ms.CURVE_NAMES, ms.CURVE_DESCRIPTIONS, strict=True))!r}",
        f"LENGTH_NAMES = {tuple(lengths)!r}",
    ]
    functions = [
        (
            "curves",
            [("psi", (ms.PSI,)), ("p", params)],
            "out",
            list(exprs),
            "Curves in CURVE_NAMES order at the swingarm rotation psi (rad, extension positive).",
        ),
        (
            "lengths",
            [("p", points)],
            "out",
            list(lengths.values()),
            "Link lengths at the reference in LENGTH_NAMES order, m.",
        ),
    ]
    return emit_casadi.emit_module(
        generator=GENERATOR,
        description="Rear monoshock linkage (rocker and pull-rod four-bar): derivation/elements_monoshock.py.",
        preamble="\n".join(lines) + "\n",
        functions=functions,
        versions=versions,
    )


@dataclass(frozen=True)
class Derived:
    """What one derivation wrote and computed on the way (the derive cache keeps all three)."""

    written: list[Path]
    specs: dict[tuple[str, str, str], state_space.ModelSpec]
    records: list[verify.Record]


def generate(outdir: Path) -> list[Path]:
    """Write every generated file into ``outdir``; return the paths written."""
    return derive(outdir).written


#: Worker processes of :func:`derive` (default: up to two cores); ``1`` derives in this process.
JOBS_ENV = "ICSUS_DERIVE_JOBS"


def _jobs() -> int:
    raw = os.environ.get(JOBS_ENV, "")
    if raw:
        try:
            n = int(raw)
        except ValueError:
            raise SystemExit(f"{JOBS_ENV} must be a whole number, got {raw!r}") from None
        if n < 1:
            raise SystemExit(f"{JOBS_ENV} must be at least 1, got {n}")
        return n
    return max(1, min(2, os.cpu_count() or 1))


#: Relative CPU cost of one piece of each kind (seconds on a 2-core machine, each affinity group
#: timed in a forked worker as :func:`_run_all` runs it, 2026-12-25); only the balance of the
#: workers depends on them, never the output.
_COST = {
    ("model", "exact", "rigid"): 0.27,
    ("model", "exact", "tyred"): 0.33,
    ("model", "linear", "rigid"): 0.47,
    ("model", "linear", "tyred"): 0.42,
    ("seated", "linear", "rigid"): 0.08,
    ("seated", "linear", "tyred"): 0.08,
    "steering": 0.45,
    "verify": 1.4,
    "figures": 0.03,
    "steering-verification": 0.48,
    "linearization": 0.01,
    "drive": 0.38,
    "readings": 0.14,
    "monoshock": 0.1,
}


def _cost(task: tuple[str, object]) -> float:
    """The piece's cost from :data:`_COST` (1 s for a kind it does not list)."""
    kind, arg = task
    return _COST.get((kind, *arg[1:]) if kind in ("model", "seated") else kind, 1.0)


def _affinities() -> list[list[tuple[str, object]]]:
    """The pieces in groups that share cached work (a group runs in one process, in order).

    The exact rigid-wheel models and the linearization share the geometric stiffness; the exact
    tyred models share the tyred linear equivalent; the linear models of a wheel model share
    their stages; the verification, the readings and §5's figures share the thesis's readings;
    the steering layouts and their verification share the linkage geometry; a seated-rider
    model shares the linear stages of its wheel model.
    """
    models = sorted(REGISTRY)

    def of(kin: str, wheels: str) -> list[tuple[str, object]]:
        return [("model", k) for k in models if k[1:] == (kin, wheels)]

    def seated(wheels: str) -> list[tuple[str, object]]:
        return [("seated", k) for k in sorted(SEATED) if k[2] == wheels]

    steer = [("steering", name) for name in sorted(steering.LAYOUTS)]
    groups = [
        [*of("exact", "rigid"), ("linearization", None)],
        of("exact", "tyred"),
        [("verify", None), ("readings", None), ("figures", None)],
        [*of("linear", "rigid"), *seated("rigid")],
        [*of("linear", "tyred"), ("drive", None), *seated("tyred")],
        [*steer, ("steering-verification", None)],
        [("monoshock", None)],
    ]
    known = {t for g in groups for t in g}
    others = sorted({k[1:] for k in models if ("model", k) not in known})
    groups += [of(*kind) for kind in others]  # a kinematics or wheel model added later
    return [g for g in groups if g]


def _tasks(jobs: int = 2) -> list[list[tuple[str, object]]]:
    """The pieces of a derivation in ``jobs`` lists of about equal cost, one per worker.

    Affinity groups (:func:`_affinities`) are dealt, dearest first, to the least loaded worker;
    with more registered models than today the balance follows from their kinds' costs.
    """
    groups = sorted(_affinities(), key=lambda g: -sum(map(_cost, g)))
    lists: list[list[tuple[str, object]]] = [[] for _ in range(max(1, jobs))]
    load = [0.0] * len(lists)
    for g in groups:
        i = min(range(len(lists)), key=lambda j: (load[j], j))
        lists[i] += g
        load[i] += sum(map(_cost, g))
    return [t for t in lists if t]


def _run(task: tuple[str, object]):
    """One piece, run in a worker: returns what the parent writes (texts) and keeps (specs)."""
    kind, arg = task
    vers = versions()
    if kind == "model":
        name, kin, wheels = arg
        spec = REGISTRY[arg]()
        return spec, model_module(spec, kin, wheels, vers)
    if kind == "seated":
        name, kin, wheels = arg
        spec = SEATED[arg]()
        return spec, model_module(spec, kin, wheels, vers, rider="seated")
    if kind == "steering":
        return steering_module(steering.spec(arg), vers)
    if kind == "verify":
        records = verify.verify_all()
        js = json.dumps([r.as_json() for r in records], indent=2, sort_keys=True) + "\n"
        return records, js
    if kind == "figures":
        return _figures_section()
    if kind == "steering-verification":
        return steering.verification_section()
    if kind == "linearization":
        return linearization_markdown()
    if kind == "monoshock":
        return monoshock_module(vers)
    if kind == "drive":
        return drive_module(vers)
    if kind == "readings":
        return readings_module(vers)
    raise ValueError(f"unknown derivation task {kind!r}")


def _run_group(group: list[tuple[str, object]]) -> dict:
    return {t: _run(t) for t in group}


def _run_all() -> dict:
    """Every piece's result; the worker lists run in parallel processes when there are cores."""
    jobs = _jobs()
    if jobs == 1:
        return _run_group([t for g in _affinities() for t in g])
    lists = _tasks(jobs)
    ctx = multiprocessing.get_context("fork")
    with concurrent.futures.ProcessPoolExecutor(max_workers=len(lists), mp_context=ctx) as pool:
        futures = [pool.submit(_run_group, g) for g in lists]
        return {t: r for f in futures for t, r in f.result().items()}


def derive(outdir: Path) -> Derived:
    """Derive every model and write the generated tree into ``outdir`` (no cache).

    The pieces (each model, each steering layout, the verification and its sections, the drive
    ratios, the readings) are independent; they run in :func:`_jobs` worker processes, dealt by
    :func:`_tasks`, or in this process when it is 1. The parent writes every file in a fixed order from their results,
    so the bytes do not depend on the pool.
    """
    outdir.mkdir(parents=True, exist_ok=True)
    done = _run_all()
    written: list[Path] = []

    def write(name: str, text: str) -> None:
        path = outdir / name
        path.write_text(text)
        written.append(path)

    entries = []
    specs = []
    for key in sorted(REGISTRY):
        spec, text = done[("model", key)]
        specs.append((key, spec))
        mod = module_name(*key)
        write(f"{mod}.py", text)
        entries.append((key, mod))
    seated = []
    for key in sorted(SEATED):
        spec, text = done[("seated", key)]
        specs.append(((*key, "seated"), spec))
        mod = module_name(*key, rider="seated")
        write(f"{mod}.py", text)
        seated.append((key, mod))
    for layout in sorted(steering.LAYOUTS):
        write(f"steering__{layout.replace('-', '_')}.py", done[("steering", layout)])
    write("__init__.py", catalogue_module(entries, seated))
    write("parameters.py", parameters_module())
    write("drive.py", done[("drive", None)])
    write("monoshock.py", done[("monoshock", None)])
    write("thesis_readings.py", done[("readings", None)])
    records, js = done[("verify", None)]
    md = verification_markdown(
        records, done[("figures", None)], done[("steering-verification", None)]
    )
    write("VERIFICATION.md", md)
    write("verification.json", js)
    write("MODELS.md", models_markdown(specs, done[("linearization", None)]))
    return Derived(written=written, specs=dict(specs), records=records)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    outdir = Path(argv[0]) if argv else Path("generated")
    files = generate(outdir)
    print(f"wrote {len(files)} files to {outdir}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
