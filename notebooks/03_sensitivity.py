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
# # 3. Which parameters matter: elasticities, sweeps and Sobol indices
#
# Three views of the same question on the set `PARAMS` names (the parameters cell; default the
# built-in `sport` set):
#
# 1. **local** — elasticities ∂ln f/∂ln p of the modal frequencies (exact eigenvalue derivatives
#    with CasADi AD, `icsus.analysis.modes.mode_sensitivities`) and of a braking response metric (AD through
#    CVODES, `icsus.analysis.sensitivity`);
# 2. **sweeps** — a full-factorial grid evaluated in batch (`icsus.analysis.sweep`, exact discretization of
#    the linear models), as an xarray Dataset;
# 3. **global** — Sobol indices over parameter ranges (`icsus.analysis.gsa`, SALib).
#
# The conclusions are printed from the numbers; each check is printed as what this run shows.
# The interconnected layout stands level only if d1 L1/r1 = d2 L2/r2: on a set that breaks it the
# notebook uses the d2 that balances it (`icsus params check --solve-balance d2`) and says so.

# %% tags=["parameters"]
PARAMS = "sport"  # a built-in set or a parameter file

# %%
import os
from pathlib import Path

import numpy as np
import pandas as pd
from IPython.display import Image, display

import icsus
from icsus.analysis import gsa, modes, sensitivity, sweep
from icsus.analysis.checkup import solve_balance
from icsus.errors import EquilibriumError
from icsus.params import builtin_names, load_params
from icsus.plot import plotting
from icsus.report import figures

# figures go to out/ next to this notebook: Jupyter, jupytext --execute and nbclient run it with
# its own folder as the working directory (never the filesystem root). ICSUS_NOTEBOOK_OUT, when
# set, is where they go instead (the test suite points it at a temporary folder)
FIGS = Path(os.environ.get("ICSUS_NOTEBOOK_OUT") or Path.cwd() / "out")


def show(path) -> None:
    """Display a PNG written by icsus.report.figures."""
    display(Image(filename=str(path)))


def shows(statement: str, holds: bool) -> None:
    """Print a check as what this run shows (on another set the answer may differ)."""
    print(f"  {'yes' if holds else 'NO '}  {statement}")


ps = load_params(builtin=PARAMS) if PARAMS in builtin_names() else load_params(PARAMS)
ic, cv = icsus.model("interconnected"), icsus.model("conventional")
ps_ic = ps
try:
    icsus.equilibrium(ic, ps)
except EquilibriumError as exc:
    ps_ic = solve_balance(ps, "d2")
    print(f"{PARAMS}: {exc}; the interconnected layout uses d2 = {ps_ic['d2']:.6g} m")

# %% [markdown]
# ## 1. Local: elasticities of the modal frequencies
# For the interconnected heave mode the closed form f = √(k_heave/m)/2π with
# k_heave = k (β1 + β2)(d1/r1 + d2/r2) predicts elasticities of exactly +½ for k and −½ for m.


# %%
def elasticities(model, k_mode, ps):
    s = modes.mode_sensitivities(model, ps)
    p = ps.vector(model.parameter_names)
    f0 = s.modes.modes[k_mode].undamped_frequency_hz
    el = dict(zip(model.parameter_names, s.undamped_frequency_hz[k_mode] * p / f0, strict=True))
    el.pop("g")
    return f0, el


f_heave, el_ic = elasticities(ic, -1, ps_ic)
f_low, el_cv = elasticities(cv, 0, ps)
for label, f0, el in (
    ("interconnected heave", f_heave, el_ic),
    ("conventional lowest", f_low, el_cv),
):
    top = sorted(el, key=lambda n: -abs(el[n]))[:5]
    print(f"{label} mode, {f0:.4f} Hz:", ", ".join(f"{n} {el[n]:+.3f}" for n in top))
print("what this run shows:")
shows(
    "interconnected heave: elasticity +1/2 in k and -1/2 in m (the closed form)",
    abs(el_ic["k"] - 0.5) < 1e-9 and abs(el_ic["m"] + 0.5) < 1e-9,
)
shows("the undamped frequency does not depend on the damper c", abs(el_ic["c"]) < 1e-9)
shows("nor on the pitch inertia I: heave and pitch are uncoupled", abs(el_ic["I"]) < 1e-9)

# %%
names = sorted(el_cv, key=lambda n: -abs(el_cv[n]))[:10]
path = figures.tornado(
    names,
    [f_low * (1 - 0.1 * el_cv[n]) for n in names],
    [f_low * (1 + 0.1 * el_cv[n]) for n in names],
    f_low,
    FIGS / "03_tornado_conventional.png",
    xlabel="lowest undamped natural frequency [Hz] (first order in each parameter)",
    title="conventional: lowest undamped natural frequency, each parameter ±10 %",
)
show(path)

# %% [markdown]
# ## 1b. Local: a response metric under braking (AD through the integrator)
# The peak |pitch| of the conventional layout over 3 s of hard braking, differentiated with
# respect to its spring and damper rates and the brake force.

# %%
brake = sweep.maneuver("braking", duration=3.0, n_samples=601)
s_brake = sensitivity.sensitivity(cv, ps, brake, "peak_abs_theta", ["k1", "k2", "c1", "c2"])
print(f"peak |theta| under braking: {np.degrees(s_brake.value):.3f} deg at sample {s_brake.sample}")
display(
    pd.DataFrame(
        {"elasticity": [s_brake.elasticity[n] for n in s_brake.ranked()]},
        index=pd.Index(s_brake.ranked(), name="parameter"),
    )
)
stiffest = s_brake.ranked()[0]

# %% [markdown]
# ## 2. A sweep: front spring and damper of the conventional layout
# 21 × 15 variants (the set's k1 from half to 1.5 times, c1 from 0.4 to 1.6 times) evaluated at
# once by the batched evaluator.

# %%
k1, c1 = ps["k1"], ps["c1"]
varies = [
    sweep.parse_vary(f"k1={0.5 * k1!r}:{1.5 * k1!r}:21"),
    sweep.parse_vary(f"c1={0.4 * c1!r}:{1.6 * c1!r}:15"),
]
ds = sweep.sweep(cv, ps, varies, brake, ["peak_abs_theta", "min_R2"])
print(ds)
Z = np.degrees(ds["peak_abs_theta"].transpose("c1", "k1").values)
path = figures.heatmap(
    ds["k1"].values / 1e3,
    ds["c1"].values / 1e3,
    Z,
    FIGS / "03_sweep_k1_c1.png",
    xlabel="front spring k1 [N/mm]",
    ylabel="front damper c1 [kN·s/m]",
    zlabel="peak |θ| under braking [deg]",
    title="conventional, hard braking: peak pitch",
    contours=list(np.linspace(Z.min(), Z.max(), 6)[1:-1]),
)
show(path)
i, j = np.unravel_index(np.argmin(Z), Z.shape)
best_k1, best_c1 = float(ds["k1"][j]), float(ds["c1"][i])
print(
    f"smallest peak pitch on the grid: {Z[i, j]:.3f} deg at k1 = {best_k1 / 1e3:.0f} N/mm, "
    f"c1 = {best_c1 / 1e3:.1f} kN s/m; largest {Z.max():.3f} deg"
)
mono = (
    "lowers"
    if (np.diff(Z, axis=1) < 0).all()
    else "raises"
    if (np.diff(Z, axis=1) > 0).all()
    else "moves"
)
print("what this run shows:")
shows(
    f"stiffer k1 {mono} the peak pitch everywhere on the grid, as the sign of the local "
    f"elasticity ({s_brake.elasticity['k1']:+.3f}) says",
    (mono == "lowers") == (s_brake.elasticity["k1"] < 0) and mono != "moves",
)

# %% [markdown]
# ## 3. Global: Sobol indices of the braking peak pitch
# k1, k2, c1, c2 each uniform over ±30 % of the nominal value; SALib's Saltelli sampling with the
# batched evaluator.

# %%
bounds = {n: (0.7 * ps[n], 1.3 * ps[n]) for n in ("k1", "k2", "c1", "c2")}
f = gsa.model_function(cv, ps, list(bounds), brake, "peak_abs_theta")
res = gsa.sobol(f, bounds, n=256, seed=1)
print(f"{res.n_evaluations} model runs")
display(
    pd.DataFrame(
        {
            "S1": [res.S1[n] for n in res.names],
            "S1 ±95%": [res.S1_conf[n] for n in res.names],
            "ST": [res.ST[n] for n in res.names],
            "ST ±95%": [res.ST_conf[n] for n in res.names],
        },
        index=pd.Index(res.names, name="parameter"),
    ).round(3)
)
ranked = sorted(res.names, key=lambda n: -res.ST[n])
interaction = 1.0 - sum(res.S1.values())

with plotting.style():
    fig, ax = plotting.figure(figsize=(6, 3.4))
    x = np.arange(len(res.names))
    ax.bar(
        x - 0.2,
        [res.S1[n] for n in res.names],
        0.4,
        yerr=[res.S1_conf[n] for n in res.names],
        label="first order S1",
        color=plotting.COLORS["front"],
    )
    ax.bar(
        x + 0.2,
        [res.ST[n] for n in res.names],
        0.4,
        yerr=[res.ST_conf[n] for n in res.names],
        label="total ST",
        color=plotting.COLORS["rear"],
    )
    ax.set_xticks(x, res.names)
    ax.set_xlabel("parameter (uniform over ±30 %)")
    ax.set_ylabel(plotting.axis_label("Sobol index", "-"))
    ax.set_title("conventional, braking: variance of the peak pitch", fontsize=10)
    ax.legend(fontsize=8)
    show(plotting.save_figure(fig, FIGS / "03_sobol.png"))

# %% [markdown]
# ## Conclusions (printed from the numbers above)

# %%
print(
    f"1. The interconnected heave frequency ({f_heave:.3f} Hz) has elasticity "
    f"{el_ic['k']:+.2f} in k and {el_ic['m']:+.2f} in m (the closed form gives ±1/2) and none in "
    f"c or I; its largest lever is {max(el_ic, key=lambda n: abs(el_ic[n]))} "
    f"({el_ic[max(el_ic, key=lambda n: abs(el_ic[n]))]:+.2f})."
)
print(
    f"2. The conventional lowest mode ({f_low:.3f} Hz) is set mostly by "
    + ", ".join(f"{n} ({el_cv[n]:+.2f})" for n in names[:3])
    + "."
)
print(
    f"3. Under hard braking the conventional peak pitch ({np.degrees(s_brake.value):.2f} deg) is "
    f"most sensitive locally to {stiffest} (elasticity {s_brake.elasticity[stiffest]:+.3f}); "
    f"over ±30 % ranges {ranked[0]} carries the most variance (ST = {res.ST[ranked[0]]:.2f}), "
    f"and 1 - sum(S1) = {interaction:+.2f}: "
    + ("the effects are close to additive." if abs(interaction) < 0.1 else "they interact.")
)
print(
    f"4. On the k1-c1 grid the peak pitch ranges from {Z.min():.2f} to {Z.max():.2f} deg; the "
    f"smallest is at k1 = {best_k1 / 1e3:.0f} N/mm, c1 = {best_c1 / 1e3:.1f} kN s/m."
)
print("what this run shows:")
shows(
    f"the locally most sensitive parameter ({stiffest}) also carries variance globally "
    f"(ranked first, or ST > 0.1: ST = {res.ST[stiffest]:.2f})",
    ranked[0] == stiffest or res.ST[stiffest] > 0.1,
)
