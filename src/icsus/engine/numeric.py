"""Small numeric glue shared by the analyses: parameter and input vectors in a model's order."""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Mapping

import numpy as np

from ..errors import ParameterError
from ..params import PARAMETER_SPECS, check_values
from . import monoshock
from .model import Model

__all__ = ["parameter_vector", "input_vector", "native_stderr_silenced"]


@contextlib.contextmanager
def native_stderr_silenced():
    """Discard what C++ code (CasADi dumping a failed function's inputs) writes to file
    descriptor 2 inside the block; the failure still arrives as an exception, reported in one
    line. Python's own ``sys.stderr`` is not touched."""
    try:
        saved = os.dup(2)
    except OSError:  # no stderr at all: nothing to silence
        yield
        return
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def parameter_vector(model: Model, params: Mapping[str, float] | np.ndarray) -> np.ndarray:
    """Parameters in ``model.parameter_names`` order (SI floats).

    Parameters
    ----------
    model : Model
    params : mapping of name -> SI value (extra names are ignored: a parameter set serves many
        models), or an array already in the model's order.

    Raises
    ------
    ParameterError
        A missing, non-finite or non-physical value (zero or negative mass, inertia, length,
        negative stiffness or damping, ``|alpha| >= 90 deg``), naming the parameter; the checks
        are those of :data:`icsus.params.PARAMETER_SPECS`, applied to arrays too.
    """
    if isinstance(params, np.ndarray):
        if params.shape != (model.np,):
            raise ParameterError(
                f"parameter vector has shape {params.shape}, model {model.name!r} needs ({model.np},)"
            )
        vec = params.astype(float)
        for n, v in zip(model.parameter_names, vec.tolist(), strict=True):
            _check(n, v)
        return vec
    missing = [n for n in model.parameter_names if n not in params]
    if missing:  # a plain mapping without the bounded suspension's keys: no stops, linear laws
        from ..params import bounded_neutral

        params = {**params, **bounded_neutral(params)}
        missing = [n for n in model.parameter_names if n not in params]
    if missing:
        raise ParameterError(
            f"model {model.name!r} needs parameter(s) {', '.join(missing)} that the set lacks"
        )
    vals = []
    for n in model.parameter_names:
        v = float(params[n])
        _check(n, v)
        vals.append(v)
    if monoshock.uses_linkage(model.parameter_names):  # the linkage must assemble over its travel
        monoshock.check_linkage(params)
    return np.array(vals)


def _check(name: str, value: float) -> None:
    """The validity check of the parameter spec table (unknown names: finiteness only)."""
    if name in PARAMETER_SPECS:
        check_values(name, value)
    elif not math.isfinite(value):
        raise ParameterError(f"parameter {name} is not finite ({value})")


def input_vector(model: Model, inputs: Mapping[str, float] | None = None) -> np.ndarray:
    """Inputs in ``model.input_names`` order; unnamed inputs are zero, unknown names an error."""
    inputs = dict(inputs or {})
    unknown = sorted(set(inputs) - set(model.input_names))
    if unknown:
        raise ParameterError(
            f"model {model.name!r} has no input(s) {', '.join(unknown)}; its inputs are {', '.join(model.input_names)}"
        )
    u = np.zeros(model.nu)
    for i, n in enumerate(model.input_names):
        if n in inputs:
            v = float(inputs[n])
            if not math.isfinite(v):
                raise ParameterError(f"input {n} is not finite ({v})")
            u[i] = v
    return u
