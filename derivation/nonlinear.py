"""Nonlinear spring and damper laws of the suspension elements (icsus; the thesis's are linear).

Each law is a function of the element's compression ``x`` (spring) or compression rate ``v``
(damper), compressive force positive, with its potential or Rayleigh dissipation, so the force
route and the energy route see the same element.

Damper (per element: ``c, c_rebound, v_knee, blowoff`` = ``c, c_rebound, v_knee, blowoff``
for the interconnection, ``c1, c1_rebound, v_knee1, blowoff1`` front, ``c2, ...`` rear):

* asymmetric: the compression coefficient ``c`` while the element shortens (``v >= 0``), the
  rebound coefficient ``c_rebound`` while it extends (``v < 0``); motorcycle dampers are 2-3x
  stiffer in rebound;
* blow-off knee: above the knee speed ``v_knee`` (the shaft speed at which the high-speed
  valving opens) the slope drops to ``blowoff`` times the low-speed one, in both directions:

      F_d(v) = c   g(max(v, 0)) + c_rebound g(min(v, 0)),
      g(w)   = w - (1 - blowoff) (max(0, w - v_knee) - max(0, -w - v_knee)),

  continuous, piecewise linear; ``blowoff = 1`` (no knee) and ``c_rebound = c`` give the
  thesis's ``c v``. Dissipation ``D(v) = c G(max(v, 0)) + c_rebound G(min(v, 0))`` with
  ``G(w) = w**2/2 - (1 - blowoff)(max(0, w - v_knee)**2 + max(0, -w - v_knee)**2)/2``.

Spring (``k, prog`` interconnection; ``k1, prog1``; ``k2, prog2``): a progressive rate, rising
linearly with compression from static, ``dF/dx = k (1 + prog x)``:

      F_k(x) = F_pre + k (x + prog x**2/2),   V(x) = F_pre x + k (x**2/2 + prog x**3/6),

``prog = 0`` the thesis's linear spring (``prog`` in 1/m: the rate doubles ``1/prog`` into
compression). ``F_pre`` is the preload the static equilibrium solves (at ``x = 0``, so the
progression does not change it).
"""

from __future__ import annotations

import sympy as sp

from .symbols import S

__all__ = ["DamperLaw", "SpringLaw", "DAMPERS", "SPRINGS"]


def _g(w: sp.Expr, v_knee: sp.Expr, blowoff: sp.Expr) -> sp.Expr:
    return w - (1 - blowoff) * (sp.Max(0, w - v_knee) - sp.Max(0, -w - v_knee))


def _G(w: sp.Expr, v_knee: sp.Expr, blowoff: sp.Expr) -> sp.Expr:
    return w**2 / 2 - (1 - blowoff) * (sp.Max(0, w - v_knee) ** 2 + sp.Max(0, -w - v_knee) ** 2) / 2


class DamperLaw:
    """An asymmetric damper with a blow-off knee: compression ``c``, rebound ``c_rebound``."""

    def __init__(self, c: sp.Symbol, c_rebound: sp.Symbol, v_knee: sp.Symbol, blowoff: sp.Symbol):
        self.c, self.c_rebound, self.v_knee, self.blowoff = c, c_rebound, v_knee, blowoff

    @property
    def parameters(self) -> tuple[sp.Symbol, ...]:
        return (self.c, self.c_rebound, self.v_knee, self.blowoff)

    def force(self, v: sp.Expr) -> sp.Expr:
        """Compressive force at compression rate ``v``."""
        vk, b = self.v_knee, self.blowoff
        return self.c * _g(sp.Max(v, 0), vk, b) + self.c_rebound * _g(sp.Min(v, 0), vk, b)

    def dissipation(self, v: sp.Expr) -> sp.Expr:
        """Rayleigh's ``D(v)``: ``dD/dv = force(v)``, ``D(0) = 0``."""
        vk, b = self.v_knee, self.blowoff
        return self.c * _G(sp.Max(v, 0), vk, b) + self.c_rebound * _G(sp.Min(v, 0), vk, b)


class SpringLaw:
    """A progressive spring: rate ``k (1 + prog x)`` at compression ``x`` from static."""

    def __init__(self, k: sp.Symbol, prog: sp.Symbol):
        self.k, self.prog = k, prog

    @property
    def parameters(self) -> tuple[sp.Symbol, ...]:
        return (self.k, self.prog)

    def force(self, x: sp.Expr, preload: sp.Expr = sp.S.Zero) -> sp.Expr:
        return preload + self.k * (x + self.prog * x**2 / 2)

    def potential(self, x: sp.Expr, preload: sp.Expr = sp.S.Zero) -> sp.Expr:
        return preload * x + self.k * (x**2 / 2 + self.prog * x**3 / 6)


#: The dampers of the layouts: "between" is the interconnection (eq 16), "front"/"rear" the
#: independent ones.
DAMPERS = {
    "between": DamperLaw(S.c, S.c_rebound, S.v_knee, S.blowoff),
    "front": DamperLaw(S.c1, S.c1_rebound, S.v_knee1, S.blowoff1),
    "rear": DamperLaw(S.c2, S.c2_rebound, S.v_knee2, S.blowoff2),
}
SPRINGS = {
    "between": SpringLaw(S.k, S.prog),
    "front": SpringLaw(S.k1, S.prog1),
    "rear": SpringLaw(S.k2, S.prog2),
}
