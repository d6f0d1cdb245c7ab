"""The derivation's small exact algebra: ``substitute`` is ``subs`` in one pass, never another answer."""

from __future__ import annotations

import pytest
import sympy as sp

from derivation.algebra import linear_root, substitute

x, y, z, a = sp.symbols("x y z a")


def test_substitute_gives_what_subs_gives_on_the_derivations_kinds_of_tree():
    exprs = [
        sp.asin((x - y) / a) * sp.cos(x) + x**2 / (1 + y),
        sp.Max(0, x - y) + sp.Piecewise((a * (x - y) ** 3, x - y > 0), (0, True)),
        sp.Eq(x * y, sp.sqrt(1 - sp.sin(y) ** 2)),
        sp.Piecewise((x, y > 0), (z, True)) * x,
    ]
    rules = [
        {x: sp.asin(z / a), y: 0},
        {x: z + a, y: 2 * z},
        {x: 0, y: 0, z: 1},
        {y: -1},
    ]
    for e in exprs:
        for rule in rules:
            assert substitute(e, rule) == e.subs(rule), (e, rule)


def test_substitute_leaves_chained_and_non_symbol_rules_to_subs():
    # subs substitutes one key after another: x -> y, then y -> z turns x into z; one pass would not
    e = x + 2 * y
    assert substitute(e, {x: y, y: z}) == e.subs({x: y, y: z}) == 3 * z
    # a non-symbol key (a product) is matched by subs's algebraic rules
    assert substitute(x * y * z, {x * y: a}) == a * z
    # an integer value becomes a sympy number, even for the whole expression
    assert substitute(x, {x: 0}) is sp.S.Zero


def test_linear_root_reads_off_the_root_and_refuses_a_nonlinear_equation():
    assert sp.simplify(linear_root(sp.Eq(a * x + y, z), x) - (z - y) / a) == 0
    with pytest.raises(ValueError, match="not linear in x"):
        linear_root(x**2 - 1, x)


def test_ramp_is_max_of_zero_with_its_derivative_and_numbers():
    """``Ramp(x)`` is ``Max(0, x)``: the same value at numbers (it evaluates there), the same
    derivative (``Heaviside``, ``H(0) = 1/2``), the same print and LaTeX, the same lambdified
    numbers (numpy arrays and mpmath), and it does not re-evaluate on symbols."""
    import mpmath
    import numpy as np

    from derivation.algebra import Ramp

    u, v = sp.symbols("u v", real=True)
    assert Ramp(sp.Integer(-3)) == 0 and Ramp(sp.Rational(5, 2)) == sp.Rational(5, 2)
    assert Ramp(u - v).diff(u) == sp.Max(0, u - v).diff(u) == sp.Heaviside(u - v)
    assert Ramp(u - v).diff(v) == sp.Max(0, u - v).diff(v)
    assert str(Ramp(u - v)) == str(sp.Max(0, u - v)) and sp.latex(Ramp(u)) == sp.latex(sp.Max(0, u))
    assert Ramp(u - v).as_max() == sp.Max(0, u - v) == Ramp(u - v).rewrite(sp.Max)
    assert Ramp(u).subs(u, -2) == 0 and Ramp(u).subs(u, v + 1) == Ramp(v + 1)
    f = sp.lambdify((u, v), Ramp(u - v))
    np.testing.assert_array_equal(f(np.array([-1.0, 0.0, 2.5]), 0.5), [0.0, 0.0, 2.0])
    g = sp.lambdify((u, v), Ramp(u - v), "mpmath")
    assert g(mpmath.mpf(3), 1) == 2 and g(mpmath.mpf(1), 3) == 0
