"""Parameter sweeps evaluated in batch: exact discretization for linear models, mapped CVODES otherwise.

Routes
------
``discrete``: exact zero-order/first-order-hold discretization ``Phi = expm(A dt)`` of the
affine model, stepped for all variants at once with numpy (exact for the step inputs and, when
the ramp's end is on the grid, for the ramp; otherwise the interval containing the ramp's end is
first-order-hold approximated). Road manoeuvres (bump, road) augment the model with the Wk
filter and hold the road inputs first-order between the grid samples: exact for those held
inputs (agrees with CVODES driven by the same held signals to 1e-9), while against the exact
road signals the error is that of the hold: measured 1e-3 relative in ``rms_wk_accel`` and
about 1e-4 in the peaks on a class C road at 20 m/s with the 1 ms default grid, 5e-3 on a bump
(whose rates jump). Use a finer grid or ``integrate`` when that matters.

``integrate``: CVODES at tolerance ``tol`` (:mod:`icsus.engine.trajectory`), mapped over the variants
on ``workers`` threads.

``compiled``: the compiled batched Dormand-Prince route of :mod:`icsus.engine.compiled_sweep` (local
error tolerance ``tol``) for force manoeuvres, with CVODES for what it does not cover (road
manoeuvres, variants whose error estimate exceeds ``tol``, no C compiler: one warning line).

``auto``: ``discrete`` when the model is affine in state and input at the parameter values of
every variant, else ``compiled``. Every generated model carries the bounded suspension (end
stops, asymmetric dampers, blow-off knees, progressive springs); a linear-kinematics model is
affine where those are neutral in every variant, i.e. on a set's linear idealization
(:func:`icsus.params.linear_idealization`, :func:`icsus.params.bounded_departures`): the
discrete route takes the model's affine parts with the bounded elements at those neutral values
and checks numerically that the Jacobian is constant over states and inputs (a unilateral tyre
or the exact kinematics is not).
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from ..engine import compiled_sweep
from ..engine.model import Model
from ..engine.statics import no_equilibrium_mask, start_states
from ..engine.trajectory import (
    batch,
    check_model,
    check_names,
    road_signals,
    road_start,
    split_values,
    trajectory_function,
    variant_vectors,
    wk_rates,
)
from ..errors import ModelError, ParameterError
from ..inputs.maneuvers import ROAD_INPUTS, Maneuver, maneuver
from ..inputs.metrics import METRICS, SIGNALS, check_metrics, metric_values, wk_realization
from ..params import PARAMETER_SPECS, bounded_departures, check_values, neutral_bounded

__all__ = [
    "Maneuver",
    "METRICS",
    "maneuver",
    "evaluate",
    "route",
    "is_affine",
    "variant_parameters",
    "parse_vary",
    "grid",
    "sweep",
    "save_dataset",
    "describe_dataset",
    "batched_expm",
]

METHODS = ("auto", "discrete", "integrate", "compiled")

#: What each route of :func:`route` is, in words (messages and dataset attributes).
ROUTES = {
    "discrete": "exact discretization (numpy)",
    "integrate": "CVODES (CasADi)",
    "compiled": "compiled Dormand-Prince 5(4) batch (C), CVODES for the variants it rejects",
}


def route(
    model: Model,
    maneuver: Maneuver,
    metrics: Sequence[str],
    method: str = "auto",
    *,
    warn: bool = True,
    values: Mapping[str, object] | None = None,
) -> dict[str, str]:
    """The route :func:`evaluate` takes here for ``method``, and what else decides its bits.

    ``auto`` is resolved (``discrete`` when the model is affine at ``values``, else ``compiled``;
    without ``values`` it cannot know the bounded elements are neutral and takes ``compiled``)
    and ``compiled`` becomes ``integrate`` where it does not apply (a road manoeuvre, a Wk metric, no C
    compiler). The routes agree to about 1e-8, not bit for bit, so a store that is filled in
    several runs (:mod:`icsus.analysis.distributed`) records this and refuses to mix routes.

    Parameters
    ----------
    model, maneuver, metrics, method
        As for :func:`evaluate`.
    warn : bool
        Say in one line (once) when ``compiled`` falls back for want of a C compiler.
    values : mapping, optional
        The parameter values of every variant (scalars or one value per variant, e.g.
        :func:`variant_parameters`, or a :class:`~icsus.params.ParameterSet` for one run).

    Returns
    -------
    dict of str
        ``route`` (``discrete``, ``integrate`` or ``compiled``), the versions of ``icsus``,
        ``casadi`` and ``numpy``, the ``machine`` architecture and, for ``compiled``, the
        ``compiler`` (:func:`icsus.engine.compiled.compiler_id`) and the step-``schedule`` version.

    Raises
    ------
    ParameterError
        An unknown method.
    ModelError
        ``discrete`` for ``values`` at which the model is not affine (one line naming the
        bounded value that is not neutral, or the model).
    """
    import platform

    from ..engine.compiled import compiler_id
    from ..io.formats import icsus_version

    if method not in METHODS:
        raise ParameterError(f"unknown method {method!r}; choose one of: {', '.join(METHODS)}")
    maneuver = batch(maneuver)
    name = method
    if method == "auto":
        name = "discrete" if values is not None and is_affine(model, values) else "compiled"
    if method == "discrete" and values is not None:
        _check_discrete(model, values)
    if name == "compiled" and not compiled_sweep.applies(model, maneuver, metrics, warn):
        name = "integrate"
    out = {
        "route": name,
        "icsus": icsus_version(),
        "casadi": ca.__version__,
        "numpy": np.__version__,
        "machine": platform.machine(),
    }
    if name == "compiled":
        out["compiler"] = str(compiler_id())
        out["schedule"] = compiled_sweep.ROUTE_VERSION
    return out


def describe_route(r: Mapping[str, str]) -> str:
    """One line for a :func:`route` record, e.g. ``CVODES (CasADi) (casadi 3.7.0, ...)``."""
    extra = ", ".join(f"{k} {v}" for k, v in sorted(r.items()) if k != "route")
    return f"{ROUTES.get(r.get('route', ''), r.get('route', '?'))} ({extra})"


def variant_parameters(
    model: Model,
    maneuver: Maneuver,
    base_params: Mapping[str, float],
    param_names: Sequence[str],
    values: np.ndarray,
) -> dict[str, np.ndarray]:
    """Every model parameter's value per variant (derived defaults derived again per variant,
    :func:`icsus.engine.trajectory.variant_vectors`): the ``values`` :func:`route` decides from."""
    P = variant_vectors(model, batch(maneuver), base_params, param_names, values)[0]
    return _named(model, P)


def _named(model: Model, P: np.ndarray) -> dict[str, np.ndarray]:
    return dict(zip(model.parameter_names, P, strict=True))


def is_affine(model: Model, values: Mapping[str, object]) -> bool:
    """True when ``ode`` and ``outputs`` are affine in the state and input at the parameter
    ``values`` of every variant (scalars or arrays): the bounded elements are neutral in each
    (:func:`icsus.params.bounded_departures`) and the model so reduced is affine."""
    return _not_affine(model, values) is None


def _not_affine(model: Model, values: Mapping[str, object]) -> str | None:
    """Why the model is not affine at ``values`` (one phrase), or None when it is."""
    missing = [n for n in model.parameter_names if n not in values]
    if missing:
        raise ParameterError(f"values lack the model parameter {missing[0]!r}")
    departures = bounded_departures({n: values[n] for n in model.parameter_names})
    if departures:
        return departures[0]
    p0 = np.array([np.ravel(np.asarray(values[n], dtype=float))[0] for n in model.parameter_names])
    if not _constant_jacobian(model, tuple(p0.tolist())):
        return f"the model ({model.kinematics} kinematics, {model.wheels} wheels) itself is not"
    return None


def _check_discrete(model: Model, values: Mapping[str, object]) -> None:
    why = _not_affine(model, values)
    if why is not None:
        raise ModelError(
            f"method 'discrete' needs a model affine in state and input: {why}; use the set's "
            "linear idealization (icsus.params.linear_idealization) or method='compiled'"
        )


def _neutral(model: Model, p: ca.SX, exprs: list) -> list:
    """``exprs`` with the bounded elements at their neutral values (the linear idealization)."""
    idx = {n: i for i, n in enumerate(model.parameter_names)}
    neutral = neutral_bounded(model.parameter_names)
    if not neutral:
        return exprs
    keys = ca.vertcat(*[p[idx[n]] for n in neutral])
    vals = ca.vertcat(*[p[idx[v]] if isinstance(v, str) else v for v in neutral.values()])
    return ca.substitute(exprs, [keys], [vals])


@lru_cache(maxsize=32)
def _neutral_jacobian(model: Model) -> ca.Function:
    x, u, p = ca.SX.sym("x", model.nx), ca.SX.sym("u", model.nu), ca.SX.sym("p", model.np)
    f, out = _neutral(model, p, [model.ode(x, u, p), model.outputs(x, u, p)])
    return ca.Function(
        "neutral_jacobian", [x, u, p], [ca.jacobian(ca.vertcat(f, out), ca.vertcat(x, u))]
    )


@lru_cache(maxsize=256)
def _constant_jacobian(model: Model, p: tuple[float, ...]) -> bool:
    """True when the Jacobian of the neutral model at the parameters ``p`` is the same at
    seeded random states and inputs from 1e-3 to 10 (SI), as an affine model's is: the bounded
    elements are at their neutral values, so a Max or Piecewise left (a unilateral tyre) or the
    exact kinematics' trigonometry shows as a changing Jacobian."""
    jac = _neutral_jacobian(model)
    rng = np.random.default_rng(0)
    p = np.array(p)
    J0 = np.asarray(jac(np.zeros(model.nx), np.zeros(model.nu), p))
    if not np.isfinite(J0).all():
        return False
    for scale in (1e-3, 1e-1, 1.0, 10.0):
        for _ in range(4):
            x, u = rng.normal(size=model.nx) * scale, rng.normal(size=model.nu) * scale
            J = np.asarray(jac(x, u, p))
            if not np.allclose(J, J0, rtol=1e-9, atol=1e-9 * max(np.abs(J0).max(), 1.0)):
                return False
    return True


@lru_cache(maxsize=32)
def _affine_parts(model: Model) -> ca.Function:
    """The affine parts at the state and input 0 of the model with the bounded elements neutral
    (exact where :func:`is_affine` holds)."""
    x = ca.SX.sym("x", model.nx)
    u = ca.SX.sym("u", model.nu)
    p = ca.SX.sym("p", model.np)
    f, out = _neutral(model, p, [model.ode(x, u, p), model.outputs(x, u, p)])
    z = ca.DM.zeros
    sub = [x, u]
    val = [z(model.nx), z(model.nu)]
    A, B = ca.jacobian(f, x), ca.jacobian(f, u)
    C, D = ca.jacobian(out, x), ca.jacobian(out, u)
    f0, e0 = ca.substitute([f, out], sub, val)
    A, B, C, D = ca.substitute([A, B, C, D], sub, val)
    return ca.Function("affine", [p], [A, B, f0, C, D, e0], ["p"], ["A", "B", "f0", "C", "D", "e0"])


def _affine_matrices(model: Model, P: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per variant (columns of ``P``): A, B, f0 of ``xdot = A x + B u + f0`` and C, D, e0 of the
    outputs, stacked along a leading variant axis."""
    nx, no = model.nx, len(model.output_names)
    shapes = ((nx, nx), (nx, model.nu), (nx, 1), (no, nx), (no, model.nu), (no, 1))
    return _mapped_call(_affine_parts(model), P, shapes)


@lru_cache(maxsize=64)
def _mapped(f: ca.Function, n: int) -> ca.Function:
    """``f`` with dense outputs, mapped over ``n`` columns (built once per function and count:
    a chunked sweep maps the same count many times)."""
    args = [ca.MX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    dense = ca.Function(f.name() + "_dense", args, [ca.densify(o) for o in f(*args)])
    return dense.map(n)


def _mapped_call(f: ca.Function, P: np.ndarray, shapes) -> tuple[np.ndarray, ...]:
    """``f`` of every column of ``P`` as arrays ``(n, rows, cols)`` per output, evaluated into
    numpy memory through a FunctionBuffer (no DM conversion: it cost a third of a linear sweep).

    CasADi stores the mapped ``(rows, cols * n)`` results column-major, i.e. as C-ordered
    ``(n, cols, rows)`` arrays, and reads the ``(np, n)`` input as C-ordered ``(n, np)``.
    """
    n = P.shape[1]
    arg = np.ascontiguousarray(P.T, dtype=float)
    outs = [np.empty((n, c, r)) for r, c in shapes]
    buf, call = _mapped(f, n).buffer()
    buf.set_arg(0, memoryview(arg))
    for k, out in enumerate(outs):
        buf.set_res(k, memoryview(out))
    call()
    return tuple(out.transpose(0, 2, 1) for out in outs)


@lru_cache(maxsize=32)
def _affine_wk_parts(model: Model) -> ca.Function:
    """Affine parts of :func:`icsus.engine.trajectory.wk_rates` (the model and the Wk filter) over
    ``xi = [x; z]``: ``xi' = Aa xi + Bu u + fa`` and ``a_w = cw xi``."""
    nf = wk_realization()[0].shape[0]
    xi, u = ca.SX.sym("xi", model.nx + nf), ca.SX.sym("u", model.nu)
    p = ca.SX.sym("p", model.np)
    xdot, zdot, aw = _neutral(model, p, list(wk_rates(model)(xi[: model.nx], xi[model.nx :], u, p)))
    f = ca.vertcat(xdot, zdot)
    sub, val = [xi, u], [ca.DM.zeros(xi.numel()), ca.DM.zeros(model.nu)]
    parts = ca.substitute([ca.jacobian(f, xi), ca.jacobian(f, u), f], sub, val)
    cw = ca.substitute(ca.jacobian(aw, xi), xi, ca.DM.zeros(xi.numel()))
    return ca.Function("affine_wk", [p], [*parts, cw])


def _affine_weighted(model: Model, P: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per variant (columns of ``P``): ``Aa, Bu, fa`` stacked along a leading axis, and ``cw``."""
    nxi = model.nx + wk_realization()[0].shape[0]
    shapes = ((nxi, nxi), (nxi, model.nu), (nxi, 1), (1, nxi))
    Aa, Bu, fa, cw = _mapped_call(_affine_wk_parts(model), P, shapes)
    return Aa, Bu, fa, cw[0, 0]


def batched_expm(M: np.ndarray) -> np.ndarray:
    """Matrix exponentials of a stack ``(n, k, k)``: scaling and squaring of a degree-18 Taylor sum.

    :func:`scipy.linalg.expm` accepts stacks but costs about 0.1 ms per small matrix (a Python
    loop); this vectorized version costs microseconds. With ``||M / 2**s||_1 <= 1/2`` the
    truncation error is below ``0.5**19 / 19!`` (1e-23) relative, i.e. rounding level;
    ``tests/test_sweep.py`` checks it against scipy. Each matrix gets its own scaling ``s``, so
    its result does not depend on the other matrices of the stack (a sweep's results are then
    bit-for-bit independent of how its variants are batched, chunked or ordered).
    """
    norm = np.abs(M).sum(axis=1).max(axis=1)  # 1-norm of each matrix
    s = np.maximum(0.0, np.ceil(np.log2(np.maximum(norm, 1e-300) / 0.5))).astype(int)
    X = M / (2.0**s)[:, None, None]
    E = np.broadcast_to(np.eye(M.shape[-1]), M.shape).copy()
    term = E.copy()
    for j in range(1, 19):
        term = np.matmul(term, X) / j
        E += term
    for k in range(int(s.max(initial=0))):
        idx = np.flatnonzero(s > k)  # square only those scaled down more than k times
        E[idx] = np.matmul(E[idx], E[idx])
    return E


def _discrete_chunk(
    model: Model, man: Maneuver, P: np.ndarray, Amag: np.ndarray, rows: list[int], block: int
) -> np.ndarray:
    """Signals' (final, peak |.|, min) for a chunk by exact discretization: array (3, V, len(rows))."""
    n = P.shape[1]
    nx, ni = model.nx, len(man.inputs)
    A, B, f0, C, D, e0 = _affine_matrices(model, P)
    iu = [model.input_names.index(s) for s in man.inputs]
    # inputs w = [shape_j(t) for the manoeuvre's inputs, 1]; magnitudes folded into the matrices
    Bw = np.concatenate([B[:, :, iu] * Amag.T[:, None, :], f0], axis=2)
    nw = ni + 1
    Cs = _signal_rows(model, rows, (C, D, e0), iu, 0, Amag.T)  # over xi = [x; w]
    # start: static equilibrium A x0 + f0 = 0 (least squares: zero-stiffness modes)
    x0 = -np.einsum("vij,vj->vi", np.linalg.pinv(A), f0[:, :, 0])
    # first-order-hold exact discretization: expm([[A, Bw, 0], [0, 0, I], [0, 0, 0]] dt)
    dt = man.dt
    na = nx + 2 * nw
    M = np.zeros((n, na, na))
    M[:, :nx, :nx] = A * dt
    M[:, :nx, nx : nx + nw] = Bw * dt
    M[:, nx : nx + nw, nx + nw :] = np.eye(nw) * dt
    E = batched_expm(M)
    Phi, G1, G2 = E[:, :nx, :nx], E[:, :nx, nx : nx + nw], E[:, :nx, nx + nw :] / dt
    t = man.time()
    shp = np.concatenate([man.shape(t), np.ones((t.size, 1))], axis=1)  # (nt, nw)
    nsteps = t.size - 1
    # the shapes are constant after the last breakpoint (the ramp's end): exact stepping there
    settle = max(man.force_breakpoints(), default=0.0)
    n_ramp = min(nsteps, int(math.ceil(settle / dt - 1e-9)))
    Cx, Cw = Cs[:, :, :nx], Cs[:, :, nx:]
    s = np.einsum("vrj,vj->vr", Cx, x0) + Cw @ shp[0]
    peak, low = np.abs(s), s.copy()
    x = x0
    for k in range(n_ramp):  # ramp phase: first-order hold, step by step
        x = np.einsum("vij,vj->vi", Phi, x) + G1 @ shp[k] + G2 @ (shp[k + 1] - shp[k])
        s = np.einsum("vrj,vj->vr", Cx, x) + Cw @ shp[k + 1]
        np.maximum(peak, np.abs(s), out=peak)
        np.minimum(low, s, out=low)
    last = s
    rest = nsteps - n_ramp
    if rest:
        xi = np.concatenate([x, np.broadcast_to(shp[n_ramp], (n, nw))], axis=1)
        last = _constant_phase(Phi, G1, Cs, xi, rest, block, peak, low)
    return np.stack([last, peak, low])


def _constant_phase(Phi, G1, Cs, xi, rest: int, block: int, peak, low) -> np.ndarray:
    """The ``rest`` steps after the last breakpoint, where the inputs are constant: ``peak`` and
    ``low`` updated in place; returns the signals at the last sample.

    ``xi_{k+1} = F xi_k`` with ``xi = [x; w]``. Samples ``k0 + blk*b + j`` (j = 1..b) are
    ``O_j xi_(k0 + blk*b)`` with ``O_j = Cs F^j``: one batched GEMM per chunk.
    """
    n, nx, nxi = Phi.shape[0], Phi.shape[1], xi.shape[1]
    nw, nr = nxi - nx, Cs.shape[1]
    F = np.zeros((n, nxi, nxi))
    F[:, :nx, :nx] = Phi
    F[:, :nx, nx:] = G1
    F[:, nx:, nx:] = np.eye(nw)
    b = min(block, rest)
    O = np.empty((n, nr, b, nxi))  # O[:, r, j - 1] = row r of Cs F^j
    O[:, :, 0] = np.matmul(Cs, F)
    for j in range(1, b):
        np.matmul(O[:, :, j - 1], F, out=O[:, :, j])
    Fb = np.linalg.matrix_power(F, b)  # by squaring: 2 log2(b) batched products, not b - 1
    nblk = -(-rest // b)
    Xi = np.empty((n, nxi, nblk))
    Xi[:, :, 0] = xi
    for q in range(1, nblk):
        Xi[:, :, q] = np.einsum("vij,vj->vi", Fb, Xi[:, :, q - 1])
    full = rest // b
    if full:  # rows r, samples (j, block) contiguous: reductions over the last axis
        R = np.matmul(O.reshape(n, nr * b, nxi), Xi[:, :, :full]).reshape(n, nr, b * full)
        r_min = R.min(axis=2)
        np.maximum(peak, R.max(axis=2), out=peak)
        np.maximum(peak, -r_min, out=peak)
        np.minimum(low, r_min, out=low)
        last = R.reshape(n, nr, b, full)[:, :, b - 1, full - 1]
    tail = rest - full * b
    if tail:
        R = np.matmul(O[:, :, :tail].reshape(n, nr * tail, nxi), Xi[:, :, full : full + 1])
        R = R.reshape(n, nr, tail)
        np.maximum(peak, np.abs(R).max(axis=2), out=peak)
        np.minimum(low, R.min(axis=2), out=low)
        last = R[:, :, tail - 1]
    return last


def _signal_rows(model: Model, rows, CDe, iu, n_extra: int, scale=None) -> np.ndarray:
    """The signal rows ``rows`` (of :data:`SIGNALS`) over ``[x; extra states; w]`` with the
    inputs ``w = [u_iu (times ``scale``, the magnitudes per variant), 1]``: ``(n, rows, .)``."""
    C, D, e0 = CDe
    n, nx = C.shape[0], model.nx
    Cs = np.zeros((n, len(rows), nx + n_extra + len(iu) + 1))
    for r, srow in enumerate(rows):
        name = SIGNALS[srow]
        if name in model.state_names:
            Cs[:, r, model.state_names.index(name)] = 1.0
        else:
            o = model.output_names.index(name)
            Cs[:, r, :nx] = C[:, o, :]
            Cs[:, r, nx + n_extra : -1] = D[:, o, iu] if scale is None else D[:, o, iu] * scale
            Cs[:, r, -1] = e0[:, o, 0]
    return Cs


def _step_quadratic_form(M: np.ndarray, c: np.ndarray, dt: float) -> np.ndarray:
    """``Q`` with ``int_step a_w**2 = eta' Q eta`` for ``eta' = (M/dt) eta``, ``a_w = c' eta``.

    ``Q = int_0^dt expm(M' s/dt) c c' expm(M s/dt) ds`` from Van Loan's block exponential
    ``expm([[-M', c c' dt], [0, M]])``, symmetrized.
    """
    n, na = M.shape[0], M.shape[1]
    VL = np.zeros((n, 2 * na, 2 * na))
    VL[:, :na, :na] = -np.transpose(M, (0, 2, 1))
    VL[:, :na, na:] = np.outer(c, c) * dt
    VL[:, na:, na:] = M
    EV = batched_expm(VL)
    Q = np.matmul(np.transpose(EV[:, na:, na:], (0, 2, 1)), EV[:, :na, na:])
    return 0.5 * (Q + np.transpose(Q, (0, 2, 1)))


def _integrate_chunk(
    model: Model,
    man: Maneuver,
    P: np.ndarray,
    Amag: np.ndarray,
    metrics: Sequence[str],
    tol: float,
    base: Mapping[str, float],
    compiled: bool = False,
) -> np.ndarray:
    """The metrics ``(V, len(metrics))`` from CVODES, mapped over the variants of the chunk, or,
    when ``compiled``, from the compiled batched route (:mod:`icsus.engine.compiled_sweep`) where it
    applies; variants it does not accept go to CVODES."""
    u0 = None
    if man.is_road:
        u0 = np.zeros(model.nu)
        for k, v in road_start(model, road_signals(model, man, base)).items():
            u0[model.input_names.index(k)] = v
    X0, JP = start_states(model, P, u0=u0)
    fast = None
    if compiled:
        p_base, a_base = split_values(model, man, base)
        fast = compiled_sweep.batch_signals(
            model, man, metrics, P, Amag, X0, tol=tol, p_base=p_base, a_base=a_base
        )
    if fast is None:
        return metric_values(_cvodes_signals(model, man, P, Amag, X0, JP, tol, base), metrics, man)
    S, ok = fast
    if not ok.all():
        bad = np.flatnonzero(~ok)
        jp = JP.reshape(model.nx, -1, model.nx)[:, bad].reshape(model.nx, -1)
        S[bad] = _cvodes_signals(model, man, P[:, bad], Amag[:, bad], X0[:, bad], jp, tol, base)
    return metric_values(S, metrics, man)


def _cvodes_signals(model, man, P, Amag, X0, JP, tol, base) -> np.ndarray:
    """Signals ``(V, rows, n_samples)`` from CVODES, mapped over the variants on 2 threads."""
    n = P.shape[1]
    F = _trajectory(model, man, tol, base)
    S = np.array(F.map(n, "thread", 2)(P, Amag, X0, JP))
    return S.reshape(F.size1_out(0), n, -1).transpose(1, 0, 2)


_TRAJ: dict[tuple, ca.Function] = {}


def _trajectory(model: Model, man: Maneuver, tol: float, base: Mapping[str, float]) -> ca.Function:
    wheelbase = (float(base["L1"]), float(base["L2"])) if man.is_road else ()
    key = (model, man.key(), wheelbase, tol)
    if key not in _TRAJ:
        if len(_TRAJ) > 8:
            _TRAJ.clear()
        _TRAJ[key] = trajectory_function(model, man, tol=tol, params=base)
    return _TRAJ[key]


def _discrete_road_chunk(
    model: Model, man: Maneuver, P: np.ndarray, metrics: Sequence[str], U: np.ndarray
) -> np.ndarray:
    """Metrics ``(V, len(metrics))`` of a road manoeuvre by exact discretization.

    The state ``xi = [x; z]`` joins the model and the Wk filter (:func:`icsus.inputs.metrics.wk_realization`,
    driven by the affine output ``yddot``); the inputs ``w = [zr1, zr2, zr1dot, zr2dot, 1]`` are
    held first-order (linear between the grid samples ``U``). Over one step the exact transition
    is ``expm`` of the block generator ``[[Aa, Ba, 0], [0, 0, I], [0, 0, 0]]`` (as for the ramp)
    and the integral of ``a_w**2`` is the quadratic form ``eta' Q eta`` of the step's start
    ``eta = [xi; w_k; (w_k+1 - w_k)/dt]``, with ``Q`` from Van Loan's block exponential
    ``expm([[-M', c c'], [0, M]] dt)``: exact for the held inputs, no quadrature rule.
    """
    n = P.shape[1]
    nx = model.nx
    A, B, f0, C, D, e0 = _affine_matrices(model, P)
    iu = [model.input_names.index(s) for s in ROAD_INPUTS]
    Aa, Bu, fa, cw = _affine_weighted(model, P)  # the model with the one Wk augmentation
    nxi, nw = Aa.shape[1], len(iu) + 1
    Ba = np.concatenate([Bu[:, :, iu], fa], axis=2)
    rows = sorted({SIGNALS.index(METRICS[m][0]) for m in metrics if METRICS[m][1] != "wk_rms"})
    Cs = _signal_rows(model, rows, (C, D, e0), iu, nxi - nx)  # over [xi; w]
    W = np.concatenate([U, np.ones((U.shape[0], 1))], axis=1)  # (nt, nw)
    # start: static equilibrium on the road heights at t = 0 (rates held at 0, as the statics)
    w0 = W[0].copy()
    w0[2:4] = 0.0
    x0 = -np.einsum("vij,vj->vi", np.linalg.pinv(A), np.einsum("vij,j->vi", Ba[:, :nx], w0))
    xi = np.concatenate([x0, np.zeros((n, nxi - nx))], axis=1)
    dt = man.dt
    na = nxi + 2 * nw
    M = np.zeros((n, na, na))
    M[:, :nxi, :nxi] = Aa * dt
    M[:, :nxi, nxi : nxi + nw] = Ba * dt
    M[:, nxi : nxi + nw, nxi + nw :] = np.eye(nw) * dt
    E = batched_expm(M)
    Phi, G1, G2 = E[:, :nxi, :nxi], E[:, :nxi, nxi : nxi + nw], E[:, :nxi, nxi + nw :] / dt
    wk = any(METRICS[m][1] == "wk_rms" for m in metrics)
    if wk:
        Q = _step_quadratic_form(M, np.concatenate([cw, np.zeros(na - nxi)]), dt)
    kd = man.discard_index()
    Cx, Cw = Cs[:, :, :nxi], Cs[:, :, nxi:]
    s = np.einsum("vrj,vj->vr", Cx, xi) + Cw @ W[0]
    peak, low = np.abs(s), s.copy()
    integral = np.zeros(n)
    dW = np.diff(W, axis=0)  # the same bits as W[k + 1] - W[k], without a call per step
    eta = np.empty((n, na))  # [xi; w_k; delta_k], refilled in place per step
    for k in range(W.shape[0] - 1):
        dw = dW[k]
        if wk and k >= kd:
            eta[:, :nxi] = xi
            eta[:, nxi : nxi + nw] = W[k]
            eta[:, nxi + nw :] = dw / dt
            integral += np.einsum("vi,vij,vj->v", eta, Q, eta)
        xi = np.einsum("vij,vj->vi", Phi, xi) + G1 @ W[k] + G2 @ dw
        s = np.einsum("vrj,vj->vr", Cx, xi) + Cw @ W[k + 1]
        np.maximum(peak, np.abs(s), out=peak)
        np.minimum(low, s, out=low)
    red = {"final": s, "peak_abs": peak, "min": low}
    out = np.empty((n, len(metrics)))
    for j, m in enumerate(metrics):
        sig, how, _, _ = METRICS[m]
        if how == "wk_rms":
            out[:, j] = np.sqrt(np.maximum(integral, 0.0) / (man.duration - kd * dt))
        else:
            out[:, j] = red[how][:, rows.index(SIGNALS.index(sig))]
    return out


def evaluate(
    model: Model,
    base_params: Mapping[str, float],
    param_names: Sequence[str],
    values: np.ndarray,
    maneuver: Maneuver,
    metrics: Sequence[str],
    *,
    method: str = "auto",
    chunk: int = 250,
    block: int = 50,
    tol: float = 1e-10,
    workers: int = 2,
    progress: Callable[[int], None] | None = None,
) -> np.ndarray:
    """Metrics of many parameter variants.

    A pure function of its arguments: deterministic, each row depends only on its own values, so a
    chunked or distributed runner can split ``values`` by rows and concatenate the results.

    Parameters
    ----------
    model : Model
        Any generated model.
    base_params : mapping
        SI values of every model parameter and of the manoeuvre's input magnitudes
        (``Ft2`` N for traction, ``Fb1`` N for braking).
    param_names : sequence of str
        The varied names (model parameters or manoeuvre magnitudes), the columns of ``values``.
    values : ndarray, shape (n_variants, len(param_names))
        SI values per variant.
    maneuver : Maneuver
        From :func:`maneuver`.
    metrics : sequence of str
        Names from :data:`METRICS`.
    method : {"auto", "discrete", "integrate", "compiled"}
        The route (the module's *Routes*; :func:`route` says which one runs).
    chunk : int
        Variants per batch (memory ~ chunk * block * 50 doubles).
    block : int
        Time steps lifted per matrix product in the discrete method.
    tol : float
        CVODES tolerance of the ``integrate`` method.
    workers : int
        Threads over chunks (discrete) or in the CasADi map (integrate).
    progress : callable, optional
        Called with the number of variants finished after each chunk.

    Returns
    -------
    ndarray, shape (n_variants, len(metrics))
        Metric values (units of :data:`METRICS`); NaN for variants without a static equilibrium.
    """
    maneuver = batch(maneuver)
    values = _checked_request(model, base_params, param_names, values, maneuver, metrics, method)
    P, Am = variant_vectors(model, maneuver, base_params, param_names, values)
    # the one resolution of "auto" and the one check of "discrete", at every variant's values
    method = route(model, maneuver, metrics, method, values=_named(model, P))["route"]
    bad = no_equilibrium_mask(model, P)
    out = np.full((values.shape[0], len(metrics)), np.nan)
    good = np.flatnonzero(~bad)
    parts = [good[s : s + chunk] for s in range(0, good.size, chunk)]
    run = _chunk_runner(model, maneuver, base_params, metrics, method, (P, Am), block, tol)
    with ThreadPoolExecutor(max_workers=max(workers, 1)) as pool:
        parallel = method == "discrete" and workers > 1 and len(parts) > 1
        for idx, vals in zip(parts, (pool.map if parallel else map)(run, parts), strict=True):
            out[idx] = vals
            if progress is not None:
                progress(idx.size)
    if bad.any() and progress is not None:
        progress(int(bad.sum()))
    return out


def _checked_request(model, base_params, param_names, values, maneuver, metrics, method):
    """:func:`evaluate`'s arguments checked (one-line errors naming them); the values as floats."""
    check_metrics(metrics, maneuver)
    check_model(model, maneuver)
    check_names(model, maneuver, param_names, base_params)
    if method not in METHODS:
        raise ParameterError(f"unknown method {method!r}; choose one of: {', '.join(METHODS)}")
    values = np.asarray(values, dtype=float)
    if values.ndim != 2 or values.shape[1] != len(param_names):
        raise ParameterError(
            f"values must have shape (n_variants, {len(param_names)}), not {values.shape}"
        )
    if not np.isfinite(values).all():
        raise ParameterError("values contain NaN or inf")
    split_values(model, maneuver, base_params)  # every base value present and valid
    return values


def _chunk_runner(model, man, base, metrics, method, PA, block, tol) -> Callable:
    """``run(idx) -> (len(idx), len(metrics))``: the metrics of the variants ``idx`` (columns of
    ``PA = (P, Amag)``) by the resolved ``method``."""
    P, Am = PA
    U = None
    if man.is_road and method == "discrete":
        u = road_signals(model, man, base)(man.time())
        U = np.stack([u[k] for k in ROAD_INPUTS], axis=1)
    rows = sorted({SIGNALS.index(METRICS[m][0]) for m in metrics if METRICS[m][1] != "wk_rms"})
    where = {"final": 0, "peak_abs": 1, "min": 2}

    def run(idx: np.ndarray) -> np.ndarray:
        if method == "discrete" and man.is_road:
            return _discrete_road_chunk(model, man, P[:, idx], metrics, U)
        if method == "discrete":
            red = _discrete_chunk(model, man, P[:, idx], Am[:, idx], rows, block)
            vals = np.empty((idx.size, len(metrics)))
            for j, m in enumerate(metrics):
                r = rows.index(SIGNALS.index(METRICS[m][0]))
                vals[:, j] = red[where[METRICS[m][1]], :, r]
            return vals
        return _integrate_chunk(
            model, man, P[:, idx], Am[:, idx], metrics, tol, base, method == "compiled"
        )

    return run


_VARY = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)=([^:]+):([^:]+):([0-9]+)(?::(lin|log))?$")


@dataclass(frozen=True)
class Vary:
    """One swept parameter: ``name`` from ``lo`` to ``hi`` (SI) in ``n`` points, linear or log."""

    name: str
    lo: float
    hi: float
    n: int
    spacing: str = "lin"

    def points(self) -> np.ndarray:
        """The grid points, SI."""
        if self.spacing == "log":
            return np.geomspace(self.lo, self.hi, self.n)
        return np.linspace(self.lo, self.hi, self.n)


def parse_vary(text: str, option: str = "--vary") -> Vary:
    """Parse ``NAME=LO:HI:N[:lin|log]`` (SI values, or pint unit strings such as ``50 N/mm``).

    ``option`` names the option in the messages (``--vary``, ``ride --carpet``).

    Raises
    ------
    ParameterError
        On bad syntax, N < 1, or a value that does not convert.
    """
    m = _VARY.match(text.strip())
    if not m:
        raise ParameterError(
            f"bad {option} {text!r}; expected NAME=LO:HI:N[:lin|log], e.g. k=40e3:90e3:11"
        )
    name, lo, hi, n, spacing = m.groups()
    vals = []
    for s in (lo, hi):
        try:
            vals.append(float(s))
        except ValueError:
            from ..params import ParameterSet  # noqa: PLC0415 - only for unit strings

            try:
                vals.append(float(ParameterSet({name: s})[name]))
            except ParameterError as exc:
                raise ParameterError(f"bad {option} {text!r}: {exc}") from None
    check_values(name, vals, f"bad {option} {text[:60]!r}")  # the validation of --set
    if len(n) > 9 or int(n) < 1:
        raise ParameterError(f"bad {option} {text[:60]!r}: N must be between 1 and 999999999")
    if spacing == "log" and (vals[0] <= 0 or vals[1] <= 0):
        raise ParameterError(f"bad {option} {text!r}: log spacing needs positive bounds")
    return Vary(name, vals[0], vals[1], int(n), spacing or "lin")


def grid(varies: Sequence[Vary]) -> tuple[list[str], list[np.ndarray], np.ndarray]:
    """Full-factorial grid: names, per-name points, and the ``(n_variants, n_names)`` values."""
    names = [v.name for v in varies]
    pts = [v.points() for v in varies]
    mesh = np.meshgrid(*pts, indexing="ij")
    return names, pts, np.stack([g.ravel() for g in mesh], axis=1)


def sweep(
    model: Model,
    base_params: Mapping[str, float],
    varies: Sequence[Vary],
    maneuver: Maneuver,
    metrics: Sequence[str],
    **kwargs,
):
    """Full-factorial sweep as an :class:`xarray.Dataset`.

    Parameters
    ----------
    model, base_params, maneuver, metrics
        As for :func:`evaluate`.
    varies : sequence of Vary
        From :func:`parse_vary`; each becomes a dimension (coordinate in SI units).
    **kwargs
        Passed to :func:`evaluate` (``method``, ``chunk``, ``tol``, ``progress`` ...).

    Returns
    -------
    xarray.Dataset
        One variable per metric over the swept dimensions; attributes record the model,
        manoeuvre, method and the base values of every parameter.
    """

    if not varies:
        raise ParameterError("give at least one --vary")
    maneuver = batch(maneuver)
    names, pts, values = grid(varies)
    res = evaluate(model, base_params, names, values, maneuver, metrics, **kwargs)
    return dataset(
        model, base_params, names, pts, maneuver, metrics, res, kwargs.get("method", "auto")
    )


def describe_dataset(ds, model: Model, maneuver: Maneuver, route_record: Mapping[str, str]):
    """The one place a sweep's dataset gets its CF and provenance attributes, for every route
    (the Python API, the CLI's netCDF, the Dask store): ``units`` and ``long_name`` on every
    variable and coordinate (:func:`icsus.io.formats.describe_variables`), the ``route`` that
    computed it (``route`` and, as JSON, ``route_definition``: :func:`route`) and the
    provenance record (``Conventions``, ``history``, ``icsus_version``,
    ``maneuver_definition``: :func:`icsus.io.formats.provenance`; the CLI replaces ``history``
    with its command line and adds the parameter ``source``). In place; returns ``ds``."""
    from ..io.formats import describe_variables, provenance

    describe_variables(ds, model)
    ds.attrs["route"] = route_record["route"]
    ds.attrs["route_definition"] = json.dumps(dict(route_record), sort_keys=True)
    for key, value in provenance(maneuver=maneuver, call="icsus.sweep").items():
        ds.attrs.setdefault(key, value)
    return ds


def dataset(
    model: Model,
    base_params: Mapping[str, float],
    names: Sequence[str],
    pts: Sequence[np.ndarray],
    maneuver: Maneuver,
    metrics: Sequence[str],
    res: np.ndarray,
    method: str = "auto",
    route_record: Mapping[str, str] | None = None,
):
    """The dataset of a grid sweep from its results: the one layout of a sweep's netCDF file and
    of its Dask zarr store (:mod:`icsus.analysis.distributed` writes the store from it), with the
    attributes of :func:`describe_dataset`.

    Parameters
    ----------
    model, base_params, maneuver, metrics, method
        As for :func:`sweep`.
    route_record : mapping, optional
        The :func:`route` that computed ``res`` (default: the one ``method`` resolves to here).
    names, pts
        The swept names and their points (:func:`grid`).
    res : ndarray, shape (n_variants, len(metrics))
        Results in the grid's C order; NaN where a variant has no result.

    Returns
    -------
    xarray.Dataset
    """
    import xarray as xr

    maneuver = batch(maneuver)
    shape = tuple(len(p) for p in pts)
    data = {
        m: (names, res[:, j].reshape(shape), {"units": METRICS[m][2], "long_name": METRICS[m][3]})
        for j, m in enumerate(metrics)
    }
    coords = {
        n: (
            n,
            p,
            {
                "units": PARAMETER_SPECS[n].unit,
                "long_name": model.symbols.get(n, {}).get(
                    "description", PARAMETER_SPECS[n].description
                ),
            },
        )
        for n, p in zip(names, pts, strict=True)
    }
    p0, a0 = split_values(model, maneuver, base_params)
    attrs = {
        "model": model.name,
        "kinematics": model.kinematics,
        "wheels": model.wheels,
        "maneuver": maneuver.name,
        "duration_s": maneuver.duration,
        "n_samples": maneuver.n_samples,
        "maneuver_settings": json.dumps(maneuver.describe()["settings"], sort_keys=True),
        "discard_s": maneuver.discard_s,
        "method": method,
        "n_no_equilibrium": int(np.isnan(res[:, 0]).sum()),
        "base_parameter_names": ",".join(list(model.parameter_names) + list(maneuver.inputs)),
        "base_parameter_values": np.concatenate([p0, a0]),
    }
    if route_record is None:
        grid_values = np.stack([g.ravel() for g in np.meshgrid(*pts, indexing="ij")], axis=1)
        at = variant_parameters(model, maneuver, base_params, names, grid_values)
        route_record = route(model, maneuver, metrics, method, values=at)
    ds = xr.Dataset(data, coords=coords, attrs=attrs)
    return describe_dataset(ds, model, maneuver, route_record)


def netcdf_engine() -> str:
    """``"h5netcdf"`` (netCDF4) when h5netcdf and its h5py backend import, else ``"scipy"`` (netCDF3)."""
    try:
        import h5netcdf  # noqa: F401
        import h5py  # noqa: F401
    except ImportError:
        return "scipy"
    return "h5netcdf"


def save_dataset(ds, path: str | os.PathLike[str]) -> None:
    """Write ``ds`` as netCDF (h5netcdf engine, else scipy) atomically: temp file, then ``os.replace``.

    A dataset without provenance (``icsus_version``) gets :func:`icsus.io.formats.provenance`'s
    record (version, this process's command line) in the written file.

    The file is built in memory and written by Python (:func:`icsus.io.atomic_write_bytes`):
    HDF5 never writes to the destination's file system. Writing there directly, a full disk
    failed HDF5's flush while closing; the file stayed open inside HDF5, which retried the
    flush from h5py's ``__dealloc__`` and from its own shutdown at interpreter exit and crashed
    the process (SIGSEGV, exit 139) after the right one-line error. Now a full disk is one
    ``OSError`` of a plain write.
    """
    from ..io import atomic_write_bytes
    from ..io.formats import provenance

    if "icsus_version" not in ds.attrs:
        ds = ds.assign_attrs({**provenance(), **ds.attrs})
    data = bytes(ds.to_netcdf(engine=netcdf_engine()))  # an in-memory file image
    os.makedirs(os.path.dirname(os.path.abspath(os.fspath(path))), exist_ok=True)
    atomic_write_bytes(path, data)
