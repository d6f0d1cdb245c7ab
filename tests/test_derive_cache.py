"""The derive cache: keyed on the sources, the pins and the interpreter; a damaged or foreign entry
is detected by its digests and rebuilt, never used.

These tests plant each kind of damage in a copy of the session's entry (no derivation here: a
rebuild is replaced by a stand-in builder that records that it ran). The end-to-end case, a
planted edit of a derivation source making ``make check-derived`` fail, is in
``tests/test_determinism.py`` (it shares that test's one extra derivation).
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest

from derivation import cache
from tests.conftest import ROOT


@pytest.fixture
def planted(tmp_path, monkeypatch, derived_entry):
    """A cache root in tmp_path holding a copy of the session's entry under the current key, and a
    stand-in builder: ``builds`` counts the rebuilds."""
    root = tmp_path / "cache"
    root.mkdir()
    monkeypatch.setenv(cache.ENV, str(root))
    shutil.copytree(derived_entry.path, root / derived_entry.key)
    builds = []

    def stand_in(root_, k, quiet):
        builds.append(k)
        tmp = root_ / f".build-{len(builds)}"
        shutil.copytree(derived_entry.path, tmp)
        return tmp

    monkeypatch.setattr(cache, "_build", stand_in)
    return root / derived_entry.key, builds


def test_a_whole_entry_is_used_without_deriving(planted):
    path, builds = planted
    e = cache.entry(quiet=True)
    assert e.path == path and builds == []
    assert (e.generated / "__init__.py").is_file()
    assert set(e.specs()) and e.records()


def _truncate(path):
    f = path / "generated" / "interconnected__linear__rigid.py"
    f.write_bytes(f.read_bytes()[:100])


def _edit(path):
    f = path / "generated" / "interconnected__linear__rigid.py"
    f.write_text(f.read_text().replace("ca.cos", "ca.sin", 1))


def _edit_pickle(path):
    f = path / "specs.pickle"
    data = bytearray(f.read_bytes())
    data[len(data) // 2] ^= 0xFF
    f.write_bytes(bytes(data))


def _foreign(path):  # an entry of another key copied in under this one's name
    m = json.loads((path / cache.MANIFEST).read_text())
    m["key"] = "0" * 64
    (path / cache.MANIFEST).write_text(json.dumps(m))


def _no_manifest(path):
    (path / cache.MANIFEST).unlink()


def _bad_manifest(path):
    (path / cache.MANIFEST).write_text('{"key": ')


def _stray_file(path):
    (path / "generated" / "stray.py").write_text("x = 1\n")


def _missing_file(path):
    (path / "records.pickle").unlink()


@pytest.mark.parametrize(
    ("damage", "why"),
    [
        (_truncate, "does not match its digest"),
        (_edit, "does not match its digest"),
        (_edit_pickle, "does not match its digest"),
        (_foreign, "another key"),
        (_no_manifest, "no readable manifest"),
        (_bad_manifest, "no readable manifest"),
        (_stray_file, "not the ones the manifest lists"),
        (_missing_file, "not the ones the manifest lists"),
    ],
    ids=lambda v: getattr(v, "__name__", "")[:30],
)
def test_a_damaged_entry_is_rebuilt_never_used(planted, damage, why, capsys):
    path, builds = planted
    damage(path)
    assert why in cache.validate(path, path.name)
    e = cache.entry()
    assert builds == [path.name], "the damaged entry was used"
    assert cache.validate(e.path, e.key) is None
    assert "rebuilding" in capsys.readouterr().err


def test_the_key_follows_sources_pins_and_interpreter(monkeypatch, tmp_path):
    base = cache.key()
    assert cache.key() == base  # no timestamps, nothing random
    real = cache.metadata.version
    monkeypatch.setattr(
        cache.metadata, "version", lambda pkg: "0.0" if pkg == "sympy" else real(pkg)
    )
    assert cache.key() != base, "another sympy must make another key"
    monkeypatch.setattr(cache.metadata, "version", real)
    monkeypatch.setattr(cache.platform, "python_version", lambda: "3.0.0")
    assert cache.key() != base, "another Python must make another key"
    monkeypatch.undo()
    sources = tmp_path / "derivation"
    shutil.copytree(cache.SOURCES, sources, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(cache, "SOURCES", sources)
    assert cache.key() == base
    f = sources / "layouts.py"
    f.write_text(f.read_text() + "\n# a comment is a change\n")
    assert cache.key() != base, "an edited source must make another key"
    f.unlink()
    assert cache.key() != base, "a removed source must make another key"


def test_cache_root_is_outside_the_checkout_and_overridable(monkeypatch, tmp_path):
    monkeypatch.delenv(cache.ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache.cache_root() == tmp_path / "xdg" / "icsus" / "derive"
    monkeypatch.setenv(cache.ENV, str(tmp_path / "mine"))
    assert cache.cache_root() == tmp_path / "mine"
    assert not cache.cache_root().is_relative_to(ROOT)


def test_derive_into_copies_the_entry_and_writes_only_what_differs(planted, tmp_path):
    path, builds = planted
    out = tmp_path / "out"
    cache.derive_into(out, quiet=True)
    names = sorted(p.name for p in (path / "generated").iterdir())
    assert sorted(p.name for p in out.iterdir()) == names
    keep = out / names[0]
    stamp = keep.stat().st_mtime_ns
    other = out / names[1]
    other.write_text("edited\n")
    cache.derive_into(out, quiet=True)
    assert keep.stat().st_mtime_ns == stamp  # unchanged files are not rewritten
    assert other.read_bytes() == (path / "generated" / names[1]).read_bytes()
    assert builds == []


def test_parallel_readers_see_one_build(tmp_path):
    """Two processes asking for a missing entry at once: one derives (a stand-in here), the other
    waits on the lock and uses its entry; neither sees half an entry."""
    script = f"""
import sys, time, shutil
from pathlib import Path
sys.path.insert(0, {str(ROOT)!r})
from derivation import cache
def stand_in(root, k, quiet):
    tmp = root / ('.build-' + str(__import__('os').getpid()))
    (tmp / 'generated').mkdir(parents=True)
    time.sleep(1.0)
    (tmp / 'generated' / 'm.py').write_text('x = 1\\n')
    for n in ('specs.pickle', 'records.pickle'):
        (tmp / n).write_bytes(b'')
    files = {{p.relative_to(tmp).as_posix(): cache._digest(p) for p in cache._files(tmp)}}
    (tmp / cache.MANIFEST).write_text(cache.json.dumps({{'key': k, 'files': files}}))
    print('built', file=sys.stderr)
    return tmp
cache._build = stand_in
e = cache.entry(quiet=True)
print((e.generated / 'm.py').read_text().strip())
"""
    env = {"ICSUS_DERIVE_CACHE": str(tmp_path / "c"), "PATH": "/usr/bin:/bin"}
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", script], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE
        )
        for _ in range(2)
    ]
    outs = [p.communicate(timeout=120) for p in procs]
    assert all(p.returncode == 0 for p in procs), outs
    assert [o.decode().strip() for o, _ in outs] == ["x = 1", "x = 1"]
    assert sum(e.decode().count("built") for _, e in outs) == 1


def test_cli_usage_error():
    assert cache.main(["nonsense"]) == 2
