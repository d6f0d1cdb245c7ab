"""Spectral ride analysis against an independent half-car reference, grid convergence, bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import icsus
from icsus.analysis.linear import linearize
from icsus.analysis.ride import RIDE_QUANTITIES, ride_spectral, ride_time
from icsus.errors import IcsusError
from icsus.inputs.comfort import weighting_response

GD0 = {"A": 16e-6, "C": 256e-6, "E": 4096e-6}  # ISO 8608 geometric means, m^3 (REFERENCE-DATA.md)


def half_car(ps, layout: str, wheels: str):
    """Independent bounce-pitch half car (M, C, K and road matrices), written from the free bodies.

    Wheel stations at x = +L1 (front) and -L2; travel Dh_i = y_i - z_i with y1 = y - L1 theta,
    y2 = y + L2 theta (theta nose-down). The lever ratio beta_i = d_i/(l_i cos alpha_i) turns a
    spring compression delta into the force beta_i*F at the station. Returns a function of
    s -> (outputs per unit front road height): yddot, thetaddot, R1, R2, Dh1, Dh2. Each tyre
    feels the road averaged over its contact patch L_i (``patch1``, ``patch2``; 0 when absent):
    a moving average, whose Fourier transform is sin(pi n L)/(pi n L) at n = f/v cycles/m.
    """
    b1 = ps["d1"] / (ps["l1"] * math.cos(ps["alpha1"]))
    b2 = ps["d2"] / (ps["l2"] * math.cos(ps["alpha2"]))
    # stiffness/damping of the suspension in travel coordinates (Dh1, Dh2): P = -(Ks Dh + Cs Dh')
    ks = np.zeros((2, 2))
    cs = np.zeros((2, 2))
    if layout in ("conventional", "hybrid"):
        ks += np.diag([ps["k1"] * b1**2, ps["k2"] * b2**2])
        cs += np.diag([ps["c1"] * b1**2, ps["c2"] * b2**2])
    if layout in ("interconnected", "hybrid"):
        bb = np.outer([b1, b2], [b1, b2])
        ks += ps["k"] * bb
        cs += ps["c"] * bb
    L1, L2 = ps["L1"], ps["L2"]
    T = np.array([[1.0, -L1], [1.0, L2]])  # (y1, y2) = T (y, theta)
    Mc = np.diag([ps["m"], ps["I"]])
    tau = L1 + L2

    patches = [ps["patch1"] if "patch1" in ps else 0.0, ps["patch2"] if "patch2" in ps else 0.0]

    def patch_gain(s, v, length):
        x = (s / 2j).real * length / v  # pi n L with n = f/v
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(x == 0.0, 1.0, np.sin(x) / np.where(x == 0.0, 1.0, x))

    def response(s: np.ndarray, v: float):
        """Batched over the Laplace variables ``s`` (shape (n,)): direct solves, no state space."""
        s = np.asarray(s, dtype=complex)[:, None, None]
        s0 = s[:, 0, 0]
        zr = np.stack(
            [
                patch_gain(s0, v, patches[0]),
                patch_gain(s0, v, patches[1]) * np.exp(-s0 * tau / v),
            ],
            axis=-1,
        )[..., None]
        S = ks + s * cs  # (n, 2, 2)
        if wheels == "rigid":
            # chassis: Mc q'' = T^T P, P = -S (T q - zr)
            Z = Mc * s**2 + T.T @ S @ T
            q = np.linalg.solve(Z, T.T @ S @ zr)
            dh = T @ q - zr
            R = -S @ dh
        else:
            kt = np.zeros_like(S)
            kt[:, 0, 0] = ps["kt1"] + s[:, 0, 0] * ps["ct1"]
            kt[:, 1, 1] = ps["kt2"] + s[:, 0, 0] * ps["ct2"]
            mu = np.diag([ps["m1"], ps["m2"]])
            # unknowns (y, theta, z1, z2)
            Z = np.zeros((s.shape[0], 4, 4), dtype=complex)
            Z[:, :2, :2] = Mc * s**2 + T.T @ S @ T
            Z[:, :2, 2:] = -T.T @ S
            Z[:, 2:, :2] = -S @ T
            Z[:, 2:, 2:] = mu * s**2 + S + kt
            rhs = np.concatenate([np.zeros_like(zr), kt @ zr], axis=1)
            x = np.linalg.solve(Z, rhs)
            q, z = x[:, :2], x[:, 2:]
            dh = T @ q - z
            R = kt @ (zr - z)
        s = s[:, 0, 0]
        return {
            "yddot": s**2 * q[:, 0, 0],
            "thetaddot": s**2 * q[:, 1, 0],
            "R1": R[:, 0, 0],
            "R2": R[:, 1, 0],
            "Dh1": dh[:, 0, 0],
            "Dh2": dh[:, 1, 0],
        }

    return response


def reference_rms(ps, layout, wheels, road_class, v, band=(0.5, 80.0), n=200_001):
    """RMS by the trapezoid rule on a dense linear grid, every factor written out here."""
    f = np.linspace(*band, n)
    resp = half_car(ps, layout, wheels)
    h = resp(2j * math.pi * f, v)
    gz = GD0[road_class] * (f / v / 0.1) ** -2 / v
    static = icsus.equilibrium(icsus.model(layout, wheels=wheels), ps).statics
    seat = h["yddot"] - ps["x_seat"] * h["thetaddot"]
    q = {
        "cg_accel": h["yddot"],
        "seat_accel": seat,
        "seat_wk_accel": seat * weighting_response(f, "Wk"),
        "seat_wd_accel_x": ps["z_seat"] * h["thetaddot"] * weighting_response(f, "Wd"),
        "R1_dlc": h["R1"] / static["R1_static"],
        "R2_dlc": h["R2"] / static["R2_static"],
        "travel1": h["Dh1"],
        "travel2": h["Dh2"],
    }
    return {k: math.sqrt(np.trapezoid(np.abs(x) ** 2 * gz, f)) for k, x in q.items()}


SEATED_HYBRID = {"x_seat": 0.21, "z_seat": 0.35, "k1": 150e3, "c2": 12e3}  # a set unlike sport


@pytest.mark.parametrize(
    ("layout", "wheels", "changes", "road", "v"),
    [
        ("hybrid", "rigid", SEATED_HYBRID, "C", 20.0),
        ("hybrid", "tyred", SEATED_HYBRID, "E", 31.0),
        ("conventional", "tyred", {}, "A", 12.0),
        ("interconnected", "rigid", {}, "C", 25.0),
    ],
)
def test_spectral_matches_independent_half_car(layout, wheels, changes, road, v):
    ps = icsus.builtin("sport").with_values(**changes)
    assert ps["patch1"] > 0 and ps["patch2"] > 0  # the built-in set rides on contact patches
    ref = reference_rms(ps, layout, wheels, road, v, n=40_001)
    res = ride_spectral(icsus.model(layout, wheels=wheels), ps, road, v)
    assert res.infinite == {}
    if wheels == "rigid":  # a rigid wheel passes the road's velocity: refused, not reported
        assert {"cg_accel", "seat_accel", "seat_accel_x"} <= set(res.refused)
    else:  # tyred: the accelerations converge; at 31 m/s the DLC is the band edge's (refused)
        assert not set(res.refused) & {"cg_accel", "seat_accel", "seat_wk_accel", "travel1"}
    for k, want in ref.items():
        if k in res.refused:
            assert math.isnan(res.rms[k]) and "not converged" in res.refused[k], k
        elif want < 1e-9:  # no pitch response (interconnected): fore-aft is round-off on both sides
            assert res.rms[k] < 1e-9, k
        else:
            assert res.rms[k] == pytest.approx(want, rel=1e-5), k


def test_grid_converges_and_a_coarse_grid_would_not():
    ps = icsus.builtin("sport").with_values(**SEATED_HYBRID)
    res = ride_spectral(icsus.model("hybrid", wheels="tyred"), ps, "C", 20.0)
    assert res.grid["rel_change"] < 1e-6
    ref = reference_rms(ps, "hybrid", "tyred", "C", 20.0, n=80_001)
    coarse = reference_rms(ps, "hybrid", "tyred", "C", 20.0, n=41)
    assert res.rms["R1_dlc"] == pytest.approx(ref["R1_dlc"], rel=1e-6)
    # the same trapezoid on 41 points is visibly off: the convergence test has something to find
    assert abs(coarse["R1_dlc"] / ref["R1_dlc"] - 1) > 1e-3


def test_band_narrows_the_integral_and_psd_is_consistent():
    ps = icsus.builtin("sport")
    m = icsus.model("conventional", wheels="tyred")
    full = ride_spectral(m, ps, "C", 20.0)
    low = ride_spectral(m, ps, "C", 20.0, band=(0.5, 10.0))
    # a 10 Hz edge cuts the wheel hop out of the loads and the Wk plateau out of the seat: the
    # figures are the band edge's and are refused; on the default band nothing is
    assert {"seat_wk_accel", "R1_dlc", "R2_dlc"} <= set(low.refused) and full.refused == {}
    assert "from 10 to 100 Hz" in low.refused["seat_wk_accel"]
    assert all(math.isnan(low.rms[k]) for k in low.refused)
    assert low.f[0] == 0.5 and low.f[-1] == pytest.approx(10.0)
    # the RMS is the integral of the reported PSD
    var = np.trapezoid(full.psd["seat_wk_accel"], full.f)
    assert math.sqrt(var) == pytest.approx(full.rms["seat_wk_accel"], rel=1e-4)
    # road PSD scales with the class: E is 256 x A in PSD, 16 x in RMS
    a = ride_spectral(m, ps, "A", 20.0).rms["seat_accel"]
    e = ride_spectral(m, ps, "E", 20.0).rms["seat_accel"]
    assert e / a == pytest.approx(16.0, rel=1e-9)


def test_lift_probability_is_gaussian_tail():
    res = ride_spectral("hybrid", icsus.builtin("sport"), "D", 20.0)
    assert res.model == "hybrid (linear kinematics, tyred wheels)"  # a name rides tyred
    for i in ("1", "2"):
        dlc = res.rms[f"R{i}_dlc"]
        want = 0.5 * math.erfc(1.0 / dlc / math.sqrt(2.0))
        assert res.lift_probability[i] == pytest.approx(want, rel=1e-12)


def test_excited_rigid_body_mode_makes_travel_infinite(monkeypatch):
    """Plant a road path into the interconnected model's rigid pitch mode: travel must go infinite."""
    import dataclasses

    import icsus.analysis.ride as ride_mod

    ps = icsus.builtin("sport")
    m = icsus.model("interconnected", wheels="tyred")
    ss = linearize(m, ps)
    B = ss.B.copy()
    B[ss.state_names.index("thetadot"), ss.input_names.index("zr1")] = 50.0
    planted = dataclasses.replace(ss, B=B)
    clean = ride_spectral(m, ps, "C", 20.0)
    assert clean.infinite == {} and math.isfinite(clean.rms["travel1"])
    monkeypatch.setattr(ride_mod, "linearize", lambda *a, **k: planted)
    res = ride_spectral(m, ps, "C", 20.0)
    assert math.isinf(res.rms["travel1"]) and math.isinf(res.rms["travel2"])
    assert "rigid-body mode" in res.infinite["travel1"]
    assert math.isfinite(res.rms["seat_accel"])  # accelerations stay bounded
    assert res.to_dict()["rms"]["travel1"] == "inf"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"road_class": "Z"}, "unknown road class 'Z'"),
        ({"speed": 0.0}, "speed 0.0 m/s must be > 0"),
        ({"speed": -3.0}, "must be > 0"),
        ({"band": (0.0, 80.0)}, "band 0:80 Hz"),
        ({"band": (10.0, 5.0)}, "band 10:5 Hz"),
        ({"band": (1.0, 900.0)}, "Nyquist"),
    ],
)
def test_bad_input_is_refused(kwargs, match):
    args = {"road_class": "C", "speed": 20.0} | kwargs
    band = args.pop("band", (0.5, 80.0))
    with pytest.raises(IcsusError, match=match):
        ride_spectral(icsus.model("hybrid"), icsus.builtin("sport"), band=band, **args)


def test_no_equilibrium_and_no_seat_are_refused():
    ps = icsus.builtin("sport")
    with pytest.raises(IcsusError, match="no pitch-free static equilibrium"):
        ride_spectral(icsus.model("interconnected"), ps.with_values(d2=0.2), "C", 20.0)
    bare = icsus.ParameterSet({k: v for k, v in ps.items() if k not in ("x_seat", "z_seat")})
    with pytest.raises(IcsusError, match="no x_seat and z_seat"):
        ride_spectral(icsus.model("hybrid"), bare, "C", 20.0)


def test_cli_json_and_out(tmp_path, capsys):
    from icsus.cli import main

    out = tmp_path / "ride"
    assert main(["ride", "--model", "hybrid", "--road-class", "B", "--speed", "15", "--json",
                 "--out", str(out)]) == 0  # fmt: skip
    data = json.loads(capsys.readouterr().out)
    assert set(RIDE_QUANTITIES) <= set(data["rms"])
    ref = ride_spectral(icsus.model("hybrid", wheels="tyred"), icsus.builtin("sport"), "B", 15.0)
    assert data["model"] == ref.model and data["refused"] == {}
    assert data["a_v"] == pytest.approx(ref.rms["a_v"], rel=1e-12) and data["comfort"]
    assert data["rms"]["seat_wk_accel"] == pytest.approx(ref.rms["seat_wk_accel"], rel=1e-12)
    import xarray as xr

    with xr.open_dataset(out / "ride.nc") as ds:
        assert ds.attrs["rms_R2_dlc"] == pytest.approx(ref.rms["R2_dlc"], rel=1e-12)
        assert ds["psd_seat_accel"].attrs["units"] == "(m/s^2)^2/Hz"
    assert (out / "ride_psd.png").stat().st_size > 0


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--road-class", "Q"], "unknown road class 'Q'"),
        (["--speed", "0"], "--speed 0 must be"),
        (["--band", "5"], "--band '5' must be LO:HI"),
        (["--band", "0:80"], "band 0:80 Hz"),
    ],
)
def test_cli_bad_input_one_line_exit_2(argv, match, capsys):
    from icsus.cli import main

    assert main(["ride", "--model", "hybrid", *argv]) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1


@pytest.mark.matrix(keep=["tyred"])
@pytest.mark.slow
@pytest.mark.parametrize("wheels", ["rigid", "tyred"])
def test_time_method_agrees_with_spectral_within_statistical_error(wheels):
    """Seeded random roads through the simulator against the spectral integral.

    Allowed: 3 standard errors of the seed mean plus 1 % for what the realization does not share
    with the integral (road harmonics on a 1/T grid, spline road rates, bilinear Wk/Wd filters).
    On sport's linear idealization: the spectral method is the linear model's, and the time
    method runs the nonlinear one, whose asymmetric dampers give other figures (seat Wk 1.85
    against 1.56 m/s^2 on the bounded set).
    """
    from icsus.params import linear_idealization

    ps = linear_idealization(icsus.builtin("sport")).with_values(**SEATED_HYBRID)
    m = icsus.model("hybrid", wheels=wheels)
    spec = ride_spectral(m, ps, "C", 20.0)
    tim = ride_time(m, ps, "C", 20.0, seeds=(0, 1, 2, 3), duration=16.0)
    assert tim.refused == spec.refused  # one convergence test decides for both methods
    for k in RIDE_QUANTITIES:
        if k in spec.refused:
            assert math.isnan(tim.rms[k]) and k not in tim.stderr, k
            continue
        tol = 3 * tim.stderr[k] + 0.01 * spec.rms[k]
        assert abs(tim.rms[k] - spec.rms[k]) <= tol, (k, tim.rms[k], spec.rms[k], tim.stderr[k])
    assert tim.vdv_seat > 0
    # the test can fail: a wrong seat point in the time runs is far outside the tolerance
    off = ride_time(m, ps.with_values(x_seat=-0.6), "C", 20.0, seeds=(0, 1), duration=12.0)
    k = "seat_wk_accel"  # converged on both wheel models
    assert abs(off.rms[k] - spec.rms[k]) > 0.05 * spec.rms[k]


def test_carpet_points_are_single_ride_runs(tmp_path):
    from icsus.analysis.ride import ride_carpet
    from icsus.analysis.sweep import parse_vary
    from icsus.plot.ride import carpet_plot

    ps = icsus.builtin("sport")
    varies = [parse_vary("k1=120e3:240e3:2"), parse_vary("c2=10e3:20e3:3")]
    ms = [icsus.model("conventional", wheels="tyred"), icsus.model("hybrid", wheels="tyred")]
    ds = ride_carpet(ms, ps, varies, "C", 20.0)
    assert ds["seat_wk_accel"].dims == ("layout", "k1", "c2")
    one = ride_spectral(ms[1], ps.with_values(k1=240e3, c2=15e3), "C", 20.0)
    got = ds.sel(layout="hybrid", k1=240e3, c2=15e3)
    for k in ("seat_wk_accel", "R1_dlc", "R2_dlc"):
        assert float(got[k]) == pytest.approx(one.rms[k], rel=1e-12)
    assert float(got["dlc_max"]) == max(one.rms["R1_dlc"], one.rms["R2_dlc"])
    # stiffer rear damping changes the rear DLC: the grid really varies the parameter
    r2 = ds["R2_dlc"].sel(layout="conventional", k1=120e3).values
    assert np.ptp(r2) > 1e-3
    assert carpet_plot(ds, tmp_path / "c.png").stat().st_size > 0


def test_cli_carpet_json_and_refusals(capsys):
    from icsus.cli import main

    argv = ["ride", "--model", "hybrid", "--carpet", "k1=1e5:2e5:2", "--carpet", "c1=5e3:9e3:2"]
    assert main([*argv, "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["carpet"]
    assert len(rows) == 4 and {"k1", "c1", "seat_wk_accel", "R1_dlc"} <= set(rows[0])
    assert main(argv[:5]) == 2
    assert "exactly twice" in capsys.readouterr().err
    assert main([*argv[:5], "--carpet", "k1=1:2:2"]) == 2
    assert "two different parameters" in capsys.readouterr().err


def test_readme_ride_example_is_what_the_command_prints(capsys):
    from pathlib import Path

    from icsus.cli import main

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    cmd = "$ icsus ride --model hybrid --wheels tyred --road-class C --speed 20\n"
    block = text.split(cmd, 1)[1].split("```", 1)[0]
    assert main(["ride", "--model", "hybrid", "--wheels", "tyred", "--road-class", "C",
                 "--speed", "20"]) == 0  # fmt: skip
    assert capsys.readouterr().out == block


def test_cli_time_method_reports_vdv_and_stderr(capsys):
    from icsus.cli import main

    argv = [
        "ride",
        "--model",
        "conventional",
        "--method",
        "time",
        "--seeds",
        "2",
        "--duration",
        "10",
    ]
    assert main([*argv, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["method"] == "time" and data["rms"]["vdv_seat"] > 0
    assert data["grid"]["seeds"] == [0, 1] and data["stderr"]["seat_wk_accel"] > 0
    spec = ride_spectral("conventional", icsus.builtin("sport"), "C", 20.0)
    assert data["model"] == spec.model  # the CLI's default wheels are the API's: tyred
    assert data["rms"]["seat_wk_accel"] == pytest.approx(spec.rms["seat_wk_accel"], rel=0.1)
    assert main([*argv[:-1], "3"]) == 2
    assert "--duration 3 must lie in [10, 600] s" in capsys.readouterr().err


def test_unstable_linearization_has_no_stationary_rms(capsys):
    """Exact kinematics give the interconnected pitch a negative stiffness (a real pole > 0)."""
    from icsus.cli import main

    ps = icsus.builtin("sport")
    m = icsus.model("interconnected", kinematics="exact")
    res = ride_spectral(m, ps, "C", 20.0)
    assert set(res.infinite) == set(RIDE_QUANTITIES)
    assert all("unstable mode (eigenvalue +4.6" in why for why in res.infinite.values())
    assert math.isnan(res.lift_probability["1"])
    with pytest.raises(IcsusError, match="the time method cannot run interconnected"):
        ride_time(m, ps, "C", 20.0, seeds=(0,), duration=10.0)
    argv = ["ride", "--model", "interconnected", "--kinematics", "exact", "--json"]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["rms"]["seat_wk_accel"] == "inf" and data["lift_probability"]["2"] is None
    # the stable layouts on the same exact kinematics keep their numbers
    hyb = ride_spectral(icsus.model("hybrid", kinematics="exact"), ps, "C", 20.0)
    assert hyb.infinite == {} and math.isfinite(hyb.rms["seat_wk_accel"])


def test_psd_compare_and_multi_carpet_figures(tmp_path):
    from icsus.analysis.ride import ride_carpet
    from icsus.analysis.sweep import parse_vary
    from icsus.plot.ride import carpet_plot, psd_compare_plot

    ps = icsus.builtin("sport")
    res = [ride_spectral(icsus.model(n), ps, "C", 20.0) for n in ("conventional", "hybrid")]
    assert psd_compare_plot(res, "seat_wk_accel", tmp_path / "p.png").stat().st_size > 0
    with pytest.raises(IcsusError, match="unknown ride quantity 'nope'"):
        psd_compare_plot(res, "nope", tmp_path / "q.png")
    assert not (tmp_path / "q.png").exists()
    a = ride_carpet([icsus.model("interconnected")], ps, [parse_vary("k=5e4:8e4:2"),
                    parse_vary("c=4e3:6e3:2")], "C", 20.0)  # fmt: skip
    b = ride_carpet([icsus.model("conventional")], ps, [parse_vary("k2=3e5:5e5:2"),
                    parse_vary("c2=1e4:2e4:2")], "C", 20.0)  # fmt: skip
    assert carpet_plot([a, b], tmp_path / "c.png").stat().st_size > 0


def _ride_numbers(wk=(0.9, 2.0, 2.3), dlc=(0.63, 0.45, 0.42), same_point=False):
    from icsus.report import ride as section

    def rec(a, d, seat_extra):
        return {
            "cg_accel": 1.0, "seat_accel": 1.0 + seat_extra, "seat_wk_accel": a,
            "seat_wd_accel_x": 0.1, "R1_dlc": d - 0.05, "R2_dlc": d, "lift1": 1e-3,
            "lift2": 0.5 * math.erfc(1 / d / math.sqrt(2)), "comfort": f"label {a}", "infinite": [],
        }  # fmt: skip

    def carpet(axes, best, hold):
        return {"axes": list(axes), "best_comfort": dict(zip(axes, best, strict=True),
                seat_wk_accel=0.6, dlc_max=0.7), "best_holding": dict(zip(axes, hold, strict=True),
                seat_wk_accel=0.8, dlc_max=0.5)}  # fmt: skip

    hold = (1.0, 2.0) if same_point else (1.0, 3.0)
    return section.RideNumbers(
        road={
            "cls": "C",
            "v_m_s": 20.0,
            "band_hz": [0.5, 80.0],
            "wheels": "tyred",
            "x_seat_m": -0.1,
            "z_seat_m": 0.1,
        },  # fmt: skip
        layouts={
            "interconnected": rec(wk[0], dlc[0], 0.0),
            "conventional": rec(wk[1], dlc[1], 0.34),
            "hybrid": rec(wk[2], dlc[2], 0.25),
        },
        carpets={
            "interconnected": carpet(("k", "c"), (1.0, 2.0), hold),
            "conventional": carpet(("k2", "c2"), (1.0, 2.0), (1.0, 2.0)),
            "hybrid": carpet(("k2", "c2"), (1.0, 2.0), (5.0, 2.0)),
        },
    )


def test_report_ride_conclusions_follow_from_the_numbers():
    from icsus.report import ride as section

    text = section.conclusion_seat(_ride_numbers())
    assert "lowest on the interconnected layout (0.900" in text
    assert "highest on the hybrid layout (2.300" in text
    assert "by +34 % on the conventional layout" in text
    swapped = section.conclusion_seat(_ride_numbers(wk=(2.5, 2.0, 1.1)))
    assert "lowest on the hybrid layout (1.100" in swapped
    text = section.conclusion_holding(_ride_numbers())
    assert "lowest on the hybrid layout (0.420" in text and "highest on the interconnected" in text
    text = section.conclusion_carpet(_ride_numbers())
    assert (
        "conventional: the most comfortable point (k2 = 1, c2 = 2) also holds the road best" in text
    )
    assert "interconnected: the most comfortable point (k = 1, c = 2, 0.600 m/s²)" in text
    assert "a trade-off" in text
    same = section.conclusion_carpet(_ride_numbers(same_point=True))
    assert "interconnected: the most comfortable point (k = 1, c = 2) also holds" in same


def test_report_has_the_ride_section():
    from icsus.report import assemble
    from icsus.report import ride as section

    assert section.SECTION in assemble.SECTIONS
