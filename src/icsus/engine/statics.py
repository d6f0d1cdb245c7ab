"""Static equilibrium of any generated model: preloads, static wheel loads, the start state of every
route, and the refusal (with its residual) where there is no equilibrium."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from ..errors import EquilibriumError
from .model import Model
from .numeric import input_vector, parameter_vector

__all__ = [
    "Equilibrium",
    "equilibrium",
    "start_state",
    "no_equilibrium_mask",
    "NO_EQUILIBRIUM_NOTE",
]

#: The note of a run of a model without static equilibrium (:attr:`icsus.engine.model.Model.has_static_equilibrium`).
NO_EQUILIBRIUM_NOTE = (
    "{name} has no static equilibrium: started from x0 = 0 as the thesis's Simulink run"
)


@dataclass(frozen=True)
class Equilibrium:
    """A static equilibrium.

    Attributes
    ----------
    x0 : ndarray
        State at equilibrium (``model.state_names`` order; SI units).
    u0 : ndarray
        The constant inputs it holds under.
    statics : dict
        The model's static quantities (static wheel loads R1_static, R2_static in N, preloads in N,
        residual moment in N*m).
    outputs : dict
        All model outputs at the equilibrium.
    """

    x0: np.ndarray
    u0: np.ndarray
    statics: dict[str, float]
    outputs: dict[str, float]


def equilibrium(
    model: Model,
    params: Mapping[str, float] | np.ndarray,
    inputs: Mapping[str, float] | None = None,
    *,
    tol: float = 1e-9,
) -> Equilibrium:
    """Static equilibrium of ``model`` under constant ``inputs`` (default: none).

    Parameters
    ----------
    model : Model
        A generated model.
    params : mapping or ndarray
        Parameter values in SI units (a ParameterSet, a dict, or a vector in
        ``model.parameter_names`` order).
    inputs : mapping, optional
        Constant inputs held at the equilibrium, e.g. ``{"Ft2": 1360.0}`` (N).
    tol : float
        Relative tolerance on the residual force/moment and on the Gauss-Newton residual.

    Returns
    -------
    Equilibrium
        State, inputs, static quantities (preloads, static wheel loads) and outputs.

    Raises
    ------
    EquilibriumError
        When the geometry admits no static equilibrium (e.g. the interconnected layout with
        ``d1*L1/r1 != d2*L2/r2``); the message gives the residual pitching moment.
    """
    p = parameter_vector(model, params)
    u0 = input_vector(model, inputs)
    st = dict(zip(model.statics_names, np.array(model.statics(p)).ravel().tolist(), strict=True))
    weight, arm = (float(v[0]) for v in _scales(model, p[:, None]))
    _check_residuals(model, st, weight, arm, tol)
    x0, J = _gauss_newton(model, u0, p, tol, inputs)
    _check_heave_stiffness(model, p, J, x0, arm)
    out = dict(
        zip(model.output_names, np.array(model.outputs(x0, u0, p)).ravel().tolist(), strict=True)
    )
    return Equilibrium(x0=x0, u0=u0, statics=st, outputs=out)


def _check_residuals(
    model: Model, st: Mapping[str, float], weight: float, arm: float, tol: float
) -> None:
    """Raise :class:`EquilibriumError` when the statics leave a residual force or moment."""
    if abs(st.get("residual_force", 0.0)) > tol * weight:
        raise EquilibriumError(
            f"model {model.name!r} has no static equilibrium: residual vertical force "
            f"{st['residual_force']:.6g} N at rest (nothing balances the weight)"
        )
    if abs(st.get("residual_moment", 0.0)) > tol * weight * arm:
        raise EquilibriumError(
            f"model {model.name!r} has no pitch-free static equilibrium for this geometry: residual pitching "
            f"moment {st['residual_moment']:.6g} N*m (condition {model.equilibrium_condition} = 0 is violated)"
        )


def _gauss_newton(
    model: Model,
    u0: np.ndarray,
    p: np.ndarray,
    tol: float,
    inputs: Mapping[str, float] | None,
) -> tuple[np.ndarray, ca.Function]:
    """The state where the right-hand side vanishes (from rest, by Gauss-Newton), and the
    right-hand side's Jacobian function."""
    x = ca.SX.sym("x", model.nx)
    f = ca.Function("f", [x], [model.ode(x, u0, p)])
    J = ca.Function("J", [x], [ca.jacobian(model.ode(x, u0, p), x)])
    x0 = np.zeros(model.nx)
    scale = max(1.0, float(np.abs(np.array(f(x0))).max()))
    # Gauss-Newton with least squares: copes with zero-stiffness (rigid-body) modes
    for _ in range(50):
        r = np.array(f(x0)).ravel()
        if np.abs(r).max() <= tol * scale:
            break
        step, *_ = np.linalg.lstsq(np.array(J(x0)), -r, rcond=None)
        x0 = x0 + step
    else:
        raise EquilibriumError(
            f"model {model.name!r}: no static equilibrium found under inputs {dict(inputs or {})} "
            f"(residual {np.abs(r).max():.3g}); a constant input may drive a zero-stiffness mode"
        )
    return x0, J


def _check_heave_stiffness(
    model: Model, p: np.ndarray, J: ca.Function, x0: np.ndarray, arm: float
) -> None:
    """Raise :class:`EquilibriumError` when no spring carries the weight (zero heave stiffness)."""
    if "y" in model.state_names and "ydot" in model.state_names:
        # d(yddot)/dy is minus the heave stiffness over m: zero means no spring carries the weight
        # and the "equilibrium" found is any height at all (e.g. the interconnected layout, k = 0)
        iy, iv = model.state_names.index("y"), model.state_names.index("ydot")
        heave = float(np.array(J(x0))[iv, iy])
        if abs(heave) <= _HEAVE_TOL * abs(float(p[model.parameter_names.index("g")])) / arm:
            springs = ", ".join(
                f"{n} = {float(p[model.parameter_names.index(n)]):g} N/m"
                for n in ("k", "k1", "k2")
                if n in model.parameter_names
            )
            raise EquilibriumError(
                f"model {model.name!r} has no static equilibrium: zero heave stiffness, no spring "
                f"carries the weight ({springs})"
            )


_HEAVE_TOL = 1e-12


def _scales(model: Model, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weight |m g| (N) and the longer lever arm max(|L1|, |L2|) (m) per column of ``P``, the
    scales of the residual tests."""
    pn = model.parameter_names
    n = P.shape[1]
    weight = np.abs(P[pn.index("m")] * P[pn.index("g")]) if {"m", "g"} <= set(pn) else np.ones(n)
    arms = [np.abs(P[pn.index(k)]) for k in ("L1", "L2") if k in pn]
    arm = np.maximum.reduce(arms) if arms else np.ones(n)
    return weight, arm


def no_equilibrium_mask(model: Model, P: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Which variants (columns of ``P``, parameter vectors) :func:`equilibrium` refuses.

    The batched form of its refusals: residual force or pitching moment at rest, or no spring
    carrying the weight (zero heave stiffness). All False for a model without static
    equilibrium, which every route starts from x0 = 0 instead (:func:`start_state`).
    """
    n = P.shape[1]
    if not model.has_static_equilibrium:
        return np.zeros(n, dtype=bool)
    checks, names = _refusal_checks(model)
    st = np.array(checks.map(n)(P)).reshape(len(names), -1)
    weight, arm = _scales(model, P)
    bad = np.zeros(n, dtype=bool)
    if "residual_force" in names:
        bad |= np.abs(st[names.index("residual_force")]) > tol * weight
    if "residual_moment" in names:
        bad |= np.abs(st[names.index("residual_moment")]) > tol * weight * arm
    if "heave_rate" in names:  # no spring carries the weight (e.g. k = 0)
        pn = model.parameter_names
        g = P[pn.index("g")] if "g" in pn else 9.81
        bad |= np.abs(st[names.index("heave_rate")]) <= _HEAVE_TOL * np.abs(g) / arm
    return bad


@lru_cache(maxsize=16)
def _refusal_checks(model: Model) -> tuple[ca.Function, tuple[str, ...]]:
    """``p -> [residual_force, residual_moment, heave_rate]`` (those the model has), one SX
    function: the statics' other outputs pruned, so a batch of variants evaluates only these."""
    p = ca.SX.sym("p", model.np)
    names = [n for n in ("residual_force", "residual_moment") if n in model.statics_names]
    st = model.statics(p)
    rows = [st[model.statics_names.index(n)] for n in names]
    heave = _heave_rate(model)
    if heave is not None:
        names.append("heave_rate")
        rows.append(heave(p))
    return ca.Function("refusal_checks", [p], [ca.vertcat(*rows)]), tuple(names)


@lru_cache(maxsize=16)
def _heave_rate(model: Model) -> ca.Function | None:
    """``p -> d(yddot)/dy`` at x = 0, u = 0 (minus the heave stiffness over m), or None."""
    if not {"y", "ydot"} <= set(model.state_names):
        return None
    x, p = ca.SX.sym("x", model.nx), ca.SX.sym("p", model.np)
    J = ca.jacobian(model.ode(x, ca.DM.zeros(model.nu), p), x)
    iy, iv = model.state_names.index("y"), model.state_names.index("ydot")
    return ca.Function("heave_rate", [p], [ca.substitute(J[iv, iy], x, ca.DM.zeros(model.nx))])


def start_state(
    model: Model,
    params: Mapping[str, float] | np.ndarray,
    inputs: Mapping[str, float] | None = None,
) -> tuple[np.ndarray, str | None]:
    """The start state of every route, and the note that goes with it.

    The static equilibrium under the constant ``inputs`` (the road heights at t = 0 on road
    runs; forces are off before t = 0). A model without any static equilibrium
    (:attr:`icsus.engine.model.Model.has_static_equilibrium` False: thesis-as-printed) starts from
    x0 = 0, as the thesis's Simulink run, with :data:`NO_EQUILIBRIUM_NOTE`.

    Raises
    ------
    EquilibriumError
        When a model that has equilibria has none for these parameters (the refusal, with its
        residual, of :func:`equilibrium`).
    """
    if not model.has_static_equilibrium:
        parameter_vector(model, params)  # the same validation
        return np.zeros(model.nx), NO_EQUILIBRIUM_NOTE.format(name=model.name)
    return equilibrium(model, params, inputs or None).x0, None


def start_states(
    model: Model, P: np.ndarray, tol: float = 1e-9, u0: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`start_state` of many variants (columns of ``P``): the static equilibria by batched
    Gauss-Newton (least squares, as :func:`equilibrium`) under constant inputs ``u0`` (default
    none; the road heights at t = 0 on road runs), or x0 = 0 for a model without static
    equilibrium; and the state-Jacobian pseudo-inverses there, ``(nx, n * nx)``, which the batch
    routes use for the implicit-function derivative of the start state.

    Variants :func:`no_equilibrium_mask` marks are left to the caller (the batch routes drop
    them as NaN before calling this).
    """
    n = P.shape[1]
    x = ca.SX.sym("x", model.nx)
    p = ca.SX.sym("p", model.np)
    f = model.ode(x, ca.DM.zeros(model.nu) if u0 is None else ca.DM(u0), p)
    fj = ca.Function("fj", [x, p], [f, ca.jacobian(f, x)]).map(n)
    X = np.zeros((model.nx, n))
    if not model.has_static_equilibrium:  # every route starts at x0 = 0 (icsus.engine.statics)
        Jp = np.linalg.pinv(_stack_of(fj(X, P)[1], model.nx, n))
        return X, Jp.transpose(1, 0, 2).reshape(model.nx, -1)
    for _ in range(50):
        r, J = fj(X, P)
        r = np.array(r)
        Jn = _stack_of(J, model.nx, n)
        Jp = np.linalg.pinv(Jn)
        scale = np.maximum(1.0, np.abs(r).max(axis=0))
        if np.all(np.abs(r).max(axis=0) <= tol * scale):
            break
        X = X - np.einsum("vij,jv->iv", Jp, r)
    else:
        raise EquilibriumError(
            f"model {model.name!r}: no static equilibrium found for some variants (residual "
            f"{np.abs(r).max():.3g}); a zero-stiffness mode may be driven"
        )
    return X, Jp.transpose(1, 0, 2).reshape(model.nx, -1)


def _stack_of(M: ca.DM, k: int, n: int) -> np.ndarray:
    """A mapped ``(k, k*n)`` result as an array ``(n, k, k)``."""
    return np.array(M).reshape(k, n, k).transpose(1, 0, 2)
