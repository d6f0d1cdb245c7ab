"""ISO 2631-1 weighting: formula check values, digital filter against the formula, Annex C labels."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from icsus.errors import IcsusError
from icsus.inputs.comfort import (
    comfort_label,
    weight_signal,
    weighted_rms,
    weighting_filter,
    weighting_response,
)

FS = 1000.0  # Hz, well above twice the 100 Hz band limit
DURATION = 20.0  # s; the last 10 s hold whole periods at every test frequency
DISCARD = 10.0  # s; the 0.4 Hz high-pass transient decays as exp(-t/0.56 s)


def _sine_rms_ratio(f_hz: float, kind: str) -> float:
    t = np.arange(int(DURATION * FS)) / FS
    a = 1.7 * np.sin(2 * np.pi * f_hz * t)
    return weighted_rms(a, FS, kind, discard_s=DISCARD) / (1.7 / np.sqrt(2.0))


def test_wk_matches_iso_2631_check_values():
    # ISO 2631-1 Wk check values quoted in REFERENCE-DATA.md, to the 3 decimals given there.
    f = np.array([1.0, 4.0, 6.3, 8.0])
    expected = np.array([0.482, 0.967, 1.054, 1.036])
    assert_allclose(np.abs(weighting_response(f, "Wk")), expected, rtol=0, atol=5e-4)


def test_wd_low_frequency_follows_the_formula():
    # Values computed from the Wd constants in REFERENCE-DATA.md (ISO 2631-1: f1 0.4 Hz,
    # f2 100 Hz, f3 = f4 = 2 Hz, Q4 0.63, no Hs): flat near 1 from 0.5 to 2 Hz, then falling.
    f = np.array([0.5, 1.0, 2.0, 4.0])
    expected = np.array([0.853, 1.011, 0.890, 0.512])
    assert_allclose(np.abs(weighting_response(f, "Wd")), expected, rtol=0, atol=5e-4)
    # Far below f1 = 0.4 Hz the second-order high-pass Hh makes |Wd| fall as f^2.
    low = np.abs(weighting_response([0.01, 0.02], "Wd"))
    assert_allclose(low[1] / low[0], 4.0, rtol=1e-2)


def test_response_is_the_product_of_the_four_factors_written_out():
    # Independent transcription of Hh Hl Ht Hs from REFERENCE-DATA.md at s = j 2 pi f.
    f = np.geomspace(0.1, 200.0, 25)
    s = 2j * np.pi * f
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * x for x in (0.4, 100.0, 12.5, 12.5, 2.37, 3.35))
    hh = 1 / (1 + np.sqrt(2) * w1 / s + (w1 / s) ** 2)
    hl = 1 / (1 + np.sqrt(2) * s / w2 + (s / w2) ** 2)
    ht = (1 + s / w3) / (1 + s / (0.63 * w4) + (s / w4) ** 2)
    hs = (
        (1 + s / (0.91 * w5) + (s / w5) ** 2)
        / (1 + s / (0.91 * w6) + (s / w6) ** 2)
        * (w5 / w6) ** 2
    )
    assert_allclose(weighting_response(f, "Wk"), hh * hl * ht * hs, rtol=1e-12)


@pytest.mark.parametrize("kind", ["Wk", "Wd"])
def test_polynomial_filter_matches_response(kind):
    num, den = weighting_filter(kind)
    assert den[0] == 1.0
    f = np.geomspace(0.1, 200.0, 40)
    _, h = signal.freqs(num, den, worN=2 * np.pi * f)
    assert_allclose(h, weighting_response(f, kind), rtol=1e-9)


@pytest.mark.parametrize("f_hz", [1.0, 4.0, 8.0])
def test_wk_time_domain_filter_gain_on_sines(f_hz):
    ratio = _sine_rms_ratio(f_hz, "Wk")
    expected = abs(weighting_response(f_hz, "Wk"))
    assert ratio == pytest.approx(expected, rel=1e-2)


@pytest.mark.parametrize(("f_hz", "rel"), [(31.5, 1e-2), (50.0, 1e-2), (80.0, 2e-2)])
def test_wk_filter_in_the_upper_band(f_hz, rel):
    # Bilinear frequency compression grows towards Nyquist; with pre-warped corners the
    # documented error at fs = 1000 Hz is 1.4 % at 80 Hz (3.4 % without pre-warping).
    ratio = _sine_rms_ratio(f_hz, "Wk")
    assert ratio == pytest.approx(abs(weighting_response(f_hz, "Wk")), rel=rel)


@pytest.mark.parametrize("f_hz", [1.0, 4.0])
def test_wd_time_domain_filter_gain_on_sines(f_hz):
    ratio = _sine_rms_ratio(f_hz, "Wd")
    expected = abs(weighting_response(f_hz, "Wd"))
    assert ratio == pytest.approx(expected, rel=1e-2)


def test_weight_signal_keeps_length_and_is_linear():
    rng = np.random.default_rng(3)
    a = rng.standard_normal(4000)
    y = weight_signal(a, FS)
    assert y.shape == a.shape
    assert_allclose(weight_signal(2.5 * a, FS), 2.5 * y, rtol=1e-7, atol=1e-10)


def test_discard_removes_the_start_transient():
    # A step has a large weighted transient that dies out; discarding it lowers the RMS.
    a = np.ones(int(20 * FS))
    assert weighted_rms(a, FS, discard_s=15.0) < 0.01 * weighted_rms(a, FS)


def test_unknown_kind_is_named():
    with pytest.raises(IcsusError, match="'Wx'"):
        weighting_response([1.0], "Wx")
    with pytest.raises(IcsusError, match="'Wb'"):
        weighting_filter("Wb")
    with pytest.raises(IcsusError, match="'wk'"):
        weight_signal(np.zeros(10), FS, kind="wk")


@pytest.mark.parametrize("fs", [0.0, -5.0, 200.0, float("nan")])
def test_bad_sampling_rate_is_rejected(fs):
    with pytest.raises(IcsusError, match="fs_hz"):
        weight_signal(np.zeros(100), fs)


def test_bad_samples_are_rejected():
    with pytest.raises(IcsusError, match="non-finite"):
        weight_signal(np.array([0.0, np.nan, 1.0]), FS)
    with pytest.raises(IcsusError, match="1-D"):
        weight_signal(np.zeros((3, 3)), FS)
    with pytest.raises(IcsusError, match="discard_s"):
        weighted_rms(np.zeros(1000), FS, discard_s=1.0)
    with pytest.raises(IcsusError, match="discard_s"):
        weighted_rms(np.zeros(1000), FS, discard_s=-0.1)
    with pytest.raises(IcsusError, match="f_hz"):
        weighting_response([0.0, 1.0])


@pytest.mark.parametrize(
    ("aw", "label"),
    [
        # ISO 2631-1:1997 Annex C ranges, lower bound inclusive, overlaps reported together.
        (0.0, "not uncomfortable"),
        (0.314, "not uncomfortable"),
        (0.315, "a little uncomfortable"),
        (0.55, "a little uncomfortable to fairly uncomfortable"),
        (0.7, "fairly uncomfortable"),
        (0.9, "fairly uncomfortable to uncomfortable"),
        (1.1, "uncomfortable"),
        (1.3, "uncomfortable to very uncomfortable"),
        (1.8, "very uncomfortable"),
        (2.2, "very uncomfortable to extremely uncomfortable"),
        (5.0, "extremely uncomfortable"),
    ],
)
def test_comfort_labels_follow_annex_c(aw, label):
    assert comfort_label(aw) == label


@pytest.mark.parametrize("aw", [-0.1, float("inf"), float("nan"), "loud"])
def test_comfort_label_rejects_bad_values(aw):
    with pytest.raises(IcsusError, match="aw"):
        comfort_label(aw)
