"""``icsus gsa``: global sensitivity (Sobol indices or Morris screening) of a metric, by SALib."""

from __future__ import annotations

import argparse

from ..limits import MAX_VARIANTS, check_count
from .batch_options import add_model_args, check_batch, load, metric_help
from .common import EXIT_STATUS, HelpFormatter, emit_json, plan_out


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "gsa",
        help="Sobol indices (first order, total) or Morris screening of a metric over parameter ranges",
        description="Global sensitivity of one response metric to parameters varied uniformly "
        "over stated ranges, with SALib (Saltelli sampling and Sobol analysis, or Morris "
        "elementary effects), evaluated through the batched sweep engine. --convergence repeats "
        "the Sobol estimate at several base sample sizes to show how the indices settle.",
        epilog="examples:\n"
        "  icsus gsa --model hybrid --maneuver braking --range k1=150e3:250e3 --range k2=350e3:500e3 "
        "--range 'k=40 N/mm:90 N/mm' --metric peak_abs_theta --n 512\n"
        "  icsus gsa --model conventional --maneuver traction-step --duration 5 --samples 501 "
        "--range c1=5e3:15e3 --range c2=10e3:25e3 --metric peak_abs_theta --convergence 128,256,512\n"
        "  icsus gsa --model conventional --maneuver braking --range k1=150e3:250e3 "
        "--range c1=5e3:15e3 --metric min_R2 --method morris --json\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    add_model_args(p)
    p.add_argument(
        "--range",
        action="append",
        required=True,
        metavar="NAME=LO:HI",
        help="a parameter and its uniform range (repeatable; SI values or unit strings)",
    )
    p.add_argument("--metric", required=True, help=metric_help())
    p.add_argument("--method", choices=("sobol", "morris"), default="sobol")
    p.add_argument("--n", type=int, default=512, help="Sobol base sample size, a power of 2")
    p.add_argument("--trajectories", type=int, default=20, help="Morris trajectories")
    p.add_argument(
        "--convergence",
        default=None,
        metavar="N1,N2,...",
        help="Sobol at these base sample sizes (powers of 2) instead of --n",
    )
    p.add_argument("--seed", type=int, default=0, help="sampling and bootstrap seed")
    p.add_argument("--json", action="store_true", help="print the indices as JSON")
    p.add_argument(
        "--out",
        default=None,
        metavar="FILE.json",
        help="also write the indices as JSON: FILE.json, or DIR/ for DIR/gsa.json",
    )
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.set_defaults(func=run)


def _ranges(texts: list[str]) -> dict[str, tuple[float, float]]:
    from ..analysis.sweep import parse_vary
    from ..errors import ParameterError

    out: dict[str, tuple[float, float]] = {}
    for t in texts:
        if t.count("=") != 1 or t.split("=", 1)[1].count(":") != 1:
            raise ParameterError(f"bad --range {t!r}; expected NAME=LO:HI, e.g. k1=150e3:250e3")
        v = parse_vary(t + ":2")
        if v.name in out:
            raise ParameterError(f"--range {v.name} given twice")
        out[v.name] = (v.lo, v.hi)
    return out


def _sizes(text: str) -> list[int]:
    from ..errors import ParameterError

    try:
        ns = [int(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise ParameterError(
            f"bad --convergence {text!r}; expected N1,N2,... (powers of 2)"
        ) from None
    if not ns:
        raise ParameterError("--convergence needs at least one sample size")
    return ns


def _write(out, record: dict) -> None:
    from ..io.formats import dumps_json
    from .common import write_out_text

    write_out_text(out, dumps_json(record))


def run(args: argparse.Namespace) -> int:
    from ..extras import require

    require("gsa")  # before any model work: name the missing extra at once
    from ..analysis import gsa
    from ..engine.statics import equilibrium

    out = plan_out(args, "gsa.json")
    m, ps, man = load(args)
    bounds = _ranges(args.range)
    d = len(bounds)
    if args.method == "morris":
        check_count(args.trajectories, "--trajectories", 2, MAX_VARIANTS)
        check_batch(args.trajectories * (d + 1), man, "--trajectories: Morris screening")
    else:
        ns = _sizes(args.convergence) if args.convergence else [args.n]
        for n in ns:
            check_count(n, "--n" if not args.convergence else "--convergence", 2, MAX_VARIANTS)
        check_batch(max(ns) * (2 * d + 2), man, "--n: Sobol sampling")
    equilibrium(
        m, ps
    )  # the base set must stand: say why (e.g. the residual moment) before sampling
    f = gsa.model_function(m, ps, list(bounds), man, args.metric)
    if args.method == "morris":
        r = gsa.morris(f, bounds, args.trajectories, seed=args.seed)
        _write(out, {"metric": args.metric, "method": "morris", **r.__dict__})
        if args.quiet:
            return 0
        if args.json:
            emit_json({"metric": args.metric, "method": "morris", **r.__dict__})
            return 0
        print(f"Morris screening of {args.metric} ({r.n_evaluations} runs of {m.name})")
        print(f"  {'parameter':<12} {'mu*':>12} {'±95%':>10} {'sigma':>12}")
        for n in sorted(r.names, key=lambda k: -r.mu_star[k]):
            print(f"  {n:<12} {r.mu_star[n]:>12.4g} {r.mu_star_conf[n]:>10.3g} {r.sigma[n]:>12.4g}")
        return 0
    ns = _sizes(args.convergence) if args.convergence else [args.n]
    results = gsa.sobol_convergence(f, bounds, ns, seed=args.seed)
    record = {"metric": args.metric, "method": "sobol", "estimates": [r.__dict__ for r in results]}
    _write(out, record)
    if args.quiet:
        return 0
    if args.json:
        emit_json(record)
        return 0
    last = results[-1]
    print(
        f"Sobol indices of {args.metric} for {m.name} ({last.n_evaluations} runs at N = {last.n_base})"
    )
    print(f"  {'parameter':<12} {'S1':>8} {'±95%':>8} {'ST':>8} {'±95%':>8}")
    for n in sorted(last.names, key=lambda k: -last.ST[k]):
        print(
            f"  {n:<12} {last.S1[n]:>8.4f} {last.S1_conf[n]:>8.4f} {last.ST[n]:>8.4f} {last.ST_conf[n]:>8.4f}"
        )
    if len(results) > 1:
        print("\nconvergence with the base sample size N:")
        print(gsa.convergence_table(results))
    return 0
