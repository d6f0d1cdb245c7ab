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
# # 6. Explore your bike: live sliders over any parameter set
#
# `icsus.explore.Explorer` puts a slider on every parameter of a layout that the set gives
# (grouped as `icsus params check` reports them, with their units and limits inside each
# parameter's valid range) and recomputes, on every move, what the commands compute: the modes
# (`icsus modes`), the road frequency response (`icsus frf`), seat comfort and dynamic load
# coefficients on an ISO 8608 road (`icsus ride`), the traction, braking and bump responses, and
# a tornado chart of the AD elasticities of a chosen metric: which slider to move, and which way.
# `icsus explore --params FILE` serves the same page in a browser. Needs
# `pip install 'icsus[explore]'` (ipywidgets).

# %% tags=["parameters"]
PARAMS = "sport"  # a built-in set or a parameter file

# %%
import os
from pathlib import Path

import pandas as pd
from IPython.display import display

from icsus.explore import Explorer

OUT = Path(os.environ.get("ICSUS_NOTEBOOK_OUT") or Path.cwd() / "out")

ex = Explorer(params=PARAMS, model="hybrid", wheels="tyred", compare=["conventional"])
display(ex)  # the live page: move a slider and every table and figure follows

# %% [markdown]
# ## The same, driven from Python
# `ex.set(...)` is what a slider does; `ex.state` holds the numbers the page shows.

# %%
before = ex.state
top = sorted(before["sensitivity"]["elasticity"].items(), key=lambda kv: -abs(kv[1]))[:5]
print(
    f"{before['sensitivity']['metric']} = {before['sensitivity']['value']:.4f} Hz is most "
    "sensitive to " + ", ".join(f"{n} ({e:+.3f})" for n, e in top)
)
name, el = top[0]
slider = ex.sliders[name]
new = min(slider.hi, slider.value * 1.2) if el != 0 else slider.value
ex.set(**{name: new})
after = ex.state
display(
    pd.DataFrame(
        {
            f"{name} = {slider.value:.5g} {slider.unit}": [m["wn_hz"] for m in before["modes"]],
            f"{name} = {new:.5g} {slider.unit}": [m["wn_hz"] for m in after["modes"]],
        },
        index=pd.Index(range(1, len(before["modes"]) + 1), name="mode: wn [Hz]"),
    )
)
f0, f1 = before["modes"][0]["wn_hz"], after["modes"][0]["wn_hz"]
predicted = f0 * (1 + el * (new / slider.value - 1))
print(
    f"moving {name} by {100 * (new / slider.value - 1):+.0f} % moved the first mode from "
    f"{f0:.4f} to {f1:.4f} Hz; its elasticity predicted {predicted:.4f} Hz to first order"
)

# %% [markdown]
# ## A set that cannot stand
# Break the interconnected layout's equilibrium condition d1 L1/r1 = d2 L2/r2 and the explorer
# refuses the set in one line, keeping the last good result on the page.

# %%
from icsus.analysis.checkup import solve_balance
from icsus.errors import EquilibriumError

try:
    ic = Explorer(params=PARAMS, model="interconnected")
except EquilibriumError as exc:  # this set cannot stand level: start from the d2 that balances it
    print(f"{PARAMS}: {exc}")
    ic = Explorer(params=solve_balance(ex.params, "d2"), model="interconnected")
d2 = ic.params["d2"]
ic.set(d2=d2 * 1.1)
print("refused:", ic.error)
print("still shown: the results of d2 =", ic.state["result_values"]["d2"], "m")
ic.set(d2=d2)
print("back at the balanced d2, the page is live again:", ic.error is None)

# %% [markdown]
# ## Keep what you found
# "save as parameter file" writes the current set as an annotated TOML file, as
# `icsus params new` does, ready for `icsus params check` and every other command.

# %%
OUT.mkdir(parents=True, exist_ok=True)
path = ex.save(str(OUT / "06_explored.toml"), force=True)
print(f"wrote {path}")
