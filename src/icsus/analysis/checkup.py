"""Own-bike workflow: annotated parameter-file templates, a parameter check, the balance solver."""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..engine.model import catalogue
from ..engine.model import model as load_model
from ..errors import EquilibriumError, IcsusError, ParameterError
from ..params import PARAMETER_SPECS, SPROCKET_NAMES, ParameterSet, geometry_condition

__all__ = [
    "LAYOUTS",
    "symbol_table",
    "template",
    "NEW_SET_CHAIN",
    "new_set",
    "drive_switch",
    "source_tables",
    "formula_checks",
    "default_notes",
    "LayoutCheck",
    "Checkup",
    "checkup",
    "anti_squat",
    "anti_dive",
    "centre_of_mass_height",
    "solve_balance",
]

#: The corrected layouts a parameter file is checked against (linear kinematics, rigid wheels).
LAYOUTS = ("interconnected", "conventional", "hybrid")
_BALANCE = ("d1", "d2", "L1", "L2", "r1", "r2")


def symbol_table() -> dict[str, dict[str, str]]:
    """Every parameter's meaning, SI unit and thesis equation, from the generated models' symbol
    tables (the derivation's one table), completed by :data:`icsus.params.PARAMETER_SPECS`.

    Returns
    -------
    dict
        Name -> ``{"description", "unit", "equation"}``, in the parameter-spec order.
    """
    seen: dict[str, dict[str, str]] = {}
    # the thesis's own linear models first: their rows name the thesis equations
    order = sorted(catalogue(), key=lambda k: (k[1] != "linear", k[2] != "rigid", k))
    for name, kin, wheels in order:
        for sym, row in load_model(name, kin, wheels).symbols.items():
            seen.setdefault(sym, row)
    out = {}
    for name, spec in PARAMETER_SPECS.items():
        row = seen.get(name, {})
        out[name] = {
            "description": row.get("description", spec.description),
            "unit": row.get("unit", spec.unit),
            "equation": row.get("equation", "icsus"),
        }
    return out


def _equation(eq: str) -> str:
    return "introduced by icsus (not in the thesis)" if eq == "icsus" else f"thesis eq ({eq})"


def template(
    ps: ParameterSet, origin: str, command: str, tables: Mapping[str, Any] | None = None
) -> str:
    """An annotated TOML parameter file holding the values of ``ps``.

    Every symbol of :func:`symbol_table` appears with its meaning, unit and equation: given
    values as ``name = value`` (SI), derived defaults and absent names as comments. A value
    derived by a formula (``ps.formulas``) is written as its formula in the ``[derived]``
    table, so that it follows the values it reads when they are edited; its current number is
    a comment. ``tables`` are further tables of the source file written back as they were
    (:func:`source_tables`: the ``[steering]`` linkage with its sources).

    Parameters
    ----------
    ps : ParameterSet
        The values to write (with their sources).
    origin : str
        What they came from, e.g. ``"built-in set sport"``.
    command : str
        The command line that wrote the file (recorded in its first line).

    Returns
    -------
    str
        TOML text that :func:`icsus.load_params` reads back to the same values.
    """
    lines = [
        f"# icsus parameter file, written by `{command}` from {origin}.",
        '# A bare number is SI (angles in radians); a string carries its unit: k = "65 N/mm",',
        '# alpha1 = "8 deg". Each value\'s provenance goes in [sources] at the end. Check the',
        "# file with `icsus params check FILE`.",
        "",
        "# rear drive: chain (needs the sprocket geometry xs2, zs2, rs1, rs2 below) or shaft (the",
        "# thesis's assumption: the wheel torque reacted by the swingarm; no sprocket keys)",
        f"drive = {_toml_string(ps.drive)}",
        "",
    ]
    sources = {}
    shaft = ps.drive == "shaft"
    formulas = {
        n: f for n, f in getattr(ps, "formulas", {}).items() if not shaft or n not in SPROCKET_NAMES
    }
    for name, row in symbol_table().items():
        spec = PARAMETER_SPECS[name]
        lines.append(
            f"# {name}: {row['description']} [{row['unit']}], {_equation(row['equation'])}"
        )
        src = ps.sources.get(name, "")
        if shaft and name in SPROCKET_NAMES:
            lines.append(f'# {name} =    # shaft drive: give all four with drive = "chain"')
        elif name in formulas:
            lines.append(f"# {name} = {ps[name]!r}    # derived: see [derived] below")
            sources[name] = src
        elif name in ps and not src.startswith("default:"):
            lines.append(f"{name} = {ps[name]!r}")
            sources[name] = src
        elif name in ps:
            lines.append(f"# {name} = {ps[name]!r}    # {src}; uncomment to set")
        else:
            lines.append(f"# {name} =    # not set ({spec.kind}; needed by some models only)")
    if formulas:
        lines += [
            "",
            "# Derived values: each is computed from the values it names whenever the file is read",
            "# (numbers, parameter names, pi, + - * / **, sin cos tan asin acos atan atan2 sqrt).",
            "# Replace a formula by a number above to fix the value instead; `icsus params check`",
            "# flags a number that disagrees with the formula of the same name.",
            "[derived]",
        ]
        lines += [f"{n} = {_toml_string(f.text)}" for n, f in formulas.items()]
    lines += ["", "[sources]"]
    lines += [f"{n} = {_toml_string(s)}" for n, s in sources.items()]
    for table, body in (tables or {}).items():
        lines += ["", *_toml_table(table, body)]
    return "\n".join(lines) + "\n"


def _toml_value(v: Any) -> str:
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    raise ParameterError(f"cannot write {v!r} to a parameter file")


def _toml_table(name: str, body: Mapping[str, Any]) -> list[str]:
    """``[name]`` with its plain keys, then its sub-tables as ``[name.sub]``."""
    lines = [f"[{name}]"]
    subs = {k: v for k, v in body.items() if isinstance(v, Mapping)}
    lines += [f"{k} = {_toml_value(v)}" for k, v in body.items() if k not in subs]
    for k, v in subs.items():
        lines += ["", *_toml_table(f"{name}.{k}", v)]
    return lines


def source_tables(spec: str) -> dict[str, Any]:
    """The tables of the parameter file (or built-in set) ``spec`` that a parameter set does not
    hold, for :func:`template` to copy: ``{"steering": {...}}`` when it has a linkage."""
    from ..params import parameter_file, parse_document

    label, data = parameter_file(spec)
    doc = parse_document(data.decode("utf-8", errors="replace"), label)
    return {k: doc[k] for k in ("steering",) if isinstance(doc.get(k), Mapping)}


def drive_switch(ps: ParameterSet, drive: str | None) -> tuple[ParameterSet, str]:
    """``ps`` with the rear drive ``drive`` (None keeps its own), and a sentence saying what was
    switched: a shaft set made a chain one gets the estimated sprockets of :data:`NEW_SET_CHAIN`,
    a chain set made a shaft one the shaft values (:data:`icsus.params.SHAFT_VALUES`)."""
    from ..params import SHAFT_SOURCE, SHAFT_VALUES

    if drive is None or drive == ps.drive:
        return ps, f"drive {ps.drive}, as the source" + (" (--drive)" if drive else "")
    keep = {n: v for n, v in ps.items() if n not in SPROCKET_NAMES}
    srcs = {n: ps.sources[n] for n in keep}
    formulas = {n: f for n, f in ps.formulas.items() if n not in SPROCKET_NAMES}
    if drive == "chain":
        keep |= {n: v for n, (v, _) in NEW_SET_CHAIN.items()}
        srcs |= {n: src for n, (_, src) in NEW_SET_CHAIN.items()}
        note = (
            f"drive switched by --drive from {ps.drive} to chain: the sprocket geometry "
            + ", ".join(f"{n} = {v:.4g} m" for n, (v, _) in NEW_SET_CHAIN.items())
            + " is an estimate; give your bike's"
        )
    else:
        keep |= SHAFT_VALUES
        srcs |= dict.fromkeys(SHAFT_VALUES, SHAFT_SOURCE)
        note = (
            f"drive switched by --drive from {ps.drive} to shaft: the sprocket geometry is dropped"
        )
    return ParameterSet(keep, srcs, formulas=formulas), note


def default_notes(ps: ParameterSet) -> list[str]:
    """Warnings about derived defaults that are probably not what a corrected model needs: the
    default ``h_i = l_i sin(alpha_i)`` is the pivot height above the axle (the thesis's eqs 1, 5),
    while the corrected models read ``h_i`` as the pivot height above the ground."""
    out = []
    for i in ("1", "2"):
        h = f"h{i}"
        if h in ps and h not in ps.formulas and ps.sources.get(h, "").startswith("default:"):
            rho = f"rho{i}"
            fix = f'h{i} = "{rho} + l{i}*sin(alpha{i})"'
            extra = f" = {ps[rho] + ps[h]:.4g} m" if rho in ps else ""
            out.append(
                f"{h} = l{i}*sin(alpha{i}) = {ps[h]:.4g} m is a default: the pivot height above "
                f"the axle (thesis), but the corrected models read {h} as the pivot height above "
                f"the ground{extra}; write {fix} in [derived] for that"
            )
    return out


def formula_checks(ps: ParameterSet, rtol: float = 1e-9) -> list[str]:
    """One sentence per number a file gave for a derived value that disagrees with its formula
    (``ps.disagreements``), naming both; empty when every number agrees."""
    out = []
    for name, number in getattr(ps, "disagreements", []):
        value = ps[name]
        if math.isclose(number, value, rel_tol=rtol, abs_tol=1e-12):
            continue
        out.append(
            f"{name} = {number:.6g} disagrees with its formula [derived] {name} = "
            f"{ps.formulas[name].text!r} = {value:.6g}; the formula's value is used "
            f"(remove the number, or the formula to fix {name})"
        )
    return out


#: The chain geometry ``icsus params new --drive chain`` gives a new set started from a
#: shaft-drive set: estimates for a sport bike, to be replaced by the bike's own.
#: The radii are pitch radii p/(2 sin(pi/N)) of a 520 chain (pitch 5/8 in = 15.875 mm).
NEW_SET_CHAIN: dict[str, tuple[float, str]] = {
    "xs2": (0.07, "estimate for a sport bike: countershaft 70 mm ahead of the swingarm pivot"),
    "zs2": (0.015, "estimate for a sport bike: countershaft 15 mm above the swingarm pivot"),
    "rs1": (
        0.015875 / (2 * math.sin(math.pi / 17)),
        "estimate: 17-tooth engine sprocket, 520 chain, pitch radius p/(2 sin(pi/N))",
    ),
    "rs2": (
        0.015875 / (2 * math.sin(math.pi / 42)),
        "estimate: 42-tooth rear sprocket, 520 chain, pitch radius p/(2 sin(pi/N))",
    ),
}


def new_set(ps: ParameterSet, drive: str | None) -> ParameterSet:
    """The set ``icsus params new`` writes: ``ps`` with its own drive, or the drive ``drive``
    (``--drive``) by :func:`drive_switch`."""
    return drive_switch(ps, drive)[0]


def _toml_string(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


@functools.cache
def _drive_function(name: str):
    from icsus_generated import drive

    return getattr(drive, name)(), drive.PARAMETER_NAMES[name]


def _percent(name: str, ps: Mapping[str, float]) -> float:
    fn, names = _drive_function(name)
    missing = [n for n in names if n not in ps]
    if missing:
        raise ParameterError(f"{name.replace('_', '-')} needs {', '.join(missing)}")
    return 100.0 * float(fn([ps[n] for n in names]))


def centre_of_mass_height(ps: Mapping[str, float]) -> float:
    """The whole machine's centre-of-mass height above the ground [m]: the sprung mass ``m`` at
    ``H``, the unsprung masses ``m1``, ``m2`` at their axles ``rho1``, ``rho2`` (the height the
    anti-squat and anti-dive ratios and the tyred models' steady load transfer use)."""
    names = ("m", "H", "m1", "rho1", "m2", "rho2")
    missing = [n for n in names if n not in ps]
    if missing:
        raise ParameterError(f"the centre of mass needs {', '.join(missing)}")
    m, m1, m2 = ps["m"], ps["m1"], ps["m2"]
    return float((m * ps["H"] + m1 * ps["rho1"] + m2 * ps["rho2"]) / (m + m1 + m2))


def anti_squat(ps: Mapping[str, float]) -> float:
    """Anti-squat of the rear swingarm in percent, from the generated ``drive.anti_squat``.

    The share of the steady load transfer ``Ft2 Hg/(L1+L2)`` of the whole machine (``Hg`` its
    centre-of-mass height, ``(m H + m1 rho1 + m2 rho2)/(m + m1 + m2)``, as in the textbooks and the
    tyred models' steady response) that the drive forces' moment about the pivot carries at fixed
    spring force (derivation/chain_drive.py): the traction at the rear contact and the chain pull
    along the upper run. At 100 % the rear suspension neither squats nor extends at steady
    traction. It equals the squat ratio tan(tau)/tan(sigma) of the squat-line construction
    (``icsus_generated.drive.CITATION``), tests/test_chain_drive.py; with the shaft drive (the
    chain's zero case) the squat line is the swingarm line, ``100 (h2/r2)/(Hg/(L1+L2))``. The
    one definition: ``params check``, the report and ``icsus compare`` use it.
    """
    return _percent("anti_squat", ps)


def anti_dive(ps: Mapping[str, float]) -> float:
    """Anti-dive of the front swingarm under the front brake in percent, from the generated
    ``drive.anti_dive`` (the brake force at the front contact, reacted by the arm): the share of
    the whole machine's load transfer ``Fb1 Hg/(L1+L2)`` it carries, ``100 (h1/r1)/(Hg/(L1+L2))``."""
    return _percent("anti_dive", ps)


@dataclass(frozen=True)
class LayoutCheck:
    """What one layout does with the parameter set (linear kinematics, rigid wheels).

    Attributes
    ----------
    layout : str
    wheel_rates : dict
        ``front``/``rear``: vertical stiffness at that contact with the other contact held [N/m];
        ``coupling``: the off-diagonal term [N/m] (the interconnection's, zero when independent).
    heave_hz, pitch_hz : float or None
        Undamped natural frequencies of the heave-dominated and pitch-dominated modes [Hz]
        (0 for a rigid-body mode).
    problem : str or None
        Why the frequencies are missing (no static equilibrium).
    """

    layout: str
    wheel_rates: dict[str, float]
    heave_hz: float | None
    pitch_hz: float | None
    problem: str | None = None


@dataclass(frozen=True)
class Checkup:
    """The checked parameter set and its derived quantities (see :func:`checkup`)."""

    anti_squat_pct: float
    anti_dive_pct: float
    balance_front: float
    balance_rear: float
    balance_residual: float
    residual_moment_Nm: float | None
    layouts: list[LayoutCheck] = field(default_factory=list)

    @property
    def balanced(self) -> bool:
        """True when d1 L1/r1 = d2 L2/r2 to 1e-9 relative."""
        return abs(self.balance_residual) <= 1e-9 * max(self.balance_front, self.balance_rear)


def _contact_stiffness(m, ps: Mapping[str, float]) -> np.ndarray:
    """Stiffness matrix in the contact heights (dh1, dh2), from the linearized model."""
    from .linear import linearize

    ss = linearize(m, ps)
    ix = [ss.state_names.index(n) for n in ("y", "theta")]
    iv = [ss.state_names.index(n) for n in ("ydot", "thetadot")]
    K = -np.diag([ps["m"], ps["I"]]) @ ss.A[np.ix_(iv, ix)]
    L = ps["L1"] + ps["L2"]
    # y = (L2 dh1 + L1 dh2)/L, theta (front down) = (dh2 - dh1)/L
    T = np.array([[ps["L2"] / L, ps["L1"] / L], [-1.0 / L, 1.0 / L]])
    return T.T @ K @ T


def _layout(name: str, ps: ParameterSet) -> LayoutCheck | None:
    from .modes import modes

    m = load_model(name)
    if not all(n in ps for n in m.parameter_names):
        return None
    try:
        Kc = _contact_stiffness(m, ps)
        res = modes(m, ps)
    except EquilibriumError as exc:
        return LayoutCheck(name, {}, None, None, str(exc))
    coupling = float(Kc[0, 1])
    if abs(coupling) <= 1e-9 * np.abs(Kc).max():  # independent springs: zero up to rounding
        coupling = 0.0
    rates = {"front": float(Kc[0, 0]), "rear": float(Kc[1, 1]), "coupling": coupling}
    heave = pitch = None
    for md in res.modes:
        s = md.shape_scaled
        if abs(s.get("y", 0.0)) >= abs(s.get("theta", 0.0)):
            heave = md.undamped_frequency_hz if heave is None else heave
        else:
            pitch = md.undamped_frequency_hz if pitch is None else pitch
    return LayoutCheck(name, rates, heave, pitch)


def checkup(ps: ParameterSet) -> Checkup:
    """Validate-and-report: the derived quantities of a parameter set.

    Parameters
    ----------
    ps : ParameterSet
        Already validated by :func:`icsus.load_params`.

    Returns
    -------
    Checkup
        Anti-squat and anti-dive [%], both sides of the interconnected equilibrium condition
        d1 L1/r1 = d2 L2/r2 with its residual and the residual pitching moment [N*m] of the
        interconnected layout, and per layout the wheel rates and heave/pitch frequencies.

    Raises
    ------
    ParameterError
        When the set lacks the geometry every layout needs.
    """
    need = ("m", "I", "H", *_BALANCE, "h1", "h2")
    missing = [n for n in need if n not in ps]
    if missing:
        raise ParameterError(f"parameter set lacks {', '.join(missing)}")
    moment = None
    inter = load_model("interconnected")
    if all(n in ps for n in inter.parameter_names):
        st = dict(
            zip(
                inter.statics_names,
                np.array(inter.statics(ps.vector(inter.parameter_names))).ravel(),
                strict=True,
            )
        )
        moment = float(st["residual_moment"]) if "residual_moment" in st else None
    layouts = [c for c in (_layout(n, ps) for n in LAYOUTS) if c is not None]
    return Checkup(
        anti_squat_pct=anti_squat(ps),
        anti_dive_pct=anti_dive(ps),
        balance_front=ps["d1"] * ps["L1"] / ps["r1"],
        balance_rear=ps["d2"] * ps["L2"] / ps["r2"],
        balance_residual=geometry_condition(ps),
        residual_moment_Nm=moment,
        layouts=layouts,
    )


def solve_balance(ps: ParameterSet, name: str) -> ParameterSet:
    """Adjust one parameter so that d1 L1/r1 = d2 L2/r2 holds.

    Parameters
    ----------
    ps : ParameterSet
    name : str
        The parameter to change, e.g. ``"d2"``. Names that the condition depends on through
        derived defaults (``l2`` or ``alpha2`` when ``r2`` is the default ``l2 cos alpha2``) work.

    Returns
    -------
    ParameterSet
        A copy with ``name`` changed (source ``"icsus params check --solve-balance"``).

    Raises
    ------
    ParameterError
        Unknown name, a name the condition does not depend on, or no physical solution.
    """
    from scipy.optimize import brentq

    if name not in PARAMETER_SPECS:
        raise ParameterError(f"--solve-balance {name}: unknown parameter")
    if name not in ps:
        raise ParameterError(f"--solve-balance {name}: the parameter set has no {name}")
    x0 = ps[name]

    def residual(x: float) -> float:
        try:
            return geometry_condition(ps.with_values(**{name: x}))
        except IcsusError:
            return math.nan

    f0 = residual(x0)
    h = 1e-6 * max(abs(x0), 1e-3)
    slope = (residual(x0 + h) - residual(x0 - h)) / (2 * h)
    if not math.isfinite(slope) or abs(slope) * max(abs(x0), 1e-3) < 1e-12 * (1 + abs(f0)):
        raise ParameterError(
            f"--solve-balance {name}: d1*L1/r1 - d2*L2/r2 does not depend on {name}; "
            f"choose one of {', '.join(_BALANCE)} (or what r1, r2 derive from)"
        )
    # bracket the root by stepping from x0 towards it (Newton direction), growing the step
    step = -f0 / slope
    a, fa = x0, f0
    for _ in range(60):
        b = a + step
        fb = residual(b)
        if not math.isfinite(fb):
            step /= 2
            continue
        if fa == 0 or fa * fb <= 0:
            break
        a, fa, step = b, fb, step * 2
    else:
        raise ParameterError(f"--solve-balance {name}: no physical value of {name} balances it")
    root = a if fa == 0 else brentq(residual, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    out = ps.with_values(**{name: root})
    note = "icsus params check --solve-balance: d1*L1/r1 = d2*L2/r2"
    return ParameterSet(dict(out), {**out.sources, name: note}, formulas=out.formulas)
