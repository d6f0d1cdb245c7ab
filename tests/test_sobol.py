"""Global sensitivity through the SALib wrapper: Ishigami's analytic Sobol indices, model screening."""

from __future__ import annotations

import math

import numpy as np
import pytest

import icsus
from icsus.analysis import gsa
from icsus.errors import ParameterError
from icsus.inputs import maneuvers as MV
from icsus.params import builtin

# Ishigami & Homma (1990), a = 7, b = 0.1 on [-pi, pi]^3: analytic variances
A, B = 7.0, 0.1
V1 = 0.5 * (1 + B * math.pi**4 / 5) ** 2
V2 = A**2 / 8
V13 = B**2 * math.pi**8 * (1 / 18 - 1 / 50)
V = V1 + V2 + V13
S1 = {"x1": V1 / V, "x2": V2 / V, "x3": 0.0}
ST = {"x1": (V1 + V13) / V, "x2": V2 / V, "x3": V13 / V}
BOUNDS = {n: (-math.pi, math.pi) for n in ("x1", "x2", "x3")}


def test_analytic_values_are_the_published_ones():
    assert [round(S1[n], 4) for n in S1] == [0.3139, 0.4424, 0.0]
    assert [round(ST[n], 4) for n in ST] == [0.5576, 0.4424, 0.2437]


def test_ishigami_sobol_indices_reproduced():
    res = gsa.sobol(gsa.ishigami, BOUNDS, 4096, seed=1)
    for n in BOUNDS:
        # Monte-Carlo error ~ 1/sqrt(N); 0.03 is about 2 bootstrap half-widths at N = 4096
        assert res.S1[n] == pytest.approx(S1[n], abs=0.03), n
        assert res.ST[n] == pytest.approx(ST[n], abs=0.03), n


def test_sobol_convergence_shrinks_confidence():
    rs = gsa.sobol_convergence(gsa.ishigami, BOUNDS, (256, 1024, 4096))
    widths = [max(r.ST_conf.values()) for r in rs]
    assert widths[0] > widths[1] > widths[2]
    err = [max(abs(r.ST[n] - ST[n]) for n in BOUNDS) for r in rs]
    assert err[-1] < 0.03
    assert "N" in gsa.convergence_table(rs).splitlines()[0]


def test_morris_screens_out_the_inert_input():
    # every Ishigami input has elementary effects (x3 through its interaction with x1); a dummy none
    f = lambda X: gsa.ishigami(X[:, :3])  # noqa: E731
    res = gsa.morris(f, {**BOUNDS, "dummy": (0.0, 1.0)}, 100, seed=2)
    assert res.mu_star["dummy"] == 0.0
    assert min(res.mu_star[n] for n in BOUNDS) > 0.5
    assert res.sigma["x3"] > 0.5  # x3 acts only through an interaction: large spread of effects


def test_model_function_sobol_sums_and_ranks():
    ps = builtin("sport")
    m = icsus.model("hybrid")
    M = MV.maneuver("braking", duration=2.0, n_samples=201)
    bounds = {"H": (0.6, 0.8), "k1": (150e3, 210e3), "I": (34.0, 36.0)}
    res = gsa.sobol(gsa.model_function(m, ps, list(bounds), M, "peak_abs_theta"), bounds, 256)
    assert max(res.ST, key=res.ST.get) == "H"  # CoM height sets the braking pitch moment
    assert res.ST["I"] < 0.05


def test_rejects_bad_input():
    with pytest.raises(ParameterError, match="power of 2"):
        gsa.sobol(gsa.ishigami, BOUNDS, 1000)
    with pytest.raises(ParameterError, match="LO < HI"):
        gsa.sobol(gsa.ishigami, {"x1": (1.0, 0.0)}, 256)
    with pytest.raises(ParameterError, match="NaN"):
        gsa.sobol(lambda X: np.full(X.shape[0], np.nan), BOUNDS, 256)
