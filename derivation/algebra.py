"""Small exact algebra the stages share, cheaper than ``sympy.solve`` for what they need.

``sympy.solve`` on one linear equation runs ``simplify`` on its answer (the largest share of the
derivation's time once); the stages' balances are linear in the unknown they are solved for, so
the root is read off the coefficients instead, exactly.

``Basic.subs`` with symbol keys compares every node of the expression with every key
(``Basic._subs`` and its ``is_same``) and rebuilds it once per key; on the exact models' large
trees (``asin`` angles, stop branches) it was a third of the derivation. :func:`substitute` puts
symbols in their place in one pass (``xreplace``) when that is the same substitution.
"""

from __future__ import annotations

import functools

import sympy as sp

__all__ = ["linear_root", "substitute", "Deferred", "expand_deferred", "Ramp"]


def linear_root(expr: sp.Expr, x: sp.Symbol) -> sp.Expr:
    """The root of ``expr = 0`` (or of ``lhs - rhs`` for an equation), which is linear in ``x``.

    Raises ``ValueError`` when ``expr`` is not linear in ``x`` or does not contain it."""
    if isinstance(expr, sp.Equality):
        expr = expr.lhs - expr.rhs
    a = sp.diff(expr, x)
    if a == 0 or sp.diff(a, x) != 0:
        raise ValueError(f"expression is not linear in {x}")
    return -expr.subs(x, 0) / a


def substitute(expr: sp.Basic, mapping: dict) -> sp.Basic:
    """``expr.subs(mapping)`` in one pass over ``expr``, for symbol keys.

    Replacing symbols simultaneously is what ``subs`` does when no value contains a key (it
    substitutes the keys one after another, so a value holding a later key would be substituted
    again); then the tree is rebuilt once with ``xreplace``, whose constructors evaluate as
    ``subs``'s do. Any other mapping (a non-symbol key, a value holding a key) goes to ``subs``.
    """
    expr = sp.sympify(expr)
    rule = {sp.sympify(k): sp.sympify(v) for k, v in mapping.items()}
    if not all(isinstance(k, sp.Symbol) for k in rule) or any(
        v.free_symbols & rule.keys() for v in rule.values()
    ):
        return expr.subs(mapping)
    return expr.xreplace(rule)


class Deferred(sp.Function):
    """A function whose closed form is written only when the model is emitted.

    A subclass gives :meth:`expanded` (its closed form) and its derivatives in its own terms
    (``fdiff``). Through the stages it stays one small node (``subs`` and the solves do not walk
    its closed form), and :func:`expand_deferred` writes it out before the emitter's CSE; the
    parameters it depends on are among its arguments, so the model's parameter list sees them.
    """

    def expanded(self) -> sp.Expr:
        raise NotImplementedError


def expand_deferred(expr: sp.Expr) -> sp.Expr:
    """``expr`` with every :class:`Deferred` node replaced by its closed form."""
    expr = sp.sympify(expr)
    # one xreplace of the distinct nodes (``replace`` with a predicate walks and rebuilds the
    # whole tree); again while a closed form holds another deferred node
    while nodes := deferred_nodes(expr):
        expr = expr.xreplace({a: _expanded(a) for a in nodes})
    return expr


def deferred_nodes(expr: sp.Basic) -> set[Deferred]:
    """The distinct :class:`Deferred` nodes of ``expr``, each shared subtree walked once
    (``atoms`` walks a subtree as often as it occurs: the models' trees share most of theirs)."""
    found: set[Deferred] = set()
    seen: set[sp.Basic] = set()
    stack = [expr]
    while stack:
        e = stack.pop()
        if e in seen:
            continue
        seen.add(e)
        if isinstance(e, Deferred):
            found.add(e)
        elif e.args:
            stack.extend(e.args)
    return found


@functools.lru_cache(maxsize=4096)
def _expanded(node: Deferred) -> sp.Expr:
    """A node's closed form, once per distinct node (the models share theirs)."""
    return node.expanded()


class Ramp(sp.Function):
    """``Ramp(x) = max(0, x)``, the positive part of the element laws (a unilateral tyre, a
    blow-off knee), as one node that evaluates only on numbers.

    ``sympy.Max(0, x)`` re-runs its argument reduction (``_find_localzeros``: relational tests and
    ``factor_terms`` of both arguments) every time a stage rebuilds it in ``subs``, ``xreplace``
    or the emitter's CSE: a fifth of the derivation once. ``Ramp`` is the same function with the
    same derivative (``Heaviside(x)``, ``H(0) = 1/2`` as ``diff(Max(0, x), x)`` has it); the
    emitter prints it as CasADi's ``fmax(0, x)`` and :meth:`as_max` gives the ``Max`` form.
    """

    @classmethod
    def eval(cls, x):
        if x.is_number:
            return sp.Max(0, x)
        return None

    def fdiff(self, argindex: int = 1) -> sp.Expr:
        return sp.Heaviside(self.args[0])

    def _eval_rewrite_as_Max(self, x, **kwargs):
        return sp.Max(0, x)

    def _sympystr(self, printer) -> str:  # printed as the Max it is (records, MODELS.md)
        return f"Max(0, {printer._print(self.args[0])})"

    def _latex(self, printer) -> str:
        return rf"\max\left(0, {printer._print(self.args[0])}\right)"

    def as_max(self) -> sp.Expr:
        return self.rewrite(sp.Max)

    def _eval_is_extended_real(self):
        return self.args[0].is_extended_real

    def _eval_is_extended_nonnegative(self):
        if self.args[0].is_extended_real:
            return True
        return None

    #: what ``lambdify`` calls (numbers, numpy arrays and mpmath numbers alike)
    _imp_ = staticmethod(lambda x: (x > 0) * x)
