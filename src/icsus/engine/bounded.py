"""The bounded suspension's run figures: when each end stop is reached, the peak stop force and the
lowest wheel load (one definition for ``simulate``, ``sweep`` and the report)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..params import END_STOPS

__all__ = [
    "STOPS",
    "stop_contacts",
    "peak_stop_force",
    "min_wheel_load",
    "run_figures",
    "answer_rows",
]

#: The end stops: JSON key -> (wheel, travel key, coefficient key, sign of the travel towards it),
#: read off the one definition :data:`icsus.params.END_STOPS`.
STOPS: dict[str, tuple[str, str, str, int]] = {key: v[:4] for key, v in END_STOPS.items()}


def _first_above(t: np.ndarray, a: np.ndarray, level: float) -> float | None:
    """First time ``a`` exceeds ``level`` (linear interpolation between samples), or None."""
    idx = np.flatnonzero(a > level)
    if idx.size == 0:
        return None
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    a0, a1 = a[i - 1], a[i]
    return float(t[i - 1] + (t[i] - t[i - 1]) * (level - a0) / (a1 - a0))


def stop_contacts(
    t: np.ndarray, series: Mapping[str, np.ndarray], params: Mapping[str, Any]
) -> dict[str, float | None]:
    """``{front_bump, front_droop, rear_bump, rear_droop}``: the first time [s] the wheel travel
    ``q_i`` passes the stop's travel (``q_i > bump_i``, ``-q_i > droop_i``), or None; None too
    for a stop the set does not have (its coefficient 0)."""
    out: dict[str, float | None] = {}
    for key, (i, travel, coeff, sign) in STOPS.items():
        q = series.get(f"q{i}")
        has = float(np.max(params.get(coeff, 0.0))) > 0.0 and travel in params
        out[key] = (
            _first_above(t, sign * np.asarray(q), float(params[travel]))
            if has and q is not None
            else None
        )
    return out


def peak_stop_force(series: Mapping[str, np.ndarray]) -> float:
    """The largest |F_stop_i| of the run [N] (0 without stops)."""
    peaks = [float(np.max(np.abs(series[n]))) for n in ("F_stop1", "F_stop2") if n in series]
    return max(peaks, default=0.0)


def min_wheel_load(series: Mapping[str, np.ndarray]) -> float:
    """The lowest wheel load of the run, front or rear [N] (negative: a bilateral contact pulls)."""
    return min(float(np.min(series[n])) for n in ("R1", "R2"))


def run_figures(
    t: np.ndarray, series: Mapping[str, np.ndarray], params: Mapping[str, Any]
) -> dict[str, Any]:
    """The JSON keys of a run: ``stop_contact_s``, ``peak_stop_force_N``, ``min_wheel_load_N``."""
    return {
        "stop_contact_s": stop_contacts(t, series, params),
        "peak_stop_force_N": peak_stop_force(series),
        "min_wheel_load_N": min_wheel_load(series),
    }


#: The manoeuvres of the bounded-suspension answer (README, report): hard braking and full
#: traction, each the set's own force (Fb1, Ft2), for 3 s.
ANSWER_MANEUVERS = ("braking", "traction-step")
ANSWER_LAYOUTS = ("interconnected", "conventional", "hybrid")


def answer_rows(
    params_name: Any,
    kinematics: str = "exact",
    wheels: str = "tyred",
    duration: float = 3.0,
    road_classes: tuple[str, ...] = ("C", "D"),
    road_duration: float = 20.0,
    speed: float = 25.0,
    layouts: tuple[str, ...] = ANSWER_LAYOUTS,
) -> list[dict[str, Any]]:
    """The numbers of "does interconnection control load transfer, with the stops in the model?".

    For each layout on the set ``params_name`` (a built-in name or a parameter set): under hard
    braking and full traction the peak |pitch| [rad], the first time any stop is reached [s],
    the peak stop force [N], the lowest front and rear wheel loads [N] and ``overturn_s``, the
    time a run that leaves the model's domain stops at (the exact kinematics' overturn over a
    wheel, :func:`icsus.engine.simulate.simulate` with ``on_divergence="stop"``), else None; on ISO 8608
    roads of ``road_classes`` at ``speed`` the fraction of the time any stop is engaged.
    """
    from ..inputs.maneuvers import maneuver
    from ..params import builtin
    from .model import model as load_model
    from .simulate import simulate

    ps = builtin(params_name) if isinstance(params_name, str) else params_name
    label = params_name if isinstance(params_name, str) else "this set"
    rows: list[dict[str, Any]] = []
    for layout in layouts:
        m = load_model(layout, kinematics, wheels)
        row: dict[str, Any] = {"params": label, "layout": layout}
        for man in ANSWER_MANEUVERS:
            res = simulate(
                m,
                ps,
                maneuver(man),
                duration=duration,
                n_samples=int(duration * 1000) + 1,
                on_divergence="stop",
            )
            s = res.summary()
            times = [v for v in s["stop_contact_s"].values() if v is not None]
            row[man] = {
                "peak_pitch_rad": float(np.max(np.abs(res["theta"]))),
                "first_stop_s": min(times) if times else None,
                "peak_stop_force_N": s["peak_stop_force_N"],
                "min_R1_N": float(np.min(res["R1"])),
                "min_R2_N": float(np.min(res["R2"])),
                "overturn_s": res.diverged_at,
            }
        for cls in road_classes:
            man = maneuver("road", cls=cls, v=speed)
            res = simulate(m, ps, man, duration=road_duration, dt=1e-3)
            on = (res["F_stop1"] != 0.0) | (res["F_stop2"] != 0.0)
            row[f"road_{cls}_on_stop_fraction"] = float(np.mean(on))
        rows.append(row)
    return rows


def answer_markdown_row(row: Mapping[str, Any]) -> str:
    """One row of the README's bounded-suspension table (the one formatting of :func:`answer_rows`)."""

    def t(x: float | None) -> str:
        return "none" if x is None else f"{x:.3f}"

    cells = [row["params"], row["layout"]]
    for man in ANSWER_MANEUVERS:
        r = row[man]
        cells += [
            f"{r['peak_pitch_rad']:.4f}",
            t(r["first_stop_s"]),
            f"{r['peak_stop_force_N']:.0f}",
            f"{r['min_R1_N']:.0f} / {r['min_R2_N']:.0f}",
        ]
    cells += [
        f"{100 * row['road_C_on_stop_fraction']:.2f}",
        f"{100 * row['road_D_on_stop_fraction']:.2f}",
    ]
    return "| " + " | ".join(cells) + " |"
