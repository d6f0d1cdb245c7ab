"""The own-bike workflow: annotated templates, derived quantities checked against closed forms and
the generated models, the balance solver, and the ``icsus params`` commands."""

from __future__ import annotations

import json

import numpy as np
import pytest

import icsus
from icsus.analysis import checkup as ck
from icsus.cli import main
from icsus.params import PARAMETER_SPECS, geometry_condition


@pytest.fixture(scope="module")
def sport():
    return icsus.builtin("sport")


def test_template_annotates_every_symbol_and_reads_back_to_the_same_values(sport, tmp_path):
    text = ck.template(sport, "built-in set sport", "icsus params new b.toml --from sport")
    table = ck.symbol_table()
    assert set(table) == set(PARAMETER_SPECS)
    for name, row in table.items():
        assert row["description"] and row["unit"] and row["equation"], name
        line = f"# {name}: {row['description']} [{row['unit']}], "
        assert line in text, name
    assert "# m: sprung mass" in text and "thesis eq (21)" in text
    path = tmp_path / "b.toml"
    path.write_text(text)
    back = icsus.load_params(path)
    assert dict(back) == dict(sport)  # bit for bit: values are written with repr
    assert back.sources["m"] == sport.sources["m"]


def _wheel_rates(name, ps):
    (c,) = [c for c in ck.checkup(ps).layouts if c.layout == name]
    return c


def test_wheel_rates_are_the_spring_rates_times_the_squared_lever_ratios(sport):
    b1, b2 = sport["d1"] / sport["r1"], sport["d2"] / sport["r2"]
    ic = _wheel_rates("interconnected", sport).wheel_rates
    assert ic["front"] == pytest.approx(sport["k"] * b1**2, rel=1e-12)
    assert ic["rear"] == pytest.approx(sport["k"] * b2**2, rel=1e-12)
    assert ic["coupling"] == pytest.approx(sport["k"] * b1 * b2, rel=1e-12)
    cv = _wheel_rates("conventional", sport).wheel_rates
    assert cv["front"] == pytest.approx(sport["k1"] * b1**2, rel=1e-12)
    assert cv["rear"] == pytest.approx(sport["k2"] * b2**2, rel=1e-12)
    assert cv["coupling"] == 0.0


def test_frequencies_match_the_documented_modes(sport):
    ic = _wheel_rates("interconnected", sport)
    assert ic.heave_hz == pytest.approx(1.256, abs=5e-4)  # sport.toml header: 1.256 Hz
    assert ic.pitch_hz == 0.0  # the rigid pitch mode of the single interconnection spring
    cv = _wheel_rates("conventional", sport)
    assert (cv.heave_hz, cv.pitch_hz) == pytest.approx((1.682, 3.595), abs=5e-4)  # README


@pytest.mark.parametrize("force, fraction", [("Ft2", None), ("Fb1", None), ("Ft2", 1.0)])
def test_anti_squat_and_anti_dive_predict_the_steady_deflection_of_the_generated_model(
    sport, force, fraction
):
    # steady state of the conventional linear model (rigid wheels: its machine is the sprung mass)
    # under a constant force F: the load transfer dR = F H/L meets the wheel rate, less the share
    # the swingarm geometry carries, F tan(tau) = F (percent/100) Hg/L with Hg the whole
    # machine's centre-of-mass height (the percentages' definition):
    # wheel rate * contact deflection = F (percent/100) Hg/L - dR
    L = sport["L1"] + sport["L2"]
    mass = sport["m"] + sport["m1"] + sport["m2"]
    hg = (
        sport["m"] * sport["H"] + sport["m1"] * sport["rho1"] + sport["m2"] * sport["rho2"]
    ) / mass
    ps = sport if fraction is None else sport.with_values(h2=sport["r2"] * hg / L)
    m = icsus.model("conventional")
    ss = icsus.linearize(m, ps)
    u = np.zeros(len(ss.input_names))
    u[ss.input_names.index(force)] = 1000.0
    x = -np.linalg.solve(ss.A, ss.B @ u)
    y, th = x[ss.state_names.index("y")], x[ss.state_names.index("theta")]
    dR = 1000.0 * ps["H"] / L
    rates = _wheel_rates("conventional", ps).wheel_rates
    if force == "Ft2":
        pct = ck.anti_squat(ps)
        assert rates["rear"] * (y + ps["L2"] * th) == pytest.approx(
            1000.0 * pct / 100 * hg / L - dR, rel=1e-9, abs=1e-9
        )
    else:
        pct = ck.anti_dive(ps)
        assert rates["front"] * (y - ps["L1"] * th) == pytest.approx(
            1000.0 * pct / 100 * hg / L - dR, rel=1e-9
        )
    if fraction is not None:
        assert pct == pytest.approx(100.0)


def test_balance_condition_and_residual_moment(sport):
    good = ck.checkup(sport)
    assert good.balanced and good.residual_moment_Nm == pytest.approx(0.0, abs=1e-9)
    bad = ck.checkup(sport.with_values(d2=0.12))
    assert not bad.balanced
    assert bad.balance_residual == pytest.approx(
        0.12 * sport["L2"] / sport["r2"] - good.balance_front
    )
    assert abs(bad.residual_moment_Nm) > 1.0
    (ic,) = [c for c in bad.layouts if c.layout == "interconnected"]
    assert ic.heave_hz is None and "residual pitching moment" in ic.problem


def test_solve_balance(sport):
    off = sport.with_values(d2=0.12)
    d2 = ck.solve_balance(off, "d2")["d2"]
    assert d2 == pytest.approx(
        sport["d1"] * sport["L1"] * sport["r2"] / (sport["r1"] * sport["L2"]), rel=1e-12
    )
    via_l2 = ck.solve_balance(off, "l2")  # r2 = l2 cos(alpha2) is re-derived
    assert geometry_condition(via_l2) == pytest.approx(0.0, abs=1e-12)
    assert via_l2["r2"] == pytest.approx(via_l2["l2"] * np.cos(via_l2["alpha2"]))
    with pytest.raises(icsus.ParameterError, match="does not depend on m"):
        ck.solve_balance(off, "m")
    with pytest.raises(icsus.ParameterError, match="unknown parameter"):
        ck.solve_balance(off, "nope")


def test_params_commands_new_check_balance(tmp_path, capsys):
    bike = tmp_path / "bike.toml"
    assert main(["params", "new", str(bike), "--from", "sport", "--set", "d2=0.12"]) == 0
    assert main(["params", "new", str(bike), "--from", "sport"]) == 2  # exists: not replaced
    assert "--force" in capsys.readouterr().err
    assert icsus.load_params(bike)["d2"] == 0.12
    fixed = tmp_path / "fixed.json"
    argv = ["params", "check", str(bike), "--solve-balance", "d2", "--out", str(fixed), "--json"]
    assert main(argv) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["solved"]["before"] == 0.12 and rec["balance"]["balanced"]
    assert set(rec["layouts"]) == {"interconnected", "conventional", "hybrid"}
    ps = icsus.load_params(fixed)  # the JSON file goes through the same loader
    assert geometry_condition(ps) == pytest.approx(0.0, abs=1e-12)
    assert main(["params", "check", str(fixed)]) == 0
    out = capsys.readouterr().out
    assert "holds" in out and "anti-squat" in out and "interconnected" in out
    assert main(["params", "check", str(tmp_path / "missing.toml")]) == 2
