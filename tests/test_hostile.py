"""Hostile inputs: each case asserts the exact exception (or CLI exit status) and a one-line message
that names the problem."""

from __future__ import annotations

import importlib
import math
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import icsus
from derivation import check_derived, emit_casadi
from icsus.engine.numeric import parameter_vector
from icsus.engine.statics import equilibrium
from icsus.errors import (
    EquilibriumError,
    GeneratedCodeError,
    IcsusError,
    ParameterError,
)
from icsus.io import atomic_path, atomic_write_bytes, atomic_write_text
from icsus.params import builtin, load_params
from tests._cli_commands import leaf_commands

ROOT = Path(__file__).resolve().parent.parent
SPORT = builtin("sport")


def _one_line(exc: BaseException) -> str:
    msg = str(exc)
    assert msg and "\n" not in msg, f"message is not one line: {msg!r}"
    return msg


def _toml(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "bike.toml"
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


# --------------------------------------------------------------------------- parameter files


def test_malformed_toml_names_file_and_position(tmp_path):
    path = _toml(tmp_path, "m = = 3\n")
    with pytest.raises(ParameterError) as err:
        load_params(path)
    msg = _one_line(err.value)
    assert str(path) in msg and "malformed TOML" in msg and "line 1" in msg


def test_unknown_key_is_named_with_suggestion(tmp_path):
    path = _toml(tmp_path, "mm = 3\n")
    with pytest.raises(ParameterError) as err:
        load_params(path)
    msg = _one_line(err.value)
    assert "unknown parameter 'mm'" in msg and "did you mean 'm'" in msg


def test_unknown_table_is_refused(tmp_path):
    path = _toml(tmp_path, "[front]\nk = 3\n")
    with pytest.raises(ParameterError, match=r"unknown table \[front\]") as err:
        load_params(path)
    _one_line(err.value)


def test_missing_key_names_every_missing_parameter(tmp_path):
    path = _toml(tmp_path, "m = 200.0\n")
    with pytest.raises(ParameterError) as err:
        load_params(path, required=icsus.model("interconnected").parameter_names)
    msg = _one_line(err.value)
    assert "missing parameters" in msg
    for name in ("I", "L1", "L2", "k", "c"):
        assert f" {name}," in msg or msg.endswith(f" {name}")


def test_missing_parameter_at_library_level():
    values = {n: v for n, v in SPORT.items() if n != "k"}
    with pytest.raises(ParameterError, match=r"needs parameter\(s\) k that the set lacks") as err:
        parameter_vector(icsus.model("interconnected"), values)
    _one_line(err.value)


@pytest.mark.parametrize(
    ("line", "want"),
    [
        ('L1 = "5 kg"', r"L1: '5 kg' has dimension \[mass\], expected \[length\] \(m\)"),
        ('k = "65 N"', r"k: '65 N' has dimension .*expected .*\(N/m\)"),
        ('alpha1 = "8 m"', r"alpha1: '8 m' has dimension \[length\], expected dimensionless"),
        ('m = "heavy"', r"m: cannot read quantity 'heavy'"),
    ],
)
def test_wrong_unit_names_key_and_dimensions(tmp_path, line, want):
    with pytest.raises(ParameterError, match=want) as err:
        load_params(_toml(tmp_path, line + "\n"))
    _one_line(err.value)


def test_unit_is_converted_not_ignored(tmp_path):
    ps = load_params(_toml(tmp_path, 'L1 = "732 mm"\nk = "65 N/mm"\nalpha1 = "8 deg"\n'))
    assert ps["L1"] == pytest.approx(0.732, rel=1e-15)
    assert ps["k"] == pytest.approx(65000.0, rel=1e-15)
    assert ps["alpha1"] == pytest.approx(math.radians(8.0), rel=1e-15)


@pytest.mark.parametrize("text", ["nan", "inf", "-inf"])
def test_non_finite_in_file(tmp_path, text):
    with pytest.raises(ParameterError, match=rf"m = {text.lstrip('-')}|m = -inf") as err:
        load_params(_toml(tmp_path, f"m = {text}\n"))
    assert "not a finite number" in _one_line(err.value)


@pytest.mark.parametrize("text", ["nan", "inf", "1e400"])
def test_non_finite_in_set(text):
    with pytest.raises(ParameterError, match=r"--set: k = inf|--set: k = nan") as err:
        load_params(builtin="sport", overrides=[f"k={text}"])
    assert "not a finite number" in _one_line(err.value)


@pytest.mark.parametrize("value", [float("nan"), float("inf")])
def test_non_finite_at_library_level(value):
    m = icsus.model("interconnected")
    with pytest.raises(ParameterError, match="k") as err:
        parameter_vector(m, dict(SPORT, k=value))
    _one_line(err.value)
    vec = SPORT.vector(m.parameter_names)
    vec[m.parameter_names.index("I")] = value
    with pytest.raises(ParameterError, match=r"\bI\b"):
        parameter_vector(m, vec)


@pytest.mark.parametrize(
    ("name", "value", "rule"),
    [
        ("m", "0", "must be > 0"),
        ("m", "-3", "must be > 0"),
        ("I", "0", "must be > 0"),
        ("k", "-1", "must be >= 0"),
        ("k1", "-5 N/mm", "must be >= 0"),
        ("c", "-1", "must be >= 0"),
        ("L2", "0", "must be > 0"),
    ],
)
def test_zero_or_negative_mass_or_stiffness(name, value, rule):
    with pytest.raises(ParameterError) as err:
        load_params(builtin="sport", overrides=[f"{name}={value}"])
    msg = _one_line(err.value)
    assert msg.startswith(f"--set: {name} = ") and "non-physical" in msg and rule in msg


@pytest.mark.parametrize(("name", "value"), [("m", 0.0), ("m", -229.0), ("I", 0.0), ("k", -1.0)])
def test_non_physical_at_library_level(name, value):
    """A plain dict (no ParameterSet) reaching a model is checked the same way (fix in numeric)."""
    m = icsus.model("interconnected")
    with pytest.raises(ParameterError, match=rf"^{name} = .* is non-physical") as err:
        equilibrium(m, dict(SPORT, **{name: value}))
    _one_line(err.value)


@pytest.mark.parametrize(
    ("model", "zero"),
    [("interconnected", {"k": 0.0}), ("conventional", {"k1": 0.0, "k2": 0.0})],
)
def test_zero_stiffness_has_no_equilibrium(model, zero):
    """k = 0 is a valid value (a layout may not use a spring) but cannot carry the weight (fix in
    statics: the equilibrium was silently reported at any height)."""
    with pytest.raises(EquilibriumError) as err:
        equilibrium(icsus.model(model), SPORT.with_values(**zero))
    msg = _one_line(err.value)
    assert "zero heave stiffness" in msg
    for name in zero:
        assert f"{name} = 0 N/m" in msg


def test_zero_stiffness_of_an_unused_spring_is_fine():
    eq = equilibrium(icsus.model("hybrid"), SPORT.with_values(k=0.0))
    np.testing.assert_array_equal(eq.x0, 0.0)


@pytest.mark.parametrize(("name", "deg"), [("alpha1", 90), ("alpha1", -90), ("alpha2", 90.0001)])
def test_swingarm_angle_at_90_degrees(name, deg):
    with pytest.raises(ParameterError) as err:
        load_params(builtin="sport", overrides=[f"{name}={deg} deg"])
    assert "|value| < 90 deg" in _one_line(err.value) and name in str(err.value)
    m = icsus.model("interconnected")
    with pytest.raises(ParameterError, match=name):
        parameter_vector(m, dict(SPORT, **{name: math.radians(deg)}))


@pytest.mark.parametrize("name", ["r1", "r2"])
def test_zero_pivot_distance(name):
    with pytest.raises(ParameterError, match=rf"--set: {name} = 0 m is non-physical") as err:
        load_params(builtin="sport", overrides=[f"{name}=0"])
    _one_line(err.value)
    with pytest.raises(ParameterError, match=rf"^{name} = 0 m is non-physical"):
        parameter_vector(icsus.model("interconnected"), dict(SPORT, **{name: 0.0}))


def test_no_static_equilibrium_names_residual_pitching_moment():
    ps = SPORT.with_values(d2=0.2)  # breaks d1*L1/r1 == d2*L2/r2
    with pytest.raises(EquilibriumError) as err:
        equilibrium(icsus.model("interconnected"), ps)
    msg = _one_line(err.value)
    # closed form: F0*(d1/r1 + d2/r2) = m*g, residual M = F0*(d2*L2/r2 - d1*L1/r1)
    a, b = ps["d1"] / ps["r1"], ps["d2"] / ps["r2"]
    want = ps["m"] * ps["g"] * (b * ps["L2"] - a * ps["L1"]) / (a + b)
    assert "residual pitching moment" in msg and f"{want:.6g} N*m" in msg
    assert "L1*d1*r2" in msg  # names the violated condition


def test_thesis_as_printed_has_no_equilibrium():
    with pytest.raises(EquilibriumError, match="residual vertical force") as err:
        equilibrium(icsus.model("thesis-as-printed"), SPORT)
    _one_line(err.value)


def test_unknown_input_is_named():
    with pytest.raises(ParameterError, match="has no input.* Fx") as err:
        equilibrium(icsus.model("interconnected"), SPORT, {"Fx": 1.0})
    _one_line(err.value)


# --------------------------------------------------------------------------- the emitter


@pytest.mark.parametrize(
    ("make", "word"),
    [
        (lambda a: sp.zeta(a), "zeta"),
        (lambda a: sp.besselj(0, a), "besselj"),
        (lambda a: sp.Derivative(sp.Function("f")(a), a), "Derivative"),
        (lambda a: sp.Function("f")(a), r"construct f \("),
        (lambda a: a + sp.oo, "Infinity"),
        (lambda a: a * sp.nan, "NaN"),
        (lambda a: a + sp.I, "ImaginaryUnit"),
        (lambda a: sp.Piecewise((a, a > 0)), "otherwise"),
        (lambda a: a + sp.Symbol("stray"), "symbol 'stray' is not an argument"),
    ],
)
def test_emitter_names_what_it_cannot_translate(make, word):
    a = sp.Symbol("a", real=True)
    with pytest.raises(emit_casadi.EmitError, match=word) as err:
        emit_casadi.emit_function("f", [("v", (a,))], "out", [make(a)], "doc")
    _one_line(err.value)


# --------------------------------------------------------------------------- generated code


@pytest.fixture
def generated_copy(tmp_path, monkeypatch):
    """A private copy of the generated package, importable in place of the real one."""
    import icsus_generated

    pkg = tmp_path / "icsus_generated"
    shutil.copytree(icsus_generated.__path__[0], pkg)

    def forget():
        for name in [n for n in sys.modules if n.startswith("icsus_generated")]:
            monkeypatch.delitem(sys.modules, name)

    forget()
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.invalidate_caches()
    yield pkg
    forget()
    importlib.invalidate_caches()


TARGET = "interconnected__linear__rigid.py"


@pytest.mark.parametrize(
    ("edit", "want"),
    [
        (lambda t: t.replace("ca.cos", "ca.sin", 1), "edited by hand or is corrupted"),
        (lambda t: t[: len(t) // 2], "edited by hand or is corrupted"),  # truncated
        (lambda t: t + "\nraise SystemExit('ran')\n", "edited by hand or is corrupted"),
        (lambda t: t.replace("# Body fingerprint", "# Body", 1), "has no fingerprint header"),
        (lambda t: "", "has no fingerprint header"),
    ],
    ids=["edited", "truncated", "appended-code", "header-removed", "emptied"],
)
def test_loader_refuses_corrupted_module(generated_copy, edit, want):
    f = generated_copy / TARGET
    f.write_text(edit(f.read_text()))
    with pytest.raises(GeneratedCodeError, match=want) as err:
        icsus.model("interconnected")
    assert "make derive" in _one_line(err.value)
    # the tampered module was not executed (fix in model: fingerprint checked before import)
    assert f"icsus_generated.{TARGET[:-3]}" not in sys.modules


def test_loader_refuses_missing_module(monkeypatch):
    import icsus_generated

    cat = dict(icsus_generated.CATALOGUE)
    cat[("interconnected", "linear", "rigid")] = "deleted__linear__rigid"
    monkeypatch.setattr(icsus_generated, "CATALOGUE", cat)
    with pytest.raises(GeneratedCodeError, match="missing; run `make derive`") as err:
        icsus.model("interconnected")
    _one_line(err.value)


def test_loader_refuses_non_utf8_module(generated_copy):
    (generated_copy / TARGET).write_bytes(b"\xff\xfe garbage")
    with pytest.raises(GeneratedCodeError, match="cannot be read") as err:
        icsus.model("interconnected")
    _one_line(err.value)


def test_drift_check_fails_with_diff_and_fix(tmp_path, monkeypatch, capsys):
    committed = tmp_path / "generated"
    shutil.copytree(ROOT / "generated", committed)
    f = committed / TARGET
    f.write_text(f.read_text().replace("ca.cos", "ca.sin", 1))
    # the derivation itself is the derive cache's (tests/test_determinism.py plants a source
    # edit); here the committed tree stands in for it so the check's reporting is tested quickly
    monkeypatch.setattr(check_derived, "derived_tree", lambda: ROOT / "generated")
    assert check_derived.main([str(committed)]) == 1
    out = capsys.readouterr().out
    assert f"--- generated/{TARGET} (committed)" in out
    assert f"+++ generated/{TARGET} (derived now)" in out
    assert "\n-" in out and "ca.sin" in out and "Fix: make derive" in out
    f.write_text((ROOT / "generated" / TARGET).read_text())
    assert check_derived.main([str(committed)]) == 0


# --------------------------------------------------------------------------- atomic output


def test_failing_writer_leaves_previous_file_intact(tmp_path):
    good = tmp_path / "result.csv"
    atomic_write_text(good, "a,b\n1,2\n")
    with pytest.raises(RuntimeError, match="disk full"):
        with atomic_path(good) as tmp:
            tmp.write_text("a,b\n1,")  # partial content, then the writer dies
            raise RuntimeError("disk full")
    assert good.read_text() == "a,b\n1,2\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.csv"]  # no temporary left


def test_interrupted_writer_leaves_no_file(tmp_path):
    target = tmp_path / "new.bin"
    with pytest.raises(KeyboardInterrupt):
        with atomic_path(target) as tmp:
            tmp.write_bytes(b"\0" * 10)
            raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def test_atomic_write_replaces_and_keeps_suffix(tmp_path):
    target = tmp_path / "fig.png"
    atomic_write_bytes(target, b"old")
    with atomic_path(target) as tmp:
        assert tmp.suffix == ".png" and tmp.parent == tmp_path and not tmp.exists()
        tmp.write_bytes(b"new")
    assert target.read_bytes() == b"new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.png"]


def test_writer_that_writes_nothing_is_an_error(tmp_path):
    target = tmp_path / "x.txt"
    atomic_write_text(target, "kept")
    with pytest.raises(FileNotFoundError, match="did not create"):
        with atomic_path(target):
            pass
    assert target.read_text() == "kept"


# --------------------------------------------------------------------------- the command line


def _cli(*args: str, cwd: Path | None = None, code: str | None = None):
    cmd = [sys.executable, "-c", code] if code else [sys.executable, "-m", "icsus", *args]
    env = dict(os.environ, PYTHONHASHSEED="0")
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, env=env, timeout=120)


def _assert_one_line_error(res, status: int, *words: str) -> None:
    assert res.returncode == status, (res.returncode, res.stderr)
    lines = res.stderr.splitlines()
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])


_FAKE = """
import argparse, sys
import icsus.cli as cli
from icsus.errors import {exc}
def run(args):
    raise {exc}("the problem\\nand a second line that must not be printed")
orig = cli.build_parser
def build():
    p = orig()
    sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
    sub.add_parser("boom").set_defaults(func=run)
    return p
cli.build_parser = build
sys.exit(cli.main(["boom"]))
"""


@pytest.mark.matrix(keep=2)
@pytest.mark.parametrize(
    ("exc", "status", "word"),
    [
        ("ParameterError", 2, "icsus boom: error: the problem"),
        ("EquilibriumError", 2, "icsus boom: error: the problem"),
        ("GeneratedCodeError", 2, "icsus boom: error: the problem"),
        ("SimulationError", 1, "icsus boom: computation failed: the problem"),
    ],
)
def test_cli_maps_errors_to_exit_status(exc, status, word):
    _assert_one_line_error(_cli(code=_FAKE.format(exc=exc)), status, word)


def test_cli_bad_option_is_one_line():
    _assert_one_line_error(_cli("verify", "--bogus"), 2, "unrecognized arguments: --bogus")
    _assert_one_line_error(_cli("nosuchcommand"), 2, "invalid choice")


def _param_commands() -> list[str]:
    """Subcommands taking ``--params/--set`` (they grow as analyses land)."""
    out = []
    for name, p in leaf_commands().items():
        opts = {o for a in p._actions for o in a.option_strings}
        if {"--params", "--set"} <= opts:
            out.append(name)
    return out


PARAM_COMMANDS = _param_commands()
# batch commands: a variant without static equilibrium is a NaN result, not an error
NAN_WITHOUT_EQUILIBRIUM = {"sweep"}
# commands with no static equilibrium to refuse (the steering linkage refuses an unused --set)
NO_EQUILIBRIUM = {"steering"}


# values for required options of the subcommands, so that parameter loading is reached
_REQUIRED = {
    "--model": ["interconnected"],
    "--maneuver": ["traction-step"],
    "--vary": ["k=40e3:90e3:3"],
    "--range": ["k=40e3:90e3"],
    "--metric": ["peak_abs_y"],
    "--out": ["out.nc"],
}


# options not marked required that a subcommand still needs before it reaches the model
# export mjcf refuses the built-in sets' end stops first: the parameter cases go through the
# linear idealization to reach the checks they plant
_EXTRA = {"sensitivity": ["--metric", "peak_abs_y"], "export mjcf": ["--linear-idealization"]}


def _minimal_args(command: str) -> list[str]:
    """The other options a subcommand needs so that parameter loading is reached."""
    args = []
    for a in leaf_commands()[command]._actions:
        if a.required and a.option_strings:
            opt = a.option_strings[0]
            if opt not in _REQUIRED:
                pytest.fail(f"icsus {command}: add a value for the required option {opt}")
            args += [opt, *_REQUIRED[opt]]
    return args + _EXTRA.get(command, [])


_CLI_CASES = {
    "malformed": ("m = = 3\n", [], ["malformed TOML"]),
    "unknown": ("mm = 3\n", [], ["unknown parameter 'mm'"]),
    "unit": ('L1 = "5 kg"\n', [], ["L1", "[mass]"]),
    "nan": (None, ["m=nan"], ["m = nan", "not a finite number"]),
    "zero-mass": (None, ["m=0"], ["m = 0 kg is non-physical"]),
    "alpha90": (None, ["alpha1=90 deg"], ["alpha1", "90 deg"]),
    "no-equilibrium": (None, ["d2=0.2"], ["residual pitching moment"]),
    "k0": (None, ["k=0"], ["zero heave stiffness"]),
}
# every case through one command; through the others the cases that take different code paths
# (file parsing, --set validation, the command's own use of the equilibrium)
_FULL = "simulate" if "simulate" in PARAM_COMMANDS else (PARAM_COMMANDS or ["none"])[0]
_CLI_MATRIX = [
    pytest.param(cmd, *_CLI_CASES[case], id=f"{case}-{cmd}")
    for cmd in PARAM_COMMANDS
    for case in _CLI_CASES
    if (cmd == _FULL or case in ("malformed", "nan", "no-equilibrium"))
    and not (cmd in NAN_WITHOUT_EQUILIBRIUM | NO_EQUILIBRIUM and case in ("no-equilibrium", "k0"))
]


@pytest.mark.matrix(keep=4)
@pytest.mark.skipif(not PARAM_COMMANDS, reason="no subcommand takes --params yet")
@pytest.mark.parametrize(
    ("command", "content", "sets", "words"), _CLI_MATRIX or [pytest.param("none", None, [], [])]
)
def test_cli_parameter_errors_exit_2(tmp_path, command, content, sets, words):
    args = [*command.split(), *_minimal_args(command)]  # "export mjcf" is two words
    if content is not None:
        path = tmp_path / "bad.toml"
        path.write_text(content)
        args += ["--params", str(path)]
    for s in sets:
        args += ["--set", s]
    _assert_one_line_error(_cli(*args, cwd=tmp_path), 2, *words)


@pytest.mark.matrix(keep=1)
@pytest.mark.parametrize("bad", ["d2=0.2", "k=0"])
def test_cli_sweep_reports_variants_without_equilibrium_as_nan(tmp_path, bad):
    """k = 0 included (fix in sweep: its no-equilibrium mask now also refuses zero heave stiffness,
    as statics.equilibrium does, instead of sweeping a bike with no spring)."""
    xr = pytest.importorskip("xarray")
    res = _cli(
        "sweep", "--model", "interconnected", "--maneuver", "traction-step", "--duration", "2",
        "--samples", "201", "--vary", "c=3000:5000:3", "--metric", "peak_abs_y", "--set", bad,
        "--out", "s.nc", cwd=tmp_path,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert "3 variants have no static equilibrium (NaN)" in res.stdout
    with xr.open_dataset(tmp_path / "s.nc") as ds:
        assert np.isnan(ds["peak_abs_y"].values).all()


# --------------------------------------------------------------------------- simulation


@pytest.mark.parametrize(
    ("duration", "word"),
    [
        (0.0, "duration=0 must be positive"),
        (-1.0, "duration=-1 must be positive"),
        (float("nan"), "not finite"),
        (float("inf"), "not finite"),
        (1e9, "exceeds the limit"),
    ],
)
def test_simulate_refuses_bad_duration(duration, word):
    from icsus.engine.simulate import simulate

    with pytest.raises(IcsusError, match=word) as err:
        simulate("interconnected", SPORT, "traction-step", duration=duration)
    _one_line(err.value)


@pytest.mark.matrix(keep=1)
@pytest.mark.parametrize(
    ("value", "word"),
    [
        ("0", "duration=0 must be positive"),
        ("-3", "must be positive"),
        ("1e9", "exceeds the limit"),
    ],
)
def test_cli_simulate_bad_duration_exit_2(tmp_path, value, word):
    res = _cli(
        "simulate", "--model", "interconnected", "--maneuver", "traction-step",
        "--duration", value, cwd=tmp_path,
    )  # fmt: skip
    _assert_one_line_error(res, 2, word)


@pytest.mark.parametrize(
    ("model", "sets", "duration", "dt", "word"),
    [
        # falls under gravity (nothing holds the weight): caught between output chunks
        ("thesis-as-printed", {}, 10.0, 0.01, "diverges"),
        # overflows inside one integrator call: the right-hand side turns non-finite
        ("thesis-as-printed", {}, 1000.0, 1.0, "cvodes failed"),
        ("thesis-as-printed", {"k": 1e9}, 100.0, 0.01, "cvodes failed"),
        # zero pitch stiffness without the end stops (sport's linear idealization): theta =
        # M t**2/(2 I) passes 1e6 rad near t = 484 s
        ("interconnected", {}, 1000.0, 1.0, "diverges"),
    ],
)
def test_integrator_blow_up_is_a_simulation_error(model, sets, duration, dt, word):
    from icsus.engine.simulate import simulate
    from icsus.params import linear_idealization

    ps = linear_idealization(SPORT) if model == "interconnected" else SPORT
    with pytest.raises(icsus.SimulationError, match=word) as err:
        simulate(model, ps.with_values(**sets), "traction-step", duration=duration, dt=dt)
    _one_line(err.value)
    if model == "interconnected":  # closed form: I theta'' = Ft2 (h2 L2/r2 - H), rigid pitch
        p = ps
        moment = p["Ft2"] * (p["h2"] * p["L2"] / p["r2"] - p["H"])
        t_star = math.sqrt(2 * p["I"] * 1e6 / abs(moment))
        assert f"by t = {math.ceil(t_star / dt) * dt:.4g} s" in str(err.value)


def test_divergence_can_stop_the_run_instead():
    from icsus.engine.simulate import simulate

    res = simulate("thesis-as-printed", SPORT, "traction-step", duration=10.0, on_divergence="stop")
    assert res.diverged_at is not None and 0 < res.diverged_at < 10.0
    assert np.isfinite(res.states).all() and res.t[-1] < res.diverged_at


def test_cli_blow_up_exit_1_one_line(tmp_path):
    """SUNDIALS's own warnings must not reach stderr (fix in simulate: disable_internal_warnings)."""
    res = _cli(
        "simulate", "--model", "thesis-as-printed", "--maneuver", "traction-step",
        "--duration", "100", "--set", "k=1e9", "--quiet", cwd=tmp_path,
    )  # fmt: skip
    _assert_one_line_error(res, 1, "computation failed", "cvodes failed")
    res = _cli(
        "simulate", "--model", "thesis-as-printed", "--maneuver", "traction-step",
        "--duration", "10", "--quiet", cwd=tmp_path,
    )  # fmt: skip
    _assert_one_line_error(res, 1, "computation failed", "diverges")


def test_icsus_errors_are_value_errors():
    """Callers that catch ValueError keep working; SimulationError is not a user error."""
    assert issubclass(IcsusError, ValueError)
    assert not issubclass(icsus.SimulationError, IcsusError)


# --------------------------------------------------------------------------- output safety
# One layer (icsus.io.plan_output / Output.staging) behind every command's --out: checked
# before anything is computed, never replacing what is not a regular file.


def _main(capsys, *argv: str) -> tuple[int, str]:
    from icsus.cli import main

    code = main(list(argv))
    return code, capsys.readouterr().err


def _one_stderr_line(err: str, *words: str) -> None:
    lines = err.splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], (w, lines[0])


def _modes_out(capsys, out) -> tuple[int, str]:
    return _main(capsys, "modes", "--model", "conventional", "--quiet", "--out", str(out))


def _json_load(path: Path):
    import json

    return json.loads(path.read_text())


@pytest.mark.parametrize("kind", ["fifo", "chardev", "socket", "folder"])
def test_out_never_replaces_a_non_regular_file(tmp_path, capsys, kind):
    import socket
    import stat

    target = tmp_path / "modes.json"
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "chardev":
        try:
            os.mknod(target, 0o600 | stat.S_IFCHR, os.makedev(1, 3))  # like /dev/null
        except PermissionError:
            pytest.skip("os.mknod of a device needs root")
    elif kind == "socket":
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(str(target))
        sock.close()
    else:
        target.mkdir()
    before = os.lstat(target)
    code, err = _modes_out(capsys, target)
    assert code == 2
    _one_stderr_line(err, "--out", str(target))
    after = os.lstat(target)
    assert (after.st_mode, after.st_ino, after.st_rdev) == (
        before.st_mode,
        before.st_ino,
        before.st_rdev,
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["modes.json"]  # no temporary left


def test_out_symlink_is_followed_and_stays(tmp_path, capsys):
    real = tmp_path / "elsewhere" / "real.json"
    real.parent.mkdir()
    real.write_text("old\n")
    link = tmp_path / "modes.json"
    link.symlink_to(real)
    code, err = _modes_out(capsys, link)
    assert code == 0, err
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert _json_load(real)["model"] == "conventional"


def test_out_symlink_to_a_fifo_is_refused(tmp_path, capsys):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    link = tmp_path / "modes.json"
    link.symlink_to(fifo)
    code, err = _modes_out(capsys, link)
    assert code == 2 and "FIFO" in err
    assert link.is_symlink() and os.path.realpath(link) == str(fifo)


def test_out_trailing_slash_is_a_folder_with_fixed_names(tmp_path, capsys):
    code, err = _modes_out(capsys, f"{tmp_path / 'dir'}/")
    assert code == 0, err
    assert (tmp_path / "dir").is_dir() and (tmp_path / "dir" / "modes.json").is_file()
    code, err = _modes_out(capsys, tmp_path / "plain")  # no .json suffix: a folder too
    assert code == 0 and (tmp_path / "plain" / "modes.json").is_file()


@pytest.mark.parametrize("out", ["file/modes.json", "file/deeper/modes.json", "file"])
def test_out_parent_is_a_file_or_folder_is_a_file(tmp_path, capsys, out):
    (tmp_path / "file").write_text("keep\n")
    code, err = _modes_out(capsys, tmp_path / out)
    assert code == 2
    _one_stderr_line(err, "is not a folder")
    assert (tmp_path / "file").read_text() == "keep\n"


def test_out_missing_parents_are_created(tmp_path, capsys):
    code, err = _modes_out(capsys, tmp_path / "a" / "b" / "modes.json")
    assert code == 0, err
    assert (tmp_path / "a" / "b" / "modes.json").is_file()


def test_out_not_writable_is_one_line(tmp_path, capsys):
    if os.geteuid() == 0:
        pytest.skip("root may write anywhere")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        code, err = _modes_out(capsys, ro / "modes.json")
    finally:
        ro.chmod(0o700)
    assert code == 2
    _one_stderr_line(err, "not writable")


def test_out_inside_store_is_refused_before_computing(tmp_path, capsys):
    store = tmp_path / "s.zarr"
    code, err = _main(
        capsys,
        "sweep",
        "--model",
        "interconnected",
        "--maneuver",
        "traction-step",
        "--vary",
        "k=40e3:50e3:2",
        "--metric",
        "min_R1",
        "--store",
        str(store),
        "--out",
        str(store / "x.nc"),
    )
    assert code == 2
    _one_stderr_line(err, "inside --store")
    assert not store.exists()  # nothing was computed or created


def test_multi_file_output_is_swapped_in_whole(tmp_path, capsys, monkeypatch):
    """A failure while writing a run's files leaves the previous run's folder untouched."""
    import icsus.plot.simulate as PLOT

    out = tmp_path / "run"
    args = ["simulate", "--model", "conventional", "--maneuver", "braking", "--duration", "0.5"]
    code, err = _main(capsys, *args, "--quiet", "--out", str(out))
    assert code == 0, err
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert set(before) == {"simulation.csv", "heave.png", "pitch.png", "wheel_loads.png"}

    def broken_plot(result, folder):
        (Path(folder) / "heave.png").write_bytes(b"half")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(PLOT, "plot_simulation", broken_plot)
    code, err = _main(capsys, *args, "--set", "c1=6000", "--quiet", "--out", str(out))
    assert code == 2
    _one_stderr_line(err, "--out", "no space left")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # not mixed
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no temporary left


def test_full_file_system_is_one_line(tmp_path, capsys):
    """A real full file system: a 1 MiB tmpfs when this process may mount one."""
    mnt = tmp_path / "tiny"
    mnt.mkdir()
    res = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mnt)],
        capture_output=True,
        text=True,
    )
    if res.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({res.stderr.strip() or 'not permitted'})")
    try:
        (mnt / "filler").write_bytes(b"\0" * (60 * 1024))
        args = ["simulate", "--model", "conventional", "--maneuver", "braking", "--duration", "1"]
        code, err = _main(capsys, *args, "--quiet", "--out", str(mnt / "run"))
        assert code == 2
        _one_stderr_line(err, "--out", "no space left")
        assert sorted(p.name for p in mnt.iterdir()) == ["filler"]
    finally:
        subprocess.run(["umount", str(mnt)], check=False)


# --------------------------------------------------------------------------- built-in names


def test_builtin_sport_is_not_shadowed_by_the_working_directory(tmp_path):
    (tmp_path / "sport").write_text("m = 1.0\n")  # a file named like the built-in set
    (tmp_path / "sport.d").mkdir()
    res = _cli("modes", "--model", "conventional", "--json", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    ref = _cli("modes", "--model", "conventional", "--json")
    assert res.stdout == ref.stdout
    res = _cli("modes", "--model", "conventional", "--params", "./sport", cwd=tmp_path)
    _assert_one_line_error(res, 2, "missing parameters")  # the explicit path reads the file


def test_bare_name_that_is_only_a_file_is_refused_with_the_hint(tmp_path, capsys, monkeypatch):
    (tmp_path / "mybike").write_text("m = 1.0\n")
    monkeypatch.chdir(tmp_path)
    code, err = _main(capsys, "modes", "--model", "conventional", "--params", "mybike")
    assert code == 2
    _one_stderr_line(err, "not a built-in set", "./mybike")


# --------------------------------------------------------------------------- quantity grammar


@pytest.mark.parametrize(
    ("text", "unit", "want"),
    [
        ("50 N/mm", "N/m", 50e3),
        ("1.2e3 kg*m**2", "kg*m**2", 1.2e3),
        ("12 deg", "rad", math.radians(12)),
        ("72 km/h", "m/s", 20.0),
        ("5 1/s", "1/s", 5.0),
        ("2 N*s/mm", "N*s/m", 2e3),
        ("3 m^2", "m**2", 3.0),
        ("4 GiB", "byte", 4 * 2**30),
    ],
)
def test_quantity_grammar_accepts(text, unit, want):
    from icsus.quantity import to_unit

    assert to_unit(text, unit) == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize(
    "text",
    [
        "9**99**9 N/m",
        "5e4 N/m**999",
        "5e4 N/m**(9**9)",
        "1 N/m**99999999999999999999",
        "(1+1) N",
        "__import__('os').system('true')",
        "1 N m m m",
        "1 N/m/s/s/s/s/s/s/s/s",
        "1 foo",
        "1" * 100 + " N",
        "N/m",
        "1 N;2",
    ],
)
def test_quantity_grammar_refuses(text):
    from icsus.quantity import to_unit

    with pytest.raises(ParameterError) as err:
        to_unit(text, "N/m", "--set k")
    assert _one_line(err.value).startswith("--set k: ")


@pytest.mark.parametrize(
    ("text", "word"),
    [("m = " + "9" * 401, "out of the floating-point range"), ("m = 1e-320", "subnormal")],
)
def test_huge_integers_and_subnormals_in_toml(tmp_path, text, word):
    with pytest.raises(ParameterError, match=word) as err:
        load_params(_toml(tmp_path, text + "\n"), required=None)
    _one_line(err.value)


def test_huge_integers_and_subnormals_in_the_api():
    with pytest.raises(ParameterError, match="out of the floating-point range"):
        SPORT.with_values(m=10**401)
    with pytest.raises(ParameterError, match="subnormal"):
        SPORT.with_values(I=1e-320)


def test_deeply_nested_toml(tmp_path):
    with pytest.raises(ParameterError, match="nested too deeply|malformed") as err:
        load_params(_toml(tmp_path, "m = " + "[" * 5000 + "]" * 5000 + "\n"))
    _one_line(err.value)


# --------------------------------------------------------------------------- resources


def test_parameter_file_from_a_device_or_fifo_is_not_read(tmp_path):
    fifo = tmp_path / "bike.toml"
    os.mkfifo(fifo)  # opening it would block: it must not be opened
    with pytest.raises(ParameterError, match="not a regular file"):
        load_params(fifo)
    with pytest.raises(ParameterError, match="not a regular file"):
        load_params("/dev/zero")


def test_parameter_file_size_is_capped(tmp_path):
    from icsus.limits import MAX_INPUT_FILE_BYTES

    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * MAX_INPUT_FILE_BYTES + "\n")
    with pytest.raises(ParameterError, match="exceeds"):
        load_params(big)


@pytest.mark.parametrize(
    ("argv", "word"),
    [
        (["--vary", "k=40e3:90e3:100000000", "--vary", "c=1:2:100000000"], "--vary"),
        (["--vary", "k=40e3:90e3:2000000"], "needs about"),
        (["--vary", "k=40e3:90e3:3", "--chunk-size", "9" * 1000], "--chunk-size"),
        (["--vary", "k=40e3:90e3:" + "9" * 1000], "--vary"),
        (["--vary", "k=40e3:90e3:3", "--samples", "9" * 30], "--samples"),
        (["--vary", "k=40e3:90e3:3", "--max-memory", "1 kB"], "needs about"),
        (["--vary", "k=40e3:inf:3"], "finite"),
    ],
)
def test_sweep_sizes_are_estimated_before_allocation(capsys, argv, word):
    base = ["sweep", "--model", "interconnected", "--maneuver", "traction-step"]
    code, err = _main(capsys, *base, "--metric", "min_R1", "--out", os.devnull + ".nc", *argv)
    assert code == 2
    _one_stderr_line(err, word)


def test_gsa_and_morris_sizes(capsys):
    base = ["gsa", "--model", "conventional", "--maneuver", "braking", "--metric", "min_R2"]
    base += ["--range", "k1=150e3:250e3"]
    code, err = _main(capsys, *base, "--n", str(2**40))
    assert code == 2
    _one_stderr_line(err, "--n")
    for bad in ("0", "-3", "1"):
        code, err = _main(capsys, *base, "--method", "morris", "--trajectories", bad)
        assert code == 2
        _one_stderr_line(err, "--trajectories")


def test_road_profile_is_estimated(capsys):
    code, err = _main(
        capsys,
        *["simulate", "--model", "conventional", "--maneuver", "road", "--duration", "10"],
        *["--setting", "dx=1e-9", "--setting", "v=150", "--max-memory", "1GB"],
    )
    assert code == 2
    _one_stderr_line(err, "needs about")


@pytest.mark.parametrize(
    ("opt", "value", "word"),
    [
        ("--rtol", "1e10", "rtol"),
        ("--atol", "10", "atol"),
        ("--rtol", "1e-300", "rtol"),
        ("--dt", "5e-324", "dt"),
        ("--duration", "1e-300", "resolution"),
    ],
)
def test_simulate_option_ranges(capsys, opt, value, word):
    base = ["simulate", "--model", "conventional", "--maneuver", "braking", "--duration", "1"]
    code, err = _main(capsys, *base, opt, value)
    assert code == 2
    _one_stderr_line(err, word)


def test_batch_duration_below_resolution():
    from icsus.errors import ManeuverError
    from icsus.inputs.maneuvers import maneuver as batch_maneuver

    with pytest.raises(ManeuverError, match="resolution"):
        batch_maneuver("braking", duration=1e-300)


def test_frf_degenerate_band(capsys):
    base = ["frf", "--model", "conventional", "--input", "road", "--output", "y"]
    code, err = _main(capsys, *base, "--fmin", "1", "--fmax", "1.0000000000000002", "--n", "50")
    assert code == 2
    _one_stderr_line(err, "degenerate band")


@pytest.mark.parametrize(
    ("body", "word"),
    [
        ('model = "conventional"\nset = 3\n', "set must be a table"),
        ('model = "conventional"\ndesign = [1, 2]\n', "design must be a list of tables"),
        ("model = 3\n", "model must be a string"),
        ('model = "conventional"\nconstraints = [1]\n', "constraints must be a table"),
    ],
)
def test_optimize_problem_types(tmp_path, capsys, body, word):
    path = tmp_path / "problem.toml"
    path.write_text(body)
    code, err = _main(capsys, "optimize", str(path))
    assert code == 2
    _one_stderr_line(err, word)


def test_optimize_problem_not_utf8(tmp_path, capsys):
    path = tmp_path / "problem.toml"
    path.write_bytes(b'model = "\xff\xfe"\n')
    code, err = _main(capsys, "optimize", str(path))
    assert code == 2
    _one_stderr_line(err, "not UTF-8")


def test_store_inside_a_folder_out_is_refused(tmp_path, capsys):
    out = tmp_path / "results"
    base = ["sweep", "--model", "interconnected", "--maneuver", "traction-step"]
    base += ["--vary", "k=40e3:50e3:2", "--metric", "min_R1"]
    code, err = _main(capsys, *base, "--store", str(out / "s.zarr"), "--out", f"{out}/")
    assert code == 2
    _one_stderr_line(err, "is inside --out")


def test_long_preparation_stays_interruptible():
    """Ctrl-C reaches the caller while the preparation is still running (it is not waited for)."""
    import signal
    import threading

    from icsus.limits import interruptible

    release = threading.Event()
    started = threading.Event()

    def preparation():
        started.set()
        release.wait(30)  # stands for CasADi building a long road's spline
        return "done"

    def ctrl_c():
        started.wait(30)
        os.kill(os.getpid(), signal.SIGINT)

    # Python's own Ctrl-C (an earlier test in this worker may have left another handler)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    threading.Thread(target=ctrl_c, daemon=True).start()
    try:
        with pytest.raises(KeyboardInterrupt):
            interruptible(preparation)
        assert not release.is_set()  # interrupted while the preparation still ran
    finally:
        release.set()
        signal.signal(signal.SIGINT, previous)
    assert interruptible(lambda: 41 + 1) == 42


def test_settings_with_units_use_the_quantity_parser():
    from icsus.inputs.maneuvers import maneuver as make

    assert make("road", v="72 km/h").v == pytest.approx(20.0)
    assert make("bump", height="30 mm").height == pytest.approx(0.03)
    with pytest.raises(ParameterError, match="cannot read quantity") as err:
        make("road", v="9**99**9 m/s")
    _one_line(err.value)
    with pytest.raises(ParameterError, match="dimension"):
        make("road", v="5 kg")


def test_no_numeric_warning_before_the_one_line_error():
    res = _cli("simulate", "--model", "conventional", "--maneuver", "braking", "--set", "g=1e308")
    _assert_one_line_error(res, 2, "no static equilibrium")


def test_failed_ad_integration_is_one_line_exit_1():
    """CVODES giving up on the adjoint problem: CasADi's dump of the inputs stays off stderr."""
    res = _cli(
        *["sensitivity", "--model", "conventional", "--maneuver", "braking", "--metric", "min_R2"],
        *["--wrt", "k1", "--set", "k1=999999999999", "--duration", "0.2"],
        *["--samples", "21"],
    )
    _assert_one_line_error(res, 1, "could not be integrated")


def _out_commands() -> list[str]:
    """Every command with ``--out`` (found by walking the parser, so new ones are covered)."""
    return [
        name
        for name, p in leaf_commands().items()
        if "--out" in {o for a in p._actions for o in a.option_strings}
    ]


# the least each command needs besides --out to get as far as writing
_OUT_ARGS = {
    "examples": ["copy"],
    "params": ["new", "--from", "sport"],
    "sweep": ["--model", "conventional", "--maneuver", "braking", "--duration", "0.5"]
    + ["--samples", "51", "--vary", "k1=1e5:2e5:2", "--metric", "peak_abs_theta"],
    "sensitivity": ["--model", "conventional", "--maneuver", "braking", "--duration", "0.5"]
    + ["--samples", "51", "--metric", "peak_abs_theta", "--wrt", "k1"],
    "gsa": ["--model", "conventional", "--maneuver", "braking", "--duration", "0.5"]
    + ["--samples", "51", "--range", "k1=1e5:2e5", "--metric", "peak_abs_theta", "--n", "8"],
    "simulate": ["--model", "conventional", "--maneuver", "braking", "--duration", "0.5"],
    "optimize": ["PROBLEM"],
}


@pytest.mark.parametrize("command", _out_commands())
def test_every_out_leaves_a_fifo_in_place(command, tmp_path, capsys):
    """The output layer is the only way out: no command replaces a FIFO given as --out."""
    import stat

    words = command.split()
    extra = list(_OUT_ARGS.get(words[0], []))
    if "PROBLEM" in extra:  # optimize reads its problem file first
        problem = Path(icsus.__file__).parent / "examples" / "optimize_hybrid.toml"
        extra = [str(problem)]
    if words[0] in ("modes", "frf", "ride", "export"):
        extra = ["--model", "conventional"]
    if command == "export c":
        extra += ["--no-compile"]
    if command == "params check":
        own = tmp_path / "bike.toml"
        assert _main(capsys, "params", "new", str(own), "--from", "sport")[0] == 0
        extra = [str(own), "--solve-balance", "d2", "--force"]
    # a FIFO where a folder goes, and one named as the file the command would write
    for name in ("target", "target.json", "target.nc", "target.toml", "target.xml"):
        fifo = tmp_path / name
        os.mkfifo(fifo)
        code, err = _main(capsys, *words, *extra, "--quiet", "--out", str(fifo))
        assert code == 2, (command, name, err)
        _one_stderr_line(err, str(fifo))
        assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


@pytest.mark.matrix(keep=2)
@pytest.mark.parametrize("command", PARAM_COMMANDS)
def test_every_params_option_refuses_a_fifo_without_opening_it(command, tmp_path):
    """Every command reads --params through the one reader: a FIFO would block open(), so a
    command that opens it by itself hangs here until the time limit."""
    fifo = tmp_path / "bike.toml"
    os.mkfifo(fifo)
    args = [*command.split(), *_minimal_args(command), "--params", str(fifo)]
    res = subprocess.run(
        [sys.executable, "-m", "icsus", *args],
        capture_output=True,
        text=True,
        timeout=60,
        env=dict(os.environ, PYTHONHASHSEED="0"),
        cwd=tmp_path,
    )
    _assert_one_line_error(res, 2, "not a regular file")


def test_a_memory_limit_never_leaks_into_the_next_command(capsys, tmp_path):
    """--max-memory 1 kB of one command (refused before it reset the limit) made every later
    in-process sweep 'need more memory than the limit'."""
    from icsus import limits

    base = ["sweep", "--model", "conventional", "--maneuver", "braking", "--duration", "0.5"]
    base += ["--samples", "51", "--metric", "min_R1", "--vary", "k1=1e5:2e5:2"]
    code, err = _main(capsys, *base, "--max-memory", "1 kB", "--out", os.devnull + ".nc")
    assert code == 2 and "needs about" in err
    code, err = _main(
        capsys, "simulate", "--model", "conventional", "--maneuver", "road",
        "--setting", "v=1000", "--max-memory", "1 kB",
    )  # fmt: skip
    assert code == 2 and "physical range" in err  # refused before --max-memory is applied
    assert limits.memory_override is None
    code, err = _main(capsys, *base, "--quiet", "--out", str(tmp_path / "s.nc"))
    assert code == 0, err
