"""Section 5: a half-sine bump crossed at speed, and an ISO 8608 road with ISO 2631-1 comfort at
the rider's seat."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .document import DESIGNS, Report, Section, figure_data, simulate_design

__all__ = [
    "RoadNumbers",
    "bump_pitches",
    "compute",
    "conclusions",
    "render",
    "SECTION",
]

#: A peak pitch below this is round-off: the bump does not pitch the chassis [deg].
NO_PITCH_DEG = 1e-6
#: The bump run and the road run [s]; the comfort RMS discards the start by the rule of
#: icsus.inputs.metrics.default_discard (1 s of the 10 s road).
BUMP_S, ROAD_S = 3.0, 10.0
#: Output step of the road run [s], the sampling of the seat's Wk filter (icsus.inputs.comfort): at
#: 500 Hz the seat Wk RMS on sport is within 0.2 % of its value at 1000 Hz, 17 % faster.
ROAD_DT = 2e-3


@dataclass
class RoadNumbers:
    """Bump and random-road response of each layout.

    Attributes
    ----------
    bump : dict
        ``height_m``, ``length_m``, ``v_m_s`` of the half-sine bump.
    road : dict
        ``cls`` (ISO 8608 class), ``v_m_s`` and ``seed`` of the random road.
    pitch_moment_arm_m : float
        d2·L2/r2 − d1·L1/r1: the interconnection spring force's pitching lever [m].
    layouts : dict
        Layout -> ``bump_peak_y_mm``, ``bump_peak_theta_deg``, ``bump_theta_3s_deg``,
        ``bump_min_R1_N``, ``bump_min_R2_N``, ``bump_lift_off_s``, ``road_seat_wk_rms_m_s2``
        (Wk-weighted RMS of the vertical acceleration at the rider's seat, where pitch adds to
        heave), ``road_cg_wk_rms_m_s2`` (the same at the centre of mass, for comparison) and
        ``road_comfort`` (ISO 2631-1 Annex C label of the seat value).
    """

    bump: dict[str, float]
    road: dict[str, Any]
    pitch_moment_arm_m: float
    layouts: dict[str, dict[str, Any]]
    figure_data: dict[str, Any] = figure_data()


def compute(ps: Any) -> RoadNumbers:
    """3 s over the bump and 10 s of a class C road at 20 m/s on each layout."""
    from ..analysis.ride import seat_accelerations
    from ..inputs import comfort
    from ..inputs.maneuvers import maneuver
    from ..inputs.metrics import default_discard

    bump = maneuver("bump")
    road_settings = {"cls": "C", "v": 20.0, "seed": 1}
    road = maneuver("road", **road_settings)  # each tyre on its contact patch
    runs = [simulate_design(n, ps, bump, BUMP_S, dt=1e-3) for n in DESIGNS]
    roads = [simulate_design(n, ps, road, ROAD_S, dt=ROAD_DT) for n in DESIGNS]
    discard = default_discard("road", ROAD_S)
    layouts = {}
    for r, rr in zip(runs, roads, strict=True):
        seat, _ = seat_accelerations(ps, rr["yddot"], rr["thetaddot"])
        aw = comfort.weighted_rms(seat, 1.0 / ROAD_DT, "Wk", discard_s=discard)
        aw_cg = float(rr.summary()["metrics"]["rms_wk_accel"])  # icsus.inputs.metrics, at the CoM
        s = r.summary()  # peaks and minima as icsus.inputs.metrics defines them
        layouts[r.model] = {
            "bump_peak_y_mm": 1e3 * s["y"]["peak"],
            "bump_peak_theta_deg": math.degrees(s["theta"]["peak"]),
            "bump_theta_3s_deg": math.degrees(s["theta"]["final"]),
            "bump_min_R1_N": s["metrics"]["min_R1"],
            "bump_min_R2_N": s["metrics"]["min_R2"],
            "bump_lift_off_s": r.lift_off,
            "road_seat_wk_rms_m_s2": aw,
            "road_cg_wk_rms_m_s2": aw_cg,
            "road_comfort": comfort.comfort_label(aw),
        }
    arm = float(ps["d2"]) * float(ps["L2"]) / float(ps["r2"]) - float(ps["d1"]) * float(
        ps["L1"]
    ) / float(ps["r1"])
    return RoadNumbers(
        bump={"height_m": float(bump.height), "length_m": float(bump.length), "v_m_s": bump.v},
        road={"cls": road_settings["cls"], "v_m_s": road_settings["v"], "seed": 1},
        pitch_moment_arm_m=arm,
        layouts=layouts,
        figure_data={
            "runs": runs,
            "roads": roads,
            "bump_title": bump.prepare(ps, BUMP_S).description,
        },
    )


def bump_pitches(rec: dict[str, Any]) -> bool:
    """Whether the bump pitches the chassis by more than round-off (:data:`NO_PITCH_DEG`)."""
    return abs(rec["bump_peak_theta_deg"]) >= NO_PITCH_DEG


def conclusion_road(nums: RoadNumbers) -> str:
    """Which layout is most and least comfortable at the rider's seat on the random road."""
    L = nums.layouts
    best = min(L, key=lambda n: L[n]["road_seat_wk_rms_m_s2"])
    worst = max(L, key=lambda n: L[n]["road_seat_wk_rms_m_s2"])
    return (
        f"On the class {nums.road['cls']} road the Wk-weighted vertical acceleration at the rider's "
        f"seat is lowest on the {best} layout ({L[best]['road_seat_wk_rms_m_s2']:.3f} m/s², "
        f"{L[best]['road_comfort']}) and highest on the {worst} layout "
        f"({L[worst]['road_seat_wk_rms_m_s2']:.3f} m/s², {L[worst]['road_comfort']})."
    )


def conclusion_bump_pitch(nums: RoadNumbers) -> str:
    """Whether road input reaches the interconnected chassis's pitch."""
    ic, cv = nums.layouts["interconnected"], nums.layouts["conventional"]
    if not bump_pitches(ic):
        return (
            f"The bump does not pitch the interconnected chassis at all (peak |θ| = "
            f"{abs(ic['bump_peak_theta_deg']):.1e}°, round-off): the one spring's force F gives the "
            f"pitching moment F·(d2·L2/r2 − d1·L1/r1) = F·({nums.pitch_moment_arm_m:.1e} m), zero by "
            f"the equilibrium condition, so road input reaches heave only; the conventional chassis "
            f"pitches by up to {abs(cv['bump_peak_theta_deg']):.2f}°."
        )
    return (
        f"The bump pitches the interconnected chassis by up to "
        f"{abs(ic['bump_peak_theta_deg']):.3g}° and leaves it at {ic['bump_theta_3s_deg']:.3g}° at "
        f"{BUMP_S:g} s; the conventional chassis by up to {abs(cv['bump_peak_theta_deg']):.2g}°, "
        f"{cv['bump_theta_3s_deg']:.2g}° at {BUMP_S:g} s."
    )


def conclusions(nums: RoadNumbers) -> list[str]:
    """Every conclusion of the section, in the order the report states them."""
    return [conclusion_road(nums), conclusion_bump_pitch(nums)]


def render(rep: Report, nums: RoadNumbers) -> None:
    """The table, the bump and road figures, the conclusions."""
    from . import figures

    b, r = nums.bump, nums.road
    rep.heading("5. Road input: a bump and a random road")
    rep.para(
        f"A half-sine bump {b['height_m'] * 1e3:g} mm high and {b['length_m']:g} m long crossed at "
        f"{b['v_m_s']:g} m/s (the rear wheel meets it a wheelbase later), {BUMP_S:g} s; then "
        f"{ROAD_S:g} s of an ISO 8608 class {r['cls']} road at {r['v_m_s']:g} m/s (each tyre "
        "riding the road averaged over its contact patch, patch1 and patch2) with the "
        "ISO 2631-1 Wk-weighted RMS of the vertical acceleration at the rider's seat, "
        "ÿ − x_seat·θ̈ (first second discarded); the same at the centre of mass for comparison."
    )
    rep.table(
        (
            "layout",
            "bump: peak y [mm]",
            "bump: peak θ [deg]",
            "bump: min R1 [N]",
            "bump: min R2 [N]",
            f"road {r['cls']}: seat a_w,Wk [m/s²]",
            "ISO 2631-1 Annex C (seat)",
            f"road {r['cls']}: CoM a_w,Wk [m/s²]",
        ),
        [
            (
                name,
                rec["bump_peak_y_mm"],
                rec["bump_peak_theta_deg"],
                rec["bump_min_R1_N"],
                rec["bump_min_R2_N"],
                rec["road_seat_wk_rms_m_s2"],
                rec["road_comfort"],
                rec["road_cg_wk_rms_m_s2"],
            )
            for name, rec in nums.layouts.items()
        ],
    )
    fd = nums.figure_data
    if fd:
        path = figures.time_histories(
            fd["runs"],
            ["zr1", "y", "theta", "R1"],
            rep.figures / "bump.png",
            title=fd["bump_title"],
        )
        rep.figure(path, "Half-sine bump: road under the front wheel, heave, pitch, front load.")
        path = figures.time_histories(
            fd["roads"],
            ["zr1", "yddot", "theta"],
            rep.figures / f"road_{r['cls']}.png",
            title=fd["roads"][0].description,
        )
        rep.figure(path, f"ISO 8608 class {r['cls']} road at {r['v_m_s']:g} m/s.")
    for text in conclusions(nums):
        rep.conclude(text)
    rep.numbers["bump_and_road"] = nums.layouts


SECTION = Section("bump and road", compute, render)
