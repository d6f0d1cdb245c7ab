"""make bench's BLAS report: it names the settings that slow numpy and measures without them in a
child process only, never changing this process's environment (no timings here)."""

from __future__ import annotations

import os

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
