"""CLI conventions shared by every subcommand: help with examples, common options, exit statuses."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

import pytest

from icsus.cli import main
from tests._cli_commands import leaf_commands as _subparsers

SUBCOMMANDS = sorted(_subparsers())
# the commands that take a model on the command line (optimize reads it from its problem file)
# the commands that take no --model (examples and params work on files, not on a model)
ANALYSES = [
    n
    for n in SUBCOMMANDS
    if n.split()[0]
    not in ("verify", "optimize", "steering", "examples", "params", "compare", "report")
]  # compare and report run every layout of a set (compare has --kinematics and --wheels)
# the commands that run a model with parameter values (an export writes the parametric model)
WITH_PARAMS = [n for n in ANALYSES if not n.startswith("export ")]


def test_the_known_subcommands_are_registered():
    assert {"verify", "modes", "simulate", "frf"} <= set(SUBCOMMANDS)


def test_top_level_help_lists_every_subcommand_and_the_exit_statuses(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in SUBCOMMANDS:
        assert name.split()[0] in out
    assert "examples:" in out
    assert "exit status: 0 success, 2 usage or input error, 1 computation failure" in out


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_subcommand_help_has_examples_and_exit_statuses(name, capsys):
    with pytest.raises(SystemExit) as exc:
        main([*name.split(), "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert f"icsus {name}" in out
    assert "examples:" in out
    assert "exit status: 0 success, 2 usage or input error, 1 computation failure" in out
    # every example line of the epilog names this very command
    examples = out.split("examples:", 1)[1]
    assert f"  icsus {name} " in examples


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_output_options_are_the_same_everywhere(name):
    opts = {o for a in _subparsers()[name]._actions for o in a.option_strings}
    assert {"--json", "--quiet", "--out"} <= opts


@pytest.mark.parametrize("name", ANALYSES)
def test_model_options_are_the_same_everywhere(name):
    by_opt = {o: a for a in _subparsers()[name]._actions for o in a.option_strings}
    assert {"--model", "--kinematics", "--wheels"} <= set(by_opt)


@pytest.mark.parametrize("name", WITH_PARAMS)
def test_model_and_parameter_options_are_the_same_everywhere(name):
    sp = _subparsers()[name]
    by_opt = {o: a for a in sp._actions for o in a.option_strings}
    assert {"--model", "--kinematics", "--wheels", "--params", "--set"} <= set(by_opt)
    assert by_opt["--params"].default == "sport"
    assert by_opt["--set"].dest == "overrides" and isinstance(
        by_opt["--set"], argparse._AppendAction
    )


def _one_line_error(capsys, argv, status):
    assert main(argv) == status
    cap = capsys.readouterr()
    lines = cap.err.splitlines()
    assert len(lines) == 1, cap.err
    assert "Traceback" not in cap.err
    return lines[0], cap.out


def test_unknown_model_is_exit_2_with_one_line(capsys):
    line, out = _one_line_error(
        capsys, ["simulate", "--model", "no-such-model", "--maneuver", "traction-step"], 2
    )
    assert line.startswith("icsus simulate: error:") and "no-such-model" in line
    assert out == ""


def test_unknown_model_from_a_real_process_is_exit_2_with_one_line():
    proc = subprocess.run(
        [sys.executable, "-m", "icsus", "simulate", "--model", "no-such-model"]
        + ["--maneuver", "traction-step"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert len(proc.stderr.splitlines()) == 1, proc.stderr
    assert "no-such-model" in proc.stderr


@pytest.mark.parametrize(
    "argv, named",
    [
        (["modes", "--model", "interconnected", "--set", "k=abc"], "k"),
        (["modes", "--model", "interconnected", "--set", "nonsense=1"], "nonsense"),
        (["modes", "--model", "interconnected", "--params", "missing-file.toml"], "missing-file"),
        (["simulate", "--model", "conventional", "--maneuver", "nope"], "nope"),
        (["simulate", "--model", "conventional", "--maneuver", "braking", "--setting", "x=1"], "x"),
        (["frf", "--model", "conventional", "--fmin", "-1"], "fmin"),
    ],
)
def test_bad_input_is_exit_2_naming_the_input(capsys, argv, named):
    line, _ = _one_line_error(capsys, argv, 2)
    assert named in line


def test_usage_error_is_exit_2_with_one_line(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["modes", "--model", "conventional", "--no-such-option"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "--no-such-option" in err


def test_computation_failure_is_exit_1_with_one_line(capsys):
    # the equations as printed diverge within a second (see icsus.engine.simulate)
    line, _ = _one_line_error(
        capsys,
        ["simulate", "--model", "thesis-as-printed", "--maneuver", "traction-step"]
        + ["--duration", "5"],
        1,
    )
    assert line.startswith("icsus simulate: computation failed:")


def test_quiet_prints_nothing_and_out_still_writes(capsys, tmp_path):
    target = tmp_path / "modes.json"
    assert main(["modes", "--model", "conventional", "--quiet", "--out", str(target)]) == 0
    cap = capsys.readouterr()
    assert cap.out == "" and cap.err == ""
    assert json.loads(target.read_text())["model"] == "conventional"
    target = tmp_path / "verification.json"
    assert main(["verify", "--quiet", "--out", str(target)]) == 0
    assert capsys.readouterr().out == ""
    assert len(json.loads(target.read_text())) > 0


JSON_ARGS = {
    "simulate": ["--model", "conventional", "--maneuver", "bump", "--duration", "0.5"],
    "modes": ["--model", "conventional"],
    "explore": ["--model", "conventional"],  # --json: the page's numbers, no server
    "frf": ["--model", "conventional"],
    "sensitivity": ["--model", "conventional", "--maneuver", "braking", "--duration", "1"]
    + ["--samples", "101", "--metric", "peak_abs_theta", "--wrt", "k1,c1"],
    "sweep": ["--model", "conventional", "--maneuver", "braking", "--duration", "1"]
    + ["--samples", "101", "--vary", "k1=1e5:2e5:3", "--metric", "peak_abs_theta"],
    "verify": [],
    "examples": [],
    "params check": ["sport"],
    "params new": ["--from", "sport"],
    "export c": ["--model", "conventional", "--no-compile"],
    "steering": ["--layout", "single-rod"],
    "ride": ["--model", "conventional"],
    "gsa": ["--model", "conventional", "--maneuver", "braking", "--duration", "1"]
    + ["--samples", "101", "--range", "k1=1e5:2e5", "--metric", "peak_abs_theta", "--n", "16"],
    "export mjcf": ["--model", "hybrid", "--linear-idealization"],  # sport has end stops
    "compare": ["--layouts", "conventional", "--duration", "0.5"],
}


@pytest.mark.parametrize("name", sorted(JSON_ARGS))
def test_json_output_is_valid_json(name, capsys, tmp_path):
    extra = {
        "sweep": ["--out", str(tmp_path / "k1.nc")],
        "export c": ["--out", str(tmp_path / "c")],
        "params new": ["--out", str(tmp_path / "bike.toml")],
    }
    extra = extra.get(name, [])
    assert main([*name.split(), *JSON_ARGS[name], *extra, "--json"]) == 0
    json.loads(capsys.readouterr().out)


def test_every_subcommand_with_json_is_tested():
    # optimize and report (minutes each) are run with --json in tests/test_optimize_words.py and
    # tests/test_compare.py
    assert set(SUBCOMMANDS) - {"optimize", "report"} <= set(JSON_ARGS)


def test_demo_help():
    from icsus.report.demo import main as demo_main

    with pytest.raises(SystemExit) as exc:
        demo_main(["--help"])
    assert exc.value.code == 0


@pytest.mark.parametrize(
    "argv",
    [
        ["export", "c", "--model", "hybrid", "--out", "{tmp}/full"],
        ["export", "mjcf", "--model", "hybrid", "--set", "k1=-1"],
        ["params", "check", "{tmp}/no-such.toml"],
    ],
    ids=lambda a: " ".join(a[:2]),
)
def test_an_error_names_the_whole_command(argv, tmp_path, capsys):
    """`icsus export c` failing says `icsus export c: error:`, not `icsus export: error:`."""
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "mine.txt").write_text("x")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"icsus {argv[0]} {argv[1]}: error: ") and err.count("\n") == 1


def test_every_command_and_export_target_carries_its_own_label():
    """Every leaf command (each export target collected from cli/_export_*.py included) labels
    its errors with its full name."""
    leaves = _subparsers()
    assert {"export c", "export mjcf"} <= set(leaves)
    for name, parser in leaves.items():
        assert parser.get_default("command_label") == f"icsus {name}", name


#: What a command's start does not import: each costs a fifth to half a second of every command
#: (``make bench`` reports ``cli_start_s``); the commands that use them import them when they do.
_LATE_IMPORTS = ("scipy.signal", "scipy.optimize", "scipy.interpolate", "scipy.stats", "sympy")


def test_command_start_leaves_the_heavy_modules_for_the_commands_that_use_them():
    """The parser of every command is built (as ``icsus --version`` does) without importing
    :data:`_LATE_IMPORTS`; the planted import shows the probe sees one."""
    probe = (
        "import sys, icsus.cli; icsus.cli.build_parser(); {plant}"
        "print(' '.join(m for m in {late} if m in sys.modules))"
    )
    for plant, want in (("", ""), ("import scipy.signal; ", "scipy.signal")):
        code = probe.format(plant=plant, late=_LATE_IMPORTS)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        assert out.stdout.strip().split(" ")[: 1 if want else 0] == ([want] if want else []), (
            out.stdout
        )
        if not want:
            assert out.stdout.strip() == ""
