"""Stage 1, swingarm kinematics (thesis §4, eqs 1-7).

The exact relation h_i = l_i sin(alpha) is expanded by sympy's own ``series`` about the operating
angle alpha_i; the first-order term gives eqs 2-3 and the lever relation eqs 4 and 7. Nothing here
is typed in as a result: the linear relations are read off the expansion.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy as sp

from .algebra import linear_root
from .symbols import S

__all__ = ["SwingarmKinematics", "exact_height", "taylor_height", "swingarm", "derive"]


def exact_height(l: sp.Symbol, angle: sp.Expr) -> sp.Expr:
    """Eq 1/5, exact: height of the pivot above the axle, h = l sin(angle)."""
    return l * sp.sin(angle)


def taylor_height(l: sp.Symbol, alpha0: sp.Symbol, order: int = 2) -> sp.Expr:
    """Eq 2: ``h(alpha)`` expanded about ``alpha0`` by sympy.series, truncated after the linear term."""
    a = S.alpha
    expansion = sp.series(exact_height(l, a), a, alpha0, order).removeO()
    return sp.expand(expansion)


@dataclass(frozen=True)
class SwingarmKinematics:
    """The linearized kinematics of one swingarm, read off the Taylor expansion."""

    h_exact: sp.Expr  # eq 1 / 5
    h_taylor: sp.Expr  # eq 2 (h + Dh as a function of alpha)
    dh_of_dalpha: sp.Expr  # eq 3, first line: Dh = l cos(alpha0) Dalpha
    dalpha_of_dh: sp.Expr  # eq 3 / 6: Dalpha = Dh / (l cos alpha0)
    ds_of_dh: sp.Expr  # eq 4 / 7: Ds = d Dh / (l cos alpha0)
    beta: sp.Expr  # lever ratio dDs/dDh = d / (l cos alpha0)


def swingarm(
    l: sp.Symbol, alpha0: sp.Symbol, d: sp.Symbol, dh: sp.Symbol, dalpha: sp.Symbol
) -> SwingarmKinematics:
    """Derive eqs 1-4 (front) or 5-7 (rear) for a swingarm of length ``l`` at angle ``alpha0``."""
    a = S.alpha
    h_exact = exact_height(l, alpha0)
    h_taylor = taylor_height(l, alpha0)
    # Dh = (h + Dh) - h with alpha - alpha0 = Dalpha (eq 2 minus eq 1)
    dh_expr = sp.expand((h_taylor - h_exact).subs(a, alpha0 + dalpha))
    try:  # the first-order expansion is linear in Dalpha
        dalpha_of_dh = linear_root(sp.Eq(dh, dh_expr), dalpha)
    except ValueError as exc:
        raise RuntimeError("linearized swingarm kinematics is not uniquely invertible") from exc
    ds_of_dh = d * dalpha_of_dh  # arc travel of the lever tip, eq 4
    return SwingarmKinematics(
        h_exact=h_exact,
        h_taylor=h_taylor,
        dh_of_dalpha=dh_expr,
        dalpha_of_dh=dalpha_of_dh,
        ds_of_dh=ds_of_dh,
        beta=sp.diff(ds_of_dh, dh),
    )


def derive() -> dict[str, SwingarmKinematics]:
    """Both swingarms: ``{"front": ..., "rear": ...}`` (derived once per process)."""
    return dict(_derive())


@functools.cache
def _derive() -> dict[str, SwingarmKinematics]:
    return {
        "front": swingarm(S.l1, S.alpha1, S.d1, S.Dh1, S.Dalpha1),
        "rear": swingarm(S.l2, S.alpha2, S.d2, S.Dh2, S.Dalpha2),
    }
