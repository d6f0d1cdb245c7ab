"""The seated rider (derivation/rider.py): an independent half-car, the invariance of the split
body at rest, the rider mode on a fixed chassis, the Lagrange cross-check and the bad inputs.

The reference half-car here is written from the free bodies in numpy (no generated code, no
icsus analysis): a chassis of mass ``m - m_r`` with its own centre of mass and pitch inertia (so
that chassis and upper body together are the set's ``m``, ``I`` and centre), the upper body a
point mass carried fore and aft by the seat, two unsprung masses on point-contact tyres, the
layout's lever forces through the wheel-station travels, the ISO 8608 road (the rear wheel
(L1 + L2)/v later) and the ISO 2631-1 Wk weighting written from its definition.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import sympy as sp

import icsus
from icsus.analysis import ride as R
from icsus.errors import ModelError, ParameterError

# --- the reference: numpy only -------------------------------------------------------------


def _wk(f: np.ndarray) -> np.ndarray:
    """ISO 2631-1 Wk from its band-limiting, transition and step factors (Annex A)."""
    s = 2j * np.pi * f
    w = {
        k: 2 * np.pi * v
        for k, v in dict(f1=0.4, f2=100.0, f3=12.5, f4=12.5, f5=2.37, f6=3.35).items()
    }
    hh = 1 / (1 + math.sqrt(2) * w["f1"] / s + (w["f1"] / s) ** 2)
    hl = 1 / (1 + math.sqrt(2) * s / w["f2"] + (s / w["f2"]) ** 2)
    ht = (1 + s / w["f3"]) / (1 + s / (0.63 * w["f4"]) + (s / w["f4"]) ** 2)
    hs = (1 + s / (0.91 * w["f5"]) + (s / w["f5"]) ** 2) / (
        1 + s / (0.91 * w["f6"]) + (s / w["f6"]) ** 2
    )
    return hh * hl * ht * hs * (w["f5"] / w["f6"]) ** 2


def halfcar_matrices(layout: str, p: dict) -> tuple[np.ndarray, ...]:
    """M, C, K and the road matrices (Kr, Cr) of q = (y, theta, z1, z2, y_r):
    M q'' + C q' + K q = Kr zr + Cr zr'."""
    m, inertia, mr = p["m"], p["I"], p["m_r"]
    xs, zs = p["x_seat"], p["z_seat"]
    mc = m - mr  # the chassis: mass, centre of mass, pitch inertia about its centre
    xc, zc = -mr * xs / mc, -mr * zs / mc
    ic = inertia - mr * (xs**2 + zs**2) - mc * (xc**2 + zc**2)
    # kinetic energy: chassis (vertical y - xc theta', fore-aft -zc theta' from pitch), upper
    # body vertical y_r' and fore-aft with the seat (zs theta'), the wheels vertical
    M = np.zeros((5, 5))
    M[:2, :2] = mc * np.array([[1.0, -xc], [-xc, xc**2 + zc**2]]) + np.diag([0.0, ic])
    M[1, 1] += mr * zs**2
    M[2, 2], M[3, 3], M[4, 4] = p["m1"], p["m2"], mr
    beta = [
        p["d1"] / (p["l1"] * math.cos(p["alpha1"])),
        p["d2"] / (p["l2"] * math.cos(p["alpha2"])),
    ]
    lever = [p["d1"] / p["r1"], p["d2"] / p["r2"]]  # arm load per compressive lever force
    # wheel-station travels Dh = E q (extension positive): Dh_i = y -/+ L_i theta - z_i
    E = np.array([[1.0, -p["L1"], -1.0, 0.0, 0.0], [1.0, p["L2"], 0.0, -1.0, 0.0]])
    # lever forces F = -S Dh (compressive positive) for springs (k) and dampers (c)
    if layout == "conventional":
        Sk = np.diag([p["k1"] * beta[0], p["k2"] * beta[1]])
        Sc = np.diag([p["c1"] * beta[0], p["c2"] * beta[1]])
    elif layout == "interconnected":
        Sk = p["k"] * np.array([[beta[0], beta[1]], [beta[0], beta[1]]])
        Sc = p["c"] * np.array([[beta[0], beta[1]], [beta[0], beta[1]]])
    else:  # hybrid
        Sk = np.diag([p["k1"] * beta[0], p["k2"] * beta[1]]) + p["k"] * np.outer([1, 1], beta)
        Sc = np.diag([p["c1"] * beta[0], p["c2"] * beta[1]]) + p["c"] * np.outer([1, 1], beta)
    # arm loads N_i = lever_i F_i push the chassis up at its station and the wheel down: the
    # generalized force of N is W^T N with W the station's vertical velocity map (y, theta, z)
    W = np.array([[1.0, -p["L1"], -1.0, 0.0, 0.0], [1.0, p["L2"], 0.0, -1.0, 0.0]])
    L = np.diag(lever)
    K = W.T @ L @ Sk @ E
    C = W.T @ L @ Sc @ E
    # the seat spring-damper between the seat point (y - xs theta) and the upper body
    kr = mr * (2 * np.pi * p["f_r"]) ** 2
    cr = 2 * p["zeta_r"] * math.sqrt(kr * mr)
    s = np.array([1.0, -xs, 0.0, 0.0, -1.0])  # its compression rate per q'
    K += kr * np.outer(s, s)
    C += cr * np.outer(s, s)
    K[2, 2] += p["kt1"]
    K[3, 3] += p["kt2"]
    C[2, 2] += p["ct1"]
    C[3, 3] += p["ct2"]
    Kr = np.zeros((5, 2))
    Cr = np.zeros((5, 2))
    Kr[2, 0], Kr[3, 1], Cr[2, 0], Cr[3, 1] = p["kt1"], p["kt2"], p["ct1"], p["ct2"]
    return M, C, K, Kr, Cr


def halfcar_wk(layout: str, p: dict, v: float, cls_psd: float, band=(0.5, 80.0)) -> dict:
    """Seat and upper-body Wk RMS on an ISO 8608 road (point contact), by Simpson in ln f."""
    from scipy.integrate import simpson

    M, C, K, Kr, Cr = halfcar_matrices(layout, p)
    f = np.geomspace(*band, 2**16 + 1)
    tau = (p["L1"] + p["L2"]) / v
    out = {"seat": [], "rider": []}
    for fi in f:
        s = 2j * np.pi * fi
        u = np.array([1.0, np.exp(-s * tau)])  # road under the front wheel, the rear later
        q = np.linalg.solve(s * s * M + s * C + K, (Kr + s * Cr) @ u)
        out["seat"].append(s * s * (q[0] - p["x_seat"] * q[1]))
        out["rider"].append(s * s * q[4])
    gz = cls_psd * (f / v / 0.1) ** -2 / v  # ISO 8608, w = 2
    wk = np.abs(_wk(f)) ** 2
    return {
        k: math.sqrt(simpson(np.abs(np.array(h)) ** 2 * wk * gz * f, x=np.log(f)))
        for k, h in out.items()
    }


def _point_contact(name: str = "sport"):
    """The built-in set's linear idealization on point contacts (patch1 = patch2 = 0)."""
    ps = icsus.params.linear_idealization(icsus.params.builtin(name))
    return ps.with_values(patch1=0.0, patch2=0.0)


@pytest.mark.matrix(keep=1)
@pytest.mark.parametrize("layout", ["conventional", "interconnected", "hybrid"])
def test_seat_and_rider_wk_equal_an_independent_half_car(layout):
    """icsus ride (spectral, tyred, seated) against the numpy half-car: 1e-6 relative."""
    ps = _point_contact()
    res = R.ride_spectral(icsus.model(layout, wheels="tyred", rider="seated"), ps, "C", 20.0)
    ref = halfcar_wk(layout, dict(ps), 20.0, 256e-6)
    assert res.rms["seat_wk_accel"] == pytest.approx(ref["seat"], rel=1e-6)
    assert res.rms["rider_wk_accel"] == pytest.approx(ref["rider"], rel=1e-6)
    # the rider is not the seat: a figure that ignored the rider's state would fail here
    assert abs(ref["rider"] / ref["seat"] - 1) > 0.05


def test_the_reference_half_car_can_tell_a_rigid_rider():
    """The reference is sensitive to what it checks: a rider on a seat 100 times stiffer moves
    with the seat, and the seat figure of the seated model then tends to the rigid model's."""
    ps = _point_contact()
    stiff = dict(ps) | {"f_r": 500.0}
    ref = halfcar_wk("conventional", stiff, 20.0, 256e-6)
    rigid = R.ride_spectral(icsus.model("conventional", wheels="tyred"), ps, "C", 20.0)
    assert ref["rider"] == pytest.approx(ref["seat"], rel=1e-3)
    assert ref["seat"] == pytest.approx(rigid.rms["seat_wk_accel"], rel=1e-3)
    soft = halfcar_wk("conventional", dict(ps), 20.0, 256e-6)
    assert soft["seat"] > 1.05 * rigid.rms["seat_wk_accel"]


# --- invariance at rest ---------------------------------------------------------------------


@pytest.mark.parametrize("wheels", ["rigid", "tyred"])
@pytest.mark.parametrize("layout", ["conventional", "interconnected", "hybrid"])
def test_static_loads_are_the_rigid_riders(layout, wheels):
    """The centre of mass stays where it was: the static wheel loads are the rigid rider's."""
    ps = icsus.params.linear_idealization(icsus.params.builtin("sport"))
    a, b = (icsus.model(layout, wheels=wheels, rider=r) for r in ("rigid", "seated"))
    sa = dict(
        zip(a.statics_names, np.array(a.statics(ps.vector(a.parameter_names))).ravel(), strict=True)
    )
    sb = dict(
        zip(b.statics_names, np.array(b.statics(ps.vector(b.parameter_names))).ravel(), strict=True)
    )
    for k in ("R1_static", "R2_static"):
        assert sb[k] == pytest.approx(sa[k], rel=1e-14)


@functools.cache
def _lagrange(layout: str, wheels: str):
    from derivation import mechanics
    from derivation.layouts import LAYOUTS

    return mechanics.derive(LAYOUTS[layout], "linear", wheels, rider="seated")


@pytest.mark.slow
def test_split_body_has_the_whole_machines_mass_centre_and_inertia():
    """The Lagrange route's chassis and upper body, moved rigidly together (the upper body with
    the seat), have the mass matrix diag(m, I) of the rigid rider: exactly, in sympy."""
    from derivation.symbols import S

    lag = _lagrange("conventional", "rigid")
    rest = {s: 0 for s in (*lag.coordinates, *lag.velocities, *lag.accelerations)}
    M = lag.residual.jacobian(sp.Matrix(lag.accelerations)).xreplace(rest)
    T = sp.Matrix([[1, 0], [0, 1], [1, -S.x_seat]])  # (y, theta) -> (y, theta, y_r = seat)
    assert sp.simplify(T.T * M * T - sp.diag(S.m, S.I)) == sp.zeros(2, 2)
    # and the static equilibrium puts the weight m_r g on the seat spring
    (pre,) = [v for k, v in lag.statics.items() if k.name == "Fr_static"]
    assert sp.simplify(pre - S.m_r * S.g) == 0


# --- the rider mode -------------------------------------------------------------------------


@pytest.mark.parametrize("f_r, zeta_r", [(5.0, 0.4), (4.0, 0.2)])
def test_rider_mode_on_a_fixed_chassis_is_the_closed_form(f_r, zeta_r):
    """On a chassis held by very stiff, undamped springs the rider mode is the seat's own:
    wn = f_r, zeta = zeta_r, f_d = f_r sqrt(1 - zeta_r**2)."""
    ps = icsus.params.linear_idealization(icsus.params.builtin("sport"))
    ps = ps.with_values(k1=1e13, k2=1e13, c1=0.0, c2=0.0, c1_rebound=0.0, c2_rebound=0.0)
    ps = ps.with_values(f_r=f_r, zeta_r=zeta_r)
    res = icsus.analysis.modes.modes(icsus.model("conventional", rider="seated"), ps)
    (mode,) = [md for md in res.modes if abs(md.wn_hz - f_r) < 0.5]
    assert mode.wn_hz == pytest.approx(f_r, rel=1e-6)
    assert mode.damping_ratio == pytest.approx(zeta_r, rel=1e-6)
    assert mode.damped_frequency_hz == pytest.approx(f_r * math.sqrt(1 - zeta_r**2), rel=1e-6)


def test_modes_show_the_rider_mode():
    """With the built-in rider the modes of a tyred machine hold a mode led by y_r near f_r."""
    ps = icsus.params.linear_idealization(icsus.params.builtin("sport"))
    res = icsus.analysis.modes.modes(
        icsus.model("conventional", wheels="tyred", rider="seated"), ps
    )
    assert "y_r" in res.coordinates
    rigid = icsus.analysis.modes.modes(icsus.model("conventional", wheels="tyred"), ps)
    assert len(res.modes) == len(rigid.modes) + 1
    xs = ps["x_seat"]

    def on_its_seat(md):  # the upper body's motion relative to the seat, over the seat's
        seat = md.shape["y"] - xs * md.shape["theta"]
        return abs(md.shape["y_r"] - seat) / abs(seat)

    def led_by_rider(md):
        return max(md.shape, key=lambda c: abs(md.shape[c])) == "y_r"

    led = [md for md in res.modes if led_by_rider(md) and on_its_seat(md) > 1.0]
    assert len(led) == 1 and 4.0 < led[0].wn_hz < 8.0


# --- the Lagrange cross-check ---------------------------------------------------------------

_INPUTS = ("Ft2", "Fb1", "Fb2", "zr1", "zr2", "zr1dot", "zr2dot")


def _point(seed: int) -> dict:
    from derivation.symbols import S
    from tests._family_points import linear_point

    v = linear_point(np.random.default_rng(seed))
    v[S.r1] = v[S.l1] * np.cos(v[S.alpha1])  # the conservative geometry of the cross-check
    v[S.r2] = v[S.l2] * np.cos(v[S.alpha2])
    v[S.d2] = v[S.d1] * v[S.L1] / v[S.r1] * v[S.r2] / v[S.L2]  # and the pitch-free equilibrium
    # no suspension damping: the asymmetric dampers' linearization at rest is the bounded
    # suspension's to check (tests/test_mechanics_crosscheck.py); the rider's damper stays
    for n in ("c", "c1", "c2", "c_rebound", "c1_rebound", "c2_rebound"):
        v[getattr(S, n)] = 0.0
    rng = np.random.default_rng(seed + 100)
    v |= {S.m_r: rng.uniform(30, 60), S.f_r: rng.uniform(3, 7), S.zeta_r: rng.uniform(0.1, 0.6)}
    v |= {S.x_seat: rng.uniform(-0.3, 0.1), S.z_seat: rng.uniform(0.0, 0.3)}
    return v


@pytest.mark.slow
@pytest.mark.parametrize(
    ("layout", "wheels"), [("conventional", "tyred"), ("interconnected", "rigid")]
)
def test_force_route_of_the_seated_rider_equals_lagrange(layout, wheels):
    """The generated seated model's linearization (force route: the seat load, the balances
    solved jointly) against Lagrange's M, C, K and road matrices of the split body (energies)."""
    from derivation.symbols import S
    from tests import _derived

    lag = _lagrange(layout, wheels)
    spec = _derived.specs()[(layout, "linear", wheels, "seated")]
    q, qd, qdd = lag.coordinates, lag.velocities, lag.accelerations
    u = [getattr(S, n) for n in _INPUTS]
    rest = {s: 0 for s in (*q, *qd, *qdd, *u)}
    n = len(q)
    assert [s.name for s in spec.states[:n]] == [s.name for s in q]
    for seed in (1, 2):
        at = {k: sp.Float(val, 30) for k, val in _point(seed).items()}
        res = lag.residual.xreplace(at)

        def num(e):
            return np.array(e.xreplace(rest).evalf(30), dtype=float)

        M, K, C, B = (num(res.jacobian(sp.Matrix(x))) for x in (qdd, q, qd, u))
        np.testing.assert_allclose(num(res), 0.0, atol=1e-9)  # the same static equilibrium
        acc = sp.Matrix(spec.xdot[n:]).xreplace(at)
        got = np.hstack(
            [num(acc.jacobian(sp.Matrix(spec.states))), num(acc.jacobian(sp.Matrix(u)))]
        )
        want = -np.linalg.solve(M, np.hstack([K, C, B]))
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())


# --- bad input and refusals -----------------------------------------------------------------


@pytest.mark.parametrize(
    ("key", "value", "words"),
    [
        ("f_r", 0.0, "f_r = 0"),
        ("f_r", -1.0, "f_r = -1"),
        ("zeta_r", -0.1, "zeta_r = -0.1"),
        ("m_r", 229.0, "m_r = 229"),
        ("m_r", 400.0, "m_r = 400"),
    ],
)
def test_bad_rider_parameters_are_refused_naming_the_key(key, value, words):
    ps = icsus.params.builtin("sport")
    with pytest.raises(ParameterError) as err:
        ps.with_values(**{key: value})
    msg = str(err.value)
    assert words in msg and "\n" not in msg


def test_a_rider_that_takes_all_the_pitch_inertia_is_refused():
    ps = icsus.params.builtin("sport")
    with pytest.raises(ParameterError, match="m_r = 200 kg.*pitch inertia"):
        ps.with_values(m_r=200.0, x_seat=-0.6)


def test_seated_rider_with_exact_kinematics_is_refused_in_one_line():
    with pytest.raises(ModelError, match="linear kinematics"):
        icsus.model("hybrid", kinematics="exact", rider="seated")
    with pytest.raises(ModelError, match="unknown rider"):
        icsus.model("hybrid", rider="standing")


def test_rigid_models_do_not_take_the_rider_parameters(tmp_path):
    from icsus.cli import main

    rc = main(["ride", "--model", "hybrid", "--set", "f_r=4"])
    assert rc == 2


def test_cli_rider_option_and_bad_values(capsys):
    from icsus.cli import main

    assert main(["ride", "--model", "conventional", "--rider", "seated", "--json"]) == 0
    import json

    out = json.loads(capsys.readouterr().out)
    assert out["rms"]["rider_wk_accel"] > 0 and "seated rider" in out["model"]
    for bad in ("f_r=0", "zeta_r=-1", "m_r=300"):
        assert main(["ride", "--model", "conventional", "--rider", "seated", "--set", bad]) == 2
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and bad.split("=")[0] in err and "Traceback" not in err
    for cmd in (["modes"], ["frf"], ["simulate", "--maneuver", "bump"]):
        assert (
            main(
                [*cmd, "--model", "hybrid", "--rider", "seated", "--quiet"]
                if cmd[0] == "simulate"
                else [*cmd, "--model", "hybrid", "--rider", "seated"]
            )
            == 0
        )
        assert "seated rider" in capsys.readouterr().out or cmd[0] == "simulate"


# --- time against spectral, with the rider and the contact patches on ------------------------


def test_a_periodic_road_holds_its_harmonics_orthogonal_over_one_period():
    """The mean square of the road over any stretch of one period is the sum of its harmonics'
    powers a**2/2, for every seed: no leakage, no scatter (the root of the time method's
    seed-to-seed spread on the profile's own grid)."""
    from icsus.inputs import road

    period, dx = 300.0, 0.025
    for seed in (0, 7):
        x, z = road.iso8608_profile(
            "C", 700.0, dx, seed=seed, n_min=0.025, n_max=4.0, period_m=period
        )
        n, a, _ = road.iso8608_harmonics(
            "C", 700.0, dx, seed=seed, n_min=0.025, n_max=4.0, period_m=period
        )
        m = round(period / dx)
        np.testing.assert_allclose(z[m : 2 * m], z[:m], atol=1e-15)  # it repeats
        for start in (0, 1234, m // 3):
            assert np.mean(z[start : start + m] ** 2) == pytest.approx(np.sum(a**2) / 2, rel=1e-12)
        dn = 1 / period  # the bins [n - dn/2, n + dn/2] cover the band to half a bin
        assert n[0] - dn / 2 == pytest.approx(0.025, abs=0.501 * dn)
        assert n[-1] + dn / 2 == pytest.approx(4.0, abs=0.501 * dn)
        np.testing.assert_allclose(np.diff(n), dn, rtol=1e-9)
    # on the whole profile's grid the same stretch is a random draw around that sum
    x, z = road.iso8608_profile("C", 700.0, dx, seed=0, n_min=0.025, n_max=4.0)
    n, a, _ = road.iso8608_harmonics("C", 700.0, dx, seed=0, n_min=0.025, n_max=4.0)
    m = round(period / dx)
    assert abs(np.mean(z[:m] ** 2) / (np.sum(a**2) / 2) - 1) > 1e-3


@pytest.mark.slow
def test_time_and_spectral_methods_agree_with_the_rider_and_the_filter_on():
    """ride --method time on the seated rider with 0.1 m contact patches (a class A road: the
    tyres stay on it, the model is linear) against the spectral method: every RMS within 3e-4
    (the digital Wk and Wd filters' own error, 0.07 % below 20 Hz; the unweighted figures to
    2e-5), for each seed alike: the standard error is below 1e-6, and the deviation is not a
    scatter of the seeds."""
    ps = icsus.params.linear_idealization(icsus.params.builtin("sport"))
    assert ps["patch1"] == ps["patch2"] == 0.1
    m = icsus.model("conventional", wheels="tyred", rider="seated")
    spec = R.ride_spectral(m, ps, "A", 20.0)
    tim = R.ride_time(m, ps, "A", 20.0, seeds=(0, 1, 2))
    assert tim.lift_fraction == {"1": 0.0, "2": 0.0}
    weighted = {"seat_wk_accel", "rider_wk_accel", "seat_wd_accel_x", "a_v"}
    for k in R.RIDE_QUANTITIES:
        s, t, se = spec.rms[k], tim.rms[k], tim.stderr[k]
        assert t == pytest.approx(s, rel=3e-4 if k in weighted else 2e-5), k
        assert se <= 1e-6 * s, k
    assert tim.rms["rider_wk_accel"] < 0.95 * tim.rms["seat_wk_accel"]  # the rider is in it


def test_the_readme_table_of_what_the_rider_changes():
    """Every number of the README's rider table, computed again (tyred, class C, 20 m/s)."""
    from pathlib import Path

    text = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    rows = [ln for ln in text.splitlines() if ln.startswith(("| sport | ", "| street | "))]
    rows = [ln for ln in rows if ln.count("|") == 6 and "%" in ln]
    assert len(rows) == 6
    for row in rows:
        name, layout, rigid, seat, body = (c.strip() for c in row.strip("|").split("|"))
        ps = icsus.params.builtin(name)
        r0 = R.ride_spectral(icsus.model(layout, wheels="tyred"), ps, "C", 20.0)
        r1 = R.ride_spectral(icsus.model(layout, wheels="tyred", rider="seated"), ps, "C", 20.0)
        a, b, c = (
            r.rms[k]
            for r, k in ((r0, "seat_wk_accel"), (r1, "seat_wk_accel"), (r1, "rider_wk_accel"))
        )
        assert float(rigid) == pytest.approx(a, abs=5e-4)
        for cell, value in ((seat, b), (body, c)):
            number, pct = cell.split(" (")
            assert float(number) == pytest.approx(value, abs=5e-4)
            assert float(pct.replace("−", "-").split()[0]) == round(100 * (value / a - 1))


def test_report_states_what_the_rider_changes_from_its_numbers():
    """The report's ride section rides the seated rider and shows the rigid rider's seat once;
    its sentence follows the numbers (and is left out for numbers without the rigid figure)."""
    from icsus.report import ride as section
    from tests.test_ride import _ride_numbers

    assert section.RIDER == "seated"
    nums = _ride_numbers(wk=(1.1, 2.3, 2.5))
    assert section.conclusion_rider(nums) is None
    assert len(section.conclusions(nums)) == 3
    for d, (rigid, body) in zip(
        nums.layouts.values(), ((0.9, 0.7), (2.0, 2.0), (2.3, 2.6)), strict=True
    ):
        d["rigid_seat_wk_accel"], d["rider_wk_accel"] = rigid, body
    text = section.conclusion_rider(nums)
    assert "+22 % (interconnected), +15 % (conventional), +9 % (hybrid)" in text
    assert "-36 % (interconnected), -13 % (conventional), +4 % (hybrid)" in text
    assert section.conclusions(nums)[1] == text


def test_the_road_manoeuvre_rides_each_tyre_on_its_contact_patch():
    """One effective road: simulate's road manoeuvre feeds each tyre the moving average of the
    profile over its patch (icsus.inputs.road.envelope, whose gain the spectral method applies), and
    the plain profile on point contacts."""
    from scipy.interpolate import make_interp_spline

    from icsus.inputs import road
    from icsus.inputs.maneuvers import maneuver

    ps = icsus.params.builtin("sport")
    wb = ps["L1"] + ps["L2"]
    man = maneuver("road", cls="C", v=20.0, seed=4)
    t = np.linspace(0.5, 2.0, 7)
    for p1, p2 in ((0.1, 0.16), (0.0, 0.0)):
        sig = man.prepare(ps.with_values(patch1=p1, patch2=p2), 3.0)
        u = np.array([np.array(sig.function(ti)).ravel() for ti in t])
        pad = max(p1, p2)
        x, z = man.profile(20.0 * 3.0 + wb + 1.0 + pad)
        for col, patch, at in ((0, p1, 0.5 * pad + wb + 20.0 * t), (1, p2, 0.5 * pad + 20.0 * t)):
            want = make_interp_spline(x, road.envelope(x, z, patch), k=3)(at)
            np.testing.assert_allclose(u[:, col], want, atol=1e-7)
        if p1 > 0:  # the averaged road is not the raw one
            raw = make_interp_spline(x, z, k=3)(0.5 * pad + wb + 20.0 * t)
            assert np.max(np.abs(u[:, 0] - raw)) > 2e-5
