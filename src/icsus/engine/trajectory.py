"""The one trajectory builder: a model under a manoeuvre, integrated by CasADi, for every route.

:func:`icsus.engine.simulate.simulate` and every batch route (sweep, compiled sweep, sensitivity, gsa,
optimize, Dask, bench) evaluate the same :class:`Trajectory`: the model's inputs from the
manoeuvre (magnitudes times the unit shapes of :meth:`icsus.inputs.maneuvers.Maneuver.shape`, or the
prepared signals of :meth:`icsus.inputs.maneuvers.Maneuver.prepare`), the right-hand side with the one
Wk augmentation (:func:`wk_rates`) on road runs, and the segments between the breakpoints. The
routes differ in how they evaluate it (chunk by chunk with a divergence check, or as one
differentiable CasADi function), never in what they evaluate.

The parameter pipeline of the batch routes lives here too: which names can be varied
(:func:`free_names`), the base vectors (:func:`split_values`) and the vectors of many variants
(:func:`variant_vectors`).
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np

from ..errors import ManeuverError, ParameterError
from ..inputs.maneuvers import InputSignals, Maneuver
from ..inputs.metrics import SIGNALS, WK_SIGNAL, wk_realization
from ..params import (
    SPROCKET_NAMES,
    check_drive_use,
    check_values,
    depends_on,
    is_shaft_set,
    variants,
)
from .model import Model
from .statics import start_state

__all__ = [
    "Trajectory",
    "wk_rates",
    "rhs_function",
    "segments",
    "force_inputs",
    "signal_rows",
    "signal_names",
    "trajectory_function",
    "simulate_signals",
    "start_inputs",
    "run_start",
    "road_signals",
    "road_start",
    "batch",
    "check_model",
    "check_names",
    "free_names",
    "default_names",
    "split_values",
    "variant_vectors",
    "ROAD_FIXED",
    "CLAMP",
]

#: Time inside a segment is clamped this fraction of the segment away from its ends, so a
#: signal never shows the integrator the other side of a jump.
CLAMP = 1e-12

#: Parameters a road manoeuvre holds fixed: the rear wheel's delay (L1 + L2) / v is part of the
#: prepared road signal, taken from the base parameter set.
ROAD_FIXED: tuple[str, ...] = ("L1", "L2")


# -- the right-hand side: the model and the one Wk augmentation -------------------------------
@lru_cache(maxsize=32)
def wk_rates(model: Model) -> ca.Function:
    """The Wk augmentation: ``(x, z, u, p) -> (xdot, zdot, a_w)``.

    ``z`` are the states of the ISO 2631-1 Wk weighting filter (:func:`icsus.inputs.metrics.wk_realization`)
    driven by the model output ``yddot``; ``a_w`` is the weighted heave acceleration. The
    integrating routes add the quadrature ``q' = a_w**2`` (:func:`rhs_function`); the discrete
    sweep takes the affine matrices of this same function.
    """
    Af, Bf, Cf = wk_realization()
    x, z = ca.SX.sym("x", model.nx), ca.SX.sym("z", Af.shape[0])
    u, p = ca.SX.sym("u", model.nu), ca.SX.sym("p", model.np)
    acc = model.outputs(x, u, p)[model.output_names.index("yddot")]
    zdot = ca.mtimes(ca.DM(Af), z) + ca.DM(Bf) * acc
    aw = ca.mtimes(ca.DM(Cf).T, z)
    return ca.Function("wk_rates", [x, z, u, p], [model.ode(x, u, p), zdot, aw])


@lru_cache(maxsize=32)
def rhs_function(model: Model, weighted: bool) -> ca.Function:
    """``(X, u, p) -> Xdot``: the model, and with ``weighted`` the Wk filter and the running
    integral of ``a_w**2`` (:data:`icsus.inputs.metrics.WK_SIGNAL`), ``X = [x; z; q]``."""
    if not weighted:
        x, u, p = ca.SX.sym("x", model.nx), ca.SX.sym("u", model.nu), ca.SX.sym("p", model.np)
        return ca.Function("rhs", [x, u, p], [model.ode(x, u, p)])
    nf = wk_realization()[0].shape[0]
    X = ca.SX.sym("X", model.nx + nf + 1)
    u, p = ca.SX.sym("u", model.nu), ca.SX.sym("p", model.np)
    xdot, zdot, aw = wk_rates(model)(X[: model.nx], X[model.nx : model.nx + nf], u, p)
    return ca.Function("rhs", [X, u, p], [ca.vertcat(xdot, zdot, aw**2)])


#: Part of the key of every compiled right-hand side (with the generated C source itself)
RHS_VERSION = "simulate-rhs-1"
_RHS_WARNED: list[bool] = []


@lru_cache(maxsize=32)
def compiled_rhs(model: Model, weighted: bool) -> ca.Function | None:
    """:func:`rhs_function` and its Jacobian, written to C by CasADi and compiled once into the
    library cache (:func:`icsus.engine.compiled.cached_library`: keyed by the generated model's
    fingerprint and the C source, verified before every load), or None without a usable C
    compiler (one warning line when the compiler fails).

    The same operations as the SX function in the same order, without the virtual machine's
    dispatch: about three times faster per evaluation. :meth:`Trajectory.dae` uses it for the
    road runs of ``simulate`` (tens of thousands of steps, where a build of a few seconds, paid
    once per machine, pays); no derivative of it beyond the Jacobian exists, so the batch
    routes that differentiate through the integrator keep the SX function.
    """
    from .compiled import CompileError, compiler, load_library, model_fingerprint

    if compiler() is None:
        return None
    f = rhs_function(model, weighted)
    key = (
        RHS_VERSION,
        model_fingerprint(model),
        model.name,
        model.kinematics,
        model.wheels,
        weighted,
    )
    try:
        return load_library([f, f.jacobian()], repr(key), "rhs")
    except CompileError as exc:
        if not _RHS_WARNED:
            _RHS_WARNED.append(True)
            print(f"icsus: warning: {exc}; road runs use CasADi's virtual machine", file=sys.stderr)
        return None


def segments(
    breakpoints: Sequence[float], t_out: np.ndarray
) -> list[tuple[float, float, np.ndarray]]:
    """``(a, b, idx)`` per segment between breakpoints: the output samples ``idx`` in ``(a, b]``.

    A breakpoint within round-off of a grid time is snapped onto it (an integrator refuses
    output times closer than its resolution); empty segments are dropped.
    """
    duration = float(t_out[-1])
    tol = 1e-12 * max(1.0, duration)
    bps = []
    for b in breakpoints:
        if tol < b < duration - tol:
            j = int(np.argmin(np.abs(t_out - b)))
            bps.append(float(t_out[j]) if abs(t_out[j] - b) <= tol else float(b))
    edges = [0.0, *sorted(set(bps)), duration]
    out = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        if b - a > tol:
            out.append((a, b, np.flatnonzero((t_out > a + tol) & (t_out <= b + tol))))
    return out


def force_inputs(model: Model, names: Sequence[str], a, w):
    """The model's input column: magnitudes ``a`` times the unit shapes ``w`` on the inputs
    ``names`` (a batch force manoeuvre's :attr:`icsus.inputs.maneuvers.Maneuver.inputs`), zero on the
    others; CasADi SX or MX as the arguments are."""
    zero = ca.MX(0) if isinstance(a, ca.MX) or isinstance(w, ca.MX) else ca.SX(0)
    rows = [zero] * model.nu
    for j, n in enumerate(names):
        rows[model.input_names.index(n)] = a[j] * w[j]
    return ca.vertcat(*rows)


def signal_rows(model: Model, x, out, rows: Sequence[int] | None = None) -> list:
    """The :data:`icsus.inputs.metrics.SIGNALS` from the state ``x`` and the model outputs ``out``; with
    ``rows``, only those (NaN in the others: the metrics asked for do not read them)."""
    return [
        ca.SX(np.nan)
        if rows is not None and r not in rows
        else x[model.state_names.index(s)]
        if s in model.state_names
        else out[model.output_names.index(s)]
        for r, s in enumerate(SIGNALS)
    ]


@dataclass(frozen=True)
class Trajectory:
    """A model under a manoeuvre: its inputs, right-hand side and segments.

    Attributes
    ----------
    model : Model
    man : Maneuver
    signals : InputSignals or None
        The prepared signals (every manoeuvre of ``simulate``, the road manoeuvres of the batch
        routes), or None: the batch force manoeuvres, whose inputs are the magnitudes ``a``
        times the unit shapes (:meth:`icsus.inputs.maneuvers.Maneuver.shape`), so that ``a`` can be
        varied and differentiated like a parameter.
    weighted : bool
        Whether the state carries the Wk filter and its quadrature (road runs on a model with
        ``yddot``).
    """

    model: Model
    man: Maneuver
    signals: InputSignals | None
    weighted: bool

    @classmethod
    def of(cls, model: Model, man: Maneuver, signals: InputSignals | None = None) -> Trajectory:
        """The trajectory of ``model`` under ``man``; road runs carry the Wk augmentation."""
        weighted = man.is_road and "yddot" in model.output_names
        return cls(model, man, signals, weighted)

    @property
    def n_extra(self) -> int:
        """States after the model's: the Wk filter and the quadrature (road runs), else none."""
        return wk_realization()[0].shape[0] + 1 if self.weighted else 0

    @property
    def n_magnitudes(self) -> int:
        """Length of the magnitude vector ``a`` (the batch force manoeuvres' inputs)."""
        return len(self.man.inputs) if self.signals is None else 0

    @property
    def sym(self) -> type:
        """``ca.SX`` when the input signals take SX (fast to evaluate), else ``ca.MX``."""
        if self.signals is None:
            return ca.SX
        try:
            self.signals.function(ca.SX.sym("t"))
        except Exception:  # an MX-only signal (a road spline)
            return ca.MX
        return ca.SX

    def inputs(self, t, a):
        """The model's input column at time ``t`` (magnitudes ``a``; unused with signals)."""
        if self.signals is None:
            return force_inputs(self.model, self.man.inputs, a, self.man.shape(t))
        rows = [type(t)(0)] * self.model.nu
        us = self.signals.function(t)
        for i, n in enumerate(self.model.input_names):
            if n in self.signals.names:
                rows[i] = us[self.signals.names.index(n)]
        return ca.vertcat(*rows)

    def dae(self, t0: float, t1: float, compiled: bool = False) -> dict:
        """The ODE of the segment ``[t0, t1]`` for ``ca.integrator``, time clamped into it.

        Entries ``x`` (the state, with the extra states), ``t``, ``p`` (the model parameters,
        then the magnitudes) and ``ode``. With ``compiled`` (and a C compiler), the model's
        right-hand side is :func:`compiled_rhs` (no derivatives beyond its Jacobian: for an
        integration, not for sensitivities through it).
        """
        m = self.model
        f = compiled_rhs(m, self.weighted) if compiled else None
        S = self.sym if f is None else ca.MX  # an external function is called on MX only
        x = S.sym("x", m.nx + self.n_extra)
        t, p, a = S.sym("t"), S.sym("p", m.np), S.sym("a", self.n_magnitudes)
        eps = CLAMP * (t1 - t0)
        tc = ca.fmin(ca.fmax(t, t0 + eps), t1 - eps)
        rhs = (f or rhs_function(m, self.weighted))(x, self.inputs(tc, a), p)
        return {"x": x, "t": t, "p": ca.vertcat(p, a), "ode": rhs}

    def breakpoints(self) -> tuple[float, ...]:
        """Where an input or its slope jumps, s: of the signals, else of the force shapes."""
        if self.signals is not None:
            return tuple(self.signals.breakpoints)
        return self.man.force_breakpoints()

    def start_input(self) -> np.ndarray:
        """The inputs the start equilibrium holds under: the road heights at t = 0 (forces off)."""
        u0 = np.zeros(self.model.nu)
        if self.signals is not None:
            for n, v in road_start(self.model, self.signals).items():
                u0[self.model.input_names.index(n)] = v
        return u0

    def signal_function(self) -> ca.Function:
        """``sig(X, t, p, a)``: the :data:`icsus.inputs.metrics.SIGNALS` (then ``int_aw2`` on weighted
        runs) at one sample, from the state and the model outputs."""
        m = self.model
        X, t = ca.MX.sym("X", m.nx + self.n_extra), ca.MX.sym("t")
        p, a = ca.MX.sym("p", m.np), ca.MX.sym("a", self.n_magnitudes)
        x = X[: m.nx]
        rows = signal_rows(m, x, m.outputs(x, self.inputs(t, a), p))
        if self.weighted:
            rows.append(X[-1])
        return ca.Function("sig", [X, t, p, a], [ca.vertcat(*rows)])

    def function(self, t_out: np.ndarray, opts: dict, name: str = "trajectory") -> ca.Function:
        """``F(p, a, x0, jpinv) -> S``: the signals on the grid ``t_out``, one CVODES per segment.

        The start state is the static equilibrium of ``p`` entered as one Newton step from the
        numerical equilibrium ``x0`` (``x0 - J+ f(x0, u0, p)``, ``J+`` the pseudo-inverse of the
        state Jacobian, both supplied numerically): its value is ``x0`` and its first derivative
        ``-J+ df/dp``, the implicit-function-theorem derivative (least squares where a mode has
        zero stiffness). The extra states start at rest.
        """
        m = self.model
        P, A = ca.MX.sym("P", m.np), ca.MX.sym("A", self.n_magnitudes)
        x0n, jpinv = ca.MX.sym("x0n", m.nx), ca.MX.sym("jpinv", m.nx, m.nx)
        x_start = x0n - ca.mtimes(jpinv, m.ode(x0n, ca.DM(self.start_input()), P))
        xk = ca.vertcat(x_start, ca.DM.zeros(self.n_extra))
        cuts = segments(self.breakpoints(), t_out)
        cols = [xk]
        for i, (a, b, idx) in enumerate(cuts):
            tout = [float(t_out[j]) for j in idx]
            if not tout or tout[-1] != b:
                tout.append(b)
            F = ca.integrator(f"{name}_seg{i}", "cvodes", self.dae(a, b), a, tout, opts)
            X = F(x0=xk, p=ca.vertcat(P, A))["xf"]
            cols.append(X[:, : len(idx)])
            xk = X[:, -1]
        n = len(t_out)
        sig = self.signal_function().map(n)
        S = sig(ca.horzcat(*cols), ca.DM(t_out).T, ca.repmat(P, 1, n), ca.repmat(A, 1, n))
        return ca.Function(name, [P, A, x0n, jpinv], [S], ["p", "a", "x0", "jpinv"], ["S"])


# -- the batch routes' manoeuvre and trajectory ------------------------------------------------
def batch(man: Any) -> Maneuver:
    """``man`` on the batch routes' time grid (its own, or the default), checked for them.

    Raises
    ------
    ManeuverError
        Not a manoeuvre, or one the batch routes cannot honour (:meth:`Maneuver.on_grid`).
    """
    if not isinstance(man, Maneuver):
        raise ManeuverError(f"maneuver {man!r} is not a manoeuvre (icsus.maneuver)")
    return man.on_grid()


def signal_names(man: Maneuver) -> tuple[str, ...]:
    """Rows of the trajectory signals: :data:`SIGNALS`, then :data:`WK_SIGNAL` for road runs."""
    return SIGNALS + ((WK_SIGNAL,) if man.is_road else ())


def road_signals(model: Model, man: Maneuver, params: Mapping[str, float] | np.ndarray):
    """The :class:`icsus.inputs.maneuvers.InputSignals` of a road manoeuvre on its grid.

    ``params`` is the base parameter set (a mapping, as :func:`icsus.engine.simulate.simulate` gets it)
    or a parameter vector of ``model``; its wheelbase ``L1 + L2`` sets the rear wheel's delay
    (for the exact models, which have no L1, L2, only the mapping has it).
    """
    check_model(model, man)
    if not isinstance(params, Mapping):
        params = dict(zip(model.parameter_names, np.asarray(params, dtype=float), strict=True))
    return man.prepare(params, man.duration)


def road_start(model: Model, signals: InputSignals) -> dict[str, float]:
    """Road heights under the wheels at t = 0: the inputs the start equilibrium holds under."""
    u = signals(0.0)
    return {n: float(u[n][0]) for n in ("zr1", "zr2") if n in u and n in model.input_names}


def batch_trajectory(model: Model, man: Maneuver, params=None) -> Trajectory:
    """The :class:`Trajectory` of a batch route: force manoeuvres by their shapes, road
    manoeuvres by their signals prepared from ``params`` (:func:`road_signals`)."""
    check_model(model, man)
    if not man.is_road:
        return Trajectory.of(model, man)
    if params is None:
        raise ManeuverError(
            f"manoeuvre {man.name!r}: trajectory_function needs params (the road's wheelbase)"
        )
    return Trajectory.of(model, man, road_signals(model, man, params))


def trajectory_function(
    model: Model,
    man: Maneuver,
    *,
    tol: float = 1e-10,
    name: str = "trajectory",
    params: Mapping[str, float] | np.ndarray | None = None,
) -> ca.Function:
    """``F(p, a, x0, jpinv) -> S``: the signals on the manoeuvre's grid, from CVODES.

    ``p`` are the model parameters, ``a`` the manoeuvre magnitudes; ``S`` has shape
    ``(len(signal_names(man)), n_samples)`` (:meth:`Trajectory.function`). Differentiable by
    CasADi (forward and adjoint CVODES sensitivities). Road manoeuvres carry the Wk filter and
    the quadrature of ``a_w**2``, so ``rms_wk_accel`` is a differentiable function of ``S``.

    Parameters
    ----------
    model : Model
    man : Maneuver
        On its grid (:func:`batch`).
    tol : float
        CVODES absolute and relative tolerance.
    name : str
        Name of the CasADi function.
    params : mapping or ndarray, optional
        Road manoeuvres only (required there): the base parameter set (or vector) whose
        wheelbase sets the road signals (:func:`road_signals`).
    """
    # quad_err_con: the adjoint parameter quadratures join the error test (without it the
    # adjoint gradient of rms_wk_accel on a road was off by 3e-5 relative; with it 4e-7)
    opts = {
        "abstol": tol,
        "reltol": tol,
        "max_num_steps": 200000,
        "quad_err_con": True,
        "disable_internal_warnings": True,  # a failure is one exception, not CVODES's stderr
    }
    return batch_trajectory(model, man, params).function(man.time(), opts, name)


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
    man = batch(man)
    F = trajectory_function(model, man, tol=tol, params=p if base is None else base)
    x0, jp = run_start(model, man, p, base)
    return np.array(F(p, a, x0, jp))


# -- the parameter pipeline of the batch routes ------------------------------------------------
def check_model(model: Model, man: Maneuver) -> None:
    """Raise ManeuverError when ``model`` lacks an input the manoeuvre drives."""
    missing = [n for n in man.driven if n not in model.input_names]
    if missing:
        raise ManeuverError(
            f"manoeuvre {man.name!r} drives input(s) {', '.join(missing)}, which model "
            f"{model.name!r} lacks (its inputs: {', '.join(model.input_names)})"
        )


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


def default_names(
    model: Model, man: Maneuver, base: Mapping[str, float] | None = None
) -> list[str]:
    """Default names to differentiate: all free names but ``g`` (and L1, L2 on road runs; and
    the sprocket geometry when ``base`` has the shaft drive, which does not use it)."""
    skip = {"g", *(ROAD_FIXED if man.is_road else ())}
    if base is not None and is_shaft_set(base):
        skip |= set(SPROCKET_NAMES)
    return [n for n in free_names(model, man) if n not in skip]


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
                f"fixes it ({man.settings()})"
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
