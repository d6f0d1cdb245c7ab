"""Validity checks: where a result has left the model's idealization, as one list of warnings.

Every analysis that runs a model (``simulate``, ``sweep``, ``ride``, ``frf``) reports the same
kinds, built here and nowhere else:

``negative_wheel_load``
    A wheel load below zero in a model whose contact is bilateral (rigid wheels, and the linear
    tyre as long as it may pull): the road would have to hold the wheel down.
``travel_beyond_stroke``
    Wheel travel from static beyond the stroke (``bump1``/``bump2`` in compression,
    ``droop1``/``droop2`` in extension) in a model without stops.
``large_angle``
    A pitch |theta| beyond :data:`SMALL_ANGLE_BOUND` in the linear kinematics, whose Taylor
    forms then lose their accuracy.
``dlc_above_third``
    A dynamic load coefficient above 1/3: the load leaves zero fewer than three standard
    deviations away, so lift-off is frequent and the Gaussian lift probability (computed from a
    linear, bilateral model) stops being meaningful.

A warning is a kind and a one-line message. :func:`emit` prints one stderr line per kind;
:func:`as_json` is the ``warnings`` list of ``--json``. Exit status stays 0: the numbers are
the model's, the warning says how far to trust them.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, TextIO

import numpy as np

from ..params import STOPS, STROKE_NAMES  # the stops and stroke keys, defined once (params)

__all__ = [
    "KINDS",
    "SMALL_ANGLE_BOUND",
    "DLC_LIMIT",
    "STROKE_NAMES",
    "ValidityWarning",
    "stroke",
    "bilateral",
    "check_time_history",
    "check_statistics",
    "check_operating_point",
    "check_sweep",
    "emit",
    "as_json",
    "merge",
]

#: The kinds of warning and what each means (the module docstring has the detail).
KINDS: dict[str, str] = {
    "negative_wheel_load": "a wheel load below zero in a bilateral contact model",
    "travel_beyond_stroke": "wheel travel beyond the stroke in a model without stops",
    "large_angle": "pitch beyond the small-angle bound of the linear kinematics",
    "dlc_above_third": "a dynamic load coefficient above 1/3",
}

#: Largest |theta| [rad] the linear kinematics is trusted at: 0.1 rad (5.7 deg), where
#: sin(theta) = theta within 0.17 % and cos(theta) = 1 within 0.5 % of theta's own scale
#: (1 - cos 0.1 = 0.005). Beyond it the Taylor forms of the thesis's §4 drift from the
#: exact trigonometry faster than the model's other idealizations.
SMALL_ANGLE_BOUND = 0.1

#: DLC above which the Gaussian lift probability Phi(-1/DLC) > Phi(-3) = 0.13 % is no longer
#: the tail of a linear, bilateral load but a regular event the model does not contain.
DLC_LIMIT = 1.0 / 3.0


@dataclass(frozen=True)
class ValidityWarning:
    """One warning: its kind (a key of :data:`KINDS`) and a one-line message."""

    kind: str
    message: str

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown validity kind {self.kind!r}")
        if "\n" in self.message:
            raise ValueError("a validity message is one line")

    def to_dict(self) -> dict[str, str]:
        return {"kind": self.kind, "message": self.message}


def stroke(params: Mapping[str, float]) -> dict[str, float]:
    """The stroke keys a set gives (:data:`STROKE_NAMES`, m); absent keys are not checked."""
    out = {}
    for name in STROKE_NAMES:
        if name in params:
            v = float(np.max(params[name]))
            if math.isfinite(v) and v > 0.0:  # 0: not given (icsus.params' no-travel default)
                out[name] = v
    return out


def bilateral(model: Any) -> bool:
    """Whether the model's wheel-road contact can pull (every contact unless it says otherwise).

    A model declares a unilateral tyre by ``unilateral = True`` (the tyred models: the tyre
    pushes and never pulls); the rigid wheels of the thesis are bilateral.
    """
    return not bool(getattr(model, "unilateral", False))


def _has_stops(model: Any, params: Mapping[str, float]) -> bool:
    """A stop coefficient above zero (a set without stop keys has them 0: no stops)."""
    return bool(getattr(model, "stops", False)) or any(
        float(np.max(params[n])) > 0.0 for n in STOPS if n in params
    )


def _linear(model: Any) -> bool:
    return getattr(model, "kinematics", "linear") == "linear"


def _travel_warnings(
    travel: Mapping[str, tuple[float, float]], params: Mapping[str, float], what: str
) -> list[ValidityWarning]:
    """``travel``: wheel "1"/"2" -> (largest compression, largest extension) from static [m]."""
    limits = stroke(params)
    over = []
    for i, (bump, droop) in travel.items():
        for name, value in ((f"bump{i}", bump), (f"droop{i}", droop)):
            if name in limits and value > limits[name]:
                over.append(f"{name} {1e3 * value:.1f} mm > {1e3 * limits[name]:.1f} mm")
    if not over:
        return []
    return [
        ValidityWarning(
            "travel_beyond_stroke",
            f"{what} goes beyond the stroke ({'; '.join(over)}) and the model has no stops",
        )
    ]


def check_time_history(
    model: Any,
    params: Mapping[str, float],
    series: Mapping[str, np.ndarray],
    *,
    static: Mapping[str, float] | None = None,
) -> list[ValidityWarning]:
    """The warnings of one run (``simulate``, a ``sweep`` variant, a ``ride --method time`` seed).

    Parameters
    ----------
    model : Model
        The model run (its ``kinematics``; ``unilateral`` and ``stops`` when it declares them).
    params : mapping
        Its parameter set (the stroke keys, when given, are checked).
    series : mapping
        Time series by name; those used when present: ``R1``, ``R2`` (wheel loads, N),
        ``q1``, ``q2`` (the travel the stroke keys and the end stops are measured on,
        compression positive from static, m: the wheel's, or a telescopic fork's along its
        axis), else ``Dh1``, ``Dh2`` (chassis height above the axle, extension positive, m), and
        ``theta`` (pitch, rad).
    static : mapping, optional
        Static ``Dh1``, ``Dh2`` [m] the travel is measured from; default the first sample (a
        run that starts at static equilibrium, as ``simulate`` does by default).

    Returns
    -------
    list of ValidityWarning
        At most one per kind, in :data:`KINDS` order; empty for a run inside the model's validity.
    """
    out: list[ValidityWarning] = []
    if bilateral(model):
        low = []
        for i in ("1", "2"):
            r = series.get(f"R{i}")
            if r is not None and np.size(r) and float(np.min(r)) < 0.0:
                r = np.asarray(r, dtype=float)
                low.append(
                    f"R{i} down to {float(np.min(r)):.4g} N ({np.mean(r < 0):.1%} of the time)"
                )
        if low:
            out.append(
                ValidityWarning(
                    "negative_wheel_load",
                    f"negative wheel load in a bilateral contact model: {'; '.join(low)} "
                    "(the road would hold the wheel down)",
                )
            )
    if not _has_stops(model, params):
        travel = {}
        for i in ("1", "2"):
            q = series.get(f"q{i}")
            if q is not None and np.size(q):  # the stops' own travel (a fork's: along its axis)
                q = np.asarray(q, dtype=float)
                travel[i] = (float(np.max(q)), float(-np.min(q)))
                continue
            dh = series.get(f"Dh{i}")
            if dh is None or not np.size(dh):
                continue
            dh = np.asarray(dh, dtype=float)
            ref = float(static[f"Dh{i}"]) if static and f"Dh{i}" in static else float(dh[0])
            q = ref - dh  # compression positive
            travel[i] = (float(np.max(q)), float(-np.min(q)))
        out += _travel_warnings(travel, params, "the wheel travel")
    theta = series.get("theta")
    if _linear(model) and theta is not None and np.size(theta):
        peak = float(np.max(np.abs(theta)))
        if peak > SMALL_ANGLE_BOUND:
            out.append(
                ValidityWarning(
                    "large_angle",
                    f"|theta| reaches {peak:.4g} rad ({math.degrees(peak):.4g} deg), beyond the "
                    f"{SMALL_ANGLE_BOUND:g} rad small-angle bound of the linear kinematics "
                    "(try --kinematics exact)",
                )
            )
    return out


def check_statistics(
    model: Any,
    params: Mapping[str, float],
    *,
    dlc: Mapping[str, float] | None = None,
    travel_rms: Mapping[str, float] | None = None,
    theta_rms: float | None = None,
    sigmas: float = 3.0,
) -> list[ValidityWarning]:
    """The warnings of a stationary random response given by its standard deviations (spectral ride).

    A Gaussian response leaves its ``sigmas``-sigma band 0.27 % of the time (3 sigma): travel
    and pitch are checked at that level, the wheel loads by their DLC.

    Parameters
    ----------
    model, params
        As for :func:`check_time_history`.
    dlc : mapping, optional
        Wheel "1"/"2" -> dynamic load coefficient sigma(R)/R_static.
    travel_rms : mapping, optional
        Wheel "1"/"2" -> RMS suspension travel [m].
    theta_rms : float, optional
        RMS pitch [rad].
    sigmas : float
        The level of the travel and pitch checks, default 3.
    """
    out: list[ValidityWarning] = []
    finite = {i: d for i, d in (dlc or {}).items() if d is not None and math.isfinite(d)}
    high = {i: d for i, d in finite.items() if d > DLC_LIMIT}
    if high:
        shown = ", ".join(f"R{i}_dlc = {d:.3g}" for i, d in sorted(high.items()))
        out.append(
            ValidityWarning(
                "dlc_above_third",
                f"{shown} above 1/3: the wheel load reaches zero within 3 standard deviations, "
                "lift-off is frequent and the Gaussian lift probability of this linear, "
                "bilateral model is not meaningful (try --method time)",
            )
        )
    if travel_rms and not _has_stops(model, params):
        travel = {
            i: (sigmas * s, sigmas * s)
            for i, s in travel_rms.items()
            if s is not None and math.isfinite(s)
        }
        out += _travel_warnings(travel, params, f"{sigmas:g} sigma of the wheel travel")
    if _linear(model) and theta_rms is not None and math.isfinite(theta_rms):
        if sigmas * theta_rms > SMALL_ANGLE_BOUND:
            out.append(
                ValidityWarning(
                    "large_angle",
                    f"{sigmas:g} sigma of the pitch is {sigmas * theta_rms:.4g} rad, beyond the "
                    f"{SMALL_ANGLE_BOUND:g} rad small-angle bound of the linear kinematics",
                )
            )
    return out


def check_operating_point(
    model: Any, params: Mapping[str, float], ss: Any
) -> list[ValidityWarning]:
    """The warnings of a linearization point (``frf``, ``modes``): the static wheel loads of a
    bilateral model and the static pitch of the linear kinematics.

    Parameters
    ----------
    model, params
        As for :func:`check_time_history`.
    ss : StateSpace
        From :func:`icsus.analysis.linear.linearize`: its operating point ``x0`` and outputs ``y0``.
    """
    series = {}
    for i in ("1", "2"):
        if f"R{i}" in ss.output_names:
            series[f"R{i}"] = np.array([float(ss.y0[ss.output_names.index(f"R{i}")])])
    if "theta" in ss.state_names:
        series["theta"] = np.array([float(ss.x0[ss.state_names.index("theta")])])
    return check_time_history(model, params, series)


def check_sweep(model: Any, metrics: Mapping[str, np.ndarray]) -> list[ValidityWarning]:
    """The warnings a sweep's metrics can show (``sweep`` keeps metrics, not time histories):
    a negative ``min_R1``/``min_R2`` in a bilateral model, ``peak_abs_theta`` beyond the
    small-angle bound in the linear kinematics; each message counts the variants."""
    out: list[ValidityWarning] = []
    if bilateral(model):
        low = []
        for name in ("min_R1", "min_R2"):
            if name in metrics:
                a = np.asarray(metrics[name], dtype=float)
                bad = np.isfinite(a) & (a < 0.0)
                if bad.any():
                    low.append(
                        f"{name} down to {float(np.min(a[bad])):.4g} N in {int(bad.sum())} of {a.size} variants"
                    )
        if low:
            out.append(
                ValidityWarning(
                    "negative_wheel_load",
                    f"negative wheel load in a bilateral contact model: {'; '.join(low)}",
                )
            )
    if _linear(model) and "peak_abs_theta" in metrics:
        a = np.asarray(metrics["peak_abs_theta"], dtype=float)
        bad = np.isfinite(a) & (a > SMALL_ANGLE_BOUND)
        if bad.any():
            out.append(
                ValidityWarning(
                    "large_angle",
                    f"peak |theta| beyond the {SMALL_ANGLE_BOUND:g} rad small-angle bound of the "
                    f"linear kinematics in {int(bad.sum())} of {a.size} variants (up to "
                    f"{float(np.max(a[bad])):.4g} rad; try --kinematics exact)",
                )
            )
    return out


def merge(warnings: Iterable[ValidityWarning]) -> list[ValidityWarning]:
    """One warning per kind (the first message of each), in :data:`KINDS` order."""
    first: dict[str, ValidityWarning] = {}
    for w in warnings:
        first.setdefault(w.kind, w)
    return [first[k] for k in KINDS if k in first]


def emit(warnings: Iterable[ValidityWarning], stream: TextIO | None = None) -> None:
    """Print one line per kind to ``stream`` (default stderr): ``warning: <kind>: <message>``."""
    stream = sys.stderr if stream is None else stream
    for w in merge(warnings):
        print(f"warning: {w.kind}: {w.message}", file=stream)


def as_json(warnings: Iterable[ValidityWarning]) -> list[dict[str, str]]:
    """The ``warnings`` list of ``--json``: ``[{"kind", "message"}]``, one per kind."""
    return [w.to_dict() for w in merge(warnings)]
