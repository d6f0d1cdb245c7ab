"""Small exact algebra the stages share, cheaper than ``sympy.solve`` for what they need.

``sympy.solve`` on one linear equation runs ``simplify`` on its answer (the largest share of the
derivation's time once); the stages' balances are linear in the unknown they are solved for, so
the root is read off the coefficients instead, exactly.
"""

from __future__ import annotations

import sympy as sp

__all__ = ["linear_root"]


def linear_root(expr: sp.Expr, x: sp.Symbol) -> sp.Expr:
    """The root of ``expr = 0`` (or of ``lhs - rhs`` for an equation), which is linear in ``x``.

    Raises ``ValueError`` when ``expr`` is not linear in ``x`` or does not contain it."""
    if isinstance(expr, sp.Equality):
        expr = expr.lhs - expr.rhs
    a = sp.diff(expr, x)
    if a == 0 or sp.diff(a, x) != 0:
        raise ValueError(f"expression is not linear in {x}")
    return -expr.subs(x, 0) / a
