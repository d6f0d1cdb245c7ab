"""Global sensitivity analysis with SALib: Sobol indices, Morris screening, convergence in sample size."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..engine.model import Model
from ..engine.trajectory import batch, check_names
from ..errors import ParameterError
from ..extras import require
from ..inputs.maneuvers import Maneuver
from ..inputs.metrics import check_metrics

__all__ = [
    "SobolResult",
    "MorrisResult",
    "sobol",
    "morris",
    "sobol_convergence",
    "model_function",
    "ishigami",
]

Func = Callable[[np.ndarray], np.ndarray]


def _problem(bounds: Mapping[str, tuple[float, float]]) -> dict:
    if not bounds:
        raise ParameterError("give at least one parameter range")
    for n, (lo, hi) in bounds.items():
        if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
            raise ParameterError(f"range of {n} must have finite LO < HI, not {lo}:{hi}")
    return {
        "num_vars": len(bounds),
        "names": list(bounds),
        "bounds": [[float(lo), float(hi)] for lo, hi in bounds.values()],
    }


def _checked(func: Func, X: np.ndarray) -> np.ndarray:
    Y = np.asarray(func(X), dtype=float).reshape(X.shape[0])
    if not np.isfinite(Y).all():
        raise ParameterError(
            f"{int((~np.isfinite(Y)).sum())} of {Y.size} samples gave NaN/inf "
            "(e.g. no static equilibrium); narrow the ranges"
        )
    return Y


@dataclass(frozen=True)
class SobolResult:
    """First-order and total Sobol indices with their bootstrap 95 % confidence half-widths.

    Attributes
    ----------
    names : list of str
    S1, ST, S1_conf, ST_conf : dict
        ``{name: value}``.
    n_base : int
        SALib base sample size N; the model ran ``N * (d + 2)`` times.
    """

    names: list[str]
    S1: dict[str, float]
    ST: dict[str, float]
    S1_conf: dict[str, float]
    ST_conf: dict[str, float]
    n_base: int
    n_evaluations: int


def sobol(
    func: Func,
    bounds: Mapping[str, tuple[float, float]],
    n: int = 1024,
    *,
    seed: int = 0,
) -> SobolResult:
    """Sobol indices of ``func`` over independent uniform inputs, by SALib (Saltelli/Jansen).

    Parameters
    ----------
    func : callable
        ``func(X) -> Y`` for a sample matrix ``X`` of shape ``(n_samples, d)`` (columns in the
        order of ``bounds``), returning ``n_samples`` values; e.g. :func:`model_function`.
    bounds : mapping
        ``{name: (lo, hi)}`` in SI units.
    n : int
        Base sample size (a power of 2 for the Sobol' sequence).
    seed : int
        Scrambling and bootstrap seed (results are reproducible).
    """
    require("gsa", "icsus.analysis.gsa.sobol")
    from SALib.analyze import sobol as analyze
    from SALib.sample import sobol as sample

    if n < 2 or n & (n - 1):
        raise ParameterError(f"Sobol base sample size must be a power of 2, not {n}")
    prob = _problem(bounds)
    X = sample.sample(prob, n, calc_second_order=False, seed=seed)
    Y = _checked(func, X)
    res = analyze.analyze(prob, Y, calc_second_order=False, seed=seed)
    names = prob["names"]

    def d(key: str) -> dict[str, float]:
        return {k: float(v) for k, v in zip(names, res[key], strict=True)}

    return SobolResult(names, d("S1"), d("ST"), d("S1_conf"), d("ST_conf"), n, X.shape[0])


def sobol_convergence(
    func: Func,
    bounds: Mapping[str, tuple[float, float]],
    ns: Sequence[int] = (256, 512, 1024, 2048),
    *,
    seed: int = 0,
) -> list[SobolResult]:
    """:func:`sobol` at increasing base sample sizes (the estimates' convergence)."""
    return [sobol(func, bounds, n, seed=seed) for n in ns]


def convergence_table(results: Sequence[SobolResult]) -> str:
    """A text table: per N, S1 and ST (with confidence half-width) per parameter."""
    names = results[0].names
    head = f"{'N':>6} {'runs':>7}  " + "  ".join(f"{n + ' S1':>17} {n + ' ST':>17}" for n in names)
    lines = [head]
    for r in results:
        cells = "  ".join(
            f"{r.S1[n]:>8.4f}±{r.S1_conf[n]:<8.4f} {r.ST[n]:>8.4f}±{r.ST_conf[n]:<8.4f}"
            for n in names
        )
        lines.append(f"{r.n_base:>6} {r.n_evaluations:>7}  {cells}")
    return "\n".join(lines)


@dataclass(frozen=True)
class MorrisResult:
    """Morris elementary-effect screening: ``mu_star`` (mean |EE|), ``sigma`` (std of EE)."""

    names: list[str]
    mu_star: dict[str, float]
    mu_star_conf: dict[str, float]
    sigma: dict[str, float]
    n_evaluations: int


def morris(
    func: Func,
    bounds: Mapping[str, tuple[float, float]],
    trajectories: int = 20,
    *,
    levels: int = 4,
    seed: int = 0,
) -> MorrisResult:
    """Morris screening of ``func`` by SALib (``trajectories * (d + 1)`` runs).

    Parameters
    ----------
    func, bounds
        As for :func:`sobol`.
    trajectories : int
        Number of one-at-a-time trajectories.
    levels : int
        Grid levels per input.
    seed : int
    """
    require("gsa", "icsus.analysis.gsa.morris")
    from SALib.analyze import morris as analyze
    from SALib.sample import morris as sample

    prob = _problem(bounds)
    X = sample.sample(prob, trajectories, num_levels=levels, seed=seed)
    Y = _checked(func, X)
    res = analyze.analyze(prob, X, Y, num_levels=levels, seed=seed)
    names = prob["names"]

    def d(key: str) -> dict[str, float]:
        return {k: float(v) for k, v in zip(names, res[key], strict=True)}

    return MorrisResult(names, d("mu_star"), d("mu_star_conf"), d("sigma"), X.shape[0])


def model_function(
    model: Model,
    base_params: Mapping[str, float],
    names: Sequence[str],
    maneuver: Maneuver,
    metric: str,
    **evaluate_kwargs,
) -> Func:
    """``X -> metric`` through the batched evaluator :func:`icsus.analysis.sweep.evaluate`.

    Parameters
    ----------
    model, base_params, maneuver
        As for :func:`icsus.analysis.sweep.evaluate`.
    names : sequence of str
        The columns of ``X`` (model parameters or manoeuvre magnitudes).
    metric : str
        One name of :data:`icsus.analysis.sweep.METRICS`.
    **evaluate_kwargs
        Passed on (``method``, ``chunk`` ...).
    """
    from .sweep import evaluate

    maneuver = batch(maneuver)
    check_metrics([metric], maneuver)
    check_names(model, maneuver, names, base_params)

    def f(X: np.ndarray) -> np.ndarray:
        return evaluate(model, base_params, names, X, maneuver, [metric], **evaluate_kwargs)[:, 0]

    return f


def ishigami(X: np.ndarray, a: float = 7.0, b: float = 0.1) -> np.ndarray:
    """The Ishigami function ``sin x1 + a sin^2 x2 + b x3^4 sin x1`` (inputs on [-pi, pi])."""
    X = np.asarray(X, dtype=float)
    return np.sin(X[:, 0]) + a * np.sin(X[:, 1]) ** 2 + b * X[:, 2] ** 4 * np.sin(X[:, 0])
