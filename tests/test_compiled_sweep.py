"""The compiled batched route of exact-kinematics sweeps: accuracy, error control, cache, fallback,
and results independent of how the variants are chunked (in process and on Dask)."""

from __future__ import annotations

import numpy as np
import pytest

import icsus
from icsus.analysis import sweep as SW
from icsus.engine import compiled_sweep as CS
from icsus.engine.compiled import cache_dir, compiler
from icsus.params import linear_idealization

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler (cc or $CC)")

PS = icsus.builtin("sport")
#: The cache and chunking tests' set: without end stops and asymmetric dampers one library (the
#: schedule's) serves every variant; on sport's kinks the halved schedules are built too
SMOOTH = linear_idealization(PS)
MODEL = icsus.model("hybrid", kinematics="exact")
MAN = SW.maneuver("traction-step", duration=5.0, n_samples=501)
METRICS = ["peak_abs_theta", "min_R1", "final_y"]
NAMES = ["k1", "c2"]
TOL = 1e-8


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    """One cache folder for the whole module (the library is built once), never the user's."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path_factory.getbasetemp() / "xdg"))


def _values(n: int, seed: int = 15) -> np.ndarray:
    base = np.array([PS[n] for n in NAMES])
    return base * np.random.default_rng(seed).uniform(0.8, 1.2, (n, len(NAMES)))


def _eval(vals, params=PS, **kw):
    kw.setdefault("tol", TOL)
    return SW.evaluate(MODEL, params, NAMES, vals, MAN, METRICS, **kw)


def test_compiled_route_matches_cvodes_reference():
    vals = _values(6)
    ref = _eval(vals, method="integrate", tol=1e-12)
    got = _eval(vals, method="compiled")
    assert np.isfinite(got).all()
    np.testing.assert_allclose(got, ref, rtol=1e-6)
    # the default route of a non-affine model is the compiled one
    np.testing.assert_array_equal(_eval(vals), got)
    assert any(p.suffix == ".so" for p in cache_dir().iterdir())


def test_results_are_bitwise_independent_of_chunking_and_order():
    vals = _values(11)
    whole = _eval(vals, method="compiled", chunk=11)
    for chunk in (1, 4):
        np.testing.assert_array_equal(_eval(vals, method="compiled", chunk=chunk), whole)
    rev = _eval(vals[::-1], method="compiled", chunk=3)
    np.testing.assert_array_equal(rev[::-1], whole)


@pytest.mark.slow
def test_variant_beyond_the_schedule_goes_to_cvodes():
    """Plant a variant a thousand times stiffer than the base set the schedule was chosen on: its error
    estimate exceeds the tolerance even with the steps halved three times, it is not accepted,
    and CVODES computes it instead."""
    vals = np.array([[PS["k1"], PS["c2"]], [1000 * PS["k1"], PS["c2"]]])
    p0, a0 = (np.array(v) for v in SW.split_values(MODEL, MAN, PS))
    P = np.repeat(p0[:, None], 2, axis=1)
    P[MODEL.parameter_names.index("k1")] = vals[:, 0]
    X0 = np.zeros((MODEL.nx, 2))
    _, ok = CS.batch_signals(
        MODEL, MAN, METRICS, P, np.repeat(a0[:, None], 2, 1), X0, tol=TOL, p_base=p0, a_base=a0
    )
    assert ok.tolist() == [True, False]
    got, cvodes = _eval(vals, method="compiled"), _eval(vals, method="integrate")
    np.testing.assert_array_equal(got[1], cvodes[1])  # the CVODES route's own bits
    assert not np.array_equal(got[0], cvodes[0])  # while the accepted one is compiled


def test_a_schedule_the_base_cannot_meet_sends_every_variant_to_cvodes():
    """At 1e-10 the base set's own braking misses the tolerance in 64 substeps (a stop engaging):
    the compiled route runs nothing and its results are CVODES's bits; at 1e-8 it runs."""
    model = icsus.model("hybrid")
    man = SW.maneuver("braking", duration=2.0, n_samples=201)
    p0, a0 = (np.array(v) for v in SW.split_values(model, man, PS))
    assert not CS._design(model, man, p0, a0, 1e-10)[1]
    assert CS._design(model, man, p0, a0, 1e-8)[1]
    vals = np.array([[PS["H"], PS["k1"]], [0.9 * PS["H"], 1.1 * PS["k1"]]])
    S, ok = CS.batch_signals(model, man, METRICS, p0[:, None].repeat(2, 1), a0[:, None].repeat(2, 1),
                             np.zeros((model.nx, 2)), tol=1e-10, p_base=p0, a_base=a0)  # fmt: skip
    assert not ok.any() and np.isnan(S).all()
    kw = dict(method="compiled", tol=1e-10)
    got = SW.evaluate(model, PS, ["H", "k1"], vals, man, METRICS, **kw)
    kw["method"] = "integrate"
    np.testing.assert_array_equal(
        got, SW.evaluate(model, PS, ["H", "k1"], vals, man, METRICS, **kw)
    )


def test_parameters_held_at_0_or_1_are_compiled_in_with_the_same_bits(monkeypatch):
    """The elements the linear idealization leaves out (end stops at 0, unit blow-off ratios)
    are constants in the library: a third fewer operations and the bits of the general library.
    Planted: folding a parameter the variants vary (at its base value) changes the results."""
    real = CS.folded
    p0, _ = (np.array(v) for v in SW.split_values(MODEL, MAN, SMOOTH))
    fold = CS.folded(p0[:, None], p0)
    folded_names = {MODEL.parameter_names[i] for i, _ in fold}
    assert {"kbump1", "ktop2", "prog", "blowoff1"} <= folded_names
    assert not folded_names & {"k1", "c2", "m", "H"}
    P = p0[:, None].repeat(2, 1)
    P[MODEL.parameter_names.index("kbump1"), 1] = 5e4  # one variant has a stop: not folded
    assert "kbump1" not in {MODEL.parameter_names[i] for i, _ in CS.folded(P, p0)}
    iu = (MODEL.input_names.index(MAN.inputs[0]),)
    assert CS._step(MODEL, iu, fold).n_instructions() < 0.7 * CS._step(MODEL, iu).n_instructions()
    vals = _values(3)
    got = _eval(vals, SMOOTH, method="compiled")
    monkeypatch.setattr(CS, "folded", lambda P, pb: ())
    np.testing.assert_array_equal(_eval(vals, SMOOTH, method="compiled"), got)
    ic2 = MODEL.parameter_names.index("c2")
    monkeypatch.setattr(CS, "folded", lambda P, pb: ((ic2, float(pb[ic2])),))
    assert not np.array_equal(_eval(vals, SMOOTH, method="compiled"), got)
    monkeypatch.setattr(CS, "folded", real)  # (undo would also drop the module's cache folder)
    # a varied parameter at its base 0 in every row of one chunk: that chunk's library folds it,
    # the other's does not, and the results are the bits of the whole batch
    assert SMOOTH["prog"] == 0.0
    grid = np.array([[0.0, PS["k1"]], [0.0, 1.1 * PS["k1"]], [2.0, PS["k1"]], [4.0, PS["k1"]]])
    kw = dict(method="compiled", tol=TOL)
    whole = SW.evaluate(MODEL, SMOOTH, ["prog", "k1"], grid, MAN, METRICS, chunk=4, **kw)
    parts = SW.evaluate(MODEL, SMOOTH, ["prog", "k1"], grid, MAN, METRICS, chunk=2, **kw)
    np.testing.assert_array_equal(parts, whole)
    assert not np.array_equal(whole[2], whole[0])  # the progressive rate acts


@pytest.mark.slow
def test_library_is_keyed_by_the_generated_model(monkeypatch, tmp_path):
    """The build is reproducible (a fresh cache gets the same file, byte for byte), and a
    changed generated model (another fingerprint) builds and loads another library."""
    vals = _values(2)
    _eval(vals, SMOOTH, method="compiled")
    before = set(cache_dir().iterdir())
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(CS, "_LOADED", {})
    _eval(vals, SMOOTH, method="compiled")
    fresh = {p.name: p.read_bytes() for p in cache_dir().iterdir()}
    assert fresh and all(
        any(p.name == name and p.read_bytes() == data for p in before)
        for name, data in fresh.items()
    )
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path.parent / "xdg"))
    assert set(cache_dir().iterdir()) == before
    monkeypatch.setattr(CS, "model_fingerprint", lambda m: "0" * 64)
    monkeypatch.setattr(CS, "_LOADED", {})
    _eval(vals, SMOOTH, method="compiled")
    new = set(cache_dir().iterdir()) - before  # libraries, each with its SHA-256 record
    suffixes = sorted(p.suffix for p in new)
    assert suffixes.count(".so") >= 1 and suffixes.count(".so") == suffixes.count(".sha256")
    assert suffixes == sorted([".so", ".sha256"] * suffixes.count(".so"))


def test_missing_compiler_falls_back_with_one_warning_line(monkeypatch, capsys):
    vals = _values(3)
    monkeypatch.setenv("CC", "no-such-compiler-xyz")
    monkeypatch.setattr(CS, "_WARNED", [])
    got = _eval(vals, method="compiled")
    _eval(vals, method="compiled")
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no C compiler" in err
    np.testing.assert_array_equal(got, _eval(vals, method="integrate"))


def test_broken_compiler_is_a_one_line_computation_failure(monkeypatch):
    from icsus.engine.compiled import CompileError

    monkeypatch.setenv("CC", "cc -include nonexistent_header_xyz.h")
    monkeypatch.setattr(CS, "_LOADED", {})
    monkeypatch.setattr(CS, "model_fingerprint", lambda m: "1" * 64)
    with pytest.raises(CompileError, match="nonexistent_header_xyz.h") as exc:
        _eval(_values(2), method="compiled")
    assert "\n" not in str(exc.value)


@pytest.mark.slow
def test_dask_chunks_use_the_compiled_route_bitwise(tmp_path):
    pytest.importorskip("distributed")
    pytest.importorskip("zarr")
    from icsus.analysis import distributed as D

    varies = [
        SW.parse_vary(f"k1={0.8 * PS['k1']!r}:{1.2 * PS['k1']!r}:4"),
        SW.parse_vary("c2=4000:6000:3"),
    ]
    names, _, values = SW.grid(varies)
    compiled = SW.evaluate(MODEL, SMOOTH, names, values, MAN, METRICS, method="compiled")
    cvodes = SW.evaluate(MODEL, SMOOTH, names, values, MAN, METRICS, method="integrate")
    assert not np.array_equal(compiled, cvodes)  # the two routes are told apart by their bits
    for chunk in (5, 12):
        ds = D.sweep(MODEL, SMOOTH, varies, MAN, METRICS, store=tmp_path / f"s{chunk}.zarr",
                     n_workers=1, chunk_size=chunk)  # fmt: skip
        got = np.stack([ds[m].values.ravel() for m in METRICS], axis=1)
        np.testing.assert_array_equal(got.view(np.uint64), compiled.view(np.uint64))


def _dask_varies():
    return [
        SW.parse_vary(f"k1={0.8 * PS['k1']!r}:{1.2 * PS['k1']!r}:4"),
        SW.parse_vary("c2=4000:6000:3"),
    ]


@pytest.mark.slow
def test_resume_without_a_compiler_refuses_instead_of_mixing_routes(tmp_path, monkeypatch, capsys):
    """A store started where cc exists (the compiled route), resumed where it does not: the resume
    would compute the missing chunks by CVODES (about 1e-8 off in the last bits), so it is refused
    in one line and the store is left as it was; resumed where cc exists it finishes bit for bit."""
    pytest.importorskip("distributed")
    pytest.importorskip("zarr")
    from distributed import Client, LocalCluster

    from icsus.analysis import distributed as D
    from icsus.errors import ParameterError

    varies = _dask_varies()
    names, _, values = SW.grid(varies)
    compiled = SW.evaluate(MODEL, SMOOTH, names, values, MAN, METRICS, method="compiled")
    store = tmp_path / "s.zarr"
    # in-process workers (threads), so that they see this test's environment
    with LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            D.sweep(MODEL, SMOOTH, varies, MAN, METRICS, store=store, client=client, chunk_size=4)
            assert D.open_dataset(store).attrs["route"] == "compiled"
            total = D.store_progress(store)[1]
            (store / "icsus-chunk-1.json").unlink()  # as if the run had been stopped there
            monkeypatch.setenv("CC", "no-such-compiler-xyz")
            monkeypatch.setattr(CS, "_WARNED", [])
            with pytest.raises(
                ParameterError, match=r"on the 'compiled' route .* on the 'integrate' route"
            ):
                D.sweep(MODEL, SMOOTH, varies, MAN, METRICS, store=store, client=client)
            assert D.store_progress(store) == (total - 1, total)  # nothing computed otherwise
            assert "no C compiler" not in capsys.readouterr().err  # the refusal is the one line
            monkeypatch.delenv("CC")
            ds = D.sweep(MODEL, SMOOTH, varies, MAN, METRICS, store=store, client=client)
    got = np.stack([ds[m].values.ravel() for m in METRICS], axis=1)
    np.testing.assert_array_equal(got.view(np.uint64), compiled.view(np.uint64))


def test_worker_without_the_compiler_of_the_store_refuses(monkeypatch):
    """The driver has cc, a worker does not: the worker refuses in one line (it would fall back
    to CVODES); a sweep defined without a compiler runs CVODES even on a worker that has one."""
    pytest.importorskip("zarr")
    from icsus.analysis import distributed as D

    vals = _values(2)
    defn = D.definition(MODEL, PS, NAMES, vals, MAN, METRICS)
    assert defn["route"]["route"] == "compiled" and defn["route"]["compiler"] != "None"
    monkeypatch.setenv("CC", "no-such-compiler-xyz")
    monkeypatch.setattr(CS, "_WARNED", [True])
    with pytest.raises(
        D.RouteError, match="this worker would compute it on the 'integrate'"
    ) as err:
        D.evaluate_rows(defn, vals)
    assert "\n" not in str(err.value)
    other = D.SweepDefinition(defn, route={**defn["route"], "casadi": "0.0.1"})
    monkeypatch.delenv("CC")
    with pytest.raises(D.RouteError, match="another toolchain .*casadi '0.0.1' there"):
        D.evaluate_rows(other, vals)
    monkeypatch.setenv("CC", "no-such-compiler-xyz")
    cvodes_defn = D.definition(MODEL, PS, NAMES, vals, MAN, METRICS)
    assert cvodes_defn["route"]["route"] == "integrate" and cvodes_defn.digest != defn.digest
    monkeypatch.delenv("CC")
    np.testing.assert_array_equal(
        D.evaluate_rows(cvodes_defn, vals), _eval(vals, method="integrate", tol=1e-10)
    )


def test_route_records_what_decides_the_bits(monkeypatch):
    r = SW.route(MODEL, MAN, METRICS)
    assert r["route"] == "compiled" and r["schedule"] == CS.ROUTE_VERSION
    assert {"icsus", "casadi", "numpy", "machine", "compiler"} <= set(r)
    assert SW.route(MODEL, MAN, METRICS, "integrate")["route"] == "integrate"
    linear = icsus.model("hybrid")
    ideal = icsus.params.linear_idealization(PS)
    assert SW.route(linear, MAN, METRICS, values=ideal)["route"] == "discrete"
    assert SW.route(linear, MAN, METRICS, values=PS)["route"] == "compiled"  # stops, asymmetry
    assert SW.route(linear, MAN, METRICS)["route"] == "compiled"  # values unknown: the safe one
    monkeypatch.setenv("CC", "another-cc-xyz")  # another compiler is another route record
    monkeypatch.setattr("icsus.engine.compiled.shutil.which", lambda c: "/bin/" + c)
    assert SW.route(MODEL, MAN, METRICS)["compiler"] != r["compiler"]
    with pytest.raises(icsus.ParameterError, match="unknown method 'fast'"):
        SW.route(MODEL, MAN, METRICS, "fast")
