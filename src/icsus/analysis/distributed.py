"""Sweeps on Dask: chunks of variants evaluated on a cluster, committed to a resumable zarr store."""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import re
import uuid
from collections.abc import Callable, Mapping, Sequence
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import numpy as np

from ..engine.model import Model
from ..engine.model import model as _load_model
from ..engine.trajectory import batch, check_names
from ..errors import GeneratedCodeError, ParameterError, SimulationError
from ..inputs.maneuvers import from_description
from ..params import NO_STOP_SOURCE, STOPS, ParameterSet

__all__ = [
    "SweepDefinition",
    "definition",
    "run",
    "sweep",
    "open_dataset",
    "store_progress",
    "evaluate_rows",
    "DEFAULT_CHUNK_SIZE",
    "sweep_dataset",
    "set_attributes",
    "STORE_ONLY",
    "RouteError",
]

DEFAULT_CHUNK_SIZE = 256
_FORMAT = "icsus-sweep-store/2"
_SCHEME = "row-independent/1"  # a variant's result never depends on its batch-mates
_FINGERPRINT = re.compile(r"^# Body fingerprint \(sha256\): ([0-9a-f]{64})$", re.M)


class SweepDefinition(dict):
    """What a sweep computes, as plain JSON-able data; :attr:`digest` identifies it.

    Keys: ``model, kinematics, wheels, model_fingerprint, base`` (``{name: float}``, every value
    of the base set), ``derived`` (the names of ``base`` that are derived defaults of a varied
    name, derived again per variant; ``formulas`` holds the formula of those a parameter file
    derives, when there are any), ``names`` (the varied names), ``maneuver`` (every setting and the time
    grid, :meth:`icsus.inputs.maneuvers.Maneuver.describe`), ``metrics``, ``method``, ``route`` (the route
    ``method`` resolves to where the sweep was defined and what else decides its bits,
    :func:`icsus.analysis.sweep.route`), ``grid`` (per-name points of a
    full-factorial grid, or None), ``n_variants``, ``values_sha256``, ``scheme``. Chunk size and
    worker count are not part of it: they do not change the results.
    """

    @property
    def digest(self) -> str:
        """sha256 of the canonical JSON of the definition (floats written exactly, as hex)."""
        return hashlib.sha256(_canonical(self).encode()).hexdigest()


def _canonical(obj: Any) -> str:
    def exact(o: Any) -> Any:
        if isinstance(o, float):
            return o.hex()
        if isinstance(o, dict):
            return {k: exact(v) for k, v in o.items()}
        if isinstance(o, list | tuple):
            return [exact(v) for v in o]
        return o

    return json.dumps(exact(dict(obj)), sort_keys=True, separators=(",", ":"))


def _model_fingerprint(m: Model) -> str:
    path = getattr(m.module, "__file__", None)
    if not path:  # pragma: no cover
        return ""
    with open(path, encoding="utf-8") as fh:
        match = _FINGERPRINT.search(fh.read())
    return match.group(1) if match else ""


def _values_digest(values: np.ndarray) -> str:
    arr = np.ascontiguousarray(values, dtype="<f8")
    return hashlib.sha256(str(arr.shape).encode() + arr.tobytes()).hexdigest()


def definition(
    model: Model,
    base_params: Mapping[str, float],
    names: Sequence[str],
    values: np.ndarray,
    maneuver: Any,
    metrics: Sequence[str],
    *,
    method: str = "auto",
    grid: Sequence[np.ndarray] | None = None,
) -> SweepDefinition:
    """The definition of a sweep, checked.

    Parameters
    ----------
    model : Model
        A generated model.
    base_params : mapping
        SI values of every model parameter and of the manoeuvre's input magnitudes (N).
    names : sequence of str
        The varied names, the columns of ``values``.
    values : ndarray, shape (n_variants, len(names))
        SI values per variant.
    maneuver : icsus.analysis.sweep.Maneuver or icsus.inputs.maneuvers.Maneuver
        The manoeuvre; all its settings and its time grid enter the definition.
    metrics : sequence of str
        Metric names of :data:`icsus.analysis.sweep.METRICS`.
    method : str
        Passed to :func:`icsus.analysis.sweep.evaluate`.
    grid : sequence of ndarray, optional
        Per-name points when ``values`` is their full-factorial grid (``icsus.analysis.sweep.grid``); the
        dataset then has one dimension per name instead of a ``variant`` dimension.

    Returns
    -------
    SweepDefinition

    Raises
    ------
    ParameterError
        Bad shapes, non-finite values, unknown names or metrics, a base value missing.
    """
    names = [str(n) for n in names]
    metrics = [str(m) for m in metrics]
    from ..inputs.metrics import check_metrics
    from .sweep import route, variant_parameters

    maneuver = batch(maneuver)
    check_metrics(metrics, maneuver)
    check_names(model, maneuver, names, base_params)
    values = _checked_values(values, len(names))
    base = _base_values(model, maneuver, base_params)
    grid = None if grid is None else _checked_grid(grid, len(names), values)
    derived, formulas = _derived(base_params, names)
    return SweepDefinition(
        model=model.name,
        kinematics=model.kinematics,
        wheels=model.wheels,
        model_fingerprint=_model_fingerprint(model),
        base=base,
        names=names,
        derived=derived,
        **({"formulas": formulas} if formulas else {}),
        maneuver=maneuver.describe(),
        metrics=metrics,
        method=str(method),
        # quiet: the evaluation says it when it falls back; a refused resume is one line
        route=route(
            model,
            maneuver,
            metrics,
            str(method),
            warn=False,
            values=variant_parameters(model, maneuver, base_params, names, values),
        ),
        grid=None if grid is None else [g.tolist() for g in grid],
        n_variants=int(values.shape[0]),
        values_sha256=_values_digest(values),
        scheme=_SCHEME,
    )


def _checked_values(values: np.ndarray, n_names: int) -> np.ndarray:
    """The variants' values as a float array of shape (n_variants >= 1, n_names), all finite."""
    values = np.asarray(values, dtype=float)
    if values.ndim != 2 or values.shape[1] != n_names or values.shape[0] < 1:
        raise ParameterError(
            f"values must have shape (n_variants >= 1, {n_names}), not {values.shape}"
        )
    if not np.isfinite(values).all():
        raise ParameterError("sweep values contain NaN or inf")
    return values


def _base_values(model: Model, maneuver: Any, base_params: Mapping[str, float]) -> dict[str, float]:
    """Every value of the base set (a derived default may need a name the model does not take)
    and the model's parameters and the manoeuvre's inputs, checked present and finite."""
    from ..params import PARAMETER_SPECS

    need = list(model.parameter_names) + list(maneuver.inputs)
    missing = [n for n in need if n not in base_params]
    if missing:
        raise ParameterError(f"base parameters lack {', '.join(missing)}")
    base = {n: float(base_params[n]) for n in base_params if n in PARAMETER_SPECS} | {
        n: float(base_params[n]) for n in need
    }
    bad = [n for n, v in base.items() if not math.isfinite(v)]
    if bad:
        raise ParameterError(f"base parameter {bad[0]} is not finite ({base[bad[0]]})")
    return base


def _checked_grid(grid: Sequence[np.ndarray], n_names: int, values: np.ndarray) -> list[np.ndarray]:
    """The per-name grid points, checked to generate ``values`` as their full factorial."""
    grid = [np.asarray(g, dtype=float).ravel() for g in grid]
    mesh = np.meshgrid(*grid, indexing="ij")
    want = np.stack([g.ravel() for g in mesh], axis=1)
    if len(grid) != n_names or want.shape != values.shape or not np.array_equal(want, values):
        raise ParameterError("grid points do not generate the given values (full factorial)")
    return grid


def _derived(base_params: Mapping[str, float], names: list[str]) -> tuple[list[str], dict]:
    """The base set's derived values that depend on a varied name (a worker derives them again
    per variant), and the formulas among them of a file's ``[derived]`` table."""
    from ..params import depends_on, derived_names

    derived = sorted(
        n for n in derived_names(base_params) if depends_on(n, base_params) & set(names)
    )
    formulas = {n: f.text for n, f in getattr(base_params, "formulas", {}).items() if n in derived}
    return derived, formulas


# --------------------------------------------------------------------------- worker side

_CACHE: dict[tuple, Any] = {}


def evaluate_rows(defn: Mapping[str, Any], values: np.ndarray) -> np.ndarray:
    """Metrics of the given variants (one call of :func:`icsus.analysis.sweep.evaluate`).

    The evaluator is row-independent: each variant's result is the same bits whatever its
    batch-mates (per-matrix scaling in :func:`icsus.analysis.sweep.batched_expm`; per-column CasADi maps),
    so the dataset is bit-for-bit independent of chunk size, worker count and execution order.
    ``tests/test_distributed.py`` checks this against a variant-by-variant evaluation.

    Parameters
    ----------
    defn : mapping
        A :class:`SweepDefinition`.
    values : ndarray, shape (n, len(defn["names"]))
        SI values of the variants.

    Returns
    -------
    ndarray, shape (n, len(defn["metrics"]))

    Raises
    ------
    GeneratedCodeError
        This process's generated model differs from the one the sweep was defined with.
    """
    from . import sweep as _sweep

    key = (defn["model"], defn["kinematics"], defn["wheels"])
    if key not in _CACHE:
        _CACHE[key] = _load_model(*key)
    m = _CACHE[key]
    if _model_fingerprint(m) != defn["model_fingerprint"]:
        raise GeneratedCodeError(
            f"generated model {m.name!r} here differs from the one the sweep was defined with "
            "(fingerprint mismatch): install the same icsus on the driver and every worker"
        )
    man = from_description(defn["maneuver"])
    here = _sweep.route(m, man, defn["metrics"], defn["route"]["route"], warn=False)
    if here != defn["route"]:
        raise RouteError(_route_mismatch("this worker", defn["route"], here))
    sources = {n: "default: derived (sweep definition)" for n in defn["derived"]}
    # a stop coefficient of 0 in a definition is the no-stop default of its base set (a given 0
    # is refused when the base set is built): it keeps that source, the one zero allowed
    sources |= {n: NO_STOP_SOURCE for n in STOPS if defn["base"].get(n) == 0.0}
    base = ParameterSet(defn["base"], sources, formulas=defn.get("formulas") or None)
    values = np.asarray(values, dtype=float)
    return _sweep.evaluate(
        m,
        base,
        defn["names"],
        values,
        man,
        defn["metrics"],
        method=defn["route"]["route"],  # the resolved route: never "auto" again
        workers=1,
    )


class RouteError(ParameterError):
    """This process would evaluate a sweep by another route (or toolchain) than the one its
    store was started with: the results would differ in their last bits, so it refuses."""


def _route_mismatch(who: str, stored: Mapping[str, str], here: Mapping[str, str]) -> str:
    """One line: how this process would compute the sweep otherwise than its store was started."""
    from .sweep import ROUTES

    if stored.get("route") != here.get("route"):
        name = {
            k: ROUTES.get(str(v), str(v)).split(",")[0]
            for k, v in (("s", stored.get("route")), ("h", here.get("route")))
        }
        return (
            f"the sweep was started on the {stored.get('route')!r} route ({name['s']}); {who} would "
            f"compute it on the {here.get('route')!r} route ({name['h']}), whose results differ in "
            "the last bits: resume where the route is the same (for 'compiled': a C compiler, cc "
            "or $CC) or use another --store"
        )
    keys = sorted(k for k in set(stored) | set(here) if stored.get(k) != here.get(k))
    what = "; ".join(
        f"{k} {stored.get(k, 'none')!r} there, {here.get(k, 'none')!r} here" for k in keys
    )
    return (
        f"the sweep was started with another toolchain than {who} has ({what}): resume with the "
        "same installation or use another --store"
    )


def _task(defn: Mapping[str, Any], values: np.ndarray) -> np.ndarray:
    return evaluate_rows(defn, values)


# --------------------------------------------------------------------------- the store
#
# The store is a standard xarray zarr dataset: the sweep's dataset (icsus.analysis.sweep.dataset, the
# layout of its netCDF file) with the metrics NaN until computed and a boolean ``completed``
# mask over the same dimensions. Its chunks are contiguous blocks of variants in C order (the
# trailing dimensions whole). Next to the zarr nodes, two kinds of plain JSON files:
#   icsus-store.json          format, digest, definition, chunk size, chunk layout
#   icsus-chunk-<i>.json      commit record of chunk i: its variant range and the SHA-256 of its
#                             results, written (atomically) after the data and the mask.
# A chunk counts as committed only when its record exists, names it, and the data read back from
# the store hash to the recorded digest with the mask set: a deleted, truncated, corrupted or
# swapped chunk file (or record) is recomputed on resume. Damaged store metadata is refused.

_META = "icsus-store.json"


def _record_name(i: int) -> str:
    return f"icsus-chunk-{i}.json"


def _chunk_shape(shape: tuple[int, ...], chunk_size: int) -> tuple[int, ...]:
    """Chunk shape whose chunks are contiguous runs of at most ``chunk_size`` variants (or one
    row of the last dimension when that alone is longer): trailing dimensions whole, one
    dimension cut, leading dimensions 1."""
    out = [1] * len(shape)
    inner = 1
    for d in range(len(shape) - 1, -1, -1):
        if inner * shape[d] <= chunk_size:
            out[d] = shape[d]
            inner *= shape[d]
            continue
        out[d] = max(1, chunk_size // inner)
        break
    return tuple(out)


def _chunk_regions(shape: tuple[int, ...], cshape: tuple[int, ...]) -> list[tuple[int, int, tuple]]:
    """Per chunk in C order: (first variant, end variant, region as a tuple of slices)."""
    counts = [-(-n // c) for n, c in zip(shape, cshape, strict=True)]
    out = []
    for i in range(int(np.prod(counts))):
        idx = np.unravel_index(i, counts)
        region = tuple(
            slice(j * c, min((j + 1) * c, n)) for j, c, n in zip(idx, cshape, shape, strict=True)
        )
        start = int(np.ravel_multi_index([r.start for r in region], shape))
        size = int(np.prod([r.stop - r.start for r in region]))
        out.append((start, start + size, region))
    return out


def _digest(block: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(block, dtype="<f8").tobytes()).hexdigest()


def _template(defn: Mapping[str, Any], values: np.ndarray):
    """The dataset layout of a definition without the model objects (API use of :func:`run`):
    grid dimensions, or a ``variant`` dimension with the varied values as coordinates."""
    import xarray as xr

    from .sweep import METRICS

    names, metrics = defn["names"], defn["metrics"]
    units = {n: _unit(defn, n) for n in names}
    if defn["grid"] is not None:
        pts = [np.asarray(p, dtype=float) for p in defn["grid"]]
        dims, shape = list(names), tuple(p.size for p in pts)
        coords = {n: (n, p, {"units": units[n]}) for n, p in zip(names, pts, strict=True)}
    else:
        dims, shape = ["variant"], (values.shape[0],)
        coords = {n: ("variant", values[:, j], {"units": units[n]}) for j, n in enumerate(names)}
        coords["variant"] = np.arange(values.shape[0])
    nan = np.full(shape, np.nan)
    data = {m: (dims, nan, _metric_attrs(METRICS, m)) for m in metrics}
    base = list(defn["base"])
    attrs = {
        "model": defn["model"],
        "kinematics": defn["kinematics"],
        "wheels": defn["wheels"],
        "maneuver": defn["maneuver"]["name"],
        "duration_s": defn["maneuver"]["duration"],
        "n_samples": defn["maneuver"]["n_samples"],
        "maneuver_settings": json.dumps(defn["maneuver"]["settings"], sort_keys=True),
        "discard_s": defn["maneuver"]["discard_s"],
        "method": defn["method"],
        "base_parameter_names": ",".join(base),
        "base_parameter_values": np.array([defn["base"][n] for n in base]),
    }
    from .sweep import describe_dataset

    m = _load_model(defn["model"], defn["kinematics"], defn["wheels"])
    ds = xr.Dataset(data, coords=coords, attrs=attrs)
    return describe_dataset(ds, m, from_description(defn["maneuver"]), defn["route"])


def _zarr_documents(path: Path) -> dict[str, bytes]:
    """The raw ``zarr.json`` of the store's root and of each of its arrays, by node name."""
    out = {"": (path / "zarr.json").read_bytes()}
    for child in sorted(os.listdir(path)):
        doc = path / child / "zarr.json"
        if os.path.isfile(doc):
            out[child] = doc.read_bytes()
    return out


def _metadata_digests(path: Path) -> dict[str, str]:
    """SHA-256 of every zarr metadata document of the store (the root's holds the consolidated
    copies): the record that :class:`_Store` checks before it trusts a dtype, shape or codec."""
    return {n: hashlib.sha256(b).hexdigest() for n, b in _zarr_documents(path).items()}


def _data_digests(group, skip: Sequence[str]) -> dict[str, str]:
    """SHA-256 of the data of every array but ``skip`` (the coordinates, written once)."""
    out = {}
    for name, arr in sorted(group.arrays()):
        if name not in skip:
            data = np.ascontiguousarray(np.asarray(arr[...]))
            out[name] = hashlib.sha256(str(data.dtype).encode() + data.tobytes()).hexdigest()
    return out


def _write_meta(path: Path, meta: Mapping[str, Any]) -> None:
    from ..io import atomic_write_text

    atomic_write_text(path / _META, json.dumps(dict(meta), sort_keys=True))


def _refuse(path: Path, why: str) -> ParameterError:
    return ParameterError(
        f"{path}: damaged sweep store ({why}); delete it or choose another --store"
    )


def _read_meta(path: Path) -> dict[str, Any]:
    try:
        with open(path / _META, encoding="utf-8") as fh:
            meta = json.load(fh)
    except FileNotFoundError:
        raise ParameterError(
            f"{path} exists and is not an icsus sweep store; choose another --store"
        ) from None
    except (OSError, ValueError) as exc:
        raise _refuse(path, f"{_META} unreadable: {type(exc).__name__}") from None
    keys = (
        "format",
        "digest",
        "definition",
        "chunk_size",
        "chunk_shape",
        "shape",
        "metrics",
        "zarr_sha256",
        "data_sha256",
    )
    if not isinstance(meta, dict) or any(k not in meta for k in keys):
        raise _refuse(path, f"{_META} lacks keys")
    if meta["format"] != _FORMAT:
        raise ParameterError(f"{path} is not an icsus sweep store of format {_FORMAT}")
    return meta


class _Store:
    """An open sweep store: its metadata, zarr arrays and chunk layout."""

    def __init__(self, path: Path) -> None:
        import zarr

        self.path = path
        self.meta = _read_meta(path)
        try:  # every metadata document as recorded (an edited dtype, shape, codec, attribute)
            found = _metadata_digests(path)
        except OSError as exc:
            raise _refuse(path, f"zarr metadata unreadable: {exc.strerror}") from None
        want = self.meta["zarr_sha256"]
        if not isinstance(want, dict) or found != want:
            changed = sorted(
                set(found) ^ set(want if isinstance(want, dict) else {})
                | {n for n in found if isinstance(want, dict) and want.get(n) != found[n]}
            )
            shown = ", ".join(f"{n or '.'}/zarr.json" for n in changed[:3]) or "its record"
            raise _refuse(path, f"zarr metadata {shown} differs from its SHA-256 record")
        try:
            self.group = zarr.open_group(str(path), mode="r+")
            self.arrays = [self.group[m] for m in self.meta["metrics"]]
            self.completed = self.group["completed"]
            shape = tuple(int(n) for n in self.meta["shape"])
            ok = all(tuple(a.shape) == shape for a in [*self.arrays, self.completed])
        except Exception as exc:  # zarr raises many types for damaged metadata
            raise _refuse(path, f"zarr metadata unreadable: {type(exc).__name__}") from None
        if not ok:
            raise _refuse(path, "array shapes do not match its definition")
        try:
            data = _data_digests(self.group, [*self.meta["metrics"], "completed"])
        except Exception as exc:  # a damaged coordinate chunk
            raise _refuse(path, f"coordinates unreadable: {type(exc).__name__}") from None
        if data != self.meta["data_sha256"]:
            bad = sorted(n for n in data if data[n] != self.meta["data_sha256"].get(n))
            raise _refuse(path, f"coordinate data {', '.join(bad) or '?'} differs from its record")
        cshape = tuple(int(c) for c in self.meta["chunk_shape"])
        if cshape != _chunk_shape(shape, int(self.meta["chunk_size"])):
            raise _refuse(path, "chunk layout does not match its chunk size")
        self.shape = shape
        self.regions = _chunk_regions(shape, tuple(int(c) for c in self.meta["chunk_shape"]))

    @property
    def n_chunks(self) -> int:
        return len(self.regions)

    def read(self, i: int) -> np.ndarray:
        """Results of chunk ``i``, shape (variants, metrics)."""
        _, _, region = self.regions[i]
        return np.stack([np.asarray(a[region], dtype=float).ravel() for a in self.arrays], axis=1)

    def verified(self, i: int) -> bool:
        """Chunk ``i`` is committed: its record names it and matches the data and the mask."""
        start, end, region = self.regions[i]
        try:
            with open(self.path / _record_name(i), encoding="utf-8") as fh:
                rec = json.load(fh)
            if rec != {"chunk": i, "start": start, "end": end, "sha256": rec.get("sha256")}:
                return False
            if not bool(np.all(np.asarray(self.completed[region]))):
                return False
            return _digest(self.read(i)) == rec["sha256"]
        except Exception:  # a missing, truncated or corrupt record or chunk file: recompute
            return False

    def commit(self, i: int, block: np.ndarray) -> None:
        """Write chunk ``i``: data first, then the mask, then its record (atomically)."""
        from ..io import atomic_write_text

        start, end, region = self.regions[i]
        sizes = tuple(r.stop - r.start for r in region)
        for j, a in enumerate(self.arrays):
            a[region] = block[:, j].reshape(sizes)
        self.completed[region] = np.ones(sizes, dtype=bool)
        rec = {"chunk": i, "start": start, "end": end, "sha256": _digest(block)}
        atomic_write_text(self.path / _record_name(i), json.dumps(rec, sort_keys=True))

    def record_metadata(self) -> None:
        """Record the SHA-256 of the metadata this process has just rewritten (attributes)."""
        self.meta["zarr_sha256"] = _metadata_digests(self.path)
        _write_meta(self.path, self.meta)

    def invalidate(self, i: int) -> None:
        """Forget chunk ``i`` (before recomputing it)."""
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path / _record_name(i))


def _create_store(path: Path, defn: SweepDefinition, template, chunk_size: int) -> None:
    """Write an empty store (the template's layout, NaN metrics, mask False) and swap it in."""
    import zarr

    shape = tuple(int(n) for n in template[defn["metrics"][0]].shape)
    cshape = _chunk_shape(shape, chunk_size)
    ds = template.copy()
    ds["completed"] = (
        template[defn["metrics"][0]].dims,
        np.zeros(shape, dtype=bool),
        {"long_name": "variant computed and committed", "units": "1"},
    )
    ds.attrs["n_no_equilibrium"] = -1  # known when the last chunk is committed
    encoding = {v: {"chunks": cshape} for v in [*defn["metrics"], "completed"]}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.parent / f".{path.name}.init-{uuid.uuid4().hex[:12]}"
    cm = _quiet_zarr()
    try:
        ds.to_zarr(str(tmp), mode="w-", encoding=encoding, consolidated=True, compute=True)
        zarr.consolidate_metadata(str(tmp))
        group = zarr.open_group(str(tmp), mode="r")
        meta = {
            "format": _FORMAT,
            "digest": defn.digest,
            "definition": _jsonable(defn),
            "chunk_size": chunk_size,
            "chunk_shape": list(cshape),
            "shape": list(shape),
            "metrics": list(defn["metrics"]),
            "zarr_sha256": _metadata_digests(tmp),
            "data_sha256": _data_digests(group, [*defn["metrics"], "completed"]),
        }
        _write_meta(tmp, meta)
        os.rename(tmp, path)  # a store appears complete or not at all
    except BaseException:
        import shutil

        shutil.rmtree(tmp, ignore_errors=True)
        raise
    finally:
        cm.__exit__(None, None, None)


def _open_store(
    path: Path, defn: SweepDefinition, values: np.ndarray, chunk_size: int | None, template=None
) -> _Store:
    """Open (resume) or create the store."""
    if path.exists():
        meta = _read_meta(path)
        if meta["digest"] != defn.digest:
            old = meta.get("definition", {})
            old = old if isinstance(old, dict) else {}
            diff = sorted(k for k in set(old) | set(defn) if old.get(k) != _jsonable(defn).get(k))
            if diff == ["route"] and isinstance(old.get("route"), dict):
                raise RouteError(
                    f"{path}: " + _route_mismatch("this run", old["route"], defn["route"])
                )
            raise ParameterError(
                f"{path} holds a different sweep (differs in: {', '.join(diff) or 'digest'}); "
                "use another --store or delete it"
            )
        stored = int(meta["chunk_size"])
        if chunk_size is not None and chunk_size != stored:
            raise ParameterError(
                f"{path} was written with --chunk-size {stored}; resume with that or omit it"
            )
        return _Store(path)
    chunk_size = DEFAULT_CHUNK_SIZE if chunk_size is None else chunk_size
    try:
        _create_store(
            path, defn, _template(defn, values) if template is None else template, chunk_size
        )
    except FileExistsError:
        pass
    except OSError as err:  # a full disk, a read-only folder: one line naming the store
        if not path.exists():
            from ..io import os_error

            raise os_error("--store", os.fspath(path), err) from None
    if not path.exists():  # pragma: no cover - rename failed without a racing creator
        raise ParameterError(f"cannot create the sweep store {path}")
    return _open_store(path, defn, values, chunk_size)


def _jsonable(defn: Mapping[str, Any]) -> dict[str, Any]:
    return json.loads(json.dumps(dict(defn)))


def store_progress(store: str | os.PathLike[str]) -> tuple[int, int]:
    """Chunks committed (verified against their records) and chunks in total of a sweep store.

    Parameters
    ----------
    store : path
        A ``.zarr`` folder written by :func:`run`.

    Returns
    -------
    (int, int)
        ``(committed, total)``.
    """
    st = _Store(Path(store))
    return sum(st.verified(i) for i in range(st.n_chunks)), st.n_chunks


def open_dataset(store: str | os.PathLike[str]):
    """The dataset of a sweep store (finished or not: unverified variants are NaN).

    The store is also a plain xarray zarr dataset: ``xarray.open_zarr(store)`` reads it with the
    same dimensions, coordinates and attributes as the sweep's netCDF file, plus the boolean
    ``completed`` mask. This function additionally checks every chunk against its commit record
    and masks out (NaN, ``completed`` False) any that fails.

    Parameters
    ----------
    store : path
        A ``.zarr`` folder written by :func:`run`.

    Returns
    -------
    xarray.Dataset
        As the sweep's netCDF, plus ``completed`` and the attributes ``sweep_digest``,
        ``chunks_committed``, ``chunks_total``.
    """
    import xarray as xr

    path = Path(store)
    st = _Store(path)
    ok = [st.verified(i) for i in range(st.n_chunks)]
    metrics = st.meta["metrics"]
    try:  # the layout (coordinates, attributes) from xarray; the data only from verified chunks
        with xr.open_zarr(str(path), consolidated=True) as z:
            ds = z.drop_vars([*metrics, "completed"]).load()
            layout = {v: (z[v].dims, dict(z[v].attrs)) for v in [*metrics, "completed"]}
    except Exception as exc:  # zarr raises many types for damaged metadata
        raise _refuse(path, f"not readable by xarray: {type(exc).__name__}") from None
    n = int(np.prod(st.shape))
    res = np.full((n, len(metrics)), np.nan)
    done = np.zeros(n, dtype=bool)
    for i, (s, e, _) in enumerate(st.regions):
        if ok[i]:
            res[s:e] = st.read(i)
            done[s:e] = True
    for j, m in enumerate(metrics):
        ds[m] = (layout[m][0], res[:, j].reshape(st.shape), layout[m][1])
    ds["completed"] = (layout["completed"][0], done.reshape(st.shape), layout["completed"][1])
    ds = ds[[*metrics, "completed"]].assign_attrs(ds.attrs)
    ds.attrs.update(
        sweep_digest=st.meta["digest"], chunks_committed=int(sum(ok)), chunks_total=st.n_chunks
    )
    return ds


STORE_ONLY = ("completed", "sweep_digest", "chunks_committed", "chunks_total")
"""What :func:`open_dataset` adds to the sweep's dataset (a variable and attributes)."""


def sweep_dataset(ds):
    """``ds`` from :func:`open_dataset` without :data:`STORE_ONLY`: the sweep's netCDF layout."""
    out = ds.drop_vars("completed", errors="ignore")
    out.attrs = {k: v for k, v in ds.attrs.items() if k not in STORE_ONLY}
    return out


def _quiet_zarr():
    """Silence zarr's notes on consolidated metadata and on the store's own JSON files."""
    import warnings

    cm = warnings.catch_warnings()
    cm.__enter__()
    warnings.filterwarnings("ignore", module=r"zarr(\..*)?")
    return cm


def set_attributes(store: str | os.PathLike[str], ds) -> None:
    """Give a finished store the global and per-variable attributes of ``ds`` (the sweep's
    netCDF dataset, with its CF and provenance attributes), so ``xarray.open_zarr(store)`` and
    the netCDF carry the same attributes."""
    import zarr

    st = _Store(Path(store))
    cm = _quiet_zarr()
    try:
        st.group.attrs.update(_zarr_attrs(ds.attrs))
        for name in ds.variables:
            if name in st.group:
                st.group[name].attrs.update(_zarr_attrs(ds[name].attrs))
        zarr.consolidate_metadata(str(st.path))
        st.record_metadata()
    finally:
        cm.__exit__(None, None, None)


def _zarr_attrs(attrs: Mapping[str, Any]) -> dict[str, Any]:
    """Attributes as JSON values (numpy arrays and scalars to lists and numbers)."""
    out = {}
    for k, v in attrs.items():
        if isinstance(v, np.ndarray):
            v = v.tolist()
        elif isinstance(v, np.generic):
            v = v.item()
        out[k] = v
    return out


def _finish(st: _Store) -> None:
    """Record the number of variants without equilibrium once every chunk is committed (so the
    store's attributes equal the netCDF's) and re-consolidate the zarr metadata."""
    import zarr

    first = np.asarray(st.arrays[0][...], dtype=float)
    cm = _quiet_zarr()
    try:
        st.group.attrs["n_no_equilibrium"] = int(np.isnan(first).sum())
        zarr.consolidate_metadata(str(st.path))
        st.record_metadata()
    finally:
        cm.__exit__(None, None, None)


def _unit(d: Mapping[str, Any], name: str) -> str:
    from ..params import PARAMETER_SPECS

    return PARAMETER_SPECS[name].unit if name in PARAMETER_SPECS else ""


def _metric_attrs(METRICS: Mapping[str, tuple], m: str) -> dict[str, str]:
    return {"units": METRICS[m][2], "long_name": METRICS[m][3]}


# --------------------------------------------------------------------------- the driver


def run(
    defn: SweepDefinition,
    values: np.ndarray,
    store: str | os.PathLike[str],
    *,
    client: Any = None,
    scheduler: str | None = None,
    n_workers: int | None = None,
    chunk_size: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    connect_timeout: float = 20.0,
    template: Any = None,
):
    """Evaluate a sweep on Dask, committing each finished chunk to a zarr store; resumable.

    Re-running with the same definition and store computes only the chunks not yet committed (after
    Ctrl-C, a killed worker or a killed driver); nothing is lost or computed twice into the store.
    A chunk is committed by writing its results, then its completion marker (zarr writes each
    file atomically), so a chunk is either fully there and marked or recomputed.

    Parameters
    ----------
    defn : SweepDefinition
        From :func:`definition`.
    values : ndarray, shape (n_variants, n_names)
        The values the definition was made from (checked against its digest).
    store : path
        The ``.zarr`` folder; created if absent. A store of a different sweep is refused.
    client : distributed.Client, optional
        Where to compute. Default: ``scheduler`` if given, else a new LocalCluster (processes,
        one thread each) closed at the end.
    scheduler : str, optional
        Address of a running Dask scheduler, e.g. ``tcp://10.0.0.5:8786``.
    n_workers : int, optional
        Workers of the default LocalCluster (default: the CPU count).
    chunk_size : int, optional
        Variants per task and per stored chunk (default :data:`DEFAULT_CHUNK_SIZE`; a resumed store
        keeps its own).
    progress : callable, optional
        ``progress(committed_chunks, total_chunks)`` after each commit.
    connect_timeout : float
        Seconds to wait for ``scheduler`` to answer.
    template : xarray.Dataset, optional
        The layout of a new store (:func:`icsus.analysis.sweep.dataset`); default one built from ``defn``.

    Returns
    -------
    xarray.Dataset
        As :func:`open_dataset`.

    Raises
    ------
    ParameterError
        Bad chunk size, a store of another sweep, values not matching the definition, a
        scheduler that does not answer.
    SimulationError
        A chunk's evaluation failed, or workers kept dying on it.
    """
    values = np.asarray(values, dtype=float)
    if _values_digest(values) != defn["values_sha256"]:
        raise ParameterError("values do not match the sweep definition")
    if chunk_size is not None and (not isinstance(chunk_size, int) or chunk_size < 1):
        raise ParameterError(f"--chunk-size must be a positive integer, not {chunk_size!r}")
    path = Path(store)
    st = _open_store(path, defn, values, chunk_size, template)
    todo = [i for i in range(st.n_chunks) if not st.verified(i)]
    for i in todo:  # a damaged or half-written chunk is computed again
        st.invalidate(i)
    if todo:
        _compute(st, defn, values, todo, client, scheduler, n_workers, progress, connect_timeout)
    _finish(st)
    return open_dataset(path)


def _compute(
    st, defn, values, todo, client, scheduler, n_workers, progress, connect_timeout
) -> None:
    from concurrent.futures import CancelledError

    from distributed import Client, LocalCluster, as_completed
    from distributed.scheduler import KilledWorker

    total = st.n_chunks
    committed = total - len(todo)
    with ExitStack() as stack:
        if client is None:
            if scheduler is not None:
                try:
                    client = stack.enter_context(Client(scheduler, timeout=connect_timeout))
                except (OSError, TimeoutError, ValueError) as exc:
                    raise ParameterError(
                        f"cannot connect to the Dask scheduler at {scheduler!r} "
                        f"({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'no reply'})"
                    ) from None
            else:
                from ..interrupt import shielded

                with shielded():  # the workers inherit SIGINT blocked: Ctrl-C is the driver's
                    cluster = stack.enter_context(
                        LocalCluster(
                            n_workers=n_workers or os.cpu_count() or 1,
                            threads_per_worker=1,
                            processes=True,
                            dashboard_address=":0",  # any free port: never clash with a running one
                        )
                    )
                client = stack.enter_context(Client(cluster))
        payload = dict(defn)
        where: dict[str, tuple[int, int, int]] = {}
        futures = []
        for i in todo:
            s, e, _ = st.regions[i]
            key = f"icsus-sweep-{defn.digest[:16]}-{i}"
            futures.append(client.submit(_task, payload, values[s:e], key=key, pure=False))
            where[key] = (i, s, e)
        try:
            for fut in as_completed(futures):
                i, s, e = where[fut.key]
                try:
                    block = fut.result()
                except (KilledWorker, CancelledError) as exc:
                    raise SimulationError(
                        f"sweep chunk {i} could not be computed: workers died ({type(exc).__name__})"
                    ) from None
                st.commit(i, block)  # data, mask, then the record: verifiable on resume
                committed += 1
                if progress is not None:
                    progress(committed, total)
        except BaseException:
            client.cancel(futures)
            raise


def sweep(
    model: Model,
    base_params: Mapping[str, float],
    varies: Sequence[Any],
    maneuver: Any,
    metrics: Sequence[str],
    *,
    store: str | os.PathLike[str],
    method: str = "auto",
    **kwargs: Any,
):
    """Full-factorial sweep on Dask into a resumable zarr store (the distributed twin of
    :func:`icsus.analysis.sweep.sweep`).

    Parameters
    ----------
    model, base_params, maneuver, metrics, method
        As for :func:`icsus.analysis.sweep.evaluate`.
    varies : sequence of icsus.analysis.sweep.Vary
        Each becomes a dimension (SI coordinate).
    store : path
        The ``.zarr`` folder (created, or resumed when it holds the same sweep).
    **kwargs
        ``client``, ``scheduler``, ``n_workers``, ``chunk_size``, ``progress`` of :func:`run`.

    Returns
    -------
    xarray.Dataset
    """
    from .sweep import dataset, grid

    if not varies:
        raise ParameterError("give at least one --vary")
    names, pts, values = grid(varies)
    defn = definition(model, base_params, names, values, maneuver, metrics, method=method, grid=pts)
    nan = np.full((values.shape[0], len(defn["metrics"])), np.nan)
    template = dataset(
        model, base_params, names, pts, maneuver, defn["metrics"], nan, method, defn["route"]
    )
    return run(defn, values, store, template=template, **kwargs)
