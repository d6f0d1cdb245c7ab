"""The own-bike workflow, end to end: faithful templates, derived values that stay derived (the
``[derived]`` formulas and their safe evaluator), the drive switch and what ``params check`` says."""

from __future__ import annotations

import json
import math

import casadi as ca
import numpy as np
import pytest

import icsus
from icsus.cli import main
from icsus.errors import ParameterError
from icsus.params import PARAMETER_SPECS, derived_names, rederive, value_kinds, variants
from icsus.params.formula import parse_formula


def new(tmp_path, capsys, name, *argv):
    path = tmp_path / name
    assert main(["params", "new", str(path), *argv]) == 0
    return path, capsys.readouterr().out


def check_json(path, capsys, *argv):
    rc = main(["params", "check", str(path), "--json", *argv])
    return rc, json.loads(capsys.readouterr().out)


def edit(path, old, new_text):
    text = path.read_text()
    assert text.count(old) == 1, old
    path.write_text(text.replace(old, new_text))


# --- the formulas ---


@pytest.mark.parametrize(
    "text, value",
    [
        ("rho1 + l1*sin(alpha1)", 0.3 + 0.45 * math.sin(0.2)),
        ("-l1**2/(2*rho1)", -(0.45**2) / 0.6),
        ("sqrt(l1**2 + rho1**2) - atan2(rho1, l1)", math.hypot(0.45, 0.3) - math.atan2(0.3, 0.45)),
        ("asin(0.5) + acos(0.5) + atan(1) + tan(0.1) + cos(alpha1)", None),
        ("0.015875/(2*sin(pi/17))", 0.015875 / (2 * math.sin(math.pi / 17))),
    ],
)
def test_formula_evaluates_as_math_with_numpy_and_casadi(text, value):
    f = parse_formula(text, "h1", PARAMETER_SPECS)
    vals = {"rho1": 0.3, "l1": 0.45, "alpha1": 0.2}
    if value is None:
        value = math.asin(0.5) + math.acos(0.5) + math.atan(1) + math.tan(0.1) + math.cos(0.2)
    assert f(vals) == pytest.approx(value, rel=1e-14)
    arr = f({k: np.array([v, v]) for k, v in vals.items()})
    np.testing.assert_allclose(arr, [value, value], rtol=1e-14)
    sym = {k: ca.MX.sym(k) for k in vals}
    fn = ca.Function("f", list(sym.values()), [f(sym, ca)])
    assert float(fn(*vals.values())) == pytest.approx(value, rel=1e-14)
    assert set(f.names) <= set(vals)


@pytest.mark.parametrize(
    "text, words",
    [
        ("rho1 + l1*sin(alpha1) + zz", "unknown parameter 'zz'"),
        ("rho + 1", "unknown parameter 'rho'; did you mean"),
        ("h1 + 1", "circular: h1 is computed from itself"),
        ("__import__('os').system('true')", "not a plain arithmetic expression"),
        ("open('planted', 'w')", "a call of 'open'"),
        ("(lambda: 1)()", "not a plain arithmetic expression"),
        ("l1.real", "attribute"),
        ("[1][0]", "subscript"),
        ("rho1 if l1 else 0", "not a plain arithmetic expression"),
        ("l1 < 2", "not a plain arithmetic expression"),
        ("l1 // 2", "an operator other than + - * / **"),
        ("'abc'", "is not a number"),
        ("sin", "sin is a function"),
        ("sin(1, 2)", "sin takes 1 argument"),
        ("l1 +", "not an arithmetic expression"),
        ("", "empty formula"),
        ("1+" * 400 + "1", "longer than"),
    ],
)
def test_a_bad_formula_is_refused_in_one_line(text, words, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ParameterError) as err:
        parse_formula(text, "h1", PARAMETER_SPECS, "bike.toml [derived]")
    msg = str(err.value)
    assert words in msg and "\n" not in msg and msg.startswith("bike.toml [derived]: h1")
    assert not (tmp_path / "planted").exists()  # nothing was evaluated


def test_circular_formulas_in_a_file_are_refused_naming_the_cycle(tmp_path, capsys):
    path, _ = new(tmp_path, capsys, "b.toml", "--from", "sport")
    edit(path, 'h2 = "rho2 + l2*sin(alpha2)"', 'h2 = "h1 - 0.1"\nr1 = "h2 + l1"')
    edit(path, 'h1 = "rho1 + l1*sin(alpha1)"', 'h1 = "rho1 + r1"')
    assert main(["params", "check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "circular" in err and str(path) in err
    assert "h1 -> r1 -> h2 -> h1" in err


def test_a_formula_reading_a_missing_value_is_refused(tmp_path, capsys):
    path, _ = new(tmp_path, capsys, "b.toml", "--from", "sport")
    edit(path, 'h2 = "rho2 + l2*sin(alpha2)"', 'h2 = "rho2 + xp1"')  # xp1 is a default: fine
    assert main(["params", "check", str(path), "--quiet"]) == 0
    path.write_text('l1 = 0.5\n[derived]\nh1 = "l1*sin(alpha1)"\n')
    assert main(["params", "check", str(path)]) == 2
    assert "h1 = 'l1*sin(alpha1)' reads alpha1, which the set does not give" in (
        capsys.readouterr().err
    )


# --- the templates ---


def test_params_new_from_sport_keeps_the_shaft_and_the_steering(tmp_path, capsys):
    path, out = new(tmp_path, capsys, "mine.toml", "--from", "sport")
    assert "drive shaft, as the source" in out and "[steering]" in out
    ps, sport = icsus.load_params(path), icsus.builtin("sport")
    assert ps.drive == "shaft" and dict(ps) == dict(sport)  # bit for bit
    assert {n: f.text for n, f in ps.formulas.items()} == {
        n: f.text for n, f in sport.formulas.items()
    }
    assert icsus.analysis.checkup.anti_squat(ps) == icsus.analysis.checkup.anti_squat(sport)
    assert main(["steering", "--params", str(path), "--json"]) == 0
    mine = json.loads(capsys.readouterr().out)
    assert main(["steering", "--params", "sport", "--json"]) == 0
    theirs = json.loads(capsys.readouterr().out)
    assert mine["curves"] == theirs["curves"]  # the same linkage, copied


@pytest.mark.parametrize("fmt", ["toml", "json"])
def test_params_new_from_sport_chain_copies_everything(tmp_path, capsys, fmt):
    path, _ = new(tmp_path, capsys, f"mine.{fmt}", "--from", "sport-chain")
    ps, ref = icsus.load_params(path), icsus.builtin("sport-chain")
    assert ps.drive == "chain" and dict(ps) == dict(ref)
    assert ps.sources == ref.sources
    assert set(ps.formulas) == {"h1", "h2", "rs1", "rs2"}
    assert main(["steering", "--params", str(path), "--quiet"]) == 0


def test_editing_l2_moves_h2_and_a_stale_number_is_flagged(tmp_path, capsys):
    path, _ = new(tmp_path, capsys, "mine.toml", "--from", "sport")
    edit(path, "\nl2 = 0.58\n", "\nl2 = 0.62\n")
    ps = icsus.load_params(path)
    assert ps["h2"] == pytest.approx(ps["rho2"] + 0.62 * math.sin(ps["alpha2"]), rel=1e-15)
    assert ps["h2"] != icsus.builtin("sport")["h2"]
    rc, rec = check_json(path, capsys)
    assert rc == 0 and rec["disagreements"] == []
    assert rec["derived"]["h2"] == "rho2 + l2*sin(alpha2)"
    assert "h2" in rec["values"]["derived"] and "l2" in rec["values"]["given"]
    assert "r2" in rec["values"]["default"]
    # a number written besides the formula (the old value) is flagged, naming both
    edit(path, "\nl2 = 0.62\n", "\nl2 = 0.62\nh2 = 0.4157159430468196\n")
    rc, rec = check_json(path, capsys)
    assert rc == 1
    (line,) = rec["disagreements"]
    assert "h2 = 0.415716 disagrees with its formula" in line and "rho2 + l2*sin(alpha2)" in line
    assert f"= {ps['h2']:.6g}" in line
    assert main(["params", "check", str(path)]) == 1
    assert "DISAGREES  h2 = 0.415716" in capsys.readouterr().out
    # a number that agrees is not flagged
    edit(path, "\nh2 = 0.4157159430468196\n", f"\nh2 = {ps['h2']!r}\n")
    assert check_json(path, capsys)[0] == 0


def test_the_balanced_file_keeps_the_tables(tmp_path, capsys):
    path, _ = new(tmp_path, capsys, "mine.toml", "--from", "sport-chain", "--set", "d2=0.3")
    fixed = tmp_path / "fixed.toml"
    argv = ["params", "check", str(path), "--solve-balance", "d2", "--out", str(fixed)]
    assert main([*argv, "--quiet"]) == 0
    text = fixed.read_text()
    assert "[steering]" in text and "[derived]" in text
    assert set(icsus.load_params(fixed).formulas) == {"h1", "h2", "rs1", "rs2"}


def test_drive_switch_is_explicit_and_reported(tmp_path, capsys):
    path, out = new(tmp_path, capsys, "chain.toml", "--from", "sport", "--drive", "chain")
    assert "drive switched by --drive from shaft to chain" in out
    assert icsus.load_params(path).drive == "chain"
    path, out = new(tmp_path, capsys, "shaft.toml", "--from", "sport-chain", "--drive", "shaft")
    assert "drive switched by --drive from chain to shaft" in out
    ps = icsus.load_params(path)
    assert ps.drive == "shaft" and "rs1" not in ps.formulas
    assert main(["params", "check", "sport-chain", "--drive", "shaft"]) == 0
    assert "drive shaft by --drive (the file's own is chain)" in capsys.readouterr().out


def test_a_defaulted_pivot_height_is_pointed_out(tmp_path, capsys):
    path, _ = new(tmp_path, capsys, "mine.toml", "--from", "sport")
    edit(path, 'h2 = "rho2 + l2*sin(alpha2)"\n', "")
    text = path.read_text().splitlines(keepends=True)
    path.write_text("".join(t for t in text if not t.startswith('h2 = "derived:')))
    rc, rec = check_json(path, capsys)
    assert rc == 0 and "r2" in rec["values"]["default"] and "h2" in rec["values"]["default"]
    (note,) = rec["notes"]
    assert note.startswith("h2 = l2*sin(alpha2)") and 'h2 = "rho2 + l2*sin(alpha2)"' in note


# --- derived values follow every route ---


def test_derived_values_follow_with_values_variants_and_symbols():
    ps = icsus.builtin("sport")
    q = ps.with_values(alpha1=0.2)
    assert q["h1"] == pytest.approx(ps["rho1"] + ps["l1"] * math.sin(0.2), rel=1e-15)
    assert "h1" in q.formulas
    fixed = ps.with_values(h1=0.3)  # a value given replaces its formula
    assert fixed["h1"] == 0.3 and "h1" not in fixed.formulas
    assert fixed.with_values(alpha1=0.2)["h1"] == 0.3
    cols = variants(ps, ["alpha1"], np.array([[0.1], [0.2]]))
    np.testing.assert_allclose(cols["h1"], ps["rho1"] + ps["l1"] * np.sin([0.1, 0.2]), rtol=1e-15)
    names = derived_names(ps)
    assert "h1" in names and "r1" in names and set(names.formulas) == {"h1", "h2"}
    z = ca.MX.sym("z")
    sym = {n: ca.MX(float(v)) for n, v in ps.items()} | {"alpha1": z}
    assert "h1" in rederive(sym, names, ["alpha1"], xp=ca)
    assert float(ca.Function("h", [z], [sym["h1"]])(0.2)) == pytest.approx(q["h1"], rel=1e-15)


def test_value_kinds_partition_the_set():
    ps = icsus.builtin("sport-chain")
    kinds = value_kinds(ps)
    assert sorted(sum(kinds.values(), [])) == sorted(ps)
    assert set(kinds["derived"]) == {"h1", "h2", "rs1", "rs2"}
    # the geometry's defaults, and the bounded laws the set does not give: no blow-off knee
    # (its knee speed then unused) and linear springs
    knees = {f"{n}{i}" for n in ("v_knee", "blowoff") for i in ("", "1", "2")}
    springs = {"prog", "prog1", "prog2"}
    assert {"r1", "r2", "xp1", "zp1", "xp2", "zp2"} | knees | springs == set(kinds["default"])


# --- one anti-squat and anti-dive ---


@pytest.mark.parametrize("name", ["sport", "sport-chain"])
def test_the_report_states_the_anti_squat_of_params_check(name, capsys):
    from icsus.report import braking

    ps = icsus.builtin(name)
    geometry = braking.compute(ps).geometry
    rc, rec = check_json(name, capsys)
    assert rc == 0
    assert 100 * geometry["anti_squat"] == pytest.approx(rec["anti_squat_pct"], rel=1e-12)
    assert 100 * geometry["anti_dive"] == pytest.approx(rec["anti_dive_pct"], rel=1e-12)
    # not the sprung-mass shaft formula the report used to state
    shaft_sprung = 100 * ps["h2"] / ps["r2"] / (ps["H"] / (ps["L1"] + ps["L2"]))
    assert abs(rec["anti_squat_pct"] - shaft_sprung) > 10.0
    if name == "sport-chain":  # the figures: 115.1 % and 56.8 %
        assert rec["anti_squat_pct"] == pytest.approx(115.1, abs=0.05)
        assert rec["anti_dive_pct"] == pytest.approx(56.8, abs=0.05)
