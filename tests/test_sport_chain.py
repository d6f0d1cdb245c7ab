"""The built-in `sport-chain` set: its provenance, wheel rates, anti-squat, anti-dive and modes.

Published numbers used (sources in the set's [sources] and the README's "Parameter sets"):
GSX-R1000 rear unit spring 55000 N/m (Evangelou 2004, §9.1) and rake 23.8 deg; a 2:1 rear linkage
(Byrnes, Promecha notes, 2004 YZF-R1); Sharp (1994) fork spring 9000 N/m and his machine's masses,
inertias and centres of mass; a 530 chain has a 5/8 in pitch.
"""

from __future__ import annotations

import math
import tomllib
from importlib import resources

import pytest
import sympy as sp

from derivation import chain_drive
from derivation.symbols import S
from icsus.analysis.checkup import anti_dive, centre_of_mass_height, checkup
from icsus.engine.validity import STROKE_NAMES
from icsus.params import FORK_NAMES, MONOSHOCK_NAMES, PARAMETER_SPECS, builtin

NAME = "sport-chain"
PITCH_530 = 0.015875  # 5/8 in


def toml() -> dict:
    text = resources.files("icsus").joinpath("data", f"{NAME}.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


@pytest.fixture(scope="module")
def ps():
    return builtin(NAME)


@pytest.fixture(scope="module")
def check(ps):
    return {c.layout: c for c in checkup(ps).layouts}


def test_loads_complete_and_every_value_has_a_source(ps):
    data = toml()
    sources = data.pop("sources")
    assert data.pop("drive") == "chain" and ps.drive == "chain"
    data.pop("steering")  # the linkage table has its own sources (tests/test_steering.py)
    derived = data.pop("derived")  # values computed by formula: sourced as the others
    assert set(sources) == set(data) | set(derived) and not set(data) & set(derived)
    assert set(ps.formulas) == set(derived)
    # the strokes are optional: a set without them has no stroke check (icsus.engine.validity); a
    # swingarm set has no fork and no monoshock linkage (those are the gsxr1000 set's)
    other = {*STROKE_NAMES, *FORK_NAMES, *MONOSHOCK_NAMES}
    assert set(PARAMETER_SPECS) - other == set(ps) - other
    known = (
        "Sharp",
        "GSX-R",
        "Cossalter",
        "thesis",
        "Evangelou",
        "Byrnes",
        "standard gravity",
        "Fairley & Griffin",
    )
    for name, src in sources.items():
        assert ps.sources[name] == src, name
        assert src.startswith(("estimate:", "derived:", "as sport:")) or any(
            k in src for k in known
        ), name
        if src.startswith("as sport:"):  # a value taken over from sport must be sport's value
            assert ps[name] == builtin("sport")[name], name


def test_wheel_rates_are_spring_rates_times_motion_ratio_squared(ps):
    mr1, mr2 = ps["d1"] / ps["r1"], ps["d2"] / ps["r2"]
    assert mr2 == pytest.approx(0.5, rel=1e-12)  # 2:1 linkage
    assert ps["k2"] == 55000.0  # GSX-R1000 rear unit spring
    assert ps["k2"] * mr2**2 == pytest.approx(13750.0, rel=1e-12)
    fork = 9000.0 / math.cos(math.radians(23.8)) ** 2  # Sharp's fork spring through the rake
    assert ps["k1"] * mr1**2 == pytest.approx(fork, rel=1e-3)
    # the checkup's wheel rates (from the linearized model) are the same numbers
    rates = {c.layout: c.wheel_rates for c in checkup(ps).layouts}["conventional"]
    assert rates["front"] == pytest.approx(ps["k1"] * mr1**2, rel=1e-9)
    assert rates["rear"] == pytest.approx(ps["k2"] * mr2**2, rel=1e-9)


def test_pitch_inertia_follows_sharps_dynamic_index(ps):
    # Sharp (1994): main frame, rider upper body, front steer body: mass, Iy, x from the rear axle, z
    bodies = [(209.6, 34.1, 0.680, 0.532), (44.5, 2.1, 0.600, 1.190), (13.1, 1.2, 1.165, 0.869)]
    mass = sum(b[0] for b in bodies)
    x = sum(b[0] * b[2] for b in bodies) / mass
    z = sum(b[0] * b[3] for b in bodies) / mass
    inertia = sum(b[1] + b[0] * ((b[2] - x) ** 2 + (b[3] - z) ** 2) for b in bodies)
    index = inertia / (mass * (1.539 - x) * x)
    assert index == pytest.approx(0.3657, abs=1e-4)
    assert ps["I"] == pytest.approx(index * ps["m"] * ps["L1"] * ps["L2"], rel=2e-3)


def sprocket_radius(teeth: int) -> float:
    return PITCH_530 / (2.0 * math.sin(math.pi / teeth))


def test_chain_anti_squat_in_the_sport_bike_range(ps):
    names = ("r2", "h2", "rho2", "xs2", "zs2", "rs1", "rs2", "H", "L1", "L2", "m", "m1", "m2")
    names += ("rho1",)
    f = sp.lambdify([getattr(S, n) for n in names], chain_drive.anti_squat(), "math")
    # 17/42 sprockets on a 530 chain
    assert ps["rs1"] == pytest.approx(sprocket_radius(17), rel=1e-12)
    assert ps["rs2"] == pytest.approx(sprocket_radius(42), rel=1e-12)
    chain = 100.0 * f(*(ps[n] for n in names))
    assert chain == pytest.approx(115.1, abs=0.05)  # the whole machine's centre of mass
    assert 80.0 <= chain <= 120.0
    assert checkup(ps).anti_squat_pct == pytest.approx(chain, rel=1e-12)  # params check's
    hg = (ps["m"] * ps["H"] + ps["m1"] * ps["rho1"] + ps["m2"] * ps["rho2"]) / (
        ps["m"] + ps["m1"] + ps["m2"]
    )
    assert centre_of_mass_height(ps) == pytest.approx(hg, rel=1e-15)
    assert hg == pytest.approx(0.640, abs=5e-4)  # Cossalter Table 7.2's 0.640 m with rider
    shaft = 100.0 * ps["h2"] * (ps["L1"] + ps["L2"]) / (hg * ps["r2"])
    assert shaft == pytest.approx(159.7, abs=0.05)  # the same rear with the thesis's shaft drive


def test_anti_dive_from_the_low_front_pivot(ps):
    assert ps["h1"] == pytest.approx(ps["rho1"] + ps["l1"] * math.sin(ps["alpha1"]), rel=1e-12)
    assert ps["alpha1"] < 0  # the pivot sits below the axle
    assert 20.0 <= anti_dive(ps) <= 60.0
    assert anti_dive(ps) == pytest.approx(56.8, abs=0.05)
    assert anti_dive(builtin("sport")) > 150.0  # the set it improves on


def test_conventional_bounce_and_pitch(ps, check):
    conv = check["conventional"]
    assert 1.5 <= conv.heave_hz <= 2.5
    assert 1.5 <= conv.pitch_hz <= 2.8
    assert (
        conv.pitch_hz
        < 0.8 * {c.layout: c for c in checkup(builtin("sport")).layouts}["conventional"].pitch_hz
    )
    # why pitch cannot reach 2.5 Hz with bounce above 1.5 Hz: with uncoupled ends the ratio is
    # sqrt(m L1 L2 / I) (1.65 here) and the front-rear coupling only spreads the two modes apart
    floor = math.sqrt(ps["m"] * ps["L1"] * ps["L2"] / ps["I"])
    assert floor == pytest.approx(1.65, abs=0.01)
    assert floor <= conv.pitch_hz / conv.heave_hz <= 1.05 * floor


def test_interconnected_and_hybrid_fitted_to_the_same_bike(ps, check):
    cu = checkup(ps)
    assert cu.balanced and cu.residual_moment_Nm == pytest.approx(0.0, abs=1e-9)
    inter, hyb, conv = check["interconnected"], check["hybrid"], check["conventional"]
    assert inter.problem is None and 1.0 <= inter.heave_hz <= 1.5  # thesis comfort band
    assert inter.pitch_hz == 0.0  # the interconnection's rigid pitch mode
    # hybrid: the interconnection adds heave stiffness only (37 % of it), no pitch stiffness
    lever = (ps["d1"] / ps["r1"] + ps["d2"] / ps["r2"]) ** 2
    share = (
        ps["k"] * lever / (ps["k"] * lever + conv.wheel_rates["front"] + conv.wheel_rates["rear"])
    )
    assert share == pytest.approx(0.365, abs=0.005)
    assert hyb.heave_hz > conv.heave_hz
    assert hyb.pitch_hz == pytest.approx(conv.pitch_hz, rel=2e-3)


def test_steering_linkage_closes_on_the_lower_front_arm():
    """sport's linkage with its bracket moved down with the arm closes over the whole travel and
    lock range (sport's own table, laid on this arm, does not) at a steering ratio near 1."""
    from icsus.analysis import steering as st
    from icsus.errors import IcsusError

    res = st.analyse(st.load_geometry(NAME, layout="four-rod"))
    assert res.static["steering_ratio"] == pytest.approx(1.0, abs=0.01)
    with pytest.raises(IcsusError, match="cannot close the loop"):
        st.analyse(st.load_geometry("sport", layout="four-rod", suspension=builtin(NAME)))
