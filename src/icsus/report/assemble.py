"""The report end to end: every section computed, then rendered, into ``out/report.html``."""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from ..errors import ParameterError
from . import (
    bounded,
    braking,
    frequency_response,
    modal,
    parameter_study,
    ride,
    road_input,
    steering,
    thesis_check,
    traction,
    two_sets,
    verdict,
)
from .document import Report, Section

__all__ = ["SECTIONS", "sections", "main", "run"]

SECTIONS: tuple[Section, ...] = (
    verdict.SECTION,
    thesis_check.SECTION,
    modal.SECTION,
    traction.SECTION,
    braking.SECTION,
    road_input.SECTION,
    frequency_response.SECTION,
    parameter_study.SECTION,
    ride.SECTION,
    bounded.SECTION,
    steering.SECTION,
    two_sets.SECTION,
)
"""The report's sections in order; a new section is one module with a ``SECTION`` added here."""


def sections(params: str) -> tuple[Section, ...]:
    """The sections of a report on ``params``: all of :data:`SECTIONS`, but the comparison of
    the two built-in sets only on a built-in set (a report about a file states nothing of
    another set)."""
    from ..params import is_file_spec

    if is_file_spec(params):
        return tuple(s for s in SECTIONS if s is not two_sets.SECTION)
    return SECTIONS


def run(out: str | os.PathLike[str] = "out", *, params: str = "sport", quiet: bool = False) -> Path:
    """Run every section on a parameter set and write ``out/report.html``.

    Parameters
    ----------
    out : path-like
        Output folder (created); the report, ``numbers.json`` and ``figures/`` go there. Every
        section is computed before anything is written, and the figures are drawn into a staging
        folder inside it, so a run that fails leaves a previous report as it was.
    params : str
        A built-in parameter set name or a TOML file.
    quiet : bool
        Print nothing but errors.

    Returns
    -------
    Path
        The report.
    """
    from ..cli.common import load_param_spec

    final = Path(out)
    if final.exists() and not final.is_dir():
        raise ParameterError(f"--out {os.fspath(out)!r} is a file, not a folder")
    ps = load_param_spec(params, [], [])
    chosen = sections(params)
    t_all = time.perf_counter()
    # every number first: a section that cannot be computed leaves a previous report untouched
    computed = []
    timings = {}
    for i, section in enumerate(chosen, 1):
        t0 = time.perf_counter()
        if not quiet:
            print(f"[{i}/{len(chosen)}] {section.name} ...", end="", flush=True, file=sys.stderr)
        computed.append(section.compute(ps))
        timings[section.name] = time.perf_counter() - t0
        if not quiet:
            print(f" {timings[section.name]:.1f} s", file=sys.stderr)
    # then the figures, into a staging folder moved into place once every section has rendered
    final.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=final, prefix=".report-") as staging:
        rep = Report(Path(staging))
        rep.figures.mkdir()
        t_render = time.perf_counter()
        if not quiet:
            print("figures and report ...", end="", flush=True, file=sys.stderr)
        for section, nums in zip(chosen, computed, strict=True):
            t0 = time.perf_counter()
            section.render(rep, nums)
            timings[section.name] += time.perf_counter() - t0
        rep.timings = timings
        if not quiet:
            print(f" {time.perf_counter() - t_render:.1f} s", file=sys.stderr)
        (final / "figures").mkdir(exist_ok=True)
        for fig in sorted(rep.figures.iterdir()):
            os.replace(fig, final / "figures" / fig.name)
        rep.out = final
        rep.numbers["parameter_set"] = params
        path = rep.write(f"icsus report: the suspension layouts of {params}")
    if not quiet:
        print(
            f"wrote {path} ({len(list((final / 'figures').iterdir()))} figures) in "
            f"{time.perf_counter() - t_all:.1f} s",
            file=sys.stderr,
        )
        print("findings that differ between the layouts:")
        for c in rep.summary or rep.conclusions:
            print(f"  - {c}")
    return path


def main(argv: list[str] | None = None) -> int:
    """``python -m icsus.report.demo [--out DIR] [--params SET] [--quiet]``; exit status 0, 2 or 1."""
    p = argparse.ArgumentParser(
        prog="python -m icsus.report.demo",
        description="Run the main job end to end and write a self-contained HTML report.",
        epilog="example:\n  python -m icsus.report.demo --out out   (the same as `make demo`)",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", default="out", metavar="DIR", help="output folder (default out)")
    p.add_argument(
        "--params", default="sport", metavar="FILE_OR_BUILTIN", help="parameter set (default sport)"
    )
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    args = p.parse_args(argv)
    from ..cli import run_reporting

    return run_reporting(
        "icsus demo", lambda: run(args.out, params=args.params, quiet=args.quiet) and 0
    )
