"""The built-in ``street`` set: Cossalter's sport-touring machine (Table 7.2) as an own bike whose
derived values are formulas, every value with its source.

Published numbers used (sources in the set's [sources] and the README's "Parameter sets"):
Cossalter, Motorcycle Dynamics, Table 7.2: wheelbase 1.448 m, caster 26.8 deg, 270 kg with rider,
centre of mass 0.688 m ahead of the rear contact and 0.640 m high, rolling radii 0.294 / 0.299 m.
"""

from __future__ import annotations

import math
import tomllib
from importlib import resources

import pytest

from icsus import builtin
from icsus.analysis.checkup import anti_squat, centre_of_mass_height, checkup
from icsus.engine.validity import STROKE_NAMES
from icsus.params import FORK_NAMES, MONOSHOCK_NAMES, PARAMETER_SPECS, geometry_condition


@pytest.fixture(scope="module")
def ps():
    return builtin("street")


def toml():
    text = resources.files("icsus").joinpath("data", "street.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


def test_loads_complete_and_every_value_has_a_source(ps):
    data = toml()
    sources = data.pop("sources")
    assert data.pop("drive") == "chain" and ps.drive == "chain"
    steering = data.pop("steering")  # the linkage, with its own sources
    assert set(steering.pop("sources")) == set(steering)
    derived = data.pop("derived")
    assert set(sources) == set(data) | set(derived) and not set(data) & set(derived)
    # the strokes are optional: a set without them has no stroke check (icsus.engine.validity); a
    # swingarm set has no fork and no monoshock linkage (those are the gsxr1000 set's)
    other = {*STROKE_NAMES, *FORK_NAMES, *MONOSHOCK_NAMES}
    assert set(PARAMETER_SPECS) - other == set(ps) - other
    assert set(ps.formulas) == set(derived)
    known = (
        "Sharp",
        "Cossalter",
        "thesis",
        "Evangelou",
        "Byrnes",
        "standard gravity",
        "Fairley & Griffin",
    )
    for name, src in sources.items():
        assert ps.sources[name] == src, name
        assert src.startswith(("estimate:", "derived:")) or any(k in src for k in known), name
        if src.startswith("derived:"):  # a derived value is written as its formula
            assert name in derived, name


def test_the_whole_machine_is_cossalters(ps):
    total = ps["m"] + ps["m1"] + ps["m2"]
    assert total == pytest.approx(270.0, rel=1e-12)
    assert ps["L1"] + ps["L2"] == pytest.approx(1.448, rel=1e-12)
    assert centre_of_mass_height(ps) == pytest.approx(0.640, rel=1e-12)
    ahead = (ps["m"] * ps["L2"] + ps["m1"] * (ps["L1"] + ps["L2"])) / total
    assert ahead == pytest.approx(0.688, rel=1e-12)
    assert (ps["rho1"], ps["rho2"]) == (0.294, 0.299)


def test_the_steering_linkage_has_cossalters_caster_and_trail(capsys):
    import json

    from icsus.cli import main

    assert main(["steering", "--params", "street", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["caster_deg"] == pytest.approx(26.8, abs=1e-9)
    assert rec["trail_m"] == pytest.approx(0.105, abs=5e-4)


def test_the_formulas_keep_the_machine_when_an_input_changes(ps):
    heavier = ps.with_values(m1=25.0)  # a heavier front wheel: the sprung mass gives it up
    assert heavier["m"] == pytest.approx(270.0 - 25.0 - ps["m2"])
    assert centre_of_mass_height(heavier) == pytest.approx(0.640, rel=1e-12)
    assert abs(geometry_condition(heavier)) < 1e-12  # d1 follows the new L1, L2
    assert heavier["I"] == pytest.approx(0.3657 * heavier["m"] * heavier["L1"] * heavier["L2"])


def test_rates_frequencies_and_anti_squat(ps):
    rate_front = 9000.0 / math.cos(math.radians(26.8)) ** 2  # Sharp's fork spring, Table 7.2 caster
    check = {c.layout: c for c in checkup(ps).layouts}
    conv = check["conventional"]
    assert conv.wheel_rates["front"] == pytest.approx(rate_front, rel=1e-3)
    assert conv.wheel_rates["rear"] == pytest.approx(55000.0 * 0.5**2, rel=1e-12)
    assert check["interconnected"].heave_hz == pytest.approx(1.25, abs=1e-9)
    assert 1.0 <= conv.heave_hz <= 2.0 and conv.pitch_hz < 3.0
    assert 80.0 <= anti_squat(ps) <= 120.0  # the sport-bike range; chain 16/43
    assert 20.0 <= checkup(ps).anti_dive_pct <= 60.0
