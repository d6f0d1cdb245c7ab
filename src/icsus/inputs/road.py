"""Road inputs: ISO 8608 random profiles, a half-sine bump, and their wheel-time signals."""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ManeuverError, ParameterError

__all__ = [
    "ISO8608_CLASSES",
    "ISO8608_N0",
    "ISO8608_WAVINESS",
    "RoadSignals",
    "RoadInput",
    "road_psd",
    "iso8608_profile",
    "iso8608_harmonics",
    "half_sine_bump",
    "bump_input",
    "envelope_gain",
    "envelope",
    "patch_lengths",
]

# ISO 8608 road classes: geometric-mean displacement PSD Gd(n0) in m^3 (class limits are the
# mean x/÷ 2), at the reference spatial frequency n0 = 0.1 cycles/m, waviness w = 2.
ISO8608_CLASSES: dict[str, float] = {
    "A": 16e-6,
    "B": 64e-6,
    "C": 256e-6,
    "D": 1024e-6,
    "E": 4096e-6,
    "F": 16384e-6,
    "G": 65536e-6,
    "H": 262144e-6,
}
ISO8608_N0 = 0.1  # cycles/m
ISO8608_WAVINESS = 2.0


def _harmonics(
    g0: float, m: int, dx: float, seed: int, lo: float, hi: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    dn = 1.0 / (m * dx)
    count = max(1, round((hi - lo) / dn))
    n = lo + (np.arange(count) + 0.5) * dn
    amplitude = np.sqrt(2.0 * g0 * (n / ISO8608_N0) ** (-ISO8608_WAVINESS) * dn)
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, size=count)
    return n, amplitude, phase


def iso8608_harmonics(
    road_class: str,
    length_m: float,
    dx_m: float,
    *,
    seed: int,
    n_min: float = 0.011,
    n_max: float = 2.83,
    period_m: float | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The harmonics :func:`iso8608_profile` sums for these arguments: z(x) = sum a cos(2 pi n x + phi).

    Returns
    -------
    n, amplitude, phase : numpy.ndarray
        Spatial frequencies [cycles/m], amplitudes sqrt(2 Gd(n) dn) [m] and phases [rad].
    """
    if period_m is not None:
        return _periodic_harmonics(class_psd(road_class), float(period_m), int(seed), n_min, n_max)
    x, _ = iso8608_profile(road_class, length_m, dx_m, seed=seed, n_min=n_min, n_max=n_max)
    return _harmonics(class_psd(road_class), x.size, float(dx_m), int(seed), n_min, n_max)


def _periodic_harmonics(
    g0: float, period: float, seed: int, lo: float, hi: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Harmonics on the grid of one period P: n_k = k/P, their bins [k - 1/2, k + 1/2]/P covering
    [lo, hi] (each edge rounded to the nearest bin edge), amplitudes sqrt(2 Gd(n_k)/P)."""
    dn = 1.0 / period
    k = np.arange(max(1, round(lo * period + 0.5)), round(hi * period - 0.5) + 1)
    n = k * dn
    amplitude = np.sqrt(2.0 * g0 * (n / ISO8608_N0) ** (-ISO8608_WAVINESS) * dn)
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, size=n.size)
    return n, amplitude, phase


class RoadSignals(NamedTuple):
    """Road heights (m) and their rates (m/s) under the front (1) and rear (2) wheels."""

    zr1: NDArray[np.float64]
    zr2: NDArray[np.float64]
    zr1dot: NDArray[np.float64]
    zr2dot: NDArray[np.float64]


def _number(name: str, value: object, unit: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ManeuverError(f"{name} must be a number in {unit}, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ManeuverError(f"{name} must be finite, got {value!r}")
    if positive and v <= 0.0:
        raise ManeuverError(f"{name} must be > 0 {unit}, got {value!r}")
    return v


def _finite_array(name: str, value: ArrayLike) -> NDArray[np.float64]:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ManeuverError(f"{name} must be numeric, got {type(value).__name__}") from None
    if not np.all(np.isfinite(a)):
        raise ManeuverError(f"{name} holds {np.count_nonzero(~np.isfinite(a))} non-finite values")
    return a


def class_psd(road_class: str) -> float:
    try:
        return ISO8608_CLASSES[road_class]
    except (KeyError, TypeError):
        raise ManeuverError(
            f"unknown road_class {road_class!r}; expected one of {', '.join(ISO8608_CLASSES)}"
        ) from None


def road_psd(n: ArrayLike, road_class: str) -> NDArray[np.float64]:
    """One-sided ISO 8608 displacement PSD Gd(n) = Gd(n0) (n/n0)^-w of a road class.

    Parameters
    ----------
    n : array_like
        Spatial frequency in cycles/m, finite and > 0.
    road_class : {"A", "B", "C", "D", "E", "F", "G", "H"}
        ISO 8608 class; the geometric-mean Gd(n0) of the class is used.

    Returns
    -------
    numpy.ndarray
        Gd(n) in m^3 (m^2 per cycle/m), same shape as ``n``.
    """
    g0 = class_psd(road_class)
    nn = _finite_array("n", n)
    if np.any(nn <= 0.0):
        raise ManeuverError("n must be > 0 cycles/m (the PSD is unbounded at n = 0)")
    return g0 * (nn / ISO8608_N0) ** (-ISO8608_WAVINESS)


def iso8608_profile(
    road_class: str,
    length_m: float,
    dx_m: float,
    *,
    seed: int,
    n_min: float = 0.011,
    n_max: float = 2.83,
    period_m: float | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Seeded random road profile of an ISO 8608 class by the sum of harmonics.

    z(x) = sum_i sqrt(2 Gd(n_i) dn) cos(2 pi n_i x + phi_i), with phases phi_i drawn uniformly
    on [0, 2 pi) from ``numpy.random.default_rng(seed)`` and frequencies at bin midpoints
    n_i = n_min + (i + 1/2) dn. The bin width is dn = 1 / (M dx) for the M output samples, which
    puts the harmonics on an FFT grid so that the sum is evaluated exactly (to rounding) with one
    inverse FFT instead of M x N cosines; the number of bins is the whole number nearest to
    (n_max - n_min) / dn, so the top band edge is rounded by at most dn / 2. The variance of the
    profile is then close to the integral of Gd over the band, sum_i Gd(n_i) dn.

    The same seed gives the same profile; numpy guarantees the PCG64 bit stream, so results agree
    across platforms to floating-point rounding of the FFT.

    Parameters
    ----------
    road_class : {"A", "B", "C", "D", "E", "F", "G", "H"}
        ISO 8608 class (geometric-mean Gd(n0)).
    length_m : float
        Profile length in m, > 0.
    dx_m : float
        Sample spacing in m, > 0 and < 1 / (2 n_max) so the band lies below the spatial Nyquist
        frequency (0.177 m for the default band). For wheel-rate signals from ``RoadInput`` use
        about 10 samples per shortest wavelength 1/n_max, i.e. dx <= 0.035 m for n_max = 2.83.
    seed : int
        Seed for ``numpy.random.default_rng``, >= 0. Required, so profiles are reproducible.
    n_min, n_max : float
        Spatial band in cycles/m, 0 < n_min < n_max; defaults 0.011 and 2.83.
    period_m : float, optional
        A periodic road: the harmonics sit on the grid n_k = k/P of the period P [m], which
        makes them orthogonal over any stretch of length P, and the profile repeats every P
        (the spacing is adjusted to P/round(P/dx)). The mean square of the road, and of any
        linear response to it, over one period is then the discrete spectral sum itself, for
        every seed: no leakage between harmonics (a random-phase multisine). The time method
        of :func:`icsus.analysis.ride.ride_time` rides one period over its kept record.

    Returns
    -------
    x, z : numpy.ndarray
        Positions 0, dx, ..., <= length_m in m and road heights in m.
    """
    g0 = class_psd(road_class)
    length = _number("length_m", length_m, "m", positive=True)
    dx = _number("dx_m", dx_m, "m", positive=True)
    lo = _number("n_min", n_min, "cycles/m", positive=True)
    hi = _number("n_max", n_max, "cycles/m", positive=True)
    if hi <= lo:
        raise ManeuverError(f"n_max must exceed n_min = {n_min!r} cycles/m, got {n_max!r}")
    if dx >= 0.5 / hi:
        raise ManeuverError(
            f"dx_m must be < 1/(2 n_max) = {0.5 / hi:.4g} m so the band is resolved, got {dx_m!r}"
        )
    if dx > length:
        raise ManeuverError(f"dx_m = {dx_m!r} m exceeds length_m = {length_m!r} m")
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ManeuverError(f"seed must be an integer >= 0, got {seed!r}")

    if period_m is not None:
        return _periodic_profile(g0, length, dx, int(seed), lo, hi, period_m)
    m = int(math.floor(length / dx + 1e-9)) + 1
    n, amplitude, phase = _harmonics(g0, m, dx, int(seed), lo, hi)
    dn = 1.0 / (m * dx)

    # sum_i c_i exp(2 pi j n_i x_k) with n_i = n_s + i dn and x_k = k dx, dn dx = 1/m:
    # = exp(2 pi j n_s x_k) * m * ifft(c)[k]   (count < m/2 because dx < 1/(2 n_max)).
    x = np.arange(m) * dx
    c = amplitude * np.exp(1j * phase)
    inner = np.fft.ifft(c, n=m) * m
    z = np.real(np.exp(2j * np.pi * (lo + 0.5 * dn) * x) * inner)
    return x, z


def _periodic_profile(
    g0: float, length: float, dx: float, seed: int, lo: float, hi: float, period_m: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """:func:`iso8608_profile` with ``period_m``: one period by an inverse FFT, repeated."""
    period = _number("period_m", period_m, "m", positive=True)
    m = max(4, round(period / dx))  # samples per period
    step = period / m
    if step >= 0.5 / hi:
        raise ManeuverError(
            f"dx_m must be < 1/(2 n_max) = {0.5 / hi:.4g} m so the band is resolved, got {step!r}"
        )
    n, amplitude, phase = _periodic_harmonics(g0, period, seed, lo, hi)
    coeff = np.zeros(m, dtype=complex)
    coeff[np.rint(n * period).astype(int)] = amplitude * np.exp(1j * phase)
    one = np.real(np.fft.ifft(coeff) * m)  # sum_k a_k cos(2 pi k x/P + phi_k) at x = j P/m
    count = int(math.floor(length / step + 1e-9)) + 1
    idx = np.arange(count)
    return idx * step, one[idx % m]


class RoadInput:
    """Wheel road inputs from a spatial profile ridden at constant speed.

    The front wheel is at x_f(t) = x_front0_m + v t and the rear at x_f(t) - wheelbase, so the
    rear signal is the front one delayed by wheelbase / v. Heights come from a cubic spline
    (``scipy.interpolate.CubicSpline``, not-a-knot ends) through the profile samples; the rates
    are the exact derivative of that spline times v, zr_dot = v dz/dx. The spline is the profile
    between samples, so rates are accurate when dx is small against the shortest wavelength:
    measured on a sine away from the profile ends, the peak rate error is 2 % of the rate
    amplitude at 5 samples per wavelength, 0.2 % at 10 and 0.03 % at 20.

    Parameters
    ----------
    x_m : array_like
        Profile positions in m, 1-D, finite, strictly increasing, at least 4 points.
    z_m : array_like
        Road heights in m at ``x_m``, finite, same shape.
    speed_mps : float
        Forward speed v in m/s, > 0.
    wheelbase_m : float
        Distance between the wheel contact points in m, > 0 and shorter than the profile.
    x_front0_m : float, optional
        Front-wheel position at t = 0 in m; default ``x_m[0] + wheelbase_m`` (the rear wheel
        starts at the beginning of the profile).

    Notes
    -----
    Calling the object with a time grid t (s) returns a ``RoadSignals`` of zr1, zr2 (m) and
    zr1dot, zr2dot (m/s) with the shape of t. Times that put a wheel off the profile raise
    ``ManeuverError``; ``t_end_s`` is the last admissible time. Plain numpy, no CasADi.
    """

    def __init__(
        self,
        x_m: ArrayLike,
        z_m: ArrayLike,
        speed_mps: float,
        wheelbase_m: float,
        *,
        x_front0_m: float | None = None,
    ) -> None:
        x = _finite_array("x_m", x_m)
        z = _finite_array("z_m", z_m)
        if x.ndim != 1 or x.size < 4:
            raise ManeuverError(f"x_m must be 1-D with at least 4 points, got shape {x.shape}")
        if z.shape != x.shape:
            raise ManeuverError(f"z_m must have the shape of x_m {x.shape}, got {z.shape}")
        if np.any(np.diff(x) <= 0.0):
            raise ManeuverError("x_m must be strictly increasing")
        self.speed_mps = _number("speed_mps", speed_mps, "m/s", positive=True)
        self.wheelbase_m = _number("wheelbase_m", wheelbase_m, "m", positive=True)
        if self.wheelbase_m >= x[-1] - x[0]:
            raise ManeuverError(
                f"wheelbase_m = {wheelbase_m!r} m must be shorter than the profile "
                f"({x[-1] - x[0]:g} m)"
            )
        if x_front0_m is None:
            self.x_front0_m = float(x[0]) + self.wheelbase_m
        else:
            self.x_front0_m = _number("x_front0_m", x_front0_m, "m")
            if not x[0] + self.wheelbase_m <= self.x_front0_m <= x[-1]:
                raise ManeuverError(
                    f"x_front0_m must lie in [{x[0] + self.wheelbase_m:g}, {x[-1]:g}] m so both "
                    f"wheels start on the profile, got {x_front0_m!r}"
                )
        self._x0, self._x1 = float(x[0]), float(x[-1])
        from scipy.interpolate import CubicSpline

        self._z = CubicSpline(x, z)
        self._dzdx = self._z.derivative()

    @property
    def t_end_s(self) -> float:
        """Last time in s at which the front wheel is still on the profile."""
        return (self._x1 - self.x_front0_m) / self.speed_mps

    def __call__(self, t_s: ArrayLike) -> RoadSignals:
        """Sample the road inputs at times ``t_s`` (s), each in [0, ``t_end_s``]."""
        t = _finite_array("t_s", t_s)
        xf = self.x_front0_m + self.speed_mps * t
        xr = xf - self.wheelbase_m
        tol = 1e-9 * max(1.0, abs(self._x1))
        if t.size and (np.min(t) < -1e-12 or np.max(xf) > self._x1 + tol):
            raise ManeuverError(
                f"t_s must lie in [0, {self.t_end_s:g}] s for the wheels to stay on the profile, "
                f"got [{np.min(t):g}, {np.max(t):g}]"
            )
        xf = np.clip(xf, self._x0, self._x1)
        xr = np.clip(xr, self._x0, self._x1)
        v = self.speed_mps
        return RoadSignals(self._z(xf), self._z(xr), v * self._dzdx(xf), v * self._dzdx(xr))


def half_sine_bump(
    height_m: float, length_m: float
) -> tuple[Callable[[ArrayLike], NDArray[np.float64]], Callable[[ArrayLike], NDArray[np.float64]]]:
    """Half-sine bump z(x) = height sin(pi x / length) on [0, length], 0 elsewhere.

    Parameters
    ----------
    height_m : float
        Peak height in m, finite (negative gives a dip).
    length_m : float
        Bump length along the road in m, > 0.

    Returns
    -------
    z, dzdx : callable
        ``z(x)`` in m and its slope ``dzdx(x)`` (dimensionless) for positions x in m. The slope
        jumps at both ends; ``dzdx`` returns the right-hand derivative there (height pi / length
        at x = 0, 0 at x = length).
    """
    h = _number("height_m", height_m, "m")
    length = _number("length_m", length_m, "m", positive=True)
    k = math.pi / length

    def z(x: ArrayLike) -> NDArray[np.float64]:
        xx = _finite_array("x", x)
        inside = (xx >= 0.0) & (xx <= length)
        return np.where(inside, h * np.sin(k * np.clip(xx, 0.0, length)), 0.0)

    def dzdx(x: ArrayLike) -> NDArray[np.float64]:
        xx = _finite_array("x", x)
        inside = (xx >= 0.0) & (xx < length)
        return np.where(inside, h * k * np.cos(k * np.clip(xx, 0.0, length)), 0.0)

    return z, dzdx


def bump_input(
    height_m: float,
    length_m: float,
    speed_mps: float,
    wheelbase_m: float,
    t_s: ArrayLike,
    *,
    t_start_s: float = 0.0,
) -> RoadSignals:
    """Wheel road inputs for a half-sine bump met at constant speed.

    The front wheel reaches the bump's leading edge at ``t_start_s``, the rear wheel
    wheelbase / v later; rates are the closed-form v dz/dx of ``half_sine_bump``.

    Parameters
    ----------
    height_m : float
        Peak bump height in m, finite.
    length_m : float
        Bump length in m, > 0.
    speed_mps : float
        Forward speed v in m/s, > 0.
    wheelbase_m : float
        Distance between the wheel contact points in m, > 0.
    t_s : array_like
        Sample times in s, finite.
    t_start_s : float
        Time in s at which the front wheel meets the bump; default 0.

    Returns
    -------
    RoadSignals
        zr1, zr2 in m and zr1dot, zr2dot in m/s, each with the shape of ``t_s``.
    """
    z, dzdx = half_sine_bump(height_m, length_m)
    v = _number("speed_mps", speed_mps, "m/s", positive=True)
    wb = _number("wheelbase_m", wheelbase_m, "m", positive=True)
    t0 = _number("t_start_s", t_start_s, "s")
    t = _finite_array("t_s", t_s)
    xf = v * (t - t0)
    xr = xf - wb
    return RoadSignals(z(xf), z(xr), v * dzdx(xf), v * dzdx(xr))


# --- tyre enveloping: the contact patch as a moving average of the road -------------------------


def patch_lengths(params) -> tuple[float, float]:
    """The contact-patch lengths ``patch1``, ``patch2`` [m] of a parameter set (0 when absent).

    A set without the keys rides on point contacts, as before they existed; a negative or
    non-finite length is refused naming the key (the parameter pipeline refuses it on loading;
    this guards mappings built by hand).
    """
    out = []
    for name in ("patch1", "patch2"):
        v = params[name] if name in params else 0.0
        try:
            v = float(v)
        except (TypeError, ValueError):
            raise ParameterError(f"{name} = {v!r} must be a length in m") from None
        if not math.isfinite(v) or v < 0.0:
            raise ParameterError(f"{name} = {v!r} m must be >= 0 (0 = point contact)")
        out.append(v)
    return out[0], out[1]


def envelope_gain(n: ArrayLike, patch_m: float) -> NDArray[np.float64]:
    """Gain of the contact-patch filter at spatial frequency ``n``: sinc(n L) = sin(pi n L)/(pi n L).

    The tyre is taken to respond to the road averaged over its contact length L, centred on the
    contact point (:func:`envelope`): the rectangular, single-length form of the enveloping
    filters of Beres, "Linear models of tyre enveloping properties", Int. J. Vehicle Design 8
    (1987) 485-503, and of the effective road of Schmeitz (PhD thesis, TU Delft, 2004). Its
    Fourier transform is the real, zero-phase gain returned here; in wavenumber k = 2 pi n it
    is sin(k L/2)/(k L/2), so a road PSD passes as Gd(n) sinc^2(n L). The first zero is at the
    wavelength L; above 1/L the gain falls as 1/(pi n L), which is what makes the tyre damper's
    share of the wheel load converge (the road velocity of ISO 8608 is white).

    Parameters
    ----------
    n : array_like
        Spatial frequency [cycles/m], finite.
    patch_m : float
        Contact-patch length L [m], >= 0; 0 is point contact (gain 1).

    Returns
    -------
    numpy.ndarray
        The dimensionless gain, the shape of ``n``.
    """
    length = _number("patch_m", patch_m, "m")
    if length < 0.0:
        raise ManeuverError(f"patch_m must be >= 0 m (0 = point contact), got {patch_m!r}")
    return np.sinc(_finite_array("n", n) * length)


def envelope(x_m: ArrayLike, z_m: ArrayLike, patch_m: float) -> NDArray[np.float64]:
    """The road a tyre of contact length L feels: the moving average of the profile over L.

    z_eff(x) = (1/L) * integral of z over [x - L/2, x + L/2], with z the cubic (not-a-knot)
    spline through the samples, integrated exactly by its antiderivative Z:
    z_eff = (Z(x + L/2) - Z(x - L/2))/L. On a sinusoid of spatial frequency n this is the
    sinusoid times :func:`envelope_gain` (the spectral method's filter; one definition).
    Within L/2 of either end the window is shortened to what the profile holds (centred on the
    samples it has), so give the profile L/2 of margin where the ends matter.

    Parameters
    ----------
    x_m : array_like
        Positions [m], 1-D, strictly increasing, at least 4 points.
    z_m : array_like
        Heights [m] at ``x_m``.
    patch_m : float
        Contact-patch length L [m], >= 0; 0 returns ``z_m`` unchanged.

    Returns
    -------
    numpy.ndarray
        z_eff [m] at ``x_m``.
    """
    x = _finite_array("x_m", x_m)
    z = _finite_array("z_m", z_m)
    length = _number("patch_m", patch_m, "m")
    if length < 0.0:
        raise ManeuverError(f"patch_m must be >= 0 m (0 = point contact), got {patch_m!r}")
    if x.ndim != 1 or x.size < 4 or z.shape != x.shape:
        raise ManeuverError("x_m and z_m must be 1-D of one shape with at least 4 points")
    if np.any(np.diff(x) <= 0.0):
        raise ManeuverError("x_m must be strictly increasing")
    if length == 0.0:
        return z.copy()
    from scipy.interpolate import make_interp_spline

    antiderivative = make_interp_spline(x, z, k=3).antiderivative()
    half = 0.5 * length
    lo = np.maximum(x - half, x[0])
    hi = np.minimum(x + half, x[-1])
    half_width = np.minimum(x - lo, hi - x)  # centred window, shortened at the ends
    lo, hi = x - half_width, x + half_width
    width = hi - lo
    out = z.copy()
    inside = width > 0.0
    out[inside] = (antiderivative(hi[inside]) - antiderivative(lo[inside])) / width[inside]
    return out
