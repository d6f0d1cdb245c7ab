"""Which reading of the thesis's equations reproduces what §5 says about Figs 4.2-4.5."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy.linalg import expm

from ..engine.model import generated_module

__all__ = [
    "ReadingRun",
    "FigureClaims",
    "figure_claims",
    "statements",
    "readings",
    "report_text",
]

DURATIONS_S = (10.0, 20.0)
SAMPLES_PER_S = 100
PLOT_LIMIT_M = 1.0  # "displacement (mm)": a heave beyond 1 m cannot be drawn on that axis


def _module():
    return generated_module("thesis_readings")


def statements() -> list[dict[str, str]]:
    """§5's sentences about Figs 4.2-4.5 with the criterion each is tested by."""
    return [
        {"key": k, "figure": f, "quote": q, "criterion": c} for k, f, q, c in _module().STATEMENTS
    ]


def readings() -> list[tuple[str, str]]:
    """(name, description) of every reading (derivation/thesis_figures.py)."""
    return [tuple(r) for r in _module().READINGS]


@dataclass
class ReadingRun:
    """One reading's response to the traction step from rest: heave y [m] and pitch theta [rad]."""

    name: str
    description: str
    t: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)
    theta: np.ndarray = field(repr=False)
    eigenvalues: np.ndarray = field(repr=False)

    def until(self, T: float) -> ReadingRun:
        """The same run cut at ``T`` [s] (the response from rest does not depend on the end)."""
        n = int(np.searchsorted(self.t, T + 1e-9))
        return ReadingRun(
            self.name, self.description, self.t[:n], self.y[:n], self.theta[:n], self.eigenvalues
        )

    def at(self, t: float) -> tuple[float, float]:
        i = int(np.searchsorted(self.t, t - 1e-9))
        return float(self.y[i]), float(self.theta[i])

    @property
    def largest_growth_rate(self) -> float:
        """max Re(s) [1/s]: positive means exponential divergence (round-off below 1e-9 is 0)."""
        rate = float(np.max(self.eigenvalues.real))
        return 0.0 if abs(rate) < 1e-9 else rate

    def first_time_beyond(self, limit_m: float) -> float | None:
        bad = ~np.isfinite(self.y) | (np.abs(self.y) > limit_m)
        return float(self.t[np.argmax(bad)]) if bad.any() else None


def _run(mod, name: str, description: str, p: np.ndarray, Ft2: float, T: float) -> ReadingRun:
    f = getattr(mod, "ode_" + name.replace("-", "_"))()
    x = ca.SX.sym("x", 4)
    u = ca.SX.sym("u", 1)
    jac = ca.Function("reading_jacobian", [x, u], [ca.jacobian(f(x, u, p), x)])
    A = np.array(jac(np.zeros(4), [0.0]))
    b = np.array(f(np.zeros(4), [Ft2], p)).ravel()  # the ODE is affine: xdot = A x + b
    n = SAMPLES_PER_S * int(round(T)) + 1
    t = np.linspace(0.0, T, n)
    aug = np.zeros((5, 5))
    aug[:4, :4], aug[:4, 4] = A, b
    step = expm(aug * (t[1] - t[0]))  # exact for a linear ODE: x_{k+1} = e^{A dt} x_k + ...
    X = np.zeros((n, 5))
    X[0, 4] = 1.0
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(1, n):
            X[k] = step @ X[k - 1]
    return ReadingRun(name, description, t, X[:, 0], X[:, 1], np.linalg.eigvals(A))


def _monotone_growth(a: np.ndarray) -> bool:
    a = np.abs(a)
    return bool(np.all(np.isfinite(a)) and np.all(np.diff(a) >= -1e-12 * np.max(a)))


def _verdicts(r10: ReadingRun, r20: ReadingRun) -> dict[str, bool]:
    y10, y20 = r10.y, r20.y
    fin10, fin20 = np.all(np.isfinite(y10)), np.all(np.isfinite(y20))
    ext10 = np.max(np.abs(y10)) if fin10 else np.inf
    # heave does not come back by 10 s: it has moved, and at 10 s is still >= half its excursion away
    not_back = bool(ext10 > 0) and (not fin10 or abs(y10[-1]) >= 0.5 * ext10)
    # tends back from negative displacement by 20 s
    tends_back = False
    if fin20 and np.min(y20) < 0:
        i = int(np.argmin(y20))
        tends_back = bool(i < len(y20) - 1 and y20[-1] - y20[i] >= 0.1 * abs(y20[i]))
    th10, th20 = r10.theta, r20.theta

    def low_then_grows(th: np.ndarray, t: np.ndarray, early: float) -> bool:
        if not _monotone_growth(th) or abs(th[-1]) == 0:
            return False
        i = int(np.searchsorted(t, early - 1e-9))
        return bool(abs(th[i]) < 0.05 * abs(th[-1]))

    verdicts = {
        "heave_not_back_10s": not_back,
        "heave_tends_back_20s": tends_back,
        "pitch_grows_10s": low_then_grows(th10, r10.t, 1.0),
        "pitch_low_then_similar_20s": low_then_grows(th20, r20.t, 2.0),
        "plotted_in_mm": r20.first_time_beyond(PLOT_LIMIT_M) is None,
    }
    return {k: bool(v) for k, v in verdicts.items()}


@dataclass
class FigureClaims:
    """Per reading: its runs, its numbers, and whether it reproduces each of §5's sentences."""

    statements: list[dict[str, str]]
    runs: dict[str, tuple[ReadingRun, ReadingRun]] = field(repr=False)
    verdicts: dict[str, dict[str, bool]]
    Ft2: float

    def numbers(self) -> dict[str, dict[str, float | None]]:
        out = {}
        for name, (r10, r20) in self.runs.items():
            y10, th10 = r10.at(10.0)
            y20, th20 = r20.at(20.0)
            out[name] = {
                "growth_rate_1_per_s": r20.largest_growth_rate,
                "y_10s_mm": y10 * 1e3 if np.isfinite(y10) else None,
                "y_20s_mm": y20 * 1e3 if np.isfinite(y20) else None,
                "theta_10s_deg": float(np.degrees(th10)) if np.isfinite(th10) else None,
                "theta_20s_deg": float(np.degrees(th20)) if np.isfinite(th20) else None,
                "beyond_1m_at_s": r20.first_time_beyond(PLOT_LIMIT_M),
            }
        return out

    def reproducing(self, key: str) -> list[str]:
        """The readings that reproduce statement ``key``."""
        return [name for name, v in self.verdicts.items() if v[key]]

    def to_dict(self) -> dict:
        return {
            "Ft2_N": self.Ft2,
            "statements": self.statements,
            "readings": dict(readings()),
            "verdicts": self.verdicts,
            "numbers": self.numbers(),
        }

    def table(self) -> str:
        names = list(self.verdicts)
        head = f"{'statement':<36}" + "".join(f"{n:>18}" for n in names)
        lines = [head]
        for s in self.statements:
            lines.append(
                f"{s['figure'] + ' ' + s['key']:<36}"
                + "".join(f"{'yes' if self.verdicts[n][s['key']] else 'no':>18}" for n in names)
            )
        return "\n".join(lines)


def figure_claims(params: Mapping[str, float] | None = None) -> FigureClaims:
    """Run every reading from rest under the traction step Ft2 and test §5's sentences.

    Parameters
    ----------
    params : mapping, optional
        Parameter values in SI (a :class:`~icsus.params.ParameterSet`); default the built-in
        ``sport`` set. ``Ft2`` [N] is the step's magnitude.
    """
    from ..params import load_params

    mod = _module()
    if params is None:
        params = load_params(builtin="sport", required=[*mod.PARAMETER_NAMES, "Ft2"])
    p = np.array([float(params[n]) for n in mod.PARAMETER_NAMES])
    Ft2 = float(params["Ft2"])
    runs = {}
    for name, desc in mod.READINGS:  # one run to the longest duration, cut for the shorter
        full = _run(mod, name, desc, p, Ft2, max(DURATIONS_S))
        runs[name] = tuple(full.until(T) for T in DURATIONS_S)
    verdicts = {name: _verdicts(*rr) for name, rr in runs.items()}
    return FigureClaims(statements(), runs, verdicts, Ft2)


def _fmt(v: float | None, unit: str) -> str:
    return "diverged" if v is None else f"{v:.4g} {unit}"


def report_text(fc: FigureClaims) -> str:
    """The readings, the verdict table and the numbers behind it, as plain text."""
    lines = [f"Traction step Ft2 = {fc.Ft2:g} N from rest, sport parameter set.", "", "Readings:"]
    lines += [f"  {name:<17} {desc}" for name, desc in readings()]
    lines += ["", "What §5 says, and which reading reproduces it:"]
    for s in fc.statements:
        lines.append(f'  {s["figure"]}: "{s["quote"]}"')
        lines.append(f"    test: {s['criterion']}")
        lines.append(f"    reproduced by: {', '.join(fc.reproducing(s['key'])) or 'no reading'}")
    lines += ["", fc.table(), "", "Numbers:"]
    for name, n in fc.numbers().items():
        beyond = n["beyond_1m_at_s"]
        lines.append(
            f"  {name:<17} max Re(s) {n['growth_rate_1_per_s']:+.4g} 1/s; "
            f"y(10 s) {_fmt(n['y_10s_mm'], 'mm')}, y(20 s) {_fmt(n['y_20s_mm'], 'mm')}; "
            f"pitch(10 s) {_fmt(n['theta_10s_deg'], 'deg')}, pitch(20 s) "
            f"{_fmt(n['theta_20s_deg'], 'deg')}; "
            + (f"heave past 1 m at {beyond:.2f} s" if beyond is not None else "heave within 1 m")
        )
    return "\n".join(lines)
