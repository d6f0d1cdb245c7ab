"""Derived values of a parameter file: plain arithmetic formulas, parsed and evaluated safely.

A formula such as ``"rho1 + l1*sin(alpha1)"`` is parsed by :mod:`ast` and kept only when every
node is on a whitelist: numbers, names of parameters (and ``pi``), ``+ - * / **``, unary minus
and the calls ``sin cos tan asin acos atan atan2 sqrt``. Nothing is compiled or executed: the
tree is walked and each node evaluated by the math namespace ``xp`` given (numpy for numbers
and arrays, casadi for symbols), so a formula is derived the same way by every route.
"""

from __future__ import annotations

import ast
import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ParameterError

__all__ = ["FUNCTIONS", "CONSTANTS", "Formula", "parse_formula", "MAX_LENGTH"]

#: The functions a formula may call, with their number of arguments.
FUNCTIONS: dict[str, int] = {
    "sin": 1,
    "cos": 1,
    "tan": 1,
    "asin": 1,
    "acos": 1,
    "atan": 1,
    "atan2": 2,
    "sqrt": 1,
}
#: Named constants a formula may use besides the parameter names.
CONSTANTS: dict[str, float] = {"pi": math.pi}
#: The longest formula accepted, in characters.
MAX_LENGTH = 500

_BINARY = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}


def _fn(xp: Any, name: str):
    """``xp``'s function ``name`` (numpy spells the inverse functions arcsin, arctan2, ...)."""
    fn = getattr(xp, name, None)
    return fn if fn is not None else getattr(xp, "arc" + name[1:])


@dataclass(frozen=True)
class Formula:
    """A parsed derived-value formula.

    Attributes
    ----------
    text : str
        The formula as written (whitespace trimmed).
    names : tuple of str
        The parameter names it reads, in order of first appearance.
    """

    text: str
    names: tuple[str, ...]
    tree: ast.Expression = field(repr=False, compare=False)

    def __call__(self, values: Mapping[str, Any], xp: Any = np) -> Any:
        """The formula's value from ``values`` (numbers, arrays or casadi symbols)."""
        return _evaluate(self.tree.body, values, xp)


def _evaluate(node: ast.AST, values: Mapping[str, Any], xp: Any) -> Any:
    if isinstance(node, ast.Constant):
        return float(node.value)
    if isinstance(node, ast.Name):
        return CONSTANTS[node.id] if node.id in CONSTANTS else values[node.id]
    if isinstance(node, ast.UnaryOp):
        v = _evaluate(node.operand, values, xp)
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.BinOp):
        a, b = _evaluate(node.left, values, xp), _evaluate(node.right, values, xp)
        op = type(node.op)
        if op is ast.Add:
            return a + b
        if op is ast.Sub:
            return a - b
        if op is ast.Mult:
            return a * b
        if op is ast.Div:
            return a / b
        return a**b
    assert isinstance(node, ast.Call) and isinstance(node.func, ast.Name)  # parse_formula checked
    return _fn(xp, node.func.id)(*(_evaluate(a, values, xp) for a in node.args))


def _refuse(node: ast.AST) -> str:
    """Why ``node`` is not plain arithmetic, or ``""`` when it is allowed."""
    if isinstance(node, ast.Expression):
        return ""
    if isinstance(node, ast.Constant):
        v = node.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            return f"the constant {v!r} is not a number"
        return ""
    if isinstance(node, ast.Name):
        return "" if isinstance(node.ctx, ast.Load) else "assignment"
    if isinstance(node, ast.UnaryOp):
        return "" if isinstance(node.op, (ast.USub, ast.UAdd)) else "a logical or bitwise operator"
    if isinstance(node, ast.BinOp):
        return "" if type(node.op) in _BINARY else "an operator other than + - * / **"
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            called = node.func.id if isinstance(node.func, ast.Name) else ast.unparse(node.func)
            return f"a call of {called!r} (allowed: {', '.join(FUNCTIONS)})"
        if node.keywords or len(node.args) != FUNCTIONS[node.func.id]:
            n = FUNCTIONS[node.func.id]
            return f"{node.func.id} takes {n} argument{'s' * (n > 1)}"
        return ""
    if isinstance(node, (ast.operator, ast.unaryop, ast.expr_context)):
        return ""
    return f"{type(node).__name__.lower()} syntax"


def parse_formula(text: Any, name: str, known: Mapping[str, Any], where: str = "") -> Formula:
    """Parse the formula of the derived value ``name``.

    Parameters
    ----------
    text : str
        The formula, e.g. ``"rho2 + l2*sin(alpha2)"``.
    name : str
        The derived value's name (for the message; a formula naming itself is circular).
    known : mapping
        The parameter names a formula may read (:data:`icsus.params.PARAMETER_SPECS`).
    where : str
        Prefix of the message (the file and table).

    Returns
    -------
    Formula

    Raises
    ------
    ParameterError
        Not a string, empty, too long, not an expression, not plain arithmetic, an unknown
        name or the value's own name; one line naming ``name`` and the formula.
    """
    prefix = f"{where}: " if where else ""
    if not isinstance(text, str):
        raise ParameterError(f"{prefix}{name}: a derived value is a formula string, got {text!r}")
    head = f"{prefix}{name} = {text.strip()[:80]!r}"
    text = text.strip()
    if not text:
        raise ParameterError(f"{prefix}{name}: empty formula")
    if len(text) > MAX_LENGTH:
        raise ParameterError(f"{head}...: formula longer than {MAX_LENGTH} characters")
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError:
        raise ParameterError(f"{head}: not an arithmetic expression") from None
    except (RecursionError, MemoryError, ValueError):
        raise ParameterError(f"{head}: not a plain arithmetic expression") from None
    names: list[str] = []
    try:
        nodes = list(ast.walk(tree))
    except RecursionError:
        raise ParameterError(f"{head}: nested too deeply") from None
    for node in nodes:
        why = _refuse(node)
        if why:
            raise ParameterError(f"{head}: not a plain arithmetic expression ({why})")
        if isinstance(node, ast.Call):
            continue
        if isinstance(node, ast.Name) and node.id not in FUNCTIONS:
            if node.id in CONSTANTS:
                continue
            if node.id not in known:
                close = difflib.get_close_matches(node.id, list(known), n=1, cutoff=0.6)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise ParameterError(f"{head}: unknown parameter {node.id!r}{hint}")
            if node.id == name:
                raise ParameterError(f"{head}: circular: {name} is computed from itself")
            if node.id not in names:
                names.append(node.id)
    called = {n.func for n in nodes if isinstance(n, ast.Call)}
    for node in nodes:
        if isinstance(node, ast.Name) and node.id in FUNCTIONS and node not in called:
            raise ParameterError(f"{head}: {node.id} is a function: call it, e.g. {node.id}(x)")
    # names are in ast.walk order (breadth first); order them by their place in the text
    first = {}
    for x in nodes:
        if isinstance(x, ast.Name):
            first[x.id] = min(first.get(x.id, x.col_offset), x.col_offset)
    names.sort(key=first.__getitem__)
    return Formula(text, tuple(names), tree)
