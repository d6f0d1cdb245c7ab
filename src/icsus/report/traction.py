"""Section 3: the thesis's §5 run, a constant traction force switched on at t = 0, 10 s and 20 s."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .document import DESIGNS, Report, Section, figure_data, fmt_t, signed_peak, simulate_design

__all__ = [
    "TractionNumbers",
    "compute",
    "conclusions",
    "pitch_direction",
    "pitch_settles",
    "pitch_unbounded",
    "render",
    "SECTION",
]

#: The run lengths [s].
DURATIONS = (10.0, 20.0)
#: A pitch angle whose change from 10 s to 20 s is below this share of its value has settled.
SETTLED_REL = 0.01


@dataclass
class TractionNumbers:
    """What the traction step does to each layout.

    Attributes
    ----------
    Ft2_N : float
        The traction force [N].
    thesis_as_printed : dict
        ``diverged_at_s`` (or None), ``growth_rate_1_per_s`` (fitted to |θ|),
        ``largest_eigenvalue_real_1_per_s``, ``R1_start_N``, ``R2_start_N``, ``lift_off_s``.
    layouts : dict
        Layout -> ``theta_10s_deg``, ``theta_20s_deg``, ``peak_theta_deg``, ``y_20s_mm``,
        ``peak_load_transfer_N``, ``final_load_transfer_N``, ``lift_off_s`` (wheel -> time or
        None), ``first_lift_off_s``; the interconnected layout also
        ``theta_ratio_20s_over_10s``, ``initial_pitch_acceleration_rad_s2`` and
        ``theta_20s_predicted_rigid_deg`` (½·θ̈(0)·t²).
    rigid_body_load_transfer_N : float
        Ft2·H/(L1+L2) [N].
    figure_claims : dict
        :meth:`icsus.analysis.thesis_figures.FigureClaims.to_dict`: §5's sentences about Figs 4.2-4.5,
        the readings of the equations and, per reading, whether it reproduces each sentence.
    """

    Ft2_N: float
    thesis_as_printed: dict[str, Any]
    layouts: dict[str, dict[str, Any]]
    rigid_body_load_transfer_N: float
    figure_claims: dict[str, Any] | None = None
    figure_data: dict[str, Any] = figure_data()
    #: Tyred conventional model: its steady load transfer (static gain) and the whole-machine
    #: closed form Ft2·H_total/(L1+L2), with H_total the combined centre-of-mass height [N, m].
    tyred_transfer: dict[str, float] | None = None


def compute(ps: Any) -> TractionNumbers:
    """Run the step on thesis-as-printed (from x0 = 0) and the corrected layouts (from rest)."""
    from ..analysis import linear, thesis_figures
    from ..inputs.maneuvers import maneuver

    man = maneuver("traction-step")
    Ft2 = float(man.force(ps))
    runs = {
        (name, d): simulate_design(name, ps, man, d, on_divergence="stop")
        for d in DURATIONS
        for name in ("thesis-as-printed", *DESIGNS)
    }
    # thesis as printed: exponential divergence; its rate against the largest eigenvalue of A
    tp = runs[("thesis-as-printed", DURATIONS[-1])]
    A = linear.linearize("thesis-as-printed", ps, x0=np.zeros(4)).A
    th = np.abs(tp.theta)
    sel = (th > 1e-1) & (th < 1e5)  # past the start-up transient
    rate = float(np.polyfit(tp.t[sel], np.log(th[sel]), 1)[0]) if sel.sum() > 5 else float("nan")
    printed = {
        "diverged_at_s": tp.diverged_at,
        "growth_rate_1_per_s": rate,
        "largest_eigenvalue_real_1_per_s": float(np.max(np.linalg.eigvals(A).real)),
        "R1_start_N": float(tp.R1[0]),
        "R2_start_N": float(tp.R2[0]),
        "lift_off_s": tp.lift_off,
    }
    layouts = {}
    for name in DESIGNS:
        r10, r20 = runs[(name, DURATIONS[0])], runs[(name, DURATIONS[-1])]
        s10, s20 = r10.summary(), r20.summary()
        layouts[name] = {
            "theta_10s_deg": math.degrees(s10["theta"]["final"]),
            "theta_20s_deg": math.degrees(s20["theta"]["final"]),
            "peak_theta_deg": math.degrees(s20["theta"]["peak"]),
            "y_20s_mm": 1e3 * s20["y"]["final"],
            "peak_load_transfer_N": signed_peak(r20.load_transfer),
            "final_load_transfer_N": float(r20.load_transfer[-1]),
            "lift_off_s": r20.lift_off,
            "first_lift_off_s": r20.lift_off_time,
        }
    ic10, ic20 = runs[("interconnected", DURATIONS[0])], runs[("interconnected", DURATIONS[-1])]
    thdd0 = float(ic20["thetaddot"][1])
    layouts["interconnected"].update(
        {
            "theta_ratio_20s_over_10s": float(ic20.theta[-1] / ic10.theta[-1]),
            "initial_pitch_acceleration_rad_s2": thdd0,
            "theta_20s_predicted_rigid_deg": math.degrees(0.5 * thdd0 * DURATIONS[-1] ** 2),
        }
    )
    short = [simulate_design(n, ps, man, 2.0, dt=1e-3) for n in ("conventional", "hybrid")]
    return TractionNumbers(
        Ft2_N=Ft2,
        thesis_as_printed=printed,
        layouts=layouts,
        rigid_body_load_transfer_N=Ft2 * float(ps["H"]) / (float(ps["L1"]) + float(ps["L2"])),
        figure_claims=thesis_figures.figure_claims(ps).to_dict(),
        tyred_transfer=_tyred_transfer(ps, Ft2),
        figure_data={"runs": runs, "short": short},
    )


def pitch_direction(theta_deg: float) -> str:
    """``front up`` for negative pitch, ``front down`` for positive (θ positive nose down)."""
    return "front up" if theta_deg < 0 else "front down"


def pitch_unbounded(rec: dict[str, Any]) -> bool:
    """Whether the pitch is still growing at 20 s: its largest value is the last and |θ| at
    least 1.5 times what it was at 10 s (a rigid mode under a constant moment gives 4)."""
    th10, th20 = abs(rec["theta_10s_deg"]), abs(rec["theta_20s_deg"])
    return th20 >= abs(rec["peak_theta_deg"]) * (1 - 1e-9) and th20 > 1.5 * th10


def pitch_settles(rec: dict[str, Any]) -> bool:
    """Whether θ at 20 s differs from θ at 10 s by less than :data:`SETTLED_REL` of its value."""
    th10, th20 = rec["theta_10s_deg"], rec["theta_20s_deg"]
    return abs(th20 - th10) <= SETTLED_REL * max(abs(th20), 1e-12)


def conclusion_as_printed(nums: TractionNumbers) -> str:
    """What the as-printed equations do from x0 = 0."""
    p = nums.thesis_as_printed
    rate, lam = p["growth_rate_1_per_s"], p["largest_eigenvalue_real_1_per_s"]
    start = (
        f"with no preload the wheel loads start at R1 = {p['R1_start_N']:.0f} N, "
        f"R2 = {p['R2_start_N']:.0f} N"
    )
    if math.isfinite(rate) and rate > 0 and p["diverged_at_s"] is not None:
        return (
            f"As printed, the equations do not describe a motorcycle at rest: from x0 = 0 the heave "
            f"and pitch grow exponentially at {rate:.2f} 1/s (the largest eigenvalue of the printed "
            f"equations' state matrix is {lam:.2f} 1/s) and pass 10^6 {fmt_t(p['diverged_at_s'])}; "
            f"{start}, so the weight is carried by nothing."
        )
    return (
        f"As printed, the equations stay below 10^6 for the whole run (largest eigenvalue of their "
        f"state matrix {lam:.2f} 1/s); {start}."
    )


def reproducing(claims: dict[str, Any], key: str) -> list[str]:
    """The readings that reproduce §5's sentence ``key``."""
    return [name for name, v in claims["verdicts"].items() if v[key]]


def conclusion_figures(nums: TractionNumbers) -> str:
    """Which reading of the equations reproduces what §5 says about Figs 4.2-4.5."""
    c = nums.figure_claims
    n = len(c["statements"])
    complete = [name for name, v in c["verdicts"].items() if all(v.values())]
    score = {name: sum(v.values()) for name, v in c["verdicts"].items()}
    back = reproducing(c, "heave_tends_back_20s")
    beyond = c["numbers"]["as-printed"]["beyond_1m_at_s"]
    first = (
        f"Tested sentence by sentence (icsus verify --figures), the reading(s) {', '.join(complete)} "
        f"reproduce all {n} sentences §5 writes about Figs 4.2-4.5"
        if complete
        else "Tested sentence by sentence (icsus verify --figures), no reading of the equations "
        f"reproduces all {n} sentences §5 writes about Figs 4.2-4.5"
    )
    return (
        f"{first}: the as-printed equations reproduce {score['as-printed']} of {n}"
        + (f" (their heave leaves a millimetre axis after {beyond:.2f} s)" if beyond else "")
        + f", the corrected derivation {score['corrected']} of {n}; "
        + (f"only {', '.join(back)}" if back else "no reading")
        + " reproduces the heave that 'tends to get back from negative displacement' by 20 s."
    )


def conclusion_interconnected(nums: TractionNumbers) -> str:
    """Whether the corrected interconnected layout holds its pitch under traction."""
    rec = nums.layouts["interconnected"]
    th10, th20 = rec["theta_10s_deg"], rec["theta_20s_deg"]
    ratio = rec["theta_ratio_20s_over_10s"]
    if pitch_unbounded(rec):
        return (
            f"Corrected, the interconnected motorcycle pitches without bound under a steady traction "
            f"force: θ = {th10:.4g}° at 10 s and {th20:.4g}° at 20 s, a ratio of {ratio:.3f} "
            f"(quadratic growth gives 4); ½·θ̈(0)·t² with θ̈(0) = "
            f"{rec['initial_pitch_acceleration_rad_s2']:.4g} rad/s² predicts "
            f"{rec['theta_20s_predicted_rigid_deg']:.4g}° at 20 s. This is the rigid pitch mode; the "
            "linear model is far outside its validity long before, but the concept cannot hold the "
            "chassis level alone."
        )
    return (
        f"Corrected, the interconnected motorcycle holds its pitch under a steady traction force: "
        f"θ = {th10:.4g}° at 10 s and {th20:.4g}° at 20 s ({pitch_direction(th20)})."
    )


def conclusion_layout(nums: TractionNumbers, name: str) -> str:
    """Whether a layout with pitch stiffness settles, its load transfer and any lift-off."""
    rec = nums.layouts[name]
    th20 = rec["theta_20s_deg"]
    lifted = {w: t for w, t in rec["lift_off_s"].items() if t is not None}
    how = (
        "settles"
        if pitch_settles(rec)
        else "pitches without bound"
        if pitch_unbounded(rec)
        else "has not settled by 20 s"
    )
    return (
        f"The {name} layout {how}: θ(20 s) = {th20:.3f}° ({pitch_direction(th20)}) with a "
        f"{'steady ' if how == 'settles' else ''}load transfer of "
        f"{rec['final_load_transfer_N']:.1f} N to the rear (the rigid-body value Ft2·H/(L1+L2) is "
        f"{nums.rigid_body_load_transfer_N:.1f} N), peak {rec['peak_load_transfer_N']:.1f} N; "
        + (f"wheel lift-off {lifted}." if lifted else "neither wheel load reaches zero.")
    )


def _tyred_transfer(ps: Any, Ft2: float) -> dict[str, float]:
    """Steady traction load transfer of the tyred conventional model against the closed form."""
    from ..analysis.linear import linearize
    from ..engine.model import model

    ss = linearize(model("conventional", wheels="tyred"), ps)
    gain = ss.static_gain()[ss.output_names.index("load_transfer"), ss.input_names.index("Ft2")]
    mass = float(ps["m"] + ps["m1"] + ps["m2"])
    h_total = float(ps["m"] * ps["H"] + ps["m1"] * ps["rho1"] + ps["m2"] * ps["rho2"]) / mass
    return {
        "model_N": Ft2 * float(gain),
        "whole_machine_N": Ft2 * h_total / (float(ps["L1"]) + float(ps["L2"])),
        "H_total_m": h_total,
        "H_m": float(ps["H"]),
        "m1_kg": float(ps["m1"]),
        "m2_kg": float(ps["m2"]),
    }


def conclusion_tyred_transfer(nums: TractionNumbers) -> str:
    """The unsprung masses' share of the inertia: the tyred models' whole-machine load transfer."""
    t = nums.tyred_transfer or {}
    return (
        f"With tyred wheels the unsprung masses ({t['m1_kg']:g} + {t['m2_kg']:g} kg) accelerate "
        "with the machine, a = Ft2/(m + m1 + m2), their d'Alembert forces acting at axle height: "
        f"the steady load transfer of the tyred conventional model is {t['model_N']:.1f} N, the "
        f"whole-machine value Ft2·H_total/(L1+L2) = {t['whole_machine_N']:.1f} N with the combined "
        f"centre of mass at H_total = {t['H_total_m']:.4f} m; the sprung mass alone at "
        f"H = {t['H_m']:g} m would give {nums.rigid_body_load_transfer_N:.1f} N."
    )


def conclusions(nums: TractionNumbers) -> list[str]:
    """Every conclusion of the section, in the order the report states them."""
    return [
        conclusion_as_printed(nums),
        *([conclusion_figures(nums)] if nums.figure_claims else []),
        conclusion_interconnected(nums),
        *(conclusion_layout(nums, n) for n in ("conventional", "hybrid")),
        *([conclusion_tyred_transfer(nums)] if nums.tyred_transfer else []),
    ]


def render(rep: Report, nums: TractionNumbers) -> None:
    """The as-printed divergence, the corrected layouts' table and figures, the conclusions."""
    from . import figures

    Ft2 = nums.Ft2_N
    runs = nums.figure_data.get("runs")
    texts = conclusions(nums)
    rep.heading("3. The thesis's traction manoeuvre (§5, Figs 4.2-4.5)")
    rep.para(
        f"A constant traction force Ft2 = {Ft2:g} N switched on at t = 0, run for 10 s and 20 s. "
        "thesis-as-printed is integrated from x0 = 0 as the thesis's Simulink run was (it has no "
        "static equilibrium); the corrected layouts start from their static equilibrium."
    )
    if runs:
        path = figures.time_histories(
            [runs[("thesis-as-printed", DURATIONS[-1])]],
            ["y", "theta"],
            rep.figures / "traction_thesis_as_printed.png",
            title=f"thesis-as-printed, Ft2 = {Ft2:g} N from x0 = 0 (run stopped at divergence)",
            logy=("y", "theta"),
        )
        rep.figure(path, "Equations as printed: heave and pitch magnitude on a log scale.")
    rep.conclude(texts.pop(0))
    if nums.figure_claims:
        _claims_table(rep, nums.figure_claims)
        rep.conclude(texts.pop(0))
    _layout_table(rep, nums)
    if runs:
        _layout_figures(rep, nums, runs)
    for text in texts:
        rep.conclude(text)
    rep.numbers["traction"] = {
        "Ft2_N": Ft2,
        "thesis-as-printed": nums.thesis_as_printed,
        **nums.layouts,
        "rigid_body_load_transfer_N": nums.rigid_body_load_transfer_N,
        "tyred_load_transfer": nums.tyred_transfer,
        "thesis_figures": nums.figure_claims,
    }


def _claims_table(rep: Report, claims: dict[str, Any]) -> None:
    """Add the table of §5's statements on its figures, held or not by each layout, to ``rep``."""
    rep.table(
        ("§5 says", *claims["verdicts"]),
        [
            (
                f"{st['figure']}: “{st['quote']}” ({st['criterion']})",
                *("yes" if v[st["key"]] else "no" for v in claims["verdicts"].values()),
            )
            for st in claims["statements"]
        ],
    )


def _layout_table(rep: Report, nums: TractionNumbers) -> None:
    """Add the table of the corrected layouts' pitch, heave, load transfer and lift-off."""
    rep.table(
        (
            "layout",
            "θ(10 s) [deg]",
            "θ(20 s) [deg]",
            "peak θ [deg]",
            "y(20 s) [mm]",
            "peak load transfer [N]",
            "first lift-off",
        ),
        [
            (
                name,
                rec["theta_10s_deg"],
                rec["theta_20s_deg"],
                rec["peak_theta_deg"],
                rec["y_20s_mm"],
                rec["peak_load_transfer_N"],
                fmt_t(rec["first_lift_off_s"]),
            )
            for name, rec in nums.layouts.items()
        ],
    )


def _layout_figures(rep: Report, nums: TractionNumbers, runs: dict) -> None:
    """Add the corrected layouts' time histories of each duration and of the first 2 s."""
    from . import figures

    Ft2 = nums.Ft2_N
    for d in DURATIONS:
        path = figures.time_histories(
            [runs[(n, d)] for n in DESIGNS],
            [
                "y",
                ("theta", ("interconnected",)),
                ("theta", ("conventional", "hybrid")),
                "load_transfer",
            ],
            rep.figures / f"traction_{int(d)}s.png",
            title=f"Traction step Ft2 = {Ft2:g} N, {d:g} s (corrected layouts)",
        )
        rep.figure(path, f"Corrected layouts under the thesis's traction step, {d:g} s.")
    path = figures.time_histories(
        nums.figure_data["short"],
        ["y", "theta", "R1", "R2"],
        rep.figures / "traction_2s_conventional_hybrid.png",
        title=f"Traction step Ft2 = {Ft2:g} N, first 2 s: the layouts with pitch stiffness",
    )
    rep.figure(path, "The first 2 s of the step on the conventional and hybrid layouts.")


SECTION = Section("traction", compute, render)
