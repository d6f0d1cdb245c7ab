"""Fits the ecosystem: extras named when missing, strict JSON, netCDF4 with CF attributes and
provenance, CSV headers, JSON parameter files, results as xarray/pandas, the version."""

from __future__ import annotations

import hashlib
import json
import math
import re
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from icsus.cli import main
from icsus.errors import MissingExtraError
from icsus.extras import EXTRAS, require
from icsus.io import formats

ROOT = Path(__file__).resolve().parent.parent
SWEEP = ["sweep", "--model", "conventional", "--maneuver", "braking", "--duration", "1"]
SWEEP += ["--samples", "101", "--vary", "k1=1e5:2e5:3", "--metric", "peak_abs_theta"]


def _strict(text: str):
    def refuse(name):
        raise ValueError(f"{name} is not strict JSON")

    return json.loads(text, parse_constant=refuse)


# -- extras --------------------------------------------------------------------------------------
def _requirement_name(req: str) -> str:
    return re.split(r"[\[<>=!~; ]", req, maxsplit=1)[0].lower().replace("_", "-")


def test_every_extra_installs_what_its_feature_imports():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"
    ]
    assert set(EXTRAS) <= set(extras)
    for extra, (_, modules) in EXTRAS.items():
        names = {_requirement_name(r) for r in extras[extra]}
        for dist in modules.values():
            assert dist.lower() in names, f"[{extra}] does not install {dist}"


def test_runtime_does_not_pin_or_need_sympy():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert "sympy" not in {_requirement_name(r) for r in project["dependencies"]}
    assert "sympy==1.14.0" in project["optional-dependencies"]["derive"]


def test_gsa_without_salib_names_its_extra_in_one_line(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "SALib", None)  # import of it raises ImportError
    args = ["gsa", "--model", "conventional", "--maneuver", "braking", "--duration", "1"]
    args += ["--samples", "101", "--range", "k1=1e5:2e5", "--metric", "peak_abs_theta", "--n", "8"]
    assert main(args) == 2
    assert capsys.readouterr().err == "icsus gsa needs SALib: pip install 'icsus[gsa]'\n"


def test_require_names_every_missing_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "zarr", None)
    with pytest.raises(MissingExtraError, match=r"needs zarr: pip install 'icsus\[distributed\]'"):
        require("distributed")
    assert require("derive").__name__ == "sympy"


def test_to_control_without_python_control_names_its_extra(monkeypatch):
    import icsus

    ss = icsus.linearize(icsus.model("conventional"), icsus.builtin("sport"))
    monkeypatch.setitem(sys.modules, "control", None)
    with pytest.raises(MissingExtraError, match=r"pip install 'icsus\[control\]'"):
        icsus.analysis.linear.to_control(ss)


# -- version -------------------------------------------------------------------------------------
def test_version(capsys):
    from importlib.metadata import version

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out == f"icsus {version('icsus')}\n"
    assert formats.icsus_version() == version("icsus")


# -- strict JSON ---------------------------------------------------------------------------------
def test_json_emitter_writes_null_with_a_note_for_nan_and_inf():
    text = formats.dumps_json({"a": float("nan"), "b": [1.0, np.inf], "c": np.float64(2.5)})
    assert _strict(text) == {"a": None, "b": [1.0, None], "c": 2.5, "note": formats.NULL_NOTE}
    assert "note" not in _strict(formats.dumps_json({"a": 1.0}))
    # a plain json.dumps of the same record is what the emitter must not produce
    with pytest.raises(ValueError, match="not strict JSON"):
        _strict(json.dumps({"a": float("nan")}))


def test_the_cli_writes_json_only_through_the_one_emitter():
    cli = ROOT / "src" / "icsus" / "cli"
    offenders = [p.name for p in sorted(cli.glob("*.py")) if "json.dumps(" in p.read_text()]
    assert not offenders, f"JSON written past formats.dumps_json / common.emit_json: {offenders}"


def test_all_nan_sweep_json_parses_strictly(tmp_path, capsys):
    # d2 far from d1*L1*r2/(r1*L2): no variant of the interconnected layout stands: all NaN
    args = ["sweep", "--model", "interconnected", "--maneuver", "traction-step"]
    args += ["--duration", "1", "--samples", "101", "--vary", "d2=0.01:0.02:3"]
    args += ["--metric", "peak_abs_theta", "--out", str(tmp_path / "nan.nc"), "--json"]
    assert main(args) == 0
    rec = _strict(capsys.readouterr().out)
    assert rec["n_no_equilibrium"] == 3
    assert rec["metrics"]["peak_abs_theta"]["min"] is None
    assert rec["note"] == formats.NULL_NOTE


# -- netCDF4 with CF attributes and provenance ---------------------------------------------------
def test_sweep_netcdf_is_hdf5_with_cf_attributes_and_provenance(tmp_path, capsys):
    import h5py
    import xarray as xr

    out = tmp_path / "k1.nc"
    assert main([*SWEEP, "--set", "c1=9000", "--out", str(out), "--quiet"]) == 0
    assert out.read_bytes()[:8] == b"\x89HDF\r\n\x1a\n" and h5py.is_hdf5(out)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        for name in [*ds.data_vars, *ds.coords]:
            assert ds[name].attrs.get("units"), name
            assert ds[name].attrs.get("long_name"), name
        assert ds["k1"].attrs["units"] == "N/m"
        assert ds.attrs["icsus_version"] == formats.icsus_version()
        assert ds.attrs["history"] == "icsus " + " ".join(
            [*SWEEP, "--set", "c1=9000", "--out", str(out), "--quiet"]
        )
        from importlib import resources

        sport = resources.files("icsus").joinpath("data", "sport.toml").read_bytes()
        sha = hashlib.sha256(sport).hexdigest()
        assert ds.attrs["source"] == f"built-in set sport (sha256 {sha}); --set c1=9000"
        man = json.loads(ds.attrs["maneuver_definition"])
        assert man["name"] == "braking" and man["duration"] == 1.0 and man["n_samples"] == 101


@pytest.mark.slow
def test_dask_sweep_netcdf_has_the_same_cf_attributes_and_provenance(tmp_path):
    pytest.importorskip("distributed")
    import xarray as xr

    out = tmp_path / "d.nc"
    args = [*SWEEP, "--store", str(tmp_path / "d.zarr"), "--workers", "1", "--out", str(out)]
    assert main([*args, "--quiet"]) == 0
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        for name in [*ds.data_vars, *ds.coords]:
            assert ds[name].attrs.get("units") and ds[name].attrs.get("long_name"), name
        assert ds.attrs["icsus_version"] == formats.icsus_version()
        assert ds.attrs["source"].startswith("built-in set sport (sha256 ")


def test_saved_sweep_from_python_carries_provenance_too(tmp_path):
    import xarray as xr

    from icsus.analysis.sweep import netcdf_engine, save_dataset

    ds = xr.Dataset({"a": ("k1", [1.0], {"units": "1", "long_name": "a"})}, attrs={"model": "x"})
    save_dataset(ds, tmp_path / "a.nc")
    assert "icsus_version" not in ds.attrs  # the caller's dataset is left as it was
    with xr.open_dataset(tmp_path / "a.nc", engine=netcdf_engine()) as back:
        assert back.attrs["icsus_version"] == formats.icsus_version()
        assert back.attrs["history"].startswith("icsus") and back.attrs["model"] == "x"


def test_describe_variables_fills_what_a_route_left_out():
    import xarray as xr

    import icsus

    m = icsus.model("conventional")
    ds = xr.Dataset(
        {"peak_abs_theta": ("k1", [1.0, 2.0], {"units": "rad"})}, coords={"k1": [1e5, 2e5]}
    )
    formats.describe_variables(ds, m)
    assert ds["k1"].attrs == {"units": "N/m", "long_name": m.symbols["k1"]["description"]}
    assert ds["peak_abs_theta"].attrs["units"] == "rad"  # kept
    assert ds["peak_abs_theta"].attrs["long_name"] == "peak_abs_theta"


def test_params_source_hashes_the_file_it_names(tmp_path):
    path = tmp_path / "bike.toml"
    path.write_text('k = "50 N/mm"\n')
    assert formats.params_source(str(path)).endswith(
        f"(sha256 {hashlib.sha256(path.read_bytes()).hexdigest()})"
    )
    path.write_text('k = "51 N/mm"\n')  # one byte changed: another digest
    assert hashlib.sha256(b'k = "50 N/mm"\n').hexdigest() not in formats.params_source(str(path))


# -- CSV headers ---------------------------------------------------------------------------------
def test_frf_csv_starts_with_provenance_and_units(tmp_path):
    import pandas as pd

    args = ["frf", "--model", "conventional", "--input", "road", "--output", "y", "--v", "20"]
    assert main([*args, "--out", str(tmp_path), "--quiet"]) == 0
    lines = (tmp_path / "frf.csv").read_text().splitlines()
    head = [line for line in lines if line.startswith("#")]
    assert lines[: len(head)] == head
    assert f"# icsus_version: {formats.icsus_version()}" in head
    assert any(line.startswith("# source: built-in set sport (sha256 ") for line in head)
    assert any(line.startswith("# units: f [Hz]") for line in head)
    df = pd.read_csv(tmp_path / "frf.csv", comment="#")
    assert df.columns[0] == "f [Hz]" and len(df) > 10


# -- JSON parameter files ------------------------------------------------------------------------
def test_json_parameter_file_equals_the_same_toml(tmp_path, capsys):
    import icsus

    (tmp_path / "b.toml").write_text('k = "50 N/mm"\nc1 = 8000.0\n[sources]\nk = "test"\n')
    (tmp_path / "b.json").write_text('{"k": "50 N/mm", "c1": 8000.0, "sources": {"k": "test"}}')
    a = icsus.load_params(tmp_path / "b.toml", builtin="sport")
    b = icsus.load_params(tmp_path / "b.json", builtin="sport")
    assert dict(a) == dict(b) and a["k"] == 50e3
    assert a.sources["k"] == b.sources["k"] == "test"
    (tmp_path / "bad.json").write_text('{"k": NaN}')
    with pytest.raises(icsus.ParameterError, match="bad.json: malformed JSON"):
        icsus.load_params(tmp_path / "bad.json")
    (tmp_path / "unknown.json").write_text('{"kk": 1.0}')
    with pytest.raises(icsus.ParameterError, match="kk"):
        icsus.load_params(tmp_path / "unknown.json")
    code = main(["modes", "--model", "interconnected", "--params", str(tmp_path / "unknown.json")])
    assert code == 2 and "kk" in capsys.readouterr().err


# -- results in the ecosystem's types ------------------------------------------------------------
def test_simresult_to_xarray_and_dataframe():
    import icsus
    from icsus.engine.simulate import simulate

    res = simulate("conventional", icsus.builtin("sport"), "braking", duration=0.5, n_samples=51)
    ds = res.to_xarray()
    assert ds.sizes == {"time": 51}
    np.testing.assert_array_equal(ds["theta"].values, res.theta)
    np.testing.assert_array_equal(ds["time"].values, res.t)
    assert ds["theta"].attrs["units"] == "rad" and ds["R1"].attrs["units"] == "N"
    assert all(ds[n].attrs["long_name"] for n in ds.data_vars)
    assert ds.attrs["model"] == "conventional" and ds.attrs["icsus_version"]
    df = res.to_dataframe()
    assert list(df.columns) == list(res.names) and df.index.name == "time"
    np.testing.assert_array_equal(df["R2"].to_numpy(), res.R2)
    assert df.attrs["units"]["y"] == "m"
    assert math.isclose(float(df["y"].iloc[0]), float(res.y[0]))


# -- examples ship in the package ----------------------------------------------------------------
def test_examples_are_listed_and_copied_out_but_never_over_a_full_folder(tmp_path, capsys):
    from icsus.analysis.optimize import load_problem
    from icsus.cli.examples import example_files

    files = example_files()
    assert "optimize_hybrid.toml" in files
    assert main(["examples"]) == 0
    assert "optimize_hybrid.toml" in capsys.readouterr().out
    dest = tmp_path / "ex"
    assert main(["examples", "copy", str(dest)]) == 0
    assert {p.name for p in dest.iterdir()} == set(files)
    assert load_problem(dest / "optimize_hybrid.toml").model.name == "hybrid"
    (dest / "optimize_hybrid.toml").write_text("mine")
    capsys.readouterr()
    assert main(["examples", "copy", str(dest)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not empty" in err and "--force" in err
    assert (dest / "optimize_hybrid.toml").read_text() == "mine"  # left alone
    assert main(["examples", "copy", str(dest), "--force"]) == 0
    assert (dest / "optimize_hybrid.toml").read_text() == files["optimize_hybrid.toml"]


# -- reachable after make demo -------------------------------------------------------------------
def _recipe(target: str) -> str:
    text = (ROOT / "Makefile").read_text()
    body = re.search(rf"^{target}:.*\n((?:\t.*\n)+)", text, flags=re.M)
    assert body, f"no make target {target}"
    return body.group(1)


def test_make_demo_ends_by_saying_how_to_run_icsus():
    demo = _recipe("demo").splitlines()
    assert "icsus.report.demo" in demo[0] or "icsus.report" in demo[0]
    said = "\n".join(line for line in demo[1:] if "@echo" in line)
    assert "$(VENV)/bin/icsus" in said and "$(VENV)/bin/activate" in said and "make shell" in said
    assert "$(VENV)/bin" in _recipe("shell")  # what make shell puts on PATH


def test_license_and_changelog_ship_with_the_source():
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == {"text": "MIT"}
    assert "## [Unreleased]" in (ROOT / "CHANGELOG.md").read_text()


def _cf_and_provenance(ds) -> set[str]:
    """Assert CF units/long_name on every variable and the provenance record; the attribute names."""
    for name in [*ds.data_vars, *ds.coords]:
        assert ds[name].attrs.get("units") and ds[name].attrs.get("long_name"), name
    for key in ("Conventions", "history", "icsus_version", "maneuver_definition", "route"):
        assert ds.attrs.get(key), key
    assert json.loads(ds.attrs["route_definition"])["route"] == ds.attrs["route"]
    return set(ds.attrs)


def test_python_api_sweep_has_cf_attributes_and_provenance(tmp_path):
    """icsus.analysis.sweep.sweep (no CLI, no save_dataset) returns the attributes the netCDF has."""
    import xarray as xr

    import icsus
    from icsus.analysis import sweep as S

    m = icsus.model("conventional")
    man = S.maneuver("braking", duration=1.0, n_samples=101)
    li = icsus.params.linear_idealization(icsus.builtin("sport"))  # affine: the discrete route
    ds = S.sweep(m, li, [S.parse_vary("k1=1e5:2e5:3")], man, ["peak_abs_theta"])
    api = _cf_and_provenance(ds)
    assert ds.attrs["route"] == "discrete" and ds["k1"].attrs["units"] == "N/m"
    assert ds.attrs["history"].startswith("icsus.sweep (Python API) in: ")  # provenance text kept
    assert "/" not in ds.attrs["history"].split(" in: ")[1].split()[0]  # no folder of the script
    out = tmp_path / "k1.nc"
    assert main([*SWEEP, "--out", str(out), "--quiet"]) == 0
    with xr.open_dataset(out) as cli:
        assert _cf_and_provenance(cli) - {"source"} == api  # the CLI adds the parameter source
        assert cli.attrs["history"].startswith("icsus sweep ")


@pytest.mark.slow
def test_dask_api_store_has_cf_attributes_and_provenance(tmp_path):
    """distributed.sweep and distributed.run (its variant layout) write them into the store."""
    pytest.importorskip("distributed")
    import xarray as xr

    import icsus
    from icsus.analysis import distributed as D
    from icsus.analysis import sweep as S

    m = icsus.model("conventional")
    ps = icsus.builtin("sport")
    man = S.maneuver("braking", duration=1.0, n_samples=101)
    varies = [S.parse_vary("k1=1e5:2e5:3")]
    api = _cf_and_provenance(S.sweep(m, ps, varies, man, ["peak_abs_theta"]))
    D.sweep(m, ps, varies, man, ["peak_abs_theta"], store=tmp_path / "g.zarr", n_workers=1)
    with xr.open_zarr(tmp_path / "g.zarr") as z:
        assert _cf_and_provenance(z) - {"n_no_equilibrium"} <= api | {"n_no_equilibrium"}
    names, _, values = S.grid(varies)
    defn = D.definition(m, ps, names, values, man, ["peak_abs_theta"])
    D.run(defn, values, tmp_path / "v.zarr", n_workers=1)
    with xr.open_zarr(tmp_path / "v.zarr") as z:
        _cf_and_provenance(z)
        assert z["variant"].attrs["units"] == "1"
