"""make bench's BLAS report: it names the settings that slow numpy and measures without them in a
child process only, never changing this process's environment (no timings here)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from icsus.analysis import bench


def test_the_child_environment_drops_both_blas_settings_and_nothing_else():
    env = {"OPENBLAS_CORETYPE": "Haswell", "OPENBLAS_L2_SIZE": "1048576", "PATH": "/bin", "X": "1"}
    assert bench.blas_unset_environment(env) == {"PATH": "/bin", "X": "1"}
    assert bench.blas_unset_environment({"OPENBLAS_L2_SIZE": "1"}) == {}
    assert bench.blas_unset_environment({"PATH": "/bin"}) is None  # nothing to unset: no child


def test_blas_state_reports_the_settings_and_the_kernels(monkeypatch):
    monkeypatch.setenv("OPENBLAS_CORETYPE", "Haswell")
    monkeypatch.delenv("OPENBLAS_L2_SIZE", raising=False)
    before = {k: os.environ.get(k) for k in bench.BLAS_VARIABLES}
    state = bench.blas_state()
    assert state["variables"] == {"OPENBLAS_CORETYPE": "Haswell", "OPENBLAS_L2_SIZE": None}
    assert state["kernels"] and all(isinstance(k, str) for k in state["kernels"])
    assert {k: os.environ.get(k) for k in bench.BLAS_VARIABLES} == before  # never changed


@pytest.mark.slow
def test_naive_route_runs_the_variant_the_batch_routes_run():
    """Route (a) gets each variant's whole parameter mapping from the one pipeline: varying the
    interconnection damper c carries its derived c_rebound along (the linear idealization), so
    the naive route meets CVODES at 1e-12; the planted override of the varied key alone (what
    ``make bench`` did, and failed on: no tolerance met 1e-6) does not."""
    from icsus.analysis import bench as B
    from icsus.analysis.sweep import evaluate, maneuver
    from icsus.params import builtin, linear_idealization

    ps = linear_idealization(builtin("sport"))
    man = maneuver("traction-step", duration=3.0, n_samples=301)
    names, vals = ("c",), np.array([[0.7 * ps["c"]]])
    m = B._model("interconnected")
    ref = evaluate(m, ps, names, vals, man, B.BENCH_METRICS, method="integrate", tol=1e-12)
    f = B.naive_route("interconnected", "linear", 1e-10)
    (pm,) = B.variant_params("interconnected", "linear", ps, names, vals, man)
    assert pm["c_rebound"] == pytest.approx(pm["c"]) and pm["c"] == pytest.approx(vals[0, 0])
    assert B._rel(f(pm, man)[None], ref) < 1e-6
    planted = {**ps, "c": float(vals[0, 0])}  # c_rebound left at the base value
    assert B._rel(f(planted, man)[None], ref) > 1e-3
