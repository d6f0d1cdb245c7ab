"""What every output file says about itself: provenance, CF-style units, strict JSON, CSV headers."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import shlex
import sys
from collections.abc import Mapping, Sequence
from importlib import metadata
from typing import Any

import numpy as np

__all__ = [
    "NULL_NOTE",
    "icsus_version",
    "params_source",
    "provenance",
    "cf_units",
    "describe_variables",
    "jsonable",
    "dumps_json",
    "csv_header",
]

NULL_NOTE = "NaN and infinite values are written as null (JSON has no NaN or Infinity)"
"""The note a JSON document carries when it had non-finite numbers."""


def icsus_version() -> str:
    """The installed icsus version, e.g. ``"0.1.0"``."""
    try:
        return metadata.version("icsus")
    except metadata.PackageNotFoundError:  # run from a checkout that was never installed
        return "unknown"


def params_source(spec: str, overrides: Sequence[str] = ()) -> str:
    """Where a parameter set came from: its file or built-in name with the SHA-256 of its bytes.

    Parameters
    ----------
    spec : str
        A parameter file path or a built-in set name, as given to ``--params``.
    overrides : sequence of str
        The ``--set`` strings applied on top, recorded after the file.

    Returns
    -------
    str
        E.g. ``"built-in set sport (sha256 3f2a...)"`` or ``"bikes/mine.toml (sha256 ...)"``,
        then ``"; --set k=50 N/mm"`` for each override.
    """
    from ..params import parameter_file

    label, data = parameter_file(spec)
    text = f"{label} (sha256 {hashlib.sha256(data).hexdigest()})"
    return text + "".join(f"; --set {o}" for o in overrides)


def _maneuver_definition(man: Any) -> dict[str, Any]:
    """The manoeuvre's name, time grid and settings as plain JSON values."""
    out: dict[str, Any] = {"name": getattr(man, "name", str(man))}
    for key in ("duration", "n_samples", "ramp_s", "discard_s"):
        if getattr(man, key, None) is not None:
            out[key] = getattr(man, key)
    src = getattr(man, "source", None)
    if src is not None and hasattr(src, "settings"):
        out["settings"] = src.settings()
    elif dataclasses.is_dataclass(man) and hasattr(man, "settings"):
        out["settings"] = man.settings()
    return jsonable(out)


def provenance(
    *,
    params: str | None = None,
    overrides: Sequence[str] = (),
    maneuver: Any = None,
    argv: Sequence[str] | None = None,
    call: str | None = None,
) -> dict[str, str]:
    """Global attributes that say what made an output: the one provenance record of icsus.

    Written into sweep netCDF files, Dask zarr stores and the ``#`` header of CSV files.

    Parameters
    ----------
    params : str, optional
        The ``--params`` value (file path or built-in name); becomes ``source``.
    overrides : sequence of str
        The ``--set`` strings, recorded in ``source``.
    maneuver : Maneuver, optional
        Its name, time grid and settings become ``maneuver_definition`` (JSON text).
    argv : sequence of str, optional
        The command line after ``icsus`` (default: this process's ``sys.argv``).
    call : str, optional
        The Python function that made the output, when no ``argv`` is given: ``history`` then
        reads ``"<call> (Python API) in: <this process's command line>"``.

    Returns
    -------
    dict of str
        ``history`` (the command line), ``icsus_version``, ``Conventions``, and when given
        ``source`` and ``maneuver_definition``. Plain strings: every format stores them.
    """
    if argv is not None:
        history = shlex.join(["icsus", *argv])
    elif call is not None:  # a script's own name, never the folder it lives in
        words = [os.path.basename(sys.argv[0]) or "python", *sys.argv[1:]] if sys.argv else []
        history = f"{call} (Python API) in: {shlex.join(words) or 'python'}"
    else:
        words = ["icsus", *sys.argv[1:]] if sys.argv and sys.argv[0] else list(sys.argv)
        history = shlex.join(words)
    out = {
        "Conventions": "CF-1.10",
        "history": history,
        "icsus_version": icsus_version(),
    }
    if params is not None:
        out["source"] = params_source(params, overrides)
    if maneuver is not None:
        out["maneuver_definition"] = json.dumps(
            _maneuver_definition(maneuver), sort_keys=True, allow_nan=False
        )
    return out


def cf_units(unit: str | None) -> str:
    """A pint/SI unit string as CF writes it: dimensionless is ``"1"``."""
    if unit is None or unit.strip() in ("", "-", "1", "dimensionless"):
        return "1"
    return unit


def describe_variables(ds: Any, model: Any) -> Any:
    """Give every variable and coordinate of ``ds`` CF ``units`` and ``long_name`` (in place).

    Attributes already set are kept; missing ones come from the model's symbol table (a swept
    parameter's SI unit and meaning), else ``"1"`` and the variable's name.

    Parameters
    ----------
    ds : xarray.Dataset
        E.g. a sweep result, from any route (batched, Dask store).
    model : Model
        The model whose symbols name the coordinates.

    Returns
    -------
    xarray.Dataset
        ``ds``.
    """
    symbols = model.symbols
    for name in [*ds.data_vars, *ds.coords]:
        attrs = ds[name].attrs
        row = symbols.get(str(name), {})
        attrs["units"] = cf_units(attrs.get("units") or row.get("unit"))
        attrs.setdefault("long_name", row.get("description", str(name)))
    return ds


def jsonable(obj: Any) -> Any:
    """``obj`` with numpy types made plain and every NaN or infinity made ``None``."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, set, frozenset)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return jsonable(dataclasses.asdict(obj))
    return obj


def _has_nonfinite(obj: Any) -> bool:
    if isinstance(obj, Mapping):
        return any(_has_nonfinite(v) for v in obj.values())
    if isinstance(obj, (list, tuple, set, frozenset)):
        return any(_has_nonfinite(v) for v in obj)
    if isinstance(obj, np.ndarray):
        return obj.dtype.kind in "fc" and not np.isfinite(obj).all()
    if isinstance(obj, (float, np.floating)):
        return not math.isfinite(obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return _has_nonfinite(dataclasses.asdict(obj))
    return False


def dumps_json(obj: Any, *, indent: int | None = 2) -> str:
    """Strict JSON text of ``obj`` (the one JSON emitter of icsus), ending in a newline.

    NaN and infinities become ``null``; when that happened and ``obj`` is a mapping, a
    ``"note"`` key says so (:data:`NULL_NOTE`). Keys are sorted, so equal input gives equal text.

    Parameters
    ----------
    obj : Any
        Mappings, sequences, numbers (numpy included), strings, dataclasses.
    indent : int or None
        As for :func:`json.dumps`.

    Returns
    -------
    str
        Text that any strict JSON parser reads.
    """
    plain = jsonable(obj)
    if isinstance(plain, dict) and _has_nonfinite(obj):
        plain.setdefault("note", NULL_NOTE)
    return json.dumps(plain, indent=indent, sort_keys=True, allow_nan=False) + "\n"


def csv_header(record: Mapping[str, str], units: Mapping[str, str] | None = None) -> str:
    """The ``#`` comment lines that open a CSV file: provenance, then the unit of every column.

    Parameters
    ----------
    record : mapping of str
        From :func:`provenance`.
    units : mapping, optional
        Column name -> unit.

    Returns
    -------
    str
        Lines starting with ``# `` (read back with ``pandas.read_csv(path, comment="#")`` or
        ``numpy.loadtxt(path, comments="#", delimiter=",", skiprows=...)``).
    """
    lines = [f"# {k}: {' '.join(str(v).split())}" for k, v in record.items()]
    if units:
        lines.append("# units: " + ", ".join(f"{k} [{cf_units(u)}]" for k, u in units.items()))
    return "".join(line + "\n" for line in lines)
