"""Arguments shared by the batch-analysis subcommands (sensitivity, sweep, gsa)."""

from __future__ import annotations

import argparse

from ..engine.model import Model
from ..inputs.maneuvers import BATCH_MANEUVERS, ROAD_MANEUVERS, Maneuver, maneuver
from ..inputs.metrics import METRICS
from ..params import ParameterSet
from .common import add_model_options, add_param_options, resolve
from .simulate import add_maneuver_options, parse_settings


def add_model_args(p: argparse.ArgumentParser) -> None:
    """--model/--kinematics/--wheels and --params/--set (the shared options of every command),
    then --maneuver/--setting/--duration/--samples/--ramp/--discard."""
    add_model_options(p)
    add_param_options(p)
    g = p.add_argument_group("manoeuvre")
    add_maneuver_options(
        g,
        BATCH_MANEUVERS,
        "as for icsus simulate, e.g. --setting cls=C --setting v=20 (repeatable; road "
        f"manoeuvres: {', '.join(ROAD_MANEUVERS)}); one this command cannot honour is refused",
    )
    g.add_argument("--duration", type=float, default=20.0, help="simulated time, s (default 20)")
    g.add_argument(
        "--samples",
        type=int,
        default=None,
        help="samples of the time grid (default 2001; road manoeuvres one per ms)",
    )
    g.add_argument(
        "--ramp",
        type=float,
        default=None,
        help="braking: the setting ramp, the brake ramp time in s (default 0.25)",
    )
    g.add_argument(
        "--discard",
        type=float,
        default=None,
        metavar="S",
        help="rms_wk_accel: leave out the first S seconds (default road 1 s when longer than "
        "4 s, else 0; bump 0)",
    )


def metric_help() -> str:
    return "one of: " + ", ".join(METRICS)


def load(args: argparse.Namespace) -> tuple[Model, ParameterSet, Maneuver]:
    """The model, parameter set and manoeuvre the arguments name (see ``common.resolve``)."""
    from ..limits import check_count

    if args.samples is not None:
        check_count(args.samples, "--samples", 2, 10**9)
    m, ps = resolve(args)
    man = maneuver(
        args.maneuver,
        duration=args.duration,
        n_samples=args.samples,
        ramp_s=args.ramp,
        settings=parse_settings(getattr(args, "settings", []) or []),
        discard_s=getattr(args, "discard", None),
    )
    return m, ps, man


def check_batch(n_variants: int, man: Maneuver, what: str) -> None:
    """Refuse a batch of ``n_variants`` runs of ``man`` whose memory estimate is over the limit."""
    from ..limits import MAX_VARIANTS, check_count, check_memory, estimate_batch

    check_count(n_variants, what, 1, MAX_VARIANTS)
    check_memory(
        estimate_batch(n_variants, man.n_samples),
        f"{what} of {n_variants} runs x {man.n_samples} samples",
    )
