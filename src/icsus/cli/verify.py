"""``icsus verify``: the thesis's equations against the derivation."""

from __future__ import annotations

import argparse
import sys

from ..engine import verification
from ..io.formats import dumps_json
from .common import EXIT_STATUS, HelpFormatter, add_output_options, plan_out, write_out_text

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "verify",
        help="report where the thesis's equations (1)-(37) agree with the derivation",
        description="Report, per printed thesis equation, the status computed by sympy "
        "(identical / equivalent / differs), the residual and the dimensional check. "
        "Exit status 0 whether or not the thesis has errors; 1 when the shipped report is stale "
        "against a fresh derivation (--recompute).",
        epilog="examples:\n  icsus verify\n  icsus verify --json\n  icsus verify --recompute\n"
        "  icsus verify --figures\n"
        "  icsus verify --quiet --out out/verification.json\n"
        "--out FILE.json writes the JSON records to FILE.json (--out DIR/: DIR/verification.json).\n"
        + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    p.add_argument(
        "--recompute",
        action="store_true",
        help="re-run the derivation (source checkout only) and check the shipped report against it",
    )
    p.add_argument(
        "--figures",
        action="store_true",
        help="test what §5 says about Figs 4.2-4.5 against each reading of the equations "
        "(as printed, sign readings, corrected) on the built-in sport set "
        "(--out DIR/ then writes DIR/thesis_figures.json)",
    )
    add_output_options(p, out=True, names=("verification.json",))
    p.set_defaults(func=run)


def _figures(args: argparse.Namespace) -> int:
    from ..analysis import thesis_figures

    out = plan_out(args, "thesis_figures.json")
    fc = thesis_figures.figure_claims()
    text = dumps_json(fc.to_dict())
    write_out_text(out, text)
    if not args.quiet:
        print(text.rstrip("\n") if args.json else thesis_figures.report_text(fc))
    return 0


def run(args: argparse.Namespace) -> int:
    if args.figures:
        return _figures(args)
    out = plan_out(args, "verification.json")
    records = verification.load_records()
    if args.recompute:
        fresh = verification.recompute()
        stale = [
            f["equation"]
            for f, r in zip(fresh, records, strict=False)
            if f["status"] != r["status"]
        ]
        if len(fresh) != len(records) or stale:
            print(
                f"icsus verify: the shipped report is stale for eqs {stale or 'count'}; run `make derive`",
                file=sys.stderr,
            )
            return 1
        records = fresh
    text = dumps_json(records)
    write_out_text(out, text)
    if args.quiet:
        return 0
    print(text.rstrip("\n") if args.json else verification.summary(records))
    return 0
