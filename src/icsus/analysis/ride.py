"""Ride analysis: ISO 8608 road spectra through the linearized model to RMS comfort, road holding, travel."""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import linalg as scipy_linalg
from scipy.special import ndtr

from ..engine import validity
from ..engine.model import Model
from ..engine.model import model as load_model
from ..errors import IcsusError, ParameterError
from ..inputs.comfort import (
    CREST_FACTOR_LIMIT,
    MTVV_TAU_S,
    comfort_label,
    crest_factor,
    mtvv,
    vector_sum,
    weight_signal,
    weighting_response,
)
from ..inputs.maneuvers import Road
from ..inputs.road import ISO8608_CLASSES, envelope_gain, patch_lengths, road_psd
from ..limits import check_speed
from ..params import PARAMETER_SPECS
from .linear import StateSpace, frf, linearize

__all__ = [
    "RIDE_QUANTITIES",
    "DEFAULT_BAND",
    "DEFAULT_WHEELS",
    "CONVERGENCE_RTOL",
    "road_response",
    "FS_HZ",
    "RideResult",
    "seat_accelerations",
    "ride",
    "ride_spectral",
    "ride_time",
    "road_temporal_psd",
    "CARPET_QUANTITIES",
    "ride_carpet",
]

#: Default frequency band of the ride integrals [Hz] (ISO 2631-1 evaluates 0.5-80 Hz).
DEFAULT_BAND = (0.5, 80.0)

#: Wheel model of a ride analysis named by a string: tyred, the one whose figures converge with
#: the band (a rigid wheel passes the road's velocity and acceleration to the chassis unfiltered).
DEFAULT_WHEELS = "tyred"

#: A reported RMS changes by less than this, relative, when the upper band edge moves to ten
#: times its value; a quantity that changes by more is not reported (:attr:`RideResult.refused`).
CONVERGENCE_RTOL = 0.01

#: Sampling rate of the time method [Hz]: the digital Wk/Wd filters need > 200 Hz and are
#: within 1.4 % of the analog weighting up to 80 Hz at 1000 Hz (see :func:`icsus.inputs.comfort.weight_signal`).
#: Its Nyquist frequency, FS_HZ/2, is the upper limit of any band.
FS_HZ = 1000.0

#: The quantities of a ride analysis: name -> (unit, meaning). ``*_dlc`` are dimensionless.
RIDE_QUANTITIES: dict[str, tuple[str, str]] = {
    "cg_accel": ("m/s^2", "heave acceleration at the sprung centre of mass"),
    "seat_accel": ("m/s^2", "vertical acceleration at the seat, y'' - x_seat theta''"),
    "seat_wk_accel": ("m/s^2", "vertical seat acceleration, ISO 2631-1 Wk weighted"),
    "rider_wk_accel": (
        "m/s^2",
        "rider's upper-body vertical acceleration, ISO 2631-1 Wk weighted (a rigid rider's is "
        "the seat's)",
    ),
    "seat_accel_x": ("m/s^2", "fore-aft acceleration at the seat from pitch, z_seat theta''"),
    "seat_wd_accel_x": ("m/s^2", "fore-aft seat acceleration, ISO 2631-1 Wd weighted"),
    "R1_dlc": ("1", "front dynamic load coefficient sigma(R1 - R1_static)/R1_static"),
    "R2_dlc": ("1", "rear dynamic load coefficient sigma(R2 - R2_static)/R2_static"),
    "travel1": ("m", "front suspension travel Dh1 (chassis above the wheel, extension positive)"),
    "travel2": ("m", "rear suspension travel Dh2 (chassis above the wheel, extension positive)"),
}

#: a_v, the ISO 2631-1 vibration total value over the seat axes (not a PSD: a sum of two).
A_V = ("a_v", "m/s^2", "ISO 2631-1 vibration total value at the seat, comfort factors (x, y, z)")

# model outputs each quantity is built from (theta for the small-angle check); a seated
# rider's model adds its upper body's acceleration (derivation/rider.py)
_OUTPUTS = ("yddot", "thetaddot", "R1", "R2", "Dh1", "Dh2", "theta")
_RIDER_OUTPUT = "y_rddot"


def _outputs(ss: StateSpace) -> tuple[str, ...]:
    """The model outputs the ride quantities are built from, for this model."""
    return _OUTPUTS + ((_RIDER_OUTPUT,) if _RIDER_OUTPUT in ss.output_names else ())


_RTOL_GRID = (
    1e-6  # relative change of every RMS between two grid doublings that counts as converged
)
_N_START = 513
_N_MAX = 2**17 + 1


def road_temporal_psd(f_hz: Any, road_class: str, speed: float) -> np.ndarray:
    """One-sided temporal PSD of the road height under a wheel, Gz(f) = Gd(f/v)/v [m^2/Hz].

    Parameters
    ----------
    f_hz : array_like
        Frequencies [Hz], > 0.
    road_class : {"A", ..., "H"}
        ISO 8608 class (geometric-mean Gd(n0), :func:`icsus.inputs.road.road_psd`).
    speed : float
        Forward speed v [m/s], > 0.
    """
    v = _speed(speed)
    return road_psd(np.asarray(f_hz, dtype=float) / v, _road_class(road_class)) / v


def _road_class(road_class: object) -> str:
    if not isinstance(road_class, str) or road_class.upper() not in ISO8608_CLASSES:
        raise IcsusError(
            f"unknown road class {road_class!r}; expected one of {', '.join(ISO8608_CLASSES)}"
        )
    return road_class.upper()


def _speed(speed: object) -> float:
    if isinstance(speed, bool) or not isinstance(speed, numbers.Real) or not math.isfinite(speed):
        raise IcsusError(f"speed {speed!r} must be a finite number in m/s")
    if speed <= 0:
        raise IcsusError(f"speed {speed!r} m/s must be > 0")
    return check_speed(speed, "speed")  # the one physical range of a speed


def _band(band: Sequence[float]) -> tuple[float, float]:
    try:
        lo, hi = (float(b) for b in band)
    except (TypeError, ValueError):
        raise IcsusError(f"band {band!r} must be two frequencies LO, HI in Hz") from None
    nyq = FS_HZ / 2
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi <= nyq):
        raise IcsusError(
            f"band {lo:g}:{hi:g} Hz must satisfy 0 < LO < HI <= {nyq:g} Hz "
            f"(the Nyquist frequency of the {FS_HZ:g} Hz sample grid)"
        )
    return lo, hi


def _seat(params: Mapping[str, float]) -> tuple[float, float]:
    missing = [n for n in ("x_seat", "z_seat") if n not in params]
    if missing:
        raise ParameterError(
            f"the parameter set has no {' and '.join(missing)}: the seat point is needed for ride comfort"
        )
    return float(params["x_seat"]), float(params["z_seat"])


def seat_accelerations(params: Mapping[str, float], yddot: Any, thetaddot: Any) -> tuple[Any, Any]:
    """The rider's seat accelerations from the chassis's heave and pitch accelerations.

    Parameters
    ----------
    params : Mapping[str, float]
        Holds ``x_seat``, ``z_seat``: the seat point from the sprung centre of mass, x forward and
        z up [m].
    yddot, thetaddot : array_like
        Heave [m/s^2] and pitch [rad/s^2, positive nose-down] accelerations: samples of a run,
        or their frequency responses (the relation is linear).

    Returns
    -------
    tuple
        Vertical ``yddot - x_seat*thetaddot`` and fore-aft ``z_seat*thetaddot`` [m/s^2].

    Raises
    ------
    ParameterError
        When the set has no seat point.
    """
    x_seat, z_seat = _seat(params)
    return yddot - x_seat * thetaddot, z_seat * thetaddot


@dataclass(frozen=True)
class RideResult:
    """RMS ride figures and the response PSDs of one model on one road at one speed.

    Attributes
    ----------
    model : str
        Model name with its variant, e.g. ``"hybrid (linear kinematics, tyred wheels)"``.
    method : {"spectral", "time"}
    road_class : str
    speed : float
        [m/s]
    band : (float, float)
        Frequency band of the integrals [Hz].
    rms : dict
        :data:`RIDE_QUANTITIES` and ``a_v`` -> RMS (``inf`` where a rigid-body mode makes it
        unbounded, NaN, JSON null, where it is refused for not converging with the band).
    infinite : dict
        Quantity -> the reason its RMS is infinite.
    refused : dict
        Quantity -> the one-line reason it is not reported: its RMS moves by more than
        :data:`CONVERGENCE_RTOL` when the band's upper edge moves to ten times its value.
    static : dict
        ``R1_static``, ``R2_static`` [N].
    lift_probability : dict
        ``1``/``2`` -> P(R_i < 0) for a Gaussian load of that DLC, Phi(-1/DLC); NaN (JSON null)
        when the DLC is infinite.
    f : ndarray
        Frequency grid [Hz] of :attr:`psd` (the converged spectral grid, or the periodogram's).
    psd : dict
        Quantity -> one-sided PSD [unit^2/Hz] over :attr:`f`, plus ``road`` (Gz, m^2/Hz).
    grid : dict
        Spectral: ``n`` points and the last relative change ``rel_change``; time: ``seeds``,
        ``duration_s``, ``discard_s``, ``fs_hz``.
    stderr : dict
        Time method: standard error of each mean RMS over the seeds.
    vdv_seat : float or None
        Time method: mean Wk-weighted vibration dose value at the seat [m/s^1.75] over the kept
        record of ``grid["duration_s"] - grid["discard_s"]`` seconds.
    patch : (float, float)
        Contact-patch lengths ``patch1``, ``patch2`` the road went through [m] (0 = point contact).
    comfort : str or None
        ISO 2631-1 Annex C reaction to ``a_v`` (:func:`icsus.inputs.comfort.comfort_label`).
    crest_factor, mtvv : float or None
        Time method: mean over the seeds of the crest factor and of the MTVV (running RMS,
        tau = 1 s) of the seat's Wk-weighted vertical acceleration (ISO 2631-1 §6.2.1, §6.3.1).
    lift_fraction : dict
        Time method: ``1``/``2`` -> fraction of the kept time the wheel load is below zero (a
        unilateral tyre is off the road; a bilateral model's contact would pull).
    notes : list of str
        One-line caveats: crest factor above 9, a layout without pitch restraint.
    warnings : list of ValidityWarning
        :mod:`icsus.engine.validity` warnings of the run.
    """

    model: str
    method: str
    road_class: str
    speed: float
    band: tuple[float, float]
    rms: dict[str, float]
    infinite: dict[str, str]
    static: dict[str, float]
    lift_probability: dict[str, float]
    f: np.ndarray
    psd: dict[str, np.ndarray]
    grid: dict[str, Any]
    stderr: dict[str, float] = field(default_factory=dict)
    vdv_seat: float | None = None
    refused: dict[str, str] = field(default_factory=dict)
    patch: tuple[float, float] = (0.0, 0.0)
    comfort: str | None = None
    crest_factor: float | None = None
    mtvv: float | None = None
    lift_fraction: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    warnings: list[validity.ValidityWarning] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (infinite values as the string ``"inf"`` with their reason,
        refused ones as null with theirs)."""

        def num(v: float | None) -> float | str | None:
            if v is None or math.isnan(v):
                return None
            return "inf" if math.isinf(v) else float(v)

        rms = {k: num(v) for k, v in self.rms.items()}
        if self.vdv_seat is not None:
            rms["vdv_seat"] = float(self.vdv_seat)
        time = self.method == "time"
        return {
            "model": self.model,
            "method": self.method,
            "road_class": self.road_class,
            "speed_mps": self.speed,
            "band_hz": list(self.band),
            "patch_m": {"1": self.patch[0], "2": self.patch[1]},
            "rms": rms,
            "units": {k: u for k, (u, _) in RIDE_QUANTITIES.items()}
            | {A_V[0]: A_V[1]}
            | ({"vdv_seat": "m/s^1.75"} if self.vdv_seat is not None else {}),
            "a_v": num(self.rms.get("a_v")),
            "comfort": self.comfort,
            **({"crest_factor": num(self.crest_factor), "mtvv": num(self.mtvv)} if time else {}),
            **({"lift_fraction": dict(self.lift_fraction)} if time else {}),
            "infinite": dict(self.infinite),
            "refused": dict(self.refused),
            "static": dict(self.static),
            "lift_probability": {k: num(v) for k, v in self.lift_probability.items()},
            "grid": dict(self.grid),
            "stderr": dict(self.stderr),
            "notes": list(self.notes),
            "warnings": validity.as_json(self.warnings),
        }

    def to_xarray(self):
        """The PSDs as an ``xarray.Dataset`` over ``f`` with the RMS values as attributes."""
        import xarray as xr

        data = {}
        for k, v in self.psd.items():
            unit = "m" if k == "road" else RIDE_QUANTITIES[k][0]
            meaning = "road height under the front wheel" if k == "road" else RIDE_QUANTITIES[k][1]
            data[f"psd_{k}"] = xr.DataArray(
                np.asarray(v, dtype=float),
                dims=("f",),
                attrs={"units": f"({unit})^2/Hz", "long_name": f"one-sided PSD of {meaning}"},
            )
        ds = xr.Dataset(data, coords={"f": ("f", np.asarray(self.f), {"units": "Hz"})})
        ds.attrs.update(
            {
                "title": f"icsus ride: {self.model}, ISO 8608 class {self.road_class} "
                f"at {self.speed:g} m/s ({self.method} method)",
                "band_hz": list(self.band),
            }
        )
        for k, v in self.rms.items():
            ds.attrs[f"rms_{k}"] = float(v)
        ds.attrs["patch_m"] = list(self.patch)
        if self.vdv_seat is not None:
            ds.attrs["vdv_seat"] = float(self.vdv_seat)
        return ds


def _label(m: Model) -> str:
    return f"{m.name} ({m.variant})"


def _quantities(
    h: Mapping[str, Any],
    params: Mapping[str, float],
    static: Mapping[str, float],
    wk: Any = 1.0,
    wd: Any = 1.0,
) -> dict[str, Any]:
    """The ride quantities from the responses ``h`` of the model outputs (:data:`_OUTPUTS`)."""
    seat, seat_x = seat_accelerations(params, h["yddot"], h["thetaddot"])
    return {
        "cg_accel": h["yddot"],
        "seat_accel": seat,
        "seat_wk_accel": seat * wk,
        "rider_wk_accel": h.get(_RIDER_OUTPUT, seat) * wk,
        "seat_accel_x": seat_x,
        "seat_wd_accel_x": seat_x * wd,
        "R1_dlc": h["R1"] / static["R1_static"],
        "R2_dlc": h["R2"] / static["R2_static"],
        "travel1": h["Dh1"],
        "travel2": h["Dh2"],
    }


def road_response(
    ss: StateSpace,
    params: Mapping[str, float],
    f: Any,
    v: float,
    outputs: Sequence[str] | None = None,
) -> dict[str, np.ndarray]:
    """Complex responses of model outputs to the road height under the front wheel, each tyre
    seeing the road through its contact patch.

    H_o(f) = H_o,zr1(f) P1(f/v) + H_o,zr2(f) P2(f/v) exp(-j 2 pi f (L1+L2)/v), where H_o,zri is
    the response to the road under wheel i (with its rate s zr_i) and Pi the contact-patch gain
    :func:`icsus.inputs.road.envelope_gain` of length ``patch_i`` (1 for point contact): the rear
    wheel meets the front's road (L1+L2)/v later, each tyre averaging it over its own patch.

    Parameters
    ----------
    ss : StateSpace
        The linearized model (:func:`icsus.analysis.linear.linearize`).
    params : mapping
        Its parameter set (``L1``, ``L2``; ``patch1``, ``patch2`` when given).
    f : array_like
        Frequencies [Hz], > 0.
    v : float
        Speed [m/s], > 0.
    outputs : sequence of str, optional
        Model outputs (or states) to return; default those the ride quantities are built from.
    """
    outputs = _outputs(ss) if outputs is None else outputs
    f = np.asarray(f, dtype=float)
    p1, p2 = patch_lengths(params)
    res = frf(ss, params, ["zr1", "zr2"], list(outputs), f)
    tau = (float(params["L1"]) + float(params["L2"])) / v
    g1 = envelope_gain(f / v, p1)
    g2 = envelope_gain(f / v, p2) * np.exp(-2j * np.pi * f * tau)
    return {o: res(o, "zr1") * g1 + res(o, "zr2") * g2 for o in outputs}


def _transfer(
    ss: StateSpace, params: Mapping[str, float], f: np.ndarray, v: float
) -> dict[str, np.ndarray]:
    """Complex responses of every ride quantity to the road height under the front wheel."""
    h = road_response(ss, params, f, v)
    wk, wd = weighting_response(f, "Wk"), weighting_response(f, "Wd")
    return _quantities(h, params, _static_loads(ss), wk, wd)


def _stroke_scale(ss: StateSpace, wheel: str) -> float:
    """|dq_i/dDh_i| of the linearization: the RMS of the travel the strokes and stops are
    measured on (``q_i``, a telescopic fork's along its axis) per RMS of ``Dh_i`` (the ride's
    ``travel_i``); 1 for a swingarm wheel (``q_i = -Dh_i``), 1/cos(rake) for a fork. Rows
    that are not proportional (no such output) keep 1."""
    names = ss.output_names
    if f"q{wheel}" not in names or f"Dh{wheel}" not in names:
        return 1.0
    iq, idh = names.index(f"q{wheel}"), names.index(f"Dh{wheel}")
    q = np.concatenate([np.ravel(ss.C[iq]), np.ravel(ss.D[iq])])
    dh = np.concatenate([np.ravel(ss.C[idh]), np.ravel(ss.D[idh])])
    if not np.any(dh):
        return 1.0
    factor = float(q @ dh / (dh @ dh))
    if not np.allclose(q, factor * dh, rtol=1e-9, atol=1e-12 * np.abs(q).max()):
        return 1.0
    return abs(factor)


def _static_loads(ss: StateSpace) -> dict[str, float]:
    out = {}
    for i in ("1", "2"):
        r = float(ss.y0[ss.output_names.index(f"R{i}")])
        if not r > 0:
            raise IcsusError(
                f"static wheel load R{i} = {r:g} N is not positive: no ride on this set"
            )
        out[f"R{i}_static"] = r
    return out


def _unbounded(ss: StateSpace, params: Mapping[str, float], v: float) -> dict[str, str]:
    """Quantities without a stationary RMS: the road excites a rigid-body or an unstable mode.

    A rigid-body mode (eigenvalue 0) shows as a response that grows like 1/f or faster as
    f -> 0 (tested at 1e-3 and 1e-4 Hz, relative to the band's response). An unstable mode
    (Re s > 0) leaves the frequency response finite but the time response diverges; it counts
    when its residue in the quantity's road response, (C v)(w^H B u(s))/(w^H v) at the pole, is
    not negligible against the band's response.
    """
    eig, vl, vr = scipy_linalg.eig(ss.A, left=True, right=True)
    scale = max(1.0, float(np.max(np.abs(eig))))
    ref = _transfer(ss, params, np.geomspace(0.5, 20.0, 9), v)
    big = {k: float(np.max(np.abs(h))) for k, h in ref.items()}
    out: dict[str, str] = {}
    if np.any(np.abs(eig) < 1e-9 * scale):
        low = _transfer(ss, params, np.array([1e-3, 1e-4]), v)
        for k, h in low.items():
            a, b = np.abs(h)
            if b > 3.0 * a and b > 1e-6 * big[k]:
                out[k] = (
                    "a rigid-body mode (eigenvalue 0 of the linearization) is excited by the road: "
                    "the response grows without bound, it has no stationary RMS"
                )
    static = _static_loads(ss)
    tau = (float(params["L1"]) + float(params["L2"])) / v
    idx = {n: i for i, n in enumerate(ss.input_names)}
    rows = {o: ss.C[ss.output_names.index(o)] for o in _outputs(ss)}
    for k in np.flatnonzero(eig.real > 1e-9 * scale):
        lam = complex(eig[k])
        u = np.zeros(len(ss.input_names), dtype=complex)
        for wheel, gain in (("1", 1.0), ("2", np.exp(-lam * tau))):
            u[idx[f"zr{wheel}"]] += gain
            u[idx[f"zr{wheel}dot"]] += lam * gain
        w, x = vl[:, k], vr[:, k]
        excite = (w.conj() @ ss.B @ u) / (w.conj() @ x)
        res = _quantities({o: (rows[o] @ x) * excite for o in rows}, params, static)
        for q, r in res.items():
            if q not in out and abs(r) > 1e-8 * big[q] * abs(lam):
                out[q] = (
                    f"an unstable mode (eigenvalue {lam.real:+.4g} 1/s of the linearization) is "
                    "excited by the road: the response diverges, it has no stationary RMS"
                )
    return out


_ACCELERATIONS = (
    "cg_accel",
    "seat_accel",
    "seat_wk_accel",
    "rider_wk_accel",
    "seat_accel_x",
    "seat_wd_accel_x",
)


def _simpson(y, x) -> float:
    """``scipy.integrate.simpson(y, x=x)``, imported late: scipy.integrate imports scipy.optimize,
    a fifth of a second of every command's start."""
    from scipy.integrate import simpson

    return simpson(y, x=x)


def _unconverged(
    m: Model,
    ss: StateSpace,
    params: Mapping[str, float],
    v: float,
    band: tuple[float, float],
    skip: Mapping[str, str],
) -> dict[str, str]:
    """Quantities whose RMS is set by the band's upper edge: they are refused, not reported.

    The RMS over [lo, hi] is compared with the RMS over [lo, 10 hi] (Simpson in ln f on 4097
    points each side of hi); a change above :data:`CONVERGENCE_RTOL` means the figure is the
    band edge's, not the bike's. The same test decides for the spectral and the time method
    (which cannot reach beyond its sampling rate's Nyquist frequency).
    """
    lo, hi = band
    far = 10.0 * hi
    parts = []
    for a, b in ((lo, hi), (hi, far)):
        f = np.geomspace(a, b, 4097)
        gz = road_psd(f / v, "A") / v  # the class scales every quantity alike
        parts.append(
            {
                k: float(_simpson(np.abs(h) ** 2 * gz * f, np.log(f)))
                for k, h in _transfer(ss, params, f, v).items()
            }
        )
    inside, tail = parts
    p1, p2 = patch_lengths(params)
    out = {}
    for k, var in inside.items():
        if k in skip or not var > 0:
            continue
        change = math.sqrt(1.0 + tail[k] / var) - 1.0
        if change <= CONVERGENCE_RTOL:
            continue
        why = (
            f"not converged: its RMS grows by {change:.1%} when the band's upper edge moves "
            f"from {hi:g} to {far:g} Hz, so the figure is the band edge's"
        )
        if m.wheels == "rigid":
            what = "acceleration" if k in _ACCELERATIONS else "velocity"
            why += (
                f" (a rigid wheel passes the road's {what} to the chassis unfiltered; "
                "use --wheels tyred)"
            )
        elif p1 == 0.0 or p2 == 0.0:
            why += " (a point contact passes the road's white velocity; give patch1, patch2)"
        out[k] = why
    return out


def _pitch_free(ss: StateSpace) -> bool:
    """Whether the linearization has a rigid pitch mode: an eigenvalue 0 whose eigenvector is
    pitch more than heave (zero pitch stiffness, the single interconnection spring)."""
    eig, vec = np.linalg.eig(ss.A)
    scale = max(1.0, float(np.max(np.abs(eig))))
    names = list(ss.state_names)
    if "theta" not in names or "y" not in names:
        return False
    it, iy = names.index("theta"), names.index("y")
    for k in np.flatnonzero(np.abs(eig) < 1e-9 * scale):
        x = np.abs(vec[:, k])
        if x[it] > x[iy]:
            return True
    return False


PITCH_FREE_NOTE = (
    "this layout has zero pitch stiffness (a rigid pitch mode): its comfort figures belong to "
    "a machine with no pitch restraint, which any traction, brake or rider moment sends into "
    "unbounded pitch"
)


def _lift(dlc: float) -> float:
    if not math.isfinite(dlc):
        return math.nan
    return float(ndtr(-1.0 / dlc)) if dlc > 0 else 0.0


@dataclass(frozen=True)
class _Case:
    """A validated ride case: the model linearized at its static equilibrium, road and band."""

    model: Model
    road_class: str
    speed: float
    band: tuple[float, float]
    ss: StateSpace
    static: dict[str, float]
    infinite: dict[str, str]
    refused: dict[str, str]
    patch: tuple[float, float]

    @classmethod
    def of(cls, model, params, road_class, speed, band) -> _Case:
        m = load_model(model, wheels=DEFAULT_WHEELS) if isinstance(model, str) else model
        rc, v, b = _road_class(road_class), _speed(speed), _band(band)
        _seat(params)
        patch = patch_lengths(params)
        ss = linearize(m, params)
        infinite = _unbounded(ss, params, v)
        refused = _unconverged(m, ss, params, v, b, infinite)
        return cls(m, rc, v, b, ss, _static_loads(ss), infinite, refused, patch)

    def result(
        self, method: str, rms: dict[str, float], f, psd, grid, *, params, theta_rms=None, **extra
    ) -> RideResult:
        rms = dict(rms)
        for k in self.infinite:
            rms[k] = math.inf
        for k in self.refused:
            rms[k] = math.nan
        if "a_v" not in rms:
            x, z = rms["seat_wd_accel_x"], rms["seat_wk_accel"]
            rms["a_v"] = (
                vector_sum(awx=x, awz=z) if math.isfinite(x) and math.isfinite(z) else x + z
            )
        a_v = rms["a_v"]
        notes = list(extra.pop("notes", []))
        if _pitch_free(self.ss):
            notes.append(PITCH_FREE_NOTE)
        warnings = list(extra.pop("warnings", []))
        spectral = method == "spectral"  # the time method checks its histories instead
        warnings += validity.check_statistics(
            self.model,
            params,
            dlc={i: rms[f"R{i}_dlc"] for i in ("1", "2")},
            travel_rms={i: rms[f"travel{i}"] * _stroke_scale(self.ss, i) for i in ("1", "2")}
            if spectral
            else None,
            theta_rms=theta_rms if spectral else None,
        )
        return RideResult(
            model=_label(self.model),
            method=method,
            road_class=self.road_class,
            speed=self.speed,
            band=self.band,
            rms=rms,
            infinite=self.infinite,
            static=self.static,
            lift_probability={i: _lift(rms[f"R{i}_dlc"]) for i in ("1", "2")},
            f=f,
            psd=psd,
            grid=grid,
            refused=dict(self.refused),
            patch=self.patch,
            comfort=comfort_label(a_v) if math.isfinite(a_v) else None,
            notes=notes,
            warnings=validity.merge(warnings),
            **extra,
        )


def ride_spectral(
    model: Model | str,
    params: Mapping[str, float],
    road_class: str,
    speed: float,
    *,
    band: Sequence[float] = DEFAULT_BAND,
) -> RideResult:
    """RMS ride figures from the road PSD through the frequency response of the linearized model.

    For each quantity q with response H_q(f) to the road height under the front wheel (the rear
    wheel sees it (L1+L2)/v later, each tyre through its contact patch, :func:`road_response`),
    the one-sided PSD is |H_q|^2 Gz(f) with Gz(f) = Gd(f/v)/v, and RMS^2 is its integral over
    ``band``. The integral is Simpson's rule in ln f on a log-spaced grid, doubled from 513
    points until no RMS changes by more than 1e-6 relative. A quantity whose RMS still moves by
    more than :data:`CONVERGENCE_RTOL` with the band's upper edge is refused
    (:attr:`RideResult.refused`); ``a_v`` is the ISO 2631-1 vector sum of the seat's Wd (x)
    and Wk (z) figures, with its Annex C comfort reading.

    Parameters
    ----------
    model : Model or str
        A generated model (a name means linear kinematics, :data:`DEFAULT_WHEELS` wheels);
        linearized about its static equilibrium (refused with
        :class:`icsus.errors.EquilibriumError` when it has none).
    params : mapping
        Parameter set (SI) with the seat point ``x_seat``, ``z_seat`` [m] and the contact
        patches ``patch1``, ``patch2`` [m] (absent: point contact).
    road_class : {"A", ..., "H"}
        ISO 8608 class.
    speed : float
        Forward speed [m/s], > 0.
    band : (float, float)
        Frequency band [Hz], default 0.5-80.

    Returns
    -------
    RideResult
    """
    case = _Case.of(model, params, road_class, speed, band)
    cls, v, (lo, hi), ss = case.road_class, case.speed, case.band, case.ss

    def integrate_on(n: int) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, float]]:
        f = np.geomspace(lo, hi, n)
        gz = road_temporal_psd(f, cls, v)
        psd = {k: np.abs(h) ** 2 * gz for k, h in _transfer(ss, params, f, v).items()}
        rms = {k: math.sqrt(_simpson(p * f, np.log(f))) for k, p in psd.items()}
        psd["road"] = gz
        return f, psd, rms

    n = _N_START
    f, psd, rms = integrate_on(n)
    change = math.inf
    while n < _N_MAX:
        n = 2 * n - 1
        f, psd, new = integrate_on(n)
        change = max(abs(new[k] - rms[k]) / rms[k] if rms[k] > 0 else 0.0 for k in new)
        rms = new
        if change < _RTOL_GRID:
            break
    else:
        raise IcsusError(f"the ride integrals did not converge on {n} points (change {change:.2g})")
    h = road_response(ss, params, f, v, ["theta"])["theta"]
    theta_rms = math.sqrt(_simpson(np.abs(h) ** 2 * psd["road"] * f, np.log(f)))
    return case.result(
        "spectral", rms, f, psd, {"n": n, "rel_change": change}, params=params, theta_rms=theta_rms
    )


def ride_time(
    model: Model | str,
    params: Mapping[str, float],
    road_class: str,
    speed: float,
    *,
    band: Sequence[float] = DEFAULT_BAND,
    seeds: Sequence[int] = (0, 1, 2),
    duration: float = 20.0,
    discard: float = 5.0,
    dx: float = 0.025,
) -> RideResult:
    """The ride figures of :func:`ride_spectral` from seeded time-domain runs on random roads.

    Each seed is one run of the ``road`` manoeuvre (an ISO 8608 profile of the class with its
    spatial band set to ``band``/v, each tyre riding its contact-patch average of it) through
    :func:`icsus.engine.simulate.simulate`, sampled at :data:`FS_HZ`; the first ``discard`` seconds
    (start-up and weighting-filter transients) are dropped. The road repeats with the kept
    record's length (the ``road`` manoeuvre's ``period``): its harmonics lie on that record's
    frequency grid and are orthogonal over it, so a linear model's mean square over the record
    is the discrete spectral sum for every seed. (On the grid of the whole profile, harmonics
    1/20 s apart on a 15 s record leave cross terms that scatter each seed's RMS by about 2 %:
    the +0.2 to +1.2 % of a 12-seed mean seen once was that scatter.) The seeds then differ
    where the model is not linear (lift-off, end stops, asymmetric dampers) and in the crest
    factor and MTVV, which depend on the phases. RMS values are the means over the
    seeds, with their standard errors in ``stderr``; the PSD is the mean Welch periodogram.
    The ISO 2631-1 figures of the seat's Wk record are added: ``a_v`` per seed, the crest
    factor and the MTVV (1 s running RMS), and per wheel the fraction of the kept time the wheel
    is off the road (``lift_fraction``: its load at zero on a unilateral tyre, below zero on a
    bilateral contact). Every seed's histories go through
    :func:`icsus.engine.validity.check_time_history`.

    Parameters
    ----------
    model, params, road_class, speed, band
        As for :func:`ride_spectral`.
    seeds : sequence of int
        Road seeds, at least one.
    duration, discard : float
        Run length and the discarded start [s], 0 <= discard < duration.
    dx : float
        Road profile spacing [m]; the road's spatial Nyquist frequency v/(2 dx) must exceed the band.
    """
    case = _Case.of(model, params, road_class, speed, band)
    _seat(params)  # no seat point: refused before any run
    seeds = [int(s) for s in seeds]
    _check_time_method(case, seeds, duration, discard, dx)
    runs = [_seed_run(case, params, seed, duration, discard, dx) for seed in seeds]
    rms, stderr = _seed_means(case, runs)
    cf = float(np.mean([r.crest for r in runs]))
    mv = float(np.mean([r.mtvv for r in runs]))
    notes = []
    if cf > CREST_FACTOR_LIMIT:
        notes.append(
            f"crest factor {cf:.3g} > {CREST_FACTOR_LIMIT:g}: the basic (weighted RMS) method of "
            "ISO 2631-1 §6.2 does not apply; judge by the MTVV or the VDV (§6.3)"
        )
    refused = "seat_wk_accel" in case.refused
    if refused:
        cf = mv = math.nan
    f, psd = _mean_psd(case, runs)
    grid = {"seeds": seeds, "duration_s": duration, "discard_s": discard, "fs_hz": FS_HZ}
    return case.result(
        "time",
        rms,
        f,
        psd,
        grid,
        params=params,
        stderr=stderr,
        vdv_seat=None if refused else float(np.mean([r.vdv for r in runs])),
        crest_factor=cf,
        mtvv=mv,
        lift_fraction={i: float(np.mean([r.lift[i] for r in runs])) for i in ("1", "2")},
        notes=notes,
        warnings=[w for r in runs for w in r.warnings],
    )


def _check_time_method(
    case: _Case, seeds: list[int], duration: float, discard: float, dx: float
) -> None:
    """Raise :class:`IcsusError` when :func:`ride_time` cannot run the case on these settings."""
    m, v, hi = case.model, case.speed, case.band[1]
    if not seeds:
        raise IcsusError("the time method needs at least one seed")
    if not (math.isfinite(duration) and math.isfinite(discard) and 0 <= discard < duration):
        raise IcsusError(f"discard {discard!r} s must lie in [0, duration = {duration!r} s)")
    if hi >= v / (2 * dx):
        raise IcsusError(
            f"band upper edge {hi:g} Hz must be below the road's Nyquist frequency "
            f"v/(2 dx) = {v / (2 * dx):g} Hz"
        )
    unstable = [k for k, why in case.infinite.items() if "unstable" in why]
    if unstable:
        raise IcsusError(
            f"the time method cannot run {m.name}: {case.infinite[unstable[0]]} ({', '.join(unstable)})"
        )
    if duration - discard < MTVV_TAU_S:
        raise IcsusError(
            f"the kept record of {duration - discard:g} s is shorter than the MTVV's "
            f"{MTVV_TAU_S:g} s window; lengthen duration or shorten discard"
        )


@dataclass(frozen=True)
class _SeedRun:
    """The figures of one seed's run of :func:`ride_time`, over the kept record."""

    rms: dict[str, float]  # by ride quantity, and a_v
    vdv: float  # the seat's Wk vibration dose value
    crest: float  # the seat's Wk crest factor
    mtvv: float  # the seat's Wk maximum transient vibration value
    lift: dict[str, float]  # by wheel "1", "2": the fraction of the time off the road
    fw: np.ndarray  # the Welch frequencies
    spectra: dict[str, np.ndarray]  # by ride quantity: the Welch periodogram
    warnings: list  # the validity warnings of the histories


def _seed_run(
    case: _Case, params: Mapping[str, float], seed: int, duration: float, discard: float, dx: float
) -> _SeedRun:
    """One seed's road run through :func:`icsus.engine.simulate.simulate`, its figures."""
    from scipy import signal

    from ..engine.simulate import simulate

    m, cls, v, (lo, hi) = case.model, case.road_class, case.speed, case.band
    # the road repeats over the kept record: its harmonics are orthogonal there, so each
    # seed's mean square is the spectral sum (no leakage between them), not a scatter
    man = Road(
        cls=cls, v=v, seed=seed, dx=dx, n_min=lo / v, n_max=hi / v, period=duration - discard
    )
    res = simulate(m, params, man, duration=duration, dt=1.0 / FS_HZ)
    # one period exactly: [discard, duration), the sample at the end is the first's repeat
    keep = (res.t >= discard - 1e-9) & (res.t < duration - 0.5 / FS_HZ)
    warnings = validity.check_time_history(
        m,
        params,
        {
            n: res[n][keep]
            for n in ("R1", "R2", "Dh1", "Dh2", "q1", "q2", "theta")
            if n in res.names
        },
        static={n: float(case.ss.y0[case.ss.output_names.index(n)]) for n in ("Dh1", "Dh2")},
    )
    kept = {k: s[keep] for k, s in _seed_signals(case, params, res).items()}
    rms = {k: float(np.sqrt(np.mean(s * s))) for k, s in kept.items()}
    rms["a_v"] = vector_sum(awx=rms["seat_wd_accel_x"], awz=rms["seat_wk_accel"])
    aw = kept["seat_wk_accel"]
    fw, spectra = None, {}
    for k, s in kept.items():
        fw, spectra[k] = signal.welch(s, fs=FS_HZ, nperseg=min(s.size, 4096))
    return _SeedRun(
        rms=rms,
        vdv=float((np.sum(aw**4) / FS_HZ) ** 0.25),
        crest=crest_factor(aw),
        mtvv=mtvv(aw, FS_HZ),
        # off the road: a unilateral tyre carries exactly 0, a bilateral contact pulls (< 0)
        lift={i: float(np.mean(res[f"R{i}"][keep] <= 0.0)) for i in ("1", "2")},
        fw=fw,
        spectra=spectra,
        warnings=list(warnings),
    )


def _seed_signals(case: _Case, params: Mapping[str, float], res: Any) -> dict[str, np.ndarray]:
    """The ride quantities' histories of one run (:data:`RIDE_QUANTITIES`), the whole run."""
    static = case.static
    seat, seat_x = seat_accelerations(params, res["yddot"], res["thetaddot"])
    return {
        "cg_accel": res["yddot"],
        "seat_accel": seat,
        "seat_wk_accel": weight_signal(seat, FS_HZ, "Wk"),
        "rider_wk_accel": weight_signal(
            res[_RIDER_OUTPUT] if _RIDER_OUTPUT in case.model.output_names else seat, FS_HZ, "Wk"
        ),
        "seat_accel_x": seat_x,
        "seat_wd_accel_x": weight_signal(seat_x, FS_HZ, "Wd"),
        "R1_dlc": (res["R1"] - static["R1_static"]) / static["R1_static"],
        "R2_dlc": (res["R2"] - static["R2_static"]) / static["R2_static"],
        "travel1": res["Dh1"],
        "travel2": res["Dh2"],
    }


def _mean_psd(case: _Case, runs: list[_SeedRun]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The frequencies in the band and the mean periodogram over the seeds of every ride
    quantity there, with the road's temporal PSD (``"road"``)."""
    (lo, hi), fw = case.band, runs[-1].fw
    sel = (fw >= lo) & (fw <= hi)
    psd = {k: np.mean([r.spectra[k] for r in runs], axis=0)[sel] for k in RIDE_QUANTITIES}
    psd["road"] = road_temporal_psd(fw[sel], case.road_class, case.speed)
    return fw[sel], psd


def _seed_means(case: _Case, runs: list[_SeedRun]) -> tuple[dict[str, float], dict[str, float]]:
    """The means over the seeds of every ride quantity's RMS and a_v, and their standard errors
    (NaN of one seed; none of a refused quantity)."""
    names = (*RIDE_QUANTITIES, "a_v")
    rms = {k: float(np.mean([r.rms[k] for r in runs])) for k in names}
    n = len(runs)
    stderr = {
        k: (float(np.std([r.rms[k] for r in runs], ddof=1) / math.sqrt(n)) if n > 1 else math.nan)
        for k in names
        if k not in case.refused
    }
    return rms, stderr


def ride(
    model: Model | str,
    params: Mapping[str, float],
    road_class: str,
    speed: float,
    *,
    method: str = "spectral",
    band: Sequence[float] = DEFAULT_BAND,
    **time_options: Any,
) -> RideResult:
    """Ride analysis by ``method`` ``"spectral"`` (:func:`ride_spectral`) or ``"time"`` (:func:`ride_time`)."""
    if method == "spectral":
        if time_options:
            raise IcsusError(
                f"option(s) {', '.join(sorted(time_options))} apply to the time method only"
            )
        return ride_spectral(model, params, road_class, speed, band=band)
    if method == "time":
        return ride_time(model, params, road_class, speed, band=band, **time_options)
    raise IcsusError(f"unknown ride method {method!r}; choose spectral or time")


#: The quantities a carpet stores per layout and grid point.
CARPET_QUANTITIES = ("seat_wk_accel", "seat_wd_accel_x", "R1_dlc", "R2_dlc", "travel1", "travel2")


def ride_carpet(
    models: Sequence[Model | str],
    params: Mapping[str, float],
    varies: Sequence[Any],
    road_class: str,
    speed: float,
    *,
    band: Sequence[float] = DEFAULT_BAND,
):
    """Seat comfort against road holding over a grid of two parameters, for each layout.

    Parameters
    ----------
    models : sequence of Model or str
        The layouts to compare (each evaluated on the same grid).
    params : ParameterSet
        Base parameter set (with the seat point); grid values replace its entries.
    varies : sequence of two :class:`icsus.analysis.sweep.Vary`
        From :func:`icsus.analysis.sweep.parse_vary` (``NAME=LO:HI:N[:lin|log]``).
    road_class, speed, band
        As for :func:`ride_spectral`.

    Returns
    -------
    xarray.Dataset
        :data:`CARPET_QUANTITIES` and ``dlc_max`` (the worse wheel) over
        ``(layout, <name1>, <name2>)``, with units and long names.
    """
    import xarray as xr

    from .sweep import grid

    if len(varies) != 2:
        raise IcsusError(f"a carpet needs exactly two parameters, got {len(varies)}")
    names, pts, values = grid(varies)
    if names[0] == names[1]:
        raise IcsusError(f"a carpet needs two different parameters, got {names[0]} twice")
    ms = [load_model(m) if isinstance(m, str) else m for m in models]
    shape = (len(ms), len(pts[0]), len(pts[1]))
    out = {k: np.empty(shape) for k in CARPET_QUANTITIES}
    for i, m in enumerate(ms):
        for j, row in enumerate(values):
            point = dict(zip(names, row.tolist(), strict=True))
            try:
                res = ride_spectral(m, params.with_values(**point), road_class, speed, band=band)
            except IcsusError as exc:
                where = ", ".join(f"{n}={v:g}" for n, v in point.items())
                raise IcsusError(f"{m.name} at {where}: {exc}") from None
            for k in CARPET_QUANTITIES:
                out[k][(i, *np.unravel_index(j, shape[1:]))] = res.rms[k]
    dims = ("layout", *names)
    data = {
        k: xr.DataArray(
            v, dims=dims, attrs={"units": RIDE_QUANTITIES[k][0], "long_name": RIDE_QUANTITIES[k][1]}
        )
        for k, v in out.items()
    }
    data["dlc_max"] = xr.DataArray(
        np.maximum(out["R1_dlc"], out["R2_dlc"]),
        dims=dims,
        attrs={"units": "1", "long_name": "dynamic load coefficient of the worse wheel"},
    )
    coords = {"layout": [m.name for m in ms]}
    for n, p in zip(names, pts, strict=True):
        coords[n] = (n, p, {"units": PARAMETER_SPECS[n].unit})
    return xr.Dataset(
        data,
        coords=coords,
        attrs={
            "title": f"icsus ride carpet: ISO 8608 class {_road_class(road_class)} at "
            f"{_speed(speed):g} m/s, {band[0]:g}-{band[1]:g} Hz",
            "wheels": ", ".join(sorted({m.wheels for m in ms})),
            "kinematics": ", ".join(sorted({m.kinematics for m in ms})),
        },
    )
