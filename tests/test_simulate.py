"""Simulation against closed forms: matrix exponentials, rigid-body pitch growth, steady load transfer."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import scipy.linalg

import icsus
from icsus.analysis.linear import linearize
from icsus.engine.simulate import simulate
from icsus.errors import EquilibriumError, IcsusError, ManeuverError, SimulationError
from icsus.inputs.maneuvers import maneuver, maneuver_names
from icsus.params import builtin, linear_idealization

TIGHT = {"rtol": 1e-12, "atol": 1e-14}


@pytest.fixture(scope="module")
def sport():
    # the linear model's checks (matrix exponential, quadratic pitch growth) on the set's
    # linear idealization: no stops, symmetric dampers (tests/test_bounded.py has the stops)
    return linear_idealization(builtin("sport"))


def expm_step(ss, du, t):
    """x(t) - x0 for a constant input du from equilibrium: expm of the augmented [A B; 0 0]."""
    n, m = ss.B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = ss.A, ss.B
    return np.array([(scipy.linalg.expm(M * tk) @ np.r_[np.zeros(n), du])[:n] for tk in t])


@pytest.mark.parametrize("name", ["conventional", "hybrid", "interconnected"])
@pytest.mark.parametrize(
    "man,inp,val", [("traction-step", "Ft2", 1360.0), ("braking", "Fb1", 2000.0)]
)
def test_step_matches_matrix_exponential(sport, name, man, inp, val):
    m = icsus.model(name)
    ss = linearize(m, sport)
    settings = {"Ft2": val} if man == "traction-step" else {"force": val, "ramp": 0.0}
    res = simulate(m, sport, maneuver(man, **settings), duration=2.0, n_samples=41, **TIGHT)
    du = np.zeros(m.nu)
    du[m.input_names.index(inp)] = val
    ref = expm_step(ss, du, res.t) + ss.x0
    scale = np.abs(ref - ss.x0).max(axis=0)
    err = np.abs(res.states - ref).max(axis=0) / scale
    assert err.max() < 1e-8, err


def test_zero_ramp_braking_is_a_step_and_ramp_lands_on_breakpoints(sport):
    m = icsus.model("conventional")
    ss = linearize(m, sport)
    # a 0.25 s ramp: the exact response to a ramp is the integral of the step response
    res = simulate(
        m, sport, maneuver("braking", force=2000.0, ramp=0.25), duration=1.0, n_samples=11, **TIGHT
    )
    n, k = ss.A.shape[0], m.input_names.index("Fb1")
    # ramp input u = F*t/T for t < T: augmented state [x, u, udot]
    M = np.zeros((n + 2, n + 2))
    M[:n, :n], M[:n, n] = ss.A, ss.B[:, k]
    M[n, n + 1] = 1.0
    z0 = np.r_[np.zeros(n), 0.0, 2000.0 / 0.25]
    zT = scipy.linalg.expm(M * 0.25) @ z0
    M2 = np.zeros((n + 1, n + 1))
    M2[:n, :n], M2[:n, n] = ss.A, ss.B[:, k]
    ref = []
    for tk in res.t:
        if tk <= 0.25:
            ref.append((scipy.linalg.expm(M * tk) @ z0)[:n])
        else:
            ref.append((scipy.linalg.expm(M2 * (tk - 0.25)) @ zT[: n + 1])[:n])
    ref = np.array(ref) + ss.x0
    err = np.abs(res.states - ref).max(axis=0) / np.abs(ref - ss.x0).max(axis=0)
    assert err.max() < 1e-8, err


def test_interconnected_pitch_grows_quadratically(sport):
    """Zero pitch stiffness: a constant moment M gives theta = M t^2 / (2 I_eff), I_eff from A, B."""
    m = icsus.model("interconnected")
    ss = linearize(m, sport)
    i_th, i_thd = m.state_names.index("theta"), m.state_names.index("thetadot")
    assert np.allclose(ss.A[:, i_th], 0.0, atol=1e-9)  # no pitch stiffness
    F = 1360.0
    accel = ss.B[i_thd, m.input_names.index("Ft2")] * F  # = M / I_eff [rad/s^2]
    # the moment from the free bodies: -Ft2*H + Ft2*h2/r2*L2 about the CoM, I_eff = I
    p = sport
    moment = F * (-p["H"] + p["h2"] / p["r2"] * p["L2"])
    assert accel == pytest.approx(moment / p["I"], rel=1e-12)
    res = simulate(
        m, sport, maneuver("traction-step", Ft2=F), duration=20.0, n_samples=201, **TIGHT
    )
    # heave settles, so after the transient theta - M t^2/(2 I) is bounded and linear in t at most
    th = res.theta
    quad = 0.5 * accel * res.t**2
    late = res.t > 10
    coeff = np.polyfit(res.t[late], th[late], 2)
    assert coeff[0] == pytest.approx(0.5 * accel, rel=1e-8)
    assert np.abs(th - quad).max() < 1e-3 * np.abs(quad).max()


@pytest.mark.parametrize("wheels", ["rigid", "tyred"])
@pytest.mark.parametrize("name", ["conventional", "hybrid"])
def test_steady_load_transfer_under_traction(sport, name, wheels):
    import icsus

    res = simulate(
        icsus.model(name, wheels=wheels),
        sport,
        maneuver("traction-step", Ft2=1360.0),
        duration=15.0,
        n_samples=301,
        **TIGHT,
    )
    # every body's d'Alembert force at its own height: the combined centre of mass's height
    if wheels == "tyred":
        mass = sport["m"] + sport["m1"] + sport["m2"]
        heights = (
            sport["m"] * sport["H"] + sport["m1"] * sport["rho1"] + sport["m2"] * sport["rho2"]
        )
        h_total = heights / mass
    else:
        mass, h_total = sport["m"], sport["H"]
    expected = 1360.0 * h_total / (sport["L1"] + sport["L2"])
    assert res.load_transfer[-1] == pytest.approx(expected, rel=1e-7)
    if wheels == "tyred":  # issue 11: about 620 N on sport, not the sprung-mass-only 687 N
        assert 615.0 < expected < 625.0
    assert res.R1[-1] + res.R2[-1] == pytest.approx(mass * sport["g"], rel=1e-9)


def test_converges_as_tolerance_tightens(sport):
    runs = [
        simulate("conventional", sport, "bump", duration=1.0, n_samples=101, rtol=r, atol=r * 1e-2)
        for r in (1e-5, 1e-7, 1e-9, 1e-12)
    ]
    ref = runs[-1].states
    errs = [np.abs(r.states - ref).max() for r in runs[:-1]]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-8


def test_methods_agree(sport):
    a = simulate("hybrid", sport, "bump", duration=1.0, n_samples=201, **TIGHT)
    b = simulate("hybrid", sport, "bump", duration=1.0, n_samples=201, method="idas", **TIGHT)
    c = simulate("hybrid", sport, "bump", duration=1.0, n_samples=201, method="rk", max_step=1e-4)
    scale = np.abs(a.states).max(axis=0)
    assert (np.abs(a.states - b.states).max(axis=0) / scale).max() < 1e-7
    assert (np.abs(a.states - c.states).max(axis=0) / scale).max() < 1e-6


def test_bump_signal_matches_icsus_road(sport):
    from icsus.inputs.road import bump_input

    sig = maneuver("bump", height=0.04, length=0.6, v=12.0, t_on=0.1).prepare(sport, 1.0)
    t = np.linspace(0, 1, 997)
    ours = sig(t)
    ref = bump_input(0.04, 0.6, 12.0, sport["L1"] + sport["L2"], t, t_start_s=0.1)
    for n in ("zr1", "zr2"):
        np.testing.assert_allclose(ours[n], getattr(ref, n), atol=1e-15)


def test_hard_braking_lifts_the_rear_wheel(sport):
    m = icsus.model("conventional")
    res = simulate(m, sport, maneuver("braking", force=1.3 * sport["m"] * sport["g"]), duration=2.0)
    t_lift = res.lift_off["rear"]
    assert t_lift is not None and 0.0 < t_lift < 1.0
    i = np.searchsorted(res.t, t_lift)
    assert res.R2[i - 1] > 0 >= res.R2[i]
    assert res.lift_off["front"] is None
    assert res.lift_off_time == t_lift


def test_road_run_reports_comfort(sport):
    res = simulate("conventional", sport, maneuver("road", cls="C", v=20.0, seed=3), duration=6.0)
    assert res.wk_rms is not None and 0.05 < res.wk_rms < 5.0
    again = simulate("conventional", sport, maneuver("road", cls="C", v=20.0, seed=3), duration=6.0)
    assert np.array_equal(res.states, again.states)


def test_thesis_as_printed_starts_from_rest_and_diverges(sport):
    with pytest.raises(SimulationError, match="diverges"):
        simulate("thesis-as-printed", sport, "traction-step", duration=10.0)
    res = simulate("thesis-as-printed", sport, "traction-step", duration=10.0, on_divergence="stop")
    assert np.all(res.x0 == 0) and res.diverged_at is not None and res.t[-1] < 1.0
    # the growth rate is the unstable pole of the printed equations
    lam = max(linearize("thesis-as-printed", sport, x0=np.zeros(4)).poles().real)
    late = res.t > 0.5 * res.t[-1]
    rate = np.polyfit(res.t[late], np.log(np.abs(res.y[late])), 1)[0]
    assert rate == pytest.approx(lam, rel=1e-3)


def test_csv_and_plots(sport, tmp_path):
    res = simulate("hybrid", sport, "bump", duration=0.5, n_samples=51)
    path = res.to_csv(tmp_path / "run.csv")
    lines = path.read_text().splitlines()
    comments = [line for line in lines if line.startswith("#")]
    assert lines[: len(comments)] == comments  # the provenance header comes first
    assert any(line.startswith("# icsus_version: ") for line in comments)
    assert any(line.startswith("# history: ") for line in comments)
    assert "theta [rad]" in next(line for line in comments if line.startswith("# units:"))
    header = lines[len(comments)].split(",")
    assert header[0] == "t" and "theta [rad]" in header and "R1 [N]" in header
    data = np.loadtxt(path, delimiter=",", skiprows=len(comments) + 1)
    np.testing.assert_array_equal(data[:, header.index("R2 [N]")], res.R2)
    from icsus.plot.simulate import plot_simulation

    pngs = plot_simulation(res, tmp_path / "plots")
    assert sorted(p.name for p in pngs) == ["heave.png", "pitch.png", "wheel_loads.png"]
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)
    json.dumps(res.summary(), allow_nan=False)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"duration": -1.0}, "duration"),
        ({"duration": math.nan}, "duration"),
        ({"duration": 1e9}, "duration"),
        ({"duration": 1.0, "method": "euler"}, "method"),
        ({"duration": 1.0, "n_samples": 1}, "n_samples"),
        ({"duration": 1.0, "x0": [0.0, 0.0]}, "x0"),
    ],
)
def test_bad_run_settings(sport, kwargs, match):
    with pytest.raises(IcsusError, match=match):
        simulate("hybrid", sport, "bump", **kwargs)


def test_maneuver_errors(sport):
    with pytest.raises(ManeuverError, match="available: " + ", ".join(maneuver_names())):
        maneuver("wheelie")
    with pytest.raises(ManeuverError, match="'speed'"):
        maneuver("bump", speed=3)
    with pytest.raises(ManeuverError, match="v=inf"):
        maneuver("bump", v=math.inf)
    with pytest.raises(ManeuverError, match="ramp"):
        maneuver("braking", ramp=-0.1)
    with pytest.raises(ManeuverError, match="cls"):
        maneuver("road", cls="Z")
    with pytest.raises(ManeuverError, match="Fb1"):
        simulate("thesis-as-printed", sport, "braking", duration=1.0)
    with pytest.raises(EquilibriumError):
        simulate("interconnected", sport.with_values(d2=0.2), "bump", duration=1.0)


def run_cli(capsys, *argv):
    from icsus.cli import main

    rc = main(list(argv))
    return rc, capsys.readouterr()


def test_cli_json_and_files(capsys, tmp_path):
    rc, out = run_cli(
        capsys,
        "simulate",
        "--model",
        "conventional",
        "--maneuver",
        "braking",
        "--duration",
        "2",
        "--json",
        "--out",
        str(tmp_path),
    )
    assert rc == 0
    s = json.loads(out.out)
    assert set(s["y"]) >= {"final", "peak"} and "lift_off_time_s" in s
    assert (tmp_path / "simulation.csv").exists() and (tmp_path / "pitch.png").exists()


@pytest.mark.parametrize(
    "argv,code",
    [
        (["--model", "no-such-model", "--maneuver", "traction-step"], 2),
        (["--model", "hybrid", "--maneuver", "no-such"], 2),
        (["--model", "hybrid", "--maneuver", "bump", "--duration", "-2"], 2),
        (["--model", "hybrid", "--maneuver", "bump", "--duration", "nan"], 2),
        (["--model", "hybrid", "--maneuver", "bump", "--setting", "v=nan"], 2),
        (["--model", "hybrid", "--maneuver", "bump", "--setting", "speed=3"], 2),
        (["--model", "thesis-as-printed", "--maneuver", "traction-step"], 1),
    ],
)
def test_cli_errors(capsys, argv, code):
    rc, out = run_cli(capsys, "simulate", *argv)
    assert rc == code
    assert out.err.count("\n") == 1 and out.out == ""


def test_braking_force_defaults_to_the_parameter_sets_brake_forces():
    from icsus.inputs import maneuvers

    b = maneuvers.maneuver("braking")
    assert b.total_force({"m": 200.0, "g": 9.81, "Fb1": 2720.0, "Fb2": 100.0}) == 2820.0
    assert b.total_force({"m": 200.0, "g": 9.81}) == pytest.approx(
        maneuvers.DEFAULT_BRAKE_DECEL_G * 200.0 * 9.81
    )


# --------------------------------------------------------------------------- compiled road runs


def _road_run(m, ps, **kw):
    return simulate(m, ps, maneuver("road", cls="C", v=20.0), duration=1.0, dt=1e-3, **kw)


def test_compiled_rhs_is_the_sx_function_and_its_jacobian():
    """The C right-hand side of the road runs computes what the SX function does, with the same
    Jacobian, at random states, inputs and parameters of a linear and an exact model."""
    import casadi as ca

    from icsus.engine import trajectory as TR
    from icsus.engine.compiled import compiler

    if compiler() is None:
        pytest.skip("no C compiler (cc or $CC)")
    rng = np.random.default_rng(8)
    for m in (icsus.model("hybrid", wheels="tyred"), icsus.model("conventional", "exact", "tyred")):
        sx, c = TR.rhs_function(m, True), TR.compiled_rhs(m, True)
        assert c is not None and c.name() == "rhs"
        jx, jc = sx.jacobian(), c.jacobian()
        for _ in range(5):
            args = [rng.normal(scale=0.05, size=sx.size1_in(i)) for i in range(3)]
            args[2] = np.abs(args[2]) * 20 + 1.0
            np.testing.assert_allclose(
                np.array(c(*args)), np.array(sx(*args)), rtol=1e-12, atol=1e-12
            )
            out = np.zeros(sx.size1_out(0))
            for a, b in zip(jc(*args, out), jx(*args, out), strict=True):
                np.testing.assert_allclose(ca.DM(a).full(), ca.DM(b).full(), rtol=1e-12, atol=1e-12)


def test_road_run_uses_the_compiled_rhs_and_agrees_with_the_virtual_machine(monkeypatch):
    """A road run integrates the compiled right-hand side (the spy sees it built) and meets the
    same run on CasADi's virtual machine within the integrator's tolerance; a force manoeuvre
    does not build it."""
    from icsus.engine import trajectory as TR
    from icsus.engine.compiled import compiler

    if compiler() is None:
        pytest.skip("no C compiler (cc or $CC)")
    ps = linear_idealization(builtin("sport"))
    m = icsus.model("hybrid", wheels="tyred")
    asked: list[bool] = []
    real = TR.compiled_rhs

    def spy(model, weighted):
        asked.append(weighted)
        return real(model, weighted)

    monkeypatch.setattr(TR, "compiled_rhs", spy)
    fast = _road_run(m, ps)
    assert asked == [True]
    simulate(m, ps, "traction-step", duration=0.5)
    assert asked == [True]
    monkeypatch.setattr(TR, "compiled_rhs", lambda model, weighted: None)
    vm = _road_run(m, ps)
    for k in ("yddot", "theta", "R1", "R2"):
        scale = np.max(np.abs(vm[k]))
        assert np.max(np.abs(fast[k] - vm[k])) <= 1e-6 * scale, k
    assert fast.wk_rms == pytest.approx(vm.wk_rms, rel=1e-7)


@pytest.mark.slow
def test_road_run_without_a_working_compiler_uses_the_virtual_machine(
    monkeypatch, capsys, tmp_path
):
    """No compiler: the road run computes on the virtual machine, silently (as every run did).
    A broken compiler: one warning line, once, and the run still computes."""
    from icsus.engine import trajectory as TR

    ps = linear_idealization(builtin("sport"))
    m = icsus.model("hybrid", wheels="tyred")
    monkeypatch.setattr(TR, "compiled_rhs", lambda model, weighted: None)
    want = _road_run(m, ps)
    monkeypatch.undo()
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    for cc, line in (("no-such-compiler-xyz", None), ("cc -include nonexistent_header_xyz.h", 1)):
        monkeypatch.setenv("CC", cc)
        monkeypatch.setattr(TR, "_RHS_WARNED", [])
        TR.compiled_rhs.cache_clear()
        try:
            for _ in range(2):
                got = _road_run(m, ps)
                np.testing.assert_array_equal(got["yddot"], want["yddot"])
        finally:
            TR.compiled_rhs.cache_clear()
        err = capsys.readouterr().err
        if line is None:
            assert err == ""
        else:
            assert err.count("\n") == 1 and "nonexistent_header_xyz.h" in err
            assert err.startswith("icsus: warning:") and "virtual machine" in err
