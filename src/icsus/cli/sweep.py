"""``icsus sweep``: a full-factorial parameter sweep, evaluated in batch, saved as netCDF."""

from __future__ import annotations

import argparse
from typing import Any

from ..limits import MAX_VARIANTS, check_count
from . import dask_options
from .batch_options import add_model_args, check_batch, load, metric_help
from .common import EXIT_STATUS, HelpFormatter, emit_json, plan_out


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sweep",
        help="evaluate response metrics over a parameter grid; write an xarray netCDF file",
        description="Full-factorial sweep of one or more parameters. Affine (linear-kinematics) "
        "models are stepped for all variants at once by exact discretization; other models by "
        "CVODES mapped over the variants. Variants without a static equilibrium are NaN.",
        epilog="examples:\n"
        "  icsus sweep --model hybrid --maneuver braking --vary k1=100e3:300e3:21 "
        "--vary c1=5e3:15e3:11 --metric peak_abs_theta --metric min_R2 --out out/k1c1.nc\n"
        "  icsus sweep --model interconnected --maneuver traction-step "
        "--vary 'k=40 N/mm:90 N/mm:51' --metric max_load_transfer --out out/k.nc --json\n"
        "  icsus sweep --model conventional --maneuver road --setting cls=C --setting v=20 "
        "--duration 10 --vary c1=4e3:16e3:7 --metric rms_wk_accel --out out/c1_road.nc\n"
        + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    add_model_args(p)
    p.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="NAME=LO:HI:N[:log]",
        help="a swept parameter (repeatable; SI values or unit strings)",
    )
    p.add_argument("--metric", action="append", required=True, help=metric_help())
    p.add_argument(
        "--method",
        default="auto",
        help="auto (default: discrete for linear models, compiled for exact ones), discrete, "
        "integrate (CVODES) or compiled (C Dormand-Prince batch, CVODES where it does not apply)",
    )
    p.add_argument(
        "--out",
        required=True,
        metavar="FILE.nc",
        help="netCDF file to write (or DIR/ for DIR/sweep.nc)",
    )
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument(
        "--quiet", action="store_true", help="print nothing but errors (no progress bar)"
    )
    dask_options.add_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from ..analysis.sweep import METHODS, parse_vary, save_dataset, sweep
    from ..engine.trajectory import check_model, check_names
    from ..errors import ParameterError
    from ..inputs.metrics import check_metrics

    out = plan_out(args, "sweep.nc")
    if args.method not in METHODS:  # before anything is computed or the progress bar drawn
        raise ParameterError(
            f"--method {args.method!r:.60} is unknown; choose one of: {', '.join(METHODS)}"
        )
    varies = [parse_vary(v) for v in args.vary]
    check_metrics(args.metric)
    total = _n_variants(varies)
    m, ps, man = load(args)
    check_batch(total, man, "--vary: a sweep")
    if args.chunk_size is not None:
        check_count(args.chunk_size, "--chunk-size", 1, MAX_VARIANTS)
        check_batch(min(args.chunk_size, total), man, "--chunk-size: a chunk")
    if args.workers is not None:
        check_count(args.workers, "--workers", 1, 1024)
    check_metrics(args.metric, man)
    check_model(m, man)
    check_names(m, man, [v.name for v in varies], ps)
    if dask_options.wanted(args):  # chunked on Dask into a resumable zarr store
        ds = dask_options.run(args, m, ps, man, varies)
    else:
        with tqdm(
            total=total, disable=args.quiet or args.json, unit="variant", desc="sweep"
        ) as bar:
            ds = sweep(m, ps, varies, man, args.metric, method=args.method, progress=bar.update)
    from ..io.formats import provenance

    ds.attrs.update(  # the command line and parameter file (the rest: sweep.describe_dataset)
        provenance(params=args.params, overrides=args.overrides, maneuver=man, argv=args.argv)
    )
    if dask_options.wanted(args):  # the store carries the same attributes as the netCDF
        from ..analysis.distributed import set_attributes

        set_attributes(args.store, ds)
    with out.staging() as folder:
        save_dataset(ds, folder / "sweep.nc")
    if args.quiet:
        return 0
    _report(args, m, ds, out, total)
    return 0


def _n_variants(varies: list) -> int:
    """The number of variants of the full factorial of ``varies``, counted no further than the
    first product over :data:`MAX_VARIANTS`."""
    total = 1
    for v in varies:
        total *= v.n
        if total > MAX_VARIANTS:
            break
    return total


def _report(args: argparse.Namespace, m: Any, ds: Any, out: Any, total: int) -> None:
    """Emit the sweep's validity warnings and print its metrics' ranges (or their JSON)."""
    from ..analysis.sweep import METRICS
    from ..engine import validity

    warnings = validity.check_sweep(m, {n: ds[n].values for n in args.metric})
    validity.emit(warnings)  # one stderr line per kind; the exit status stays 0
    if args.json:
        emit_json(
            {
                "warnings": validity.as_json(warnings),
                "out": out.paths()[0],
                "n_variants": total,
                "n_no_equilibrium": int(ds.attrs["n_no_equilibrium"]),
                "metrics": {
                    n: {
                        "min": float(ds[n].min()),
                        "max": float(ds[n].max()),
                        "unit": METRICS[n][2],
                    }
                    for n in args.metric
                },
            }
        )
    else:
        for name in args.metric:
            da = ds[name]
            print(
                f"{name}: min {float(da.min()):.6g}, max {float(da.max()):.6g} {METRICS[name][2]}"
            )
        if ds.attrs["n_no_equilibrium"]:
            print(f"{ds.attrs['n_no_equilibrium']} variants have no static equilibrium (NaN)")
        print(f"wrote {out.paths()[0]}")
