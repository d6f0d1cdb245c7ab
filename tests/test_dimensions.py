"""The dimension check sees every SI exponent, time included: planted errors are caught.

Each planted error keeps the mass and length exponents of the correct equation and changes only
the time exponent (or removes a factor), so a checker that drops negative exponents would pass it.
"""

from __future__ import annotations

import pytest
import sympy as sp

from derivation import verify
from derivation.symbols import S


@pytest.fixture(scope="module")
def derived():
    return verify.derived_equations()


def _branches(expr):
    """``expr`` once per branch of its piecewise laws (the asymmetric damper of eq 12 is a
    Piecewise of its compression and rebound laws; the dimension check reads one law at a time)."""
    pw = sorted(expr.atoms(sp.Piecewise), key=sp.default_sort_key)
    if not pw:
        return [expr]
    n = max(len(p.args) for p in pw)
    return [expr.replace(sp.Piecewise, lambda *a, i=i: a[min(i, len(a) - 1)][0]) for i in range(n)]


def test_correct_equations_are_consistent(derived):
    for key in ("10", "12", "21", "31", "9"):
        for e in _branches(derived[key]):
            assert verify.dimension_check(e).status == "consistent", key


def test_a_force_carries_seconds(derived):
    c = verify.dimension_check(derived["21"])  # m ÿ = R1 + R2 - m g
    assert c.exponents == {"kg": "1", "m": "1", "s": "-2"}
    assert c.text == "kg·m·s⁻² (N)"


def test_stiffness_in_place_of_damping_is_caught(derived):
    planted = derived["12"].subs(S.c, S.k)  # Fd1 = k (...)ṡ: kg s⁻³ m, not N
    c = verify.dimension_check(planted)
    assert c.status == "inconsistent"
    assert "s⁻³" in c.text


def test_damping_in_place_of_stiffness_is_caught(derived):
    planted = derived["10"].subs(S.k, S.c)
    assert verify.dimension_check(planted).status == "inconsistent"


def test_velocity_in_place_of_displacement_is_caught(derived):
    planted = derived["10"].subs({S.Ds1: S.Ds1dot, S.Ds2: S.Ds2dot})  # Fk1 = F0 + k ṡ
    c = verify.dimension_check(planted)
    assert c.status == "inconsistent"
    assert "adds" in c.text


def test_lost_mass_in_m_yddot_is_caught(derived):
    eq = derived["21"]
    planted = sp.Eq(eq.lhs / S.m, eq.rhs)  # ÿ = R1 + R2 - m g
    c = verify.dimension_check(planted)
    assert c.status == "inconsistent"
    assert "m·s⁻² (m/s²)" in c.text


def test_lost_lever_factor_is_caught(derived):
    planted = derived["31"].subs(S.L1, 1)  # I θ̈ = ... - R1 + L2 R2: a force added to moments
    c = verify.dimension_check(planted)
    assert c.status == "inconsistent"
    assert "N·m" in c.text and "(N)" in c.text


def test_unknown_symbol_is_undetermined_not_consistent():
    c = verify.dimension_check(sp.Eq(S.F, sp.Symbol("mystery")))
    assert c.status == "undetermined"
    assert c.consistent is None
    assert "mystery" in c.text


def test_function_of_dimensioned_argument_is_undetermined():
    c = verify.dimension_check(sp.Eq(S.F, S.k1 * sp.exp(S.y1)))
    assert c.status == "undetermined"
    assert "exp" in c.text
    # a dimensionless argument is fine
    assert verify.dimension_check(sp.Eq(S.h1_, S.l1 * sp.sin(S.alpha1))).status == "consistent"


def test_function_of_inverse_seconds_is_not_dimensionless():
    # an argument with only a negative exponent (1/s) is dimensioned too
    omega = S.c1 / S.m
    assert verify.dimension_check(sp.Eq(S.h1_, S.l1 * sp.sin(omega))).status == "undetermined"


def test_square_root_keeps_fractional_exponents():
    wn = sp.sqrt(S.k1 / S.m)  # 1/s
    c = verify.dimension_check(sp.Eq(S.F, S.m * S.y1 * wn**2))
    assert c.status == "consistent"


def test_shipped_records_carry_the_si_exponents():
    from icsus.engine import verification

    recs = {r["equation"]: r for r in verification.load_records()}
    assert recs["21"]["dimension_exponents"] == {"kg": "1", "m": "1", "s": "-2"}
    assert recs["21"]["dimensions_thesis"] == "kg·m·s⁻² (N)"
    assert {r["dimension_status"] for r in recs.values()} <= {
        "consistent",
        "inconsistent",
        "undetermined",
    }
