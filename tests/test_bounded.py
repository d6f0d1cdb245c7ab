"""The bounded suspension (end stops, asymmetric dampers) against an independent half-car and closed forms.

The reference (:mod:`tests._halfcar`) is written from the free bodies with numpy and scipy's
``solve_ivp``; it shares no code with icsus or the derivation. The package's time histories of
heave, pitch and the wheel loads must agree with it to 1e-4 of each signal's range.
"""

from __future__ import annotations

import numpy as np
import pytest

from icsus import params as P
from icsus.engine.model import model
from icsus.engine.simulate import simulate
from icsus.inputs.maneuvers import maneuver
from tests._halfcar import HalfCar

DURATION = 1.5
T = np.linspace(0.0, DURATION, 751)


def _bounded_sets():
    """The built-in ``sport`` set and variants of its stops, travels, exponent and dampers."""
    base = P.builtin("sport")
    rng = np.random.default_rng(21)
    out = [("sport", base)]
    for j in range(2):
        over = {
            "bump1": rng.uniform(0.02, 0.05),
            "droop1": rng.uniform(0.01, 0.03),
            "bump2": rng.uniform(0.01, 0.04),
            "droop2": rng.uniform(0.02, 0.05),
            "kbump1": 10 ** rng.uniform(9, 11.5),
            "ktop1": 10 ** rng.uniform(9, 11.5),
            "kbump2": 10 ** rng.uniform(9, 11.5),
            "ktop2": 10 ** rng.uniform(9, 12),
            "n_stop": float(rng.choice([3.0, 5.0])),
            "c_rebound": base["c"] * rng.uniform(1.5, 3.0),
            "c1_rebound": base["c1"] * rng.uniform(1.5, 3.0),
            "c2_rebound": base["c2"] * rng.uniform(1.5, 3.0),
            "Ft2": rng.uniform(1000, 2500),
        }
        out.append((f"variant{j}", base.with_values(**over)))
    return out


SETS = _bounded_sets()


def _signals(res) -> dict[str, np.ndarray]:
    out = {n: res.states[:, i] for i, n in enumerate(res.state_names)}
    out |= {n: res.outputs[:, i] for i, n in enumerate(res.output_names)}
    return out


@pytest.mark.parametrize("layout", ["interconnected", "conventional"])
@pytest.mark.parametrize("label,ps", SETS, ids=[s[0] for s in SETS])
def test_traction_step_matches_the_independent_half_car(layout, label, ps):
    m = model(layout)
    res = simulate(m, ps, maneuver("traction-step"), duration=DURATION, n_samples=len(T))
    got = _signals(res)
    ref = HalfCar(layout, dict(ps)).run(T, Ft2=ps["Ft2"])
    for name in ("y", "theta", "R1", "R2", "F_stop1", "F_stop2", "q1", "q2"):
        scale = max(np.ptp(ref[name]), 1e-3 if name in ("y", "theta", "q1", "q2") else 1.0)
        np.testing.assert_allclose(got[name], ref[name], rtol=0, atol=1e-4 * scale, err_msg=name)
    if layout == "interconnected":  # the stops are what bounds the pitch
        assert np.max(np.abs(ref["F_stop1"])) + np.max(np.abs(ref["F_stop2"])) > 100.0


def test_a_planted_error_in_the_stop_law_is_caught():
    """The comparison can fail: the package's stop exponent off by one shows in the histories."""
    ps = SETS[0][1]
    res = simulate(
        model("interconnected"), ps, maneuver("traction-step"), duration=DURATION, n_samples=len(T)
    )
    got = _signals(res)
    ref = HalfCar("interconnected", dict(ps) | {"n_stop": ps["n_stop"] + 1}).run(T, Ft2=ps["Ft2"])
    assert np.max(np.abs(got["theta"] - ref["theta"])) > 1e-3 * np.ptp(ref["theta"])


def test_interconnected_pitch_settles_where_the_stops_balance_the_pitching_moment():
    ps = P.builtin("sport")
    # the pitch mode has no stiffness and its own damping only through the stops' coupling to
    # heave: it rings down over some 20 s
    res = simulate(
        model("interconnected"), ps, maneuver("traction-step"), duration=30.0, n_samples=1501
    )
    s = _signals(res)
    theta = s["theta"]
    assert np.all(np.abs(theta) < 0.1)  # bounded (unbounded without stops)
    tail = theta[res.t > 26.0]
    assert np.ptp(tail) < 1e-6  # settled
    # at rest under Ft2 the pitch balance I theta'' = L2 R2 - L1 R1 - H Ft2 = 0 holds with the
    # stop forces inside R1, R2; without them the springs alone leave a moment the stops carry
    R1, R2 = s["R1"][-1], s["R2"][-1]
    moment = ps["L2"] * R2 - ps["L1"] * R1 - ps["H"] * ps["Ft2"]
    assert abs(moment) < 1e-6 * ps["H"] * ps["Ft2"]
    stop_moment = ps["L2"] * s["F_stop2"][-1] - ps["L1"] * s["F_stop1"][-1]
    spring_moment = ps["L2"] * (R2 - s["F_stop2"][-1]) - ps["L1"] * (R1 - s["F_stop1"][-1])
    assert stop_moment == pytest.approx(ps["H"] * ps["Ft2"] - spring_moment, rel=1e-6)
    # the interconnection spring's force F gives the moment F (d2 L2/r2 - d1 L1/r1) = 0 on this
    # pitch-free geometry, so the arms carry only the anti-squat share L2 h2 Ft2/r2 and the stops
    # the rest of the traction moment H Ft2, whatever their law
    anti_squat = ps["L2"] * ps["h2"] * ps["Ft2"] / ps["r2"]
    assert stop_moment == pytest.approx(ps["H"] * ps["Ft2"] - anti_squat, rel=1e-6)
    assert abs(stop_moment) > 0.2 * ps["H"] * ps["Ft2"]
    # the reference settles at the same pitch
    ref = HalfCar("interconnected", dict(ps)).run(res.t, Ft2=ps["Ft2"])
    assert ref["theta"][-1] == pytest.approx(theta[-1], rel=1e-5)


@pytest.mark.parametrize("wheels", ["rigid", "tyred"])
def test_exact_wheel_travel_is_the_suspensions_own(wheels):
    """In the exact kinematics q_i is the axle's travel along the chassis's own vertical,
    l_i (sin phi_i0 - sin phi_i), phi_1 = alpha_1 - theta and phi_2 = alpha_2 + theta the arms'
    angles relative to the chassis: the stops see the suspension's deflection, not the pitch
    (the ground-frame pivot height above the axle also changes when the chassis pitches on locked
    arms). Under braking the interconnected machine pitches 0.06 rad and more, so the two differ
    by centimetres here and the stops engage."""
    ps = P.builtin("sport")
    res = simulate(
        model("interconnected", "exact", wheels),
        ps,
        maneuver("braking"),
        duration=0.5,
        n_samples=501,
    )
    s = _signals(res)
    phi = {1: s["alpha1"] - s["theta"], 2: s["alpha2"] + s["theta"]}
    for i in (1, 2):
        l = ps[f"l{i}"]
        want = l * (np.sin(phi[i][0]) - np.sin(phi[i]))
        np.testing.assert_allclose(s[f"q{i}"], want, rtol=0, atol=1e-12)
        np.testing.assert_allclose(s[f"Dh{i}"], -want, rtol=0, atol=1e-12)
        ground = l * (np.sin(s[f"alpha{i}"][0]) - np.sin(s[f"alpha{i}"]))
        assert np.max(np.abs(ground - want)) > 0.01  # the pitch's share the stop must not see
    assert np.max(np.abs(s["theta"])) > 0.05
    assert np.max(np.abs(s["F_stop1"])) > 100.0  # the front top-out stop is reached


def test_exact_interconnected_machine_overturns_under_hard_braking_and_says_so():
    """sport's hard braking (Fb1 = 1 g of the whole machine, not cut off when the rear lifts)
    pitches the interconnected machine through its stroke onto the stops, lifts the rear tyre
    and tips it over the front wheel: the total centre of mass, 0.74 m behind the front contact
    and 0.64 m up, passes above the contact's 1 g line once the chassis has pitched about 0.1 rad
    about it. The exact kinematics ends where a swingarm stands vertical; the run says so in one
    line instead of the integrator's code, and with on_divergence='stop' keeps the run up to
    there, the stops' figures included; full traction is held by the stops."""
    from icsus.errors import SimulationError

    ps = P.builtin("sport")
    m = model("interconnected", "exact", "tyred")
    man = maneuver("braking")
    with pytest.raises(SimulationError, match="overturns: by t = ") as err:
        simulate(m, ps, man, duration=1.5, n_samples=1501)
    assert "\n" not in str(err.value) and "swingarm stands vertical" in str(err.value)
    res = simulate(m, ps, man, duration=1.5, n_samples=1501, on_divergence="stop")
    assert 0.5 < res.diverged_at < 1.5
    assert abs(res["theta"][-1]) > 0.5 and res.t[-1] < res.diverged_at
    assert np.min(res["R2"]) == 0.0  # the rear tyre left the road
    s = res.summary()
    assert s["stop_contact_s"]["front_droop"] is not None and s["peak_stop_force_N"] > 100
    assert any("overturns" in n for n in res.notes)
    # full traction (0.5 g) is held by the stops: bounded pitch, both tyres on the road
    trac = simulate(m, ps, maneuver("traction-step"), duration=1.5, n_samples=1501)
    assert trac.diverged_at is None and np.max(np.abs(trac["theta"])) < 0.1
    assert np.max(np.abs(trac["F_stop1"])) > 10.0


# --- the elements: force = dV/dx + dD/dv, through both routes --------------------------------

import sympy as sp  # noqa: E402

from derivation.elements_asymmetric_damper import AsymmetricDamper  # noqa: E402
from derivation.elements_blowoff import BlowOffKnee  # noqa: E402
from derivation.elements_progressive_spring import ProgressiveRate  # noqa: E402
from derivation.elements_stop import END_STOPS  # noqa: E402
from derivation.symbols import S  # noqa: E402

_x, _v = sp.symbols("x v", real=True)
ELEMENTS = [
    AsymmetricDamper("front", S.c1, S.c1_rebound),
    BlowOffKnee("front", S.c1, S.c1_rebound, S.v_knee1, S.blowoff1),
    ProgressiveRate("front", S.k1, S.prog1),
]


@pytest.mark.parametrize("e", ELEMENTS, ids=lambda e: type(e).__name__)
def test_element_force_is_the_derivative_of_its_energies(e):
    rng = np.random.default_rng(4)
    dV, dD = sp.diff(e.potential(_x), _x), sp.diff(e.dissipation(_v), _v)
    f = sp.lambdify([_x, _v, *e.parameters], e.force(_x, _v) - dV - dD)
    at_rest = sp.lambdify(e.parameters, [e.potential(0), e.dissipation(0)])
    for _ in range(50):
        vals = rng.uniform(0.05, 3.0, len(e.parameters))
        assert abs(f(rng.uniform(-2, 2), rng.uniform(-2, 2), *vals)) < 1e-12
        assert at_rest(*vals) == [0, 0]


def test_damper_with_its_knee_is_the_documented_law():
    """c v to the knee, c v_knee + blowoff c (v - v_knee) beyond; rebound alike with c_rebound."""
    law = sum(e.damper_force(_v) for e in ELEMENTS[:2])
    vals = {S.c1: 2000.0, S.c1_rebound: 5000.0, S.v_knee1: 0.1, S.blowoff1: 0.25}
    f = sp.lambdify(_v, law.subs(vals))
    assert f(0.05) == pytest.approx(100.0)
    assert f(0.3) == pytest.approx(2000 * 0.1 + 0.25 * 2000 * 0.2)
    assert f(-0.05) == pytest.approx(-250.0)
    assert f(-0.3) == pytest.approx(-(5000 * 0.1 + 0.25 * 5000 * 0.2))


def test_stop_force_and_potential():
    e = END_STOPS[1]
    q = sp.Symbol("q", real=True)
    vals = {S.kbump1: 1e11, S.ktop1: 1e12, S.bump1: 0.03, S.droop1: 0.02, S.n_stop: 5.0}
    F = sp.lambdify(q, e.force(q).subs(vals))
    V = sp.lambdify(q, e.potential(q).subs(vals))
    dV = sp.lambdify(q, sp.diff(e.potential(q), q).subs(vals))
    assert F(0.0) == 0.0 and F(0.029) == 0.0 and F(-0.019) == 0.0
    assert F(0.04) == pytest.approx(1e11 * 0.01**5)
    assert F(-0.03) == pytest.approx(-1e12 * 0.01**5)
    for qq in (0.035, 0.05, -0.025, -0.04, 0.0):
        assert dV(qq) == pytest.approx(F(qq), abs=1e-12)
    assert V(0.04) == pytest.approx(1e11 * 0.01**6 / 6)


# --- simulate: the columns, the JSON keys and the validity warnings ---------------------------


def _no_stops(ps):
    """The set with its stop keys taken out (the strokes stay: a model without stops)."""
    stops = ("kbump1", "kbump2", "ktop1", "ktop2")
    vals = {
        n: v for n, v in ps.items() if not ps.sources[n].startswith("default:") and n not in stops
    }
    srcs = {n: ps.sources[n] for n in vals}
    P._apply_defaults(vals, srcs)  # the defaults of a file without the stop keys
    return P.ParameterSet(vals, srcs)


def test_benign_run_has_no_warnings_and_the_bounded_keys():
    res = simulate(model("hybrid"), P.builtin("sport"), maneuver("traction-step"), duration=2.0)
    s = res.summary()
    assert s["warnings"] == []
    assert set(s["stop_contact_s"]) == {"front_bump", "front_droop", "rear_bump", "rear_droop"}
    for name in ("q1", "q2", "F_stop1", "F_stop2"):
        assert name in res.output_names
    assert s["min_wheel_load_N"] == pytest.approx(min(res["R1"].min(), res["R2"].min()))
    assert s["peak_stop_force_N"] == pytest.approx(np.abs(res["F_stop1"]).max(), abs=1e-9)


def test_stop_contact_time_is_where_the_travel_passes_the_stop():
    ps = P.builtin("sport")
    res = simulate(
        model("interconnected"), ps, maneuver("traction-step"), duration=1.0, n_samples=2001
    )
    s = res.summary()
    t = s["stop_contact_s"]["front_droop"]
    assert t is not None
    q1 = np.interp(t, res.t, res["q1"])
    assert -q1 == pytest.approx(ps["droop1"], abs=1e-6)
    assert np.all(res["F_stop1"][res.t < t - 1e-3] == 0.0)


def test_out_of_validity_runs_say_so():
    ps = P.builtin("sport")
    # rigid wheels under hard braking: the bilateral contact pulls
    res = simulate(model("interconnected"), ps, maneuver("braking"), duration=2.0)
    assert "negative_wheel_load" in [w["kind"] for w in res.summary()["warnings"]]
    # the same machine without its stops: unbounded pitch, travel past the stroke
    res = simulate(model("interconnected"), _no_stops(ps), maneuver("braking"), duration=2.0)
    kinds = [w["kind"] for w in res.summary()["warnings"]]
    assert "travel_beyond_stroke" in kinds and "large_angle" in kinds
    # the tyred models are unilateral: the tyre never pulls
    res = simulate(
        model("interconnected", "linear", "tyred"), ps, maneuver("braking"), duration=2.0
    )
    assert res["R1"].min() >= 0.0 and res["R2"].min() >= 0.0
    assert "negative_wheel_load" not in [w["kind"] for w in res.summary()["warnings"]]


# --- closed forms ----------------------------------------------------------------------------


def test_static_deflection_on_the_top_out_stop_under_a_known_load():
    """Steady traction on the conventional layout: the pitch and heave balances fix the front
    load, R1 = (m g L2 - H Ft2)/(L1 + L2), whatever the springs; the front wheel's spring (rate
    k1 beta1 d1/r1 at the wheel) and its top-out stop share the unloading: q1 solves
    R1 - R1_static = k_w q1 + F_stop1(q1), with F_stop1 = -ktop1 (-q1 - droop1)**n."""
    from scipy.optimize import brentq

    from icsus.engine.statics import equilibrium

    ps = P.builtin("sport").with_values(Ft2=2500.0)
    m = model("conventional")
    eq = equilibrium(m, ps, {"Ft2": ps["Ft2"]})
    p = np.array([ps[n] for n in m.parameter_names])
    u = [ps["Ft2"] if n == "Ft2" else 0.0 for n in m.input_names]
    out = dict(zip(m.output_names, np.array(m.outputs(eq.x0, u, p)).ravel(), strict=True))
    wb = ps["L1"] + ps["L2"]
    R1 = (ps["m"] * ps["g"] * ps["L2"] - ps["H"] * ps["Ft2"]) / wb
    R1s = ps["m"] * ps["g"] * ps["L2"] / wb
    beta1 = ps["d1"] / (ps["l1"] * np.cos(ps["alpha1"]))
    kw = ps["k1"] * beta1 * ps["d1"] / ps["r1"]
    n, kt, e = ps["n_stop"], ps["ktop1"], ps["droop1"]

    def residual(q):
        stop = -kt * (-q - e) ** n if -q > e else 0.0
        return kw * q + stop - (R1 - R1s)

    q1 = brentq(residual, -0.5, 0.0, xtol=1e-14)
    assert -q1 > e  # the load puts the front on its top-out stop
    assert out["q1"] == pytest.approx(q1, rel=1e-7)
    assert out["R1"] == pytest.approx(R1, rel=1e-9)
    assert out["F_stop1"] == pytest.approx(-kt * (-q1 - e) ** n, rel=1e-6)


def test_drop_onto_the_stops_loses_what_the_dampers_dissipate():
    """A free drop (conventional, rigid wheels) hard enough to reach the bump stops: kinetic plus
    gravity plus spring plus stop energy falls by exactly the asymmetric dampers' work."""
    ps = P.builtin("sport")
    m = model("conventional")
    x0 = np.array([0.02, 0.0, -1.6, 0.0])
    res = simulate(
        m,
        ps,
        maneuver("traction-step", Ft2=0.0),
        duration=0.6,
        n_samples=12001,
        x0=x0,
        rtol=1e-11,
        atol=1e-13,
    )
    y, th, yd, thd = (res.states[:, j] for j in range(4))
    assert np.abs(res["F_stop1"]).max() > 100.0 or np.abs(res["F_stop2"]).max() > 100.0
    beta = [ps[f"d{i}"] / (ps[f"l{i}"] * np.cos(ps[f"alpha{i}"])) for i in (1, 2)]
    arm = [ps["L1"], -ps["L2"]]
    n = ps["n_stop"]
    E = 0.5 * ps["m"] * yd**2 + 0.5 * ps["I"] * thd**2 + ps["m"] * ps["g"] * y
    power = np.zeros_like(y)
    for j, i in enumerate((1, 2)):
        q = -(y - arm[j] * th)
        qd = -(yd - arm[j] * thd)
        x, v = beta[j] * q, beta[j] * qd  # spring compression and its rate
        pre = ps[f"F{i}0"] if f"F{i}0" in ps else None
        R_static = ps["m"] * ps["g"] * (ps["L2"] if i == 1 else ps["L1"]) / (ps["L1"] + ps["L2"])
        F0 = R_static * ps[f"r{i}"] / ps[f"d{i}"] if pre is None else pre
        E += F0 * x + ps[f"k{i}"] * x**2 / 2
        b, e = ps[f"bump{i}"], ps[f"droop{i}"]
        E += ps[f"kbump{i}"] * np.maximum(0, q - b) ** (n + 1) / (n + 1)
        E += ps[f"ktop{i}"] * np.maximum(0, -q - e) ** (n + 1) / (n + 1)
        c = np.where(v >= 0, ps[f"c{i}"], ps[f"c{i}_rebound"])
        power += c * v**2
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(res.t))])
    loss = E[0] - E
    assert loss[-1] > 0.5 * E[0] - E.min()  # a real loss
    np.testing.assert_allclose(loss, work, atol=1e-4 * work[-1])


def test_rebound_damping_on_a_half_sine_bump_against_an_independent_integrator():
    """Crossing a 60 mm half-sine bump: the package and the independent half-car agree to 1e-4
    with asymmetric dampers, and the stiffer rebound holds the wheel travel back after the bump
    (smaller extension) while the compression stroke is nearly the same."""
    from tests._halfcar import half_sine_bump

    base = P.linear_idealization(P.builtin("sport-chain"))
    bump = {"height": 0.06, "length": 0.5, "v": 10.0, "t_on": 0.05}
    t = np.linspace(0.0, 1.2, 1201)
    road = half_sine_bump(**bump, wheelbase=base["L1"] + base["L2"])
    ext = {}
    for label, ratio in (("symmetric", 1.0), ("asymmetric", 3.0)):
        ps = base.with_values(c1_rebound=ratio * base["c1"], c2_rebound=ratio * base["c2"])
        res = simulate(
            model("conventional"), ps, maneuver("bump", **bump), duration=1.2, n_samples=len(t)
        )
        got = _signals(res)
        ref = HalfCar("conventional", dict(ps)).run(t, road=road)
        # the road's rate jumps at the bump's edges: the damper forces (in R1, R2) are two-valued
        # at those instants, so those samples are left out of the loads
        wb = base["L1"] + base["L2"]
        edges = [bump["t_on"] + d for d in (0.0, 0.05, wb / 10.0, wb / 10.0 + 0.05)]
        keep = np.all([np.abs(t - e) > 1e-9 for e in edges], axis=0)
        for name in ("y", "theta", "R1", "R2", "q1", "q2"):
            scale = np.ptp(ref[name])
            np.testing.assert_allclose(
                got[name][keep], ref[name][keep], atol=1e-4 * scale, err_msg=name
            )
        ext[label] = (float(-ref["q1"].min()), float(ref["q1"].max()))
    assert ext["asymmetric"][0] < 0.8 * ext["symmetric"][0]  # rebound held back
    assert ext["asymmetric"][1] == pytest.approx(ext["symmetric"][1], rel=0.25)  # compression


def test_readme_answer_rows_are_what_the_code_computes():
    """The README's bounded-suspension table: the sport hybrid row recomputed."""
    from pathlib import Path

    from icsus.engine.bounded import answer_markdown_row, answer_rows

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    (row,) = answer_rows("sport", kinematics="linear", wheels="tyred", layouts=("hybrid",))
    assert answer_markdown_row(row) in readme.splitlines()


def test_ad_sensitivities_reach_the_stop_law(capsys):
    """AD through CVODES and the smooth stop law: d peak|theta| / d n_stop and / d ktop1 match
    central differences of two simulations."""
    import json

    from icsus.cli import main

    argv = ["sensitivity", "--model", "interconnected", "--maneuver", "traction-step"]
    argv += ["--duration", "1.5", "--samples", "1501", "--metric", "peak_abs_theta"]
    argv += ["--wrt", "n_stop,ktop1", "--json"]
    assert main(argv) == 0
    grad = json.loads(capsys.readouterr().out)["gradient"]
    ps = P.builtin("sport")
    for name, h in (("n_stop", 1e-4), ("ktop1", 1e-4 * ps["ktop1"])):
        peaks = []
        for sign in (1, -1):
            q = ps.with_values(**{name: ps[name] + sign * h})
            res = simulate(
                model("interconnected"),
                q,
                maneuver("traction-step"),
                duration=1.5,
                rtol=1e-11,
                atol=1e-13,
            )
            peaks.append(np.max(np.abs(res["theta"])))
        fd = (peaks[0] - peaks[1]) / (2 * h)
        assert np.isfinite(grad[name]) and grad[name] == pytest.approx(fd, rel=2e-3)


def test_sweep_warnings_from_the_metrics():
    """What make test checks of the sweep's warnings (the CLI run below is make test-full's):
    a planted negative min_R2 warns once in the rigid (bilateral) model, never in the tyred one."""
    import icsus
    from icsus.engine import validity

    metrics = {"min_R2": np.array([120.0, -35.0, np.nan]), "peak_abs_theta": np.array([0.01] * 3)}
    got = validity.check_sweep(icsus.model("interconnected"), metrics)
    assert [w.kind for w in got] == ["negative_wheel_load"] and "1 of 3 variants" in got[0].message
    assert validity.check_sweep(icsus.model("interconnected", wheels="tyred"), metrics) == []
    metrics["min_R2"][1] = 35.0
    assert validity.check_sweep(icsus.model("interconnected"), metrics) == []


@pytest.mark.full  # two CVODES sweeps of the bounded model, 2 min (make test: the test above)
def test_sweep_carries_the_warnings(tmp_path, capsys):
    import json

    from icsus.cli import main

    argv = ["sweep", "--model", "interconnected", "--maneuver", "braking", "--duration", "2"]
    argv += ["--vary", "c_rebound=5e3:2e4:3", "--metric", "min_R2", "--metric", "peak_abs_theta"]
    assert main([*argv, "--out", str(tmp_path / "s.nc"), "--json"]) == 0
    cap = capsys.readouterr()
    assert [w["kind"] for w in json.loads(cap.out)["warnings"]] == ["negative_wheel_load"]
    assert cap.err.count("warning: negative_wheel_load") == 1
    # the tyred model's contact is unilateral: no such warning
    argv[2:3] = ["interconnected", "--wheels", "tyred"]
    argv[argv.index("c_rebound=5e3:2e4:3")] = "c_rebound=5e3:2e4:2"
    assert main([*argv, "--out", str(tmp_path / "t.nc"), "--json"]) == 0
    kinds = [w["kind"] for w in json.loads(capsys.readouterr().out)["warnings"]]
    assert "negative_wheel_load" not in kinds
