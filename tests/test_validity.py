"""The one definition of validity warnings: empty on a benign run, each kind caught when planted."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

import icsus
from icsus.engine import validity
from icsus.engine.simulate import simulate
from icsus.params import linear_idealization


def _kinds(ws):
    return [w.kind for w in ws]


def _stopless():
    """``sport`` as the thesis's model: its linear idealization (no stops) and no strokes (0)."""
    ps = linear_idealization(icsus.builtin("sport"))
    return dict(ps) | dict.fromkeys(validity.STROKE_NAMES, 0.0)


def _history(res):
    return {n: res[n] for n in ("R1", "R2", "Dh1", "Dh2", "theta")}


def test_benign_hybrid_traction_step_has_no_warnings():
    assert (
        validity.check_time_history(
            icsus.model("hybrid"),
            icsus.builtin("sport"),
            _history(
                simulate(
                    icsus.model("hybrid"), icsus.builtin("sport"), "traction-step", duration=2.0
                )
            ),
        )
        == []
    )  # with the set's stops and asymmetric dampers too
    ps = _stopless()
    m = icsus.model("hybrid")
    res = simulate(m, ps, "traction-step", duration=2.0)
    assert validity.check_time_history(m, ps, _history(res)) == []
    # the same run with a stroke shorter than its travel: caught, and nothing else
    q = np.max(np.abs(res["Dh2"] - res["Dh2"][0]))
    limits = dict(ps) | {"bump2": 0.5 * q, "droop2": 0.5 * q}
    ws = validity.check_time_history(m, limits, _history(res))
    assert _kinds(ws) == ["travel_beyond_stroke"] and "mm >" in ws[0].message
    # stops in the model: no stroke warning (the stops hold the travel)
    limits |= {"kbump2": 1e11}
    assert validity.check_time_history(m, limits, _history(res)) == []


def test_interconnected_braking_leaves_the_linear_range():
    """Issue "Bounded suspension": pitch far past any small angle and a negative rear load
    (without the stops that bound it)."""
    ps = _stopless()
    m = icsus.model("interconnected")
    res = simulate(m, ps, "braking", duration=2.0)
    assert np.max(np.abs(res["theta"])) > 1.0 and np.min(res["R2"]) < 0.0  # the run really leaves
    ws = validity.check_time_history(m, ps, _history(res))
    assert _kinds(ws) == ["negative_wheel_load", "large_angle"]
    assert "R2 down to" in ws[0].message and "0.1 rad small-angle bound" in ws[1].message
    # exact kinematics: the angle bound is the linear kinematics' only
    exact = icsus.model("interconnected", kinematics="exact")
    assert "large_angle" not in _kinds(validity.check_time_history(exact, ps, _history(res)))

    # a model that declares a unilateral contact is not warned for a load below zero
    class Unilateral:
        kinematics = "linear"
        unilateral = True

    assert _kinds(validity.check_time_history(Unilateral(), ps, _history(res))) == ["large_angle"]


def test_statistics_warn_above_a_dlc_of_a_third_and_for_three_sigma_travel():
    ps = dict(_stopless()) | {"bump1": 0.020, "droop1": 0.030}
    m = icsus.model("hybrid", wheels="tyred")
    quiet = validity.check_statistics(
        m, ps, dlc={"1": 0.333, "2": 0.2}, travel_rms={"1": 0.0066}, theta_rms=0.03
    )
    assert quiet == []
    ws = validity.check_statistics(
        m, ps, dlc={"1": 0.34, "2": 0.2}, travel_rms={"1": 0.0067}, theta_rms=0.034
    )
    assert _kinds(ws) == ["dlc_above_third", "travel_beyond_stroke", "large_angle"]
    assert "R1_dlc = 0.34" in ws[0].message and "bump1 20.1 mm > 20.0 mm" in ws[1].message


def test_emit_prints_one_line_per_kind_and_json_lists_them():
    ws = [
        validity.ValidityWarning("large_angle", "first"),
        validity.ValidityWarning("dlc_above_third", "dlc"),
        validity.ValidityWarning("large_angle", "second"),
    ]
    buf = io.StringIO()
    validity.emit(ws, buf)
    assert buf.getvalue().splitlines() == [
        "warning: large_angle: first",
        "warning: dlc_above_third: dlc",
    ]
    assert validity.as_json(ws) == [
        {"kind": "large_angle", "message": "first"},
        {"kind": "dlc_above_third", "message": "dlc"},
    ]
    with pytest.raises(ValueError, match="unknown validity kind"):
        validity.ValidityWarning("nope", "x")


def test_ride_and_frf_carry_warnings_exit_zero(capsys):
    from icsus.cli import main

    # class C at 20 m/s: the hybrid's DLC is above 1/3 (tyred, contact patches)
    assert main(["ride", "--model", "hybrid", "--json"]) == 0
    cap = capsys.readouterr()
    data = json.loads(cap.out)
    assert [w["kind"] for w in data["warnings"]] == ["dlc_above_third"]
    assert cap.err.count("\n") == 1 and cap.err.startswith("warning: dlc_above_third: ")
    # class A: inside the model's validity, nothing on stderr
    assert main(["ride", "--model", "hybrid", "--road-class", "A", "--json"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["warnings"] == [] and cap.err == ""
    assert main(["frf", "--model", "hybrid", "--json"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["warnings"] == [] and cap.err == ""


def test_operating_point_check_catches_a_planted_negative_static_load():
    import dataclasses

    from icsus.analysis.linear import linearize

    ps = icsus.builtin("sport")
    m = icsus.model("conventional")
    ss = linearize(m, ps)
    assert validity.check_operating_point(m, ps, ss) == []
    y0 = ss.y0.copy()
    y0[ss.output_names.index("R1")] = -10.0
    planted = dataclasses.replace(ss, y0=y0)
    ws = validity.check_operating_point(m, ps, planted)
    assert _kinds(ws) == ["negative_wheel_load"] and "R1 down to -10 N" in ws[0].message


def test_stroke_keys_reach_the_ride_check_and_are_validated(capsys, tmp_path):
    from importlib import resources

    from icsus.cli import main

    # sport without its stop coefficients (a model without stops: the stroke is checked)
    text = resources.files("icsus").joinpath("data/sport.toml").read_text(encoding="utf-8")
    drop = ("kbump", "ktop", "bump", "droop")  # no stops, no strokes but the one set below
    lines = [ln for ln in text.splitlines() if not ln.startswith(drop)]
    stopless = tmp_path / "stopless.toml"
    stopless.write_text("\n".join(lines) + "\n", encoding="utf-8")
    # class E at 20 m/s: 3 sigma of the front travel is about 50 mm; a 30 mm bump stroke is short
    argv = ["ride", "--model", "hybrid", "--params", str(stopless), "--road-class", "E"]
    argv += ["--set", "bump1=0.03", "--json"]
    assert main(argv) == 0
    cap = capsys.readouterr()
    kinds = [w["kind"] for w in json.loads(cap.out)["warnings"]]
    assert "travel_beyond_stroke" in kinds and "bump1" in cap.err
    assert (
        sum(line.startswith("warning: travel_beyond_stroke") for line in cap.err.splitlines()) == 1
    )
    assert main([*argv[:-3], "--set", "bump1=0.3", "--json"]) == 0
    assert "travel_beyond_stroke" not in capsys.readouterr().err
    assert main(["ride", "--model", "hybrid", "--set", "droop2=-0.01"]) == 2
    err = capsys.readouterr().err
    assert "droop2" in err and err.count("\n") == 1
