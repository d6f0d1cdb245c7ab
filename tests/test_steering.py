"""The hub-centre steering linkage (thesis §6): closure, closed forms, derivatives, an independent solve."""

from __future__ import annotations

import importlib
import json
import math
import tomllib
from importlib import resources

import numpy as np
import pytest
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from derivation.steering import STEERING_TABLE
from icsus.analysis import steering as st
from icsus.cli import main
from icsus.errors import ParameterError

DEG = math.pi / 180


def _sport_table() -> dict:
    return tomllib.loads(resources.files("icsus").joinpath("data", "sport.toml").read_text())[
        "steering"
    ]


@pytest.mark.parametrize("name", sorted(STEERING_TABLE))
def test_steering_symbol_is_documented(name):
    e = STEERING_TABLE[name]
    assert e.description.strip() and e.equation.strip() and e.unit is not None and e.kind


@pytest.mark.parametrize("set_name", ["sport", "sport-chain"])
def test_steering_values_have_sources_that_say_what_they_are(set_name):
    text = resources.files("icsus").joinpath("data", f"{set_name}.toml").read_text()
    table = dict(tomllib.loads(text)["steering"])
    sources = table.pop("sources")
    assert set(sources) == set(table)
    known = ("GSX-R", "thesis", "Tesi")
    for name, src in sources.items():
        assert src.startswith(("estimate:", "derived:")) or any(k in src for k in known), name
    # every point of both layouts is in the table
    for lay in st.LAYOUTS:
        mod = importlib.import_module(f"icsus_generated.steering__{lay.replace('-', '_')}")
        assert set(mod.PARAMETER_NAMES) - set(st.SHARED) <= set(table)


@pytest.fixture(scope="module", params=st.LAYOUTS)
def sport(request):
    return st.load_geometry("sport", layout=request.param)


def test_loop_closure_residual_across_the_workspace(sport):
    res = st.analyse(sport, n_phi=9, n_travel=7)
    assert res.residual < 1e-12
    assert np.all(np.isfinite(res.grids["delta"]))
    assert res.static["delta"] == 0.0 or abs(res.static["delta"]) < 1e-14
    # the mirrored rods of the four-rod pairs: length mismatch is zero at the static position
    for k, v in res.grids.items():
        if k.startswith("mismatch["):
            assert abs(v[np.argmin(np.abs(res.travel)), np.argmin(np.abs(res.phi))]) < 1e-12
    # the steer range ends where the wheel stands at the set's lock, at static ride height
    i0 = res.i0
    lock = sport.values["steer_lock"]
    assert res.grids["delta"][i0, 0] == pytest.approx(-lock, abs=1e-12)
    assert res.grids["delta"][i0, -1] == pytest.approx(lock, abs=1e-12)


def test_published_trail_and_caster_at_static(sport):
    """The sport kingpin: GSX-R1000 rake 23.8 deg and trail 96 mm (reference data B)."""
    t = st.Linkage(sport).taylor()
    assert math.degrees(t["caster"]) == pytest.approx(23.8, abs=1e-12)
    assert t["trail"] == pytest.approx(0.096, abs=0.5e-3)
    # closed form of a kingpin through the point kp_offset behind the axle: rho tan(eps) - e/cos(eps)
    v = sport.values
    eps = v["kp_caster"]
    assert t["trail"] == pytest.approx(
        v["rho1"] * math.tan(eps) - v["kp_offset"] / math.cos(eps), abs=1e-13
    )


def _on_pivot_axis(geom: st.SteeringGeometry) -> st.SteeringGeometry:
    """The rod's chassis end on the swingarm pivot axis: a parallelogram with the swingarm."""
    v = geom.values
    return geom.with_values(
        b_x=-v["l1"] * math.cos(v["alpha1"]), b_z=v["l1"] * math.sin(v["alpha1"])
    )


def test_parallelogram_tie_rod_gives_zero_bump_steer_at_all_travel(sport):
    """Straight ahead, a rod between two bodies that turn relative to each other about one axis
    keeps its length if one end is on that axis: the lever joint on the swingarm pivot axis
    (every rod of an arm carrier then rides with the swingarm); on the parallelogram carrier,
    which turns relative to the swingarm about the axle's transverse axis, also the hub
    carrier's joint on that axis."""
    geom = _on_pivot_axis(sport).with_values(steer_lock=10 * DEG)
    if sport.layout == "parallelogram":
        geom = geom.with_values(f_x=0.0, f_z=0.0)
    res = st.analyse(geom, n_phi=3, n_travel=9)
    j0 = int(np.argmin(np.abs(res.phi)))
    assert np.max(np.abs(res.grids["delta"][:, j0])) < 1e-12
    assert np.max(np.abs(res.grids["bump_steer"][:, j0])) < 1e-9
    # ... and the planted error: 10 mm off the axis gives bump steer the check sees
    bad = geom.with_values(b_z=geom.values["b_z"] + 0.01)
    res_bad = st.analyse(bad, n_phi=3, n_travel=9)
    assert np.max(np.abs(res_bad.grids["delta"][:, j0])) > 1e-3
    if sport.layout == "parallelogram":
        bad = geom.with_values(f_z=0.01)
        res_bad = st.analyse(bad, n_phi=3, n_travel=9)
    assert np.max(np.abs(res_bad.grids["delta"][:, j0])) > 1e-3


def _planar(a=0.07, c=0.06, d=0.40, th2=95 * DEG, th4=100 * DEG, z=0.05):
    """A planar single-rod four-bar: vertical handlebar axis and kingpin, both joints at height z."""
    base = st.load_geometry("sport", layout="single-rod")
    geom = base.with_values(
        hb_x=-d,
        hb_z=0.3,
        hb_rake=0.0,
        kp_caster=0.0,
        kp_offset=0.0,
        b_x=-d + a * math.cos(th2),
        b_y=a * math.sin(th2),
        b_z=z,
        f_x=c * math.cos(th4),
        f_y=c * math.sin(th4),
        f_z=z,
    )
    return geom, (a, c, d, th2, th4)


def _freudenstein(a, b, c, d, th2, th4_guess):
    """Textbook four-bar: ground O2 -> O4 along +x of length d; output angle by Freudenstein."""
    # Norton's form with O2 at the origin and O4 at (d, 0): here O2 = (-d, 0), O4 = (0, 0)
    K1, K2, K3 = d / a, d / c, (a * a - b * b + c * c + d * d) / (2 * a * c)
    A = math.cos(th2) - K1 - K2 * math.cos(th2) + K3
    B = -2 * math.sin(th2)
    C = K1 - (K2 + 1) * math.cos(th2) + K3
    roots = [2 * math.atan2(-B + sgn * math.sqrt(B * B - 4 * A * C), 2 * A) for sgn in (1, -1)]
    return min(roots, key=lambda r: abs(math.remainder(r - th4_guess, 2 * math.pi)))


def test_planar_single_rod_is_a_textbook_four_bar():
    geom, (a, c, d, th2, th4) = _planar()
    lk = st.Linkage(geom)
    b = math.dist(
        (-d + a * math.cos(th2), a * math.sin(th2)), (c * math.cos(th4), c * math.sin(th4))
    )
    q = np.zeros(1)
    for phi in np.linspace(0, 30 * DEG, 7):
        q, res = lk.solve(phi, 0.0, q)
        assert res < 1e-12
        th4_now = th4 + q[0]
        textbook = _freudenstein(a, b, c, d, th2 + phi, th4_now)
        assert abs(math.remainder(th4_now - textbook, 2 * math.pi)) < 1e-10
        # textbook velocity ratio w4/w2 = a sin(th3 - th2) / (c sin(th3 - th4)), th3 the coupler
        B = np.array([-d + a * math.cos(th2 + phi), a * math.sin(th2 + phi)])
        F = np.array([c * math.cos(th4_now), c * math.sin(th4_now)])
        th3 = math.atan2(*(F - B)[::-1])
        ratio = a * math.sin(th3 - th2 - phi) / (c * math.sin(th3 - th4_now))
        out = lk.evaluate(q, phi, 0.0)
        assert out["steering_ratio"] == pytest.approx(ratio, rel=1e-10)
        # transmission angle: between coupler and follower, folded to [0, 90] deg
        mu = math.acos(np.dot(B - F, -F) / (np.linalg.norm(B - F) * c))
        assert out["transmission[handlebar-knuckle]"] == pytest.approx(
            math.asin(abs(math.sin(mu))), abs=1e-10
        )


@pytest.mark.parametrize("phi_deg, s_mm", [(0.0, 0.0), (17.0, 31.0), (-24.0, -22.0)])
def test_linearized_ratios_equal_finite_differences(sport, phi_deg, s_mm):
    lk = st.Linkage(sport)
    phi, s = phi_deg * DEG, s_mm * 1e-3
    q, _ = _continued(lk, phi, s)
    out = lk.evaluate(q, phi, s)
    h, hs = 1e-6, 1e-6

    def at(p, ss):
        qq, r = lk.solve(p, ss, q)
        assert r < 1e-12
        return lk.evaluate(qq, p, ss)

    for name, what in (
        ("steering_ratio", "delta"),
        ("dtrail_dphi", "trail"),
        ("dcaster_dphi", "caster"),
    ):
        fd = (at(phi + h, s)[what] - at(phi - h, s)[what]) / (2 * h)
        assert out[name] == pytest.approx(fd, abs=1e-7), name
    for name, what in (("bump_steer", "delta"), ("dtrail_ds", "trail"), ("dcaster_ds", "caster")):
        fd = (at(phi, s + hs)[what] - at(phi, s - hs)[what]) / (2 * hs)
        assert out[name] == pytest.approx(fd, rel=1e-6, abs=1e-7), name
    if phi_deg == 0.0 and s_mm == 0.0:
        taylor = lk.taylor()
        for k in ("steering_ratio", "bump_steer", "dtrail_ds", "dcaster_ds", "trail", "caster"):
            assert taylor[k] == pytest.approx(out[k], rel=1e-12, abs=1e-14), k


def _continued(lk, phi, s, steps=12):
    q = np.zeros(lk.nq)
    for t in np.linspace(0, 1, steps + 1)[1:]:
        q, r = lk.solve(phi * t, s * t, q)
    return q, r


def _up(tilt):
    return np.array([-math.sin(tilt), 0.0, math.cos(tilt)])


def _turn(x, centre, axis, ang):
    return centre + Rotation.from_rotvec(np.asarray(axis) * ang).apply(x - centre)


_EY = np.array([0.0, 1.0, 0.0])


def _independent(v: dict, layout: str, phi: float, s: float, guess) -> dict:
    """Separately written spatial loop: scipy rotations of the raw [steering] points, the hub
    carrier's pitch from its upper link (parallelogram), the slides of a slider pair, solved by
    least_squares on the rod lengths; then delta, caster, trail and the mirrored rods' mismatch
    from the solved points. It shares no code with the package's derivation or solver.

    Long because it is the independent reference, read top to bottom against the package's
    geometry: its local motions (``arm``, ``carrier_of``, ``pose``) close over one configuration,
    and helpers would have to pass that configuration around and scatter the one loop.
    """
    l1, a0 = v["l1"], v["alpha1"]
    a1 = math.asin(math.sin(a0) - s / l1)
    pivot = np.array([-l1 * math.cos(a0), 0.0, l1 * math.sin(a0)])
    axle = np.zeros(3)
    relay, paired, slider = (
        layout != "single-rod",
        layout in ("four-rod", "slider-pair"),
        (layout == "slider-pair"),
    )
    para = layout == "parallelogram"

    def arm(x):
        return _turn(x, pivot, _EY, a1 - a0)

    head = np.array([v["hb_x"], 0.0, v["hb_z"]])
    eps = v["kp_caster"]
    kp = -v["kp_offset"] * np.array([math.cos(eps), 0.0, math.sin(eps)])
    P = {k: np.array([v[k + "_x"], v[k + "_y"], v[k + "_z"]]) for k in "bdef" if k + "_x" in v}
    if paired:
        P.update({k + "m": P[k] * [1, -1, 1] for k in list(P)})
    names = ["psi"] * relay + ["delta"] + ["theta"] * para + ["s1", "s2"] * slider

    def carrier_of(x, theta):  # the hub carrier's motion: joined at the axle to the arm's end
        pitch = theta if para else a1 - a0
        return arm(axle) + Rotation.from_rotvec(_EY * pitch).apply(x - axle)

    def pose(x):
        c = dict(zip(names, x, strict=True))
        theta = c.get("theta", 0.0)
        pts = {"b": _turn(P["b"], head, _up(v["hb_rake"]), phi)}
        if paired:
            pts["bm"] = _turn(P["bm"], head, _up(v["hb_rake"]), phi)
        hub_ang = c["delta"]
        for k in ("f", "fm"):
            if k in P:
                pts[k] = carrier_of(_turn(P[k], kp, _up(eps), hub_ang), theta)
        if relay:
            rl = np.array([v["rl_x"], 0.0, v["rl_z"]])
            for k in ("d", "e", "dm", "em"):
                if k in P:
                    pts[k] = arm(_turn(P[k], rl, _up(v["rl_tilt"]), c["psi"]))
            if slider:  # each mirrored rod's relay ball slides along the rod's static direction
                for k, a, b in (("s1", "bm", "dm"), ("s2", "em", "fm")):
                    pin = (P[b] - P[a]) / np.linalg.norm(P[b] - P[a])
                    moved = arm(_turn(pin, np.zeros(3), _up(v["rl_tilt"]), c["psi"]) + pivot)
                    end = "dm" if k == "s1" else "em"
                    pts[end] = pts[end] + c[k] * (moved - arm(pivot))
        if para:
            pts["up"] = pivot + np.array([v["ua_x"], 0.0, v["ua_z"]])
            pts["uj"] = carrier_of(np.array([v["uj_x"], 0.0, v["uj_z"]]), theta)
            P0 = {"up": pts["up"], "uj": np.array([v["uj_x"], 0.0, v["uj_z"]])}
        else:
            P0 = {}
        return pts, {**P, **P0}, c

    first = [("b", "d"), ("e", "f")] if relay else [("b", "f")]
    closed = list(first) + ([("bm", "dm"), ("em", "fm")] if slider else [])
    closed += [("up", "uj")] if para else []

    def resid(x):
        pts, p0, _ = pose(x)
        return [np.linalg.norm(pts[b] - pts[a]) - np.linalg.norm(p0[b] - p0[a]) for a, b in closed]

    x = least_squares(resid, guess, xtol=1e-15, ftol=1e-15, gtol=1e-15).x
    pts, p0, c = pose(x)
    # kingpin and wheel spin axes from the carrier's pitch, contact below the wheel centre
    pitch = c.get("theta", 0.0) if para else a1 - a0
    k_axis = Rotation.from_rotvec(_EY * pitch).apply(_up(eps))
    spin = Rotation.from_rotvec(_EY * pitch).apply(
        Rotation.from_rotvec(_up(eps) * c["delta"]).apply(_EY)
    )
    centre = carrier_of(_turn(axle, kp, _up(eps), c["delta"]), c.get("theta", 0.0))
    down = np.array([0.0, 0.0, -1.0]) + spin * spin[2]  # the wheel plane's downward direction
    contact = centre + v["rho1"] * down / np.linalg.norm(down)
    k_point = carrier_of(kp, c.get("theta", 0.0))
    ground = k_point + k_axis * (contact[2] - k_point[2]) / k_axis[2]
    forward = np.cross(spin, [0.0, 0.0, 1.0])
    out = {
        "q": x,
        "delta": c["delta"],
        "caster": math.atan2(-k_axis[0], k_axis[2]),
        "trail": float(np.dot(ground - contact, forward / np.linalg.norm(forward))),
        "residual": float(np.max(np.abs(resid(x)))),
    }
    if paired and not slider:
        for a, b, name in (("bm", "dm", "handlebar-relay"), ("em", "fm", "relay-knuckle")):
            out[f"mismatch[{name} (mirrored)]"] = np.linalg.norm(pts[b] - pts[a]) - np.linalg.norm(
                p0[b] - p0[a]
            )
    return out


def _independent_bump_steer(v, layout, phi, s, guess, h=2e-4):
    """d delta / d travel by the five-point central difference of the independent loop."""
    d = {k: _independent(v, layout, phi, s + k * h, guess)["delta"] for k in (-2, -1, 1, 2)}
    return (d[-2] - 8 * d[-1] + 8 * d[1] - d[2]) / (12 * h)


HIDDEN = [(12.0, 0.0), (-21.0, 61.0), (19.0, -35.0), (-7.5, -12.0), (22.0, 79.0)]


@pytest.mark.parametrize("set_name", ["sport", "sport-chain"])
@pytest.mark.parametrize("layout", ["parallelogram", "four-rod", "slider-pair"])
def test_exact_solution_matches_an_independent_spatial_loop(set_name, layout):
    """delta, caster, trail, bump steer and the mirrored rods' mismatch at positions off the
    analysis grid, against the separately written scipy loop, to 1e-9 (bump steer by central
    differences of the independent delta, 1e-8 rad/m)."""
    geom = st.load_geometry(set_name, layout=layout)
    lk = st.Linkage(geom)
    for phi_deg, s_mm in HIDDEN:
        phi, s = phi_deg * DEG, s_mm * 1e-3
        q, r = _continued(lk, phi, s)
        assert r < 1e-12
        ind = _independent(geom.values, layout, phi, s, q * 0.9)
        assert ind["residual"] < 1e-12
        np.testing.assert_allclose(ind["q"], q, atol=1e-9)
        out = lk.evaluate(q, phi, s)
        for k in ("delta", "caster", "trail"):
            assert out[k] == pytest.approx(ind[k], abs=1e-9), k
        for k, val in ind.items():
            if k.startswith("mismatch["):
                assert out[k] == pytest.approx(val, abs=1e-9), k
        bump = _independent_bump_steer(geom.values, layout, phi, s, q)
        assert out["bump_steer"] == pytest.approx(bump, abs=1e-8)


def test_four_rod_mismatch_over_the_grid_is_the_independent_one():
    """The reported largest mismatch is the independent loop's at the grid position named."""
    geom = st.load_geometry("sport", layout="four-rod")
    res = st.analyse(geom, n_phi=9, n_travel=7)
    rec = res.record()
    lk = rec["lock_up"]
    assert rec["mobility"] < 2 and lk["rod"] in (
        "handlebar-relay (mirrored)",
        "relay-knuckle (mirrored)",
    )
    j = int(np.argmin(np.abs(np.degrees(res.phi) - lk["phi_h_deg"])))
    i = int(np.argmin(np.abs(res.travel * 1e3 - lk["travel_mm"])))
    q = np.array([res.grids[n][i, j] for n in ("psi", "delta")])
    ind = _independent(geom.values, "four-rod", res.phi[j], res.travel[i], q)
    assert ind[f"mismatch[{lk['rod']}]"] == pytest.approx(lk["rod_length_mismatch_m"], abs=1e-9)
    assert abs(lk["rod_length_mismatch_m"]) == pytest.approx(rec["rod_length_mismatch_max_m"])
    assert rec["rod_length_mismatch_max_m"] > 0.03  # the thesis's pairs fight by centimetres


def test_tie_rod_force_from_virtual_work_balances_the_handlebar():
    """Single rod: handlebar torque T = f * d(rod length)/d(phi_h) at fixed steer."""
    geom = st.load_geometry("sport", layout="single-rod")
    lk = st.Linkage(geom)
    phi, s = 10 * DEG, 0.02
    q, _ = _continued(lk, phi, s)
    f_per_T = lk.evaluate(q, phi, s)["force[handlebar-knuckle]"]
    h = 1e-6

    def length(p):
        pts = lk.points(q, p, s)
        return np.linalg.norm(pts["f"] - pts["b"])

    dl_dphi = (length(phi + h) - length(phi - h)) / (2 * h)
    # tension f resists lengthening: generalized force on phi_h is -f dl/dphi, balancing T
    assert f_per_T * dl_dphi == pytest.approx(1.0, rel=1e-7)


def test_slider_rods_carry_no_force():
    """Virtual work on a slide: a rod whose ball slides along it can push nothing."""
    geom = st.load_geometry("sport", layout="slider-pair")
    lk = st.Linkage(geom)
    q, _ = _continued(lk, 15 * DEG, 0.03)
    out = lk.evaluate(q, 15 * DEG, 0.03)
    assert (
        out["force[handlebar-relay (mirrored)]"] == 0.0
        or abs(out["force[handlebar-relay (mirrored)]"]) < 1e-12
    )
    assert abs(out["force[relay-knuckle (mirrored)]"]) < 1e-12
    assert abs(out["force[handlebar-relay]"]) > 1.0


def _fd_rank(v, layout, phi, s, q, h=1e-6):
    """Rank of the rods' length Jacobian over (phi_h, a1, q) by central differences of the
    independent loop's point positions (every rod, a pair's second rod too)."""
    lk = st.Linkage(st.load_geometry("sport", layout=layout))

    def lengths(x):
        pts = lk.points(x[2:], x[0], v["l1"] * (math.sin(v["alpha1"]) - math.sin(x[1])))
        return np.array([np.linalg.norm(pts[b] - pts[a]) for _, a, b in lk.mod.CONSTRAINT_RODS])

    x0 = np.r_[phi, math.asin(math.sin(v["alpha1"]) - s / v["l1"]), q]
    J = np.array([(lengths(x0 + h * e) - lengths(x0 - h * e)) / (2 * h) for e in np.eye(len(x0))]).T
    sv = np.linalg.svd(J, compute_uv=False)
    return len(x0) - int(np.sum(sv > 1e-6 * sv.max()))


@pytest.mark.parametrize("layout", st.LAYOUTS)
def test_mobility_is_the_rank_deficiency_of_every_rod_and_the_gruebler_count(layout):
    geom = st.load_geometry("sport", layout=layout)
    res = st.analyse(geom, n_phi=5, n_travel=5)
    rec = res.record()
    lk = st.Linkage(geom)
    for phi_deg, s_mm in ((0.0, 0.0), (14.0, 40.0)):
        q, _ = _continued(lk, phi_deg * DEG, s_mm * 1e-3)
        m, _ = lk.mobility(q, phi_deg * DEG, s_mm * 1e-3)
        assert m == _fd_rank(geom.values, layout, phi_deg * DEG, s_mm * 1e-3, q)
    if layout == "four-rod":  # over-constrained: a structure, one first-order steer at static
        assert rec["gruebler"] == 0 and rec["mobility"] == 0 and rec["mobility_static"] == 1
        assert rec["lock_up"]["rod"].endswith("(mirrored)")
        assert rec["rod_length_mismatch_max_m"] > 0.03
    else:
        assert rec["gruebler"] == 2 and rec["mobility"] == 2 and rec["mobility_grid"] == [2, 2]
        assert rec["lock_up"] is None and rec["rod_length_mismatch_max_m"] == 0.0


def _stated(msg: str, what: str) -> float:
    return float(msg.split(f"{what} ", 1)[1].split()[0])


def test_rod_that_cannot_close_is_refused_in_one_line(capsys):
    geom = st.load_geometry("sport", layout="single-rod").with_values(f_y=0.03)
    with pytest.raises(st.AssemblyError) as err:
        st.analyse(geom, n_phi=13, n_travel=3)
    msg = str(err.value)
    assert "'handlebar-knuckle'" in msg and "handlebar" in msg and "travel" in msg
    assert "closes for handlebar" in msg and "\n" not in msg
    # the range it names assembles, and does not contain the failing position
    phi = _stated(msg, "at handlebar")
    s = _stated(msg, "travel") * 1e-3
    lo, hi = (float(x) for x in msg.split("closes for handlebar ")[1].split()[0].split(".."))
    assert not lo <= phi <= hi
    lk = st.Linkage(geom)
    for edge in (lo, hi):
        q, r = _continued(lk, edge * DEG, s, steps=400)
        assert r < 1e-9, edge
    status = main(["steering", "--layout", "single-rod", "--set", "f_y=0.03"])
    cap = capsys.readouterr()
    assert status == 2 and len(cap.err.splitlines()) == 1 and "Traceback" not in cap.err
    assert "handlebar-knuckle" in cap.err


def test_steer_lock_beyond_the_transmission_angle_limit_is_refused_in_one_line(capsys):
    geom = st.load_geometry("sport", layout="parallelogram")
    with pytest.raises(st.AssemblyError) as err:
        st.analyse(geom, steer_lock=45 * DEG, n_phi=9, n_travel=5)
    msg = str(err.value)
    assert "transmission-angle limit" in msg and "steer_lock 45" in msg and "\n" not in msg
    # the lock it names as admissible is admitted, and the rod's angle there is above the limit
    ok = float(msg.rsplit("lock of about ", 1)[1].split()[0])
    assert 23 < ok < 45
    res = st.analyse(geom, steer_lock=(ok - 1.0) * DEG, n_phi=9, n_travel=5)
    assert min(res.record()["transmission_min_deg"].values()) > st.MIN_TRANSMISSION_DEG
    assert main(["steering", "--steer-lock", "45"]) == 2
    cap = capsys.readouterr()
    assert len(cap.err.splitlines()) == 1 and "transmission-angle limit" in cap.err
    # a lock the linkage cannot reach at all
    assert main(["steering", "--steer-lock", "85"]) == 2
    assert len(capsys.readouterr().err.splitlines()) == 1


def test_cli_json_has_the_static_figures_and_curves(capsys):
    assert main(["steering", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    for key in (
        "loop_closure_residual",
        "steering_ratio",
        "bump_steer_deg_per_10mm",
        "trail_m",
        "caster_deg",
        "caster_range_deg",
        "trail_range_m",
        "bump_steer_peak_deg_per_10mm",
        "bump_steer_peak_straight_ahead_deg_per_10mm",
        "steer_lock_deg",
        "rod_length_mismatch_max_m",
    ):
        assert math.isfinite(rec[key]), key
    assert rec["loop_closure_residual"] < 1e-12
    assert rec["trail_m"] == pytest.approx(0.0962, abs=1e-4)
    assert rec["steer_lock_deg"] == pytest.approx(23.0)
    assert rec["mobility"] == 2
    assert rec["bump_steer_peak_deg_per_10mm"] >= rec["bump_steer_peak_straight_ahead_deg_per_10mm"]
    assert len(rec["curves"]["delta_vs_travel_deg"]) == len(rec["curves"]["travel_m"]) > 10
    assert len(rec["curves"]["steering_ratio_vs_phi_h"]) == len(rec["curves"]["phi_h_deg"]) > 20


@pytest.mark.slow
def test_cli_out_writes_netcdf_json_and_figures(tmp_path, capsys):
    import xarray as xr

    out = tmp_path / "st"
    assert main(["steering", "--quiet", "--out", str(out)]) == 0
    assert capsys.readouterr().out == ""
    for name in ("steering.nc", "steering.json", "steering_linkage.png", "steering_delta.png"):
        assert (out / name).stat().st_size > 0
    with xr.open_dataset(out / "steering.nc") as ds:
        assert ds["delta"].attrs["units"] == "rad" and ds.sizes["phi_h"] >= 25
        rec = json.loads((out / "steering.json").read_text())
        j0 = int(np.argmin(np.abs(ds["phi_h"].values)))
        np.testing.assert_allclose(
            np.degrees(ds["delta"].values[:, j0]), rec["curves"]["delta_vs_travel_deg"]
        )


def test_bad_steering_input_is_one_line(capsys):
    for argv in (
        ["steering", "--set", "kp_caster=5 kg"],
        ["steering", "--set", "no_such_point=1"],
        ["steering", "--steer-lock", "120"],
        ["steering", "--set", "steer_lock=-5 deg"],
        ["steering", "--set", "d2=0.2"],  # a suspension value the linkage does not use
    ):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert len(err.splitlines()) == 1 and "Traceback" not in err, argv


@pytest.fixture(scope="module")
def optimum():
    return st.optimize_bump_steer(st.load_geometry("sport"))


def test_optimizer_minimizes_the_peak_over_the_whole_steer_range(optimum):
    opt = optimum
    assert opt.layout == "parallelogram" and opt.success
    assert opt.improvement > 5.0
    assert opt.ratio == pytest.approx(opt.ratio_target, rel=1.01e-4)  # the default tolerance
    assert opt.stationarity < 1e-6 and opt.primal_infeasibility < 1e-6
    for k, (lo, hi) in opt.boxes.items():
        assert lo - 1e-12 <= opt.design[k] <= hi + 1e-12
    # the peak stated is that of the full analysis grid, over travel x steer
    res = st.analyse(st.load_geometry("sport").with_values(**opt.design))
    assert opt.peak == pytest.approx(res.bump_steer_peak()[0], rel=1e-12)
    # an optimum over the whole steer range: no larger at full lock than straight ahead
    assert opt.peak <= 1.05 * opt.peak_straight
    assert opt.mobility == 2 and res.record()["rod_length_mismatch_max_m"] == 0.0
    assert math.degrees(opt.caster_range) <= 0.5 and opt.trail_range <= 0.005
    # the band is imposed on the NLP's samples; between them the full grid leaves it by little
    lo, hi = opt.ratio_range
    assert (1 - opt.ratio_band - 0.01) * opt.ratio_target <= lo <= hi
    assert hi <= (1 + opt.ratio_band + 0.01) * opt.ratio_target
    assert min(res.record()["transmission_min_deg"].values()) >= st.MIN_TRANSMISSION_DEG - 1e-6


def test_optimizer_says_where_it_sits_on_the_box_and_what_a_larger_box_gives(optimum):
    opt = optimum
    rec = opt.record()
    boxed = [a for a in rec["active_bounds"] if a["kind"] == "box"]
    for a in boxed:  # an active box bound is at the bound
        lo, hi = opt.boxes[a["name"]]
        assert opt.design[a["name"]] == pytest.approx(lo if a["side"] == "lower" else hi, abs=1e-6)
    free = [k for k in opt.design if k not in {a["name"] for a in boxed}]
    for k in free:  # the others are inside
        lo, hi = opt.boxes[k]
        assert lo + 1e-7 < opt.design[k] < hi - 1e-7
    if boxed:
        lb = rec["larger_box"]
        assert lb["box_m"] == pytest.approx(2 * opt.box)
        assert lb["bump_steer_peak_deg_per_10mm"] <= rec["bump_steer_peak_deg_per_10mm"] + 1e-9
        assert "packaging box" in opt.summary()


def test_optimizer_refuses_what_no_placement_of_points_can_give():
    with pytest.raises(ParameterError, match="locks .*mobility 0"):
        st.optimize_bump_steer(st.load_geometry("sport", layout="four-rod"))
    with pytest.raises(ParameterError, match="caster follows the arm"):
        st.optimize_bump_steer(st.load_geometry("sport", layout="relay-rod"))
    with pytest.raises(ParameterError, match="trail changes by 88 mm"):
        st.optimize_bump_steer(st.load_geometry("sport", layout="relay-rod"), caster_bound=0.5)


def _planted(mob=0, mism=41.7, peak_opt=0.3, on_box=True, c_range=(23.8, 23.8), arm=(18.6, 34.0)):
    from icsus.report.steering import SteeringNumbers

    fig = {
        "loop_closure_residual_m": 1e-15,
        "mobility": 2,
        "mobility_static": 2,
        "gruebler": 2,
        "rod_length_mismatch_mm": 0.0,
        "locking_rod": None,
        "steering_ratio": 1.0,
        "steering_ratio_range": [0.9, 1.1],
        "bump_steer_deg_per_10mm": -2.5,
        "peak_bump_steer_deg_per_10mm": 4.4,
        "peak_straight_deg_per_10mm": 3.7,
        "trail_mm": 96.0,
        "trail_range_mm": [95.0, 99.0],
        "caster_range_deg": list(c_range),
        "steer_at_full_droop_deg": 10.0,
        "steer_lock_deg": 23.0,
        "transmission_min_deg": 35.0,
    }
    four = {
        **fig,
        "mobility": mob,
        "mobility_static": 1,
        "gruebler": 0,
        "rod_length_mismatch_mm": mism,
        "locking_rod": "handlebar-relay (mirrored)",
    }
    relay = {**fig, "caster_range_deg": list(arm), "trail_range_mm": [64.0, 152.0]}
    opt = {
        "moved_mm": {"b_x": -80.0, "b_z": -40.0},
        "active_bounds": [
            {"kind": "box", "name": "b_x", "side": "lower", "text": "b_x on its lower box bound"}
        ]
        if on_box
        else [],
        "improvement_factor": 4.4 / peak_opt,
        "bump_steer_peak_deg_per_10mm": peak_opt,
        "bump_steer_peak_straight_ahead_deg_per_10mm": peak_opt * 0.99,
        "steering_ratio": 1.0,
        "steering_ratio_target": 1.0,
        "caster_range_deg": 0.0,
        "trail_range_m": 1e-4,
        "kkt": {"stationarity": 1e-12},
        "larger_box": {"box_m": 0.16, "bump_steer_peak_deg_per_10mm": peak_opt / 2, "gain": -0.5}
        if on_box
        else None,
        "steering_ratio_range": [0.8, 1.2],
        "steering_ratio_band": 0.2,
        "after": fig,
    }
    return SteeringNumbers(
        layouts={"four-rod": four, "parallelogram": fig, "relay-rod": relay}, optimum=opt
    )


def test_report_conclusions_follow_from_the_numbers():
    from icsus.report.steering import conclusions

    text = conclusions(_planted())
    assert "mobility 0" in text[0] and "it locks" in text[0] and "41.7 mm" in text[0]
    assert "handlebar-relay (mirrored)" in text[0]
    assert "23.80-23.80 deg" in text[1] and "above the 0.1 deg" in text[1]
    assert "18.6-34.0 deg" in text[2] and "64-152 mm" in text[2]
    assert "factor 14.7" in text[3] and "b_x on its lower box bound" in text[3]
    assert "packaging box: a box of +-160 mm" in text[3] and "-50%" in text[3]
    assert "still above" in text[4]
    text = conclusions(_planted(mob=2, peak_opt=0.05, on_box=False))
    assert "steers and rides on these points" in text[0] and "locks" not in text[0]
    assert "no bound is active" in text[3] and "packaging box" not in text[3]
    assert "within the acceptable" in text[4]


def _readme_block(command: str) -> list[str]:
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    return readme.split(f"$ {command}\n", 1)[1].split("\n\n", 1)[0].split("```", 1)[0].splitlines()


@pytest.mark.parametrize(
    "argv, command",
    [
        (["steering", "--layout", "four-rod"], "icsus steering --layout four-rod | head -3"),
        (["steering"], "icsus steering | head -9"),
    ],
)
def test_readme_steering_lines_are_what_the_command_prints(capsys, argv, command):
    assert main(argv) == 0
    printed = capsys.readouterr().out.splitlines()
    block = _readme_block(command)
    assert block[1:] == printed[1 : len(block)]
    # the README states the residual's order ("...e-15": its digits are round-off)
    stated = float(block[0].rsplit("residual ", 1)[1].split()[0].replace("...", "1"))
    assert stated < 1e-12 and printed[0].startswith(block[0].rsplit("residual", 1)[0])


@pytest.mark.slow
def test_readme_steering_optimum_is_reproducible(capsys):
    assert main(["steering", "--optimize"]) == 0
    out = capsys.readouterr().out.splitlines()
    printed = [ln for ln in out if "factor" in ln or "packaging" in ln]
    assert printed == _readme_block('icsus steering --optimize | grep -E "factor|packaging"')


def test_json_parameter_file_carries_the_steering_table(tmp_path):
    data = tomllib.loads(resources.files("icsus").joinpath("data", "sport.toml").read_text())
    path = tmp_path / "bike.json"
    path.write_text(json.dumps(data))
    assert st.load_geometry(str(path)).values == st.load_geometry("sport").values
    path.write_text("{")
    with pytest.raises(ParameterError, match="malformed JSON"):
        st.load_geometry(str(path))


def test_report_lays_the_linkage_of_the_set_with_the_same_front_arm():
    from icsus.params import builtin
    from icsus.report.steering import linkage_set

    assert linkage_set(builtin("sport")) == "sport"
    assert linkage_set(builtin("sport-chain")) == "sport-chain"
    assert linkage_set(builtin("sport-chain").with_values(k=1e4)) == "sport-chain"  # same arm
    assert linkage_set(builtin("sport-chain").with_values(l1=0.47)) == "sport"  # no set has it


@pytest.mark.slow
def test_cli_optimize_json_describes_the_optimum_with_its_active_bounds(capsys):
    assert main(["steering", "--optimize", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["layout"] == "parallelogram" and rec["mobility"] == 2
    assert rec["rod_length_mismatch_max_m"] <= 1e-9 and rec["caster_range_deg"] <= 0.5
    assert (
        rec["bump_steer_peak_deg_per_10mm"]
        <= 1.05 * rec["bump_steer_peak_straight_ahead_deg_per_10mm"]
    )
    assert rec["bump_steer_peak_deg_per_10mm"] < rec["start"]["bump_steer_peak_deg_per_10mm"] / 5
    assert rec["active_bounds"] == rec["optimize"]["active_bounds"]
    assert {a["kind"] for a in rec["active_bounds"]} <= {
        "box",
        "ratio",
        "ratio band",
        "caster",
        "trail",
        "transmission",
    }
    assert rec["optimize"]["bump_steer_peak_deg_per_10mm"] == pytest.approx(
        rec["bump_steer_peak_deg_per_10mm"], rel=1e-12
    )
    json.dumps(rec, allow_nan=False)


@pytest.mark.parametrize("layout", st.LAYOUTS)
def test_kutzbach_gruebler_count_equals_coordinates_minus_rods(layout):
    """Two independent counts: bodies and joints (Kutzbach), and the joint coordinates minus
    the rigid rods of the derivation; both in the generated module."""
    from derivation import steering as ds

    g = ds.geometry(ds.LAYOUTS[layout])
    assert ds.gruebler(ds.LAYOUTS[layout]) == len(g.u) + len(g.q) - len(g.every_rod)
    mod = importlib.import_module(f"icsus_generated.steering__{layout.replace('-', '_')}")
    assert mod.GRUEBLER == ds.gruebler(ds.LAYOUTS[layout])
    # a planted error: a slider end counted as a plain ball takes the slider pair's freedom away
    if layout == "slider-pair":
        bodies, joints, idle = ds.bodies_and_joints(ds.LAYOUTS[layout])
        plain = sum(6 - (3 if j.freedoms == 4 else j.freedoms) for j in joints)
        assert 6 * (len(bodies) - 1) - plain - idle == 0


def test_verification_states_the_four_rod_over_constraint():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "generated" / "VERIFICATION.md").read_text()
    section = text.split("## §6's steering (Fig 5.3)", 1)[1].split("\n## ", 1)[0]
    assert "| `four-rod` | 4 | 4 | 0 | 0 |" in section and "**holds**" in section
    for lay in st.LAYOUTS:
        assert f"| `{lay}` |" in section
