"""A plain ``pip install .`` into a fresh venv (no extras) runs the core and names missing extras.

The venv installs from whatever index pip is configured with, constrained to the versions of
``requirements/lock.txt``. Offline, point pip at a wheel folder as usual:
``PIP_NO_INDEX=1 PIP_FIND_LINKS=/path/to/wheels pytest -m slow tests/test_install.py``.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
_NOT_SOURCE = (".venv", ".git", "out", "build", "*.egg-info", "__pycache__", ".pytest_cache")


@pytest.mark.slow
def test_plain_pip_install_runs_sweep_and_names_the_gsa_extra(tmp_path):
    src = tmp_path / "icsus-src"  # a copy: pip builds in the source tree, the checkout stays clean
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(*_NOT_SOURCE))
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py, icsus = venv / "bin" / "python", venv / "bin" / "icsus"
    lock = ROOT / "requirements" / "lock.txt"
    # --no-compile: the modules the commands below import are compiled when first imported
    # (make test lets Python write its bytecode caches), not all of numpy, scipy and matplotlib
    install = [str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check"]
    install.append("--no-compile")
    subprocess.run([*install, "-c", str(lock), str(src)], check=True, timeout=1200)
    run = tmp_path / "elsewhere"
    run.mkdir()

    def icsus_(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [str(icsus), *args], cwd=run, capture_output=True, text=True, timeout=600
        )

    # the runtime does not need sympy (derivation only) nor any extra
    for module in ("sympy", "SALib", "dask", "zarr", "control"):
        probe = subprocess.run([str(py), "-c", f"import {module}"], capture_output=True)
        assert probe.returncode != 0, f"{module} came with the core install"
    version = icsus_("--version")
    assert version.returncode == 0 and version.stdout.startswith("icsus ")
    sweep = icsus_(
        *("sweep", "--model", "conventional", "--maneuver", "braking", "--duration", "1"),
        *("--samples", "101", "--vary", "k1=1e5:2e5:3", "--metric", "peak_abs_theta"),
        *("--out", "k1.nc"),
    )
    assert sweep.returncode == 0, sweep.stderr
    assert "sweep" in sweep.stderr  # the progress bar (tqdm is core)
    assert (run / "k1.nc").read_bytes()[:8] == b"\x89HDF\r\n\x1a\n"  # netCDF4 (h5py is core)
    gsa = icsus_(
        *("gsa", "--model", "conventional", "--maneuver", "braking", "--duration", "1"),
        *("--range", "k1=1e5:2e5", "--metric", "peak_abs_theta"),
    )
    assert gsa.returncode == 2
    assert gsa.stderr == "icsus gsa needs SALib: pip install 'icsus[gsa]'\n"
    dask = icsus_(
        *("sweep", "--model", "conventional", "--maneuver", "braking", "--duration", "1"),
        *("--vary", "k1=1e5:2e5:3", "--metric", "peak_abs_theta", "--out", "d.nc"),
        *("--store", "d.zarr"),
    )
    assert dask.returncode == 2 and "pip install 'icsus[distributed]'" in dask.stderr
    assert dask.stderr.count("\n") == 1
    examples = icsus_("examples", "copy", "ex")  # the examples ship in the wheel
    assert examples.returncode == 0 and (run / "ex" / "optimize_hybrid.toml").is_file()
    assert icsus_("params", "check", "sport").returncode == 0
