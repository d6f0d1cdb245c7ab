"""Local sensitivities by CasADi AD through CVODES against central finite differences (tests only)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import icsus
from icsus.analysis.sensitivity import mode_sensitivities, sensitivity
from icsus.cli import main
from icsus.engine import trajectory as TR
from icsus.inputs import maneuvers as MV
from icsus.inputs import metrics as MT
from icsus.params import builtin, linear_idealization

# the linear idealization: AD against central differences (1e-5) and the linear model's exact
# elasticity need a smooth right-hand side, and the asymmetric dampers switch law at zero speed;
# AD through the stop law is tests/test_bounded.py's
PS = linear_idealization(builtin("sport"))


def _metric(m, M, params, metric):
    S = TR.simulate_signals(m, M, *TR.split_values(m, M, params), tol=1e-12)
    return MT.metric_values(S, [metric])[0]


def _central(m, M, metric, name, rel=1e-5):
    h = rel * abs(PS[name])
    up = _metric(m, M, PS.with_values(**{name: PS[name] + h}), metric)
    dn = _metric(m, M, PS.with_values(**{name: PS[name] - h}), metric)
    return (up - dn) / (2 * h)


CASES = [
    ("hybrid", "traction-step", "peak_abs_theta", ["k1", "c2", "I", "H", "Ft2"]),
    ("hybrid", "braking", "min_R2", ["k2", "c1", "h1", "Fb1"]),
    ("hybrid", "braking", "max_load_transfer", ["k1", "L1", "Fb1"]),
    ("interconnected", "traction-step", "peak_abs_y", ["k", "c", "m"]),
    ("conventional", "braking", "final_theta", ["k1", "k2", "H"]),
]


@pytest.mark.parametrize(("name", "man", "metric", "wrt"), CASES)
def test_ad_gradient_matches_central_differences(name, man, metric, wrt):
    m = icsus.model(name)
    M = MV.maneuver(man, duration=2.0, n_samples=201)
    adj = sensitivity(m, PS, M, metric, wrt, mode="adjoint", tol=1e-12)
    fwd = sensitivity(m, PS, M, metric, wrt, mode="forward", tol=1e-12)
    for n in wrt:
        fd = _central(m, M, metric, n)
        assert adj.gradient[n] == pytest.approx(fd, rel=1e-5), n
        assert fwd.gradient[n] == pytest.approx(adj.gradient[n], rel=1e-6), n
        assert adj.elasticity[n] == pytest.approx(PS[n] / adj.value * adj.gradient[n])


def test_traction_magnitude_elasticity_is_one_for_linear_model():
    # final pitch is linear in Ft2 (linear model, zero initial state): elasticity exactly 1
    m = icsus.model("hybrid")
    M = MV.maneuver("traction-step", duration=2.0, n_samples=201)
    s = sensitivity(m, PS, M, "final_theta", ["Ft2"])
    assert s.elasticity["Ft2"] == pytest.approx(1.0, rel=1e-7)


def test_mode_sensitivities_match_eigenvalue_differences():
    m = icsus.model("hybrid")
    names = ["k1", "k2", "c1", "I"]
    base = mode_sensitivities(m, PS, names)
    assert [mo.label for mo in base] == ["y", "theta"]
    for n in names:
        h = 1e-6 * PS[n]
        up = mode_sensitivities(m, PS.with_values(**{n: PS[n] + h}), names)
        dn = mode_sensitivities(m, PS.with_values(**{n: PS[n] - h}), names)
        for i, mo in enumerate(base):
            fd_f = (up[i].wn_hz - dn[i].wn_hz) / (2 * h)
            fd_z = (up[i].damping_ratio - dn[i].damping_ratio) / (2 * h)
            assert mo.d_wn[n] == pytest.approx(fd_f, rel=1e-5, abs=1e-12)
            assert mo.d_damping[n] == pytest.approx(fd_z, rel=1e-5, abs=1e-12)


def test_conventional_heave_frequency_closed_form():
    # with no damping and L1*K1 = L2*K2 heave decouples: f = sqrt((K1+K2)/m)/(2 pi)
    p = PS.with_values(c1=0.0, c2=0.0)
    m = icsus.model("conventional")
    b1 = p["d1"] ** 2 / (p["l1"] * np.cos(p["alpha1"]) * p["r1"])
    b2 = p["d2"] ** 2 / (p["l2"] * np.cos(p["alpha2"]) * p["r2"])
    k2 = p["k1"] * b1 * p["L1"] / (b2 * p["L2"])  # K2 L2 = K1 L1
    p = p.with_values(k2=k2)
    modes = mode_sensitivities(m, p, ["k1"])
    heave = [mo for mo in modes if mo.label == "y"][0]
    K = p["k1"] * b1 + k2 * b2
    assert heave.wn_hz == pytest.approx(np.sqrt(K / p["m"]) / (2 * np.pi), rel=1e-10)
    assert heave.damping_ratio == pytest.approx(0.0, abs=1e-12)


def test_cli_json_and_errors(capsys, tmp_path):
    argv = [
        "sensitivity",
        "--model",
        "hybrid",
        "--maneuver",
        "braking",
        "--duration",
        "1",
        "--samples",
        "101",
    ]
    assert (
        main(
            [
                *argv,
                "--metric",
                "peak_abs_theta",
                "--wrt",
                "k1,c1",
                "--json",
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    doc = json.loads(out[: out.rindex("}") + 1])
    assert set(doc) == {"metric", "value", "gradient", "elasticity"}
    assert set(doc["gradient"]) == {"k1", "c1"}
    assert (tmp_path / "tornado_peak_abs_theta.png").exists()
    assert main([*argv, "--metric", "nope"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown metric" in err
    assert main([*argv, "--metric", "min_R1", "--wrt", "zz"]) == 2
    assert "unknown parameter" in capsys.readouterr().err
