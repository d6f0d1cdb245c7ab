"""Batched sweeps: exact discretization against CVODES single runs, dataset, netCDF, CLI errors."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import icsus
from icsus.analysis import sweep as SW
from icsus.cli import main
from icsus.engine import trajectory as TR
from icsus.errors import ManeuverError, ParameterError
from icsus.inputs import maneuvers as MV
from icsus.inputs import metrics as MT
from icsus.params import builtin, linear_idealization

PS = builtin("sport")
#: the set without its stops, asymmetry, knees and progression: where the linear models are affine
LI = linear_idealization(PS)
ALL = [n for n in MT.METRICS if MT.METRICS[n][1] != "wk_rms"]  # rms_wk_accel: road only


def test_batched_expm_matches_scipy():
    M = np.random.default_rng(0).normal(size=(30, 8, 8)) * 4
    want = scipy.linalg.expm(M)
    np.testing.assert_allclose(
        SW.batched_expm(M), want, rtol=1e-11, atol=1e-11 * np.abs(want).max()
    )


@pytest.mark.parametrize("name", ["hybrid", "interconnected", "conventional"])
@pytest.mark.parametrize("man", ["traction-step", "braking"])
def test_discrete_sweep_matches_cvodes_single_runs(name, man):
    m = icsus.model(name)
    M = MV.maneuver(man, duration=4.0, n_samples=401)
    names = ["c", "I", M.inputs[0]] if name != "conventional" else ["c1", "k2", "I"]
    rng = np.random.default_rng(1)
    vals = np.array([LI[n] for n in names]) * rng.uniform(0.7, 1.3, (4, 3))
    got = SW.evaluate(m, LI, names, vals, M, ALL, method="discrete")
    for i in range(vals.shape[0]):
        p, a = TR.split_values(m, M, LI.with_values(**dict(zip(names, vals[i], strict=True))))
        S = TR.simulate_signals(m, M, p, a, tol=1e-12)
        want = MT.metric_values(S, ALL)
        np.testing.assert_allclose(got[i], want, rtol=1e-6)


def test_ramp_not_on_grid_is_close_but_documented_approximation():
    m = icsus.model("hybrid")
    M = MV.maneuver("braking", duration=2.0, n_samples=201, ramp_s=0.255)
    got = SW.evaluate(m, PS, ["c1"], np.array([[PS["c1"]]]), M, ["peak_abs_theta"])
    S = TR.simulate_signals(m, M, *TR.split_values(m, M, PS), tol=1e-12)
    np.testing.assert_allclose(got[0], MT.metric_values(S, ["peak_abs_theta"]), rtol=1e-3)


def test_integrate_method_agrees_and_order_independent():
    m = icsus.model("hybrid")
    M = MV.maneuver("traction-step", duration=3.0, n_samples=301)
    vals = np.array([[1.5e5, 9e3], [2.0e5, 1.2e4], [1.0e5, 7e3]])
    a = SW.evaluate(m, PS, ["k1", "c1"], vals, M, ALL, method="integrate", tol=1e-11)
    b = SW.evaluate(m, PS, ["k1", "c1"], vals[::-1], M, ALL, chunk=1)[::-1]
    np.testing.assert_allclose(a, b, rtol=1e-6)


def test_no_equilibrium_variants_are_nan():
    m = icsus.model("interconnected")
    M = MV.maneuver("traction-step", duration=1.0, n_samples=101)
    vals = np.array([[PS["d1"]], [PS["d1"] * 1.1]])
    r = SW.evaluate(m, PS, ["d1"], vals, M, ["final_y"])
    assert np.isfinite(r[0, 0]) and np.isnan(r[1, 0])


def test_sweep_dataset_and_netcdf_roundtrip(tmp_path):
    xr = pytest.importorskip("xarray")
    m = icsus.model("hybrid")
    M = MV.maneuver("braking", duration=2.0, n_samples=201)
    varies = [SW.parse_vary("k1=1e5:3e5:3"), SW.parse_vary("c1=5 N*s/mm:15e3:2")]
    ds = SW.sweep(m, PS, varies, M, ["peak_abs_theta", "min_R2"])
    assert ds["peak_abs_theta"].dims == ("k1", "c1") and ds["peak_abs_theta"].shape == (3, 2)
    np.testing.assert_allclose(ds.c1.values, [5000.0, 15000.0])
    out = tmp_path / "s.nc"
    SW.save_dataset(ds, out)
    back = xr.open_dataset(out, engine=SW.netcdf_engine())
    np.testing.assert_array_equal(back["min_R2"].values, ds["min_R2"].values)
    assert back.attrs["model"] == "hybrid"
    assert [p.name for p in tmp_path.iterdir()] == ["s.nc"]  # no temporary left behind


@pytest.mark.parametrize("bad", ["k1", "k1=1:2", "k1=a:2:3", "=1:2:3", "k1=1:2:3:cubic"])
def test_parse_vary_rejects(bad):
    with pytest.raises(ParameterError):
        SW.parse_vary(bad)


def test_api_rejects_unknown_names():
    m = icsus.model("hybrid")
    M = MV.maneuver("traction-step")
    with pytest.raises(ParameterError, match="unknown metric"):
        SW.evaluate(m, PS, ["k1"], np.ones((1, 1)), M, ["nope"])
    with pytest.raises(ParameterError, match="unknown parameter"):
        SW.evaluate(m, PS, ["kk"], np.ones((1, 1)), M, ["final_y"])
    with pytest.raises(ManeuverError):
        MV.maneuver("wheelie")


def _one_line_exit2(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error" in err
    return err


def test_cli_sweep_errors_exit_2(capsys, tmp_path):
    base = [
        "sweep",
        "--model",
        "hybrid",
        "--maneuver",
        "braking",
        "--quiet",
        "--out",
        str(tmp_path / "x.nc"),
    ]
    assert "bad --vary" in _one_line_exit2(
        capsys, [*base, "--vary", "k1=1:2", "--metric", "min_R2"]
    )
    assert "unknown metric" in _one_line_exit2(
        capsys, [*base, "--vary", "k1=1:2:3", "--metric", "x"]
    )
    assert "unknown parameter" in _one_line_exit2(
        capsys, [*base, "--vary", "q=1:2:3", "--metric", "min_R2"]
    )
    assert not (tmp_path / "x.nc").exists()


def test_cli_sweep_writes_file(tmp_path, capsys):
    out = tmp_path / "k.nc"
    argv = [
        "sweep",
        "--model",
        "hybrid",
        "--maneuver",
        "traction-step",
        "--duration",
        "1",
        "--samples",
        "101",
    ]
    argv += ["--vary", "k1=1e5:2e5:3", "--metric", "peak_abs_theta", "--out", str(out), "--quiet"]
    assert main(argv) == 0
    assert out.exists()


@pytest.mark.parametrize("man", ["traction-step", "braking"])
def test_engine_manoeuvres_match_icsus_simulate(man):
    # the batch engine's step/ramp description reproduces icsus.engine.simulate's default manoeuvres
    from icsus.engine.simulate import simulate
    from icsus.inputs.maneuvers import maneuver

    m = icsus.model("hybrid")
    ps = PS.with_values(Fb1=1500.0)
    M = MV.maneuver(man, duration=3.0, n_samples=301)
    theirs = maneuver(man, force=1500.0) if man == "braking" else maneuver(man)
    r = simulate(m, ps, theirs, duration=3.0, n_samples=301, rtol=1e-11, atol=1e-13)
    got = SW.evaluate(m, ps, ["c1"], np.array([[ps["c1"]]]), M, ["peak_abs_theta", "min_R2"])[0]
    theta = r.states[:, r.state_names.index("theta")]
    R2 = r.outputs[:, r.output_names.index("R2")]
    np.testing.assert_allclose(got, [np.abs(theta).max(), R2.min()], rtol=1e-6)


@pytest.mark.parametrize(
    ("planted", "key"),
    [
        ({"kbump1": 1e6, "bump1": 0.002}, "kbump1"),  # a front bump stop 2 mm away
        ({"c1_rebound": LI["c1"] * 1.5}, "c1_rebound"),  # asymmetric front damper
        ({"blowoff2": 0.5, "v_knee2": 0.3}, "blowoff2"),
        ({"prog1": 2.0}, "prog1"),
    ],
)
def test_a_bounded_value_not_neutral_takes_compiled_and_discrete_refuses(planted, key):
    m = icsus.model("hybrid")
    M = MV.maneuver("braking", duration=1.0, n_samples=101)
    ps = LI.with_values(**planted)
    assert SW.route(m, M, ["final_y"], values=LI)["route"] == "discrete"
    assert SW.route(m, M, ["final_y"], values=ps)["route"] == "compiled"
    vals = np.array([[LI["k1"]]])
    with pytest.raises(icsus.ModelError, match=rf"^method 'discrete' needs .*: {key} = ") as e:
        SW.evaluate(m, ps, ["k1"], vals, M, ["final_y"], method="discrete")
    assert "\n" not in str(e.value)
    if key != "kbump1":  # a stop coefficient is > 0 when given: no neutral variant of it
        # one varied column departing in one variant of two decides it too
        base = LI.with_values(**{k: v for k, v in planted.items() if k != key})
        at = SW.variant_parameters(m, M, base, [key], np.array([[LI[key]], [planted[key]]]))
        assert not SW.is_affine(m, at)
    assert SW.is_affine(m, SW.variant_parameters(m, M, LI, ["k1"], np.array([[1e5], [2e5]])))


def test_discrete_route_at_neutral_values_equals_the_ideal_model():
    """The neutral substitution is exact: on the linear idealization the discrete route is the
    compiled route's answer (which runs the model with its stops and Piecewise dampers), and a
    stop planted far beyond the travel reached changes nothing but the route."""
    m = icsus.model("hybrid")
    M = MV.maneuver("braking", duration=2.0, n_samples=201)
    vals = np.array([[LI["k1"]], [LI["k1"] * 1.2]])
    disc = SW.evaluate(m, LI, ["k1"], vals, M, ALL, method="auto")
    far = LI.with_values(kbump1=1e6, bump1=0.5)  # 0.5 m from static: never reached
    comp = SW.evaluate(m, far, ["k1"], vals, M, ALL, method="auto", tol=1e-11)
    np.testing.assert_allclose(disc, comp, rtol=1e-6, atol=1e-9)


def test_the_exact_and_the_tyred_models_are_not_affine_even_at_neutral_values():
    for kin, wheels in (("exact", "rigid"), ("linear", "tyred")):
        m = icsus.model("hybrid", kin, wheels)
        at = SW.variant_parameters(m, MV.maneuver("braking"), LI, ["k1"], np.array([[1e5]]))
        assert not SW.is_affine(m, at)
