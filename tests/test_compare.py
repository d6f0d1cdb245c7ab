"""``icsus compare`` and the verdict: the numbers are those of ``icsus ride`` and ``icsus
simulate`` for the same settings, the marks follow the numbers, bad input is one line."""

from __future__ import annotations

import json

import pytest

from icsus.analysis.verdict import CRITERIA, Row, _marks
from icsus.cli import main


def run_json(capsys, *argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["compare", "--params", "sport-chain", "--json"]) == 0
    return json.loads(out.getvalue())


def test_compare_carries_what_ride_and_simulate_give(compared, capsys):
    assert set(compared["layouts"]) == {"interconnected", "conventional", "hybrid"}
    for layout, rec in compared["layouts"].items():
        ride = run_json(
            capsys, "ride", "--model", layout, "--params", "sport-chain", "--road-class", "C",
            "--speed", "20",
        )  # fmt: skip
        got = rec["ride"]["C"]["20"]
        for q in ("seat_wk_accel", "R1_dlc", "R2_dlc"):
            assert got["rms"][q] == ride["rms"][q], (layout, q)
        assert got["lift_probability"] == ride["lift_probability"]
        for man in ("braking", "traction-step"):
            sim = run_json(
                capsys, "simulate", "--model", layout, "--params", "sport-chain", "--maneuver", man,
                "--wheels", "tyred",  # compare's wheels, as ride's default
            )  # fmt: skip
            mine = rec["maneuvers"][man]
            assert mine["theta"]["peak"] == sim["theta"]["peak"], (layout, man)
            assert mine["R1"]["min"] == sim["R1"]["min"] and mine["R2"]["min"] == sim["R2"]["min"]
            assert mine["metrics"] == sim["metrics"]
            flat = rec["figures"]
            key = "braking" if man == "braking" else "traction"
            assert flat[f"peak_theta_{key}_rad"] == sim["theta"]["peak"]
            assert flat["min_R1_N"] <= sim["R1"]["min"] and flat["min_R2_N"] <= sim["R2"]["min"]
        assert rec["figures"]["seat_wk_accel_m_s2"] == ride["rms"]["seat_wk_accel"]
        assert (rec["figures"]["R1_dlc"], rec["figures"]["R2_dlc"]) == (
            ride["rms"]["R1_dlc"],
            ride["rms"]["R2_dlc"],
        )
    assert compared["anti_squat_pct"] == pytest.approx(115.1, abs=0.05)  # params check's


def test_the_table_marks_follow_the_numbers(compared):
    rows = {c["key"]: c for c in compared["criteria"]}
    assert set(rows) == set(CRITERIA)
    seat = rows["seat_wk_accel"]
    best = min(seat["values"], key=seat["values"].get)
    worst = max(seat["values"], key=seat["values"].get)
    assert seat["marks"][best] == "+" and seat["marks"][worst] == "-"
    lift = rows["min_wheel_load"]  # higher is better
    if len(set(lift["values"].values())) > 1:
        assert lift["marks"][max(lift["values"], key=lift["values"].get)] == "+"
    else:  # sport-chain's unilateral tyres: every layout lifts one (0 N) under braking/traction
        assert set(lift["marks"].values()) == {"="}
    header = compared["table"]["header"]
    assert header[2:] == ["interconnected", "conventional", "hybrid"]
    # every finding names the numbers of its row
    for f in compared["findings"]:
        assert any(ch.isdigit() for ch in f)
    pitch = [f for f in compared["findings"] if f.startswith("Pitch, braking")]
    # sport-chain has end stops: they hold the interconnected pitch (no "still grows")
    assert pitch and "interconnected worst" in pitch[0] and "grows" not in pitch[0]


def test_an_unbounded_response_is_said_to_grow_only_on_its_layout():
    from icsus.analysis.verdict import _sentence

    values = {"interconnected": 1000.0, "conventional": 4.95, "hybrid": 4.95}
    marks = {"interconnected": "-", "conventional": "+", "hybrid": "+"}
    held = Row("pitch_braking", "", values, marks)
    assert "grows" not in _sentence([held], "pitch, braking")
    free = Row("pitch_braking", "", values, marks, unbounded=("interconnected",))
    text = _sentence([free], "pitch, braking")
    assert "interconnected worst" in text and "on interconnected it still grows" in text
    best_grows = Row("pitch_braking", "", values, marks, unbounded=("hybrid",))
    assert "grows" not in _sentence([best_grows], "pitch, braking")  # only the worst is named


def test_marks_planted():
    assert _marks({"a": 1.0, "b": 2.0, "c": 3.0}, "lower") == {"a": "+", "b": "", "c": "-"}
    assert _marks({"a": 1.0, "b": 2.0, "c": 3.0}, "higher") == {"a": "-", "b": "", "c": "+"}
    assert _marks({"a": 1.0, "b": 1.005, "c": 3.0}, "lower") == {"a": "+", "b": "+", "c": "-"}
    assert _marks({"a": 1.0, "b": 1.0}, "lower") == {"a": "=", "b": "="}
    assert _marks({"a": float("inf"), "b": 1.0}, "lower") == {"a": "-", "b": "+"}
    row = Row("seat_wk_accel", "", {"a": 1.0, "b": 1.0}, {"a": "=", "b": "="})
    assert not row.differs()


def test_a_layout_the_set_cannot_build_is_refused_naming_the_keys(tmp_path, capsys):
    path = tmp_path / "mine.toml"
    assert main(["params", "new", str(path), "--from", "street"]) == 0
    capsys.readouterr()
    text = path.read_text()
    for key in ("k1", "c1"):  # the independent front spring-damper: no conventional, no hybrid
        text = text.replace(f'\n{key} = "', f'\n# {key} = "')
        text = "\n".join(t for t in text.splitlines() if not t.startswith(f'{key} = "derived'))
    path.write_text(text + "\n")
    assert main(["compare", "--params", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    assert "conventional needs k1, c1" in err and "hybrid needs k1, c1" in err
    assert main(["compare", "--params", "sport", "--layouts", "nope"]) == 2
    assert "nope" in capsys.readouterr().err
    assert main(["compare", "--params", "sport", "--road-class", "Z"]) == 2
    assert main(["compare", "--params", "sport", "--speed", "-3"]) == 2


def test_out_is_a_cf_dataset(tmp_path, capsys):
    xr = pytest.importorskip("xarray")
    out = tmp_path / "c.nc"
    argv = ["compare", "--params", "street", "--layouts", "conventional", "hybrid"]
    argv += ["--road-class", "B", "D", "--speed", "15", "30", "--duration", "2", "--out", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "road holding, rear (class D, 30 m/s)" in text and "verdict:" in text
    ds = xr.open_dataset(out)
    assert ds["seat_wk_accel"].dims == ("layout", "road_class", "speed")
    assert ds["seat_wk_accel"].shape == (2, 2, 2)
    for v in ds.data_vars.values():
        assert v.attrs["units"] and v.attrs["long_name"]
    assert ds.attrs["Conventions"].startswith("CF") and "icsus compare" in ds.attrs["history"]
    assert "built-in set street" in ds.attrs["source"]
    rec = run_json(capsys, "ride", "--model", "hybrid", "--params", "street", "--road-class", "D",
                   "--speed", "30")  # fmt: skip
    got = float(ds["R2_dlc"].sel(layout="hybrid", road_class="D", speed=30.0))
    want = rec["rms"]["R2_dlc"]  # null where ride refuses a figure that does not converge: NaN
    assert got == want if want is not None else got != got


def test_the_report_opens_with_the_same_verdict(tmp_path, compared):
    import icsus
    from icsus.report import Report
    from icsus.report import verdict as section
    from icsus.report.assemble import SECTIONS, sections

    assert SECTIONS[0] is section.SECTION  # the report opens with it
    assert "two parameter sets" not in [s.name for s in sections("my_bike.toml")]  # FILE only
    assert "two parameter sets" in [s.name for s in sections("sport")]
    nums = section.compute(icsus.builtin("sport-chain"))
    assert nums.record["table"] == compared["table"]  # one verdict: compare's
    rep = Report(tmp_path)
    section.render(rep, nums)
    assert rep.summary == [*compared["findings"], compared["summary"]]
    page = rep.html("t")
    assert page.index("Findings that differ") < page.index("<table>")
    assert "9.58e+04 -" in page or all(c in page for c in ("+", "-"))


@pytest.mark.slow
def test_a_report_about_a_file_is_about_that_file(tmp_path, capsys):
    path = tmp_path / "mine.toml"
    assert main(["params", "new", str(path), "--from", "street"]) == 0
    capsys.readouterr()
    assert main(["report", "--params", str(path), "--out", str(tmp_path / "r"), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["findings"] and rec["report"].endswith("report.html")
    page = (tmp_path / "r" / "report.html").read_text()
    assert "sport" not in page  # no statement about another set
    assert page.index("Verdict: the layouts compared") < page.index("1. ")
    numbers = json.loads((tmp_path / "r" / "numbers.json").read_text())
    assert numbers["verdict"]["anti_squat_pct"] == pytest.approx(
        100 * numbers["geometry"]["anti_squat"], rel=1e-12
    )
