"""The force/moment route agrees with Lagrange's equations (sympy.physics.mechanics), or says why not.

Identities are checked at seeded random points in 50-digit arithmetic (mpmath), where a wrong
term shows as a difference of order one against rounding of order 1e-45; the symbolic forms of
the same identities (``simplify(a - b) == 0``) carry the ``deep`` marker (``make test-deep``).
The force route's specs are the session's derivation (the derive cache); each Lagrange
derivation is done once per test process.
"""

from __future__ import annotations

import functools

import mpmath
import numpy as np
import pytest
import sympy as sp

from derivation import mechanics
from derivation.algebra import Ramp
from derivation.layouts import LAYOUTS
from derivation.symbols import S
from tests import _derived
from tests._family_points import exact_point, linear_point

DPS = 50
ALL_CASES = [
    (lay, w) for lay in ("interconnected", "conventional", "hybrid") for w in ("rigid", "tyred")
]
#: The telescopic-fork front (derivation/fork.py): its Lagrange route writes the slider from the
#: frames (mechanics._fork_front), the force route balances the lower legs along the axis.
FORK_CASES = [("conventional-fork", w) for w in ("rigid", "tyred")]


def fork_point(rng: np.random.Generator, v: dict) -> dict:
    """``v`` with a telescopic fork: rake 15-35 deg, offset -10..50 mm, fork rate and damping
    (drawn after everything else, so the other values stay as they were), and fork stops 5-20 mm
    from static, which the random states reach. The rear stops are set beyond reach: the rear is
    the conventional layout's, whose stops the swingarm cases check."""
    c_fork = rng.uniform(5e2, 3e3)
    return v | {
        S.bump1: rng.uniform(0.005, 0.02),
        S.droop1: rng.uniform(0.005, 0.02),
        S.bump2: 1.0,
        S.droop2: 1.0,
        S.rake: rng.uniform(np.radians(15), np.radians(35)),
        S.fork_offset: rng.uniform(-0.01, 0.05),
        S.k_fork: rng.uniform(1.5e4, 4e4),
        S.c_fork: c_fork,
        S.c1_rebound: c_fork,  # the symmetric fork damper (its rebound law as the point's others)
    }


@functools.cache
def lagrange(layout: str, kinematics: str, wheels: str) -> mechanics.LagrangeModel:
    return mechanics.derive(LAYOUTS[layout], kinematics, wheels)


def at_points(mat: sp.Matrix, points: list[dict]) -> list[np.ndarray]:
    """``mat`` evaluated at each point in 50-digit arithmetic (entries as mpmath numbers)."""
    mat = sp.Matrix(mat)
    args = sorted(mat.free_symbols, key=str)
    f = sp.lambdify(args, mat, "mpmath")
    out = []
    with mpmath.workdps(DPS):
        for vals in points:
            missing = [a for a in args if a not in vals]
            assert not missing, missing
            out.append(np.array(f(*[mpmath.mpf(vals[a]) for a in args]).tolist(), dtype=object))
    return out


def assert_zero_at(mat: sp.Matrix, points: list[dict], scale: sp.Matrix | None = None, what=""):
    """Every entry of ``mat`` vanishes at the points to 1e-35 relative to ``scale``'s entries."""
    vals = at_points(mat, points)
    refs = at_points(scale, points) if scale is not None else [None] * len(points)
    for v, r in zip(vals, refs, strict=True):
        big = max([abs(x) for x in (r.ravel() if r is not None else v.ravel())] + [mpmath.mpf(1)])
        worst = max(abs(x) for x in v.ravel()) if v.size else 0
        assert worst <= mpmath.mpf(10) ** -35 * big, f"{what}: {mpmath.nstr(worst, 5)}"


def assert_nonzero_at(mat: sp.Matrix, points: list[dict], what=""):
    for v in at_points(mat, points):
        assert max(abs(x) for x in v.ravel()) > mpmath.mpf(10) ** -6, what


def linear_points(n: int, seed: int, conservative: bool, fork: bool = False) -> list[dict]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        v = linear_point(rng)
        if conservative:
            v[S.r1] = v[S.l1] * np.cos(v[S.alpha1])
            v[S.r2] = v[S.l2] * np.cos(v[S.alpha2])
        v |= {s: rng.normal(scale=0.05) for s in (*STATE_LIKE, *INPUTS)}
        if fork:
            v = fork_point(rng, v)
        out.append(v)
    return out


INPUTS = (S.Ft2, S.Fb1, S.Fb2, S.zr1, S.zr2, S.zr1dot, S.zr2dot)
STATE_LIKE = tuple(
    getattr(S, n + d) for n in ("y", "theta", "z1", "z2") for d in ("", "dot", "ddot")
)


def force_residual(spec, tyred: bool):
    """M*(qddot - a(x, u)) of a generated spec, rows y, theta (, z1, z2)."""
    names = ["y", "theta"] + (["z1", "z2"] if tyred else [])
    n = len(names)
    acc = spec.xdot[n:]
    mass = [S.m, S.I] + ([S.m1, S.m2] if tyred else [])
    qdd = [getattr(S, k + "ddot") for k in names]
    return sp.Matrix([mi * (a_ - b_) for mi, a_, b_ in zip(mass, qdd, acc, strict=True)])


def matrices(res, coords, vels, accs):
    """Residual at rest and its Jacobians there (``xreplace``: plain symbols set to zero, far
    cheaper than ``subs`` on these expressions and the same result)."""
    rest = {s: sp.S.Zero for s in (*coords, *vels, *accs, *INPUTS)}
    res = sp.Matrix(res)
    return {
        "rest": res.xreplace(rest),
        "M": res.jacobian(sp.Matrix(accs)).xreplace(rest),
        "K": res.jacobian(sp.Matrix(coords)).xreplace(rest),
        "C": res.jacobian(sp.Matrix(vels)).xreplace(rest),
        "B": res.jacobian(sp.Matrix(INPUTS)).xreplace(rest),
    }


def _lin_matrices(layout: str, wheels: str, conservative: bool):
    tyred = wheels == "tyred"
    lag = lagrange(layout, "linear", wheels)
    spec = _derived.spec(layout, "linear", wheels)
    cons = {S.r1: S.l1 * sp.cos(S.alpha1), S.r2: S.l2 * sp.cos(S.alpha2)} if conservative else {}
    args = (lag.coordinates, lag.velocities, lag.accelerations)
    # the force route's unilateral tyre Ramp(P) as the Max(0, P) of the Lagrange route, so that
    # the symbolic differences can cancel
    force = force_residual(spec, tyred).subs(cons).replace(Ramp, lambda a: sp.Max(0, a))
    mf = matrices(force, *args)
    ml = matrices(lag.residual, *args)
    return mf, ml


def _numbers(mat: sp.Matrix) -> list:
    return [mpmath.mpf(sp.Float(x, DPS)) for x in sp.Matrix(mat)]


@pytest.mark.matrix(keep=2)
@pytest.mark.slow
@pytest.mark.parametrize(("layout", "wheels"), ALL_CASES + FORK_CASES)
def test_linear_routes_agree_for_conservative_geometry(layout, wheels):
    """M, K, C, B and the rest residual of the two routes at 50 digits, chain geometries and the
    shaft drive (its zero case); the energy route's stiffness is symmetric (a Hessian).

    The parameters are put in first (50-digit floats), then the Jacobians are taken: the
    residuals are then small expressions in the states and inputs alone."""
    tyred = wheels == "tyred"
    lag = lagrange(layout, "linear", wheels)
    spec = _derived.spec(layout, "linear", wheels)
    cons = {S.r1: S.l1 * sp.cos(S.alpha1), S.r2: S.l2 * sp.cos(S.alpha2)}
    force = force_residual(spec, tyred).xreplace(cons)
    args = (lag.coordinates, lag.velocities, lag.accelerations)
    dynamic = {*args[0], *args[1], *args[2], *INPUTS}
    pts = linear_points(3, 5, conservative=True, fork=layout in LAYOUTS and LAYOUTS[layout].fork)
    pts[-1] |= {S.xs2: 0.0, S.zs2: 0.0, S.rs1: 0.0}
    for vals in pts:
        at = {k: sp.Float(v, DPS) for k, v in vals.items() if k not in dynamic}
        mf = matrices(force.xreplace(at), *args)
        ml = matrices(lag.residual.xreplace(at), *args)
        for key in ("M", "K", "C", "B", "rest"):
            got, want = _numbers(mf[key]), _numbers(ml[key])
            big = max([abs(w) for w in want] + [mpmath.mpf(1)])
            worst = max(abs(g - w) for g, w in zip(got, want, strict=True))
            assert worst <= mpmath.mpf(10) ** -35 * big, (key, mpmath.nstr(worst, 5))
        K = sp.Matrix(ml["K"])
        scale = max(abs(x) for x in _numbers(K))
        assert scale > 1 and max(abs(x) for x in _numbers(K - K.T)) <= mpmath.mpf(10) ** -35 * scale


#: Parameters the contract requires positive whose sign the symbolic forms need: at rest the
#: damping holds Heaviside(-v_knee) and Max(0, -v_knee), the stiffness and the rest residual the
#: stops' Piecewise((..., bump_i < 0), (0, True)); they vanish only on the contract's side (the
#: random-point checks draw positive values).
POSITIVE = ("v_knee", "v_knee1", "v_knee2", "bump1", "bump2", "droop1", "droop2")


def _on_contract(mat: sp.Matrix) -> sp.Matrix:
    """``mat`` with the :data:`POSITIVE` parameters as positive symbols."""
    return mat.xreplace(
        {x: sp.Symbol(x.name, positive=True) for x in mat.free_symbols if x.name in POSITIVE}
    )


@pytest.mark.deep
@pytest.mark.parametrize(("layout", "wheels"), ALL_CASES + FORK_CASES)
def test_linear_routes_agree_exactly_for_conservative_geometry_symbolically(layout, wheels):
    """The same identities symbolically (B, with the chain pull's atan2/asin in two forms, stays
    numeric: sympy.simplify did not reconcile them in minutes)."""
    mf, ml = _lin_matrices(layout, wheels, conservative=True)
    for key in ("M", "K", "C", "rest"):
        diff = _on_contract(mf[key] - ml[key])
        assert sp.simplify(diff) == sp.zeros(*mf[key].shape), key
    K = ml["K"]
    assert sp.simplify(K - K.T) == sp.zeros(*K.shape)


def test_conservative_condition_is_derived():
    cond = mechanics.conservative_condition()
    assert sp.simplify(cond["front"] - (S.r1 - S.l1 * sp.cos(S.alpha1))) == 0
    assert sp.simplify(cond["rear"] - (S.r2 - S.l2 * sp.cos(S.alpha2))) == 0


def _lever_arm_terms(layout: str):
    """Force-route minus energy-route stiffness with r_i free, in r_i = l_i cos(alpha_i) + eps_i."""
    mf, ml = _lin_matrices(layout, "rigid", conservative=False)
    Kf, diff = mf["K"], mf["K"] - ml["K"]
    e1, e2 = sp.symbols("epsilon1 epsilon2", real=True)  # r_i = l_i cos(alpha_i) + epsilon_i
    d_eps = diff.subs({S.r1: S.l1 * sp.cos(S.alpha1) + e1, S.r2: S.l2 * sp.cos(S.alpha2) + e2})
    first = [sp.diff(d_eps, e).subs({e1: 0, e2: 0}) for e in (e1, e2)]
    cons = {S.r1: S.l1 * sp.cos(S.alpha1), S.r2: S.l2 * sp.cos(S.alpha2)}
    return Kf, diff, d_eps.subs({e1: 0, e2: 0}), first, (Kf - Kf.T), (Kf - Kf.T).subs(cons), ml


@pytest.mark.matrix(keep=1)
@pytest.mark.slow
@pytest.mark.parametrize("layout", ["interconnected", "hybrid", "conventional"])
def test_free_lever_arm_breaks_symmetry_by_a_term_in_r_minus_l_cos_alpha(layout):
    """With r_i free (the thesis allows it) the force route is not a potential system: the two
    stiffness matrices differ, by a term that vanishes at r_i = l_i cos(alpha_i) and is first
    order in each arm's epsilon_i (50-digit evaluations at random points)."""
    Kf, diff, at_cons, first, antisym, antisym_cons, ml = _lever_arm_terms(layout)
    pts = linear_points(3, 9, conservative=False)
    assert_nonzero_at(diff, pts, "the routes differ with r free")
    assert_zero_at(at_cons, pts, scale=ml["K"], what="vanishes at r = l cos(alpha)")
    for term in first:
        assert_nonzero_at(term, pts, "first order in each epsilon")
    if layout == "conventional":
        # each independent spring alone is a rank-one symmetric term: symmetric, but not the
        # Hessian of the potential k_i*delta_i**2/2 (scaled by d_i/(beta_i*r_i))
        assert_zero_at(antisym, pts, scale=Kf, what="conventional stays symmetric")
    else:
        assert_nonzero_at(antisym, pts, "the interconnection breaks the symmetry")
        assert_zero_at(antisym_cons, pts, scale=Kf, what="symmetric at r = l cos(alpha)")


@pytest.mark.deep
@pytest.mark.parametrize("layout", ["interconnected", "hybrid", "conventional"])
def test_free_lever_arm_terms_symbolically(layout):
    Kf, diff, at_cons, first, antisym, antisym_cons, _ = _lever_arm_terms(layout)
    assert sp.simplify(diff) != sp.zeros(2, 2)
    assert sp.simplify(at_cons) == sp.zeros(2, 2)
    for term in first:
        assert sp.simplify(term) != sp.zeros(2, 2)
    if layout == "conventional":
        assert sp.simplify(antisym) == sp.zeros(2, 2)
    else:
        assert sp.simplify(antisym) != sp.zeros(2, 2)
        assert sp.simplify(antisym_cons) == sp.zeros(2, 2)


def _eval(expr, vals):
    return float(sp.N(expr.subs(vals), 20))


@pytest.mark.matrix(keep=1)
@pytest.mark.slow
@pytest.mark.parametrize(
    ("layout", "wheels"),
    [
        pytest.param(
            lay, w, marks=() if lay in ("hybrid", "conventional-fork") else pytest.mark.deep
        )
        for lay, w in ALL_CASES + FORK_CASES
    ],
)
def test_exact_force_route_equals_lagrange_at_random_points(layout, wheels):
    """The emitted exact model (force route) against Lagrange's equations, fully nonlinear."""
    _check_exact(layout, wheels)


def _check_exact(layout, wheels):
    tyred = wheels == "tyred"
    lag = lagrange(layout, "exact", wheels)
    spec = _derived.spec(layout, "exact", wheels)

    # bilateral tyres in both routes for the comparison (a random state may lift a wheel; the
    # unilateral max(0, P) is tested elsewhere); the other max/min of the elements stay
    def bilateral(e):  # the force route's tyres are Ramp(P), the Lagrange route's Max(0, P)
        e = e.replace(Ramp, lambda a: a if a.has(S.kt1, S.kt2) else Ramp(a))
        return e.replace(
            sp.Max, lambda *a: a[1] if a[0] == 0 and a[1].has(S.kt1, S.kt2) else sp.Max(*a)
        )

    res_f = bilateral(force_residual(spec, tyred))
    args = (*lag.accelerations, *spec.states, *INPUTS, *spec.parameters)
    f_f = sp.lambdify(args, list(res_f), "mpmath")
    f_l = sp.lambdify(args, list(bilateral(lag.residual)), "mpmath")
    rng = np.random.default_rng(11)
    for _ in range(3):
        vals = exact_point(rng)
        if LAYOUTS[layout].fork:
            vals = fork_point(rng, vals)
        x = [rng.normal(scale=0.03) for _ in spec.states]
        u = [rng.normal(scale=300.0) for _ in range(3)] + [rng.normal(scale=0.01) for _ in range(4)]
        a = [rng.normal() for _ in lag.accelerations]
        p = [vals[s] for s in spec.parameters]
        got, want = np.array(f_f(*a, *x, *u, *p), float), np.array(f_l(*a, *x, *u, *p), float)
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * np.abs(want).max())


@pytest.mark.matrix(keep=2)
@pytest.mark.parametrize(
    "layout",
    ["interconnected"]
    + [
        pytest.param(n, marks=pytest.mark.slow)
        for n in ("conventional", "hybrid", "conventional-fork")
    ],
)
def test_exact_eigenvalues_equal_the_constrained_lagrangian(layout):
    """Eigenvalues at the reference: generated exact model against Lagrange's M, C, K (1e-9)."""
    import casadi as ca

    import icsus

    lag = lagrange(layout, "exact", "rigid")
    mats = matrices(lag.residual, lag.coordinates, lag.velocities, lag.accelerations)
    m = icsus.model(layout, kinematics="exact")
    for seed in (21, 22):
        rng = np.random.default_rng(seed)
        vals = exact_point(rng)
        if LAYOUTS[layout].fork:
            vals = fork_point(rng, vals)
        num = {k: np.array(mats[k].subs(vals).evalf(30), dtype=float) for k in ("M", "K", "C")}
        n = num["M"].shape[0]
        A_lag = np.block(
            [
                [np.zeros((n, n)), np.eye(n)],
                [-np.linalg.solve(num["M"], num["K"]), -np.linalg.solve(num["M"], num["C"])],
            ]
        )
        p = np.array([vals[getattr(S, name)] for name in m.parameter_names])
        x, u = ca.SX.sym("x", m.nx), ca.SX.sym("u", m.nu)
        jac = ca.Function("A", [x, u], [ca.jacobian(m.ode(x, u, p), x)])
        A_gen = np.array(jac(np.zeros(m.nx), np.zeros(m.nu)))
        want = np.sort_complex(np.linalg.eigvals(A_lag))
        got = np.sort_complex(np.linalg.eigvals(A_gen))
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * np.abs(want).max())
