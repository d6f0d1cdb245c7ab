"""``icsus export c``: a generated model as self-contained C (CasADi CodeGenerator)."""

from __future__ import annotations

import argparse
import sys

from .common import EXIT_STATUS, HelpFormatter, add_model_options, emit_json

__all__ = ["register", "run"]


def register(targets: argparse._SubParsersAction) -> None:
    p = targets.add_parser(
        "c",
        help="self-contained C of a model's ode, outputs and statics (CasADi CodeGenerator)",
        description="Write DIR/<stem>.c and DIR/<stem>.h (CasADi functions ode(x, u, p), "
        "outputs(x, u, p), statics(p) as in Python), DIR/<stem>_names.h (names and SI units as C "
        "arrays) and DIR/README.md with the build line. The written C is compiled once as a "
        "check when a compiler (CC or cc) is present.",
        epilog="examples:\n  icsus export c --model hybrid --kinematics exact --out out/c\n"
        "  cc -O2 -fPIC -shared out/c/hybrid_exact_rigid.c -o hybrid.so -lm\n"
        "An existing non-empty DIR is refused unless --force.\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    add_model_options(p)
    p.add_argument("--out", metavar="DIR", required=True, help="folder to write the C files into")
    p.add_argument("--force", action="store_true", help="write into DIR even when it is not empty")
    p.add_argument(
        "--no-compile", action="store_true", help="skip the check that the written C compiles"
    )
    p.add_argument("--json", action="store_true", help="print what was written as JSON")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..engine.compiled import compiler, export_c
    from ..engine.model import model

    m = model(args.model, kinematics=args.kinematics, wheels=args.wheels, front=args.front)
    cc = None
    checked = "not compiled (--no-compile)"
    if not args.no_compile:
        cc = compiler()
        if cc is None:
            print(
                "icsus export c: warning: no C compiler found; the C was not test-compiled",
                file=sys.stderr,
            )
            checked = "not compiled (no compiler)"
        else:
            checked = f"compiles with {' '.join(cc)}"
    # staged, compile-checked, then swapped in whole (icsus.io): a failure writes nothing
    files = export_c(m, args.out, force=args.force, check=cc, label="--out")
    if args.quiet:
        return 0
    if args.json:
        record = {"model": m.title, "files": [str(f) for f in files], "compile_check": checked}
        emit_json(record)
    else:
        print(f"{m.title}")
        for f in files:
            print(f"  wrote {f}")
        print(f"  {checked}")
    return 0
