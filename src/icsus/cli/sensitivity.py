"""``icsus sensitivity``: gradient and elasticities of a response metric (CasADi AD through CVODES)."""

from __future__ import annotations

import argparse

from ..errors import ParameterError
from .batch_options import add_model_args, load, metric_help
from .common import EXIT_STATUS, HelpFormatter, add_output_options, emit_json, plan_out


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sensitivity",
        help="local sensitivities of a response metric to the parameters (AD, no finite differences)",
        description="Differentiate a response metric of a manoeuvre with respect to parameters by "
        "CasADi algorithmic differentiation through the CVODES integrator (adjoint by default). "
        "Peaks and minima are differentiated at the sample that attains them.",
        epilog="examples:\n"
        "  icsus sensitivity --model hybrid --maneuver braking --metric peak_abs_theta\n"
        "  icsus sensitivity --model hybrid --maneuver traction-step --metric min_R1 "
        "--wrt k1,k2,c1,c2 --json\n"
        "  icsus sensitivity --model hybrid --maneuver braking --modes --wrt k1,k2\n"
        "  icsus sensitivity --model conventional --maneuver road --setting cls=C "
        "--setting v=20 --duration 5 --metric rms_wk_accel --wrt k1,k2,c1,c2\n"
        "--out DIR writes DIR/tornado_<metric>.png.\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    add_model_args(p)
    p.add_argument("--metric", help=metric_help())
    p.add_argument(
        "--modes",
        action="store_true",
        help="instead: derivatives of each mode's natural frequency and damping ratio",
    )
    p.add_argument(
        "--wrt", default=None, help="comma-separated parameter names (default: all but g)"
    )
    p.add_argument("--mode", default="adjoint", help="adjoint (default) or forward")
    add_output_options(p, out=False)
    p.add_argument("--out", default=None, metavar="DIR", help="write a tornado plot here")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..analysis.sensitivity import mode_sensitivities, sensitivity

    if args.modes and args.out:
        raise ParameterError("--out writes the tornado plot of --metric; --modes prints only")
    if args.metric:
        from ..inputs.metrics import check_metrics

        check_metrics([args.metric])
    out = plan_out(args, f"tornado_{args.metric}.png") if args.metric else None
    m, ps, man = load(args)
    names = [s.strip() for s in args.wrt.split(",")] if args.wrt else None
    if args.modes:
        modes = mode_sensitivities(m, ps, names)
        if args.quiet:
            return 0
        if args.json:
            emit_json([mo.__dict__ for mo in modes])
        else:
            for mo in modes:
                print(
                    f"mode {mo.label}: wn {mo.wn_hz:.4f} Hz, damping ratio {mo.damping_ratio:.4f}"
                )
                for n in mo.d_wn:
                    print(
                        f"  d/d{n:<8} wn {mo.d_wn[n]: .4e} Hz/SI   "
                        f"damping {mo.d_damping[n]: .4e} /SI"
                    )
        return 0
    if not args.metric:
        raise ParameterError("give --metric NAME (or --modes)")
    s = sensitivity(m, ps, man, args.metric, names, mode=args.mode)
    if args.quiet:
        pass
    elif args.json:
        emit_json(s.as_json())
    else:
        where = (
            f"over {man.discard_index() * man.dt:g}-{man.duration:g} s"
            if s.metric == "rms_wk_accel"
            else f"sample {s.sample} at t = {s.sample * man.dt:.3f} s"
        )
        print(f"{s.metric} = {s.value:.6g} ({m.name}, {man.name}, {where}; {s.mode} AD)")
        print(f"  {'parameter':<10} {'value':>12} {'d metric/dp':>14} {'elasticity':>11}")
        for n in s.ranked():
            print(f"  {n:<10} {ps[n]:>12.5g} {s.gradient[n]:>14.5e} {s.elasticity[n]:>11.4f}")
    if out is not None:
        from ..plot.sensitivity import tornado_plot

        with out.staging() as folder:
            tornado_plot(s, folder)
        if not args.quiet:
            print(f"wrote {out.paths()[0]}")
    return 0
