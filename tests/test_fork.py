"""The telescopic-fork front (derivation/fork.py) and the gsxr1000 set.

Checked against closed forms and independent computations: the wheel rate k_fork/cos(rake)**2
at static (every variant, and through ``icsus modes --json``); the undamped modes against a
half-car built here from those wheel rates; the steady brake dive of the exact model against
the lower legs' balance along the fork axis and the load transfer of the whole body; MuJoCo's
multibody model with the fork as a slide joint; bad rake and fork travel refused in one line.
"""

from __future__ import annotations

import json
import math
import tomllib
from importlib import resources

import numpy as np
import pytest
import scipy.linalg as sla

import icsus
from icsus.analysis.modes import modes, wheel_rates
from icsus.cli import main
from icsus.engine.statics import equilibrium
from icsus.params import builtin, linear_idealization

VARIANTS = [(k, w) for k in ("linear", "exact") for w in ("rigid", "tyred")]


def _fork(kin="linear", wheels="rigid"):
    return icsus.model("conventional", kinematics=kin, wheels=wheels, front="fork")


def _rate_front(ps) -> float:
    return ps["k_fork"] / math.cos(ps["rake"]) ** 2


@pytest.mark.parametrize(("kin", "wheels"), VARIANTS)
def test_front_wheel_rate_is_k_over_cos_squared(kin, wheels):
    ps = builtin("gsxr1000")
    rates = wheel_rates(_fork(kin, wheels), ps)
    assert rates["front"] == pytest.approx(_rate_front(ps), rel=1e-9)
    # planted error: another rake gives another rate
    other = ps.with_values(rake="30 deg")
    assert abs(wheel_rates(_fork(kin, wheels), other)["front"] / _rate_front(ps) - 1) > 1e-2


def test_rear_rate_of_the_lever_and_the_sport_swingarms():
    ps = builtin("gsxr1000")
    rear = ps["k2"] * (ps["d2"] / ps["r2"]) ** 2  # k2 beta2 d2/r2 with r2 = l2 cos(alpha2)
    assert wheel_rates(_fork(), ps)["rear"] == pytest.approx(rear, rel=1e-9)
    sport = builtin("sport")
    m = icsus.model("conventional")
    b1 = sport["d1"] / (sport["l1"] * math.cos(sport["alpha1"]))
    got = wheel_rates(m, sport)
    assert got["front"] == pytest.approx(sport["k1"] * b1 * sport["d1"] / sport["r1"], rel=1e-9)


def test_modes_json_reports_the_wheel_rates(capsys):
    argv = ["modes", "--model", "conventional", "--front", "fork", "--params", "gsxr1000"]
    assert main([*argv, "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    ps = builtin("gsxr1000")
    assert rec["wheel_rate_front_N_per_m"] == pytest.approx(_rate_front(ps), rel=1e-6)
    assert rec["wheel_rate_rear_N_per_m"] > 0
    assert main(["modes", "--model", "conventional", "--params", "sport", "--json"]) == 0
    assert "wheel_rate_front_N_per_m" in json.loads(capsys.readouterr().out)


def _half_car(ps, kf, kr, tyred):
    """Undamped frequencies (Hz) of an independent half car: chassis (y, theta) on the wheel
    rates kf, kr at L1 ahead of and L2 behind the centre of mass (theta front down), and with
    tyres the unsprung masses m1, m2 on kt1, kt2."""
    L1, L2 = ps["L1"], ps["L2"]
    a = np.array([1.0, -L1])  # front station per (y, theta)
    b = np.array([1.0, L2])
    if not tyred:
        K = kf * np.outer(a, a) + kr * np.outer(b, b)
        M = np.diag([ps["m"], ps["I"]])
    else:
        K = np.zeros((4, 4))
        A = np.array([1.0, -L1, -1.0, 0.0])
        B = np.array([1.0, L2, 0.0, -1.0])
        K += kf * np.outer(A, A) + kr * np.outer(B, B)
        K[2, 2] += ps["kt1"]
        K[3, 3] += ps["kt2"]
        M = np.diag([ps["m"], ps["I"], ps["m1"], ps["m2"]])
    lam = sla.eigvalsh(K, M)
    return np.sort(np.sqrt(lam) / (2 * math.pi))


@pytest.mark.parametrize("wheels", ["rigid", "tyred"])
@pytest.mark.parametrize("name", ["conventional", "monoshock"])  # fork front; lever or linkage rear
def test_undamped_modes_equal_an_independent_half_car(name, wheels):
    ps = builtin("gsxr1000")
    m = icsus.model(name, kinematics="linear", wheels=wheels, front="fork")
    rates = wheel_rates(m, ps)
    ref = _half_car(ps, rates["front"], rates["rear"], wheels == "tyred")
    got = np.sort([x.undamped_frequency_hz for x in modes(m, ps).modes])
    np.testing.assert_allclose(got, ref, rtol=1e-4)
    # planted error: the half car with the fork's spring rate, not its wheel rate, differs
    bad = _half_car(ps, ps["k_fork"], rates["rear"], wheels == "tyred")
    assert np.abs(got / bad - 1).max() > 1e-2


def test_brake_dive_of_the_exact_fork_model():
    """Steady braking: the fork force is the contact load along the current fork axis,
    R1 cos(rake - theta) + Fb1 sin(rake - theta), and the front load transfer is Fb1 times the
    centre-of-mass height over the wheelbase of the current attitude."""
    ps = linear_idealization(builtin("gsxr1000"))  # no stops: the closed form is the spring's
    m = _fork("exact", "rigid")
    rest = equilibrium(m, ps)
    Fb1 = 1500.0
    eq = equilibrium(m, ps, {"Fb1": Fb1})
    o = eq.outputs
    theta = float(eq.x0[list(m.state_names).index("theta")])
    y = float(eq.x0[list(m.state_names).index("y")])
    e = ps["rake"] - theta
    along = o["R1"] * math.cos(e) + Fb1 * math.sin(e)
    assert o["F1"] == pytest.approx(along, rel=1e-9)
    dive = (along - rest.outputs["F1"]) / ps["k_fork"]
    assert o["delta1"] == pytest.approx(dive, rel=1e-9)
    assert o["delta1"] > 0 and theta > 0  # the fork dives, the chassis pitches front down
    # whole body: moments about the rear contact, the brake force at the ground
    wb = o["wheelbase"]
    G = ps["m"] * ps["g"]
    # R1*wb = G*(horizontal CoM-to-rear-contact) + Fb1*(CoM height); CoM height H + y
    com_ahead_of_rear = wb - _front_contact_ahead(m, ps, eq)
    assert o["R1"] * wb == pytest.approx(G * com_ahead_of_rear + Fb1 * (ps["H"] + y), rel=1e-9)


def _front_contact_ahead(m, ps, eq) -> float:
    """The front contact's horizontal distance ahead of the centre of mass at ``eq``."""
    names = list(m.state_names)
    th = float(eq.x0[names.index("theta")])
    s = eq.outputs["delta1"] + 0.0  # the fork compression from the reference
    e = ps["rake"]
    # the reference axle (L1, rho1 - H) and the axis (-sin e, cos e) in the chassis, rotated
    x = ps["L1"] - s * math.sin(e)
    z = ps["rho1"] - ps["H"] + s * math.cos(e)
    return x * math.cos(th) + z * math.sin(th)


def test_linear_brake_dive_closed_form():
    ps = linear_idealization(builtin("gsxr1000"))
    m = _fork("linear", "rigid")
    Fb1 = 2000.0
    eq = equilibrium(m, ps, {"Fb1": Fb1})
    lt = Fb1 * ps["H"] / (ps["L1"] + ps["L2"])
    e = ps["rake"]
    dive = (lt * math.cos(e) + Fb1 * math.sin(e)) / ps["k_fork"]
    assert eq.outputs["delta1"] == pytest.approx(dive, rel=1e-9)
    # planted error: without the brake force along the axis the dive is far smaller
    assert abs(lt * math.cos(e) / ps["k_fork"] / dive - 1) > 0.3


@pytest.mark.parametrize("value", ["90 deg", "95 deg", "-1 deg"])
def test_bad_rake_is_refused_in_one_line(value, capsys):
    argv = ["modes", "--model", "conventional", "--front", "fork", "--params", "gsxr1000"]
    assert main([*argv, "--set", f"rake={value}"]) == 2
    err = capsys.readouterr().err.strip()
    assert "rake" in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_fork_travel_must_contain_the_static_position(capsys):
    argv = ["modes", "--model", "conventional", "--front", "fork", "--params", "gsxr1000"]
    for key in ("bump1=-0.01", "droop1=-5 mm"):
        assert main([*argv, "--set", key]) == 2
        err = capsys.readouterr().err.strip()
        assert key.split("=")[0] in err and len(err.splitlines()) == 1


def test_front_fork_only_where_a_layout_has_one(capsys):
    assert main(["modes", "--model", "interconnected", "--front", "fork"]) == 2
    assert "no telescopic-fork front" in capsys.readouterr().err


def test_gsxr1000_has_a_source_for_every_value():
    text = resources.files("icsus").joinpath("data/gsxr1000.toml").read_text(encoding="utf-8")
    doc = tomllib.loads(text)
    values = {k for k, v in doc.items() if not isinstance(v, dict)} | set(doc["derived"])
    assert values and values <= set(doc["sources"])
    assert set(doc["sources"]) <= values
    ps = builtin("gsxr1000")
    assert ps["m"] + ps["m1"] + ps["m2"] == pytest.approx(250.65, abs=1e-3)  # Sharp 2004
    # the trail of the published geometry (GSX-R1000 K1 quoted at 96 mm)
    trail = equilibrium(_fork(), ps).statics["trail"]
    assert trail == pytest.approx(0.0965, abs=5e-4)


@pytest.mark.parametrize("kin", ["linear", "exact"])
def test_fork_models_have_static_equilibrium_at_the_reference(kin):
    ps = builtin("gsxr1000")
    eq = equilibrium(_fork(kin, "rigid"), ps)
    assert np.abs(eq.x0).max() < 1e-9
    G = ps["m"] * ps["g"]
    assert eq.statics["R1_static"] + eq.statics["R2_static"] == pytest.approx(G, rel=1e-12)


def test_mujoco_fork_slide_matches_static_loads_and_eigenvalues():
    pytest.importorskip("mujoco")
    import test_mjcf as T  # the MuJoCo helpers of the swingarm check

    from icsus.export.mjcf import mjcf_model

    ps = linear_idealization(builtin("gsxr1000"))
    m = _fork("exact", "rigid")
    doc = mjcf_model(m, ps)
    assert 'name="front_slide" type="slide"' in doc.xml
    M = T.mujoco.MjModel.from_xml_string(doc.xml)
    D = T.mujoco.MjData(M)
    T._equilibrium(M, D)
    loads = T._wheel_loads(M, D)
    for k in ("R1", "R2"):
        assert loads[k] == pytest.approx(doc.static_loads[f"{k}_static"], rel=1e-5)
    ref = np.sort_complex(np.linalg.eigvals(icsus.modal_analysis(m, ps).A))
    fd = T._fd_eigenvalues(M, T.mujoco.MjData(M))
    assert np.abs(fd - ref).max() < 1e-4 * np.abs(ref).max()


def test_compare_against_the_fork_bike_and_its_sentences_follow_the_numbers():
    from icsus.analysis import verdict as V

    design, bike = builtin("sport"), builtin("gsxr1000")
    sets = V.against_fork(design, bike)
    for n in ("interconnected", "hybrid"):  # the same machine as the fork bike
        assert all(sets[n][k] == bike[k] for k in V.MACHINE_KEYS)
    vd = V.verdict(design, sets=sets, layouts=list(sets), road_classes=("C", "D"), duration=2.0)
    assert vd.layouts == ("interconnected", "hybrid", "conventional-fork")
    keys = {r.key for r in vd.rows}
    assert {"pitch_braking", "squat", "load_transfer", "seat_wk_accel", "R1_dlc"} <= keys
    row = next(r for r in vd.rows if r.key == "pitch_braking")
    best = row.best()[0]
    said = next(f for f in vd.findings() if f.startswith("Pitch, braking"))
    assert f"{best} best at" in said
    # planted swap: give the worst layout the best number, and the sentence changes with it
    worst = row.worst()[0]
    row.values[best], row.values[worst] = row.values[worst], row.values[best]
    row.marks = V._marks(row.values, V.CRITERIA[row.key][2])
    said2 = next(f for f in vd.findings() if f.startswith("Pitch, braking"))
    assert f"{worst} best at" in said2 and said2 != said


def _stiffness(model, ps) -> np.ndarray:
    """K = -M d(qddot)/dq at the reference (x = 0, inputs 0), M = diag(m, I)."""
    import casadi as ca

    from icsus.engine.numeric import parameter_vector

    pv = parameter_vector(model, ps)
    x, u = ca.SX.sym("x", model.nx), ca.SX.sym("u", model.nu)
    jac = ca.Function("A", [x, u], [ca.jacobian(model.ode(x, u, pv), x)])
    A = np.array(jac(np.zeros(model.nx), np.zeros(model.nu)))
    return -np.diag([ps["m"], ps["I"]]) @ A[2:, :2]


def _rear_geometric_stiffness(ps, st) -> np.ndarray:
    """The rear swingarm's two terms (derivation.exact.geometric_stiffness with R1 = 0)."""
    import sympy as sp

    from derivation import exact
    from derivation.symbols import S

    gs = exact.geometric_stiffness()
    vals = {getattr(S, k): float(ps[k]) for k in ps.keys() if hasattr(S, k)}
    vals |= {getattr(S, k): st[k] for k in ("alpha2", "r2", "h2", "L2")}
    vals |= {S.R1: 0, S.R2: st["R2_static"]}
    return np.array(sp.Matrix(gs.total).subs(vals).evalf(), dtype=float)


def test_exact_minus_linear_fork_is_the_preloaded_tilted_slider():
    """The exact fork model linearizes to the linear one plus the fork's geometric stiffness,
    written here in closed form from the geometry (derivation/fork.py): R1 = F1/cos(rake - theta)
    at constant fork force (lever arm) and the contact X1 moving by tan(rake) dy and
    (rho1 - H - L1 tan(rake)) dtheta (contact shift), R1 [[0, t], [t, rho1 - H - 2 L1 t]], plus
    the rear swingarm's two terms as every exact model has them. This is why the exact and
    linear brake dive differ by about 5 % even at a small brake force: physics the linear model
    drops, as it drops the swingarms' terms (README: exact kinematics)."""
    ps = linear_idealization(builtin("gsxr1000"))
    ex, lin = _fork("exact"), _fork("linear")
    st = equilibrium(ex, ps).statics
    R, t = st["R1_static"], math.tan(ps["rake"])
    front = R * np.array([[0.0, t], [t, ps["rho1"] - ps["H"] - 2 * ps["L1"] * t]])
    rear = _rear_geometric_stiffness(ps, st)
    diff = _stiffness(ex, ps) - _stiffness(lin, ps)
    np.testing.assert_allclose(diff, front + rear, rtol=1e-9, atol=1e-9 * np.abs(diff).max())
    # planted error: without the fork's term the difference is not explained
    assert np.abs(diff - rear).max() > 0.1 * np.abs(diff).max()
    # the statics carry the pitch shares (lever arm + contact shift = the pitch entry)
    shares = st["pitch_stiffness_lever_arm"] + st["pitch_stiffness_contact_shift"]
    assert shares == pytest.approx((front + rear)[1, 1], rel=1e-9)
    # the steady brake dive at a small brake force: exact = linear + that stiffness
    Fb1 = 10.0
    B = _brake_column(lin, ps)
    q_lin = np.linalg.solve(_stiffness(lin, ps), B * Fb1)
    q_geo = np.linalg.solve(_stiffness(lin, ps) + front + rear, B * Fb1)
    dive_ex = equilibrium(ex, ps, {"Fb1": Fb1}).outputs["delta1"]
    dive_lin = equilibrium(lin, ps, {"Fb1": Fb1}).outputs["delta1"]
    cos_e = math.cos(ps["rake"])
    # the fork compression of a state (y, theta): -(y - L1 theta)/cos(rake)
    comp = lambda q: -(q[0] - ps["L1"] * q[1]) / cos_e  # noqa: E731
    assert dive_lin == pytest.approx(comp(q_lin), rel=1e-9)
    assert dive_ex == pytest.approx(comp(q_geo), rel=1e-3)  # second order in Fb1 left
    assert dive_ex / dive_lin - 1 == pytest.approx(0.047, abs=2e-3)


def _brake_column(model, ps) -> np.ndarray:
    """M d(qddot)/dFb1 at the reference: the generalized brake force per newton."""
    import casadi as ca

    from icsus.engine.numeric import parameter_vector

    pv = parameter_vector(model, ps)
    x, u = ca.SX.sym("x", model.nx), ca.SX.sym("u", model.nu)
    jac = ca.Function("B", [x, u], [ca.jacobian(model.ode(x, u, pv), u)])
    Bm = np.array(jac(np.zeros(model.nx), np.zeros(model.nu)))
    col = list(model.input_names).index("Fb1")
    return np.diag([ps["m"], ps["I"]]) @ Bm[2:, col]


def test_stroke_warning_measures_the_fork_along_its_axis():
    """One front travel per front component: the fork's strokes bump1/droop1 are along its axis,
    where its stops act and the q1 column is; the vertical wheel travel -Dh1 is cos(rake) of it.
    Planted: a bump1 between the two peaks warns (the vertical travel would not)."""
    from icsus.engine import validity
    from icsus.engine.simulate import simulate

    ps = linear_idealization(builtin("gsxr1000"))  # no stops: the stroke check runs
    m = _fork()
    run = simulate(m, ps, "braking", duration=2.0)
    q1, dh1 = run["q1"], run["Dh1"]
    np.testing.assert_allclose(q1, -dh1 / math.cos(ps["rake"]), rtol=1e-12, atol=1e-15)
    along, vertical = float(q1.max()), float(-dh1.min())
    assert along > vertical * 1.05
    bump = (along + vertical) / 2
    run = simulate(m, ps.with_values(bump1=bump), "braking", duration=2.0)
    said = [w.message for w in run.warnings if w.kind == "travel_beyond_stroke"]
    assert len(said) == 1 and f"bump1 {1e3 * along:.1f} mm" in said[0]
    # the stroke within reach along the axis: no bump1 in the warning (the rear's droop2 stays)
    quiet = simulate(m, ps.with_values(bump1=along * 1.01), "braking", duration=2.0)
    assert not [w for w in quiet.warnings if "bump1" in w.message]
    # the check on the vertical travel alone would miss it (what it did before)
    only_dh = validity.check_time_history(m, ps.with_values(bump1=bump), {"Dh1": dh1})
    assert not only_dh
    # given the q1 column (the travel the stops act on), the check reads it
    assert validity.check_time_history(m, ps.with_values(bump1=bump), {"q1": q1})


def test_spectral_stroke_check_scales_the_fork_travel():
    """The spectral ride's 3-sigma stroke check on the fork's axis: q1 = -Dh1/cos(rake)."""
    from icsus.analysis import ride
    from icsus.analysis.linear import linearize

    ps = linear_idealization(builtin("gsxr1000"))
    ss = linearize(_fork("linear", "tyred"), ps)
    assert ride._stroke_scale(ss, "1") == pytest.approx(1 / math.cos(ps["rake"]), rel=1e-12)
    assert ride._stroke_scale(ss, "2") == pytest.approx(1.0, rel=1e-12)
    ss_exact = linearize(_fork("exact", "tyred"), ps)
    assert ride._stroke_scale(ss_exact, "1") == pytest.approx(1 / math.cos(ps["rake"]), rel=1e-9)


# --- hostile values and every route with --front fork --------------------------------------

FORK_ARGV = ["--model", "conventional", "--front", "fork", "--params", "gsxr1000"]


@pytest.mark.parametrize("rake_deg", [0.0, 89.9])
def test_extreme_rakes_keep_the_closed_forms(rake_deg):
    """A vertical fork (rake 0: wheel rate k_fork, no brake force along the axis) and an almost
    horizontal one (89.9 deg: the wheel rate k_fork/cos**2 = 3.3e10 N/m) are models, not
    errors: the wheel rate and the linear brake dive keep their closed forms."""
    ps = linear_idealization(builtin("gsxr1000")).with_values(rake=math.radians(rake_deg))
    rate = wheel_rates(_fork(), ps)["front"]
    assert rate == pytest.approx(ps["k_fork"] / math.cos(ps["rake"]) ** 2, rel=1e-9)
    Fb1 = 500.0
    lt = Fb1 * ps["H"] / (ps["L1"] + ps["L2"])
    e = ps["rake"]
    dive = (lt * math.cos(e) + Fb1 * math.sin(e)) / ps["k_fork"]
    got = equilibrium(_fork(), ps, {"Fb1": Fb1}).outputs["delta1"]
    # at 89.9 deg the front is 1e6 times stiffer than the rear: the solve's round-off grows
    assert got == pytest.approx(dive, rel=1e-9 if rake_deg < 45 else 1e-5)
    assert all(np.isfinite(x.wn_hz) for x in modes(_fork(), ps).modes)


def test_negative_fork_offset_moves_the_trail_only():
    """The offset is normal to the axis and the slider parallel to it: it moves no load, only
    the trail (rho1 sin(rake) - fork_offset)/cos(rake)."""
    ps = builtin("gsxr1000")
    other = ps.with_values(fork_offset=-0.02)
    a, b = equilibrium(_fork(), ps), equilibrium(_fork(), other)
    want = (ps["rho1"] * math.sin(ps["rake"]) + 0.02) / math.cos(ps["rake"])
    assert b.statics["trail"] == pytest.approx(want, rel=1e-12)
    assert b.statics["trail"] > a.statics["trail"]
    wa = [x.wn_hz for x in modes(_fork(), ps).modes]
    wb = [x.wn_hz for x in modes(_fork(), other).modes]
    np.testing.assert_allclose(wa, wb, rtol=1e-12)


def test_zero_fork_rate_is_a_rigid_mode_carried_by_the_preload():
    ps = linear_idealization(builtin("gsxr1000")).with_values(k_fork=0.0)
    rates = wheel_rates(_fork(), ps)
    assert rates["front"] == 0.0
    wn = sorted(x.wn_hz for x in modes(_fork(), ps).modes)
    assert wn[0] == pytest.approx(0.0, abs=1e-9)  # the chassis pitches freely about the rear


@pytest.mark.parametrize("setting", ["droop1=0", "bump1=-0.01", "droop1=-5 mm"])
def test_a_fork_travel_without_the_static_position_is_refused(setting, capsys):
    assert main(["modes", *FORK_ARGV, "--set", setting]) == 2
    err = capsys.readouterr().err.strip()
    assert setting.split("=")[0] in err and len(err.splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize("layout", ["interconnected", "hybrid"])
@pytest.mark.parametrize("command", ["modes", "simulate --maneuver braking", "frf"])
def test_front_fork_refused_in_one_line_on_the_thesis_layouts(layout, command, capsys):
    argv = [*command.split(), "--model", layout, "--front", "fork"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "no telescopic-fork front" in err and len(err.splitlines()) == 1


@pytest.mark.parametrize(
    "argv",
    [
        ["frf", *FORK_ARGV, "--json"],
        ["ride", *FORK_ARGV, "--json"],
        *[
            ["simulate", *FORK_ARGV, "--maneuver", man, "--duration", "1", "--json"]
            for man in ("braking", "bump", "harmonic", "road", "traction-step")
        ],
        ["simulate", *FORK_ARGV, "--kinematics", "exact", "--wheels", "tyred"]
        + ["--maneuver", "braking", "--duration", "1", "--json"],
        ["sensitivity", *FORK_ARGV, "--maneuver", "braking", "--duration", "1"]
        + ["--metric", "peak_abs_theta", "--wrt", "k_fork,rake", "--json"],
    ],
    ids=lambda a: "-".join(x for x in a if not x.startswith("-"))[:60],
)
def test_every_route_takes_the_fork(argv, capsys):
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "conventional-fork" in out or json.loads(out)


def test_sweep_export_and_optimize_take_the_fork(tmp_path, capsys):
    sweep = ["sweep", *FORK_ARGV, "--maneuver", "braking", "--duration", "1"]
    sweep += ["--vary", "k_fork=20000:30000:3", "--metric", "peak_abs_theta"]
    assert main([*sweep, "--out", str(tmp_path / "s.nc"), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["n_variants"] == 3 and rec["n_no_equilibrium"] == 0
    import xarray as xr

    with xr.open_dataset(tmp_path / "s.nc") as ds:
        assert ds.attrs["model"] == "conventional-fork"
        peak = ds["peak_abs_theta"].values
    assert peak[0] > peak[-1]  # a stiffer fork pitches less under braking
    assert (
        main(
            ["export", "c", "--model", "conventional", "--front", "fork"]
            + ["--out", str(tmp_path / "c")]
        )
        == 0
    )
    assert (tmp_path / "c" / "conventional_fork_linear_rigid.c").exists()
    # MJCF: the set's stops are refused by name, its linear idealization exported
    mj = ["export", "mjcf", *FORK_ARGV, "--kinematics", "exact", "--out", str(tmp_path / "f.xml")]
    assert main(mj) == 2
    assert "kbump1" in capsys.readouterr().err
    assert main([*mj, "--linear-idealization"]) == 0
    assert 'type="slide"' in (tmp_path / "f.xml").read_text()
    problem = tmp_path / "p.toml"
    problem.write_text(
        'model = "conventional"\nfront = "fork"\nparams = "gsxr1000"\n'
        'objective = "peak_abs_theta"\n[set]\nFb1 = 1500.0\n'
        '[[design]]\nname = "k_fork"\nlo = 15000.0\nhi = 60000.0\n'
        '[[maneuver]]\nname = "braking"\nduration = 1.0\n'
    )
    capsys.readouterr()
    assert main(["optimize", str(problem), "--json"]) == 0
    opt = json.loads(capsys.readouterr().out)
    # the fork's rate is a design variable of the fork model; stiffer pitches less (the sweep)
    assert opt["success"] and opt["design"]["k_fork"] == pytest.approx(60000.0, rel=1e-6)
    problem.write_text(problem.read_text().replace('"conventional"', '"hybrid"'))
    assert main(["optimize", str(problem)]) == 2
    assert "no telescopic-fork front" in capsys.readouterr().err


def test_report_on_a_fork_set_is_refused_in_one_line(tmp_path, capsys):
    """The report compares the thesis's layouts, which a fork set cannot build: one line."""
    assert main(["report", "--params", "gsxr1000", "--out", str(tmp_path), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "interconnected needs" in err


# --- the gsxr1000 machine whole: fork front and rear monoshock linkage (monoshock-fork) ---


def _machine(kin="linear", wheels="rigid"):
    return icsus.model("monoshock", kinematics=kin, wheels=wheels, front="fork")


@pytest.mark.parametrize(("kin", "wheels"), VARIANTS)
def test_fork_and_monoshock_wheel_rates(kin, wheels):
    """Front k_fork/cos^2(rake); rear the linkage's rate at static (icsus.engine.monoshock), which the
    reduced lever spring of conventional-fork (k2 through d2) misses by its preload term."""
    from icsus.engine.monoshock import static_wheel_rate

    ps = builtin("gsxr1000")
    m = _machine(kin, wheels)
    rates = wheel_rates(m, ps)
    assert m.name == "monoshock-fork"
    assert rates["front"] == pytest.approx(_rate_front(ps), rel=1e-9)
    assert rates["rear"] == pytest.approx(static_wheel_rate(m, ps), rel=1e-6)
    lever = wheel_rates(_fork(kin, wheels), ps)["rear"]
    assert abs(rates["rear"] / lever - 1) > 1e-2  # the geometric term of the unit's preload
