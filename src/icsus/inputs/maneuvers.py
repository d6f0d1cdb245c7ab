"""Manoeuvres: named input signals (forces, road heights and rates) as CasADi functions of time."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from ..errors import ManeuverError, ParameterError

__all__ = [
    "Maneuver",
    "Grid",
    "InputSignals",
    "ramp",
    "BATCH_MANEUVERS",
    "ROAD_MANEUVERS",
    "ROAD_INPUTS",
    "from_description",
    "TractionStep",
    "Braking",
    "Bump",
    "Road",
    "profile_spline",
    "Harmonic",
    "MANEUVERS",
    "maneuver",
    "maneuver_names",
    "DEFAULT_FT2",
    "SIGNAL_NAMES",
]

#: Every input a manoeuvre may drive (a model takes a subset; thesis-as-printed only Ft2).
SIGNAL_NAMES = ("Ft2", "Fb1", "Fb2", "zr1", "zr2", "zr1dot", "zr2dot")

#: Traction force used when neither the setting nor the parameter set gives ``Ft2`` [N].
#: Estimate: about 0.37 g of forward acceleration for a 277 kg motorcycle with rider (205 kg
#: ready to ride + 72 kg rider, Suzuki GSX-R1000 as quoted from Evangelou, PhD thesis, Imperial
#: College 2004, §9.1), a firm but not wheelie-limited launch.
DEFAULT_FT2 = 1000.0

#: Front brake force plateau when no ``force`` is given, as a fraction of the weight m*g [-].
#: Estimate: hard front braking near 0.9 g, as in the Corno et al. test the thesis cites (§2.2).
DEFAULT_BRAKE_DECEL_G = 0.9


@dataclass(frozen=True)
class InputSignals:
    """Input signals prepared for one run.

    Attributes
    ----------
    names : tuple of str
        The inputs driven, in the order of the rows of :attr:`function`'s result.
    function : casadi.Function
        ``u(t) -> column vector`` of the driven inputs (SI units), ``t`` in s.
    breakpoints : tuple of float
        Times [s] where a signal or its slope jumps; a simulation restarts the integrator there
        so no discontinuity falls inside an integration step.
    description : str
        One line saying what the run does.
    """

    names: tuple[str, ...]
    function: ca.Function
    breakpoints: tuple[float, ...]
    description: str

    def __call__(self, t: np.ndarray | float) -> dict[str, np.ndarray]:
        """The signals at times ``t`` [s] as ``{name: array}``."""
        tt = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
        vals = np.array(self.function.map(len(tt))(tt.reshape(1, -1))).reshape(len(self.names), -1)
        return {n: vals[i] for i, n in enumerate(self.names)}


def _finite(name: str, setting: str, value: Any, *, positive: bool = False, nonneg: bool = False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ManeuverError(f"{name}: setting {setting}={value!r} is not a number") from None
    if not math.isfinite(v):
        raise ManeuverError(f"{name}: setting {setting}={value!r} is not finite")
    if positive and v <= 0:
        raise ManeuverError(f"{name}: setting {setting}={v:g} must be positive")
    if nonneg and v < 0:
        raise ManeuverError(f"{name}: setting {setting}={v:g} must not be negative")
    return v


def _speed_setting(name: str, value: Any) -> float:
    """The setting ``v`` [m/s]: finite, in the one physical range of a speed
    (:func:`icsus.limits.check_speed`)."""
    from ..limits import check_speed

    v = _finite(name, "v", value, positive=True)
    try:
        return check_speed(v, f"{name}: setting v =")
    except ParameterError as exc:
        raise ManeuverError(str(exc)) from None


def _road_height(name: str, setting: str, value: Any) -> float:
    """A road feature's height [m] in the physical range of :func:`icsus.limits.check_road_height`."""
    from ..limits import check_road_height

    try:
        return check_road_height(value, f"{name}: setting {setting} =")
    except ParameterError as exc:
        raise ManeuverError(str(exc)) from None


def _param(params: Mapping[str, float], name: str, who: str) -> float:
    try:
        v = float(params[name])
    except KeyError:
        raise ManeuverError(
            f"{who} needs parameter {name}, which the parameter set lacks"
        ) from None
    if not math.isfinite(v):
        raise ManeuverError(f"{who}: parameter {name} is not finite")
    return v


def _wheelbase(params: Mapping[str, float], who: str) -> float:
    wb = _param(params, "L1", who) + _param(params, "L2", who)
    if wb <= 0:
        raise ManeuverError(f"{who}: wheelbase L1 + L2 = {wb:g} m must be positive")
    return wb


def ramp(t, t0: float, width: float):
    """0 before ``t0``, linear to 1 over ``width``, 1 after (a step at ``t0`` when ``width`` is 0).

    The one ramp of every route: ``t`` is a numpy array (the discrete and compiled batch
    routes, the naive benchmark) or a CasADi expression (the integrated routes).
    """
    symbolic = isinstance(t, ca.SX | ca.MX | ca.DM)
    xp = ca if symbolic else np
    if not symbolic:
        t = np.asarray(t, dtype=float)
    if width <= 0:
        return ca.if_else(t >= t0, 1.0, 0.0) if symbolic else np.where(t >= t0, 1.0, 0.0)
    return xp.fmin(xp.fmax((t - t0) / width, 0.0), 1.0)


def _columns(t, cols: list):
    """Unit shapes as numpy ``(len(t), len(cols))`` or a CasADi column ``(len(cols), 1)``."""
    if isinstance(t, ca.SX | ca.MX | ca.DM):
        return ca.vertcat(*cols) if cols else type(t)(0, 1)
    n = np.atleast_1d(np.asarray(t, dtype=float)).size
    return np.stack([np.broadcast_to(c, (n,)) for c in cols], axis=-1) if cols else np.zeros((n, 0))


#: The manoeuvres of the batch routes (sweep, Dask, sensitivity, gsa, optimize, bench).
BATCH_MANEUVERS: tuple[str, ...] = ("traction-step", "braking", "bump", "road")

#: Manoeuvres that drive the road inputs (the batch routes hold L1, L2 fixed on them).
ROAD_MANEUVERS: tuple[str, ...] = ("bump", "road")

#: The model inputs a road manoeuvre drives: road heights (m) and rates (m/s) under each wheel.
ROAD_INPUTS: tuple[str, ...] = ("zr1", "zr2", "zr1dot", "zr2dot")

#: Output grid spacing of road manoeuvres when no sample count is given, s (as icsus.engine.simulate).
ROAD_DT = 1.0e-3

#: Default time grid of the batch routes: duration, s, and samples of the force manoeuvres.
DEFAULT_DURATION = 20.0
DEFAULT_SAMPLES = 2001


@dataclass(frozen=True)
class Grid:
    """The time grid a batch route observes a manoeuvre on.

    Attributes
    ----------
    duration : float
        Simulated time, s.
    n_samples : int
        Samples of the grid, including t = 0 and t = duration.
    discard_s : float
        Start of the record left out of ``rms_wk_accel``, s (0 for force manoeuvres).
    """

    duration: float
    n_samples: int
    discard_s: float


@dataclass(frozen=True, eq=False, repr=False)
class Maneuver:
    """Base class of the one manoeuvre type: every field is a setting.

    :meth:`prepare` builds the signals of one run (:func:`icsus.engine.simulate.simulate`). The batch
    routes (sweep, Dask, sensitivity, gsa, optimize, bench) read the same object: the inputs
    whose magnitudes are parameters (:attr:`inputs`), their unit shapes in numpy and CasADi
    (:meth:`shape`), the breakpoints, and the time grid it is observed on (:meth:`on_grid`;
    the grid is not a setting, so :meth:`settings` and ``dataclasses.fields`` do not list it).
    """

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    #: Inputs whose magnitudes the batch routes take from the parameter set (varied like any
    #: parameter); their unit shapes are :meth:`shape`.
    inputs: ClassVar[tuple[str, ...]] = ()
    #: ``(setting, input)``: the setting that, when given, fixes the magnitude of ``input``.
    magnitude_setting: ClassVar[tuple[str, str] | None] = None
    #: Settings the batch routes need at these values (they start from rest at t = 0 with the
    #: shapes of :meth:`shape`); any other value is refused by :meth:`on_grid`.
    batch_fixed: ClassVar[dict[str, Any]] = {}

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:  # overridden
        """Raise :class:`ManeuverError` naming the first bad setting."""

    @classmethod
    def setting_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    def settings(self) -> dict[str, Any]:
        """The settings as a plain dict (``None`` for defaults taken from the parameter set)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def prepare(self, params: Mapping[str, float], duration: float) -> InputSignals:
        """Signals for a run of ``duration`` seconds with parameter set ``params`` (SI values)."""
        raise NotImplementedError

    # -- identity: the settings and the grid --------------------------------------------------
    def key(self) -> tuple:
        """What defines the manoeuvre: its class, settings and grid (hashable; cache keys)."""
        items = tuple((k, _hashable(v)) for k, v in self.settings().items())
        return (type(self).__module__, type(self).__qualname__, items, self.grid)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Maneuver) and self.key() == other.key()

    def __hash__(self) -> int:
        return hash(self.key())

    def __repr__(self) -> str:
        body = ", ".join(f"{k}={v!r}" for k, v in self.settings().items())
        grid = "" if self.grid is None else f", grid={self.grid!r}"
        return f"{type(self).__name__}({body}{grid})"

    # -- the batch view ------------------------------------------------------------------------
    @property
    def is_road(self) -> bool:
        """True for the road manoeuvres (:data:`ROAD_MANEUVERS`; known by name)."""
        return self.name in ROAD_MANEUVERS

    @property
    def driven(self) -> tuple[str, ...]:
        """The model inputs the manoeuvre drives on the batch routes."""
        return ROAD_INPUTS if self.is_road else self.inputs

    @property
    def ramp_s(self) -> float:
        """Rise time of the batch shape, s (the braking setting ``ramp``; 0 otherwise)."""
        return 0.0

    def shape(self, t):
        """Unit shapes of :attr:`inputs` at times ``t``: numpy ``(len(t), len(inputs))`` for an
        array, a CasADi column ``(len(inputs), 1)`` for an expression (the magnitudes multiply
        them)."""
        return _columns(t, [])

    def force_breakpoints(self) -> tuple[float, ...]:
        """Times where a force shape or its slope jumps, s (none for the road manoeuvres)."""
        return ()

    def breakpoints(self, signals: InputSignals | None = None) -> tuple[float, ...]:
        """Breakpoints inside the grid (0, duration), s: of the prepared ``signals`` when given
        (road manoeuvres take them from there), else of the force shapes."""
        duration = self.duration
        bps = signals.breakpoints if signals is not None else self.force_breakpoints()
        if duration is None:
            return tuple(sorted({float(b) for b in bps}))
        tol = 1e-12 * duration
        return tuple(sorted({float(b) for b in bps if tol < b < duration - tol}))

    def magnitudes(self, base: Mapping[str, float]) -> dict[str, float]:
        """Base values of the input magnitudes: the parameter set's, or the setting that fixes one."""
        out = {n: base[n] for n in self.inputs if n in base}
        for name in self.fixed_magnitudes():
            out[name] = float(getattr(self, self.magnitude_setting[0]))
        return out

    def fixed_magnitudes(self) -> tuple[str, ...]:
        """Magnitudes a setting fixes (they cannot be varied as parameters too)."""
        if self.magnitude_setting is None:
            return ()
        setting, name = self.magnitude_setting
        return (name,) if getattr(self, setting) is not None else ()

    # -- the time grid -------------------------------------------------------------------------
    @property
    def grid(self) -> Grid | None:
        """The time grid of the batch routes (:meth:`on_grid`), or None."""
        return self.__dict__.get("_grid")

    @property
    def duration(self) -> float | None:
        """Simulated time of the grid, s (None without a grid)."""
        return None if self.grid is None else self.grid.duration

    @property
    def n_samples(self) -> int | None:
        """Samples of the grid (None without a grid)."""
        return None if self.grid is None else self.grid.n_samples

    @property
    def discard_s(self) -> float | None:
        """Start of the record left out of ``rms_wk_accel``, s (None without a grid)."""
        return None if self.grid is None else self.grid.discard_s

    def _need_grid(self) -> Grid:
        if self.grid is None:
            raise ManeuverError(f"manoeuvre {self.name!r} has no time grid; give its duration")
        return self.grid

    @property
    def dt(self) -> float:
        """Grid spacing, s."""
        g = self._need_grid()
        return g.duration / (g.n_samples - 1)

    def time(self) -> np.ndarray:
        """The time grid, s."""
        g = self._need_grid()
        return np.linspace(0.0, g.duration, g.n_samples)

    def discard_index(self) -> int:
        """First grid sample inside the ``rms_wk_accel`` window (``ceil(discard_s / dt)``)."""
        from .metrics import discard_index  # noqa: PLC0415 - the one window rule

        return discard_index(self._need_grid().discard_s, self.dt)

    def on_grid(
        self,
        duration: float | None = None,
        n_samples: int | None = None,
        discard_s: float | None = None,
    ) -> Maneuver:
        """This manoeuvre on a time grid, checked for the batch routes (a copy).

        Parameters
        ----------
        duration : float, optional
            Simulated time, s (> 0); default the grid it has, else :data:`DEFAULT_DURATION`.
        n_samples : int, optional
            Samples of the grid (>= 2); default the grid's when the duration is kept, else
            :data:`DEFAULT_SAMPLES` for the force manoeuvres and one per :data:`ROAD_DT` (1 ms)
            for the road manoeuvres.
        discard_s : float, optional
            Road manoeuvres only: start of the record left out of ``rms_wk_accel``, s, rounded
            up to the grid. Default :func:`icsus.inputs.metrics.default_discard` (for ``road`` 1 s when
            the run is longer than 4 s, else 0; for ``bump`` 0), as :func:`icsus.engine.simulate.simulate`.

        Raises
        ------
        ManeuverError
            A manoeuvre or setting the batch routes cannot honour (a force switched on after
            t = 0, a brake release or rear share), a bad grid, ``discard_s`` for a force
            manoeuvre, or a ``discard_s`` that leaves no record.
        """
        old = self.grid
        if old is not None and duration is None:
            duration = old.duration
            n_samples = old.n_samples if n_samples is None else n_samples
            discard_s = old.discard_s if discard_s is None else discard_s
        self._check_batch()
        grid = _checked_grid(self, duration, n_samples, discard_s)
        out = dataclasses.replace(self)
        object.__setattr__(out, "_grid", grid)
        return out

    def _check_batch(self) -> None:
        name = self.name
        if name not in BATCH_MANEUVERS:
            raise ManeuverError(
                f"manoeuvre {name!r} is not available to the batch routes (sweep, sensitivity, "
                f"gsa, optimize); choose one of: {', '.join(BATCH_MANEUVERS)}, or run it with "
                "icsus simulate"
            )
        for key, need in self.batch_fixed.items():
            have = getattr(self, key)
            if have != need:
                raise ManeuverError(
                    f"{name}: setting {key}={have:g} cannot be honoured by the batch routes "
                    f"(sweep, sensitivity, gsa, optimize: they need {key}={need:g}); run it "
                    "with icsus simulate"
                )

    def describe(self) -> dict[str, Any]:
        """Everything that defines the manoeuvre on its grid, as JSON-able data
        (:func:`from_description`)."""
        g = self._need_grid()
        return {
            "name": self.name,
            "settings": {k: _jsonable(v) for k, v in self.settings().items()},
            "duration": float(g.duration),
            "n_samples": int(g.n_samples),
            "discard_s": float(g.discard_s),
        }

    @staticmethod
    def _build(
        names: tuple[str, ...],
        exprs: Callable[[ca.SX], list],
        breakpoints: list[float],
        description: str,
    ) -> InputSignals:
        t = ca.SX.sym("t")
        out = ca.vertcat(*[ca.SX(e) if isinstance(e, (int, float)) else e for e in exprs(t)])
        fn = ca.Function("u_of_t", [t], [out], ["t"], ["u"])
        return InputSignals(
            names=names,
            function=fn,
            breakpoints=tuple(sorted({float(b) for b in breakpoints})),
            description=description,
        )


def _hashable(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, list):
        return tuple(v)
    return v


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    return v


def _checked_grid(man: Maneuver, duration: Any, n_samples: Any, discard_s: Any) -> Grid:
    """The :class:`Grid` of :meth:`Maneuver.on_grid`, every value checked (one-line errors)."""
    from ..limits import MIN_DURATION  # noqa: PLC0415
    from .metrics import default_discard, discard_index  # noqa: PLC0415

    name = man.name
    if duration is None:
        duration = DEFAULT_DURATION
    if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
        raise ManeuverError(
            f"manoeuvre duration must be a positive number of seconds, not {duration!r}"
        )
    if duration < MIN_DURATION:
        raise ManeuverError(
            f"manoeuvre duration {duration:g} s is below the solver's resolution "
            f"(at least {MIN_DURATION:g} s)"
        )
    if n_samples is None:
        n_samples = int(round(duration / ROAD_DT)) + 1 if man.is_road else DEFAULT_SAMPLES
    if isinstance(n_samples, bool) or not (isinstance(n_samples, int) and n_samples >= 2):
        raise ManeuverError(f"manoeuvre n_samples must be an integer >= 2, not {n_samples!r}")
    if man.is_road:
        if discard_s is None:
            discard_s = default_discard(name, duration)
        if not (isinstance(discard_s, int | float) and math.isfinite(discard_s) and discard_s >= 0):
            raise ManeuverError(
                f"manoeuvre {name!r}: discard_s must be a number of seconds >= 0, not {discard_s!r}"
            )
        dt = duration / (n_samples - 1)
        if discard_index(discard_s, dt) >= n_samples - 1:
            raise ManeuverError(
                f"manoeuvre {name!r}: discard_s = {discard_s:g} s leaves no record of the "
                f"{duration:g} s run"
            )
    elif discard_s not in (None, 0, 0.0):
        raise ManeuverError(
            f"discard_s applies to the road manoeuvres ({', '.join(ROAD_MANEUVERS)}), "
            f"not to {name!r}"
        )
    else:
        discard_s = 0.0
    return Grid(float(duration), n_samples, float(discard_s))


@dataclass(frozen=True, eq=False, repr=False)
class TractionStep(Maneuver):
    """A constant traction force ``Ft2`` applied suddenly at ``t_on`` (thesis §5).

    Settings
    --------
    Ft2 : float or None
        Traction force [N]; ``None`` takes the parameter set's ``Ft2`` if it has one, else
        :data:`DEFAULT_FT2`.
    t_on : float
        Time the force is switched on [s] (default 0: from static equilibrium at once).
    """

    name: ClassVar[str] = "traction-step"
    summary: ClassVar[str] = "constant traction force Ft2 switched on at t_on (thesis §5)"
    inputs: ClassVar[tuple[str, ...]] = ("Ft2",)
    magnitude_setting: ClassVar[tuple[str, str] | None] = ("Ft2", "Ft2")
    batch_fixed: ClassVar[dict[str, Any]] = {"t_on": 0.0}
    Ft2: float | None = None
    t_on: float = 0.0

    def validate(self) -> None:
        if self.Ft2 is not None:
            _finite(self.name, "Ft2", self.Ft2)
        _finite(self.name, "t_on", self.t_on, nonneg=True)

    def force(self, params: Mapping[str, float]) -> float:
        """The traction force this run applies [N]."""
        if self.Ft2 is not None:
            return float(self.Ft2)
        if "Ft2" in params:
            return _param(params, "Ft2", self.name)
        return DEFAULT_FT2

    def shape(self, t):
        """The unit step at ``t_on`` (numpy or CasADi, :meth:`Maneuver.shape`)."""
        return _columns(t, [ramp(t, float(self.t_on), 0.0)])

    def force_breakpoints(self) -> tuple[float, ...]:
        return (float(self.t_on),)

    def prepare(self, params: Mapping[str, float], duration: float) -> InputSignals:
        F, t_on = self.force(params), float(self.t_on)
        return self._build(
            ("Ft2",),
            lambda t: [F * self.shape(t)[0]],
            list(self.force_breakpoints()),
            f"traction step Ft2 = {F:g} N at t = {t_on:g} s",
        )


@dataclass(frozen=True, eq=False, repr=False)
class Braking(Maneuver):
    """Hard braking: brake force ramps to a plateau and is held (Corno et al., thesis §2.2).

    The total brake force rises linearly from 0 at ``t_on`` to ``force`` over ``ramp``; optionally
    it then eases off by the fraction ``release`` over ``release_time`` (the small release seen on
    the Aprilia RSV1000 test) and is held. ``rear_fraction`` of it acts at the rear (``Fb2``).

    Settings
    --------
    force : float or None
        Plateau of the total brake force [N]; ``None``: the parameter set's ``Fb1`` (+ ``Fb2``) if
        it has them, else 0.9 * m * g (:data:`DEFAULT_BRAKE_DECEL_G`).
    ramp : float
        Rise time [s], default 0.25.
    t_on : float
        Start of the ramp [s], default 0.
    release : float
        Fractional drop after the ramp, in [0, 1), default 0.
    release_time : float
        Duration of the drop [s], default 0.1.
    rear_fraction : float
        Share of the force at the rear wheel, in [0, 1], default 0 (rear brake unused, as measured).
    """

    name: ClassVar[str] = "braking"
    summary: ClassVar[str] = "brake force ramps over ~250 ms to a plateau, then held (Corno et al.)"
    inputs: ClassVar[tuple[str, ...]] = ("Fb1",)
    magnitude_setting: ClassVar[tuple[str, str] | None] = ("force", "Fb1")
    batch_fixed: ClassVar[dict[str, Any]] = {"t_on": 0.0, "release": 0.0, "rear_fraction": 0.0}
    force: float | None = None
    ramp: float = 0.25
    t_on: float = 0.0
    release: float = 0.0
    release_time: float = 0.1
    rear_fraction: float = 0.0

    def validate(self) -> None:
        if self.force is not None:
            _finite(self.name, "force", self.force, nonneg=True)
        _finite(self.name, "ramp", self.ramp, nonneg=True)
        _finite(self.name, "t_on", self.t_on, nonneg=True)
        r = _finite(self.name, "release", self.release, nonneg=True)
        if r >= 1:
            raise ManeuverError(f"{self.name}: setting release={r:g} must be below 1")
        _finite(self.name, "release_time", self.release_time, nonneg=True)
        q = _finite(self.name, "rear_fraction", self.rear_fraction, nonneg=True)
        if q > 1:
            raise ManeuverError(f"{self.name}: setting rear_fraction={q:g} must not exceed 1")

    def total_force(self, params: Mapping[str, float]) -> float:
        """Plateau of the total brake force [N]."""
        if self.force is not None:
            return float(self.force)
        if "Fb1" in params or "Fb2" in params:
            return float(params.get("Fb1", 0.0)) + float(params.get("Fb2", 0.0))
        return (
            DEFAULT_BRAKE_DECEL_G * _param(params, "m", self.name) * _param(params, "g", self.name)
        )

    @property
    def ramp_s(self) -> float:
        """The setting ``ramp``, s."""
        return float(self.ramp)

    def shape(self, t):
        """The ramp from ``t_on`` over ``ramp``, less ``release`` over ``release_time`` after it
        (numpy or CasADi, :meth:`Maneuver.shape`); the share of each wheel is not in it."""
        t0, tr, rel = float(self.t_on), float(self.ramp), float(self.release)
        s = ramp(t, t0, tr)
        if rel > 0:
            s = s - rel * ramp(t, t0 + tr, float(self.release_time))
        return _columns(t, [s])

    def force_breakpoints(self) -> tuple[float, ...]:
        t0, tr = float(self.t_on), float(self.ramp)
        return (t0, t0 + tr) + ((t0 + tr + float(self.release_time),) if self.release > 0 else ())

    def _check_batch(self) -> None:
        super()._check_batch()
        if not self.ramp > 0:
            raise ManeuverError("braking: setting ramp must be positive for the batch routes")

    def prepare(self, params: Mapping[str, float], duration: float) -> InputSignals:
        F = self.total_force(params)
        t0, tr, rel, trel = (
            float(self.t_on),
            float(self.ramp),
            float(self.release),
            float(self.release_time),
        )
        q = float(self.rear_fraction)
        names = ("Fb1", "Fb2") if q > 0 else ("Fb1",)
        return self._build(
            names,
            lambda t: [(1 - q) * F * self.shape(t)[0], q * F * self.shape(t)[0]][: len(names)],
            list(self.force_breakpoints()),
            f"braking to {F:g} N over {tr:g} s from t = {t0:g} s"
            + (f", release {rel:g} over {trel:g} s" if rel > 0 else "")
            + (f", rear share {q:g}" if q > 0 else ""),
        )


def _half_sine(x: ca.SX, height: float, length: float) -> tuple[ca.SX, ca.SX]:
    """Half-sine bump ``z = height*sin(pi*x/length)`` on ``0 <= x <= length`` and dz/dx."""
    inside = ca.logic_and(x >= 0, x <= length)
    arg = math.pi * x / length
    z = ca.if_else(inside, height * ca.sin(arg), 0.0)
    dz = ca.if_else(inside, height * math.pi / length * ca.cos(arg), 0.0)
    return z, dz


@dataclass(frozen=True, eq=False, repr=False)
class Bump(Maneuver):
    """A half-sine bump crossed at speed ``v``; the rear wheel meets it wheelbase/v later.

    Settings
    --------
    height : float
        Bump height [m], default 0.05 (negative: a pothole).
    length : float
        Bump length along the road [m], default 0.5.
    v : float
        Forward speed [m/s], default 10.
    t_on : float
        Time the front wheel reaches the bump [s], default 0.1.
    """

    name: ClassVar[str] = "bump"
    summary: ClassVar[str] = "half-sine bump crossed at speed v, rear wheelbase/v after front"
    height: float = 0.05
    length: float = 0.5
    v: float = 10.0
    t_on: float = 0.1

    def validate(self) -> None:
        _finite(self.name, "height", self.height)
        _road_height(self.name, "height", self.height)
        _finite(self.name, "length", self.length, positive=True)
        _speed_setting(self.name, self.v)
        _finite(self.name, "t_on", self.t_on, nonneg=True)

    def prepare(self, params: Mapping[str, float], duration: float) -> InputSignals:
        wb = _wheelbase(params, self.name)
        h, ln, v, t0 = float(self.height), float(self.length), float(self.v), float(self.t_on)
        tau = wb / v

        def sig(t):
            z1, dz1 = _half_sine(v * (t - t0), h, ln)
            z2, dz2 = _half_sine(v * (t - t0 - tau), h, ln)
            return [z1, z2, v * dz1, v * dz2]

        return self._build(
            ("zr1", "zr2", "zr1dot", "zr2dot"),
            sig,
            [t0, t0 + ln / v, t0 + tau, t0 + tau + ln / v],
            f"half-sine bump {h:g} m high, {ln:g} m long at {v:g} m/s (rear {tau:.4g} s later)",
        )


def profile_spline(x: np.ndarray, z: np.ndarray) -> ca.Function:
    """The cubic not-a-knot B-spline through a road profile, as a CasADi function of distance.

    The knots are those of CasADi's ``interpolant(..., "bspline")`` (the samples, the second
    and the second-to-last left out, the ends four-fold) and its coefficients solve the same
    interpolation conditions, but by scipy's banded solver
    (``scipy.interpolate.make_interp_spline``) in O(n): CasADi's own fit costs O(n^2) (7 s for
    2e5 samples, minutes for 1e6). The banded solve meets the conditions to 1e-17 m where
    CasADi's leaves 3e-15 m; the two splines differ by about 2e-15 m in height and 1e-13 in
    slope. ``Function.bspline`` evaluates it with CasADi's own B-spline code (derivatives
    included), so the rest of the chain is unchanged.

    Parameters
    ----------
    x : ndarray
        Road distance [m], strictly increasing, at least 4 samples.
    z : ndarray
        Road height [m] at ``x``.

    Returns
    -------
    casadi.Function
        ``road(x) -> z`` [m].
    """
    from scipy.interpolate import make_interp_spline

    spline = make_interp_spline(x, z, k=3)  # not-a-knot: CasADi's default knots
    return ca.Function.bspline("road", [spline.t.tolist()], spline.c.tolist(), [3], 1, {})


@dataclass(frozen=True, eq=False, repr=False)
class Road(Maneuver):
    """An ISO 8608 random road of class A-H at speed ``v``; the rear follows wheelbase/v later.

    The profile comes from :func:`icsus.inputs.road.iso8608_profile` (seeded, so a run is repeatable),
    is interpolated by a cubic B-spline in CasADi, and the road rates are the exact time
    derivatives of that spline (``zr_dot = v * dz/dx``).

    Settings
    --------
    cls : str
        ISO 8608 class, ``"A"`` (very good) to ``"H"`` (very poor); default ``"C"``.
    v : float
        Forward speed [m/s], default 20.
    seed : int
        Random seed, default 0.
    dx : float
        Profile spacing [m], default 0.025 (about 14 samples per shortest ISO 8608 wavelength).
    n_min, n_max : float
        Spatial band of the profile [cycles/m], default 0.011-2.83 (the band commonly used with
        ISO 8608); a temporal band lo-hi Hz at speed v is n = lo/v to hi/v.
    period : float
        Repeat the road every ``period`` seconds of travel (v*period m), its harmonics on that
        period's grid (:func:`icsus.inputs.road.iso8608_profile` ``period_m``): every record of that
        length then holds them orthogonal, and its mean square is the spectral sum for every
        seed. Default 0: no repeat (the harmonics on the grid of the whole profile).
    """

    name: ClassVar[str] = "road"
    summary: ClassVar[str] = "ISO 8608 class A-H random road at speed v, seeded"
    cls: str = "C"
    v: float = 20.0
    seed: int = 0
    dx: float = 0.025
    n_min: float = 0.011
    n_max: float = 2.83
    period: float = 0.0

    def validate(self) -> None:
        if not isinstance(self.cls, str) or self.cls.upper() not in tuple("ABCDEFGH"):
            raise ManeuverError(
                f"{self.name}: setting cls={self.cls!r} is not an ISO 8608 class A-H"
            )
        _speed_setting(self.name, self.v)
        _finite(self.name, "dx", self.dx, positive=True)
        _finite(self.name, "n_min", self.n_min, positive=True)
        _finite(self.name, "n_max", self.n_max, positive=True)
        _finite(self.name, "period", self.period, nonneg=True)
        if self.n_max <= self.n_min:
            raise ManeuverError(
                f"{self.name}: setting n_max={self.n_max!r} must exceed n_min={self.n_min!r} cycles/m"
            )
        try:
            ok = int(self.seed) == float(self.seed)
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ManeuverError(f"{self.name}: setting seed={self.seed!r} is not an integer")

    def profile(self, length: float) -> tuple[np.ndarray, np.ndarray]:
        """Road distance [m] and height [m] of a profile at least ``length`` long."""
        from . import road  # the road helper's module; imported late so the rest works without it

        prof = road.iso8608_profile(
            self.cls.upper(),
            length,
            float(self.dx),
            seed=int(self.seed),
            n_min=float(self.n_min),
            n_max=float(self.n_max),
            period_m=float(self.period) * float(self.v) if self.period > 0 else None,
        )
        if isinstance(prof, tuple):
            x, z = prof
        else:
            x, z = prof.x, prof.z
        return np.asarray(x, dtype=float), np.asarray(z, dtype=float)

    def prepare(self, params: Mapping[str, float], duration: float) -> InputSignals:
        """The road under each wheel: each tyre rides its contact-patch average of the profile.

        Wheel i feels :func:`icsus.inputs.road.envelope` of the profile over the set's ``patch_i``
        (0 or absent: point contact), the time-domain side of the spectral method's
        :func:`icsus.inputs.road.envelope_gain`: one definition of the effective road for every road
        run (``simulate``, the batch routes, ``ride --method time``). The profile is generated
        max(patch1, patch2) longer so that both windows lie on it from t = 0.
        """
        from .road import envelope, patch_lengths

        wb = _wheelbase(params, self.name)
        v = float(self.v)
        from ..limits import check_memory, interruptible

        p1, p2 = patch_lengths(params)
        pad = max(p1, p2)
        length = v * duration + wb + 1.0 + pad
        points = length / float(self.dx)
        check_memory(points * 8.0 * 24.0, f"{self.name}: a profile of {points:.3g} samples")
        x, z = self.profile(length)
        front = interruptible(profile_spline, x, envelope(x, z, p1))
        rear = front if p2 == p1 else interruptible(profile_spline, x, envelope(x, z, p2))
        tau = wb / v
        # the front is at road distance pad/2 + wb + v*t, the rear at pad/2 + v*t: the rear meets
        # at t what the front met at t - wb/v; the rates are the exact derivatives of the spline
        t = ca.MX.sym("t")
        z1, z2 = front(0.5 * pad + wb + v * t), rear(0.5 * pad + v * t)
        u = ca.vertcat(z1, z2, ca.jacobian(z1, t), ca.jacobian(z2, t))
        fn = ca.Function("u_of_t", [t], [u], ["t"], ["u"])
        patches = f", contact patches {p1:g}/{p2:g} m" if pad > 0 else ""
        return InputSignals(
            names=("zr1", "zr2", "zr1dot", "zr2dot"),
            function=fn,
            breakpoints=(),
            description=f"ISO 8608 class {self.cls.upper()} road at {v:g} m/s, seed {int(self.seed)} (rear {tau:.4g} s later){patches}",
        )


_HARMONIC_TARGETS = ("Ft2", "Fb1", "Fb2", "zr1", "zr2", "road")


@dataclass(frozen=True, eq=False, repr=False)
class Harmonic(Maneuver):
    """A sinusoid ``amplitude*sin(2*pi*frequency*t)`` on one force or the road.

    Settings
    --------
    target : str
        ``"Ft2"``, ``"Fb1"``, ``"Fb2"`` (force, amplitude in N), ``"zr1"``, ``"zr2"`` (one wheel's
        road, amplitude in m) or ``"road"`` (both wheels; the rear delayed by wheelbase/v when
        ``v`` is given, in phase otherwise). Default ``"road"``.
    amplitude : float
        Amplitude [N or m], default 0.01.
    frequency : float
        Frequency [Hz], default 1.5.
    v : float or None
        Speed [m/s] for the rear delay of ``target="road"``; default None (in phase).
    """

    name: ClassVar[str] = "harmonic"
    summary: ClassVar[str] = "sinusoidal force (Ft2, Fb1, Fb2) or road input at a frequency"
    target: str = "road"
    amplitude: float = 0.01
    frequency: float = 1.5
    v: float | None = None

    def validate(self) -> None:
        if self.target not in _HARMONIC_TARGETS:
            raise ManeuverError(
                f"{self.name}: setting target={self.target!r} is not one of {', '.join(_HARMONIC_TARGETS)}"
            )
        _finite(self.name, "amplitude", self.amplitude)
        if self.target in ("zr1", "zr2", "road"):  # a road height, not a force
            _road_height(self.name, "amplitude", self.amplitude)
        _finite(self.name, "frequency", self.frequency, positive=True)
        if self.v is not None:
            _speed_setting(self.name, self.v)

    def prepare(self, params: Mapping[str, float], duration: float) -> InputSignals:
        A, w = float(self.amplitude), 2 * math.pi * float(self.frequency)
        desc = f"harmonic {self.target} amplitude {A:g} at {self.frequency:g} Hz"
        if self.target in ("Ft2", "Fb1", "Fb2"):
            return self._build((self.target,), lambda t: [A * ca.sin(w * t)], [], desc)
        if self.target in ("zr1", "zr2"):
            return self._build(
                (self.target, self.target + "dot"),
                lambda t: [A * ca.sin(w * t), A * w * ca.cos(w * t)],
                [],
                desc,
            )
        tau = 0.0 if self.v is None else _wheelbase(params, self.name) / float(self.v)

        def sig(t):
            t2 = t - tau
            on2 = 1.0 if tau == 0 else ca.if_else(t2 >= 0, 1.0, 0.0)
            return [
                A * ca.sin(w * t),
                on2 * A * ca.sin(w * t2),
                A * w * ca.cos(w * t),
                on2 * A * w * ca.cos(w * t2),
            ]

        return self._build(
            ("zr1", "zr2", "zr1dot", "zr2dot"),
            sig,
            [tau] if tau > 0 else [],
            desc + (f", rear {tau:.4g} s later" if tau else ", both wheels in phase"),
        )


MANEUVERS: dict[str, type[Maneuver]] = {
    cls.name: cls for cls in (TractionStep, Braking, Bump, Road, Harmonic)
}


def maneuver_names() -> list[str]:
    """Names of the registered manoeuvres."""
    return sorted(MANEUVERS)


SETTING_UNITS = {
    "v": "m/s",
    "dx": "m",
    "height": "m",
    "length": "m",
    "amplitude": "m",
    "t_on": "s",
    "ramp": "s",
    "release_time": "s",
    "frequency": "Hz",
    "force": "N",
}
"""SI units of the numeric settings: a setting string with a unit (``v=72 km/h``) is read by
the quantity parser (:mod:`icsus.quantity`) and converted to these."""


def _coerce(cls: type[Maneuver], key: str, value: Any) -> Any:
    """Turn a CLI string into the setting's type (numbers stay numbers, 'none' -> None)."""
    if not isinstance(value, str):
        return value
    if value.strip().lower() in ("none", "default", ""):
        return None
    default = {f.name: f.default for f in fields(cls)}.get(key)
    if isinstance(default, str):
        return value
    if isinstance(default, int) and not isinstance(default, bool):
        try:
            return int(value)
        except ValueError:
            raise ManeuverError(f"{cls.name}: setting {key}={value!r} is not an integer") from None
    try:
        return float(value)
    except ValueError:
        if key == "target":
            return value
        if key in SETTING_UNITS:
            from ..quantity import to_unit

            return to_unit(value, SETTING_UNITS[key], f"{cls.name}: setting {key}")
        raise ManeuverError(f"{cls.name}: setting {key}={value!r} is not a number") from None


def maneuver(
    name: str | Maneuver,
    /,
    *,
    settings: Mapping[str, Any] | None = None,
    duration: float | None = None,
    n_samples: int | None = None,
    discard_s: float | None = None,
    ramp_s: float | None = None,
    **kw_settings: Any,
) -> Maneuver:
    """The manoeuvre ``name`` with its settings, optionally on the batch routes' time grid.

    The one factory of the one manoeuvre type (``icsus.maneuver``, ``icsus.analysis.sweep.maneuver``).

    Parameters
    ----------
    name : str or Maneuver
        One of :func:`maneuver_names` (``traction-step``, ``braking``, ``bump``, ``road``,
        ``harmonic``), or a :class:`Maneuver` (its settings and grid are kept; it is returned
        as is when nothing else is given).
    settings : mapping, optional
        Settings of the manoeuvre's class (``--setting KEY=VALUE``; strings from a command line
        are converted, ``v=72 km/h`` included); an unknown one is an error.
    duration, n_samples, discard_s : optional
        The time grid of the batch routes (:meth:`Maneuver.on_grid`: duration, s; samples;
        the start of the ``rms_wk_accel`` window, s). Given any of them, the manoeuvre is put
        on the grid and checked for the batch routes.
    ramp_s : float, optional
        Braking only: the setting ``ramp`` (rise time, s, > 0; ``--ramp``).
    **kw_settings
        Settings as keywords (with ``settings``, each given once).

    Raises
    ------
    ManeuverError
        Unknown name (the message lists the names), unknown setting (named), a bad value, and
        on a grid a setting the batch routes cannot honour or a bad grid.
    """
    given = {**(settings or {})}
    for key, value in kw_settings.items():
        if key in given:
            raise ManeuverError(f"setting {key!r} given twice; give it once")
        given[key] = value
    if ramp_s is not None:
        _ramp_setting(name, ramp_s, given)
    out = _with_settings(name, given)
    if duration is None and n_samples is None and discard_s is None:
        return out
    return out.on_grid(duration, n_samples, discard_s)


def _ramp_setting(name: Any, ramp_s: Any, given: dict[str, Any]) -> None:
    """Put ``ramp_s`` (``--ramp``) into the settings as braking's ``ramp``, checked."""
    who = getattr(name, "name", name)
    if who != "braking":
        raise ManeuverError(f"ramp_s (--ramp) applies to braking only, not to {who!r}")
    if isinstance(ramp_s, bool) or not (
        isinstance(ramp_s, int | float) and math.isfinite(ramp_s) and ramp_s > 0
    ):
        raise ManeuverError(
            f"manoeuvre ramp_s must be a positive number of seconds, not {ramp_s!r}"
        )
    if "ramp" in given and float(given["ramp"]) != float(ramp_s):
        raise ManeuverError(
            f"braking: ramp given twice (ramp_s/--ramp {ramp_s:g}, setting ramp="
            f"{given['ramp']}); give one"
        )
    given["ramp"] = ramp_s


def _with_settings(name: str | Maneuver, settings: Mapping[str, Any]) -> Maneuver:
    """The manoeuvre of ``name`` (a name or an instance, whose settings and grid are kept)
    with ``settings`` applied."""
    if isinstance(name, Maneuver):
        if not settings:
            return name
        cls = type(name)
        base = name.settings()
    else:
        if not isinstance(name, str) or name not in MANEUVERS:
            raise ManeuverError(
                f"unknown manoeuvre {name!r}; available: {', '.join(maneuver_names())}"
            )
        cls, base = MANEUVERS[name], {}
    allowed = cls.setting_names()
    for key in settings:
        if key not in allowed:
            raise ManeuverError(
                f"{cls.name}: unknown setting {key!r}; its settings are {', '.join(allowed)}"
            )
    out = cls(**{**base, **{k: _coerce(cls, k, v) for k, v in settings.items()}})
    if isinstance(name, Maneuver) and name.grid is not None:
        g = name.grid
        out = out.on_grid(g.duration, g.n_samples, g.discard_s)
    return out


def from_description(d: Mapping[str, Any]) -> Maneuver:
    """The manoeuvre of :meth:`Maneuver.describe` (on a Dask worker, from a store)."""
    return maneuver(
        d["name"],
        duration=d["duration"],
        n_samples=d["n_samples"],
        settings=d["settings"],
        discard_s=d["discard_s"],
    )
