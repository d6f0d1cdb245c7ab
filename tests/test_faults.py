"""Faults from outside: a full disk under the netCDF writer, a damaged or unwritable cache of
compiled libraries, Ctrl-C at any moment. Each gives exit 0 with correct output, or one stderr
line with exit 2 (130 for Ctrl-C), and leaves nothing good replaced."""

from __future__ import annotations

import contextlib
import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from icsus.cli import main

SWEEP = ["sweep", "--model", "conventional", "--maneuver", "braking", "--duration", "0.5"]
SWEEP += ["--samples", "51", "--metric", "min_R1", "--quiet"]


def _one_line(err: str, *words: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


@contextlib.contextmanager
def _tiny_tmpfs(tmp_path: Path, size: str = "64k", fill: int = 60 * 1024):
    """A real, nearly full file system, when this process may mount one (else skip)."""
    mnt = tmp_path / "tiny"
    mnt.mkdir()
    res = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(mnt)],
        capture_output=True,
        text=True,
    )
    if res.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({res.stderr.strip() or 'not permitted'})")
    try:
        (mnt / "filler").write_bytes(b"\0" * fill)
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)


def _icsus(*args: str, cwd: Path, env: dict | None = None, timeout: float = 300):
    return subprocess.run(
        [sys.executable, "-m", "icsus", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
        env=dict(os.environ, PYTHONHASHSEED="0", **(env or {})),
    )


# --------------------------------------------------------------------------- full disk


def test_sweep_out_on_a_full_disk_is_one_line_not_a_segfault(tmp_path):
    """Before: the right one-line error, then SIGSEGV (exit 139) as HDF5 retried the failed
    flush of the file it could not close, from h5py's __dealloc__ and at interpreter exit."""
    with _tiny_tmpfs(tmp_path) as mnt:
        res = _icsus(*SWEEP, "--vary", "k1=1e5:2e5:400", "--out", str(mnt / "s.nc"), cwd=tmp_path)
        assert res.returncode == 2, (res.returncode, res.stderr[-2000:])
        _one_line(res.stderr, "--out", "no space left")
        assert sorted(p.name for p in mnt.iterdir()) == ["filler"]


def test_netcdf_is_never_written_by_hdf5_onto_the_destination(tmp_path, monkeypatch):
    """The cause, in process: the file is an in-memory image written by Python, so a full disk
    is an OSError of a plain write (HDF5 never holds a file it cannot flush)."""
    import xarray as xr

    from icsus import io as IO
    from icsus.sweep import save_dataset

    paths = []
    real = xr.Dataset.to_netcdf

    def spy(self, path=None, *a, **k):
        paths.append(path)
        return real(self, path, *a, **k)

    monkeypatch.setattr(xr.Dataset, "to_netcdf", spy)
    good = tmp_path / "s.nc"
    ds = xr.Dataset({"a": ("x", [1.0, 2.0])})
    save_dataset(ds, good)
    assert paths == [None] and xr.open_dataset(good)["a"].values.tolist() == [1.0, 2.0]
    before = good.read_bytes()

    def no_space(fd, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(IO.os, "write", no_space, raising=False)
    monkeypatch.setattr("builtins.open", _open_raising_on_write(open))
    with pytest.raises(OSError):
        save_dataset(ds.assign(a=ds.a * 2), good)
    assert good.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.nc"]


def _open_raising_on_write(real_open):
    def fake(file, mode="r", *a, **k):
        fh = real_open(file, mode, *a, **k)
        if "w" in mode or "x" in mode:

            class Full:
                def __enter__(self):
                    return self

                def __exit__(self, *exc):
                    fh.close()

                def write(self, data):
                    raise OSError(errno.ENOSPC, "No space left on device")

                def __getattr__(self, name):
                    return getattr(fh, name)

            return Full()
        return fh

    return fake
