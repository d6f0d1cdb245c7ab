"""Ride-comfort frequency weighting (ISO 2631-1 Wk, Wd), weighted RMS and comfort labels."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import IcsusError

__all__ = [
    "WEIGHTINGS",
    "weighting_response",
    "weighting_filter",
    "weight_signal",
    "weighted_rms",
    "comfort_label",
    "COMFORT_K",
    "CREST_FACTOR_LIMIT",
    "MTVV_TAU_S",
    "vector_sum",
    "crest_factor",
    "running_rms",
    "mtvv",
]

#: ISO 2631-1:1997 §8.2.2 (comfort, seated person, seat surface): the multiplying factors of the
#: translational axes, kx = ky = kz = 1, with Wd on x and y and Wk on z. They enter the vibration
#: total value a_v = (kx^2 awx^2 + ky^2 awy^2 + kz^2 awz^2)^(1/2) of §6.5. (The health
#: evaluation of §7.2.2 uses kx = ky = 1.4 instead; these are the comfort values.)
COMFORT_K: dict[str, float] = {"x": 1.0, "y": 1.0, "z": 1.0}

#: ISO 2631-1:1997 §6.2.1: the basic (weighted RMS) evaluation method is normally sufficient for
#: crest factors up to 9; above, the additional methods of §6.3 (running RMS/MTVV, VDV) apply.
CREST_FACTOR_LIMIT = 9.0

#: Integration time of the running RMS behind the MTVV, ISO 2631-1:1997 §6.3.1 (tau = 1 s
#: recommended for the maximum transient vibration value) [s].
MTVV_TAU_S = 1.0

# ISO 2631-1:1997 Annex A band-limiting and weighting constants:
# frequencies f1..f6 in Hz, quality factors Q4..Q6 dimensionless. ``None`` means no Hs factor.
WEIGHTINGS: dict[str, dict[str, float | None]] = {
    "Wk": {  # vertical, seated, z-axis
        "f1": 0.4, "f2": 100.0, "f3": 12.5, "f4": 12.5, "Q4": 0.63,
        "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91,
    },
    "Wd": {  # horizontal, seated, x- and y-axis
        "f1": 0.4, "f2": 100.0, "f3": 2.0, "f4": 2.0, "Q4": 0.63,
        "f5": None, "Q5": None, "f6": None, "Q6": None,
    },
}  # fmt: skip

# Annex C indicative reactions: (lower bound, upper bound, label) in m/s^2. The ranges overlap on
# purpose in the standard; comfort_label reports every range a value falls in.
_ANNEX_C = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)


def _constants(kind: str) -> dict[str, float | None]:
    try:
        return WEIGHTINGS[kind]
    except (KeyError, TypeError):
        raise IcsusError(
            f"unknown weighting kind {kind!r}; expected one of {sorted(WEIGHTINGS)}"
        ) from None


def _factors(kind: str, fs_hz: float | None = None) -> list[tuple[NDArray, NDArray]]:
    """Polynomial (num, den) in s of Hh, Hl, Ht and (for Wk) Hs, highest power first.

    With ``fs_hz`` every characteristic angular frequency is pre-warped,
    ``w -> 2 fs tan(w / (2 fs))``, so that the bilinear transform maps each corner exactly.
    """
    c = _constants(kind)

    def w(f_hz: float) -> float:
        wa = 2.0 * math.pi * f_hz
        return wa if fs_hz is None else 2.0 * fs_hz * math.tan(wa / (2.0 * fs_hz))

    r2 = math.sqrt(2.0)
    w1, w2, w3, w4 = w(c["f1"]), w(c["f2"]), w(c["f3"]), w(c["f4"])
    q4 = c["Q4"]
    # Hh = 1/(1 + sqrt2 w1/s + (w1/s)^2) = s^2/(s^2 + sqrt2 w1 s + w1^2)
    hh = (np.array([1.0, 0.0, 0.0]), np.array([1.0, r2 * w1, w1**2]))
    # Hl = 1/(1 + sqrt2 s/w2 + (s/w2)^2) = w2^2/(s^2 + sqrt2 w2 s + w2^2)
    hl = (np.array([w2**2]), np.array([1.0, r2 * w2, w2**2]))
    # Ht = (1 + s/w3)/(1 + s/(Q4 w4) + (s/w4)^2)
    ht = (np.array([1.0 / w3, 1.0]), np.array([1.0 / w4**2, 1.0 / (q4 * w4), 1.0]))
    factors = [hh, hl, ht]
    if c["f5"] is not None:
        w5, w6, q5, q6 = w(c["f5"]), w(c["f6"]), c["Q5"], c["Q6"]
        # Hs = (1 + s/(Q5 w5) + (s/w5)^2)/(1 + s/(Q6 w6) + (s/w6)^2) * (w5/w6)^2
        gain = (w5 / w6) ** 2
        hs = (
            gain * np.array([1.0 / w5**2, 1.0 / (q5 * w5), 1.0]),
            np.array([1.0 / w6**2, 1.0 / (q6 * w6), 1.0]),
        )
        factors.append(hs)
    return factors


def weighting_response(f_hz: ArrayLike, kind: str = "Wk") -> NDArray[np.complex128]:
    """Complex frequency response W(j 2 pi f) of an ISO 2631-1 weighting.

    W = Hh * Hl * Ht * Hs (Hs only for Wk), evaluated factor by factor as written in
    ISO 2631-1:1997 Annex A; take ``abs()`` for the weighting factor |W|.

    Parameters
    ----------
    f_hz : array_like
        Frequencies in Hz, finite and > 0.
    kind : {"Wk", "Wd"}
        "Wk" for vertical (z-axis) seated comfort, "Wd" for horizontal (x, y).

    Returns
    -------
    numpy.ndarray of complex
        Dimensionless response, same shape as ``f_hz``.
    """
    _constants(kind)
    f = np.asarray(f_hz, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f <= 0.0):
        raise IcsusError("f_hz must be finite and > 0 Hz")
    s = 2j * np.pi * f
    out = np.ones_like(s)
    for num, den in _factors(kind):
        out = out * np.polyval(num, s) / np.polyval(den, s)
    return out


def weighting_filter(kind: str = "Wk") -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Continuous-time transfer function of an ISO 2631-1 weighting.

    Parameters
    ----------
    kind : {"Wk", "Wd"}
        Weighting to build.

    Returns
    -------
    num, den : numpy.ndarray
        Polynomial coefficients in s (s in rad/s), highest power first, obtained by multiplying
        the factor polynomials Hh, Hl, Ht (and Hs for Wk) with ``numpy.polymul``; ``den`` is
        normalised to a leading coefficient of 1. Usable with ``scipy.signal.freqs`` or
        ``scipy.signal.lti``.
    """
    num, den = np.array([1.0]), np.array([1.0])
    for fnum, fden in _factors(kind):
        num = np.polymul(num, fnum)
        den = np.polymul(den, fden)
    return num / den[0], den / den[0]


def _check_fs(fs_hz: float, kind: str) -> float:
    try:
        fs = float(fs_hz)
    except (TypeError, ValueError):
        raise IcsusError(f"fs_hz must be a number, got {fs_hz!r}") from None
    f2 = _constants(kind)["f2"]
    if not math.isfinite(fs) or fs <= 2.0 * f2:
        raise IcsusError(
            f"fs_hz must exceed {2.0 * f2:g} Hz (twice the {f2:g} Hz band limit), got {fs_hz!r}"
        )
    return fs


def _check_samples(a: ArrayLike) -> NDArray[np.float64]:
    x = np.asarray(a, dtype=float)
    if x.ndim != 1 or x.size == 0:
        raise IcsusError(f"a must be a non-empty 1-D array, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise IcsusError(f"a holds {np.count_nonzero(~np.isfinite(x))} non-finite samples")
    return x


def _sos(kind: str, fs_hz: float) -> NDArray[np.float64]:
    from scipy import signal  # late: scipy.signal costs half a second of every command's start

    rows = []
    for num, den in _factors(kind, fs_hz=fs_hz):
        b, a = signal.bilinear(num, den, fs=fs_hz)
        b = np.concatenate([np.zeros(3 - b.size), b]) if b.size < 3 else b
        a = np.concatenate([np.zeros(3 - a.size), a]) if a.size < 3 else a
        rows.append(np.concatenate([b / a[0], a / a[0]]))
    return np.array(rows)


def weight_signal(a: ArrayLike, fs_hz: float, kind: str = "Wk") -> NDArray[np.float64]:
    """Filter a uniformly sampled acceleration by an ISO 2631-1 weighting.

    Each analog factor (Hh, Hl, Ht, Hs) is one second-order section. Its characteristic
    frequencies are pre-warped and it is mapped with ``scipy.signal.bilinear``; the cascade runs
    with ``scipy.signal.sosfilt`` from rest (zero initial state), so the output starts with a
    transient of a few seconds set by the 0.4 Hz high-pass (see ``weighted_rms(discard_s=...)``).

    Pre-warping makes every corner frequency exact; between corners the bilinear transform still
    compresses the frequency axis towards the Nyquist frequency, so the sampling rate must exceed
    twice the 100 Hz band limit. Measured deviation of the digital |W| from ``weighting_response``
    (Wk; Wd is similar): fs = 1000 Hz, < 0.07 % up to 20 Hz and 1.4 % at 80 Hz; fs = 500 Hz,
    0.3 % and 5.7 %; fs = 250 Hz, 1.1 % and 26 %. Sample at 1000 Hz or resample up when the band
    above 20 Hz matters.

    Parameters
    ----------
    a : array_like
        Acceleration samples in m/s^2, 1-D, finite.
    fs_hz : float
        Sampling rate in Hz, > 200.
    kind : {"Wk", "Wd"}
        Weighting to apply.

    Returns
    -------
    numpy.ndarray
        Weighted acceleration in m/s^2, same length as ``a``.
    """
    _constants(kind)
    fs = _check_fs(fs_hz, kind)
    x = _check_samples(a)
    from scipy import signal

    return signal.sosfilt(_sos(kind, fs), x)


def weighted_rms(a: ArrayLike, fs_hz: float, kind: str = "Wk", discard_s: float = 0.0) -> float:
    """Frequency-weighted RMS acceleration a_w (ISO 2631-1 eq. 1).

    Parameters
    ----------
    a : array_like
        Acceleration samples in m/s^2, 1-D, finite.
    fs_hz : float
        Sampling rate in Hz, > 200.
    kind : {"Wk", "Wd"}
        Weighting to apply.
    discard_s : float
        Length in s of the start of the weighted signal left out of the RMS (filter transient);
        must leave at least one sample.

    Returns
    -------
    float
        Weighted RMS acceleration in m/s^2.
    """
    try:
        d = float(discard_s)
    except (TypeError, ValueError):
        raise IcsusError(f"discard_s must be a number, got {discard_s!r}") from None
    if not math.isfinite(d) or d < 0.0:
        raise IcsusError(f"discard_s must be finite and >= 0 s, got {discard_s!r}")
    aw = weight_signal(a, fs_hz, kind)
    start = int(math.ceil(d * float(fs_hz) - 1e-9))
    if start >= aw.size:
        raise IcsusError(
            f"discard_s = {discard_s!r} s leaves no samples of a {aw.size / float(fs_hz):g} s record"
        )
    tail = aw[start:]
    return float(np.sqrt(np.mean(tail * tail)))


def comfort_label(aw: float) -> str:
    """Indicative comfort reaction to a weighted RMS acceleration, per ISO 2631-1:1997 Annex C.

    Annex C (public transport, indicative only) gives overlapping ranges: < 0.315 m/s^2 not
    uncomfortable; 0.315-0.63 a little uncomfortable; 0.5-1 fairly uncomfortable; 0.8-1.6
    uncomfortable; 1.25-2.5 very uncomfortable; > 2 extremely uncomfortable. Each range is taken
    as lower bound inclusive, upper bound exclusive; where two ranges overlap both labels are
    returned, joined by " to " (e.g. 0.55 -> "a little uncomfortable to fairly uncomfortable").

    Parameters
    ----------
    aw : float
        Weighted RMS acceleration in m/s^2 (e.g. the total value of ``weighted_rms``), >= 0.

    Returns
    -------
    str
        The label or labels of the Annex C ranges that hold ``aw``.
    """
    try:
        v = float(aw)
    except (TypeError, ValueError):
        raise IcsusError(f"aw must be a number, got {aw!r}") from None
    if not math.isfinite(v) or v < 0.0:
        raise IcsusError(f"aw must be finite and >= 0 m/s^2, got {aw!r}")
    return " to ".join(label for lo, hi, label in _ANNEX_C if lo <= v < hi)


def vector_sum(awx: float = 0.0, awy: float = 0.0, awz: float = 0.0) -> float:
    """The vibration total value a_v of ISO 2631-1 §6.5 with the comfort factors :data:`COMFORT_K`.

    Parameters
    ----------
    awx, awy, awz : float
        Weighted RMS accelerations along the seat axes [m/s^2] (Wd on x and y, Wk on z), >= 0;
        an axis the model does not move (y in a planar model) is 0.

    Returns
    -------
    float
        a_v = sqrt(kx^2 awx^2 + ky^2 awy^2 + kz^2 awz^2) [m/s^2].
    """
    total = 0.0
    for axis, a in (("x", awx), ("y", awy), ("z", awz)):
        v = float(a)
        if not math.isfinite(v) or v < 0.0:
            raise IcsusError(f"aw{axis} must be finite and >= 0 m/s^2, got {a!r}")
        total += (COMFORT_K[axis] * v) ** 2
    return math.sqrt(total)


def crest_factor(aw: ArrayLike) -> float:
    """Crest factor of a weighted acceleration record, ISO 2631-1 §6.2.1: max |aw(t)| / RMS(aw).

    Parameters
    ----------
    aw : array_like
        Frequency-weighted acceleration samples [m/s^2] over the measurement time, 1-D, finite,
        not all zero.
    """
    x = _check_samples(aw)
    rms = float(np.sqrt(np.mean(x * x)))
    if rms == 0.0:
        raise IcsusError("the crest factor of an all-zero record is undefined")
    return float(np.max(np.abs(x))) / rms


def running_rms(aw: ArrayLike, fs_hz: float, tau_s: float = MTVV_TAU_S) -> NDArray[np.float64]:
    """Running RMS a_w(t0) = [(1/tau) integral_{t0-tau}^{t0} aw^2 dt]^(1/2), ISO 2631-1 eq. (2).

    The linear integration of §6.3.1, evaluated on the samples: the mean of aw^2 over the last
    round(tau fs) samples, for every t0 from the first full window on.

    Parameters
    ----------
    aw : array_like
        Weighted acceleration samples [m/s^2], 1-D, finite, at least one window long.
    fs_hz : float
        Sampling rate [Hz], > 0.
    tau_s : float
        Integration time [s], default 1 s.
    """
    x = _check_samples(aw)
    fs, tau = float(fs_hz), float(tau_s)
    if not (math.isfinite(fs) and fs > 0 and math.isfinite(tau) and tau > 0):
        raise IcsusError(f"fs_hz {fs_hz!r} and tau_s {tau_s!r} must be finite and > 0")
    n = int(round(tau * fs))
    if n < 1 or n > x.size:
        raise IcsusError(
            f"a {tau:g} s window at {fs:g} Hz needs {n} samples; the record has {x.size}"
        )
    c = np.concatenate([[0.0], np.cumsum(x * x)])
    return np.sqrt(np.maximum(c[n:] - c[:-n], 0.0) / n)


def mtvv(aw: ArrayLike, fs_hz: float, tau_s: float = MTVV_TAU_S) -> float:
    """Maximum transient vibration value, ISO 2631-1 eq. (3): the largest running RMS [m/s^2]."""
    return float(np.max(running_rms(aw, fs_hz, tau_s)))
