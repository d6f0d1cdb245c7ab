"""Compiled batched route of the sweeps: Dormand-Prince 5(4) on a fixed schedule, in C, per variant.

For a force manoeuvre (traction step, braking ramp) on a model that is not affine (the exact
kinematics), one trajectory function ``traj(p, a, x0) -> (S, err)`` is built from CasADi
expressions: explicit Dormand-Prince 5(4) steps with their 4th-order dense output at the
samples of the manoeuvre's time grid, the signals of the requested metrics at every sample,
and the largest scaled local error estimate of the run. It is written to C by CasADi's
``CodeGenerator``, compiled once with ``cc`` into the user cache folder
(:func:`icsus.engine.compiled.cache_dir`, named by a digest of the generated model's file, the
schedule, the generated C source, CasADi's version and the compiler) and loaded with
``casadi.external``; the variants are mapped over threads.

**Step schedule and error control.** The steps are chosen once per sweep, on the sweep's base
parameter set, by the usual embedded-error controller at a tenth of the tolerance, and rounded
to the grid: a step covers 1, 2, 3, 4, 6, 8, 12, ... sample intervals, or one interval split
into a power-of-two number of substeps, and never crosses an input breakpoint (the end of a
ramp); the longest step keeps variants up to about 1.5 times as stiff as the base inside DOPRI5's
stability region. When the base set itself misses the tolerance in some interval even in 64
substeps (a stop or damper kink too sharp for explicit steps at this tolerance), the route does
not run at all and every variant goes to CVODES. Otherwise every variant runs that schedule and
reports its own largest local error estimate; a variant whose estimate exceeds the tolerance
runs again with every step halved, up to three times, and if it still fails it is not accepted
(the caller integrates it with CVODES, which at the same tolerance is the less accurate route,
so a variant is not sent there sooner). Because the schedule depends only on the base set and
every variant is computed and judged by itself, a variant's result does not depend on which
other variants share its batch: results are the same bits whatever the chunking
(``tests/test_compiled_sweep.py``).

**Constants compiled in.** A parameter at 0 or 1 in the base set and in every variant of the
batch (an element the set leaves out: no end stops, no progressive rate, no blow-off) is written
into the library as that constant, and CasADi drops the products by 0 and 1 and the sums with
0 as it builds the expressions: on the linear idealization of ``sport`` the exact hybrid
model's right-hand side goes from 413 to 245 operations. ``x * 0 -> 0`` and ``x * 1 -> x`` are
what the general library computes at run time, up to the sign of a zero, so the folded library
gives the same bits (``tests/test_compiled_sweep.py``); each pattern of folded parameters is its
own library in the cache.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from functools import lru_cache

import casadi as ca
import numpy as np

from ..inputs.maneuvers import Maneuver
from ..inputs.metrics import METRICS, SIGNALS
from .compiled import compiler, load_library, model_fingerprint
from .model import Model
from .statics import start_state
from .trajectory import force_inputs, signal_rows

__all__ = ["applies", "schedule", "batch_signals", "ROUTE_VERSION"]

#: Part of every cache key (with the generated C source itself).
ROUTE_VERSION = "dopri5-schedule-2"

# Dormand-Prince 5(4) (Hairer, Norsett, Wanner, Solving ODEs I, Table 5.2) and the dense
# output of Hairer's DOPRI5 code (contd5).
_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
_A = (
    (),
    (1 / 5,),
    (3 / 40, 9 / 40),
    (44 / 45, -56 / 15, 32 / 9),
    (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
    (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
    (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84),
)
_E = (71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40)
_D = (
    -12715105075 / 11282082432,
    0.0,
    87487479700 / 32700410799,
    -10690763975 / 1880347072,
    701980252875 / 199316789632,
    -1453857185 / 822651844,
    69997945 / 29380423,
)

_SAFETY = 0.1  # the schedule is designed at this fraction of the tolerance
_MAX_M = 256  # longest step, in sample intervals
#: Largest step times the base variant's spectral radius: DOPRI5's stability region reaches
#: about 3.3 on the negative real axis, so variants up to about 1.5 times as stiff stay stable
_STABLE = 2.0
_MAX_SUB = 64  # most substeps in one interval
_BLOCK = 32  # variants per mapped call (CasADi's map set-up grows faster than its size)
_LEVELS = 4  # the schedule, then halved steps up to three times, before CVODES takes over
_WARNED: list[bool] = []
#: Values a parameter held by every variant is compiled in as (see the module docstring).
_FOLDED_VALUES = (0.0, 1.0)

Fold = tuple[tuple[int, float], ...]


def folded(P: np.ndarray, p_base: np.ndarray) -> Fold:
    """``((index, value), ...)``: the parameters at 0 or 1 in ``p_base`` and in every column of
    ``P`` (parameters x variants), compiled in as constants."""
    P, pb = np.asarray(P, dtype=float), np.asarray(p_base, dtype=float)
    return tuple(
        (i, float(v)) for i, v in enumerate(pb) if v in _FOLDED_VALUES and bool((P[i] == v).all())
    )


def _with_constants(p, fold: Fold):
    """The parameter vector ``p`` with the folded entries replaced by their constants."""
    if not fold:
        return p
    const = dict(fold)
    return ca.vertcat(*[const[i] if i in const else p[i] for i in range(p.shape[0])])


def applies(model: Model, man: Maneuver, metrics: Sequence[str], warn: bool = True) -> bool:
    """True when the compiled route can run this sweep: a force manoeuvre whose breakpoints lie
    on its time grid, metrics on the signals, and a C compiler (else, with ``warn``, one warning
    line, once)."""
    if man.is_road or not man.inputs or any(METRICS[m][1] == "wk_rms" for m in metrics):
        return False
    for b in man.breakpoints():
        k = b / man.dt
        if abs(k - round(k)) > 1e-9:
            return False
    if compiler() is None:
        if warn and not _WARNED:
            _WARNED.append(True)
            print(
                "icsus: warning: no C compiler (cc or $CC) found; exact-kinematics sweeps use "
                "CVODES (slower)",
                file=sys.stderr,
            )
        return False
    return True


def _u_of(model: Model, iu: tuple[int, ...], a, w):
    """The model's input vector: magnitudes ``a`` times the shapes ``w`` on the driven inputs."""
    return force_inputs(model, [model.input_names[i] for i in iu], a, w)


@lru_cache(maxsize=16)
def _step(model: Model, iu: tuple[int, ...], fold: Fold = ()) -> ca.Function:
    """One Dormand-Prince step ``(x, k1, W, p, a, h, tol) -> (x_next, k7, err, r2, r3, r4, r5)``.

    ``W`` holds the input shapes at the 7 stage times; ``err`` is the largest local error
    estimate scaled by ``tol * (1 + |x|)``; ``r2..r5`` are the dense-output coefficients. The
    parameters in ``fold`` are the constants they hold (:func:`folded`).
    """
    nx, ni = model.nx, len(iu)
    x, k1 = ca.SX.sym("x", nx), ca.SX.sym("k1", nx)
    W, p, a = ca.SX.sym("W", ni, 7), ca.SX.sym("p", model.np), ca.SX.sym("a", ni)
    h, tol = ca.SX.sym("h"), ca.SX.sym("tol")
    pc = _with_constants(p, fold)

    def comb(coef, K):
        return h * sum((c * K[j] for j, c in enumerate(coef) if c), ca.SX.zeros(nx))

    K = [k1]
    for i in range(1, 7):
        K.append(model.ode(x + comb(_A[i], K), _u_of(model, iu, a, W[:, i]), pc))
    x_new = x + comb(_A[6], K)
    e = comb(_E, K)
    err = ca.mmax(ca.fabs(e) / (tol * (1.0 + ca.fmax(ca.fabs(x), ca.fabs(x_new)))))
    r2 = x_new - x
    r3 = h * K[0] - r2
    r4 = r2 - h * K[6] - r3
    r5 = comb(_D, K)
    return ca.Function("icsus_dopri5", [x, k1, W, p, a, h, tol], [x_new, K[6], err, r2, r3, r4, r5])


@lru_cache(maxsize=16)
def _signals(
    model: Model, iu: tuple[int, ...], rows: tuple[int, ...], fold: Fold = ()
) -> ca.Function:
    """``sig(x, w, p, a)``: all :data:`SIGNALS` at one sample (input shapes ``w``), computed for
    the rows in ``rows`` and NaN for the others (the metrics asked for do not read them)."""
    x, w = ca.SX.sym("x", model.nx), ca.SX.sym("w", len(iu))
    p, a = ca.SX.sym("p", model.np), ca.SX.sym("a", len(iu))
    u = _u_of(model, iu, a, w)
    col = signal_rows(model, x, model.outputs(x, u, _with_constants(p, fold)), rows)
    return ca.Function("icsus_signals", [x, w, p, a], [ca.vertcat(*col)])


@lru_cache(maxsize=64)
def _block(model: Model, iu: tuple[int, ...], rows: tuple[int, ...], m: int, n: int,
           dt: float, fold: Fold = ()) -> ca.Function:  # fmt: skip
    """One scheduled step: ``n`` substeps of ``dt/n`` when ``m == 1``, else one step of ``m*dt``
    with dense output at the ``m`` samples it covers.

    ``block(x, k1, W, Ws, p, a, tol) -> (x_next, k1_next, S, err)``: ``W`` are the input shapes
    at the stage times (``ni x 7n``), ``Ws`` at the samples covered (``ni x m``), ``S`` the
    signal rows at those samples, ``err`` the largest scaled local error estimate.
    """
    nx, ni = model.nx, len(iu)
    x, k1 = ca.MX.sym("x", nx), ca.MX.sym("k1", nx)
    W, Ws = ca.MX.sym("W", ni, 7 * n), ca.MX.sym("Ws", ni, m)
    p, a, tol = ca.MX.sym("p", model.np), ca.MX.sym("a", ni), ca.MX.sym("tol")
    step = _step(model, iu, fold)
    if m == 1:
        acc = step.mapaccum(f"icsus_sub{n}", n, [0, 1], [0, 1])
        xs, ks, er, *_ = acc(x, k1, W, p, a, dt / n, tol)  # W sliced 7 columns per substep
        x_next, k_next, err = xs[:, -1], ks[:, -1], ca.mmax(er)
        X = x_next
    else:
        x_next, k_next, err, r2, r3, r4, r5 = step(x, k1, W, p, a, m * dt, tol)
        th = np.arange(1, m + 1) / m
        c = [th, th * (1 - th), th**2 * (1 - th), th**2 * (1 - th) ** 2]
        X = ca.repmat(x, 1, m) + ca.mtimes(ca.horzcat(r2, r3, r4, r5), ca.DM(np.vstack(c)))
        X = ca.horzcat(X[:, : m - 1], x_next)  # the last sample is the step's end exactly
    S = _signals(model, iu, rows, fold).map(m)(X, Ws, p, a)
    return ca.Function(
        f"icsus_block_m{m}_n{n}",
        [x, k1, W, Ws, p, a, tol],
        [x_next, k_next, S, err],
        ["x", "k1", "W", "Ws", "p", "a", "tol"],
        ["x_next", "k1_next", "S", "err"],
    )


def _stage_shapes(man: Maneuver, t0: float, m: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Input shapes (``Maneuver.shape``) at the stage times and at the covered samples."""
    dt = man.dt
    hs = dt * m if m > 1 else dt / n
    ts = [t0 + s * hs + c * hs for s in range(n) for c in _C]
    tsamp = t0 + dt * np.arange(1, m + 1)
    return man.shape(np.array(ts)).T, man.shape(tsamp).T


def schedule(
    model: Model, man: Maneuver, p_base: np.ndarray, a_base: np.ndarray, tol: float
) -> tuple[tuple[int, int], ...]:
    """The step schedule ``((m, n), ...)`` chosen on the base variant (see the module docstring).

    ``m > 1``: one step over ``m`` sample intervals; ``m == 1``: one interval in ``n`` substeps
    (``n == 1``: one step over one interval).
    """
    return _design(model, man, p_base, a_base, tol)[0]


def _design(
    model: Model, man: Maneuver, p_base: np.ndarray, a_base: np.ndarray, tol: float
) -> tuple[tuple[tuple[int, int], ...], bool]:
    """``(schedule, met)``: the schedule, and whether the base variant meets ``tol`` on it (False
    when an interval misses ``tol`` itself, not only the design margin :data:`_SAFETY`, even in
    :data:`_MAX_SUB` substeps)."""
    iu = tuple(model.input_names.index(s) for s in man.inputs)
    x = start_state(model, np.asarray(p_base, dtype=float))[0]
    u0 = np.zeros(model.nu)
    u0[list(iu)] = a_base * man.shape(np.array([0.0]))[0]
    k1 = np.array(model.ode(x, u0, p_base)).ravel()
    # explicit steps stay inside the stability region for variants up to twice as stiff
    xs = ca.SX.sym("x", model.nx)
    jac = np.array(ca.Function("j", [xs], [ca.jacobian(model.ode(xs, u0, p_base), xs)])(x))
    rho = float(np.abs(np.linalg.eigvals(jac)).max())
    m_cap = max(1, min(_MAX_M, int(_STABLE / (rho * man.dt)) if rho > 0 else _MAX_M))
    nint = man.n_samples - 1
    bps = sorted({int(round(b / man.dt)) for b in man.breakpoints()} | {nint})
    steps: list[tuple[int, int]] = []
    k, h_opt = 0, man.dt
    design = _SAFETY * tol
    met = True
    while k < nint:
        nxt = next(b for b in bps if b > k)
        if h_opt >= man.dt:
            m, n = _round_steps(min(h_opt / man.dt, nxt - k, m_cap)), 1
        else:
            m, n = 1, min(_MAX_SUB, 2 ** int(math.ceil(math.log2(man.dt / h_opt))))
        blk = _block(model, iu, (0,), m, n, man.dt)
        W, Ws = _stage_shapes(man, k * man.dt, m, n)
        xn, kn, _, e = blk(x, k1, W, Ws, p_base, a_base, design)
        e = float(e)
        h = man.dt * m if m > 1 else man.dt / n
        if e <= 1.0 or (m == 1 and n == _MAX_SUB):
            met &= e <= 1.0 / _SAFETY  # e is scaled by the design tolerance
            steps.append((m, n))
            x, k1, k = np.array(xn).ravel(), np.array(kn).ravel(), k + m
            h_opt = h * min(4.0, max(0.2, 0.9 * max(e, 1e-12) ** -0.2))
        else:
            h_opt = h * max(0.2, 0.9 * e**-0.2)
    return tuple(steps), met


def _round_steps(m: float) -> int:
    """The largest of 1, 2, 3, 4, 6, 8, 12, ... (2**k or 3 * 2**k) not above ``m`` (>= 1)."""
    k = int(math.floor(math.log2(m)))
    return 3 * 2 ** (k - 1) if k >= 1 and 3 * 2 ** (k - 1) <= m else 2**k


def _runs(steps: Sequence[tuple[int, int]]) -> list[tuple[int, int, int]]:
    """Consecutive equal steps grouped: ``[(m, n, count), ...]``."""
    runs: list[list[int]] = []
    for m, n in steps:
        if runs and runs[-1][:2] == [m, n]:
            runs[-1][2] += 1
        else:
            runs.append([m, n, 1])
    return [tuple(r) for r in runs]


def _trajectory(
    model: Model,
    man: Maneuver,
    rows: tuple[int, ...],
    steps: tuple[tuple[int, int], ...],
    fold: Fold = (),
) -> ca.Function:
    """``traj(p, a, x0, tol) -> (S, err)`` over the whole grid, as one CasADi function (the
    parameters in ``fold`` compiled in as their constants)."""
    ni = len(man.inputs)
    iu = tuple(model.input_names.index(s) for s in man.inputs)
    P = ca.MX.sym("p", model.np)
    A = ca.MX.sym("a", ni)
    X0 = ca.MX.sym("x0", model.nx)
    tol = ca.MX.sym("tol")
    w0 = man.shape(np.array([0.0])).T
    u0 = [ca.MX(0)] * model.nu
    for j, i in enumerate(iu):
        u0[i] = A[j] * float(w0[j, 0])
    x, k1 = X0, model.ode(X0, ca.vertcat(*u0), _with_constants(P, fold))
    S, errs = [_signals(model, iu, rows, fold)(X0, ca.DM(w0), P, A)], []
    k = 0
    for m, n, count in _runs(steps):
        blk = _block(model, iu, rows, m, n, man.dt, fold)
        Ws, Wss = [], []
        for q in range(count):
            W, Wsq = _stage_shapes(man, (k + q * m) * man.dt, m, n)
            Ws.append(W)
            Wss.append(Wsq)
        acc = blk.mapaccum(f"run{len(errs)}", count, [0, 1], [0, 1])
        xs, ks, Sr, er = acc(x, k1, ca.DM(np.hstack(Ws)), ca.DM(np.hstack(Wss)), P, A, tol)
        x, k1 = xs[:, -1], ks[:, -1]
        S.append(Sr)
        errs.append(ca.mmax(er))
        k += m * count
    err = errs[0]
    for e in errs[1:]:
        err = ca.fmax(err, e)
    return ca.Function(
        "icsus_traj", [P, A, X0, tol], [ca.horzcat(*S), err], ["p", "a", "x0", "tol"], ["S", "err"]
    )


_LOADED: dict[tuple, ca.Function] = {}


def _compiled(
    model: Model, man: Maneuver, rows: tuple[int, ...], steps, fold: Fold = ()
) -> ca.Function:
    """The compiled ``traj`` of this model, manoeuvre grid, signal rows, schedule and folded
    parameters (loaded once)."""
    key = (
        ROUTE_VERSION,
        model_fingerprint(model),
        model.name,
        model.kinematics,
        model.wheels,
        man.key(),
        rows,
        steps,
        *((("folded", fold),) if fold else ()),
    )
    if key not in _LOADED:
        if len(_LOADED) > 8:
            _LOADED.clear()
        traj = _trajectory(model, man, rows, steps, fold)
        _LOADED[key] = load_library([traj], repr(key), "icsus_traj")  # verified, or rebuilt
    return _LOADED[key]


_MAPPED: dict[tuple[int, int, int], tuple[ca.Function, ca.Function]] = {}


def _mapped(f: ca.Function, n: int, workers: int) -> ca.Function:
    """``f`` mapped over ``n`` variants on ``workers`` threads (built once per loaded ``f``)."""
    key = (id(f), n, workers)  # f stays alive in _LOADED; a new load gets a new id
    if key not in _MAPPED:
        if len(_MAPPED) > 32:
            _MAPPED.clear()
        _MAPPED[key] = (f.map(n, "thread", workers) if workers > 1 else f.map(n, "serial"), f)
    return _MAPPED[key][0]


_SCHEDULES: dict[tuple, tuple[tuple[tuple[int, int], ...], bool]] = {}


def _schedule_cached(model: Model, man: Maneuver, p: np.ndarray, a: np.ndarray, tol: float):
    """:func:`_design`, computed once per model, manoeuvre, base values and tolerance."""
    key = (model, man.key(), p.tobytes(), a.tobytes(), float(tol))
    if key not in _SCHEDULES:
        if len(_SCHEDULES) > 32:
            _SCHEDULES.clear()
        _SCHEDULES[key] = _design(model, man, p, a, tol)
    return _SCHEDULES[key]


def batch_signals(
    model: Model,
    man: Maneuver,
    metrics: Sequence[str],
    P: np.ndarray,
    Amag: np.ndarray,
    X0: np.ndarray,
    *,
    tol: float,
    p_base: np.ndarray,
    a_base: np.ndarray,
    workers: int = 2,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Signals of many variants by the compiled route, or None when it does not apply.

    Parameters
    ----------
    model, man, metrics
        As for :func:`icsus.analysis.sweep.evaluate`.
    P, Amag, X0 : ndarray
        Per variant (columns): model parameters, manoeuvre magnitudes, start state.
    tol : float
        Local error tolerance (absolute and relative, SI), as CVODES's.
    p_base, a_base : ndarray
        The sweep's base parameters and magnitudes: they fix the step schedule.
    workers : int
        Threads over the variants.

    Returns
    -------
    (S, ok) : (ndarray (n_variants, len(SIGNALS), n_samples), ndarray of bool) or None
        The :data:`icsus.inputs.metrics.SIGNALS` on the grid (NaN in the rows ``metrics`` do not
        read); ``ok`` is False for a variant whose local
        error estimate exceeded ``tol`` even with the steps halved three times, or every
        variant when the base set misses ``tol`` on the finest schedule (their signals must be
        computed by another route).

    Raises
    ------
    CompileError
        When the compiler fails (a broken compiler, not a missing one).
    """
    if not applies(model, man, metrics):
        return None
    rows = tuple(sorted({SIGNALS.index(METRICS[m][0]) for m in metrics}))
    pb, ab = np.asarray(p_base, float), np.asarray(a_base, float)
    steps, met = _schedule_cached(model, man, pb, ab, tol)
    if not met:  # the base set itself cannot meet tol on any schedule: every variant to CVODES
        shape = (P.shape[1], len(SIGNALS), man.n_samples)
        return np.full(shape, np.nan), np.zeros(P.shape[1], dtype=bool)
    fold = folded(P, pb)
    f = _compiled(model, man, rows, steps, fold)
    S, err = _call(f, [P, Amag, X0], tol, man, len(SIGNALS), workers)
    ok = err <= 1.0
    todo = np.flatnonzero(~ok)
    for level in range(1, _LEVELS):  # variants the schedule does not satisfy: twice the steps
        if not todo.size:
            break
        f = _compiled(model, man, rows, _refined(steps, level), fold)
        args = [P[:, todo], Amag[:, todo], X0[:, todo]]
        S[todo], err = _call(f, args, tol, man, len(SIGNALS), workers)
        ok[todo] = err <= 1.0
        todo = todo[err > 1.0]
    return S.transpose(0, 2, 1), ok  # a view (n, SIGNALS, n_samples): no copy


def _call(f: ca.Function, args, tol: float, man: Maneuver, nrows: int, workers: int):
    """Evaluate ``traj`` for the columns of ``args`` in blocks of :data:`_BLOCK` variants mapped
    over threads, through FunctionBuffers: numpy memory in and out, no DM conversions."""
    n = args[0].shape[1]
    ins = [np.ascontiguousarray(v.T, dtype=float) for v in args]  # rows = variants
    S = np.empty((n, man.n_samples, nrows))  # each block's result is column-major (rows, ns * b)
    err = np.empty(n)
    tols = np.full(n, float(tol))
    for i in range(0, n, _BLOCK):
        j = min(n, i + _BLOCK)
        buf, call = _mapped(f, j - i, workers).buffer()
        for k, v in enumerate([*ins, tols]):
            buf.set_arg(k, memoryview(v[i:j]))
        buf.set_res(0, memoryview(S[i:j]))
        buf.set_res(1, memoryview(err[i:j]))
        call()
    return S, err


def _refined(steps: tuple[tuple[int, int], ...], level: int) -> tuple[tuple[int, int], ...]:
    """The schedule with every step halved ``level`` times (same grid, same breakpoints)."""
    for _ in range(level):
        out: list[tuple[int, int]] = []
        for m, n in steps:
            out += [(m // 2, 1), (m - m // 2, 1)] if m > 1 else [(1, 2 * n)]
        steps = tuple(out)
    return steps
