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
# # 4. Design study: interconnected vs conventional vs hybrid
#
# The three layouts on the same motorcycle (the set `PARAMS` names; default the built-in `sport`
# set) under the three things a suspension has to
# handle: traction (the thesis's step), hard braking, and the road (a bump and an ISO 8608
# class C random road, with ISO 2631-1 Wk-weighted comfort from `icsus.inputs.comfort`). Measured:
# pitch, load transfer, wheel lift (a wheel load reaching zero) and comfort. The conclusions are
# printed from the numbers; each check is printed as what this run shows. The interconnected
# layout stands level only if d1 L1/r1 = d2 L2/r2: on a set that breaks it, it gets the d2 that
# balances it (`icsus params check --solve-balance d2`), and the notebook says so.

# %% tags=["parameters"]
PARAMS = "sport"  # a built-in set or a parameter file

# %%
import math
import os
from pathlib import Path

import numpy as np
import pandas as pd
from IPython.display import Image, display

from icsus.analysis import modes
from icsus.analysis.checkup import solve_balance
from icsus.engine.model import model
from icsus.engine.simulate import simulate
from icsus.engine.statics import equilibrium
from icsus.errors import EquilibriumError
from icsus.inputs import comfort
from icsus.inputs.maneuvers import maneuver
from icsus.params import builtin_names, load_params
from icsus.report import figures

# figures go to out/ next to this notebook: Jupyter, jupytext --execute and nbclient run it with
# its own folder as the working directory (never the filesystem root). ICSUS_NOTEBOOK_OUT, when
# set, is where they go instead (the test suite points it at a temporary folder)
FIGS = Path(os.environ.get("ICSUS_NOTEBOOK_OUT") or Path.cwd() / "out")
LAYOUTS = ("interconnected", "conventional", "hybrid")
ps = load_params(builtin=PARAMS) if PARAMS in builtin_names() else load_params(PARAMS)
sets = dict.fromkeys(LAYOUTS, ps)  # the set each layout runs on
try:
    equilibrium(model("interconnected"), ps)
except EquilibriumError as exc:
    sets["interconnected"] = solve_balance(ps, "d2")
    print(f"{PARAMS}: {exc}; interconnected runs with d2 = {sets['interconnected']['d2']:.6g} m")


def shows(statement: str, holds: bool) -> None:
    """Print a check as what this run shows (on another set the answer may differ)."""
    print(f"  {'yes' if holds else 'NO '}  {statement}")


# %% [markdown]
# ## The runs

# %%
cases = {
    "traction": (maneuver("traction-step"), 3.0),
    "braking": (maneuver("braking"), 3.0),
    "bump": (maneuver("bump", height=0.05, length=0.5, v=10.0), 3.0),
    "road": (maneuver("road", cls="C", v=20.0, seed=1), 10.0),
}
runs = {
    (case, name): simulate(name, sets[name], man, duration=T, dt=2e-3)
    for case, (man, T) in cases.items()
    for name in LAYOUTS
}
for case, (_, T) in cases.items():
    print(f"{case:>8}: {runs[case, 'conventional'].description}, {T:g} s")

# %% [markdown]
# ## Figures of merit


# %%
def merit(r):
    th = np.degrees(r.theta)
    lift = r.lift_off
    fs = 1.0 / float(r.t[1] - r.t[0])
    return {
        "peak |θ| [deg]": float(np.abs(th).max()),
        "θ end [deg]": float(th[-1]),
        "peak |ΔR2| [N]": float(np.abs(r.load_transfer).max()),
        "min R1 [N]": float(r.R1.min()),
        "min R2 [N]": float(r.R2.min()),
        "lift-off [s]": min((v for v in lift.values() if v is not None), default=None),
        "a_w Wk [m/s²]": float(comfort.weighted_rms(r.yddot, fs, "Wk", discard_s=1.0)),
    }


table = {key: merit(r) for key, r in runs.items()}
display(
    pd.DataFrame(
        [{"case": case, "layout": name, **row} for (case, name), row in table.items()]
    ).set_index(["case", "layout"])
)

# %%
for case in ("braking", "road"):
    path = figures.time_histories(
        [runs[case, n] for n in LAYOUTS],
        ["theta", "R2"] if case == "braking" else ["zr1", "yddot", "theta"],
        FIGS / f"04_{case}.png",
        title=runs[case, "conventional"].description,
    )
    display(Image(filename=str(path)))

# %% [markdown]
# ## Modes, for reference

# %%
freqs = {}
for name in LAYOUTS:
    res = modes.modes(name, sets[name])
    freqs[name] = [(m.kind, m.wn_hz, m.damping_ratio) for m in res.modes]
    print(name, ", ".join(f"{k} wn {f:.3f} Hz (ζ {z:.2f})" for k, f, z in freqs[name]))

# %% [markdown]
# ## Conclusions (printed from the numbers above)


# %%
def get(case, name, col):
    return table[case, name][col]


ride = {n: get("road", n, "a_w Wk [m/s²]") for n in LAYOUTS}
best_ride = min(ride, key=ride.get)
pitch_tr = {n: get("traction", n, "peak |θ| [deg]") for n in LAYOUTS}
pitch_br = {n: get("braking", n, "peak |θ| [deg]") for n in LAYOUTS}
bump_pitch = {n: get("bump", n, "peak |θ| [deg]") for n in LAYOUTS}
lift_br = {n: get("braking", n, "lift-off [s]") for n in LAYOUTS}
print(
    "1. Comfort on a class C road at 20 m/s: a_w = "
    + ", ".join(f"{n} {ride[n]:.3f} m/s² ({comfort.comfort_label(ride[n])})" for n in LAYOUTS)
    + f"; the {best_ride} layout rides best."
)
print(
    "2. Pitch under traction over 3 s: "
    + ", ".join(f"{n} {pitch_tr[n]:.3g}°" for n in LAYOUTS)
    + "; under braking: "
    + ", ".join(f"{n} {pitch_br[n]:.3g}°" for n in LAYOUTS)
    + ". Without pitch stiffness the interconnected layout's pitch is not bounded at all."
)
print(
    f"3. A bump pitches the conventional chassis by {bump_pitch['conventional']:.2f}° and the "
    f"hybrid by {bump_pitch['hybrid']:.2f}°, the interconnected by {bump_pitch['interconnected']:.1e}°: "
    "the single spring's force has no pitching moment when d1 L1/r1 = d2 L2/r2."
)
print(
    "4. Under the braking plateau a wheel load reaches zero in "
    + ("every layout" if all(lift_br.values()) else "some layouts")
    + ": "
    + ", ".join(f"{n} at {lift_br[n]:.3f} s" if lift_br[n] else f"{n} never" for n in LAYOUTS)
    + " (the linear model keeps the wheel on the road; the real wheel would lift)."
)
hyb_gain = ride["hybrid"] / ride["interconnected"]
print(
    f"5. The hybrid layout buys pitch stiffness (peak traction pitch {pitch_tr['hybrid']:.2f}° vs "
    f"{pitch_tr['conventional']:.2f}° conventional) at a ride cost: its a_w is {hyb_gain:.2f} times "
    "the interconnected layout's with these spring rates."
)
print("what this run shows:")
shows("the interconnected layout rides best", best_ride == "interconnected")
shows(
    "the interconnected layout pitches over ten times more under traction",
    pitch_tr["interconnected"] > 10 * max(pitch_tr["conventional"], pitch_tr["hybrid"]),
)
shows(
    "a bump does not pitch the interconnected chassis, and does pitch the conventional one",
    bump_pitch["interconnected"] < 1e-6 < bump_pitch["conventional"],
)
shows(
    "the hybrid pitches less than the conventional under traction",
    pitch_tr["hybrid"] < pitch_tr["conventional"],
)
shows("the interconnected layout has a rigid pitch mode", freqs["interconnected"][0][0] == "rigid")
shows(
    "the conventional and hybrid modes are all oscillatory",
    all(k == "oscillatory" for k, _, _ in freqs["conventional"] + freqs["hybrid"]),
)
shows("every layout's comfort figure is finite", all(math.isfinite(v) for v in ride.values()))
