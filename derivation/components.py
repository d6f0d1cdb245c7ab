"""Swappable parts of a model besides its elements: the drive and the wheels (icsus).

A model is ``assemble(layout, kinematics, wheels, drive)`` (:mod:`derivation.assemble`); this
module holds the drive and wheel components, which the kinematics routes
(:mod:`derivation.equations_of_motion`, :mod:`derivation.tyred`, :mod:`derivation.exact`) call
without knowing which one they were given:

* a :class:`Drive` gives the loads the drive puts on the rear arm and its wheel, for the sprocket
  and contact positions of the route (the chain pull of :mod:`derivation.chain_drive`; the shaft
  drive, whose torque the arm reacts, puts none);
* a :class:`Wheels` model names its extra states and what the contact force is.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import sympy as sp

from . import chain_drive, free_bodies

__all__ = ["Drive", "DRIVES", "Wheels", "WHEELS"]

Point = tuple[sp.Expr, sp.Expr]


@dataclass(frozen=True)
class Drive:
    """How the drive torque reaches the rear arm."""

    name: str
    description: str
    chain: bool

    def rear_loads(
        self, axle: Point | None = None, engine: Point | None = None, contact: Point | None = None
    ) -> tuple[list, dict]:
        """``(loads, values)``: free-body loads on the rear arm and wheel relative to the pivot,
        in placeholder symbols, and the placeholders' expressions (see :class:`chain_drive.Pull`).
        The positions default to the linear model's reference geometry."""
        if not self.chain:
            return [], {}
        pl = chain_drive.pull(axle, engine, contact)
        return pl.loads, pl.values

    def free_bodies(
        self, layout: free_bodies.Layout, extra: dict[str, list] | None = None
    ) -> free_bodies.FreeBodies:
        """Stage 2 with this drive: :func:`derivation.free_bodies.derive` with the drive's loads
        (reference geometry) on the rear arm and its wheel, ``extra`` loads besides."""
        pulls, values = self.rear_loads()
        loads = dict(extra or {})
        loads["rear"] = [*loads.get("rear", []), *pulls]
        fb = free_bodies.derive(layout, loads)
        return replace(fb, R2=fb.R2.subs(values)) if values else fb


DRIVES: dict[str, Drive] = {
    "chain": Drive(
        "chain", "the upper chain run pulls the rear sprocket (derivation.chain_drive)", True
    ),
    "shaft": Drive("shaft", "the drive torque is reacted by the swingarm (the thesis)", False),
}


@dataclass(frozen=True)
class Wheels:
    """A wheel model: its states beyond the chassis's and the word for its contact force."""

    name: str
    extra_states: tuple[str, ...] = field(default=())
    contact: str = "wheel load (vertical contact force)"

    @property
    def tyred(self) -> bool:
        return bool(self.extra_states)


WHEELS: dict[str, Wheels] = {
    "rigid": Wheels("rigid"),
    "tyred": Wheels("tyred", ("z1", "z2"), "tyre contact force"),
}
