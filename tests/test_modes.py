"""Modal analysis: a published bounce-pitch example, closed forms, scaling, CLI and AD sensitivities."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings

import numpy as np
import pytest
import scipy.linalg as sla

import icsus
from icsus.analysis.modes import _build, mode_sensitivities, modes
from icsus.cli import main
from icsus.engine.numeric import parameter_vector
from icsus.engine.statics import equilibrium
from icsus.errors import EquilibriumError, ModelError
from icsus.params import SHAFT_VALUES, builtin, linear_idealization

SPORT = builtin("sport")


def textbook_car(**changes: float) -> dict[str, float]:
    """Rao's automobile mapped onto the conventional layout.

    Rao, S. S., *Mechanical Vibrations* (Pearson), chapter 5, worked example "Frequencies and
    modes of an automobile" (coordinate coupling section; numbered 5.6 in the 5th edition to the
    best of our recollection): m = 1000 kg, radius of gyration 0.9 m (J0 = m r**2 = 810 kg m**2),
    l1 = 1.0 m (front axle to CoM), l2 = 1.5 m (rear axle to CoM), kf = 18 kN/m, kr = 22 kN/m.
    The problem statement is reproduced word for word in public course tutorials ("Tutorial 7 Q").
    The printed answers as we recall them are omega1 = 5.8593 rad/s, omega2 = 9.4341 rad/s, mode
    ratios X/Theta = -2.6461 m and 0.3061 m (the oscillation centres); we could NOT check them
    against a copy of the book, so :func:`test_textbook_independent_solution` also solves the 2x2
    problem independently and these figures are asserted against both.

    Mapping: the conventional layout's wheel rate is k_i * beta_i * d_i/r_i with
    beta_i = d_i/(l_i cos alpha_i); alpha_i = 0 and l_i = d_i = r_i make both ratios 1, so k_i is
    the spring of the example. No damping, no applied forces (H, h_i then play no part).
    """
    p = {
        "m": 1000.0,
        "I": 1000.0 * 0.9**2,
        "g": 9.81,
        "L1": 1.0,
        "L2": 1.5,
        "H": 0.5,
        "l1": 0.3,
        "l2": 0.4,
        "alpha1": 0.0,
        "alpha2": 0.0,
        "d1": 0.3,
        "d2": 0.4,
        "r1": 0.3,
        "r2": 0.4,
        "h1": 0.0,
        "h2": 0.0,
        "k1": 18e3,
        "c1": 0.0,
        "k2": 22e3,
        "c2": 0.0,
        # the rear drive: the shaft (no chain geometry); with no applied force it plays no part
        "rho2": 0.3,
        **SHAFT_VALUES,
    }
    p.update(changes)
    return p


RAO_OMEGA = (5.8593, 9.4341)  # rad/s, printed to 4 decimals
RAO_NODE = (-2.6461, 0.3061)  # m forward of the CoM: X/Theta with y1 = y - L1*theta at the front


def test_textbook_bounce_pitch_frequencies_and_nodes():
    res = modes(icsus.model("conventional"), textbook_car())
    assert [m.kind for m in res.modes] == ["oscillatory", "oscillatory"]
    omega = [2 * math.pi * m.wn_hz for m in res.modes]
    np.testing.assert_allclose(omega, RAO_OMEGA, atol=5e-5)
    np.testing.assert_allclose([m.node_m for m in res.modes], RAO_NODE, atol=5e-5)
    # undamped: the first-order pairs are on the imaginary axis, damped = undamped frequency
    for m in res.modes:
        assert m.damping_ratio == pytest.approx(0.0, abs=1e-12)
        assert m.damped_frequency_hz == pytest.approx(m.wn_hz, rel=1e-10)
    # mode 1 is mostly bounce (node far behind), mode 2 mostly pitch (node near the CoM)
    assert abs(res.modes[0].shape["y"]) == 1.0 and abs(res.modes[1].shape["theta"]) == 1.0


def test_textbook_independent_solution():
    """m y'' + (kf+kr) y + (kr l2 - kf l1) theta = 0; J theta'' + (...) y + (kf l1^2 + kr l2^2) theta = 0."""
    kf, kr, l1, l2 = 18e3, 22e3, 1.0, 1.5
    K = np.array([[kf + kr, kr * l2 - kf * l1], [kr * l2 - kf * l1, kf * l1**2 + kr * l2**2]])
    w2, v = sla.eigh(K, np.diag([1000.0, 810.0]))
    np.testing.assert_allclose(np.sqrt(w2), RAO_OMEGA, atol=5e-5)
    np.testing.assert_allclose(v[0] / v[1], RAO_NODE, atol=5e-5)
    res = modes(icsus.model("conventional"), textbook_car())
    for fig in ("wn_hz", "undamped_frequency_hz"):  # undamped: the two definitions agree
        np.testing.assert_allclose(
            [2 * math.pi * getattr(m, fig) for m in res.modes], np.sqrt(w2), rtol=1e-12
        )
    np.testing.assert_allclose([m.node_m for m in res.modes], v[0] / v[1], rtol=1e-10)


def test_proportional_damping_matched_to_the_right_mode():
    """C = a K gives zeta_k = a*omega_k/2 per mode: the pairs must be matched by shape, not order."""
    a = 0.02
    p = textbook_car(c1=a * 18e3, c2=a * 22e3)
    res = modes(icsus.model("conventional"), p)
    for m in res.modes:
        w = 2 * math.pi * m.wn_hz
        assert m.damping_ratio == pytest.approx(a * w / 2, rel=1e-10)
        assert m.damped_frequency_hz == pytest.approx(
            m.wn_hz * math.sqrt(1 - m.damping_ratio**2), rel=1e-10
        )


def _heave_closed_form(p) -> tuple[float, float]:
    b1 = p["d1"] / (p["l1"] * math.cos(p["alpha1"]))
    b2 = p["d2"] / (p["l2"] * math.cos(p["alpha2"]))
    lever = (b1 + b2) * (p["d1"] / p["r1"] + p["d2"] / p["r2"])
    kh, ch = p["k"] * lever, p["c"] * lever
    return math.sqrt(kh / p["m"]) / (2 * math.pi), ch / (2 * math.sqrt(kh * p["m"]))


def test_interconnected_heave_and_rigid_pitch():
    assert abs(icsus.params.geometry_condition(SPORT)) < 1e-12
    res = modes(icsus.model("interconnected"), SPORT)
    rigid, heave = res.modes
    assert rigid.kind == "rigid"
    assert rigid.wn_hz == 0.0 and rigid.damping_ratio == 0.0
    # pure pitch: the heave component is round-off (sport meets the geometry condition to 1e-12)
    assert rigid.shape["theta"] == 1.0 and abs(rigid.shape["y"]) < 1e-12
    assert rigid.node_m == pytest.approx(0.0, abs=1e-12)  # pure pitch about the CoM
    assert heave.kind == "oscillatory"
    f, zeta = _heave_closed_form(SPORT)
    assert heave.wn_hz == pytest.approx(f, rel=1e-12)
    assert heave.damping_ratio == pytest.approx(zeta, rel=1e-12)
    assert heave.node_m is None  # pure heave
    assert heave.shape["y"] == 1.0 and abs(heave.shape["theta"]) < 1e-12
    rec = res.to_dict()
    json.dumps(rec, allow_nan=False)  # no NaN anywhere


def test_interconnected_overdamped_heave():
    """c beyond critical: two real eigenvalues, kind 'overdamped', zeta the closed form (> 1)."""
    p = SPORT.with_values(c=40000.0)
    f, zeta = _heave_closed_form(p)
    assert zeta > 1
    heave = modes("interconnected", p).modes[1]
    assert heave.kind == "overdamped"
    assert heave.damped_frequency_hz == 0.0
    assert heave.wn_hz == pytest.approx(f, rel=1e-12)
    assert heave.damping_ratio == pytest.approx(zeta, rel=1e-10)
    assert all(abs(s.imag) == 0 for s in heave.eigenvalues)


def test_no_equilibrium_is_refused():
    with pytest.raises(EquilibriumError, match="residual pitching moment"):
        modes("interconnected", SPORT.with_values(d1=0.12))


@pytest.mark.parametrize("name", ["interconnected", "conventional", "hybrid"])
def test_scaling_masses_stiffnesses_dampings_leaves_modes(name):
    scaled = ("m", "I", "k", "c", "k1", "c1", "k2", "c2", "m1", "m2", "kt1", "kt2", "ct1", "ct2")
    base = modes(name, SPORT)
    other = modes(name, SPORT.with_values(**{n: 3.7 * SPORT[n] for n in scaled if n in SPORT}))
    for a, b in zip(base.modes, other.modes, strict=True):
        assert a.kind == b.kind
        assert b.wn_hz == pytest.approx(a.wn_hz, rel=1e-10, abs=1e-12)
        assert b.damping_ratio == pytest.approx(a.damping_ratio, rel=1e-10, abs=1e-12)
        assert b.damped_frequency_hz == pytest.approx(a.damped_frequency_hz, rel=1e-10, abs=1e-12)
        for c in a.shape:
            assert b.shape[c] == pytest.approx(a.shape[c], rel=1e-9, abs=1e-12)
        assert (a.node_m is None) == (b.node_m is None)
        if a.node_m is not None:
            assert b.node_m == pytest.approx(a.node_m, rel=1e-9, abs=1e-12)
    # ... while doubling only the stiffnesses does change them (the test can fail)
    stiff = modes(name, SPORT.with_values(**{n: 2 * SPORT[n] for n in ("k", "k1", "k2")}))
    assert stiff.modes[-1].undamped_frequency_hz == pytest.approx(
        math.sqrt(2) * base.modes[-1].undamped_frequency_hz, rel=1e-10
    )


def test_shape_scaled_uses_the_radius_of_gyration():
    res = modes("conventional", SPORT)
    rho = math.sqrt(SPORT["I"] / SPORT["m"])
    assert res.reference_length_m == pytest.approx(rho)
    for m in res.modes:
        ratio = m.shape_scaled["theta"] / m.shape_scaled["y"]
        assert ratio == pytest.approx(rho * m.shape["theta"] / m.shape["y"], rel=1e-12)
        assert max(abs(v) for v in m.shape_scaled.values()) == 1.0


def test_unknown_input_and_keyword_rejected():
    with pytest.raises(icsus.ParameterError, match="no input"):
        modes("conventional", SPORT, inputs={"Ft9": 1.0})
    with pytest.raises(TypeError):
        modes("conventional", SPORT, input={"Ft2": 1.0})  # type: ignore[call-arg]


# ------------------------------------------------------------------ CLI


def test_cli_json_schema(capsys):
    assert main(["modes", "--model", "interconnected", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["model"] == "interconnected"
    assert rec["kinematics"] == "linear" and rec["wheels"] == "rigid" and rec["params"] == "sport"
    assert [m["kind"] for m in rec["modes"]] == ["rigid", "oscillatory"]
    for m in rec["modes"]:
        assert {"kind", "wn_hz", "damping_ratio", "shape", "node_m"} <= set(m)
        assert m["kind"] in ("oscillatory", "rigid", "overdamped", "divergent")
        assert isinstance(m["wn_hz"], float) and math.isfinite(m["wn_hz"])
        assert isinstance(m["damping_ratio"], float) and math.isfinite(m["damping_ratio"])
        assert set(m["shape"]) == {"y", "theta"}
    assert rec["modes"][0]["wn_hz"] == 0.0 and abs(rec["modes"][0]["node_m"]) < 1e-12
    assert rec["modes"][1]["node_m"] is None
    assert rec["modes"][1]["wn_hz"] == pytest.approx(_heave_closed_form(SPORT)[0])


def test_cli_human_table_set_and_params_file(capsys, tmp_path):
    assert main(["modes", "--model", "conventional", "--set", "k1=200 N/mm"]) == 0
    out = capsys.readouterr().out
    assert "oscillatory" in out and "node [m]" in out
    assert " ".join(icsus.model("conventional").doc.split()[:4]) in " ".join(out.split())
    f = tmp_path / "bike.toml"
    values = {k: repr(v) for k, v in SPORT.items()} | {"k": '"130 N/mm"'}  # twice the sport k
    f.write_text("\n".join(f"{k} = {v}" for k, v in values.items()) + "\n")
    out_json = tmp_path / "res" / "modes.json"
    assert main(["modes", "--model", "interconnected", "--params", str(f), "--quiet"]) == 0
    assert capsys.readouterr().out == ""
    assert (
        main(
            [
                "modes",
                "--model",
                "interconnected",
                "--params",
                str(f),
                "--out",
                str(out_json),
                "--quiet",
            ]
        )
        == 0
    )
    rec = json.loads(out_json.read_text())
    assert rec["modes"][1]["wn_hz"] == pytest.approx(
        math.sqrt(2) * _heave_closed_form(SPORT)[0], rel=1e-10
    )


def test_cli_errors_one_line(capsys):
    assert main(["modes", "--model", "nope"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nope" in err
    assert main(["modes", "--model", "interconnected", "--set", "d1=0.12"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "equilibrium" in err
    assert main(["modes", "--model", "interconnected", "--params", "no-such-set"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_cli_exit_status_from_the_console():
    out = subprocess.run(
        [sys.executable, "-m", "icsus", "modes", "--model", "nope"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 2
    assert out.stdout == "" and out.stderr.count("\n") == 1 and "unknown model" in out.stderr


# ------------------------------------------------------------------ sensitivities

FIGS = ("wn_hz", "damped_frequency_hz", "damping_ratio", "undamped_frequency_hz")


def _figs(res) -> np.ndarray:
    return np.array([[getattr(m, f) for f in FIGS] for m in res.modes])


def _check_against_fd(sens, evaluate, p0: np.ndarray, names):
    ad = np.stack([getattr(sens, f) for f in FIGS], axis=-1)
    checked = 0
    for j, name in enumerate(names):
        h = 1e-5 * (abs(p0[j]) or 1.0)
        plus, minus = p0.copy(), p0.copy()
        plus[j] += h
        minus[j] -= h
        fd = (evaluate(plus) - evaluate(minus)) / (2 * h)
        # compare elasticities (p df/dp, same unit as the figure) so parameters are comparable
        scale = abs(p0[j]) or 1.0
        a, b = ad[:, j, :] * scale, fd * scale
        floor = 1e-7 * np.abs(_figs(sens.modes)).max()
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=floor, err_msg=f"d/d{name}")
        checked += int(np.abs(a).max() > floor)
    return checked


@pytest.mark.parametrize("name", ["conventional", "hybrid"])
def test_sensitivities_against_central_differences(name):
    # a chain geometry, so that no value sits on its bound (the shaft's rs1 = 0) for the differences
    ps = SPORT.with_values(xs2=0.07, zs2=0.015, rs1=0.0432, rs2=0.1062)
    ps = ps.with_values(prog=0.5, prog1=0.5, prog2=0.5)  # off the bound prog = 0 too
    m = icsus.model(name)
    p0 = parameter_vector(m, ps)
    sens = mode_sensitivities(m, ps)
    assert sens.parameter_names == m.parameter_names
    n_nonzero = _check_against_fd(
        sens,
        lambda p: _figs(modes(m, dict(zip(m.parameter_names, p, strict=True)))),
        p0,
        m.parameter_names,
    )
    assert n_nonzero >= 10  # masses, inertia, lengths, angles, levers, stiffnesses, dampings


def test_sensitivities_interconnected_at_fixed_equilibrium():
    """Geometry changes break the equilibrium condition, so differentiate the linearization itself."""
    m = icsus.model("interconnected")
    p0 = parameter_vector(m, SPORT)
    eq = equilibrium(m, p0)
    sens = mode_sensitivities(m, SPORT)
    assert np.all(sens.wn_hz[0] == 0) and np.all(sens.damping_ratio[0] == 0)  # rigid
    _check_against_fd(sens, lambda p: _figs(_build(m, p, eq, 1e-8)[0]), p0, m.parameter_names)
    # heave: f ~ sqrt(k/m), so the elasticities are exactly 1/2 and -1/2
    f = sens.modes.modes[1].wn_hz
    k, mass = m.parameter_names.index("k"), m.parameter_names.index("m")
    assert sens.wn_hz[1, k] * SPORT["k"] / f == pytest.approx(0.5, rel=1e-12)
    assert sens.wn_hz[1, mass] * SPORT["m"] / f == pytest.approx(-0.5, rel=1e-12)


def test_sensitivities_with_a_constant_input():
    m = icsus.model("conventional")
    lin = linear_idealization(SPORT)  # with its stops, Ft2 puts the front on its top-out stop
    s0 = mode_sensitivities(m, lin)
    s1 = mode_sensitivities(m, lin, inputs={"Ft2": SPORT["Ft2"]})
    # linear kinematics: the state matrix does not depend on the operating point. With
    # c_i_rebound = c_i the damping branch a ~1e-18 velocity of the numerical equilibrium picks
    # is immaterial: compare the sum of each damper's two columns
    names = list(s0.parameter_names)

    def merged(a):
        a = np.array(a, dtype=float)
        for c in ("c1", "c2"):
            if c in names and f"{c}_rebound" in names:
                i, j = names.index(c), names.index(f"{c}_rebound")
                a[:, i] += a[:, j]
                a[:, j] = 0.0
        # off static the spring rate k (1 + prog x) depends on the progression: its columns are
        # what the operating point does change
        for n in ("prog1", "prog2"):
            if n in names:
                a[:, names.index(n)] = 0.0
        return a

    np.testing.assert_allclose(merged(s1.wn_hz), merged(s0.wn_hz), rtol=1e-12, atol=1e-9)
    json.dumps(s1.to_dict(), allow_nan=False)


def test_model_not_second_order_is_refused(monkeypatch):
    import icsus.analysis.modes as mm

    with pytest.raises(ModelError, match="positions then"):
        mm._split(np.ones((3, 3)), "x")


def test_damped_rigid_mode_stays_rigid():
    """Hybrid with k1 = k2 = 0 but c1, c2 > 0: pitch has damping and no stiffness."""
    p = SPORT.with_values(k1=0.0, k2=0.0, c1=2000.0, c2=3000.0)
    rigid, heave = modes("hybrid", p).modes
    assert rigid.kind == "rigid" and rigid.wn_hz == 0.0 and rigid.damping_ratio == 0.0
    s = sorted(rigid.eigenvalues, key=lambda z: z.real)
    assert s[1] == pytest.approx(0.0, abs=1e-9) and s[0].real < -1.0 and s[0].imag == 0.0
    assert heave.kind == "oscillatory"
    assert heave.undamped_frequency_hz == pytest.approx(_heave_closed_form(SPORT)[0], rel=1e-12)
    sens = mode_sensitivities("hybrid", p)
    assert np.all(np.isfinite(sens.damping_ratio)) and np.all(sens.damping_ratio[0] == 0)


# ------------------------------------------------------------------ the control.damp convention


def _damp_cases():
    damped_hybrid = ("hybrid", "linear", "rigid", SPORT)
    return [
        damped_hybrid,
        ("hybrid", "linear", "tyred", SPORT),
        ("interconnected", "linear", "tyred", SPORT),
        ("conventional", "exact", "tyred", SPORT),
        ("conventional", "linear", "rigid", SPORT.with_values(c1=4 * SPORT["c1"])),
    ]


@pytest.mark.parametrize(("name", "kin", "wheels", "p"), _damp_cases())
def test_figures_are_control_damp_of_one_eigenvalue_pair(name, kin, wheels, p):
    """wn = |s|, zeta = -Re s/|s|, f_d = |Im s| of the same pair, as python-control's damp()."""
    control = pytest.importorskip("control", reason="python-control is a test dependency")
    m = icsus.model(name, kinematics=kin, wheels=wheels)
    res = modes(m, p)
    sys_ = control.ss(res.A, np.zeros((m.nx, 1)), np.eye(m.nx), 0)
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # damp() divides by |s| = 0 (rigid pitch)
        wn, zeta, poles = control.damp(sys_, doprint=False)
    assert sorted(np.round(poles, 6), key=lambda z: (z.real, z.imag)) == sorted(
        np.round([s for md in res.modes for s in md.eigenvalues], 6), key=lambda z: (z.real, z.imag)
    )  # the modes use every eigenvalue exactly once
    for md in res.modes:
        assert md.damped_frequency_hz <= md.wn_hz
        if md.kind != "oscillatory":
            continue
        s = md.eigenvalues[0]
        assert md.eigenvalues[1] == pytest.approx(np.conj(s), rel=1e-9)
        j = int(np.argmin(np.abs(poles - s)))
        assert 2 * math.pi * md.wn_hz == pytest.approx(wn[j], rel=1e-12)
        assert md.damping_ratio == pytest.approx(zeta[j], rel=1e-12)
        assert 2 * math.pi * md.damped_frequency_hz == pytest.approx(abs(poles[j].imag), rel=1e-12)
    rec = res.to_dict()
    assert "frequency_hz" not in rec["modes"][0]  # one name per definition


def test_non_proportional_damping_keeps_the_definitions_apart():
    """Tyred interconnected wheel hop: wn = |s| differs from the undamped sqrt(eig(M^-1 K))."""
    res = modes(icsus.model("interconnected", wheels="tyred"), SPORT)
    hop = [md for md in res.modes if md.kind == "oscillatory" and md.wn_hz > 5.0]
    assert len(hop) == 2
    Kt = -res.A[4:, :4]
    lam = np.sort(np.linalg.eigvals(Kt).real)
    lam[np.abs(lam) <= 1e-12 * np.abs(lam).max()] = 0.0  # the rigid pitch mode's round-off
    assert sorted(md.undamped_frequency_hz for md in res.modes) == pytest.approx(
        np.sqrt(np.clip(lam, 0, None)) / (2 * math.pi), rel=1e-9, abs=1e-9
    )
    assert max(abs(md.wn_hz / md.undamped_frequency_hz - 1) for md in hop) > 0.01
    for md in hop:
        assert md.damped_frequency_hz <= md.wn_hz
        assert 0.0 < md.mac <= 1.0 + 1e-12


def test_mac_pairing_planted_swap_is_detected():
    """The MAC of a mode with its own undamped shape beats that with the other shape."""
    from icsus.analysis.modes import _mac

    res = modes(icsus.model("conventional"), SPORT)
    phi = np.array([[md.shape_scaled[c] for c in res.coordinates] for md in res.modes]).T
    mac = _mac(phi, phi)
    np.testing.assert_allclose(np.diag(mac), 1.0, rtol=1e-12)
    assert mac[0, 1] < 0.5 and [md.mac for md in res.modes] == pytest.approx([1, 1], abs=0.05)


def test_readme_modal_numbers():
    """README: conventional wn [1.688, 3.582] Hz; interconnected heave 1.2562 Hz, ζ 0.3036, f_d 1.1969."""
    conv = modes(icsus.model("conventional"), SPORT)
    assert [round(md.wn_hz, 3) for md in conv.modes] == [1.688, 3.582]
    heave = modes(icsus.model("interconnected"), SPORT).modes[1]
    assert (round(heave.wn_hz, 4), round(heave.damping_ratio, 4)) == (1.2562, 0.3036)
    assert round(heave.damped_frequency_hz, 4) == 1.1969
