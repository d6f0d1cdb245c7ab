"""Drift check: compare the file lists and bytes of ``generated/`` with what ``derivation/`` writes.

What ``derivation/`` writes comes from the derive cache (:mod:`derivation.cache`), which derives
afresh whenever any source of ``derivation/``, a pinned version or the interpreter changed, and
never uses an entry whose digests do not match. Prints a unified diff and the one command that
fixes it; exits 1 on any difference. ``--no-cache`` derives into a temporary folder instead.
"""

from __future__ import annotations

import difflib
import sys
import tempfile
from pathlib import Path


def compare(fresh: Path, committed: Path) -> list[str]:
    """Human-readable differences between two generated trees (empty when identical)."""
    problems: list[str] = []
    want = {p.name for p in fresh.iterdir() if p.is_file()}
    have = (
        {p.name for p in committed.iterdir() if p.is_file() and not p.name.startswith(".")}
        if committed.is_dir()
        else set()
    )
    for name in sorted(want - have):
        problems.append(f"missing from {committed}: {name}")
    for name in sorted(have - want):
        problems.append(f"not written by the generator (stale or hand-made): {committed / name}")
    for name in sorted(want & have):
        a, b = (fresh / name).read_bytes(), (committed / name).read_bytes()
        if a != b:
            diff = difflib.unified_diff(
                b.decode(errors="replace").splitlines(keepends=True),
                a.decode(errors="replace").splitlines(keepends=True),
                fromfile=f"{committed.name}/{name} (committed)",
                tofile=f"{committed.name}/{name} (derived now)",
                n=2,
            )
            problems.append("".join(list(diff)[:200]))
    return problems


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    fresh_derivation = "--no-cache" in argv
    argv = [a for a in argv if a != "--no-cache"]
    committed = Path(argv[0]) if argv else Path("generated")
    if fresh_derivation:
        from .generate import generate

        with tempfile.TemporaryDirectory() as tmp:
            fresh = Path(tmp) / "generated"
            generate(fresh)
            problems = compare(fresh, committed)
    else:
        from .cache import entry

        problems = compare(entry().generated, committed)
    if problems:
        print("\n".join(problems))
        print(f"check-derived: {committed}/ differs from what derivation/ writes. Fix: make derive")
        return 1
    print(f"check-derived: {committed}/ is exactly what derivation/ writes")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
