"""The rear-drive contract of parameter sets: ``drive = "chain" | "shaft"``, the sprocket keys
xs2, zs2, rs1, rs2, ``--drive``, and the shaft as the chain's zero case (icsus.params)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import icsus
from icsus.cli import main
from icsus.errors import ParameterError
from icsus.params import SHAFT_VALUES, SPROCKET_NAMES, load_params, variants

CHAIN = {"xs2": 0.07, "zs2": 0.015, "rs1": 0.0432, "rs2": 0.1062}


def _chain_file(tmp_path, drive: str | None = "chain", keys=SPROCKET_NAMES, name="bike.toml"):
    lines = [f'drive = "{drive}"'] if drive else []
    lines += [f"{k} = {CHAIN[k]!r}" for k in keys]
    path = tmp_path / name
    # the sport set's other values under the chain (a file layered on the built-in set)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_no_drive_key_and_no_sprocket_keys_is_the_shaft_drive():
    ps = icsus.builtin("sport")
    assert ps.drive == "shaft"
    assert {n: ps[n] for n in SPROCKET_NAMES} == SHAFT_VALUES
    assert all("shaft drive" in ps.sources[n] for n in SPROCKET_NAMES)


@pytest.mark.parametrize("drive", ["chain", None])
def test_chain_set_keeps_its_sprocket_geometry(tmp_path, drive):
    ps = load_params(_chain_file(tmp_path, drive), builtin="sport")
    assert ps.drive == "chain"
    assert {n: ps[n] for n in SPROCKET_NAMES} == CHAIN


def test_chain_without_every_sprocket_key_names_the_missing_ones(tmp_path):
    with pytest.raises(ParameterError, match=r"drive = 'chain' needs zs2, rs2$"):
        load_params(_chain_file(tmp_path, keys=("xs2", "rs1")))


def test_shaft_with_a_sprocket_key_is_refused(tmp_path):
    with pytest.raises(ParameterError, match="drive = 'shaft' takes no sprocket geometry, but rs1"):
        load_params(_chain_file(tmp_path, "shaft", keys=("rs1",)))


@pytest.mark.parametrize("bad", ['"belt"', "1", "true"])
def test_unknown_drive_is_refused_in_one_line(tmp_path, bad):
    path = tmp_path / "b.toml"
    path.write_text(f"drive = {bad}\n", encoding="utf-8")
    with pytest.raises(ParameterError, match="drive = .*must be one of chain, shaft") as err:
        load_params(path)
    assert "\n" not in str(err.value)


def test_drive_override_shaft_replaces_the_chain_and_chain_needs_geometry(tmp_path):
    ps = load_params(_chain_file(tmp_path), builtin="sport", drive="shaft")
    assert ps.drive == "shaft" and {n: ps[n] for n in SPROCKET_NAMES} == SHAFT_VALUES
    with pytest.raises(ParameterError, match="--drive chain: built-in set 'sport' has no sprocket"):
        load_params(builtin="sport", drive="chain")
    given = [f"{k}={v}" for k, v in CHAIN.items()]
    assert load_params(builtin="sport", drive="chain", overrides=given).drive == "chain"


def test_overlapping_sprockets_are_refused_everywhere(tmp_path):
    ps = load_params(_chain_file(tmp_path), builtin="sport")
    msg = "sprockets rs1, rs2 overlap"
    with pytest.raises(ParameterError, match=msg):
        ps.with_values(rs1=0.9)
    with pytest.raises(ParameterError, match=msg):
        load_params(_chain_file(tmp_path), builtin="sport", overrides=["rs2=0.8"])
    with pytest.raises(ParameterError, match=f"--vary: {msg}"):
        variants(ps, ["rs1"], np.array([[0.04], [0.9]]))
    assert variants(ps, ["xs2"], np.array([[0.05], [0.09]]))["xs2"].tolist() == [0.05, 0.09]


def test_sprocket_keys_have_their_checks():
    with pytest.raises(ParameterError, match="rs2 = 0 m is non-physical"):
        icsus.builtin("sport").with_values(rs2=0.0)
    with pytest.raises(ParameterError, match="rs1 = -0.01 m is non-physical"):
        icsus.builtin("sport").with_values(rs1=-0.01)
    assert icsus.builtin("sport").with_values(xs2=-0.02, zs2=-0.03).drive == "chain"


def test_params_new_writes_a_chain_set_that_reads_back(tmp_path, capsys):
    out = tmp_path / "new.toml"
    kept = tmp_path / "kept.toml"  # a template keeps its source's drive (sport: the shaft)
    assert main(["params", "new", str(kept), "--from", "sport"]) == 0
    assert 'drive = "shaft"' in kept.read_text() and load_params(kept).drive == "shaft"
    assert main(["params", "new", str(out), "--from", "sport-chain"]) == 0
    text = out.read_text()
    assert 'drive = "chain"' in text
    ps, chain = load_params(out), load_params(builtin="sport-chain")
    assert ps.drive == "chain"
    assert all(ps.sources[n] == chain.sources[n] for n in SPROCKET_NAMES)
    shaft = tmp_path / "shaft.json"
    assert main(["params", "new", str(shaft), "--from", str(out), "--drive", "shaft"]) == 0
    data = json.loads(shaft.read_text())
    assert data["drive"] == "shaft" and not set(SPROCKET_NAMES) & set(data)
    assert load_params(shaft).drive == "shaft"
    capsys.readouterr()
    assert main(["params", "check", "sport", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["drive"] == "shaft"
    assert main(["params", "check", "sport"]) == 0
    assert "drive               shaft: the thesis's assumption" in capsys.readouterr().out


def test_cli_drive_option_is_one_line_errors(capsys):
    assert main(["params", "check", "sport", "--drive", "chain"]) == 2
    assert "--drive chain: built-in set 'sport' has no sprocket" in capsys.readouterr().err
    argv = ["modes", "--model", "thesis-as-printed", "--drive", "chain"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "thesis-as-printed (linear) keeps the thesis's shaft-drive assumption" in err
    assert err.count("\n") == 1


def test_every_model_command_takes_drive(capsys):
    """--drive reaches the parameter pipeline of the model commands: a shaft set has no chain to
    switch to; a chain set switched to the shaft has the shaft's modes (the drive is not in them)
    and the shaft's traction response."""
    argv = ["modes", "--model", "conventional", "--json"]
    assert main([*argv, "--drive", "chain"]) == 2
    assert "--drive chain: built-in set 'sport' has no sprocket" in capsys.readouterr().err
    assert main([*argv, "--params", "sport-chain", "--drive", "shaft"]) == 0
    shaft = json.loads(capsys.readouterr().out)
    assert main([*argv, "--params", "sport-chain"]) == 0
    assert json.loads(capsys.readouterr().out)["modes"] == shaft["modes"]
    frf = ["frf", "--model", "conventional", "--params", "sport-chain", "--input", "Ft2"]
    frf += ["--output", "R2", "--json"]
    assert main(frf) == 0
    chain = json.loads(capsys.readouterr().out)
    assert main([*frf, "--drive", "shaft"]) == 0
    assert json.loads(capsys.readouterr().out) != chain
