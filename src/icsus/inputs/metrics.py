"""Response metrics: the one table (signal, reduction, unit), its reductions and the Wk RMS rule."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import casadi as ca
import numpy as np

from ..errors import ParameterError

__all__ = [
    "SIGNALS",
    "WK_SIGNAL",
    "METRICS",
    "ROAD_ONLY",
    "check_metrics",
    "default_discard",
    "metric_values",
    "metric_sample",
    "wk_rms_value",
    "series_metrics",
    "wk_realization",
    "wk_rms_of",
    "discard_index",
]

#: Extra signal row of road manoeuvres: the running integral of the squared Wk-weighted heave
#: acceleration from t = 0, (m/s^2)^2 s.
WK_SIGNAL = "int_aw2"

#: Signals the metrics read: states ``y, theta`` and outputs ``R1, R2, load_transfer, Dh1, Dh2``.
SIGNALS: tuple[str, ...] = ("y", "theta", "R1", "R2", "load_transfer", "Dh1", "Dh2")

#: name -> (signal, reduction, unit, description). Peaks and minima are taken over the samples of
#: the time grid; their derivative is the derivative of the sample that attains the extremum
#: (exact wherever that sample is unique, i.e. almost everywhere).
METRICS: dict[str, tuple[str, str, str, str]] = {
    "final_y": ("y", "final", "m", "heave at the end of the manoeuvre"),
    "final_theta": ("theta", "final", "rad", "pitch at the end of the manoeuvre"),
    "peak_abs_y": ("y", "peak_abs", "m", "largest |heave| over the time grid"),
    "peak_abs_theta": ("theta", "peak_abs", "rad", "largest |pitch| over the time grid"),
    "min_R1": ("R1", "min", "N", "smallest front wheel load over the time grid"),
    "min_R2": ("R2", "min", "N", "smallest rear wheel load over the time grid"),
    "max_load_transfer": (
        "load_transfer",
        "peak_abs",
        "N",
        "largest |load transfer| (R2 - R2_static) over the time grid",
    ),
    "rms_wk_accel": (
        WK_SIGNAL,
        "wk_rms",
        "m/s^2",
        "ISO 2631-1 Wk-weighted RMS heave acceleration after discard_s (road manoeuvres)",
    ),
}

#: Manoeuvres whose records have a Wk-weighted RMS (the road manoeuvres).
ROAD_ONLY: tuple[str, ...] = ("bump", "road")


def default_discard(maneuver: str, duration: float) -> float:
    """Start of the record left out of the Wk-weighted RMS, s: the discard rule.

    For ``road`` 1 s when the run is longer than 4 s (the start-up transient: a run starts at
    rest, in static equilibrium on the road heights at t = 0, with the weighting filter at
    rest), else 0; for every other manoeuvre (``bump``: the response is the whole record) 0.
    """
    return 1.0 if maneuver == "road" and duration > 4.0 else 0.0


def check_metrics(metrics: Sequence[str], man: Any = None) -> None:
    """Raise ParameterError on an unknown metric name, or ``rms_wk_accel`` off the road.

    ``man`` is anything with a ``name`` (a manoeuvre, on a time grid or not).
    """
    if isinstance(metrics, str) or not len(metrics):
        raise ParameterError("give at least one metric as a list of names")
    for name in metrics:
        if name not in METRICS:
            raise ParameterError(f"unknown metric {name!r}; choose one of: {', '.join(METRICS)}")
        if man is not None and METRICS[name][1] == "wk_rms" and man.name not in ROAD_ONLY:
            raise ParameterError(
                f"metric {name} needs a road manoeuvre ({', '.join(ROAD_ONLY)}), not {man.name!r}"
            )


def discard_index(discard_s: float, dt: float) -> int:
    """First grid sample of the Wk window: ``ceil(discard_s / dt)`` (round-off tolerant)."""
    return int(math.ceil(discard_s / dt - 1e-9))


def _window(man: Any) -> tuple[int, float]:
    """First sample of the Wk window and its length, s."""
    k = discard_index(man.discard_s, man.dt)
    return k, man.duration - k * man.dt


def wk_rms_of(q: np.ndarray, duration: float, discard_s: float) -> float:
    """``rms_wk_accel`` of one run from the samples ``q`` of :data:`WK_SIGNAL` on its uniform grid."""
    q = np.asarray(q, dtype=float)
    dt = duration / (q.size - 1)
    k = discard_index(discard_s, dt)
    return float(np.sqrt(max(q[-1] - q[k], 0.0) / (duration - k * dt)))


def wk_rms_value(S, man: Any):
    """``rms_wk_accel`` from signals ``S`` (numpy ``(..., rows, n_samples)`` or CasADi)."""
    k, span = _window(man)
    if isinstance(S, ca.MX | ca.SX | ca.DM):
        q = S[len(SIGNALS), :]
        return ca.sqrt((q[-1] - q[k]) / span)
    q = S[..., len(SIGNALS), :]
    return np.sqrt(np.maximum(q[..., -1] - q[..., k], 0.0) / span)


def _reduce(s: np.ndarray, how: str) -> np.ndarray:
    if how == "final":
        return s[..., -1]
    if how == "peak_abs":
        return np.abs(s).max(axis=-1)
    return s.min(axis=-1)


def metric_values(S: np.ndarray, metrics: Sequence[str], man: Any = None) -> np.ndarray:
    """Metrics from signal samples ``S`` of shape ``(..., rows, n_samples)``.

    ``man`` (the manoeuvre on its time grid that made ``S``) is needed for ``rms_wk_accel``.
    """
    vals = []
    for name in metrics:
        sig, red, _, _ = METRICS[name]
        if red == "wk_rms":
            if man is None or man.name not in ROAD_ONLY:
                raise ParameterError(f"metric {name} needs a road manoeuvre's signals")
            vals.append(wk_rms_value(S, man))
            continue
        vals.append(_reduce(S[..., SIGNALS.index(sig), :], red))
    return np.stack(vals, axis=-1)


def metric_sample(S: np.ndarray, metric: str) -> tuple[int, int, float]:
    """``(signal row, sample index, sign)`` such that the metric is ``sign * S[row, index]``."""
    sig, red, _, _ = METRICS[metric]
    row = SIGNALS.index(sig)
    s = S[row]
    if red == "final":
        return row, s.size - 1, 1.0
    if red == "peak_abs":
        k = int(np.argmax(np.abs(s)))
        return row, k, 1.0 if s[k] >= 0 else -1.0
    return row, int(np.argmin(s)), 1.0


def series_metrics(
    series: Mapping[str, np.ndarray], maneuver: str, wk_rms: float | None = None
) -> dict[str, float]:
    """Every metric of :data:`METRICS` a record has, from its time series ``{signal: array}``.

    The reductions of :func:`metric_values` applied to one run (:meth:`icsus.engine.simulate.SimResult.summary`);
    ``rms_wk_accel`` is ``wk_rms`` (the run's own Wk-weighted RMS) on the road manoeuvres.
    """
    out: dict[str, float] = {}
    for name, (sig, red, _, _) in METRICS.items():
        if red == "wk_rms":
            if maneuver in ROAD_ONLY and wk_rms is not None and math.isfinite(wk_rms):
                out[name] = float(wk_rms)
            continue
        if sig in series:
            out[name] = float(_reduce(np.asarray(series[sig], dtype=float), red))
    return out


def wk_realization() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """State-space ``(A, B, C)`` of the ISO 2631-1 Wk weighting: ``z' = A z + B a``, ``a_w = C z``.

    The controllable canonical (companion) realization of ``icsus.inputs.comfort.weighting_filter("Wk")``
    (8 states, strictly proper, so no feedthrough), written in the time scale 1/w0 with
    w0 = den[-1]**(1/8) = 40.2 rad/s, i.e. the diagonal similarity ``z_k -> z_k w0**k`` of the
    textbook form. That keeps the coefficients within 1 to 1.6e3 instead of 1 to 7e12, so CVODES's
    absolute tolerance and the matrix exponential see states of comparable size; the transfer
    function is the same (``tests/test_wk_metric.py`` checks it against ``weighting_response``).
    """
    from .comfort import weighting_filter  # noqa: PLC0415

    num, den = weighting_filter("Wk")
    n = den.size - 1
    w0 = den[-1] ** (1.0 / n)
    k = np.arange(n + 1)
    a = den / w0**k
    b = np.concatenate([np.zeros(n + 1 - num.size), num]) / w0**k
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = -a[:0:-1]
    B = np.zeros(n)
    B[-1] = 1.0
    C = b[:0:-1] - b[0] * a[:0:-1]
    if b[0] != 0.0:  # pragma: no cover - Wk is strictly proper
        raise AssertionError("Wk weighting is expected to be strictly proper")
    return w0 * A, w0 * B, C
