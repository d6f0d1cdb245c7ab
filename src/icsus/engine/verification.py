"""The thesis-equation verification report shipped in ``generated/`` (computed by ``derivation/``)."""

from __future__ import annotations

import json
import sys
from importlib import resources
from pathlib import Path

from ..errors import GeneratedCodeError

__all__ = ["load_records", "summary", "recompute"]

STATUSES = ("identical", "equivalent", "differs")


def load_records() -> list[dict]:
    """The records of ``generated/verification.json`` (one per printed thesis equation)."""
    try:
        text = resources.files("icsus_generated").joinpath("verification.json").read_text()
    except (FileNotFoundError, ModuleNotFoundError) as exc:
        raise GeneratedCodeError(
            "generated/verification.json is missing; run `make derive`"
        ) from exc
    try:
        records = json.loads(text)
    except json.JSONDecodeError as exc:
        raise GeneratedCodeError(
            f"generated/verification.json is corrupted ({exc.msg}); run `make derive`"
        ) from exc
    for r in records:
        if (
            not {"equation", "status", "dimensionally_consistent", "residual"} <= set(r)
            or r["status"] not in STATUSES
        ):
            raise GeneratedCodeError(
                "generated/verification.json has a malformed record; run `make derive`"
            )
    return records


def _dims(r: dict) -> str:
    """consistent | inconsistent | undetermined (records written before the status field: from the
    boolean)."""
    if "dimension_status" in r:
        return r["dimension_status"]
    return {True: "consistent", False: "inconsistent"}.get(
        r["dimensionally_consistent"], "undetermined"
    )


def summary(records: list[dict]) -> str:
    """A readable summary: counts, then the equations that differ or are dimensionally inconsistent."""
    n = {s: sum(r["status"] == s for r in records) for s in STATUSES}
    numbered = sorted({int("".join(c for c in r["equation"] if c.isdigit())) for r in records})
    lines = [
        f"Thesis equations checked: {len(records)} printed lines covering eqs ({numbered[0]})-({numbered[-1]})",
        f"  identical {n['identical']}, equivalent {n['equivalent']}, differs {n['differs']}",
        "  dimensionally inconsistent as printed: "
        + (
            ", ".join(f"({r['equation']})" for r in records if _dims(r) == "inconsistent") or "none"
        ),
        "  dimension undetermined: "
        + (
            ", ".join(f"({r['equation']})" for r in records if _dims(r) == "undetermined") or "none"
        ),
        "  errors enter at (the thesis's own step fails): "
        + (
            ", ".join(
                f"({r['equation']})" for r in records if r.get("follows_from_thesis") is False
            )
            or "none"
        ),
        "",
        f"  {'eq':>5}  {'status':<10}  {'dims':<14}  residual (thesis - derived)",
    ]
    for r in records:
        dims = {"consistent": r.get("dimensions_thesis", "ok")}.get(_dims(r), _dims(r).upper())
        res = r["residual"] if len(r["residual"]) <= 70 else r["residual"][:67] + "..."
        sub = (
            f"  [{r['substitution']}]"
            if r.get("substitution") and r["status"] == "equivalent"
            else ""
        )
        lines.append(
            f"  {'(' + r['equation'] + ')':>5}  {r['status']:<10}  {dims:<14}  {res if r['status'] == 'differs' else ''}{sub}"
        )
    return "\n".join(lines)


def recompute() -> list[dict]:
    """Re-run the derivation's verification (needs the source checkout with ``derivation/``)."""
    import icsus_generated

    root = Path(icsus_generated.__file__).resolve().parent.parent
    if not (root / "derivation" / "verify.py").is_file():
        raise GeneratedCodeError(
            "the derivation sources are not available here (installed without the repository)"
        )
    if str(root) not in sys.path:
        sys.path.insert(0, str(root))
    from derivation import verify  # noqa: PLC0415 - derivation is optional at run time

    return [r.as_json() for r in verify.verify_all()]
