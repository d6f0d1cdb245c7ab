"""Measured test durations: ``make durations`` writes ``tests/data/durations.json`` from a run's
JUnit XML (setup + call + teardown of each test, as pytest's junitxml records them).

``tests/conftest.py`` marks every test measured at :data:`SLOW_S` or more ``slow``, so that
``make test-fast`` (the inner loop: ``-m "not slow and not deep"``) leaves it out without a
hand-kept list; ``make test`` runs it as before. A test that is not in the file (new, or renamed
since the last measurement) counts as fast until it is measured.

    python -m tests._durations RUN.xml tests/data/durations.json
    python -m tests._durations --merge RUN.xml tests/data/durations.json   # keep the larger
"""

from __future__ import annotations

import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

#: A test measured at this many seconds or more (on the 2-core machine, two xdist workers) is slow.
SLOW_S = 1.0
#: Durations below this are not kept (the file lists what could matter, not every test).
KEEP_S = 0.25
DATA = Path(__file__).with_name("data") / "durations.json"


def load(path: Path = DATA) -> dict[str, float]:
    """``{node id: seconds}`` of the measured tests (empty when there is no measurement)."""
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        return {}
    return {str(k): float(v) for k, v in data["tests"].items()}


def node_id(case: ET.Element) -> str:
    """The pytest node id of a JUnit ``testcase`` (``classname`` is the dotted module path)."""
    module = case.get("classname", "").replace(".", "/") + ".py"
    return f"{module}::{case.get('name')}"


def from_junit(xml: Path) -> dict[str, float]:
    out: dict[str, float] = {}
    for case in ET.parse(xml).getroot().iter("testcase"):
        if case.find("skipped") is not None:
            continue
        out[node_id(case)] = out.get(node_id(case), 0.0) + float(case.get("time", 0.0))
    return out


def merged(old: dict[str, float], measured: dict[str, float]) -> dict[str, float]:
    """Each test's larger figure of ``old`` and ``measured`` (a test the file does not list gets
    its first one): a run on a fast host does not take a slow test's mark away."""
    return {k: max(old.get(k, 0.0), measured.get(k, 0.0)) for k in sorted({*old, *measured})}


def main(argv: list[str]) -> int:
    merge = argv[:1] == ["--merge"]
    argv = argv[1:] if merge else argv
    if len(argv) != 2:
        print("usage: python -m tests._durations [--merge] RUN.xml OUT.json", file=sys.stderr)
        return 2
    measured = from_junit(Path(argv[0]))
    if merge:
        measured = merged(load(Path(argv[1])), measured)
    kept = {k: round(v, 2) for k, v in sorted(measured.items()) if v >= KEEP_S}
    about = (
        "seconds per test (setup + call + teardown), two xdist workers on the 2-core "
        "machine: the largest figure of the runs merged in (python -m tests._durations "
        "--merge RUN.xml OUT.json), so a run on a fast host keeps a slow test slow; "
        "make durations rewrites it from one run (tests/_durations.py)"
        if merge
        else "seconds per test (setup + call + teardown) of one `make durations` run "
        "(two xdist workers on the 2-core machine); tests/_durations.py"
    )
    doc = {"about": about, "slow_s": SLOW_S, "tests": kept}
    Path(argv[1]).write_text(json.dumps(doc, indent=1, sort_keys=False) + "\n")
    slow = sum(1 for v in kept.values() if v >= SLOW_S)
    print(f"{len(measured)} tests measured; {len(kept)} kept; {slow} at {SLOW_S} s or more")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
