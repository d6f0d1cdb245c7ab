"""Modal analysis at static equilibrium: natural frequencies, damping ratios, shapes, nodes, sensitivities.

Conventions (those of ``control.damp`` and MATLAB's ``damp``): a mode's figures ``wn_hz``,
``damping_ratio`` and ``damped_frequency_hz`` all come from the same eigenvalue pair ``s`` of the
first-order state matrix, ``wn = |s|``, ``zeta = -Re(s)/|s|``, ``wd = |Im s|`` (so ``wd <= wn``
always). The undamped natural frequency ``sqrt(eig(M^-1 K))`` is a different quantity, reported
under its own name, ``undamped_frequency_hz``, for the undamped mode whose shape correlates best
with the damped mode's (MAC); with non-proportional damping the two differ.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np
import scipy.linalg as sla

from ..engine.model import Model
from ..engine.model import model as _load_model
from ..engine.numeric import input_vector, parameter_vector
from ..engine.statics import Equilibrium, equilibrium
from ..errors import ModelError

__all__ = [
    "Mode",
    "ModalResult",
    "ModalSensitivities",
    "modes",
    "mode_sensitivities",
    "wheel_rates",
    "KINDS",
    "RIGID_TOL",
]

KINDS = ("rigid", "oscillatory", "overdamped", "divergent")
"""Mode kinds.

``rigid``: zero stiffness (eigenvalue of M^-1 K below ``RIGID_TOL`` times the largest); all
frequencies 0, damping ratio 0 (undefined without stiffness; any decay of its velocity is in
``eigenvalues``).
``oscillatory``: a complex pair s of the first-order system: ``wn = |s|``, ``zeta = -Re(s)/|s|``
(< 1), ``wd = |Im s|``.
``overdamped``: positive stiffness but two real eigenvalues s1, s2 < 0, the roots of
``s**2 + 2 zeta wn s + wn**2``: ``wn = sqrt(s1*s2)``, ``zeta = -(s1+s2)/(2*wn)`` (>= 1),
``wd = 0``. (``control.damp`` lists each real root on its own, with ``wn = |s_i|``, ``zeta = 1``.)
``divergent``: negative stiffness (static instability): two real eigenvalues of opposite sign;
all frequencies 0, damping ratio 0; the growth rate is the positive one in ``eigenvalues``.
"""

RIGID_TOL = 1e-8
"""Relative tolerance on the eigenvalues of M^-1 K below which a mode is rigid (zero stiffness)."""

_NODE_TOL = 1e-6  # |theta|*reference length below this fraction of the shape: pure heave, no node


@dataclass(frozen=True)
class Mode:
    """One mode of the linearized model.

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    wn_hz : float
        Natural frequency ``|s|/(2 pi)`` of the mode's eigenvalue pair ``s`` in Hz (see
        :data:`KINDS` for the non-oscillatory kinds).
    damping_ratio : float
        ``-Re(s)/|s|`` of the same pair; never NaN.
    damped_frequency_hz : float
        ``|Im s|/(2 pi)`` of the same pair in Hz (0 unless oscillatory); never above ``wn_hz``.
    undamped_frequency_hz : float
        ``sqrt(lambda)/(2 pi)`` of the undamped mode (eigenvalue ``lambda`` of ``M^-1 K``) paired
        with this one by mode-shape correlation, in Hz; 0 when ``lambda <= 0``. Not derived from
        ``s``: with non-proportional damping it is not ``wn_hz``.
    eigenvalue : float
        That undamped eigenvalue ``lambda`` of ``M^-1 K`` in 1/s**2.
    eigenvalues : tuple of complex
        The two eigenvalues s of the first-order state matrix that make this mode, in 1/s.
    mac : float
        Modal assurance criterion between the undamped mode shape and the position part of the
        first eigenvector in ``eigenvalues`` (in the units of ``shape_scaled``): 1 for identical
        shapes, 0 for orthogonal ones.
    shape : dict
        Coordinate name -> component of the paired undamped mode shape in SI units (m, rad), scaled
        so the largest magnitude is 1 and positive.
    shape_scaled : dict
        The same with angles multiplied by the reference length (``ModalResult.reference_length_m``),
        so every component is a length; scaled so the largest magnitude is 1 and positive.
    node_m : float or None
        Heave-pitch node: the point on the chassis with zero vertical motion, in m forward of the
        centre of mass, ``y/theta`` (``y - x*theta = 0``); None when the mode has (almost) no pitch.
    """

    kind: str
    wn_hz: float
    damping_ratio: float
    damped_frequency_hz: float
    undamped_frequency_hz: float
    eigenvalue: float
    eigenvalues: tuple[complex, complex]
    mac: float
    shape: dict[str, float]
    shape_scaled: dict[str, float]
    node_m: float | None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready record (eigenvalues as ``[re, im]`` pairs)."""
        return {
            "kind": self.kind,
            "wn_hz": self.wn_hz,
            "damping_ratio": self.damping_ratio,
            "damped_frequency_hz": self.damped_frequency_hz,
            "undamped_frequency_hz": self.undamped_frequency_hz,
            "eigenvalue_1_per_s2": self.eigenvalue,
            "eigenvalues_1_per_s": [[s.real, s.imag] for s in self.eigenvalues],
            "mac": self.mac,
            "shape": dict(self.shape),
            "shape_scaled": dict(self.shape_scaled),
            "node_m": self.node_m,
        }


@dataclass(frozen=True)
class ModalResult:
    """Modes of a model at one static equilibrium, sorted by ``wn_hz`` (rigid and divergent first).

    Attributes
    ----------
    model, kinematics, wheels : str
        The model's catalogue key.
    modes : tuple of Mode
    coordinates : tuple of str
        The generalized coordinates (the position half of the state).
    reference_length_m : float
        Length that turns angles into lengths in ``Mode.shape_scaled``: the sprung mass's radius of
        gyration ``sqrt(I/m)`` (so ``m*(rho*theta)**2`` is the pitch kinetic-energy weight), 1 m when the
        model has no ``m``/``I``.
    A : ndarray
        The first-order state matrix ``d(xdot)/dx`` at the equilibrium.
    equilibrium : Equilibrium
    """

    model: str
    kinematics: str
    wheels: str
    modes: tuple[Mode, ...]
    coordinates: tuple[str, ...]
    reference_length_m: float
    A: np.ndarray = field(repr=False)
    equilibrium: Equilibrium = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready record: ``{"model", "kinematics", "wheels", "reference_length_m", "modes"}``."""
        return {
            "model": self.model,
            "kinematics": self.kinematics,
            "wheels": self.wheels,
            "reference_length_m": self.reference_length_m,
            "modes": [m.to_dict() for m in self.modes],
        }


@dataclass(frozen=True)
class ModalSensitivities:
    """Derivatives of each mode's figures with respect to every model parameter (exact, by AD).

    Row ``i`` belongs to ``modes.modes[i]``, column ``j`` to ``parameter_names[j]``; units are the
    figure's unit per the parameter's SI unit. Rigid and divergent modes have zero rows for the
    frequencies and damping ratio (they are identically 0; see ``eigenvalue`` for how the zero
    stiffness moves).

    Attributes
    ----------
    modes : ModalResult
    parameter_names : tuple of str
    wn_hz, damping_ratio, damped_frequency_hz, undamped_frequency_hz, eigenvalue : ndarray
        Shape (n_modes, n_params), the derivatives of the :class:`Mode` attributes of those names.
    """

    modes: ModalResult
    parameter_names: tuple[str, ...]
    wn_hz: np.ndarray
    damping_ratio: np.ndarray
    damped_frequency_hz: np.ndarray
    undamped_frequency_hz: np.ndarray
    eigenvalue: np.ndarray

    FIGURES = (
        "wn_hz",
        "damping_ratio",
        "damped_frequency_hz",
        "undamped_frequency_hz",
        "eigenvalue",
    )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready record: per mode, ``{figure: {parameter: derivative}}``."""
        out = []
        for i, _ in enumerate(self.modes.modes):
            out.append(
                {
                    fig: dict(
                        zip(self.parameter_names, getattr(self, fig)[i].tolist(), strict=True)
                    )
                    for fig in self.FIGURES
                }
            )
        return {"parameter_names": list(self.parameter_names), "modes": out}


# --------------------------------------------------------------------------------------------
# linearization (CasADi AD)


@lru_cache(maxsize=32)
def _jacobians(model: Model) -> ca.Function:
    """``(x, u, p) -> (f, A = df/dx, df/dp, dvec(A)/dx, dvec(A)/dp)``; A column-major (built
    once per model: a live explorer asks for the modes on every slider move)."""
    x = ca.SX.sym("x", model.nx)
    u = ca.SX.sym("u", model.nu)
    p = ca.SX.sym("p", model.np)
    f = model.ode(x, u, p)
    A = ca.jacobian(f, x)
    vecA = ca.vec(A)
    return ca.Function(
        "modal_jacobians",
        [x, u, p],
        [f, A, ca.jacobian(f, p), ca.jacobian(vecA, x), ca.jacobian(vecA, p)],
    )


def _split(A: np.ndarray, model_name: str) -> tuple[np.ndarray, np.ndarray]:
    """``M^-1 K`` and ``M^-1 C`` from ``A = [[0, I], [-M^-1 K, -M^-1 C]]``."""
    nx = A.shape[0]
    n = nx // 2
    scale = max(1.0, float(np.abs(A).max()))
    if (
        nx % 2
        or np.abs(A[:n, :n]).max(initial=0.0) > 1e-12 * scale
        or np.abs(A[:n, n:] - np.eye(n)).max(initial=0.0) > 1e-12
    ):
        raise ModelError(
            f"model {model_name!r}: states are not positions then their velocities; modes need a "
            "second-order mechanical model"
        )
    return -A[n:, :n], -A[n:, n:]


def _reference_length(model: Model, p: np.ndarray) -> float:
    names = model.parameter_names
    if "m" in names and "I" in names:
        m, inertia = p[names.index("m")], p[names.index("I")]
        if m > 0 and inertia > 0:
            return float(math.sqrt(inertia / m))
    return 1.0


def _normalize(v: np.ndarray) -> np.ndarray:
    k = int(np.argmax(np.abs(v)))
    return v / v[k] if v[k] != 0 else v


@dataclass
class _Analysis:
    """Everything the figures and their derivatives need, for one A."""

    lam: np.ndarray  # eigenvalues of M^-1 K, sorted
    phi: np.ndarray  # right eigenvectors (columns), real
    psi: np.ndarray  # left eigenvectors (columns), real
    kinds: list[str]
    s: np.ndarray  # eigenvalues of A
    vr: np.ndarray
    vl: np.ndarray
    pairs: list[tuple[int, int]]  # indices into s per mode
    mac: np.ndarray  # (undamped mode, eigenvector of A)

    def reorder(self, order: list[int]) -> None:
        """Put the undamped modes in ``order`` (the order of the reported modes)."""
        self.lam, self.phi, self.psi = self.lam[order], self.phi[:, order], self.psi[:, order]
        self.kinds = [self.kinds[k] for k in order]
        self.pairs = [self.pairs[k] for k in order]
        self.mac = self.mac[order]


def _mac(phi: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Modal assurance criterion ``|phi_k^H u_j|^2 / (|phi_k|^2 |u_j|^2)``, shape (k, j)."""
    num = np.abs(phi.conj().T @ u) ** 2
    den = np.outer((np.abs(phi) ** 2).sum(axis=0), (np.abs(u) ** 2).sum(axis=0))
    return num / np.maximum(den, 1e-300)


def _analyse(A: np.ndarray, model_name: str, rigid_tol: float, weights: np.ndarray) -> _Analysis:
    from scipy.optimize import linear_sum_assignment  # late: a fifth of a second at every start

    Kt, _ = _split(A, model_name)
    n = Kt.shape[0]
    lam_c, psi_c, phi_c = sla.eig(Kt, left=True, right=True)
    # M^-1 K is similar to a symmetric matrix: its eigen-system is real up to round-off
    lam = lam_c.real
    phi = phi_c.real if np.abs(phi_c.imag).max(initial=0.0) < 1e-9 else np.real_if_close(phi_c)
    psi = psi_c.real if np.abs(psi_c.imag).max(initial=0.0) < 1e-9 else np.real_if_close(psi_c)
    order = np.argsort(lam, kind="stable")
    lam, phi, psi = lam[order], np.real(phi[:, order]), np.real(psi[:, order])
    lam_scale = float(np.abs(lam).max(initial=0.0)) or 1.0
    kinds = []
    for v in lam:
        if abs(v) <= rigid_tol * lam_scale:
            kinds.append("rigid")
        elif v < 0:
            kinds.append("divergent")
        else:
            kinds.append("positive")  # oscillatory or overdamped, settled by the pair below
    s, vl, vr = sla.eig(A, left=True, right=True)
    # modal assurance criterion of each undamped shape against each first-order eigenvector's
    # position part, both in the length-scaled coordinates of Mode.shape_scaled
    part = _mac(weights[:, None] * phi, weights[:, None] * vr[:n, :])
    s_scale = max(1.0, float(np.abs(s).max(initial=0.0)))
    is_cplx = np.abs(s.imag) > 1e-9 * s_scale
    upper = [j for j in range(2 * n) if is_cplx[j] and s[j].imag > 0]
    pairs: list[tuple[int, int] | None] = [None] * n
    used: set[int] = set()
    if upper:
        # each complex pair to a distinct mode
        rows, cols = linear_sum_assignment(-part[:, upper])
        for k, c in zip(rows, cols, strict=True):
            j = upper[c]
            mate = min(
                (i for i in range(2 * n) if i != j and i not in used and is_cplx[i]),
                key=lambda i, j=j: abs(s[i] - np.conj(s[j])),
            )
            pairs[k] = (j, mate)
            used |= {j, mate}
    free_modes = [k for k in range(n) if pairs[k] is None]
    rest = [j for j in range(2 * n) if j not in used]
    if free_modes:
        if len(rest) != 2 * len(free_modes):  # pragma: no cover - eig returned an odd split
            raise ModelError(f"model {model_name!r}: could not pair the eigenvalues with the modes")
        slots = [k for k in free_modes for _ in (0, 1)]
        rows, cols = linear_sum_assignment(-part[np.ix_(slots, rest)])
        got: dict[int, list[int]] = {k: [] for k in free_modes}
        for r, c in zip(rows, cols, strict=True):
            got[slots[r]].append(rest[c])
        for k in free_modes:
            a, b = sorted(got[k], key=lambda j: s[j].real, reverse=True)
            pairs[k] = (a, b)
    final = []
    for k, kind in enumerate(kinds):
        if kind == "positive":
            a, _ = pairs[k]
            kind = "oscillatory" if is_cplx[a] else "overdamped"
        final.append(kind)
    return _Analysis(lam, phi, psi, final, s, vr=vr, vl=vl, pairs=pairs, mac=part)  # type: ignore[arg-type]


def _figures(an: _Analysis, k: int) -> tuple[float, float, float, float]:
    """(wn Hz, damping ratio, damped Hz, undamped Hz) of mode k; see :data:`KINDS`."""
    kind = an.kinds[k]
    if kind in ("rigid", "divergent"):
        return 0.0, 0.0, 0.0, 0.0
    f = math.sqrt(an.lam[k]) / (2 * math.pi)
    a, b = an.pairs[k]
    sa, sb = an.s[a], an.s[b]
    if kind == "oscillatory":
        wn = abs(sa)
        return wn / (2 * math.pi), float(-sa.real / wn), abs(sa.imag) / (2 * math.pi), f
    wn = math.sqrt(abs(sa.real * sb.real))
    zeta = -(sa.real + sb.real) / (2 * wn) if wn != 0 else 0.0
    return wn / (2 * math.pi), float(zeta), 0.0, f


def _build(
    model: Model,
    p: np.ndarray,
    eq: Equilibrium,
    rigid_tol: float,
) -> tuple[ModalResult, _Analysis, tuple[Any, ...]]:
    jac = _jacobians(model)
    outs = tuple(np.array(o) for o in jac(eq.x0, eq.u0, p))
    A = outs[1]
    n = model.nx // 2
    coords = tuple(model.state_names[:n])
    ref = _reference_length(model, p)
    angle = np.array([model.unit(c) == "rad" for c in coords])
    an = _analyse(A, model.name, rigid_tol, np.where(angle, ref, 1.0))
    result_modes = []
    for k in range(n):
        wn, zeta, fd, f = _figures(an, k)
        v = _normalize(an.phi[:, k].copy())
        vs = _normalize(np.where(angle, v * ref, v))
        node = None
        if "y" in coords and "theta" in coords:
            yc, tc = v[coords.index("y")], v[coords.index("theta")]
            if abs(tc) * ref > _NODE_TOL * max(abs(yc), abs(tc) * ref):
                node = float(yc / tc)
        a, b = an.pairs[k]
        result_modes.append(
            Mode(
                kind=an.kinds[k],
                wn_hz=float(wn),
                damping_ratio=float(zeta),
                damped_frequency_hz=float(min(fd, wn)),  # |Im s| <= |s| up to round-off
                undamped_frequency_hz=float(f),
                eigenvalue=float(an.lam[k]),
                eigenvalues=(complex(an.s[a]), complex(an.s[b])),
                mac=float(an.mac[k, a]),
                shape={c: float(x) + 0.0 for c, x in zip(coords, v, strict=True)},
                shape_scaled={c: float(x) + 0.0 for c, x in zip(coords, vs, strict=True)},
                node_m=node,
            )
        )
    order = sorted(range(n), key=lambda k: (result_modes[k].wn_hz, an.lam[k]))
    an.reorder(order)
    res = ModalResult(
        model=model.name,
        kinematics=model.kinematics,
        wheels=model.wheels,
        modes=tuple(result_modes[k] for k in order),
        coordinates=coords,
        reference_length_m=ref,
        A=A,
        equilibrium=eq,
    )
    return res, an, outs


def _resolve(
    model: Model | str,
    params: Mapping[str, float] | np.ndarray,
    inputs: Mapping[str, float] | None,
) -> tuple[Model, np.ndarray, Equilibrium]:
    if isinstance(model, str):
        model = _load_model(model)
    p = parameter_vector(model, params)
    input_vector(model, inputs)  # unknown input names are an error before any work
    return model, p, equilibrium(model, p, inputs)


def modes(
    model: Model | str,
    params: Mapping[str, float] | np.ndarray,
    *,
    inputs: Mapping[str, float] | None = None,
    rigid_tol: float = RIGID_TOL,
) -> ModalResult:
    """Modes of ``model`` linearized (by CasADi AD) at its static equilibrium.

    Each mode is a pair of eigenvalues ``s`` of the first-order state matrix
    ``A = [[0, I], [-M^-1 K, -M^-1 C]]``, which gives ``wn = |s|``, ``zeta = -Re(s)/|s|`` and
    ``wd = |Im s|`` as ``control.damp`` reports them. ``M^-1 K`` gives the undamped modes: their
    eigenvalues ``lambda`` (the squared undamped natural frequencies) and shapes. Each undamped
    mode is paired with one eigenvalue pair by the modal assurance criterion (MAC) of its shape
    against the position parts of the eigenvectors of ``A`` (one-to-one, by maximum total MAC).

    Parameters
    ----------
    model : Model or str
        A generated model, or its name (linear kinematics, rigid wheels).
    params : mapping or ndarray
        Parameter values in SI units (a :class:`icsus.params.ParameterSet`, a dict, or a vector in
        ``model.parameter_names`` order).
    inputs : mapping, optional
        Constant inputs (e.g. ``{"Ft2": 1360.0}`` N) held at the equilibrium; default none.
    rigid_tol : float
        Relative tolerance: eigenvalues of ``M^-1 K`` below ``rigid_tol`` times the largest are
        zero-stiffness (rigid) modes.

    Returns
    -------
    ModalResult
        Modes sorted by ``wn_hz``, rigid and divergent first. See :data:`KINDS` for the kinds;
        no figure is ever NaN.

    Raises
    ------
    EquilibriumError
        The geometry has no static equilibrium.
    ParameterError, ModelError
        Missing or bad parameters, unknown inputs, or a model that is not second-order mechanical.
    """
    model, p, eq = _resolve(model, params, inputs)
    return _build(model, p, eq, rigid_tol)[0]


def _eig_derivatives(an: _Analysis, dA: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Derivatives of lambda (M^-1 K) and s (A) along dA, shape (n_p, n) and (n_p, 2n).

    ``dA`` has shape ``(n_p, nx, nx)``. Simple-eigenvalue formula ``d lambda = w^H dX v / (w^H v)``
    with left eigenvectors ``w``.
    """
    n = an.phi.shape[0]
    dKt = -dA[:, n:, :n]
    num = np.einsum("ik,pij,jk->pk", an.psi, dKt, an.phi)
    dlam = num / np.einsum("ik,ik->k", an.psi, an.phi)[None, :]
    vlh = an.vl.conj()
    num_s = np.einsum("ik,pij,jk->pk", vlh, dA, an.vr)
    ds = num_s / np.einsum("ik,ik->k", vlh, an.vr)[None, :]
    return dlam, ds


def mode_sensitivities(
    model: Model | str,
    params: Mapping[str, float] | np.ndarray,
    *,
    inputs: Mapping[str, float] | None = None,
    rigid_tol: float = RIGID_TOL,
) -> ModalSensitivities:
    """Exact derivatives of every mode's frequency and damping ratio with respect to every parameter.

    ``dA/dp`` comes from CasADi AD of the Jacobian (including the shift of the equilibrium,
    ``dA/dx * dx0/dp`` with ``dx0/dp = -A^+ df/dp``); the eigenvalue derivatives from the
    simple-eigenvalue formula ``ds = v^H dA u / (v^H u)`` (``v`` left, ``u`` right eigenvector), for
    ``M^-1 K`` (undamped frequency) and for ``A`` (``wn``, damping ratio, damped frequency). No
    finite differences.

    Parameters
    ----------
    model, params, inputs, rigid_tol
        As for :func:`modes`.

    Returns
    -------
    ModalSensitivities
        Rows in the order of ``modes(model, params).modes``; derivatives in the figure's unit per
        the parameter's SI unit (e.g. Hz per N/m).
    """
    model, p, eq = _resolve(model, params, inputs)
    res, an, (_, A, fp, dAx, dAp) = _build(model, p, eq, rigid_tol)
    nx, npar = model.nx, model.np
    dx0 = -np.linalg.lstsq(A, fp, rcond=None)[0]  # (nx, np); zero when f(x0, u0, p) = 0 for all p
    dvecA = dAp + dAx @ dx0  # (nx*nx, np), column-major vec
    dA = dvecA.T.reshape(npar, nx, nx).transpose(0, 2, 1)
    with np.errstate(divide="ignore", invalid="ignore"):  # defective s = 0 of rigid modes: unused
        dlam, ds = _eig_derivatives(an, dA)
    nm = len(res.modes)
    df = np.zeros((nm, npar))
    dwn = np.zeros((nm, npar))
    dfd = np.zeros((nm, npar))
    dz = np.zeros((nm, npar))
    for k, mode in enumerate(res.modes):
        if mode.kind in ("rigid", "divergent"):
            continue
        df[k] = dlam[:, k] / (4 * math.pi * math.sqrt(an.lam[k]))
        a, b = an.pairs[k]
        s, d = an.s[a], ds[:, a]
        if mode.kind == "oscillatory":
            mag = abs(s)
            dmag = (np.conj(s) * d).real / mag
            dwn[k] = dmag / (2 * math.pi)
            dz[k] = -(d.real * mag - s.real * dmag) / mag**2
            dfd[k] = np.sign(s.imag) * d.imag / (2 * math.pi)
        else:
            s1, s2, d1, d2 = s.real, an.s[b].real, d.real, ds[:, b].real
            prod = s1 * s2
            if prod != 0:
                root = math.sqrt(abs(prod))
                dprod = s1 * d2 + s2 * d1
                dwn[k] = np.sign(prod) * dprod / (2 * root) / (2 * math.pi)
                dz[k] = -(d1 + d2) / (2 * root) + (s1 + s2) * np.sign(prod) * dprod / (4 * root**3)
    return ModalSensitivities(
        modes=res,
        parameter_names=tuple(model.parameter_names),
        wn_hz=dwn,
        damping_ratio=dz,
        damped_frequency_hz=dfd,
        undamped_frequency_hz=df,
        eigenvalue=dlam.T.copy(),
    )


def wheel_rates(model: Model | str, params: Mapping[str, float] | np.ndarray) -> dict[str, float]:
    """The wheel rates at the static equilibrium: the vertical load the suspension puts on each
    wheel per metre of that wheel's rise towards the chassis, the chassis and the other wheel held.

    Rigid wheels: ``dR_i/dzr_i`` (the road under wheel i raised); tyred wheels: ``dN_i/dz_i`` (the
    wheel centre raised; the tyre is not part of the suspension's rate). Both by CasADi AD of
    the model's outputs at rest, for any layout and kinematics (a fork's is
    ``k_fork/cos(rake)**2``; an interconnection's front rate is its rate with the rear held).

    Returns
    -------
    dict
        ``{"front": N/m, "rear": N/m}``.
    """
    if isinstance(model, str):
        model = _load_model(model)
    p = parameter_vector(model, params)
    eq = equilibrium(model, p)
    x = ca.SX.sym("x", model.nx)
    u = ca.SX.sym("u", model.nu)
    out = model.outputs(x, u, ca.DM(p))
    names = list(model.output_names)
    tyred = model.wheels == "tyred"
    rates = {}
    for side, i in (("front", 1), ("rear", 2)):
        load = out[names.index(f"N{i}" if tyred else f"R{i}")]
        if tyred:
            d = ca.jacobian(load, x)[list(model.state_names).index(f"z{i}")]
        else:
            d = ca.jacobian(load, u)[list(model.input_names).index(f"zr{i}")]
        rate = ca.Function("rate", [x, u], [d])(eq.x0, eq.u0)
        rates[side] = float(rate)
    return rates
