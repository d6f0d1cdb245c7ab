"""§5's sentences about Figs 4.2-4.5 against every reading of the equations, by computation."""

from __future__ import annotations

import json

import casadi as ca
import numpy as np
import pytest

import icsus
from icsus.analysis import thesis_figures as tf
from icsus.cli import main
from icsus.engine.model import generated_module
from icsus.params import load_params


@pytest.fixture(scope="module")
def claims():
    return tf.figure_claims()


def _points(n, rng, npar):
    return rng.normal(size=(n, 4)), rng.uniform(0.5, 1.5, size=(n, npar))


def test_readings_are_the_shipped_models_where_those_exist():
    """'as-printed' is the thesis-as-printed model, 'corrected' the interconnected one (flat road,
    no brakes), evaluated through their own generated functions."""
    mod = generated_module("thesis_readings")
    rng = np.random.default_rng(3)
    for reading, name in (("as_printed", "thesis-as-printed"), ("corrected", "interconnected")):
        m = icsus.model(name)
        f = getattr(mod, "ode_" + reading)()
        for _ in range(5):
            x = rng.normal(size=4)
            vals = {n: rng.uniform(0.2, 2.0) for n in mod.PARAMETER_NAMES}
            p = [vals[n] for n in mod.PARAMETER_NAMES]
            u = np.zeros(m.nu)
            u[m.input_names.index("Ft2")] = 1000.0
            pm = [vals.get(n, 0.3) for n in m.parameter_names]
            np.testing.assert_allclose(
                np.array(f(x, [1000.0], p)).ravel(),
                np.array(m.ode(x, u, pm)).ravel(),
                rtol=1e-12,
                atol=1e-9,
            )


def test_sign_readings_flip_only_the_spring_and_damper_terms():
    mod = generated_module("thesis_readings")
    names = mod.PARAMETER_NAMES
    rng = np.random.default_rng(5)
    x = rng.normal(size=4)
    vals = {n: rng.uniform(0.2, 2.0) for n in names}
    p = np.array([vals[n] for n in names])
    q = p.copy()
    q[names.index("k")] *= -1
    q[names.index("c")] *= -1
    printed, restoring = mod.ode_as_printed(), mod.ode_restoring()
    np.testing.assert_allclose(np.array(restoring(x, [700.0], p)), np.array(printed(x, [700.0], q)))
    g0 = p.copy()
    g0[names.index("g")] = 0.0
    np.testing.assert_allclose(
        np.array(mod.ode_static()(x, [700.0], p)), np.array(printed(x, [700.0], g0))
    )


def test_as_printed_reading_diverges_at_the_models_eigenvalue(claims):
    m = icsus.model("thesis-as-printed")
    ps = load_params(builtin="sport", required=m.parameter_names)
    p = [ps[n] for n in m.parameter_names]
    x = ca.SX.sym("x", 4)
    A = np.array(ca.Function("a", [x], [ca.jacobian(m.ode(x, [0.0], p), x)])(np.zeros(4)))
    rate = claims.runs["as-printed"][0].largest_growth_rate
    assert rate == pytest.approx(np.max(np.linalg.eigvals(A).real), rel=1e-12)
    assert rate == pytest.approx(57.32, abs=0.01)
    assert claims.numbers()["as-printed"]["beyond_1m_at_s"] < 0.2


def test_corrected_heave_settles_to_the_closed_form_static_deflection(claims):
    """The corrected model is linear with a rank-one stiffness: the heave settles where the heave
    force balances, whatever the (free) pitch does; check against a direct solve."""
    ps = load_params(
        builtin="sport", required=[*icsus.model("interconnected").parameter_names, "Ft2"]
    )
    m = icsus.model("interconnected")
    p = [ps[n] for n in m.parameter_names]
    x = ca.SX.sym("x", 4)
    u = np.zeros(m.nu)
    u[m.input_names.index("Ft2")] = ps["Ft2"]
    f = m.ode(x, u, p)
    A = np.array(ca.Function("a", [x], [ca.jacobian(f, x)])(np.zeros(4)))
    b = np.array(ca.Function("b", [x], [f])(np.zeros(4))).ravel()
    # y'' = A[2,0] y + A[2,1] theta + b[2]; the interconnection makes the heave force independent
    # of theta at this balance, so the steady heave is -b[2]/A[2,0] when A[2,1] == 0
    assert abs(A[2, 1]) < 1e-9 * abs(A[2, 0])
    y_ss = -b[2] / A[2, 0]
    r10, r20 = claims.runs["corrected"]
    assert r20.at(20.0)[0] == pytest.approx(y_ss, rel=1e-6)
    # the pitch grows like M t^2 / (2 I): quadruple from 10 s to 20 s
    assert r20.at(20.0)[1] / r10.at(10.0)[1] == pytest.approx(4.0, rel=1e-6)


def test_no_reading_reproduces_every_sentence(claims):
    assert not any(all(v.values()) for v in claims.verdicts.values())
    assert claims.reproducing("heave_tends_back_20s") == []
    assert claims.reproducing("plotted_in_mm") == ["corrected"]
    assert "as-printed" not in claims.reproducing("pitch_low_then_similar_20s")


def _run(y, theta, T):
    t = np.linspace(0, T, len(y))
    return tf.ReadingRun("x", "x", t, np.asarray(y, float), np.asarray(theta, float), np.zeros(4))


def test_criteria_accept_and_reject_planted_curves():
    t10, t20 = np.linspace(0, 10, 1001), np.linspace(0, 20, 2001)
    # heave dips to -50 mm at 8 s and comes back to -20 mm; pitch grows like t^3
    y20 = -0.05 * np.sin(np.pi * t20 / 16) ** 2 * (t20 < 8) - 0.05 * (t20 >= 8) * (
        1 - 0.6 * (t20 - 8) / 12
    )
    y10 = y20[: len(t10)]
    v = tf._verdicts(_run(y10, 1e-3 * t10**3, 10), _run(y20, 1e-3 * t20**3, 20))
    assert all(v.values()), v
    # a heave that returns to zero by 10 s, a pitch that is large from the start
    back = -0.05 * np.sin(np.pi * t10 / 10)
    v = tf._verdicts(_run(back, np.ones_like(t10), 10), _run(np.abs(y20), np.ones_like(t20), 20))
    assert not v["heave_not_back_10s"]
    assert not v["heave_tends_back_20s"]
    assert not v["pitch_grows_10s"]
    assert not v["pitch_low_then_similar_20s"]
    v = tf._verdicts(_run(y10 * 1e3, t10, 10), _run(y20 * 1e3, t20, 20))
    assert not v["plotted_in_mm"]


def test_cli_figures_json_is_strict_and_matches_the_api(capsys, claims):
    assert main(["verify", "--figures", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["verdicts"] == claims.verdicts
    assert set(out["readings"]) == set(claims.verdicts)


def test_readme_table_is_what_the_command_prints(claims):
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    block = readme.split("$ icsus verify --figures\n", 1)[1].split("```", 1)[0].rstrip("\n")
    assert block == claims.table()
