"""Shared test helpers: the repository root on sys.path, and a guard that tests leave the checkout alone."""

from __future__ import annotations

import atexit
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


@pytest.fixture(scope="session")
def derived_entry():
    """The derive cache's entry of the current sources (derived at most once per test run)."""
    from tests._derived import entry

    return entry()
