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
    from icsus.analysis.sweep import save_dataset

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


# --------------------------------------------------------------------------- compiled cache

needs_cc = pytest.mark.skipif(
    __import__("icsus.engine.compiled", fromlist=["compiler"]).compiler() is None,
    reason="no C compiler",
)


def _functions(k: float = 2.0):
    import casadi as ca

    x = ca.SX.sym("x")
    return [ca.Function("twice", [x], [k * x])]


@pytest.fixture
def cache(tmp_path, monkeypatch):
    from icsus.engine import compiled as C

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(C, "_FALLBACK", {})
    return tmp_path / "cache" / "icsus" / "compiled"


def _evaluates(lib_fn, k: float = 2.0) -> None:
    assert float(lib_fn(3.0)) == pytest.approx(3.0 * k)


@needs_cc
@pytest.mark.parametrize("damage", ["corrupt", "truncated", "foreign", "empty", "no-record"])
def test_a_damaged_cached_library_is_rebuilt_never_loaded(cache, damage):
    from icsus.engine import compiled as C

    lib = C.cached_library(_functions(), "key")
    record = json.loads(Path(f"{lib}.sha256").read_text())
    assert record["name"] == lib.name and len(record["sha256"]) == 64
    good = lib.read_bytes()
    lib.unlink()  # damage a new file: a loaded library must not be written into
    lib.write_bytes(good)
    if damage == "corrupt":
        lib.write_bytes(good[:200] + b"\xff" * 64 + good[264:])
    elif damage == "truncated":
        lib.write_bytes(good[: len(good) // 3])
    elif damage == "empty":
        lib.write_bytes(b"")
    elif damage == "no-record":
        Path(f"{lib}.sha256").unlink()
    else:  # a valid library of other functions under this name
        other = C.cached_library(_functions(5.0), "other")
        lib.write_bytes(other.read_bytes())
    assert not C._verified(lib)
    again = C.cached_library(_functions(), "key")
    assert again == lib and C._verified(lib)
    _evaluates(C.load_library(_functions(), "key", "twice"))


@needs_cc
@pytest.mark.parametrize("kind", ["file", "fifo", "dangling-link", "file-parent"])
def test_an_unusable_cache_falls_back_with_one_warning(cache, capsys, kind):
    from icsus.engine import compiled as C

    cache.parent.mkdir(parents=True)
    if kind == "file":
        cache.write_text("not a folder")
    elif kind == "fifo":
        os.mkfifo(cache)
    elif kind == "dangling-link":
        cache.symlink_to(cache.parent / "nowhere" / "x")
        (cache.parent / "nowhere").write_text("a file, so the link cannot be followed")
    else:
        os.rmdir(cache.parent)
        cache.parent.write_text("the cache's parent is a file")
    before = os.lstat(cache if kind != "file-parent" else cache.parent)
    _evaluates(C.load_library(_functions(), "key", "twice"))
    _evaluates(C.load_library(_functions(3.0), "key3", "twice"), 3.0)  # warned once only
    err = capsys.readouterr().err
    _one_line(err, "warning", str(cache), "temporary folder")
    after = os.lstat(cache if kind != "file-parent" else cache.parent)
    assert (after.st_mode, after.st_ino) == (before.st_mode, before.st_ino)  # left alone


@needs_cc
def test_a_read_only_cache_falls_back(cache, capsys, tmp_path):
    from icsus.engine import compiled as C

    cache.mkdir(parents=True)
    res = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(cache)],
        capture_output=True,
        text=True,
    )
    if res.returncode != 0:
        pytest.skip("cannot mount a read-only tmpfs here")
    try:
        _evaluates(C.load_library(_functions(), "key", "twice"))
        _one_line(capsys.readouterr().err, "warning", "Read-only file system")
    finally:
        subprocess.run(["umount", "-l", str(cache)], check=False)


@needs_cc
def test_exact_sweep_with_a_corrupt_cache_rebuilds_and_agrees(tmp_path, capsys, monkeypatch):
    """Through the CLI: a corrupted library in the cache once broke every later exact sweep
    with a CasADi traceback; now it is rebuilt and the results equal the clean run's."""
    import xarray as xr

    from icsus.engine import compiled as C
    from icsus.engine import compiled_sweep as CS

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(CS, "_LOADED", {})
    args = [*SWEEP[:2], "conventional", "--kinematics", "exact", *SWEEP[3:]]
    # street: no end stops, so one library (the schedule's) serves every variant; on sport's
    # kinked stops the variants need the halved schedules too, four builds of seconds each
    args += ["--params", "street", "--vary", "k1=1e5:2e5:3", "--method", "compiled"]
    assert main([*args, "--out", str(tmp_path / "a.nc")]) == 0
    libs = sorted((tmp_path / "cache" / "icsus" / "compiled").glob("*.so"))
    assert libs
    for lib in libs:  # a new file (this process still maps the old one: never write into it)
        lib.unlink()
        lib.write_bytes(b"\x7fELF garbage")
    CS._LOADED.clear()
    assert main([*args, "--out", str(tmp_path / "b.nc")]) == 0, capsys.readouterr().err
    assert capsys.readouterr().err == ""
    assert all(C._verified(lib) for lib in libs)
    a, b = (xr.open_dataset(tmp_path / n)["min_R1"].values for n in ("a.nc", "b.nc"))
    assert a.tobytes() == b.tobytes()


# --------------------------------------------------------------------------- Ctrl-C


def _interrupt_after(args, *, wait_for: bytes | None = None, delay: float = 0.0, group=False):
    """Run icsus, press Ctrl-C (after ``delay`` s or once stderr shows ``wait_for``)."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "icsus", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,  # its own process group, as a terminal's foreground job
        env=dict(os.environ, PYTHONHASHSEED="0"),
    )
    seen = b""
    if wait_for is not None:
        deadline = time.monotonic() + 240
        while wait_for not in seen and time.monotonic() < deadline:
            chunk = os.read(proc.stderr.fileno(), 256)
            if not chunk:
                break
            seen += chunk
    time.sleep(delay)
    if group:
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal does: the workers get it too
    else:
        proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=240)
    return proc.returncode, (seen + err).decode(errors="replace")


@pytest.mark.slow
@pytest.mark.xfail(
    strict=False,
    reason="known race: a Ctrl-C at the moment main's policy hands back to Python's handler "
    "prints the one line and then exits by SIGINT (-2), not 130; seen once at 0.8 s on a quiet "
    "machine",
)
@pytest.mark.parametrize("delay", [0.3, 0.8, 2.0])
def test_ctrl_c_during_start_up_is_one_line(delay):
    """While numpy, CasADi and the models import (it was a 63-line traceback)."""
    code, err = _interrupt_after(["verify", "--quiet"], delay=delay)
    if code == 0:
        pytest.skip("the command finished before the signal")
    assert code == 130, err
    assert err == "icsus: interrupted\n", err


@pytest.mark.slow
def test_ctrl_c_during_ride_time_is_an_interruption_not_a_failure():
    """CasADi reported the interrupted integration as a failure (exit 1, two lines)."""
    args = ["ride", "--model", "hybrid", "--method", "time", "--seeds", "6", "--duration", "300"]
    code, err = _interrupt_after(args, delay=9.0)
    assert code == 130, err
    assert err == "icsus: interrupted\n", err


@pytest.mark.slow
def test_ctrl_c_of_a_dask_sweep_is_one_line_and_resumes(tmp_path):
    """A real Ctrl-C reaches the workers too: they printed 62 lines of tracebacks."""
    pytest.importorskip("distributed")
    store = tmp_path / "d.zarr"
    args = ["sweep", "--model", "conventional", "--maneuver", "braking", "--duration", "5"]
    args += ["--vary", "k1=1e5:2e5:40", "--metric", "min_R1", "--store", str(store)]
    args += ["--chunk-size", "2", "--workers", "2", "--method", "integrate"]
    args += ["--out", str(tmp_path / "d.nc")]
    code, err = _interrupt_after(args, wait_for=b"chunks committed", group=True)
    assert code == 130, err
    lines = [ln for ln in err.replace("\r", "\n").splitlines() if ln.strip()]
    assert "Traceback" not in err
    assert [ln for ln in lines if "committed" not in ln] == [
        f"icsus sweep: interrupted; finished chunks are in {store}: "
        "run the same command again to resume"
    ], err
    res = _icsus(*args, "--quiet", cwd=tmp_path)
    assert res.returncode == 0 and res.stderr == "", res.stderr


def test_interrupt_turned_into_another_error_is_still_an_interruption(capsys, monkeypatch):
    """A library that catches the KeyboardInterrupt and raises its own error (CasADi's
    "rhs failed: KeyboardInterrupt") is reported as the interruption, exit 130, one line."""
    import argparse

    import icsus.cli as cli
    from icsus.errors import SimulationError

    def swallowing(args):
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1)
        except KeyboardInterrupt:
            raise SimulationError("rhs failed: KeyboardInterrupt") from None

    orig = cli.build_parser

    def build():
        p = orig()
        sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
        sub.add_parser("swallow").set_defaults(func=swallowing)
        return p

    monkeypatch.setattr(cli, "build_parser", build)
    before = signal.getsignal(signal.SIGINT)
    assert cli.main(["swallow"]) == 130
    assert capsys.readouterr().err == "icsus: interrupted\n"
    assert signal.getsignal(signal.SIGINT) is before  # restored
