"""Road inputs: ISO 8608 PSD and profiles, wheel-time signals, half-sine bump."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy import signal

from icsus.errors import IcsusError
from icsus.inputs.road import (
    ISO8608_CLASSES,
    RoadInput,
    bump_input,
    half_sine_bump,
    iso8608_profile,
    road_psd,
)


def test_class_table_is_iso_8608():
    # ISO 8608 geometric-mean Gd(n0), 1e-6 m^3, via REFERENCE-DATA.md: A 16, then x4 per class.
    assert list(ISO8608_CLASSES) == list("ABCDEFGH")
    assert ISO8608_CLASSES["A"] == pytest.approx(16e-6, rel=1e-12)
    assert ISO8608_CLASSES["H"] == pytest.approx(262144e-6, rel=1e-12)
    values = np.array(list(ISO8608_CLASSES.values()))
    assert_allclose(values[1:] / values[:-1], 4.0, rtol=1e-12)


def test_psd_has_reference_value_and_waviness_two():
    # ISO 8608: Gd(n) = Gd(n0) (n/n0)^-2 with n0 = 0.1 cycles/m.
    g = road_psd([0.1, 0.2, 0.05, 1.0], "C")
    assert_allclose(g, 256e-6 * np.array([1.0, 0.25, 4.0, 0.01]), rtol=1e-12)


def _band_variance(road_class, n_min=0.011, n_max=2.83):
    # Integral of Gd(n0) (n/n0)^-2 over [n_min, n_max].
    return ISO8608_CLASSES[road_class] * 0.1**2 * (1.0 / n_min - 1.0 / n_max)


def test_profile_variance_equals_band_integral_of_psd():
    x, z = iso8608_profile("C", 1000.0, 0.1, seed=11)
    assert x.size == 10001
    assert x[-1] == pytest.approx(1000.0)
    assert_allclose(np.diff(x), 0.1, rtol=1e-9)
    assert np.var(z) == pytest.approx(_band_variance("C"), rel=0.02)


def test_profile_variance_follows_a_narrower_band():
    _, z = iso8608_profile("D", 1000.0, 0.05, seed=4, n_min=0.05, n_max=1.0)
    assert np.var(z) == pytest.approx(_band_variance("D", 0.05, 1.0), rel=0.02)


def test_welch_psd_has_slope_minus_two_and_stays_in_class():
    # ISO 8608 classifies a road by Gd(n0); class limits are the geometric mean x/÷ 2.
    dx = 0.05
    _, z = iso8608_profile("C", 2000.0, dx, seed=1)
    f, p = signal.welch(z, fs=1.0 / dx, nperseg=4096)
    sel = (f >= 0.02) & (f <= 2.0)
    slope, intercept = np.polyfit(np.log(f[sel]), np.log(p[sel]), 1)
    assert slope == pytest.approx(-2.0, abs=0.2)
    gd_n0 = np.exp(slope * np.log(0.1) + intercept)
    assert ISO8608_CLASSES["C"] / 2 < gd_n0 < ISO8608_CLASSES["C"] * 2


def test_profile_is_the_documented_harmonic_sum():
    # Rebuild the sum of harmonics directly: bins of width 1/(M dx) from n_min, amplitude
    # sqrt(2 Gd(n_i) dn), phases from default_rng(seed).uniform(0, 2 pi).
    x, z = iso8608_profile("B", 120.0, 0.1, seed=9)
    dn = 1.0 / (x.size * 0.1)
    count = round((2.83 - 0.011) / dn)
    n = 0.011 + (np.arange(count) + 0.5) * dn
    amp = np.sqrt(2.0 * road_psd(n, "B") * dn)
    phase = np.random.default_rng(9).uniform(0.0, 2.0 * np.pi, size=count)
    direct = np.cos(2.0 * np.pi * np.outer(x, n) + phase) @ amp
    assert_allclose(z, direct, rtol=0, atol=1e-12)


def test_same_seed_same_profile_and_pinned_values():
    _, z1 = iso8608_profile("B", 100.0, 0.1, seed=2026)
    _, z2 = iso8608_profile("B", 100.0, 0.1, seed=2026)
    _, z3 = iso8608_profile("B", 100.0, 0.1, seed=2027)
    assert_array_equal(z1, z2)
    assert not np.allclose(z1, z3)
    # Pinned once; a change means the random stream or the method changed (profiles not portable).
    pinned = [
        -0.009208213239562517,
        -0.00914779054980713,
        0.006263398188905306,
        0.011083623768128027,
    ]
    assert_allclose(z1[[0, 1, 500, 1000]], pinned, rtol=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"road_class": "I"}, "road_class"),
        ({"road_class": "c"}, "road_class"),
        ({"length_m": 0.0}, "length_m"),
        ({"length_m": float("nan")}, "length_m"),
        ({"dx_m": -0.1}, "dx_m"),
        ({"dx_m": 0.2}, "dx_m"),  # above 1/(2 n_max) = 0.177 m
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"n_min": 3.0}, "n_max"),
    ],
)
def test_profile_rejects_bad_inputs(kwargs, name):
    args = {"road_class": "C", "length_m": 100.0, "dx_m": 0.1, "seed": 0} | kwargs
    with pytest.raises(IcsusError, match=name):
        iso8608_profile(**args)


def test_psd_rejects_bad_inputs():
    with pytest.raises(IcsusError, match="road_class"):
        road_psd(0.1, "Z")
    with pytest.raises(IcsusError, match="n must be > 0"):
        road_psd([0.0, 0.1], "A")
    with pytest.raises(IcsusError, match="n holds"):
        road_psd([np.inf], "A")


V, WB = 12.0, 1.4  # m/s, m


def _sine_road(wavelength=1.0, amp=0.01, dx=0.05):
    x = np.arange(0.0, 60.0 + 1e-9, dx)
    return x, amp * np.sin(2 * np.pi * x / wavelength)


def test_road_input_reproduces_a_sine_and_its_rate():
    # Closed form: z = a sin(2 pi x / L), zdot = v dz/dx; 20 samples per wavelength.
    x, z = _sine_road()
    road = RoadInput(x, z, V, WB)
    t = np.linspace(0.0, road.t_end_s, 3001)
    s = road(t)
    xf = WB + V * t
    k = 2 * np.pi
    assert_allclose(s.zr1, 0.01 * np.sin(k * xf), rtol=0, atol=2e-4 * 0.01)
    assert_allclose(s.zr1dot, V * 0.01 * k * np.cos(k * xf), rtol=0, atol=2e-3 * V * 0.01 * k)


def test_road_input_rear_is_front_delayed_by_wheelbase_over_speed():
    x, z = _sine_road(wavelength=3.7)
    road = RoadInput(x, z, V, WB)
    delay = WB / V
    t = np.linspace(delay, road.t_end_s, 500)
    now, before = road(t), road(t - delay)
    assert_allclose(now.zr2, before.zr1, rtol=0, atol=1e-12)
    assert_allclose(now.zr2dot, before.zr1dot, rtol=0, atol=1e-10)
    # At t = 0 the rear wheel sits at the start of the profile by default.
    assert road(0.0).zr2 == pytest.approx(z[0], abs=1e-12)


def test_road_input_accepts_an_iso_profile():
    x, z = iso8608_profile("A", 200.0, 0.02, seed=3)
    road = RoadInput(x, z, 20.0, 1.5, x_front0_m=10.0)
    t = np.arange(0.0, road.t_end_s, 1e-3)
    s = road(t)
    assert s.zr1.shape == t.shape
    idx = np.searchsorted(x, 10.0)
    assert s.zr1[0] == pytest.approx(z[idx], abs=1e-9)


def test_road_input_rejects_bad_inputs():
    x, z = _sine_road()
    with pytest.raises(IcsusError, match="speed_mps"):
        RoadInput(x, z, 0.0, WB)
    with pytest.raises(IcsusError, match="wheelbase_m"):
        RoadInput(x, z, V, -1.0)
    with pytest.raises(IcsusError, match="x_m"):
        RoadInput(x[::-1], z, V, WB)
    with pytest.raises(IcsusError, match="z_m"):
        RoadInput(x, np.where(x > 3, np.nan, z), V, WB)
    with pytest.raises(IcsusError, match="x_front0_m"):
        RoadInput(x, z, V, WB, x_front0_m=0.5)
    road = RoadInput(x, z, V, WB)
    with pytest.raises(IcsusError, match="t_s"):
        road(road.t_end_s + 0.1)
    with pytest.raises(IcsusError, match="t_s"):
        road([-0.5, 0.0])


def test_half_sine_bump_closed_form():
    h, length = 0.05, 0.8
    z, dzdx = half_sine_bump(h, length)
    assert z(length / 2) == pytest.approx(h, rel=1e-12)
    xs = np.linspace(0.0, length, 2001)
    assert np.max(z(xs)) == pytest.approx(h, rel=1e-6)
    outside = np.array([-5.0, -1e-9, length + 1e-9, 3.0])
    assert_array_equal(z(outside), 0.0)
    assert_array_equal(dzdx(outside), 0.0)
    # Central finite differences inside the bump, away from the slope jumps at the ends.
    xi = np.linspace(0.01, length - 0.01, 200)
    eps = 1e-6
    fd = (z(xi + eps) - z(xi - eps)) / (2 * eps)
    assert_allclose(dzdx(xi), fd, rtol=1e-6, atol=1e-9)
    assert dzdx(0.0) == pytest.approx(h * np.pi / length, rel=1e-12)


def test_bump_input_timing_and_rear_delay():
    h, length, t0 = 0.03, 0.5, 0.2
    t = np.arange(0.0, 1.0, 1e-4)
    s = bump_input(h, length, V, WB, t, t_start_s=t0)
    # Front is on the bump for t in [t0, t0 + length/v], peak at t0 + length/(2v).
    on = (t >= t0) & (t <= t0 + length / V)
    assert_array_equal(s.zr1[~on], 0.0)
    assert t[np.argmax(s.zr1)] == pytest.approx(t0 + length / (2 * V), abs=1e-4)
    assert np.max(s.zr1) == pytest.approx(h, rel=1e-4)
    # Rear is the front shifted by wheelbase/v.
    delay = WB / V
    shifted = bump_input(h, length, V, WB, t - delay, t_start_s=t0)
    assert_allclose(s.zr2, shifted.zr1, rtol=0, atol=1e-12)
    assert_allclose(s.zr2dot, shifted.zr1dot, rtol=0, atol=1e-9)
    # Rate is v dz/dx.
    _, dzdx = half_sine_bump(h, length)
    assert_allclose(s.zr1dot, V * dzdx(V * (t - t0)), rtol=1e-12)
    assert np.max(s.zr1dot) == pytest.approx(V * h * np.pi / length, rel=1e-6)


def test_bump_rejects_bad_inputs():
    t = np.linspace(0, 1, 5)
    with pytest.raises(IcsusError, match="length_m"):
        bump_input(0.03, 0.0, V, WB, t)
    with pytest.raises(IcsusError, match="speed_mps"):
        bump_input(0.03, 0.5, -1.0, WB, t)
    with pytest.raises(IcsusError, match="height_m"):
        bump_input(float("nan"), 0.5, V, WB, t)
    with pytest.raises(IcsusError, match="t_s"):
        bump_input(0.03, 0.5, V, WB, [0.0, np.nan])
    with pytest.raises(IcsusError, match="wheelbase_m"):
        bump_input(0.03, 0.5, V, 0.0, t)


def test_profile_spline_is_casadis_bspline_interpolant_fitted_in_linear_time():
    """The road manoeuvre's spline (scipy's banded fit, CasADi's knots and evaluator) against
    CasADi's own ``interpolant(..., "bspline")`` on a profile small enough for its O(n^2) fit:
    the same function to rounding, near the ends too, and a closer fit to the samples."""
    import casadi as ca

    from icsus.inputs.maneuvers import profile_spline

    x, z = iso8608_profile("C", 60.0, 0.02, seed=3)
    ours, theirs = profile_spline(x, z), ca.interpolant("road", "bspline", [x], z)
    s = ca.MX.sym("s")
    pts = np.concatenate([x[:8], x[-8:], np.random.default_rng(0).uniform(x[0], x[-1], 500)])
    pts = np.concatenate([pts, pts[:16] + 0.3 * (x[1] - x[0])])  # between the end samples
    pts = np.clip(pts, x[0], x[-1]).reshape(1, -1)

    def val_and_slope(f):
        g = ca.Function("g", [s], [f(s), ca.jacobian(f(s), s)]).map(pts.shape[1])
        return [np.array(v).ravel() for v in g(pts)]

    (a, da), (b, db) = val_and_slope(ours), val_and_slope(theirs)
    scale = np.abs(z).max()
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-13 * scale)
    np.testing.assert_allclose(da, db, rtol=0, atol=1e-10 * np.abs(db).max())
    at_samples = np.array(ours.map(x.size)(x.reshape(1, -1))).ravel()
    assert np.abs(at_samples - z).max() <= 1e-15 * scale * 10
    # a natural spline (another end condition) is told apart at the ends
    from scipy.interpolate import make_interp_spline

    nat = make_interp_spline(x, z, k=3, bc_type="natural")
    assert (
        np.abs(
            nat(x[:3] + 0.5 * (x[1] - x[0])) - np.array(theirs(x[:3] + 0.5 * (x[1] - x[0]))).ravel()
        ).max()
        > 1e-9 * scale
    )
