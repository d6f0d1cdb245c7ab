# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 5. The thesis's steering concept (§6): a linkage that locks, one that moves, and its optimum
#
# The thesis proposes (§6, Fig 5.3) a steering system for its swingarm front end: tie-rod pairs
# from the handlebar push a bracket on the front swingarm, and a second pair turns the hub carrier
# about a kingpin inside the wheel, hub-centre style (Bimota Tesi, Vyrus; Figs 5.1-5.2). It gives a
# sketch and no dimensions. `derivation/steering.py` derives the linkage in stages (geometry,
# loop closure, solution, linearization) for the thesis's four rods and for layouts that can move;
# `generated/steering__*.py` holds the emitted CasADi functions; `icsus.analysis.steering` solves the loop
# by Newton over the travel and the steer range (the wheel's lock each side, 23 deg as on the
# Bimota Tesi 3D). The questions: can the thesis's linkage move at all, what does a mobile one
# with constant rake and trail do, and what does curing its bump steer cost? Every number below
# is computed here and the checks are printed as what this set shows.

# %% tags=["parameters"]
PARAMS = "sport"  # a built-in set or a parameter file (its [steering] table, or sport's on its arm)

# %%
import math
import os
from pathlib import Path

import pandas as pd
from IPython.display import Image, display

from icsus.analysis import steering as st
from icsus.errors import ParameterError
from icsus.plot.steering import plot_linkage, plot_travel_curves

# figures go to out/ next to this notebook (its working directory when Jupyter, jupytext
# --execute or nbclient run it); ICSUS_NOTEBOOK_OUT, when set, is where they go instead
FIGS = Path(os.environ.get("ICSUS_NOTEBOOK_OUT") or Path.cwd() / "out")
FIGS.mkdir(parents=True, exist_ok=True)


def geometry(layout=None):
    """The set's [steering] linkage, or (a set without one) a built-in linkage on its front arm."""
    try:
        return st.load_geometry(PARAMS, layout=layout)
    except ParameterError as exc:
        from icsus.params import builtin_names, load_params
        from icsus.report.steering import linkage_set

        ps = load_params(builtin=PARAMS) if PARAMS in builtin_names() else load_params(PARAMS)
        if layout is None:
            print(f"{exc}: the {linkage_set(ps)} linkage on this set's front swingarm instead")
        return st.load_geometry(linkage_set(ps), layout=layout, suspension=ps)


def check(what, ok):
    print(f"{what}: {'yes' if ok else 'NO'}")


# %% [markdown]
# ## The thesis's four rods lock up
# The set's `[steering]` table (on `sport`: every point an estimate with its reasoning, the
# kingpin at the GSX-R1000's published rake, 23.8°, and trail, 96 mm). Mobility is the number of
# coordinates (handlebar, swingarm, bracket, steer) minus the rank of the Jacobian of every rod's
# constraint; a linkage that steers and rides needs 2.

# %%
geom = geometry()
four = st.analyse(geometry("four-rod"))
rec4 = four.record()
print(
    f"four-rod: mobility {rec4['mobility']} (static {rec4['mobility_static']}, "
    f"Kutzbach-Gruebler {rec4['gruebler']})"
)
lock = rec4["lock_up"]
print(
    f"closed on the first rods, {lock['rod']} would have to change length by "
    f"{lock['rod_length_mismatch_m'] * 1e3:+.1f} mm (handlebar {lock['phi_h_deg']:+.1f} deg, "
    f"travel {lock['travel_mm']:+.0f} mm)"
)
check("the four rods are over-constrained (mobility < 2)", rec4["mobility"] < 2)
check(
    "the mirrored rod must change length by more than 1 mm",
    rec4["rod_length_mismatch_max_m"] > 1e-3,
)

# %% [markdown]
# ## A mobile default with constant caster
# One rod per stage, and the hub carrier on two arms (the swingarm and an upper link forming a
# parallelogram), so the kingpin keeps its caster as the suspension moves. This is the built-in
# sets' own layout (a file may name another in its table).

# %%
res = st.analyse(geom)
rec = res.record()
relay = st.analyse(geometry("relay-rod")).record()
print(f"{rec['layout']}: mobility {rec['mobility']}, mismatch {rec['rod_length_mismatch_max_m']} m")
print(
    f"caster varies by {rec['caster_range_deg']:.2e} deg over the travel "
    f"(kingpin on the swingarm alone: {relay['caster_range_deg']:.1f} deg, "
    f"trail {relay['trail_range_m'] * 1e3:.0f} mm)"
)
peak0 = rec["bump_steer_peak_deg_per_10mm"]
print(
    f"bump steer {rec['bump_steer_deg_per_10mm']:+.3f} deg/10 mm at static, peak {peak0:.3f} "
    f"over travel x steer (+-{rec['steer_lock_deg']:.0f} deg), "
    f"{rec['bump_steer_peak_straight_ahead_deg_per_10mm']:.3f} straight ahead"
)
check(
    "the default moves (mobility 2, every rod closes)",
    rec["mobility"] == 2 and rec["rod_length_mismatch_max_m"] == 0.0,
)
check("its caster stays within 0.5 deg over the travel", rec["caster_range_deg"] < 0.5)
check(
    "a kingpin on the swingarm alone swings its caster more",
    relay["caster_range_deg"] > rec["caster_range_deg"],
)
assert rec["loop_closure_residual"] < 1e-12  # the solver's own contract, on any set
plot_linkage(res, FIGS / "05_linkage.png")
display(Image(filename=str(FIGS / "05_linkage.png")))

# %% [markdown]
# ## The optimum over the whole steer range
# IPOPT moves the two rod ends that set the bump steer of each stage (the handlebar lever's
# joint and the hub carrier arm's) inside a ±80 mm packaging box, minimising the peak bump steer
# over the whole travel × steer grid, with the steering ratio held, the caster and trail
# variation bounded and every transmission angle above its limit.

# %%
opt = st.optimize_bump_steer(geom, box=0.08)
print(opt.summary())
res_opt = opt.result
peak1 = opt.peak
factor = opt.improvement
print(
    f"peak bump steer {peak0:.3f} -> {math.degrees(peak1) * 0.01:.3f} deg/10 mm: a factor {factor:.1f}"
)
check("IPOPT converged", opt.success)
check("the peak is cut by more than 5", factor > 5)
check("as good at full lock as straight ahead (within 5 %)", opt.peak <= 1.05 * opt.peak_straight)
check("steering ratio held", abs(opt.ratio - opt.ratio_target) < 1.01e-4 * opt.ratio_target)
check(
    "still mobile, caster within 0.5 deg",
    opt.mobility == 2 and math.degrees(opt.caster_range) < 0.5,
)

# %% [markdown]
# ## Bump steer, trail and caster against travel, and what each design costs

# %%
designs = {"four-rod (thesis)": four, "parallelogram": res, "parallelogram optimized": res_opt}
plot_travel_curves(designs, FIGS / "05_travel.png")
display(Image(filename=str(FIGS / "05_travel.png")))
display(
    pd.DataFrame(
        [
            {
                "design": key,
                "mobility": r.mobility,
                "rod mismatch [mm]": r.record()["rod_length_mismatch_max_m"] * 1e3,
                "ratio [-]": r.static["steering_ratio"],
                "peak bump steer [deg/10 mm]": r.peak_bump_steer_deg_per_10mm(),
                "caster range [deg]": r.record()["caster_range_deg"],
                "trail range [mm]": r.record()["trail_range_m"] * 1e3,
            }
            for key, r in designs.items()
        ]
    ).set_index("design")
)
moved = {k: (x - opt.start[k]) * 1e3 for k, x in opt.design.items()}
print(f"moved: { {k: round(v) for k, v in moved.items()} } mm; on the box: {opt.on_box or 'none'}")
if opt.larger_box and "error" not in opt.larger_box:
    lb = opt.larger_box
    print(
        f"a box of +-{lb['box_m'] * 1e3:.0f} mm gives {lb['bump_steer_peak_deg_per_10mm']:.3f} "
        f"deg/10 mm ({lb['gain']:+.0%})"
    )
    check(
        "the larger box does no worse",
        lb["bump_steer_peak_deg_per_10mm"] <= math.degrees(opt.peak) * 0.01 + 1e-9,
    )
print(
    f"steering ratio over travel x steer {opt.ratio_range[0]:.3f}-{opt.ratio_range[1]:.3f} "
    f"(start {rec['steering_ratio_range'][0]:.3f}-{rec['steering_ratio_range'][1]:.3f})"
)

# %% [markdown]
# **Conclusions** (each checked above; on `sport` every check says yes): the thesis's four-rod linkage is over-constrained, a
# structure by the Kutzbach-Gruebler count, and with the loop closed on its first rods the
# mirrored rod must change length by centimetres, so rigid rods would lock the suspension; one rod
# per stage restores the two degrees of freedom, and a parallelogram hub carrier keeps caster
# (and, with the handlebar straight, trail) constant, where a kingpin on the swingarm alone
# swings its caster by more than 10 degrees; the thesis's rod points give that mobile linkage
# degrees of bump steer per 10 mm; the optimum over the whole steer range cuts the peak by the
# factor printed at the held steering ratio, is as good at full lock as straight ahead, and pays
# in packaging (the rod ends moved, the box's edge where printed) and in the ratio's spread over
# the steer range.
