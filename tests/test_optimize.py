"""Design optimization with IPOPT: a closed-form optimum reproduced, KKT checks, perturbations worse."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import icsus
from icsus.analysis.optimize import (
    DesignVariable,
    Problem,
    heave_frequency,
    load_problem,
    objective_and_feasibility,
    optimize,
)
from icsus.cli import main
from icsus.engine import trajectory as TR
from icsus.errors import ParameterError
from icsus.inputs import maneuvers as MV
from icsus.params import builtin, linear_idealization

ROOT = Path(__file__).resolve().parent.parent
FMAX = 1.3  # Hz


def _conventional_problem():
    # No anti-squat (h1 = h2 = 0): under traction the station loads change by -+Ft2*H/L, so the
    # static pitch is theta = Ft2*H/L**2 * (1/K1 + 1/K2) with wheel rates K_i = k_i*b_i,
    # b_i = d_i**2/(l_i*cos(alpha_i)*r_i). With the heave frequency capped, K1 + K2 <= m*(2 pi f)**2
    # and the minimum is K1 = K2 = m*(2 pi f)**2 / 2, theta* = 4*Ft2*H/(L**2 * m*(2 pi f)**2).
    # the linear idealization: the closed form is of the thesis's linear model (sport's end stops
    # would hold the soft corners of the design box)
    ps = linear_idealization(builtin("sport")).with_values(h1=0.0, h2=0.0, c1=3000.0, c2=3000.0)
    pb = Problem(
        model=icsus.model("conventional"),
        params=ps,
        design=[DesignVariable("k1", 2e4, 4e5, 1.5e5), DesignVariable("k2", 2e4, 6e5, 1e5)],
        maneuvers=[MV.maneuver("traction-step", duration=20.0, n_samples=21)],
        objective="abs_final_theta",
        heave_band_hz=(0.5, FMAX),
    )
    b1 = ps["d1"] ** 2 / (ps["l1"] * math.cos(ps["alpha1"]) * ps["r1"])
    b2 = ps["d2"] ** 2 / (ps["l2"] * math.cos(ps["alpha2"]) * ps["r2"])
    Kh = ps["m"] * (2 * math.pi * FMAX) ** 2
    L = ps["L1"] + ps["L2"]
    return pb, {"k1": Kh / 2 / b1, "k2": Kh / 2 / b2}, 4 * ps["Ft2"] * ps["H"] / (L**2 * Kh)


def test_closed_form_optimum_reproduced():
    pb, want, theta = _conventional_problem()
    res = optimize(pb, tol=1e-10)
    assert res.success
    for n in want:
        assert res.design[n] == pytest.approx(want[n], rel=1e-5), n
    assert res.objective == pytest.approx(theta, rel=1e-6)
    assert res.heave_frequency_hz == pytest.approx(FMAX, rel=1e-8)
    # KKT: stationarity and complementarity at IPOPT's tolerance; the heave cap is active
    assert (
        res.stationarity < 1e-6 and res.complementarity < 1e-6 and res.primal_infeasibility < 1e-7
    )
    caps = [a for a in res.active if a["name"].startswith("heave")]
    assert caps and caps[0]["multiplier"] > 0


def test_nearby_feasible_designs_are_worse():
    pb, _, _ = _conventional_problem()
    res = optimize(pb, tol=1e-10)
    best, ok = objective_and_feasibility(pb, res.design)
    assert ok and best == pytest.approx(res.objective, rel=1e-6)
    rng = np.random.default_rng(3)
    tried = 0
    for _ in range(40):
        step = rng.normal(size=2) * 0.01
        d = {n: res.design[n] * (1 + s) for n, s in zip(res.design, step, strict=True)}
        val, feas = objective_and_feasibility(pb, d)
        if feas:
            tried += 1
            assert val >= best * (1 - 1e-9)
    assert tried >= 5


@pytest.mark.full  # about 5 min on sport (bounded); test_closed_form_optimum_reproduced runs IPOPT in make test
def test_example_problem_solves_and_respects_constraints():
    pb = load_problem(ROOT / "src" / "icsus" / "examples" / "optimize_hybrid.toml")
    res = optimize(pb)
    assert res.success
    lo, hi = pb.heave_band_hz
    assert lo - 1e-6 <= res.heave_frequency_hz <= hi + 1e-6
    assert res.stationarity < 1e-5
    val, feas = objective_and_feasibility(pb, res.design, tol=1e-6)
    assert feas and val == pytest.approx(res.objective, rel=1e-5)
    start = {d.name: pb.params[d.name] for d in pb.design}
    assert (
        heave_frequency(
            pb.model, TR.split_values(pb.model, pb.maneuvers[0], {**pb.params, **start})[0]
        )
        > hi
    )


def test_problem_file_errors(tmp_path):
    bad = tmp_path / "p.toml"
    bad.write_text(
        'model = "hybrid"\nobjective = "speed"\n[[maneuver]]\nname = "braking"\n'
        '[[design]]\nname = "k1"\nlo = 1.0\nhi = 2.0\n'
    )
    with pytest.raises(ParameterError, match="unknown objective"):
        load_problem(bad)
    bad.write_text('model = "hybrid"\nfoo = 1\n')
    with pytest.raises(ParameterError, match="unknown key"):
        load_problem(bad)
    bad.write_text(
        'model = "hybrid"\n[[maneuver]]\nname = "braking"\n[[design]]\nname = "zz"\nlo = 1.0\nhi = 2.0\n'
    )
    with pytest.raises(ParameterError, match="zz"):
        load_problem(bad)
    assert main(["optimize", str(tmp_path / "missing.toml")]) == 2
