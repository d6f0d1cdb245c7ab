"""The derive cache: one derivation per change of ``derivation/``, shared by make and the tests.

``make derive``, ``make check-derived`` and the test suite all need what
:func:`derivation.generate.generate` writes (the generated tree), and the tests also need the
model specs and the verification records it computed on the way. Deriving takes seconds of
sympy; doing it once per change of the sources is enough. An entry lives OUTSIDE the checkout,
in ``$ICSUS_DERIVE_CACHE`` or else ``$XDG_CACHE_HOME/icsus/derive`` or ``~/.cache/icsus/derive``,
in a folder named by its key:

* the key is a sha256 over every file of ``derivation/`` (path and bytes), the installed
  sympy, casadi and ruff versions (they leak into the output) and the Python version, so any
  edit of a source, any other pin, any other interpreter makes a new key;
* an entry holds ``generated/`` (the tree), ``specs.pickle`` (the :class:`ModelSpec` of every
  registered model), ``records.pickle`` (the verification records) and ``MANIFEST.json``, which
  names the key and the sha256 of every other file of the entry.

An entry is used only when its manifest names the expected key and every file's digest
matches; a truncated, edited or foreign entry (another key's, copied in) is removed and rebuilt,
never used. Entries are built in a private temporary folder and renamed into place, under a
file lock per key, so parallel test workers (pytest-xdist) derive once and never see half an
entry.

This module imports no sympy: a cache hit (``make derive`` with nothing changed) costs the
hashing and a copy. ``python -m derivation.cache derive OUTDIR`` writes the tree into
``OUTDIR`` (what ``make derive`` runs); ``python -m derivation.check_derived`` compares.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import pickle
import platform
import shutil
import sys
import tempfile
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

__all__ = [
    "ENV",
    "PINNED",
    "Entry",
    "key",
    "cache_root",
    "entry",
    "validate",
    "derive_into",
    "main",
]

ENV = "ICSUS_DERIVE_CACHE"
PINNED = ("sympy", "casadi", "ruff")
SOURCES = Path(__file__).resolve().parent
MANIFEST = "MANIFEST.json"
FORMAT = 1  # bump when the layout of an entry changes


def _source_files() -> list[Path]:
    return sorted(
        p
        for p in SOURCES.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts and p.suffix not in (".pyc", ".pyo")
    )


def inputs() -> dict:
    """What the key is a digest of: the sources' digest, the pinned versions, the interpreter."""
    h = hashlib.sha256()
    for p in _source_files():
        h.update(p.relative_to(SOURCES).as_posix().encode() + b"\0")
        h.update(p.read_bytes() + b"\0")
    return {
        "format": FORMAT,
        "sources": h.hexdigest(),
        "versions": {pkg: metadata.version(pkg) for pkg in PINNED},
        "python": f"{platform.python_implementation()} {platform.python_version()}",
    }


def key() -> str:
    """The cache key of the current sources, pins and interpreter."""
    return hashlib.sha256(json.dumps(inputs(), sort_keys=True).encode()).hexdigest()


def cache_root() -> Path:
    """Where entries live (outside the checkout): ``$ICSUS_DERIVE_CACHE``, else the XDG cache."""
    if os.environ.get(ENV):
        return Path(os.environ[ENV]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base).expanduser() / "icsus" / "derive"


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.is_file() and p.name != MANIFEST)


@dataclass(frozen=True)
class Entry:
    """A validated cache entry."""

    path: Path
    key: str

    @property
    def generated(self) -> Path:
        return self.path / "generated"

    def specs(self) -> dict:
        """``(name, kinematics, wheels) -> ModelSpec`` of every registered model."""
        with open(self.path / "specs.pickle", "rb") as fh:
            return pickle.load(fh)

    def records(self) -> list:
        """The verification records of :func:`derivation.verify.verify_all`."""
        with open(self.path / "records.pickle", "rb") as fh:
            return pickle.load(fh)


def validate(path: Path, want: str) -> str | None:
    """Why the entry at ``path`` may not be used for key ``want`` (None when it may)."""
    try:
        manifest = json.loads((path / MANIFEST).read_text())
    except (OSError, ValueError) as exc:
        return f"no readable manifest ({exc.__class__.__name__})"
    if not isinstance(manifest, dict) or manifest.get("key") != want:
        return "the manifest names another key (a foreign entry)"
    listed = manifest.get("files")
    if not isinstance(listed, dict):
        return "the manifest lists no files"
    have = {p.relative_to(path).as_posix(): p for p in _files(path)}
    if set(have) != set(listed):
        return "its files are not the ones the manifest lists"
    for name, p in have.items():
        if _digest(p) != listed[name]:
            return f"{name} does not match its digest (truncated or edited)"
    for required in ("generated", "specs.pickle", "records.pickle"):
        if not (path / required).exists():
            return f"{required} is missing"
    return None


@contextlib.contextmanager
def _lock(root: Path, k: str):
    root.mkdir(parents=True, exist_ok=True)
    with open(root / f"{k}.lock", "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _build(root: Path, k: str, quiet: bool) -> Path:
    """Derive into a private folder under ``root`` and return it (not yet in place)."""
    from . import generate  # sympy and the whole derivation: only on a miss

    tmp = Path(tempfile.mkdtemp(prefix=f".build-{k[:12]}-", dir=root))
    if not quiet:
        print(f"derive cache: deriving (key {k[:12]}) into {root}", file=sys.stderr)
    result = generate.derive(tmp / "generated")
    with open(tmp / "specs.pickle", "wb") as fh:
        pickle.dump(result.specs, fh, protocol=pickle.HIGHEST_PROTOCOL)
    with open(tmp / "records.pickle", "wb") as fh:
        pickle.dump(result.records, fh, protocol=pickle.HIGHEST_PROTOCOL)
    files = {p.relative_to(tmp).as_posix(): _digest(p) for p in _files(tmp)}
    (tmp / MANIFEST).write_text(json.dumps({"key": k, "files": files}, indent=1, sort_keys=True))
    return tmp


def entry(quiet: bool = False) -> Entry:
    """The valid entry of the current key, derived (once, under a lock) when there is none."""
    k = key()
    root = cache_root()
    path = root / k
    if path.is_dir() and validate(path, k) is None:
        return Entry(path, k)
    with _lock(root, k):
        if path.exists():
            why = validate(path, k)
            if why is None:  # another process built it while we waited
                return Entry(path, k)
            if not quiet:
                print(f"derive cache: rebuilding {path.name[:12]}: {why}", file=sys.stderr)
            trash = Path(tempfile.mkdtemp(prefix=".trash-", dir=root))
            path.rename(trash / "entry")
            shutil.rmtree(trash, ignore_errors=True)
        built = _build(root, k, quiet)
        built.rename(path)  # atomic: readers see no entry or a whole one
    return Entry(path, k)


def derive_into(outdir: Path, quiet: bool = False) -> list[Path]:
    """Write the derived tree into ``outdir`` (only the files whose bytes differ)."""
    src = entry(quiet).generated
    outdir.mkdir(parents=True, exist_ok=True)
    written = []
    for p in sorted(src.iterdir()):
        target = outdir / p.name
        data = p.read_bytes()
        if not target.is_file() or target.read_bytes() != data:
            target.write_bytes(data)
        written.append(target)
    return written


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] not in ("derive", "where") or len(argv) > 2:
        print("usage: python -m derivation.cache derive [OUTDIR] | where", file=sys.stderr)
        return 2
    if argv[0] == "where":
        print(cache_root() / key())
        return 0
    outdir = Path(argv[1]) if len(argv) > 1 else Path("generated")
    files = derive_into(outdir)
    print(f"wrote {len(files)} files to {outdir}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
