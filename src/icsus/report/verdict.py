"""Section 0: the verdict, the layouts of the set compared (:mod:`icsus.analysis.verdict`, as ``icsus compare``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .document import Report, Section

__all__ = ["VerdictNumbers", "compute", "conclusions", "render", "SECTION"]


@dataclass
class VerdictNumbers:
    """The verdict of :func:`icsus.analysis.verdict.verdict` with its defaults (road class C at 20 m/s,
    the traction step and hard braking over 10 s, linear models with rigid wheels).

    Attributes
    ----------
    table : dict
        ``header`` and ``rows`` of the verdict table (each cell a number and its mark).
    findings : list of str
        The criteria on which the layouts differ, one sentence each.
    summary : str
        Best and worst counts per layout.
    record : dict
        :meth:`icsus.analysis.verdict.Verdict.to_dict`.
    """

    table: dict[str, Any]
    findings: list[str]
    summary: str
    record: dict[str, Any]


def compute(ps: Any) -> VerdictNumbers:
    """The verdict on ``ps`` (the same computation as ``icsus compare``)."""
    from ..analysis.verdict import verdict

    vd = verdict(ps)
    header, rows = vd.table()
    return VerdictNumbers(
        table={"header": header, "rows": rows},
        findings=vd.findings(),
        summary=vd.summary(),
        record=vd.to_dict(),
    )


def conclusions(nums: VerdictNumbers) -> list[str]:
    """The findings that differ between the layouts, then the best/worst count."""
    return [*nums.findings, nums.summary]


def render(rep: Report, nums: VerdictNumbers) -> None:
    """The verdict table first; its findings are the report's summary."""
    rec = nums.record
    rep.heading("Verdict: the layouts compared on this set")
    rep.para(
        f"Each layout of the set on an ISO 8608 class {rec['road_classes'][0]} road at "
        f"{rec['speeds_mps'][0]:g} m/s (icsus ride) and in the traction step and hard braking "
        f"over {rec['duration_s']:g} s (icsus simulate), {rec['kinematics']} kinematics, "
        f"{rec['wheels']} wheels. + marks the best layout of a row, - the worst. The set's "
        f"anti-squat is {rec['anti_squat_pct']:.1f} % and its anti-dive "
        f"{rec['anti_dive_pct']:.1f} % (the whole machine's centre of mass; the same for every "
        "layout, as icsus params check states them). `icsus compare --params FILE` prints the "
        "same table for more road classes and speeds."
    )
    rep.table(nums.table["header"], nums.table["rows"])
    texts = conclusions(nums)
    for text in texts:
        rep.conclude(text)
    rep.summary = list(texts)
    rep.numbers["verdict"] = nums.record


SECTION = Section("verdict", compute, render)
