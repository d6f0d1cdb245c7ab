"""The layouts of one parameter set compared: the verdict table of ``icsus compare`` and the report.

Every figure comes from the functions the single commands use, with their defaults: the ride
figures from :func:`icsus.analysis.ride.ride` (``icsus ride``), the manoeuvre figures from
:func:`icsus.engine.simulate.simulate` and its summary (``icsus simulate``), anti-squat and anti-dive
from :mod:`icsus.analysis.checkup` (``icsus params check``). A criterion's cells are marked ``+`` for the
best layout and ``-`` for the worst (equal within :data:`TIE` get the same mark), and the
sentences are composed from those numbers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..errors import IcsusError, ParameterError

__all__ = [
    "LAYOUTS",
    "MANEUVERS",
    "CRITERIA",
    "TIE",
    "Row",
    "Verdict",
    "missing_keys",
    "verdict",
    "MACHINE_KEYS",
    "against_fork",
]

#: What "the same machine" means when designs are compared with a fork bike (issue 25): mass,
#: inertia, wheelbase and centre of mass, wheels and tyres, the seat and the manoeuvre forces.
MACHINE_KEYS = (
    "m", "I", "g", "m1", "m2", "L1", "L2", "H", "rho1", "rho2", "kt1", "kt2", "ct1", "ct2",
    "patch1", "patch2", "x_seat", "z_seat", "Ft2", "Fb1", "Fb2",
)  # fmt: skip


def against_fork(design, fork_bike, layouts=("interconnected", "hybrid")) -> dict:
    """``{layout: ParameterSet}``: the design set's suspension on the fork bike's machine
    (:data:`MACHINE_KEYS` from ``fork_bike``), and the fork bike itself as ``conventional-fork``.

    The interconnection's lever ``d2`` is set again to ``d1*L1*r2/(L2*r1)`` for the new centre of
    mass (the pitch-free static equilibrium of the single spring, as the built-in sets derive
    it); everything else of the design is kept.
    """
    values = {k: fork_bike[k] for k in MACHINE_KEYS if k in fork_bike}
    ps = design.with_values(**values)
    if {"d1", "r1", "r2"} <= set(ps):
        ps = ps.with_values(d2=ps["d1"] * ps["L1"] * ps["r2"] / (ps["L2"] * ps["r1"]))
    out = {n: ps for n in layouts}
    out["conventional-fork"] = fork_bike
    return out


#: The corrected layouts compared by default.
LAYOUTS = ("interconnected", "conventional", "hybrid")
#: The manoeuvres of the verdict (with their default settings, as ``icsus simulate`` runs them).
MANEUVERS = ("traction-step", "braking")
#: Two values closer than this (relative) are equally good.
TIE = 0.01

# key -> (label, unit, "lower"/"higher" is better, what it is)
CRITERIA: dict[str, tuple[str, str, str, str]] = {
    "seat_wk_accel": (
        "seat comfort",
        "m/s^2",
        "lower",
        "RMS vertical seat acceleration, ISO 2631-1 Wk weighted (icsus ride)",
    ),
    "R1_dlc": ("road holding, front", "1", "lower", "dynamic load coefficient of the front wheel"),
    "R2_dlc": ("road holding, rear", "1", "lower", "dynamic load coefficient of the rear wheel"),
    "lift_probability": (
        "wheel lift on the road",
        "1",
        "lower",
        "larger Gaussian probability of a wheel load below zero on the road",
    ),
    "pitch_braking": ("pitch, braking", "deg", "lower", "largest |pitch| under hard braking"),
    "pitch_traction": (
        "pitch, traction",
        "deg",
        "lower",
        "largest |pitch| under the traction step",
    ),
    "squat": (
        "squat",
        "mm",
        "lower",
        "|rear suspension travel| at the end of the traction step",
    ),
    "load_transfer": (
        "load transfer, braking",
        "N",
        "lower",
        "largest |load transfer| under braking (the steady value is the same for every layout)",
    ),
    "min_wheel_load": (
        "wheel lift, manoeuvres",
        "N",
        "higher",
        "smallest wheel load over both manoeuvres (below zero the wheel lifts)",
    ),
    "peak_travel": (
        "travel (no stops modelled)",
        "mm",
        "lower",
        "largest |suspension travel| over both manoeuvres; no model has stops yet, so compare "
        "it with the bike's stroke",
    ),
}


@dataclass
class Row:
    """One criterion under one condition: a number per layout and its mark."""

    key: str
    condition: str
    values: dict[str, float]
    marks: dict[str, str]
    unbounded: tuple[str, ...] = ()  # layouts whose response still grows at the end of the run

    @property
    def label(self) -> str:
        return CRITERIA[self.key][0] + (f" ({self.condition})" if self.condition else "")

    @property
    def unit(self) -> str:
        return CRITERIA[self.key][1]

    def best(self) -> list[str]:
        return [n for n, m in self.marks.items() if m == "+"]

    def worst(self) -> list[str]:
        return [n for n, m in self.marks.items() if m == "-"]

    def differs(self) -> bool:
        """True when the layouts do not all tie."""
        return bool(self.best()) and bool(self.worst())


@dataclass
class Verdict:
    """The layouts of one set compared.

    Attributes
    ----------
    label : str
        The parameter set (file or built-in name).
    layouts : tuple of str
    kinematics, wheels : str
        The models compared (the single commands' options).
    road_classes : tuple of str
    speeds : tuple of float
        m/s.
    duration : float
        Length of each manoeuvre run [s].
    ride : dict
        ``layout -> road class -> speed (str) -> {"rms": ..., "lift_probability": ...,
        "infinite": ...}``: :meth:`icsus.analysis.ride.RideResult.to_dict`'s entries.
    maneuvers : dict
        ``layout -> manoeuvre -> {"theta", "y", "R1", "R2", "metrics", "lift_off_s",
        "final_Dh2", "peak_travel"}``: :meth:`icsus.engine.simulate.SimulationResult.summary`'s entries
        plus the travels.
    anti_squat_pct, anti_dive_pct : float
        Of the set (the same for every layout).
    rows : list of Row
    """

    label: str
    layouts: tuple[str, ...]
    kinematics: str
    wheels: str
    road_classes: tuple[str, ...]
    speeds: tuple[float, ...]
    duration: float
    ride: dict[str, Any]
    maneuvers: dict[str, Any]
    anti_squat_pct: float
    anti_dive_pct: float
    rows: list[Row] = field(default_factory=list)

    def table(self) -> tuple[list[str], list[list[str]]]:
        """Header and rows of the verdict table: criteria x layouts, each cell a number with its
        mark (``+`` best, ``-`` worst)."""
        header = ["criterion", "unit", *self.layouts]
        body = []
        for r in self.rows:
            cells = [_cell(r.values[n], r.marks[n]) for n in self.layouts]
            body.append([r.label, r.unit, *cells])
        return header, body

    def findings(self) -> list[str]:
        """The criteria on which the layouts differ, one sentence each, composed from the
        numbers; a criterion with the same best and worst layouts under every road class and
        speed is one sentence with the range of its values."""
        groups: dict[str, list[Row]] = {}
        for r in self.rows:
            if r.differs():
                groups.setdefault(r.key, []).append(r)
        out = []
        for key, rows in groups.items():
            same = all(r.best() == rows[0].best() and r.worst() == rows[0].worst() for r in rows)
            if same and len(rows) > 1:
                out.append(_sentence(rows, f"{CRITERIA[key][0]} (every road class and speed)"))
            else:
                out.extend(_sentence([r], r.label) for r in rows)
        return out

    def summary(self) -> str:
        """One sentence per layout: on how many criteria it is best and worst, and which."""
        lines = []
        n = len(self.rows)
        for name in self.layouts:
            best = _counted(r.key for r in self.rows if r.marks[name] == "+" and r.differs())
            worst = _counted(r.key for r in self.rows if r.marks[name] == "-" and r.differs())
            lines.append(
                f"{name} is best on {best[0]} of {n}"
                + (f" ({best[1]})" if best[0] else "")
                + f" and worst on {worst[0]}"
                + (f" ({worst[1]})" if worst[0] else "")
                + "."
            )
        return " ".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: per layout the ride and manoeuvre figures, and the table."""
        header, body = self.table()
        return {
            "params": self.label,
            "kinematics": self.kinematics,
            "wheels": self.wheels,
            "road_classes": list(self.road_classes),
            "speeds_mps": list(self.speeds),
            "duration_s": self.duration,
            "anti_squat_pct": self.anti_squat_pct,
            "anti_dive_pct": self.anti_dive_pct,
            "layouts": {
                n: {
                    "ride": self.ride[n],
                    "maneuvers": self.maneuvers[n],
                    "figures": self._figures(n),
                }
                for n in self.layouts
            },
            "criteria": [
                {
                    "key": r.key,
                    "label": r.label,
                    "condition": r.condition,
                    "unit": r.unit,
                    "better": CRITERIA[r.key][2],
                    "meaning": CRITERIA[r.key][3],
                    "values": r.values,
                    "marks": r.marks,
                }
                for r in self.rows
            ],
            "table": {"header": header, "rows": body},
            "findings": self.findings(),
            "summary": self.summary(),
        }

    def _figures(self, name: str) -> dict[str, Any]:
        """The headline figures of one layout, flat (ride at the first road class and speed)."""
        r = self.ride[name][self.road_classes[0]][_sk(self.speeds[0])]
        man = self.maneuvers[name]
        return {
            "road_class": self.road_classes[0],
            "speed_mps": self.speeds[0],
            "seat_wk_accel_m_s2": r["rms"]["seat_wk_accel"],
            "R1_dlc": r["rms"]["R1_dlc"],
            "R2_dlc": r["rms"]["R2_dlc"],
            "peak_theta_braking_rad": man["braking"]["theta"]["peak"],
            "peak_theta_traction_rad": man["traction-step"]["theta"]["peak"],
            "min_R1_N": min(man[m]["R1"]["min"] for m in MANEUVERS),
            "min_R2_N": min(man[m]["R2"]["min"] for m in MANEUVERS),
        }

    def to_xarray(self, *, overrides: Sequence[str] = (), argv: Sequence[str] | None = None):
        """The figures as an ``xarray.Dataset`` with CF attributes: ride quantities over
        (layout, road_class, speed), manoeuvre quantities over (layout, maneuver); provenance
        (:func:`icsus.io.formats.provenance`) from ``overrides`` and the command line ``argv``."""
        import numpy as np
        import xarray as xr

        from ..io.formats import provenance
        from .ride import RIDE_QUANTITIES

        L, C, V = list(self.layouts), list(self.road_classes), list(self.speeds)
        data = {}
        for q in ("seat_wk_accel", "R1_dlc", "R2_dlc"):
            a = np.array(
                [[[_float(self.ride[n][c][_sk(v)]["rms"][q]) for v in V] for c in C] for n in L]
            )
            unit, meaning = RIDE_QUANTITIES[q]
            data[q] = (("layout", "road_class", "speed"), a, {"units": unit, "long_name": meaning})
        for i in ("1", "2"):
            a = np.array(
                [
                    [[_float(self.ride[n][c][_sk(v)]["lift_probability"][i]) for v in V] for c in C]
                    for n in L
                ]
            )
            data[f"lift_probability{i}"] = (
                ("layout", "road_class", "speed"),
                a,
                {"units": "1", "long_name": f"Gaussian probability of wheel {i} load below zero"},
            )
        M = list(MANEUVERS)
        per_man = {
            "peak_theta": (
                "rad",
                "pitch of largest magnitude, signed",
                lambda s: s["theta"]["peak"],
            ),
            "min_R1": ("N", "smallest front wheel load", lambda s: s["R1"]["min"]),
            "min_R2": ("N", "smallest rear wheel load", lambda s: s["R2"]["min"]),
            "max_load_transfer": (
                "N",
                "largest |load transfer|",
                lambda s: s["metrics"]["max_load_transfer"],
            ),
            "final_Dh2": (
                "m",
                "rear suspension travel at the end of the run",
                lambda s: s["final_Dh2"],
            ),
            "peak_travel": ("m", "largest |suspension travel|", lambda s: s["peak_travel"]),
        }
        for q, (unit, meaning, get) in per_man.items():
            a = np.array([[_float(get(self.maneuvers[n][m])) for m in M] for n in L])
            data[q] = (("layout", "maneuver"), a, {"units": unit, "long_name": meaning})
        ds = xr.Dataset(
            data,
            coords={
                "layout": ("layout", L, {"long_name": "suspension layout"}),
                "road_class": ("road_class", C, {"long_name": "ISO 8608 road class"}),
                "speed": (
                    "speed",
                    np.array(V, dtype=float),
                    {"units": "m/s", "long_name": "forward speed"},
                ),
                "maneuver": ("maneuver", M, {"long_name": "manoeuvre (icsus simulate defaults)"}),
            },
        )
        ds.attrs.update(
            {
                **provenance(params=self.label or None, overrides=overrides, argv=argv),
                "title": f"icsus compare: the layouts of {self.label}",
                "kinematics": self.kinematics,
                "wheels": self.wheels,
                "duration_s": self.duration,
                "anti_squat_pct": self.anti_squat_pct,
                "anti_dive_pct": self.anti_dive_pct,
            }
        )
        return ds


def _counted(keys) -> tuple[int, str]:
    """How many, and the criteria's labels with a count where one appears more than once."""
    counts: dict[str, int] = {}
    for k in keys:
        counts[k] = counts.get(k, 0) + 1
    text = ", ".join(CRITERIA[k][0] + (f" x{c}" if c > 1 else "") for k, c in counts.items())
    return sum(counts.values()), text


def _unit(u: str) -> str:
    return "" if u == "1" else f" {u}"


def _span(values: list[float], unit: str) -> str:
    lo, hi = min(values), max(values)
    return f"{_num(lo)}{_unit(unit)}" if lo == hi else f"{_num(lo)}-{_num(hi)}{_unit(unit)}"


def _sentence(rows: list[Row], label: str) -> str:
    """``Label: A best at x, B worst at y (n times the best)`` over one or more conditions."""
    r0 = rows[0]
    best, worst, unit = r0.best(), r0.worst(), r0.unit
    vb = [r.values[best[0]] for r in rows]
    vw = [r.values[worst[0]] for r in rows]
    text = (
        f"{label[0].upper()}{label[1:]}: {' and '.join(best)} best at {_span(vb, unit)}, "
        f"{' and '.join(worst)} worst at {_span(vw, unit)}"
    )
    if len(rows) == 1 and CRITERIA[r0.key][2] == "lower":
        if math.isfinite(vb[0]) and math.isfinite(vw[0]) and vb[0] > 0:
            text += f" ({vw[0] / vb[0]:.2g} times the best)"
    grows = [n for n in worst if n in r0.unbounded]
    if grows:
        text += (
            f"; on {' and '.join(grows)} it still grows at the end of the run (unbounded: "
            "far outside the linear model's range)"
        )
    return text + "."


def _sk(v: float) -> str:
    return f"{v:g}"


def _float(v: Any) -> float:
    if v is None:
        return math.nan
    if v == "inf":
        return math.inf
    return float(v)


def _num(v: float) -> str:
    return "inf" if math.isinf(v) else ("nan" if math.isnan(v) else f"{v:.3g}")


def _cell(v: float, mark: str) -> str:
    return f"{_num(v)} {mark}".rstrip()


def _marks(values: Mapping[str, float], better: str) -> dict[str, str]:
    """``+`` on the best, ``-`` on the worst; all ``=`` when every value ties (within TIE)."""
    sign = 1.0 if better == "lower" else -1.0
    score = {n: sign * (v if not math.isnan(v) else math.inf) for n, v in values.items()}
    lo, hi = min(score.values()), max(score.values())

    def same(a: float, b: float) -> bool:
        if math.isinf(a) or math.isinf(b):
            return a == b
        return abs(a - b) <= TIE * max(abs(a), abs(b), 1e-12)

    if same(lo, hi):
        return dict.fromkeys(values, "=")
    return {n: "+" if same(s, lo) else "-" if same(s, hi) else "" for n, s in score.items()}


def missing_keys(ps: Mapping[str, float], layouts: Sequence[str], kinematics: str, wheels: str):
    """``{layout: [missing parameter names]}`` for the layouts ``ps`` cannot build."""
    from ..engine.model import model

    out = {}
    for name in layouts:
        m = model(name, kinematics=kinematics, wheels=wheels)
        missing = [n for n in m.parameter_names if n not in ps]
        if missing:
            out[name] = missing
    return out


def verdict(
    ps: Mapping[str, float],
    *,
    label: str = "",
    layouts: Sequence[str] = LAYOUTS,
    road_classes: Sequence[str] = ("C",),
    speeds: Sequence[float] = (20.0,),
    kinematics: str = "linear",
    wheels: str = "tyred",
    duration: float = 10.0,
    sets: Mapping[str, Mapping[str, float]] | None = None,
) -> Verdict:
    """Compare ``layouts`` on the set ``ps``: ride on each road class and speed, traction step
    and hard braking, each computed as ``icsus ride`` and ``icsus simulate`` compute it.

    Parameters
    ----------
    ps : ParameterSet
    label : str
        The set's name for the texts.
    layouts : sequence of str
    road_classes : sequence of str
        ISO 8608 classes A-H.
    speeds : sequence of float
        Forward speeds [m/s].
    kinematics, wheels : str
        The models (as ``--kinematics``, ``--wheels``).
    duration : float
        Length of each manoeuvre run [s] (``icsus simulate --duration``).
    sets : mapping, optional
        A parameter set per layout (:func:`against_fork`), instead of ``ps`` for all.

    Raises
    ------
    ParameterError
        A layout the set cannot build, naming the missing keys; no layouts.
    """
    from ..engine.model import model
    from .checkup import anti_dive, anti_squat

    layouts = tuple(dict.fromkeys(layouts))
    if not layouts:
        raise ParameterError("no layouts to compare")
    sets = dict(sets or {})
    _check_buildable(ps, sets, layouts, kinematics, wheels, label)
    speeds = tuple(float(v) for v in speeds)
    for v in speeds:
        if not (math.isfinite(v) and v > 0):
            raise IcsusError(f"--speed {v:g} must be a positive, finite speed in m/s")
    if not (math.isfinite(duration) and duration > 0):
        raise IcsusError(f"--duration {duration:g} must be a positive, finite time in s")
    road_classes = tuple(road_classes)
    models = {n: model(n, kinematics=kinematics, wheels=wheels) for n in layouts}
    ride_out: dict[str, Any] = {}
    man_out: dict[str, Any] = {}
    for n, m in models.items():
        ride_out[n] = _ride_figures(m, sets.get(n, ps), road_classes, speeds)
        man_out[n] = _maneuver_figures(m, sets.get(n, ps), duration)
    out = Verdict(
        label=label,
        layouts=layouts,
        kinematics=kinematics,
        wheels=wheels,
        road_classes=road_classes,
        speeds=speeds,
        duration=float(duration),
        ride=ride_out,
        maneuvers=man_out,
        anti_squat_pct=anti_squat(ps),
        anti_dive_pct=anti_dive(ps),
    )
    out.rows = _rows(out)
    return out


def _check_buildable(
    ps: Mapping[str, float],
    sets: Mapping[str, Mapping[str, float]],
    layouts: tuple[str, ...],
    kinematics: str,
    wheels: str,
    label: str,
) -> None:
    """Raise :class:`ParameterError` naming the keys a layout's set lacks to build its model."""
    where = f"{label}: " if label else ""
    missing = {}
    for n in layouts:
        missing |= missing_keys(sets.get(n, ps), (n,), kinematics, wheels)
    if missing:
        said = "; ".join(f"{n} needs {', '.join(k)}" for n, k in missing.items())
        raise ParameterError(f"{where}cannot build every layout: {said}")


def _ride_figures(
    m: Any, p: Mapping[str, float], road_classes: tuple[str, ...], speeds: tuple[float, ...]
) -> dict[str, dict[str, Any]]:
    """The spectral ride figures of the model ``m`` on set ``p``, by road class and speed."""
    from .ride import DEFAULT_BAND, ride

    out: dict[str, dict[str, Any]] = {}
    for c in road_classes:
        out[c] = {}
        for v in speeds:
            d = ride(m, p, c, v, method="spectral", band=DEFAULT_BAND).to_dict()
            out[c][_sk(v)] = {k: d[k] for k in ("rms", "lift_probability", "infinite")}
    return out


def _maneuver_figures(m: Any, p: Mapping[str, float], duration: float) -> dict[str, Any]:
    """The summary figures of the model ``m`` on set ``p`` in each manoeuvre, by manoeuvre."""
    from ..engine.simulate import simulate
    from ..inputs.maneuvers import maneuver

    out: dict[str, Any] = {}
    for name in MANEUVERS:
        res = simulate(m, p, maneuver(name), duration=duration)
        s = res.summary()
        rec = {k: s[k] for k in ("theta", "y", "R1", "R2", "metrics", "lift_off_s")}
        rec["final_Dh2"] = float(res["Dh2"][-1])
        rec["peak_travel"] = float(max(abs(res["Dh1"]).max(), abs(res["Dh2"]).max()))
        out[name] = rec
    return out


def _rows(vd: Verdict) -> list[Row]:
    rows = []

    def add(key: str, condition: str, values: dict[str, float]) -> None:
        rows.append(Row(key, condition, values, _marks(values, CRITERIA[key][2])))

    for c in vd.road_classes:
        for v in vd.speeds:
            cond = f"class {c}, {v:g} m/s"
            r = {n: vd.ride[n][c][_sk(v)] for n in vd.layouts}
            for q in ("seat_wk_accel", "R1_dlc", "R2_dlc"):
                add(q, cond, {n: _float(r[n]["rms"][q]) for n in vd.layouts})
            lift = {
                n: max(_float(p) for p in r[n]["lift_probability"].values()) for n in vd.layouts
            }
            add("lift_probability", cond, lift)
    man = vd.maneuvers
    deg = 180.0 / math.pi
    end = vd.duration * (1 - 1e-9)
    for key, m in (("pitch_braking", "braking"), ("pitch_traction", "traction-step")):
        add(key, "", {n: abs(man[n][m]["theta"]["peak"]) * deg for n in vd.layouts})
        rows[-1].unbounded = tuple(n for n in vd.layouts if man[n][m]["theta"]["t_peak"] >= end)
    add("squat", "", {n: abs(man[n]["traction-step"]["final_Dh2"]) * 1e3 for n in vd.layouts})
    rows[-1].unbounded = rows[-2].unbounded
    add(
        "load_transfer",
        "",
        {n: abs(man[n]["braking"]["metrics"]["max_load_transfer"]) for n in vd.layouts},
    )
    add(
        "min_wheel_load",
        "",
        {n: min(man[n][m][w]["min"] for m in MANEUVERS for w in ("R1", "R2")) for n in vd.layouts},
    )
    add(
        "peak_travel",
        "",
        {n: max(man[n][m]["peak_travel"] for m in MANEUVERS) * 1e3 for n in vd.layouts},
    )
    return rows
