"""Section 4: hard front braking (Corno et al.: ramp over 250 ms, then held), with side views."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .document import DESIGNS, Report, Section, figure_data, fmt_t, signed_peak, simulate_design
from .traction import pitch_direction

__all__ = [
    "BrakingNumbers",
    "compute",
    "conclusions",
    "pitch_grows",
    "render",
    "SECTION",
]

#: Length of each braking run [s].
DURATION = 3.0


@dataclass
class BrakingNumbers:
    """What hard front braking does to each layout.

    Attributes
    ----------
    Fb1_N, ramp_s : float
        The held front brake force [N] and its ramp time [s].
    geometry : dict
        ``anti_dive`` and ``anti_squat`` (shares of the whole machine's load transfer the arms
        carry: :func:`icsus.analysis.checkup.anti_dive`, :func:`icsus.analysis.checkup.anti_squat`, the numbers
        ``params check`` prints, chain or shaft), ``h1_over_r1`` and ``transfer`` = Hg/(L1+L2)
        with Hg the whole machine's centre-of-mass height.
    layouts : dict
        Layout -> ``peak_theta_deg``, ``t_peak_s``, ``theta_3s_deg``, ``peak_load_transfer_N``,
        ``min_R2_N``, ``lift_off_s`` (wheel -> time or None).
    """

    Fb1_N: float
    ramp_s: float
    geometry: dict[str, float]
    layouts: dict[str, dict[str, Any]]
    figure_data: dict[str, Any] = figure_data()


def compute(ps: Any) -> BrakingNumbers:
    """The anti-dive geometry, then 3 s of braking from static equilibrium on each layout."""
    from ..inputs.maneuvers import maneuver

    man = maneuver("braking")
    from ..analysis.checkup import anti_dive, anti_squat, centre_of_mass_height

    # anti-dive: share of the braking load transfer Fb1*Hg/(L1+L2) of the whole machine that the
    # front arm's moment balance (R1 = (F1 d1 + Fb1 h1)/r1) carries without compressing the
    # spring; the one definition of params check (anti-squat with the set's own drive)
    geometry = {
        "anti_dive": anti_dive(ps) / 100.0,
        "anti_squat": anti_squat(ps) / 100.0,
        "h1_over_r1": float(ps["h1"] / ps["r1"]),
        "transfer": centre_of_mass_height(ps) / float(ps["L1"] + ps["L2"]),
    }
    runs = [simulate_design(n, ps, man, DURATION, dt=1e-3) for n in DESIGNS]
    layouts = {}
    for r in runs:
        s = r.summary()  # peaks and minima as icsus.inputs.metrics defines them
        layouts[r.model] = {
            "peak_theta_deg": math.degrees(s["theta"]["peak"]),
            "t_peak_s": s["theta"]["t_peak"],
            "theta_3s_deg": math.degrees(s["theta"]["final"]),
            "peak_load_transfer_N": signed_peak(r.load_transfer),
            "min_R2_N": s["metrics"]["min_R2"],
            "lift_off_s": r.lift_off,
        }
    return BrakingNumbers(
        Fb1_N=float(man.total_force(ps)),
        ramp_s=float(man.ramp),
        geometry=geometry,
        layouts=layouts,
        figure_data={"runs": runs, "params": ps},
    )


def pitch_grows(rec: dict[str, Any]) -> bool:
    """Whether the largest pitch is at the end of the run (it is still growing)."""
    return rec["t_peak_s"] >= DURATION - 1e-9


def conclusion_geometry(nums: BrakingNumbers) -> str:
    """Anti-dive and anti-squat, and what anti-dive above 100 % means."""
    g = nums.geometry
    return (
        f"The front arm's geometry gives {100 * g['anti_dive']:.0f} % anti-dive (h1/r1 = "
        f"{g['h1_over_r1']:.3f} against Hg/(L1+L2) = {g['transfer']:.3f}, the whole machine's "
        "centre of mass) and the rear arm "
        f"{100 * g['anti_squat']:.0f} % anti-squat: "
        + (
            "above 100 % the brake reaction through the front arm extends the front suspension "
            "instead of compressing it, so layouts whose springs resist pitch settle front up."
            if g["anti_dive"] > 1
            else "below 100 % the front suspension compresses (dives) under braking."
        )
    )


def conclusion_layout(nums: BrakingNumbers, name: str) -> str:
    """The pitch, the load transfer and the rear wheel's load of one layout."""
    rec = nums.layouts[name]
    th = rec["peak_theta_deg"]
    lift = rec["lift_off_s"]["rear"]
    return (
        f"Braking, {name}: "
        + (
            f"the pitch grows without bound ({th:.4g}° at {DURATION:g} s, {pitch_direction(th)})"
            if pitch_grows(rec)
            else f"peak pitch {abs(th):.3g}° {pitch_direction(th)} at {rec['t_peak_s']:.2f} s, "
            f"{rec['theta_3s_deg']:.3g}° at {DURATION:g} s"
        )
        + f"; peak load transfer {rec['peak_load_transfer_N']:.0f} N; the rear load "
        + (
            f"reaches zero at {lift:.3f} s (the wheel would lift; the linear model keeps it on the road)."
            if lift is not None
            else f"stays positive (minimum {rec['min_R2_N']:.0f} N)."
        )
    )


def conclusions(nums: BrakingNumbers) -> list[str]:
    """Every conclusion of the section, in the order the report states them."""
    return [conclusion_geometry(nums), *(conclusion_layout(nums, n) for n in nums.layouts)]


def render(rep: Report, nums: BrakingNumbers) -> None:
    """The geometry, the table, time histories, side-view strips and an animation."""
    from . import figures

    texts = conclusions(nums)
    rep.heading("4. Hard front braking")
    rep.para(
        f"Front brake force ramped to {nums.Fb1_N:g} N over {nums.ramp_s:g} s and held (the Aprilia "
        f"RSV1000 test quoted in thesis §2.2); {DURATION:g} s from static equilibrium."
    )
    rep.conclude(texts[0])
    _layout_table(rep, nums)
    runs = nums.figure_data.get("runs")
    if runs:
        path = figures.time_histories(
            runs,
            [
                "Fb1",
                ("theta", ("interconnected",)),
                ("theta", ("conventional", "hybrid")),
                "R1",
                "R2",
            ],
            rep.figures / "braking.png",
            title=f"Braking to Fb1 = {nums.Fb1_N:g} N over {nums.ramp_s:g} s",
        )
        rep.figure(path, "Hard braking: brake force, pitch and wheel loads.")
        _side_views(rep, nums, runs)
    for text in texts[1:]:
        rep.conclude(text)
    rep.numbers["geometry"] = {k: nums.geometry[k] for k in ("anti_dive", "anti_squat")}
    rep.numbers["braking"] = nums.layouts


def _layout_table(rep: Report, nums: BrakingNumbers) -> None:
    """Add the table of the layouts' pitch, load transfer and rear lift-off to ``rep``."""
    rep.table(
        (
            "layout",
            "peak θ [deg]",
            f"θ({DURATION:g} s) [deg]",
            "peak load transfer [N]",
            "min rear load R2 [N]",
            "rear lift-off",
        ),
        [
            (
                name,
                rec["peak_theta_deg"],
                rec["theta_3s_deg"],
                rec["peak_load_transfer_N"],
                rec["min_R2_N"],
                fmt_t(rec["lift_off_s"]["rear"]),
            )
            for name, rec in nums.layouts.items()
        ],
    )


def _side_views(rep: Report, nums: BrakingNumbers, runs: list) -> None:
    """Add each layout's side-view strip of the first second of braking and the conventional
    layout's animation to ``rep``."""
    from ..plot import sideview

    geom = sideview.Geometry.from_params(nums.figure_data["params"])
    for r in runs:
        # the first second, or until the pitch reaches 15 deg (the linear model's reach is less)
        n = int(
            min(
                np.searchsorted(r.t, 1.0),
                np.argmax(np.abs(r.theta) > math.radians(15)) or r.t.size,
            )
        )
        p = sideview.frame_strip(
            geom,
            r.t[:n],
            r.y[:n],
            r.theta[:n],
            rep.figures / f"braking_strip_{r.model}.png",
            frames=5,
            title=f"{r.model}: braking, first {r.t[n - 1]:.2f} s",
        )
        rep.figure(
            p, f"Side view of the {r.model} layout during braking (true scale; grey: at rest)."
        )
    cv_run = next(r for r in runs if r.model == "conventional")
    gif = sideview.animate(
        geom,
        cv_run.t[:1500],
        cv_run.y[:1500],
        cv_run.theta[:1500],
        rep.figures / "braking_conventional.gif",
        exaggerate=2.0,
        max_frames=30,
        title="conventional braking",
    )
    rep.figure(gif, "Animation: the conventional layout in the first 1.5 s of braking (motion ×2).")


SECTION = Section("braking", compute, render)
