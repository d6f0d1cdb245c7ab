"""Time simulation of a generated model under a manoeuvre, with CasADi's CVODES/IDAS/RK integrators.

How the inputs enter
--------------------
A manoeuvre's signals are CasADi expressions of time (:mod:`icsus.inputs.maneuvers`), so time is passed
into the ODE (``ca.integrator`` with a ``t`` entry) and smooth road or bump inputs are integrated
exactly, not held piecewise constant. Where a signal or its slope jumps (a step, the ends of a
ramp, the edges of a bump) the run is split: one integrator per segment between breakpoints,
each handing its final state to the next, and inside a segment the signal is evaluated with time
clamped a hair (1e-12 of the segment) inside it, so a step never falls inside an integration
step and the integrator never sees the other side of a jump. Output times are passed as the
integrator's ``grid`` (CasADi >= 3.6). The inputs, the right-hand side (with the Wk weighting
filter on road runs) and the segments are those of :class:`icsus.engine.trajectory.Trajectory`, the
one trajectory builder of every route; this module integrates it chunk by chunk and watches for
divergence.

Reproducing the thesis's Figs 4.2-4.5 (heave and pitch over 10 s and 20 s under a constant
traction force switched on at t = 0)::

    icsus simulate --model thesis-as-printed --maneuver traction-step --duration 10 --stop-on-divergence --out out/thesis-10s
    icsus simulate --model thesis-as-printed --maneuver traction-step --duration 20 --stop-on-divergence --out out/thesis-20s
    icsus simulate --model interconnected --maneuver traction-step --duration 10 --out out/interconnected-10s
    icsus simulate --model interconnected --maneuver traction-step --duration 20 --out out/interconnected-20s

The first two run the equations exactly as printed from x0 = 0 (the thesis's Simulink run; they
have no static equilibrium); the last two the corrected interconnected model from its static
equilibrium (parameters: the built-in ``sport`` set, the default). The printed equations have an
unstable pole (+57 1/s on ``sport``), so without ``--stop-on-divergence`` those runs end with
exit status 1. Each writes ``simulation.csv``, ``heave.png``, ``pitch.png`` and ``wheel_loads.png``.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from ..errors import IcsusError, ManeuverError, SimulationError
from ..inputs.maneuvers import Maneuver
from ..inputs.maneuvers import maneuver as make_maneuver
from ..inputs.metrics import SIGNALS, default_discard, series_metrics, wk_rms_of
from ..io import atomic_write_text
from ..limits import MIN_DURATION
from . import validity
from .bounded import STOPS as _STOPS
from .bounded import run_figures
from .model import Model
from .model import model as load_model
from .numeric import parameter_vector
from .statics import start_state
from .trajectory import Trajectory, segments

_LIMIT_NAMES = tuple(n for _, travel, coeff, _ in _STOPS.values() for n in (travel, coeff))

__all__ = [
    "simulate",
    "SimResult",
    "METHODS",
    "MAX_DURATION",
    "MAX_SAMPLES",
    "DEFAULT_DT",
    "DIVERGENCE_LIMIT",
]

METHODS = ("cvodes", "idas", "rk")
#: Longest run accepted [s]; longer is taken for a typing error.
MAX_DURATION = 1.0e4
#: Accepted ranges of the integrator tolerances (relative; absolute in SI state units).
RTOL_RANGE = (1.0e-14, 1.0e-3)
ATOL_RANGE = (1.0e-16, 1.0e-3)
#: Most output samples accepted.
MAX_SAMPLES = 5_000_000
#: Output spacing when neither ``n_samples`` nor ``dt`` is given [s].
DEFAULT_DT = 1.0e-3
#: A state beyond this magnitude (m, rad, m/s, rad/s) means the solution diverges.
DIVERGENCE_LIMIT = 1.0e6
_CHUNK = 2000


@dataclass(frozen=True)
class SimResult:
    """A simulation on an output grid.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Output times [s].
    states, inputs, outputs : ndarray, shape (n, nx) / (n, nu) / (n, no)
        States, inputs and the model's outputs on the grid, in the name orders below (SI units).
    state_names, input_names, output_names : tuple of str
    units : dict
        SI unit of every state, input and output.
    model, kinematics, wheels, maneuver : str
    settings : dict
        The manoeuvre settings; ``description`` says in words what was run.
    x0 : ndarray
        Initial state (static equilibrium, or zero for thesis-as-printed).
    wk_rms : float or None
        ISO 2631-1 Wk-weighted RMS of the heave acceleration ``yddot`` [m/s^2] (road manoeuvres).
    """

    t: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    outputs: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    units: dict[str, str]
    model: str
    kinematics: str
    wheels: str
    maneuver: str
    settings: dict[str, Any]
    description: str
    x0: np.ndarray
    method: str
    rtol: float
    atol: float
    wk_rms: float | None = None
    diverged_at: float | None = None
    notes: tuple[str, ...] = field(default=())
    #: the run's travels and stop coefficients (icsus.engine.bounded) and its validity warnings
    limits: dict[str, float] = field(default_factory=dict)
    warnings: tuple[Any, ...] = field(default=())

    # -- access --------------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """All column names: states, inputs, outputs."""
        return self.state_names + self.input_names + self.output_names

    def __getitem__(self, name: str) -> np.ndarray:
        """The time series ``name`` (a state, input or output)."""
        for names, arr in (
            (self.state_names, self.states),
            (self.input_names, self.inputs),
            (self.output_names, self.outputs),
        ):
            if name in names:
                return arr[:, names.index(name)]
        raise KeyError(f"no quantity {name!r}; available: {', '.join(self.names)}")

    @property
    def y(self) -> np.ndarray:
        """Heave of the centre of mass from static equilibrium, up positive [m]."""
        return self["y"]

    @property
    def theta(self) -> np.ndarray:
        """Pitch, front down positive [rad]."""
        return self["theta"]

    @property
    def R1(self) -> np.ndarray:
        """Front wheel load, total [N]."""
        return self["R1"]

    @property
    def R2(self) -> np.ndarray:
        """Rear wheel load, total [N]."""
        return self["R2"]

    @property
    def load_transfer(self) -> np.ndarray:
        """Load moved onto the rear wheel, R2 - R2_static [N]."""
        return self["load_transfer"]

    @property
    def spring_forces(self) -> dict[str, np.ndarray]:
        """Spring-damper forces, compressive positive [N] (``F`` or ``F1``, ``F2``)."""
        return {n: self[n] for n in ("F", "F1", "F2") if n in self.output_names}

    @property
    def spring_compressions(self) -> dict[str, np.ndarray]:
        """Spring compressions from static [m] (``delta`` or ``delta1``, ``delta2``)."""
        return {n: self[n] for n in ("delta", "delta1", "delta2") if n in self.output_names}

    @property
    def wheel_travels(self) -> dict[str, np.ndarray]:
        """Wheel-station travels Dh1, Dh2, extension positive [m]."""
        return {n: self[n] for n in ("Dh1", "Dh2") if n in self.output_names}

    @property
    def yddot(self) -> np.ndarray:
        """Chassis heave acceleration [m/s^2]."""
        return self["yddot"]

    @property
    def thetaddot(self) -> np.ndarray:
        """Chassis pitch acceleration [rad/s^2]."""
        return self["thetaddot"]

    def _first_nonpositive(self, r: np.ndarray) -> float | None:
        idx = np.flatnonzero(r <= 0)
        if idx.size == 0:
            return None
        i = int(idx[0])
        if i == 0:
            return float(self.t[0])
        r0, r1 = r[i - 1], r[i]
        return float(self.t[i - 1] + (self.t[i] - self.t[i - 1]) * r0 / (r0 - r1))

    @property
    def lift_off(self) -> dict[str, float | None]:
        """First time [s] each wheel's load reaches zero (linear interpolation), or None."""
        return {"front": self._first_nonpositive(self.R1), "rear": self._first_nonpositive(self.R2)}

    @property
    def lift_off_time(self) -> float | None:
        """First time [s] either wheel's load reaches zero, or None."""
        times = [v for v in self.lift_off.values() if v is not None]
        return min(times) if times else None

    # -- reports -------------------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """Final and peak values of y, theta, R1, R2 and the lift-off times (JSON-ready, SI)."""
        out: dict[str, Any] = {
            "model": self.model,
            "kinematics": self.kinematics,
            "wheels": self.wheels,
            "maneuver": self.maneuver,
            "description": self.description,
            "duration_s": float(self.t[-1] - self.t[0]),
            "n_samples": len(self.t),
            "method": self.method,
        }
        for n in ("y", "theta", "R1", "R2"):
            a = self[n]
            i = int(np.argmax(np.abs(a)))
            out[n] = {
                "unit": self.units[n],
                "final": float(a[-1]),
                "min": float(a.min()),
                "max": float(a.max()),
                "peak": float(a[i]),
                "t_peak": float(self.t[i]),
            }
        out["lift_off_s"] = self.lift_off
        out["lift_off_time_s"] = self.lift_off_time
        out["diverged_at_s"] = self.diverged_at
        if self.wk_rms is not None:
            out["wk_rms_m_s2"] = self.wk_rms
        # the metrics of icsus.inputs.metrics.METRICS (those of the sweep, sensitivity, ...) of this run
        out["metrics"] = series_metrics(
            {n: self[n] for n in SIGNALS if n in self.names}, self.maneuver, self.wk_rms
        )
        series = {
            n: self[n] for n in ("q1", "q2", "F_stop1", "F_stop2", "R1", "R2") if n in self.names
        }
        out |= run_figures(self.t, series, self.limits)
        out["warnings"] = validity.as_json(self.warnings)
        if self.notes:
            out["notes"] = list(self.notes)
        return out

    def _attrs(self, record: Mapping[str, str] | None) -> dict[str, Any]:
        """What the run was, then where it came from (:func:`icsus.io.formats.provenance`)."""
        from ..io.formats import provenance

        return {
            "model": self.model,
            "kinematics": self.kinematics,
            "wheels": self.wheels,
            "maneuver": self.maneuver,
            "description": self.description,
            "method": self.method,
            **(provenance() if record is None else dict(record)),
        }

    def to_csv(self, path: str | os.PathLike, provenance: Mapping[str, str] | None = None) -> Path:
        """Write a ``#`` header, then column ``t`` (s) and every state, input and output as
        ``name [unit]``; atomic.

        Parameters
        ----------
        path : str or path-like
            The CSV file; its folder is created.
        provenance : mapping, optional
            From :func:`icsus.io.formats.provenance` (default: the version and this command line).
            Read the file back with ``pandas.read_csv(path, comment="#")``.
        """
        from ..io.formats import csv_header

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        header = ["t"] + [f"{n} [{self.units.get(n, '-')}]" for n in self.names]
        data = np.column_stack([self.t, self.states, self.inputs, self.outputs])
        buf = io.StringIO(newline="")
        buf.write(csv_header(self._attrs(provenance), {"t": "s", **self.units}))
        w = csv.writer(buf)
        w.writerow(header)
        for row in data:
            w.writerow([repr(float(v)) for v in row])
        return atomic_write_text(path, buf.getvalue())

    def to_xarray(self, provenance: Mapping[str, str] | None = None):
        """The run as an :class:`xarray.Dataset` over ``time``: one variable per state, input and
        output, each with CF ``units`` and ``long_name``; the run and its provenance as attributes.

        Parameters
        ----------
        provenance : mapping, optional
            From :func:`icsus.io.formats.provenance` (default: the version and this command line).

        Returns
        -------
        xarray.Dataset
            ``ds["theta"]`` is the pitch [rad]; ``ds.to_netcdf(path)`` writes it as netCDF.
        """
        import xarray as xr

        from ..io.formats import cf_units, jsonable
        from .model import model as _model

        symbols = _model(self.model, self.kinematics, self.wheels).symbols
        data = {
            n: (
                "time",
                np.asarray(self[n]),
                {
                    "units": cf_units(self.units.get(n)),
                    "long_name": symbols.get(n, {}).get("description", n),
                },
            )
            for n in self.names
        }
        attrs = self._attrs(provenance)
        attrs["settings"] = json.dumps(jsonable(self.settings), sort_keys=True)
        attrs["x0"] = np.asarray(self.x0, dtype=float)
        coords = {"time": ("time", self.t, {"units": "s", "long_name": "time", "axis": "T"})}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def to_dataframe(self):
        """The time series as a :class:`pandas.DataFrame` indexed by ``time`` [s]; the unit of
        every column is in ``df.attrs["units"]``."""
        df = self.to_xarray().to_dataframe()
        df.attrs["units"] = {n: self.units.get(n, "-") for n in self.names}
        return df


def _check_number(name: str, value: Any, *, positive: bool = True) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise IcsusError(f"{name}={value!r} is not a number") from None
    if not math.isfinite(v):
        raise IcsusError(f"{name}={value!r} is not finite")
    if positive and v <= 0:
        raise IcsusError(f"{name}={v:g} must be positive")
    return v


def _grid(duration: float, n_samples: int | None, dt: float | None) -> np.ndarray:
    if n_samples is not None and dt is not None:
        raise IcsusError("give n_samples or dt, not both")
    if n_samples is not None:
        if isinstance(n_samples, bool) or int(n_samples) != n_samples or n_samples < 2:
            raise IcsusError(f"n_samples={n_samples!r} must be an integer of at least 2")
        n = int(n_samples)
    else:
        step = DEFAULT_DT if dt is None else _check_number("dt", dt)
        ratio = duration / step
        if not ratio <= MAX_SAMPLES:  # also inf: a subnormal dt overflows the ratio
            raise IcsusError(
                f"dt={step:g} s gives more than {MAX_SAMPLES} output samples over {duration:g} s; "
                "raise dt"
            )
        n = max(int(round(ratio)) + 1, 2)
    if n > MAX_SAMPLES:
        raise IcsusError(f"{n} output samples exceed the limit {MAX_SAMPLES}; raise dt")
    return np.linspace(0.0, duration, n)


@dataclass(frozen=True)
class _Run:
    """A validated run: what :func:`simulate` integrates (the output of :func:`_validated`)."""

    model: Model
    man: Maneuver
    params: Mapping[str, float]
    p: np.ndarray
    t_out: np.ndarray
    method: str
    rtol: float
    atol: float
    max_step: float | None
    on_divergence: str
    x0: np.ndarray | None


def _validated(
    model,
    params,
    maneuver,
    duration,
    n_samples,
    dt,
    x0,
    method,
    rtol,
    atol,
    max_step,
    on_divergence,
) -> _Run:
    """Step 1: check every argument (one-line errors naming it) and build the output grid."""
    m = load_model(model) if isinstance(model, str) else model
    man = make_maneuver(maneuver) if isinstance(maneuver, str) else maneuver
    if not isinstance(man, Maneuver):
        raise ManeuverError(f"maneuver {maneuver!r} is not a manoeuvre")
    duration = _check_number("duration", duration)
    if duration > MAX_DURATION:
        raise IcsusError(f"duration={duration:g} s exceeds the limit of {MAX_DURATION:g} s")
    if duration < MIN_DURATION:
        raise IcsusError(
            f"duration={duration:g} s is below the solver's resolution (at least {MIN_DURATION:g} s)"
        )
    if on_divergence not in ("error", "stop"):
        raise IcsusError(f"on_divergence={on_divergence!r} must be 'error' or 'stop'")
    if method not in METHODS:
        raise IcsusError(
            f"unknown integration method {method!r}; choose one of: {', '.join(METHODS)}"
        )
    rtol = _check_number("rtol", rtol)
    atol = _check_number("atol", atol)
    for name, v, (lo, hi) in (("rtol", rtol, RTOL_RANGE), ("atol", atol, ATOL_RANGE)):
        if not lo <= v <= hi:
            raise IcsusError(f"{name}={v:g} is outside the sensible range {lo:g} .. {hi:g}")
    if max_step is not None:
        max_step = _check_number("max_step", max_step)
    if x0 is not None:
        x0 = np.asarray(x0, dtype=float).ravel()
        if x0.shape != (m.nx,):
            raise IcsusError(f"x0 has {x0.size} entries, model {m.name!r} has {m.nx} states")
        if not np.all(np.isfinite(x0)):
            raise IcsusError("x0 is not finite")
    return _Run(
        model=m,
        man=man,
        params=params,
        p=parameter_vector(m, params),
        t_out=_grid(duration, n_samples, dt),
        method=method,
        rtol=rtol,
        atol=atol,
        max_step=max_step,
        on_divergence=on_divergence,
        x0=x0,
    )


def _signals(run: _Run):
    """The manoeuvre's input signals for this run, checked against the model and for finiteness."""
    m, man, t_out = run.model, run.man, run.t_out
    sig = man.prepare(run.params, float(t_out[-1]))
    missing = [n for n in sig.names if n not in m.input_names]
    if missing:
        raise ManeuverError(
            f"{man.name}: model {m.name!r} has no input(s) {', '.join(missing)} "
            f"(its inputs: {', '.join(m.input_names)})"
        )
    u_grid = sig(t_out)
    for n, v in u_grid.items():
        if not np.all(np.isfinite(v)):
            bad = float(t_out[np.flatnonzero(~np.isfinite(v))[0]])
            raise IcsusError(f"manoeuvre input {n} is not finite at t = {bad:g} s")
    return sig, u_grid


def _chunks(traj: Trajectory, t_out: np.ndarray):
    """Step 2, segment planning: ``(a, b, c0, c1, idx)`` per integrator call.

    ``[a, b]`` is a segment between breakpoints of the signals (:func:`icsus.engine.trajectory.segments`),
    ``[c0, c1]`` a chunk of it with the output samples ``idx`` (at most ``_CHUNK``, so a
    diverging solution is caught before it overflows).
    """
    chunks: list[tuple[float, float, float, float, np.ndarray]] = []
    for a, b, idx in segments(traj.breakpoints(), t_out):
        for lo in range(0, max(len(idx), 1), _CHUNK):
            part = idx[lo : lo + _CHUNK]
            end = b if lo + _CHUNK >= len(idx) else float(t_out[part[-1]])
            chunks.append((a, b, chunks[-1][3] if chunks and chunks[-1][0] == a else a, end, part))
    return chunks


def _integrator_options(
    method: str,
    rtol: float,
    atol: float,
    max_step: float | None,
    span: float,
    n_out: int,
    dt: float,
) -> dict:
    if method == "rk":
        h = max_step if max_step is not None else dt / 4
        return {"number_of_finite_elements": max(n_out, int(math.ceil(span / h)))}
    opts: dict[str, Any] = {
        "show_eval_warnings": False,
        # SUNDIALS prints its own warnings (t + h = t ...) straight to stderr; the failure is
        # reported once, as a SimulationError
        "disable_internal_warnings": True,
        "abstol": atol,
        "reltol": rtol,
        "max_num_steps": 200000,
    }
    if max_step is not None:
        opts["max_step_size"] = max_step
    return opts


#: |theta| [rad] beyond which a failed exact-kinematics run is reported as an overturn: 0.5 rad
#: (29 deg) is several times any pitch a suspension's stroke allows (sport: (bump1 + droop2)/
#: wheelbase = 0.11 rad), so the chassis is rotating on a wheel, not on its springs.
_OVERTURN_PITCH = 0.5


def _last_good(run: _Run, dae: dict, c0: float, tout: list[float], x0: np.ndarray, dt: float):
    """The output samples the integrator reaches from ``(c0, x0)`` after it failed on the whole
    of ``tout``, as an array (states x samples), integrated in segments of about a twentieth and
    sample by sample in the failing one; only the failure path pays for it."""
    t, x = c0, np.asarray(x0, dtype=float)
    got: list[np.ndarray] = []
    step = max(1, len(tout) // 20)
    i = 0
    while i < len(tout):
        seg = tout[i : i + step]
        opts = _integrator_options(
            run.method, run.rtol, run.atol, run.max_step, seg[-1] - t, len(seg), dt
        )
        try:
            F = ca.integrator("locate", run.method, dae, t, seg, opts)
            res = np.array(F(x0=x, p=run.p)["xf"], dtype=float)
        except RuntimeError:
            if step == 1:
                break
            step = 1
            continue
        got.append(res)
        t, x = seg[-1], res[:, -1]
        i += len(seg)
    return np.concatenate(got, axis=1) if got else np.empty((len(x), 0))


def _failed(run: _Run, dae: dict, span, tout, idx, xk, grid_dt, X, exc):
    """A chunk the integrator failed on: how far it got; the one-line error (with the overturn
    of an exact-kinematics machine named), or with ``on_divergence="stop"`` the run up to there
    as ``_integrate``'s ``(X, n_kept, diverged_at, note)``."""
    m, man, t_out = run.model, run.man, run.t_out
    c0, c1 = span
    tol = 1e-12 * max(1.0, float(t_out[-1]))
    msg = str(exc).strip().splitlines()
    why = msg[-1] if msg else "integrator error"
    reached = _last_good(run, dae, c0, tout, xk, grid_dt)
    n_ok = reached.shape[1]
    if not n_ok:
        raise SimulationError(
            f"{run.method} failed between t = {c0:g} s and {c1:g} s for {m.name!r} "
            f"under {man.name}: {why}"
        ) from exc
    t_ok, theta = tout[n_ok - 1], float(reached[1, -1])
    if m.kinematics == "exact" and abs(theta) > _OVERTURN_PITCH:
        what = (
            f"{m.name!r} under {man.name} overturns: by t = {t_ok:.4g} s it pitches "
            f"{theta:.3g} rad, past the exact kinematics' domain (it ends where a "
            "swingarm stands vertical; brake and drive forces are not cut off when a "
            "tyre lifts)"
        )
    else:
        what = (
            f"{run.method} failed after t = {t_ok:.4g} s (theta = {theta:.3g} rad) for "
            f"{m.name!r} under {man.name}: {why}"
        )
    if run.on_divergence == "error":
        raise SimulationError(
            f"{what} (use on_divergence='stop' / --stop-on-divergence to keep the run up to there)"
        ) from exc
    keep = [i for i in idx if t_out[i] <= t_ok + tol][:n_ok]
    X[keep] = reached[:, : len(keep)].T
    last = int(keep[-1]) if keep else max(int(idx[0]) - 1, 0) if len(idx) else 0
    return (
        X,
        last + 1,
        tout[min(n_ok, len(tout) - 1)],
        f"{what}; run stopped at t = {t_out[last]:.4g} s",
    )


def _integrate(run: _Run, traj: Trajectory, chunks, x_init: np.ndarray):
    """Step 4: integrate chunk by chunk; returns ``(X, n_kept, diverged_at, note)``.

    ``X`` has the model states then the extra states; rows past ``n_kept`` are unset when the
    run stopped on divergence.
    """
    m, man, t_out = run.model, run.man, run.t_out
    nx = m.nx
    X = np.empty((len(t_out), nx + traj.n_extra))
    X[0] = np.concatenate([x_init, np.zeros(traj.n_extra)])
    xk = X[0].copy()
    tol = 1e-12 * max(1.0, float(t_out[-1]))
    grid_dt = float(t_out[-1]) / (len(t_out) - 1)
    daes: dict[tuple[float, float], dict] = {}
    for a, b, c0, c1, idx in chunks:
        if (a, b) not in daes:  # a road run's many steps pay for the compiled right-hand side
            daes[(a, b)] = traj.dae(a, b, compiled=man.is_road)
        tout = [float(t_out[i]) for i in idx]
        if not tout or abs(tout[-1] - c1) > tol:
            tout.append(c1)
        opts = _integrator_options(
            run.method, run.rtol, run.atol, run.max_step, c1 - c0, len(tout), grid_dt
        )
        try:
            F = ca.integrator("simulate", run.method, daes[(a, b)], c0, tout, opts)
            res = np.array(F(x0=xk, p=run.p)["xf"], dtype=float)
        except RuntimeError as exc:
            return _failed(run, daes[(a, b)], (c0, c1), tout, idx, xk, grid_dt, X, exc)
        states = res[:nx]
        big = ~np.all(np.isfinite(states) & (np.abs(states) <= DIVERGENCE_LIMIT), axis=0)
        if np.any(big):
            j = int(np.flatnonzero(big)[0])
            diverged_at = tout[j]
            if run.on_divergence == "error":
                raise SimulationError(
                    f"{m.name!r} under {man.name} diverges: a state exceeds {DIVERGENCE_LIMIT:g} (SI) "
                    f"by t = {diverged_at:.4g} s (use on_divergence='stop' / --stop-on-divergence to keep the run up to there)"
                )
            keep = idx[:j]
            X[keep] = res[:, : len(keep)].T
            last = int(keep[-1]) if len(keep) else 0
            note = (
                f"diverged: a state exceeds {DIVERGENCE_LIMIT:g} (SI) by t = {diverged_at:.4g} s; "
                f"run stopped at t = {t_out[last]:.4g} s"
            )
            return X, last + 1, diverged_at, note
        X[idx] = res[:, : len(idx)].T
        xk = res[:, -1]
    return X, len(t_out), None, None


def _result(run: _Run, traj: Trajectory, u_grid, X, n, x_init, diverged_at, notes) -> SimResult:
    """Step 5: outputs on the grid, units, the Wk-weighted RMS; the SimResult."""
    m, man = run.model, run.man
    t_out = run.t_out[:n]
    Xm = X[:n, : m.nx]
    U = np.zeros((n, m.nu))
    for k, v in u_grid.items():
        U[:, m.input_names.index(k)] = v[:n]
    Y = np.array(m.outputs.map(n)(Xm.T, U.T, run.p), dtype=float).T
    if not (np.all(np.isfinite(Xm)) and np.all(np.isfinite(Y))):
        raise SimulationError(f"{m.name!r} under {man.name}: the solution is not finite")
    units = {k: m.unit(k) for k in m.state_names + m.input_names}
    units.update(m.output_units)
    limits = {n: float(run.params[n]) for n in _LIMIT_NAMES if n in run.params}
    named = dict(zip(m.output_names, Y.T, strict=True)) | {"theta": Xm[:, 1]}
    warnings = validity.check_time_history(m, run.params, named)
    wk = None
    if traj.weighted and diverged_at is None:
        wk = wk_rms_of(X[:n, -1], float(t_out[-1]), default_discard(man.name, float(t_out[-1])))
    return SimResult(
        t=t_out,
        states=Xm,
        inputs=U,
        outputs=Y,
        state_names=m.state_names,
        input_names=m.input_names,
        output_names=m.output_names,
        units=units,
        model=m.name,
        kinematics=m.kinematics,
        wheels=m.wheels,
        maneuver=man.name,
        settings=man.settings(),
        description=traj.signals.description,
        x0=x_init,
        method=run.method,
        rtol=run.rtol,
        atol=run.atol,
        wk_rms=wk,
        diverged_at=diverged_at,
        notes=tuple(notes),
        limits=limits,
        warnings=tuple(warnings),
    )


def simulate(
    model: Model | str,
    params: Mapping[str, float],
    maneuver: Maneuver | str,
    *,
    duration: float,
    n_samples: int | None = None,
    dt: float | None = None,
    x0: np.ndarray | None = None,
    method: str = "cvodes",
    rtol: float = 1e-8,
    atol: float = 1e-10,
    max_step: float | None = None,
    on_divergence: str = "error",
) -> SimResult:
    """Simulate ``model`` under ``maneuver`` for ``duration`` seconds.

    Parameters
    ----------
    model : Model or str
        A generated model (or its name, linear kinematics and rigid wheels).
    params : mapping
        Parameter set, SI values (extra names are ignored).
    maneuver : Maneuver or str
        A manoeuvre (:func:`icsus.inputs.maneuvers.maneuver`) or its name with default settings.
    duration : float
        Length of the run [s], positive and at most :data:`MAX_DURATION`.
    n_samples, dt : int or float, optional
        Output grid: ``n_samples`` equally spaced times from 0 to ``duration``, or spacing ``dt``
        [s]; default spacing :data:`DEFAULT_DT`.
    x0 : array, optional
        Initial state (``model.state_names`` order, SI). Default: :func:`icsus.engine.statics.start_state`,
        the static equilibrium on the road heights at t = 0; for a model without one
        (thesis-as-printed) zero, the thesis's Simulink run.
    method : {"cvodes", "idas", "rk"}
        CasADi integrator plugin. ``rk`` is fixed-step (step ``max_step``, default ``dt/4``) and
        ignores the tolerances.
    rtol, atol : float
        Relative and absolute tolerances of CVODES/IDAS.
    max_step : float, optional
        Largest internal step [s].
    on_divergence : {"error", "stop"}
        When a state exceeds :data:`DIVERGENCE_LIMIT`: raise :class:`SimulationError`, or end
        the run at the last sample below the limit (``SimResult.diverged_at`` says when).

    Returns
    -------
    SimResult
        On road manoeuvres ``wk_rms`` is the ISO 2631-1 Wk-weighted RMS heave acceleration
        after :func:`icsus.inputs.metrics.default_discard`, from the weighting filter integrated with
        the model (the definition of every route's ``rms_wk_accel``).

    Raises
    ------
    IcsusError
        Bad duration, grid, x0, method or a non-finite input signal (exit status 2).
    EquilibriumError
        The model has no static equilibrium for these parameters (and no ``x0`` was given).
    SimulationError
        The integrator failed or the solution became non-finite (exit status 1).
    """
    run = _validated(
        model, params, maneuver, duration, n_samples, dt, x0, method, rtol, atol, max_step,
        on_divergence,
    )  # fmt: skip
    sig, u_grid = _signals(run)
    notes: list[str] = []
    if run.x0 is not None:
        x_init = run.x0
    else:  # forces are off before t = 0; road runs start on the road heights at t = 0
        start = {k: float(v[0]) for k, v in u_grid.items() if k in ("zr1", "zr2")}
        x_init, note = start_state(run.model, run.params, start)
        if note:
            notes.append(note)
    traj = Trajectory.of(run.model, run.man, sig)
    X, n, diverged_at, note = _integrate(run, traj, _chunks(traj, run.t_out), x_init)
    if note:
        notes.append(note)
    return _result(run, traj, u_grid, X, n, x_init, diverged_at, notes)
