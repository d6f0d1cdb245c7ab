"""Linearization by CasADi AD (A, B, C, D at any operating point) and frequency responses."""

from __future__ import annotations

import cmath
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..engine.model import Model
from ..engine.model import model as load_model
from ..engine.numeric import input_vector, parameter_vector
from ..engine.statics import equilibrium
from ..errors import IcsusError

__all__ = ["StateSpace", "FRF", "linearize", "frf", "to_control", "ROAD_INPUTS"]

#: Pseudo-inputs for road excitation: the road height with its rate zr_dot = s*zr.
#: ``zr1``/``zr2`` one wheel; ``road`` both wheels from one profile (the rear delayed by
#: wheelbase/v when a speed is given, in phase otherwise).
ROAD_INPUTS = ("zr1", "zr2", "road")


@dataclass(frozen=True)
class StateSpace:
    """A linear model ``dx = A dx + B du``, ``dy = C dx + D du`` about ``(x0, u0)``.

    The outputs are the states followed by the model's outputs, so ``y`` and ``theta`` can be
    asked for directly. Units are those of the named quantities (SI).

    Attributes
    ----------
    A, B, C, D : ndarray
    state_names, input_names, output_names : tuple of str
    x0, u0 : ndarray
        The operating point.
    y0 : ndarray
        The outputs at the operating point.
    units : dict
    model : str
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    x0: np.ndarray
    u0: np.ndarray
    y0: np.ndarray
    units: dict[str, str]
    model: str
    #: which branch of the bounded suspension's laws this linearization is on: each end stop
    #: "open" or "engaged" at the operating point, the dampers' "compression" or "rebound"
    #: coefficient (the asymmetric law has a kink at rest; see :func:`linearize`)
    branch: dict[str, str] = field(default_factory=dict)

    def static_gain(self) -> np.ndarray:
        """DC gain ``-C A^-1 B + D``; raises when A is singular (a rigid-body mode)."""
        if np.linalg.matrix_rank(self.A) < self.A.shape[0]:
            raise IcsusError(
                f"model {self.model!r} has a rigid-body mode (singular A): no static gain"
            )
        return -self.C @ np.linalg.solve(self.A, self.B) + self.D

    def poles(self) -> np.ndarray:
        """Eigenvalues of A [1/s]."""
        return np.linalg.eigvals(self.A)


def linearize(
    model: Model | str,
    params: Mapping[str, float],
    x0: np.ndarray | None = None,
    u0: Mapping[str, float] | np.ndarray | None = None,
    damping: str = "compression",
) -> StateSpace:
    """Jacobians of the generated ODE and outputs by CasADi AD.

    Parameters
    ----------
    model : Model or str
    params : mapping
        Parameter set (SI).
    x0 : array, optional
        Operating state; default the static equilibrium under ``u0``.
    u0 : mapping or array, optional
        Operating inputs (SI); default zero.
    damping : {"compression", "rebound"}
        The branch of the asymmetric dampers: at rest the law ``c max(v, 0) + c_rebound min(v,
        0)`` has a kink, so the linearization takes one coefficient for both directions (the
        compression ``c`` by default). The end stops are linearized where the operating point
        is (open: no stiffness; engaged: the power law's slope). ``StateSpace.branch`` says which.
    """
    m = load_model(model) if isinstance(model, str) else model
    if damping not in DAMPING_BRANCHES:
        raise IcsusError(f"damping branch {damping!r}: choose one of {', '.join(DAMPING_BRANCHES)}")
    p = parameter_vector(m, params)
    p_lin = p.copy()
    names = list(m.parameter_names)
    for comp, reb in (("c", "c_rebound"), ("c1", "c1_rebound"), ("c2", "c2_rebound")):
        if comp in names and reb in names:
            src, dst = (comp, reb) if damping == "compression" else (reb, comp)
            p_lin[names.index(dst)] = p[names.index(src)]
    if u0 is None or isinstance(u0, Mapping):
        u_op = input_vector(m, u0)
    else:
        u_op = np.asarray(u0, dtype=float).ravel()
        if u_op.shape != (m.nu,):
            raise IcsusError(f"u0 has {u_op.size} entries, model {m.name!r} has {m.nu} inputs")
    if x0 is None:
        x_op = equilibrium(m, params, dict(zip(m.input_names, u_op, strict=True))).x0
    else:
        x_op = np.asarray(x0, dtype=float).ravel()
        if x_op.shape != (m.nx,):
            raise IcsusError(f"x0 has {x_op.size} entries, model {m.name!r} has {m.nx} states")
    if not (np.all(np.isfinite(x_op)) and np.all(np.isfinite(u_op))):
        raise IcsusError("the operating point is not finite")
    x = ca.SX.sym("x", m.nx)
    u = ca.SX.sym("u", m.nu)
    f = m.ode(x, u, p_lin)
    g = ca.vertcat(x, m.outputs(x, u, p_lin))
    J = ca.Function(
        "J", [x, u], [ca.jacobian(f, x), ca.jacobian(f, u), ca.jacobian(g, x), ca.jacobian(g, u), g]
    )
    A, B, C, D, y0 = (np.array(v, dtype=float) for v in J(x_op, u_op))
    units = {n: m.unit(n) for n in m.state_names + m.input_names}
    units.update(m.output_units)
    return StateSpace(
        A=A,
        B=B,
        C=C,
        D=D,
        state_names=m.state_names,
        input_names=m.input_names,
        output_names=m.state_names + m.output_names,
        x0=x_op,
        u0=u_op,
        y0=y0.ravel(),
        units=units,
        model=m.name,
        branch=_branch(
            m,
            dict(zip(names, p, strict=True)),
            dict(zip(m.output_names, y0.ravel()[m.nx :], strict=True)),
            damping,
        ),
    )


#: The branches of the asymmetric dampers a linearization may take.
DAMPING_BRANCHES = ("compression", "rebound")


def _branch(
    m: Model, p: Mapping[str, float], out: Mapping[str, float], damping: str
) -> dict[str, str]:
    """Which side of each end stop the operating point is on, and the damping branch taken."""
    from ..engine.bounded import STOPS

    branch: dict[str, str] = {}
    for key, (i, travel, coeff, sign) in STOPS.items():
        if coeff not in p or float(p[coeff]) <= 0.0 or f"q{i}" not in out:
            branch[key] = "none"
            continue
        branch[key] = "engaged" if sign * float(out[f"q{i}"]) > float(p[travel]) else "open"
    branch["damping"] = damping
    return branch


@dataclass(frozen=True)
class FRF:
    """Frequency responses ``H[i_out, i_in, i_f]`` (complex; output unit per input unit).

    Attributes
    ----------
    f : ndarray
        Frequencies [Hz].
    H : ndarray, complex, shape (n_out, n_in, n_f)
    inputs, outputs : tuple of str
    units : dict
        ``{(output, input): "unit/unit"}``.
    model : str
    """

    f: np.ndarray
    H: np.ndarray
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    units: dict[tuple[str, str], str]
    model: str

    def __call__(self, output: str, input: str) -> np.ndarray:
        """The response of ``output`` to ``input`` over :attr:`f`."""
        try:
            return self.H[self.outputs.index(output), self.inputs.index(input)]
        except ValueError:
            raise IcsusError(f"FRF has no pair {output!r} <- {input!r}") from None

    def table(self) -> list[dict]:
        """Rows ``{f, output, input, magnitude, phase_deg, unit}`` (JSON-ready)."""
        rows = []
        for i, o in enumerate(self.outputs):
            for j, n in enumerate(self.inputs):
                for k, fk in enumerate(self.f):
                    h = complex(self.H[i, j, k])
                    rows.append(
                        {
                            "f_hz": float(fk),
                            "output": o,
                            "input": n,
                            "magnitude": abs(h),
                            "phase_deg": math.degrees(cmath.phase(h)),
                            "unit": self.units[(o, n)],
                        }
                    )
        return rows


def _input_columns(
    ss: StateSpace, name: str, s: np.ndarray, wheelbase: float | None, v: float | None
) -> np.ndarray:
    """The complex input directions du for ``name`` at the Laplace variables ``s``, (n_s, n_u)."""
    s = np.asarray(s, dtype=complex)
    col = np.zeros((s.size, len(ss.input_names)), dtype=complex)
    idx = {n: i for i, n in enumerate(ss.input_names)}

    def road(wheel: str, gain: np.ndarray) -> None:
        col[:, idx[f"zr{wheel}"]] += gain
        col[:, idx[f"zr{wheel}dot"]] += s * gain

    if name in ("zr1", "zr2") and f"{name}dot" in idx:
        road(name[-1], np.ones(s.size))
    elif name == "road":
        if "zr1" not in idx:
            raise IcsusError(f"model {ss.model!r} has no road input")
        delay = np.ones(s.size) if v is None else np.exp(-s * wheelbase / v)
        road("1", np.ones(s.size))
        road("2", delay)
    elif name in idx:
        col[:, idx[name]] = 1.0
    else:
        raise IcsusError(
            f"model {ss.model!r} has no input {name!r}; choose from {', '.join(ss.input_names + ('road',))}"
        )
    return col


def _refuse_poles(ss, f: np.ndarray, s_all: np.ndarray, M: np.ndarray) -> None:
    """Raise when ``sI - A`` (``M``, one per frequency) is singular at an evaluated frequency.

    Singular to round-off (numpy's SVD rank, as ``static_gain`` decides), not only exactly: a
    rigid-body mode's zero eigenvalue is a round-off number in general, and a solve would return
    its reciprocal as a response. The rank is taken only where an eigenvalue of A lies near s (an
    SVD at every frequency was four times the cost of the response itself)."""
    n = ss.A.shape[0]
    lam = np.linalg.eigvals(ss.A)
    scale = max(1.0, float(np.abs(lam).max(initial=0.0)), float(np.abs(s_all).max(initial=0.0)))
    near = np.abs(s_all[:, None] - lam[None, :]).min(axis=1, initial=np.inf) <= 1e-6 * scale
    singular = [k for k in np.flatnonzero(near) if np.linalg.matrix_rank(M[k]) < n]
    if singular:
        k = int(singular[0])
        raise IcsusError(
            f"model {ss.model!r} has a pole at {f[k]:g} Hz (a rigid-body mode at 0 Hz): no finite response there"
        )


def frf(
    model: Model | str | StateSpace,
    params: Mapping[str, float] | None,
    inputs: Sequence[str],
    outputs: Sequence[str],
    f_hz: Sequence[float] | np.ndarray,
    *,
    v: float | None = None,
    x0: np.ndarray | None = None,
    u0: Mapping[str, float] | None = None,
) -> FRF:
    """Frequency response of ``outputs`` to ``inputs`` of the model linearized at ``(x0, u0)``.

    Parameters
    ----------
    model : Model, str or StateSpace
        A model (linearized here about its static equilibrium, or ``x0``/``u0``), or a
        :class:`StateSpace` from :func:`linearize` (then ``params`` may be None unless ``v`` is given).
    params : mapping or None
        Parameter set (SI).
    inputs : sequence of str
        Model inputs (``Ft2``, ``Fb1``, ...; force in N) or road pseudo-inputs (:data:`ROAD_INPUTS`,
        height in m, with the rate ``zr_dot = s * zr`` applied together).
    outputs : sequence of str
        States or model outputs (e.g. ``y``, ``theta``, ``R1``, ``R2``).
    f_hz : array
        Frequencies [Hz], positive and finite.
    v : float, optional
        Speed [m/s]: for ``road``, delays the rear by ``(L1 + L2)/v``.
    """
    if isinstance(model, StateSpace):
        ss = model
    else:
        if params is None:
            raise IcsusError("frf needs a parameter set to linearize the model")
        ss = linearize(model, params, x0, u0)
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or np.any(f < 0):
        raise IcsusError("f_hz must be a non-empty list of finite, non-negative frequencies")
    wheelbase = None
    if v is not None:
        v = float(v)
        if not math.isfinite(v) or v <= 0:
            raise IcsusError(f"v={v!r} must be a positive, finite speed")
        if params is None:
            raise IcsusError("the road delay needs the parameter set's L1 and L2")
        wheelbase = float(params["L1"]) + float(params["L2"])
    out_idx = []
    for o in outputs:
        if o not in ss.output_names:
            raise IcsusError(
                f"model {ss.model!r} has no output {o!r}; choose from {', '.join(ss.output_names)}"
            )
        out_idx.append(ss.output_names.index(o))
    inputs = tuple(inputs)
    if not inputs or not out_idx:
        raise IcsusError("frf needs at least one input and one output")
    n = ss.A.shape[0]
    C, D = ss.C[out_idx], ss.D[out_idx]
    s_all = 2j * math.pi * f
    # every frequency in one batched solve: (nf, n, n) systems, (nf, n_in) input directions
    U = np.stack([_input_columns(ss, name, s_all, wheelbase, v) for name in inputs], axis=2)
    M = s_all[:, None, None] * np.eye(n) - ss.A
    _refuse_poles(ss, f, s_all, M)
    X = np.linalg.solve(M, ss.B @ U)
    H = np.ascontiguousarray((C @ X + D @ U).transpose(1, 2, 0))
    unit_in = {n: ("m" if n in ROAD_INPUTS else ss.units.get(n, "-")) for n in inputs}
    units = {(o, n): f"{ss.units.get(o, '-')}/{unit_in[n]}" for o in outputs for n in inputs}
    return FRF(f=f, H=H, inputs=inputs, outputs=tuple(outputs), units=units, model=ss.model)


def to_control(ss: StateSpace):
    """The linear model as a python-control ``StateSpace`` with named signals.

    Raises
    ------
    MissingExtraError
        When python-control is not installed (``pip install 'icsus[control]'``).
    """
    from ..extras import require

    control = require("control")
    return control.ss(
        ss.A,
        ss.B,
        ss.C,
        ss.D,
        states=list(ss.state_names),
        inputs=list(ss.input_names),
        outputs=list(ss.output_names),
        name=ss.model,
    )
