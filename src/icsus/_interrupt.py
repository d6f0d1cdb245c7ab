"""The one Ctrl-C policy of the command line: "icsus: interrupted" on one stderr line, exit 130.

Standard library only, so that it can be installed before anything heavy is imported:
:func:`during_startup` runs first in ``icsus/__init__.py`` and covers the imports of numpy,
CasADi and the generated models when icsus is started as a program (``icsus``,
``python -m icsus``); :func:`policy` is the first thing :func:`icsus.cli.main` does and covers
the command itself. A Ctrl-C that a library turns into another exception (CasADi reports an
interrupted integration as a RuntimeError) is still an interruption: :func:`interrupted` says
so. A second Ctrl-C while the first one unwinds (a Dask cluster shutting down) ends the process
at once with the same line. Worker processes started under :func:`shielded` never see the
terminal's Ctrl-C: the driver alone handles it.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Iterator

__all__ = ["MESSAGE", "STATUS", "during_startup", "policy", "interrupted", "report", "shielded"]

MESSAGE = "icsus: interrupted"
STATUS = 130

_state: dict = {"count": 0, "reported": False, "fd": None}


def _write_line(message: str = MESSAGE) -> None:
    if not _state["reported"]:
        _state["reported"] = True
        fd = _state["fd"] if _state["fd"] is not None else 2
        with contextlib.suppress(OSError):
            os.write(fd, (message + "\n").encode())


def _silence_native_stderr() -> None:
    """After the first Ctrl-C nothing but the one line reaches the terminal: file descriptor
    2 goes to /dev/null (CasADi's "rhs failed: KeyboardInterrupt", asyncio's notes of
    cancelled tasks) and the line is written to a saved copy of it."""
    if _state["fd"] is not None:
        return
    try:
        saved = os.dup(2)
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 2)
        os.close(null)
        _state["fd"] = saved
    except OSError:
        pass


def _restore_stderr() -> None:
    fd = _state["fd"]
    if fd is not None:
        _state["fd"] = None
        with contextlib.suppress(OSError):
            os.dup2(fd, 2)
            os.close(fd)


def _exit_now(signum=None, frame=None) -> None:  # noqa: ARG001 - a signal handler
    _write_line()
    os._exit(STATUS)


def _started_as_program() -> bool:
    """True when this process runs icsus as its program (the console script or ``-m icsus``)."""
    argv = list(getattr(sys, "orig_argv", []) or [])
    if "-m" in argv[:-1]:
        mod = argv[argv.index("-m") + 1]
        return mod == "icsus" or mod.startswith("icsus.")
    return bool(sys.argv) and os.path.basename(sys.argv[0]) == "icsus"


def during_startup() -> None:
    """When icsus is the program: a Ctrl-C before :func:`policy` takes over (while numpy,
    CasADi and the models are imported) prints the one line and exits 130 at once."""
    if not _started_as_program() or threading.current_thread() is not threading.main_thread():
        return
    with contextlib.suppress(ValueError, OSError):
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            signal.signal(signal.SIGINT, _exit_now)


def _on_sigint(signum, frame) -> None:  # noqa: ARG001 - a signal handler
    _state["count"] += 1
    if _state["count"] > 1:  # a second Ctrl-C while the first unwinds: stop now
        _exit_now()
    if _stderr_is_fd2():
        _silence_native_stderr()
    raise KeyboardInterrupt


def _stderr_is_fd2() -> bool:
    try:
        return sys.stderr is not None and sys.stderr.fileno() == 2
    except (AttributeError, OSError, ValueError):  # a captured stream (tests): leave fd 2
        return False


@contextlib.contextmanager
def policy() -> Iterator[None]:
    """The command's Ctrl-C policy: the first Ctrl-C raises KeyboardInterrupt (and is
    remembered), a second one ends the process. The previous handler is restored after."""
    _state.update(count=0, reported=False, fd=None)
    try:
        previous = signal.signal(signal.SIGINT, _on_sigint)
    except (ValueError, OSError):  # not the main thread: signals do not reach us anyway
        yield
        return
    try:
        yield
    finally:
        _restore_stderr()
        with contextlib.suppress(ValueError, OSError):
            signal.signal(signal.SIGINT, previous)


def interrupted() -> bool:
    """True once the user pressed Ctrl-C during the current command."""
    return _state["count"] > 0


def report(message: str = MESSAGE) -> int:
    """Print the one line (once; ``message``, default "icsus: interrupted") and return 130."""
    if _state["fd"] is not None:
        sys.stderr.flush()
        _write_line(message)
    elif not _state["reported"]:
        _state["reported"] = True
        print(message, file=sys.stderr)
    return STATUS


@contextlib.contextmanager
def shielded() -> Iterator[None]:
    """Start worker processes (a Dask LocalCluster) that never see the terminal's Ctrl-C.

    The terminal sends SIGINT to the whole process group: the workers too, which printed a
    traceback each. SIGINT is ignored while they start: an ignored signal stays ignored across
    fork and exec, and Python then installs no handler of its own, so the workers keep
    ignoring it and the driver alone handles Ctrl-C (and stops them). A Ctrl-C pressed in the
    seconds the workers take to start is therefore not seen. (Blocking SIGINT instead is not
    inherited by multiprocessing's spawned processes.)"""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    try:
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except (ValueError, OSError):
        yield
        return
    try:
        yield
    finally:
        with contextlib.suppress(ValueError, OSError):
            signal.signal(signal.SIGINT, previous)


during_startup()  # on import, first thing of icsus/__init__.py
