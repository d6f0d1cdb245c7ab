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
# # 5. The thesis's steering concept (§6): bump steer of a hub-centre linkage
#
# The thesis proposes (§6, Fig 5.3) a steering system for its swingarm front end: tie rods from
# the handlebar push a bracket on the front swingarm, and a second pair turns the hub carrier about
# a kingpin inside the wheel, hub-centre style (Bimota Tesi, Vyrus; Figs 5.1-5.2). It gives a
# sketch and no dimensions. `derivation/steering.py` derives the linkage in stages (geometry,
# loop closure, solution, linearization); `generated/steering__*.py` holds the emitted CasADi
# functions; `icsus.steering` solves the loop by Newton. The questions: does suspension travel
# steer the wheel, what does curing it cost, and how do trail and caster move? Every number
# below is computed here and the checks are printed.

# %% tags=["parameters"]
PARAMS = "sport"  # a built-in set or a parameter file (its [steering] table, or sport's on its arm)

# %%
import math
import os
from pathlib import Path

import numpy as np
import pandas as pd
from IPython.display import Image, display

from icsus import steering as st
from icsus.errors import ParameterError

# figures go to out/ next to this notebook (its working directory when Jupyter, jupytext
# --execute or nbclient run it); ICSUS_NOTEBOOK_OUT, when set, is where they go instead
FIGS = Path(os.environ.get("ICSUS_NOTEBOOK_OUT") or Path.cwd() / "out")
FIGS.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## The thesis-style geometry
# The built-in `sport` set's `[steering]` table: every point an estimate with its reasoning, the
# kingpin at the GSX-R1000's published rake (23.8°) and trail (96 mm).

# %%
try:
    geom = st.load_geometry(PARAMS, layout="four-rod")
except ParameterError as exc:  # no [steering] table: a built-in linkage on this set's arm
    from icsus.params import builtin_names, load_params
    from icsus.report.steering import linkage_set

    ps = load_params(builtin=PARAMS) if PARAMS in builtin_names() else load_params(PARAMS)
    geom = st.load_geometry(linkage_set(ps), layout="four-rod", suspension=ps)
    print(f"{exc}: the {linkage_set(ps)} linkage on this set's front swingarm instead")
res = st.analyse(geom)
rec = res.record()
print(f"loop-closure residual {rec['loop_closure_residual']:.1e} m over the workspace")
print(
    f"static: ratio {rec['steering_ratio']:.4f}, bump steer {rec['bump_steer_deg_per_10mm']:+.3f} "
    f"deg/10 mm, trail {rec['trail_m'] * 1e3:.1f} mm, caster {rec['caster_deg']:.2f} deg"
)
peak0 = rec["peak_bump_steer_deg_per_10mm"]
print(f"peak bump steer over the travel range: {peak0:.3f} deg/10 mm")
assert rec["loop_closure_residual"] < 1e-12
print(f"trail {rec['trail_m'] * 1e3:.1f} mm (the GSX-R1000's published 96 mm on sport)")

st.plot_linkage(res, FIGS / "05_linkage.png")
display(Image(filename=str(FIGS / "05_linkage.png")))

# %% [markdown]
# ## Why it steers, and the closed form that says where the cure lies
# The first rod runs from the chassis (handlebar lever) to the bracket, which moves with the
# swingarm. If its chassis end sat on the swingarm's pivot axis, swingarm rotation would leave the
# rod length unchanged: zero bump steer at all travel. Check it on this geometry.

# %%
v = geom.values
on_axis = geom.with_values(
    b_x=-v["l1"] * math.cos(v["alpha1"]), b_z=v["l1"] * math.sin(v["alpha1"])
)
res_axis = st.analyse(on_axis, n_phi=3, phi_max=math.radians(10))
j0 = int(np.argmin(np.abs(res_axis.phi)))
worst = float(np.max(np.abs(res_axis.grids["delta"][:, j0])))
print(f"rod end on the pivot axis: largest steer over travel {math.degrees(worst):.1e} deg")
assert worst < 1e-12

# %% [markdown]
# That point is 90 mm behind and 120 mm below the lever joint, inside the engine. Within a
# packaging box of ±80 mm, IPOPT chooses the joint that minimizes peak bump steer at the same
# steering ratio.

# %%
opt = st.optimize_bump_steer(geom, box=0.08)
print(opt.summary())
res_opt = st.analyse(geom.with_values(**opt.design))
peak1 = res_opt.peak_bump_steer_deg_per_10mm()
factor = peak0 / peak1
print(f"peak bump steer {peak0:.3f} -> {peak1:.3f} deg/10 mm: a factor {factor:.1f}")
print(
    f"IPOPT {'converged' if opt.success else 'did NOT converge'}; cut by more than 5: {factor > 5}"
)
assert abs(opt.ratio - opt.ratio_target) < 1e-6 * opt.ratio_target
st.plot_curves(res, FIGS / "05_delta_start.png")
st.plot_curves(res_opt, FIGS / "05_delta_optimum.png")
display(Image(filename=str(FIGS / "05_delta_start.png")))
display(Image(filename=str(FIGS / "05_delta_optimum.png")))

# %% [markdown]
# ## The cost, and what no linkage can change

# %%
at_edge = [k for k, x in opt.design.items() if min(x - opt.boxes[k][0], opt.boxes[k][1] - x) < 1e-6]
moved = {k: (x - opt.start[k]) * 1e3 for k, x in opt.design.items()}
mism = {
    key: max(abs(g).max() for k, g in r.grids.items() if k.startswith("mismatch[")) * 1e3
    for key, r in (("start", res), ("optimum", res_opt))
}
caster = [math.degrees(c) for c in res.grids["caster"][:, int(np.argmin(np.abs(res.phi)))]]
display(
    pd.DataFrame(
        [
            {
                "geometry": key,
                "ratio [-]": r.static["steering_ratio"],
                "peak bump steer [deg/10 mm]": r.peak_bump_steer_deg_per_10mm(),
                "mirrored-rod mismatch [mm]": mism[key],
                "b_x [m]": r.geometry.values["b_x"],
                "b_z [m]": r.geometry.values["b_z"],
            }
            for key, r in (("start", res), ("optimum", res_opt))
        ]
    ).set_index("geometry")
)
print(f"moved: {moved} mm; at the box edge: {at_edge or 'none'}")
print(f"mirrored-rod length mismatch: {mism['start']:.1f} mm -> {mism['optimum']:.1f} mm")
print(f"caster over travel {min(caster):.1f}-{max(caster):.1f} deg, at start and optimum alike")
if at_edge:
    print("the packaging box, not the ratio, limits the cure")
print(f"the optimum cuts the rods' mismatch: {mism['optimum'] < mism['start']}")
print(f"caster moves by more than 10 deg over travel: {max(caster) - min(caster) > 10}")

# %% [markdown]
# **Conclusions** (each checked above, on sport): the thesis-style linkage has a bump steer of several
# degrees per 10 mm; the closed form locates the cure (the rod's chassis end on the swingarm pivot
# axis); within a realistic packaging box the optimizer reduces the peak by the factor printed,
# at unchanged steering ratio, and is stopped by the box; the thesis's paired rods fight each other
# over the workspace unless the geometry is mirror-compatible; and caster and trail follow the
# swingarm angle whatever the linkage, a property of hub-centre steering with the kingpin in the
# swingarm.
