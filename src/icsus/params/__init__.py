"""Parameter specs, validated parameter sets, TOML/`--set` loading with units, built-in sets."""

from __future__ import annotations

import difflib
import json
import math
import os
import sys
import tomllib
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..limits import read_text_file
from ..quantity import as_number as _number
from ..quantity import to_unit
from .formula import Formula, parse_formula

__all__ = [
    "ParamSpec",
    "parse_document",
    "PARAMETER_SPECS",
    "CHECKS",
    "ParameterSet",
    "load_params",
    "builtin_names",
    "builtin",
    "geometry_condition",
    "FILE_SUFFIXES",
    "is_file_spec",
    "parameter_file",
    "quantity_to_si",
    "check_values",
    "variants",
    "rederive",
    "derived_defaults",
    "derived_names",
    "depends_on",
    "DRIVES",
    "SPROCKET_NAMES",
    "SHAFT_VALUES",
    "drive_of",
    "check_sprockets",
    "DerivedNames",
    "derivation_order",
    "value_kinds",
    "check_drive_use",
    "check_model_use",
    "is_shaft_set",
    "END_STOPS",
    "STOPS",
    "STROKE_NAMES",
    "NO_STOP_SOURCE",
    "has_stop",
    "travel_limits",
    "check_stops",
    "check_given",
    "linear_idealization",
    "bounded_neutral",
    "RIDER_NAMES",
    "check_rider",
]

#: Suffixes of parameter files: TOML, or JSON with the same keys (``"sources"`` an object).
FILE_SUFFIXES = (".toml", ".json")


@dataclass(frozen=True)
class ParamSpec:
    """One documented parameter or input.

    Attributes
    ----------
    name : str
        Name as used in parameter files, ``--set`` and the generated models.
    unit : str
        SI unit as a pint-readable string (``"N/m"``, ``"kg*m**2"``, ``"rad"``).
    description : str
        Meaning, with the sign convention where one applies.
    check : str
        Physical-validity category, a key of :data:`CHECKS`.
    kind : str
        ``"parameter"`` or ``"input"`` (forces applied by a manoeuvre).
    """

    name: str
    unit: str
    description: str
    check: str
    kind: str = "parameter"


# category -> (predicate on a finite float, what a valid value is)
CHECKS: dict[str, tuple[Any, str]] = {
    "positive": (lambda v: v > 0.0, "must be > 0"),
    "nonnegative": (lambda v: v >= 0.0, "must be >= 0"),
    "angle": (lambda v: abs(v) < math.pi / 2, "must satisfy |value| < 90 deg"),
    "finite": (lambda v: True, "may be any finite value"),
    # 0 is the no-stop default (NO_STOP_SOURCE); a given coefficient must be > 0 (check_given)
    "stop": (lambda v: v >= 0.0, "must be > 0 (leave the key out for no stop)"),
    # the telescopic fork's axis from the vertical (derivation/fork.py): top tilted back
    "rake": (lambda v: 0.0 <= v < math.pi / 2, "must satisfy 0 <= value < 90 deg"),
    "exponent": (
        lambda v: v >= 2.0,
        "must be >= 2 (the stop law must be C1 for the integrators and AD)",
    ),
}

# name, check[, kind]. Order: the thesis's names (the order of the generated models), then
# icsus's own. The description and SI unit of each come from the symbol table of the
# derivation (derivation/symbols.py, written to the generated package as PARAMETERS), so the
# two cannot drift. To add a parameter, add it there and a row here.
# fmt: off
_ROWS: tuple[tuple[str, ...], ...] = (
    ("m", "positive"),
    ("I", "positive"),
    ("g", "positive"),
    ("L1", "positive"),
    ("L2", "positive"),
    ("H", "positive"),
    ("l1", "positive"),
    ("l2", "positive"),
    ("alpha1", "angle"),
    ("alpha2", "angle"),
    ("d1", "positive"),
    ("d2", "positive"),
    ("r1", "positive"),
    ("r2", "positive"),
    ("h2", "finite"),
    ("k", "nonnegative"),
    ("c", "nonnegative"),
    ("h1", "finite"),
    ("k1", "nonnegative"),
    ("c1", "nonnegative"),
    ("k2", "nonnegative"),
    ("c2", "nonnegative"),
    ("m1", "positive"),
    ("m2", "positive"),
    ("kt1", "nonnegative"),
    ("kt2", "nonnegative"),
    ("ct1", "nonnegative"),
    ("ct2", "nonnegative"),
    ("rho1", "positive"),
    ("rho2", "positive"),
    ("xp1", "finite"),
    ("zp1", "finite"),
    ("xp2", "finite"),
    ("zp2", "finite"),
    ("x_seat", "finite"),
    ("z_seat", "finite"),
    ("xs2", "finite"),
    ("zs2", "finite"),
    ("rs1", "nonnegative"),
    ("rs2", "positive"),
    ("bump1", "nonnegative"),
    ("droop1", "nonnegative"),
    ("bump2", "nonnegative"),
    ("droop2", "nonnegative"),
    ("patch1", "nonnegative"),
    ("patch2", "nonnegative"),
    ("kbump1", "stop"),
    ("kbump2", "stop"),
    ("ktop1", "stop"),
    ("ktop2", "stop"),
    ("n_stop", "exponent"),
    ("c_rebound", "nonnegative"),
    ("c1_rebound", "nonnegative"),
    ("c2_rebound", "nonnegative"),
    ("v_knee", "positive"),
    ("v_knee1", "positive"),
    ("v_knee2", "positive"),
    ("blowoff", "nonnegative"),
    ("blowoff1", "nonnegative"),
    ("blowoff2", "nonnegative"),
    ("prog", "nonnegative"),
    ("prog1", "nonnegative"),
    ("prog2", "nonnegative"),
    ("rake", "rake"),
    ("fork_offset", "finite"),
    ("k_fork", "nonnegative"),
    ("c_fork", "nonnegative"),
    ("m_r", "positive"),
    ("f_r", "positive"),
    ("zeta_r", "nonnegative"),
    # the rear monoshock linkage (derivation/elements_monoshock.py; icsus.engine.monoshock checks it)
    ("ms_k", "nonnegative"),
    ("ms_c", "nonnegative"),
    ("ms_xa", "finite"),
    ("ms_za", "finite"),
    ("ms_xq", "finite"),
    ("ms_zq", "finite"),
    ("ms_xb", "finite"),
    ("ms_zb", "finite"),
    ("ms_xc", "finite"),
    ("ms_zc", "finite"),
    ("ms_xd", "finite"),
    ("ms_zd", "finite"),
    ("ms_lmin", "positive"),
    ("ms_lmax", "positive"),
    ("Ft2", "finite", "input"),
    ("Fb1", "finite", "input"),
    ("Fb2", "finite", "input"),
)
# fmt: on


def _specs() -> dict[str, ParamSpec]:
    from icsus_generated.parameters import PARAMETERS

    out = {}
    for name, check, *kind in _ROWS:
        meta = PARAMETERS[name]
        unit = meta["unit"].replace("^", "**")  # pint syntax
        out[name] = ParamSpec(name, unit, meta["description"], check, *kind)
    return out


PARAMETER_SPECS: dict[str, ParamSpec] = _specs()

# Derived defaults applied when a name is absent: name -> (names it needs, function, source).
# A function takes the values and a math namespace ``xp`` with ``cos`` and ``sin`` (numpy for
# numbers and arrays, one value per variant of a sweep; casadi for symbols in an optimization),
# so a file, ``--set``, :meth:`ParameterSet.with_values`, the batch routes (:func:`variants`)
# and the optimizer (:func:`rederive`) derive them the same way. Later rows may use earlier
# ones (the pivots use r_i): the pivots put the arm of length l_i at angle alpha_i from the
# axle, rho_i above the ground, so the exact model's alpha_i = asin((H + zp_i - rho_i)/l_i) is
# the linear model's alpha_i.
# fmt: off
_DEFAULTS: dict[str, tuple[tuple[str, ...], Any, str]] = {
    "g": ((), lambda p, xp: 9.81, "default: standard gravity 9.81 m/s**2"),
    "r1": (("l1", "alpha1"), lambda p, xp: p["l1"] * xp.cos(p["alpha1"]), "default: geometric value l1*cos(alpha1)"),
    "r2": (("l2", "alpha2"), lambda p, xp: p["l2"] * xp.cos(p["alpha2"]), "default: geometric value l2*cos(alpha2)"),
    "h1": (("l1", "alpha1"), lambda p, xp: p["l1"] * xp.sin(p["alpha1"]), "default: geometric value l1*sin(alpha1)"),
    "h2": (("l2", "alpha2"), lambda p, xp: p["l2"] * xp.sin(p["alpha2"]), "default: geometric value l2*sin(alpha2)"),
    "xp1": (("L1", "r1"), lambda p, xp: p["L1"] - p["r1"], "default: exact-model pivot mapping L1 - r1"),
    "xp2": (("L2", "r2"), lambda p, xp: p["r2"] - p["L2"], "default: exact-model pivot mapping r2 - L2"),
    "zp1": (("H", "rho1", "l1", "alpha1"), lambda p, xp: p["rho1"] + p["l1"] * xp.sin(p["alpha1"]) - p["H"], "default: exact-model pivot mapping -H + rho1 + l1*sin(alpha1)"),
    "zp2": (("H", "rho2", "l2", "alpha2"), lambda p, xp: p["rho2"] + p["l2"] * xp.sin(p["alpha2"]) - p["H"], "default: exact-model pivot mapping -H + rho2 + l2*sin(alpha2)"),
    # bounded suspension (derivation/stops.py; the dampers and springs of derivation/elements):
    # an absent rebound coefficient is the compression one (symmetric damping), an absent knee
    # is no knee, an absent progression a linear rate; the stops' no-stop defaults are below
    "n_stop": ((), lambda p, xp: 5.0, "default: fifth-power end stops (Sharp, Evangelou & Limebeer 2004)"),
    "c_rebound": (("c",), lambda p, xp: p["c"], "default: symmetric damping, c_rebound = c"),
    "c1_rebound": (("c1",), lambda p, xp: p["c1"], "default: symmetric damping, c1_rebound = c1"),
    "c2_rebound": (("c2",), lambda p, xp: p["c2"], "default: symmetric damping, c2_rebound = c2"),
    "blowoff": ((), lambda p, xp: 1.0, "default: no blow-off knee (one slope at every speed)"),
    "blowoff1": ((), lambda p, xp: 1.0, "default: no blow-off knee (one slope at every speed)"),
    "blowoff2": ((), lambda p, xp: 1.0, "default: no blow-off knee (one slope at every speed)"),
    "v_knee": ((), lambda p, xp: 1.0, "default: no blow-off knee; with blowoff = 1 the knee speed enters nothing"),
    "v_knee1": ((), lambda p, xp: 1.0, "default: no blow-off knee; with blowoff1 = 1 the knee speed enters nothing"),
    "v_knee2": ((), lambda p, xp: 1.0, "default: no blow-off knee; with blowoff2 = 1 the knee speed enters nothing"),
    "prog": ((), lambda p, xp: 0.0, "default: linear spring rate"),
    "prog1": ((), lambda p, xp: 0.0, "default: linear spring rate"),
    "prog2": ((), lambda p, xp: 0.0, "default: linear spring rate"),
}
# fmt: on

#: The end stops, the one definition of their names: run-figure key (``stop_contact_s`` of
#: ``simulate --json``) -> (wheel, travel key, coefficient key, sign of the wheel travel towards
#: the stop, which stop). The travel keys are the stroke keys (:data:`STROKE_NAMES`).
END_STOPS: dict[str, tuple[str, str, str, int, str]] = {
    "front_bump": ("1", "bump1", "kbump1", 1, "front bump stop"),
    "front_droop": ("1", "droop1", "ktop1", -1, "front top-out stop"),
    "rear_bump": ("2", "bump2", "kbump2", 1, "rear bump stop"),
    "rear_droop": ("2", "droop2", "ktop2", -1, "rear top-out stop"),
}
#: The end stops by coefficient: coefficient -> (its travel, which stop). A set without a stop's
#: coefficient has no such stop: the coefficient is 0 (source :data:`NO_STOP_SOURCE`, the only
#: way a zero passes the "stop" check) and its travel, when absent too, is 0 (it enters nothing).
STOPS: dict[str, tuple[str, str]] = {
    coeff: (travel, what) for _, travel, coeff, _, what in END_STOPS.values()
}
#: Stroke keys of a parameter set: travel available from static, wheel i, in compression
#: (``bump``) and extension (``droop``) [m]; the end stops' travels, and read by the validity
#: checks (icsus.engine.validity) of a model without stops.
STROKE_NAMES = tuple(sorted(travel for _, travel, _, _, _ in END_STOPS.values()))
NO_STOP_SOURCE = "default: no stop (the set gives no stop coefficient)"
NO_TRAVEL_SOURCE = "default: no travel limit given (enters nothing without a stop)"
#: The blow-off knees: ratio -> knee speed it needs.
_KNEES = {"blowoff": "v_knee", "blowoff1": "v_knee1", "blowoff2": "v_knee2"}

# [steering]: icsus.analysis.steering reads it; [derived]: formulas of derived values (icsus.params.formula)
_RESERVED_TABLES = ("sources", "steering", "derived")

#: The rear drive of a parameter set: the top-level key ``drive`` of a file, ``--drive``.
DRIVES = ("chain", "shaft")
#: The chain-drive geometry (derivation/chain_drive.py): engine sprocket centre from the rear
#: swingarm pivot, engine and rear sprocket pitch radii.
SPROCKET_NAMES = ("xs2", "zs2", "rs1", "rs2")
#: The shaft drive as the zero case of the chain: the engine sprocket a point (rs1 = 0) at the
#: swingarm pivot, so the upper run passes through the pivot at every arm angle and the chain
#: exerts no moment about it -- the arm's moment balance is the shaft drive's (the thesis's
#: assumption; tests/test_chain_drive.py proves it). rs2 then enters no result; it is set to
#: 0.1 m, a typical rear sprocket (42 teeth of a 520 chain: 0.106 m), so the fictitious run
#: exists for any swingarm longer than 0.1 m and carries a tension Tc = Ft2 rho2/rs2 of the
#: order of a real chain's.
SHAFT_VALUES: dict[str, float] = {"xs2": 0.0, "zs2": 0.0, "rs1": 0.0, "rs2": 0.1}
SHAFT_SOURCE = "shaft drive (the thesis's assumption): engine sprocket a point at the pivot"


def drive_of(values: Mapping[str, Any]) -> str:
    """``"shaft"`` when the engine sprocket is a point at the rear pivot (or not given), else ``"chain"``."""
    return "shaft" if all(float(values.get(n, 0.0)) == 0.0 for n in SPROCKET_NAMES[:3]) else "chain"


def check_sprockets(values: Mapping[str, Any], where: str = "") -> None:
    """Raise a ParameterError when the sprocket circles of ``values`` overlap.

    The upper run is the outer tangent of the engine sprocket (radius rs1, centre xs2, zs2 from
    the pivot) and the rear sprocket (rs2, on the axle, r2 behind and h2 - rho2 below the pivot);
    it exists only when |rs2 - rs1| is less than the distance between the centres. ``values``
    may hold arrays (one value per variant); a set without the chain geometry passes.
    """
    names = (*SPROCKET_NAMES, "r2", "h2", "rho2")
    if not all(n in values for n in names):
        return
    v = {n: np.atleast_1d(np.asarray(values[n], dtype=float)) for n in names}
    dist = np.hypot(v["xs2"] + v["r2"], v["zs2"] + v["h2"] - v["rho2"])
    # two real sprockets are disjoint circles: rs1 + rs2 below the distance of their centres
    # (intersecting circles, not only one inside the other, are no drive). The shaft drive's
    # point sprocket (rs1 = 0) at the pivot is the zero case and passes.
    reach, dist = np.broadcast_arrays(v["rs1"] + v["rs2"], dist)
    bad = np.flatnonzero(~(reach < dist))
    if bad.size:
        i = bad[0]
        prefix = f"{where}: " if where else ""
        raise ParameterError(
            f"{prefix}sprockets rs1, rs2 overlap: rs1 + rs2 = {reach[i]:g} m is not less than "
            f"the distance {dist[i]:g} m from the axle to the engine sprocket (xs2, zs2)"
        )


def is_shaft_set(params: Mapping[str, Any]) -> bool:
    """True when ``params`` has the shaft drive: its sprocket values are the shaft's zero case
    (:data:`SHAFT_VALUES`, put there by the set's drive), or a plain mapping without provenance
    whose engine sprocket is a point at the pivot (:func:`drive_of`)."""
    sources = getattr(params, "sources", None)
    if sources is not None and all(n in sources for n in SPROCKET_NAMES):
        return all(sources[n] == SHAFT_SOURCE for n in SPROCKET_NAMES)
    return drive_of(params) == "shaft"


def check_drive_use(drive: str, names: Iterable[str], where: str) -> None:
    """Refuse sprocket geometry given to a shaft-drive set (``--set``, ``--vary``,
    :meth:`ParameterSet.with_values`, an optimizer's design variable): the shaft drive takes
    no sprocket, so the value would silently turn the shaft into a chain of a point sprocket.

    Raises
    ------
    ParameterError
        ``"{where} xs2: the shaft drive does not use the sprocket geometry ..."``.
    """
    if drive != "shaft":
        return
    given = [n for n in names if n in SPROCKET_NAMES]
    if given:
        raise ParameterError(
            f"{where} {', '.join(given)}: the set has a shaft drive, which does not use the "
            "sprocket geometry xs2, zs2, rs1, rs2 (use a chain set or --drive chain)"
        )


#: Names every model takes in effect: the manoeuvre inputs and the wheelbase L1, L2 (a road
#: run's rear-wheel delay (L1 + L2)/v, also for the exact models, which have no L1, L2).
_ALWAYS_USED = ("L1", "L2")
#: The telescopic fork's keys (derivation/fork.py): a set without a fork has none of them.
FORK_NAMES = ("rake", "fork_offset", "k_fork", "c_fork")
#: Names the analyses read beside the model (the seat point of the comfort figures, the tyres'
#: contact patches of the road input, the strokes of the validity checks): a value for them
#: changes a result even though no generated model takes it.
#: The monoshock unit's length range (icsus.engine.monoshock): the wheel travel over which its linkage
#: must assemble.
MONOSHOCK_RANGE_NAMES = ("ms_lmin", "ms_lmax")
#: The monoshock linkage's keys (derivation/elements_monoshock.py): a set of a lever rear has none.
MONOSHOCK_NAMES = tuple(sorted(n for n in PARAMETER_SPECS if n.startswith("ms_")))
ANALYSIS_NAMES = ("x_seat", "z_seat", "patch1", "patch2", *STROKE_NAMES, *MONOSHOCK_RANGE_NAMES)


def check_model_use(
    title: str,
    parameter_names: Iterable[str],
    params: Mapping[str, Any],
    names: Iterable[str],
    where: str,
    *,
    inputs: bool = True,
) -> None:
    """Refuse a value for a parameter the model does not use (``--set``, ``--carpet``): it
    would change nothing, and a result that silently ignores an input is wrong by omission.

    A name is used when it is one of ``parameter_names`` (the model's), a manoeuvre input, the
    wheelbase, or a name a derived model parameter of ``params`` is computed from
    (:func:`depends_on`: ``alpha1`` of an exact model whose pivots are derived).

    Raises
    ------
    ParameterError
        ``"{where} k1: {title} does not use k1 (it would change nothing)"``.
    """
    parameter_names = list(parameter_names)
    used = set(parameter_names) | set(_ALWAYS_USED) | set(ANALYSIS_NAMES)
    if inputs:  # a manoeuvre's force magnitudes (not for an analysis without one, e.g. ride)
        used |= {n for n, sp in PARAMETER_SPECS.items() if sp.kind == "input"}
    for n in parameter_names:
        used |= depends_on(n, params)
    for n in names:
        _spec(n, where)
        if n not in used:
            raise ParameterError(f"{where} {n}: {title} does not use {n} (it would change nothing)")


def _check_drive(drive: Any, label: str) -> str:
    if drive not in DRIVES:
        raise ParameterError(f"{label}: drive = {drive!r}: must be one of {', '.join(DRIVES)}")
    return drive


def _resolve_drive(values: Mapping[str, Any], drive: str | None, label: str) -> str:
    """The drive of one document (file or built-in set) from its ``drive`` key and its keys.

    ``drive = "chain"`` needs every sprocket key, ``drive = "shaft"`` allows none; without the
    key, sprocket keys mean a chain and none mean a shaft.
    """
    given = [n for n in SPROCKET_NAMES if n in values]
    if drive is None:
        drive = "chain" if given else "shaft"
    if drive == "shaft" and given:
        raise ParameterError(
            f"{label}: drive = 'shaft' takes no sprocket geometry, but {', '.join(given)} "
            "given (remove them or write drive = 'chain')"
        )
    missing = [n for n in SPROCKET_NAMES if n not in values]
    if drive == "chain" and missing:
        raise ParameterError(f"{label}: drive = 'chain' needs {', '.join(missing)}")
    return drive


_DEFAULT_PREFIX = "default:"


def _unknown(name: str, where: str = "") -> ParameterError:
    """An unknown-name error with the closest known name suggested."""
    lower = {n.lower(): n for n in PARAMETER_SPECS}
    close = difflib.get_close_matches(name.lower(), list(lower), n=1, cutoff=0.6)
    hint = f"; did you mean {lower[close[0]]!r}?" if close else ""
    prefix = f"{where}: " if where else ""
    return ParameterError(f"{prefix}unknown parameter {name!r}{hint}")


def _spec(name: str, where: str = "") -> ParamSpec:
    try:
        return PARAMETER_SPECS[name]
    except KeyError:
        raise _unknown(name, where) from None


def _convert(name: str, value: Any, where: str = "") -> float:
    """A value from a file, ``--set`` or code as an SI float (not yet checked for validity).

    A bare number (or a string holding only a number) is SI with angles in radians; any other
    string is a quantity with its unit, parsed by pint and converted to the spec's SI unit.
    """
    spec = _spec(name, where)
    prefix = f"{where}: " if where else ""
    if isinstance(value, bool) or not isinstance(value, (int, float, str, np.integer, np.floating)):
        raise ParameterError(
            f"{prefix}{name}: expected a number or a quantity string such as '1.4 m', got {value!r}"
        )
    if not isinstance(value, str):
        return _number(value, f"{prefix}{name}")
    return quantity_to_si(name, value, spec.unit, where)


def quantity_to_si(name: str, text: str, unit: str, where: str = "") -> float:
    """A number string (SI, radians) or a quantity string such as ``'24 deg'`` in ``unit``.

    Parameters
    ----------
    name : str
        The key, for the message.
    text : str
        ``"0.3"`` (taken as SI) or a quantity ``"300 mm"`` in the grammar of
        :mod:`icsus.quantity` (the one quantity parser).
    unit : str
        Target SI unit, pint-readable (``"m"``, ``"rad"``).
    where : str
        Prefix of the message (a file name or table).

    Raises
    ------
    ParameterError
        Empty text, text outside the grammar, or a dimension other than ``unit``'s.
    """
    prefix = f"{where}: " if where else ""
    if not text.strip():
        raise ParameterError(f"{prefix}{name}: empty value")
    return to_unit(text, unit, f"{prefix}{name}")


def _validate(name: str, value: float, where: str = "") -> None:
    """Raise a ParameterError when ``value`` is not finite or not physical for ``name``."""
    check_values(name, np.array([value], dtype=float), where)


def check_values(name: str, values: Any, where: str = "") -> None:
    """Raise the ParameterError of the first value of ``values`` not valid for ``name``.

    The one validation of every way a value is given: a file, ``--set``,
    :meth:`ParameterSet.with_values`, ``--vary`` bounds and points, ``--range`` and optimizer
    bounds; ``where`` names the way (``"--set"``, ``"--vary"``, a file) and prefixes the message.

    Parameters
    ----------
    name : str
        Parameter name (unknown names are refused with a suggestion).
    values : float or array_like
        SI values.
    where : str
        Prefix of the message.

    Raises
    ------
    ParameterError
        ``"{where}: {name} = {value} {unit} is non-physical: it {rule}"`` or
        ``"... is not a finite number"``.
    """
    spec = _spec(name, where)
    prefix = f"{where}: " if where else ""
    arr = np.atleast_1d(np.asarray(values, dtype=float)).ravel()
    fin = np.isfinite(arr)
    if not fin.all():
        raise ParameterError(f"{prefix}{name} = {arr[~fin][0]} is not a finite number")
    # a subnormal value of any parameter (a mass, a stiffness, a length, an angle): its
    # reciprocal overflows and products with it lose every digit, so it is no usable value
    tiny = arr[(arr != 0.0) & (np.abs(arr) < sys.float_info.min)]
    if tiny.size:
        raise ParameterError(
            f"{prefix}{name} = {tiny[0]:g} is subnormal (below {sys.float_info.min:.3g}): "
            "not a usable physical value"
        )
    ok, rule = CHECKS[spec.check]
    bad = [v for v in arr.tolist() if not ok(v)]
    if bad:
        unit = "" if spec.unit == "1" else f" {spec.unit}"  # a dimensionless value: no unit
        raise ParameterError(f"{prefix}{name} = {bad[0]:g}{unit} is non-physical: it {rule}")


class ParameterSet(Mapping[str, float]):
    """A validated mapping of parameter names to SI floats, with provenance per value.

    Parameters
    ----------
    values : Mapping[str, float or str]
        Values by name; numbers are SI (angles in radians), strings carry units (``"12 deg"``).
    sources : Mapping[str, str], optional
        Provenance per name; a name without one gets ``"unspecified"``.
    formulas : Mapping[str, Formula or str], optional
        The derived values among ``values``: name -> the formula they were computed by (the
        ``[derived]`` table of a file, :mod:`icsus.params.formula`). :meth:`with_values`, the batch
        routes and the optimizer compute them again when what they read changes.
    disagreements : sequence of (str, float), optional
        Numbers a file gave for a derived value besides its formula (``params check`` flags
        those that differ from the formula's value, which is the one used).

    Raises
    ------
    ParameterError
        On an unknown name, a source for a name without a value, a malformed, non-finite or
        non-physical value.

    Notes
    -----
    Iteration follows the order of :data:`PARAMETER_SPECS`. Values whose source starts with
    ``"default:"`` were derived (e.g. ``r2 = l2*cos(alpha2)``) and are re-derived by
    :meth:`with_values` when the values they depend on change.
    """

    def __init__(
        self,
        values: Mapping[str, Any],
        sources: Mapping[str, str] | None = None,
        *,
        formulas: Mapping[str, Formula | str] | None = None,
        disagreements: Sequence[tuple[str, float]] = (),
    ) -> None:
        sources = dict(sources or {})
        converted: dict[str, float] = {}
        for name, value in values.items():
            converted[name] = _convert(name, value)
            _validate(name, converted[name])
            if sources.get(name) != NO_STOP_SOURCE:  # the no-stop default: the one zero allowed
                check_given(name, converted[name])
        for name in sources:
            if name not in converted:
                if name not in PARAMETER_SPECS:
                    raise _unknown(name, "sources")
                raise ParameterError(f"sources: {name!r} has a source but no value")
        check_sprockets(converted)
        check_stops(converted)
        check_rider(converted)
        order = [n for n in PARAMETER_SPECS if n in converted]
        self._values: dict[str, float] = {n: converted[n] for n in order}
        self.sources: dict[str, str] = {n: str(sources.get(n, "unspecified")) for n in order}
        parsed = {
            n: f if isinstance(f, Formula) else parse_formula(f, n, PARAMETER_SPECS, "derived")
            for n, f in (formulas or {}).items()
        }
        for n in parsed:
            if n not in self._values:
                raise ParameterError(f"derived: {n!r} has a formula but no value")
        #: name -> Formula of the values derived by a formula, in derivation order
        self.formulas: dict[str, Formula] = {n: parsed[n] for n in derivation_order(parsed)}
        #: (name, number) given for a derived value besides its formula
        self.disagreements: list[tuple[str, float]] = [(n, float(v)) for n, v in disagreements]

    def __getitem__(self, name: str) -> float:
        return self._values[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        body = ", ".join(f"{n}={v:.6g}" for n, v in self._values.items())
        return f"ParameterSet({body})"

    @property
    def drive(self) -> str:
        """``"chain"`` or ``"shaft"`` (:func:`drive_of`: the shaft is the chain's zero case)."""
        return drive_of(self._values)

    def vector(self, names: Iterable[str]) -> np.ndarray:
        """The values of ``names`` in that order.

        Parameters
        ----------
        names : iterable of str
            Parameter names, e.g. a generated model's parameter order.

        Returns
        -------
        numpy.ndarray
            1-D float array of SI values.

        Raises
        ------
        ParameterError
            Naming every name the set lacks (unknown names are suggested a known one).
        """
        names = list(names)
        for n in names:
            _spec(n)
        missing = [n for n in names if n not in self._values]
        if missing:
            raise ParameterError(f"parameter set lacks {', '.join(missing)}")
        return np.array([self._values[n] for n in names], dtype=float)

    def with_values(self, **values: Any) -> ParameterSet:
        """A validated copy with some values replaced or added.

        Parameters
        ----------
        **values : float or str
            New values by name: SI numbers (angles in radians) or unit strings (``"250 N/mm"``).

        Returns
        -------
        ParameterSet
            The copy; derived defaults (source ``"default: ..."``) not given here are re-derived.

        Raises
        ------
        ParameterError
            On an unknown name or an invalid value.
        """
        for n in values:
            _spec(n)
        formulas = {n: f for n, f in self.formulas.items() if n not in values}
        kept = {
            n: v
            for n, v in self._values.items()
            if n not in values
            and n not in formulas
            and not self.sources[n].startswith(_DEFAULT_PREFIX)
        }
        srcs = {n: self.sources[n] for n in kept} | {n: self.sources[n] for n in formulas}
        kept.update({n: _convert(n, v) for n, v in values.items()})
        srcs.update({n: "override" for n in values})
        _apply_defaults(kept, srcs, formulas)
        return ParameterSet(kept, srcs, formulas=formulas)


def _bounded_defaults(values: dict[str, float], sources: dict[str, str]) -> None:
    """The no-stop defaults of the end stops, in place, and the keys a stop or knee needs.

    A stop coefficient needs its travel (``kbump1`` needs ``bump1``); a blow-off ratio other
    than 1 needs its knee speed. Absent coefficients become 0 with :data:`NO_STOP_SOURCE`.
    """
    for name, (travel, what) in STOPS.items():
        if name in values and sources.get(name) != NO_STOP_SOURCE and travel not in values:
            raise ParameterError(f"{name}: the {what} needs its travel {travel} (m from static)")
    for name, (travel, _) in STOPS.items():
        if name not in values:
            values[name] = 0.0
            sources[name] = NO_STOP_SOURCE
        if travel not in values:
            values[travel] = 0.0
            sources[travel] = NO_TRAVEL_SOURCE
    for ratio, knee in _KNEES.items():
        if ratio in values and values[ratio] != 1.0 and knee not in values:
            raise ParameterError(f"{ratio} = {values[ratio]:g}: a blow-off knee needs {knee} (m/s)")
    # a fork set (derivation/fork.py) has no front lever damper c1: its front rebound
    # coefficient defaults to the fork's, symmetric damping along the fork axis
    if "c1_rebound" not in values and "c1" not in values and "c_fork" in values:
        values["c1_rebound"] = values["c_fork"]
        sources["c1_rebound"] = "default: symmetric fork damping, c1_rebound = c_fork"


def has_stop(params: Mapping[str, Any], name: str) -> bool:
    """True when ``params`` has the stop of coefficient ``name`` (a key of :data:`STOPS`)."""
    sources = getattr(params, "sources", {})
    return sources.get(name) != NO_STOP_SOURCE and np.any(np.asarray(params.get(name, 0.0)) > 0)


def travel_limits(params: Mapping[str, Any]) -> dict[str, float]:
    """The travels a set gives (``bump1``, ``droop1``, ``bump2``, ``droop2``), with or without stops."""
    sources = getattr(params, "sources", {})
    return {
        t: params[t]
        for t, _ in STOPS.values()
        if t in params and sources.get(t) != NO_TRAVEL_SOURCE
    }


def bounded_neutral(params: Mapping[str, Any]) -> dict[str, Any]:
    """The bounded-suspension values a mapping without them stands for: no stops (coefficients
    and travels 0), the fifth power, symmetric dampers (``c_rebound = c``), no knee, linear
    springs; only the names ``params`` lacks. What a file without the keys gets by default."""
    out: dict[str, Any] = {}
    for name, (travel, _) in STOPS.items():
        out.setdefault(name, 0.0)
        out.setdefault(travel, 0.0)
    out["n_stop"] = 5.0
    for c in ("c", "c1", "c2"):
        if c in params:
            out[f"{c}_rebound"] = params[c]
    for ratio, knee in _KNEES.items():
        out[ratio], out[knee] = 1.0, 1.0
    out |= {"prog": 0.0, "prog1": 0.0, "prog2": 0.0}
    return {k: v for k, v in out.items() if k not in params}


def linear_idealization(params: ParameterSet) -> ParameterSet:
    """The set as the thesis's linear model sees it: no end stops (their coefficients taken
    out, the strokes kept), symmetric dampers without a knee, linear springs.

    Parameters
    ----------
    params : ParameterSet

    Returns
    -------
    ParameterSet
        The copy; every other value and source as in ``params``.
    """
    bounded = {*STOPS, "c_rebound", "c1_rebound", "c2_rebound", *_KNEES, *_KNEES.values()}
    bounded |= {"prog", "prog1", "prog2"}
    values = {
        n: v
        for n, v in params.items()
        if n not in bounded and not params.sources[n].startswith(_DEFAULT_PREFIX)
    }
    sources = {n: params.sources[n] for n in values}
    _apply_defaults(values, sources)
    return ParameterSet(values, sources)


#: The rebound coefficients and the compression coefficient each equals in a symmetric damper
#: (the front of a fork set, without a lever damper ``c1``, is the fork's ``c_fork``).
_REBOUND = {"c_rebound": ("c",), "c1_rebound": ("c1", "c_fork"), "c2_rebound": ("c2",)}


def neutral_bounded(names: Iterable[str]) -> dict[str, float | str]:
    """The bounded-suspension parameters among ``names`` and their neutral values, at which a
    model is the thesis's linear one: a number (stop coefficients 0, blow-off ratios 1,
    progressions 0) or, for a rebound coefficient, the name of the coefficient it equals."""
    names = set(names)
    out: dict[str, float | str] = {n: 0.0 for n in STOPS if n in names}
    out |= {n: 1.0 for n in _KNEES if n in names}
    out |= {n: 0.0 for n in ("prog", "prog1", "prog2") if n in names}
    for rebound, partners in _REBOUND.items():
        partner = next((c for c in partners if c in names), None)
        if rebound in names and partner is not None:
            out[rebound] = partner
    return out


def bounded_departures(values: Mapping[str, Any]) -> list[str]:
    """The bounded elements ``values`` makes active, one phrase each (``"kbump1 = 5e+04 (front
    bump stop)"``); empty when ``values`` is its own linear idealization (:func:`linear_idealization`):
    no stop, symmetric dampers, no knee, linear springs. ``values`` may hold arrays (one value per
    variant, e.g. a sweep's columns); a name departs when any variant departs."""
    out = []
    for name, neutral in neutral_bounded(values).items():
        v = np.asarray(values[name], dtype=float)
        want = np.asarray(values[neutral] if isinstance(neutral, str) else neutral, dtype=float)
        off = np.broadcast_to(v != want, np.broadcast_shapes(v.shape, want.shape))
        if not off.any():
            continue
        bad = np.broadcast_to(v, off.shape)[off].flat[0]
        if name in STOPS:
            what = STOPS[name][1]
        elif name in _KNEES:
            what = "a blow-off knee"
        elif isinstance(neutral, str):
            what = (
                f"asymmetric damping, {neutral} = {np.broadcast_to(want, off.shape)[off].flat[0]:g}"
            )
        else:
            what = "a progressive spring"
        share = f", {int(off.sum())} of {off.size} variants" if off.size > 1 else ""
        out.append(f"{name} = {bad:g} ({what}{share})")
    return out


def is_linear_idealization(values: Mapping[str, Any]) -> bool:
    """True when the bounded elements of ``values`` are all neutral (:func:`bounded_departures`)."""
    return not bounded_departures(values)


#: The seated rider's parameters (derivation/rider.py): upper-body mass, its natural frequency
#: on a fixed seat and its damping ratio.
RIDER_NAMES = ("m_r", "f_r", "zeta_r")


def check_rider(values: Mapping[str, Any], where: str = "") -> None:
    """Raise a ParameterError when the seated rider cannot be taken out of the sprung body.

    The upper body ``m_r`` leaves a chassis of mass ``m - m_r`` > 0 whose own pitch inertia,
    ``I - m m_r (x_seat**2 + z_seat**2)/(m - m_r)`` (``I`` about the whole sprung centre of
    mass, the upper body a point at the seat), must stay positive. ``values`` may hold arrays
    (one value per variant); a set without ``m_r`` passes.
    """
    if "m_r" not in values or "m" not in values:
        return
    prefix = f"{where}: " if where else ""
    mr = np.atleast_1d(np.asarray(values["m_r"], dtype=float))
    m = np.atleast_1d(np.asarray(values["m"], dtype=float))
    mr, m = np.broadcast_arrays(mr, m)
    bad = np.flatnonzero(mr >= m)
    if bad.size:
        raise ParameterError(
            f"{prefix}m_r = {mr[bad[0]]:g} kg is non-physical: the rider's upper body must be "
            f"lighter than the sprung mass m = {m[bad[0]]:g} kg it is taken out of"
        )
    if not all(n in values for n in ("I", "x_seat", "z_seat")):
        return
    inertia, xs, zs = (np.asarray(values[n], dtype=float) for n in ("I", "x_seat", "z_seat"))
    rest = inertia - m * mr * (xs**2 + zs**2) / (m - mr)
    mr, rest = np.broadcast_arrays(mr, rest)
    bad = np.flatnonzero(np.atleast_1d(rest) <= 0)
    if bad.size:
        raise ParameterError(
            f"{prefix}m_r = {np.atleast_1d(mr)[bad[0]]:g} kg is non-physical: at the seat point "
            "(x_seat, z_seat) it would take more than the pitch inertia I out of the chassis"
        )


def check_given(name: str, values: Any, where: str = "") -> None:
    """Raise the ParameterError of a stop coefficient given as 0: only an absent key means no
    stop (the check category "stop" lets the no-stop default 0 through)."""
    if name not in STOPS:
        return
    arr = np.atleast_1d(np.asarray(values, dtype=float)).ravel()
    bad = arr[arr <= 0.0]
    if bad.size:
        prefix = f"{where}: " if where else ""
        raise ParameterError(
            f"{prefix}{name} = {bad[0]:g} {PARAMETER_SPECS[name].unit} is non-physical: it must "
            "be > 0 (leave the key out for no stop)"
        )


def check_stops(values: Mapping[str, Any], where: str = "") -> None:
    """Raise a ParameterError when the static position of ``values`` is already on a stop.

    Travels are measured from static, so a stop with zero travel touches at rest: it would carry
    part of the static load (the preload) that the springs are solved to carry. ``values`` may
    hold arrays (one value per variant); sets without stops pass.
    """
    prefix = f"{where}: " if where else ""
    for name, (travel, what) in STOPS.items():
        if travel not in values or name not in values:
            continue
        k = np.atleast_1d(np.asarray(values[name], dtype=float))
        t = np.atleast_1d(np.asarray(values[travel], dtype=float))
        k, t = np.broadcast_arrays(k, t)
        bad = np.flatnonzero((k > 0) & (t <= 0))
        if bad.size:
            i = "1" if name.endswith("1") else "2"
            load = ""
            need = ("m", "g", "L1", "L2")
            if all(n in values for n in need):
                v = {n: float(np.atleast_1d(values[n])[0]) for n in need}
                share = v["L2"] if i == "1" else v["L1"]
                load = (
                    f" with the static load (preload) {v['m'] * v['g'] * share / (v['L1'] + v['L2']):.0f} N"
                    f" on the {'front' if i == '1' else 'rear'} suspension"
                )
            raise ParameterError(
                f"{prefix}{travel} = {t[bad[0]]:g} m: the static position is already on the "
                f"{what} ({name} = {k[bad[0]]:g}){load}; give {travel} > 0"
            )


def _apply_defaults(
    values: dict[str, float],
    sources: dict[str, str],
    formulas: Mapping[str, Formula] | None = None,
) -> None:
    """Compute, in place, the values of ``formulas`` and fill absent names that have a derived
    default, in one dependency order (a formula may read a default and a default a formula).

    Raises
    ------
    ParameterError
        A formula reads a name the set does not give, the formulas are circular, or a value
        comes out non-finite or non-physical.
    """
    _bounded_defaults(values, sources)
    formulas = dict(formulas or {})
    rows: dict[str, tuple[tuple[str, ...], Any]] = {
        n: (needs, fn) for n, (needs, fn, _) in _DEFAULTS.items() if n not in values
    }
    rows.update({n: (f.names, f) for n, f in formulas.items()})
    for name in _topological(rows, formulas):
        needs, fn = rows[name]
        missing = [n for n in needs if n not in values]
        if name in formulas:
            if missing:
                raise ParameterError(
                    f"derived {name} = {formulas[name].text!r} reads {', '.join(missing)}, "
                    "which the set does not give"
                )
        elif missing:
            continue
        for n in needs:
            _validate(n, values[n])
        try:
            with np.errstate(all="ignore"):
                value = float(fn(values, np))
        except (OverflowError, ZeroDivisionError, ValueError) as err:
            why = "overflows" if isinstance(err, OverflowError) else str(err)
            raise ParameterError(f"derived {name} = {formulas[name].text!r}: {why}") from None
        if name in formulas:
            _validate(name, value, f"derived {name} = {formulas[name].text!r}")
            sources.setdefault(name, f"derived: {name} = {formulas[name].text}")
        else:
            sources[name] = _DEFAULTS[name][2]
        values[name] = value


def _topological(rows: Mapping[str, tuple[tuple[str, ...], Any]], formulas: Mapping[str, Formula]):
    """The names of ``rows`` (name -> (names read, function)) with each after what it reads;
    the order of ``rows`` where there is a choice. A cycle is a ParameterError naming it."""
    order: list[str] = []
    state: dict[str, int] = {}

    def visit(name: str, path: list[str]) -> None:
        if state.get(name) == 2:
            return
        if state.get(name) == 1:
            cycle = path[path.index(name) :] + [name]
            said = "; ".join(f"{n} = {formulas[n].text!r}" for n in cycle[:-1] if n in formulas)
            raise ParameterError(f"derived values are circular: {' -> '.join(cycle)} ({said})")
        state[name] = 1
        for dep in rows[name][0]:
            if dep in rows:
                visit(dep, [*path, name])
        state[name] = 2
        order.append(name)

    for name in rows:
        visit(name, [])
    return order


def derivation_order(formulas: Mapping[str, Formula]) -> list[str]:
    """The names of ``formulas`` with each after the formulas it reads (ParameterError on a cycle)."""
    rows = {n: (f.names, f) for n, f in formulas.items()}
    return _topological(rows, formulas)


def value_kinds(params: Mapping[str, float]) -> dict[str, list[str]]:
    """Which values of ``params`` are ``"given"``, ``"derived"`` (by a formula of the file) and
    ``"default"`` (filled in by icsus: :func:`derived_defaults`, the shaft drive's sprockets)."""
    formulas = getattr(params, "formulas", {})
    sources = getattr(params, "sources", {})
    out: dict[str, list[str]] = {"given": [], "derived": [], "default": []}
    for n in params:
        src = str(sources.get(n, ""))
        if n in formulas:
            out["derived"].append(n)
        elif src.startswith(_DEFAULT_PREFIX) or src == SHAFT_SOURCE:
            out["default"].append(n)
        else:
            out["given"].append(n)
    return out


def variants(
    base: Mapping[str, float],
    names: Sequence[str],
    values: Any,
    *,
    where: str = "--vary",
) -> dict[str, np.ndarray]:
    """Every parameter of ``base`` per variant, with ``names`` set to the columns of ``values``.

    The batch form of :meth:`ParameterSet.with_values` (what ``--set`` does to one set): each
    value is validated in the same words, and every derived default of ``base`` (source
    ``"default: ..."``, e.g. ``r1 = l1*cos(alpha1)`` or the exact model's pivots) that depends,
    directly or through another derived value, on a varied name is derived again per variant.
    A varied name that is itself a derived default becomes an explicit value, as with
    ``--set``.

    Parameters
    ----------
    base : ParameterSet or mapping
        The base set. A plain mapping has no provenance: its values are all taken as explicit.
    names : sequence of str
        The varied names.
    values : array_like, shape (n_variants, len(names))
        SI values per variant.
    where : str
        How the values were given, for the messages (``"--vary"``, ``"--range"``, ...).

    Returns
    -------
    dict of str -> ndarray
        ``{name: array of n_variants}`` for every name of ``base`` and every name varied.

    Raises
    ------
    ParameterError
        An unknown name, a bad shape, a non-finite or non-physical value.
    """
    values = np.asarray(values, dtype=float)
    names = list(names)
    if values.ndim != 2 or values.shape[1] != len(names):
        raise ParameterError(
            f"{where}: values must have shape (n_variants, {len(names)}), not {values.shape}"
        )
    n = values.shape[0]
    check_drive_use("shaft" if is_shaft_set(base) else "chain", names, where)
    derived = set(derived_names(base))
    cols: dict[str, np.ndarray] = {k: np.full(n, float(v)) for k, v in base.items()}
    for j, name in enumerate(names):
        check_values(name, values[:, j], where)
        check_given(name, values[:, j], where)
        cols[name] = values[:, j].copy()
        derived.discard(name)
    formulas = getattr(base, "formulas", {})
    for name in rederive(cols, derived, names, formulas=formulas):
        cols[name] = np.broadcast_to(np.asarray(cols[name], dtype=float), (n,)).copy()
        check_values(name, cols[name], f"{where} (derived {name})")
    check_sprockets(cols, where)
    check_stops(cols, where)
    check_rider(cols, where)
    return cols


def rederive(
    values: dict[str, Any],
    derived: Iterable[str],
    changed: Iterable[str],
    xp: Any = np,
    formulas: Mapping[str, Formula] | None = None,
) -> list[str]:
    """Derive again, in place, the derived values ``derived`` that depend on ``changed``.

    ``values`` may hold numbers, numpy arrays or (with ``xp=casadi``) CasADi symbols. A derived
    value is a derived default (:func:`derived_defaults`) or a file's formula: ``formulas``, by
    default those ``derived`` carries (:func:`derived_names` returns them with the names). The
    names in ``changed`` are never derived again. Returns the names derived again, in
    derivation order.
    """
    if formulas is None:
        formulas = getattr(derived, "formulas", {})
    derived, changed = set(derived), set(changed)
    fixed = set(changed)
    rows = {
        n: (needs, fn)
        for n, (needs, fn, _) in _DEFAULTS.items()
        if n in derived and n not in formulas
    }
    rows.update({n: (f.names, f) for n, f in formulas.items() if n in derived})
    done = []
    for name in _topological(rows, formulas):
        needs, fn = rows[name]
        if name in fixed:
            continue
        if changed.intersection(needs) and all(k in values for k in needs):
            values[name] = fn(values, xp)
            changed.add(name)
            done.append(name)
    return done


def derived_defaults() -> dict[str, tuple[str, ...]]:
    """Every derived default: ``{name: the names it is computed from}``, in derivation order."""
    return {name: needs for name, (needs, _, _) in _DEFAULTS.items()}


class DerivedNames(list):
    """The names :func:`derived_names` returns, with ``formulas``: those derived by a formula."""

    formulas: dict[str, Formula]


def derived_names(params: Mapping[str, float]) -> DerivedNames:
    """Names of ``params`` whose value is derived: a derived default (source ``"default: ..."``)
    or a formula of the file (``params.formulas``, carried as the result's ``formulas``)."""
    sources = getattr(params, "sources", {})
    formulas = dict(getattr(params, "formulas", {}))
    out = DerivedNames(
        n for n in params if n in formulas or str(sources.get(n, "")).startswith(_DEFAULT_PREFIX)
    )
    out.formulas = formulas
    return out


def depends_on(name: str, params: Mapping[str, float]) -> set[str]:
    """The names a derived default of ``params`` is computed from, directly or through others.

    Empty when ``name`` is not a derived default of ``params``.
    """
    derived = set(derived_names(params))
    formulas = getattr(params, "formulas", {})
    out: set[str] = set()
    todo = [name]
    while todo:
        k = todo.pop()
        if k not in derived or (k not in _DEFAULTS and k not in formulas):
            continue
        for dep in formulas[k].names if k in formulas else _DEFAULTS[k][0]:
            if dep not in out:
                out.add(dep)
                todo.append(dep)
    return out


def parse_document(text: str, label: str, *, json_ok: bool = True) -> dict[str, Any]:
    """The table of a parameter (or problem) file's text: JSON when ``label`` ends in .json and
    ``json_ok``, TOML otherwise.

    Raises
    ------
    ParameterError
        Malformed, nested too deeply, or (JSON) not an object; the message names ``label``.
    """
    if json_ok and label.lower().endswith(".json"):
        try:
            data = json.loads(text, parse_constant=_no_constant, object_pairs_hook=_no_duplicates)
        except _DuplicateKey as err:
            raise ParameterError(f"{label}: malformed JSON: {err}") from None
        except json.JSONDecodeError as err:
            raise ParameterError(f"{label}: malformed JSON: {err}") from None
        except RecursionError:
            raise ParameterError(f"{label}: malformed JSON: nested too deeply") from None
        if not isinstance(data, dict):
            raise ParameterError(f"{label}: a JSON parameter file must be an object of values")
        return data
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ParameterError(f"{label}: malformed TOML: {' '.join(str(err).split())}") from None
    except RecursionError:
        raise ParameterError(f"{label}: malformed TOML: nested too deeply") from None


def _read_toml(
    text: str, label: str
) -> tuple[dict[str, Any], dict[str, str], str | None, dict[str, Formula]]:
    """Values, sources, the ``drive`` key (None when absent) and the ``[derived]`` formulas of
    the text of a parameter file (JSON when ``label`` ends in .json)."""
    data = parse_document(text, label)
    data.pop(
        "steering", None
    )  # the steering linkage's own table (icsus.analysis.steering.load_geometry)
    formulas = _read_derived(data.pop("derived", {}), label)
    drive = data.pop("drive", None)
    if drive is not None:
        _check_drive(drive, label)
    raw_sources = data.pop("sources", {})
    if not isinstance(raw_sources, dict):
        raise ParameterError(f"{label}: 'sources' must be a table of provenance strings")
    values: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, dict):
            raise ParameterError(
                f"{label}: unknown table [{key}] (reserved tables: {', '.join(_RESERVED_TABLES)})"
            )
        _spec(key, label)
        values[key] = value
    sources: dict[str, str] = {}
    for key, src in raw_sources.items():
        _spec(key, f"{label} [sources]")
        if not isinstance(src, str):
            raise ParameterError(f"{label} [sources]: {key}: provenance must be a string")
        if key not in values and key not in formulas:
            raise ParameterError(
                f"{label} [sources]: {key!r} has a source but the file gives no value"
            )
        sources[key] = src
    _resolve_drive({**values, **formulas}, drive, label)
    return values, sources, drive, formulas


def _read_derived(table: Any, label: str) -> dict[str, Formula]:
    """The ``[derived]`` table of a file: name -> formula (:func:`icsus.params.formula.parse_formula`)."""
    where = f"{label} [derived]"
    if not isinstance(table, dict):
        raise ParameterError(
            f"{where}: must be a table of formulas, e.g. h1 = 'rho1 + l1*sin(alpha1)'"
        )
    out = {}
    for key, text in table.items():
        _spec(key, where)
        out[key] = parse_formula(text, key, PARAMETER_SPECS, where)
    try:
        derivation_order(out)  # a cycle among the file's formulas is refused here, with the file
    except ParameterError as err:
        raise ParameterError(f"{where}: {err}") from None
    return out


class _DuplicateKey(ValueError):
    pass


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """A JSON object as a dict, refusing a key given twice (TOML refuses it too: the last
    value winning silently would change the bike without a word)."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _DuplicateKey(f"duplicate key {key[:60]!r}")
        out[key] = value
    return out


def _no_constant(name: str) -> float:
    raise json.JSONDecodeError(f"{name} is not a JSON value", name, 0)


def parse_overrides(overrides: Mapping[str, Any] | Sequence[str]) -> dict[str, Any]:
    """``{"k": 5e4}`` or ``["k=50 N/mm", ...]`` (the CLI's ``--set``) as a dict."""
    if isinstance(overrides, Mapping):
        return dict(overrides)
    if isinstance(overrides, str):
        overrides = [overrides]
    out: dict[str, Any] = {}
    for item in overrides:
        if not isinstance(item, str) or "=" not in item:
            raise ParameterError(f"--set {item!r}: expected KEY=VALUE, e.g. k=50000 or 'k=50 N/mm'")
        key, _, value = item.partition("=")
        key, value = key.strip(), value.strip()
        if not key or not value:
            raise ParameterError(f"--set {item!r}: expected KEY=VALUE with both parts non-empty")
        if key in out:
            raise ParameterError(f"--set {key[:60]}: duplicate key (given more than once)")
        out[key] = value
    return out


def _builtin_file(name: str):
    files = _builtin_files()
    if name not in files:
        raise ParameterError(
            f"unknown built-in parameter set {name!r}; available: {', '.join(sorted(files)) or 'none'}"
        )
    return files[name]


def _builtin_files() -> dict[str, Any]:
    folder = resources.files("icsus").joinpath("data")
    if not folder.is_dir():
        return {}
    return {
        f.name[: -len(".toml")]: f
        for f in folder.iterdir()
        if f.is_file() and f.name.endswith(".toml")
    }


def load_params(
    path: str | os.PathLike[str] | None = None,
    *,
    overrides: Mapping[str, Any] | Sequence[str] | None = None,
    required: Iterable[str] | None = None,
    builtin: str | None = None,
    drive: str | None = None,
) -> ParameterSet:
    """Load a parameter set from a built-in set, a TOML file and overrides, in that order.

    Parameters
    ----------
    path : str or os.PathLike, optional
        TOML file, or JSON (suffix ``.json``) with the same keys. Top-level keys are parameter names; a bare number is SI (angles in radians),
        a string carries its unit (``"250 N/mm"``, ``"12 deg"``). The reserved table ``[sources]``
        holds a provenance string per key. Its values replace those of ``builtin``.
    overrides : dict or list of str, optional
        Last layer: ``{"k": 5e4}`` or the CLI's ``--set`` strings ``["k=50 N/mm", "g=9.80665"]``.
    required : iterable of str, optional
        Names the model needs (its parameter order); any still missing after defaults is an error.
    builtin : str, optional
        Name of a packaged set (see :func:`builtin_names`), used as the first layer.
    drive : {"chain", "shaft"}, optional
        Overrides the sets' drive (the CLI's ``--drive``): ``"shaft"`` replaces any sprocket
        geometry by :data:`SHAFT_VALUES`; ``"chain"`` needs the sprocket geometry from the set
        or ``overrides``. A file states its drive with the top-level key ``drive``; without
        it, sprocket keys (``xs2, zs2, rs1, rs2``) mean a chain and none a shaft drive, the
        thesis's assumption, given as :data:`SHAFT_VALUES`.

    Returns
    -------
    ParameterSet
        Validated SI values with provenance. Absent ``g`` defaults to 9.81 m/s**2; absent
        ``r1, r2, h1, h2`` default to ``l_i*cos(alpha_i)`` and ``l_i*sin(alpha_i)``.

    Raises
    ------
    ParameterError
        Malformed TOML or ``--set`` string, unreadable file, unknown key, missing required key,
        wrong dimension, NaN or inf, non-physical value. The message names the key or file.
    """
    values: dict[str, float] = {}
    sources: dict[str, str] = {}
    formulas: dict[str, Formula] = {}
    stated_numbers: dict[str, float] = {}  # a number given besides a formula, in one file
    if drive is not None:
        _check_drive(drive, "--drive")
    layers = _documents(builtin, path)
    stated = _merge_layers(layers, values, sources, formulas, stated_numbers)
    where = " and ".join(label for label, *_ in layers) or "no parameter file"
    stated = drive or stated or "shaft"
    if stated == "shaft":
        _drop_sprockets(values, sources, formulas)
        values.update(SHAFT_VALUES)
        sources.update(dict.fromkeys(SHAFT_VALUES, SHAFT_SOURCE))
    if overrides is not None:
        # a set that states a shaft keeps its sprocket names at the shaft's values
        shaft = stated == "shaft" and (bool(layers) or drive is not None)
        _add_overrides(overrides, shaft, values, sources, formulas, stated_numbers)
    missing = [n for n in SPROCKET_NAMES if n not in values and n not in formulas]
    if stated == "chain" and missing:  # only --drive chain gets here: a file is checked whole
        raise ParameterError(
            f"--drive chain: {where} has no sprocket geometry; missing {', '.join(missing)} "
            "(give them with --set or use a chain-drive set)"
        )
    _apply_defaults(values, sources, formulas)
    if required is not None:
        if overrides is not None:
            where = " and ".join([label for label, *_ in layers] + ["--set"])
        _check_required(required, values, where)
    return ParameterSet(
        values, sources, formulas=formulas, disagreements=list(stated_numbers.items())
    )


#: One parameter document as read: its label, values, sources, stated drive and formulas.
_Layer = tuple[str, dict[str, Any], dict[str, str], str | None, dict[str, Formula]]


def _documents(builtin: str | None, path: str | os.PathLike[str] | None) -> list[_Layer]:
    """The documents of :func:`load_params` in their order: the built-in set, then the file."""
    layers: list[_Layer] = []
    if builtin is not None:
        label = f"built-in set {builtin!r}"
        text = _builtin_file(builtin).read_text(encoding="utf-8")
        layers.append((label, *_read_toml(text, label)))
    if path is not None:
        label = os.fspath(path)
        text = read_text_file(path, "parameter file")
        layers.append((label, *_read_toml(text, label)))
    return layers


def _merge_layers(
    layers: list[_Layer],
    values: dict[str, float],
    sources: dict[str, str],
    formulas: dict[str, Formula],
    stated_numbers: dict[str, float],
) -> str | None:
    """Merge the documents into the dicts, in place, a later one replacing an earlier one's
    names; returns the drive the last document states (its key or sprocket keys), or None."""
    stated: str | None = None
    for label, layer_values, layer_sources, layer_drive, layer_formulas in layers:
        if layer_drive == "shaft":
            _drop_sprockets(values, sources, formulas)
        if layer_drive is not None or any(
            n in layer_values or n in layer_formulas for n in SPROCKET_NAMES
        ):
            stated = layer_drive or "chain"
        _add_layer(values, sources, label, layer_values, layer_sources)
        for n in layer_values:  # a later number replaces an earlier formula
            formulas.pop(n, None)
            stated_numbers.pop(n, None)
        for n, f in layer_formulas.items():  # and a formula an earlier number
            if n in layer_values:
                stated_numbers[n] = values[n]
            values.pop(n, None)
            sources[n] = layer_sources.get(n, f"derived: {n} = {f.text}")
            formulas[n] = f
    return stated


def _add_overrides(
    overrides: Mapping[str, Any] | Sequence[str],
    shaft: bool,
    values: dict[str, float],
    sources: dict[str, str],
    formulas: dict[str, Formula],
    stated_numbers: dict[str, float],
) -> None:
    """Add the ``--set`` layer in place (its numbers replace formulas); on a set that states a
    ``shaft`` drive, a sprocket name moved off the shaft's value is an error."""
    ovr = parse_overrides(overrides)
    if shaft:
        moved = [
            n
            for n in ovr
            if n in SPROCKET_NAMES and _convert(n, ovr[n], "--set") != SHAFT_VALUES[n]
        ]
        check_drive_use("shaft", moved, "--set")
    _add_layer(values, sources, "--set", ovr, {n: "override" for n in ovr})
    for n in ovr:
        formulas.pop(n, None)
        stated_numbers.pop(n, None)


def _check_required(required: Iterable[str], values: Mapping[str, float], where: str) -> None:
    """Raise :class:`ParameterError` when a name of ``required`` is unknown or not in ``values``
    (``where`` names the documents in the message)."""
    required = list(required)
    for n in required:
        _spec(n, "required")
    missing = [n for n in required if n not in values]
    if missing:
        raise ParameterError(
            f"{where}: missing parameters needed by the model: {', '.join(missing)}"
        )


def _add_layer(
    values: dict[str, float],
    sources: dict[str, str],
    label: str,
    layer_values: Mapping[str, Any],
    layer_sources: Mapping[str, str],
) -> None:
    for name, value in layer_values.items():
        values[name] = _convert(name, value, label)
        _validate(name, values[name], label)
        check_given(name, values[name], label)
        sources[name] = layer_sources.get(name, f"{label} (no source given)")


def _drop_sprockets(
    values: dict[str, float], sources: dict[str, str], formulas: dict[str, Formula]
) -> None:
    for n in SPROCKET_NAMES:
        values.pop(n, None)
        sources.pop(n, None)
        formulas.pop(n, None)


def is_file_spec(spec: str) -> bool:
    """The built-in versus path rule of ``--params``: True when ``spec`` names a file (it holds
    a path separator or ends in a parameter-file suffix), False for a built-in set name. A file
    in the working directory never shadows a built-in name: ``./sport`` reads such a file."""
    return os.sep in spec or "/" in spec or spec.lower().endswith(FILE_SUFFIXES)


def parameter_file(spec: str) -> tuple[str, bytes]:
    """The label and bytes of the parameter file that ``spec`` names (a path or a built-in name).

    Raises
    ------
    ParameterError
        Unreadable file or unknown built-in name.
    """
    if not is_file_spec(spec):
        return f"built-in set {spec}", _builtin_file(spec).read_bytes()
    try:
        with open(spec, "rb") as fh:
            return os.fspath(spec), fh.read()
    except OSError as err:
        raise ParameterError(f"{spec}: cannot read parameter file ({err.strerror})") from None


def builtin_names() -> list[str]:
    """Names of the packaged parameter sets.

    Returns
    -------
    list of str
        Sorted names, e.g. ``["sport"]``.
    """
    return sorted(_builtin_files())


def builtin(name: str) -> ParameterSet:
    """A packaged parameter set.

    Parameters
    ----------
    name : str
        One of :func:`builtin_names`.

    Returns
    -------
    ParameterSet

    Raises
    ------
    ParameterError
        When ``name`` is not a packaged set; the message lists the available ones.
    """
    return load_params(builtin=name)


def geometry_condition(ps: Mapping[str, float]) -> float:
    """Residual of the pitch-free static equilibrium of the interconnected layout.

    With one interconnection spring of force F the wheel loads are ``R_i = F*d_i/r_i`` (thesis
    eqs 17-18 at Ft2 = 0), so the pitch balance ``R2*L2 = R1*L1`` holds only when this residual
    vanishes.

    Parameters
    ----------
    ps : Mapping[str, float]
        Holds ``d1, d2, L1, L2, r1, r2`` in m.

    Returns
    -------
    float
        ``d2*L2/r2 - d1*L1/r1`` (dimensionless); zero means a pitch-free static equilibrium
        exists for the single interconnection spring.

    Raises
    ------
    ParameterError
        When a needed value is missing.
    """
    names = ("d1", "d2", "L1", "L2", "r1", "r2")
    missing = [n for n in names if n not in ps]
    if missing:
        raise ParameterError(f"geometry_condition needs {', '.join(missing)}")
    return ps["d2"] * ps["L2"] / ps["r2"] - ps["d1"] * ps["L1"] / ps["r1"]
