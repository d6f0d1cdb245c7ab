"""The rear monoshock linkage (rocker and pull-rod four-bar) and the monoshock models.

The linkage's generated curves (derivation/elements_monoshock.py -> generated/monoshock.py) are
checked against an independent closure: the rocker angle solved numerically by scipy from the
pull-rod's length, the motion ratio and the wheel rate then taken by finite differences of the
unit length over the wheel travel. The GSX-R1000 K1 linkage of Sharp, Evangelou & Limebeer (2004)
is the test data (tests/data/gsxr1000_monoshock.toml), on the linear idealization of the sport set.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy.optimize import brentq

import icsus
from derivation import elements_monoshock as EM
from derivation import mechanics
from derivation.algebra import expand_deferred
from derivation.layouts import LAYOUTS
from derivation.symbols import S
from icsus import params as PR
from icsus.engine import monoshock as MS
from icsus.errors import ParameterError
from tests import _derived

DATA = Path(__file__).parent / "data" / "gsxr1000_monoshock.toml"
_DOC = tomllib.loads(DATA.read_text())
SOURCES = _DOC.pop("sources")
KEYS = dict(_DOC)
PS = PR.linear_idealization(PR.builtin("sport")).with_values(**KEYS)
POINTS = ("A", "Q", "B", "C", "D")


# --- an independent closure: numpy and scipy only -----------------------------------------------
def _pts(p) -> dict[str, np.ndarray]:
    return {
        n: np.array([p[f"ms_x{n.lower()}"], p[f"ms_z{n.lower()}"]], dtype=float) for n in POINTS
    }


def _rot(v, a):
    c, s = np.cos(a), np.sin(a)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def rocker_angle(p, psi: float) -> float:
    """The rocker's rotation where the pull-rod, of its reference length, reaches the swingarm's
    eye at the swingarm rotation ``psi`` (brentq on the branch of the reference); nan if none."""
    P = _pts(p)
    rod = np.linalg.norm(P["B"] - P["A"])
    A = _rot(P["A"], psi)

    def gap(g):
        return np.linalg.norm(P["Q"] + _rot(P["B"] - P["Q"], g) - A) - rod

    # the reference branch: gamma = 0 at psi = 0 is a simple root; bracket it within +-60 deg
    grid = np.linspace(-1.0, 1.0, 401)
    vals = np.array([gap(g) for g in grid])
    near = np.argsort(np.abs(grid))  # the root nearest the reference rotation
    for i in near:
        if i + 1 < grid.size and np.sign(vals[i]) != np.sign(vals[i + 1]):
            return brentq(gap, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15)
        if i > 0 and np.sign(vals[i - 1]) != np.sign(vals[i]):
            return brentq(gap, grid[i - 1], grid[i], xtol=1e-15, rtol=1e-15)
    return float("nan")


def unit_length(p, psi: float) -> float:
    P = _pts(p)
    g = rocker_angle(p, psi)
    C = P["Q"] + _rot(P["C"] - P["Q"], g)
    return float(np.linalg.norm(C - P["D"]))


def wheel_travel(p, psi: float) -> float:
    return p["l2"] * (np.sin(p["alpha2"]) - np.sin(p["alpha2"] + psi))


def fd_motion_ratio(p, psi: float, h: float = 1e-5) -> float:
    du = -(unit_length(p, psi + h) - unit_length(p, psi - h))
    return du / (wheel_travel(p, psi + h) - wheel_travel(p, psi - h))


def fd_wheel_rate(p, psi: float, f0: float, h: float = 2e-4) -> float:
    """d2V/dq2 of V = f0 u + k u**2/2 by central differences in psi (parametric in q)."""
    l0 = unit_length(p, 0.0)

    def V(s):
        u = l0 - unit_length(p, s)
        return f0 * u + p["ms_k"] * u**2 / 2

    def dVdq(s):
        return (V(s + h) - V(s - h)) / (wheel_travel(p, s + h) - wheel_travel(p, s - h))

    return (dVdq(psi + h) - dVdq(psi - h)) / (wheel_travel(p, psi + h) - wheel_travel(p, psi - h))


# --- the linkage's curves -------------------------------------------------------------------------
def test_every_value_has_a_source():
    assert set(SOURCES) == set(KEYS)
    assert all("Sharp, Evangelou & Limebeer 2004" in s for s in SOURCES.values())


def test_closure_matches_the_independent_solve_over_the_travel():
    """Unit length and rocker angle of the closed form against scipy's root of the loop."""
    travel = MS.check_linkage(PS)
    lk = MS.linkage(PS)
    psi = np.linspace(travel.psi_bump, travel.psi_droop, 25)
    c = lk.curves(psi)
    want_g = [rocker_angle(PS, s) for s in psi]
    want_l = [unit_length(PS, s) for s in psi]
    np.testing.assert_allclose(c["rocker_angle"], want_g, rtol=0, atol=1e-12)
    np.testing.assert_allclose(c["unit_length"], want_l, rtol=0, atol=1e-12)
    # the travel's ends are where the unit reaches its published length range
    assert unit_length(PS, travel.psi_bump) == pytest.approx(KEYS["ms_lmin"], abs=1e-10)
    assert unit_length(PS, travel.psi_droop) == pytest.approx(KEYS["ms_lmax"], abs=1e-10)
    assert wheel_travel(PS, travel.psi_bump) == pytest.approx(travel.bump, abs=1e-12)
    assert -wheel_travel(PS, travel.psi_droop) == pytest.approx(travel.droop, abs=1e-12)


def test_motion_ratio_matches_finite_differences_of_the_closure_over_the_travel():
    travel = MS.check_linkage(PS)
    lk = MS.linkage(PS)
    psi = np.linspace(travel.psi_bump, travel.psi_droop, 25)
    got = lk.curves(psi)["motion_ratio"]
    want = np.array([fd_motion_ratio(PS, s) for s in psi])
    np.testing.assert_allclose(got, want, rtol=1e-7)
    # a rising rate: the motion ratio grows into bump over the whole travel
    assert np.all(np.diff(got) < 0)  # psi runs from bump to droop


def test_motion_ratio_slope_matches_finite_differences_of_the_motion_ratio():
    travel = MS.check_linkage(PS)
    lk = MS.linkage(PS)
    h = 1e-4
    for s in np.linspace(travel.psi_bump + 2 * h, travel.psi_droop - 2 * h, 9):
        want = (fd_motion_ratio(PS, s + h) - fd_motion_ratio(PS, s - h)) / (
            wheel_travel(PS, s + h) - wheel_travel(PS, s - h)
        )
        assert lk.curves([s])["motion_ratio_slope"][0] == pytest.approx(want, rel=1e-5)


def test_wheel_rate_is_k_mr_squared_plus_the_geometric_term_of_the_preload():
    """The generated wheel rate against d2V/dq2 of the independent closure, and against
    ms_k MR**2 + (F_u0 + ms_k u) dMR/dq from the curves; at static the second term is the
    preload's geometric term F_u0 dMR/dq."""
    travel = MS.check_linkage(PS)
    lk = MS.linkage(PS)
    f0 = MS.static_unit_force(icsus.model("monoshock"), PS)
    assert 500.0 < f0 < 5000.0
    for s in np.linspace(travel.psi_bump + 1e-3, travel.psi_droop - 1e-3, 9):
        c = {k: v[0] for k, v in lk.curves([s], f0).items()}
        closed = (
            KEYS["ms_k"] * c["motion_ratio"] ** 2
            + (f0 + KEYS["ms_k"] * c["unit_compression"]) * c["motion_ratio_slope"]
        )
        assert c["wheel_rate"] == pytest.approx(closed, rel=1e-12)
        assert c["wheel_rate"] == pytest.approx(fd_wheel_rate(PS, s, f0), rel=2e-5)
    c0 = {k: v[0] for k, v in lk.curves([0.0], f0).items()}
    geometric = c0["wheel_rate"] - KEYS["ms_k"] * c0["motion_ratio"] ** 2
    assert geometric == pytest.approx(f0 * c0["motion_ratio_slope"], rel=1e-12)
    assert geometric > 0  # a rising rate: the preload stiffens the wheel


def _lever(model, ps, y, theta):
    x = np.zeros(model.nx)
    x[0], x[1] = y, theta
    out = dict(
        zip(
            model.output_names,
            np.array(
                model.outputs(
                    x, np.zeros(model.nu), icsus.engine.numeric.parameter_vector(model, ps)
                )
            ).ravel(),
            strict=True,
        )
    )
    return out["F2"], out["delta2"]


@pytest.mark.parametrize("kinematics", ["linear", "exact"])
def test_models_rear_rate_at_static_is_the_linkage_rate(kinematics):
    """dF2/d(delta2) of the generated model at static (rear lever only moving: y = L1 theta in
    the linear kinematics) equals ms_k u'(0)**2 + F_u0 u''(0) of the independent closure, per
    lever-tip travel x = -d2 psi: the Taylor rate of the linear model, the slope of the exact one."""
    model = icsus.model("monoshock", kinematics)
    ps = PS
    if kinematics == "exact":
        pytest.importorskip("casadi")
    f0 = MS.static_unit_force(model, ps)
    d2 = ps["d2"]
    h = 1e-5
    u = [unit_length(ps, 0.0) - unit_length(ps, s) for s in (-h, 0.0, h)]
    u1, u2 = (u[2] - u[0]) / (2 * h), (u[2] - 2 * u[1] + u[0]) / h**2
    want = (ps["ms_k"] * u1**2 + f0 * u2) / d2**2
    eps = 1e-6
    L1 = ps["L1"]
    (fa, da), (fb, db) = (_lever(model, ps, L1 * t, t) for t in (eps, -eps))
    assert (fa - fb) / (da - db) == pytest.approx(want, rel=1e-4)


def test_linear_model_equals_a_half_car_with_the_linkage_wheel_rate():
    """Undamped frequencies of the linear rigid model against a half-car of the wheel rates
    k1 beta1**2 (front) and the linkage's rate (rear), built here with numpy."""
    model = icsus.model("monoshock")
    ps = PS
    f0 = MS.static_unit_force(model, ps)
    h = 1e-5
    u = [unit_length(ps, 0.0) - unit_length(ps, s) for s in (-h, 0.0, h)]
    u1, u2 = (u[2] - u[0]) / (2 * h), (u[2] - 2 * u[1] + u[0]) / h**2
    q1 = ps["l2"] * np.cos(ps["alpha2"])  # linear: q2 = -l2 cos(alpha2) psi
    K2 = (ps["ms_k"] * u1**2 + f0 * u2) / (q1 * ps["r2"])  # dR2/dq2 = (d2/r2) K beta2
    assert MS.static_wheel_rate(model, ps) == pytest.approx(K2, rel=1e-6)
    exact_model = icsus.model("monoshock", "exact")
    f0_exact = MS.static_unit_force(exact_model, ps)
    assert MS.static_wheel_rate(exact_model, ps) == pytest.approx(
        fd_wheel_rate(ps, 0.0, f0_exact), rel=2e-5
    )
    beta1 = ps["d1"] / (ps["l1"] * np.cos(ps["alpha1"]))
    K1 = ps["k1"] * beta1 * ps["d1"] / ps["r1"]
    L1, L2 = ps["L1"], ps["L2"]
    K = np.array([[K1 + K2, -K1 * L1 + K2 * L2], [-K1 * L1 + K2 * L2, K1 * L1**2 + K2 * L2**2]])
    M = np.diag([ps["m"], ps["I"]])
    want = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * np.pi)
    got = np.sort([m.undamped_frequency_hz for m in icsus.analysis.modes.modes(model, ps).modes])
    np.testing.assert_allclose(got, want, rtol=1e-6)


# --- the Lagrange cross-check ---------------------------------------------------------------------
def _gsxr_point(rng) -> dict:
    from tests._family_points import exact_point

    v = exact_point(rng)
    v |= {getattr(S, k): float(val) for k, val in KEYS.items() if k not in ("ms_lmin", "ms_lmax")}
    return v


def _no_stops(vals: dict) -> dict:
    return vals | dict.fromkeys((S.kbump1, S.kbump2, S.ktop1, S.ktop2), 0.0)


def test_exact_force_route_equals_lagrange():
    """The emitted exact monoshock model (force route: the element's force and its x-dependent
    damping through the closure) against Lagrange's equations of the same element's potential
    and Rayleigh dissipation (sympy.physics.mechanics), at random states, rigid wheels, in 30
    digits. The end stops are left out: with stops engaged the two exact routes differ by ~1e-9
    relative in pitch for the conventional layout too (the stop force at the contact against
    the potential of the travel; not this element's)."""
    from tests.test_mechanics_crosscheck import INPUTS, force_residual

    lag = mechanics.derive(LAYOUTS["monoshock"], "exact", "rigid")
    spec = _derived.spec("monoshock", "exact", "rigid")
    res_f, res_l = force_residual(spec, False), lag.residual
    rng = np.random.default_rng(25)
    for _ in range(3):
        vals = _no_stops(_gsxr_point(rng))
        x = [rng.normal(scale=0.02) for _ in spec.states]
        u = [rng.normal(scale=300.0) for _ in range(3)] + [rng.normal(scale=0.01) for _ in range(4)]
        a = [rng.normal() for _ in lag.accelerations]
        at = dict(zip((*lag.accelerations, *spec.states, *INPUTS), (*a, *x, *u), strict=True))
        at |= {s: vals[s] for s in spec.parameters}
        at = {k: sp.Float(v, 30) for k, v in at.items()}

        got, want = ([sp.N(expand_deferred(e.xreplace(at)), 30) for e in r] for r in (res_f, res_l))
        scale = max(abs(w) for w in want)
        assert scale > 1
        assert max(abs(g - w) for g, w in zip(got, want, strict=True)) < 1e-20 * scale


def test_linear_force_route_equals_lagrange_at_rest():
    """The linear model's M, K, C, B and rest residual against Lagrange's equations of the
    linearized element (conservative geometry r_i = l_i cos(alpha_i), as for the other linear
    layouts): the Taylor rate and damping of the linkage enter both routes alike (C has the
    rear unit's damping ms_c u'(0)**2 alone here)."""
    from tests.test_mechanics_crosscheck import force_residual, matrices

    lag = mechanics.derive(LAYOUTS["monoshock"], "linear", "rigid")
    spec = _derived.spec("monoshock", "linear", "rigid")
    args = (lag.coordinates, lag.velocities, lag.accelerations)
    rng = np.random.default_rng(26)
    for _ in range(2):
        vals = _no_stops(_gsxr_point(rng))
        # the front damper left out: its Max(v, 0) laws have no derivative at v = 0, where the
        # two routes' Jacobians take sympy's Heaviside(0) = 1/2 in different places
        vals |= {S.c1: 0.0, S.c1_rebound: 0.0}
        vals[S.r1] = vals[S.l1] * np.cos(vals[S.alpha1])
        vals[S.r2] = vals[S.l2] * np.cos(vals[S.alpha2])
        at = {s: sp.Float(vals[s], 30) for s in spec.parameters}
        mf = matrices([expand_deferred(e.xreplace(at)) for e in force_residual(spec, False)], *args)
        ml = matrices([expand_deferred(e.xreplace(at)) for e in lag.residual], *args)
        for key in ("M", "K", "C", "B", "rest"):
            got = [sp.N(v, 30) for v in mf[key]]
            want = [sp.N(v, 30) for v in ml[key]]
            big = max([abs(w) for w in want] + [1])
            # 1e-14: r_i = l_i cos(alpha_i) enters as a double here and symbolically there
            assert max(abs(g - w) for g, w in zip(got, want, strict=True)) < 1e-14 * big, key
        K = sp.Matrix(ml["K"]).evalf(30)
        assert abs(K[0, 1] - K[1, 0]) < 1e-14 * abs(K[1, 1])  # a Hessian: symmetric


def test_linear_element_is_the_taylor_expansion_of_the_exact_one():
    """The linear element's potential is the exact one's expansion to second order at x = 0."""
    x = sp.Symbol("x", real=True)
    exact, lin = EM.MonoshockUnit("rear"), EM.MonoshockUnit("rear").linearized()
    V = expand_deferred(exact.potential(x))
    Vl = expand_deferred(lin.potential(x))
    vals = {getattr(S, k): v for k, v in KEYS.items() if k.startswith("ms_")} | {
        S.d2: 0.12,
        S.F20: 800.0,
    }
    V, Vl = V.xreplace(vals), Vl.xreplace(vals)
    for n in range(3):
        assert float(sp.diff(V, x, n).subs(x, 0)) == pytest.approx(
            float(sp.diff(Vl, x, n).subs(x, 0)), rel=1e-10, abs=1e-12
        )
    assert exact.spring_force(sp.S.Zero) == S.F20  # the preload is the static force, exactly
    for el in (exact, lin):  # force = dV/dx + dD/dv
        v = sp.Symbol("v", real=True)
        f = expand_deferred(el.force(x, v) - sp.diff(el.potential(x), x))
        d = expand_deferred(sp.diff(el.dissipation_at(x, v), v))
        pt = vals | {x: 0.01, v: 0.3}
        assert float((f - d).xreplace(pt)) == pytest.approx(0.0, abs=1e-9)


# --- bad input --------------------------------------------------------------------------------------
def _folding_rocker() -> dict[str, float]:
    """The rocker's pull-rod eye moved to 0.3 rad off the line from its pivot to the swingarm's
    eye (same arm length): rocker and pull-rod fold straight early in bump (a toggle)."""
    Q = np.array([PS["ms_xq"], PS["ms_zq"]])
    e = np.array([PS["ms_xa"], PS["ms_za"]]) - Q
    rb = np.hypot(PS["ms_xb"] - Q[0], PS["ms_zb"] - Q[1])
    B = Q + rb * _rot(e / np.linalg.norm(e), 0.3)
    return {"ms_xb": float(B[0]), "ms_zb": float(B[1])}


def test_linkage_that_cannot_assemble_is_refused_naming_the_travel():
    bad = PS.with_values(**_folding_rocker())
    with pytest.raises(ParameterError) as info:
        MS.check_linkage(bad)
    msg = str(info.value)
    assert "\n" not in msg and "does not assemble at rear wheel travel q2 = " in msg
    q = float(msg.split("q2 = ")[1].split(" m")[0])
    assert 0.0 < q < 0.07  # in bump, inside the unit's stroke

    # the named travel is where the independent closure stops having a root
    def psi(qq):
        return np.arcsin(np.sin(bad["alpha2"]) - qq / bad["l2"]) - bad["alpha2"]

    assert np.isfinite(rocker_angle(bad, psi(0.99 * q)))
    assert np.isnan(rocker_angle(bad, psi(1.01 * q)))


def test_non_positive_lengths_are_refused():
    with pytest.raises(ParameterError, match=r"the rocker arm \|QB\| .* is 0 m"):
        MS.check_linkage(PS.with_values(ms_xb=PS["ms_xq"], ms_zb=PS["ms_zq"]))
    with pytest.raises(ParameterError, match=r"the unit \|CD\| .* is 0 m"):
        MS.check_linkage(PS.with_values(ms_xd=PS["ms_xc"], ms_zd=PS["ms_zc"]))
    with pytest.raises(ParameterError, match="ms_lmin .* must be > 0"):
        PS.with_values(ms_lmin=0.0)
    with pytest.raises(ParameterError, match="outside ms_lmin..ms_lmax"):
        MS.check_linkage(PS.with_values(ms_lmax=0.30))


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "icsus", *args], capture_output=True, text=True, timeout=300
    )


def _sets(values) -> list[str]:
    return [a for k, v in values.items() for a in ("--set", f"{k}={v!r}")]


def test_cli_refuses_a_linkage_that_cannot_assemble_in_one_line():
    r = _cli("modes", "--model", "monoshock", *_sets(KEYS | _folding_rocker()))
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "q2 = " in lines[0] and "Traceback" not in r.stderr


# --- routes ---------------------------------------------------------------------------------------
def test_modes_route_runs_with_the_linkage(tmp_path):
    r = _cli("modes", "--model", "monoshock", *_sets(KEYS), "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert "modes" in json.dumps(doc)


@pytest.mark.matrix(keep=1)
@pytest.mark.parametrize(
    ("kinematics", "wheels", "maneuver"),
    [
        ("linear", "tyred", "braking"),
        ("exact", "rigid", "braking"),
        ("exact", "tyred", "traction-step"),
    ],
)
def test_simulate_route_runs_with_the_linkage(kinematics, wheels, maneuver):
    r = _cli(
        "simulate",
        "--model",
        "monoshock",
        "--kinematics",
        kinematics,
        "--wheels",
        wheels,
        "--maneuver",
        maneuver,
        *_sets(KEYS),
        "--json",
    )
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert np.isfinite(doc["R2"]["min"]) and doc["R2"]["unit"] == "N"
