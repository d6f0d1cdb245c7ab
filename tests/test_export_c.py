"""``icsus export c``: the written C compiles, matches the Python model and runs without Python."""

from __future__ import annotations

import subprocess

import casadi as ca
import numpy as np
import pytest

import icsus
from icsus.cli import main
from icsus.engine.compiled import c_stem, compile_shared, compiler
from icsus.engine.simulate import simulate
from icsus.params import linear_idealization

CC = compiler()
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (cc or $CC) on this machine")


def _export(tmp_path, *args):
    out = tmp_path / "c"
    assert main(["export", "c", *args, "--out", str(out), "--quiet"]) == 0
    return out


@needs_cc
@pytest.mark.parametrize(
    "name, kin, wheels",
    [("hybrid", "exact", "rigid"), ("interconnected", "linear", "tyred")],
)
def test_export_matches_python_model_at_random_points(tmp_path, name, kin, wheels):
    m = icsus.model(name, kinematics=kin, wheels=wheels)
    out = _export(tmp_path, "--model", name, "--kinematics", kin, "--wheels", wheels)
    stem = c_stem(m)
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [f"{stem}.c", f"{stem}.h", f"{stem}_names.h", "README.md"]
    )
    lib = compile_shared(out / f"{stem}.c", tmp_path / f"{stem}.so")
    ps = icsus.builtin("sport")
    p0 = np.array([ps[n] for n in m.parameter_names])
    rng = np.random.default_rng(15)
    u_scale = np.array([{"N": 1e3, "m": 0.01}.get(m.unit(n), 0.1) for n in m.input_names])
    for fname in ("ode", "outputs", "statics"):
        ext = ca.external(fname, str(lib))
        py = getattr(m, fname)
        assert ext.name_in() == py.name_in() and ext.name_out() == py.name_out()
        for _ in range(5):
            p = p0 * rng.uniform(0.97, 1.03, p0.size)
            args = (
                [p]
                if fname == "statics"
                else [rng.normal(0, 0.02, m.nx), u_scale * rng.normal(0, 1, m.nu), p]
            )
            a, b = np.array(ext(*args)), np.array(py(*args))
            assert np.isfinite(b).all()
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())


def test_names_header_lists_every_name_in_order(tmp_path):
    m = icsus.model("hybrid", kinematics="exact")
    out = _export(tmp_path, "--model", "hybrid", "--kinematics", "exact", "--no-compile")
    text = (out / f"{c_stem(m)}_names.h").read_text()
    quoted = ", ".join(f'"{n}"' for n in m.parameter_names)
    assert f"hybrid_exact_rigid_parameter_names[{m.np}] = {{{quoted}}};" in text
    header = (out / f"{c_stem(m)}.h").read_text()
    assert "[15] rho2             [m]" in header  # name and unit as comments
    assert "cc -O2 -fPIC -shared hybrid_exact_rigid.c" in (out / "README.md").read_text()


DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include "STEM.h"
#include "STEM_names.h"
#define NX STEM_UPPER_N_STATE
#define NU STEM_UPPER_N_INPUT
#define NP STEM_UPPER_N_PARAMETER
static void f(const double *x, const double *u, const double *p, double *xd) {
  const double *arg[3] = {x, u, p};
  double *res[1] = {xd};
  ode(arg, res, 0, 0, 0);
}
int main(int argc, char **argv) {  /* argv: h n_steps Ft2 x0[NX] p[NP]; prints x every step */
  double h = atof(argv[1]), x[NX], u[NU] = {0}, p[NP], k[4][NX], xt[NX];
  int n = atoi(argv[2]), i, j, s;
  u[0] = atof(argv[3]);
  for (i = 0; i < NX; i++) x[i] = atof(argv[4 + i]);
  for (i = 0; i < NP; i++) p[i] = atof(argv[4 + NX + i]);
  for (s = 0; s < n; s++) {
    f(x, u, p, k[0]);
    for (j = 0; j < NX; j++) xt[j] = x[j] + 0.5 * h * k[0][j];
    f(xt, u, p, k[1]);
    for (j = 0; j < NX; j++) xt[j] = x[j] + 0.5 * h * k[1][j];
    f(xt, u, p, k[2]);
    for (j = 0; j < NX; j++) xt[j] = x[j] + h * k[2][j];
    f(xt, u, p, k[3]);
    for (j = 0; j < NX; j++) x[j] += h / 6 * (k[0][j] + 2 * k[1][j] + 2 * k[2][j] + k[3][j]);
    for (j = 0; j < NX; j++) printf("%.17g%c", x[j], j + 1 < NX ? ' ' : '\n');
  }
  return 0;
}
"""


@needs_cc
def test_c_driver_rk4_matches_icsus_trajectory(tmp_path):
    """A plain C program (no Python) integrates the exported ODE with RK4 under the traction
    step and follows icsus's CVODES trajectory."""
    m = icsus.model("hybrid", kinematics="exact")
    out = _export(tmp_path, "--model", "hybrid", "--kinematics", "exact", "--no-compile")
    stem = c_stem(m)
    assert m.input_names[0] == "Ft2"
    src = DRIVER.replace("STEM_UPPER", stem.upper()).replace("STEM", stem)
    (out / "driver.c").write_text(src)
    exe = tmp_path / "driver"
    proc = subprocess.run(
        [
            *CC,
            "-O2",
            "-I",
            str(out),
            str(out / "driver.c"),
            str(out / f"{stem}.c"),
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    # the linear idealization: fixed-step RK4 is fourth order only on a smooth right-hand side;
    # sport's asymmetric dampers switch law at zero speed, where its order drops (3.5e-7 on the
    # bounded set's run, against 1e-8); the bounded laws are compared above at random points
    ps = linear_idealization(icsus.builtin("sport"))
    run = simulate(m, ps, "traction-step", duration=2.0, dt=0.01, rtol=1e-11, atol=1e-13)
    p = [ps[n] for n in m.parameter_names]
    h, sub = 1e-3, 10  # RK4 at 1 ms, compared every 10 ms
    args = [str(h), str(sub * (run.t.size - 1)), repr(ps["Ft2"]), *map(repr, run.x0), *map(repr, p)]
    res = subprocess.run([str(exe), *args], capture_output=True, text=True, check=True)
    X = np.loadtxt(res.stdout.splitlines())[sub - 1 :: sub]
    ref = run.states[1:]
    scale = np.abs(ref).max(axis=0)
    assert np.max(np.abs(X - ref) / scale) < 1e-8
    # and it is a real integration: a tenth of the traction force gives another trajectory
    args[2] = repr(0.1 * ps["Ft2"])
    other = subprocess.run([str(exe), *args], capture_output=True, text=True, check=True)
    X2 = np.loadtxt(other.stdout.splitlines())[sub - 1 :: sub]
    assert np.max(np.abs(X2 - ref) / scale) > 0.1


def test_bad_requests_are_refused_in_one_line(tmp_path, capsys):
    out = tmp_path / "full"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    assert main(["export", "c", "--model", "hybrid", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not empty" in err and "--force" in err
    assert [p.name for p in out.iterdir()] == ["keep.txt"]
    assert main(["export", "c", "--model", "nope", "--out", str(tmp_path / "x")]) == 2
    assert "unknown model 'nope'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
    assert main(["export", "c", "--model", "thesis-as-printed", "--kinematics", "exact",
                 "--out", str(tmp_path / "y")]) == 2  # fmt: skip
    assert "not generated with exact kinematics" in capsys.readouterr().err
    assert main(["export", "c", "--model", "hybrid", "--out", str(out), "--force", "--quiet",
                 "--no-compile"]) == 0  # fmt: skip
    assert (out / "keep.txt").read_text() == "mine"


@needs_cc
def test_compile_failure_is_one_line_with_the_compilers_first_error(tmp_path, capsys, monkeypatch):
    """Plant a broken compiler flag: the export reports exit 1 and the compiler's error line."""
    monkeypatch.setenv("CC", f"{CC[0]} -DFOO=( -include nonexistent_header_xyz.h")
    code = main(["export", "c", "--model", "hybrid", "--out", str(tmp_path / "c")])
    err = capsys.readouterr().err
    assert code == 1
    assert err.count("\n") == 1 and "compiling hybrid_linear_rigid.c failed" in err
    assert "nonexistent_header_xyz.h" in err
