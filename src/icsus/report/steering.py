"""Section: the thesis's hub-centre steering (§6): its lock-up, a mobile default and the optimum."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .document import Report, Section, figure_data, numbers_of

__all__ = ["SteeringNumbers", "compute", "conclusions", "render", "SECTION"]

#: Bump steer a designer would accept, deg of steer per 10 mm of wheel travel (estimate: a
#: conventional fork has none by construction; 0.1 deg over 10 mm is about 2 mm of lateral
#: contact-patch walk at 1.4 m wheelbase per 100 mm of travel, well under a rider's notice).
ACCEPTABLE_DEG_PER_10MM = 0.1
#: The thesis's layout, and the one every other is compared with.
THESIS = "four-rod"


@dataclass
class SteeringNumbers:
    """Linkage figures of every layout on the set's points, and the default layout's optimum.

    All bump steer in deg per 10 mm of wheel travel, lengths in mm, angles in deg.
    """

    layouts: dict[str, dict[str, Any]]  # layout -> figures (or {"error": ...})
    optimum: dict[str, Any]  # the default layout's optimization: design, factor, bounds, KKT
    default: str = "parallelogram"  # the set's own layout
    linkage_set: str = "sport"  # the built-in set whose [steering] table gave the points
    figure_data: dict[str, Any] = figure_data()


def _figures(res) -> dict[str, Any]:
    rec = res.record()
    c = rec["curves"]
    return {
        "loop_closure_residual_m": rec["loop_closure_residual"],
        "mobility": rec["mobility"],
        "mobility_static": rec["mobility_static"],
        "gruebler": rec["gruebler"],
        "rod_length_mismatch_mm": rec["rod_length_mismatch_max_m"] * 1e3,
        "locking_rod": (rec["lock_up"] or {}).get("rod"),
        "steering_ratio": rec["steering_ratio"],
        "steering_ratio_range": rec["steering_ratio_range"],
        "bump_steer_deg_per_10mm": rec["bump_steer_deg_per_10mm"],
        "peak_bump_steer_deg_per_10mm": rec["bump_steer_peak_deg_per_10mm"],
        "peak_straight_deg_per_10mm": rec["bump_steer_peak_straight_ahead_deg_per_10mm"],
        "trail_mm": rec["trail_m"] * 1e3,
        "trail_range_mm": [min(c["trail_vs_travel_m"]) * 1e3, max(c["trail_vs_travel_m"]) * 1e3],
        "caster_range_deg": [min(c["caster_vs_travel_deg"]), max(c["caster_vs_travel_deg"])],
        "steer_at_full_droop_deg": c["delta_vs_travel_deg"][0],
        "steer_lock_deg": rec["steer_lock_deg"],
        "transmission_min_deg": min(rec["transmission_min_deg"].values()),
    }


def linkage_set(ps: Any) -> str:
    """The built-in set whose [steering] linkage is laid out on ``ps``'s front swingarm (the
    same ``l1``, ``alpha1``, ``rho1``); ``sport`` when none is."""
    from ..analysis import steering as st
    from ..params import builtin, builtin_names

    for name in sorted(builtin_names(), key=lambda n: n != "sport"):
        b = builtin(name)
        if all(n in ps and n in b and b[n] == ps[n] for n in st.SHARED):
            return name
    return "sport"


def compute(ps: Any) -> SteeringNumbers:
    """Every layout of the [steering] points of :func:`linkage_set` on the report's front
    swingarm, and the optimum of the set's own (default) layout."""
    from ..analysis import steering as st
    from ..errors import IcsusError

    source = linkage_set(ps)
    default = st.load_geometry(source, suspension=ps)
    layouts, results = {}, {}
    for lay in st.LAYOUTS:
        try:
            results[lay] = st.analyse(st.load_geometry(source, layout=lay, suspension=ps))
        except IcsusError as err:  # a layout these points do not assemble is a finding
            layouts[lay] = {"error": str(err)}
            continue
        layouts[lay] = _figures(results[lay])
    opt = st.optimize_bump_steer(default)
    res_opt = opt.result
    v0 = default.values
    optimum = {
        **opt.record(),
        "after": _figures(res_opt),
        "moved_mm": {k: (v - opt.start[k]) * 1e3 for k, v in opt.design.items()},
        "static_ratio_start": results[default.layout].static["steering_ratio"]
        if default.layout in results
        else float("nan"),
        "steer_lock_deg": math.degrees(v0["steer_lock"]),
    }
    return SteeringNumbers(
        layouts=layouts,
        optimum=optimum,
        default=default.layout,
        linkage_set=source,
        figure_data={"results": results, "optimum": res_opt},
    )


def _conclusion_thesis(nums: SteeringNumbers) -> str | None:
    """The thesis's four-rod linkage: whether it assembles, steers and rides, or locks."""
    four = nums.layouts.get(THESIS, {})
    if "error" in four:
        return f"The thesis's four-rod linkage does not assemble on these points: {four['error']}"
    if not four:
        return None
    locks = four["mobility"] < 2
    return (
        f"The thesis's four-rod linkage (Fig 5.3) has mobility {four['mobility']} "
        f"(Kutzbach-Gruebler {four['gruebler']}, {four['mobility_static']} at static "
        "straight-ahead from the Jacobian's rank)"
        + (
            f": it locks. With the loop closed on each stage's first rod, the "
            f"{four['locking_rod']} rod would have to change length by up to "
            f"{four['rod_length_mismatch_mm']:.1f} mm over travel x steer, so with rigid rods "
            "the steering locks the front suspension; the thesis's paired rods need one rod "
            "per stage, a sliding end or compliance."
            if locks
            else ": it steers and rides on these points."
        )
    )


def _conclusion_default(nums: SteeringNumbers) -> str | None:
    """The default layout: its mobility, caster, trail and bump steer on the thesis's points."""
    d = nums.layouts.get(nums.default, {})
    if not d or "error" in d:
        return None
    ok = ACCEPTABLE_DEG_PER_10MM
    c_lo, c_hi = d["caster_range_deg"]
    t_lo, t_hi = d["trail_range_mm"]
    return (
        f"The default {nums.default} layout has mobility {d['mobility']}: it steers and "
        f"rides. Its kingpin keeps its caster ({c_lo:.2f}-{c_hi:.2f} deg over the travel) and "
        f"trail stays at {t_lo:.0f}-{t_hi:.0f} mm with the handlebar straight, but the "
        f"thesis's rod points give it bump steer {d['bump_steer_deg_per_10mm']:+.2f} deg per "
        f"10 mm at static and a peak of {d['peak_bump_steer_deg_per_10mm']:.2f} over travel x "
        f"steer (+-{d['steer_lock_deg']:.0f} deg of lock), "
        + ("above" if d["peak_bump_steer_deg_per_10mm"] > ok else "within")
        + f" the {ok:g} deg per 10 mm a designer would accept."
    )


def _conclusion_relay_rod(nums: SteeringNumbers) -> str | None:
    """The kingpin on the swingarm alone (relay-rod): caster and trail follow the arm."""
    arm = nums.layouts.get("relay-rod", {})
    if not arm or "error" in arm:
        return None
    c_lo, c_hi = arm["caster_range_deg"]
    t_lo, t_hi = arm["trail_range_mm"]
    return (
        f"With the kingpin on the swingarm alone (relay-rod) caster follows the arm, "
        f"{c_lo:.1f}-{c_hi:.1f} deg, and trail {t_lo:.0f}-{t_hi:.0f} mm over the travel: the "
        "parallelogram's upper arm is what keeps rake and trail."
    )


def _conclusions_optimum(opt: dict[str, Any]) -> list[str]:
    """The optimum's two conclusions: what IPOPT gains (and the larger box), and its cost."""
    ok = ACCEPTABLE_DEG_PER_10MM
    moved = ", ".join(f"{k} {v:+.0f} mm" for k, v in opt["moved_mm"].items())
    act = [a["text"] for a in opt["active_bounds"]]
    line = (
        f"IPOPT moves the rod ends ({moved}) and cuts the peak bump steer over the whole "
        f"travel x steer range by a factor {opt['improvement_factor']:.1f}, to "
        f"{opt['bump_steer_peak_deg_per_10mm']:.3f} deg per 10 mm (straight ahead "
        f"{opt['bump_steer_peak_straight_ahead_deg_per_10mm']:.3f}), at the static ratio "
        f"{opt['steering_ratio']:.4f} (target {opt['steering_ratio_target']:.4f}) with caster "
        f"constant to {opt['caster_range_deg']:.3f} deg and trail to "
        f"{opt['trail_range_m'] * 1e3:.2f} mm (KKT stationarity {opt['kkt']['stationarity']:.1e}); "
        + ("active: " + "; ".join(act) if act else "no bound is active")
        + "."
    )
    lb = opt.get("larger_box")
    if lb and "error" not in lb:
        line += (
            f" The optimum sits on the packaging box: a box of +-{lb['box_m'] * 1e3:.0f} mm "
            f"gives {lb['bump_steer_peak_deg_per_10mm']:.3f} deg per 10 mm ({lb['gain']:+.0%})."
        )
    elif lb:
        line += f" The optimum sits on the packaging box; a larger box: {lb['error']}"
    lo, hi = opt["steering_ratio_range"]
    cost = (
        f"Its cost: the steering ratio varies over the steer range by {lo:.3f}-{hi:.3f} "
        f"(band +-{opt['steering_ratio_band']:.0%}), and the rod ends move by up to "
        f"{max(abs(v) for v in opt['moved_mm'].values()):.0f} mm, a packaging question; "
        + (
            "the peak is still above the acceptable bump steer."
            if opt["bump_steer_peak_deg_per_10mm"] > ok
            else "the peak is within the acceptable bump steer."
        )
    )
    return [line, cost]


def conclusions(nums: SteeringNumbers) -> list[str]:
    """What the numbers say: the thesis's lock-up, the mobile default, the optimum and its cost."""
    out = [
        text
        for text in (
            _conclusion_thesis(nums),
            _conclusion_default(nums),
            _conclusion_relay_rod(nums),
        )
        if text is not None
    ]
    if nums.optimum:
        out += _conclusions_optimum(nums.optimum)
    return out


def render(rep: Report, nums: SteeringNumbers) -> None:
    """Table of every layout and the optimum, figures of the linkage and against travel."""
    from ..plot.steering import plot_curves, plot_linkage, plot_travel_curves

    rep.heading("Steering linkage (thesis §6)")
    rep.para(
        "The hub-centre steering of the thesis's Fig 5.3 (handlebar lever, a tie-rod pair to a "
        "bracket on the front swingarm, a second pair to the hub carrier, kingpin at the axle) "
        "and the layouts that can move: one rod per stage (relay-rod), ball-and-slider second "
        "rods (slider-pair), the single-rod Tesi/Vyrus layout, and the default: one rod per stage "
        "with the hub carrier on a parallelogram. Each is solved exactly by Newton on the emitted "
        "loop closure over the travel and the steer range (the wheel's lock each side at static "
        f"ride height); the linkage points are the {nums.linkage_set} set's [steering] table "
        "(estimates, kingpin at GSX-R1000 rake and trail), laid out for the front swingarm of "
        "this report's parameters. Mobility is the number of coordinates minus the rank of "
        "every rod's constraint Jacobian, its least over static and the grid."
    )
    rows = []
    entries = [*nums.layouts.items(), (f"{nums.default} optimized", nums.optimum.get("after"))]
    for name, f in entries:
        if not f:
            continue
        if "error" in f:
            rows.append((name, "-", "-", "-", "-", "-", "-", "-", "does not assemble"))
            continue
        rows.append(
            (
                name,
                f["mobility"],
                f"{f['rod_length_mismatch_mm']:.1f}",
                f["steering_ratio"],
                f["bump_steer_deg_per_10mm"],
                f["peak_bump_steer_deg_per_10mm"],
                f"{f['caster_range_deg'][0]:.1f}-{f['caster_range_deg'][1]:.1f}",
                f"{f['trail_range_mm'][0]:.0f}-{f['trail_range_mm'][1]:.0f}",
                f"{f['loop_closure_residual_m']:.1e}",
            )
        )
    rep.table(
        (
            "layout",
            "mobility",
            "rod mismatch [mm]",
            "ratio [-]",
            "bump steer [deg/10 mm]",
            "peak over travel x steer [deg/10 mm]",
            "caster over travel [deg]",
            "trail over travel [mm]",
            "closure residual [m]",
        ),
        rows,
    )
    res = nums.figure_data.get("results", {})
    if res:
        if nums.default in res:
            path = rep.figures / "steering_linkage.png"
            plot_linkage(res[nums.default], path)
            rep.figure(
                path,
                f"The {nums.default} linkage straight ahead at full droop, static and full bump.",
            )
        curves = {k: res[k] for k in (THESIS, nums.default) if k in res}
        curves[f"{nums.default} optimized"] = nums.figure_data["optimum"]
        path = rep.figures / "steering_travel.png"
        plot_travel_curves(curves, path)
        rep.figure(
            path,
            "Bump steer (straight ahead and at the locks), trail and caster against travel: the "
            "thesis's four-rod (closed on its first rods), the mobile default and its optimum.",
        )
        for key, r in (("start", res.get(nums.default)), ("optimum", nums.figure_data["optimum"])):
            if r is None:
                continue
            path = rep.figures / f"steering_delta_{key}.png"
            plot_curves(r, path)
            rep.figure(path, f"Steer angle and bump steer against travel, {nums.default} {key}.")
    for text in conclusions(nums):
        rep.conclude(text)
    rep.numbers.update({"steering": numbers_of(nums)})


SECTION = Section("steering", compute, render)
