"""Tests of the parameter system and the built-in parameter sets."""

from __future__ import annotations

import math
import tomllib
from importlib import resources

import numpy as np
import pint
import pytest

from icsus.engine.validity import STROKE_NAMES
from icsus.errors import ParameterError
from icsus.params import (
    CHECKS,
    FORK_NAMES,
    PARAMETER_SPECS,
    ParameterSet,
    builtin,
    builtin_names,
    geometry_condition,
    load_params,
)

THESIS_NAMES = "m I g L1 L2 H l1 l2 alpha1 alpha2 d1 d2 r1 r2 h2 k c".split()
ICSUS_NAMES = "h1 k1 c1 k2 c2 m1 m2 kt1 kt2 ct1 ct2 rho1 rho2 xp1 zp1 xp2 zp2 Ft2 Fb1 Fb2".split()

# a minimal valid file: every thesis parameter except the defaulted g, r_i, h2
MINIMAL = """
m = 200.0
I = 30.0
L1 = 0.7
L2 = 0.7
H = 0.6
l1 = 0.5
l2 = 0.5
alpha1 = 0.1
alpha2 = 0.2
d1 = 0.1
d2 = 0.1
k = 50000.0
c = 3000.0
"""


def write(tmp_path, text, name="p.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def heave(ps):
    """Heave rate (N/m), damping (N*s/m), frequency (Hz) and damping ratio of the k, c spring."""
    beta1 = ps["d1"] / (ps["l1"] * math.cos(ps["alpha1"]))
    beta2 = ps["d2"] / (ps["l2"] * math.cos(ps["alpha2"]))
    lever = (beta1 + beta2) * (ps["d1"] / ps["r1"] + ps["d2"] / ps["r2"])
    k_h, c_h = ps["k"] * lever, ps["c"] * lever
    return k_h, c_h, math.sqrt(k_h / ps["m"]) / (2 * math.pi), c_h / (2 * math.sqrt(k_h * ps["m"]))


# --- the spec table ---


def test_specs_cover_all_names():
    assert set(THESIS_NAMES + ICSUS_NAMES) <= set(PARAMETER_SPECS)


#: one pint registry for the module (building one takes about a second)
_UNITS = pint.UnitRegistry()


@pytest.mark.parametrize("name", sorted(PARAMETER_SPECS))
def test_spec_is_documented_and_unit_is_si(name):
    spec = PARAMETER_SPECS[name]
    assert spec.name == name
    assert spec.description
    assert spec.check in CHECKS
    q = _UNITS.Quantity(1.0, spec.unit)
    assert q.to_base_units().magnitude == pytest.approx(1.0)  # SI: no scale factor


# --- unit strings ---


def test_unit_strings_converted_to_si(tmp_path):
    path = write(tmp_path, MINIMAL + 'kt1 = "250 N/mm"\nh1 = "12 cm"\n')
    ps = load_params(path, overrides={"alpha1": "12 deg", "m": "0.2 t"})
    assert ps["kt1"] == pytest.approx(250000.0)
    assert ps["alpha1"] == pytest.approx(math.radians(12))
    assert ps["h1"] == pytest.approx(0.12)
    assert ps["m"] == pytest.approx(200.0)
    assert ps["L1"] == 0.7  # bare numbers are SI, untouched


def test_bare_number_angle_is_radians():
    ps = load_params(overrides={"alpha1": 0.3})
    assert ps["alpha1"] == 0.3


# --- errors: each names the key (or the file) ---


def test_malformed_toml_names_file_and_line(tmp_path):
    path = write(tmp_path, "m = 200\nL1 = = 3\n", name="broken.toml")
    with pytest.raises(ParameterError, match=r"broken\.toml.*line 2") as err:
        load_params(path)
    assert "\n" not in str(err.value)


def test_missing_file_names_file(tmp_path):
    with pytest.raises(ParameterError, match="absent.toml"):
        load_params(tmp_path / "absent.toml")


def test_unknown_key_suggests_closest(tmp_path):
    path = write(tmp_path, MINIMAL + "alpha_1 = 0.1\n")
    with pytest.raises(ParameterError, match=r"'alpha_1'.*did you mean 'alpha1'"):
        load_params(path)


def test_unknown_table_rejected(tmp_path):
    path = write(tmp_path, MINIMAL + "[inputs]\nFt2 = 100.0\n")
    with pytest.raises(ParameterError, match=r"\[inputs\]"):
        load_params(path)


def test_source_for_unknown_key(tmp_path):
    path = write(tmp_path, MINIMAL + '[sources]\nmass = "x"\n')
    with pytest.raises(ParameterError, match="'mass'"):
        load_params(path)


def test_source_without_value(tmp_path):
    path = write(tmp_path, MINIMAL + '[sources]\nkt1 = "Sharp"\n')
    with pytest.raises(ParameterError, match="'kt1'"):
        load_params(path)


def test_missing_required_key(tmp_path):
    path = write(tmp_path, MINIMAL.replace("d2 = 0.1\n", ""), name="nod2.toml")
    with pytest.raises(ParameterError, match=r"nod2\.toml.*d2"):
        load_params(path, required=THESIS_NAMES)


def test_required_present_after_defaults(tmp_path):
    ps = load_params(write(tmp_path, MINIMAL), required=THESIS_NAMES)
    assert set(THESIS_NAMES) <= set(ps)


def test_wrong_dimension_names_key_and_both_dimensions(tmp_path):
    path = write(tmp_path, MINIMAL.replace("L1 = 0.7", 'L1 = "5 kg"'))
    with pytest.raises(ParameterError, match=r"L1.*\[mass\].*\[length\]"):
        load_params(path)


def test_unreadable_unit_names_key():
    with pytest.raises(ParameterError, match="k:.*furlongs_per_nothing"):
        load_params(overrides=["k=5 furlongs_per_nothing"])


@pytest.mark.parametrize("text", ["nan", "inf", "-inf"])
def test_nan_and_inf_rejected(tmp_path, text):
    path = write(tmp_path, MINIMAL.replace("H = 0.6", f"H = {text}"))
    with pytest.raises(ParameterError, match=r"\bH\b.*finite"):
        load_params(path)


def test_nan_via_set_rejected():
    with pytest.raises(ParameterError, match=r"\bc\b.*finite"):
        load_params(overrides=["c=nan"])


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("m", 0.0),
        ("m", -1.0),
        ("I", 0.0),
        ("m1", -2.0),
        ("alpha1", math.pi / 2),
        ("alpha2", -1.6),
        ("k", -1.0),
        ("c", -0.1),
        ("kt2", -5.0),
        ("ct1", -5.0),
        ("c2", -5.0),
        ("L1", 0.0),
        ("l2", -0.5),
        ("r1", 0.0),
        ("rho2", 0.0),
        ("d1", 0.0),
        ("H", 0.0),
        ("g", 0.0),
    ],
)
def test_non_physical_value_rejected(name, value):
    with pytest.raises(ParameterError, match=rf"\b{name}\b.*non-physical"):
        load_params(overrides={name: value})


@pytest.mark.parametrize("name", ["h1", "h2", "xp1", "zp1", "xp2", "zp2", "Ft2", "Fb1", "Fb2"])
def test_signed_values_allowed(name):
    assert load_params(overrides={name: -0.25})[name] == -0.25


def test_zero_stiffness_and_angle_allowed():
    ps = load_params(overrides={"k": 0.0, "c": 0.0, "alpha1": 0.0, "alpha2": -0.3})
    assert (ps["k"], ps["c"], ps["alpha1"], ps["alpha2"]) == (0.0, 0.0, 0.0, -0.3)


def test_boolean_value_rejected(tmp_path):
    path = write(tmp_path, MINIMAL.replace("k = 50000.0", "k = true"))
    with pytest.raises(ParameterError, match=r"\bk\b"):
        load_params(path)


@pytest.mark.parametrize("item", ["k", "=5", "k=", "k 5"])
def test_malformed_set_string(item):
    with pytest.raises(ParameterError, match="KEY=VALUE") as err:
        load_params(overrides=[item])
    assert repr(item) in str(err.value)


def test_set_unknown_key():
    with pytest.raises(ParameterError, match=r"'kk'.*did you mean 'k'"):
        load_params(overrides=["kk=5"])


def test_unknown_builtin_lists_available():
    with pytest.raises(ParameterError, match=r"'racing'.*available: .*sport"):
        builtin("racing")


# --- defaults ---


def test_geometric_defaults(tmp_path):
    ps = load_params(write(tmp_path, MINIMAL))
    assert ps["g"] == 9.81
    assert ps["r1"] == pytest.approx(0.5 * math.cos(0.1), rel=1e-15)
    assert ps["r2"] == pytest.approx(0.5 * math.cos(0.2), rel=1e-15)
    assert ps["h1"] == pytest.approx(0.5 * math.sin(0.1), rel=1e-15)
    assert ps["h2"] == pytest.approx(0.5 * math.sin(0.2), rel=1e-15)
    assert ps.sources["h2"] == "default: geometric value l2*sin(alpha2)"
    assert ps.sources["r1"] == "default: geometric value l1*cos(alpha1)"
    assert ps.sources["g"].startswith("default:")


def test_given_values_beat_defaults(tmp_path):
    ps = load_params(write(tmp_path, MINIMAL + "r2 = 0.4\ng = 9.80665\n"))
    assert ps["r2"] == 0.4
    assert ps["g"] == 9.80665
    assert not ps.sources["r2"].startswith("default")


def test_sources_table_is_provenance(tmp_path):
    path = write(tmp_path, MINIMAL + '[sources]\nm = "weighed"\n')
    ps = load_params(path)
    assert ps.sources["m"] == "weighed"
    assert "sources" not in ps
    assert "no source given" in ps.sources["I"]


# --- overrides ---


def test_set_overrides_file(tmp_path):
    path = write(tmp_path, MINIMAL)
    ps = load_params(path, overrides=["k=65 N/mm", "c = 4000", "Ft2=1.2 kN"])
    assert ps["k"] == pytest.approx(65000.0)
    assert ps["c"] == 4000.0
    assert ps["Ft2"] == pytest.approx(1200.0)
    assert ps.sources["k"] == "override"


def test_set_overrides_builtin_and_defaults_follow():
    base = builtin("sport")
    ps = load_params(builtin="sport", overrides={"l2": 0.6})
    assert ps["l2"] == 0.6
    assert ps["r2"] == pytest.approx(0.6 * math.cos(base["alpha2"]))
    assert ps["m"] == base["m"]


def test_file_layers_over_builtin(tmp_path):
    ps = load_params(write(tmp_path, "m = 250.0\n"), builtin="sport")
    assert ps["m"] == 250.0
    assert ps["I"] == builtin("sport")["I"]


# --- ParameterSet ---


def test_vector_order_round_trip():
    ps = builtin("sport")
    names = ["k", "m", "alpha2", "L1", "Ft2"]
    vec = ps.vector(names)
    assert vec.dtype == np.float64
    assert vec.tolist() == [ps[n] for n in names]
    assert dict(zip(names, ps.vector(names), strict=True)) == {n: ps[n] for n in names}
    rebuilt = ParameterSet(dict(zip(list(ps), ps.vector(list(ps)), strict=True)))
    assert dict(rebuilt) == dict(ps)


def test_vector_missing_names():
    ps = load_params(overrides={"m": 1.0})
    with pytest.raises(ParameterError, match="I, k"):
        ps.vector(["m", "I", "k"])


def test_with_values_validates_and_copies():
    ps = builtin("sport")
    other = ps.with_values(k="50 N/mm", alpha2=0.2)
    assert other["k"] == pytest.approx(50000.0)
    assert other["r2"] == pytest.approx(ps["l2"] * math.cos(0.2))  # default re-derived
    assert ps["k"] == 65000.0  # original untouched
    with pytest.raises(ParameterError, match=r"\bm\b.*non-physical"):
        ps.with_values(m=-1.0)
    with pytest.raises(ParameterError, match="'mass'"):
        ps.with_values(mass=1.0)


def test_parameter_set_is_read_only_mapping():
    ps = builtin("sport")
    with pytest.raises(TypeError):
        ps["m"] = 1.0  # type: ignore[index]
    assert list(ps) == [n for n in PARAMETER_SPECS if n in ps]


# --- the built-in sport set ---


def test_builtin_names():
    assert "sport" in builtin_names()


def sport_toml():
    text = (
        resources.files("icsus").joinpath("data").joinpath("sport.toml").read_text(encoding="utf-8")
    )
    return tomllib.loads(text)


def test_sport_loads_complete():
    ps = builtin("sport")
    # the strokes are optional: a set without them has no stroke check (icsus.engine.validity), and so
    # are the fork's keys (a set with a telescopic fork, gsxr1000, has them) and the monoshock
    # linkage's (ms_*: only the monoshock models use them)
    optional = (
        set(STROKE_NAMES) | set(FORK_NAMES) | {n for n in PARAMETER_SPECS if n.startswith("ms_")}
    )
    assert set(PARAMETER_SPECS) - optional == set(ps) - optional
    load_params(builtin="sport", required=THESIS_NAMES + ICSUS_NAMES)


def test_sport_every_value_has_a_source():
    data = sport_toml()
    sources = data.pop("sources")
    data.pop("steering")  # the linkage table has its own sources (tests/test_steering.py)
    derived = data.pop("derived")  # values computed by formula: sourced as the others
    assert set(sources) == set(data) | set(derived)
    assert not set(data) & set(derived)
    for name, src in sources.items():
        assert src.strip(), name
    ps = builtin("sport")
    for name in ps:
        assert ps.sources[name] == sources.get(name, ps.sources[name]), name
        assert ps.sources[name] != "unspecified" and "no source given" not in ps.sources[name]


def test_sport_estimates_say_so():
    # a value that is not from a listed source must be marked as an estimate or derivation
    known = ("Sharp", "GSX-R", "Cossalter", "thesis", "standard gravity", "Fairley & Griffin")
    for name, src in sport_toml()["sources"].items():
        assert src.startswith(("estimate:", "derived:")) or any(k in src for k in known), name


def test_sport_pitch_free_static_equilibrium():
    assert abs(geometry_condition(builtin("sport"))) < 1e-12


def test_geometry_condition_detects_violation():
    ps = builtin("sport").with_values(d2=0.15)
    assert geometry_condition(ps) > 1e-3


def test_sport_heave_in_comfort_band():
    _, _, freq, zeta = heave(builtin("sport"))
    assert 1.0 <= freq <= 1.5
    assert 0.25 <= zeta <= 0.35


def test_sport_geometry_consistent():
    ps = builtin("sport")
    a1, a2 = ps["alpha1"], ps["alpha2"]
    assert ps["L1"] + ps["L2"] == pytest.approx(1.405)  # GSX-R1000 wheelbase
    assert ps["r1"] == pytest.approx(ps["l1"] * math.cos(a1), rel=1e-12)
    assert ps["r2"] == pytest.approx(ps["l2"] * math.cos(a2), rel=1e-12)
    assert ps["xp1"] == pytest.approx(ps["L1"] - ps["r1"], abs=1e-12)
    assert ps["xp2"] == pytest.approx(-ps["L2"] + ps["r2"], abs=1e-12)
    assert ps["zp1"] == pytest.approx(-ps["H"] + ps["rho1"] + ps["l1"] * math.sin(a1), abs=1e-12)
    assert ps["zp2"] == pytest.approx(-ps["H"] + ps["rho2"] + ps["l2"] * math.sin(a2), abs=1e-12)
    # h_i: arm of the contact's horizontal force about the pivot = pivot height above the ground
    assert ps["h1"] == pytest.approx(ps["zp1"] + ps["H"], abs=1e-12)
    assert ps["h2"] == pytest.approx(ps["zp2"] + ps["H"], abs=1e-12)
    # sprung plus unsprung = GSX-R1000 ready to ride (205 kg) + thesis rider (72 kg)
    assert ps["m"] + ps["m1"] + ps["m2"] == pytest.approx(277.0)


def test_sport_conventional_wheel_rates_match_sharp():
    ps = builtin("sport")
    ratio1 = (ps["d1"] / ps["r1"]) ** 2  # beta_i = d_i/r_i with the geometric r_i
    ratio2 = (ps["d2"] / ps["r2"]) ** 2
    # Sharp (1994): Ksf 9000 N/m, Csf 550 N*s/m, Ksr 25700 N/m, Csr 1100 N*s/m
    assert ps["k1"] * ratio1 == pytest.approx(9000.0, rel=2e-3)
    assert ps["c1"] * ratio1 == pytest.approx(550.0, rel=2e-3)
    assert ps["k2"] * ratio2 == pytest.approx(25700.0, rel=2e-3)
    assert ps["c2"] * ratio2 == pytest.approx(1100.0, rel=2e-3)


def test_parameter_metadata_is_the_derivation_symbol_table():
    """Descriptions and units of icsus.params come from derivation/symbols.py (generated), so
    the two tables cannot drift: every spec equals its symbol, and pint reads every unit as the
    symbol's dimension."""
    import pint

    from derivation.symbols import TABLE
    from icsus.params import PARAMETER_SPECS

    ureg = pint.UnitRegistry()
    for name, spec in PARAMETER_SPECS.items():
        sym = TABLE[name]
        assert sym.kind == spec.kind, name
        assert spec.description == sym.description, name
        assert ureg.Quantity(1.0, spec.unit).to(sym.unit_str.replace("^", "**")).magnitude == 1.0


# --- the unit registry's cache ---


def _fresh_registry(monkeypatch, cache_home):
    from icsus import quantity

    monkeypatch.setenv("XDG_CACHE_HOME", str(cache_home))
    monkeypatch.setattr(quantity, "_UREG", None)
    return quantity.registry(), quantity.units_cache()


def test_unit_registry_is_cached_outside_the_checkout_and_trusted_for_nothing(
    monkeypatch, tmp_path
):
    """pint keeps the parsed registry in the user cache (a second start reads it); a damaged
    cache file is removed and the registry parsed again; a file where the cache folder goes is
    left alone. The units are right every time."""
    ureg, folder = _fresh_registry(monkeypatch, tmp_path / "a")
    assert folder.parent == tmp_path / "a" / "icsus" and any(folder.glob("*.pickle"))
    assert ureg("50 N/mm").to("N/m").magnitude == pytest.approx(50e3)
    for f in folder.glob("*.pickle"):
        f.write_bytes(b"damaged")
    ureg, folder = _fresh_registry(monkeypatch, tmp_path / "a")
    assert not folder.exists()  # removed: the next start writes it again
    assert ureg("50 N/mm").to("N/m").magnitude == pytest.approx(50e3)
    ureg, folder = _fresh_registry(monkeypatch, tmp_path / "a")
    assert any(folder.glob("*.pickle"))
    (tmp_path / "b").write_text("a file, not a folder")
    ureg, folder = _fresh_registry(monkeypatch, tmp_path / "b")
    assert (tmp_path / "b").read_text() == "a file, not a folder"
    assert ureg("3 kg").to("g").magnitude == pytest.approx(3000.0)
