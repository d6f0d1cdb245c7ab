"""An asymmetric damper: one coefficient in compression, another in rebound (icsus element).

Motorcycle dampers are valved 2-3x stiffer in rebound (the element extending) than in
compression; the GSX-R1000's rear unit is quoted at 9600/13700 N*s/m bump/rebound. On its mount
(:mod:`derivation.elements`), at compression rate ``v``:

    F_d(v) = c v (v >= 0), c_rebound v (v < 0);   D(v) = c v**2/2 (v >= 0), c_rebound v**2/2 (v < 0),

``c`` while the element shortens (``v >= 0``), ``c_rebound`` while it extends. ``c_rebound = c``
is the thesis's linear damper ``c v`` (the numeric side's default when a set gives no rebound
coefficient). The law is continuous with a kink at ``v = 0``: a linearization at rest has to
pick a branch. Written as a ``Piecewise`` whose ``v >= 0`` side holds ``v = 0``, its derivative
there is the compression coefficient (``icsus.analysis.linear`` states the branch and can take the
rebound one instead); the force route and the Lagrange route see the same law.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .elements import Element

__all__ = ["AsymmetricDamper"]


@dataclass(frozen=True)
class AsymmetricDamper(Element):
    """``c`` in compression, ``c_rebound`` in rebound."""

    damping: sp.Symbol = sp.S.Zero
    rebound: sp.Symbol = sp.S.Zero

    @property
    def parameters(self) -> tuple[sp.Symbol, ...]:
        return (self.damping, self.rebound)

    def damper_force(self, v: sp.Expr) -> sp.Expr:
        # the branch form: at v = 0 its derivative is the compression coefficient (CasADi's
        # if_else takes the v >= 0 side), so every linearization at rest is on the compression
        # branch, as icsus.analysis.linear states; max/min would give the mean of the two
        return sp.Piecewise((self.damping * v, v >= 0), (self.rebound * v, True))

    def dissipation(self, v: sp.Expr) -> sp.Expr:
        return sp.Piecewise((self.damping * v**2 / 2, v >= 0), (self.rebound * v**2 / 2, True))
