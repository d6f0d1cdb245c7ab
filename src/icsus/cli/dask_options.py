"""The Dask options of ``icsus sweep``: ``--store``, ``--scheduler``, ``--chunk-size``, ``--workers``."""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["add_options", "wanted", "run"]


def add_options(p: argparse.ArgumentParser) -> None:
    """Add the distributed-execution options to a sweep parser."""
    g = p.add_argument_group(
        "distributed (Dask)",
        "With --store or --scheduler the sweep runs on Dask in chunks; each finished chunk is "
        "committed to the zarr store, and re-running the same command resumes (finished chunks "
        "are not computed again). --out is then written from the store at the end.",
    )
    g.add_argument(
        "--store",
        metavar="PATH.zarr",
        default=None,
        help="zarr store of the chunks (created, or resumed when it holds the same sweep)",
    )
    g.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="address of a running Dask scheduler, e.g. tcp://10.0.0.5:8786 "
        "(default: a local cluster of --workers processes)",
    )
    g.add_argument(
        "--chunk-size",
        type=int,
        default=None,
        metavar="N",
        help="variants per task and per stored chunk (default 256; a resumed store keeps its own)",
    )
    g.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="processes of the local cluster (default: the CPU count)",
    )


def wanted(args: argparse.Namespace) -> bool:
    """True when the command line asks for the distributed runner."""
    return args.store is not None or args.scheduler is not None


def run(args: argparse.Namespace, model: Any, params: Any, maneuver: Any, varies: list) -> Any:
    """Run the sweep the arguments describe on Dask; returns the dataset.

    Raises
    ------
    ParameterError
        ``--scheduler`` without ``--store``, a bad chunk size or worker count, a store of
        another sweep.
    """
    import logging
    import os

    from ..extras import require

    require("distributed", "icsus sweep --store/--scheduler")
    from ..analysis.distributed import sweep, sweep_dataset

    # the command line speaks in one-line messages: Dask's own log lines (a cluster shutting
    # down on Ctrl-C, a worker restarting) stay off stderr, in the workers too (they read the env)
    os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "critical")
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    from ..errors import ParameterError

    if args.store is None:
        raise ParameterError("--scheduler needs --store PATH.zarr (where finished chunks go)")
    if args.workers is not None and args.workers < 1:
        raise ParameterError(f"--workers must be >= 1, not {args.workers}")
    quiet = getattr(args, "quiet", False) or getattr(args, "json", False)
    shown = []

    def progress(done: int, total: int) -> None:
        if not quiet:
            shown.append(done)
            print(f"\rsweep: {done}/{total} chunks committed", end="", file=sys.stderr, flush=True)

    try:
        ds = sweep(
            model,
            params,
            varies,
            maneuver,
            args.metric,
            method=getattr(args, "method", "auto"),
            store=args.store,
            scheduler=args.scheduler,
            n_workers=args.workers,
            chunk_size=args.chunk_size,
            progress=progress,
        )
    except KeyboardInterrupt:
        from .. import interrupt

        end = "\n" if shown else ""  # end the progress line before the message
        shown.clear()
        raise SystemExit(
            interrupt.report(
                f"{end}icsus sweep: interrupted; finished chunks are in {args.store}: "
                "run the same command again to resume"
            )
        ) from None
    finally:
        if shown:  # end the progress line before any other message
            print(file=sys.stderr)
    return sweep_dataset(ds)
