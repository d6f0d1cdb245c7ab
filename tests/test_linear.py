"""Linearization and FRFs: static gains, rigid pitch, road delay, python-control export."""

from __future__ import annotations

import numpy as np
import pytest

import icsus
from icsus.analysis.linear import frf, linearize, to_control
from icsus.errors import IcsusError
from icsus.params import builtin, linear_idealization
from icsus.plot.linear import bode_plot


@pytest.fixture(scope="module")
def sport():
    return linear_idealization(builtin("sport"))  # the linear model: no stops, symmetric


@pytest.mark.parametrize("name", ["conventional", "hybrid"])
def test_dc_frf_is_static_gain(sport, name):
    ss = linearize(name, sport)
    G = ss.static_gain()
    outs = ["y", "theta", "R1", "R2", "load_transfer"]
    r = frf(ss, sport, ["Ft2", "Fb1", "zr1", "zr2"], outs, [0.0, 1e-7])
    for j, n in enumerate(["Ft2", "Fb1", "zr1", "zr2"]):
        col = G[[ss.output_names.index(o) for o in outs], ss.input_names.index(n)]
        np.testing.assert_allclose(r.H[:, j, 0], col, rtol=1e-12, atol=1e-10 * np.abs(col).max())
        np.testing.assert_allclose(r.H[:, j, 1], col, rtol=1e-6, atol=1e-9 * np.abs(col).max())


@pytest.mark.parametrize("name", ["conventional", "hybrid"])
def test_static_gains_are_physical(sport, name):
    ss = linearize(name, sport)
    G = ss.static_gain()
    i = ss.input_names.index
    o = ss.output_names.index
    # a steady traction force moves Ft2*H/(L1+L2) onto the rear; lifting both wheels lifts the body
    assert G[o("load_transfer"), i("Ft2")] == pytest.approx(
        sport["H"] / (sport["L1"] + sport["L2"]), rel=1e-10
    )
    assert G[o("y"), i("zr1")] + G[o("y"), i("zr2")] == pytest.approx(1.0, rel=1e-10)
    assert G[o("theta"), i("zr1")] + G[o("theta"), i("zr2")] == pytest.approx(0.0, abs=1e-10)
    # raising the front road by dz pitches the nose up by dz/(L1+L2)
    assert G[o("theta"), i("zr1")] == pytest.approx(-1 / (sport["L1"] + sport["L2"]), rel=1e-10)


def _total_com_height(p) -> float:
    """Height of the combined centre of mass: sprung at H, unsprung at their axles rho_i."""
    mass = p["m"] + p["m1"] + p["m2"]
    return (p["m"] * p["H"] + p["m1"] * p["rho1"] + p["m2"] * p["rho2"]) / mass


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("name", ["conventional", "hybrid"])
def test_tyred_steady_load_transfer_is_whole_machine(sport, name, seed):
    """Issue 11: every body's d'Alembert force at its own height, dR2/dFt2 = H_total/(L1+L2)."""
    from tests._family_points import linear_point

    if seed == 0:
        p = dict(sport)
    else:
        p = {str(k): float(v) for k, v in linear_point(np.random.default_rng(seed)).items()}
    ss = linearize(icsus.model(name, wheels="tyred"), p)
    G = ss.static_gain()
    o, i = ss.output_names.index, ss.input_names.index
    want = _total_com_height(p) / (p["L1"] + p["L2"])
    assert G[o("load_transfer"), i("Ft2")] == pytest.approx(want, rel=1e-10)
    # braking moves the same share forward; the sprung-mass-only H/(L1+L2) is wrong by m_i (H - rho_i)
    assert G[o("load_transfer"), i("Fb1")] == pytest.approx(-want, rel=1e-10)
    assert not np.isclose(want, p["H"] / (p["L1"] + p["L2"]), rtol=1e-2)
    if seed == 0:  # sport: about 620 N at Ft2 = 1360 N, not the 687 N of the sprung mass alone
        assert 1360.0 * want == pytest.approx(619.85, rel=1e-4)


def test_interconnected_has_a_rigid_pitch_mode(sport):
    ss = linearize("interconnected", sport)
    poles = np.sort(np.abs(ss.poles()))
    assert poles[0] < 1e-8 and poles[1] < 1e-8
    with pytest.raises(IcsusError, match="rigid-body"):
        ss.static_gain()
    with pytest.raises(IcsusError, match="pole"):
        frf(ss, sport, ["Ft2"], ["theta"], [0.0])
    # theta/Ft2 = (M/I)/s^2: its magnitude falls 40 dB/decade and matches the moment arm exactly
    f = np.array([0.5, 5.0])
    h = frf(ss, sport, ["Ft2"], ["theta"], f)("theta", "Ft2")
    arm = -sport["H"] + sport["h2"] / sport["r2"] * sport["L2"]
    np.testing.assert_allclose(h, (arm / sport["I"]) / (2j * np.pi * f) ** 2, rtol=1e-12)
    # the interconnection spring makes no pitching moment, so the road cannot pitch the body
    r = frf(ss, sport, ["road"], ["theta", "y"], [1.0, 3.0], v=20.0)
    assert np.abs(r("theta", "road")).max() < 1e-12 * np.abs(r("y", "road")).max()


def test_road_delay(sport):
    """'road' = zr1 + exp(-s*wb/v)*zr2; in phase (v None) equals the sum of the wheel FRFs."""
    f = np.geomspace(0.2, 15, 25)
    ss = linearize("conventional", sport)
    one = frf(ss, sport, ["zr1", "zr2", "road"], ["y", "theta", "R1"], f, v=15.0)
    wb = sport["L1"] + sport["L2"]
    delay = np.exp(-2j * np.pi * f * wb / 15.0)
    for o in ("y", "theta", "R1"):
        np.testing.assert_allclose(
            one(o, "road"), one(o, "zr1") + delay * one(o, "zr2"), rtol=1e-12
        )
    inphase = frf(ss, sport, ["road"], ["theta"], f)
    np.testing.assert_allclose(
        inphase("theta", "road"), one("theta", "zr1") + one("theta", "zr2"), rtol=1e-10, atol=1e-14
    )


def test_frf_matches_simulated_harmonic(sport):
    """Steady sinusoidal response of a simulation equals |H| at that frequency."""
    from icsus.engine.simulate import simulate
    from icsus.inputs.maneuvers import maneuver

    f0, A = 2.0, 0.005
    res = simulate(
        "hybrid",
        sport,
        maneuver("harmonic", target="road", amplitude=A, frequency=f0),
        duration=12.0,
        dt=1e-3,
        rtol=1e-11,
        atol=1e-13,
    )
    h = frf("hybrid", sport, ["road"], ["y"], [f0])("y", "road")[0]
    late = res.t >= 8.0
    t, y = res.t[late], res.y[late] - res.x0[0]
    basis = np.column_stack([np.sin(2 * np.pi * f0 * t), np.cos(2 * np.pi * f0 * t)])
    a, b = np.linalg.lstsq(basis, y, rcond=None)[0]
    # y = A*(Re H sin + Im H cos) for the input A*sin(w t)
    assert complex(a, b) / A == pytest.approx(h, rel=1e-5)


def test_linearize_matches_derivative_at_other_point(sport):
    ss0 = linearize("hybrid", sport)
    x1 = ss0.x0 + np.array([0.01, 0.02, 0.0, 0.0])
    ss1 = linearize("hybrid", sport, x0=x1, u0={"Ft2": 500.0})
    np.testing.assert_allclose(ss1.A, ss0.A, rtol=1e-12)  # linear kinematics: A is constant
    assert ss1.u0[ss1.input_names.index("Ft2")] == 500.0


def test_to_control_and_bode(sport, tmp_path):
    import control

    ss = linearize("conventional", sport)
    sys = to_control(ss)
    g = ss.static_gain()  # round-off zeros are compared against the largest gain
    np.testing.assert_allclose(control.dcgain(sys), g, rtol=1e-9, atol=1e-10 * np.abs(g).max())
    r = frf(ss, sport, ["road", "Ft2"], ["y", "theta", "R1"], np.geomspace(0.1, 20, 50), v=20.0)
    p = bode_plot(r, tmp_path / "bode.png", phase=True)
    assert p.read_bytes()[:4] == b"\x89PNG"
    assert r.table()[0]["unit"] == "m/m"


def test_frf_errors(sport):
    with pytest.raises(IcsusError, match="no input 'zr9'"):
        frf("hybrid", sport, ["zr9"], ["y"], [1.0])
    with pytest.raises(IcsusError, match="no output 'q'"):
        frf("hybrid", sport, ["road"], ["q"], [1.0])
    with pytest.raises(IcsusError, match="f_hz"):
        frf("hybrid", sport, ["road"], ["y"], [np.nan])
    with pytest.raises(IcsusError, match="v="):
        frf("hybrid", sport, ["road"], ["y"], [1.0], v=-3)


def test_frf_cli(capsys, tmp_path):
    import json

    from icsus.cli import main

    rc = main(["frf", "--model", "conventional", "--v", "20", "--json", "--out", str(tmp_path)])
    out = capsys.readouterr()
    assert rc == 0
    peaks = json.loads(out.out)["peaks"]
    assert {p["output"] for p in peaks} == {"y", "theta", "R1", "R2"}
    assert (tmp_path / "bode.png").exists() and (tmp_path / "frf.csv").exists()
    assert main(["frf", "--model", "conventional", "--fmin", "-1"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
