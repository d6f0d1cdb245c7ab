"""Shared engine of the batch analyses: force and road manoeuvres, response metrics, CasADi trajectories."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from .errors import ManeuverError, ParameterError
from .limits import MIN_DURATION
from .metrics import SIGNALS, WK_SIGNAL, discard_index, wk_realization
from .model import Model
from .params import (
    SPROCKET_NAMES,
    check_drive_use,
    check_values,
    depends_on,
    is_shaft_set,
    variants,
)
from .statics import start_state

__all__ = [
    "Maneuver",
    "MANEUVERS",
    "ROAD_MANEUVERS",
    "ROAD_INPUTS",
    "from_description",
    "road_signals",
    "signal_names",
    "maneuver",
    "free_names",
    "split_values",
    "trajectory_function",
    "variant_vectors",
    "check_model",
    "check_names",
    "default_names",
    "run_start",
    "simulate_signals",
]

#: The manoeuvres of the batch routes (sweep, Dask, sensitivity, gsa, optimize, bench):
#: name -> ({input: shape}, description). ``step``: the full value from t = 0; ``ramp``: rises
#: linearly from 0 at t = 0 to the full value at the braking setting ``ramp``, then holds. The
#: magnitudes are taken from the parameter set (``Ft2``, ``Fb1``), so they can be varied,
#: differentiated and optimized like any parameter. The settings are those of the one
#: manoeuvre type, :class:`icsus.maneuvers.Maneuver`; one a batch route cannot honour is refused.
MANEUVERS: dict[str, tuple[dict[str, str], str]] = {
    "traction-step": (
        {"Ft2": "step"},
        "constant traction force Ft2 applied at t = 0 (the thesis's §5 run)",
    ),
    "braking": (
        {"Fb1": "ramp"},
        "front brake force Fb1 ramped over the setting ramp (0.25 s), then held (thesis §2.2, "
        "Corno et al.)",
    ),
    "bump": (
        {},
        "half-sine bump (settings height, length, v, t_on of icsus.maneuvers.Bump); rear "
        "wheelbase/v later",
    ),
    "road": (
        {},
        "ISO 8608 random road (settings cls, v, seed, dx of icsus.maneuvers.Road); rear "
        "wheelbase/v later",
    ),
}

#: Manoeuvres that drive the road inputs; their signals come from :mod:`icsus.maneuvers`.
ROAD_MANEUVERS: tuple[str, ...] = ("bump", "road")

#: The model inputs a road manoeuvre drives: road heights (m) and rates (m/s) under each wheel.
ROAD_INPUTS: tuple[str, ...] = ("zr1", "zr2", "zr1dot", "zr2dot")

#: Output grid spacing of road manoeuvres when no sample count is given, s (as icsus.simulate).
ROAD_DT = 1.0e-3

#: Settings of the force manoeuvres the batch routes honour, with the value they need; any
#: other value is refused (the batch routes start from equilibrium at t = 0 with the shapes
#: of :data:`MANEUVERS`). ``Ft2`` and ``force`` are honoured as the magnitude's base value.
_BATCH_FIXED: dict[str, dict[str, Any]] = {
    "traction-step": {"t_on": 0.0},
    "braking": {"t_on": 0.0, "release": 0.0, "rear_fraction": 0.0},
}
#: setting -> magnitude it gives the base value of
_MAGNITUDE_SETTINGS: dict[str, tuple[str, str]] = {
    "traction-step": ("Ft2", "Ft2"),
    "braking": ("force", "Fb1"),
}


@dataclass(frozen=True)
class Maneuver:
    """A manoeuvre (:class:`icsus.maneuvers.Maneuver`, the one manoeuvre type) on a time grid.

    The batch routes' view of a manoeuvre: the settings stay on :attr:`source` (and travel with
    it to Dask workers, into the sweep digest and the dataset attributes, :meth:`describe`);
    this object adds only the time grid and the comfort metric's discard window.

    Attributes
    ----------
    source : icsus.maneuvers.Maneuver
        The manoeuvre and its settings.
    duration : float
        Simulated time, s.
    n_samples : int
        Samples of the time grid, including t = 0 and t = duration.
    discard_s : float
        Start of the record left out of ``rms_wk_accel``, s (0 for force manoeuvres).
    """

    source: Any
    duration: float = 20.0
    n_samples: int = 2001
    discard_s: float = 0.0

    @property
    def name(self) -> str:
        """The manoeuvre's name (a key of :data:`MANEUVERS`)."""
        return self.source.name

    @property
    def settings(self) -> dict[str, Any]:
        """The manoeuvre's settings (:meth:`icsus.maneuvers.Maneuver.settings`)."""
        return self.source.settings()

    @property
    def shapes(self) -> dict[str, str]:
        """``{input name: "step" | "ramp"}``; the magnitudes come from the parameter set."""
        return dict(MANEUVERS[self.name][0])

    @property
    def ramp_s(self) -> float:
        """Rise time of ``ramp`` inputs, s (the braking setting ``ramp``; 0 otherwise)."""
        return float(getattr(self.source, "ramp", 0.0)) if self.name == "braking" else 0.0

    @property
    def inputs(self) -> tuple[str, ...]:
        """Input names whose magnitudes are parameters (empty for road manoeuvres)."""
        return tuple(self.shapes)

    @property
    def is_road(self) -> bool:
        """True for the road manoeuvres (:data:`ROAD_MANEUVERS`)."""
        return self.name in ROAD_MANEUVERS

    @property
    def driven(self) -> tuple[str, ...]:
        """The model inputs the manoeuvre drives."""
        return ROAD_INPUTS if self.is_road else self.inputs

    @property
    def dt(self) -> float:
        """Grid spacing, s."""
        return self.duration / (self.n_samples - 1)

    def time(self) -> np.ndarray:
        """The time grid, s."""
        return np.linspace(0.0, self.duration, self.n_samples)

    def discard_index(self) -> int:
        """First grid sample inside the ``rms_wk_accel`` window (``ceil(discard_s / dt)``)."""
        return discard_index(self.discard_s, self.dt)

    def magnitudes(self, base: Mapping[str, float]) -> dict[str, float]:
        """Base values of the input magnitudes: the parameter set's, or the setting that fixes one."""
        out = {n: base[n] for n in self.inputs if n in base}
        if self.name in _MAGNITUDE_SETTINGS:
            setting, name = _MAGNITUDE_SETTINGS[self.name]
            value = self.settings.get(setting)
            if value is not None:
                out[name] = float(value)
        return out

    def fixed_magnitudes(self) -> tuple[str, ...]:
        """Magnitudes a setting fixes (they cannot be varied as parameters too)."""
        if self.name not in _MAGNITUDE_SETTINGS:
            return ()
        setting, name = _MAGNITUDE_SETTINGS[self.name]
        return (name,) if self.settings.get(setting) is not None else ()

    def shape_values(self, t: np.ndarray) -> np.ndarray:
        """Unit input shapes at times ``t``: array ``(len(t), len(inputs))``."""
        t = np.asarray(t, dtype=float)
        cols = []
        for shape in self.shapes.values():
            if shape == "step":
                cols.append(np.ones_like(t))
            else:
                cols.append(np.clip(t / self.ramp_s, 0.0, 1.0))
        return np.stack(cols, axis=-1)

    def breakpoints(self, signals=None) -> tuple[float, ...]:
        """Times inside (0, duration) where an input or its slope jumps, s.

        Road manoeuvres take them from their prepared ``signals`` (:func:`road_signals`).
        """
        tol = 1e-12 * self.duration
        if self.is_road:
            bps = signals.breakpoints if signals is not None else ()
            return tuple(sorted({float(b) for b in bps if tol < b < self.duration - tol}))
        if "ramp" in self.shapes.values() and self.ramp_s < self.duration:
            return (self.ramp_s,)
        return ()

    def describe(self) -> dict[str, Any]:
        """Everything that defines the manoeuvre, as JSON-able data (:func:`from_description`)."""
        return {
            "name": self.name,
            "settings": {k: _jsonable(v) for k, v in self.settings.items()},
            "duration": float(self.duration),
            "n_samples": int(self.n_samples),
            "discard_s": float(self.discard_s),
        }


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    return v


def from_description(d: Mapping[str, Any]) -> Maneuver:
    """The :class:`Maneuver` of :meth:`Maneuver.describe` (on a Dask worker, from a store)."""
    return maneuver(
        d["name"],
        duration=d["duration"],
        n_samples=d["n_samples"],
        settings=d["settings"],
        discard_s=d["discard_s"],
    )


def maneuver(
    name: Any,
    *,
    duration: float = 20.0,
    n_samples: int | None = None,
    ramp_s: float | None = None,
    settings: Mapping[str, Any] | None = None,
    discard_s: float | None = None,
) -> Maneuver:
    """A manoeuvre of the batch routes on its time grid.

    Parameters
    ----------
    name : str, icsus.maneuvers.Maneuver or Maneuver
        One of :data:`MANEUVERS`, or a manoeuvre from :func:`icsus.maneuver` (its settings are
        kept), or a :class:`Maneuver` (returned as is when nothing else is given).
    duration : float
        Simulated time, s (> 0).
    n_samples : int, optional
        Samples of the output grid (>= 2); default 2001 for the force manoeuvres and one per
        :data:`ROAD_DT` (1 ms) for the road manoeuvres.
    ramp_s : float, optional
        Braking only: the setting ``ramp`` (rise time, s, > 0).
    settings : mapping, optional
        Settings of :class:`icsus.maneuvers.Maneuver` (``--setting KEY=VALUE``; strings are
        converted). The batch routes refuse a setting they cannot honour (a force switched on
        after t = 0, a brake release or rear share); ``Ft2`` (traction-step) and ``force``
        (braking) become the magnitude's base value.
    discard_s : float, optional
        Road manoeuvres only: start of the record left out of ``rms_wk_accel``, s, rounded up to
        the grid. Default :func:`icsus.metrics.default_discard` (for ``road`` 1 s when the run
        is longer than 4 s, else 0; for ``bump`` 0), as :func:`icsus.simulate.simulate`.

    Raises
    ------
    ManeuverError
        On an unknown name or setting, a bad value, a setting a batch route cannot honour,
        ``discard_s`` for a force manoeuvre, or a ``discard_s`` that leaves no record.
    """
    from . import maneuvers as _signals  # noqa: PLC0415 - casadi signals
    from .metrics import default_discard  # noqa: PLC0415

    if isinstance(name, Maneuver):
        if settings or ramp_s is not None:
            name = maneuver(name.source, settings=settings, ramp_s=ramp_s).source
        else:
            return name
    settings = dict(settings or {})
    if ramp_s is not None:
        if (
            not (isinstance(name, str) and name == "braking")
            and getattr(name, "name", "") != "braking"
        ):
            raise ManeuverError(
                f"ramp_s (--ramp) applies to braking only, not to {getattr(name, 'name', name)!r}"
            )
        if not (isinstance(ramp_s, int | float) and math.isfinite(ramp_s) and ramp_s > 0):
            raise ManeuverError(
                f"manoeuvre ramp_s must be a positive number of seconds, not {ramp_s!r}"
            )
        if "ramp" in settings and float(settings["ramp"]) != float(ramp_s):
            raise ManeuverError(
                f"braking: ramp given twice (ramp_s/--ramp {ramp_s:g}, setting ramp="
                f"{settings['ramp']}); give one"
            )
        settings["ramp"] = ramp_s
    if isinstance(name, _signals.Maneuver):
        source = _signals.maneuver(name, **settings)
    else:
        if name not in MANEUVERS:
            raise ManeuverError(
                f"unknown manoeuvre {name!r} for the batch routes; choose one of: {', '.join(MANEUVERS)}"
            )
        source = _signals.maneuver(name, **settings)
    name = source.name
    if name not in MANEUVERS:
        raise ManeuverError(
            f"manoeuvre {name!r} is not available to the batch routes (sweep, sensitivity, gsa, "
            f"optimize); choose one of: {', '.join(MANEUVERS)}, or run it with icsus simulate"
        )
    for key, need in _BATCH_FIXED.get(name, {}).items():
        have = source.settings()[key]
        if have != need:
            raise ManeuverError(
                f"{name}: setting {key}={have:g} cannot be honoured by the batch routes (sweep, "
                f"sensitivity, gsa, optimize: they need {key}={need:g}); run it with icsus simulate"
            )
    if name == "braking" and not source.settings()["ramp"] > 0:
        raise ManeuverError("braking: setting ramp must be positive for the batch routes")
    if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
        raise ManeuverError(
            f"manoeuvre duration must be a positive number of seconds, not {duration!r}"
        )
    if duration < MIN_DURATION:
        raise ManeuverError(
            f"manoeuvre duration {duration:g} s is below the solver's resolution "
            f"(at least {MIN_DURATION:g} s)"
        )
    road = name in ROAD_MANEUVERS
    if n_samples is None:
        n_samples = int(round(duration / ROAD_DT)) + 1 if road else 2001
    if not (isinstance(n_samples, int) and n_samples >= 2):
        raise ManeuverError(f"manoeuvre n_samples must be an integer >= 2, not {n_samples!r}")
    if road:
        if discard_s is None:
            discard_s = default_discard(name, duration)
        if not (isinstance(discard_s, int | float) and math.isfinite(discard_s) and discard_s >= 0):
            raise ManeuverError(
                f"manoeuvre {name!r}: discard_s must be a number of seconds >= 0, not {discard_s!r}"
            )
    else:
        if discard_s not in (None, 0, 0.0):
            raise ManeuverError(
                f"discard_s applies to the road manoeuvres ({', '.join(ROAD_MANEUVERS)}), "
                f"not to {name!r}"
            )
        discard_s = 0.0
    man = Maneuver(
        source=source, duration=float(duration), n_samples=n_samples, discard_s=float(discard_s)
    )
    if road and man.discard_index() >= n_samples - 1:
        raise ManeuverError(
            f"manoeuvre {name!r}: discard_s = {discard_s:g} s leaves no record of the "
            f"{duration:g} s run"
        )
    return man


def signal_names(man: Maneuver) -> tuple[str, ...]:
    """Rows of the trajectory signals: :data:`SIGNALS`, then :data:`WK_SIGNAL` for road runs."""
    return SIGNALS + ((WK_SIGNAL,) if man.is_road else ())


def free_names(
    model: Model, man: Maneuver, base: Mapping[str, float] | None = None
) -> tuple[str, ...]:
    """Names that can be varied: the model's parameters, the manoeuvre's input magnitudes, then
    (given the base set) the names a derived model parameter of ``base`` is computed from
    (``alpha1`` of the exact models when the pivots are derived, :func:`icsus.params.depends_on`)."""
    own = tuple(model.parameter_names) + tuple(man.inputs)
    if base is None:
        return own
    extra: set[str] = set()
    for n in model.parameter_names:
        extra |= depends_on(n, base)
    return own + tuple(sorted(extra - set(own)))


def variant_vectors(
    model: Model,
    man: Maneuver,
    base: Mapping[str, float],
    names: Sequence[str],
    values: np.ndarray,
    *,
    where: str = "--vary",
) -> tuple[np.ndarray, np.ndarray]:
    """Parameter vectors ``(np, n)`` and manoeuvre magnitudes ``(len(man.inputs), n)`` per variant.

    The one parameter pipeline of the batch routes: :func:`icsus.params.variants` validates the
    varied values (in the words of ``--set``) and derives the derived defaults of ``base`` again
    per variant, as ``--set`` and :func:`icsus.params.load_params` do for one run.
    """
    check_names(model, man, names, base)
    split_values(model, man, base)  # every name present and finite
    cols = variants(base, names, values, where=where)
    fixed = man.magnitudes(base)
    for n in man.fixed_magnitudes():
        cols[n] = np.full(len(values), fixed[n])
    P = np.array([cols[n] for n in model.parameter_names], dtype=float).reshape(
        model.np, len(values)
    )
    A = np.array([cols[n] for n in man.inputs], dtype=float).reshape(len(man.inputs), len(values))
    return P, A


#: Parameters a road manoeuvre holds fixed: the rear wheel's delay (L1 + L2) / v is part of the
#: prepared road signal, taken from the base parameter set.
ROAD_FIXED: tuple[str, ...] = ("L1", "L2")


def default_names(
    model: Model, man: Maneuver, base: Mapping[str, float] | None = None
) -> list[str]:
    """Default names to differentiate: all free names but ``g`` (and L1, L2 on road runs; and
    the sprocket geometry when ``base`` has the shaft drive, which does not use it)."""
    skip = {"g", *(ROAD_FIXED if man.is_road else ())}
    if base is not None and is_shaft_set(base):
        skip |= set(SPROCKET_NAMES)
    return [n for n in free_names(model, man) if n not in skip]


def split_values(
    model: Model, man: Maneuver, base: Mapping[str, float]
) -> tuple[np.ndarray, np.ndarray]:
    """Base parameter vector (model order) and manoeuvre magnitudes (``man.inputs`` order).

    A magnitude a setting fixes (``Ft2``, braking ``force``) takes the setting's value.
    """
    base = {**base, **man.magnitudes(base)}
    names = free_names(model, man)
    missing = [n for n in names if n not in base]
    if missing:
        raise ParameterError(
            f"model {model.name!r} with manoeuvre {man.name!r} needs parameter(s) {', '.join(missing)}"
        )
    vals = []
    for n in names:
        v = float(base[n])
        check_values(n, v)
        vals.append(v)
    v = np.array(vals)
    return v[: model.np], v[model.np :]


def check_model(model: Model, man: Maneuver) -> None:
    """Raise ManeuverError when ``model`` lacks an input the manoeuvre drives."""
    missing = [n for n in man.driven if n not in model.input_names]
    if missing:
        raise ManeuverError(
            f"manoeuvre {man.name!r} drives input(s) {', '.join(missing)}, which model "
            f"{model.name!r} lacks (its inputs: {', '.join(model.input_names)})"
        )


def check_names(
    model: Model,
    man: Maneuver,
    names: Sequence[str],
    base: Mapping[str, float] | None = None,
) -> None:
    """Raise ParameterError on a name that is not a free name (:func:`free_names`)."""
    allowed = free_names(model, man, base)
    for n in names:
        if n not in allowed:
            raise ParameterError(
                f"unknown parameter {n!r} for model {model.name!r} and manoeuvre {man.name!r}; "
                f"choose from: {', '.join(allowed)}"
            )
        if n in man.fixed_magnitudes():
            raise ParameterError(
                f"parameter {n} cannot be varied under manoeuvre {man.name!r}: its setting "
                f"fixes it ({man.settings})"
            )
        if man.is_road and n in ROAD_FIXED:
            raise ParameterError(
                f"parameter {n} cannot be varied under manoeuvre {man.name!r}: the rear wheel's "
                "road delay (L1 + L2)/v is fixed by the base parameter set"
            )
    dup = sorted({n for n in names if list(names).count(n) > 1})
    if dup:
        raise ParameterError(f"parameter(s) {', '.join(dup)} given more than once")
    if base is not None:  # the shaft drive takes no sprocket geometry (as --set refuses it)
        check_drive_use("shaft" if is_shaft_set(base) else "chain", names, "parameter")


def road_signals(model: Model, man: Maneuver, params: Mapping[str, float] | np.ndarray):
    """The :class:`icsus.maneuvers.InputSignals` of a road manoeuvre.

    ``params`` is the base parameter set (a mapping, as :func:`icsus.simulate.simulate` gets it)
    or a parameter vector of ``model``; its wheelbase ``L1 + L2`` sets the rear wheel's delay
    (for the exact models, which have no L1, L2, only the mapping has it).
    """
    check_model(model, man)
    if not isinstance(params, Mapping):
        params = dict(zip(model.parameter_names, np.asarray(params, dtype=float), strict=True))
    return man.source.prepare(params, man.duration)


def road_start(model: Model, signals) -> dict[str, float]:
    """Road heights under the wheels at t = 0: the inputs the start equilibrium holds under."""
    u = signals(0.0)
    return {n: float(u[n][0]) for n in ("zr1", "zr2") if n in u}


def _signal_expr(model: Model, x, u, p) -> ca.MX | ca.SX:
    """The :data:`SIGNALS` as one column, from the state and the model outputs."""
    out = model.outputs(x, u, p)
    rows = []
    for s in SIGNALS:
        if s in model.state_names:
            rows.append(x[model.state_names.index(s)])
        else:
            rows.append(out[model.output_names.index(s)])
    return ca.vertcat(*rows)


def _input_expr(model: Model, man: Maneuver, mags, shape_vals):
    u = [ca.MX(0) if isinstance(mags, ca.MX) else 0.0] * model.nu
    for j, n in enumerate(man.inputs):
        u[model.input_names.index(n)] = mags[j] * shape_vals[j]
    return ca.vertcat(*u)


def _road_input_expr(model: Model, signals, t) -> ca.MX:
    us = signals.function(t)
    rows = [
        us[signals.names.index(n)] if n in signals.names else ca.MX(0) for n in model.input_names
    ]
    return ca.vertcat(*rows)


def trajectory_function(
    model: Model,
    man: Maneuver,
    *,
    tol: float = 1e-10,
    name: str = "trajectory",
    params: Mapping[str, float] | np.ndarray | None = None,
) -> ca.Function:
    """``F(p, a, x0, jpinv) -> S``: the signals on the time grid, from CVODES.

    ``p`` are the model parameters, ``a`` the manoeuvre magnitudes; ``S`` has shape
    ``(len(signal_names(man)), n_samples)``. The start state is the static equilibrium of ``p``
    (under the road heights at t = 0 for road manoeuvres), entered as one Newton step from the
    numerical equilibrium ``x0`` so that its first derivative with respect to ``p`` is the
    implicit-function-theorem derivative. The function is differentiable by CasADi (forward and
    adjoint CVODES sensitivities). Integration is split where an input or its slope jumps (the
    ramp's end, a bump's edges) so that the right-hand side is smooth on every segment; inside a
    segment the road signal is evaluated with time clamped into it.

    Road manoeuvres augment the ODE with the Wk weighting filter (:func:`wk_realization`, at rest
    at t = 0) driven by the model output ``yddot``, and with the state ``int_aw2`` whose rate is
    the squared weighted acceleration, so ``rms_wk_accel`` is a differentiable function of ``S``.

    Parameters
    ----------
    model : Model
    man : Maneuver
    tol : float
        CVODES absolute and relative tolerance.
    name : str
        Name of the CasADi function.
    params : mapping or ndarray, optional
        Road manoeuvres only (required there): the base parameter set (or vector) whose
        wheelbase sets the road signals (:func:`road_signals`).
    """
    check_model(model, man)
    x = ca.MX.sym("x", model.nx)
    t = ca.MX.sym("t")
    p = ca.MX.sym("p", model.np)
    a = ca.MX.sym("a", len(man.inputs))
    # quad_err_con: the adjoint parameter quadratures join the error test (without it the
    # adjoint gradient of rms_wk_accel on a road was off by 3e-5 relative; with it 4e-7)
    opts = {
        "abstol": tol,
        "reltol": tol,
        "max_num_steps": 200000,
        "quad_err_con": True,
        "disable_internal_warnings": True,  # a failure is one exception, not CVODES's stderr
    }
    grid = man.time()
    if not man.is_road:
        shp = []
        for shape in man.shapes.values():
            shp.append(1.0 if shape == "step" else ca.fmin(t / man.ramp_s, 1.0))
        u = _input_expr(model, man, a, shp)
        dae = {"x": x, "t": t, "p": ca.vertcat(p, a), "ode": model.ode(x, u, p)}
        cuts = [0.0, *man.breakpoints(), man.duration]
        sig = ca.Function("sig", [x, t, p, a], [_signal_expr(model, x, u, p)])
        return _TrajectoryBuilder(model, man, lambda t0, t1: dae, opts, grid, cuts, name).build(
            sig, ca.DM.zeros(model.nu), 0
        )
    if params is None:
        raise ManeuverError(
            f"manoeuvre {man.name!r}: trajectory_function needs params (the road's wheelbase)"
        )
    signals = road_signals(model, man, params)
    Af, Bf, Cf = wk_realization()
    nf = Af.shape[0]
    z = ca.MX.sym("z", nf)
    q = ca.MX.sym("q")
    iy = model.output_names.index("yddot")

    # the model, the filter and the quadrature as one SX function (fast to evaluate); only the
    # road signal (a spline for ``road``) stays MX
    xs, zs = ca.SX.sym("x", model.nx), ca.SX.sym("z", nf)
    us, ps = ca.SX.sym("u", model.nu), ca.SX.sym("p", model.np)
    acc = model.outputs(xs, us, ps)[iy]
    core = ca.Function(
        "wk_core",
        [xs, zs, us, ps],
        [
            ca.vertcat(
                model.ode(xs, us, ps),
                ca.mtimes(ca.DM(Af), zs) + ca.DM(Bf) * acc,
                ca.mtimes(ca.DM(Cf).T, zs) ** 2,
            )
        ],
    )

    def dae_for(t0: float, t1: float) -> dict:
        eps = 1e-12 * (t1 - t0)
        tc = ca.fmin(ca.fmax(t, t0 + eps), t1 - eps)
        rhs = core(x, z, _road_input_expr(model, signals, tc), p)
        return {"x": ca.vertcat(x, z, q), "t": t, "p": ca.vertcat(p, a), "ode": rhs}

    u_t = _road_input_expr(model, signals, t)
    sig = ca.Function(
        "sig", [ca.vertcat(x, z, q), t, p, a], [ca.vertcat(_signal_expr(model, x, u_t, p), q)]
    )
    u0 = np.zeros(model.nu)
    for n, v in road_start(model, signals).items():
        u0[model.input_names.index(n)] = v
    cuts = [0.0, *man.breakpoints(signals), man.duration]
    return _TrajectoryBuilder(model, man, dae_for, opts, grid, cuts, name).build(
        sig, ca.DM(u0), nf + 1
    )


@dataclass
class _TrajectoryBuilder:
    model: Model
    man: Maneuver
    dae_for: Any
    opts: dict
    grid: np.ndarray
    cuts: list
    name: str

    def build(self, sig: ca.Function, u0: ca.DM, n_extra: int) -> ca.Function:
        model = self.model
        P = ca.MX.sym("P", model.np)
        A = ca.MX.sym("A", len(self.man.inputs))
        # start state x0(p) = x0n - J+ f(x0n, u0, p) with x0n the numerical equilibrium and J+ the
        # pseudo-inverse of the state Jacobian there (both supplied numerically): since
        # f(x0n, u0, p) = 0 the value is x0n and the first derivative is -J+ df/dp, the
        # implicit-function-theorem derivative (least-squares where a mode has zero stiffness).
        # Extra states (the weighting filter and its quadrature) start at rest.
        x0n = ca.MX.sym("x0n", model.nx)
        jpinv = ca.MX.sym("jpinv", model.nx, model.nx)
        x_start = x0n - ca.mtimes(jpinv, model.ode(x0n, u0, P))
        x_start = ca.vertcat(x_start, ca.DM.zeros(n_extra))
        xk = x_start
        xs, ts = [x_start], [0.0]
        eps = 1e-12 * self.man.duration
        for i, (t0, t1) in enumerate(zip(self.cuts[:-1], self.cuts[1:], strict=True)):
            inside = [float(v) for v in self.grid if t0 + eps < v <= t1 + eps]
            # a grid time within round-off of the segment end is the end (CVODES's backward
            # problem refuses output times closer than its resolution)
            outs = [t1 if abs(v - t1) <= eps else v for v in inside]
            if not outs or outs[-1] != t1:
                outs.append(t1)
            dae = self.dae_for(t0, t1)
            F = ca.integrator(f"{self.name}_seg{i}", "cvodes", dae, t0, outs, self.opts)
            X = F(x0=xk, p=ca.vertcat(P, A))["xf"]
            xs.append(X[:, : len(inside)])
            ts.extend(inside)
            xk = X[:, -1]
        n = len(ts)
        S = sig.map(n)(ca.horzcat(*xs), ca.DM(ts).T, ca.repmat(P, 1, n), ca.repmat(A, 1, n))
        return ca.Function(self.name, [P, A, x0n, jpinv], [S], ["p", "a", "x0", "jpinv"], ["S"])


def start_inputs(
    model: Model, p: np.ndarray, inputs: Mapping[str, float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """``(x0, J+)`` for :func:`trajectory_function`: the equilibrium and its Jacobian pseudo-inverse.

    ``inputs`` are the constant inputs of the equilibrium (road heights at t = 0 on road runs).
    """
    x0, _ = start_state(model, p, inputs)
    x = ca.SX.sym("x", model.nx)
    u0 = np.zeros(model.nu)
    for n, v in (inputs or {}).items():
        u0[model.input_names.index(n)] = v
    jac = ca.Function("jx", [x], [ca.jacobian(model.ode(x, ca.DM(u0), p), x)])
    return x0, np.linalg.pinv(np.array(jac(x0)))


def run_start(
    model: Model, man: Maneuver, p: np.ndarray, base: Mapping[str, float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`start_inputs` for manoeuvre ``man`` (road runs start on the road at t = 0, its
    signals from ``base``, default ``p``: :func:`road_signals`)."""
    sig = road_signals(model, man, p if base is None else base) if man.is_road else None
    return start_inputs(model, p, road_start(model, sig) if sig is not None else None)


def simulate_signals(
    model: Model,
    man: Maneuver,
    p: np.ndarray,
    a: np.ndarray,
    *,
    tol: float = 1e-10,
    base: Mapping[str, float] | None = None,
) -> np.ndarray:
    """The signals of one variant on the time grid, shape ``(len(signal_names(man)), n_samples)``.

    ``base``: the parameter set the road signals are prepared from (default ``p``).
    """
    F = trajectory_function(model, man, tol=tol, params=p if base is None else base)
    x0, jp = run_start(model, man, p, base)
    return np.array(F(p, a, x0, jp))
