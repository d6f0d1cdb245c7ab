"""Section 1: the thesis's printed equations checked against the derivation, with the errata."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .document import Report, Section, numbers_of

__all__ = ["VerificationNumbers", "compute", "conclusions", "render", "SECTION"]


@dataclass
class VerificationNumbers:
    """Counts of the verification records and the lines that differ.

    Attributes
    ----------
    verification : dict
        ``lines``, one count per status (identical, equivalent, differs),
        ``dimensionally_inconsistent`` and ``errors_enter_at`` (equation labels).
    errata : list of tuple
        One row per differing line: (eq, dimensionally consistent, follows from the thesis's
        previous step, residual thesis − derived).
    """

    verification: dict[str, Any]
    errata: list[tuple[str, str, str, str]]


def compute(ps: Any) -> VerificationNumbers:
    """Count the shipped verification records (the parameter set is not used)."""
    from ..engine import verification

    records = verification.load_records()
    n = {s: sum(r["status"] == s for r in records) for s in verification.STATUSES}
    rows = []
    for r in records:
        if r["status"] != "differs":
            continue
        res = r["residual"]
        rows.append(
            (
                f"({r['equation']})",
                "yes" if r["dimensionally_consistent"] else "NO",
                {True: "yes", False: "NO"}.get(r.get("follows_from_thesis"), "–"),
                res if len(res) <= 90 else res[:87] + "...",
            )
        )
    return VerificationNumbers(
        verification={
            "lines": len(records),
            **n,
            "dimensionally_inconsistent": [
                r["equation"] for r in records if not r["dimensionally_consistent"]
            ],
            "errors_enter_at": [
                r["equation"] for r in records if r.get("follows_from_thesis") is False
            ],
        },
        errata=rows,
    )


def conclusions(nums: VerificationNumbers) -> list[str]:
    """The counts as one sentence."""
    v = nums.verification
    inconsistent, enters = v["dimensionally_inconsistent"], v["errors_enter_at"]
    return [
        f"Of the {v['lines']} printed lines of eqs (1)-(37), {v['identical']} are identical to the "
        f"derivation, {v['equivalent']} equivalent within the thesis's stated scope and "
        f"{v['differs']} differ; {len(inconsistent)} are dimensionally inconsistent as printed "
        f"({', '.join(inconsistent) or 'none'}), and the thesis's own step fails at "
        f"{', '.join(f'({e})' for e in enters) or 'no equation'}."
    ]


def render(rep: Report, nums: VerificationNumbers) -> None:
    """The counts, then the errata table."""
    rep.heading("1. The thesis's equations checked against the derivation")
    rep.para(
        "Each printed line of equations (1)-(37) is compared by sympy with the re-derived "
        "expression (derivation/verify.py; the records ship as generated/verification.json)."
    )
    for text in conclusions(nums):
        rep.conclude(text)
    rep.heading("Errata: every line that differs", 3)
    rep.table(
        (
            "eq",
            "dimensionally consistent",
            "follows from the thesis's previous step",
            "thesis − derived",
        ),
        nums.errata,
    )
    rep.numbers["verification"] = numbers_of(nums)["verification"]


SECTION = Section("verification", compute, render)
