"""Shared test helpers: the repository root on sys.path, and a guard that tests leave the checkout alone."""

from __future__ import annotations

import atexit
import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


from tests._checkout_guard import changes, snapshot  # noqa: E402  (needs ROOT on sys.path)

try:  # Hypothesis's storage (example database, constants cache) in a temporary folder, not
    # a .hypothesis/ folder in the checkout
    from hypothesis.configuration import set_hypothesis_home_dir
except ImportError:  # pragma: no cover - hypothesis is in the lock file
    pass
else:
    _HYPOTHESIS_HOME = tempfile.mkdtemp(prefix="icsus-tests-hypothesis-")
    atexit.register(shutil.rmtree, _HYPOTHESIS_HOME, ignore_errors=True)
    set_hypothesis_home_dir(_HYPOTHESIS_HOME)


@pytest.fixture(scope="session", autouse=True)
def checkout_left_alone():
    """Fail the session when any test created, changed or deleted a file in the checkout."""
    before = snapshot(ROOT)
    yield
    if before is None:
        return
    changed = changes(before, snapshot(ROOT) or {})
    if changed:
        pytest.fail(
            f"the checkout changed during the tests (tests must write under tmp_path): "
            f"{', '.join(changed[:10])}"
            + (f" and {len(changed) - 10} more" if len(changed) > 10 else ""),
            pytrace=False,
        )


@pytest.fixture(autouse=True)
def _sigint_handler_restored():
    """Every test starts with the SIGINT handler it found and leaves it so: a test that left
    SIGINT ignored made a later test in the same worker see SIG_IGN as "restored"."""
    import signal

    before = signal.getsignal(signal.SIGINT)
    yield
    if signal.getsignal(signal.SIGINT) is not before:
        signal.signal(signal.SIGINT, before)


@pytest.fixture(scope="session")
def derived_entry():
    """The derive cache's entry of the current sources (derived at most once per test run)."""
    from tests._derived import entry

    return entry()


# --------------------------------------------------------------------------- the matrices
#: ``make test-full`` (ICSUS_TEST_FULL=1) runs every case of every matrix; ``make test`` (CI)
#: runs each matrix's representative cases, chosen below. A matrix is a test marked
#: ``@pytest.mark.matrix(keep=N)`` whose cases take seconds each (a derivation, a simulation,
#: a subprocess): the same test body checks them all in the full run.
FULL_MATRICES = os.environ.get("ICSUS_TEST_FULL", "") not in ("", "0")


def representative(cases: list, keep: int) -> list:
    """The cases of a matrix ``make test`` runs: first a set in which every value of every
    parameter axis appears at least once (each-choice coverage, by greedy set cover),
    then, when that is more than ``keep``, ``keep`` of those spread evenly over it (the first
    and the last always among them). Deterministic: the same checkout runs the same cases."""
    pairs = [set(item.callspec.indices.items()) for item in cases]
    every = set().union(*pairs)
    seen: set[tuple[str, int]] = set()
    chosen: list[int] = []
    while seen != every:  # greedy set cover: the case with the most values not yet seen
        best = max(range(len(cases)), key=lambda i: (len(pairs[i] - seen), -i))
        chosen.append(best)
        seen |= pairs[best]
    cover = [cases[i] for i in sorted(chosen)]
    if len(cover) <= keep:
        return cover
    if keep == 1:
        return cover[:1]
    step = (len(cover) - 1) / (keep - 1)
    return [cover[round(i * step)] for i in range(keep)]


def dearest_modules_first(items, durations: dict[str, float]) -> None:
    """Reorder ``items`` in place: test modules by their measured total, dearest first, each
    module's tests in their own order (module fixtures are set up once per worker, as before).

    With two workers the suite ends when the later one does; a module of minutes started last
    leaves the other core idle meanwhile. Dealt dearest first, the long modules overlap with the
    many short ones behind them. Unmeasured modules count as 0 and keep their order.
    """
    cost: dict[str, float] = {}
    first: dict[str, int] = {}
    for i, item in enumerate(items):
        mod = item.nodeid.split("::", 1)[0]
        cost[mod] = cost.get(mod, 0.0) + durations.get(item.nodeid, 0.0)
        first.setdefault(mod, i)
    order = {m: k for k, m in enumerate(sorted(cost, key=lambda m: (-cost[m], first[m])))}
    items.sort(key=lambda it: order[it.nodeid.split("::", 1)[0]])  # stable within a module


def mark_measured_slow(items, durations: dict[str, float], slow_s: float) -> list:
    """Mark ``slow`` every item measured at ``slow_s`` seconds or more (tests/_durations.py);
    returns the items it marked. An item without a measurement is left as it is."""
    marked = []
    for item in items:
        if durations.get(item.nodeid, 0.0) >= slow_s and item.get_closest_marker("slow") is None:
            item.add_marker(pytest.mark.slow)
            marked.append(item)
    return marked


@pytest.hookimpl(tryfirst=True)  # before ``-m`` deselects by the marks
def pytest_collection_modifyitems(config, items):
    from tests import _durations

    durations = _durations.load()
    mark_measured_slow(items, durations, _durations.SLOW_S)
    dearest_modules_first(items, durations)
    if FULL_MATRICES:
        return
    groups: dict[tuple, list] = {}
    for item in items:
        mark = item.get_closest_marker("matrix")
        if mark is not None and hasattr(item, "callspec"):
            groups.setdefault((item.path, item.originalname), []).append(item)
    # a test marked ``full`` runs in make test-full only (minutes on its own; its docstring or
    # mark says which smaller case make test checks the same claim on)
    drop = {id(i) for i in items if i.get_closest_marker("full") is not None}
    for cases in groups.values():
        keep = cases[0].get_closest_marker("matrix").kwargs.get("keep", 2)
        if isinstance(keep, int):
            chosen = {id(c) for c in representative(cases, keep)}
        else:  # the representative cases named by their ids: a stale name is an error
            by_id = {c.callspec.id: c for c in cases}
            stale = [k for k in keep if k not in by_id]
            if stale:
                raise pytest.UsageError(
                    f"{cases[0].nodeid.split('[')[0]}: matrix(keep=...) names no case {stale[0]!r}"
                )
            chosen = {id(by_id[k]) for k in keep}
        drop |= {id(c) for c in cases if id(c) not in chosen}
    if drop:
        config.hook.pytest_deselected(items=[i for i in items if id(i) in drop])
        items[:] = [i for i in items if id(i) not in drop]
