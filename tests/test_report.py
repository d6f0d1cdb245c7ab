"""The report's conclusions follow from its numbers: each is checked on planted numbers, both ways."""

from __future__ import annotations

import json

import pytest

from icsus.report import braking, modal, parameter_study, road_input, traction
from icsus.report.document import Report, numbers_of


def _traction(**ic):
    layout = {
        "theta_10s_deg": -2.63,
        "theta_20s_deg": -2.634,
        "peak_theta_deg": -3.9,
        "y_20s_mm": -1.0,
        "peak_load_transfer_N": 1009.4,
        "final_load_transfer_N": 687.3,
        "lift_off_s": {"front": None, "rear": None},
        "first_lift_off_s": None,
    }
    inter = {
        **layout,
        "theta_10s_deg": -10.0,
        "theta_20s_deg": -40.0,
        "peak_theta_deg": -40.0,
        "theta_ratio_20s_over_10s": 4.0,
        "initial_pitch_acceleration_rad_s2": -1.0,
        "theta_20s_predicted_rigid_deg": -40.0,
    }
    inter.update(ic)
    return traction.TractionNumbers(
        Ft2_N=1360.0,
        thesis_as_printed={
            "diverged_at_s": 0.286,
            "growth_rate_1_per_s": 58.5,
            "largest_eigenvalue_real_1_per_s": 57.3,
            "R1_start_N": 0.0,
            "R2_start_N": 990.0,
            "lift_off_s": {"front": None, "rear": None},
        },
        layouts={"interconnected": inter, "conventional": dict(layout), "hybrid": dict(layout)},
        rigid_body_load_transfer_N=687.3,
    )


def test_traction_unbounded_pitch_is_stated_only_when_the_pitch_grows():
    nums = _traction()
    assert "pitches without bound" in traction.conclusion_interconnected(nums)
    held = _traction(theta_20s_deg=-10.05, peak_theta_deg=-10.05, theta_ratio_20s_over_10s=1.005)
    text = traction.conclusion_interconnected(held)
    assert "without bound" not in text and "holds its pitch" in text
    # a peak earlier in the run than the end: not growing, whatever the ratio
    assert not traction.pitch_unbounded({**nums.layouts["interconnected"], "peak_theta_deg": -80})


def test_traction_settling_and_its_direction_follow_from_the_angles():
    nums = _traction()
    text = traction.conclusion_layout(nums, "conventional")
    assert "settles" in text and "front up" in text and "neither wheel" in text
    nums.layouts["conventional"].update(theta_20s_deg=5.0, peak_theta_deg=5.0)
    text = traction.conclusion_layout(nums, "conventional")
    assert "settles" not in text and "front down" in text
    nums.layouts["conventional"]["lift_off_s"] = {"front": 0.4, "rear": None}
    assert "lift-off {'front': 0.4}" in traction.conclusion_layout(nums, "conventional")


def test_traction_exponential_divergence_needs_a_positive_rate_and_a_divergence():
    nums = _traction()
    assert "grow exponentially at 58.50 1/s" in traction.conclusion_as_printed(nums)
    nums.thesis_as_printed["diverged_at_s"] = None
    assert "exponentially" not in traction.conclusion_as_printed(nums)
    nums.thesis_as_printed.update(diverged_at_s=0.3, growth_rate_1_per_s=-1.0)
    assert "exponentially" not in traction.conclusion_as_printed(nums)


def _braking(anti_dive=1.61, **rec):
    base = {
        "peak_theta_deg": -2.49,
        "t_peak_s": 0.47,
        "theta_3s_deg": -1.62,
        "peak_load_transfer_N": -1654.0,
        "min_R2_N": 120.0,
        "lift_off_s": {"front": None, "rear": None},
    }
    return braking.BrakingNumbers(
        Fb1_N=2000.0,
        ramp_s=0.25,
        geometry={"anti_dive": anti_dive, "anti_squat": 1.44, "h1_over_r1": 0.8, "transfer": 0.5},
        layouts={"conventional": {**base, **rec}},
    )


def test_braking_pitch_statement_follows_from_when_the_peak_is():
    text = braking.conclusion_layout(_braking(), "conventional")
    assert (
        "peak pitch 2.49° front up at 0.47 s" in text and "stays positive (minimum 120 N)" in text
    )
    grows = _braking(t_peak_s=3.0, peak_theta_deg=2105.0)
    text = braking.conclusion_layout(grows, "conventional")
    assert "grows without bound" in text and "front down" in text
    lifted = _braking(lift_off_s={"front": None, "rear": 0.229})
    assert "reaches zero at 0.229 s" in braking.conclusion_layout(lifted, "conventional")


def test_braking_anti_dive_statement_follows_from_its_share():
    assert "above 100 %" in braking.conclusion_geometry(_braking(anti_dive=1.61))
    text = braking.conclusion_geometry(_braking(anti_dive=0.8))
    assert "80 % anti-dive" in text and "dives" in text


def test_traction_tyred_whole_machine_statement_uses_its_numbers():
    nums = _traction()
    assert not any("tyred" in t for t in traction.conclusions(nums))  # only when computed
    nums.tyred_transfer = {
        "model_N": 619.9,
        "whole_machine_N": 619.9,
        "H_total_m": 0.6404,
        "H_m": 0.71,
        "m1_kg": 22.0,
        "m2_kg": 26.0,
    }
    text = traction.conclusions(nums)[-1]
    assert "619.9 N" in text and "H_total = 0.6404 m" in text and "687.3 N" in text


def _modes(heave_hz=1.256, divergent=True, stiffness=None):
    def osc(f):
        return {"kind": "oscillatory", "wn_hz": f, "damping_ratio": 0.3, "node_m": None}

    rigid = {"kind": "rigid", "wn_hz": 0.0, "damping_ratio": 0.0, "node_m": 0.0}
    exact = [{"kind": "divergent", "wn_hz": 0.0, "eigenvalues_1_per_s": [[4.63, 0], [-4.63, 0]]}]
    return modal.ModesNumbers(
        modes={
            "interconnected": [{**rigid, "shape": {}}, {**osc(heave_hz), "shape": {}}],
            "conventional": [osc(1.682), osc(3.595)],
            "hybrid": [osc(1.2), osc(3.62)],
        },
        modes_fidelity={"interconnected/exact/rigid": exact if divergent else []},
        exact_pitch_stiffness=stiffness or {},
    )


def test_modes_exact_pitch_stiffness_names_both_terms_with_their_shares():
    k = {"lever_arm": -95.9, "contact_shift": -653.9, "I": 35.0}
    text = modal.conclusions(_modes(stiffness=k))[1]
    assert "-750 N·m/rad" in text and "-96 N·m/rad" in text and "-654 N·m/rad" in text
    assert "±1.66 1/s" in text  # the lever-arm term alone: sqrt(95.9/35)
    k2 = {"lever_arm": -300.0, "contact_shift": -100.0, "I": 35.0}
    assert "±2.93 1/s" in modal.conclusions(_modes(stiffness=k2))[1]


def test_modes_comfort_band_and_divergence_follow_from_the_frequencies():
    texts = modal.conclusions(_modes())
    assert "1.256 Hz" in texts[0] and "inside" in texts[0]
    assert "±4.63 1/s" in texts[1]
    assert "outside the comfort band" in texts[2] and "inside the comfort band" in texts[3]
    texts = modal.conclusions(_modes(heave_hz=2.0, divergent=False))
    assert "outside" in texts[0]
    assert not any("divergent" in t for t in texts)


def _road(ic_theta=4e-14):
    def rec(aw, theta, aw_cg):
        return {
            "bump_peak_y_mm": 10.0,
            "bump_peak_theta_deg": theta,
            "bump_theta_3s_deg": theta / 10,
            "bump_min_R1_N": 500.0,
            "bump_min_R2_N": 900.0,
            "bump_lift_off_s": {"front": None, "rear": None},
            "road_seat_wk_rms_m_s2": aw,
            "road_cg_wk_rms_m_s2": aw_cg,
            "road_comfort": f"label {aw}",
        }

    return road_input.RoadNumbers(
        bump={"height_m": 0.05, "length_m": 0.5, "v_m_s": 10.0},
        road={"cls": "C", "v_m_s": 20.0, "seed": 1},
        pitch_moment_arm_m=0.0,
        layouts={
            # the centre of mass ranks the layouts the other way round: the seat must decide
            "interconnected": rec(1.5, ic_theta, 0.4),
            "conventional": rec(0.7, 1.52, 2.0),
            "hybrid": rec(1.9, 1.0, 0.5),
        },
    )


def test_road_best_and_worst_layout_follow_from_the_rms():
    text = road_input.conclusion_road(_road())
    assert "at the rider's seat" in text
    assert "lowest on the conventional layout (0.700" in text
    assert "highest on the hybrid layout (1.900" in text


def test_bump_pitch_statement_follows_from_the_peak_pitch():
    assert "does not pitch the interconnected chassis" in road_input.conclusion_bump_pitch(_road())
    text = road_input.conclusion_bump_pitch(_road(ic_theta=0.5))
    assert "does not pitch" not in text and "by up to 0.5°" in text


def _sweep(heave_hz, kinds=("rigid",)):
    return parameter_study.SensitivityNumbers(
        elasticities={
            "interconnected": {
                "mode": "heave",
                "wn_hz": 1.256,
                "by_parameter": {"d2": 0.52, "m": -0.5, "k": 0.5, "c": 0.0},
            }
        },
        k_N_per_m=[30e3, 40e3, 50e3, 60e3],
        c_N_s_per_m=[1e3, 2e3],
        heave_hz=heave_hz,
        heave_zeta=[[0.3] * 4, [0.6] * 4],
        pitch_kinds=list(kinds),
    )


def test_comfort_k_band_follows_from_the_grid():
    nums = _sweep([[0.9, 1.1, 1.4, 1.6], [0.9, 1.1, 1.4, 1.6]])
    assert parameter_study.comfort_k_band(nums) == (40.0, 50.0)
    texts = parameter_study.conclusions(nums)
    assert "d2 (elasticity +0.52), m (elasticity -0.50), k (elasticity +0.50)" in texts[0]
    assert "between 40 and 50 N/mm" in texts[1] and "does not depend on c" in texts[1]
    assert "stays rigid" in texts[1]
    # the heave frequency moving with c, out of the band at one k, and a pitch mode that is not rigid
    nums = _sweep([[0.9, 1.1, 1.4, 1.6], [0.9, 1.1, 1.6, 1.6]], kinds=("oscillatory", "rigid"))
    assert parameter_study.comfort_k_band(nums) == (40.0, 40.0)
    text = parameter_study.conclusions(nums)[1]
    assert "depends on c too" in text and "stays rigid" not in text
    assert parameter_study.comfort_k_band(_sweep([[2.0] * 4, [2.0] * 4])) is None


def test_render_states_the_conclusions_and_stores_the_numbers(tmp_path):
    rep = Report(tmp_path)
    nums = _braking()
    braking.render(rep, nums)  # planted numbers: no runs, so no figures
    assert rep.conclusions == braking.conclusions(nums)
    assert rep.numbers["braking"] == numbers_of(nums)["layouts"]
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
def test_demo_writes_a_report_whose_conclusions_follow_from_the_run(tmp_path):
    from icsus.report.demo import main

    assert main(["--out", str(tmp_path), "--quiet"]) == 0
    html = (tmp_path / "report.html").read_text()
    numbers = json.loads((tmp_path / "numbers.json").read_text())
    tr = numbers["traction"]
    # sport has end stops: they hold the interconnected pitch (the rigid pitch mode of the linear
    # idealization, theta growing 4x from 10 s to 20 s, is tests/test_hostile's and
    # test_simulate's), and the layouts with pitch stiffness settle
    assert not traction.pitch_unbounded(tr["interconnected"])
    for name in ("conventional", "hybrid"):
        assert traction.pitch_settles(tr[name])
        assert abs(tr[name]["final_load_transfer_N"] - tr["rigid_body_load_transfer_N"]) < 1.0
    assert "holds its pitch" in html and "The conventional layout settles" in html
    # the bounded-suspension section states what its stored rows say
    import html as html_lib

    from icsus.report import bounded

    rows = bounded.BoundedNumbers(**numbers["bounded"])
    assert [r["layout"] for r in rows.rows] == ["interconnected", "conventional", "hybrid"]
    for text in bounded.conclusions(rows):
        assert html_lib.escape(text) in html
    assert len(list((tmp_path / "figures").glob("*.png"))) >= 15
    # section 5 reads comfort at the seat: where pitch is not excited (interconnected) the seat
    # and the centre of mass agree, where it is (conventional) the seat is rougher
    road = numbers["bump_and_road"]
    ic, cv = road["interconnected"], road["conventional"]
    assert ic["road_seat_wk_rms_m_s2"] == pytest.approx(ic["road_cg_wk_rms_m_s2"], rel=0.01)
    assert cv["road_seat_wk_rms_m_s2"] > 1.2 * cv["road_cg_wk_rms_m_s2"]
    # the two-set comparison states what its stored numbers say
    from icsus.report import two_sets

    sets = two_sets.SetsNumbers(**numbers["two_sets"])
    for text in two_sets.conclusions(sets):
        assert html_lib.escape(text) in html
    assert set(numbers["two_sets"]["sets"]) == {"sport", "sport-chain"}


def test_python_m_icsus_report_is_the_demo():
    import subprocess
    import sys

    import icsus.report.demo
    from icsus.report import assemble

    assert (
        icsus.report.demo.main is assemble.main and icsus.report.demo.SECTIONS is assemble.SECTIONS
    )
    res = subprocess.run(
        [sys.executable, "-m", "icsus.report", "--help"], capture_output=True, text=True
    )
    assert res.returncode == 0 and "python -m icsus.report.demo" in res.stdout


def _claims(**verdict_overrides):
    keys = ("heave_not_back_10s", "heave_tends_back_20s", "plotted_in_mm")
    verdicts = {
        "as-printed": {
            "heave_not_back_10s": True,
            "heave_tends_back_20s": False,
            "plotted_in_mm": False,
        },
        "corrected": {
            "heave_not_back_10s": True,
            "heave_tends_back_20s": False,
            "plotted_in_mm": True,
        },
    }
    for name, v in verdict_overrides.items():
        verdicts[name].update(v)
    return {
        "statements": [{"key": k, "figure": "Fig", "quote": k, "criterion": k} for k in keys],
        "verdicts": verdicts,
        "numbers": {"as-printed": {"beyond_1m_at_s": 0.12}},
    }


def test_traction_figure_claims_follow_from_the_verdicts():
    nums = _traction()
    nums.figure_claims = _claims()
    text = traction.conclusion_figures(nums)
    assert "no reading of the equations reproduces all 3" in text
    assert "as-printed equations reproduce 1 of 3" in text and "corrected derivation 2 of 3" in text
    assert "no reading reproduces the heave that 'tends to get back" in text
    nums.figure_claims = _claims(corrected={"heave_tends_back_20s": True})
    text = traction.conclusion_figures(nums)
    assert "corrected reproduce all 3" in text
    assert "only corrected reproduces the heave" in text
    # without the claims the section states nothing about them
    nums.figure_claims = None
    assert not any("§5 writes" in t for t in traction.conclusions(nums))


def _fake_section(name, figure_bytes=b"png", fail=None):
    """A section with planted numbers; ``fail`` is raised by its compute step."""
    from dataclasses import dataclass

    from icsus.report.document import Section

    @dataclass
    class Nums:
        value: float

    def compute(ps):
        if fail is not None:
            raise fail
        return Nums(value=1.5)

    def render(rep, nums):
        path = rep.figures / f"{name}.png"
        path.write_bytes(figure_bytes)
        rep.figure(path, name)
        rep.conclude(f"{name}: the value is {nums.value}")
        rep.numbers[name] = numbers_of(nums)

    return Section(name, compute, render)


def test_a_failed_run_leaves_the_previous_report_as_it_was(tmp_path, monkeypatch, capsys):
    from icsus.errors import SimulationError
    from icsus.report import assemble

    monkeypatch.setattr(assemble, "SECTIONS", (_fake_section("a"),))
    assert assemble.main(["--out", str(tmp_path), "--quiet"]) == 0
    html = (tmp_path / "report.html").read_text()
    assert 'src="figures/a.png"' in html and "a: the value is 1.5" in html
    assert json.loads((tmp_path / "numbers.json").read_text())["a"] == {"value": 1.5}
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    broken = (_fake_section("a", b"new"), _fake_section("b", fail=SimulationError("diverged")))
    monkeypatch.setattr(assemble, "SECTIONS", broken)
    assert assemble.main(["--out", str(tmp_path), "--quiet"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["icsus demo: computation failed: diverged"]
    assert {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()} == before


@pytest.mark.parametrize(
    ("argv", "names"),
    [(["--params", "no-such-set"], "no-such-set"), (["--out", "FILE"], "--out")],
    ids=["params", "out-is-a-file"],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, argv, names):
    from icsus.report import assemble

    (tmp_path / "FILE").write_text("mine")
    argv = [str(tmp_path / "FILE") if a == "FILE" else a for a in argv]
    out = ["--out", str(tmp_path / "report")] if "--out" not in argv else []
    assert assemble.main([*out, *argv, "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("icsus demo: error:") and names in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["FILE"]
    assert (tmp_path / "FILE").read_text() == "mine"


def test_verification_sentence_states_the_planted_counts():
    from icsus.report import thesis_check

    nums = thesis_check.VerificationNumbers(
        verification={
            "lines": 51,
            "identical": 23,
            "equivalent": 9,
            "differs": 19,
            "dimensionally_inconsistent": ["29", "36"],
            "errors_enter_at": ["29"],
        },
        errata=[],
    )
    (text,) = thesis_check.conclusions(nums)
    assert "Of the 51 printed lines" in text and "23 are identical" in text
    assert (
        "2 are dimensionally inconsistent as printed (29, 36)" in text and "fails at (29)" in text
    )
    nums.verification.update(dimensionally_inconsistent=[], errors_enter_at=[])
    (text,) = thesis_check.conclusions(nums)
    assert "0 are dimensionally inconsistent as printed (none)" in text and "no equation" in text


def test_heave_resonance_sentence_states_each_layout():
    from icsus.report import frequency_response as fr

    nums = fr.FrequencyResponseNumbers(
        v_m_s=20.0,
        layouts={
            "interconnected": {"heave_peak_hz": 1.15, "heave_peak_gain_m_per_m": 1.91},
            "hybrid": {"heave_peak_hz": 1.8, "heave_peak_gain_m_per_m": 1.48},
        },
    )
    (text,) = fr.conclusions(nums)
    assert "(at 20 m/s)" in text
    assert "interconnected 1.91 m/m at 1.15 Hz; hybrid 1.48 m/m at 1.80 Hz." in text


def _sets(chain_travel2=-0.002, chain_dive=-0.06, chain_pitch=2.4, swap_comfort=False,
          model_drive="chain"):  # fmt: skip
    from icsus.report import two_sets

    def layouts(travel2, travel1, pitch, wk):
        base = {"heave_hz": 1.6, "pitch_hz": pitch, "traction_theta_deg": -1.0}
        base |= {"braking_theta_deg": 1.0, "dlc_max": 0.4}
        out = {
            name: {**base, "traction_travel2_m": travel2, "braking_travel1_m": travel1}
            for name in ("interconnected", "conventional", "hybrid")
        }
        out["interconnected"] |= {"traction_travel2_m": None, "braking_travel1_m": None}
        out["interconnected"]["pitch_hz"] = 0.0
        for name, w in zip(out, wk, strict=True):
            out[name]["seat_wk_accel"] = w
        return out

    def entry(squat, dive, lays, drive="shaft", model_drive="shaft"):
        return {"drive": drive, "model_drive": model_drive, "anti_squat_pct": squat,
                "anti_dive_pct": dive, "Ft2_N": 1360.0, "Fb1_N": 2720.0, "layouts": lays}  # fmt: skip

    wk_chain = (0.9, 2.5, 1.8) if swap_comfort else (0.9, 1.5, 1.8)
    return two_sets.SetsNumbers(
        road={"cls": "C", "v_m_s": 20.0, "wheels": "tyred"},
        sets={
            "sport": entry(144.0, 161.0, layouts(0.0118, 0.0932, 3.6, (0.9, 2.1, 2.3))),
            "sport-chain": entry(104.0, 51.0, layouts(chain_travel2, chain_dive, chain_pitch, wk_chain),
                                 "chain", model_drive),
        },
    )  # fmt: skip


def test_two_sets_squat_and_dive_follow_from_the_steady_travels():
    from icsus.report import two_sets

    text = two_sets.conclusion_squat(_sets())
    assert "on sport (anti-squat 144 %) it extends by 11.8 mm" in text
    assert "on sport-chain (anti-squat 104 %) it compresses by 2.0 mm" in text
    assert "the two sets differ" in text
    same = two_sets.conclusion_squat(_sets(chain_travel2=0.004))
    assert "it extends by 4.0 mm" in same and "the two sets agree" in same
    assert "stays" in two_sets.conclusion_squat(_sets(chain_travel2=1e-6))
    assert "still compute with a shaft" not in text
    assert "sport-chain has a chain drive, but the models still compute with a shaft" in (
        two_sets.conclusion_squat(_sets(model_drive="shaft"))
    )
    dive = two_sets.conclusion_dive(_sets())
    assert "rises by 93.2 mm" in dive and "dives by 60.0 mm" in dive and "differ" in dive
    assert "agree" in two_sets.conclusion_dive(_sets(chain_dive=0.01))
    assert two_sets.direction(None) == "has no steady state"


def test_two_sets_pitch_band_and_comfort_ranking_follow_from_the_numbers():
    from icsus.report import two_sets

    text = two_sets.conclusion_pitch(_sets())
    assert "sport 1.60 / 3.60 Hz (bounce inside, pitch outside)" in text
    assert "sport-chain 1.60 / 2.40 Hz (both inside)" in text
    assert "softer on sport-chain by 1.20 Hz" in text
    assert "sport-chain 1.60 / 2.70 Hz (bounce inside" in two_sets.conclusion_pitch(
        _sets(chain_pitch=2.7)
    )
    same = two_sets.conclusion_comfort(_sets())
    assert "interconnected 0.900 < conventional 1.500 < hybrid 1.800" in same
    assert "the same comfort ranking on both sets" in same
    changed = two_sets.conclusion_comfort(_sets(swap_comfort=True))
    assert "hybrid 1.800 < conventional 2.500" in changed and "changes between the sets" in changed


def _bounded_rows(inter_pitch=0.15, hybrid_first=0.268):
    from icsus.report import bounded

    def man(pitch, first, force, r1, r2):
        return {
            "peak_pitch_rad": pitch,
            "first_stop_s": first,
            "peak_stop_force_N": force,
            "min_R1_N": r1,
            "min_R2_N": r2,
            "overturn_s": None,
        }

    rows = [
        {
            "layout": "interconnected",
            "braking": man(inter_pitch, 0.233, 3993.0, 1002.0, 0.0),
            "traction-step": man(0.07, 0.105, 2282.0, 0.0, 1383.0),
            "road_C_on_stop_fraction": 0.0045,
            "road_D_on_stop_fraction": 0.4368,
        },
        {
            "layout": "conventional",
            "braking": man(0.0366, 0.223, 1129.0, 1292.0, 10.0),
            "traction-step": man(0.04, 0.134, 624.0, 5.0, 1425.0),
            "road_C_on_stop_fraction": 0.0,
            "road_D_on_stop_fraction": 0.0264,
        },
        {
            "layout": "hybrid",
            "braking": man(0.0071, hybrid_first, 422.0, 1292.0, 20.0),
            "traction-step": man(0.039, None, 0.0, 486.0, 1425.0),
            "road_C_on_stop_fraction": 0.0,
            "road_D_on_stop_fraction": 0.0022,
        },
    ]
    return bounded.BoundedNumbers(rows=rows, has_stops=True)


def test_bounded_answer_sentences_follow_from_the_rows():
    from icsus.report import bounded

    braking_text, traction_text, road_c, road_d = bounded.conclusions(_bounded_rows())
    assert braking_text.startswith(
        "Under hard braking (Fb1) the interconnected layout pitches most"
    )
    assert "(21.1 times the hybrid layout's 0.0071)" in braking_text
    assert "the conventional layout reaches a stop first, at 0.223 s" in braking_text
    assert "the interconnected layout's 3993 N" in braking_text
    assert "lifted: interconnected its rear tyre." in braking_text
    assert "lifted: interconnected its front tyre." in traction_text
    assert "43.68 % of the time (interconnected)" in road_d and "rides its stops most" in road_d
    # planted the other way: the hybrid first on a stop, the conventional pitching most
    text = bounded.conclusions(_bounded_rows(inter_pitch=0.001, hybrid_first=0.1))[0]
    assert "the conventional layout pitches most" in text
    assert "the hybrid layout reaches a stop first, at 0.100 s" in text
    none = bounded.BoundedNumbers(rows=[], has_stops=False)
    assert bounded.conclusions(none) == [
        "The set has no end stops: its suspension travel is unbounded (as the thesis's)."
    ]
