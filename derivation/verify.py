"""Verification: every transcribed thesis equation against the derivation, by computation.

For each key of :data:`derivation.thesis.TRANSCRIPTION` this module builds the derived counterpart
from the stages (kinematics, free bodies, balances, equations of motion) of the thesis's own concept,
the ``interconnected`` layout, and assigns a status computed by sympy:

* ``identical``  -- ``simplify((lhs - rhs)_thesis - (lhs - rhs)_derived) == 0``;
* ``equivalent`` -- zero only after a stated substitution (the thesis has no brakes and a flat road,
  and eq 35 identifies the travels with y_i);
* ``differs``    -- with the simplified residual (thesis minus derived, after the substitution).

It also checks the dimensional consistency of both sides of both forms with the SI dimension system
of sympy.physics.units, and whether each equation follows from the thesis's own preceding ones (where
an error enters versus where it is inherited).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import sympy as sp
from sympy.physics.units.systems.si import dimsys_SI

from . import balances, equations_of_motion, free_bodies, kinematics
from .algebra import Ramp
from .symbols import S, dimension_of
from .thesis import CHAIN_RELATIONS, TRANSCRIPTION, Printed

__all__ = [
    "Record",
    "derived_equations",
    "dimensions",
    "dimension_check",
    "DimensionCheck",
    "check",
    "verify_all",
    "DimensionError",
    "DimensionUndetermined",
]

DEFINITIONS = {sp.Symbol("G", real=True): S.m * S.g}
THESIS_SCOPE = {S.Fb1: 0, S.Fb2: 0, S.zr1: 0, S.zr2: 0, S.zr1dot: 0, S.zr2dot: 0}
TRAVEL_IDENTITY = {S.Dh1: S.y1, S.Dh2: S.y2, S.Dh1dot: S.y1dot, S.Dh2dot: S.y2dot}


class DimensionError(ValueError):
    """An expression adds terms of different dimensions: it is dimensionally inconsistent."""


class DimensionUndetermined(ValueError):
    """The dimension of an expression cannot be found: an unknown symbol, a function of a
    dimensioned argument, a symbolic exponent or an unsupported construct. Never "consistent"."""


Dims = dict  # base dimension name (``mass``, ``length``, ``time``, ...) -> nonzero exponent

#: SI base units of sympy's base dimensions, in the order they are printed (kg, m, s first).
BASE_UNITS = {
    "mass": "kg",
    "length": "m",
    "time": "s",
    "current": "A",
    "temperature": "K",
    "amount_of_substance": "mol",
    "luminous_intensity": "cd",
}

#: Named units for the dimensions that occur in the balances, for readable reports.
NAMED_UNITS = {
    (("mass", 1), ("length", 1), ("time", -2)): "N",
    (("mass", 1), ("length", 2), ("time", -2)): "N·m",
    (("mass", 1), ("time", -2)): "N/m",
    (("mass", 1), ("time", -1)): "N·s/m",
    (("mass", 1), ("length", 2)): "kg·m²",
    (("length", 1), ("time", -1)): "m/s",
    (("length", 1), ("time", -2)): "m/s²",
    (("time", -1),): "1/s",
}

_SUPERSCRIPT = str.maketrans("-0123456789/", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹ᐟ")


def _clean(d: Dims) -> Dims:
    return {k: v for k, v in d.items() if v != 0}


def _times(a: Dims, b: Dims, power: sp.Rational = sp.S.One) -> Dims:
    out = dict(a)
    for k, v in b.items():
        out[k] = out.get(k, 0) + v * power
    return _clean(out)


def _symbol_dims(e: sp.Symbol) -> Dims:
    try:
        dim = dimension_of(e)
    except KeyError as exc:
        raise DimensionUndetermined(f"unknown symbol {e} (not in the symbol table)") from exc
    deps = dimsys_SI.get_dimensional_dependencies(dim)
    return _clean({str(k.name): sp.nsimplify(v) for k, v in deps.items()})


def _dims(e: sp.Expr) -> Dims:
    """Full SI exponents of ``e``: negative ones are kept, so seconds never vanish."""
    if isinstance(e, sp.Symbol):
        return _symbol_dims(e)
    if e.is_number:
        return {}
    if isinstance(e, sp.Add):
        ds = [_dims(a) for a in e.args]
        for a, d in zip(e.args, ds, strict=True):
            if d != ds[0]:
                raise DimensionError(f"adds {_fmt(ds[0])} to {_fmt(d)} (term {a})")
        return ds[0]
    if isinstance(e, sp.Mul):
        out: Dims = {}
        for a in e.args:
            out = _times(out, _dims(a))
        return out
    if isinstance(e, sp.Pow):
        if not e.exp.is_number:
            raise DimensionUndetermined(f"symbolic exponent in {e}")
        return _times({}, _dims(e.base), sp.nsimplify(e.exp))
    if isinstance(e, Ramp):
        e = e.as_max()
    if isinstance(e, (sp.Max, sp.Min)):  # the nonlinear laws: a literal 0 fits any dimension
        ds = [_dims(a) for a in e.args if not (a.is_number and a == 0)]
        for a, d in zip(e.args, ds, strict=False):
            if d != ds[0]:
                raise DimensionError(f"{e.func.__name__} of {_fmt(ds[0])} and {_fmt(d)} ({a})")
        return ds[0] if ds else {}
    if isinstance(e, sp.Function):
        for a in e.args:
            if _dims(a):
                raise DimensionUndetermined(f"{e.func.__name__} of a dimensioned argument {a}")
        return {}
    raise DimensionUndetermined(f"cannot find the dimension of {type(e).__name__}")


def _ordered(d: Dims) -> list[tuple[str, sp.Rational]]:
    order = list(BASE_UNITS)
    return sorted(_clean(d).items(), key=lambda kv: (order.index(kv[0]), kv[0]))


def _fmt(d: Dims) -> str:
    """Readable SI units, e.g. ``kg·m·s⁻² (N)``; ``1`` for a dimensionless quantity."""
    items = _ordered(d)
    if not items:
        return "1"
    text = "·".join(
        BASE_UNITS[k] + ("" if v == 1 else str(v).translate(_SUPERSCRIPT)) for k, v in items
    )
    named = NAMED_UNITS.get(tuple((k, int(v)) for k, v in items if v == int(v)))
    return f"{text} ({named})" if named else text


def exponents(d: Dims) -> dict[str, str]:
    """The SI exponents as JSON-friendly ``{unit: exponent}``, e.g. ``{"kg": "1", "s": "-2"}``."""
    return {BASE_UNITS[k]: str(v) for k, v in _ordered(d)}


@dataclass(frozen=True)
class DimensionCheck:
    """The dimensional verdict on one equation."""

    status: str  # consistent | inconsistent | undetermined
    text: str  # readable units of both sides, or the reason
    exponents: dict = field(default_factory=dict)  # SI exponents when consistent

    @property
    def consistent(self) -> bool | None:
        """True, False, or None when the dimension cannot be determined."""
        return {"consistent": True, "inconsistent": False}.get(self.status)


def dimension_check(eq: sp.Eq) -> DimensionCheck:
    """Dimensional verdict on an equation, with full SI exponents (time included)."""
    try:
        lhs, rhs = _dims(eq.lhs), _dims(eq.rhs)
    except DimensionUndetermined as exc:
        return DimensionCheck("undetermined", str(exc))
    except DimensionError as exc:
        return DimensionCheck("inconsistent", str(exc))
    if eq.rhs == 0 or lhs == rhs:
        return DimensionCheck("consistent", _fmt(lhs), exponents(lhs))
    return DimensionCheck("inconsistent", f"left side {_fmt(lhs)}, right side {_fmt(rhs)}")


def dimensions(eq: sp.Eq) -> tuple[bool | None, str]:
    """Dimensional consistency of an equation: (True/False, or None when undetermined; readable
    units or the reason)."""
    c = dimension_check(eq)
    return c.consistent, c.text


def _kinematic_equations(fr, re) -> dict[str, sp.Eq]:
    """Eqs 1-7 derived: the swingarms' heights, angle changes and lever travels."""
    return {
        "1": sp.Eq(S.h1_, fr.h_exact),
        "2": sp.Eq(S.h1_ + S.Dh1, fr.h_taylor),
        "3a": sp.Eq(S.Dh1, fr.dh_of_dalpha),
        "3": sp.Eq(S.Dalpha1, fr.dalpha_of_dh),
        "4": sp.Eq(S.Ds1, fr.ds_of_dh),
        "5": sp.Eq(S.h2_, re.h_exact),
        "5a": sp.Eq(S.h2_ + S.Dh2, re.h_taylor),
        "6a": sp.Eq(S.Dh2, re.dh_of_dalpha),
        "6": sp.Eq(S.Dalpha2, re.dalpha_of_dh),
        "7": sp.Eq(S.Ds2, re.ds_of_dh),
    }


def _wheel_loads(arms, sf, to_ds: dict) -> dict[str, sp.Expr]:
    """The wheel loads of the arms' balances: in F_i (``R1``), in F (``R1F``), with F in the lever
    travels Ds (``R1ds``) and in the wheel travels Dh (``R1dh``); the same for the rear."""
    F = sf.F.subs(to_ds)
    R1 = arms["front"].wheel_load  # in F1
    R2 = arms["rear"].wheel_load  # in F2
    R1F, R2F = R1.subs(S.F1, S.F), R2.subs(S.F2, S.F)
    return {
        "R1": R1,
        "R2": R2,
        "R1F": R1F,
        "R2F": R2F,
        "R1ds": R1F.subs(S.F, F),
        "R2ds": R2F.subs(S.F, F),
        "R1dh": R1F.subs(S.F, sf.F),
        "R2dh": R2F.subs(S.F, sf.F),
    }


def _force_equations(arms, sf, to_ds: dict, loads: dict[str, sp.Expr]) -> dict[str, sp.Eq]:
    """Eqs 8-20 derived: the wheel loads of the arms, the spring and damper forces."""
    return {
        "8": sp.Eq(S.R1, sp.solve(arms["front"].vertical, S.R1)[0]),
        "9": sp.Eq(S.R1, loads["R1"]),
        "8b": sp.Eq(S.N2, arms["rear"].pivot_vertical),
        "9b": sp.Eq(S.R2, loads["R2"]),
        "10": sp.Eq(S.Fk1, sf.Fk1.subs(to_ds)),
        "11": sp.Eq(S.Fk2, sf.Fk2.subs(to_ds)),
        "12": sp.Eq(S.Fd1, sf.Fd1.subs(to_ds)),
        "13": sp.Eq(S.Fd2, sf.Fd2.subs(to_ds)),
        "14": sp.Eq(S.F1, S.Fk1 + S.Fd1),
        "14a": sp.Eq(S.F1, sf.F1.subs(to_ds)),
        "15": sp.Eq(S.F2, S.Fk2 + S.Fd2),
        "15a": sp.Eq(S.F2, sf.F2.subs(to_ds)),
        "16a": sp.Eq(S.F1, S.F2)
        if sp.expand(sf.F1 - sf.F2) == 0
        else sp.Eq(S.F1 - S.F2, sf.F1 - sf.F2),
        "16": sp.Eq(S.F, sf.F.subs(to_ds)),
        "17": sp.Eq(S.R1, loads["R1F"]),
        "18": sp.Eq(S.R2, loads["R2F"]),
        "19": sp.Eq(S.R1, loads["R1ds"]),
        "20": sp.Eq(S.R2, loads["R2ds"]),
    }


def _balance_equations(fr, re, loads: dict[str, sp.Expr]) -> dict[str, sp.Eq]:
    """Eqs 21-37 derived: the whole body's balances with the wheel loads, and the chassis's
    coordinates."""
    wb = balances.derive()
    sub = equations_of_motion.chassis_substitution()
    heave = lambda r1, r2: sp.Eq(wb.heave.lhs, wb.heave.rhs.subs({S.R1: r1, S.R2: r2}))  # noqa: E731
    pitch = lambda r1, r2: sp.Eq(wb.pitch.lhs, wb.pitch.rhs.subs({S.R1: r1, S.R2: r2}))  # noqa: E731
    R1ds, R2ds, R1dh, R2dh = (loads[k] for k in ("R1ds", "R2ds", "R1dh", "R2dh"))
    y_of_dh = {S.Dh1: S.y1, S.Dh2: S.y2, S.Dh1dot: S.y1dot, S.Dh2dot: S.y2dot}
    theta_sol = sp.solve(
        [sp.Eq(S.y1, S.y - S.L1 * S.theta), sp.Eq(S.y2, S.y + S.L2 * S.theta)],
        [S.y, S.theta],
        dict=True,
    )[0]
    return {
        "21": wb.heave,
        "22": heave(R1ds, R2ds),
        "23": heave(R1ds, R2ds),
        "24": heave(R1ds, R2ds),
        "25": sp.Eq(S.Ds1, fr.ds_of_dh),
        "26": sp.Eq(S.Ds2, re.ds_of_dh),
        "27": sp.Eq(S.Ds1dot, fr.ds_of_dh.subs(S.Dh1, S.Dh1dot)),
        "28": sp.Eq(S.Ds2dot, re.ds_of_dh.subs(S.Dh2, S.Dh2dot)),
        "29": heave(R1dh, R2dh),
        "30": wb.surge,
        "31": wb.pitch,
        "31a": pitch(R1ds, R2ds),
        "31b": pitch(R1ds, R2ds),
        "32": pitch(R1dh, R2dh),
        "33": sp.Eq(S.y1, sub[S.Dh1] + S.zr1),
        "34": sp.Eq(S.y2, sub[S.Dh2] + S.zr2),
        "35": sp.Eq(S.theta, theta_sol[S.theta]),
        "35a": sp.Eq(S.y1, sp.solve(sp.Eq(S.Dh1, S.y1 - S.zr1), S.y1)[0]),
        "35b": sp.Eq(S.y2, sp.solve(sp.Eq(S.Dh2, S.y2 - S.zr2), S.y2)[0]),
        "35c": sp.Eq(S.y1dot, sp.solve(sp.Eq(S.Dh1dot, S.y1dot - S.zr1dot), S.y1dot)[0]),
        "35d": sp.Eq(S.y2dot, sp.solve(sp.Eq(S.Dh2dot, S.y2dot - S.zr2dot), S.y2dot)[0]),
        "36": sp.Eq(wb.heave.lhs, heave(R1dh, R2dh).rhs.subs(y_of_dh)),
        "37": sp.Eq(wb.pitch.lhs, pitch(R1dh, R2dh).rhs.subs(y_of_dh)),
    }


def derived_equations() -> dict[str, sp.Eq]:
    """The derived counterpart of every transcribed equation (interconnected layout, the thesis concept)."""
    kin = kinematics.derive()
    fr, re = kin["front"], kin["rear"]
    arms = free_bodies.swingarm_balances()
    layout = free_bodies.LAYOUTS["interconnected"]
    sf = free_bodies.spring_forces(layout)
    # lever travels back in terms of Ds (the thesis writes eqs 10-24 in Ds)
    to_ds = {
        S.Dh1: S.Ds1 / fr.beta,
        S.Dh2: S.Ds2 / re.beta,
        S.Dh1dot: S.Ds1dot / fr.beta,
        S.Dh2dot: S.Ds2dot / re.beta,
    }
    loads = _wheel_loads(arms, sf, to_ds)
    return {
        **_kinematic_equations(fr, re),
        **_force_equations(arms, sf, to_ds, loads),
        **_balance_equations(fr, re, loads),
    }


@dataclass
class Record:
    equation: str
    status: str  # identical | equivalent | differs
    substitution: str
    residual: str
    dimensionally_consistent: bool | None  # of the thesis's form; None: undetermined
    dimensions_thesis: str
    derived_dimensionally_consistent: bool | None
    dimensions_derived: str
    thesis: str
    thesis_latex: str
    derived: str
    derived_latex: str
    reading: str
    follows_from_thesis: bool | None  # does the thesis's own step from its sources hold?
    thesis_step: str
    note: str = ""
    extra: dict = field(default_factory=dict)
    dimension_status: str = ""  # consistent | inconsistent | undetermined (thesis form)
    derived_dimension_status: str = ""
    dimension_exponents: dict = field(default_factory=dict)  # SI exponents, e.g. {"s": "-2"}

    def as_json(self) -> dict:
        return {
            "equation": self.equation,
            "status": self.status,
            "dimensionally_consistent": self.dimensionally_consistent,
            "residual": self.residual,
            "substitution": self.substitution,
            "dimension_status": self.dimension_status,
            "dimensions_thesis": self.dimensions_thesis,
            "dimension_exponents": self.dimension_exponents,
            "derived_dimension_status": self.derived_dimension_status,
            "derived_dimensionally_consistent": self.derived_dimensionally_consistent,
            "dimensions_derived": self.dimensions_derived,
            "thesis": self.thesis,
            "derived": self.derived,
            "reading": self.reading,
            "follows_from_thesis": self.follows_from_thesis,
            "thesis_step": self.thesis_step,
            "note": self.note,
        }


@dataclass(frozen=True)
class _Pair:
    """Two sides of an equation that must not collapse to True/False when substituted."""

    lhs: sp.Expr
    rhs: sp.Expr

    def has(self, *x: sp.Basic) -> bool:
        return self.lhs.has(*x) or self.rhs.has(*x)


def _zero(e: sp.Expr) -> bool:
    """Exact zero test. Every equation here is rational in its symbols and in cos/sin of the fixed
    angles, which ``cancel`` treats as independent generators; that is exact for these forms and far
    cheaper than ``simplify`` (whose trig search took minutes). A value far from zero at one point
    (:func:`_clearly_nonzero`) settles "not zero" first, without the ``cancel``."""
    e = sp.expand(e)
    return e == 0 or (not _clearly_nonzero(e) and _cancelled(e) == 0)


def _clearly_nonzero(e: sp.Expr) -> bool:
    """True when ``e`` evaluates, in 30-digit arithmetic at a fixed rational point (every symbol
    in (1, 2)), to a finite real value far from zero: then ``e`` is not identically zero. False
    says nothing (a zero, a pole, a coincidental root): the exact test decides."""
    names = sorted(e.free_symbols, key=str)
    point = {x: sp.Float(sp.Rational(100 + (37 * j) % 89, 97), 30) for j, x in enumerate(names)}
    try:
        value = sp.N(e.xreplace(point), 30)
    except (ArithmeticError, TypeError, ValueError):
        return False
    return bool(value.is_real and value.is_finite and abs(value) > 1e-12)


@functools.lru_cache(maxsize=256)
def _cancelled(e: sp.Expr) -> sp.Expr:
    return sp.cancel(e)


def _tidy(e: sp.Expr) -> sp.Expr:
    """The residual as the zero test saw it: expanded (a differing equation is settled by
    :func:`_clearly_nonzero` before any ``cancel``, and none is run for display)."""
    return sp.expand(e)


def _fmt_subs(sub: dict) -> str:
    return ", ".join(f"{k} = {v}" for k, v in sorted(sub.items(), key=lambda kv: str(kv[0])))


def _difference(t: sp.Eq | _Pair, d: sp.Eq | _Pair) -> sp.Expr:
    return (t.lhs - t.rhs) - (d.lhs - d.rhs)


def compare(t: sp.Eq, d: sp.Eq) -> tuple[str, dict, sp.Expr]:
    """Status of a thesis equation against its derived counterpart: (status, substitution, residual)."""
    t = t.subs(DEFINITIONS)
    d = d.subs(DEFINITIONS)
    if _zero(_difference(t, d)):
        return "identical", {}, sp.S.Zero
    sub = {k: v for k, v in THESIS_SCOPE.items() if d.has(k) or t.has(k)}
    trav = {k: v for k, v in TRAVEL_IDENTITY.items() if (t.has(k) and (t.has(v) or d.has(v)))}
    full = {**sub, **trav}
    res = _difference(t, d).subs(full)
    if full and _zero(res):
        return "equivalent", full, sp.S.Zero
    return "differs", full, _tidy(res)


def _relations(keys: tuple[str, ...]) -> dict[sp.Symbol, sp.Expr]:
    rel: dict[sp.Symbol, sp.Expr] = {}
    for k in keys:
        if k in CHAIN_RELATIONS:
            rel.update(CHAIN_RELATIONS[k])
            continue
        eq = TRANSCRIPTION[k].eq
        if not isinstance(eq.lhs, sp.Symbol):
            raise ValueError(
                f"thesis equation {k} cannot serve as a substitution (left side {eq.lhs})"
            )
        rel[eq.lhs] = eq.rhs
    return rel


def follows(p: Printed) -> tuple[bool | None, str]:
    """Does the thesis's own step from its source equation(s) hold?"""
    if p.chain is None:
        return None, ""
    src, keys = p.chain
    rel = _relations(keys)
    t = p.eq.subs(DEFINITIONS)
    t_sub = _Pair(t.lhs.subs(rel), t.rhs.subs(rel))
    step = f"from ({src})" if src else "identity"
    if keys:
        step += " with " + ", ".join(f"({k})" if k in TRANSCRIPTION else k for k in keys)
    if not src:
        return _zero(t_sub.lhs - t_sub.rhs), step
    s = TRANSCRIPTION[src].eq.subs(DEFINITIONS)
    s_sub = _Pair(s.lhs.subs(rel), s.rhs.subs(rel))
    if _zero(_difference(t_sub, s_sub)):
        return True, step
    lhs = t.lhs
    if isinstance(lhs, sp.Symbol) and s_sub.has(lhs):
        sol = sp.solve(s_sub.lhs - s_sub.rhs, lhs)
        if len(sol) == 1 and _zero(t_sub.rhs - sol[0]):
            return True, step
    # the same relation scaled by a constant factor (e.g. both sides multiplied through)
    ratio = sp.cancel((t_sub.lhs - t_sub.rhs) / (s_sub.lhs - s_sub.rhs))
    if ratio.is_number and ratio != 0:
        return True, step
    return False, step


def check(p: Printed, derived: sp.Eq) -> Record:
    """One record: status, residual, dimensions and the thesis's own step."""
    status, sub, res = compare(p.eq, derived)
    t = p.eq.subs(DEFINITIONS)
    d = derived.subs(DEFINITIONS)
    tcheck, dcheck = dimension_check(t), dimension_check(d)
    ok_step, step = follows(p)
    note = ""
    if p.key.startswith("31") or p.key in ("32", "37"):
        alt = sp.Eq(p.eq.lhs.subs(S.y, S.I), p.eq.rhs)
        st2, sub2, res2 = compare(alt, derived)
        alt_dims = dimension_check(alt.subs(DEFINITIONS)).status
        note = (
            f"with the printed y read as I: status {st2}"
            + (f" (residual {sp.sstr(res2)})" if st2 == "differs" else "")
            + f"; dimensionally {alt_dims}"
        )
    if p.key in ("3", "4", "6", "7"):
        # the other reading of `Δh / l cos α`: (Δh/l)*cos α
        lit = p.eq.replace(
            lambda e: isinstance(e, sp.Pow) and e.exp == -1 and e.base.has(sp.cos),
            lambda e: sp.Mul(
                *[1 / f if not f.has(sp.cos) else f for f in sp.Mul.make_args(e.base)]
            ),
        )
        st3, _, _ = compare(lit, derived)
        note = f"with the literal precedence (Δh/l)·cos α the status would be {st3}"
    return Record(
        equation=p.key,
        status=status,
        substitution=_fmt_subs(sub),
        residual=sp.sstr(res),
        dimensionally_consistent=tcheck.consistent,
        dimensions_thesis=tcheck.text,
        derived_dimensionally_consistent=dcheck.consistent,
        dimensions_derived=dcheck.text,
        thesis=sp.sstr(p.eq),
        thesis_latex=p.printed,
        derived=sp.sstr(derived),
        derived_latex=sp.latex(derived),
        reading=p.reading,
        follows_from_thesis=ok_step,
        thesis_step=step,
        note=note,
        dimension_status=tcheck.status,
        derived_dimension_status=dcheck.status,
        dimension_exponents=tcheck.exponents,
    )


def _sort_key(key: str) -> tuple[int, str]:
    num = "".join(ch for ch in key if ch.isdigit())
    return int(num), key[len(num) :]


def verify_all(transcription: dict[str, Printed] | None = None) -> list[Record]:
    """Records for every transcribed equation, in thesis order."""
    transcription = TRANSCRIPTION if transcription is None else transcription
    derived = derived_equations()
    missing = sorted(set(transcription) - set(derived))
    if missing:
        raise KeyError(f"no derived counterpart for thesis equations {missing}")
    return [check(transcription[k], derived[k]) for k in sorted(transcription, key=_sort_key)]
