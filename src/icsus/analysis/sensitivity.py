"""Local sensitivities of response metrics and modal properties by CasADi AD through CVODES."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..engine.model import Model
from ..engine.numeric import native_stderr_silenced
from ..engine.trajectory import (
    batch,
    check_model,
    check_names,
    default_names,
    run_start,
    split_values,
    trajectory_function,
)
from ..errors import ParameterError, SimulationError
from ..inputs.maneuvers import Maneuver
from ..inputs.metrics import METRICS, check_metrics, metric_sample, wk_rms_value
from ..params import derived_names, rederive

__all__ = ["Sensitivity", "sensitivity", "ModeSensitivity", "mode_sensitivities", "MODES"]

MODES = ("adjoint", "forward")


@dataclass(frozen=True)
class Sensitivity:
    """A metric and its first derivatives.

    Attributes
    ----------
    metric : str
    value : float
        Metric value (unit of :data:`icsus.analysis.sweep.METRICS`).
    gradient : dict
        ``{parameter: d metric / d parameter}`` in SI units.
    elasticity : dict
        ``{parameter: (p / metric) * d metric / d p}`` (dimensionless; NaN when the metric is 0).
    sample : int
        Index of the time-grid sample whose value (and derivative) the metric is.
    mode : str
        ``"adjoint"`` (one reverse CVODES sweep) or ``"forward"`` (one forward direction per
        parameter).
    """

    metric: str
    value: float
    gradient: dict[str, float]
    elasticity: dict[str, float]
    sample: int
    mode: str

    def as_json(self) -> dict:
        """The JSON object of ``icsus sensitivity --json``."""
        return {
            "metric": self.metric,
            "value": self.value,
            "gradient": self.gradient,
            "elasticity": self.elasticity,
        }

    def ranked(self) -> list[str]:
        """Parameter names by decreasing |elasticity| (NaN last)."""
        return sorted(
            self.gradient,
            key=lambda n: -abs(self.elasticity[n]) if np.isfinite(self.elasticity[n]) else 1.0,
        )


def _point(model: Model, man: Maneuver, base: Mapping[str, float], names: Sequence[str]):
    """Nominal vectors and the symbolic vectors with ``names`` replaced by a symbol ``z``.

    The parameter pipeline of every route, in symbols: a derived default of ``base`` (``r1 =
    l1 cos alpha1``, the exact model's pivots) that depends on a name of ``names`` is derived
    from ``z``, so its derivative is part of the gradient (:func:`icsus.params.rederive`).
    """
    p0, a0 = split_values(model, man, base)
    z = ca.MX.sym("z", len(names))
    nominal = dict(base) | dict(zip(model.parameter_names, p0, strict=True))
    nominal |= dict(zip(man.inputs, a0, strict=True))
    sym = {n: ca.MX(float(v)) for n, v in nominal.items()}
    sym.update({n: z[j] for j, n in enumerate(names)})
    rederive(sym, derived_names(base), names, xp=ca)
    p = ca.vertcat(*[sym[n] for n in model.parameter_names])
    a = ca.vertcat(*[sym[n] for n in man.inputs]) if man.inputs else ca.MX(0, 1)
    zval = np.array([nominal[n] for n in names])
    return p0, a0, z, p, a, zval


def sensitivity(
    model: Model,
    params: Mapping[str, float],
    maneuver: Maneuver,
    metric: str,
    names: Sequence[str] | None = None,
    *,
    mode: str = "adjoint",
    tol: float = 1e-10,
) -> Sensitivity:
    """Gradient of a response metric with respect to parameters, by AD through CVODES.

    Parameters
    ----------
    model : Model
    params : mapping
        SI values of every model parameter and the manoeuvre's input magnitudes.
    maneuver : Maneuver or icsus.inputs.maneuvers.Maneuver
        From :func:`icsus.analysis.sweep.maneuver` (a time grid), or :func:`icsus.maneuver` (on the
        default grid of :func:`icsus.analysis.sweep.maneuver`: 20 s, 2001 samples or 1 ms on the road).
    metric : str
        A name of :data:`icsus.analysis.sweep.METRICS`. Peaks and minima are the extreme sample of the
        time grid; their derivative is that sample's derivative (exact wherever the extreme
        sample is unique; the sample index is reported). ``rms_wk_accel`` (road manoeuvres
        only) is ``sqrt(int_aw2 / T)`` over the window after ``discard_s``, from the Wk filter
        and quadrature states integrated with the model, so its derivative is exact AD too.
    names : sequence of str, optional
        Parameters to differentiate with respect to (default: every model parameter except
        ``g`` and every manoeuvre magnitude; on road manoeuvres also except ``L1``, ``L2``,
        which set the rear wheel's road delay and cannot be varied there).
    mode : {"adjoint", "forward"}
        Reverse (adjoint) or forward CVODES sensitivities; both give the same numbers.
    tol : float
        CVODES tolerance (states and sensitivities).

    Returns
    -------
    Sensitivity
    """
    maneuver = batch(maneuver)
    check_metrics([metric], maneuver)
    check_model(model, maneuver)
    if mode not in MODES:
        raise ParameterError(
            f"unknown sensitivity mode {mode!r}; choose one of: {', '.join(MODES)}"
        )
    if names is None:
        names = default_names(model, maneuver, params)
    names = list(names)
    check_names(model, maneuver, names, params)
    p0, a0, z, p, a, zval = _point(model, maneuver, params, names)
    F = trajectory_function(model, maneuver, tol=tol, params=params)
    x0, jp = run_start(model, maneuver, p0, params)
    S = np.array(F(p0, a0, x0, jp))
    if METRICS[metric][1] == "wk_rms":
        k, value = S.shape[1] - 1, float(wk_rms_value(S, maneuver))
        expr = wk_rms_value(F(p, a, x0, jp), maneuver)
    else:
        row, k, sign = metric_sample(S, metric)
        value = float(sign * S[row, k])
        expr = sign * F(p, a, x0, jp)[row, k]
    if mode == "adjoint":
        d = ca.jtimes(expr, z, ca.DM.ones(1), True)
    else:
        d = ca.jtimes(expr, z, ca.DM.eye(len(names)))
    try:
        with native_stderr_silenced():
            grad = np.array(ca.Function("d", [z], [d])(zval)).ravel()
    except RuntimeError as exc:  # CVODES gave up on the forward or adjoint problem
        why = next((ln for ln in str(exc).splitlines() if "returned" in ln), "integration failed")
        raise SimulationError(
            f"the AD sensitivity of {metric} could not be integrated: {why.split(': ')[-1]}"
        ) from None
    gradient = {n: float(g) for n, g in zip(names, grad, strict=True)}
    elasticity = {
        n: float(zval[j] / value * grad[j]) if value != 0 else float("nan")
        for j, n in enumerate(names)
    }
    return Sensitivity(metric, value, gradient, elasticity, k, mode)


@dataclass(frozen=True)
class ModeSensitivity:
    """One oscillatory mode of the linearization about static equilibrium, and its derivatives.

    Attributes
    ----------
    label : str
        The dominant coordinate of the mode shape (``"y"`` heave, ``"theta"`` pitch, ...), with
        pitch scaled by the radius of gyration so that both compare as displacements.
    wn_hz : float
        Natural frequency |s|/(2 pi) of the mode's eigenvalue pair s, Hz (:mod:`icsus.analysis.modes`).
    damping_ratio : float
        Damping ratio -Re(s)/|s| of the same pair.
    d_wn, d_damping : dict
        ``{parameter: derivative}`` in Hz per SI unit and per SI unit.
    """

    label: str
    wn_hz: float
    damping_ratio: float
    d_wn: dict[str, float]
    d_damping: dict[str, float]


def mode_sensitivities(
    model: Model, params: Mapping[str, float], names: Sequence[str] | None = None
) -> list[ModeSensitivity]:
    """Natural frequencies and damping ratios of the oscillatory modes, with their derivatives.

    A view of :func:`icsus.analysis.modes.mode_sensitivities` (CasADi AD of the Jacobian, including the
    equilibrium's own shift with ``p``, and the simple-eigenvalue derivative formula; no finite
    differences) restricted to the oscillatory modes and to the parameters ``names``. Rigid and
    overdamped modes are not reported here (``icsus modes`` reports them).

    Parameters
    ----------
    model : Model
    params : mapping
        SI values of the model parameters.
    names : sequence of str, optional
        Parameters to differentiate with respect to (default: all but ``g``).

    Returns
    -------
    list of ModeSensitivity
        Sorted by frequency.
    """
    from .modes import mode_sensitivities as _modal

    if names is None:
        names = [n for n in model.parameter_names if n != "g"]
    names = list(names)
    for n in names:
        if n not in model.parameter_names:
            raise ParameterError(
                f"unknown parameter {n!r} for model {model.name!r}; choose from: "
                f"{', '.join(model.parameter_names)}"
            )
    sens = _modal(model, params)
    cols = [sens.parameter_names.index(n) for n in names]
    out = []
    for i, mo in enumerate(sens.modes.modes):
        if mo.kind != "oscillatory":
            continue
        label = max(mo.shape_scaled, key=lambda c: abs(mo.shape_scaled[c]))
        out.append(
            ModeSensitivity(
                label=label,
                wn_hz=float(mo.wn_hz),
                damping_ratio=float(mo.damping_ratio),
                d_wn={n: float(sens.wn_hz[i, j]) for n, j in zip(names, cols, strict=True)},
                d_damping={
                    n: float(sens.damping_ratio[i, j]) for n, j in zip(names, cols, strict=True)
                },
            )
        )
    return sorted(out, key=lambda m: m.wn_hz)
