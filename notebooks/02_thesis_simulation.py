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
# # 2. The thesis's simulation, reproduced
#
# §5 of the thesis runs its equations in Simulink under "a constant traction force applied suddenly"
# and shows the displacement and the pitch over 10 s (Figs 4.2, 4.4) and 20 s (Figs 4.3, 4.5),
# concluding that "the displacement does not come back" and "the pitch proportionally increases".
# The thesis gives no parameter values, so this notebook runs on the set named by `PARAMS`
# (the parameters cell below; by default the built-in `sport` set, a GSX-R1000-class machine with
# the thesis's interconnected suspension, every value sourced in `src/icsus/data/sport.toml`; a
# set whose levers break d1 L1/r1 = d2 L2/r2 gets the d2 that balances it for the corrected
# model, and says so). Two models are run:
#
# * `thesis-as-printed`: equations (36)-(37) exactly as printed, from x0 = 0 (they have no static
#   equilibrium, as the Simulink run had none);
# * `interconnected`: the same concept derived again (signs, preload, lever ratios, I θ̈), from
#   its static equilibrium.
#
# Every statement in the conclusions is printed from numbers computed below, and each check is
# printed as what this run shows (yes or NO), for whatever set it runs on.

# %% tags=["parameters"]
PARAMS = "sport"  # a built-in set or a parameter file

# %%
import math
import os
from pathlib import Path

import numpy as np
import pandas as pd
from IPython.display import Image, display

from icsus.analysis import linear, thesis_figures
from icsus.analysis.checkup import solve_balance
from icsus.engine.model import model
from icsus.engine.simulate import simulate
from icsus.engine.statics import equilibrium
from icsus.errors import EquilibriumError
from icsus.inputs.maneuvers import maneuver
from icsus.params import builtin_names, load_params
from icsus.plot import plotting

# figures go to out/ next to this notebook: Jupyter, jupytext --execute and nbclient run it with
# its own folder as the working directory (never the filesystem root). ICSUS_NOTEBOOK_OUT, when
# set, is where they go instead (the test suite points it at a temporary folder)
FIGS = Path(os.environ.get("ICSUS_NOTEBOOK_OUT") or Path.cwd() / "out")


def show(fig, name: str) -> None:
    """Save ``fig`` as ``out/<name>.png`` next to the notebook and display it."""
    display(Image(filename=str(plotting.save_figure(fig, FIGS / f"{name}.png"))))


def shows(statement: str, holds: bool) -> None:
    """Print a check as what this run shows (on another set the answer may differ)."""
    print(f"  {'yes' if holds else 'NO '}  {statement}")


ps = load_params(builtin=PARAMS) if PARAMS in builtin_names() else load_params(PARAMS)
ps_ic = ps  # the corrected interconnected layout stands level only if d1 L1/r1 = d2 L2/r2
try:
    equilibrium(model("interconnected"), ps)
except EquilibriumError as exc:
    ps_ic = solve_balance(ps, "d2")
    print(f"{PARAMS}: {exc}; the corrected runs use d2 = {ps_ic['d2']:.6g} m, which balances it")
step = maneuver("traction-step")
Ft2 = step.force(ps)
print(f"traction force Ft2 = {Ft2:g} N (from {PARAMS}), switched on at t = 0")

# %% [markdown]
# ## The runs: 10 s and 20 s of each model
# The as-printed equations diverge; `on_divergence="stop"` ends the run where a state passes
# 10⁶ SI units instead of failing.

# %%
runs = {}
for duration in (10.0, 20.0):
    for name in ("thesis-as-printed", "interconnected"):
        runs[name, duration] = simulate(
            name, ps if name == "thesis-as-printed" else ps_ic, step, duration=duration, dt=1e-3,
            on_divergence="stop",
        )  # fmt: skip
display(
    pd.DataFrame(
        [
            {
                "model": name,
                "duration [s]": duration,
                "ran to t [s]": r.t[-1],
                "y end [m]": r.y[-1],
                "θ end [rad]": r.theta[-1],
                "diverged at [s]": r.diverged_at,
            }
            for (name, duration), r in runs.items()
        ]
    ).set_index(["model", "duration [s]"])
)

# %% [markdown]
# ## Figs 4.2-4.5 counterparts
# Top row: heave y of the centre of mass; bottom row: pitch θ (front down positive). Left: the
# equations as printed, drawn as |value| on a log scale because they leave any linear scale at
# once (the 10 s and 20 s runs are the same until they stop). Middle and right: the corrected
# interconnected model over 10 s and 20 s.

# %%
with plotting.style():
    fig, axes = plotting.figure(2, 3, figsize=(13, 6.5))
    tp = runs["thesis-as-printed", 20.0]
    grey, blue = plotting.COLORS["other"], plotting.COLORS["front"]
    axes[0, 0].semilogy(tp.t, 1e3 * np.abs(tp.y), color=grey)
    axes[0, 0].set_ylabel(plotting.axis_label("|heave y|", "mm"))
    axes[0, 0].set_title("as printed: displacement (Figs 4.2-4.3)", fontsize=10)
    axes[1, 0].semilogy(tp.t, np.degrees(np.abs(tp.theta)), color=grey)
    axes[1, 0].set_ylabel(plotting.axis_label("|pitch θ|", "deg"))
    axes[1, 0].set_title("as printed: pitch (Figs 4.4-4.5)", fontsize=10)
    for j, duration in enumerate((10.0, 20.0), 1):
        ic = runs["interconnected", duration]
        axes[0, j].plot(ic.t, 1e3 * ic.y, color=blue)
        axes[0, j].set_ylabel(plotting.axis_label("heave y", "mm"))
        axes[0, j].set_title(
            f"corrected: displacement, {duration:g} s (Fig 4.{1 + j})", fontsize=10
        )
        axes[1, j].plot(ic.t, np.degrees(ic.theta), color=blue)
        axes[1, j].set_ylabel(plotting.axis_label("pitch θ", "deg"))
        axes[1, j].set_title(f"corrected: pitch, {duration:g} s (Fig 4.{3 + j})", fontsize=10)
    for ax in axes[1]:
        ax.set_xlabel(plotting.axis_label("time t", "s"))
    show(fig, "02_figs_4_2_to_4_5")

# %% [markdown]
# ## What the as-printed equations do
# They are linear with constant coefficients, so from x0 = 0 the solution is a sum of exponentials
# e^{st} over the eigenvalues s of the state matrix A. A positive real eigenvalue means
# exponential divergence; the growth rate of the run must match it.

# %%
A = linear.linearize("thesis-as-printed", ps, x0=np.zeros(4)).A
eig = np.linalg.eigvals(A)
s_max = float(eig.real.max())
tp = runs["thesis-as-printed", 20.0]
late = tp.t > tp.t[-1] - 0.05  # the last 50 ms before the stop: the dominant exponential alone
rate = float(np.polyfit(tp.t[late], np.log(np.abs(tp.theta[late])), 1)[0])
print("eigenvalues of the as-printed A [1/s]:", np.round(eig, 3))
print(f"growth rate of |theta| in the run: {rate:.3f} 1/s; largest eigenvalue: {s_max:.3f} 1/s")
print(f"the run passes 1e6 SI units at t = {tp.diverged_at:.3f} s of the requested 20 s")
print(
    f"wheel loads at t = 0: R1 = {tp.R1[0]:.1f} N, R2 = {tp.R2[0]:.1f} N; weight m g = "
    f"{ps['m'] * ps['g']:.1f} N"
)
print("what this run shows:")
shows("as printed, the equations have an unstable (positive real) eigenvalue", s_max > 0)
shows("the run grows at that eigenvalue's rate (within 2 %)", abs(rate - s_max) < 0.02 * abs(s_max))
shows("the run leaves 1e6 SI units within 1 s", tp.diverged_at is not None and tp.diverged_at < 1.0)
shows("no preload: the front wheel load is 0 at rest", abs(tp.R1[0]) < 1e-6)

# %% [markdown]
# ## What the corrected interconnected model does
# The static equilibrium holds the weight; the single spring gives no pitch stiffness (and the
# single damper no pitch damping), so a constant pitching moment M accelerates the pitch at
# M/I for ever: θ(t) = ½ θ̈(0) t². The ratio θ(20 s)/θ(10 s) must be 4, and the heave must settle.

# %%
ic10, ic20 = runs["interconnected", 10.0], runs["interconnected", 20.0]
thdd0 = float(ic20["thetaddot"][1])
ratio = float(ic20.theta[-1] / ic10.theta[-1])
predicted = 0.5 * thdd0 * 20.0**2
dy = float(ic20.y[-1] - ic10.y[-1])
t_10deg = math.sqrt(2 * math.radians(10) / abs(thdd0))
print(
    f"pitch acceleration at t = 0+: {thdd0:.4f} rad/s^2 ({'front up' if thdd0 < 0 else 'front down'})"
)
print(
    f"theta(10 s) = {math.degrees(ic10.theta[-1]):.5g} deg, theta(20 s) = "
    f"{math.degrees(ic20.theta[-1]):.5g} deg, ratio {ratio:.5f}"
)
print(f"1/2 thetaddot(0) t^2 at 20 s = {math.degrees(predicted):.5g} deg")
print(f"heave: y(10 s) = {1e3 * ic10.y[-1]:.3f} mm, y(20 s) = {1e3 * ic20.y[-1]:.3f} mm")
print(f"the pitch reaches 10 deg after {t_10deg:.3f} s")
print("what this run shows:")
shows("theta(20 s)/theta(10 s) = 4 (pitch grows as t^2), within 1e-3", abs(ratio - 4.0) < 1e-3)
shows(
    "theta(20 s) = 1/2 thetaddot(0) t^2 within 0.1 %",
    abs(ic20.theta[-1] - predicted) < 1e-3 * abs(predicted),
)
shows("the heave has settled by 10 s (moves < 1e-6 m to 20 s)", abs(dy) < 1e-6)

# %% [markdown]
# ## What §5 says about Figs 4.2-4.5, against every reading of the equations
#
# The thesis describes its figures in words. `icsus.analysis.thesis_figures` tests each sentence against
# the equations as printed, two sign readings, both together, and the corrected derivation.

# %%
claims = thesis_figures.figure_claims(ps_ic)
print(claims.table())
print("what this run shows:")
shows(
    "no reading reproduces Fig 4.3's heave getting back",
    claims.reproducing("heave_tends_back_20s") == [],
)
shows(
    "the as-printed reading cannot be drawn in mm",
    "as-printed" not in claims.reproducing("plotted_in_mm"),
)

# %% [markdown]
# ## Conclusions (printed from the numbers above)

# %%
print(
    f"1. As printed, the equations diverge exponentially at {rate:.1f} 1/s (largest eigenvalue of "
    f"their state matrix {s_max:.1f} 1/s) and leave any physical range in {tp.diverged_at:.2f} s; "
    "with no preload they describe a motorcycle falling under its weight. Such a run cannot be "
    "drawn in millimetres over 10 s or 20 s, so Figs 4.2-4.5 were not made by these equations: "
    "of §5's sentences the as-printed reading reproduces "
    f"{sum(claims.verdicts['as-printed'].values())} of {len(claims.statements)}, and no reading "
    "reproduces 'tends to get back from negative displacement' (Fig 4.3)."
)
print(
    f"2. Derived correctly, the heave settles at {1e3 * ic20.y[-1]:.1f} mm while the pitch grows "
    f"as t^2: theta(20 s)/theta(10 s) = {ratio:.3f}, matching 1/2*thetaddot(0)*t^2 with "
    f"thetaddot(0) = {thdd0:.3f} rad/s^2. 'The pitch proportionally increases' (Figs 4.4-4.5) is "
    "real, but quadratic, and it is a property of the concept (zero pitch stiffness), not of the "
    "printed errors."
)
print(
    f"3. Under the {Ft2:g} N traction force the corrected model passes 10 deg of pitch after "
    f"{t_10deg:.2f} s: the interconnected suspension alone cannot hold the chassis level under "
    "traction."
)
