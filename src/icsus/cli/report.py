"""``icsus report``: the HTML report about one parameter set, opening with its verdict."""

from __future__ import annotations

import argparse

from .common import EXIT_STATUS, HelpFormatter

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "report",
        help="write the HTML report about a parameter set, opening with the layouts' verdict",
        description="Compute every section of the report on FILE (or a built-in set) and write "
        "DIR/report.html, DIR/numbers.json and DIR/figures/. It opens with the verdict table "
        "of icsus compare (layouts x seat comfort, road holding, pitch under braking and "
        "traction, squat, load transfer, wheel lift, travel; + best, - worst), and its summary "
        "is the list of findings that differ between the layouts, composed from the numbers. "
        "The same as python -m icsus.report.",
        epilog="examples:\n"
        "  icsus report --params my_bike.toml --out out/my_bike\n"
        "  icsus report --params sport-chain\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    p.add_argument(
        "--params",
        default="sport",
        metavar="FILE_OR_BUILTIN",
        help="a TOML or JSON parameter file or a built-in set name (default sport)",
    )
    p.add_argument("--out", default="out", metavar="DIR", help="output folder (default out)")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..report.assemble import run as report

    report(args.out, params=args.params, quiet=args.quiet)
    return 0
