"""``icsus compare``: the layouts of one parameter set side by side, with a verdict."""

from __future__ import annotations

import argparse

from ..analysis import verdict as _verdict
from ..engine.model import KINEMATICS, WHEELS
from .common import (
    EXIT_STATUS,
    HelpFormatter,
    add_drive_option,
    add_output_options,
    add_param_options,
    emit_json,
    plan_out,
)

__all__ = ["register", "run", "print_table"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "compare",
        help="compare the layouts of a parameter set: ride, traction, braking, with a verdict",
        description="Should my bike use the interconnected suspension? Runs every layout of "
        "the set through the ride analysis (icsus ride, spectral, on each ISO 8608 road class "
        "and speed) and the traction step and hard braking (icsus simulate, their defaults), "
        "and prints a verdict table: layouts x criteria (seat comfort, road holding front and "
        "rear, wheel lift on the road, pitch under braking and traction, squat, load transfer, "
        "the smallest wheel load, the largest travel), each cell a number marked + (best) or - "
        "(worst), then the findings on which the layouts differ. --json carries per layout the "
        "figures exactly as icsus ride and icsus simulate report them for the same settings.",
        epilog="examples:\n"
        "  icsus compare --params my_bike.toml\n"
        "  icsus compare --params sport-chain --road-class B C D --speed 15 30\n"
        "  icsus compare --params my_bike.toml --layouts conventional hybrid --json\n"
        "  icsus compare --params my_bike.toml --out out/compare.nc\n"
        "--out PATH writes the figures as a netCDF dataset with CF attributes (a .nc file, or "
        "PATH/compare.nc).\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    add_param_options(p)
    g = p.add_argument_group("layouts and conditions")
    g.add_argument(
        "--layouts",
        nargs="+",
        default=list(_verdict.LAYOUTS),
        metavar="LAYOUT",
        help=f"layouts to compare (default {' '.join(_verdict.LAYOUTS)})",
    )
    g.add_argument(
        "--against",
        default=None,
        metavar="FORK_SET",
        help="compare the interconnected and hybrid designs of --params with this fork bike "
        "(e.g. gsxr1000) at its mass, wheelbase, centre of mass and tyres",
    )
    g.add_argument(
        "--kinematics",
        choices=KINEMATICS,
        default="linear",
        help="as icsus simulate (default linear)",
    )
    g.add_argument(
        "--wheels",
        choices=WHEELS,
        default="tyred",
        help="as icsus ride (default tyred: rigid wheels have no converged road-holding figure)",
    )
    add_drive_option(g)
    g.add_argument(
        "--road-class",
        nargs="+",
        default=["C"],
        metavar="A..H",
        help="ISO 8608 road classes (default C)",
    )
    g.add_argument(
        "--speed", nargs="+", type=float, default=[20.0], metavar="M/S", help="speeds (default 20)"
    )
    g.add_argument(
        "--duration",
        type=float,
        default=10.0,
        metavar="S",
        help="manoeuvre run length (default 10)",
    )
    add_output_options(p, out=False)
    p.add_argument(
        "--out", metavar="PATH", default=None, help="write compare.nc (a .nc file or a folder)"
    )
    p.set_defaults(func=run)


def print_table(vd) -> None:
    """The verdict table, the findings and the summary, as plain text."""
    header, body = vd.table()
    widths = [max(len(str(r[i])) for r in [header, *body]) for i in range(len(header))]
    for i, row in enumerate([header, *body]):
        cells = [
            str(c).ljust(widths[0]) if j == 0 else str(c).rjust(widths[j])
            for j, c in enumerate(row)
        ]
        print("  " + "  ".join(cells))
        if i == 0:
            print("  " + "  ".join("-" * w for w in widths))
    print("  + best, - worst (equal within 1 % get the same mark)")
    findings = vd.findings()
    if findings:
        print("findings that differ between layouts:")
        for f in findings:
            print(f"  - {f}")
    print(f"verdict: {vd.summary()}")


def run(args: argparse.Namespace) -> int:
    from ..inputs.road import class_psd
    from .common import load_param_spec

    for c in args.road_class:
        class_psd(c)  # an unknown class is refused before anything is computed
    out = plan_out(args, "compare.nc")
    if getattr(args, "max_memory", None) is not None:
        from ..limits import set_max_memory

        set_max_memory(args.max_memory)
    ps = load_param_spec(args.params, args.overrides, drive=args.drive)
    sets = None
    layouts = args.layouts
    if args.against is not None:
        bike = load_param_spec(args.against, [], drive=args.drive)
        sets = _verdict.against_fork(ps, bike)
        if layouts == list(_verdict.LAYOUTS):  # the default: the designs and the fork bike
            layouts = list(sets)
    vd = _verdict.verdict(
        ps,
        sets=sets,
        label=args.params if args.against is None else f"{args.params} vs {args.against}",
        layouts=layouts,
        road_classes=args.road_class,
        speeds=args.speed,
        kinematics=args.kinematics,
        wheels=args.wheels,
        duration=args.duration,
    )
    if out is not None:
        from ..analysis.sweep import save_dataset

        with out.staging() as folder:
            ds = vd.to_xarray(overrides=args.overrides, argv=args.argv)
            save_dataset(ds, folder / "compare.nc")
    if args.quiet:
        return 0
    if args.json:
        emit_json(vd.to_dict())
        return 0
    print(
        f"{args.params}: the layouts compared ({args.kinematics} kinematics, {args.wheels} wheels, "
        f"drive {ps.drive}; anti-squat {vd.anti_squat_pct:.1f} %, anti-dive "
        f"{vd.anti_dive_pct:.1f} %, the same for every layout)"
    )
    print_table(vd)
    if args.out:
        print(f"  wrote {', '.join(out.paths())}")
    return 0
