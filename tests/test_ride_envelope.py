"""Tyre enveloping, band convergence of every reported figure, ISO 2631-1 in full, and the
time method against the spectral one with the contact-patch filter on."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from scipy import integrate

import icsus
from icsus.analysis.linear import linearize
from icsus.analysis.ride import RIDE_QUANTITIES, ride_spectral, ride_time, road_response
from icsus.errors import IcsusError, ManeuverError, ParameterError
from icsus.inputs import comfort, road
from icsus.inputs.maneuvers import Road

LAYOUTS = ("interconnected", "conventional", "hybrid")


# --- the contact-patch filter: one moving average, its gain in the spectral method ---


@pytest.mark.parametrize("n", [0.3, 2.0, 7.5, 13.0])
def test_moving_average_of_a_sinusoid_is_the_sinc_gain(n):
    """The time method's average of the profile and the spectral method's gain are one filter."""
    L = 0.1
    x = np.arange(0.0, 20.0, 0.004)
    z = np.cos(2 * np.pi * n * x + 0.3)
    # the average written out: the mean of the sinusoid over [x - L/2, x + L/2]
    want = (
        np.sin(2 * np.pi * n * (x + L / 2) + 0.3) - np.sin(2 * np.pi * n * (x - L / 2) + 0.3)
    ) / (2 * np.pi * n * L)
    inner = (x > L) & (x < x[-1] - L)
    got = road.envelope(x, z, L)
    assert np.max(np.abs(got[inner] - want[inner])) < 1e-5  # the spline between samples
    gain = float(road.envelope_gain(n, L))
    assert gain == pytest.approx(math.sin(math.pi * n * L) / (math.pi * n * L), rel=1e-12)
    assert np.max(np.abs(got[inner] - gain * z[inner])) < 1e-5
    assert np.array_equal(road.envelope(x, z, 0.0), z)  # point contact


def test_patch_lengths_are_validated_in_one_line_naming_the_key(capsys):
    from icsus.cli import main

    with pytest.raises(ParameterError, match="patch2"):
        icsus.builtin("sport").with_values(patch2=-0.01)
    assert main(["ride", "--model", "hybrid", "--set", "patch1=-0.05"]) == 2
    err = capsys.readouterr().err
    assert "patch1" in err and err.count("\n") == 1
    with pytest.raises(ManeuverError, match="patch_m must be >= 0"):
        road.envelope_gain(1.0, -0.1)
    assert road.patch_lengths({}) == (0.0, 0.0)  # a set without the keys: point contact
    assert road.patch_lengths(icsus.builtin("sport")) == (0.10, 0.10)


def test_road_response_is_the_frf_road_input_times_each_tyres_gain():
    ps = icsus.builtin("sport")
    m = icsus.model("conventional", wheels="tyred")
    ss = linearize(m, ps)
    f = np.geomspace(0.5, 80.0, 50)
    point = ps.with_values(patch1=0.0, patch2=0.0)
    ref = icsus.frf(ss, point, ["road"], ["R1", "R2"], f, v=20.0)
    got = road_response(ss, point, f, 20.0, ["R1", "R2"])
    for o in ("R1", "R2"):
        np.testing.assert_allclose(got[o], ref(o, "road"), rtol=1e-12, atol=1e-12)
    # front patch only: the front wheel's share is scaled by sinc(n L), the rear's untouched
    front = road_response(ss, ps.with_values(patch2=0.0), f, 20.0, ["R1"])["R1"]
    parts = icsus.frf(ss, point, ["zr1", "zr2"], ["R1"], f)
    g = np.sinc(f / 20.0 * 0.1)
    want = parts("R1", "zr1") * g + parts("R1", "zr2") * np.exp(-2j * np.pi * f * 1.405 / 20.0)
    np.testing.assert_allclose(front, want, rtol=1e-12)


# --- figures that converge, or are not reported ---


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("params", ["sport", "sport-chain"])
def test_every_default_figure_moves_less_than_1_percent_from_80_to_300_hz(layout, params):
    ps = icsus.builtin(params)
    a = ride_spectral(layout, ps, "C", 20.0, band=(0.5, 80.0))
    b = ride_spectral(layout, ps, "C", 20.0, band=(0.5, 300.0))
    assert a.model.endswith("tyred wheels)") and a.refused == {} and b.refused == {}
    for k, v in a.rms.items():
        if v > 1e-9:  # interconnected fore-aft: round-off on both bands
            assert abs(b.rms[k] / v - 1) < 0.01, (k, v, b.rms[k])
    assert a.to_dict()["refused"] == {}


@pytest.mark.parametrize("layout", LAYOUTS)
def test_rigid_wheel_accelerations_are_refused_in_one_line(layout, capsys):
    from icsus.cli import main

    res = ride_spectral(icsus.model(layout), icsus.builtin("sport"), "C", 20.0)
    for k in ("cg_accel", "seat_accel"):
        assert (
            math.isnan(res.rms[k])
            and "a rigid wheel passes the road's acceleration" in res.refused[k]
        )
    assert main(["ride", "--model", layout, "--wheels", "rigid"]) == 0
    out = capsys.readouterr().out
    line = [ln for ln in out.splitlines() if ln.startswith("  refused: ") and "cg_accel" in ln]
    assert len(line) == 1 and "not converged" in line[0]
    assert re.search(r"cg_accel\s+refused m/s\^2", out)
    assert main(["ride", "--model", layout, "--wheels", "rigid", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["rms"]["cg_accel"] is None and "cg_accel" in data["refused"]


def _dlc(ps, band, layout="conventional"):
    """The front DLC by Simpson in ln f on a fine log grid, any band (beyond the time method's)."""
    m = icsus.model(layout, wheels="tyred")
    ss = linearize(m, ps)
    f = np.geomspace(*band, 200_001)
    h = road_response(ss, ps, f, 20.0, ["R1"])["R1"]
    gz = 256e-6 * (f / 20.0 / 0.1) ** -2 / 20.0  # class C, written out
    r1 = icsus.equilibrium(m, ps).statics["R1_static"]
    return math.sqrt(integrate.simpson(np.abs(h) ** 2 * gz * f, x=np.log(f))) / r1


def test_the_contact_patch_is_what_makes_the_tyre_damper_converge():
    """Point contact: the tyre damper ct sees the white ISO 8608 road velocity, and the DLC grows
    with the band edge without end (the issue's 0.369 / 0.390 / 0.525 at 80 Hz / 500 Hz / 5 kHz
    on the earlier sets); through a 0.1 m contact patch it settles within 1 % by 80 Hz."""
    ps = icsus.builtin("sport")
    point = ps.with_values(patch1=0.0, patch2=0.0)
    p = [_dlc(point, (0.5, hi)) for hi in (80.0, 500.0, 5000.0)]
    assert p[1] > 1.02 * p[0] and p[2] > 1.2 * p[0]  # it keeps growing
    e = [_dlc(ps, (0.5, hi)) for hi in (80.0, 500.0, 5000.0)]
    assert abs(e[2] / e[0] - 1) < 0.01 and abs(e[1] / e[0] - 1) < 0.01
    res = ride_spectral("conventional", point, "C", 20.0)
    assert "R1_dlc" in res.refused and "point contact" in res.refused["R1_dlc"]


# --- ISO 2631-1 in full ---


def test_a_v_is_the_vector_sum_with_the_comfort_factors_and_reads_as_annex_c():
    res = ride_spectral("hybrid", icsus.builtin("sport"), "C", 20.0)
    want = math.hypot(res.rms["seat_wk_accel"], res.rms["seat_wd_accel_x"])  # kx = kz = 1
    assert res.rms["a_v"] == pytest.approx(want, rel=1e-14)
    assert comfort.COMFORT_K == {"x": 1.0, "y": 1.0, "z": 1.0}
    assert res.comfort == comfort.comfort_label(want)
    assert comfort.vector_sum(0.3, 0.4, 1.2) == pytest.approx(1.3, rel=1e-14)
    assert comfort.comfort_label(0.2) == "not uncomfortable"
    assert comfort.comfort_label(0.9) == "fairly uncomfortable to uncomfortable"
    with pytest.raises(IcsusError, match="awx"):
        comfort.vector_sum(-1.0)


def test_crest_factor_running_rms_and_mtvv_closed_forms():
    fs = 1000.0
    t = np.arange(0, 10, 1 / fs)
    sine = np.sin(2 * np.pi * 5 * t)
    assert comfort.crest_factor(sine) == pytest.approx(math.sqrt(2), rel=1e-6)
    assert comfort.mtvv(sine, fs) == pytest.approx(1 / math.sqrt(2), rel=1e-9)
    # a 1 s burst of amplitude 4 on a unit sine: the 1 s running RMS peaks at the burst's RMS
    burst = sine.copy()
    burst[3000:4000] *= 4
    assert comfort.mtvv(burst, fs) == pytest.approx(4 / math.sqrt(2), rel=1e-6)
    r = comfort.running_rms(burst, fs)
    assert r.size == t.size - 999 and r[0] == pytest.approx(1 / math.sqrt(2), rel=1e-6)
    with pytest.raises(IcsusError, match="all-zero"):
        comfort.crest_factor(np.zeros(5))


# --- the time method with the filter on ---


def _harmonic_series(
    ps, m, seeds, t, quantities, *, duration, v=20.0, band=(0.5, 80.0), dx=0.025, cls="C"
):
    """The exact steady response to the road ``ride_time`` builds for each of ``seeds``: its
    harmonics through the frequency response, summed in closed form (no integrator, no spline).

    Returns ``(series, expected)``: ``series[k]`` has one column per seed; ``expected[k]`` is the
    phase average of the mean square's root (the same for every seed: the amplitudes are).
    The seeds share the frequency grid, so the response and the phasors at ``t`` are computed
    once and the seeds' sums are one matrix product.
    """
    from icsus.analysis import ride as R

    ss = linearize(m, ps)
    wb = ps["L1"] + ps["L2"]
    pad = max(road.patch_lengths(ps))
    length = v * duration + wb + 1.0 + pad
    harmonics = [
        road.iso8608_harmonics(cls, length, dx, seed=s, n_min=band[0] / v, n_max=band[1] / v)
        for s in seeds
    ]
    n, a = harmonics[0][:2]
    assert all(np.array_equal(h[0], n) and np.array_equal(h[1], a) for h in harmonics)
    q = R._quantities(road_response(ss, ps, n * v, v), ps, R._static_loads(ss))
    e = np.exp(1j * (2 * np.pi * np.outer(t, n * v) + 2 * np.pi * n * (pad / 2 + wb)))
    c = a[:, None] * np.exp(1j * np.stack([h[2] for h in harmonics], axis=1))
    series = {k: np.real(e @ (c * q[k][:, None])) for k in quantities}
    expected = {k: math.sqrt(float(np.sum(np.abs(q[k]) ** 2 * a**2 / 2))) for k in quantities}
    return series, expected


_PLAIN = ("cg_accel", "seat_accel", "seat_accel_x", "travel1", "travel2")


@pytest.mark.slow
def test_time_method_is_the_exact_harmonic_response_and_unbiased():
    """Where the last review's +0.2 to +1.2 % came from: not the method. A simulated seed equals the
    exact steady response to its road harmonics to 1e-4 (integrator, spline road, contact-patch
    average, discarded start); the phase average of that response is the spectral integral to
    1e-4 (synthesis grid, band edge); what is left is the scatter of the seeds, whose mean over
    many seeds meets the spectral figure within its standard error."""
    from icsus.analysis import ride as R
    from icsus.engine.simulate import simulate
    from icsus.params import linear_idealization

    # a harmonic response is the linear model's: the linear idealization (sport's stops and
    # rebound damping make the response nonlinear) on a class B road (on class C the unilateral
    # tyres of the tyred hybrid lift off, 57 and 204 of the 20 000 samples)
    ps = linear_idealization(icsus.builtin("sport"))
    m = icsus.model("hybrid", wheels="tyred")
    spec = ride_spectral(m, ps, "B", 20.0)
    duration, discard = 20.0, 5.0
    man = Road(cls="B", v=20.0, seed=3, dx=0.025, n_min=0.025, n_max=4.0)
    res = simulate(m, ps, man, duration=duration, dt=1e-3)
    assert min(res["R1"].min(), res["R2"].min()) > 0.0  # both wheels loaded throughout
    keep = res.t >= discard - 1e-9
    t = res.t[keep]
    series, expected = _harmonic_series(ps, m, [3], t, _PLAIN, duration=duration, cls="B")
    series = {k: v[:, 0] for k, v in series.items()}
    sim = {
        "cg_accel": res["yddot"][keep],
        "travel1": res["Dh1"][keep],
        "travel2": res["Dh2"][keep],
    }
    for k, s in sim.items():
        scale = math.sqrt(np.mean(series[k] ** 2))
        assert np.max(np.abs(s - series[k])) < 1e-3 * scale, k
        assert math.sqrt(np.mean(s**2)) == pytest.approx(scale, rel=1e-4), k
    for k in _PLAIN:
        assert expected[k] == pytest.approx(spec.rms[k], rel=1e-4), k
    # the seed scatter: 120 seeds of the exact response, mean against the spectral figure
    s, _ = _harmonic_series(ps, m, range(120), t[::4], _PLAIN, duration=duration, cls="B")
    rms = {k: np.sqrt(np.mean(s[k] ** 2, axis=0)) for k in _PLAIN}
    for k in _PLAIN:
        x = np.array(rms[k])
        se = x.std(ddof=1) / math.sqrt(x.size)
        assert abs(x.mean() - spec.rms[k]) <= 2.5 * se, (k, x.mean(), spec.rms[k], se)
        # the method's bias (its phase average against the integral) is below the standard error
        # of even a 12-seed mean, whose scatter the last review read as a bias
        se12 = x[:12].std(ddof=1) / math.sqrt(12)
        assert abs(expected[k] - spec.rms[k]) <= 0.01 * se12, k
    # the planted fault is caught: a start transient kept (discard 0) biases the first seconds
    first = R.ride_time(m, ps, "C", 20.0, seeds=(3,), duration=6.0, discard=0.0)
    kept = R.ride_time(m, ps, "C", 20.0, seeds=(3,), duration=6.0, discard=3.0)
    assert first.rms["seat_wk_accel"] != kept.rms["seat_wk_accel"]


@pytest.mark.slow
def test_time_method_reports_iso_figures_and_lift_fraction(capsys):
    ps = icsus.builtin("sport")
    tim = ride_time("hybrid", ps, "D", 20.0, seeds=(0, 1), duration=12.0)
    assert 0.0 < tim.lift_fraction["2"] < 0.2 and tim.crest_factor > 2.0
    assert tim.mtvv >= tim.rms["seat_wk_accel"]
    # the tyre is unilateral: the lifted wheel is counted in lift_fraction, no load below zero
    assert "negative_wheel_load" not in [w.kind for w in tim.warnings]
    d = tim.to_dict()
    assert {"a_v", "crest_factor", "mtvv", "lift_fraction"} <= set(d)
    assert d["a_v"] == pytest.approx(np.mean([0]) + d["rms"]["a_v"])
    for k in RIDE_QUANTITIES:
        assert k in d["rms"]
