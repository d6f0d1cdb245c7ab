"""An independent multibody check: the MJCF export simulated by MuJoCo against icsus's exact models.

MuJoCo (optional test dependency, installed by ``make test``) builds the exported chassis, arms,
bilateral wheel-ground equalities and tendons with its own multibody dynamics and constraint
solver. On ``sport``, for the conventional, hybrid and interconnected layouts: static wheel loads
agree to about 1e-6 (the constraint softness); the eigenvalues at equilibrium from MuJoCo's
finite-difference linearization (``mjd_transitionFD`` over a 1e-6 s step, s = log(eig(A))/dt) to
2e-5 to 3e-5 of the largest; a 2 s traction step to about 5e-5 (conventional, hybrid) and, for
the interconnected pitch that diverges at 4.63 1/s, 7e-4 after a 0.01 N push.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import icsus
from icsus.cli import main
from icsus.engine.simulate import simulate
from icsus.export.mjcf import ACTUATORS, mjcf_model, mujoco_module
from icsus.inputs.maneuvers import maneuver
from icsus.params import builtin, linear_idealization

pytest.importorskip(
    "mujoco", reason="mujoco (PyPI) is an optional test dependency; `make venv` installs it"
)
mujoco = mujoco_module()  # MuJoCo's warnings on stderr, never in a MUJOCO_LOG.TXT file

LAYOUTS = ("conventional", "hybrid", "interconnected")
SIDES = (("front", "R1"), ("rear", "R2"))


def _load(layout: str, ps, **kw):
    doc = mjcf_model(icsus.model(layout, kinematics="exact"), ps, **kw)
    M = mujoco.MjModel.from_xml_string(doc.xml)
    return doc, M, mujoco.MjData(M)


def _equilibrium(M, D) -> np.ndarray:
    """MuJoCo's own static equilibrium: Newton on M*qacc over every coordinate but the free surge.

    The wheel-ground constraints are bilateral equalities, so the residual is smooth."""

    def resid(q):
        D.qpos[:] = np.r_[0.0, q]
        D.qvel[:] = 0.0
        D.ctrl[:] = 0.0
        mujoco.mj_forward(M, D)
        f = np.zeros(M.nv)
        mujoco.mj_mulM(M, D, f, D.qacc)
        return f[1:]

    q = np.zeros(M.nq - 1)
    for _ in range(20):
        r = resid(q)
        if np.abs(r).max() < 1e-8:
            break
        J = np.column_stack([(resid(q + e) - resid(q - e)) / 2e-8 for e in np.eye(len(q)) * 1e-8])
        q = q - np.linalg.lstsq(J, r, rcond=None)[0]
    assert np.abs(resid(q)).max() < 1e-6, "MuJoCo found no static equilibrium"
    return q


def _wheel_loads(M, D) -> dict[str, float]:
    """Vertical force of each wheel-ground equality on its swingarm (N): a connect's third row."""
    eq = D.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    return {
        wheel: float(D.efc_force[np.flatnonzero(eq & (D.efc_id == i))[2]])
        for i, wheel in ((M.equality(f"{side}_contact").id, wheel) for side, wheel in SIDES)
    }


@pytest.mark.parametrize("layout", LAYOUTS)
def test_static_wheel_loads(layout):
    ps = linear_idealization(builtin("sport"))
    doc, M, D = _load(layout, ps)
    q = _equilibrium(M, D)
    loads = _wheel_loads(M, D)
    assert set(loads) == {"R1", "R2"}
    for k in ("R1", "R2"):
        assert loads[k] == pytest.approx(doc.static_loads[f"{k}_static"], rel=1e-5)
    assert np.abs(q).max() < 1e-5  # MuJoCo's equilibrium is icsus's reference, up to softness
    # planted error: the front wheel load 0.1 mm ahead of the axle (the contact point, the choice
    # that must match) moves the loads by far more than the tolerance
    m = re.search(r'(<connect name="front_contact"[^>]* anchor=")([^ ]+)', doc.xml)
    bad = doc.xml.replace(m.group(0), m.group(1) + repr(float(m.group(2)) + 1e-4))
    Mb = mujoco.MjModel.from_xml_string(bad)
    Db = mujoco.MjData(Mb)
    _equilibrium(Mb, Db)
    moved = _wheel_loads(Mb, Db)
    assert abs(moved["R1"] / doc.static_loads["R1_static"] - 1) > 5e-5


def _traction_step(layout: str, Ft2: float, duration: float):
    ps = linear_idealization(builtin("sport"))
    m = icsus.model(layout, kinematics="exact")
    ref = simulate(
        m,
        ps,
        maneuver("traction-step", Ft2=Ft2),
        duration=duration,
        n_samples=101,
        rtol=1e-10,
        atol=1e-12,
    )
    _, M, D = _load(layout, ps)
    q = _equilibrium(M, D)
    D.ctrl[:] = [Ft2 if a == "Ft2" else 0.0 for a in ACTUATORS]
    every = round(ref.t[1] / M.opt.timestep)
    y, th = [], []
    for k in range(1, round(duration / M.opt.timestep) + 1):
        mujoco.mj_step(M, D)
        if k % every == 0:
            y.append(D.qpos[1] - q[0])
            th.append(D.qpos[2] - q[1])
    assert D.time == pytest.approx(duration, rel=1e-9)
    return ref, np.r_[0.0, y], np.r_[0.0, th]


@pytest.mark.matrix(keep=1)
@pytest.mark.slow
@pytest.mark.parametrize("layout", ["conventional", "hybrid"])
def test_traction_step_two_seconds(layout):
    ref, y, th = _traction_step(layout, 1360.0, 2.0)
    assert np.abs(ref.theta).max() > 0.03  # a real response, tens of milliradians
    for mj, ic in ((y, ref.y), (th, ref.theta)):
        assert np.abs(mj - ic).max() < 3e-4 * np.abs(ic).max()


@pytest.mark.slow
def test_traction_step_interconnected_divergent_pitch():
    """The exact interconnected pitch diverges at 4.63 1/s: a 0.01 N push is enough in 2 s."""
    ref, _, th = _traction_step("interconnected", 0.01, 2.0)
    assert 1e-3 < np.abs(ref.theta).max() < 0.1
    assert np.abs(th - ref.theta).max() < 5e-3 * np.abs(ref.theta).max()


def test_cli_writes_mjcf_and_refuses_other_variants(tmp_path, capsys):
    out = tmp_path / "conv.xml"
    # the stops and asymmetric dampers are not exported: refused in one line, exported linear
    assert main(["export", "mjcf", "--model", "conventional"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not exported" in err and "kbump1" in err
    lin = ["--linear-idealization"]
    assert (
        main(["export", "mjcf", "--model", "conventional", *lin, "--out", str(out), "--quiet"]) == 0
    )
    M = mujoco.MjModel.from_xml_string(out.read_text())
    assert M.nu == 3 and M.nv == 7 and M.ntendon == 2 and M.neq == 2
    assert main(["export", "mjcf", "--model", "hybrid", "--wheels", "tyred"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "exact rigid-wheel" in err
    # the chain pull is not exported: a chain set is refused in one line, --drive shaft is not
    chain = ["export", "mjcf", "--model", "conventional", "--params", "sport-chain", *lin]
    assert main(chain) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "shaft drive only" in err
    assert main([*chain, "--drive", "shaft", "--out", str(tmp_path / "s.xml"), "--quiet"]) == 0


LINEARIZATION_STEP = 1e-6
"""s: the time step MuJoCo's discrete linearization is taken over (the exported 1e-5 s step puts
an O(|s| dt) = 1e-4 error of the first-order integrator into log(eig(A))/dt)."""


def _fd_eigenvalues(M, D) -> np.ndarray:
    """The four heave and pitch eigenvalues (1/s) of mjd_transitionFD about MuJoCo's equilibrium.

    The discrete A over one step is converted with s = log(eig(A))/dt. MuJoCo's state is qpos and
    qvel of the 7 joints (no actuator states): the free surge gives two zero eigenvalues, the four
    stiff wheel-ground equalities eight fast ones (|s| > 1e3 1/s); the four in between are the
    heave and pitch modes.
    """
    _equilibrium(M, D)
    M.opt.timestep = LINEARIZATION_STEP
    A = np.zeros((2 * M.nv, 2 * M.nv))
    mujoco.mjd_transitionFD(M, D, 1e-8, True, A, None, None, None)
    s = np.log(np.linalg.eigvals(A).astype(complex)) / M.opt.timestep
    s = s[np.argsort(np.abs(s))]
    assert np.abs(s[:2]).max() < 1e-6 and np.abs(s[6:]).min() > 1e3  # surge; constraints
    return np.sort_complex(s[2:6])


@pytest.mark.parametrize("layout", LAYOUTS)
def test_finite_difference_linearization_eigenvalues(layout):
    """MuJoCo's finite-difference linearization gives icsus's exact-model eigenvalues.

    Within 1e-4 of the largest (2e-5 to 3e-5 seen on ``sport``): set mainly by MuJoCo's largest
    constraint impedance 0.9999 together with the near-massless arms (at impedance 0.99 the gap is
    1.4e-3), then the first-order integrator at 1e-6 s (about 5e-6).
    """
    ps = linear_idealization(builtin("sport"))
    doc, M, D = _load(layout, ps)
    ref = np.sort_complex(
        np.linalg.eigvals(icsus.modal_analysis(icsus.model(layout, kinematics="exact"), ps).A)
    )
    scale = np.abs(ref).max()
    assert np.abs(_fd_eigenvalues(M, D) - ref).max() < 1e-4 * scale
    if layout != "conventional":
        return
    # planted error: the front wheel pinned by a point of its rim (the contact point at the
    # reference attitude, carried round with the arm) instead of rolling with its contact below
    # the axle: the wheel load then stiffens the arm, and the comparison must catch it
    m = re.search(r'(<connect name="front_contact"[^>]* anchor="[^ ]+ [^ ]+ )([^"]+)', doc.xml)
    bad = doc.xml.replace(m.group(0), m.group(1) + repr(float(m.group(2)) - ps["rho1"]))
    Mb = mujoco.MjModel.from_xml_string(bad)
    assert np.abs(_fd_eigenvalues(Mb, mujoco.MjData(Mb)) - ref).max() > 1e-3 * scale


_UNSTABLE = """
import sys
import numpy as np
import icsus
from icsus import mjcf
from icsus.params import linear_idealization
doc = mjcf.mjcf_model(icsus.model("conventional", kinematics="exact"), linear_idealization(icsus.builtin("sport")))
if sys.argv[1] == "icsus":
    mujoco = mjcf.mujoco_module()
    M, D = mjcf.load(doc)
else:  # MuJoCo's own default: the control that shows what is stopped
    import mujoco
    M = mujoco.MjModel.from_xml_string(doc.xml)
    D = mujoco.MjData(M)
D.qpos[1] = np.nan  # an unstable simulation: MuJoCo warns
mujoco.mj_step(M, D)
print("stepped")
"""


@pytest.mark.parametrize("how", ["icsus", "plain"])
def test_mujoco_warnings_go_to_stderr_not_to_a_log_file(tmp_path, how):
    """MuJoCo appends its warnings to MUJOCO_LOG.TXT in the working directory; run through
    icsus.export.mjcf it writes no file there and the warning is one stderr line (not hidden)."""
    import subprocess
    import sys

    res = subprocess.run(
        [sys.executable, "-c", _UNSTABLE, how], cwd=tmp_path, capture_output=True, text=True
    )
    assert res.returncode == 0 and res.stdout == "stepped\n", res.stderr
    log = tmp_path / "MUJOCO_LOG.TXT"
    if how == "plain":
        assert log.exists() and "Nan, Inf or huge value" in log.read_text()
        return
    assert not log.exists() and list(tmp_path.iterdir()) == []
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("MuJoCo warning: Nan, Inf or huge value")


def test_export_mjcf_checks_the_document_in_mujoco(tmp_path, capsys):
    """icsus export mjcf loads what it writes in MuJoCo first; a document MuJoCo rejects (a
    chassis mass below MuJoCo's minimum) is one line, exit 2, and nothing is written."""
    out = tmp_path / "m.xml"
    lin = "--linear-idealization"
    assert main(["export", "mjcf", "--model", "hybrid", lin, "--out", str(out)]) == 0
    assert "loads in MuJoCo" in capsys.readouterr().out and out.exists()
    bad = tmp_path / "bad.xml"
    # a set whose chassis is lighter than MuJoCo's minimum (the rider's share lighter still: a
    # set with m_r >= m is refused before MuJoCo sees it)
    import re
    from importlib import resources

    text = resources.files("icsus").joinpath("data", "sport.toml").read_text()
    text = re.sub(r"(?m)^m = .*$", "m = 1e-300", text, count=1)  # the value, not its source
    text = re.sub(r"(?m)^m_r = .*$", "m_r = 1e-301", text, count=1)
    tiny = tmp_path / "tiny.toml"
    tiny.write_text(text)
    argv = ["export", "mjcf", "--model", "hybrid", lin, "--params", str(tiny), "--out", str(bad)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("icsus export mjcf: error: MuJoCo rejects") and err.count("\n") == 1
    assert not bad.exists()
    assert main(["export", "mjcf", "--model", "hybrid", lin, "--no-check", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["mujoco_check"] == "not checked (--no-check)"
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
