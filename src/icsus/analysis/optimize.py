"""Design optimization with IPOPT through CasADi: pitch under traction and braking, comfort-band constraints."""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..engine.model import Model
from ..engine.trajectory import batch, check_names, split_values, start_inputs
from ..engine.trajectory import trajectory_function as _trajectory_function
from ..errors import ManeuverError, ParameterError, SimulationError
from ..inputs.maneuvers import Maneuver, maneuver
from ..inputs.metrics import METRICS, SIGNALS
from ..params import check_sprockets, check_values, derived_names, rederive, variants

__all__ = [
    "DesignVariable",
    "Problem",
    "OptimizationResult",
    "OBJECTIVES",
    "heave_frequency",
    "load_problem",
    "kkt_check",
    "optimize",
]

#: Objectives: objective name -> the metric of :data:`icsus.inputs.metrics.METRICS` whose largest
#: absolute value over the manoeuvres is minimized (its signal and reduction come from there).
OBJECTIVES: dict[str, str] = {
    "peak_abs_theta": "peak_abs_theta",
    "peak_abs_y": "peak_abs_y",
    "abs_final_theta": "final_theta",
}


@dataclass(frozen=True)
class DesignVariable:
    """A design parameter with bounds (SI) and an optional start value."""

    name: str
    lo: float
    hi: float
    start: float | None = None


@dataclass(frozen=True)
class Problem:
    """A design problem (see ``icsus examples``: ``optimize_hybrid.toml`` is the file form).

    Attributes
    ----------
    model : Model
    params : mapping
        SI values of all parameters and manoeuvre magnitudes; design values replace theirs.
    design : list of DesignVariable
    maneuvers : list of Maneuver
    objective : str
        A key of :data:`OBJECTIVES`: the largest over all manoeuvres and grid samples.
    heave_band_hz : (lo, hi) or None
        Bounds on :func:`heave_frequency` (thesis §2 comfort band: 1-1.5 Hz).
    min_wheel_load : float or None
        Lower bound on R1 and R2 at every sample, N (0: the wheels stay on the ground).
    travel_limit : float or None
        Bound on |Dh1| and |Dh2| at every sample, m.
    """

    model: Model
    params: Mapping[str, float]
    design: list[DesignVariable]
    maneuvers: list[Maneuver]
    objective: str = "peak_abs_theta"
    heave_band_hz: tuple[float, float] | None = None
    min_wheel_load: float | None = None
    travel_limit: float | None = None
    name: str = "problem"


@dataclass
class OptimizationResult:
    """IPOPT's answer and its first-order (KKT) check.

    Attributes
    ----------
    design : dict
        Optimal design values, SI.
    objective : float
        Objective at the optimum (rad for pitch, m for heave).
    start_objective : float
        Objective at the start design.
    status : str
        IPOPT's return status; ``success`` is True when it reports a solved problem.
    iterations : int
    stationarity : float
        ``max |grad f + J_g^T lambda_g + lambda_x|`` in the solver's scaled variables.
    complementarity : float
        Largest ``|lambda_i| * distance of constraint i to its nearer bound``.
    primal_infeasibility : float
        Largest constraint violation (scaled units).
    active : list of dict
        Active constraints and bounds: name, value, bound, multiplier.
    heave_frequency_hz : float
        At the optimum.
    """

    design: dict[str, float]
    objective: float
    start_objective: float
    status: str
    success: bool
    iterations: int
    stationarity: float
    complementarity: float
    primal_infeasibility: float
    active: list[dict] = field(default_factory=list)
    heave_frequency_hz: float = float("nan")

    def summary(self) -> str:
        """Readable report."""
        lines = [
            f"IPOPT: {self.status} after {self.iterations} iterations",
            f"objective {self.objective:.6g} (start {self.start_objective:.6g})",
            f"heave frequency {self.heave_frequency_hz:.4f} Hz",
            "design:",
            *(f"  {k} = {v:.6g}" for k, v in self.design.items()),
            f"KKT: stationarity {self.stationarity:.2e}, complementarity "
            f"{self.complementarity:.2e}, primal infeasibility {self.primal_infeasibility:.2e}",
            f"active constraints: {len(self.active)}; the largest multipliers:",
            *(
                f"  {a['name']}: {a['value']:.6g} at {a['bound']:.6g} (multiplier {a['multiplier']:.3e})"
                for a in self.active[:10]
            ),
        ]
        return "\n".join(lines)


def heave_frequency(model: Model, p) -> ca.MX | float:
    """Uncoupled heave natural frequency ``sqrt(-d(yddot)/dy) / (2 pi)``, Hz.

    ``-m d(yddot)/dy`` is the heave stiffness (the sum of the wheel rates for the conventional
    layout); pitch coupling is ignored, as in the comfort-band rule of thumb (thesis §2).
    Symbolic when ``p`` is a CasADi expression, else a float.
    """
    x = ca.MX.sym("x", model.nx)
    u = ca.DM.zeros(model.nu)
    iy = model.state_names.index("y")
    iydot = model.state_names.index("ydot")
    k = -ca.jacobian(model.ode(x, u, p)[iydot], x)[iy]
    k = ca.substitute(k, x, ca.DM.zeros(model.nx))
    f = ca.sqrt(ca.fmax(k, 0.0)) / (2 * math.pi)
    if isinstance(p, ca.MX | ca.SX):
        return f
    return float(ca.evalf(f))


def _float(v, what: str) -> float:
    from ..quantity import as_number

    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ParameterError(f"{what} must be a finite number, not {v!r:.40}")
    f = as_number(v, what)
    if not math.isfinite(f):
        raise ParameterError(f"{what} must be a finite number, not {v!r}")
    return f


def load_problem(path: str | os.PathLike[str]) -> Problem:
    """Read a design problem from TOML.

    Keys: ``model`` (name), ``kinematics``, ``wheels``, ``front`` (swingarm or fork, as
    ``--front``), ``drive`` (chain or shaft, overriding
    the set's), ``params`` (built-in set or a TOML file,
    relative to the problem file), ``[set]`` overrides, ``objective``, ``[[design]]`` tables with
    ``name, lo, hi`` (SI) and optional ``start``, ``[[maneuver]]`` tables with ``name``, optional
    ``duration, n_samples, ramp_s`` and any setting of the manoeuvre (as ``--setting``), and ``[constraints]`` with ``heave_band_hz = [lo, hi]``,
    ``min_wheel_load`` (N), ``travel_limit`` (m).

    Raises
    ------
    ParameterError
        On a malformed file, an unknown key, model, parameter or manoeuvre.
    """
    from ..engine.model import model as _model
    from ..limits import read_text_file
    from ..params import builtin_names, load_params, parse_document

    label = os.fspath(path)
    data = parse_document(read_text_file(path, "problem file"), label, json_ok=False)
    unknown = sorted(set(data) - set(_PROBLEM_TYPES))
    if unknown:
        raise ParameterError(f"{label}: unknown key(s) {', '.join(unknown)}")
    for key, value in data.items():
        want, item = _PROBLEM_TYPES[key]
        if not isinstance(value, want) or (
            item is not None and not all(isinstance(v, item) for v in value)
        ):
            shape = f"a list of tables ([[{key}]])" if item is dict else _TYPE_NAMES[want]
            raise ParameterError(
                f"{label}: {key} must be {shape}, not {type(value).__name__} {value!r:.40}"
            )
    if "model" not in data:
        raise ParameterError(f"{label}: missing key 'model'")
    m = _model(
        data["model"],
        data.get("kinematics", "linear"),
        data.get("wheels", "rigid"),
        front=data.get("front", "swingarm"),
    )
    src = data.get("params", "sport")
    overrides = {k: v for k, v in data.get("set", {}).items()}
    drive = data.get("drive")
    if src in builtin_names():
        ps = load_params(builtin=src, overrides=overrides, drive=drive)
    else:
        ps = load_params(
            os.path.join(os.path.dirname(label), src), overrides=overrides, drive=drive
        )
    mans = _problem_maneuvers(data, label)
    design = _problem_design(data, label)
    c = data.get("constraints", {})
    extra = sorted(set(c) - {"heave_band_hz", "min_wheel_load", "travel_limit"})
    if extra:
        raise ParameterError(f"{label}: unknown constraint(s) {', '.join(extra)}")
    band = c.get("heave_band_hz")
    if band is not None:
        if not (isinstance(band, list) and len(band) == 2):
            raise ParameterError(f"{label}: heave_band_hz must be [lo, hi]")
        band = (_float(band[0], "heave_band_hz"), _float(band[1], "heave_band_hz"))
    return _validated(
        Problem(
            model=m,
            params=ps,
            design=design,
            maneuvers=mans,
            objective=data.get("objective", "peak_abs_theta"),
            heave_band_hz=band,
            min_wheel_load=_float(c["min_wheel_load"], "min_wheel_load")
            if "min_wheel_load" in c
            else None,
            travel_limit=_float(c["travel_limit"], "travel_limit") if "travel_limit" in c else None,
            name=data.get("name", os.path.basename(label)),
        )
    )


def _problem_maneuvers(data: dict, label: str) -> list[Maneuver]:
    """The ``[[maneuver]]`` tables of a problem file: the time grid, then the manoeuvre's
    settings (those of ``--setting``): one vocabulary."""
    mans = []
    grid_keys = ("duration", "n_samples", "ramp_s")
    for t in data.get("maneuver", []):
        settings = {k: v for k, v in t.items() if k != "name" and k not in grid_keys}
        try:
            mans.append(
                maneuver(
                    t.get("name", "?"),
                    **{k: t[k] for k in grid_keys if k in t},
                    settings=settings,
                )
            )
        except ManeuverError as exc:
            raise ManeuverError(f"{label}: [[maneuver]] {exc}") from None
    if not mans:
        raise ParameterError(f"{label}: give at least one [[maneuver]]")
    return mans


def _problem_design(data: dict, label: str) -> list[DesignVariable]:
    """The ``[[design]]`` tables of a problem file."""
    design = []
    for t in data.get("design", []):
        extra = sorted(set(t) - {"name", "lo", "hi", "start"})
        if extra or "name" not in t:
            raise ParameterError(
                f"{label}: each [[design]] needs name, lo, hi (and optional start)"
            )
        n = t["name"]
        lo, hi = _float(t.get("lo"), f"{n}.lo"), _float(t.get("hi"), f"{n}.hi")
        start = _float(t["start"], f"{n}.start") if "start" in t else None
        design.append(DesignVariable(n, lo, hi, start))
    return design


# key of a problem file -> (type, type of the list items or None)
_PROBLEM_TYPES: dict[str, tuple[type, type | None]] = {
    "model": (str, None),
    "kinematics": (str, None),
    "wheels": (str, None),
    "front": (str, None),
    "drive": (str, None),
    "params": (str, None),
    "set": (dict, None),
    "objective": (str, None),
    "design": (list, dict),
    "maneuver": (list, dict),
    "constraints": (dict, None),
    "name": (str, None),
}
_TYPE_NAMES = {str: "a string", dict: "a table", list: "a list"}


def _validated(pb: Problem) -> Problem:
    if pb.objective not in OBJECTIVES:
        raise ParameterError(
            f"unknown objective {pb.objective!r}; choose one of: {', '.join(OBJECTIVES)}"
        )
    if not pb.design:
        raise ParameterError("give at least one design variable")
    if not pb.maneuvers:
        raise ParameterError("give at least one manoeuvre")
    pb = dataclasses.replace(pb, maneuvers=[batch(man) for man in pb.maneuvers])
    for man in pb.maneuvers:
        check_names(pb.model, man, [d.name for d in pb.design], pb.params)
    for d in pb.design:
        if d.name not in pb.model.parameter_names:
            raise ParameterError(
                f"design variable {d.name!r} is not a parameter of model {pb.model.name!r}"
            )
        check_values(d.name, [d.lo, d.hi], f"design variable {d.name} bounds")
        for bound in (d.lo, d.hi):  # the sprockets at each bound (the radii: the worst case)
            check_sprockets({**pb.params, d.name: bound}, f"design variable {d.name} bounds")
        if not d.hi > d.lo:
            raise ParameterError(f"design variable {d.name}: need lo < hi, not {d.lo}:{d.hi}")
        if d.start is not None and not d.lo <= d.start <= d.hi:
            raise ParameterError(
                f"design variable {d.name}: start {d.start} outside [{d.lo}, {d.hi}]"
            )
    if pb.travel_limit is not None and pb.travel_limit <= 0:
        raise ParameterError("travel_limit must be > 0")
    return pb


def _build(pb: Problem):
    """The NLP in scaled variables w = [z (design mapped to [0, 1]), s (objective epigraph)]."""
    model = pb.model
    nd = len(pb.design)
    z = ca.MX.sym("z", nd)
    s = ca.MX.sym("s")
    lo = np.array([d.lo for d in pb.design])
    hi = np.array([d.hi for d in pb.design])
    dv = lo + (hi - lo) * z
    start = np.array([d.start if d.start is not None else pb.params[d.name] for d in pb.design])
    start = np.clip(start, lo, hi)
    g, glo, ghi, gname = [], [], [], []
    sig, red = METRICS[OBJECTIVES[pb.objective]][:2]
    which = "all" if red == "peak_abs" else "final"
    row_obj = SIGNALS.index(sig)
    dnames = [d.name for d in pb.design]
    derived = derived_names(pb.params)
    weight = abs(float(pb.params["m"] * pb.params["g"])) if "m" in pb.params else 1.0
    p_expr = None
    for man in pb.maneuvers:
        p0, a0 = split_values(model, man, pb.params)
        # the parameter pipeline: derived defaults follow the design values (symbolically)
        sym = {n: ca.MX(float(v)) for n, v in pb.params.items()}
        sym.update({n: dv[j] for j, n in enumerate(dnames)})
        rederive(sym, derived, dnames, xp=ca)
        p_expr = ca.vertcat(*[sym[n] for n in model.parameter_names])
        cols = variants(pb.params, dnames, start[None, :], where="design start")
        pstart = np.array([float(cols[n][0]) for n in model.parameter_names])
        x0, jp = start_inputs(model, pstart)
        F = _trajectory_function(model, man, tol=1e-10, name=f"traj_{man.name.replace('-', '_')}")
        S = F(p_expr, a0, x0, jp)
        obj = S[row_obj, :] if which == "all" else S[row_obj, -1]
        n = obj.numel()
        g += [obj.T - s, -obj.T - s]
        glo += [-np.inf] * (2 * n)
        ghi += [0.0] * (2 * n)
        gname += [f"{man.name}: {sig}[{k}] <= s" for k in range(n)]
        gname += [f"{man.name}: -{sig}[{k}] <= s" for k in range(n)]
        if pb.min_wheel_load is not None:
            for r in ("R1", "R2"):
                v = S[SIGNALS.index(r), :].T / weight
                g.append(v)
                glo += [pb.min_wheel_load / weight] * v.numel()
                ghi += [np.inf] * v.numel()
                gname += [f"{man.name}: {r}[{k}]/(m g) >= min" for k in range(v.numel())]
        if pb.travel_limit is not None:
            for r in ("Dh1", "Dh2"):
                v = S[SIGNALS.index(r), :].T / pb.travel_limit
                g.append(v)
                glo += [-1.0] * v.numel()
                ghi += [1.0] * v.numel()
                gname += [f"{man.name}: |{r}[{k}]|/limit <= 1" for k in range(v.numel())]
    if pb.heave_band_hz is not None:
        g.append(heave_frequency(model, p_expr))
        glo.append(pb.heave_band_hz[0])
        ghi.append(pb.heave_band_hz[1])
        gname.append("heave frequency (Hz) in band")
    names = model.statics_names
    if "residual_moment" in names and model.equilibrium_condition != "0":
        r = model.statics(p_expr)[names.index("residual_moment")] / (
            weight * float(pb.params["L1"])
        )
        g.append(r)
        glo.append(0.0)
        ghi.append(0.0)
        gname.append("pitch-free static equilibrium (residual moment / (m g L1)) = 0")
    w = ca.vertcat(z, s)
    G = ca.vertcat(*g)
    return w, s, G, np.array(glo), np.array(ghi), gname, lo, hi, start, dv


def kkt_check(
    f, w, G, wopt, lam_g, lam_x, xbounds, gbounds
) -> tuple[float, float, float, np.ndarray]:
    """First-order (KKT) residuals of an ``nlpsol`` answer, in CasADi's sign convention.

    Parameters
    ----------
    f, w, G : casadi.MX
        Objective, decision vector and constraint vector of the NLP.
    wopt, lam_g, lam_x : numpy.ndarray
        The solver's ``x``, ``lam_g`` and ``lam_x``.
    xbounds, gbounds : (lower, upper) arrays
        Bounds on ``w`` and on ``G``.

    Returns
    -------
    (stationarity, complementarity, primal infeasibility, G at wopt)
        ``max |grad f + J_g^T lam_g + lam_x|``; the largest ``|lambda_i|`` times the distance
        of constraint or bound i to its nearer bound; the largest bound violation.
    """
    (lbx, ubx), (glo, ghi) = xbounds, gbounds
    kkt = ca.Function("kkt", [w], [ca.gradient(f, w), ca.jacobian(G, w), G])
    gf, Jg, gv = (np.array(v) for v in kkt(wopt))
    gf = gf.ravel()
    gv = gv.ravel()
    stat = float(np.abs(gf + Jg.T @ lam_g + lam_x).max())
    dist = np.minimum(np.abs(gv - glo), np.abs(ghi - gv))
    comp_g = np.abs(lam_g) * np.where(np.isfinite(dist), dist, 0.0)
    distx = np.minimum(np.abs(wopt - lbx), np.abs(ubx - wopt))
    comp_x = np.abs(lam_x) * np.where(np.isfinite(distx), distx, 0.0)
    infeas = float(np.max(np.r_[0.0, glo - gv, gv - ghi]))
    return stat, float(np.max(np.r_[comp_g, comp_x])), infeas, gv


def optimize(
    pb: Problem, *, tol: float = 1e-8, print_level: int = 0, max_iter: int = 500
) -> OptimizationResult:
    """Solve a design problem with IPOPT (through CasADi ``nlpsol``) and check its KKT conditions.

    The objective's maximum over samples is written exactly as an epigraph: minimize ``s`` with
    ``-s <= q(t_k) <= s`` at every sample of every manoeuvre. Gradients are CasADi AD through
    CVODES; the Hessian is IPOPT's limited-memory approximation.

    Parameters
    ----------
    pb : Problem
    tol : float
        IPOPT convergence tolerance.
    print_level : int
        IPOPT verbosity (0 silent).
    max_iter : int

    Returns
    -------
    OptimizationResult

    Raises
    ------
    SimulationError
        When IPOPT fails (infeasible problem, restoration failure).
    """
    pb = _validated(pb)
    w, s, G, glo, ghi, gname, lo, hi, start, dv = _build(pb)
    z0 = (start - lo) / (hi - lo)
    s0 = _start_objective(w, G, gname, z0)
    nd = len(pb.design)
    scale = max(abs(s0), 1e-12)
    nlp = {"x": w, "f": s / scale, "g": G}
    opts = {
        "ipopt.tol": tol,
        "ipopt.print_level": print_level,
        "ipopt.max_iter": max_iter,
        "ipopt.hessian_approximation": "limited-memory",
        "ipopt.sb": "yes",
        "print_time": False,
    }
    solver = ca.nlpsol("design", "ipopt", nlp, opts)
    lbx = np.r_[np.zeros(nd), -np.inf]
    ubx = np.r_[np.ones(nd), np.inf]
    sol = solver(x0=np.r_[z0, s0 * 1.01], lbx=lbx, ubx=ubx, lbg=glo, ubg=ghi)
    st = solver.stats()
    status = st.get("return_status", "?")
    if status in ("Infeasible_Problem_Detected", "Restoration_Failed", "Invalid_Number_Detected"):
        raise SimulationError(f"IPOPT failed on problem {pb.name!r}: {status}")
    wopt = np.array(sol["x"]).ravel()
    wopt[:nd] = np.clip(wopt[:nd], 0.0, 1.0)  # IPOPT relaxes bounds by up to its tolerance
    lam_g = np.array(sol["lam_g"]).ravel()
    lam_x = np.array(sol["lam_x"]).ravel()
    stat, complementarity, infeas, gv = kkt_check(
        s / scale, w, G, wopt, lam_g, lam_x, (lbx, ubx), (glo, ghi)
    )
    active = _active_set(pb, gname, gv, (glo, ghi), lam_g, wopt, lam_x, (lo, hi))
    design = {d.name: float(lo[j] + (hi[j] - lo[j]) * wopt[j]) for j, d in enumerate(pb.design)}
    cols = variants(pb.params, list(design), np.array([list(design.values())]), where="design")
    p_opt = np.array([float(cols[n][0]) for n in pb.model.parameter_names])
    return OptimizationResult(
        design=design,
        objective=float(wopt[-1]),
        start_objective=s0,
        status=status,
        success=bool(st.get("success", False)),
        iterations=int(st.get("iter_count", -1)),
        stationarity=stat,
        complementarity=complementarity,
        primal_infeasibility=infeas,
        active=active,
        heave_frequency_hz=heave_frequency(pb.model, p_opt),
    )


def _start_objective(w: ca.MX, G: ca.MX, gname: list[str], z0: np.ndarray) -> float:
    """The objective at the start ``z0``: the largest of the epigraph's rows at ``s = 0``."""
    fG = ca.Function("G", [w], [G])
    g0 = np.array(fG(np.r_[z0, 0.0])).ravel()
    obj_rows = [i for i, n in enumerate(gname) if "<= s" in n]
    return float(np.max(-g0[obj_rows])) if obj_rows else 0.0  # at s = 0: g = +-q


def _active_set(
    pb: Problem,
    gname: list[str],
    gv: np.ndarray,
    gbounds: tuple[np.ndarray, np.ndarray],
    lam_g: np.ndarray,
    wopt: np.ndarray,
    lam_x: np.ndarray,
    xbounds: tuple[np.ndarray, np.ndarray],
) -> list[dict]:
    """The constraints and design bounds at their bound with a multiplier, the largest first
    (``gv``: the constraints' values at ``wopt``; ``xbounds``: the design's SI ranges)."""
    glo, ghi = gbounds
    lo, hi = xbounds
    nd = len(pb.design)
    active = []
    near = np.minimum(np.abs(gv - glo), np.abs(ghi - gv)) <= 1e-6
    for i in np.flatnonzero(near & (np.abs(lam_g) > 1e-6)):
        b = glo[i] if abs(gv[i] - glo[i]) < abs(ghi[i] - gv[i]) else ghi[i]
        active.append(
            {
                "name": gname[i],
                "value": float(gv[i]),
                "bound": float(b),
                "multiplier": float(lam_g[i]),
            }
        )
    for j in range(nd):
        if abs(lam_x[j]) > 1e-6 and min(wopt[j], 1 - wopt[j]) <= 1e-6:
            d = pb.design[j]
            at = d.lo if wopt[j] < 0.5 else d.hi
            active.append(
                {
                    "name": f"bound of {d.name}",
                    "value": float(lo[j] + (hi[j] - lo[j]) * wopt[j]),
                    "bound": at,
                    "multiplier": float(lam_x[j]),
                }
            )
    active.sort(key=lambda a: -abs(a["multiplier"]))
    return active


def objective_and_feasibility(
    pb: Problem, design: Mapping[str, float], *, tol: float = 1e-6
) -> tuple[float, bool]:
    """Objective and feasibility of a design, by simulation (for checking an optimum)."""
    w, s, G, glo, ghi, gname, lo, hi, start, dv = _build(pb)
    z = np.array([(design[d.name] - d.lo) / (d.hi - d.lo) for d in pb.design])
    g = np.array(ca.Function("G", [w], [G])(np.r_[z, 0.0])).ravel()
    obj_rows = np.array([("<= s" in n) for n in gname])
    value = float(np.max(-g[obj_rows]))  # at s = 0 the rows are +-q
    other = ~obj_rows
    feasible = bool(np.all(g[other] >= glo[other] - tol) and np.all(g[other] <= ghi[other] + tol))
    feasible &= all(d.lo <= design[d.name] <= d.hi for d in pb.design)
    return value, feasible
