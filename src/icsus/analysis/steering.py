"""Hub-centre steering linkage (thesis §6): exact closure, mobility, bump steer, trail, caster, optimum."""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from typing import Any

import casadi as ca
import numpy as np

from ..errors import IcsusError, ParameterError, SimulationError

__all__ = [
    "LAYOUTS",
    "AssemblyError",
    "Linkage",
    "SteeringGeometry",
    "SteeringResult",
    "load_geometry",
    "analyse",
    "optimize_bump_steer",
    "BumpSteerOptimum",
    "FREE_POINTS",
    "STEER_LOCK_DEFAULT_DEG",
    "MIN_TRANSMISSION_DEG",
]

LAYOUTS = ("four-rod", "single-rod", "relay-rod", "slider-pair", "parallelogram")
SHARED = ("l1", "alpha1", "rho1")  # from the suspension parameter set
#: The analysed range of the linkage is the suspension's front wheel travel (icsus.params
#: bump1, droop1): the generated range name -> the suspension key.
_TRAVEL_OF_RANGE = {"travel_bump": "bump1", "travel_droop": "droop1"}
DEG_RAD = math.pi / 180.0
CLOSURE_TOL = 1e-12  # m
#: Steering lock at the wheel where a [steering] table gives none: the Bimota Tesi 3D's.
STEER_LOCK_DEFAULT_DEG = 23.0
STEER_LOCK_SOURCE = (
    "Bimota Tesi 3D: steering lock 23 deg, up from the Tesi 2D's 18 deg (M. McVeigh, Bimota Tesi "
    "3D E track test, motoDNA, 2014); hub-centre machines steer about 18-23 deg"
)
#: Smallest transmission angle (between a rod and the path of the joint it drives, 90 deg at
#: best) admitted anywhere over travel x steer; a steer lock that needs less is refused. The
#: rod force per unit of steering torque grows as 1/sin(mu): 2.9 times its least at 20 deg, and
#: the linkage nears its toggle. Continuously running linkages are laid out for about 40 deg
#: (Norton, Design of Machinery, §4.10); a steering linkage reaches its extreme only at full
#: lock in a corner of the travel, so 20 deg is taken (estimate).
MIN_TRANSMISSION_DEG = 20.0
#: Relative singular-value threshold for the rank of the constraint Jacobian.
RANK_TOL = 1e-9


class AssemblyError(IcsusError):
    """A steering geometry whose tie rods cannot close the loop somewhere in the workspace."""


def _module(layout: str):
    if layout not in LAYOUTS:
        raise ParameterError(f"unknown steering layout {layout!r}; available: {', '.join(LAYOUTS)}")
    from ..engine.model import generated_module

    return generated_module(f"steering__{layout.replace('-', '_')}")


@dataclass(frozen=True)
class SteeringGeometry:
    """A steering layout with SI values for every point and range, and their provenance."""

    layout: str
    values: dict[str, float]
    sources: dict[str, str]

    def vector(self) -> np.ndarray:
        """Parameter vector in the generated module's PARAMETER_NAMES order."""
        return np.array([self.values[n] for n in _module(self.layout).PARAMETER_NAMES])

    def with_values(self, **values: float) -> SteeringGeometry:
        """A copy with some values replaced (SI)."""
        for n in values:
            if n not in self.values:
                raise ParameterError(f"unknown steering parameter {n!r}")
        new = {**self.values, **{k: float(v) for k, v in values.items()}}
        srcs = {**self.sources, **{k: "set by the caller" for k in values}}
        return SteeringGeometry(self.layout, new, srcs)


def _to_si(name: str, value: Any, unit: str, where: str) -> float:
    """A number (SI, radians) or a quantity string converted to ``unit``."""
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ParameterError(
            f"{where}: {name}: expected a number or a quantity string, got {value!r}"
        )
    if isinstance(value, str):
        from ..params import quantity_to_si

        out = quantity_to_si(name, value, unit, where)
    else:
        out = float(value)
    if not math.isfinite(out):
        raise ParameterError(f"{where}: {name} = {out} is not a finite number")
    return out


def _read_table(spec: str) -> tuple[dict[str, Any], dict[str, str], str]:
    from ..limits import read_text_file
    from ..params import is_file_spec, parse_document

    if is_file_spec(spec):
        # the parameter files' own reader and parser: a regular file of bounded size only (a
        # FIFO is never opened), the same malformed-file messages
        data = parse_document(read_text_file(spec, "parameter file"), spec)
        label = spec
    else:
        f = resources.files("icsus").joinpath("data", f"{spec}.toml")
        if not f.is_file():
            raise ParameterError(f"unknown built-in parameter set {spec!r}")
        data = tomllib.loads(f.read_text())
        label = spec
    table = data.get("steering")
    if not isinstance(table, dict):
        raise ParameterError(f"{label}: no [steering] table (the linkage geometry)")
    table = dict(table)
    srcs = table.pop("sources", {})
    return table, {k: str(v) for k, v in srcs.items()}, label


def load_geometry(
    params: str = "sport",
    overrides: Sequence[str] | Mapping[str, Any] = (),
    layout: str | None = None,
    *,
    suspension: Mapping[str, float] | None = None,
) -> SteeringGeometry:
    """The steering geometry of a parameter set's ``[steering]`` table plus its front swingarm.

    Parameters
    ----------
    params : str
        Built-in set name or TOML file; ``[steering]`` holds the points (m) and angles (rad or
        a quantity string such as ``"24 deg"``), ``[steering.sources]`` their provenance; ``l1``,
        ``alpha1`` and ``rho1`` come from the suspension parameters of the same file.
    overrides : list of str or dict
        ``["kp_caster=25 deg", "l1=0.5 m"]``: steering or shared suspension names.
    layout : str, optional
        One of :data:`LAYOUTS`; default the table's ``layout`` entry. ``steer_lock`` (the wheel's
        lock each side at static ride height) defaults to :data:`STEER_LOCK_DEFAULT_DEG`.
    suspension : mapping, optional
        A parameter set whose ``l1``, ``alpha1``, ``rho1`` replace those of ``params`` (the
        report passes its own set and takes the linkage points from ``params``).

    Raises
    ------
    ParameterError
        Missing or unknown names, unreadable values (the message names the key).
    """
    from ..params import is_file_spec, load_params, travel_limits

    table, srcs, label = _read_table(params)
    lay = layout or str(table.pop("layout", "parallelogram"))
    table.pop("layout", None)
    mod = _module(lay)
    pairs = _override_pairs(overrides)
    steer_over = {k: v for k, v in pairs if k in _all_steering_names()}
    susp_over = [f"{k}={v}" for k, v in pairs if k not in steer_over]
    ps = suspension
    if ps is None or susp_over:
        is_file = is_file_spec(params)
        ps = load_params(
            params if is_file else None,
            builtin=None if is_file else params,
            overrides=susp_over or None,
            required=list(SHARED),
        )
    for k, _ in pairs:
        if k not in steer_over and k not in SHARED:  # validated above, but the linkage ignores it
            raise ParameterError(
                f"--set {k}: the steering linkage does not use {k!r} (of the suspension it uses "
                f"{', '.join(SHARED)}; the rest are [steering] points)"
            )
    values, sources = _steering_values(mod, table, srcs, steer_over, label)
    for k in SHARED:
        values[k] = float(ps[k])
        sources[k] = getattr(ps, "sources", {}).get(k, "unspecified")
    limits = travel_limits(ps)
    for rng, travel in _TRAVEL_OF_RANGE.items():
        if travel not in limits:
            raise ParameterError(
                f"{label}: the steering analysis runs over the front wheel travel; the set gives "
                f"no {travel} (m from static)"
            )
        values[rng] = float(limits[travel])
        sources[rng] = getattr(ps, "sources", {}).get(travel, "unspecified")
    if "steer_lock" not in values:
        values["steer_lock"] = math.radians(STEER_LOCK_DEFAULT_DEG)
        sources["steer_lock"] = "default: " + STEER_LOCK_SOURCE
    _check_geometry(mod, values, label, lay)
    return SteeringGeometry(lay, values, sources)


def _override_pairs(overrides: Sequence[str] | Mapping[str, Any]) -> list[tuple[str, Any]]:
    """The ``(name, value)`` pairs of a mapping or of ``KEY=VALUE`` strings (``--set``)."""
    if isinstance(overrides, Mapping):
        return list(overrides.items())
    pairs = []
    for item in overrides:
        key, sep, value = str(item).partition("=")
        if not sep or not key.strip() or not value.strip():
            raise ParameterError(f"--set {item!r}: expected KEY=VALUE, e.g. 'kp_caster=25 deg'")
        pairs.append((key.strip(), value.strip()))
    return pairs


def _steering_values(
    mod, table: dict[str, Any], srcs: dict[str, str], steer_over: dict[str, Any], label: str
) -> tuple[dict[str, float], dict[str, str]]:
    """The SI values and sources of the layout's ``[steering]`` names (the table's, then the
    overrides'); a name of another layout is skipped, an unknown one refused."""
    known = {**mod.SYMBOLS}
    values: dict[str, float] = {}
    sources: dict[str, str] = {}
    allowed = set(mod.PARAMETER_NAMES) | set(mod.RANGE_NAMES)
    for k in (*table, *steer_over):
        if k in _TRAVEL_OF_RANGE:  # one name per concept: the suspension's front travel
            raise ParameterError(
                f"{label} [steering]: {k} is not a steering parameter: the analysed range is the "
                f"front wheel travel of the suspension, {_TRAVEL_OF_RANGE[k]} (m from static)"
            )
    for k, v in {**table, **steer_over}.items():
        if k not in _all_steering_names():
            raise ParameterError(f"{label} [steering]: unknown steering parameter {k!r}")
        if k not in allowed:
            continue  # a point of another layout (e.g. the relay for single-rod)
        values[k] = _to_si(k, v, known[k]["unit"], f"{label} [steering]")
        if known[k]["unit"] == "rad" and not abs(values[k]) < math.pi / 2:
            raise ParameterError(
                f"{label} [steering]: {k} = {math.degrees(values[k]):g} deg must satisfy |value| < 90 deg"
            )
        sources[k] = "set on the command line" if k in steer_over else srcs.get(k, "unspecified")
    return values, sources


def _check_geometry(mod, values: Mapping[str, float], label: str, lay: str) -> None:
    """Raise :class:`ParameterError` when the layout's values are incomplete or out of range."""
    missing = [n for n in (*mod.PARAMETER_NAMES, *mod.RANGE_NAMES) if n not in values]
    if missing:
        raise ParameterError(f"{label} [steering]: missing {', '.join(missing)} for layout {lay}")
    if values["l1"] <= 0 or values["rho1"] <= 0:
        raise ParameterError("l1 and rho1 must be > 0")
    if not 0 < values["steer_lock"] < math.pi / 2:
        raise ParameterError(
            f"{label} [steering]: steer_lock = {math.degrees(values['steer_lock']):g} deg must be "
            "between 0 and 90 deg"
        )
    for n in ("travel_bump", "travel_droop"):
        if values[n] < 0:
            raise ParameterError(f"{label} [steering]: {n} = {values[n]:g} m must be >= 0")


def _all_steering_names() -> set[str]:
    names: set[str] = set()
    for lay in LAYOUTS:
        m = _module(lay)
        names |= set(m.PARAMETER_NAMES) | set(m.RANGE_NAMES)
    return names - set(SHARED)


class Linkage:
    """The emitted functions of one layout, evaluated for one geometry."""

    def __init__(self, geom: SteeringGeometry):
        self.geom = geom
        self.mod = _module(geom.layout)
        self.p = geom.vector()
        self._solver = self.mod.solver()
        self._closure = self.mod.closure()
        self._outputs = self.mod.outputs()
        self._ratios = self.mod.ratios()
        self._points = self.mod.points()
        self.nq = len(self.mod.Q_NAMES)
        self.idelta = list(self.mod.Q_NAMES).index("delta")
        q, u, p = ca.SX.sym("q", self.nq), ca.SX.sym("u", 2), ca.SX.sym("p", len(self.p))
        c = self.mod.constraints()(q, u, p)
        self._jacobian = ca.Function("J", [q, u, p], [ca.jacobian(c, ca.vertcat(u, q))])

    def a1_of_travel(self, s: float) -> float:
        """Swingarm angle at wheel travel ``s`` (m, bump positive)."""
        l1, alpha1 = self.geom.values["l1"], self.geom.values["alpha1"]
        x = math.sin(alpha1) - s / l1
        if abs(x) >= 1:
            raise ParameterError(f"travel {s * 1e3:.1f} mm exceeds what l1 = {l1} m can reach")
        return math.asin(x)

    def solve(self, phi: float, s: float, q0: np.ndarray | None = None) -> tuple[np.ndarray, float]:
        """Body angles closing the loop at handlebar ``phi`` (rad), travel ``s`` (m); residual."""
        u = np.array([phi, self.a1_of_travel(s)])
        q0 = np.zeros(self.nq) if q0 is None else q0
        q = np.array(self._solver(q0, np.r_[u, self.p])).ravel()
        res = float(np.max(np.abs(np.array(self._closure(q, u, self.p)))))
        return q, res

    def residuals(self, q: np.ndarray, phi: float, s: float) -> np.ndarray:
        """Closure residual of each rod in CLOSED_RODS order, m."""
        u = np.array([phi, self.a1_of_travel(s)])
        return np.array(self._closure(q, u, self.p)).ravel()

    def evaluate(self, q: np.ndarray, phi: float, s: float) -> dict[str, float]:
        u = np.array([phi, self.a1_of_travel(s)])
        out = np.array(self._outputs(q, u, self.p)).ravel()
        lin = np.array(self._ratios(q, u, self.p)).ravel()
        d = dict(zip(self.mod.OUTPUT_NAMES, out.tolist(), strict=False))
        d.update(zip(self.mod.RATIO_NAMES, lin.tolist(), strict=False))
        return d

    def mobility(self, q: np.ndarray, phi: float, s: float) -> tuple[int, np.ndarray]:
        """Degrees of freedom at (q, phi, s): coordinates (phi_h, a1, q) minus the rank of the
        Jacobian of every rigid rod's constraint (CONSTRAINT_RODS, a pair's second rod too), and
        the Jacobian's singular values (m per rad or per m)."""
        u = np.array([phi, self.a1_of_travel(s)])
        J = np.array(self._jacobian(q, u, self.p))
        sv = np.linalg.svd(J, compute_uv=False)
        rank = int(np.sum(sv > RANK_TOL * max(float(sv.max()), 1e-300)))
        return J.shape[1] - rank, sv

    def points(self, q: np.ndarray, phi: float, s: float) -> dict[str, np.ndarray]:
        u = np.array([phi, self.a1_of_travel(s)])
        xyz = np.array(self._points(q, u, self.p)).reshape(-1, 3)
        return dict(zip(self.mod.POINT_NAMES, xyz, strict=False))

    def taylor(self) -> dict[str, float]:
        lin0 = np.array(self.mod.taylor()(self.p)).ravel()
        return dict(zip(self.mod.TAYLOR_NAMES, lin0.tolist(), strict=False))

    def transmission_names(self) -> list[str]:
        return [n for n in self.mod.OUTPUT_NAMES if n.startswith("transmission[")]

    def mismatch_names(self) -> list[str]:
        return [n for n in self.mod.OUTPUT_NAMES if n.startswith("mismatch[")]


def _deg10(rad_per_m: float) -> float:
    """rad per m of travel -> deg per 10 mm."""
    return math.degrees(rad_per_m) * 0.01


@dataclass
class SteeringResult:
    """Curves over handlebar angle and travel, and the static straight-ahead values."""

    layout: str
    phi: np.ndarray  # rad, from the right handlebar stop through 0 to the left one
    travel: np.ndarray  # m
    grids: dict[str, np.ndarray]  # name -> (n_travel, n_phi)
    static: dict[str, float]
    taylor: dict[str, float]
    residual: float
    steer_lock: float  # rad, the wheel's lock each side at static ride height
    gruebler: int
    mobility_static: int
    geometry: SteeringGeometry | None = None

    # ---- what a designer reads off the grids

    @property
    def i0(self) -> int:
        return int(np.argmin(np.abs(self.travel)))

    @property
    def j0(self) -> int:
        return int(np.argmin(np.abs(self.phi)))

    @property
    def mobility(self) -> int:
        """Fewest degrees of freedom at static and over the grid (2: steers and rides)."""
        return int(min(self.mobility_static, np.min(self.grids["mobility"])))

    def mismatch_max(self) -> dict[str, float]:
        """Largest |length change| each unclosed (over-constraining) rod would need, m."""
        return {
            k[len("mismatch[") : -1]: float(np.max(np.abs(v)))
            for k, v in self.grids.items()
            if k.startswith("mismatch[")
        }

    def lock_up(self) -> dict | None:
        """Where a layout with mobility below 2 fights itself: the rod and its mismatch."""
        if self.mobility >= 2:
            return None
        worst = {"rod": None, "rod_length_mismatch_m": 0.0, "phi_h_deg": 0.0, "travel_mm": 0.0}
        for k, v in self.grids.items():
            if k.startswith("mismatch["):
                i, j = np.unravel_index(int(np.argmax(np.abs(v))), v.shape)
                if abs(v[i, j]) >= abs(worst["rod_length_mismatch_m"]):
                    worst = {
                        "rod": k[len("mismatch[") : -1],
                        "rod_length_mismatch_m": float(v[i, j]),
                        "phi_h_deg": math.degrees(float(self.phi[j])),
                        "travel_mm": float(self.travel[i]) * 1e3,
                    }
        return {
            "mobility": self.mobility,
            "gruebler": self.gruebler,
            **worst,
            "note": "with rigid rods the linkage cannot both steer and ride: the loop is closed "
            "on each stage's first rod and the named rod would have to change length",
        }

    def bump_steer_peak(self, straight_ahead: bool = False) -> tuple[float, int, int]:
        """Peak |d delta / d travel| (rad/m) over the grid (or straight ahead) and where."""
        b = np.abs(self.grids["bump_steer"])
        if straight_ahead:
            i = int(np.nanargmax(b[:, self.j0]))
            return float(b[i, self.j0]), i, self.j0
        i, j = np.unravel_index(int(np.nanargmax(b)), b.shape)
        return float(b[i, j]), int(i), int(j)

    def range_over_travel(self, name: str) -> float:
        """max - min of a grid quantity over the travel, straight ahead."""
        col = self.grids[name][:, self.j0]
        return float(np.max(col) - np.min(col))

    def peak_bump_steer_deg_per_10mm(self) -> float:
        """Peak |bump steer| over the whole travel x steer grid, deg per 10 mm."""
        return _deg10(self.bump_steer_peak()[0])

    def record(self) -> dict:
        """The JSON record (SI except the names ending in _deg and _deg_per_10mm)."""
        i0, j0 = self.i0, self.j0

        def clean(a):
            return [None if not np.isfinite(v) else float(v) for v in np.ravel(a)]

        g = self.grids
        peak, ip, jp = self.bump_steer_peak()
        peak0, _, _ = self.bump_steer_peak(straight_ahead=True)
        mism = self.mismatch_max()
        mob = g["mobility"]
        trans = {
            k[len("transmission[") : -1]: math.degrees(float(np.min(v)))
            for k, v in g.items()
            if k.startswith("transmission[")
        }
        return {
            "layout": self.layout,
            "loop_closure_residual": self.residual,
            "mobility": self.mobility,
            "mobility_static": self.mobility_static,
            "mobility_grid": [int(np.min(mob)), int(np.max(mob))],
            "gruebler": self.gruebler,
            "rod_length_mismatch_max_m": max(mism.values(), default=0.0),
            "rod_length_mismatch_m": mism,
            "lock_up": self.lock_up(),
            "steer_lock_deg": math.degrees(self.steer_lock),
            "handlebar_lock_deg": [
                math.degrees(float(self.phi[0])),
                math.degrees(float(self.phi[-1])),
            ],
            "steering_ratio": self.static["steering_ratio"],
            "steering_ratio_range": [
                float(np.min(g["steering_ratio"])),
                float(np.max(g["steering_ratio"])),
            ],
            "bump_steer_deg_per_10mm": _deg10(self.static["bump_steer"]),
            "bump_steer_peak_deg_per_10mm": _deg10(peak),
            "bump_steer_peak_at": {
                "phi_h_deg": math.degrees(float(self.phi[jp])),
                "delta_deg": math.degrees(float(g["delta"][ip, jp])),
                "travel_mm": float(self.travel[ip]) * 1e3,
            },
            "bump_steer_peak_straight_ahead_deg_per_10mm": _deg10(peak0),
            "trail_m": self.static["trail"],
            "caster_deg": math.degrees(self.static["caster"]),
            "caster_range_deg": math.degrees(self.range_over_travel("caster")),
            "trail_range_m": self.range_over_travel("trail"),
            "caster_range_grid_deg": math.degrees(float(np.ptp(g["caster"]))),
            "trail_range_grid_m": float(np.ptp(g["trail"])),
            "transmission_min_deg": trans,
            "tie_rod_force_N_per_Nm": {
                k[len("force[") : -1]: v for k, v in self.static.items() if k.startswith("force[")
            },
            "taylor": self.taylor,
            "curves": {
                "travel_m": clean(self.travel),
                "phi_h_deg": clean(np.degrees(self.phi)),
                "delta_vs_travel_deg": clean(np.degrees(g["delta"][:, j0])),
                "bump_steer_vs_travel_deg_per_10mm": clean(
                    np.degrees(g["bump_steer"][:, j0]) * 0.01
                ),
                "bump_steer_at_right_lock_vs_travel_deg_per_10mm": clean(
                    np.degrees(g["bump_steer"][:, 0]) * 0.01
                ),
                "bump_steer_at_left_lock_vs_travel_deg_per_10mm": clean(
                    np.degrees(g["bump_steer"][:, -1]) * 0.01
                ),
                "trail_vs_travel_m": clean(g["trail"][:, j0]),
                "caster_vs_travel_deg": clean(np.degrees(g["caster"][:, j0])),
                "delta_vs_phi_h_deg": clean(np.degrees(g["delta"][i0])),
                "steering_ratio_vs_phi_h": clean(g["steering_ratio"][i0]),
                "trail_vs_phi_h_m": clean(g["trail"][i0]),
                "caster_vs_phi_h_deg": clean(np.degrees(g["caster"][i0])),
            },
            "sources": self.geometry.sources if self.geometry else {},
        }

    def to_xarray(self):
        import xarray as xr

        mod = _module(self.layout)
        units = {**dict(mod.OUTPUT_UNITS), "psi": "rad", "theta_c": "rad", "s1": "m", "s2": "m"}
        units["mobility"] = "1"
        data = {}
        for k, v in self.grids.items():
            if k == "travel":  # the coordinate itself
                continue
            name = k.replace("[", "_").replace("]", "").replace("-", "_").replace(" ", "_")
            name = name.replace("(", "").replace(")", "")
            data[name] = (
                ("travel", "phi_h"),
                v,
                {
                    "units": units.get(k, "rad" if k.startswith("transmission") else "m"),
                    "long_name": k,
                },
            )
        ds = xr.Dataset(
            data,
            coords={
                "travel": (
                    "travel",
                    self.travel,
                    {"units": "m", "long_name": "front wheel travel, bump positive"},
                ),
                "phi_h": (
                    "phi_h",
                    self.phi,
                    {"units": "rad", "long_name": "handlebar angle, left positive"},
                ),
            },
            attrs={
                "title": f"icsus steering linkage {self.layout}",
                "loop_closure_residual_m": self.residual,
                "steer_lock_rad": self.steer_lock,
                "mobility": self.mobility,
                "mobility_static": self.mobility_static,
                "gruebler": self.gruebler,
            },
        )
        return ds


def _march(lk: Linkage, s: float, q: np.ndarray, phi_a: float, phi_b: float, substeps: int = 1):
    """Continue the closed loop from (phi_a, q) to phi_b at travel s in ``substeps`` steps.

    Returns (q, residual) at phi_b, or (None, phi reached) when a step leaves the assembly
    (Newton fails, the residual stays above 1e-9, or the body angles jump to another branch).
    """
    jump = 3.0 * abs(phi_b - phi_a) / substeps + 0.05
    reached = phi_a
    res = 0.0
    for k in range(1, substeps + 1):
        phi = phi_a + (phi_b - phi_a) * k / substeps
        qn, res = lk.solve(phi, s, q)
        if not np.all(np.isfinite(qn)) or res > 1e-9 or np.max(np.abs(qn - q)) > jump:
            return None, reached
        q, reached = qn, phi
    return q, res


def _close(lk: Linkage, s: float, q: np.ndarray, phi_a: float, phi_b: float):
    """:func:`_march` in one step, refined to 8 and then 64 steps where a step fails."""
    for n in (1, 8, 64):
        qn, r = _march(lk, s, q, phi_a, phi_b, n)
        if qn is not None:
            return qn, r
    return None, r


def _handlebar_lock(lk: Linkage, lock: float) -> tuple[float, float]:
    """Handlebar angles (rad) at which the wheel reaches -lock and +lock at static ride height."""
    step = 0.5 * DEG_RAD
    out = []
    for sign in (-1.0, 1.0):
        q, phi = np.zeros(lk.nq), 0.0
        while True:
            qn, r = _close(lk, 0.0, q, phi, phi + sign * step)
            if qn is None:
                _refuse_lock(lock, sign, phi, q[lk.idelta])
            if sign * qn[lk.idelta] >= lock:
                break
            q, phi = qn, phi + sign * step
            if abs(phi) > math.radians(89.0):
                _refuse_lock(lock, sign, phi, q[lk.idelta])
        a, b, qa = phi, phi + sign * step, q  # the wheel passes the lock between a and b
        for _ in range(60):  # bisection on delta(phi) - lock, each solve continued from qa
            mid = 0.5 * (a + b)
            qm, _ = _close(lk, 0.0, qa, a, mid)
            if sign * qm[lk.idelta] >= lock:
                b = mid
            else:
                a, qa = mid, qm
            if abs(b - a) < 1e-15:
                break
        out.append(b if abs(b - a) < 1e-13 else 0.5 * (a + b))
    return out[0], out[1]


def _refuse_lock(lock: float, sign: float, phi: float, delta: float) -> None:
    raise AssemblyError(
        f"steer_lock {math.degrees(lock):g} deg: the linkage cannot turn the wheel that far "
        f"{'left' if sign > 0 else 'right'} at static ride height: the loop stops closing at "
        f"handlebar {math.degrees(phi):+.1f} deg (wheel {math.degrees(delta):+.1f} deg)"
    )


def analyse(
    geom: SteeringGeometry,
    *,
    n_phi: int = 25,
    n_travel: int = 21,
    steer_lock: float | None = None,
) -> SteeringResult:
    """Solve the loop over the workspace, travel range x the steer range, by Newton with continuation.

    The steer range runs between the handlebar stops, where the wheel stands at -+ ``steer_lock``
    (rad; default the geometry's) at static ride height; the grid has ``n_phi`` handlebar angles
    (half each side of straight ahead, both stops included) and ``n_travel`` travel positions
    (static included). At every position the mobility is the number of coordinates minus the
    rank of the Jacobian of every rod's constraint.

    Raises
    ------
    AssemblyError
        A rod cannot close the loop at some position: the message names the rod, the position and
        the handlebar range where it closes at that travel. A steer lock the linkage cannot reach,
        or one at which a transmission angle falls below :data:`MIN_TRANSMISSION_DEG`.
    """
    lk = Linkage(geom)
    lock = float(geom.values["steer_lock"] if steer_lock is None else steer_lock)
    if not (math.isfinite(lock) and 0 < lock < math.pi / 2):
        raise ParameterError(f"steer_lock {math.degrees(lock):g} deg: must be between 0 and 90 deg")
    if n_phi < 3 or n_travel < 1:
        raise ParameterError("the grid needs n_phi >= 3 and n_travel >= 1")
    phi, travel, i0, j0 = _workspace(lk, lock, n_phi, n_travel)
    names = [*dict.fromkeys([*lk.mod.Q_NAMES, *lk.mod.OUTPUT_NAMES, *lk.mod.RATIO_NAMES])]
    grids = {n: np.full((len(travel), len(phi)), np.nan) for n in names}
    grids["mobility"] = np.zeros((len(travel), len(phi)), dtype=int)
    worst = 0.0
    qcol: dict[int, np.ndarray] = {}
    for i in [*range(i0, len(travel)), *range(i0 - 1, -1, -1)]:
        prev_i = i - 1 if i > i0 else i + 1
        if i == i0:
            q_start, r = lk.solve(0.0, 0.0, np.zeros(lk.nq))
        else:  # straight ahead, continued in travel from the neighbouring row
            q_start = _close_travel(lk, qcol[prev_i], travel[prev_i], travel[i])
        qcol[i] = q_start
        worst = _sweep_steer(lk, grids, phi, travel, i, j0, q_start, worst)
    _check_transmission(lk, grids, phi, travel, lock)
    static = {k: float(grids[k][i0, j0]) for k in names}
    # the mobility at static, from the static configuration itself (exact symmetry there)
    mob0 = lk.mobility(np.zeros(lk.nq), 0.0, 0.0)[0]
    return SteeringResult(
        layout=geom.layout,
        phi=phi,
        travel=travel,
        grids=grids,
        static=static,
        taylor=lk.taylor(),
        residual=worst,
        steer_lock=lock,
        gruebler=int(lk.mod.GRUEBLER),
        mobility_static=int(mob0),
        geometry=geom,
    )


def _workspace(
    lk: Linkage, lock: float, n_phi: int, n_travel: int
) -> tuple[np.ndarray, np.ndarray, int, int]:
    """The handlebar angles between the stops (straight ahead among them), the travels (static
    among them) and the indices of straight ahead and of static."""
    v = lk.geom.values
    phi_r, phi_l = _handlebar_lock(lk, lock)
    m = max(1, n_phi // 2)
    phi = np.r_[np.linspace(phi_r, 0.0, m + 1)[:-1], np.linspace(0.0, phi_l, m + 1)]
    travel = np.linspace(-v["travel_droop"], v["travel_bump"], n_travel)
    if not np.any(travel == 0.0):
        travel = np.sort(np.r_[travel, 0.0])
    return phi, travel, int(np.flatnonzero(travel == 0.0)[0]), m


def _sweep_steer(
    lk: Linkage,
    grids: dict[str, np.ndarray],
    phi: np.ndarray,
    travel: np.ndarray,
    i: int,
    j0: int,
    q_start: np.ndarray,
    worst: float,
) -> float:
    """Fill row ``i`` of ``grids`` in place, continued in steer from straight ahead (``q_start``)
    to each stop; returns ``worst``, raised to the row's largest loop residual."""
    for js in (range(j0, len(phi)), range(j0, -1, -1)):
        q, phi_prev = q_start, 0.0
        for j in js:
            if j == j0:
                qn, res = q_start, float(np.max(np.abs(lk.residuals(q_start, 0.0, travel[i]))))
            else:
                qn, res = _close(lk, travel[i], q, phi_prev, phi[j])
            if qn is None:
                _refuse(lk, phi[j], travel[i], q, phi_prev)
            q, phi_prev = qn, phi[j]
            worst = max(worst, res)
            for k, val in lk.evaluate(qn, phi[j], travel[i]).items():
                grids[k][i, j] = val
            for k, val in zip(lk.mod.Q_NAMES, qn, strict=False):
                grids[k][i, j] = val
            grids["mobility"][i, j] = lk.mobility(qn, phi[j], travel[i])[0]
    return worst


def _close_travel(lk: Linkage, q: np.ndarray, s_a: float, s_b: float) -> np.ndarray:
    """Straight ahead, continue the closed loop in travel from s_a to s_b (refined on failure)."""
    for n in (1, 8, 64):
        qq, ok = q, True
        for k in range(1, n + 1):
            s = s_a + (s_b - s_a) * k / n
            qn, res = lk.solve(0.0, s, qq)
            if not np.all(np.isfinite(qn)) or res > 1e-9 or np.max(np.abs(qn - qq)) > 0.2:
                ok = False
                break
            qq = qn
        if ok:
            return qq
    _refuse_travel(lk, s_a, s_b, q)
    raise AssertionError("unreachable")


def _worst_rod(lk: Linkage, phi: float, s: float, q_last: np.ndarray) -> str:
    """The rod with the largest residual where Newton, started from ``q_last``, gave up."""
    qn, _ = lk.solve(phi, s, q_last)
    r = np.abs(lk.residuals(qn, phi, s))
    if not np.any(np.isfinite(r)):
        r = np.abs(lk.residuals(q_last, phi, s))
    return lk.mod.CLOSED_RODS[int(np.nanargmax(np.where(np.isfinite(r), r, -1.0)))][0]


def _refuse(lk: Linkage, phi: float, s: float, q_last: np.ndarray, phi_last: float) -> None:
    """Raise the one-line AssemblyError for handlebar ``phi``, travel ``s``.

    The range named is the handlebar range, on the same side of straight ahead, over which the
    loop closes at this travel (fine continuation from straight ahead): it ends short of ``phi``.
    """
    rod = _worst_rod(lk, phi, s, q_last)
    lo, hi = _closing_range(lk, s, phi)
    held = f"at this travel it closes for handlebar {math.degrees(lo):+.2f}..{math.degrees(hi):+.2f} deg"
    raise AssemblyError(
        f"steering rod {rod!r} cannot close the loop at handlebar {math.degrees(phi):+.1f} deg, "
        f"travel {s * 1e3:+.1f} mm (rod too short or too long there); {held}"
    )


def _refuse_travel(lk: Linkage, s_a: float, s_b: float, q: np.ndarray) -> None:
    rod = _worst_rod(lk, 0.0, s_b, q)
    lo, hi = s_a, s_a  # the travel range that closes straight ahead, continued from static
    for sign in (-1.0, 1.0):
        qq, s = np.zeros(lk.nq), 0.0
        while True:
            sn = s + sign * 0.5e-3
            qn, res = lk.solve(0.0, sn, qq)
            if not np.all(np.isfinite(qn)) or res > 1e-9 or np.max(np.abs(qn - qq)) > 0.2:
                break
            qq, s = qn, sn
            if (sign > 0 and s >= s_b) or (sign < 0 and s <= s_b) or abs(s) > 1.0:
                break
        lo, hi = (s, hi) if sign < 0 else (lo, s)
    raise AssemblyError(
        f"steering rod {rod!r} cannot close the loop straight ahead at travel {s_b * 1e3:+.1f} mm "
        f"(rod too short or too long there); straight ahead it closes for travel "
        f"{lo * 1e3:+.1f}..{hi * 1e3:+.1f} mm"
    )


def _closing_range(lk: Linkage, s: float, phi_fail: float, step: float = 0.05 * DEG_RAD):
    """The handlebar range (rad) about straight ahead where the loop closes at travel s.

    Continued from straight ahead in fine steps on each side; on the side of ``phi_fail`` the
    range ends at the last closed angle before ``phi_fail``, so it never contains it.
    """
    q0, r0 = lk.solve(0.0, s, np.zeros(lk.nq))
    if not (np.all(np.isfinite(q0)) and r0 < 1e-9):
        return 0.0, 0.0
    ends = []
    for sign in (-1.0, 1.0):
        q, last = q0, 0.0
        limit = abs(phi_fail) if sign * phi_fail > 0 else math.radians(89.0)
        while abs(last) + step < limit:
            qn, _ = _march(lk, s, q, last, last + sign * step, 1)
            if qn is None:
                break
            q, last = qn, last + sign * step
        ends.append(last)
    return ends[0], ends[1]


def _check_transmission(lk: Linkage, grids, phi, travel, lock: float) -> None:
    """Refuse a steer lock at which a transmission angle falls below MIN_TRANSMISSION_DEG."""
    j0 = int(np.argmin(np.abs(phi)))
    i0 = int(np.argmin(np.abs(travel)))
    worst = None
    for name in lk.transmission_names():
        mu = np.degrees(grids[name])
        if np.min(mu) < MIN_TRANSMISSION_DEG:
            i, j = np.unravel_index(int(np.argmin(mu)), mu.shape)
            if worst is None or mu[i, j] < worst[1]:
                worst = (name[len("transmission[") : -1], float(mu[i, j]), i, j)
    if worst is None:
        return
    # the largest admissible lock: on each side, the first handlebar angle (from straight
    # ahead) at which some row falls below the limit, read as the wheel angle at static travel
    ok_lock = math.inf
    for js in (range(j0, len(phi)), range(j0, -1, -1)):
        for j in js:
            mu = min(float(np.min(np.degrees(grids[n][:, j]))) for n in lk.transmission_names())
            if mu < MIN_TRANSMISSION_DEG:
                prev = j - 1 if j > j0 else j + 1
                ok_lock = min(ok_lock, abs(float(grids["delta"][i0, prev])))
                break
    rod, mu, i, j = worst
    raise AssemblyError(
        f"steer_lock {math.degrees(lock):g} deg is beyond the transmission-angle limit: rod "
        f"{rod!r} meets its arm at {mu:.1f} deg at handlebar {math.degrees(phi[j]):+.1f} deg, travel "
        f"{travel[i] * 1e3:+.1f} mm (limit {MIN_TRANSMISSION_DEG:g} deg); this linkage keeps "
        f"every transmission angle above the limit up to a lock of about {math.degrees(ok_lock):.1f} deg"
    )


# ---------------------------------------------------------------- optimization


@dataclass
class BumpSteerOptimum:
    """IPOPT's answer for the bump-steer problem over travel x steer, and its first-order check.

    Peaks are |d delta / d travel| in rad per m over the analysis grid of :func:`analyse`
    (default size), which is finer than the NLP's samples.
    """

    layout: str
    design: dict[str, float]
    start: dict[str, float]
    boxes: dict[str, tuple[float, float]]
    box: float
    peak_start: float
    peak_start_straight: float
    peak: float
    peak_straight: float
    ratio_target: float
    ratio: float
    ratio_tol: float
    ratio_band: float
    ratio_range: tuple[float, float]
    caster_bound: float  # rad
    trail_bound: float  # m
    caster_range: float  # rad, over the travel straight ahead, at the optimum
    trail_range: float  # m
    mobility: int
    active: list[dict]
    larger_box: dict | None
    status: str
    success: bool
    iterations: int
    stationarity: float
    complementarity: float
    primal_infeasibility: float
    result: SteeringResult | None = None  # the optimum analysed on the full grid

    @property
    def improvement(self) -> float:
        """Peak bump steer before over after (> 1 is better)."""
        return self.peak_start / self.peak if self.peak > 0 else math.inf

    @property
    def on_box(self) -> list[str]:
        """The free coordinates whose packaging-box bound is active."""
        return [a["name"] for a in self.active if a["kind"] == "box"]

    def record(self) -> dict:
        return {
            "layout": self.layout,
            "design_m": self.design,
            "start_m": self.start,
            "boxes_m": {k: list(v) for k, v in self.boxes.items()},
            "box_m": self.box,
            "bump_steer_peak_start_deg_per_10mm": _deg10(self.peak_start),
            "bump_steer_peak_start_straight_ahead_deg_per_10mm": _deg10(self.peak_start_straight),
            "bump_steer_peak_deg_per_10mm": _deg10(self.peak),
            "bump_steer_peak_straight_ahead_deg_per_10mm": _deg10(self.peak_straight),
            "improvement_factor": self.improvement,
            "steering_ratio_target": self.ratio_target,
            "steering_ratio": self.ratio,
            "steering_ratio_tolerance": self.ratio_tol,
            "steering_ratio_band": self.ratio_band,
            "steering_ratio_range": list(self.ratio_range),
            "caster_bound_deg": math.degrees(self.caster_bound),
            "trail_bound_m": self.trail_bound,
            "caster_range_deg": math.degrees(self.caster_range),
            "trail_range_m": self.trail_range,
            "mobility": self.mobility,
            "active_bounds": self.active,
            "on_box": self.on_box,
            "larger_box": self.larger_box,
            "ipopt_status": self.status,
            "success": self.success,
            "iterations": self.iterations,
            "kkt": {
                "stationarity": self.stationarity,
                "complementarity": self.complementarity,
                "primal_infeasibility": self.primal_infeasibility,
            },
        }

    def summary(self) -> str:
        lines = [
            f"IPOPT: {self.status} after {self.iterations} iterations (layout {self.layout})",
            f"peak bump steer over travel x steer {_deg10(self.peak):.4g} deg/10 mm (start "
            f"{_deg10(self.peak_start):.4g}): improved by a factor {self.improvement:.3g}; "
            f"straight ahead {_deg10(self.peak_straight):.4g} (start {_deg10(self.peak_start_straight):.4g})",
            f"steering ratio {self.ratio:.4f} at static (target {self.ratio_target:.4f} within "
            f"{self.ratio_tol:.0e} relative), {self.ratio_range[0]:.3f}..{self.ratio_range[1]:.3f} "
            f"over travel x steer (band +-{self.ratio_band:.0%})",
            f"mobility {self.mobility}; over the travel caster varies by "
            f"{math.degrees(self.caster_range):.3f} deg (bound {math.degrees(self.caster_bound):g}), "
            f"trail by {self.trail_range * 1e3:.2f} mm (bound {self.trail_bound * 1e3:g})",
            "design (start -> optimum, box):",
            *(
                f"  {k} = {self.start[k]:+.4f} -> {v:+.4f} m  [{self.boxes[k][0]:+.3f}, {self.boxes[k][1]:+.3f}]"
                for k, v in self.design.items()
            ),
            "active at the optimum: "
            + (
                ", ".join(a["text"] for a in self.active) if self.active else "nothing but the peak"
            ),
        ]
        if self.larger_box and "error" in self.larger_box:
            lines.append(
                f"the optimum sits on the packaging box ({', '.join(self.on_box)}); in a box of "
                f"+-{self.larger_box['box_m']:g} m: {self.larger_box['error']}"
            )
        elif self.larger_box:
            lb = self.larger_box
            lines.append(
                f"the optimum sits on the packaging box ({', '.join(self.on_box)}): a box of "
                f"+-{lb['box_m']:g} m gives {lb['bump_steer_peak_deg_per_10mm']:.4g} deg/10 mm "
                f"({lb['gain']:+.0%})"
            )
        lines.append(
            f"KKT: stationarity {self.stationarity:.2e}, complementarity "
            f"{self.complementarity:.2e}, primal infeasibility {self.primal_infeasibility:.2e}"
        )
        return "\n".join(lines)


#: What the optimizer moves by default: the handlebar lever's joint and the hub carrier arm's
#: joint (the rod ends that set the bump steer of each stage), in three dimensions: in side
#: view alone the peak over the steer range stays near 1.5 times the straight-ahead one.
FREE_POINTS = ("b_x", "b_y", "b_z", "f_x", "f_y", "f_z")
#: Default bounds of the optimum: caster and trail variation over the travel, straight ahead.
CASTER_BOUND_DEG = 0.5
TRAIL_BOUND_M = 0.005
#: Default steering-ratio band over the whole travel x steer grid, relative to the target.
RATIO_BAND = 0.2


def _nlp_sample_function(lk: Linkage, free: list[str]) -> ca.Function:
    """(q, u, p) -> closure; bump steer; ratio; delta; caster; trail; transmission angles."""
    mod = lk.mod
    qx, ux, px = ca.SX.sym("q", lk.nq), ca.SX.sym("u", 2), ca.SX.sym("p", len(lk.p))
    rat = mod.ratios()(qx, ux, px)
    out = mod.outputs()(qx, ux, px)
    on = list(mod.OUTPUT_NAMES)
    rn = list(mod.RATIO_NAMES)
    trans = [out[on.index(n)] for n in lk.transmission_names()]
    expr = ca.vertcat(
        mod.closure()(qx, ux, px),
        rat[rn.index("bump_steer")],
        rat[rn.index("steering_ratio")],
        qx[lk.idelta],
        out[on.index("caster")],
        out[on.index("trail")],
        *trans,
    )
    return ca.Function("sample", [qx, ux, px], [expr])


def optimize_bump_steer(
    geom: SteeringGeometry,
    *,
    free: Sequence[str] | None = None,
    box: float = 0.08,
    ratio_target: float | None = None,
    ratio_tol: float = 1e-4,
    ratio_band: float = RATIO_BAND,
    caster_bound: float = math.radians(CASTER_BOUND_DEG),
    trail_bound: float = TRAIL_BOUND_M,
    n_travel: int = 7,
    n_phi: int = 9,
    larger_box: float | None = 2.0,
    tol: float = 1e-9,
) -> BumpSteerOptimum:
    """Minimize the peak |bump steer| over the whole travel x steer range with IPOPT (nlpsol).

    Decision variables: attachment coordinates ``free`` (default :data:`FREE_POINTS`) inside a
    packaging box of +-``box`` m about their start; at every sample of the NLP's grid
    (``n_travel`` travel positions x ``n_phi`` handlebar angles between the stops) the body
    angles, closed by equality constraints; the handlebar stops, placed so that the wheel
    reaches +-steer_lock at static ride height; an epigraph variable for the peak. Constraints:
    mobility (the layout must be mobile: an over-constrained one is refused), the steering
    ratio at static within ``ratio_tol`` of ``ratio_target`` (default the start's) and within
    +-``ratio_band`` of it over the grid, the caster and trail variation over the travel
    (straight ahead) within ``caster_bound`` (rad) and ``trail_bound`` (m), every transmission
    angle above :data:`MIN_TRANSMISSION_DEG`. The figures reported are those of :func:`analyse`
    on its full grid. When a box bound is active the problem is solved again in a box
    ``larger_box`` times as large, to say what the box costs.

    Raises
    ------
    ParameterError
        Unknown free coordinates, bad bounds, an over-constrained layout, or a caster or trail
        bound that the layout cannot meet (its kingpin rides on the swingarm).
    SimulationError
        IPOPT fails.
    """
    _check_optimizer_bounds(box, ratio_band, trail_bound, caster_bound, ratio_tol)
    lk = Linkage(geom)
    names = list(lk.mod.PARAMETER_NAMES)
    free = list(free or FREE_POINTS)
    for n in free:
        if n not in names or n in SHARED:
            raise ParameterError(f"--free {n!r}: not a point of layout {geom.layout}")
    start = analyse(geom)
    _check_start(lk, start, geom.layout, caster_bound, trail_bound)
    target = float(start.static["steering_ratio"] if ratio_target is None else ratio_target)
    if not (math.isfinite(target) and target > 0):
        raise ParameterError(f"--ratio {target!r}: must be a positive number")
    x0 = np.array([geom.values[n] for n in free])
    pb = _Problem(
        free, x0, target, ratio_tol, ratio_band, caster_bound, trail_bound, n_travel, n_phi, tol
    )
    sol = _solve_bump_steer(lk, geom, pb, box, start=None)
    after = analyse(geom.with_values(**sol["design"]))
    bigger = None
    if larger_box and any(a["kind"] == "box" for a in sol["active"]):
        bigger = _larger_box(lk, geom, pb, box * larger_box, sol, after)
    return _optimum(geom, pb, box, start, after, sol, bigger)


@dataclass(frozen=True)
class _Problem:
    """The settings of the bump-steer NLP of :func:`optimize_bump_steer`, its box apart."""

    free: list[str]  # the free attachment coordinates
    x0: np.ndarray  # their start values [m]
    target: float  # the static steering ratio's target
    ratio_tol: float
    ratio_band: float
    caster_bound: float  # rad
    trail_bound: float  # m
    n_travel: int
    n_phi: int
    tol: float  # IPOPT's


def _check_optimizer_bounds(
    box: float, ratio_band: float, trail_bound: float, caster_bound: float, ratio_tol: float
) -> None:
    """Raise :class:`ParameterError` when a bound of :func:`optimize_bump_steer` is not usable."""
    for name, val in (("box", box), ("ratio_band", ratio_band), ("trail_bound", trail_bound)):
        if not (math.isfinite(val) and val > 0):
            raise ParameterError(f"{name} {val!r}: must be a positive number")
    if not (math.isfinite(caster_bound) and caster_bound > 0):
        raise ParameterError(f"caster bound {math.degrees(caster_bound)!r} deg: must be positive")
    if not (math.isfinite(ratio_tol) and 0 < ratio_tol < 1):
        raise ParameterError(f"ratio_tol {ratio_tol!r}: must be between 0 and 1")


def _check_start(
    lk: Linkage, start: SteeringResult, layout: str, caster_bound: float, trail_bound: float
) -> None:
    """Raise :class:`ParameterError` when the start locks, or when its kingpin rides on the
    swingarm and the caster or trail bound is below what the arm alone varies."""
    if start.mobility < 2:
        lu = start.lock_up() or {}
        raise ParameterError(
            f"--optimize: layout {layout} locks (mobility {start.mobility}, Kutzbach-Gruebler "
            f"{start.gruebler}: rod {lu.get('rod')!r} would have to change length by up to "
            f"{abs(lu.get('rod_length_mismatch_m', 0.0)) * 1e3:.1f} mm); the optimum must steer and "
            "ride: optimize a mobile layout (relay-rod, slider-pair, parallelogram)"
        )
    c0 = start.range_over_travel("caster")
    if lk.mod.CARRIER == "arm" and c0 > caster_bound:
        raise ParameterError(
            f"caster bound {math.degrees(caster_bound):g} deg: on layout {layout} the kingpin "
            f"rides on the swingarm, so caster follows the arm by {math.degrees(c0):.1f} deg over "
            "the travel whatever the linkage points; use the parallelogram layout or a larger bound"
        )
    t0 = start.range_over_travel("trail")
    if lk.mod.CARRIER == "arm" and t0 > trail_bound:
        raise ParameterError(
            f"trail bound {trail_bound * 1e3:g} mm: on layout {layout} the kingpin rides on "
            f"the swingarm, so trail changes by {t0 * 1e3:.0f} mm over the travel with the arm's "
            "caster, which no linkage point changes; use the parallelogram layout or a larger bound"
        )


def _larger_box(
    lk: Linkage, geom: SteeringGeometry, pb: _Problem, box: float, sol: dict, after: SteeringResult
) -> dict:
    """The optimum in the larger ``box``, warm-started from ``sol``: its design, peak and gain
    over ``after`` (the optimum in the box asked for), or the error that stopped it."""
    try:
        sol2 = _solve_bump_steer(lk, geom, pb, box, start=sol)
        res2 = analyse(geom.with_values(**sol2["design"]))
        p2 = res2.bump_steer_peak()[0]
        p1 = after.bump_steer_peak()[0]
        return {
            "box_m": box,
            "design_m": sol2["design"],
            "bump_steer_peak_deg_per_10mm": _deg10(p2),
            "gain": (p2 - p1) / p1 if p1 > 0 else 0.0,
            "ipopt_status": sol2["stats"]["status"],
        }
    except IcsusError as err:  # a larger box that does not assemble is a finding too
        return {"box_m": box, "error": str(err)}


def _optimum(
    geom: SteeringGeometry,
    pb: _Problem,
    box: float,
    start: SteeringResult,
    after: SteeringResult,
    sol: dict,
    bigger: dict | None,
) -> BumpSteerOptimum:
    """The optimum's record: the start's and the optimum's figures (``after``), the solve's."""
    x0, free, st_ = pb.x0, pb.free, sol["stats"]
    rng = after.grids["steering_ratio"]
    return BumpSteerOptimum(
        layout=geom.layout,
        design=sol["design"],
        start={n: float(x0[i]) for i, n in enumerate(free)},
        boxes={n: (float(x0[i] - box), float(x0[i] + box)) for i, n in enumerate(free)},
        box=box,
        peak_start=start.bump_steer_peak()[0],
        peak_start_straight=start.bump_steer_peak(straight_ahead=True)[0],
        peak=after.bump_steer_peak()[0],
        peak_straight=after.bump_steer_peak(straight_ahead=True)[0],
        ratio_target=pb.target,
        ratio=after.static["steering_ratio"],
        ratio_tol=pb.ratio_tol,
        ratio_band=pb.ratio_band,
        ratio_range=(float(np.min(rng)), float(np.max(rng))),
        caster_bound=pb.caster_bound,
        trail_bound=pb.trail_bound,
        caster_range=after.range_over_travel("caster"),
        trail_range=after.range_over_travel("trail"),
        mobility=after.mobility,
        active=sol["active"],
        larger_box=bigger,
        status=st_["status"],
        success=st_["success"],
        iterations=st_["iterations"],
        stationarity=st_["kkt"][0],
        complementarity=st_["kkt"][1],
        primal_infeasibility=st_["kkt"][2],
        result=after,
    )


def _solve_bump_steer(
    lk: Linkage, geom: SteeringGeometry, pb: _Problem, box: float, start: dict | None
) -> dict:
    """One IPOPT solve of the bump-steer NLP in a box of +-box about x0 (see optimize_bump_steer),
    warm-started from the closed linkage of ``start``'s design (None: of ``geom``)."""
    free = pb.free
    lo, hi = pb.x0 - box, pb.x0 + box
    g0 = geom if start is None else geom.with_values(**start["design"])
    grid = analyse(
        g0, n_phi=pb.n_phi, n_travel=pb.n_travel
    )  # the NLP's samples, closed, as its start
    scale = 1.0 / max(grid.bump_steer_peak()[0], 1e-3)
    w, t, rows = _nlp_variables(lk, free, lo, hi, grid)
    g, lbg, ubg = _nlp_constraints(lk, geom, pb, grid, t, rows, scale)
    G = ca.vertcat(*g)
    w0, lbw, ubw = _nlp_start(lk, free, g0, grid, lo, hi, scale)
    opts = {
        "ipopt.tol": pb.tol,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.max_iter": 300,
        "print_time": False,
    }
    solver = ca.nlpsol("bump_steer", "ipopt", {"x": w, "f": t, "g": G}, opts)
    lbg_a, ubg_a = np.array(lbg, dtype=float), np.array(ubg, dtype=float)
    sol = solver(x0=w0, lbx=lbw, ubx=ubw, lbg=lbg_a, ubg=ubg_a)
    st = solver.stats()
    status = st.get("return_status", "?")
    if status in ("Infeasible_Problem_Detected", "Restoration_Failed", "Invalid_Number_Detected"):
        raise SimulationError(
            f"IPOPT failed on the bump-steer problem: {status} (the bounds on ratio, caster, "
            "trail, transmission and box admit no closed linkage; widen one)"
        )
    wopt = np.array(sol["x"]).ravel()
    lam_g = np.array(sol["lam_g"]).ravel()
    lam_x = np.array(sol["lam_x"]).ravel()
    from .optimize import kkt_check

    kkt = kkt_check(t, w, G, wopt, lam_g, lam_x, (lbw, ubw), (lbg_a, ubg_a))
    zopt = np.clip(wopt[: len(free)], 0.0, 1.0)
    design = {n: float(lo[i] + (hi[i] - lo[i]) * zopt[i]) for i, n in enumerate(free)}
    # which bounds and constraints hold the optimum (at their bound, with a multiplier)
    active = _active_box(free, zopt, lo, hi)
    active += _active_constraints(lk, pb, g, kkt[3], (lbg_a, ubg_a), lam_g)
    return {
        "design": design,
        "active": active,
        "stats": {
            "status": status,
            "success": bool(st.get("success", False)),
            "iterations": int(st.get("iter_count", -1)),
            "kkt": kkt[:3],
            "objective": float(sol["f"]) / scale,
        },
    }


def _nlp_variables(
    lk: Linkage, free: list[str], lo: np.ndarray, hi: np.ndarray, grid: SteeringResult
) -> tuple[ca.MX, ca.MX, dict[str, ca.MX]]:
    """The NLP's variables ``w`` (the free points scaled to the box, every sample's body angles,
    the handlebar stops, the epigraph ``t``, the caster's and the trail's minimum and maximum),
    ``t``, and the samples' outputs by name (rows over the samples, sample n = i * npf + j)."""
    names = list(lk.mod.PARAMETER_NAMES)
    nt, npf = grid.grids["delta"].shape
    j0 = grid.j0
    m = j0
    frac = np.r_[np.linspace(1.0, 0.0, m + 1)[:-1], np.linspace(0.0, 1.0, m + 1)]
    right = np.arange(npf) < j0
    a1 = np.array([lk.a1_of_travel(s) for s in grid.travel])
    N = nt * npf
    sample = _nlp_sample_function(lk, free).map(N)
    ntr = len(lk.transmission_names())
    z = ca.MX.sym("z", len(free))
    x = lo + (hi - lo) * z
    idx = {n: free.index(n) for n in free}
    p = ca.vertcat(*[x[idx[n]] if n in idx else float(lk.p[i]) for i, n in enumerate(names)])
    Q = ca.MX.sym("Q", lk.nq, N)  # sample n = i * npf + j
    ph = ca.MX.sym("phi_stops", 2)  # right (negative) and left handlebar stops
    t = ca.MX.sym("t")
    cm = ca.MX.sym("caster_minmax", 2)
    tm = ca.MX.sym("trail_minmax", 2)
    phis = ca.vertcat(*[frac[j] * (ph[0] if right[j] else ph[1]) for j in range(npf)])
    U = ca.vertcat(
        ca.repmat(ca.reshape(phis, 1, npf), 1, nt),
        ca.DM(np.repeat(a1, npf)).T,
    )
    S = sample(Q, U, ca.repmat(p, 1, N))
    nq = lk.nq
    rows = {
        "closure": S[:nq, :],
        "bump": S[nq, :],
        "ratio": S[nq + 1, :],
        "delta": S[nq + 2, :],
        "caster": S[nq + 3, :],
        "trail": S[nq + 4, :],
        "transmission": S[nq + 5 : nq + 5 + ntr, :],
        "caster_minmax": cm,
        "trail_minmax": tm,
    }
    return ca.vertcat(z, ca.vec(Q), ph, t, cm, tm), t, rows


def _nlp_constraints(
    lk: Linkage,
    geom: SteeringGeometry,
    pb: _Problem,
    grid: SteeringResult,
    t: ca.MX,
    rows: dict[str, ca.MX],
    scale: float,
) -> tuple[list[ca.MX], list[float], list[float]]:
    """The NLP's constraints, one part each (the order :func:`_active_constraints` reads), and
    their lower and upper bounds."""
    nt, npf = grid.grids["delta"].shape
    i0, j0 = grid.i0, grid.j0
    bump, ratio, delta = rows["bump"], rows["ratio"], rows["delta"]
    cm, tm = rows["caster_minmax"], rows["trail_minmax"]
    straight = [i * npf + j0 for i in range(nt)]
    g, lbg, ubg = [], [], []

    def add(expr, lower, upper):
        g.append(ca.vec(expr))
        n = expr.numel()
        lbg.extend([lower] * n)
        ubg.extend([upper] * n)

    add(rows["closure"], 0.0, 0.0)
    add(t - bump * scale, 0.0, ca.inf)
    add(t + bump * scale, 0.0, ca.inf)
    add(ratio / pb.target - 1.0, -pb.ratio_band, pb.ratio_band)
    add(ratio[i0 * npf + j0] / pb.target - 1.0, -pb.ratio_tol, pb.ratio_tol)
    lock = float(geom.values["steer_lock"])
    add(delta[i0 * npf + 0] + lock, 0.0, 0.0)
    add(delta[i0 * npf + npf - 1] - lock, 0.0, 0.0)
    cs = ca.horzcat(*[rows["caster"][k] for k in straight])
    ts = ca.horzcat(*[rows["trail"][k] for k in straight])
    add((cs - cm[0]) / pb.caster_bound, 0.0, ca.inf)
    add((cm[1] - cs) / pb.caster_bound, 0.0, ca.inf)
    add((cm[1] - cm[0]) / pb.caster_bound, -ca.inf, 1.0)
    add((ts - tm[0]) / pb.trail_bound, 0.0, ca.inf)
    add((tm[1] - ts) / pb.trail_bound, 0.0, ca.inf)
    add((tm[1] - tm[0]) / pb.trail_bound, -ca.inf, 1.0)
    mu_min = math.radians(MIN_TRANSMISSION_DEG)
    if lk.transmission_names():
        add(rows["transmission"] - mu_min, 0.0, ca.inf)
    return g, lbg, ubg


def _nlp_start(
    lk: Linkage,
    free: list[str],
    g0: SteeringGeometry,
    grid: SteeringResult,
    lo: np.ndarray,
    hi: np.ndarray,
    scale: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The NLP's start (``g0``'s design and its closed ``grid``) and the variables' bounds."""
    nt, npf = grid.grids["delta"].shape
    j0 = grid.j0
    q_start = np.stack([grid.grids[n] for n in lk.mod.Q_NAMES])  # (nq, nt, npf)
    q_start = q_start.reshape(lk.nq, nt * npf)
    zs = np.clip((np.array([g0.values[n] for n in free]) - lo) / (hi - lo), 0.0, 1.0)
    cst = np.array([grid.grids["caster"][i, j0] for i in range(nt)])
    tst = np.array([grid.grids["trail"][i, j0] for i in range(nt)])
    w0 = np.r_[
        zs,
        q_start.ravel(order="F"),
        grid.phi[0],
        grid.phi[-1],
        grid.bump_steer_peak()[0] * scale * 1.01,
        cst.min(),
        cst.max(),
        tst.min(),
        tst.max(),
    ]
    big = np.inf
    lbw = np.r_[
        np.zeros(len(free)),
        q_start.ravel(order="F") - 0.6,
        -math.radians(89.0),
        0.0,
        0.0,
        -big,
        -big,
        -big,
        -big,
    ]
    ubw = np.r_[
        np.ones(len(free)),
        q_start.ravel(order="F") + 0.6,
        0.0,
        math.radians(89.0),
        big,
        big,
        big,
        big,
        big,
    ]
    return w0, lbw, ubw


def _active_box(free: list[str], zopt: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> list[dict]:
    """The free points on a bound of their box at the optimum (``zopt``: scaled to the box)."""
    active = []
    for i, n in enumerate(free):
        for side, at in (("lower", zopt[i] < 1e-6), ("upper", zopt[i] > 1 - 1e-6)):
            if at:
                active.append(
                    {
                        "kind": "box",
                        "name": n,
                        "side": side,
                        "text": f"{n} on its {side} box bound ({(lo if side == 'lower' else hi)[i]:+.4f} m)",
                    }
                )
    return active


def _active_constraints(
    lk: Linkage,
    pb: _Problem,
    g: list[ca.MX],
    gv: np.ndarray,
    bounds: tuple[np.ndarray, np.ndarray],
    lam_g: np.ndarray,
) -> list[dict]:
    """The constraints that hold the optimum: at their bound (``gv``: their values), with a
    multiplier; ``g`` is :func:`_nlp_constraints`'s parts, in its order."""
    lbg_a, ubg_a = bounds
    k = 0
    sections = []
    for part in g:
        sections.append((k, k + part.numel()))
        k += part.numel()

    def near(sec, tol_rel=1e-6):
        a, b = sections[sec]
        v, lo_, hi_, lam = gv[a:b], lbg_a[a:b], ubg_a[a:b], lam_g[a:b]
        span = np.maximum(1.0, np.abs(hi_ - lo_))
        low = np.isfinite(lo_) & (np.abs(v - lo_) < tol_rel * np.where(np.isfinite(span), span, 1))
        high = np.isfinite(hi_) & (np.abs(hi_ - v) < tol_rel * np.where(np.isfinite(span), span, 1))
        return (low | high) & (np.abs(lam) > 1e-9)

    active = []
    if np.any(near(3)):
        active.append(
            {
                "kind": "ratio band",
                "name": "steering_ratio",
                "samples": int(np.sum(near(3))),
                "text": f"the steering-ratio band +-{pb.ratio_band:.0%} (at {int(np.sum(near(3)))} of the samples)",
            }
        )
    if np.any(near(4)):
        active.append(
            {
                "kind": "ratio",
                "name": "steering_ratio",
                "text": "the static steering ratio's tolerance",
            }
        )
    if np.any(near(9)):
        active.append({"kind": "caster", "name": "caster", "text": "the caster variation bound"})
    if np.any(near(12)):
        active.append({"kind": "trail", "name": "trail", "text": "the trail variation bound"})
    if lk.transmission_names() and np.any(near(13)):
        active.append(
            {
                "kind": "transmission",
                "name": "transmission",
                "text": f"the {MIN_TRANSMISSION_DEG:g} deg transmission-angle limit",
            }
        )
    return active
