"""Sweeps on Dask: killed workers, killed drivers and Ctrl-C resume without loss or duplication, and
the dataset is bit-for-bit independent of chunk size, worker count and execution order."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("distributed")
pytest.importorskip("zarr")
S = pytest.importorskip("icsus.analysis.sweep")

import icsus  # noqa: E402
from icsus.analysis import distributed as D  # noqa: E402
from icsus.errors import ParameterError  # noqa: E402
from icsus.params import builtin, linear_idealization  # noqa: E402

# Dask clusters, subprocess drivers and a 1200-variant reference: the whole module is slow
pytestmark = pytest.mark.slow

# the linear idealization: the claims are about distributing the work (any route gives the same
# rows); on sport itself the end stops' stiff law makes the 1200 20-s variants minutes of CVODES
SPORT = linear_idealization(builtin("sport"))
MODEL = icsus.model("interconnected")
MAN = S.maneuver("traction-step", duration=20.0, n_samples=2001)
METRICS = ["peak_abs_y", "min_R1", "max_load_transfer"]
D2 = SPORT["d2"]
# k x c x d2: the second d2 breaks the pitch-free equilibrium, so half the variants are NaN
VARY = ["k=40e3:90e3:60", "c=3000:7000:10", f"d2={D2!r}:0.15:2"]
VARIES = [S.parse_vary(v) for v in VARY]
NAMES, POINTS, VALUES = S.grid(VARIES)  # 1200 variants


@pytest.fixture(scope="module")
def reference():
    """Every variant evaluated alone, in this process, without Dask."""
    defn = D.definition(MODEL, SPORT, NAMES, VALUES, MAN, METRICS, grid=POINTS)
    ref = np.vstack([D.evaluate_rows(defn, VALUES[i : i + 1]) for i in range(VALUES.shape[0])])
    return defn, ref


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        with Client(cluster) as c:
            yield c


def _as_array(ds) -> np.ndarray:
    return np.stack([ds[m].values.ravel() for m in METRICS], axis=1)


def _assert_bitwise(ds, ref: np.ndarray, store: bool = True) -> None:
    got = _as_array(ds)
    assert got.dtype == ref.dtype and got.shape == ref.shape
    # identical bits, NaN where the reference is NaN
    np.testing.assert_array_equal(got.view(np.uint64), ref.view(np.uint64))
    if store:  # a store's dataset; the netCDF written from it has the plain sweep's layout
        assert ds.attrs["chunks_committed"] == ds.attrs["chunks_total"]
    else:
        assert "chunks_total" not in ds.attrs and "completed" not in ds


def test_reference_is_a_real_sweep(reference):
    """The reference agrees with the batched evaluator and has the expected NaN half."""
    defn, ref = reference
    batched = S.evaluate(MODEL, SPORT, NAMES, VALUES, MAN, METRICS)
    np.testing.assert_allclose(ref, batched, rtol=1e-9, equal_nan=True)
    bad = VALUES[:, NAMES.index("d2")] != D2
    assert np.isnan(ref[bad]).all() and np.isfinite(ref[~bad]).all()
    assert np.ptp(ref[~bad, 0]) > 0.05 * np.abs(ref[~bad, 0]).max()  # the sweep varies


def test_uninterrupted_run_equals_reference(tmp_path, client, reference):
    _, ref = reference
    ds = D.sweep(
        MODEL, SPORT, VARIES, MAN, METRICS, store=tmp_path / "s.zarr", client=client, chunk_size=64
    )
    _assert_bitwise(ds, ref)
    assert ds[METRICS[0]].dims == tuple(NAMES)
    np.testing.assert_array_equal(ds["k"].values, POINTS[0])


def test_worker_killed_mid_sweep(tmp_path, client, reference):
    _, ref = reference
    before = set(client.run(os.getpid).values())
    killed = []

    def kill_one(done: int, total: int) -> None:
        if not killed:
            pid = sorted(before)[0]
            os.kill(pid, signal.SIGKILL)  # a worker process of this test's own cluster
            killed.append((pid, done, total))

    ds = D.sweep(
        MODEL,
        SPORT,
        VARIES,
        MAN,
        METRICS,
        store=tmp_path / "s.zarr",
        client=client,
        chunk_size=10,
        progress=kill_one,
    )
    pid, done, total = killed[0]
    assert done < total  # it was killed mid-sweep
    _assert_bitwise(ds, ref)
    client.wait_for_workers(2, timeout=60)
    assert pid not in set(client.run(os.getpid).values())  # the nanny restarted it


@pytest.mark.matrix(keep=1)
@pytest.mark.parametrize(("chunk_size", "workers"), [(7, 1), (1200, 1), (33, 2)])
def test_results_independent_of_chunk_size_and_workers(tmp_path, reference, chunk_size, workers):
    _, ref = reference
    ds = D.sweep(
        MODEL,
        SPORT,
        VARIES,
        MAN,
        METRICS,
        store=tmp_path / "s.zarr",
        n_workers=workers,
        chunk_size=chunk_size,
    )
    _assert_bitwise(ds, ref)


def test_results_independent_of_batching_and_order(reference):
    """Batched, shuffled or cut into odd chunks, each variant gives the same bits as alone."""
    defn, ref = reference
    whole = D.evaluate_rows(defn, VALUES)
    np.testing.assert_array_equal(whole.view(np.uint64), ref.view(np.uint64))
    perm = np.random.default_rng(11).permutation(VALUES.shape[0])
    shuffled = D.evaluate_rows(defn, VALUES[perm])
    np.testing.assert_array_equal(shuffled.view(np.uint64), ref[perm].view(np.uint64))
    cut = np.vstack([D.evaluate_rows(defn, VALUES[s : s + 37]) for s in range(0, len(VALUES), 37)])
    np.testing.assert_array_equal(cut.view(np.uint64), ref.view(np.uint64))


def test_common_expm_scaling_would_break_it():
    """Why batched_expm scales each matrix on its own: with one scaling for the whole stack (as it
    had), a small matrix's exponential changes in its last bits when a large one joins it."""
    rng = np.random.default_rng(5)
    small, large = rng.normal(size=(1, 6, 6)) * 0.3, rng.normal(size=(1, 6, 6)) * 40.0
    alone = S.batched_expm(small)[0]
    together = S.batched_expm(np.concatenate([small, large]))[0]
    np.testing.assert_array_equal(alone, together)
    norm = np.abs(np.concatenate([small, large])).sum(axis=1).max()
    s = int(np.ceil(np.log2(norm / 0.5)))  # the old common scaling
    E = np.eye(6) + 0.0
    term, X = np.eye(6), small[0] / 2.0**s
    for j in range(1, 19):
        term = term @ X / j
        E = E + term
    for _ in range(s):
        E = E @ E
    np.testing.assert_allclose(E, alone, rtol=1e-12)
    assert not np.array_equal(E, alone)


def _params_file(folder: Path) -> Path:
    """SPORT as a parameter file for the CLI driver: its given values, to the last bit."""
    path = folder / "sport_linear.toml"
    given = [n for n in SPORT if not SPORT.sources[n].startswith("default:")]
    path.write_text("".join(f"{n} = {SPORT[n]!r}\n" for n in given))
    return path


def _cli_args(store: Path, out: Path, chunk: int) -> list[str]:
    args = [sys.executable, "-m", "icsus", "sweep", "--model", "interconnected"]
    args += ["--params", str(_params_file(store.parent))]  # the reference's set, not sport
    args += ["--maneuver", "traction-step", "--duration", "20", "--samples", "2001"]
    for v in VARY:
        args += ["--vary", v]
    for m in METRICS:
        args += ["--metric", m]
    # not --quiet: the driver's "sweep: N/M chunks committed" lines are the signal to interrupt on
    return args + [
        "--store", str(store), "--out", str(out), "--chunk-size", str(chunk), "--workers", "1",
    ]  # fmt: skip


#: Chunks the driver must report committed before it is interrupted.
COMMITTED_BEFORE_INTERRUPT = 3


def _start_and_interrupt(args: list[str], sig: int) -> tuple[subprocess.Popen, str]:
    """Start the sweep CLI in its own session; send ``sig`` once it reports chunks committed.

    The signal goes when the driver itself has printed that :data:`COMMITTED_BEFORE_INTERRUPT`
    chunks are committed (it prints after writing each chunk's marker), not after a sleep or a
    read of a store that is being written: however loaded the machine, the driver is then past
    its start-up and has whole chunks in the store. Returns the process and all it wrote to stderr.
    """
    # A shell starts background jobs with SIGINT ignored, the ignoring is inherited through exec,
    # and a Python started with SIGINT ignored never raises KeyboardInterrupt: the sweep would
    # then run to the end (exit 0). Start it with SIGINT handled, as from a terminal.
    old = signal.getsignal(signal.SIGINT)
    if old is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)  # reset to SIG_DFL by exec
    try:
        proc = subprocess.Popen(
            args,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            start_new_session=True,
            env=dict(os.environ, PYTHONHASHSEED="0"),
        )
    finally:
        signal.signal(signal.SIGINT, old)
    err = bytearray()
    reported = threading.Event()
    mark = re.compile(rb"sweep: (\d+)/\d+ chunks committed")

    def read() -> None:  # the progress line ends in \r, not \n: read what arrives
        while chunk := os.read(proc.stderr.fileno(), 4096):
            err.extend(chunk)
            if any(int(n) >= COMMITTED_BEFORE_INTERRUPT for n in mark.findall(err)):
                reported.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        deadline = time.monotonic() + 600
        while not reported.wait(timeout=1.0):
            if proc.poll() is not None or time.monotonic() > deadline:
                break
        if proc.poll() is not None:
            pytest.fail(f"the sweep ended before it was interrupted: {err.decode()}")
        if not reported.is_set():
            pytest.fail("the sweep reported no committed chunks within 600 s")
        os.kill(proc.pid, sig)
        proc.wait(timeout=300)
    finally:
        # the driver's own session: its cluster's worker processes, if any outlived it
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
        reader.join(timeout=60)
        proc.stderr.close()
    return proc, err.decode(errors="replace")


def test_driver_killed_then_resumed(tmp_path, reference, client):
    _, ref = reference
    store, out = tmp_path / "s.zarr", tmp_path / "s.nc"
    args = _cli_args(store, out, chunk=10)
    proc, _ = _start_and_interrupt(args, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL
    committed, total = D.store_progress(store)
    assert COMMITTED_BEFORE_INTERRUPT <= committed < total and not out.exists()
    seen = []
    ds = D.sweep(
        MODEL,
        SPORT,
        VARIES,
        MAN,
        METRICS,
        store=store,
        client=client,
        progress=lambda d, t: seen.append(d),
    )
    assert seen[0] == committed + 1 and seen[-1] == total  # finished chunks not computed again
    assert len(seen) == total - committed
    _assert_bitwise(ds, ref)


def test_ctrl_c_then_resumed_by_the_same_command(tmp_path, reference):
    xr = pytest.importorskip("xarray")
    _, ref = reference
    store, out = tmp_path / "s.zarr", tmp_path / "s.nc"
    args = _cli_args(store, out, chunk=10)
    proc, err = _start_and_interrupt(args, signal.SIGINT)
    assert proc.returncode == 130, err
    assert "run the same command again to resume" in err and "Traceback" not in err
    *progress, last = err.strip().split("\n")  # the \r-updated progress line, then the message
    assert "interrupted" in last and all(  # no Dask log lines or worker tracebacks between
        p.startswith("sweep:") for line in progress for p in line.strip("\r").split("\r")
    ), err
    committed, total = D.store_progress(store)
    assert COMMITTED_BEFORE_INTERRUPT <= committed < total
    res = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    with xr.open_dataset(out) as ds:
        _assert_bitwise(ds.load(), ref, store=False)
    assert D.store_progress(store) == (total, total)


def test_store_of_another_sweep_is_refused(tmp_path, reference, client):
    store = tmp_path / "s.zarr"
    small = [S.parse_vary("k=40e3:90e3:3")]
    D.sweep(MODEL, SPORT, small, MAN, METRICS, store=store, client=client, chunk_size=2)
    other = [S.parse_vary("k=40e3:90e3:4")]
    with pytest.raises(ParameterError, match=r"holds a different sweep \(differs in: .*grid"):
        D.sweep(MODEL, SPORT, other, MAN, METRICS, store=store, client=client)
    with pytest.raises(ParameterError, match=r"differs in: base"):
        D.sweep(MODEL, SPORT.with_values(m=230.0), small, MAN, METRICS, store=store, client=client)
    with pytest.raises(ParameterError, match="written with --chunk-size 2"):
        D.sweep(MODEL, SPORT, small, MAN, METRICS, store=store, client=client, chunk_size=3)
    (tmp_path / "plain").mkdir()
    (tmp_path / "plain" / "notes.txt").write_text("mine")
    with pytest.raises(ParameterError, match="not an icsus sweep store"):
        D.sweep(MODEL, SPORT, small, MAN, METRICS, store=tmp_path / "plain", client=client)
    assert (tmp_path / "plain" / "notes.txt").read_text() == "mine"


def test_worker_with_another_model_build_refuses(reference):
    defn, _ = reference
    other = D.SweepDefinition(defn, model_fingerprint="0" * 64)
    with pytest.raises(icsus.GeneratedCodeError, match="fingerprint mismatch") as err:
        D.evaluate_rows(other, VALUES[:1])
    assert "\n" not in str(err.value)


def test_definition_digest_ignores_chunking_but_not_values():
    sport = builtin("sport")  # the built-in set as the CLI gives it (a digest, nothing evaluated)
    a = D.definition(MODEL, sport, NAMES, VALUES, MAN, METRICS)
    b = D.definition(MODEL, dict(sport), list(NAMES), VALUES.copy(), MAN, list(METRICS))
    assert a.digest == b.digest
    v = VALUES.copy()
    v[5, 0] = np.nextafter(v[5, 0], np.inf)  # one ulp
    assert D.definition(MODEL, sport, NAMES, v, MAN, METRICS).digest != a.digest


def test_cli_scheduler_without_store_is_one_line(tmp_path):
    res = subprocess.run(
        [
            sys.executable, "-m", "icsus", "sweep", "--model", "interconnected",
            "--maneuver", "traction-step", "--vary", "k=40e3:90e3:3", "--metric", "peak_abs_y",
            "--out", str(tmp_path / "x.nc"), "--scheduler", "tcp://127.0.0.1:1",
        ],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert res.returncode == 2 and res.stderr.count("\n") == 1, res.stderr
    assert "--scheduler needs --store" in res.stderr


def test_unreachable_scheduler_is_named(tmp_path):
    with pytest.raises(
        ParameterError, match=r"cannot connect to the Dask scheduler at 'tcp://127.0.0.1:9'"
    ):
        D.sweep(
            MODEL,
            SPORT,
            [S.parse_vary("k=40e3:90e3:3")],
            MAN,
            METRICS,
            store=tmp_path / "s.zarr",
            scheduler="tcp://127.0.0.1:9",
            connect_timeout=2.0,
        )
