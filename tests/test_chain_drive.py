"""Chain drive: the derived anti-squat ratio against the closed-form squat-line construction.

Closed form: the squat line runs from the rear contact through the point where the chain's upper
run meets the swingarm line (pivot to axle); the anti-squat (squat) ratio is tan(tau)/tan(sigma)
with tan(tau) the squat line's slope and tan(sigma) = Hg/(L1+L2) the load-transfer slope of the
whole machine, Hg = (m H + m1 rho1 + m2 rho2)/(m + m1 + m2) its centre-of-mass height with the
unsprung masses at their axles (derivation.chain_drive.CITATION). The test computes it with plain
numpy from the angles of the tangent, independently of derivation/chain_drive.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

import icsus
from derivation import chain_drive, free_bodies
from derivation.symbols import S
from tests import _derived

NAMES = ("r2", "h2", "rho2", "xs2", "zs2", "rs1", "rs2", "H", "L1", "L2", "m", "m1", "m2", "rho1")


def centre_of_mass_height(g) -> float:
    """The whole machine's: the sprung mass at H, the unsprung masses at their axles."""
    return (g["m"] * g["H"] + g["m1"] * g["rho1"] + g["m2"] * g["rho2"]) / (
        g["m"] + g["m1"] + g["m2"]
    )


def sprocket_radius(teeth: int, pitch: float = 0.015875) -> float:
    """Pitch radius of a sprocket for a 525/530 chain (5/8 in pitch): p / (2 sin(pi/N))."""
    return pitch / (2.0 * math.sin(math.pi / teeth))


def closed_form(g: dict[str, float], upper: bool = True) -> float:
    """tan(tau)/tan(sigma) by the graphical construction, in the rear-pivot frame."""
    bx, by = -g["r2"], g["rho2"] - g["h2"]  # axle
    ax, az = g["xs2"], g["zs2"]  # engine sprocket
    phi = math.atan2(az - by, ax - bx)
    d = math.hypot(ax - bx, az - by)
    gamma = math.asin((g["rs2"] - g["rs1"]) / d)
    beta = phi - gamma if upper else phi + gamma  # direction of the run, rear to front
    u = np.array([math.cos(beta), math.sin(beta)])
    n = np.array([-u[1], u[0]]) if upper else np.array([u[1], -u[0]])
    q = np.array([bx, by]) + g["rs2"] * n  # where the run leaves the rear sprocket
    # chain line q + t u meets the swingarm line s (bx, by)
    t, s = np.linalg.solve(np.column_stack([u, -np.array([bx, by])]), -q)
    c = q + t * u
    tan_tau = (c[1] + g["h2"]) / (c[0] + g["r2"])
    return tan_tau / (centre_of_mass_height(g) / (g["L1"] + g["L2"]))


@pytest.fixture(scope="module")
def derived():
    expr = chain_drive.anti_squat()
    return sp.lambdify([getattr(S, n) for n in NAMES], expr, "math")


def geometries(n: int, seed: int = 14):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield {
            "r2": rng.uniform(0.45, 0.65),
            "h2": rng.uniform(0.30, 0.48),
            "rho2": rng.uniform(0.29, 0.33),
            "xs2": rng.uniform(0.02, 0.12),
            "zs2": rng.uniform(-0.03, 0.05),
            "rs1": sprocket_radius(int(rng.integers(14, 18))),
            "rs2": sprocket_radius(int(rng.integers(38, 48))),
            "H": rng.uniform(0.55, 0.75),
            "L1": rng.uniform(0.65, 0.8),
            "L2": rng.uniform(0.6, 0.75),
            "m": rng.uniform(120.0, 260.0),
            "m1": rng.uniform(10.0, 30.0),
            "m2": rng.uniform(12.0, 35.0),
            "rho1": rng.uniform(0.28, 0.32),
        }


def test_chain_anti_squat_matches_the_squat_line_construction(derived):
    for g in geometries(25):
        got = derived(*(g[n] for n in NAMES))
        assert got == pytest.approx(closed_form(g), rel=1e-10)
        # the construction on the lower (slack) run is a different number: the test can fail
        assert abs(closed_form(g, upper=False) - got) > 1e-3 * abs(got)


def test_chain_tension_is_traction_times_tyre_over_sprocket_radius():
    t = sp.lambdify([getattr(S, n) for n in NAMES] + [S.Ft2], chain_drive.derive().tension)
    for g in geometries(5):
        assert t(*(g[n] for n in NAMES), 1000.0) == pytest.approx(1000.0 * g["rho2"] / g["rs2"])


def test_shaft_drive_ratio_is_the_swingarm_slope_over_the_load_transfer_slope():
    hg = (S.m * S.H + S.m1 * S.rho1 + S.m2 * S.rho2) / (S.m + S.m1 + S.m2)
    assert sp.simplify(chain_drive.anti_squat_shaft() - S.h2 * (S.L1 + S.L2) / (hg * S.r2)) == 0
    assert sp.simplify(chain_drive.anti_dive() - S.h1 * (S.L1 + S.L2) / (hg * S.r1)) == 0


def test_chain_lowers_the_sport_anti_squat_into_the_usual_range(derived):
    """On the sport set's rear geometry, a chain (17/42 sprockets, countershaft 70 mm ahead of
    and 15 mm above the pivot: estimates) brings the shaft-drive 160 % down to 100 %, inside the
    80-120 % of real sport bikes (the whole machine's centre of mass, 0.640 m high)."""
    g = {"r2": 0.57119, "h2": 0.41572, "rho2": 0.315, "xs2": 0.07, "zs2": 0.015,
         "rs1": sprocket_radius(17), "rs2": sprocket_radius(42), "H": 0.71, "L1": 0.732,
         "L2": 0.673, "m": 229.0, "m1": 22.0, "m2": 26.0, "rho1": 0.3}  # fmt: skip
    assert centre_of_mass_height(g) == pytest.approx(0.640, abs=5e-4)  # Cossalter Table 7.2
    shaft = g["h2"] * (g["L1"] + g["L2"]) / (centre_of_mass_height(g) * g["r2"])
    chain = derived(*(g[n] for n in NAMES))
    assert shaft == pytest.approx(1.597, abs=1e-3)
    assert chain == pytest.approx(0.9995, abs=1e-4)
    # the sprung centre of mass alone (0.710 m) would give the 0.9015 of the earlier definition
    assert chain * centre_of_mass_height(g) / g["H"] == pytest.approx(0.9015, abs=1e-4)


# --- the shaft drive is the chain's zero case ---

SHAFT = {S.xs2: 0, S.zs2: 0, S.rs1: 0}


def test_shaft_is_the_zero_case_of_the_chain_symbolically():
    """With the engine sprocket a point at the pivot, the arm + wheel balance is the shaft one."""
    chain = chain_drive.derive().wheel_load
    shaft = free_bodies.swingarm_balances()["rear"].wheel_load
    assert sp.simplify(chain.subs(SHAFT) - shaft) == 0
    assert sp.simplify(chain - shaft) != 0  # the chain does change it
    # in every corrected linear model (the rigid ones: spring force F2 as in free_bodies)
    for lay in ("interconnected", "conventional", "hybrid"):
        spec = _derived.spec(lay, "linear", "rigid")
        drive = sp.diff(spec.outputs["R2"], S.Ft2)
        assert sp.simplify(drive.subs(SHAFT) - sp.diff(shaft, S.Ft2)) == 0, lay


# Accelerations (ydot', thetadot'[, z1dot', z2dot']) of the generated models of commit 82e8928,
# the last before the chain drive (every model then assumed the shaft), on the built-in sport set
# at the state X and inputs U below; read off by evaluating those modules' ode() once.
X_RIGID = (0.01, 0.02, 0.1, -0.2)
X_TYRED = (0.01, 0.02, 0.004, -0.003, 0.1, -0.2, 0.3, -0.1)
U = (1360.0, 300.0, 200.0, 0.01, -0.005, 0.1, -0.2)
SHAFT_REGRESSION = {
    ("interconnected", "linear", "rigid"): (3.516924670650168, -6.317595641269983),
    ("interconnected", "linear", "tyred"): (
        4.09131221449433, -5.080919997640922, 21.664105623921852, -42.82772387867239),
    ("interconnected", "exact", "rigid"): (3.6877428995827173, -5.462841312589093),
    ("interconnected", "exact", "tyred"): (
        4.259643362698476, -4.222877705843396, 21.83497734226295, -44.45491659952829),
    ("conventional", "linear", "rigid"): (0.9881642841406697, -24.95132869006206),
    ("conventional", "linear", "tyred"): (
        1.9171156700761807, -21.7825791316445, 13.593014687201265, -16.848685060225893),
    ("conventional", "exact", "rigid"): (1.1281485275416976, -24.264056913498536),
    ("conventional", "exact", "tyred"): (
        2.0630724783392975, -21.057880276870037, 13.749883286277138, -18.266962686069082),
    ("hybrid", "linear", "rigid"): (-0.24768758679990707, -24.951328690062063),
    ("hybrid", "linear", "tyred"): (
        1.275887477106675, -21.782579131644493, 16.79017306364518, -13.906232294523944),
    ("hybrid", "exact", "rigid"): (-0.1137674284640109, -24.320504364284552),
    ("hybrid", "exact", "tyred"): (
        1.4188573431101372, -21.08595834342333, 16.95369182141302, -15.303828909357994),
}  # fmt: skip


@pytest.mark.parametrize("key", sorted(SHAFT_REGRESSION), ids="/".join)
def test_generated_models_at_the_shaft_values_reproduce_the_shaft_models(key):
    # the regression values are of the linear laws (the state below has the dampers extending
    # and the arms past sport's strokes): the set's linear idealization
    ps = icsus.params.linear_idealization(icsus.builtin("sport"))
    assert ps.drive == "shaft"
    m = icsus.model(*key)
    x = np.array(X_TYRED if key[2] == "tyred" else X_RIGID)
    xdot = np.array(m.ode(x, np.array(U), ps.vector(m.parameter_names))).ravel()
    n = len(x) // 2
    np.testing.assert_allclose(xdot[n:], SHAFT_REGRESSION[key], rtol=1e-12)
    np.testing.assert_array_equal(xdot[:n], x[n:])
    # and a chain does change them: the comparison can fail
    chain = ps.with_values(xs2=0.07, zs2=0.015, rs1=sprocket_radius(17), rs2=sprocket_radius(42))
    moved = np.array(m.ode(x, np.array(U), chain.vector(m.parameter_names))).ravel()
    assert np.abs(moved[n:] - SHAFT_REGRESSION[key]).max() > 1e-3


# --- the generated models' anti-squat from their steady response to traction ---


def _chain_set():
    g = {"xs2": 0.07, "zs2": 0.015, "rs1": sprocket_radius(17), "rs2": sprocket_radius(42)}
    return icsus.builtin("sport").with_values(**g)


def _geometry(m, ps) -> dict[str, float]:
    """The closed form's inputs: the linear model's own, or the exact model's equivalent linear
    geometry at its reference (statics r2, h2, L1, L2; H, the masses and the sprockets are its
    parameters)."""
    g = {n: ps[n] for n in ("rho2", "xs2", "zs2", "rs1", "rs2", "H", "m", "m1", "m2", "rho1")}
    if m.kinematics == "linear":
        return g | {n: ps[n] for n in ("r2", "h2", "L1", "L2")}
    st = np.array(m.statics(ps.vector(m.parameter_names))).ravel()
    st = dict(zip(m.statics_names, st, strict=True))
    return g | {n: float(st[n]) for n in ("r2", "h2", "L1", "L2")}


@pytest.mark.parametrize("kin", ["linear", "exact"])
def test_generated_anti_squat_from_the_steady_traction_response_is_the_closed_form(kin):
    """Conventional layout, rigid wheels, the chain set. The rear load under traction is the part
    the suspension's deflection carries, C_R2 dx (for the linear model the spring force change
    times its lever ratio dR2/dF2), plus the drive's direct part D_R2 (at fixed configuration,
    i.e. fixed spring force). Anti-squat is the drive's share of the whole machine's load
    transfer Hg/(L1+L2) per newton, which is the tyred model's steady response (below; the rigid
    model's machine is its sprung mass alone, whose transfer is H/(L1+L2)). Linear model: under
    a constant traction the rigid model's steady rear load rises by H/(L1+L2), of which
    1 - C_R2 dx / dR2 is the drive's part, read off the steady state. Exact model, linearized at
    its reference: its steady transfer also holds the geometric stiffness of the static loads
    (contacts and lever arms move with the pitch), so the drive's share is read from D_R2."""
    m = icsus.model("conventional", kin, "rigid")
    ps = _chain_set()
    g = _geometry(m, ps)
    sprung = g["H"] / (g["L1"] + g["L2"])
    transfer = centre_of_mass_height(g) / (g["L1"] + g["L2"])
    if kin == "linear":
        assert transfer == pytest.approx(_tyred_steady_transfer("conventional", ps), rel=1e-12)
    ss = icsus.linearize(m, ps)
    j = ss.input_names.index("Ft2")
    dx = -np.linalg.solve(ss.A, ss.B[:, j])  # steady state change per newton of traction
    row = {n: i for i, n in enumerate(ss.output_names)}
    through_suspension = ss.C[row["R2"]] @ dx
    drive = ss.D[row["R2"], j]
    dR2 = through_suspension + drive
    if kin == "linear":
        assert dR2 == pytest.approx(sprung, rel=1e-12)
        cR2, cF2 = ss.C[row["R2"]], ss.C[row["F2"]]  # R2 = F2 d2/r2 + drive: the lever ratio
        lever = cR2[0] / cF2[0]
        np.testing.assert_allclose(cR2, lever * cF2, rtol=1e-12, atol=1e-12 * abs(cR2).max())
        got = (1.0 - lever * (cF2 @ dx) / dR2) * dR2 / transfer
        assert got == pytest.approx(drive / transfer, rel=1e-12)
    else:
        assert abs(dR2 / sprung - 1) > 1e-3  # the geometric stiffness is there
        got = drive / transfer
    assert got == pytest.approx(closed_form(g), rel=1e-9)
    assert got == pytest.approx(0.9995, abs=2e-3)  # the 17/42 chain on the sport rear geometry
    assert 100 * got == pytest.approx(
        icsus.analysis.checkup.anti_squat(ps), rel=1e-9 if kin == "linear" else 2e-3
    )


def _tyred_steady_transfer(layout: str, ps, force: str = "Ft2", wheel: str = "R2") -> float:
    """d(tyre load)/d(force) in the steady state of the linear tyred model."""
    ss = icsus.linearize(icsus.model(layout, "linear", "tyred"), ps)
    j = ss.input_names.index(force)
    dx = -np.linalg.solve(ss.A, ss.B[:, j])
    i = ss.output_names.index(wheel)
    return float(ss.C[i] @ dx + ss.D[i, j])


@pytest.mark.parametrize("layout", ["conventional", "hybrid"])
@pytest.mark.parametrize("name", ["sport", "sport-chain"])
def test_the_whole_machine_transfer_is_the_tyred_models_steady_response(layout, name):
    """The denominator of anti-squat and anti-dive: a steady traction (braking) force F moves
    F Hg/(L1+L2) onto the rear (front) tyre of the tyred models, Hg the whole machine's
    centre-of-mass height; the sprung one alone (H) is 11 % off on these sets."""
    ps = icsus.builtin(name)
    g = {n: ps[n] for n in ("m", "m1", "m2", "H", "rho1", "rho2")}
    transfer = centre_of_mass_height(g) / (ps["L1"] + ps["L2"])
    assert _tyred_steady_transfer(layout, ps) == pytest.approx(transfer, rel=1e-12)
    assert _tyred_steady_transfer(layout, ps, "Fb1", "R1") == pytest.approx(transfer, rel=1e-12)
    assert abs(ps["H"] / (ps["L1"] + ps["L2"]) / transfer - 1) > 0.1


def test_a_wrong_sign_of_the_chain_pull_is_caught():
    """Plant the error: the pull reversed (the run pushing the sprocket) gives another ratio."""
    pl = chain_drive.pull()
    flipped = {
        k: (-v if k.name in ("chain_fx", "chain_fy", "chain_M") else v)
        for k, v in pl.values.items()
    }
    rear = free_bodies.swingarm_balances({"rear": pl.loads})["rear"].wheel_load.subs(flipped)
    bad = sp.lambdify([getattr(S, n) for n in NAMES], chain_drive._ratio(rear), "math")
    for g in geometries(5):
        assert abs(bad(*(g[n] for n in NAMES)) - closed_form(g)) > 1e-2
