"""A blow-off knee: above a knee speed the damper's slope drops (icsus element).

Above the shaft speed ``v_knee`` a damper's high-speed valving opens and its slope falls to
``blowoff`` times the low-speed one (a digressive damper). The knee is its own element on the
damper's mount, added to the :class:`~derivation.elements_asymmetric_damper.AsymmetricDamper`
whose coefficients it shares (``c`` in compression, ``c_rebound`` in rebound):

    F_k(v) = -(1 - blowoff) (c max(0, v - v_knee) - c_rebound max(0, -v - v_knee)),
    D_k(v) = -(1 - blowoff) (c max(0, v - v_knee)**2 + c_rebound max(0, -v - v_knee)**2)/2,

so the damper and its knee together give ``c v`` up to the knee and ``c v_knee + blowoff c (v -
v_knee)`` beyond it (rebound alike with ``c_rebound``): continuous, piecewise linear. ``blowoff
= 1`` is no knee (the numeric default). The knee's own dissipation is negative (it takes back
part of the damper's); the damper's and the knee's sum is ``>= 0`` for ``0 <= blowoff``.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .algebra import Ramp
from .elements import Element

__all__ = ["BlowOffKnee"]


@dataclass(frozen=True)
class BlowOffKnee(Element):
    """The knee of the damper ``damping`` / ``rebound`` at ``knee``, high-speed slope ratio ``ratio``."""

    damping: sp.Symbol = sp.S.Zero
    rebound: sp.Symbol = sp.S.Zero
    knee: sp.Symbol = sp.S.One
    ratio: sp.Symbol = sp.S.One

    @property
    def parameters(self) -> tuple[sp.Symbol, ...]:
        return (self.damping, self.rebound, self.knee, self.ratio)

    def damper_force(self, v: sp.Expr) -> sp.Expr:
        over, under = Ramp(v - self.knee), Ramp(-v - self.knee)
        return -(1 - self.ratio) * (self.damping * over - self.rebound * under)

    def dissipation(self, v: sp.Expr) -> sp.Expr:
        over, under = Ramp(v - self.knee), Ramp(-v - self.knee)
        return -(1 - self.ratio) * (self.damping * over**2 + self.rebound * under**2) / 2
