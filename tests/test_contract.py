"""One parameter contract: every way of giving a value (--set, TOML, JSON, --vary, --carpet,
with_values, optimizer bounds, manoeuvre settings) goes through the same checks in the same
words: keys the model or the drive does not use, duplicates, subnormal and non-finite values of
every parameter, sprockets that overlap (intersecting, not only nested), and the physical range
of speeds and road settings."""

from __future__ import annotations

import json

import numpy as np
import pytest

import icsus
from icsus.cli import main
from icsus.errors import IcsusError, ParameterError
from icsus.params import PARAMETER_SPECS, ParameterSet, load_params, variants

SPORT = icsus.builtin("sport")
CHAIN = icsus.builtin("sport-chain")


def _cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _one_line(err: str, *words: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


# --------------------------------------------------------------------------- keys not used


@pytest.mark.parametrize("key", ["xs2=0.05", "zs2=0.02", "rs1=0.04", "rs2=0.12"])
def test_sprocket_key_on_a_shaft_set_is_refused(capsys, key):
    """--set xs2=0.05 on the shaft-drive sport was applied and changed the traction response."""
    code, _, err = _cli(capsys, "modes", "--model", "interconnected", "--set", key)
    assert code == 2
    _one_line(err, f"--set {key.split('=')[0]}", "shaft drive", "--drive chain")


def test_sprocket_key_is_fine_on_a_chain_set_or_with_drive_chain(capsys):
    assert _cli(capsys, "modes", "--model", "conventional", "--params", "sport-chain",
                "--set", "xs2=0.06", "--quiet")[0] == 0  # fmt: skip
    assert _cli(capsys, "modes", "--model", "conventional", "--params", "sport-chain",
                "--drive", "shaft", "--set", "xs2=0.06")[0] == 2  # fmt: skip
    # the shaft values themselves change nothing and are accepted
    assert _cli(capsys, "modes", "--model", "conventional", "--set", "xs2=0", "--quiet")[0] == 0


def test_sweep_vary_of_a_sprocket_on_a_shaft_set_is_refused_before_computing(capsys):
    code, _, err = _cli(
        capsys, "sweep", "--model", "conventional", "--maneuver", "traction-step",
        "--vary", "xs2=0.05:0.06:2", "--metric", "min_R1", "--out", "never.nc",
    )  # fmt: skip
    assert code == 2
    _one_line(err, "xs2", "shaft drive")


def test_set_of_a_parameter_the_model_does_not_use_is_refused(capsys):
    """interconnected has one spring k: k1 would change nothing."""
    code, _, err = _cli(capsys, "modes", "--model", "interconnected", "--set", "k1=5e4")
    assert code == 2
    _one_line(err, "--set k1", "does not use k1")
    code, _, err = _cli(capsys, "modes", "--model", "conventional", "--set", "k=5e4")
    assert code == 2
    _one_line(err, "--set k", "does not use k")


def test_set_of_what_a_derived_parameter_comes_from_is_used(capsys):
    """The exact models have no alpha1, but their derived pivots come from it."""
    args = ["modes", "--model", "conventional", "--kinematics", "exact", "--quiet"]
    assert _cli(capsys, *args, "--set", "alpha1=0.2")[0] == 0
    assert _cli(capsys, *args, "--set", "L1=0.75")[0] == 0


@pytest.mark.parametrize("bad", ["bogus=1:2:3", "Ft2=1:2:3", "k=4e4:9e4:3"])
def test_carpet_refuses_what_the_model_does_not_use_naming_carpet(capsys, bad):
    """ride --carpet accepted a parameter the model does not use and printed identical rows."""
    code, _, err = _cli(
        capsys, "ride", "--model", "conventional", "--carpet", bad,
        "--carpet", "c1=5e3:2e4:3",
    )  # fmt: skip
    assert code == 2
    line = _one_line(err, "--carpet")
    assert "--vary" not in line


def test_carpet_syntax_errors_name_carpet(capsys):
    code, _, err = _cli(capsys, "ride", "--model", "hybrid", "--carpet", "k1=1:2",
                        "--carpet", "c1=5e3:2e4:3")  # fmt: skip
    assert code == 2 and "--vary" not in _one_line(err, "bad --carpet")


# --------------------------------------------------------------------------- duplicates


def test_json_duplicate_keys_are_refused_like_toml(tmp_path):
    j = tmp_path / "bike.json"
    j.write_text('{"m": 200.0, "k": 5e4, "m": 300.0}')
    with pytest.raises(ParameterError, match=r"bike.json: malformed JSON: duplicate key 'm'"):
        load_params(j)
    t = tmp_path / "bike.toml"
    t.write_text("m = 200.0\nm = 300.0\n")
    with pytest.raises(ParameterError, match="malformed TOML"):
        load_params(t)
    nested = tmp_path / "src.json"
    nested.write_text('{"m": 200.0, "sources": {"m": "a", "m": "b"}}')
    with pytest.raises(ParameterError, match="duplicate key 'm'"):
        load_params(nested)


def test_set_given_twice_is_refused(capsys):
    code, _, err = _cli(capsys, "modes", "--model", "conventional", "--set", "k1=5e4",
                        "--set", "k1=6e4")  # fmt: skip
    assert code == 2
    _one_line(err, "--set k1", "duplicate")


# --------------------------------------------------------------------------- values


@pytest.mark.parametrize("name", sorted(PARAMETER_SPECS))
def test_subnormal_values_are_refused_for_every_parameter(name):
    """k1 = 1e-320 was accepted: the subnormal check covered only the positive parameters."""
    for value in (1e-320, -1e-320):
        with pytest.raises(ParameterError, match=f"{name} = .* is subnormal") as err:
            ParameterSet({name: value})
        assert "\n" not in str(err.value)
    base = CHAIN if name in icsus.params.SPROCKET_NAMES else SPORT
    with pytest.raises(ParameterError, match="is subnormal"):
        variants(base, [name], np.array([[1e-320]]))


@pytest.mark.parametrize("name", sorted(PARAMETER_SPECS))
@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_values_are_refused_for_every_parameter(name, value):
    with pytest.raises(ParameterError, match="not a finite number"):
        ParameterSet({name: value})


def test_subnormal_in_every_way_of_giving_a_value(tmp_path, capsys):
    toml = tmp_path / "b.toml"
    toml.write_text((icsus.params.parameter_file("sport")[1].decode()) + "\n")
    text = toml.read_text().replace("k1 = ", "k1 = 1e-320 #", 1)
    toml.write_text(text)
    with pytest.raises(ParameterError, match="k1 = .* is subnormal"):
        load_params(toml)
    js = tmp_path / "b.json"
    js.write_text(json.dumps({"k1": 1e-320}))
    with pytest.raises(ParameterError, match="k1 = .* is subnormal"):
        load_params(js)
    with pytest.raises(ParameterError, match="k1 = .* is subnormal"):
        SPORT.with_values(k1=1e-320)
    code, _, err = _cli(capsys, "simulate", "--model", "conventional", "--maneuver", "braking",
                        "--set", "k1=1e-320")  # fmt: skip
    assert code == 2 and "subnormal" in _one_line(err)
    code, _, err = _cli(capsys, "sweep", "--model", "conventional", "--maneuver", "braking",
                        "--vary", "k1=1e-320:1e5:2", "--metric", "min_R1", "--out", "x.nc")  # fmt: skip
    assert code == 2 and "subnormal" in _one_line(err, "--vary")


# --------------------------------------------------------------------------- sprockets


def _sprocket_distance(ps) -> float:
    return float(np.hypot(ps["xs2"] + ps["r2"], ps["zs2"] + ps["h2"] - ps["rho2"]))


@pytest.mark.parametrize("share", [0.05, 0.5, 0.95])
def test_intersecting_sprockets_are_refused_not_only_nested(share):
    """rs1 + rs2 above the centre distance: the circles intersect (anti-squat of -411 % was
    reported). Neither circle inside the other, so the old check let them through."""
    d = _sprocket_distance(CHAIN)
    rs2 = CHAIN["rs2"]
    rs1 = d - rs2 + share * 2 * rs2  # rs1 + rs2 > d while |rs2 - rs1| < d
    assert abs(rs2 - rs1) < d < rs1 + rs2
    with pytest.raises(ParameterError, match="sprockets rs1, rs2 overlap: rs1 \\+ rs2"):
        CHAIN.with_values(rs1=rs1)
    with pytest.raises(ParameterError, match="--vary: sprockets rs1, rs2 overlap"):
        variants(CHAIN, ["rs1"], np.array([[0.04], [rs1]]))


def test_touching_sprockets_are_refused_and_apart_are_fine():
    d = _sprocket_distance(CHAIN)
    with pytest.raises(ParameterError, match="overlap"):
        CHAIN.with_values(rs1=d - CHAIN["rs2"])
    assert CHAIN.with_values(rs1=0.5 * (d - CHAIN["rs2"]))["rs1"] > 0


def test_params_check_of_intersecting_sprockets_is_one_line(tmp_path, capsys):
    d = _sprocket_distance(CHAIN)
    code, _, err = _cli(capsys, "params", "check", "sport-chain", "--set",
                        f"rs1={d - CHAIN['rs2'] * 0.5}")  # fmt: skip
    assert code == 2
    _one_line(err, "overlap")


# --------------------------------------------------------------------------- speeds, roads


@pytest.mark.parametrize("speed", ["1e30", "171", "1e-9", "0", "-5", "nan", "inf"])
def test_ride_speed_outside_the_physical_range(capsys, speed):
    """ride --speed 1e30 reported 2e12 m of travel."""
    code, _, err = _cli(capsys, "ride", "--model", "hybrid", "--speed", speed)
    assert code == 2
    _one_line(err, "--speed")


def test_ride_api_speed_range():
    from icsus.analysis import ride

    with pytest.raises(IcsusError, match="outside the physical range"):
        ride.ride(icsus.model("hybrid"), SPORT, "C", 1e30)


@pytest.mark.parametrize(
    ("name", "setting"),
    [("bump", "v=1e30"), ("road", "v=500"), ("bump", "height=5"), ("bump", "height=-2")]
    + [("harmonic", "amplitude=3"), ("harmonic", "v=900")],
)
def test_road_settings_outside_the_physical_range(capsys, name, setting):
    code, _, err = _cli(capsys, "simulate", "--model", "conventional", "--maneuver", name,
                        "--setting", setting, "--duration", "0.5")  # fmt: skip
    assert code == 2
    _one_line(err, "outside the physical range")


def test_physical_speeds_and_roads_still_run(capsys):
    assert _cli(capsys, "ride", "--model", "hybrid", "--speed", "150", "--quiet")[0] == 0
    assert _cli(capsys, "simulate", "--model", "conventional", "--maneuver", "bump",
                "--setting", "height=0.2", "--setting", "v=60", "--duration", "0.5",
                "--quiet")[0] == 0  # fmt: skip


def test_optimizer_bounds_go_through_the_same_checks(tmp_path):
    from icsus.analysis.optimize import load_problem

    d = _sprocket_distance(CHAIN)
    cases = [
        ("sport-chain", "rs1", 0.03, d, "design variable rs1 bounds: sprockets rs1, rs2 overlap"),
        ("sport", "k1", 1e-320, 2e5, "k1 = .* is subnormal"),
        ("sport", "xs2", 0.05, 0.08, "shaft drive"),
    ]
    for params, name, lo, hi, want in cases:
        problem = tmp_path / "p.toml"
        problem.write_text(
            f'model = "conventional"\nparams = "{params}"\nobjective = "peak_abs_theta"\n'
            f'[[design]]\nname = "{name}"\nlo = {lo!r}\nhi = {hi!r}\n'
            '[[maneuver]]\nname = "traction-step"\nduration = 0.5\nn_samples = 51\n'
        )
        with pytest.raises(ParameterError, match=want):
            load_problem(problem)


def test_sensitivity_defaults_leave_the_sprockets_of_a_shaft_set_out(capsys):
    code, _, err = _cli(capsys, "sensitivity", "--model", "conventional", "--maneuver",
                        "braking", "--duration", "0.3", "--samples", "31", "--metric",
                        "min_R1", "--json")  # fmt: skip
    assert code == 0, err


def test_sweep_unknown_method_fails_before_the_progress_bar(capsys):
    """sweep --method bogus drew the progress bar before the error."""
    code, _, err = _cli(capsys, "sweep", "--model", "conventional", "--maneuver", "braking",
                        "--vary", "k1=1e5:2e5:3", "--metric", "min_R1", "--method", "bogus",
                        "--out", "never.nc")  # fmt: skip
    assert code == 2
    assert err == (
        "icsus sweep: error: --method 'bogus' is unknown; choose one of: auto, discrete, "
        "integrate, compiled\n"
    )
