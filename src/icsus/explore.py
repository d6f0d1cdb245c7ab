"""Live exploration of any parameter set and layout: sliders, modes, road FRF, ride, responses, AD sensitivities.

:class:`Explorer` is an ipywidgets application (``pip install 'icsus[explore]'``) for a notebook,
and the page that ``icsus explore`` serves in a browser (Voila). Every number it shows comes from
the functions the command line calls: :func:`icsus.analysis.modes.modes` (``icsus modes``),
:func:`icsus.analysis.linear.frf` (``icsus frf``), :func:`icsus.analysis.ride.ride_spectral` (``icsus ride``),
:func:`icsus.engine.simulate.simulate` (``icsus simulate``), :func:`icsus.analysis.modes.mode_sensitivities`
and :func:`icsus.analysis.sensitivity.sensitivity` (``icsus sensitivity``), on the parameter set that
:meth:`icsus.params.ParameterSet.with_values` (the pipeline of ``--set``) makes from the
sliders. The sliders' limits come from the parameter contract (:data:`icsus.params.PARAMETER_SPECS`
and :data:`icsus.params.CHECKS`): a slider never leaves a parameter's valid range.

The programmatic API drives it without a browser::

    ex = Explorer(params="sport", model="hybrid", wheels="tyred")
    ex.set(k1=150e3)                      # or ex.set(k1="150 N/mm")
    ex.state["modes"][0]["wn_hz"]         # the first mode's natural frequency, Hz
    ex.save("my_bike.toml")               # the set as an annotated parameter file
"""

from __future__ import annotations

import contextlib
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .engine.model import Model
from .engine.model import model as load_model
from .errors import IcsusError, MissingExtraError, ParameterError, SimulationError
from .params import (
    CHECKS,
    PARAMETER_SPECS,
    SPROCKET_NAMES,
    ParameterSet,
    check_values,
    derived_names,
)
from .plot.explore import frf_figure, response_figure, tornado_figure

__all__ = [
    "GROUPS",
    "LAYOUTS",
    "RESPONSES",
    "RESPONSE_METRICS",
    "SMALL_ANGLE_DEG",
    "SliderSpec",
    "slider_specs",
    "LayoutResult",
    "analyse",
    "response",
    "metric_names",
    "Explorer",
]

#: The layouts the explorer offers (the corrected ones ``icsus params check`` reports).
LAYOUTS = ("interconnected", "conventional", "hybrid")

#: Slider groups, in the order of what ``icsus params check`` reports from them: the masses
#: behind the frequencies, the geometry of the equilibrium condition d1 L1/r1 = d2 L2/r2 and of
#: anti-squat/anti-dive, the springs and dampers behind the wheel rates, the tyres, the chain
#: drive's sprockets (anti-squat) and the rider's seat (comfort). A model parameter in no group
#: lands in "other".
# fmt: off
GROUPS: dict[str, tuple[str, ...]] = {
    "masses and inertia (frequencies)": ("m", "I", "m1", "m2"),
    "geometry (equilibrium condition, anti-squat, anti-dive)": (
        "L1", "L2", "H", "l1", "l2", "alpha1", "alpha2", "d1", "d2", "r1", "r2", "h1", "h2",
        "rho1", "rho2", "xp1", "zp1", "xp2", "zp2",
    ),
    "springs and dampers (wheel rates)": ("k", "c", "k1", "c1", "k2", "c2"),
    "tyres": ("kt1", "ct1", "kt2", "ct2"),
    "chain drive (anti-squat)": SPROCKET_NAMES,
    "seat (comfort)": ("x_seat", "z_seat"),
}
# fmt: on

#: The responses shown: manoeuvre name -> (settings, duration [s]) of :func:`icsus.maneuver`.
RESPONSES: dict[str, tuple[dict[str, Any], float]] = {
    "traction-step": ({}, 3.0),
    "braking": ({}, 3.0),
    "bump": ({"height": 0.05, "length": 0.5, "v": 10.0}, 2.0),
}
_DT = 0.01  # response output grid [s]
#: Pitch beyond which a response of the linear kinematics is flagged as out of its range [deg].
SMALL_ANGLE_DEG = 10.0

#: Response metrics offered for the AD sensitivities (through CVODES, as ``icsus sensitivity``).
RESPONSE_METRICS = (
    ("braking", "peak_abs_theta"),
    ("braking", "min_R1"),
    ("traction-step", "peak_abs_theta"),
    ("traction-step", "min_R2"),
    ("bump", "peak_abs_theta"),
)
_MODAL_FIGURES = ("wn_hz", "damping_ratio")

# the scale of a slider for a parameter whose value is 0, by SI unit (half the slider's span)
_ZERO_SPAN = {"m": 0.1, "rad": 0.2, "N/m": 1e5, "N*s/m": 1e4, "kg": 10.0, "kg*m**2": 10.0}
_FRF_F = np.geomspace(0.3, 30.0, 200)
_FRF_OUTPUTS = ("y", "theta")


# --------------------------------------------------------------------------------------------
# sliders from the parameter contract


@dataclass(frozen=True)
class SliderSpec:
    """One slider: a parameter of the model with its metadata and its range.

    Attributes
    ----------
    name, group, unit, description, check : str
        From :data:`icsus.params.PARAMETER_SPECS` (unit SI, pint syntax) and :data:`GROUPS`.
    value : float
        The set's value (SI).
    lo, hi : float
        The slider's ends: around ``value`` (0 to 2x for a parameter that may be 0, half to 1.5x
        for one that must be positive, +-0.5x otherwise), pulled inside the parameter's valid
        range (:data:`icsus.params.CHECKS`) and checked by :func:`icsus.params.check_values`.
    """

    name: str
    group: str
    unit: str
    description: str
    check: str
    value: float
    lo: float
    hi: float

    @property
    def step(self) -> float:
        return (self.hi - self.lo) / 400.0


def _group_of(name: str) -> str:
    return next((g for g, names in GROUPS.items() if name in names), "other")


def _range(name: str, value: float) -> tuple[float, float]:
    spec = PARAMETER_SPECS[name]
    ok = CHECKS[spec.check][0]
    if value == 0.0:
        half = _ZERO_SPAN.get(spec.unit, 1.0)
    else:
        half = abs(value) * (1.0 if spec.check == "nonnegative" else 0.5)
    lo, hi = value - half, value + half
    for _ in range(64):  # pull each end towards the (valid) value until the contract accepts it
        if ok(lo) and not (spec.check == "positive" and lo <= 0.0):
            break
        lo = 0.5 * (lo + value) if lo != value else value
    for _ in range(64):
        if ok(hi):
            break
        hi = 0.5 * (hi + value)
    if spec.check == "nonnegative":
        lo = max(lo, 0.0)
    check_values(name, [lo, hi], "slider")
    return float(lo), float(hi)


def slider_specs(model: Model, params: ParameterSet) -> list[SliderSpec]:
    """The sliders of ``model`` on ``params``: its parameters that the set gives.

    Left out: ``g``; derived defaults (``r1 = l1 cos alpha1``, the exact pivots...), which
    follow the values they derive from as in every route; the sprocket geometry of a shaft
    drive (the chain's zero case, which enters no result).
    """
    derived = set(derived_names(params))
    out = []
    for name in model.parameter_names:
        if name == "g" or name in derived or name not in params:
            continue
        if params.drive == "shaft" and name in SPROCKET_NAMES:
            continue
        spec = PARAMETER_SPECS[name]
        v = float(params[name])
        lo, hi = _range(name, v)
        out.append(
            SliderSpec(name, _group_of(name), spec.unit, spec.description, spec.check, v, lo, hi)
        )
    order = list(GROUPS) + ["other"]
    return sorted(out, key=lambda s: order.index(s.group))


# --------------------------------------------------------------------------------------------
# one analysis of one layout


def metric_names(model: Model) -> list[str]:
    """The metrics whose AD sensitivities the explorer shows: each mode's ``wn_hz`` and
    ``damping_ratio`` (``mode 1 wn_hz``...), then :data:`RESPONSE_METRICS` (``braking
    peak_abs_theta``...)."""
    n = model.nx // 2
    modal = [f"mode {i} {fig}" for fig in _MODAL_FIGURES for i in range(1, n + 1)]
    return modal + [f"{man} {metric}" for man, metric in RESPONSE_METRICS]


@dataclass
class LayoutResult:
    """Everything the explorer shows for one layout on one parameter set.

    Attributes
    ----------
    model : Model
    modes : icsus.analysis.modes.ModalResult
    frf : icsus.analysis.linear.FRF
        Heave and pitch per metre of road height at the front wheel, the rear
        (L1 + L2)/speed later, over 0.3-30 Hz.
    ride : icsus.analysis.ride.RideResult or None
        Spectral ride on the ISO 8608 class at the speed; None with ``notes["ride"]`` saying why.
    responses : dict
        Manoeuvre name (:data:`RESPONSES`) -> its signals and metrics (:func:`response`).
    metric : str
        The metric of ``sensitivity``.
    value : float
        Its value (Hz, 1, rad or N).
    elasticity, gradient : dict
        Parameter -> (p / value) d value / d p, and d value / d p in SI units.
    notes : dict
        What could not be computed and why (one line each).
    """

    model: Model
    modes: Any
    frf: Any
    ride: Any
    responses: dict[str, Any]
    metric: str
    value: float
    elasticity: dict[str, float]
    gradient: dict[str, float]
    notes: dict[str, str] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """JSON-ready numbers: modes as ``icsus modes --json`` reports them, the ride RMS,
        each response's peaks, the sensitivities."""
        out: dict[str, Any] = {
            "model": self.model.name,
            "kinematics": self.model.kinematics,
            "wheels": self.model.wheels,
            "modes": [m.to_dict() for m in self.modes.modes],
            "frf": {
                "f_hz": self.frf.f.tolist(),
                **{f"{o}/road": np.abs(self.frf(o, "road")).tolist() for o in self.frf.outputs},
            },
            "ride": None if self.ride is None else self.ride.to_dict()["rms"],
            "responses": {name: _response_summary(r) for name, r in self.responses.items()},
            "sensitivity": {
                "metric": self.metric,
                "value": self.value,
                "elasticity": dict(self.elasticity),
                "gradient": dict(self.gradient),
            },
            "notes": dict(self.notes),
        }
        return out


def _response_summary(r: Mapping[str, np.ndarray]) -> dict[str, float]:
    return {k: float(v) for k, v in r.items() if k.startswith(("peak_", "min_", "final_"))}


_TRAJECTORIES: dict[tuple, Any] = {}  # (model, manoeuvre, wheelbase) -> CasADi trajectory function
_TOL = 1e-7  # CVODES tolerance of the responses (figures and their peaks; the sweeps use 1e-10)


def _grid_maneuver(name: str):
    from .inputs.maneuvers import maneuver as on_grid

    settings, duration = RESPONSES[name]
    return on_grid(
        name, duration=duration, n_samples=int(round(duration / _DT)) + 1, settings=settings
    )


def response(
    model: Model, params: ParameterSet, name: str, start: tuple | None = None
) -> dict[str, np.ndarray]:
    """One response of :data:`RESPONSES`: the signals of the sweep and sensitivity engine
    (:func:`icsus.engine.trajectory.trajectory_function`: CVODES from the static equilibrium, split at the
    inputs' kinks) on a 5 ms grid, with the metrics of :data:`icsus.inputs.metrics.METRICS` on them.

    The CasADi function is built once per model and manoeuvre (and wheelbase, which sets a road
    manoeuvre's rear delay), so a slider update only integrates. ``start``: the ``(x0, J+)`` of
    :func:`icsus.engine.trajectory.run_start` when the caller has it (the same static equilibrium for
    every manoeuvre that starts on a level road).

    Returns
    -------
    dict
        ``t`` [s] and every signal of :data:`icsus.inputs.metrics.SIGNALS` (SI), then the metrics
        (``peak_abs_theta``, ``min_R1``, ...).
    """
    from .engine.numeric import native_stderr_silenced
    from .engine.trajectory import run_start, split_values, trajectory_function
    from .inputs.metrics import METRICS, SIGNALS, metric_values

    man = _grid_maneuver(name)
    key = (model.name, model.kinematics, model.wheels, name)
    if man.is_road:
        key += (float(params["L1"]) + float(params["L2"]),)
    F = _TRAJECTORIES.get(key)
    if F is None:
        if len(_TRAJECTORIES) > 64:
            _TRAJECTORIES.clear()
        F = _TRAJECTORIES[key] = trajectory_function(model, man, tol=_TOL, params=params)
    p0, a0 = split_values(model, man, params)
    x0, jp = start if start is not None else run_start(model, man, p0, params)
    try:
        # CasADi's warnings and dump of a failed integration: through fd 2, or through
        # sys.stderr where Python replaced it (a notebook's or Voila's kernel)
        with native_stderr_silenced(), contextlib.redirect_stderr(io.StringIO()):
            S = np.array(F(p0, a0, x0, jp))
    except RuntimeError:
        raise SimulationError(f"{name}: the response could not be integrated") from None
    if not np.isfinite(S).all():
        raise SimulationError(f"{name}: the response is not finite")
    out = {"t": man.time()} | {sig: S[i] for i, sig in enumerate(SIGNALS)}
    names = [m for m, (_, red, _, _) in METRICS.items() if red != "wk_rms"]
    out |= dict(zip(names, metric_values(S, names, man).tolist(), strict=True))
    return out


def _road_start(model: Model, man, params) -> dict[str, float]:
    from .engine.trajectory import road_signals, road_start

    return road_start(model, road_signals(model, man, params))


def _modal_sensitivity(sens, metric: str, names: Sequence[str]):
    _, k, fig = metric.split()
    i = int(k) - 1
    if not 0 <= i < len(sens.modes.modes):
        raise ParameterError(f"metric {metric!r}: the model has {len(sens.modes.modes)} modes")
    value = float(getattr(sens.modes.modes[i], fig))
    row = getattr(sens, fig)[i]
    return value, {n: float(row[sens.parameter_names.index(n)]) for n in names}


def _response_sensitivity(model: Model, ps: ParameterSet, metric: str, names: Sequence[str]):
    from .analysis.sensitivity import sensitivity
    from .engine.trajectory import default_names

    man_name, m = metric.split()
    man = _grid_maneuver(man_name)
    allowed = set(default_names(model, man))
    s = sensitivity(model, ps, man, m, [n for n in names if n in allowed], tol=_TOL)
    return s.value, dict(s.gradient)


def _responses(model: Model, params: ParameterSet, notes: dict[str, str]) -> dict[str, dict]:
    """:func:`response` of every manoeuvre of :data:`RESPONSES`; one that cannot be integrated
    (a divergent exact model) and a pitch past :data:`SMALL_ANGLE_DEG` in the linear
    kinematics are written to ``notes``."""
    from .engine.numeric import parameter_vector
    from .engine.trajectory import start_inputs

    out = {}
    level = None  # the start of every manoeuvre that begins at rest on a level road
    for name in RESPONSES:
        man = _grid_maneuver(name)
        flat = not man.is_road or not any(_road_start(model, man, params).values())
        if flat and level is None:
            level = start_inputs(model, parameter_vector(model, params))
        try:
            out[name] = response(model, params, name, level if flat else None)
        except SimulationError as exc:  # e.g. a divergent exact model: the others still show
            notes[f"response {name}"] = _one_line(exc)
    big = {n: math.degrees(r["peak_abs_theta"]) for n, r in out.items()}
    big = {n: v for n, v in big.items() if v > SMALL_ANGLE_DEG}
    if big and model.kinematics == "linear":
        notes["responses"] = (
            "pitch reaches "
            + ", ".join(f"{v:.3g} deg under {n}" for n, v in big.items())
            + f": beyond the small angles (about {SMALL_ANGLE_DEG:g} deg) the linear kinematics assume"
        )
    return out


def analyse(
    model: Model,
    params: ParameterSet,
    *,
    road_class: str = "C",
    speed: float = 20.0,
    metric: str = "mode 1 wn_hz",
    sensitivity_names: Sequence[str] | None = None,
) -> LayoutResult:
    """The explorer's numbers for one layout, from the functions the commands call.

    Parameters
    ----------
    model : Model
    params : ParameterSet
    road_class : {"A", ..., "H"}
        ISO 8608 class of the ride figures.
    speed : float
        Forward speed [m/s] of the road FRF's wheelbase delay and of the ride.
    metric : str
        One of :func:`metric_names`.
    sensitivity_names : sequence of str, optional
        Parameters to differentiate with respect to (default the sliders').

    Raises
    ------
    IcsusError
        The set has no static equilibrium for the model, or an input is bad (one line).
    SimulationError
        A response could not be integrated.
    """
    from .analysis.linear import frf, linearize
    from .analysis.modes import mode_sensitivities, modes
    from .analysis.ride import ride_spectral

    if metric not in metric_names(model):
        raise ParameterError(
            f"unknown metric {metric!r}; choose one of: {', '.join(metric_names(model))}"
        )
    notes: dict[str, str] = {}
    names = (
        list(sensitivity_names)
        if sensitivity_names is not None
        else [s.name for s in slider_specs(model, params)]
    )
    if metric.startswith("mode "):
        # the modes of icsus modes, with their exact derivatives (one linearization for both)
        sens = mode_sensitivities(model, params)
        res = sens.modes
        value, grad = _modal_sensitivity(sens, metric, names)
    else:
        res = modes(model, params)  # icsus modes
        value, grad = _response_sensitivity(model, params, metric, names)
    ss = linearize(model, params)
    fr = frf(ss, params, ["road"], list(_FRF_OUTPUTS), _FRF_F, v=float(speed))  # icsus frf
    try:
        ride = ride_spectral(model, params, road_class, float(speed))  # icsus ride
    except IcsusError as exc:
        ride, notes["ride"] = None, _one_line(exc)
    responses = _responses(model, params, notes)
    elast = {n: (float(params[n]) / value * g if value != 0 else math.nan) for n, g in grad.items()}
    return LayoutResult(model, res, fr, ride, responses, metric, value, elast, grad, notes)


def _one_line(exc: BaseException) -> str:
    return (str(exc).splitlines() or [type(exc).__name__])[0]


# --------------------------------------------------------------------------------------------
# the explorer


def _load(
    params: str | ParameterSet, required: Sequence[str], drive: str | None, overrides: Sequence[str]
):
    """The set and its label: a built-in name or a file, by the rule of ``--params``
    (:func:`icsus.params.is_file_spec`), then the ``--set`` strings and ``--drive``."""
    from .params import builtin_names, is_file_spec, load_params

    if isinstance(params, ParameterSet):
        if overrides or drive:
            raise ParameterError(
                "overrides and drive apply to a set named by file or built-in name"
            )
        return params, "a ParameterSet from Python"
    if not isinstance(params, str):
        raise ParameterError(
            f"params {params!r}: give a built-in set name, a file or a ParameterSet"
        )
    kw = {"overrides": list(overrides) or None, "required": list(required), "drive": drive}
    label = "; ".join([params, *(f"--set {o}" for o in overrides)])
    if is_file_spec(params):
        return load_params(params, **kw), label
    if params not in builtin_names():
        raise ParameterError(
            f"params {params!r} is not a built-in set ({', '.join(builtin_names())}); a file is "
            "named as a path or with a .toml/.json suffix"
        )
    return load_params(builtin=params, **kw), label


def _si(name: str, value: Any) -> float:
    """A value of ``set`` as a checked SI float: a number (SI, radians) or a quantity string
    (``"150 N/mm"``), read by the one quantity parser and checked by the one validation."""
    from .params import quantity_to_si

    if isinstance(value, str):
        x = quantity_to_si(name, value, PARAMETER_SPECS[name].unit, "set")
    elif isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        x = float(value)
    else:
        raise ParameterError(f"set: {name}: expected a number or a quantity string, got {value!r}")
    check_values(name, x, "set")
    return x


def _modes(model: Model, params: ParameterSet):
    from .analysis.modes import modes

    return modes(model, params)


class Explorer:
    """Sliders over a parameter set, and the layout's modes, road FRF, ride, responses and
    AD sensitivities, recomputed on every change.

    Parameters
    ----------
    params : str or ParameterSet
        A built-in set name or a parameter file (as ``--params``), or a set.
    model : str
        The layout: one of :data:`LAYOUTS` (default the thesis's interconnected one).
    kinematics, wheels : str
        As ``--kinematics``, ``--wheels``.
    compare : sequence of str
        Layouts shown side by side with ``model`` on the same parameters.
    road_class : str
        ISO 8608 class of the ride figures (default C).
    speed : float
        Forward speed [m/s] (default 20).
    metric : str, optional
        The metric of the tornado chart, one of :func:`metric_names` (default: the natural
        frequency of the lowest mode that has one, ``mode 1 wn_hz`` unless mode 1 is rigid).
    drive : {"chain", "shaft"}, optional
        As ``--drive``.
    overrides : sequence of str
        ``--set`` strings (``"k=50 N/mm"``) applied to a set named by file or built-in name.
    save_to : str
        The file "save as parameter file" proposes (``icsus explore --out``).

    Attributes
    ----------
    params : ParameterSet
        The current set (what the sliders say, when valid).
    sliders : dict
        Name -> :class:`SliderSpec` of the sliders, with the set's bounds.
    widget : ipywidgets.Widget
        The page; a notebook displays the explorer itself.
    """

    def __init__(
        self,
        params: str | ParameterSet = "sport",
        model: str = "interconnected",
        kinematics: str = "linear",
        wheels: str = "rigid",
        *,
        compare: Sequence[str] = (),
        road_class: str = "C",
        speed: float = 20.0,
        metric: str | None = None,
        drive: str | None = None,
        overrides: Sequence[str] = (),
        save_to: str = "explored.toml",
    ) -> None:
        try:
            import ipywidgets  # noqa: F401
        except ImportError:
            raise MissingExtraError(
                "icsus.explore.Explorer needs ipywidgets: pip install 'icsus[explore]'"
            ) from None
        self.kinematics, self.wheels = kinematics, wheels
        self._model = load_model(model, kinematics, wheels)
        if model not in LAYOUTS:
            raise ParameterError(f"model {model!r}: the explorer offers {', '.join(LAYOUTS)}")
        base, self.label = _load(params, self._model.parameter_names, drive, overrides)
        self._base = base
        self.params = base
        self.sliders = {s.name: s for s in slider_specs(self._model, base)}
        if metric is None:  # the lowest mode with a frequency (not a rigid-body one)
            kinds = [md.kind for md in _modes(self._model, base).modes]
            k = next((i for i, kd in enumerate(kinds) if kd not in ("rigid", "divergent")), 0)
            metric = f"mode {k + 1} wn_hz"
        self.road_class, self.speed, self.metric = road_class, float(speed), metric
        self._save_to = save_to
        self.compare = self._check_compare(compare)
        self.error: str | None = None
        self.results: dict[str, LayoutResult] = {}
        self._results_params = base
        self._values = {n: s.value for n, s in self.sliders.items()}
        self._syncing = False
        self._build_widgets()
        self._update()
        if self.error is not None:  # the starting set itself: no last good result to keep
            raise self._refusal

    # ---- programmatic API ---------------------------------------------------------------

    @property
    def model(self) -> Model:
        return self._model

    def _check_compare(self, compare: Sequence[str]) -> tuple[str, ...]:
        if isinstance(compare, str):
            compare = (compare,)
        for name in compare:
            if name not in LAYOUTS:
                raise ParameterError(f"compare {name!r}: choose from {', '.join(LAYOUTS)}")
        return tuple(n for n in compare if n != self._model.name)

    def set(self, **values: Any) -> Explorer:
        """Change parameters (SI numbers or unit strings, as ``--set``) and recompute.

        A name the sliders do not have, or a value outside its valid range, raises
        :class:`icsus.errors.ParameterError` (a slider cannot make either). A combination that
        the models refuse (no static equilibrium, overlapping sprockets...) sets :attr:`error`
        to the one-line reason and keeps the last good results.
        """
        new = {}
        for name, v in values.items():
            if name not in self.sliders:
                if name in PARAMETER_SPECS:
                    raise ParameterError(
                        f"{name}: not a slider of {self._model.name} on {self.label} "
                        f"(sliders: {', '.join(self.sliders)})"
                    )
                raise ParameterError(f"unknown parameter {name!r}")
            new[name] = _si(name, v)
        self._values.update(new)
        self._sync_sliders(new)
        self._update()
        return self

    def configure(
        self,
        *,
        road_class: str | None = None,
        speed: float | None = None,
        metric: str | None = None,
        compare: Sequence[str] | None = None,
    ) -> Explorer:
        """Change the road class, speed, sensitivity metric or the layouts compared, and recompute."""
        if road_class is not None:
            self.road_class = road_class
        if speed is not None:
            self.speed = float(speed)
        if metric is not None:
            if metric not in metric_names(self._model):
                raise ParameterError(
                    f"unknown metric {metric!r}; choose one of: {', '.join(metric_names(self._model))}"
                )
            self.metric = metric
        if compare is not None:
            self.compare = self._check_compare(compare)
        self._sync_controls()
        self._update()
        return self

    @property
    def state(self) -> dict[str, Any]:
        """What the page shows, as JSON-ready numbers.

        ``values`` are the sliders' values; ``error`` the one-line reason the last change was
        refused (None when valid), in which case ``modes``, ``ride``, ... are the last good
        results and ``result_values`` the values they belong to.
        """
        main = self.results[self._model.name].summary()
        return {
            "params": self.label,
            "model": self._model.name,
            "kinematics": self._model.kinematics,
            "wheels": self._model.wheels,
            "road_class": self.road_class,
            "speed_mps": self.speed,
            "values": dict(self._values),
            "result_values": {n: float(self._results_params[n]) for n in self.sliders},
            "error": self.error,
            **{k: v for k, v in main.items() if k not in ("model", "kinematics", "wheels")},
            "compare": {n: r.summary() for n, r in self.results.items() if n != self._model.name},
        }

    def save(self, path: str, *, force: bool = False) -> str:
        """Write the current (valid) set as an annotated TOML parameter file, as ``icsus params
        new`` writes one; returns the path. Refuses an existing file unless ``force``."""
        import os

        from .analysis.checkup import template
        from .io import atomic_write_text, safe_file_target

        path = os.fspath(path)
        if not path.lower().endswith(".toml"):
            raise IcsusError(f"{path}: the explorer saves a .toml parameter file")
        if os.path.lexists(path) and not force:
            raise IcsusError(f"{path} exists; tick 'replace' (force=True) to replace it")
        ps = self._results_params  # the last valid set: what the figures show
        changed = {n: ps[n] for n in self.sliders if n in self._base and ps[n] != self._base[n]}
        sources = dict(ps.sources)
        for n in changed:
            sources[n] = f"icsus explore: moved from {self._base[n]!r} ({self._base.sources[n]})"
        ps = ParameterSet(dict(ps), sources)
        what = ", ".join(f"{n}={v!r}" for n, v in changed.items()) or "no change"
        text = template(ps, f"{self.label} in icsus explore ({what})", "icsus explore")
        target = safe_file_target(path, "save")
        os.makedirs(os.path.dirname(os.path.abspath(target)) or ".", exist_ok=True)
        atomic_write_text(target, text)
        return path

    # ---- computation ----------------------------------------------------------------------

    def _update(self) -> None:
        try:
            ps = self._base.with_values(**self._values)
            results = {}
            for name in (self._model.name, *self.compare):
                m = (
                    self._model
                    if name == self._model.name
                    else load_model(name, self.kinematics, self.wheels)
                )
                if not all(n in ps for n in m.parameter_names):
                    missing = [n for n in m.parameter_names if n not in ps]
                    raise ParameterError(f"{name} needs {', '.join(missing)}")
                names = [n for n in self.sliders if n in m.parameter_names]
                metric = self.metric if self.metric in metric_names(m) else "mode 1 wn_hz"
                results[name] = analyse(
                    m,
                    ps,
                    road_class=self.road_class,
                    speed=self.speed,
                    metric=metric,
                    sensitivity_names=names,
                )
        except (IcsusError, SimulationError) as exc:
            self.error, self._refusal = _one_line(exc), exc
        else:
            self.error = None
            self.params = ps
            self.results = results
            self._results_params = ps
        self._render()

    # ---- widgets ------------------------------------------------------------------------

    def _build_sliders(self):
        """One FloatSlider per :class:`SliderSpec` (its ends the spec's), in accordion groups."""
        import ipywidgets as w

        self._w_sliders: dict[str, Any] = {}
        groups: dict[str, list] = {}
        for s in self.sliders.values():
            sl = w.FloatSlider(
                value=s.value,
                min=s.lo,
                max=s.hi,
                step=s.step,
                description=s.name,
                readout_format=".6g",
                continuous_update=False,
                style={"description_width": "60px"},
                layout=w.Layout(width="330px"),
                tooltip=s.description,
            )
            sl.add_class(f"icsus-slider-{s.name}")
            sl.observe(self._on_slider, names="value")
            self._w_sliders[s.name] = sl
            unit = w.HTML(f"<span title='{_esc(s.description)}'>{_esc(s.unit)}</span>")
            groups.setdefault(s.group, []).append(w.HBox([sl, unit]))
        acc = w.Accordion(children=[w.VBox(rows) for rows in groups.values()], titles=tuple(groups))
        springs = "springs and dampers (wheel rates)"
        acc.selected_index = list(groups).index(springs) if springs in groups else 0
        return acc

    def _build_widgets(self) -> None:
        import ipywidgets as w

        acc = self._build_sliders()
        self._w_road = w.Dropdown(
            options=list("ABCDEFGH"), value=self.road_class, description="ISO 8608"
        )
        self._w_speed = w.BoundedFloatText(
            value=self.speed, min=1.0, max=100.0, step=1.0, description="speed m/s"
        )
        self._w_metric = w.Dropdown(
            options=metric_names(self._model), value=self.metric, description="tornado of"
        )
        self._w_compare = w.SelectMultiple(
            options=[n for n in LAYOUTS if n != self._model.name],
            value=self.compare,
            description="side by side",
            rows=2,
        )
        for c in (self._w_road, self._w_speed, self._w_metric, self._w_compare):
            c.observe(self._on_control, names="value")
        for attr, css in (
            ("status", "status"),
            ("modes", "modes"),
            ("ride", "ride"),
            ("frf", "frf"),
            ("resp", "responses"),
            ("tornado", "tornado"),
        ):  # the page's outputs, each with a CSS class the browser test finds it by
            setattr(self, f"_w_{attr}", w.HTML())
            getattr(self, f"_w_{attr}").add_class(f"icsus-{css}")
        self._w_path = w.Text(value=self._save_to, description="file")
        self._w_force = w.Checkbox(value=False, description="replace", indent=False)
        self._w_save = w.Button(
            description="save as parameter file", icon="save", layout=w.Layout(width="220px")
        )
        self._w_save.on_click(self._on_save)
        self._w_saved = w.HTML()
        title = w.HTML(
            f"<h3>icsus explore: {_esc(self._model.name)} ({self._model.kinematics} kinematics, "
            f"{self._model.wheels} wheels), parameters {_esc(self.label)}</h3>"
        )
        left = w.VBox(
            [
                acc,
                self._w_road,
                self._w_speed,
                self._w_metric,
                self._w_compare,
                w.HBox([self._w_path, self._w_force]),
                self._w_save,
                self._w_saved,
            ],
            layout=w.Layout(width="420px"),
        )
        right = w.VBox(
            [
                self._w_status,
                self._w_modes,
                self._w_ride,
                w.HBox([self._w_tornado]),
                self._w_frf,
                self._w_resp,
            ]
        )
        self.widget = w.VBox([title, w.HBox([left, right])])

    def _ipython_display_(self) -> None:
        from IPython.display import display

        display(self.widget)

    def show(self):
        """The page widget (for ``display``)."""
        return self.widget

    def _sync_sliders(self, values: Mapping[str, float]) -> None:
        self._syncing = True
        try:
            for n, v in values.items():
                self._w_sliders[n].value = v
        finally:
            self._syncing = False

    def _sync_controls(self) -> None:
        self._syncing = True
        try:
            self._w_road.value = self.road_class
            self._w_speed.value = self.speed
            self._w_metric.value = self.metric
            self._w_compare.value = self.compare
        finally:
            self._syncing = False

    def _on_slider(self, change) -> None:
        if self._syncing:
            return
        name = change["owner"].description
        self._values[name] = float(change["new"])
        self._update()

    def _on_control(self, change) -> None:
        if self._syncing:
            return
        self.road_class = self._w_road.value
        self.speed = float(self._w_speed.value)
        self.metric = self._w_metric.value
        self.compare = tuple(self._w_compare.value)
        self._update()

    def _on_save(self, _button) -> None:
        try:
            path = self.save(self._w_path.value, force=self._w_force.value)
        except IcsusError as exc:
            self._w_saved.value = f"<span style='color:#b00'>{_esc(_one_line(exc))}</span>"
        else:
            self._w_saved.value = f"wrote {_esc(path)} (check it: icsus params check {_esc(path)})"

    def _render(self) -> None:
        if self.error is None:
            notes = [
                f"{n}: {v}"
                for n, r in self.results.items()
                for k, v in r.notes.items()
                if k.startswith("response")
            ]
            self._w_status.value = (
                "<span style='color:#070'>valid set: results are live</span>"
                + "".join(f"<br><span style='color:#a60'>note: {_esc(t)}</span>" for t in notes)
            )
        else:
            self._w_status.value = (
                f"<span style='color:#b00'><b>refused:</b> {_esc(self.error)}; showing the last "
                "valid result</span>"
            )
        if not self.results:
            return
        self._w_modes.value = _modes_html(self.results)
        self._w_ride.value = _ride_html(self.results, self.road_class, self.speed)
        self._w_frf.value = frf_figure(self.results)
        self._w_resp.value = response_figure(self.results, RESPONSES)
        self._w_tornado.value = tornado_figure(self.results[self._model.name])


def _esc(s: str) -> str:
    import html

    return html.escape(str(s), quote=True)


def _modes_html(results: Mapping[str, LayoutResult]) -> str:
    rows = []
    for name, r in results.items():
        coords = r.modes.coordinates
        for i, md in enumerate(r.modes.modes, 1):
            shape = ", ".join(f"{c} {md.shape[c]:+.3f}" for c in coords)
            node = "-" if md.node_m is None else f"{md.node_m:+.3f}"
            rows.append(
                f"<tr><td>{_esc(name)}</td><td>{i}</td><td>{md.kind}</td>"
                f"<td class='wn'>{md.wn_hz:.4f}</td><td>{md.damping_ratio:.4f}</td>"
                f"<td>{md.damped_frequency_hz:.4f}</td><td>{md.undamped_frequency_hz:.4f}</td>"
                f"<td>{node}</td><td>{_esc(shape)}</td></tr>"
            )
    head = (
        "<tr><th>layout</th><th>mode</th><th>kind</th><th>wn [Hz]</th><th>zeta</th>"
        "<th>f_d [Hz]</th><th>undamped [Hz]</th><th>node [m]</th><th>shape (m, rad)</th></tr>"
    )
    return (
        "<b>modes</b> (wn = |s|, zeta = -Re s/|s|, as icsus modes)"
        f"<table class='icsus-mode-table' border='1' style='border-collapse:collapse;font-size:90%'>{head}{''.join(rows)}</table>"
    )


def _ride_html(results: Mapping[str, LayoutResult], road_class: str, speed: float) -> str:
    cols = ("seat_wk_accel", "seat_wd_accel_x", "R1_dlc", "R2_dlc", "travel1", "travel2")
    head = "<tr><th>layout</th>" + "".join(f"<th>{c}</th>" for c in cols) + "</tr>"
    rows, why = [], []
    for name, r in results.items():
        if r.ride is None:
            rows.append(
                f"<tr><td>{_esc(name)}</td><td colspan='{len(cols)}'>{_esc(r.notes.get('ride', ''))}</td></tr>"
            )
            continue
        # a figure icsus ride does not report (not converged in the band, or unbounded) is
        # shown as such, with its reason
        reasons = {**getattr(r.ride, "refused", {}), **r.ride.infinite}
        cells = []
        for c in cols:
            v = r.ride.rms.get(c, math.nan)
            if math.isfinite(v):
                cells.append(f"<td>{v:.4g}</td>")
            else:
                text = "inf" if math.isinf(v) else "-"
                cells.append(f"<td title='{_esc(reasons.get(c, ''))}'>{text}</td>")
        rows.append(f"<tr><td>{_esc(name)}</td>{''.join(cells)}</tr>")
        shown = [c for c in cols if c in reasons]
        if shown:
            why.append(f"{name}: {', '.join(shown)} not reported: {reasons[shown[0]]}")
    notes = "".join(f"<br><small>{_esc(t)}</small>" for t in why)
    return (
        f"<b>ride</b> on ISO 8608 class {_esc(road_class)} at {speed:g} m/s (RMS; m/s², 1, m; "
        "as icsus ride)"
        f"<table class='icsus-ride-table' border='1' style='border-collapse:collapse;font-size:90%'>{head}{''.join(rows)}</table>{notes}"
    )
