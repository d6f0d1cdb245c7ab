"""The explorer (icsus.explore): built without a display, driven by its programmatic API and its
widgets, and held to the numbers the command line gives for the same set."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

pytest.importorskip("ipywidgets")

import icsus  # noqa: E402
from icsus import explore  # noqa: E402
from icsus.cli import main  # noqa: E402
from icsus.errors import IcsusError, MissingExtraError, ModelError, ParameterError  # noqa: E402
from icsus.params import (  # noqa: E402
    CHECKS,
    PARAMETER_SPECS,
    builtin,
    check_values,
    linear_idealization,
    load_params,
)


@pytest.fixture(scope="module")
def hybrid_tyred():
    return explore.Explorer(params="sport", model="hybrid", wheels="tyred")


def _cli_modes(capsys, *argv: str) -> list[dict]:
    assert main(["modes", "--json", *argv]) == 0
    return json.loads(capsys.readouterr().out)["modes"]


def test_builds_without_a_display_with_grouped_bounded_sliders(hybrid_tyred):
    ex = hybrid_tyred
    assert ex.error is None and ex.widget is not None
    m = icsus.model("hybrid", wheels="tyred")
    ps = builtin("sport")
    # every parameter of the model the set gives, but g and the derived defaults
    derived = {n for n, s in ps.sources.items() if s.startswith("default:")}
    derived |= set(ps.formulas)  # values the set writes as formulas ([derived]) follow their inputs
    want = {n for n in m.parameter_names if n in ps and n != "g" and n not in derived}
    want -= {"xs2", "zs2", "rs1", "rs2"}  # sport is a shaft drive: no sprocket sliders
    assert set(ex.sliders) == want
    groups = {s.group for s in ex.sliders.values()}
    assert "springs and dampers (wheel rates)" in groups and "tyres" in groups
    for s in ex.sliders.values():
        spec = PARAMETER_SPECS[s.name]
        assert (s.unit, s.description, s.check) == (spec.unit, spec.description, spec.check)
        assert s.lo <= s.value <= s.hi and s.lo < s.hi
        ok = CHECKS[s.check][0]
        assert ok(s.lo) and ok(s.hi)
        check_values(s.name, [s.lo, s.hi])  # the contract's own check accepts both ends
        sl = ex._w_sliders[s.name]
        assert (sl.min, sl.max) == (s.lo, s.hi)
    assert ex.sliders["m"].lo > 0  # positive
    assert ex.sliders["k1"].lo == 0.0  # may be 0
    assert all(abs(ex.sliders[a].hi) < math.pi / 2 for a in ("alpha1", "alpha2"))


def test_slider_range_never_leaves_the_valid_range():
    # an angle near 90 deg, a positive value, a value of 0 that may not be negative
    lo, hi = explore._range("alpha1", 1.5)
    assert lo < 1.5 < hi < math.pi / 2
    lo, hi = explore._range("m", 200.0)
    assert 0 < lo < 200.0 < hi
    lo, hi = explore._range("k", 0.0)
    assert lo == 0.0 < hi
    lo, hi = explore._range("h2", -0.1)
    assert lo < -0.1 < hi


def test_a_slider_widget_cannot_leave_its_range(hybrid_tyred):
    sl = hybrid_tyred._w_sliders["c1"]
    sl.value = sl.max * 10  # ipywidgets clamps to the slider's ends
    assert sl.value == sl.max
    assert hybrid_tyred.state["values"]["c1"] == sl.max
    sl.value = hybrid_tyred.sliders["c1"].value
    assert hybrid_tyred.error is None


def test_set_gives_the_modes_of_icsus_modes_set(capsys):
    ex = explore.Explorer(params="sport", model="hybrid", wheels="tyred")
    before = [m["wn_hz"] for m in ex.state["modes"]]
    ex.set(k1=142.5e3, c2="9.5 kN*s/m")
    got = ex.state["modes"]
    want = _cli_modes(
        capsys, "--model", "hybrid", "--wheels", "tyred", "--set", "k1=142500", "--set",
        "c2=9.5 kN*s/m",
    )  # fmt: skip
    assert [m["wn_hz"] for m in got] != before
    for g, w in zip(got, want, strict=True):
        for key in (
            "kind",
            "wn_hz",
            "damping_ratio",
            "damped_frequency_hz",
            "undamped_frequency_hz",
        ):
            assert g[key] == w[key], key
        assert g["shape"] == pytest.approx(w["shape"], abs=1e-12)
    assert ex.state["values"]["k1"] == 142.5e3 and ex.params["c2"] == 9500.0


def test_the_numbers_are_those_of_frf_ride_and_the_sweep_engine():
    ex = explore.Explorer(params="sport-chain", model="conventional", wheels="tyred")
    ex.set(k2=12e3)
    ps = load_params(builtin="sport-chain", overrides=["k2=12000"])
    m = icsus.model("conventional", wheels="tyred")
    r = ex.results["conventional"]
    H = icsus.frf(m, ps, ["road"], ["y", "theta"], r.frf.f, v=20.0)
    np.testing.assert_array_equal(r.frf.H, H.H)
    from icsus.analysis.ride import ride_spectral

    assert ex.state["ride"] == ride_spectral(m, ps, "C", 20.0).to_dict()["rms"]
    # the responses against CVODES through icsus.engine.simulate (an independent integration)
    from icsus.engine.simulate import simulate

    for name, (settings, duration) in explore.RESPONSES.items():
        run = simulate(m, ps, icsus.maneuver(name, **settings), duration=duration, dt=0.01)
        got = ex.state["responses"][name]
        assert got["peak_abs_theta"] == pytest.approx(np.abs(run.theta).max(), rel=1e-4)
        assert got["min_R1"] == pytest.approx(run.R1.min(), rel=1e-4)


def test_modal_sensitivity_against_central_differences():
    ex = explore.Explorer(params="sport", model="conventional", metric="mode 2 wn_hz")
    r = ex.results["conventional"]
    assert r.value == ex.state["modes"][1]["wn_hz"]
    for name in ("k1", "k2", "I", "L1"):
        x = ex.params[name]
        h = 1e-5 * x
        up = icsus.modal_analysis("conventional", ex.params.with_values(**{name: x + h}))
        dn = icsus.modal_analysis("conventional", ex.params.with_values(**{name: x - h}))
        fd = (up.modes[1].wn_hz - dn.modes[1].wn_hz) / (2 * h)
        assert r.gradient[name] == pytest.approx(fd, rel=1e-5, abs=1e-12)
        assert r.elasticity[name] == pytest.approx(x / r.value * fd, rel=1e-5, abs=1e-9)
    # the tornado chart ranks by |elasticity|: the largest bar comes first
    svg = ex._w_tornado.value
    top = max(r.elasticity, key=lambda n: abs(r.elasticity[n]))
    assert svg.index(f">{top}</text>") < min(
        svg.index(f">{n}</text>") for n in r.elasticity if n != top and f">{n}</text>" in svg
    )


def test_response_metric_sensitivity_is_the_sensitivity_command(capsys):
    ex = explore.Explorer(params="sport", model="conventional", metric="braking peak_abs_theta")
    r = ex.results["conventional"]
    from icsus.analysis.sensitivity import sensitivity

    man = explore._grid_maneuver("braking")
    s = sensitivity(
        icsus.model("conventional"), builtin("sport"), man, "peak_abs_theta", ["k1", "c1"], tol=1e-7
    )
    assert r.value == pytest.approx(s.value, rel=1e-9)
    assert r.gradient["k1"] == pytest.approx(s.gradient["k1"], rel=1e-6)
    assert r.elasticity["c1"] == pytest.approx(s.elasticity["c1"], rel=1e-6)


def test_losing_equilibrium_shows_one_line_and_keeps_the_last_good_result():
    ex = explore.Explorer(params="sport", model="interconnected")
    good = ex.state
    ex.set(d2=ex.params["d2"] * 1.1)  # breaks d1 L1/r1 = d2 L2/r2: no pitch-free equilibrium
    bad = ex.state
    assert bad["error"] and "\n" not in bad["error"]
    assert "no pitch-free static equilibrium" in bad["error"]
    assert bad["modes"] == good["modes"] and bad["ride"] == good["ride"]
    assert bad["values"]["d2"] != bad["result_values"]["d2"] == good["values"]["d2"]
    assert "refused" in ex._w_status.value and "Traceback" not in ex._w_status.value
    ex.set(d2=good["values"]["d2"])
    assert ex.error is None and ex.state["modes"] == good["modes"]


def test_a_response_beyond_small_angles_is_flagged():
    # the linear idealization: no pitch stiffness and no stops (on sport the stops hold it at 3.7 deg)
    ic = explore.Explorer(params=linear_idealization(builtin("sport")), model="interconnected")
    theta = math.degrees(ic.state["responses"]["traction-step"]["peak_abs_theta"])
    assert theta > explore.SMALL_ANGLE_DEG
    assert "beyond the small angles" in ic.state["notes"]["responses"]
    assert "note:" in ic._w_status.value
    hy = explore.Explorer(params="sport", model="hybrid")
    assert "responses" not in hy.state["notes"] and "note:" not in hy._w_status.value


def test_a_response_that_cannot_be_integrated_is_a_note_not_a_refusal(capfd):
    # the exact interconnected pitch diverges (+4.63 1/s): traction runs away; the rest shows
    li = linear_idealization(builtin("sport"))  # no stops to hold the pitch
    ex = explore.Explorer(params=li, model="interconnected", kinematics="exact")
    assert ex.error is None
    assert "could not be integrated" in ex.state["notes"]["response traction-step"]
    assert "traction-step" not in ex.state["responses"] and "bump" in ex.state["responses"]
    assert "could not be integrated" in ex._w_status.value
    assert "icsus-responses-svg" in ex._w_resp.value
    assert "Function trajectory" not in capfd.readouterr().err  # CasADi's dump is kept quiet


def test_a_ride_figure_icsus_ride_does_not_report_is_shown_with_its_reason():
    from icsus.analysis.ride import ride_spectral

    ex = explore.Explorer(params="sport", model="conventional")  # rigid wheels
    rd = ride_spectral(icsus.model("conventional"), builtin("sport"), "C", 20.0)
    missing = [k for k, v in rd.rms.items() if not math.isfinite(v)]
    html = ex._w_ride.value
    for k in missing:
        if k in ("R1_dlc", "R2_dlc"):
            assert "not reported" in html and "nan" not in html
    assert f"{rd.rms['seat_wk_accel']:.4g}" in html


def test_bad_input_is_refused_in_one_line():
    ex = explore.Explorer(params="sport", model="conventional")
    with pytest.raises(ParameterError, match="non-physical"):
        ex.set(k1=-1.0)
    with pytest.raises(ParameterError, match="unknown parameter 'kk1'"):
        ex.set(kk1=1.0)
    with pytest.raises(ParameterError, match="not a slider"):
        ex.set(k=1.0)  # the conventional layout has no interconnection spring
    with pytest.raises(ModelError):
        explore.Explorer(params="sport", model="no-such")
    with pytest.raises(ParameterError, match="offers"):
        explore.Explorer(params="sport", model="thesis-as-printed")
    with pytest.raises(ParameterError, match="unknown metric"):
        ex.configure(metric="mode 9 wn_hz")
    with pytest.raises(ParameterError, match="not a built-in set"):
        explore.Explorer(params="no-such-set")


def test_layouts_side_by_side():
    ex = explore.Explorer(
        params="sport", model="hybrid", compare=["conventional", "interconnected"]
    )
    st = ex.state
    assert set(st["compare"]) == {"conventional", "interconnected"}
    for name in st["compare"]:
        want = icsus.modal_analysis(name, builtin("sport")).to_dict()["modes"]
        assert [m["wn_hz"] for m in st["compare"][name]["modes"]] == [m["wn_hz"] for m in want]
    html = ex._w_modes.value
    assert all(f"<td>{n}</td>" in html for n in ("hybrid", "conventional", "interconnected"))
    ex.set(k1=100e3)  # k1 is no parameter of interconnected; the others follow it
    assert (
        st["compare"]["interconnected"]["modes"] == ex.state["compare"]["interconnected"]["modes"]
    )
    assert st["compare"]["conventional"]["modes"] != ex.state["compare"]["conventional"]["modes"]
    ex.configure(compare=[], road_class="E", speed=30.0)
    assert ex.state["compare"] == {} and ex.state["road_class"] == "E"
    assert "class E at 30 m/s" in ex._w_ride.value


def test_moving_a_slider_widget_updates_the_page():
    ex = explore.Explorer(params="sport", model="conventional")
    table, figure = ex._w_modes.value, ex._w_resp.value
    ex._w_sliders["k2"].value = ex.sliders["k2"].hi
    assert ex.state["values"]["k2"] == ex.sliders["k2"].hi
    assert ex._w_modes.value != table and ex._w_resp.value != figure
    want = icsus.modal_analysis(
        "conventional", builtin("sport").with_values(k2=ex.sliders["k2"].hi)
    )
    assert f"{want.modes[0].wn_hz:.4f}" in ex._w_modes.value


def test_save_writes_a_valid_parameter_file(tmp_path):
    ex = explore.Explorer(params="sport", model="hybrid")
    ex.set(k1=123e3)
    path = tmp_path / "mine.toml"
    assert ex.save(str(path)) == str(path)
    ps = load_params(path)
    assert ps["k1"] == 123e3 and ps["k2"] == builtin("sport")["k2"]
    assert "icsus explore" in ps.sources["k1"]
    with pytest.raises(IcsusError, match="exists"):
        ex.save(str(path))
    ex.save(str(path), force=True)
    with pytest.raises(IcsusError, match=".toml"):
        ex.save(str(tmp_path / "mine.txt"))
    # the button writes the same, and says so on the page
    ex._w_path.value = str(tmp_path / "button.toml")
    ex._w_save.click()
    assert "wrote" in ex._w_saved.value and load_params(tmp_path / "button.toml")["k1"] == 123e3
    ex._w_save.click()  # exists: one line on the page, no exception
    assert "exists" in ex._w_saved.value


def test_a_params_new_file(tmp_path, capsys):
    path = tmp_path / "bike.toml"
    assert main(["params", "new", str(path), "--from", "sport", "--set", "m=240"]) == 0
    capsys.readouterr()
    ex = explore.Explorer(params=str(path), model="conventional", wheels="tyred")
    assert ex.sliders["m"].value == 240.0
    assert ex.state["params"] == str(path)


def test_missing_ipywidgets_is_named(monkeypatch):
    import builtins

    real = builtins.__import__

    def fake(name, *a, **k):
        if name == "ipywidgets":
            raise ImportError(name)
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", fake)
    with pytest.raises(MissingExtraError, match=r"icsus\[explore\]"):
        explore.Explorer()
