"""Cross-route agreement: one variant through every route gives one number.

The routes from a parameter set to a metric are ``simulate`` with ``--set`` (``ParameterSet
.with_values``), the batched sweep (exact discretization where it applies, mapped CVODES, the
compiled batch on the exact models), the
Dask worker's evaluation of a sweep definition, and sensitivity's nominal value. They must agree
to 1e-6 relative for each manoeuvre (traction step, braking with a non-default ramp, a bump and
a road with non-default settings), each layout, both kinematics, and varied parameters that
include derived geometry (alpha1, l2: r_i = l_i cos alpha_i and the exact model's pivots) as well
as plain ones. The distributed route gives the same bits as the in-process one.

The last tests make a new manoeuvre setting or derived parameter that one route forgets fail:
every setting must reach the sweep digest and come back from the definition the workers read;
every derived default must be derived again per variant exactly as ``--set`` derives it.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import icsus
from icsus import params as PR
from icsus.analysis import distributed as D
from icsus.analysis import sweep as SW
from icsus.analysis.sensitivity import sensitivity
from icsus.engine import trajectory as TR
from icsus.engine.simulate import simulate
from icsus.errors import EquilibriumError, ManeuverError, ParameterError
from icsus.inputs import maneuvers as MV
from icsus.inputs import metrics as MT

PS = icsus.builtin("sport")
RTOL = 1e-6
#: the same CVODES tolerance on both sides, tight enough that integration error is below RTOL
TOL = 1e-11
FORCE_METRICS = ["final_y", "peak_abs_theta", "min_R1", "min_R2", "max_load_transfer"]
ROAD_METRICS = ["peak_abs_y", "min_R1", "min_R2", "rms_wk_accel"]

#: manoeuvre -> (settings, duration s, samples, metrics)
CASES = {
    "traction-step": ({}, 1.0, 101, FORCE_METRICS),
    "braking": ({"ramp": 0.2}, 1.0, 101, FORCE_METRICS),
    "bump": ({"height": 0.03, "v": 12.0, "t_on": 0.05}, 0.6, 601, ROAD_METRICS),
    "road": ({"cls": "E", "v": 25.0, "seed": 3}, 0.3, 301, ROAD_METRICS),
}
#: varied names and two variants: derived geometry and plain parameters
VARIED = {
    "conventional": (["alpha1", "l2", "c1"], [[math.radians(16), 0.58, 9e3], [0.14, 0.64, 12e3]]),
    "hybrid": (["alpha1", "l2", "k"], [[math.radians(12), 0.62, 50e3], [0.12, 0.55, 80e3]]),
}


#: the chain drive: a chain set with its sprocket geometry varied (the traction step loads it)
CHAIN = icsus.builtin("sport-chain")
#: the fork models' set: the gsxr1000 with the chain set's sprockets (every name a fork model takes)
FORK_SET = icsus.builtin("gsxr1000").with_values(**{k: CHAIN[k] for k in PR.SPROCKET_NAMES})
VARIED_CHAIN = (["xs2", "zs2", "rs1"], [[0.05, 0.01, 0.04], [0.09, -0.01, 0.05]])


def _simulated(model, name, settings, duration, n, names, row, base=PS):
    """The ``simulate --set`` route: the parameter set with the values given as --set gives them."""
    ps = base.with_values(**dict(zip(names, row, strict=True)))
    run = simulate(
        model,
        ps,
        icsus.maneuver(name, **settings),
        duration=duration,
        n_samples=n,
        rtol=TOL,
        atol=TOL,
    )
    return run.summary()["metrics"]


def _matrix_case(layout, kinematics, name, base=PS, varied=None):
    settings, duration, n, metrics = CASES[name]
    m = icsus.model(layout, kinematics)
    man = MV.maneuver(name, duration=duration, n_samples=n, settings=settings)
    names, rows = varied or VARIED[layout]
    if kinematics == "exact" and varied is None:
        assert "alpha1" not in m.parameter_names  # reaches the model through the pivots
    vals = np.array(rows)
    PS = base  # noqa: N806 -- every route below starts from this set
    routes = {
        "integrate": SW.evaluate(m, PS, names, vals, man, metrics, method="integrate", tol=TOL)
    }
    affine = SW.is_affine(m, SW.variant_parameters(m, man, PS, names, vals))
    if affine and not man.is_road:  # exact for steps and ramps on the grid
        routes["discrete"] = SW.evaluate(m, PS, names, vals, man, metrics, method="discrete")
    if not affine:  # the compiled batch (CVODES where it does not apply)
        routes["compiled"] = SW.evaluate(
            m, PS, names, vals, man, metrics, method="compiled", tol=TOL
        )
    defn = D.definition(m, PS, names, vals, man, metrics, method="integrate")
    in_process = SW.evaluate(m, PS, names, vals, man, metrics, method="integrate")
    np.testing.assert_array_equal(D.evaluate_rows(defn, vals), in_process)  # same bits
    for i, row in enumerate(rows):
        want = _simulated(m, name, settings, duration, n, names, row, base)
        for route, got in routes.items():
            for j, metric in enumerate(metrics):
                assert got[i, j] == pytest.approx(want[metric], rel=RTOL, abs=1e-9), (
                    route,
                    metric,
                    row,
                )
    # sensitivity's nominal value is the metric at the base set
    metric = metrics[1]
    nominal = sensitivity(m, PS, man, metric, names[-1:], tol=TOL).value
    nominal_run = _simulated(m, name, settings, duration, n, [], [], base)
    assert nominal == pytest.approx(nominal_run[metric], rel=RTOL)


#: the fast corner: every manoeuvre on one layout, the force manoeuvres on the other, one exact
FAST = [
    *[("conventional", "linear", n) for n in CASES],
    ("hybrid", "linear", "traction-step"),
    ("hybrid", "linear", "braking"),
    ("hybrid", "exact", "traction-step"),
]
SLOW = [
    (layout, kin, n)
    for layout in VARIED
    for kin in ("linear", "exact")
    for n in CASES
    if (layout, kin, n) not in FAST
]


@pytest.mark.parametrize(("layout", "kinematics", "name"), FAST)
def test_routes_agree(layout, kinematics, name):
    _matrix_case(layout, kinematics, name)


@pytest.mark.slow
@pytest.mark.parametrize(("layout", "kinematics", "name"), SLOW)
def test_routes_agree_slow(layout, kinematics, name):
    _matrix_case(layout, kinematics, name)


@pytest.mark.parametrize("kinematics", ["linear", "exact"])
def test_routes_agree_on_a_chain_set(kinematics):
    """The chain drive through every route, its sprocket geometry varied like any parameter."""
    assert CHAIN.drive == "chain"
    _matrix_case("conventional", kinematics, "traction-step", CHAIN, VARIED_CHAIN)


def test_cli_drive_reaches_simulate_and_sweep(tmp_path, capsys):
    """``--drive shaft`` on the chain set is the set with the shaft values, on every route; a
    sweep over a sprocket key equals ``simulate --set`` of it."""
    import json

    import xarray as xr

    from icsus.cli import main

    common = ["--model", "conventional", "--maneuver", "traction-step", "--duration", "1"]
    common += ["--params", "sport-chain"]

    def simulated(*extra):
        assert main(["simulate", *common, *extra, "--json"]) == 0
        return json.loads(capsys.readouterr().out)["metrics"]["peak_abs_theta"]

    shaft = CHAIN.with_values(**PR.SHAFT_VALUES)
    m = icsus.model("conventional")
    man = icsus.maneuver("traction-step")
    want = simulate(m, shaft, man, duration=1.0).summary()["metrics"]["peak_abs_theta"]
    assert simulated("--drive", "shaft") == pytest.approx(want, rel=1e-9)
    assert abs(simulated() / want - 1) > 1e-3  # the chain changes it
    rc = main(
        ["sweep", *common, "--samples", "1001", "--vary", "xs2=0.05:0.05:1", "--drive", "chain"]
        + ["--metric", "peak_abs_theta", "--method", "integrate"]
        + ["--out", str(tmp_path / "s.nc"), "--quiet"]
    )
    assert rc == 0
    swept = float(xr.open_dataset(tmp_path / "s.nc")["peak_abs_theta"].values.ravel()[0])
    assert swept == pytest.approx(simulated("--set", "xs2=0.05"), rel=1e-6)
    capsys.readouterr()
    rc = main(
        ["sweep", *common, "--vary", "xs2=0.05:0.06:2", "--drive", "shaft", "--quiet"]
        + ["--metric", "peak_abs_theta", "--out", str(tmp_path / "t.nc")]
    )
    assert rc == 2  # the shaft drive takes no sprocket geometry: --vary refuses it like --set
    assert "shaft drive, which does not use the sprocket" in capsys.readouterr().err


def test_no_equilibrium_is_refused_by_every_route():
    """alpha1 away from the sport value breaks the interconnected layout's pitch-free stance
    (d2 is not re-derived): simulate refuses with the residual moment, the sweep gives NaN."""
    m = icsus.model("interconnected")
    man = MV.maneuver("traction-step", duration=0.5, n_samples=51)
    got = SW.evaluate(m, PS, ["alpha1"], np.array([[0.2], [PS["alpha1"]]]), man, ["final_y"])
    assert np.isnan(got[0, 0]) and np.isfinite(got[1, 0])
    with pytest.raises(EquilibriumError, match="residual pitching moment"):
        simulate(m, PS.with_values(alpha1=0.2), icsus.maneuver("traction-step"), duration=0.5)


def test_cli_set_equals_sweep_over_alpha1_and_l2(tmp_path, capsys):
    """The command lines: ``simulate --set`` and ``sweep --vary`` over alpha1 and l2."""
    import json

    import xarray as xr

    from icsus.cli import main

    common = ["--model", "conventional", "--maneuver", "traction-step", "--duration", "1"]
    rc = main(
        ["sweep", *common, "--samples", "1001", "--vary", "alpha1=16 deg:16 deg:1"]
        + ["--vary", "l2=0.62:0.62:1", "--metric", "peak_abs_theta", "--method", "integrate"]
        + ["--out", str(tmp_path / "s.nc"), "--quiet"]
    )
    assert rc == 0
    swept = float(xr.open_dataset(tmp_path / "s.nc")["peak_abs_theta"].values.ravel()[0])
    rc = main(["simulate", *common, "--set", "alpha1=16 deg", "--set", "l2=0.62", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    # simulate's default tolerances (rtol 1e-8) against the sweep's CVODES at 1e-10
    assert swept == pytest.approx(out["metrics"]["peak_abs_theta"], rel=1e-6)


@pytest.mark.slow
def test_dask_sweep_of_a_non_default_road_equals_the_in_process_sweep(tmp_path):
    """``--setting cls=E --setting v=25`` reaches the Dask workers (they ran class C before)."""
    m = icsus.model("conventional")
    man = MV.maneuver("road", duration=0.5, settings={"cls": "E", "v": "25"})
    varies = [SW.parse_vary("c1=8e3:12e3:3")]
    local = SW.sweep(m, PS, varies, man, ["rms_wk_accel", "min_R1"])
    dask = D.sweep(
        m, PS, varies, man, ["rms_wk_accel", "min_R1"], store=tmp_path / "s.zarr", n_workers=1
    )
    for k in ("rms_wk_accel", "min_R1"):
        np.testing.assert_array_equal(dask[k].values, local[k].values)
    default = SW.sweep(m, PS, varies, MV.maneuver("road", duration=0.5), ["rms_wk_accel"])
    assert not np.allclose(default["rms_wk_accel"].values, local["rms_wk_accel"].values)


def _other_value(default):
    """A different, valid value of a setting (by its default's type)."""
    if isinstance(default, str):
        return "E" if default != "E" else "D"
    if isinstance(default, bool):
        return not default
    if isinstance(default, int):
        return default + 1
    if default is None:
        return 1234.5
    return 0.5 * default if default else 0.3


@pytest.mark.parametrize("name", list(MV.BATCH_MANEUVERS))
def test_every_setting_reaches_the_digest_and_the_workers(name):
    """A setting the batch routes do not carry to the workers, or leave out of the digest, fails
    here; one they cannot honour must be refused, never dropped."""
    m = icsus.model("conventional")
    base = MV.maneuver(name, duration=0.5, n_samples=51)
    vals = np.array([[1.0e4]])
    digest = D.definition(m, PS, ["c1"], vals, base, ["min_R1"]).digest
    for f in dataclasses.fields(MV.MANEUVERS[name]):
        value = _other_value(f.default)
        try:
            man = MV.maneuver(name, duration=0.5, n_samples=51, settings={f.name: value})
        except ManeuverError as exc:
            assert "cannot be honoured" in str(exc) and f.name in str(exc)
            continue
        assert man.settings()[f.name] == value
        back = MV.from_description(D.definition(m, PS, ["c1"], vals, man, ["min_R1"])["maneuver"])
        assert back == man, f.name
        assert D.definition(m, PS, ["c1"], vals, man, ["min_R1"]).digest != digest, f.name
    for grid in ({"duration": 0.6, "n_samples": 51}, {"duration": 0.5, "n_samples": 61}):
        other = MV.maneuver(name, settings={}, **grid)
        assert D.definition(m, PS, ["c1"], vals, other, ["min_R1"]).digest != digest


def _all_derived():
    """The sport set with every derived default derived (none written out)."""
    values = {n: PS[n] for n in PS if n not in PR.derived_defaults()}
    return PR.load_params(overrides=values)


@pytest.mark.parametrize("derived", list(PR.derived_defaults()))
def test_every_derived_default_is_derived_again_per_variant(derived):
    """The batch pipeline derives each derived default from each of its inputs exactly as
    ``--set`` (``with_values``) does; a default only one of them derives fails here."""
    ps = _all_derived()
    assert ps.sources[derived].startswith("default:")
    for need in PR.derived_defaults()[derived]:
        value = ps[need] * 1.05 if ps[need] else 0.01
        cols = PR.variants(ps, [need], np.array([[value]]))
        assert cols[derived][0] == ps.with_values(**{need: value})[derived], need


def _monoshock_set(base):
    import tomllib
    from pathlib import Path

    doc = tomllib.loads((Path(__file__).parent / "data" / "gsxr1000_monoshock.toml").read_text())
    doc.pop("sources")
    return base.with_values(**doc)


def test_every_model_parameter_reaches_the_batch_vector():
    """Every parameter of every model (and the manoeuvre magnitude) varies its own entry."""
    man = MV.maneuver("braking", duration=0.5, n_samples=51)
    for key in icsus.catalogue():
        m = icsus.model(*key)
        names = [*m.parameter_names, *man.inputs]
        for n in names:
            base = CHAIN if n in PR.SPROCKET_NAMES else PS  # a shaft set takes no sprocket
            if key[0] == "monoshock":  # its rear linkage: the GSX-R1000's (test data)
                base = _monoshock_set(base)
            if "fork" in key[0]:  # a fork front end (and its rear): the gsxr1000 set
                base = FORK_SET
            vals = np.array([[base[n] * 1.01 + 1e-3]])
            P, A = TR.variant_vectors(m, man, base, [n], vals)
            full = np.concatenate([P[:, 0], A[:, 0]])
            assert full[names.index(n)] == vals[0, 0], (key, n)


def test_every_way_of_giving_a_value_refuses_it_in_the_same_words():
    """--set, --vary (sweep values and bounds), with_values and optimizer bounds."""
    want = "alpha1 = 1.6 rad is non-physical: it must satisfy |value| < 90 deg"
    m = icsus.model("conventional")
    man = MV.maneuver("traction-step", duration=0.5, n_samples=51)
    with pytest.raises(ParameterError, match=want.replace("|", r"\|")):
        PR.load_params(builtin="sport", overrides=["alpha1=1.6"])
    with pytest.raises(ParameterError, match=want.replace("|", r"\|")):
        PS.with_values(alpha1=1.6)
    with pytest.raises(ParameterError, match=want.replace("|", r"\|")):
        SW.evaluate(m, PS, ["alpha1"], np.array([[0.1], [1.6]]), man, ["final_y"])
    with pytest.raises(ParameterError, match=want.replace("|", r"\|")):
        SW.parse_vary("alpha1=0.1:1.6:3")
    from icsus.analysis.optimize import DesignVariable, Problem, optimize

    pb = Problem(
        model=m,
        params=PS,
        design=[DesignVariable("alpha1", 0.1, 1.6)],
        maneuvers=[man],
        objective="peak_abs_theta",
    )
    with pytest.raises(ParameterError, match=want.replace("|", r"\|")):
        optimize(pb)


def test_metric_table_is_the_one_of_every_route():
    """The sweep, sensitivity and the CLI read the metrics module's table (not a copy)."""
    from icsus.cli import batch_options

    assert SW.METRICS is MT.METRICS
    assert set(batch_options.metric_help().split(": ")[1].split(", ")) == set(MT.METRICS)
    run = simulate("conventional", PS, icsus.maneuver("braking"), duration=0.5, n_samples=51)
    assert set(run.summary()["metrics"]) == {k for k, v in MT.METRICS.items() if v[1] != "wk_rms"}


@pytest.mark.parametrize("kinematics", ["linear", "exact"])
def test_sensitivity_differentiates_through_the_derived_geometry(kinematics):
    """d metric / d alpha1 includes r1 = l1 cos alpha1 (linear) or the pivots (exact): it equals
    the central difference of the sweep, whose variants derive them again. On sport's linear
    idealization: the asymmetric dampers' switch at zero speed is a kink in alpha1 that a
    central difference straddles (1.4e-4 apart on the bounded set)."""
    ps = PR.linear_idealization(PS)
    m = icsus.model("conventional", kinematics)
    man = MV.maneuver("traction-step", duration=1.0, n_samples=101)
    grad = sensitivity(m, ps, man, "min_R1", ["alpha1"], tol=TOL).gradient["alpha1"]
    h = 1e-5
    a = ps["alpha1"]
    vals = np.array([[a - h], [a + h]])
    got = SW.evaluate(m, ps, ["alpha1"], vals, man, ["min_R1"], method="integrate", tol=TOL)
    assert grad == pytest.approx((got[1, 0] - got[0, 0]) / (2 * h), rel=1e-4)
    assert abs(grad) > 1.0  # the geometry matters: a forgotten derivation would show


def test_sensitivity_takes_the_one_manoeuvre_type():
    """``sensitivity(..., icsus.maneuver("braking"))`` (it failed with AttributeError 'driven'):
    the manoeuvre goes on the batch routes' default grid with its settings kept."""
    m = icsus.model("conventional")
    man = icsus.maneuver("braking", ramp=0.2)
    got = sensitivity(m, PS, man, "peak_abs_theta", ["c1"])
    grid = TR.batch(man)
    assert (grid.duration, grid.n_samples, grid.ramp_s) == (20.0, 2001, 0.2)
    want = SW.evaluate(m, PS, ["c1"], np.array([[PS["c1"]]]), grid, ["peak_abs_theta"])
    assert got.value == pytest.approx(want[0, 0], rel=RTOL)
