"""The bounded suspension's answer: hard braking, full traction and rough roads with the end stops."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .document import Report, Section, fmt_t

__all__ = ["BoundedNumbers", "compute", "conclusions", "render", "SECTION"]

#: The models of the answer: the linear kinematics with tyred wheels (unilateral tyres), the
#: README's table (icsus.engine.bounded.answer_rows); 3 s manoeuvres, ISO 8608 roads for 20 s at 25 m/s.
KINEMATICS, WHEELS = "linear", "tyred"


@dataclass
class BoundedNumbers:
    """Per layout, :func:`icsus.engine.bounded.answer_rows`' row.

    Attributes
    ----------
    rows : list of dict
        ``braking`` / ``traction-step``: ``peak_pitch_rad``, ``first_stop_s``,
        ``peak_stop_force_N``, ``min_R1_N``, ``min_R2_N``, ``overturn_s``;
        ``road_C_on_stop_fraction``, ``road_D_on_stop_fraction``.
    has_stops : bool
        Whether the set has any end stop (a set without them has nothing to answer).
    """

    rows: list[dict[str, Any]]
    has_stops: bool


def compute(ps: Any) -> BoundedNumbers:
    """The answer rows of the three layouts on ``ps`` (none when the set has no stop)."""
    from ..engine.bounded import answer_rows
    from ..params import STOPS, has_stop

    stops = any(has_stop(ps, n) for n in STOPS)
    rows = answer_rows(ps, kinematics=KINEMATICS, wheels=WHEELS) if stops else []
    return BoundedNumbers(rows=rows, has_stops=stops)


_WHAT = {"braking": "hard braking (Fb1)", "traction-step": "full traction (Ft2)"}


def conclusions(nums: BoundedNumbers) -> list[str]:
    """Per manoeuvre: the largest and smallest peak pitch, the first stop, the largest stop
    force and the lifted wheels; per road class: the time on a stop of each layout."""
    if not nums.has_stops:
        return ["The set has no end stops: its suspension travel is unbounded (as the thesis's)."]
    rows = {r["layout"]: r for r in nums.rows}
    out = []
    for man, what in _WHAT.items():
        pitch = {n: r[man]["peak_pitch_rad"] for n, r in rows.items()}
        worst, best = max(pitch, key=pitch.get), min(pitch, key=pitch.get)
        first = {n: r[man]["first_stop_s"] for n, r in rows.items() if r[man]["first_stop_s"]}
        force = {n: r[man]["peak_stop_force_N"] for n, r in rows.items()}
        lifted = [
            f"{n} its {'front' if r[man]['min_R1_N'] <= 0 else 'rear'} tyre"
            for n, r in rows.items()
            if min(r[man]["min_R1_N"], r[man]["min_R2_N"]) <= 0
        ]
        text = f"Under {what} the {worst} layout pitches most, {pitch[worst]:.4f} rad" + (
            f" ({pitch[worst] / pitch[best]:.1f} times the {best} layout's {pitch[best]:.4f})"
            if pitch[best] > 0
            else ""
        )
        if first:
            n0 = min(first, key=first.get)
            text += f"; the {n0} layout reaches a stop first, {fmt_t(first[n0])}"
        else:
            text += "; no layout reaches a stop"
        fmax = max(force, key=force.get)
        text += f"; the largest stop force is the {fmax} layout's {force[fmax]:.0f} N"
        text += f"; lifted: {', '.join(lifted)}." if lifted else "; no tyre lifts."
        out.append(text)
    for cls in ("C", "D"):
        key = f"road_{cls}_on_stop_fraction"
        share = {n: 100 * r[key] for n, r in rows.items()}
        worst = max(share, key=share.get)
        out.append(
            f"On a class {cls} road at 25 m/s a stop is engaged "
            + ", ".join(f"{v:.2f} % of the time ({n})" for n, v in share.items())
            + f": the {worst} layout rides its stops most."
        )
    return out


def render(rep: Report, nums: BoundedNumbers) -> None:
    """The answer table and its conclusions."""
    rep.heading("The bounded suspension: end stops under braking, traction and rough roads")
    rep.para(
        "Linear kinematics with unilateral tyres, the set's end stops and asymmetric dampers; hard "
        "braking and full traction for 3 s, ISO 8608 roads at 25 m/s for 20 s "
        "(icsus.bounded.answer_rows). Pitch in rad, times in s, forces in N, road columns in % of "
        "the time on a stop."
    )
    if nums.rows:
        header = ["layout"]
        for man in _WHAT:
            header += [
                f"{man}: peak pitch",
                "first stop",
                "peak stop force",
                "min R1",
                "min R2",
            ]
        header += ["class C on a stop", "class D on a stop"]
        table = []
        for r in nums.rows:
            cells: list[Any] = [r["layout"]]
            for man in _WHAT:
                m = r[man]
                cells += [
                    m["peak_pitch_rad"],
                    m["first_stop_s"],
                    m["peak_stop_force_N"],
                    m["min_R1_N"],
                    m["min_R2_N"],
                ]
            cells += [100 * r["road_C_on_stop_fraction"], 100 * r["road_D_on_stop_fraction"]]
            table.append(cells)
        rep.table(header, table)
    for text in conclusions(nums):
        rep.conclude(text)
    rep.numbers["bounded"] = {"rows": nums.rows, "has_stops": nums.has_stops}


SECTION = Section("bounded suspension", compute, render)
