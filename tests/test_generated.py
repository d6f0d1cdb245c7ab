"""Generated CasADi functions agree with the derivation; the emitter refuses what it cannot translate."""

from __future__ import annotations

import shutil
import tomllib
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import sympy as sp

import icsus
from derivation import emit_casadi, generate
from derivation.algebra import Ramp, expand_deferred
from derivation.check_derived import compare
from tests import _derived as derived
from tests._family_points import chain_point
from tests.conftest import ROOT

MODELS = sorted(generate.REGISTRY)
#: The same, with the exact-kinematics models marked slow (symbolic comparisons take seconds).
MODELS_EXACT_SLOW = [
    pytest.param(k, id="/".join(k), marks=[pytest.mark.slow] if "exact" in k else [])
    for k in MODELS
]


#: The GSX-R1000's monoshock (tests/data/gsxr1000_monoshock.toml): a linkage that assembles.
MONOSHOCK = {
    k: v
    for k, v in tomllib.loads(
        (Path(__file__).parent / "data" / "gsxr1000_monoshock.toml").read_text()
    ).items()
    if k.startswith("ms_")
}


def _random_point(spec, rng):
    """Physically plausible random values for every argument (angles within +-60 deg)."""
    vals = {}
    for s in spec.parameters:
        if s.name.startswith("alpha"):
            vals[s] = rng.uniform(-1.0, 1.0)
        elif s.name in ("m",):
            vals[s] = rng.uniform(150, 350)
        elif s.name in ("I",):
            vals[s] = rng.uniform(20, 60)
        elif s.name == "g":
            vals[s] = 9.81
        elif s.name.startswith(("k",)):
            vals[s] = rng.uniform(1e4, 1e5)
        elif s.name.startswith(("c",)):
            vals[s] = rng.uniform(1e2, 3e3)
        else:
            vals[s] = rng.uniform(0.1, 1.5)
    names = {s.name: s for s in spec.parameters}
    for s in spec.parameters:  # unsprung masses, tyres, wheel radii
        if s.name in ("m1", "m2"):
            vals[s] = rng.uniform(8.0, 25.0)
        elif s.name in ("kt1", "kt2"):
            vals[s] = rng.uniform(1.5e5, 2.5e5)
        elif s.name in ("rho1", "rho2"):
            vals[s] = rng.uniform(0.28, 0.33)
    if "xp2" in names:  # exact geometry: pivots consistent with the arms reaching the axles
        # (a telescopic-fork front has no front arm: the rear's only)
        arms = ("1", "2") if "xp1" in names else ("2",)
        keys = ["H"] + [f"{k}{i}" for i in arms for k in ("l", "rho", "xp", "zp")]
        S = {n: names[n] for n in keys}
        vals[S["H"]] = rng.uniform(0.5, 0.65)
        if "1" in arms:
            vals[S["xp1"]] = rng.uniform(0.3, 0.8)
        vals[S["xp2"]] = rng.uniform(-0.7, -0.3)
        for i in arms:
            vals[S["l" + i]] = rng.uniform(0.35, 0.6)
            sin_alpha = rng.uniform(0.05, 0.35)
            vals[S["zp" + i]] = vals[S["rho" + i]] + vals[S["l" + i]] * sin_alpha - vals[S["H"]]
    if "xs2" in names:  # a chain drive whose sprockets do not overlap
        vals |= chain_point(rng)
    if "ms_xa" in names:  # the monoshock linkage: the GSX-R1000's points, moved by up to 2 mm
        for n, v in MONOSHOCK.items():
            if n in names:
                vals[names[n]] = v + (rng.uniform(-0.002, 0.002) if n[3] in "xz" else 0.0)
    for s in spec.states:
        vals[s] = rng.normal(scale=0.02)
    for s in spec.inputs:
        vals[s] = rng.normal(scale=500.0) if s.name.startswith("F") else rng.normal(scale=0.01)
    return vals


@pytest.mark.matrix(
    keep=[
        "interconnected/linear/rigid",
        "hybrid/exact/tyred",
        "conventional-fork/linear/tyred",
        "monoshock/exact/rigid",
    ]
)
@pytest.mark.parametrize("key", MODELS, ids=["/".join(k) for k in MODELS])
def test_casadi_equals_derivation(key):
    spec = derived.spec(*key)
    m = icsus.model(*key)
    assert m.parameter_names == tuple(s.name for s in spec.parameters)
    assert m.state_names == tuple(s.name for s in spec.states)
    assert m.input_names == tuple(s.name for s in spec.inputs)
    args = (*spec.states, *spec.inputs, *spec.parameters)
    xdot = [expand_deferred(e) for e in spec.xdot]  # closed forms written out (algebra.Deferred)
    f_xdot = sp.lambdify(args, xdot, "numpy")
    f_out = sp.lambdify(args, [expand_deferred(e) for e in spec.outputs.values()], "numpy")
    f_st = sp.lambdify(spec.parameters, list(spec.statics.values()), "numpy")
    rng = np.random.default_rng(20150511)
    for _ in range(20):
        vals = _random_point(spec, rng)
        x = np.array([vals[s] for s in spec.states])
        u = np.array([vals[s] for s in spec.inputs])
        p = np.array([vals[s] for s in spec.parameters])
        want = np.array(f_xdot(*x, *u, *p), dtype=float)
        got = np.array(m.ode(x, u, p)).ravel()
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
        want = np.array(f_out(*x, *u, *p), dtype=float)
        got = np.array(m.outputs(x, u, p)).ravel()
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
        want = np.array(f_st(*p), dtype=float)
        got = np.array(m.statics(p)).ravel()
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * max(np.abs(want).max(), 1.0))


@pytest.mark.matrix(keep=["interconnected/exact/rigid", "hybrid/linear/tyred"])
@pytest.mark.parametrize("key", MODELS_EXACT_SLOW)
def test_lambdified_equals_exact_sympy(key):
    """sympy's lambdify of the derived expressions against exact rational evaluation."""
    spec = derived.spec(*key)
    args = (*spec.states, *spec.inputs, *spec.parameters)
    xdot = [expand_deferred(e) for e in spec.xdot]  # closed forms written out (algebra.Deferred)
    f = sp.lambdify(args, xdot, "numpy")
    rng = np.random.default_rng(7)
    vals = _random_point(spec, rng)
    exact = [float(e.subs({s: sp.Float(v, 30) for s, v in vals.items()}).evalf(30)) for e in xdot]
    got = f(*[vals[s] for s in args])
    np.testing.assert_allclose(
        np.array(got, dtype=float), exact, rtol=1e-12, atol=1e-12 * max(map(abs, exact))
    )


def test_jacobians_by_ad_match_symbolic():
    spec = derived.spec("interconnected", "linear", "rigid")
    m = icsus.model("interconnected")
    x, u, p = ca.SX.sym("x", m.nx), ca.SX.sym("u", m.nu), ca.SX.sym("p", m.np)
    jac = ca.Function("J", [x, u, p], [ca.jacobian(m.ode(x, u, p), x)])
    A_sym = sp.Matrix(spec.xdot).jacobian(sp.Matrix(spec.states))
    rng = np.random.default_rng(3)
    vals = _random_point(spec, rng)
    A_want = np.array(A_sym.subs(vals).evalf(), dtype=float)
    A_got = np.array(
        jac(
            [vals[s] for s in spec.states],
            [vals[s] for s in spec.inputs],
            [vals[s] for s in spec.parameters],
        )
    )
    np.testing.assert_allclose(A_got, A_want, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize(
    ("expr", "word"),
    [
        (sp.gamma(sp.Symbol("a")), "gamma"),
        (sp.Integral(sp.Symbol("a"), sp.Symbol("a")), "Integral"),
        (sp.Piecewise((1, sp.Symbol("a") > 0)), "otherwise"),
    ],
)
def test_emitter_refuses_untranslatable(expr, word):
    a = sp.Symbol("a")
    printer = emit_casadi.CasadiPrinter({a: "a"})
    with pytest.raises(emit_casadi.EmitError, match=word):
        printer(expr)


def test_emitter_translates_supported_constructs_faithfully():
    a, b = sp.symbols("a b", real=True)
    exprs = [
        sp.sin(a) * sp.cos(b) ** 2 / (1 + a**2),
        sp.sqrt(a**2 + b**2),
        sp.atan2(a, b),
        sp.Max(a, b, 0),
        sp.Piecewise((a, a > b), (b, True)),
        sp.Rational(3, 7) * a - sp.pi,
        sp.Abs(a) ** sp.Rational(3, 2),
        Ramp(a - b) * sp.cos(a) + Ramp(b),
    ]
    code, _ = emit_casadi.emit_function("f", [("v", (a, b))], "out", exprs, "test")
    ns: dict = {"ca": ca}
    exec(
        compile(code, "<emitted>", "exec"), ns
    )  # the test runs emitted code; the emitter never does
    f = ns["f"]()
    fl = sp.lambdify((a, b), exprs, modules=["numpy", {"Heaviside": np.heaviside}])
    for av, bv in [(0.3, -1.2), (-2.0, 0.5), (1.1, 1.0)]:
        got = np.array(f([av, bv])).ravel()
        want = np.array([float(v) for v in fl(av, bv)])
        np.testing.assert_allclose(got, want, rtol=1e-14, atol=1e-14)


def test_emission_is_deterministic():
    spec = derived.spec("hybrid", "linear", "rigid")
    v = generate.versions()
    assert generate.model_module(spec, "linear", "rigid", v) == generate.model_module(
        spec, "linear", "rigid", v
    )


def test_drift_check_catches_hand_edit(tmp_path, derived_entry):
    """The drift check on a copy of the session's derived tree: a hand edit and a stray file."""
    fresh = derived_entry.generated
    committed = tmp_path / "committed"
    shutil.copytree(fresh, committed)
    assert compare(fresh, committed) == []
    target = committed / "interconnected__linear__rigid.py"
    target.write_text(target.read_text().replace("ca.cos", "ca.sin", 1))
    problems = compare(fresh, committed)
    assert (
        problems and "interconnected__linear__rigid.py" in problems[0] and "ca.sin" in problems[0]
    )
    (committed / "stray.py").write_text("x = 1\n")
    assert any("stray.py" in p for p in compare(fresh, committed))
    (committed / "MODELS.md").unlink()
    assert any("missing from" in p and "MODELS.md" in p for p in compare(fresh, committed))


def test_the_repository_tree_is_the_derived_one(derived_entry):
    """What make check-derived checks, inside the suite: generated/ is the session's derivation."""
    assert compare(derived_entry.generated, ROOT / "generated") == []


def test_loader_rejects_hand_edited_module(tmp_path, monkeypatch):
    import importlib
    import sys

    import icsus_generated

    src = icsus_generated.__path__[0]
    pkg = tmp_path / "icsus_generated"
    shutil.copytree(src, pkg)
    f = pkg / "interconnected__linear__rigid.py"
    f.write_text(f.read_text().replace("ca.cos", "ca.sin", 1))
    for name in [n for n in sys.modules if n.startswith("icsus_generated")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.invalidate_caches()
    with pytest.raises(icsus.GeneratedCodeError, match="edited by hand"):
        icsus.model("interconnected")
    for name in [n for n in sys.modules if n.startswith("icsus_generated")]:
        monkeypatch.delitem(sys.modules, name)


def test_unknown_model_lists_names():
    with pytest.raises(icsus.ModelError, match="available models: .*interconnected"):
        icsus.model("nope")


def test_shared_subexpressions_are_computed_once_children_first():
    """The emitter's sharing (emit_casadi.shared_nodes): a subtree reached from two parents is
    one temporary, defined before its first use, and nothing used once is a temporary."""
    a, b, c = sp.symbols("a b c", real=True)
    s = sp.sin(a * b)  # shared by both outputs and inside the shared sum
    w = s + c  # shared
    exprs = [w**2 + s, sp.cos(w) * a, sp.exp(c)]
    shared, used, _ = emit_casadi.shared_nodes(exprs)
    assert shared == [s, w]  # a*b has one parent (s): not shared; children before parents
    assert used == {a, b, c}
    code, _ = emit_casadi.emit_function("f", [("v", (a, b, c))], "out", exprs, "sharing")
    assert code.count("ca.sin(") == 1 and "t0 = ca.sin(" in code and "t1 = " in code
    ns: dict = {"ca": ca}
    exec(compile(code, "<emitted>", "exec"), ns)
    got = np.array(ns["f"]()([0.3, -1.2, 0.7])).ravel()
    want = [float(e.subs({a: 0.3, b: -1.2, c: 0.7})) for e in exprs]
    np.testing.assert_allclose(got, want, rtol=1e-14)


def test_temporaries_keep_clear_of_argument_names():
    t0, t1 = sp.symbols("t0 t1", real=True)
    e = sp.sin(t0 * t1)
    code, _ = emit_casadi.emit_function("f", [("v", (t0, t1))], "out", [e + e**2], "names")
    assert "_t0 = ca.sin(" in code
    ns: dict = {"ca": ca}
    exec(compile(code, "<emitted>", "exec"), ns)
    got = float(ns["f"]()([0.4, 0.9]))
    assert got == pytest.approx(np.sin(0.36) + np.sin(0.36) ** 2, rel=1e-14)
