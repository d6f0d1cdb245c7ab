"""``icsus params new|check``: start an own-bike parameter file, check it, balance it."""

from __future__ import annotations

import argparse
import os
import shlex

from ..errors import IcsusError
from .common import (
    EXIT_STATUS,
    HelpFormatter,
    add_drive_option,
    add_output_options,
    add_set_option,
    emit_json,
)

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "params",
        help="write an annotated parameter file for your own bike, or check one",
        description="The own-bike workflow: `new` writes an annotated parameter file, `check` "
        "validates one and reports what follows from it.",
        epilog="examples:\n  icsus params new my_bike.toml --from sport\n"
        "  icsus params check my_bike.toml\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    actions = p.add_subparsers(dest="action", metavar="ACTION", parser_class=type(p))
    new = actions.add_parser(
        "new",
        help="write an annotated parameter file (TOML, or JSON by suffix)",
        description="Write FILE with everything of a parameter set: every symbol with its "
        "meaning, SI unit and the thesis equation it appears in (from the models' symbol table), "
        "the drive and sprockets, the seat, the values derived by a formula as formulas in "
        "[derived] (so they follow what they are computed from when you edit the file), derived "
        "defaults and unset symbols as comments, the provenance of every value in [sources] and "
        "the [steering] linkage. The drive is the source's; --drive switches it, and the output "
        "says so. A FILE ending in .json gets the same values as JSON, without comments. An "
        "existing FILE is replaced only with --force.",
        epilog="examples:\n"
        "  icsus params new my_bike.toml --from sport\n"
        "  icsus params new my_bike.toml --from sport --set 'k=80 N/mm' --set m=240\n"
        "  icsus params new my_bike.toml --from sport --drive chain\n"
        "  icsus params new my_bike.json --from my_bike.toml\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    new.add_argument("file", nargs="?", metavar="FILE", help="the file to write (.toml or .json)")
    new.add_argument(
        "--from",
        dest="params",
        default="sport",
        metavar="FILE_OR_BUILTIN",
        help="the parameter set to start from (default sport)",
    )
    add_set_option(new)
    add_drive_option(new)
    new.add_argument("--force", action="store_true", help="replace an existing FILE")
    add_output_options(new)
    new.set_defaults(func=run_new)
    check = actions.add_parser(
        "check",
        help="validate a parameter file and report wheel rates, frequencies, anti-squat, balance",
        description="Validate FILE (TOML or JSON, or a built-in set name) as every command does, "
        "then report: which values are given, which derived by a formula of [derived] and which "
        "are icsus defaults, and every number the file gives besides a formula that disagrees "
        "with it (exit status 1); anti-squat and anti-dive (the whole machine's centre of "
        "mass); the interconnected layout's equilibrium condition "
        "d1*L1/r1 = d2*L2/r2 with its residual pitching moment; and for each layout the file "
        "has values for (interconnected, conventional, hybrid; linear, rigid wheels) the wheel "
        "rates and the heave and pitch frequencies. --solve-balance NAME changes that one "
        "parameter so that the condition holds; --out writes the balanced file.",
        epilog="examples:\n"
        "  icsus params check my_bike.toml\n"
        "  icsus params check my_bike.toml --solve-balance d2 --out my_bike_balanced.toml\n"
        "  icsus params check sport --json\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    check.add_argument("file", metavar="FILE", help="parameter file or built-in set name")
    add_set_option(check)
    add_drive_option(check)
    check.add_argument(
        "--solve-balance",
        metavar="NAME",
        default=None,
        help="adjust this parameter (e.g. d2) so that d1*L1/r1 = d2*L2/r2",
    )
    check.add_argument("--force", action="store_true", help="let --out replace an existing file")
    add_output_options(check)
    check.set_defaults(func=run_check)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _load(spec: str, overrides: list[str], drive: str | None = None):
    from .common import load_param_spec

    return load_param_spec(spec, overrides, drive=drive)


def _write_params(
    path: str, ps, origin: str, argv: list[str], force: bool, tables: dict | None = None
) -> None:
    from ..analysis.checkup import template
    from ..io.formats import dumps_json

    if os.path.isdir(path) or path.endswith(os.sep):
        raise IcsusError(f"{path} is a folder; give the parameter file to write, e.g. my_bike.toml")
    if not path.lower().endswith((".toml", ".json")):
        raise IcsusError(f"{path}: a parameter file ends in .toml or .json")
    from ..io import plan_output

    # the one output layer: a FIFO, device or folder is refused before anything is opened
    out = plan_output(path, (os.path.basename(path),), label="parameter file")
    if os.path.lexists(path) and not force:
        raise IcsusError(f"{path} exists; add --force to replace it")
    if path.lower().endswith(".json"):
        from ..params import SPROCKET_NAMES

        skip = {n for n, s in ps.sources.items() if s.startswith("default:")}
        if ps.drive == "shaft":
            skip.update(SPROCKET_NAMES)
        formulas = {n: f.text for n, f in ps.formulas.items() if n not in skip}
        values = {n: v for n, v in ps.items() if n not in skip and n not in formulas}
        sources = {n: ps.sources[n] for n in (*values, *formulas)}
        doc = {"drive": ps.drive, **values}
        if formulas:
            doc["derived"] = formulas
        text = dumps_json({**doc, "sources": sources, **(tables or {})})
    else:
        text = template(ps, origin, shlex.join(["icsus", *argv]), tables)
    with out.staging() as folder:
        (folder / out.names[0]).write_text(text, encoding="utf-8")


def run_new(args: argparse.Namespace) -> int:
    from ..io.formats import params_source

    if args.file and args.out and args.file != args.out:
        raise IcsusError(f"two files given ({args.file} and --out {args.out})")
    path = args.file or args.out
    if not path:
        raise IcsusError("give the file to write, e.g. icsus params new my_bike.toml --from sport")
    from ..analysis.checkup import drive_switch, source_tables

    # the set is loaded with its own drive and switched by drive_switch, which says so (the
    # loader's --drive chain would need the sprockets in the set)
    base = _load(args.params, args.overrides)
    ps, drive_note = drive_switch(base, args.drive)
    tables = source_tables(args.params)
    origin = params_source(args.params, args.overrides)
    _write_params(path, ps, origin, args.argv, args.force, tables)
    if args.json:
        emit_json(
            {
                "out": path,
                "from": origin,
                "n_values": len(ps),
                "drive": ps.drive,
                "drive_note": drive_note,
                "derived": {n: f.text for n, f in ps.formulas.items()},
                "tables": sorted(["sources", *tables, *(["derived"] if ps.formulas else [])]),
            }
        )
    elif not args.quiet:
        copied = ", ".join(
            f"[{t}]" for t in (*(["derived"] if ps.formulas else []), "sources", *tables)
        )
        print(f"wrote {path} ({len(ps)} values from {origin}; tables {copied})")
        print(f"  {drive_note}")
        if ps.formulas:
            print(f"  derived by formula: {', '.join(ps.formulas)}")
        print(f"next: edit it, then `icsus params check {path}`")
    return 0


def _record(ck, ps) -> dict:
    from ..analysis.checkup import default_notes, formula_checks
    from ..params import value_kinds

    return {
        "n_values": len(ps),
        "values": value_kinds(ps),
        "derived": {n: f.text for n, f in ps.formulas.items()},
        "disagreements": formula_checks(ps),
        "notes": default_notes(ps),
        "drive": ps.drive,
        "anti_squat_pct": ck.anti_squat_pct,
        "anti_dive_pct": ck.anti_dive_pct,
        "balance": {
            "d1*L1/r1": ck.balance_front,
            "d2*L2/r2": ck.balance_rear,
            "residual": ck.balance_residual,
            "balanced": ck.balanced,
            "residual_moment_Nm": ck.residual_moment_Nm,
        },
        "layouts": {
            c.layout: {k: v for k, v in c.__dict__.items() if k != "layout"} for c in ck.layouts
        },
    }


def _fmt(x: float | None, spec: str = ".4f") -> str:
    return "-" if x is None else format(x, spec)


def _print(ck, ps, label: str) -> None:
    from ..analysis.checkup import default_notes, formula_checks
    from ..params import value_kinds

    kinds = value_kinds(ps)
    print(
        f"{label}: valid ({len(ps)} values: {len(kinds['given'])} given, "
        f"{len(kinds['derived'])} derived by formula, {len(kinds['default'])} defaults)"
    )
    print(f"  given      {', '.join(kinds['given']) or '-'}")
    for n in kinds["derived"]:
        print(f"  derived    {n} = {ps.formulas[n].text} = {ps[n]:.6g}")
    for n in kinds["default"]:
        print(f"  default    {n} = {ps[n]:.6g}  ({ps.sources[n]})")
    for line in formula_checks(ps):
        print(f"  DISAGREES  {line}")
    for line in default_notes(ps):
        print(f"  note       {line}")
    if ps.drive == "chain":
        what = "the upper run from the sprocket geometry xs2, zs2, rs1, rs2 carries the pull"
    else:
        what = "the thesis's assumption: the wheel torque reacted by the swingarm"
    print(f"  drive               {ps.drive}: {what}")
    print(
        f"  anti-squat (rear)   {ck.anti_squat_pct:8.1f} %   100 %: no squat or rise at steady traction"
    )
    print(
        f"  anti-dive (front)   {ck.anti_dive_pct:8.1f} %   100 %: no dive or rise at steady braking"
    )
    verdict = "holds" if ck.balanced else "violated"
    print(
        f"  equilibrium condition d1*L1/r1 = {ck.balance_front:.6g}, d2*L2/r2 = {ck.balance_rear:.6g}"
        f" (residual {ck.balance_residual:.3g}): {verdict}"
    )
    if ck.residual_moment_Nm is not None:
        print(
            f"  residual pitching moment of the interconnected layout at rest: "
            f"{ck.residual_moment_Nm:.6g} N*m"
        )
    if not ck.balanced:
        print("  (icsus params check FILE --solve-balance d2 finds the d2 that balances it)")
    print(
        f"  {'layout':<15} {'front [N/m]':>12} {'rear [N/m]':>12} {'coupling':>10}"
        f" {'heave [Hz]':>11} {'pitch [Hz]':>11}   wheel rates: the other wheel held"
    )
    for c in ck.layouts:
        r = c.wheel_rates
        print(
            f"  {c.layout:<15} {_fmt(r.get('front'), '.6g'):>12} {_fmt(r.get('rear'), '.6g'):>12}"
            f" {_fmt(r.get('coupling'), '.4g'):>10} {_fmt(c.heave_hz):>11} {_fmt(c.pitch_hz):>11}"
        )
        if c.problem:
            print(f"    {c.layout}: {c.problem}")


def run_check(args: argparse.Namespace) -> int:
    from ..analysis.checkup import checkup, solve_balance
    from ..io.formats import params_source

    ps = _load(args.file, args.overrides, args.drive)
    label = args.file
    record: dict = {"file": args.file}
    if args.drive is not None:
        own = _load(args.file, args.overrides).drive
        record["drive_note"] = (
            f"drive {ps.drive} by --drive (the file's own is {own})"
            if own != ps.drive
            else f"drive {ps.drive}, as the file's (--drive)"
        )
    if args.solve_balance:
        before = ps[args.solve_balance] if args.solve_balance in ps else None
        ps = solve_balance(ps, args.solve_balance)
        record["solved"] = {
            "name": args.solve_balance,
            "before": before,
            "after": ps[args.solve_balance],
        }
    if args.out:
        if not args.solve_balance and not args.overrides:
            raise IcsusError("--out writes the adjusted file: give --solve-balance NAME or --set")
        from ..analysis.checkup import source_tables

        origin = params_source(args.file, args.overrides)
        _write_params(args.out, ps, origin, args.argv, args.force, source_tables(args.file))
        record["out"] = args.out
    ck = checkup(ps)
    record.update(_record(ck, ps))
    status = 1 if record["disagreements"] else 0
    if args.quiet:
        return status
    if args.json:
        emit_json(record)
        return status
    if args.solve_balance:
        s = record["solved"]
        print(
            f"--solve-balance {s['name']}: {s['before']!r} -> {s['after']!r} "
            f"({'written to ' + args.out if args.out else 'use --out FILE to write it, or --set'})"
        )
        label = f"{args.file} with {s['name']} = {s['after']:.12g}"
    _print(ck, ps, label)
    if "drive_note" in record:
        print(f"  {record['drive_note']}")
    return status
