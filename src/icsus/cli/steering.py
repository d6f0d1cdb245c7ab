"""``icsus steering``: the hub-centre steering linkage of thesis §6: ratio, bump steer, trail, caster."""

from __future__ import annotations

import argparse
import math

from ..analysis import steering as _st
from ..io.formats import dumps_json
from .common import (
    EXIT_STATUS,
    HelpFormatter,
    add_output_options,
    add_param_options,
    emit_json,
    plan_out,
)

__all__ = ["register", "run", "table", "OUT_FILES"]

#: What ``--out DIR`` receives (the output convention: a folder with fixed names).
OUT_FILES = ("steering.nc", "steering.json", "steering_linkage.png", "steering_delta.png")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``steering`` command and its options to ``sub``.

    Long because it is a table: the command's help text, then its argparse options one entry
    each; cut in two, one command's options would be read in two places.
    """
    p = sub.add_parser(
        "steering",
        help="hub-centre steering linkage (thesis §6): ratio, bump steer, trail, caster; --optimize",
        description="Solve the steering linkage's loop closure exactly (Newton, emitted CasADi "
        "functions) over the suspension travel range and the steer range (between the handlebar "
        "stops, where the wheel reaches the set's steer_lock each side at static ride height), "
        "and report the mobility (degrees of freedom from the rank of the constraint Jacobian, "
        "and the Kutzbach-Gruebler count), the length mismatch of an over-constraining rod, the "
        "steering ratio d(delta)/d(phi_h), bump steer (deg of wheel steer per 10 mm of wheel "
        "travel) over travel x steer, mechanical trail and kingpin caster. The geometry is the "
        "parameter set's [steering] table. --optimize moves attachment points (IPOPT) to "
        "minimize the peak bump steer over the whole travel x steer grid, subject to mobility, "
        "the steering ratio, a caster and trail variation bound and the packaging box.",
        epilog="examples:\n  icsus steering\n  icsus steering --layout four-rod --json\n"
        "  icsus steering --set 'kp_caster=25 deg' --out out/steering\n"
        "  icsus steering --optimize --box 0.05\n"
        "with --optimize the record (and --out) describe the optimum, with the start's figures "
        "under 'start' and the optimizer's under 'optimize'.\n"
        "--out DIR writes DIR/steering.nc (netCDF curves), steering.json, steering_linkage.png (3D view "
        "at three travel positions) and steering_delta.png (delta against travel).\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    add_param_options(p)
    p.add_argument(
        "--layout",
        choices=_st.LAYOUTS,
        default=None,
        help="linkage topology (default: the table's)",
    )
    p.add_argument(
        "--steer-lock",
        type=float,
        default=None,
        metavar="DEG",
        help="wheel steer lock each side at static ride height, deg (default: the set's steer_lock)",
    )
    p.add_argument("--optimize", action="store_true", help="minimize peak bump steer with IPOPT")
    p.add_argument(
        "--box",
        type=float,
        default=0.08,
        metavar="M",
        help="packaging box half-width per free coordinate, m (default 0.08)",
    )
    p.add_argument(
        "--ratio",
        type=float,
        default=None,
        help="target steering ratio (default: the start geometry's)",
    )
    p.add_argument(
        "--ratio-band",
        type=float,
        default=_st.RATIO_BAND,
        metavar="FRACTION",
        help=f"--optimize: steering ratio over travel x steer within +-FRACTION of the target "
        f"(default {_st.RATIO_BAND:g})",
    )
    p.add_argument(
        "--caster-bound",
        type=float,
        default=_st.CASTER_BOUND_DEG,
        metavar="DEG",
        help=f"--optimize: largest caster variation over the travel (default {_st.CASTER_BOUND_DEG:g})",
    )
    p.add_argument(
        "--trail-bound",
        type=float,
        default=_st.TRAIL_BOUND_M,
        metavar="M",
        help=f"--optimize: largest trail variation over the travel, m (default {_st.TRAIL_BOUND_M:g})",
    )
    p.add_argument(
        "--free",
        default=None,
        metavar="NAMES",
        help=f"comma-separated coordinates to optimize (default {','.join(_st.FREE_POINTS)})",
    )
    add_output_options(p, out=True)
    p.set_defaults(func=run)


def table(rec: dict) -> str:
    """Human summary of a ``SteeringResult.record()``."""
    c = rec["curves"]
    grid = rec["mobility_grid"]
    lines = [
        f"steering linkage {rec['layout']}: loop-closure residual {rec['loop_closure_residual']:.2e} m",
        f"  mobility {rec['mobility']} (static {rec['mobility_static']}, over the grid "
        f"{grid[0]}..{grid[1]}; Kutzbach-Gruebler {rec['gruebler']}): "
        + ("steers and rides" if rec["mobility"] >= 2 else "LOCKS"),
    ]
    lk = rec["lock_up"]
    if lk:
        lines.append(
            f"  lock-up: rod {lk['rod']!r} would have to change length by "
            f"{lk['rod_length_mismatch_m'] * 1e3:+.2f} mm (handlebar {lk['phi_h_deg']:+.1f} deg, "
            f"travel {lk['travel_mm']:+.1f} mm): with rigid rods the steering locks the suspension"
        )
    lines += [
        f"  rod length mismatch, largest: {rec['rod_length_mismatch_max_m'] * 1e3:.3f} mm",
        f"  static, straight ahead: ratio {rec['steering_ratio']:.4f}, bump steer "
        f"{rec['bump_steer_deg_per_10mm']:+.4f} deg/10 mm, trail {rec['trail_m'] * 1e3:.1f} mm, "
        f"caster {rec['caster_deg']:.2f} deg",
        f"  steer lock {rec['steer_lock_deg']:.1f} deg each side (handlebar "
        f"{rec['handlebar_lock_deg'][0]:+.2f}..{rec['handlebar_lock_deg'][1]:+.2f} deg); ratio "
        f"over travel x steer {rec['steering_ratio_range'][0]:.3f}..{rec['steering_ratio_range'][1]:.3f}",
        f"  peak bump steer over travel x steer: {rec['bump_steer_peak_deg_per_10mm']:.4f} deg/10 mm "
        f"(handlebar {rec['bump_steer_peak_at']['phi_h_deg']:+.1f} deg, travel "
        f"{rec['bump_steer_peak_at']['travel_mm']:+.1f} mm); straight ahead "
        f"{rec['bump_steer_peak_straight_ahead_deg_per_10mm']:.4f}",
        f"  over the travel, straight ahead: caster varies by {rec['caster_range_deg']:.3f} deg, "
        f"trail by {rec['trail_range_m'] * 1e3:.2f} mm",
        "  smallest transmission angle: "
        + ", ".join(f"{k} {v:.1f} deg" for k, v in rec["transmission_min_deg"].items())
        + f" (limit {_st.MIN_TRANSMISSION_DEG:g} deg)",
        "  tie-rod force per N*m of handlebar torque (tension +; a pair shares it): "
        + ", ".join(f"{k} {v:+.2f} N" for k, v in rec["tie_rod_force_N_per_Nm"].items()),
        f"  {'travel [mm]':>11}  {'delta [deg]':>11}  {'bump [deg/10mm]':>15}  {'trail [mm]':>10}  {'caster [deg]':>12}",
    ]
    for s, d, b, t, k in zip(
        c["travel_m"],
        c["delta_vs_travel_deg"],
        c["bump_steer_vs_travel_deg_per_10mm"],
        c["trail_vs_travel_m"],
        c["caster_vs_travel_deg"],
        strict=False,
    ):
        lines.append(
            f"  {s * 1e3:>11.1f}  {d:>11.4f}  {_f(b, 15, '+.4f')}  {t * 1e3:>10.2f}  {k:>12.3f}"
        )
    lines.append(
        f"  {'phi_h [deg]':>11}  {'delta [deg]':>11}  {'ratio':>15}  {'trail [mm]':>10}  {'caster [deg]':>12}"
    )
    for f_, d, r, t, k in zip(
        c["phi_h_deg"],
        c["delta_vs_phi_h_deg"],
        c["steering_ratio_vs_phi_h"],
        c["trail_vs_phi_h_m"],
        c["caster_vs_phi_h_deg"],
        strict=False,
    ):
        lines.append(f"  {f_:>11.1f}  {d:>11.4f}  {_f(r, 15, '.4f')}  {t * 1e3:>10.2f}  {k:>12.3f}")
    return "\n".join(lines)


def _f(v, width: int, fmt: str) -> str:
    return f"{'locked':>{width}}" if v is None else format(v, fmt).rjust(width)


def run(args: argparse.Namespace) -> int:
    from ..errors import ParameterError

    lock = None
    if args.steer_lock is not None:
        if not (math.isfinite(args.steer_lock) and 0 < args.steer_lock < 90):
            raise ParameterError(f"--steer-lock {args.steer_lock}: must be between 0 and 90 deg")
        lock = math.radians(args.steer_lock)
    if not (args.box > 0 and math.isfinite(args.box)):
        raise ParameterError(f"--box {args.box}: must be a positive length in m")
    out = plan_out(args, *OUT_FILES)  # checked before anything is computed
    geom = _st.load_geometry(args.params, args.overrides, layout=args.layout)
    if lock is not None:
        geom = geom.with_values(steer_lock=lock)
    if args.optimize:
        free = [n.strip() for n in args.free.split(",")] if args.free else None
        opt = _st.optimize_bump_steer(
            geom,
            free=free,
            box=args.box,
            ratio_target=args.ratio,
            ratio_band=args.ratio_band,
            caster_bound=math.radians(args.caster_bound),
            trail_bound=args.trail_bound,
        )
        # the record and the files describe the optimum; the start's figures come along
        res = opt.result
        start = _st.analyse(geom).record()
        rec = res.record()
        rec["start"] = {k: v for k, v in start.items() if k not in ("curves", "sources", "taylor")}
        rec["optimize"] = opt.record()
        rec["active_bounds"] = opt.record()["active_bounds"]
        text = "optimum " + table(rec) + "\n" + opt.summary()
    else:
        res = _st.analyse(geom)
        rec = res.record()
        text = table(rec)
    if out is not None:
        from ..analysis.sweep import save_dataset
        from ..plot.steering import plot_curves, plot_linkage

        nc, js, linkage, delta = OUT_FILES
        with out.staging() as folder:
            save_dataset(res.to_xarray(), folder / nc)
            (folder / js).write_text(dumps_json(rec), encoding="utf-8")
            plot_linkage(res, folder / linkage)
            plot_curves(res, folder / delta)
    if args.json:
        emit_json(rec)
    elif not args.quiet:
        print(text)
    return 0
