"""Shared options of the analysis subcommands: model choice, parameters, output."""

from __future__ import annotations

import argparse
import os
import sys
import textwrap
from typing import Any

from ..engine.model import FRONTS, KINEMATICS, WHEELS, Model, model

__all__ = [
    "add_model_options",
    "add_drive_option",
    "add_param_options",
    "add_set_option",
    "add_output_options",
    "resolve",
    "load_model_and_params",
    "load_param_spec",
    "emit_json",
    "write_text_atomic",
    "plan_out",
    "write_out_text",
    "OUT_HELP",
    "HelpFormatter",
    "EXIT_STATUS",
]

EXIT_STATUS = "exit status: 0 success, 2 usage or input error, 1 computation failure"
"""The last line of every subcommand's epilog."""


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Help layout shared by every subcommand: prose paragraphs are wrapped to the terminal,
    indented lines (examples, tables) are kept as written."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        out = []
        for line in text.splitlines():
            if line.startswith(" ") or len(line) <= width:
                out.append(indent + line)
            else:
                out.append(
                    textwrap.fill(line, width, initial_indent=indent, subsequent_indent=indent)
                )
        return "\n".join(out)


DEFAULT_PARAMS = "sport"


def add_model_options(p: argparse.ArgumentParser, *, required: bool = True) -> None:
    """Add ``--model NAME``, ``--kinematics linear|exact``, ``--wheels rigid|tyred``.

    The model name is not restricted by argparse ``choices``: an unknown name reaches
    :func:`icsus.model` and comes back as a one-line ``ModelError`` (exit status 2).
    """
    g = p.add_argument_group("model")
    g.add_argument(
        "--model",
        required=required,
        metavar="NAME",
        help="model name, e.g. interconnected, conventional, hybrid",
    )
    g.add_argument(
        "--kinematics",
        choices=KINEMATICS,
        default="linear",
        help="swingarm kinematics: the thesis's Taylor form or exact trigonometry (default linear)",
    )
    g.add_argument(
        "--wheels",
        choices=WHEELS,
        default="rigid",
        help="rigid wheels as in the thesis, or unsprung masses on tyres (default rigid)",
    )
    g.add_argument(
        "--front",
        choices=FRONTS,
        default="swingarm",
        help="front suspension: the thesis's swingarm, or a telescopic fork (the conventional "
        "layout only; default swingarm)",
    )
    add_drive_option(g)


def add_rider_option(p: argparse.ArgumentParser) -> None:
    """Add ``--rider rigid|seated`` (default rigid: the rider is part of the sprung mass)."""
    from ..engine.model import RIDERS

    groups = [g for g in p._action_groups if g.title == "model"]
    (groups[0] if groups else p).add_argument(
        "--rider",
        choices=RIDERS,
        default="rigid",
        help="rigid: the rider is part of the sprung mass (the thesis); seated: the rider's "
        "upper body m_r on a vertical seat spring-damper (f_r, zeta_r) at x_seat, linear "
        "kinematics (default rigid)",
    )


def add_drive_option(p) -> None:
    """Add ``--drive chain|shaft`` (default: the parameter set's own drive)."""
    p.add_argument(
        "--drive",
        choices=("chain", "shaft"),
        default=None,
        help="rear drive, overriding the parameter set's: shaft (the thesis's assumption) "
        "or chain (needs the set's sprocket geometry xs2, zs2, rs1, rs2)",
    )


def add_param_options(p: argparse.ArgumentParser) -> None:
    """Add ``--params FILE_OR_BUILTIN`` (default ``sport``) and repeatable ``--set K=V``."""
    g = p.add_argument_group("parameters")
    g.add_argument(
        "--params",
        default=DEFAULT_PARAMS,
        metavar="FILE_OR_BUILTIN",
        help=f"a TOML or JSON parameter file or a built-in set name (default {DEFAULT_PARAMS})",
    )
    add_set_option(g)


def add_set_option(p) -> None:
    """Add the repeatable ``--set K=V`` (dest ``overrides``): one parameter, with optional unit."""
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="K=V",
        help="override one parameter, with optional unit, e.g. --set 'k=50 N/mm' (repeatable)",
    )
    p.add_argument(
        "--max-memory",
        default=None,
        metavar="BYTES",
        help="memory one request may use, e.g. 8GB (default: half the RAM); requests "
        "estimated above it are refused before they allocate",
    )


OUT_HELP = (
    "--out PATH: a PATH ending in the file's suffix ({file}) is that file; any other PATH, or one "
    "ending in '/', is a folder that receives {names}. A symlink is followed (it stays), a "
    "device, FIFO, socket or folder is never replaced; the files of one run replace the "
    "previous run's as a whole."
)


def add_output_options(p: argparse.ArgumentParser, out: bool = True, names: tuple = ()) -> None:
    """Add ``--json``, ``--quiet`` and (when ``out``) ``--out PATH`` writing ``names``."""
    g = p.add_argument_group("output")
    g.add_argument("--json", action="store_true", help="print JSON instead of the human summary")
    g.add_argument("--quiet", action="store_true", help="print nothing but errors")
    if out:
        what = names[0] if len(names) == 1 else "the result files"
        g.add_argument(
            "--out",
            metavar="PATH",
            default=None,
            help=f"write {what} here: a *{os.path.splitext(what)[1] or '/'} file or a folder",
        )


def plan_out(args: argparse.Namespace, *names: str):
    """The checked ``--out`` of a command that writes the files ``names`` (None without --out).

    Called before anything is computed, so a bad destination costs nothing; see
    :func:`icsus.io.plan_output` for the convention and the checks (``--store`` included).
    """
    from ..io import plan_output

    return plan_output(
        getattr(args, "out", None),
        names,
        store=getattr(args, "store", None),
        command=getattr(args, "command_label", "this command"),  # e.g. "icsus export mjcf"
    )


def write_out_text(out, text: str) -> None:
    """Write the one text file of ``out`` (from :func:`plan_out`) safely; no-op for None."""
    if out is None:
        return
    with out.staging() as folder:
        (folder / out.names[0]).write_text(text, encoding="utf-8")


def load_param_spec(
    spec: str,
    overrides: list[str],
    required: list[str] | None = None,
    drive: str | None = None,
):
    """The parameter set a ``--params`` value names: a TOML/JSON file or a built-in set, then ``--set``.

    Parameters
    ----------
    spec : str
        A file when it looks like a path (:func:`icsus.params.is_file_spec`), otherwise a
        built-in set name, never a file of that name in the working directory.
    overrides : list of str
        ``--set`` strings, the last layer.
    required : list of str, optional
        Parameter names the model needs.
    drive : {"chain", "shaft"}, optional
        ``--drive``, overriding the set's drive (:func:`icsus.params.load_params`).

    Returns
    -------
    ParameterSet
    """
    from .. import params as _params
    from ..errors import ParameterError

    if _params.is_file_spec(spec):
        return _params.load_params(
            spec, overrides=overrides or None, required=required, drive=drive
        )
    if spec not in _params.builtin_names():
        hint = f"; for the file of that name write ./{spec}" if os.path.lexists(spec) else ""
        raise ParameterError(
            f"--params {spec!r} is not a built-in set ({', '.join(_params.builtin_names())}){hint}"
        )
    return _params.load_params(
        builtin=spec, overrides=overrides or None, required=required, drive=drive
    )


def resolve(args: argparse.Namespace) -> tuple[Model, Any]:
    """The model and parameter set named by the parsed options.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed with :func:`add_model_options` and :func:`add_param_options`.

    Returns
    -------
    (Model, ParameterSet)
        ``--params`` is a file when it looks like a path (:func:`icsus.params.is_file_spec`), otherwise
        a built-in set name; ``--set`` strings are the last layer.

    Raises
    ------
    ModelError, ParameterError
        Unknown model/option or a bad parameter file or value (CLI exit status 2).
    """
    if getattr(args, "max_memory", None) is not None:
        from ..limits import set_max_memory

        set_max_memory(args.max_memory)
    m = model(
        args.model,
        kinematics=args.kinematics,
        wheels=args.wheels,
        front=getattr(args, "front", "swingarm"),
        rider=getattr(args, "rider", "rigid"),
    )
    if getattr(args, "drive", None) == "chain" and "xs2" not in m.parameter_names:
        from ..errors import ParameterError

        raise ParameterError(
            f"--drive chain: {m.name} ({m.kinematics}) keeps the thesis's shaft-drive assumption"
        )
    overrides = list(getattr(args, "overrides", None) or [])
    ps = load_param_spec(
        getattr(args, "params", DEFAULT_PARAMS),
        overrides,
        list(m.parameter_names),
        getattr(args, "drive", None),
    )
    if overrides:  # a --set the model does not use would change nothing: refused
        from ..params import check_model_use, parse_overrides

        rider = "" if m.rider == "rigid" else f", {m.rider} rider"
        title = f"model {m.name} ({m.kinematics}, {m.wheels} wheels{rider})"
        check_model_use(title, m.parameter_names, ps, parse_overrides(overrides), "--set")
    return m, ps


load_model_and_params = resolve


def emit_json(obj: Any, stream=None) -> None:
    """Print ``obj`` as strict JSON with sorted keys (NaN and infinities as null, with a note)."""
    from ..io.formats import dumps_json

    (stream or sys.stdout).write(dumps_json(obj))


def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file in the same folder and ``os.replace``."""
    from ..io import atomic_write_text

    os.makedirs(os.path.dirname(os.path.abspath(os.fspath(path))), exist_ok=True)
    atomic_write_text(path, text)
