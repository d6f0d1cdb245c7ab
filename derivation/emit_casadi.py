"""The sympy -> CasADi emitter.

Writes readable Python modules that build ``casadi.Function`` objects. Every subexpression that
the expressions share (a node of their graph with more than one parent) is computed once, into a
numbered temporary, before its first use (:func:`shared_nodes`); everything is ordered
deterministically, only constructs it knows are printed (anything else raises
:class:`EmitError` naming the construct) and no string is ever evaluated.

The sharing is read off the expression graph as sympy already holds it (equal subtrees are one
object to the hash), in one walk: ``sympy.cse`` found the same temporaries but rebuilt every
expression around them through sympy's constructors and sorted them canonically, which was a
fifth of the whole derivation. What ``cse``'s extra pass added (common factors of different sums
and products) CasADi's ``cse`` finds in the built graph: the printed products and sums keep
sympy's canonical argument order, so their shared leading parts are equal CasADi nodes.
The body is formatted with ruff and fingerprinted; the header carries the generator, a do-not-edit
line, the operation count and that fingerprint, and nothing that changes when nothing changed.
"""

from __future__ import annotations

import functools
import hashlib
import subprocess
import sys
from collections.abc import Sequence

import sympy as sp

from .algebra import Ramp, expand_deferred

__all__ = ["EmitError", "CasadiPrinter", "emit_module", "fingerprint", "format_code"]


class EmitError(ValueError):
    """A sympy construct the emitter cannot translate."""


_FUNCS = {
    sp.sin: "ca.sin",
    sp.cos: "ca.cos",
    sp.tan: "ca.tan",
    sp.asin: "ca.asin",
    sp.acos: "ca.acos",
    sp.atan: "ca.atan",
    sp.sinh: "ca.sinh",
    sp.cosh: "ca.cosh",
    sp.tanh: "ca.tanh",
    sp.exp: "ca.exp",
    sp.log: "ca.log",
    sp.Abs: "ca.fabs",
    sp.sign: "ca.sign",
}
_BINARY = {sp.atan2: "ca.atan2"}
_FOLD = {sp.Max: "ca.fmax", sp.Min: "ca.fmin"}
_REL = {
    sp.StrictGreaterThan: "ca.gt",
    sp.GreaterThan: "ca.ge",
    sp.StrictLessThan: "ca.lt",
    sp.LessThan: "ca.le",
    sp.Equality: "ca.eq",
    sp.Unequality: "ca.ne",
}


class CasadiPrinter:
    """Prints a sympy expression as CasADi Python code; symbols map to given names."""

    def __init__(self, names: dict[sp.Symbol, str]):
        self.names = names
        self.temps: dict[sp.Basic, str] = {}  # shared nodes already computed, by name

    def __call__(self, expr: sp.Basic) -> str:
        return self.print(sp.sympify(expr))

    def print(self, e: sp.Basic) -> str:  # noqa: C901 - one dispatch table, kept flat
        name = self.temps.get(e)
        if name is not None:
            return name
        if isinstance(e, sp.Symbol):
            if e not in self.names:
                raise EmitError(f"symbol {e.name!r} is not an argument of the emitted function")
            return self.names[e]
        if isinstance(e, sp.Integer):
            return f"{int(e)}.0" if int(e) >= 0 else f"({int(e)}.0)"
        if isinstance(e, sp.Rational):
            return f"({e.p}.0 / {e.q}.0)"
        if isinstance(e, sp.Float):
            return repr(float(e)) if float(e) >= 0 else f"({float(e)!r})"
        if e is sp.pi:
            return "ca.pi"
        if e is sp.E:
            return "ca.exp(1.0)"
        if isinstance(e, sp.Add):
            return self._add(e)
        if isinstance(e, sp.Mul):
            return self._mul(e)
        if isinstance(e, sp.Pow):
            base, ex = e.base, e.exp
            if ex == sp.S.Half:
                return f"ca.sqrt({self.print(base)})"
            if ex == -sp.S.Half:
                return f"(1.0 / ca.sqrt({self.print(base)}))"
            if ex.is_Integer and ex < 0:
                return f"(1.0 / {self._factor(sp.Pow(base, -ex))})"
            if ex.is_Integer:
                return f"({self._factor(base)} ** {int(ex)})"
            return f"ca.power({self.print(base)}, {self.print(ex)})"
        if isinstance(e, sp.Piecewise):
            return self._piecewise(list(e.args))
        if isinstance(e, tuple(_REL)):
            return f"{_REL[type(e)]}({self.print(e.lhs)}, {self.print(e.rhs)})"
        if isinstance(e, sp.And):
            return self._fold("ca.logic_and", sorted(e.args, key=sp.default_sort_key))
        if isinstance(e, sp.Or):
            return self._fold("ca.logic_or", sorted(e.args, key=sp.default_sort_key))
        if isinstance(e, sp.Not):
            return f"ca.logic_not({self.print(e.args[0])})"
        if isinstance(e, Ramp):
            return f"ca.fmax(0.0, {self.print(e.args[0])})"
        if type(e) in _FOLD:
            return self._fold(_FOLD[type(e)], sorted(e.args, key=sp.default_sort_key))
        if isinstance(e, sp.Heaviside):  # step of a nonlinear element law; H(0) as sympy has it
            x = self.print(e.args[0])
            h0 = self.print(e.args[1] if len(e.args) > 1 else sp.S.Half)
            return f"ca.if_else(ca.gt({x}, 0), 1.0, ca.if_else(ca.lt({x}, 0), 0.0, {h0}))"
        if isinstance(e, sp.Function):
            f = e.func
            if f in _FUNCS and len(e.args) == 1:
                return f"{_FUNCS[f]}({self.print(e.args[0])})"
            if f in _BINARY and len(e.args) == 2:
                return f"{_BINARY[f]}({self.print(e.args[0])}, {self.print(e.args[1])})"
        raise EmitError(
            f"cannot translate sympy construct {type(e).__name__} ({sp.srepr(e)[:80]}) to CasADi"
        )

    def _add(self, e: sp.Add) -> str:
        terms = sorted(e.args, key=sp.default_sort_key)
        out = self.print(terms[0])
        for t in terms[1:]:
            coeff, rest = t.as_coeff_Mul()
            if t in self.temps:  # computed once already: use it as it is
                out += " + " + self.temps[t]
            elif coeff.is_number and coeff < 0:
                out += " - " + self._factor(-coeff * rest)
            else:
                out += " + " + self._factor(t)
        return f"({out})"

    def _mul(self, e: sp.Mul) -> str:
        coeff, rest = e.as_coeff_Mul()
        if coeff == -1:
            return f"(-{self._factor(rest)})"
        num, den = [], []
        for f in sorted(e.args, key=sp.default_sort_key):
            if f in self.temps:
                num.append(self.temps[f])
            elif isinstance(f, sp.Pow) and f.exp.is_number and f.exp < 0:
                den.append(self._factor(sp.Pow(f.base, -f.exp)))
            elif isinstance(f, sp.Rational) and not isinstance(f, sp.Integer):
                num.append(f"{f.p}.0")
                den.append(f"{f.q}.0")
            else:
                num.append(self._factor(f))
        txt = " * ".join(num) if num else "1.0"
        if den:
            txt += " / " + (den[0] if len(den) == 1 else "(" + " * ".join(den) + ")")
        return f"({txt})"

    def _factor(self, e: sp.Basic) -> str:
        return self.print(e)

    def _fold(self, fn: str, args: Sequence[sp.Basic]) -> str:
        out = self.print(args[0])
        for a in args[1:]:
            out = f"{fn}({out}, {self.print(a)})"
        return out

    def _piecewise(self, pieces: list[tuple[sp.Basic, sp.Basic]]) -> str:
        (val, cond), rest = pieces[0], pieces[1:]
        if cond is sp.true:
            return self.print(val)
        if not rest:
            raise EmitError("cannot translate a Piecewise without an otherwise (True) branch")
        return f"ca.if_else({self.print(cond)}, {self.print(val)}, {self._piecewise(rest)})"


@functools.cache
def _ruff() -> list[str]:
    """The pinned ruff's own binary (``python -m ruff`` starts an interpreter to find it: four
    times the cost of the format itself, for each of the forty-odd modules)."""
    try:
        from ruff.__main__ import find_ruff_bin

        return [str(find_ruff_bin())]
    except (ImportError, FileNotFoundError):  # pragma: no cover - a ruff without the helper
        return [sys.executable, "-m", "ruff"]


def format_code(code: str) -> str:
    """Format with the pinned ruff, so the bytes do not depend on how the printer spaced them."""
    try:
        res = subprocess.run(
            [*_ruff(), "format", "--line-length", "100", "-"],
            input=code,
            capture_output=True,
            text=True,
            check=False,
        )
    except FileNotFoundError as exc:  # pragma: no cover - environment problem
        raise RuntimeError("ruff is needed to format generated code (pip install ruff)") from exc
    if res.returncode != 0:
        raise RuntimeError(f"ruff could not format the generated code: {res.stderr.strip()}")
    return res.stdout


def fingerprint(body: str) -> str:
    return hashlib.sha256(body.encode()).hexdigest()


def _vector_args(
    args: Sequence[tuple[str, Sequence[sp.Symbol]]],
) -> tuple[list[str], dict[sp.Symbol, str]]:
    lines, names = [], {}
    for argname, syms in args:
        lines.append(f'{argname} = ca.SX.sym("{argname}", {len(syms)})')
        for i, s in enumerate(syms):
            names[s] = f"{argname}[{i}]"
    return lines, names


def _shareable(e: sp.Basic) -> bool:
    """A node worth a temporary: an expression with arguments (not a symbol, number or pair)."""
    return isinstance(e, sp.Expr) and bool(e.args) and not e.is_Number


def shared_nodes(exprs: Sequence[sp.Basic]) -> tuple[list[sp.Basic], set[sp.Symbol], int]:
    """The shared nodes of ``exprs`` in the order they can be computed, the symbols the
    expressions use and their operation count with every shared node computed once.

    One depth-first walk of the expression graph (each distinct node visited once, its
    arguments in sympy's own canonical order, so the order does not depend on the hash seed)
    counts each node's parents; a node reached from two parents, or an output reached again, is
    shared. Children come before their parents in the returned list."""
    parents: dict[sp.Basic, int] = {}
    expanded: set[sp.Basic] = set()
    order: list[sp.Basic] = []  # post-order: a node after all of its arguments
    symbols: set[sp.Symbol] = set()
    ops = 0
    for root in exprs:
        parents[root] = parents.get(root, 0) + 1
        stack: list[tuple[sp.Basic, bool]] = [(root, False)]
        while stack:
            e, done = stack.pop()
            if done:
                order.append(e)
                continue
            if e in expanded:  # reached again: its arguments are (being) walked already
                continue
            expanded.add(e)
            if isinstance(e, sp.Symbol):
                symbols.add(e)
            if not e.args:
                continue
            ops += max(1, len(e.args) - 1) if isinstance(e, sp.Expr) else 0
            stack.append((e, True))
            for a in reversed(e.args):  # the first argument walked first
                parents[a] = parents.get(a, 0) + 1
                if a not in expanded:
                    stack.append((a, False))
    return [e for e in order if parents[e] > 1 and _shareable(e)], symbols, ops


def emit_function(
    fname: str,
    args: Sequence[tuple[str, Sequence[sp.Symbol]]],
    out_name: str,
    exprs: Sequence[sp.Expr],
    doc: str,
) -> tuple[str, int]:
    """Code of ``def fname() -> ca.Function`` and its operation count, shared nodes once."""
    exprs = [expand_deferred(e) for e in exprs]  # closed forms written out (algebra.Deferred)
    shared, used, ops = shared_nodes(exprs)
    decl, names = _vector_args(args)
    body = [f"def {fname}() -> ca.Function:", f'    """{doc}"""']
    body += ["    " + d for d in decl]
    # unpack only the arguments the expressions use, in argument order
    local: dict[sp.Symbol, str] = {}
    for _, syms in args:
        for s in syms:
            if s in used:
                local[s] = s.name
                body.append(f"    {s.name} = {names[s]}")
    printer = CasadiPrinter(local)
    prefix = "t"  # the temporaries' names, clear of every argument's
    while any(s.name.startswith(prefix) and s.name[len(prefix) :].isdigit() for s in used):
        prefix = "_" + prefix
    for i, node in enumerate(shared):
        body.append(f"    {prefix}{i} = {printer(node)}")  # before it is a temporary
        printer.temps[node] = f"{prefix}{i}"
    outs = ", ".join(printer(r) for r in exprs)
    argnames = ", ".join(a for a, _ in args)
    argstrs = ", ".join(f'"{a}"' for a, _ in args)
    # CasADi's own CSE merges what the printed products and sums share beyond sympy's nodes
    # (their common leading factors and terms: the printer keeps sympy's canonical order)
    body.append(f"    {out_name} = ca.cse(ca.vertcat({outs}))")
    body.append(
        f'    return ca.Function("{fname}", [{argnames}], [{out_name}], [{argstrs}], ["{out_name}"])'
    )
    return "\n".join(body) + "\n", ops


def emit_module(
    *,
    generator: str,
    description: str,
    preamble: str,
    functions: Sequence[
        tuple[str, Sequence[tuple[str, Sequence[sp.Symbol]]], str, Sequence[sp.Expr], str]
    ],
    versions: dict[str, str],
) -> str:
    """A whole generated module: fixed header, constant preamble and one builder per function."""
    parts = [
        '"""' + description + '"""',
        "",
        "from __future__ import annotations",
        "",
        "import casadi as ca",
        "",
    ]
    parts.append(preamble)
    counts = []
    for fname, args, out_name, exprs, doc in functions:
        code, ops = emit_function(fname, args, out_name, exprs, doc)
        parts += ["", code]
        counts.append(f"{fname} {ops}")
    body = format_code("\n".join(parts) + "\n")
    vers = ", ".join(f"{k} {v}" for k, v in sorted(versions.items()))
    header = (
        f"# Generated by {generator}.\n"
        "# Do not edit by hand; run `make derive`.\n"
        f"# Operation count after CSE: {', '.join(counts)}.\n"
        f"# Generator versions: {vers}.\n"
        f"# Body fingerprint (sha256): {fingerprint(body)}\n"
    )
    return header + body
