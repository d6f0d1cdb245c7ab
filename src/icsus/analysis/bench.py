"""``make bench``: every route at the loosest tolerance that meets 1e-6, naive included."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from ..engine.model import model as _model
from ..engine.trajectory import batch, variant_vectors
from ..inputs.maneuvers import maneuver
from ..inputs.metrics import SIGNALS, metric_values
from ..params import builtin, linear_idealization
from .sweep import evaluate

__all__ = [
    "naive_route",
    "loosest_tolerance",
    "blas_state",
    "blas_unset_environment",
    "linear_walls",
    "main",
]

BENCH_METRICS = ("peak_abs_theta", "min_R1", "final_y")
VARIED = {"interconnected": ("k", "c", "I", "H"), "hybrid": ("k1", "k2", "c1", "c2")}
#: The accuracy every route must meet: largest relative difference on the bench's metrics from
#: CVODES at 1e-12.
TARGET = 1e-6
#: Tolerances tried, loosest first.
TOLERANCES = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)
#: Settings some machines export for older OpenBLAS builds (which crash or compute wrong results
#: on some processors without them); they pick a slower kernel of a current numpy's OpenBLAS.
#: The bench reports them and, when set, measures the linear sweep again in a child process
#: with both unset (never changed for this process, the tests or CI).
BLAS_VARIABLES = ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")


def _derivation():
    """The repository's ``derivation`` package (benchmark only: the route a user would write)."""
    root = Path(__file__).resolve().parents[3]
    if str(root) not in sys.path:
        sys.path.insert(0, str(root))
    from derivation import generate  # noqa: PLC0415

    return generate


def naive_route(name: str, kinematics: str = "linear", rtol: float = 1e-11):
    """``run(p_map, man) -> metrics``: sympy.lambdify of the derived equations + solve_ivp (DOP853)
    at relative tolerance ``rtol`` (absolute ``rtol * 1e-3``)."""
    import sympy as sp
    from scipy.integrate import solve_ivp

    spec = _derivation().REGISTRY[(name, kinematics, "rigid")]()
    args = (*spec.states, *spec.inputs, *spec.parameters)
    f = sp.lambdify(args, list(spec.xdot), "numpy")
    out_exprs = [spec.outputs[s] for s in SIGNALS if s in spec.outputs]
    h = sp.lambdify(args, out_exprs, "numpy")
    snames = [str(s) for s in spec.states]
    unames = [str(s) for s in spec.inputs]
    pnames = [str(s) for s in spec.parameters]

    def run(pm: dict, man) -> np.ndarray:
        pv = [pm[n] for n in pnames]
        mags = {n: pm[n] for n in man.inputs}

        def u_at(t):
            sh = man.shape(np.atleast_1d(t))
            return [
                mags[n] * sh[..., man.inputs.index(n)] if n in mags else 0.0 * sh[..., 0]
                for n in unames
            ]

        def rhs(t, x):
            return f(*x, *[float(v[0]) for v in u_at(t)], *pv)

        t = man.time()
        sol = solve_ivp(
            rhs,
            (0.0, man.duration),
            np.zeros(len(snames)),
            method="DOP853",
            t_eval=t,
            rtol=rtol,
            atol=rtol * 1e-3,
            first_step=1e-4,
        )
        X = sol.y
        U = u_at(t)
        outs = h(*X, *U, *pv)
        sig = []
        for s in SIGNALS:
            if s in snames:
                sig.append(X[snames.index(s)])
            else:
                sig.append(np.broadcast_to(outs[out_exprs.index(spec.outputs[s])], t.shape))
        return metric_values(np.array(sig), BENCH_METRICS)

    return run


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-12)))


def loosest_tolerance(
    run: Callable[[float], np.ndarray], ref: np.ndarray, tolerances: Sequence[float] = TOLERANCES
) -> tuple[float, float]:
    """``(tol, err)``: the loosest tolerance whose results ``run(tol)`` are within :data:`TARGET`
    of ``ref`` (relative), and that difference. Raises RuntimeError when none is."""
    for tol in tolerances:
        with np.errstate(all="ignore"):
            err = _rel(run(tol), ref)
        if err <= TARGET:
            return tol, err
    raise RuntimeError(f"no tolerance in {tolerances} meets {TARGET:g}")


def _timed(fn: Callable[[], np.ndarray]) -> tuple[np.ndarray, float]:
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def variant_params(name: str, kinematics: str, ps, names, vals, man) -> list[dict[str, float]]:
    """Each variant's whole parameter mapping (with the manoeuvre's magnitudes) as every batch
    route builds it (:func:`icsus.engine.trajectory.variant_vectors`): the set's derived defaults
    follow the varied values (``c1_rebound`` follows ``c1`` in the linear idealization), which
    overriding the varied keys alone would not do."""
    m, bm = _model(name, kinematics=kinematics), batch(man)
    P, A = variant_vectors(m, bm, ps, names, np.asarray(vals, dtype=float))
    return [
        dict(zip(m.parameter_names, P[:, j], strict=True))
        | dict(zip(bm.inputs, A[:, j], strict=True))
        for j in range(P.shape[1])
    ]


def _naive(
    name: str, kinematics: str, ps, names, vals, ref, man, n: int
) -> tuple[float, float, float]:
    """Route (a) at its loosest adequate tolerance: ``(rtol, s per variant, err)``."""
    pms = variant_params(name, kinematics, ps, names, vals[:n], man)

    def run(rtol: float) -> np.ndarray:
        f = naive_route(name, kinematics, rtol)
        return np.array([f(pm, man) for pm in pms])

    rtol, _ = loosest_tolerance(run, ref[:n], TOLERANCES[:-1])
    f = naive_route(name, kinematics, rtol)
    out, wall = _timed(lambda: np.array([f(pm, man) for pm in pms]))
    return rtol, wall / n, _rel(out, ref[:n])


def _row(label: str, s_per_variant: float, naive_s: float, err: float, tol: str) -> None:
    unit, scale = ("ms", 1e3) if s_per_variant >= 1e-3 else ("us", 1e6)
    print(
        f"  {label:<34s} {s_per_variant * scale:9.2f} {unit}/variant  speedup "
        f"{naive_s / s_per_variant:8.1f}x  max rel. diff {err:.1e}  tolerance {tol}"
    )


def blas_state() -> dict:
    """The BLAS settings of this process: :data:`BLAS_VARIABLES` (None when unset) and the
    kernels the loaded BLAS libraries run (threadpoolctl: library, core type, threads)."""
    try:
        from threadpoolctl import threadpool_info  # noqa: PLC0415 - the bench extra
    except ImportError:
        kernels = ["threadpoolctl not installed (pip install icsus[bench])"]
    else:
        kernels = [
            f"{i.get('internal_api')} {i.get('version')} {i.get('architecture')}, "
            f"{i.get('num_threads')} threads"
            for i in threadpool_info()
            if i.get("user_api") == "blas"
        ]
    return {"variables": {k: os.environ.get(k) for k in BLAS_VARIABLES}, "kernels": kernels}


def _linear_variants(ps, name: str) -> tuple[tuple[str, ...], np.ndarray]:
    """The bench's 10,000 variants of a linear model: its varied names by +-20 %, seeded."""
    names = VARIED[name]
    base = np.array([ps[n] for n in names])
    return names, base * np.random.default_rng(2015).uniform(0.8, 1.2, (10000, len(names)))


def linear_walls(ps, man) -> dict[str, float]:
    """Wall time of the batched exact discretization of 10,000 variants per linear model, s
    (after a warm-up that builds the CasADi functions), on the linear idealization of ``ps``
    (:func:`icsus.params.linear_idealization`: the discrete route needs it, and refuses a set
    with stops or asymmetric dampers)."""
    ps = linear_idealization(ps)
    walls = {}
    for name in VARIED:
        m = _model(name)
        names, vals = _linear_variants(ps, name)

        def run(m=m, n=names, v=vals):
            return evaluate(m, ps, n, v, man, BENCH_METRICS, method="discrete")

        evaluate(m, ps, names, vals[:10], man, BENCH_METRICS)  # warm-up: CasADi functions built
        walls[name] = _timed(run)[1]
    return walls


def blas_unset_environment(environ=None) -> dict[str, str] | None:
    """A copy of ``environ`` (default this process's) without :data:`BLAS_VARIABLES`, or None
    when neither is set (this process then already runs without them)."""
    environ = os.environ if environ is None else environ
    if not any(k in environ for k in BLAS_VARIABLES):
        return None
    return {k: v for k, v in environ.items() if k not in BLAS_VARIABLES}


def _linear_without_blas_settings() -> dict | None:
    """:func:`linear_walls` in a child process with :data:`BLAS_VARIABLES` unset (None when
    none is set here): ``{"walls": ..., "blas": blas_state()}`` of the child."""
    env = blas_unset_environment()
    if env is None:
        return None
    out = subprocess.run(
        [sys.executable, "-m", "icsus.analysis.bench", "--linear-only"],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def _linear(ps, man, name: str, wall: float) -> dict:
    ps = linear_idealization(ps)  # the set linear_walls timed
    m = _model(name)
    names, vals = _linear_variants(ps, name)
    ref_idx = np.arange(0, 10000, 50)
    ref = evaluate(m, ps, names, vals[ref_idx], man, BENCH_METRICS, method="integrate", tol=1e-12)
    rtol, naive_s, naive_err = _naive(name, "linear", ps, names, vals[ref_idx], ref, man, 20)
    lin = evaluate(m, ps, names, vals[ref_idx], man, BENCH_METRICS)
    print(
        f"\n{name} (linear kinematics, the linear idealization of the set), "
        f"varied {', '.join(names)} by +-20 %:"
    )
    _row("(a) lambdify + solve_ivp (DOP853)", naive_s, naive_s, naive_err, f"rtol {rtol:g}")
    _row("(b) batched exact discretization", wall / 1e4, naive_s, _rel(lin, ref), "none")
    print(f"      10,000 variants in {wall:.3f} s wall")
    return {"naive_s": naive_s, "naive_rtol": rtol, "wall": wall}


def _exact(ps, man, rng) -> dict:
    """The exact-kinematics hybrid: naive, CVODES mapped and the compiled batched route.

    It runs on the linear idealization of ``ps`` (:func:`icsus.params.linear_idealization`:
    no end stops, symmetric dampers): this figure is the cost of the exact kinematics, as it was
    before the stops joined ``sport``; a kinked element law needs tolerances two decades
    tighter, and its cost is :func:`bounded`'s figure. The exact interconnected model is left
    out: on ``sport`` its pitch is statically unstable (the geometric stiffness of the static
    loads, see ``icsus modes --model interconnected --kinematics exact``), so a 20 s run grows
    like exp(3.3 t) and leaves the model's validity.
    """
    ps = linear_idealization(ps)
    m = _model("hybrid", kinematics="exact")
    names = VARIED["hybrid"]
    base = np.array([ps[n] for n in names])
    vals = base * rng.uniform(0.8, 1.2, (10000, len(names)))
    ref_idx = np.arange(0, 10000, 50)
    ref = evaluate(m, ps, names, vals[ref_idx], man, BENCH_METRICS, method="integrate", tol=1e-12)

    def route(method: str, idx) -> Callable[[float], np.ndarray]:
        return lambda tol: evaluate(
            m, ps, names, vals[idx], man, BENCH_METRICS, method=method, tol=tol
        )

    rtol, naive_s, naive_err = _naive("hybrid", "exact", ps, names, vals[ref_idx], ref, man, 10)
    print(
        "\nhybrid (exact kinematics, the linear idealization of the set), varied k1, k2, c1, c2 by +-20 %:"
    )
    _row("(a) lambdify + solve_ivp (DOP853)", naive_s, naive_s, naive_err, f"rtol {rtol:g}")
    sub = ref_idx[:40]  # tolerance search on 40 variants, then checked on all 200
    cv_tol, _ = loosest_tolerance(route("integrate", sub), ref[:40])
    route("integrate", ref_idx[:2])(cv_tol)  # warm-up: CVODES functions built
    cas, cas_wall = _timed(lambda: route("integrate", np.arange(1000))(cv_tol))
    cas_s = cas_wall / 1000
    cas_err = _rel(cas[ref_idx[ref_idx < 1000]], ref[: np.count_nonzero(ref_idx < 1000)])
    _row("(c) CVODES mapped, 1,000", cas_s, naive_s, cas_err, f"{cv_tol:g}")
    t0 = time.perf_counter()
    c_tol, _ = loosest_tolerance(route("compiled", sub), ref[:40])
    search = time.perf_counter() - t0
    per_n = {}
    for n in (100, 1000, 10000):
        out, wall = _timed(lambda n=n: route("compiled", np.arange(n))(c_tol))
        per_n[n] = wall
    c_err = _rel(out[ref_idx], ref)
    _row("(d) compiled DOPRI5 batch, 10,000", per_n[10000] / 1e4, naive_s, c_err, f"{c_tol:g}")
    print(
        "      per-variant time against variant count: "
        + ", ".join(f"{n:,}: {w / n * 1e6:.0f} us ({w:.2f} s)" for n, w in per_n.items())
    )
    print(f"      tolerance search and C build/cache load before that: {search:.1f} s")
    best = min(("compiled", per_n[10000] / 1e4), ("cvodes", cas_s), key=lambda kv: kv[1])
    print(f"      fastest exact route: {best[0]}")
    return {
        "naive_s": naive_s,
        "naive_rtol": rtol,
        "cvodes_tol": cv_tol,
        "compiled_tol": c_tol,
        "s_per_variant": best[1],
        "wall_10000": per_n[10000],
        "per_n": per_n,
    }


#: The bounded-suspension benchmark (issue "Bounded suspension"): the exact hybrid with its end
#: stops and asymmetric dampers under hard braking for 2 s, 10,000 variants of its springs,
#: compression and rebound damping and rear stop by +-20 %.
BOUNDED_VARIED = ("k1", "k2", "c1", "c2", "c1_rebound", "c2_rebound", "ktop2", "kbump1")


def bounded(ps, rng) -> dict:
    """``bounded_10000_wall_s`` and ``speedup_bounded``: the compiled batch route against the
    naive route (lambdify + solve_ivp) at the loosest tolerances within :data:`TARGET` of CVODES
    at 1e-12, on 200 reference variants."""
    man = maneuver("braking", duration=2.0, n_samples=2001)
    m = _model("hybrid", kinematics="exact")
    names = BOUNDED_VARIED
    base = np.array([ps[n] for n in names])
    vals = base * rng.uniform(0.8, 1.2, (10000, len(names)))
    ref_idx = np.arange(0, 10000, 50)
    ref = evaluate(m, ps, names, vals[ref_idx], man, BENCH_METRICS, method="integrate", tol=1e-12)

    def route(idx) -> Callable[[float], np.ndarray]:
        return lambda tol: evaluate(
            m, ps, names, vals[idx], man, BENCH_METRICS, method="compiled", tol=tol
        )

    rtol, naive_s, naive_err = _naive("hybrid", "exact", ps, names, vals[ref_idx], ref, man, 10)
    print("\nbounded hybrid (exact kinematics, end stops, asymmetric dampers), braking 2 s:")
    _row("(a) lambdify + solve_ivp (DOP853)", naive_s, naive_s, naive_err, f"rtol {rtol:g}")
    c_tol, _ = loosest_tolerance(route(ref_idx[:40]), ref[:40])
    out, wall = _timed(lambda: route(np.arange(10000))(c_tol))
    c_err = _rel(out[ref_idx], ref)
    _row("(d) compiled DOPRI5 batch, 10,000", wall / 1e4, naive_s, c_err, f"{c_tol:g}")
    return {
        "bounded_10000_wall_s": wall,
        "speedup_bounded": naive_s / (wall / 1e4),
        "bounded_naive_s_per_variant": naive_s,
        "bounded_naive_rtol": rtol,
        "bounded_compiled_tol": c_tol,
    }


def _road() -> dict:
    """A road profile of 1e6 samples: the road manoeuvre's spline fit (scipy's banded solve,
    :func:`icsus.inputs.maneuvers.profile_spline`) against CasADi's own ``interpolant`` fit, which is
    O(n^2) and timed on smaller profiles only (its time at 1e6 extrapolated by the fitted power)."""
    import casadi as ca

    from ..inputs.maneuvers import profile_spline
    from ..inputs.road import iso8608_profile

    def profile(n: int):
        return iso8608_profile("C", (n - 1) * 0.025, 0.025, seed=0)

    big = 1_000_000
    x, z = profile(big)
    _, ours = _timed(lambda: profile_spline(x, z))
    sizes, casadi_s = (25_000, 50_000, 100_000), []
    for n in sizes:
        xs, zs = profile(n)
        fit, wall = _timed(lambda xs=xs, zs=zs: ca.interpolant("road", "bspline", [xs], zs))
        casadi_s.append(wall)
    power = float(np.polyfit(np.log(sizes), np.log(casadi_s), 1)[0])
    at_big = casadi_s[-1] * (big / sizes[-1]) ** power
    probe = np.linspace(xs[0], xs[-1], 20001).reshape(1, -1)
    n_probe = probe.shape[1]
    theirs = np.array(fit.map(n_probe)(probe))
    diff = np.abs(theirs - np.array(profile_spline(xs, zs).map(n_probe)(probe)))
    print(f"\nroad profile spline fit (ISO 8608 class C, dx 0.025 m), {big:,} samples:")
    print(f"  scipy banded fit + CasADi B-spline   {ours:8.2f} s")
    print(
        "  CasADi interpolant fit               "
        + ", ".join(f"{n:,}: {w:.2f} s" for n, w in zip(sizes, casadi_s, strict=True))
        + f"; grows like n^{power:.2f}, about {at_big:.0f} s at {big:,}"
    )
    print(
        f"  largest height difference of the two fits ({sizes[-1]:,} samples): {float(diff.max()):.1e} m"
    )
    return {
        "road_fit_1e6_s": ours,
        "road_casadi_fit_power": power,
        "road_casadi_fit_1e6_s_est": at_big,
    }


def cli_start_s(repeats: int = 5) -> dict:
    """``cli_start_s``: the wall time of ``icsus --version`` in a new interpreter (imports and
    the command parser: what every command pays before it works), the least of ``repeats``."""
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "icsus", "--version"], check=True, capture_output=True
        )
        walls.append(time.perf_counter() - t0)
    print(f"\ncommand start (icsus --version, least of {repeats}): {min(walls):.2f} s")
    return {"cli_start_s": min(walls)}


def explore_update_ms(repeats: int = 7) -> dict:
    """``explore_update_ms``: one slider update of :class:`icsus.explore.Explorer` (the set
    re-validated, modes with their AD sensitivities, road FRF, spectral ride, the three
    responses, the page's tables and figures), median of ``repeats`` over k1 (k for the
    interconnected layout) on ``sport``, for each linear layout and wheel model: wall time, and
    the process's CPU time (what the wall time is on an idle core; on a loaded machine the wall
    time is larger). The figures are the slowest layout's. Target <= 100 ms on 2 cores. Empty
    when ipywidgets (the explore extra) is not installed."""
    try:
        import ipywidgets  # noqa: F401
    except ImportError:  # pragma: no cover - the explore extra
        return {}
    from ..explore import LAYOUTS, Explorer

    wall, cpu = {}, {}
    for name in LAYOUTS:
        for wheels in ("rigid", "tyred"):
            ex = Explorer(params="sport", model=name, wheels=wheels)
            key = "k" if name == "interconnected" else "k1"
            k0 = ex.params[key]
            w, c = [], []
            for i in range(repeats):
                t0, c0 = time.perf_counter(), time.process_time()
                ex.set(**{key: k0 * (1.0 + 0.01 * (i % 2 + 1))})
                w.append(time.perf_counter() - t0)
                c.append(time.process_time() - c0)
            wall[f"{name}/{wheels}"] = 1e3 * float(np.median(w))
            cpu[f"{name}/{wheels}"] = 1e3 * float(np.median(c))
    print(f"\nexplorer: one slider update (median of {repeats})   wall [ms]   CPU [ms]")
    for k in wall:
        print(f"  {k:<40} {wall[k]:8.1f} {cpu[k]:10.1f}")
    return {
        "explore_update_ms": max(wall.values()),
        "explore_update_cpu_ms": max(cpu.values()),
        "explore_update_ms_by_model": wall,
    }


def _print_blas(here: dict, unset: dict | None, walls: dict[str, float]) -> dict:
    """The BLAS lines of the report and their JSON figures."""
    given = ", ".join(f"{k}={v}" for k, v in here["variables"].items() if v is not None)
    state = f"{given} set" if given else f"{', '.join(BLAS_VARIABLES)} not set"
    print(f"BLAS: {state}; " + "; ".join(here["kernels"]))
    out = {"blas_variables": here["variables"], "blas_kernels": here["kernels"]}
    if unset is None:
        return out
    wall = float(np.mean(list(walls.values())))
    wall_unset = float(np.mean(list(unset["walls"].values())))
    print(
        f"  linear sweep, 10,000 variants: {wall:.3f} s here, {wall_unset:.3f} s with "
        f"{' and '.join(BLAS_VARIABLES)} unset (child process: {'; '.join(unset['blas']['kernels'])}); "
        f"ratio {wall / wall_unset:.2f}"
    )
    out |= {
        "linear_sweep_10000_wall_s_blas_unset": wall_unset,
        "blas_unset_kernels": unset["blas"]["kernels"],
        "blas_settings_slowdown": wall / wall_unset,
    }
    return out


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ps = builtin("sport")
    man = maneuver("traction-step", duration=20.0, n_samples=2001)
    if argv == ["--linear-only"]:  # the child of _linear_without_blas_settings
        print(json.dumps({"walls": linear_walls(ps, man), "blas": blas_state()}))
        return 0
    rng = np.random.default_rng(2015)
    print(
        f"manoeuvre: traction step, {man.duration:g} s, {man.n_samples} samples; metrics "
        f"{', '.join(BENCH_METRICS)}; every route at the loosest tolerance (of "
        f"{TOLERANCES[0]:g} ... {TOLERANCES[-1]:g}) within {TARGET:g} of CVODES at 1e-12"
    )
    walls = linear_walls(ps, man)
    blas = _print_blas(blas_state(), _linear_without_blas_settings(), walls)
    lin = {name: _linear(ps, man, name, walls[name]) for name in VARIED}
    ex = _exact(ps, man, rng)
    road = _road()
    explore = explore_update_ms()
    start = cli_start_s()
    bnd = bounded(ps, rng)
    naive_s = float(np.mean([r["naive_s"] for r in lin.values()]))
    lin_wall = float(np.mean([r["wall"] for r in lin.values()]))
    print(
        json.dumps(
            {
                "naive_s_per_variant": naive_s,
                "linear_sweep_s_per_variant": lin_wall / 1e4,
                "linear_sweep_10000_wall_s": lin_wall,
                "exact_s_per_variant": ex["s_per_variant"],
                "speedup_linear": naive_s / (lin_wall / 1e4),
                "speedup_exact": ex["naive_s"] / ex["s_per_variant"],
                "exact_10000_wall_s": ex["wall_10000"],
                "naive_rtol": ex["naive_rtol"],
                "naive_rtol_linear": {k: r["naive_rtol"] for k, r in lin.items()},
                "naive_exact_s_per_variant": ex["naive_s"],
                "cvodes_tol": ex["cvodes_tol"],
                "compiled_tol": ex["compiled_tol"],
                "exact_wall_s_by_variants": {str(k): v for k, v in ex["per_n"].items()},
                **blas,
                **road,
                **explore,
                **start,
                **bnd,
            }
        )
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
