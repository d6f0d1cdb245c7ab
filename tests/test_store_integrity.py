"""The Dask sweep store under damage: every chunk is checked against its commit record, so a
deleted, truncated, corrupted or swapped chunk (or record) is recomputed to the same bits, and
damaged store metadata is refused in one line naming the store. Also: the store is a standard
xarray zarr dataset equal to the sweep's netCDF."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("distributed")
pytest.importorskip("zarr")
xr = pytest.importorskip("xarray")

import icsus  # noqa: E402
from icsus.analysis import distributed as D  # noqa: E402
from icsus.analysis import sweep as S  # noqa: E402
from icsus.errors import ParameterError  # noqa: E402
from icsus.params import builtin  # noqa: E402

SPORT = builtin("sport")
MODEL = icsus.model("interconnected")
MAN = S.maneuver("traction-step", duration=2.0, n_samples=201)
METRICS = ["peak_abs_y", "min_R1"]
VARIES = [S.parse_vary("k=40e3:90e3:6"), S.parse_vary("c=3000:7000:3")]  # 18 variants
CHUNK = 6  # -> 3 chunks of 2 x 3 variants


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    with LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        with Client(cluster) as c:
            yield c


@pytest.fixture(scope="module")
def finished(tmp_path_factory, client):
    """A finished store and the in-process sweep it must equal."""
    store = tmp_path_factory.mktemp("ref") / "s.zarr"
    ds = D.sweep(MODEL, SPORT, VARIES, MAN, METRICS, store=store, client=client, chunk_size=CHUNK)
    plain = S.sweep(MODEL, SPORT, VARIES, MAN, METRICS)
    return store, ds, plain


def _bits(ds) -> np.ndarray:
    return np.stack([ds[m].values.ravel() for m in METRICS]).view(np.uint64)


def _copy(finished, tmp_path) -> Path:
    store = tmp_path / "s.zarr"
    shutil.copytree(finished[0], store)
    return store


def _chunk_file(store: Path, metric: str, i: int) -> Path:
    files = sorted(p for p in (store / metric / "c").rglob("*") if p.is_file())
    assert len(files) == 3, files
    return files[i]


def test_store_equals_the_netcdf_layout(finished, tmp_path):
    store, ds, plain = finished
    np.testing.assert_array_equal(_bits(ds), _bits(plain))
    with xr.open_zarr(store) as z:
        z = z.load()
    assert bool(z["completed"].all())
    assert dict(z.sizes) == dict(plain.sizes) and set(z.coords) == set(plain.coords)
    # what the CLI does: the netCDF's attributes (CF, provenance) are given to the store too
    store = _copy(finished, tmp_path)
    nc = tmp_path / "s.nc"
    S.save_dataset(plain, nc)
    with xr.open_dataset(nc) as back:
        back = back.load()
    D.set_attributes(store, back)
    with xr.open_zarr(store) as z:
        xr.testing.assert_identical(z.load().drop_vars("completed"), back)


def test_unfinished_store_reads_nan_and_completed_false(finished, tmp_path):
    store = _copy(finished, tmp_path)
    (store / "icsus-chunk-1.json").unlink()
    ds = D.open_dataset(store)
    assert ds.attrs["chunks_committed"] == 2
    done = ds["completed"].values.ravel()
    assert done.sum() == 12 and np.isnan(ds["min_R1"].values.ravel()[~done]).all()


def _damage(store: Path, how: str) -> None:
    a, b = _chunk_file(store, "min_R1", 0), _chunk_file(store, "min_R1", 2)
    if how == "delete chunk":
        a.unlink()
    elif how == "truncate chunk":
        a.write_bytes(a.read_bytes()[:5])
    elif how == "corrupt chunk":
        data = bytearray(a.read_bytes())
        data[len(data) // 2] ^= 0xFF
        a.write_bytes(bytes(data))
    elif how == "swap chunks":
        da, db = a.read_bytes(), b.read_bytes()
        a.write_bytes(db)
        b.write_bytes(da)
    elif how == "delete mask chunk":
        _chunk_file(store, "completed", 1).unlink()
    elif how == "delete record":
        (store / "icsus-chunk-1.json").unlink()
    elif how == "swap records":
        ra, rb = store / "icsus-chunk-0.json", store / "icsus-chunk-2.json"
        ta, tb = ra.read_text(), rb.read_text()
        ra.write_text(tb)
        rb.write_text(ta)
    elif how == "corrupt record":
        (store / "icsus-chunk-2.json").write_text("{not json")
    else:  # pragma: no cover
        raise AssertionError(how)


DAMAGE = [
    "delete chunk",
    "truncate chunk",
    "corrupt chunk",
    "swap chunks",
    "delete mask chunk",
    "delete record",
    "swap records",
    "corrupt record",
]


@pytest.mark.parametrize("how", DAMAGE)
def test_damaged_chunk_is_never_read_as_a_result(finished, tmp_path, how):
    store = _copy(finished, tmp_path)
    _damage(store, how)
    committed, total = D.store_progress(store)
    assert committed < total  # the damage is seen
    ds = D.open_dataset(store)
    ok = ds["completed"].values.ravel()
    good = _bits(finished[1])[:, ok]
    np.testing.assert_array_equal(_bits(ds)[:, ok], good)  # what is shown is right ...
    assert np.isnan(ds["min_R1"].values.ravel()[~ok]).all()  # ... the rest is NaN, unfinished


@pytest.mark.parametrize("how", DAMAGE)
def test_damaged_chunk_is_recomputed_to_the_same_bits(finished, tmp_path, client, how):
    store = _copy(finished, tmp_path)
    _damage(store, how)
    seen = []
    ds = D.sweep(
        MODEL,
        SPORT,
        VARIES,
        MAN,
        METRICS,
        store=store,
        client=client,
        progress=lambda d, t: seen.append(d),
    )
    assert seen, "nothing was recomputed"
    np.testing.assert_array_equal(_bits(ds), _bits(finished[1]))
    assert D.store_progress(store) == (3, 3)


@pytest.mark.parametrize(
    ("target", "content"),
    [
        ("icsus-store.json", "{broken"),
        ("icsus-store.json", json.dumps({"format": "icsus-sweep-store/2"})),
        ("min_R1/zarr.json", "{broken"),
        ("zarr.json", "\x00\x01"),
    ],
)
def test_damaged_store_metadata_is_refused_naming_the_store(
    finished, tmp_path, client, target, content
):
    store = _copy(finished, tmp_path)
    (store / target).write_text(content)
    with pytest.raises(ParameterError) as err:
        D.sweep(MODEL, SPORT, VARIES, MAN, METRICS, store=store, client=client)
    msg = str(err.value)
    assert "\n" not in msg and str(store) in msg and "damaged" in msg


def test_a_folder_that_is_not_a_store_is_refused(tmp_path, client):
    store = tmp_path / "s.zarr"
    store.mkdir()
    (store / "something").write_text("x")
    with pytest.raises(ParameterError, match="not an icsus sweep store"):
        D.sweep(MODEL, SPORT, VARIES, MAN, METRICS, store=store, client=client)


def test_chunk_size_far_above_the_variant_count(tmp_path, client, finished):
    ds = D.sweep(
        MODEL,
        SPORT,
        VARIES,
        MAN,
        METRICS,
        store=tmp_path / "s.zarr",
        client=client,
        chunk_size=10**12,
    )
    np.testing.assert_array_equal(_bits(ds), _bits(finished[1]))
    assert ds.attrs["chunks_total"] == 1


def _edit_json(path: Path, edit) -> None:
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc))


def _set_dtype(doc, dtype="float32"):
    doc["data_type"] = dtype


def _consolidated_dtype(doc):
    doc["consolidated_metadata"]["metadata"]["min_R1"]["data_type"] = "float32"


def _fill(doc):
    doc["fill_value"] = 0.0


def _attr(doc):
    doc.setdefault("attributes", {})["units"] = "furlong"


def _codec(doc):
    doc["codecs"] = [c for c in doc["codecs"] if c["name"] == "bytes"]


@pytest.mark.parametrize(
    ("target", "edit"),
    [
        ("min_R1/zarr.json", _set_dtype),  # resumed, this gave an all-NaN result and exit 0
        ("peak_abs_y/zarr.json", _set_dtype),
        ("completed/zarr.json", lambda d: _set_dtype(d, "uint8")),
        ("zarr.json", _consolidated_dtype),  # the consolidated copy of the same dtype
        ("min_R1/zarr.json", _fill),
        ("min_R1/zarr.json", _attr),
        ("min_R1/zarr.json", _codec),
        ("k/zarr.json", _set_dtype),  # a coordinate
    ],
)
def test_edited_zarr_metadata_is_refused_not_trusted(finished, tmp_path, client, target, edit):
    """Each array's metadata is checked against the SHA-256 record of the store: a plausible
    edit (valid JSON, a valid dtype) is refused in one line, never read as results."""
    store = _copy(finished, tmp_path)
    _edit_json(store / target, edit)
    for call in (
        lambda: D.sweep(MODEL, SPORT, VARIES, MAN, METRICS, store=store, client=client),
        lambda: D.open_dataset(store),
    ):
        with pytest.raises(ParameterError) as err:
            call()
        msg = str(err.value)
        assert "\n" not in msg and str(store) in msg and "SHA-256 record" in msg, msg


def test_edited_coordinate_data_is_refused(finished, tmp_path, client):
    import zarr

    store = _copy(finished, tmp_path)
    arr = zarr.open_array(str(store / "c"), mode="r+")
    arr[0] = 1.0  # a coordinate's chunk, not covered by any commit record
    with pytest.raises(ParameterError, match="coordinate data c differs from its record"):
        D.open_dataset(store)


def test_own_attribute_updates_keep_the_record(finished, tmp_path, client):
    """The store rewrites its metadata itself (set_attributes, the finishing count): the record
    follows, so a finished store resumes and reopens."""
    store = _copy(finished, tmp_path)
    ds = D.open_dataset(store)
    D.set_attributes(store, D.sweep_dataset(ds).assign_attrs(history="edited by icsus"))
    again = D.sweep(MODEL, SPORT, VARIES, MAN, METRICS, store=store, client=client)
    np.testing.assert_array_equal(_bits(again), _bits(finished[1]))
    assert D.open_dataset(store).attrs["history"] == "edited by icsus"


def test_full_disk_at_store_creation_is_one_line(tmp_path, client, monkeypatch):
    """zarr writing the new store hits ENOSPC: one OutputError naming --store, no traceback, no
    half store left (it was a 118-line traceback)."""
    import errno

    from icsus.errors import OutputError

    real = D._create_store

    def full(path, *a, **k):
        def no_space(*_a, **_k):
            raise OSError(errno.ENOSPC, "No space left on device")

        monkeypatch.setattr(D, "_write_meta", no_space)
        return real(path, *a, **k)

    monkeypatch.setattr(D, "_create_store", full)
    store = tmp_path / "s.zarr"
    with pytest.raises(OutputError) as err:
        D.sweep(MODEL, SPORT, VARIES, MAN, METRICS, store=store, client=client)
    msg = str(err.value)
    assert msg == f"--store {store}: cannot write (no space left on the device)"
    assert sorted(p.name for p in tmp_path.iterdir()) == []
