"""Determinism, and the drift check through the derive cache, from the run's one extra derivation.

The session's derivation (the derive cache's entry, what ``make derive`` wrote, derived under
PYTHONHASHSEED=0 by the Makefile) is compared with ONE more derivation: ``make check-derived``'s
command run on a copy of ``derivation/`` with a planted edit of one docstring, under another
string-hash seed, with an empty cache. It must

* fail, naming the model whose text the edit changed (a planted edit of a derivation source is
  never hidden by the cache), and
* write, apart from the planted text, exactly the bytes of the session's tree (any set- or
  dict-order dependence of the output would show under the other seed).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import derivation
from derivation.check_derived import compare

PLANT = ("The thesis concept, derived correctly", "The thesis concept, derived (planted)")
FINGERPRINT = "# Body fingerprint (sha256): "


@pytest.mark.slow
def test_another_seed_and_a_planted_source_edit(tmp_path, derived_entry):
    src = tmp_path / "src"
    shutil.copytree(
        Path(derivation.__path__[0]),
        src / "derivation",
        ignore=shutil.ignore_patterns("__pycache__"),
    )
    gen = src / "derivation" / "generate.py"
    text = gen.read_text()
    assert text.count(PLANT[0]) == 1
    gen.write_text(text.replace(*PLANT))
    committed = tmp_path / "committed"
    shutil.copytree(derived_entry.generated, committed)
    env = dict(os.environ, PYTHONHASHSEED="1", ICSUS_DERIVE_CACHE=str(tmp_path / "cache"))
    res = subprocess.run(
        [sys.executable, "-m", "derivation.check_derived", str(committed)],
        cwd=src,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert res.returncode == 1, res.stdout + res.stderr
    assert "interconnected__linear__rigid.py" in res.stdout and "Fix: make derive" in res.stdout
    assert "(planted)" in res.stdout
    # the other seed's tree, the planted text put back, is the session's byte for byte
    (fresh,) = [p / "generated" for p in (tmp_path / "cache").iterdir() if p.is_dir()]
    changed = []
    for f in sorted(fresh.iterdir()):
        data = f.read_text()
        if PLANT[1] in data:
            changed.append(f.name)
            data = data.replace(PLANT[1], PLANT[0])
            want = (committed / f.name).read_text()
            strip = lambda t: [ln for ln in t.splitlines() if not ln.startswith(FINGERPRINT)]  # noqa: E731
            assert strip(data) == strip(want), f.name
        else:
            assert f.read_bytes() == (committed / f.name).read_bytes(), f.name
    assert changed == ["MODELS.md", "interconnected__linear__rigid.py"], changed
    assert sorted(p.name for p in fresh.iterdir()) == sorted(p.name for p in committed.iterdir())


def test_compare_sees_a_one_byte_difference(tmp_path):
    """The comparison used by the drift check can fail."""
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    (a / "m.py").write_bytes(b"x = 1.0\n")
    (b / "m.py").write_bytes(b"x = 1.5\n")
    problems = compare(a, b)
    assert len(problems) == 1 and "-x = 1.5" in problems[0] and "+x = 1.0" in problems[0]
