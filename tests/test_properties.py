"""Property-based tests over random physically valid parameter sets built around the 'sport' set."""

from __future__ import annotations

import functools
import math

import casadi as ca
import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import icsus
from derivation import generate
from icsus.engine.statics import equilibrium
from icsus.params import builtin, linear_idealization
from tests import _derived as _derived_specs

#: the properties (energy, mirror symmetry, scaling) are the linear model's: the linear
#: idealization of sport (no stops, symmetric dampers); generated == derived is checked on
#: EVERY, bounded sport with the gsxr1000's fork and monoshock keys, so every term is evaluated
SPORT = linear_idealization(builtin("sport"))
EVERY = {**dict(builtin("gsxr1000")), **dict(builtin("sport"))}
LAYOUTS = ("interconnected", "conventional", "hybrid")
ALL = sorted(generate.REGISTRY)  # every model, kinematics and wheel variant
#: The same, with the exact-kinematics models marked slow (symbolic comparisons take seconds).
ALL_EXACT_SLOW = [
    pytest.param(k, id="/".join(k), marks=[pytest.mark.slow] if "exact" in k else []) for k in ALL
]

# scaled by a factor in [0.6, 1.6]; everything else is kept or re-derived
SCALED = ("m", "I", "L1", "L2", "H", "l1", "l2", "d1", "d2", "k", "c", "k1", "c1", "k2", "c2")
MASSLIKE = ("m", "I", "k", "c", "k1", "c1", "k2", "c2")  # scaled together: modes unchanged
MIRROR = (
    ("L1", "L2"),
    ("l1", "l2"),
    ("alpha1", "alpha2"),
    ("d1", "d2"),
    ("r1", "r2"),
    ("h1", "h2"),
    ("k1", "k2"),
    ("c1", "c2"),
    ("c1_rebound", "c2_rebound"),
    ("bump1", "bump2"),
    ("droop1", "droop2"),
    ("kbump1", "kbump2"),
    ("ktop1", "ktop2"),
)

SETTINGS = settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)


def _balanced(p: dict[str, float]) -> dict[str, float]:
    """Consistent geometry as in the sport set: r_i = l_i cos(alpha_i) (conservative), pivot
    heights h_i = rho_i + l_i sin(alpha_i), pivot positions from L_i, H (exact kinematics), and d2
    chosen so that d1*L1/r1 == d2*L2/r2 (the interconnected layout's pitch-free equilibrium)."""
    p = dict(p)
    for i in "12":
        p[f"r{i}"] = p[f"l{i}"] * math.cos(p[f"alpha{i}"])
        p[f"h{i}"] = p[f"rho{i}"] + p[f"l{i}"] * math.sin(p[f"alpha{i}"])
        p[f"zp{i}"] = -p["H"] + p[f"h{i}"]
    p["xp1"] = p["L1"] - p["r1"]
    p["xp2"] = -p["L2"] + p["r2"]
    p["d2"] = p["d1"] * p["L1"] * p["r2"] / (p["L2"] * p["r1"])
    return p


@st.composite
def parameter_sets(draw, damped: bool = True, base=None) -> dict[str, float]:
    """A random physically valid parameter dict around the sport set (SI floats)."""
    base = SPORT if base is None else base
    p = dict(base)
    for name in SCALED:
        p[name] = base[name] * draw(st.floats(0.6, 1.6, allow_subnormal=False), label=name)
    for name in ("alpha1", "alpha2"):
        deg = draw(st.floats(-25.0, 35.0, allow_subnormal=False), label=name)
        p[name] = math.radians(deg) if abs(deg) > 1e-9 else 0.0  # no subnormal angle
    if not damped:
        p.update(c=0.0, c1=0.0, c2=0.0)
    if base is SPORT:  # symmetric dampers, as the linear idealization's defaults make them
        p.update(c_rebound=p["c"], c1_rebound=p["c1"], c2_rebound=p["c2"])
    return _balanced(p)


@functools.cache
def _derived(key):
    """lambdified xdot and outputs of the derivation (sympy) for one registry entry."""
    spec = _derived_specs.spec(*key)
    args = (*spec.states, *spec.inputs, *spec.parameters)
    return (
        spec,
        sp.lambdify(args, list(spec.xdot), "numpy"),
        sp.lambdify(args, list(spec.outputs.values()), "numpy"),
        sp.lambdify(spec.parameters, list(spec.statics.values()), "numpy"),
    )


def _pvec(m: icsus.Model, p: dict[str, float]) -> np.ndarray:
    return np.array([p[n] for n in m.parameter_names])


def _jacobian(m: icsus.Model) -> ca.Function:
    x, u, p = ca.SX.sym("x", m.nx), ca.SX.sym("u", m.nu), ca.SX.sym("p", m.np)
    return ca.Function("A", [x, u, p], [ca.jacobian(m.ode(x, u, p), x)])


@functools.cache
def _model_and_jac(name: str):
    m = icsus.model(name)
    return m, _jacobian(m)


def _stiffness(name: str, p: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """Mass and stiffness matrices of (y, theta) about equilibrium from the model's Jacobian (AD)."""
    m, A = _model_and_jac(name)
    eq = equilibrium(m, p)
    J = np.array(A(eq.x0, eq.u0, _pvec(m, p)))
    M = np.diag([p["m"], p["I"]])
    K = -M @ J[2:4, 0:2]
    return M, K


# --------------------------------------------------------------------------- generated == derived


@pytest.mark.matrix(keep=3)
@pytest.mark.parametrize("key", ALL_EXACT_SLOW)
@settings(max_examples=15, deadline=None, derandomize=True)
@given(p=parameter_sets(base=EVERY), seed=st.integers(0, 2**32 - 1))
def test_generated_equals_derivation(key, p, seed):
    spec, f_xdot, f_out, f_st = _derived(key)
    m = icsus.model(*key)
    rng = np.random.default_rng(seed)
    x = rng.normal(scale=0.03, size=m.nx)
    u = np.array(
        [
            rng.normal(scale=800.0) if n.startswith("F") else rng.normal(scale=0.02)
            for n in m.input_names
        ]
    )
    pv = _pvec(m, p)
    for got, want in [
        (m.ode(x, u, pv), f_xdot(*x, *u, *pv)),
        (m.outputs(x, u, pv), f_out(*x, *u, *pv)),
        (m.statics(pv), f_st(*pv)),
    ]:
        got = np.array(got, dtype=float).ravel()
        want = np.array(want, dtype=float).ravel()
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * max(np.abs(want).max(), 1.0))


# --------------------------------------------------------------------------- energy


@pytest.mark.parametrize("name", LAYOUTS)
@SETTINGS
@given(p=parameter_sets(damped=False))
def test_conservative_geometry_has_symmetric_stiffness(name, p):
    _, K = _stiffness(name, p)
    np.testing.assert_allclose(K, K.T, rtol=1e-12, atol=1e-12 * np.abs(K).max())
    assert np.linalg.eigvalsh(K).min() >= -1e-9 * np.abs(K).max()  # no negative stiffness


def test_symmetry_check_can_fail():
    """The thesis's eqs 36-37 as printed give a non-symmetric stiffness with a negative diagonal
    (no potential energy exists), which the check above would reject. (For the derived linear
    models K is symmetric for any r_i: each wheel load acts at the station whose motion sets it.)"""
    m, A = _model_and_jac("thesis-as-printed")
    p = _balanced(dict(SPORT))
    J = np.array(A(np.zeros(m.nx), np.zeros(m.nu), _pvec(m, p)))
    K = -np.diag([p["m"], p["I"]]) @ J[2:4, 0:2]
    assert abs(K[0, 1] - K[1, 0]) > 0.5 * abs(K[0, 1])
    assert K[0, 0] < 0


def _energy(M, K, x):
    q, v = x[:2], x[2:4]
    return 0.5 * v @ M @ v + 0.5 * q @ K @ q


@pytest.mark.parametrize("name", LAYOUTS)
@SETTINGS
@given(p=parameter_sets(damped=False), seed=st.integers(0, 2**32 - 1))
def test_energy_is_conserved_without_damping(name, p, seed):
    """Undamped, unforced, from a random disturbance: E = 1/2 v'Mv + 1/2 q'Kq stays constant
    (CVODES at tight tolerance over several periods of the fastest mode)."""
    m, _ = _model_and_jac(name)
    M, K = _stiffness(name, p)
    x = ca.SX.sym("x", m.nx)
    pv = _pvec(m, p)
    rng = np.random.default_rng(seed)
    x0 = np.concatenate([rng.normal(scale=[0.02, 0.01]), rng.normal(scale=[0.1, 0.1])])
    t = np.linspace(0.0, 3.0, 31)
    F = ca.integrator(
        "F",
        "cvodes",
        {"x": x, "ode": m.ode(x, np.zeros(m.nu), pv)},
        0.0,
        t[1:],
        {
            "abstol": 1e-13,
            "reltol": 1e-13,
            "max_num_steps": 200000,
            "linear_multistep_method": "adams",  # no numerical damping of the oscillation
        },
    )
    xs = np.array(F(x0=x0)["xf"]).T
    E0 = _energy(M, K, x0)
    E = np.array([_energy(M, K, xi) for xi in xs])
    assert np.ptp(xs[:, 0]) > 1e-3  # it really moved
    np.testing.assert_allclose(E, E0, rtol=1e-8)


def test_energy_test_can_fail_with_damping():
    p = _balanced(dict(SPORT))
    M, K = _stiffness("interconnected", p)
    m, _ = _model_and_jac("interconnected")
    x = ca.SX.sym("x", m.nx)
    F = ca.integrator("F", "cvodes", {"x": x, "ode": m.ode(x, np.zeros(m.nu), _pvec(m, p))}, 0, 1.0)
    x0 = np.array([0.02, 0.0, 0.0, 0.0])
    assert _energy(M, K, np.array(F(x0=x0)["xf"]).ravel()) < 0.5 * _energy(M, K, x0)


# --------------------------------------------------------------------------- mirror symmetry


def _mirror_params(p: dict[str, float]) -> dict[str, float]:
    q = dict(p)
    for a, b in MIRROR:
        q[a], q[b] = p[b], p[a]
    return q


# y and its rate keep their sign, pitch (front down) changes sign; the road inputs swap ends
_STATE_SIGN = {"y": 1.0, "theta": -1.0, "ydot": 1.0, "thetadot": -1.0}
_INPUT_SWAP = {"zr1": "zr2", "zr2": "zr1", "zr1dot": "zr2dot", "zr2dot": "zr1dot"}
_OUTPUT_SWAP = {
    "R1": "R2",
    "F1": "F2",
    "delta1": "delta2",
    "Dh1": "Dh2",
    "q1": "q2",
    "F_stop1": "F_stop2",
}
_OUTPUT_SWAP.update({v: k for k, v in list(_OUTPUT_SWAP.items())})


@pytest.mark.parametrize("name", LAYOUTS)
@SETTINGS
@given(p=parameter_sets(), seed=st.integers(0, 2**32 - 1))
def test_mirrored_motorcycle_mirrors_the_dynamics(name, p, seed):
    """Front and rear swapped (1 <-> 2, theta -> -theta), driven by road inputs only (traction and
    braking act at one end and through H, so they have no mirror image): the vector field and the
    outputs map onto each other."""
    m = icsus.model(name)
    rng = np.random.default_rng(seed)
    x = rng.normal(scale=0.03, size=m.nx)
    u = {n: 0.0 for n in m.input_names}
    for n in _INPUT_SWAP:
        u[n] = rng.normal(scale=0.02)
    sign = np.array([_STATE_SIGN[n] for n in m.state_names])
    xm = sign * x
    um = {n: u[_INPUT_SWAP.get(n, n)] for n in m.input_names}
    uv = np.array([u[n] for n in m.input_names])
    umv = np.array([um[n] for n in m.input_names])
    f = np.array(m.ode(x, uv, _pvec(m, p))).ravel()
    fm = np.array(m.ode(xm, umv, _pvec(m, _mirror_params(p)))).ravel()
    np.testing.assert_allclose(fm, sign * f, rtol=1e-10, atol=1e-10 * np.abs(f).max())
    out = dict(zip(m.output_names, np.array(m.outputs(x, uv, _pvec(m, p))).ravel(), strict=True))
    outm = dict(
        zip(
            m.output_names,
            np.array(m.outputs(xm, umv, _pvec(m, _mirror_params(p)))).ravel(),
            strict=True,
        )
    )
    scale = max(abs(v) for v in out.values())
    for n in m.output_names:
        if n in ("load_transfer", "thetaddot"):
            continue  # load_transfer is defined on the rear wheel; thetaddot is checked above
        assert outm[_OUTPUT_SWAP.get(n, n)] == pytest.approx(out[n], rel=1e-10, abs=1e-10 * scale)


@pytest.mark.parametrize("name", ["interconnected", "conventional"])
def test_mirrored_bump_response(name):
    """A bump under the front of one bike gives the same heave and opposite pitch as the bump under
    the rear of its mirror image (integrated with CVODES)."""
    m = icsus.model(name)
    p = _balanced(dict(SPORT))
    x, t = ca.SX.sym("x", m.nx), ca.SX.sym("t")
    ts = np.linspace(0.0, 2.0, 41)

    def run(params, wheel):
        a, w = 0.02, 2 * math.pi * 2.0  # 20 mm, 2 Hz smooth bump at one wheel
        z, zd = a * (1 - ca.cos(w * t)) / 2, a * w * ca.sin(w * t) / 2
        u = {n: 0.0 for n in m.input_names}
        u[f"zr{wheel}"], u[f"zr{wheel}dot"] = z, zd
        uv = ca.vertcat(*[u[n] for n in m.input_names])
        eq = equilibrium(m, params)
        ode = m.ode(x, uv, _pvec(m, params))
        F = ca.integrator(
            "F",
            "cvodes",
            {"x": x, "t": t, "ode": ode},
            0.0,
            ts[1:],
            {"abstol": 1e-12, "reltol": 1e-12},
        )
        return np.array(F(x0=eq.x0)["xf"]).T

    a = run(p, 1)
    b = run(_mirror_params(p), 2)
    np.testing.assert_allclose(b[:, 0], a[:, 0], rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(b[:, 1], -a[:, 1], rtol=1e-8, atol=1e-10)
    assert np.abs(a[:, 0]).max() > 1e-3  # it heaved
    if name == "conventional":
        assert np.abs(a[:, 1]).max() > 1e-3  # and pitched
    else:  # the single spring's loads R_i = F d_i/r_i have no net moment when d1 L1/r1 = d2 L2/r2
        assert np.abs(a[:, 1]).max() < 1e-12


# --------------------------------------------------------------------------- scaling


def _eigs(name, p):
    m, A = _model_and_jac(name)
    eq = equilibrium(m, p)
    ev = np.linalg.eigvals(np.array(A(eq.x0, eq.u0, _pvec(m, p))))
    return ev[np.lexsort((ev.imag, ev.real))]


@pytest.mark.parametrize("name", LAYOUTS)
@SETTINGS
@given(p=parameter_sets(), s=st.floats(0.1, 10.0))
def test_scaling_masses_springs_dampers_keeps_modes(name, p, s):
    q = dict(p)
    for n in MASSLIKE:
        q[n] = p[n] * s
    a, b = _eigs(name, p), _eigs(name, q)
    np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * np.abs(a).max())


def test_scaling_the_mass_alone_changes_the_modes():
    p = _balanced(dict(SPORT))
    a, b = _eigs("conventional", p), _eigs("conventional", dict(p, m=2 * p["m"]))
    assert np.abs(b - a).max() > 0.1 * np.abs(a).max()


def test_strategy_geometry_reproduces_the_sport_set():
    """The re-derived geometry of the strategy is exactly the sport set's (checks _balanced)."""
    p = _balanced(dict(SPORT))
    for n in ("r1", "r2", "h1", "h2", "xp1", "zp1", "xp2", "zp2", "d2"):
        assert p[n] == pytest.approx(SPORT[n], rel=1e-14, abs=1e-15), n
