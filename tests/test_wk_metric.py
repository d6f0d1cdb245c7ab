"""rms_wk_accel: the Wk filter realization, AD through CVODES vs finite differences (tests only),
batched sweeps vs single CVODES runs, the digital filter of icsus.inputs.comfort, and error cases."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

import icsus
from icsus.analysis import sweep as SW
from icsus.analysis.sensitivity import sensitivity
from icsus.cli import main
from icsus.engine import trajectory as TR
from icsus.engine.simulate import simulate
from icsus.errors import ManeuverError, ParameterError
from icsus.inputs import comfort
from icsus.inputs import maneuvers as MV
from icsus.inputs import metrics as MT
from icsus.inputs.maneuvers import InputSignals
from icsus.inputs.maneuvers import Maneuver as SignalManeuver
from icsus.inputs.maneuvers import maneuver as signal_maneuver
from icsus.params import builtin, linear_idealization

# the metric's routes (discrete, CVODES, AD) compared on the linear model: sport's asymmetric
# dampers switch law at zero speed (no smooth sensitivity there) and its end stops make the model
# non-affine (no discrete route); the bounded laws have their own checks (tests/test_bounded.py)
PS = linear_idealization(builtin("sport"))
SPORT = builtin("sport")  # the CLI's default set, end stops and asymmetric dampers included
ROAD = {"cls": "C", "v": 20}
ROAD_METRICS = list(MT.METRICS)


def test_filter_realization_matches_weighting_response():
    A, B, C = MT.wk_realization()
    f = np.array([0.1, 0.5, 1.0, 2.0, 4.0, 8.0, 12.5, 31.5, 80.0, 250.0])
    got = np.array([C @ np.linalg.solve(2j * np.pi * fi * np.eye(A.shape[0]) - A, B) for fi in f])
    want = comfort.weighting_response(f, "Wk")
    np.testing.assert_allclose(got, want, rtol=1e-10)
    assert np.all(np.linalg.eigvals(A).real < 0)


@pytest.fixture(scope="module")
def road_run():
    m = icsus.model("conventional")
    M = MV.maneuver("road", duration=5.0, settings=ROAD)
    S = TR.simulate_signals(m, M, *TR.split_values(m, M, PS), tol=1e-11, base=PS)
    return m, M, S


def test_metric_matches_digital_filter_and_simulate(road_run):
    m, M, S = road_run
    got = MT.metric_values(S, ["rms_wk_accel"], M)[0]
    res = simulate(m, PS, signal_maneuver("road", **ROAD), duration=5.0)
    # one definition: icsus.engine.simulate integrates the same analog Wk filter with the model
    assert got == pytest.approx(res.wk_rms, rel=1e-6)
    assert res.summary()["metrics"]["rms_wk_accel"] == res.wk_rms
    # comfort.weighted_rms on the 1 kHz yddot: the bilinear digital filter deviates from the
    # analog |W| by < 0.07 % up to 20 Hz (comfort docstring)
    assert res.wk_rms == pytest.approx(comfort.weighted_rms(res.yddot, 1000.0, "Wk", 1.0), rel=1e-3)
    assert M.discard_s == 1.0  # the default mirrors icsus.engine.simulate
    # the engine's heave acceleration is simulate's
    np.testing.assert_allclose(S[MT.SIGNALS.index("y")], res.y, atol=1e-8)


def test_digital_filter_converges_to_the_augmented_filter():
    """At 4 kHz the bilinear filter's error (~ (f/fs)^2) is 16x smaller than at 1 kHz."""
    m = icsus.model("conventional")
    M = MV.maneuver("road", duration=2.0, n_samples=8001, settings=ROAD, discard_s=0.0)
    S = TR.simulate_signals(m, M, *TR.split_values(m, M, PS), tol=1e-11, base=PS)
    got = MT.metric_values(S, ["rms_wk_accel"], M)[0]
    res = simulate(m, PS, signal_maneuver("road", **ROAD), duration=2.0, n_samples=8001)
    a = comfort.weighted_rms(res.yddot, 4000.0, "Wk", 0.0)
    assert got == pytest.approx(a, rel=1e-4)


def _rms(m, M, params):
    # base=params: the road is prepared from the set (its contact patches), as every route does
    S = TR.simulate_signals(m, M, *TR.split_values(m, M, params), tol=1e-12, base=params)
    return MT.metric_values(S, ["rms_wk_accel"], M)[0]


@pytest.mark.matrix(keep=1)
@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "wrt"), [("conventional", ["c1", "k2"]), ("interconnected", ["c"])]
)
def test_ad_gradient_matches_central_differences(name, wrt):
    m = icsus.model(name)
    # 1 s of class C at 20 m/s: 20 m of road, some 14 wheelbases, its 800 spline knots each a
    # kink of the road rate; the claim (AD = central differences) does not depend on the
    # length, and each of the five runs is at tol 1e-12 (some 50,000 CVODES steps)
    M = MV.maneuver("road", duration=1.0, settings=ROAD)
    s = sensitivity(m, PS, M, "rms_wk_accel", wrt)
    assert s.value == pytest.approx(_rms(m, M, PS), rel=1e-8)
    for n in wrt:
        h = 1e-4 * abs(PS[n])
        up = _rms(m, M, PS.with_values(**{n: PS[n] + h}))
        dn = _rms(m, M, PS.with_values(**{n: PS[n] - h}))
        assert s.gradient[n] == pytest.approx((up - dn) / (2 * h), rel=1e-5), n


def test_bump_forward_and_adjoint_agree():
    m = icsus.model("hybrid")
    M = MV.maneuver("bump", duration=2.0, settings={"height": 0.03, "v": 15})
    a = sensitivity(m, PS, M, "rms_wk_accel", ["k1", "c2", "m"])
    f = sensitivity(m, PS, M, "rms_wk_accel", ["k1", "c2", "m"], mode="forward")
    for n in a.gradient:
        assert a.gradient[n] == pytest.approx(f.gradient[n], rel=1e-6)
    assert a.value > 0


@dataclasses.dataclass(frozen=True)
class Held(SignalManeuver):
    """The signals of ``inner`` sampled at ``t`` and held first-order in between (CasADi linear
    interpolant): what the discrete sweep sees, given to CVODES."""

    name = "road"  # stands in for the road it holds (the batch routes know a road by name)
    inner: SignalManeuver | None = None
    t: tuple = ()

    def prepare(self, params, duration):
        sig = self.inner.prepare(params, duration)
        t = np.array(self.t)
        u = sig(t)
        T = ca.MX.sym("t")
        rows = [ca.interpolant(f"held_{k}", "linear", [t], u[k])(T) for k in sig.names]
        fn = ca.Function("u_of_t", [T], [ca.vertcat(*rows)])
        return InputSignals(sig.names, fn, sig.breakpoints, "held " + sig.description)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["conventional", "interconnected"])
def test_discrete_sweep_equals_cvodes_with_the_same_held_signals(name):
    m = icsus.model(name)
    M = MV.maneuver("road", duration=3.0, settings=ROAD)
    names = ["c1", "k2"] if name == "conventional" else ["c", "k"]
    vals = np.array([PS[n] for n in names]) * np.array([[1.0, 1.0], [0.8, 1.2]])
    got = SW.evaluate(m, PS, names, vals, M, ROAD_METRICS, method="discrete")
    held = Held(inner=M, t=tuple(M.time())).on_grid(M.duration, M.n_samples, M.discard_s)
    for i in range(vals.shape[0]):
        params = PS.with_values(**dict(zip(names, vals[i], strict=True)))
        S = TR.simulate_signals(m, held, *TR.split_values(m, held, params), tol=1e-12, base=params)
        want = MT.metric_values(S, ROAD_METRICS, held)
        # theta of the interconnected layout is round-off (the road does not drive its pitch)
        keep = [j for j, k in enumerate(ROAD_METRICS) if abs(want[j]) > 1e-9]
        np.testing.assert_allclose(got[i, keep], want[keep], rtol=1e-6)
    # against the exact (spline) road signals: the documented first-order-hold error
    exact = SW.evaluate(m, PS, names, vals, M, ["rms_wk_accel"], method="integrate")
    np.testing.assert_allclose(got[:, -1], exact[:, 0], rtol=3e-3)


def test_integrate_sweep_equals_single_runs():
    m = icsus.model("hybrid")
    M = MV.maneuver("bump", duration=1.5, settings={"v": 12})
    vals = np.array([[9e3], [1.4e4]])
    got = SW.evaluate(m, PS, ["c1"], vals, M, ROAD_METRICS, method="integrate", tol=1e-11)
    for i in range(vals.shape[0]):
        p, a = TR.split_values(m, M, PS.with_values(c1=vals[i, 0]))
        S = TR.simulate_signals(m, M, p, a, tol=1e-11)
        np.testing.assert_allclose(got[i], MT.metric_values(S, ROAD_METRICS, M), rtol=1e-6)


def test_error_cases(capsys):
    m = icsus.model("conventional")
    brake = MV.maneuver("braking", duration=1.0)
    with pytest.raises(ParameterError, match="rms_wk_accel.*road manoeuvre.*braking"):
        sensitivity(m, PS, brake, "rms_wk_accel")
    step = MV.maneuver("traction-step")
    with pytest.raises(ParameterError, match="rms_wk_accel.*traction-step"):
        SW.evaluate(m, PS, ["c1"], np.array([[1e4]]), step, ["rms_wk_accel"])
    with pytest.raises(ManeuverError, match="unknown setting 'foo'"):
        MV.maneuver("road", settings={"foo": 1})
    with pytest.raises(ManeuverError, match="braking: unknown setting 'v'"):
        MV.maneuver("braking", settings={"v": 1})
    with pytest.raises(ManeuverError, match="rear_fraction=0.2 cannot be honoured"):
        TR.batch(MV.maneuver("braking", settings={"rear_fraction": 0.2}))
    with pytest.raises(ManeuverError, match="discard_s"):
        MV.maneuver("road", duration=2.0, discard_s=2.0)
    road = MV.maneuver("road", duration=2.0)
    with pytest.raises(ParameterError, match="L1 cannot be varied"):
        sensitivity(m, PS, road, "rms_wk_accel", ["L1"])
    with pytest.raises(ManeuverError, match="thesis-as-printed"):
        sensitivity(icsus.model("thesis-as-printed"), PS, road, "rms_wk_accel", ["k"])
    rc = main(
        [
            "sensitivity",
            "--model",
            "conventional",
            "--maneuver",
            "braking",
            "--metric",
            "rms_wk_accel",
        ]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "rms_wk_accel" in err[0] and "braking" in err[0]


@pytest.mark.slow
def test_cli_sweep_and_sensitivity_road(tmp_path, capsys):
    out = tmp_path / "c1.nc"
    args = ["--model", "conventional", "--maneuver", "road", "--setting", "cls=C"]
    args += ["--setting", "v=20", "--duration", "2"]
    rc = main(
        ["sweep", *args, "--vary", "c1=8e3:12e3:2", "--metric", "rms_wk_accel"]
        + ["--out", str(out), "--quiet"]
    )
    assert rc == 0 and out.exists()
    import xarray as xr

    ds = xr.open_dataset(out)
    want = SW.evaluate(
        icsus.model("conventional"),
        SPORT,
        ["c1"],
        np.array([[8e3], [12e3]]),
        MV.maneuver("road", duration=2.0, settings=ROAD),
        ["rms_wk_accel"],
    )
    np.testing.assert_allclose(ds["rms_wk_accel"].values, want[:, 0], rtol=1e-12)
    assert '"cls": "C"' in ds.attrs["maneuver_settings"]
    ds.close()
    rc = main(["sensitivity", *args, "--metric", "rms_wk_accel", "--wrt", "c1", "--json"])
    assert rc == 0
    import json

    got = json.loads(capsys.readouterr().out)
    m = icsus.model("conventional")
    assert got["value"] == pytest.approx(
        _rms(m, MV.maneuver("road", duration=2.0, settings=ROAD), SPORT)
    )
    assert got["gradient"]["c1"] > 0.0  # more front damping, harsher ride on a rough road
