"""Hub-centre steering linkage (thesis §6): exact closure, ratios, bump steer, trail, caster, optimization."""

from __future__ import annotations

import math
import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from typing import Any

import casadi as ca
import numpy as np

from .errors import IcsusError, ParameterError, SimulationError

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
    "plot_linkage",
    "plot_curves",
]

LAYOUTS = ("four-rod", "single-rod")
SHARED = ("l1", "alpha1", "rho1")  # from the suspension parameter set
#: The analysed range of the linkage is the suspension's front wheel travel (icsus.params
#: bump1, droop1): the generated range name -> the suspension key.
_TRAVEL_OF_RANGE = {"travel_bump": "bump1", "travel_droop": "droop1"}
DEG_RAD = math.pi / 180.0
LOCK_DEG = 5.0  # transmission angle below which a position counts as locking
CLOSURE_TOL = 1e-12  # m


class AssemblyError(IcsusError):
    """A steering geometry whose tie rods cannot close the loop somewhere in the workspace."""


def _module(layout: str):
    if layout not in LAYOUTS:
        raise ParameterError(f"unknown steering layout {layout!r}; available: {', '.join(LAYOUTS)}")
    from .model import generated_module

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
        from .params import quantity_to_si

        out = quantity_to_si(name, value, unit, where)
    else:
        out = float(value)
    if not math.isfinite(out):
        raise ParameterError(f"{where}: {name} = {out} is not a finite number")
    return out


def _read_table(spec: str) -> tuple[dict[str, Any], dict[str, str], str]:
    from .limits import read_text_file
    from .params import is_file_spec, parse_document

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
        ``four-rod`` or ``single-rod``; default the table's ``layout`` entry.
    suspension : mapping, optional
        A parameter set whose ``l1``, ``alpha1``, ``rho1`` replace those of ``params`` (the
        report passes its own set and takes the linkage points from ``params``).

    Raises
    ------
    ParameterError
        Missing or unknown names, unreadable values (the message names the key).
    """
    from .params import is_file_spec, load_params, travel_limits

    table, srcs, label = _read_table(params)
    lay = layout or str(table.pop("layout", "four-rod"))
    table.pop("layout", None)
    mod = _module(lay)
    known = {**mod.SYMBOLS}
    if isinstance(overrides, Mapping):
        pairs = list(overrides.items())
    else:
        pairs = []
        for item in overrides:
            key, sep, value = str(item).partition("=")
            if not sep or not key.strip() or not value.strip():
                raise ParameterError(f"--set {item!r}: expected KEY=VALUE, e.g. 'kp_caster=25 deg'")
            pairs.append((key.strip(), value.strip()))
    steer_over = {k: v for k, v in pairs if k in _all_steering_names()}
    susp_over = [f"{k}={v}" for k, v in pairs if k not in steer_over]
    is_file = is_file_spec(params)
    ps = suspension
    if ps is None or susp_over:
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
    values: dict[str, float] = {}
    sources: dict[str, str] = {}
    allowed = set(mod.PARAMETER_NAMES)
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
    missing = [n for n in (*mod.PARAMETER_NAMES, *mod.RANGE_NAMES) if n not in values]
    if missing:
        raise ParameterError(f"{label} [steering]: missing {', '.join(missing)} for layout {lay}")
    if values["l1"] <= 0 or values["rho1"] <= 0:
        raise ParameterError("l1 and rho1 must be > 0")
    for n in mod.RANGE_NAMES:
        if values[n] < 0:
            raise ParameterError(f"{label} [steering]: {n} = {values[n]:g} m must be >= 0")
    return SteeringGeometry(lay, values, sources)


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

    def evaluate(self, q: np.ndarray, phi: float, s: float) -> dict[str, float]:
        u = np.array([phi, self.a1_of_travel(s)])
        out = np.array(self._outputs(q, u, self.p)).ravel()
        lin = np.array(self._ratios(q, u, self.p)).ravel()
        d = dict(zip(self.mod.OUTPUT_NAMES, out.tolist(), strict=False))
        d.update(zip(self.mod.RATIO_NAMES, lin.tolist(), strict=False))
        return d

    def points(self, q: np.ndarray, phi: float, s: float) -> dict[str, np.ndarray]:
        u = np.array([phi, self.a1_of_travel(s)])
        xyz = np.array(self._points(q, u, self.p)).reshape(-1, 3)
        return dict(zip(self.mod.POINT_NAMES, xyz, strict=False))

    def taylor(self) -> dict[str, float]:
        lin0 = np.array(self.mod.taylor()(self.p)).ravel()
        return dict(zip(self.mod.TAYLOR_NAMES, lin0.tolist(), strict=False))

    def transmission_names(self) -> list[str]:
        return [n for n in self.mod.OUTPUT_NAMES if n.startswith("transmission[")]


@dataclass
class SteeringResult:
    """Curves over handlebar angle and travel, and the static straight-ahead values."""

    layout: str
    phi: np.ndarray  # rad
    travel: np.ndarray  # m
    grids: dict[str, np.ndarray]  # name -> (n_travel, n_phi)
    static: dict[str, float]
    taylor: dict[str, float]
    residual: float
    locking: list[dict] = field(default_factory=list)
    geometry: SteeringGeometry | None = None

    def record(self) -> dict:
        """The JSON record (SI except the names ending in _deg and _deg_per_10mm)."""
        i0 = int(np.argmin(np.abs(self.travel)))
        j0 = int(np.argmin(np.abs(self.phi)))

        def clean(a):
            return [None if not np.isfinite(v) else float(v) for v in np.ravel(a)]

        g = self.grids
        return {
            "layout": self.layout,
            "loop_closure_residual": self.residual,
            "steering_ratio": self.static["steering_ratio"],
            "bump_steer_deg_per_10mm": math.degrees(self.static["bump_steer"]) * 0.01,
            "trail_m": self.static["trail"],
            "caster_deg": math.degrees(self.static["caster"]),
            "peak_bump_steer_deg_per_10mm": self.peak_bump_steer_deg_per_10mm(),
            "tie_rod_force_N_per_Nm": {
                k[len("force[") : -1]: v for k, v in self.static.items() if k.startswith("force[")
            },
            "taylor": self.taylor,
            "locking": self.locking,
            "curves": {
                "travel_m": clean(self.travel),
                "phi_h_deg": clean(np.degrees(self.phi)),
                "delta_vs_travel_deg": clean(np.degrees(g["delta"][:, j0])),
                "bump_steer_vs_travel_deg_per_10mm": clean(
                    np.degrees(g["bump_steer"][:, j0]) * 0.01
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

    def peak_bump_steer_deg_per_10mm(self) -> float:
        j0 = int(np.argmin(np.abs(self.phi)))
        return float(np.nanmax(np.abs(np.degrees(self.grids["bump_steer"][:, j0])))) * 0.01

    def to_xarray(self):
        import xarray as xr

        mod = _module(self.layout)
        units = {**dict(mod.OUTPUT_UNITS), "psi": "rad"}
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
            },
        )
        return ds


def analyse(
    geom: SteeringGeometry,
    *,
    phi_max: float = math.radians(30.0),
    n_phi: int = 25,
    n_travel: int = 21,
) -> SteeringResult:
    """Solve the loop over the workspace (travel range x +-phi_max) by Newton with continuation.

    Raises
    ------
    AssemblyError
        A rod cannot close the loop at some position: the message names the rod, the position and
        the handlebar range where it closes at that travel.
    """
    lk = Linkage(geom)
    v = geom.values
    travel = np.linspace(-v["travel_droop"], v["travel_bump"], n_travel)
    if not np.any(travel == 0.0):
        travel = np.sort(np.r_[travel, 0.0])
    phi = np.linspace(-phi_max, phi_max, n_phi)
    if not np.any(phi == 0.0):
        phi = np.sort(np.r_[phi, 0.0])
    i0, j0 = int(np.flatnonzero(travel == 0.0)[0]), int(np.flatnonzero(phi == 0.0)[0])
    names = [*dict.fromkeys([*lk.mod.Q_NAMES, *lk.mod.OUTPUT_NAMES, *lk.mod.RATIO_NAMES])]
    grids = {n: np.full((len(travel), len(phi)), np.nan) for n in names}
    worst = 0.0
    jump = 3.0 * float(np.max(np.diff(phi))) + 0.2  # rad: a larger step means another branch
    qcol = {}
    order_t = [*range(i0, len(travel)), *range(i0 - 1, -1, -1)]
    for i in order_t:
        prev_i = i - 1 if i > i0 else i + 1
        q_start = qcol.get(prev_i, np.zeros(lk.nq))
        for js in (range(j0, len(phi)), range(j0, -1, -1)):
            q = q_start
            for j in js:
                qn, res = lk.solve(phi[j], travel[i], q)
                if not np.all(np.isfinite(qn)) or res > 1e-9 or np.max(np.abs(qn - q)) > jump:
                    _refuse(lk, phi[j], travel[i], q, float(np.max(np.abs(phi))))
                q = qn
                worst = max(worst, res)
                if j == j0:
                    qcol[i] = qn
                for k, val in lk.evaluate(qn, phi[j], travel[i]).items():
                    grids[k][i, j] = val
                for k, val in zip(lk.mod.Q_NAMES, qn, strict=False):
                    grids[k][i, j] = val
    locking = _locking(lk, grids, phi, travel)
    static = {k: float(grids[k][i0, j0]) for k in names}
    return SteeringResult(
        layout=geom.layout,
        phi=phi,
        travel=travel,
        grids=grids,
        static=static,
        taylor=lk.taylor(),
        residual=worst,
        locking=locking,
        geometry=geom,
    )


def _refuse(lk: Linkage, phi: float, s: float, q_last: np.ndarray, reach: float) -> None:
    """Raise the one-line AssemblyError for handlebar ``phi``, travel ``s``."""
    # which rod: the one with the largest residual where Newton, started from the last closed
    # position, gave up
    qn, _ = lk.solve(phi, s, q_last)
    u = np.array([phi, lk.a1_of_travel(s)])
    r = np.abs(np.array(lk._closure(qn, u, lk.p)).ravel())
    rod = lk.mod.RODS[int(np.argmax(np.where(np.isfinite(r), r, np.inf)))][0]
    lo, hi = _closing_range(lk, s, reach)
    if lo is None:
        held = "it does not close anywhere at this travel"
    else:
        held = f"at this travel it closes for handlebar {math.degrees(lo):+.1f}..{math.degrees(hi):+.1f} deg"
    raise AssemblyError(
        f"steering rod {rod!r} cannot close the loop at handlebar {math.degrees(phi):+.1f} deg, "
        f"travel {s * 1e3:+.1f} mm (rod too short or too long there); {held}"
    )


def _closing_range(lk: Linkage, s: float, reach: float, step: float = 0.25 * DEG_RAD):
    """Handlebar angles (rad) from straight ahead out to where the loop stops closing, at travel s."""
    q0, r0 = lk.solve(0.0, s, np.zeros(lk.nq))
    if not (np.all(np.isfinite(q0)) and r0 < 1e-9):
        return None, None
    ends = []
    for sign in (1.0, -1.0):
        q, last = q0, 0.0
        for k in range(1, int(round(reach / step)) + 1):
            qn, r = lk.solve(sign * k * step, s, q)
            if not np.all(np.isfinite(qn)) or r > 1e-9 or np.max(np.abs(qn - q)) > 10 * step + 0.05:
                break
            q, last = qn, sign * k * step
        ends.append(last)
    return min(ends), max(ends)


def _locking(lk: Linkage, grids, phi, travel) -> list[dict]:
    """Positions where a transmission angle is below LOCK_DEG; their ratios are masked (NaN)."""
    out = []
    mask = np.zeros_like(grids["delta"], dtype=bool)
    for name in lk.transmission_names():
        mu = np.degrees(grids[name])
        bad = mu < LOCK_DEG
        for i, j in zip(*np.nonzero(bad), strict=False):
            out.append(
                {
                    "rod": name[len("transmission[") : -1],
                    "phi_h_deg": float(math.degrees(phi[j])),
                    "travel_mm": float(travel[i] * 1e3),
                    "transmission_deg": float(mu[i, j]),
                }
            )
        mask |= bad
    for k in lk.mod.RATIO_NAMES:
        grids[k][mask] = np.nan
    return out


# ---------------------------------------------------------------- optimization


@dataclass
class BumpSteerOptimum:
    """IPOPT's answer for the bump-steer problem and its first-order (KKT) check."""

    design: dict[str, float]
    start: dict[str, float]
    boxes: dict[str, tuple[float, float]]
    peak_start: float  # rad per m, peak |d delta/d s| over PEAK_SAMPLES travel samples
    peak: float
    ratio_target: float
    ratio: float
    ratio_tol: float
    status: str
    success: bool
    iterations: int
    stationarity: float
    complementarity: float
    primal_infeasibility: float

    @property
    def improvement(self) -> float:
        """Peak bump steer before over after (> 1 is better)."""
        return self.peak_start / self.peak if self.peak > 0 else math.inf

    def record(self) -> dict:
        return {
            "design_m": self.design,
            "start_m": self.start,
            "boxes_m": {k: list(v) for k, v in self.boxes.items()},
            "peak_bump_steer_start_deg_per_10mm": math.degrees(self.peak_start) * 0.01,
            "peak_bump_steer_deg_per_10mm": math.degrees(self.peak) * 0.01,
            "improvement_factor": self.improvement,
            "steering_ratio_target": self.ratio_target,
            "steering_ratio": self.ratio,
            "steering_ratio_tolerance": self.ratio_tol,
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
            f"IPOPT: {self.status} after {self.iterations} iterations",
            f"peak bump steer {math.degrees(self.peak) * 0.01:.4g} deg/10 mm "
            f"(start {math.degrees(self.peak_start) * 0.01:.4g}): improved by a factor {self.improvement:.3g}",
            f"steering ratio {self.ratio:.4f} (target {self.ratio_target:.4f}, held within "
            f"{self.ratio_tol:.0e} relative)",
            "design (start -> optimum, box):",
            *(
                f"  {k} = {self.start[k]:+.4f} -> {v:+.4f} m  [{self.boxes[k][0]:+.3f}, {self.boxes[k][1]:+.3f}]"
                for k, v in self.design.items()
            ),
            f"KKT: stationarity {self.stationarity:.2e}, complementarity "
            f"{self.complementarity:.2e}, primal infeasibility {self.primal_infeasibility:.2e}",
        ]
        return "\n".join(lines)


#: What the optimizer moves by default: the handlebar lever's joint in side view (the chassis
#: end of the first rod, which alone sets the bump steer of both layouts).
FREE_POINTS = ("b_x", "b_z")
#: Travel samples (plus static) on which the optimizer's before/after peaks are stated.
PEAK_SAMPLES = 41


def optimize_bump_steer(
    geom: SteeringGeometry,
    *,
    free: Sequence[str] | None = None,
    box: float = 0.08,
    ratio_target: float | None = None,
    ratio_tol: float = 1e-4,
    n_travel: int = 9,
    tol: float = 1e-10,
) -> BumpSteerOptimum:
    """Minimize the peak |bump steer| over the travel range with IPOPT (casadi nlpsol).

    The decision variables are attachment coordinates (default the handlebar arm's joint in side
    view) inside boxes of +-``box`` m about their start; the steering ratio at static
    straight-ahead is held within a relative ``ratio_tol`` of ``ratio_target`` (default the
    start's). The loop closure enters as
    equality constraints (one set of body angles per travel sample), so every sample is an exactly
    closed linkage at the optimum; the peak is an epigraph variable.
    """
    lk = Linkage(geom)
    mod = lk.mod
    names = list(mod.PARAMETER_NAMES)
    free = list(free or FREE_POINTS)
    for n in free:
        if n not in names or n in SHARED:
            raise ParameterError(f"--free {n!r}: not a point of layout {geom.layout}")
    x0 = np.array([geom.values[n] for n in free])
    lo, hi = x0 - box, x0 + box
    start = analyse(geom, phi_max=5 * DEG_RAD, n_phi=3, n_travel=n_travel)
    v = geom.values
    travel = np.linspace(-v["travel_droop"], v["travel_bump"], n_travel)  # samples of the peak
    a1 = [lk.a1_of_travel(s) for s in travel]
    target = float(start.static["steering_ratio"] if ratio_target is None else ratio_target)
    if not (math.isfinite(target) and target > 0):
        raise ParameterError(f"--ratio {target!r}: must be a positive number")
    if not (math.isfinite(ratio_tol) and 0 < ratio_tol < 1):
        raise ParameterError(f"ratio_tol {ratio_tol!r}: must be between 0 and 1")
    z = ca.MX.sym("z", len(free))  # the free coordinates scaled to [0, 1] over their boxes
    x = lo + (hi - lo) * z
    t = ca.MX.sym("t")
    qs = ca.MX.sym("q", lk.nq, n_travel)
    idx = [names.index(n) for n in free]
    p = ca.vertcat(*[x[free.index(n)] if i in idx else float(lk.p[i]) for i, n in enumerate(names)])
    clo = mod.closure()
    ibump = list(mod.RATIO_NAMES).index("bump_steer")
    iratio = list(mod.RATIO_NAMES).index("steering_ratio")
    # only the two ratios the problem uses, as one SX graph (the others' derivatives stay out)
    qx, ux, px = ca.SX.sym("q", lk.nq), ca.SX.sym("u", 2), ca.SX.sym("p", len(names))
    both = mod.ratios()(qx, ux, px)
    two = ca.Function("two", [qx, ux, px], [ca.vertcat(both[ibump], both[iratio])])

    def rat(qq, uu, pp):
        return two(qq, uu, pp)

    ibump, iratio = 0, 1
    g, lbg, ubg = [], [], []
    scale = 1.0 / max(abs(start.static["bump_steer"]), 1e-3)
    for k in range(n_travel):
        u = ca.vertcat(0.0, a1[k])
        g.append(clo(qs[:, k], u, p))
        lbg += [0.0] * lk.nq
        ubg += [0.0] * lk.nq
        bs = rat(qs[:, k], u, p)[ibump] * scale
        g += [t - bs, t + bs]
        lbg += [0.0, 0.0]
        ubg += [ca.inf, ca.inf]
    # the steering ratio is held at static ride height, straight ahead (its own closed position)
    q_static = ca.MX.sym("q_static", lk.nq)
    u0 = ca.vertcat(0.0, v["alpha1"])
    # as a band: where the free points cannot change the ratio (e.g. head and bracket axes
    # parallel) an equality would be a degenerate constraint (its gradient zero), and IPOPT's
    # multipliers blow up
    g += [clo(q_static, u0, p), rat(q_static, u0, p)[iratio] / target - 1.0]
    lbg += [0.0] * lk.nq + [-ratio_tol]
    ubg += [0.0] * lk.nq + [ratio_tol]
    w = ca.vertcat(z, ca.vec(qs), q_static, t)
    G = ca.vertcat(*g)
    q_start = np.zeros((lk.nq, n_travel))
    for k, s in enumerate(travel):
        q_start[:, k], _ = lk.solve(0.0, s, np.zeros(lk.nq))
    t0 = (
        float(np.max(np.abs(start.grids["bump_steer"][:, int(np.argmin(np.abs(start.phi)))])))
        * scale
    )
    w0 = np.r_[(x0 - lo) / (hi - lo), q_start.ravel(order="F"), np.zeros(lk.nq), t0 * 1.01]
    # body angles kept on the assembly branch of the start (+-0.6 rad about it)
    q_guess = np.r_[q_start.ravel(order="F"), np.zeros(lk.nq)]
    lbw = np.r_[np.zeros(len(free)), q_guess - 0.6, 0.0]
    ubw = np.r_[np.ones(len(free)), q_guess + 0.6, np.inf]
    opts = {
        "ipopt.tol": tol,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.max_iter": 500,
        "print_time": False,
    }
    solver = ca.nlpsol("bump_steer", "ipopt", {"x": w, "f": t, "g": G}, opts)
    sol = solver(x0=w0, lbx=lbw, ubx=ubw, lbg=np.array(lbg), ubg=np.array(ubg))
    st = solver.stats()
    status = st.get("return_status", "?")
    if status in ("Infeasible_Problem_Detected", "Restoration_Failed", "Invalid_Number_Detected"):
        raise SimulationError(f"IPOPT failed on the bump-steer problem: {status}")
    wopt = np.array(sol["x"]).ravel()
    lam_g = np.array(sol["lam_g"]).ravel()
    lam_x = np.array(sol["lam_x"]).ravel()
    from .optimize import kkt_check

    stat, comp, infeas, _ = kkt_check(
        t, w, G, wopt, lam_g, lam_x, (lbw, ubw), (np.array(lbg), np.array(ubg))
    )
    zopt = np.clip(wopt[: len(free)], 0.0, 1.0)
    design = {n: float(lo[i] + (hi[i] - lo[i]) * zopt[i]) for i, n in enumerate(free)}
    # the stated peaks on a finer travel grid than the NLP's samples
    fine = {"phi_max": 5 * DEG_RAD, "n_phi": 3, "n_travel": PEAK_SAMPLES}
    before = analyse(geom, **fine)
    after = analyse(geom.with_values(**design), **fine)
    return BumpSteerOptimum(
        design=design,
        start={n: float(x0[i]) for i, n in enumerate(free)},
        boxes={n: (float(lo[i]), float(hi[i])) for i, n in enumerate(free)},
        peak_start=math.radians(before.peak_bump_steer_deg_per_10mm() * 100.0),
        peak=math.radians(after.peak_bump_steer_deg_per_10mm() * 100.0),
        ratio_target=target,
        ratio=after.static["steering_ratio"],
        ratio_tol=ratio_tol,
        status=status,
        success=bool(st.get("success", False)),
        iterations=int(st.get("iter_count", -1)),
        stationarity=stat,
        complementarity=comp,
        primal_infeasibility=infeas,
    )


# ---------------------------------------------------------------- figures


def plot_linkage(res: SteeringResult, path: str | os.PathLike[str]) -> None:
    """3D view of the linkage straight ahead at full droop, static and full bump."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .io import atomic_path

    lk = Linkage(res.geometry)
    fig = plt.figure(figsize=(7.5, 6.0))
    ax = fig.add_subplot(projection="3d")
    j0 = int(np.argmin(np.abs(res.phi)))
    picks = [0, int(np.argmin(np.abs(res.travel))), len(res.travel) - 1]
    chains = [("pivot", "axle"), ("axle", "kingpin"), ("head", "b")]
    for _, a, b in (*lk.mod.RODS, *lk.mod.MIRRORED_RODS):
        chains.append((a, b))
    if "relay" in lk.mod.POINT_NAMES:
        chains += [("relay", "d"), ("relay", "e")]
    chains.append(("kingpin", "f"))
    chains += [
        (c, j + "m") for c, j in (("head", "b"), ("relay", "d"), ("relay", "e"), ("kingpin", "f"))
    ]
    lows, highs = [], []
    for i, colour in zip(picks, ("tab:blue", "black", "tab:red"), strict=False):
        q = np.array([res.grids[n][i, j0] for n in lk.mod.Q_NAMES])
        pts = lk.points(q, float(res.phi[j0]), float(res.travel[i]))
        for a, b in chains:
            if a in pts and b in pts:
                xyz = np.c_[pts[a], pts[b]]
                ax.plot(xyz[0], xyz[1], xyz[2], color=colour, lw=1.5, marker="o", ms=2.5)
                lows.append(xyz.min(axis=1))
                highs.append(xyz.max(axis=1))
        ax.plot([], [], color=colour, label=f"travel {res.travel[i] * 1e3:+.0f} mm")
    span = np.max(highs, axis=0) - np.min(lows, axis=0)
    ax.set_box_aspect(tuple(np.maximum(span, 0.05 * span.max())))  # true proportions
    from matplotlib.ticker import MaxNLocator

    for axis, share in ((ax.xaxis, span[0]), (ax.yaxis, span[1]), (ax.zaxis, span[2])):
        # a few ticks on a short axis, so the labels of the narrow y span do not overlap
        axis.set_major_locator(MaxNLocator(max(2, int(round(6 * share / span.max())))))
    ax.set_xlabel("x forward [m]")
    ax.set_ylabel("y left [m]")
    ax.set_zlabel("z up [m]")
    ax.set_title(f"steering linkage {res.layout}, straight ahead")
    ax.legend(loc="upper left")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)


def plot_curves(res: SteeringResult, path: str | os.PathLike[str]) -> None:
    """Steer angle against wheel travel at several handlebar angles, and bump steer."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .io import atomic_path

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    n = len(res.phi)
    for j in sorted({0, n // 4, n // 2, 3 * n // 4, n - 1}):
        lab = f"phi_h {np.degrees(res.phi[j]):+.0f} deg"
        a1.plot(
            res.travel * 1e3,
            np.degrees(
                res.grids["delta"][:, j] - res.grids["delta"][:, j][np.argmin(np.abs(res.travel))]
            ),
            label=lab,
        )
        a2.plot(res.travel * 1e3, np.degrees(res.grids["bump_steer"][:, j]) * 0.01, label=lab)
    a1.set_xlabel("wheel travel [mm], bump positive")
    a1.set_ylabel("delta - delta(static) [deg]")
    a1.set_title("steer angle against travel")
    a2.set_xlabel("wheel travel [mm], bump positive")
    a2.set_ylabel("bump steer [deg per 10 mm]")
    a2.set_title("bump steer")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
