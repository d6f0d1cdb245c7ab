"""The ``icsus`` command line: one module per subcommand, each with ``register(subparsers)``."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import pkgutil
import sys
import warnings
from collections.abc import Callable

from .. import interrupt
from ..errors import IcsusError, MissingExtraError, SimulationError

__all__ = ["main", "build_parser", "run_reporting"]

EPILOG = """examples:
  icsus verify                      summary of the thesis-equation check
  icsus verify --json               the same as JSON records
  icsus modes --model interconnected --params sport
  icsus simulate --model interconnected --maneuver traction-step --duration 10 --out out/run
  icsus params new my_bike.toml --from sport   an annotated parameter file for your own bike
  icsus params check my_bike.toml             wheel rates, frequencies, anti-squat, balance
  icsus examples copy my_examples             the example files shipped with icsus

exit status: 0 success, 2 usage or input error, 1 computation failure"""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, no usage dump
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="icsus",
        description="Derive, check and explore motorcycles with interconnected suspensions.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    from importlib.metadata import version

    parser.add_argument("--version", action="version", version=f"icsus {version('icsus')}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    from . import __path__ as here

    for info in sorted(pkgutil.iter_modules(here), key=lambda m: m.name):
        if info.name.startswith("_") or info.name == "common":
            continue
        mod = importlib.import_module(f"{__name__}.{info.name}")
        if hasattr(mod, "register"):
            mod.register(sub)
    _label_commands(parser)
    return parser


def _label_commands(parser: argparse.ArgumentParser) -> None:
    """Give every (sub-)command the label its errors carry: its full name, e.g.
    ``icsus export c`` (the deepest sub-parser's default wins, as argparse applies them)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                sub.set_defaults(command_label=sub.prog)
                _label_commands(sub)


def _quiet_numerics():
    import numpy as np

    return np.errstate(all="ignore")


def main(argv: list[str] | None = None) -> int:
    """The ``icsus`` program: parse ``argv`` (default ``sys.argv[1:]``) and run the command.

    The Ctrl-C policy (:mod:`icsus.interrupt`) is the first thing installed: a Ctrl-C while
    the parser loads the commands, while a command runs or while it cleans up is one line
    "icsus: interrupted" and exit status 130.
    """
    with interrupt.policy(), _own_memory_limit():
        try:
            parser = build_parser()
        except KeyboardInterrupt:
            return interrupt.report()
        argv = sys.argv[1:] if argv is None else list(argv)
        args = parser.parse_args(argv)
        args.argv = argv  # the command line, for the provenance of what it writes
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        label = getattr(args, "command_label", f"icsus {args.command}")  # a parser built elsewhere
        return run_reporting(label, lambda: args.func(args))


@contextlib.contextmanager
def _own_memory_limit():
    """Each command starts from the default memory limit (its own --max-memory sets another)
    and leaves the caller's as it was: a limit never leaks from one command to the next."""
    from .. import limits

    saved = limits.memory_override
    limits.set_max_memory(None)
    try:
        yield
    finally:
        limits.memory_override = saved


def run_reporting(label: str, call: Callable[[], int | None]) -> int:
    """Run ``call`` under the exit-status contract, for the CLI and ``python -m icsus.report.demo``.

    0 (or ``call``'s own status) on success; a user error is one stderr line and 2, a computation
    failure one line and 1, Ctrl-C 130; numeric warnings never precede the line.
    """
    try:
        with interrupt.policy():  # in force already under main; python -m icsus.report.demo too
            return _run_reporting(label, call)
    except SystemExit:  # a command's own exit (it printed its line)
        raise
    except BaseException:
        if interrupt.interrupted():  # a Ctrl-C a library turned into another error
            return interrupt.report()
        raise


def _run_reporting(label: str, call: Callable[[], int | None]) -> int:
    try:
        with warnings.catch_warnings(), _quiet_numerics():
            # the contract is one line on stderr: numeric warnings (overflow in a hostile
            # value) never precede it; results are checked for finiteness where they are made
            warnings.simplefilter("ignore", RuntimeWarning)
            status = int(call() or 0)
    except KeyboardInterrupt:
        return interrupt.report()
    except (IcsusError, SimulationError):
        if interrupt.interrupted():  # e.g. an integration CasADi reports as failed
            return interrupt.report()
        return _report_error(label, sys.exc_info()[1])
    except BrokenPipeError:  # e.g. `icsus verify | head`
        sys.stderr.close()
        return 0
    if interrupt.interrupted():  # a Ctrl-C swallowed on the way (a result is not trusted)
        return interrupt.report()
    return status


def _report_error(label: str, exc: BaseException | None) -> int:
    """The one line of a user error (exit 2) or a computation failure (exit 1)."""
    if isinstance(exc, MissingExtraError):  # already says which command needs what
        line, status = str(exc), 2
    elif isinstance(exc, IcsusError):
        line, status = f"{label}: error: {exc}", 2
    else:
        line, status = f"{label}: computation failed: {exc}", 1
    print((line.splitlines() or [line])[0], file=sys.stderr)
    return status
