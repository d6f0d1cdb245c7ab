"""One quantity parser: a number, then a unit expression of names, ``*``, ``/`` and small exponents.

Every string that carries a unit (``--set``, parameter-file strings, ``--vary`` bounds, manoeuvre
settings) is read here. The grammar is deliberately small, so no string can make the parser (or
pint behind it) do unbounded work::

    quantity := number [unit]
    number   := [+-] digits [. digits] [(e|E) [+-] digits]      at most 40 characters
              | nan | inf                                       (refused later as not finite)
    unit     := factor (("*" | "/") factor)*
    factor   := (name | "1") [("**" | "^") [+-] digit]          exponents -9 .. 9
    name     := letter (letter | digit | "_")*                  a unit pint knows, e.g. N, mm, deg

Spaces are allowed around the operators and between the number and the unit. Anything else
(parentheses, nested powers such as ``9**99**9``, function calls, a second number) is refused
with a :class:`~icsus.errors.ParameterError` naming the input.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from .errors import ParameterError
from .io import user_cache

__all__ = [
    "parse_quantity",
    "to_unit",
    "as_number",
    "registry",
    "MAX_NUMBER_CHARS",
    "MAX_EXPONENT",
]

MAX_NUMBER_CHARS = 40
"""Longest accepted number literal (characters): enough for any float written in full."""
MAX_EXPONENT = 9
"""Largest absolute integer exponent of a unit factor."""

_NUMBER = re.compile(
    r"[+-]?(?:(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|(?i:nan|inf(?:inity)?)(?![A-Za-z]))"
)
_NAME = r"(?:[A-Za-z_\u00b0\u00b5\u03bc\u2126][A-Za-z0-9_]*|1)"
_FACTOR = re.compile(rf"\s*({_NAME})\s*(?:(?:\*\*|\^)\s*([+-]?\d+))?\s*")
_OP = re.compile(r"\s*([*/])\s*")
_MAX_FACTORS = 8

_UREG = None


def registry():
    """The package's pint registry, created on first use (pint is slow to import).

    Parsing pint's unit definitions takes 0.6 s, more than the rest of a command's start; pint
    keeps the parsed registry in :func:`units_cache` (``cache_folder``), which brings it to
    0.04 s. The cache only saves time: when pint cannot read or write it (damaged, a file in its
    place, read-only), its files are removed and the registry is parsed from pint's definitions.
    """
    global _UREG
    if _UREG is None:
        import pint

        folder = units_cache()
        try:
            _UREG = pint.UnitRegistry(cache_folder=folder)
        except Exception:  # noqa: BLE001 - any failure of the cache: parse without it
            if folder.is_dir() and not folder.is_symlink():
                shutil.rmtree(folder, ignore_errors=True)
            _UREG = pint.UnitRegistry()
    return _UREG


def units_cache() -> Path:
    """Where pint keeps the parsed unit registry: ``$XDG_CACHE_HOME/icsus/units-<pint version>``
    (default ``~/.cache``), outside any checkout."""
    import pint

    return user_cache(f"units-{pint.__version__}")


def as_number(value, label: str = "value") -> float:
    """A real number (int, float, numpy scalar) as a float; an integer too large for a float
    (a 401-digit TOML integer) is a :class:`ParameterError`, not an ``OverflowError``."""
    try:
        return float(value)
    except OverflowError:
        digits = (
            len(str(abs(int(value))))
            if isinstance(value, int) and value.bit_length() < 20000
            else "many"
        )
        raise ParameterError(
            f"{label}: integer of {digits} digits is out of the floating-point range"
        ) from None
    except (TypeError, ValueError):
        raise ParameterError(f"{label}: expected a number, got {value!r:.40}") from None


def _split_number(text: str, label: str) -> tuple[float, str]:
    m = _NUMBER.match(text)
    if not m:
        raise ParameterError(
            f"{label}: cannot read quantity {text!r} (it does not start with a number)"
        )
    lit = m.group(0)
    if len(lit) > MAX_NUMBER_CHARS:
        raise ParameterError(
            f"{label}: the number in {text[:50]!r}... is longer than {MAX_NUMBER_CHARS} characters"
        )
    return float(lit), text[m.end() :]  # 1e400 -> inf: the caller's validation names it


def _factors(unit: str, label: str, text: str) -> list[tuple[str, int]]:
    """``"N*s/m**2"`` -> ``[("N", 1), ("s", 1), ("m", -2)]``, by the grammar above."""
    out: list[tuple[str, int]] = []
    pos, sign = 0, 1
    while True:
        m = _FACTOR.match(unit, pos)
        if not m or m.end() == pos:
            raise ParameterError(
                f"{label}: cannot read quantity {text!r} (units allow names, *, / and integer "
                f"exponents -{MAX_EXPONENT}..{MAX_EXPONENT}, e.g. 'N/mm', 'kg*m**2')"
            )
        name, exp = m.group(1), m.group(2)
        e = 1 if exp is None else int(exp)
        if exp is not None and (len(exp) > 3 or abs(e) > MAX_EXPONENT):
            raise ParameterError(
                f"{label}: exponent {exp} in {text!r} is outside -{MAX_EXPONENT}..{MAX_EXPONENT}"
            )
        out.append((name, sign * e))
        pos = m.end()
        if pos == len(unit):
            break
        op = _OP.match(unit, pos)
        if not op:
            raise ParameterError(
                f"{label}: cannot read quantity {text!r} (unexpected {unit[pos : pos + 10]!r})"
            )
        sign = 1 if op.group(1) == "*" else -1
        pos = op.end()
        if len(out) >= _MAX_FACTORS:
            raise ParameterError(f"{label}: {text!r} has more than {_MAX_FACTORS} unit factors")
    return out


def parse_quantity(text: str, label: str = "quantity"):
    """``text`` as a pint Quantity, read by the restricted grammar of this module.

    Parameters
    ----------
    text : str
        E.g. ``"50 N/mm"``, ``"12 deg"``, ``"1.2e3 kg*m**2"``, ``"20"`` (dimensionless).
    label : str
        What the text is (``"--set k"``, ``"bike.toml: k"``), for the error message.

    Returns
    -------
    pint.Quantity

    Raises
    ------
    ParameterError
        Text outside the grammar, an unknown unit name, a number out of range.
    """
    if not isinstance(text, str):
        raise ParameterError(f"{label}: expected a quantity string, got {type(text).__name__}")
    text = text.strip()
    if len(text) > 200:
        raise ParameterError(f"{label}: quantity string of {len(text)} characters is too long")
    value, rest = _split_number(text, label)
    ureg = registry()
    q = ureg.Quantity(value, "")
    if rest.strip():
        for name, exp in _factors(rest.strip(), label, text):
            if name == "1":
                continue
            try:
                unit = ureg.Unit(name)
            except Exception:  # pint raises UndefinedUnitError and friends
                raise ParameterError(
                    f"{label}: cannot read quantity {text!r} (unknown unit {name!r})"
                ) from None
            q = q * unit**exp
    return q


def to_unit(text: str, unit: str, label: str = "quantity") -> float:
    """The magnitude of ``text`` (see :func:`parse_quantity`) in ``unit``; a bare number is
    taken to be in ``unit`` already.

    Raises
    ------
    ParameterError
        As :func:`parse_quantity`, or a dimension that does not match ``unit``.
    """
    q = parse_quantity(text, label)
    if q.dimensionless and q.units == registry().dimensionless:
        return float(q.magnitude)
    target = registry().Quantity(1.0, unit)
    if q.dimensionality != target.dimensionality:
        raise ParameterError(
            f"{label}: {text.strip()!r} has dimension {q.dimensionality}, "
            f"expected {target.dimensionality} ({unit})"
        )
    with _errstate():
        return float(q.to(unit).magnitude)  # possibly inf: the caller's validation names it


def _errstate():
    import numpy as np

    return np.errstate(all="ignore")
