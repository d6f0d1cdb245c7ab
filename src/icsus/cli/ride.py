"""``icsus ride``: ISO 8608 road spectra through the model to seat comfort, road holding and travel."""

from __future__ import annotations

import argparse
import math

from ..analysis import ride as _ride
from ..engine import validity
from ..errors import IcsusError
from .common import (
    EXIT_STATUS,
    HelpFormatter,
    add_model_options,
    add_output_options,
    add_param_options,
    add_rider_option,
    emit_json,
    plan_out,
    resolve,
)

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "ride",
        help="ride analysis on an ISO 8608 road: seat comfort (ISO 2631-1), wheel-load DLC, travel",
        description="Ride analysis as engineers do it: the ISO 8608 road displacement PSD "
        "Gd(n) = Gd(n0) (n/n0)^-2 at speed v, Gz(f) = Gd(f/v)/v, through the frequency response of "
        "the model linearized at static equilibrium (the rear wheel sees the front's road "
        "(L1+L2)/v later), integrated over a band. Reports RMS heave acceleration at the centre of "
        "mass, vertical and fore-aft acceleration at the seat (x_seat, z_seat; unweighted, Wk and "
        "Wd weighted), the dynamic load coefficient sigma(R_i)/R_i,static with the Gaussian "
        "probability of wheel lift, and RMS suspension travel, with the ISO 2631-1 vibration total "
        "value a_v of the seat (Wd on x, Wk on z, comfort factors 1) and its Annex C comfort "
        "reading. The wheels are tyred by default and each tyre feels the road averaged over its "
        "contact patch (patch1, patch2 in m; 0 is point contact). A figure that moves by more "
        "than 1 % when the band's upper edge moves to ten times its value is refused, with the "
        "reason (a rigid wheel passes the road's velocity unfiltered). --method time runs the "
        "same quantities from seeded time-domain realizations of the road and adds the VDV, the "
        "crest factor, the MTVV and the fraction of time each wheel load is below zero. "
        "Validity warnings (lift-off, travel past the stroke, large pitch) go to stderr, one line "
        "per kind, and into the JSON 'warnings' list; the exit status stays 0.",
        epilog="examples:\n"
        "  icsus ride --model hybrid --road-class C --speed 20\n"
        "  icsus ride --model conventional --wheels tyred --road-class D --speed 25 --json\n"
        "  icsus ride --model hybrid --method time --seeds 4 --road-class C --speed 20\n"
        "  icsus ride --model conventional --band 0.5:30 --out out/ride\n"
        "  icsus ride --model hybrid --carpet k1=100e3:300e3:5 --carpet c1=5e3:20e3:5 --out out/c\n"
        "--out DIR writes DIR/ride.nc (PSDs, RMS as attributes) and DIR/ride_psd.png; with --carpet "
        "DIR/carpet.nc and DIR/carpet.png.\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    add_model_options(p)
    add_rider_option(p)
    for action in p._actions:  # ride's figures converge with the band on tyres only
        if action.dest == "wheels":
            action.default = _ride.DEFAULT_WHEELS
            action.help = (
                "tyred (default: unsprung masses on tyres, whose ride figures converge with the "
                "band) or rigid wheels as in the thesis"
            )
    add_param_options(p)
    g = p.add_argument_group("road and method")
    g.add_argument(
        "--road-class", default="C", metavar="A..H", help="ISO 8608 road class (default C)"
    )
    g.add_argument("--speed", type=float, default=20.0, help="forward speed in m/s (default 20)")
    g.add_argument(
        "--method",
        choices=("spectral", "time"),
        default="spectral",
        help="spectral (PSD through the FRF, default) or time (seeded random-road runs)",
    )
    g.add_argument(
        "--band",
        default=None,
        metavar="LO:HI",
        help=f"frequency band in Hz (default {_ride.DEFAULT_BAND[0]:g}:{_ride.DEFAULT_BAND[1]:g})",
    )
    g.add_argument(
        "--seeds", type=int, default=3, help="time method: number of road seeds (default 3)"
    )
    g.add_argument(
        "--duration", type=float, default=20.0, help="time method: run length in s (default 20)"
    )
    g.add_argument(
        "--carpet",
        action="append",
        default=[],
        metavar="NAME=LO:HI:N",
        help="carpet plot over two parameters (give it twice), e.g. --carpet k1=100e3:300e3:5 "
        "--carpet c1=5e3:20e3:5: seat Wk RMS against wheel-load DLC (spectral method)",
    )
    add_output_options(p, out=False)
    p.add_argument(
        "--out",
        metavar="DIR",
        default=None,
        help="write ride.nc and ride_psd.png here (with --carpet: carpet.nc and carpet.png)",
    )
    p.set_defaults(func=run)


def parse_band(text: str | None) -> tuple[float, float]:
    """``"LO:HI"`` in Hz -> (lo, hi); None -> the default band."""
    if text is None:
        return _ride.DEFAULT_BAND
    parts = text.split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        lo, hi = float(parts[0]), float(parts[1])
    except ValueError:
        raise IcsusError(f"--band {text!r} must be LO:HI in Hz, e.g. 0.5:80") from None
    return lo, hi


def _fmt(v: float) -> str:
    if math.isnan(v):
        return "refused"
    return "inf" if math.isinf(v) else f"{v:.5g}"


def run(args: argparse.Namespace) -> int:
    band = parse_band(args.band)
    from ..limits import check_speed

    if not math.isfinite(args.speed) or args.speed <= 0:
        raise IcsusError(f"--speed {args.speed:g} must be a positive, finite speed in m/s")
    check_speed(args.speed, "--speed")
    options = {}
    if args.method == "time":
        if not 1 <= args.seeds <= 100:
            raise IcsusError(f"--seeds {args.seeds} must be between 1 and 100")
        if not (math.isfinite(args.duration) and 10.0 <= args.duration <= 600.0):
            raise IcsusError(f"--duration {args.duration:g} must lie in [10, 600] s")
        options = {"seeds": tuple(range(args.seeds)), "duration": args.duration}
    if args.carpet:
        return _carpet(args, band)
    out = plan_out(args, "ride.nc", "ride_psd.png")  # checked before anything is computed
    m, ps = resolve(args)
    res = _ride.ride(m, ps, args.road_class, args.speed, method=args.method, band=band, **options)
    if out is not None:
        from ..analysis.sweep import save_dataset
        from ..plot.ride import plot_ride

        with out.staging() as folder:
            save_dataset(res.to_xarray(), folder / "ride.nc")
            plot_ride(res, folder / "ride_psd.png")
    if args.quiet:
        return 0
    validity.emit(res.warnings)
    summary = res.to_dict()
    summary["params"] = args.params
    if args.json:
        emit_json(summary)
        return 0
    print(
        f"{res.model}, parameters {args.params}: ISO 8608 class {res.road_class} at "
        f"{res.speed:g} m/s, {res.band[0]:g}-{res.band[1]:g} Hz, {res.method} method, "
        f"contact patches {res.patch[0]:g}/{res.patch[1]:g} m"
    )
    rows = dict(_ride.RIDE_QUANTITIES) | {_ride.A_V[0]: _ride.A_V[1:]}
    for k, (unit, meaning) in rows.items():
        err = res.stderr.get(k)
        pm = f" +- {err:.2g}" if err is not None and math.isfinite(err) else ""
        print(f"  {k:<16} {_fmt(res.rms[k]):>11} {unit:<6}{pm}  {meaning}")
    if res.comfort:
        print(f"  comfort (ISO 2631-1 Annex C, a_v): {res.comfort}")
    if res.vdv_seat is not None:
        print(
            f"  {'vdv_seat':<16} {res.vdv_seat:>10.5g} m/s^1.75  Wk-weighted vibration dose value"
        )
    if res.method == "time":
        for name, value, what in (
            ("crest_factor", res.crest_factor, "1       seat Wk peak over RMS (ISO 2631-1 §6.2.1)"),
            ("mtvv", res.mtvv, "m/s^2   seat Wk maximum 1 s running RMS (§6.3.1)"),
        ):
            print(f"  {name:<16} {_fmt(value):>11} {what}")
        for i in ("1", "2"):
            print(f"  wheel {i} load below zero {res.lift_fraction[i]:.3g} of the time")
    for i in ("1", "2"):
        p = res.lift_probability[i]
        shown = "undefined (DLC not reported)" if math.isnan(p) else f"{p:.3g}"
        print(f"  wheel {i} lift probability (Gaussian load) {shown}")
    for label, table in (("infinite", res.infinite), ("refused", res.refused)):
        reasons: dict[str, list[str]] = {}
        for k, why in table.items():
            reasons.setdefault(why, []).append(k)
        for why, names in reasons.items():
            print(f"  {label}: {', '.join(names)}: {why}")
    for note in res.notes:
        print(f"  note: {note}")
    if args.out:
        print(f"  wrote {args.out}/ride.nc and ride_psd.png")
    return 0


def _carpet(args: argparse.Namespace, band: tuple[float, float]) -> int:
    from ..analysis.sweep import parse_vary, save_dataset

    if len(args.carpet) != 2:
        raise IcsusError(
            f"--carpet must be given exactly twice (two parameters), got {len(args.carpet)}"
        )
    if args.method != "spectral":
        raise IcsusError("--carpet uses the spectral method; drop --method time")
    varies = [parse_vary(text, "--carpet") for text in args.carpet]
    for vy in varies:
        if vy.n > 50:
            raise IcsusError(f"--carpet {vy.name}: N = {vy.n} exceeds 50 points per parameter")
    out = plan_out(args, "carpet.nc", "carpet.png")
    m, ps = resolve(args)
    from ..params import check_drive_use, check_model_use, is_shaft_set

    names = [v.name for v in varies]
    title = f"model {m.name} ({m.kinematics}, {m.wheels} wheels)"
    check_model_use(title, m.parameter_names, ps, names, "--carpet", inputs=False)
    check_drive_use("shaft" if is_shaft_set(ps) else "chain", names, "--carpet")
    ds = _ride.ride_carpet([m], ps, varies, args.road_class, args.speed, band=band)
    if out is not None:
        from ..plot.ride import carpet_plot

        with out.staging() as folder:
            save_dataset(ds, folder / "carpet.nc")
            carpet_plot(ds, folder / "carpet.png")
    if args.quiet:
        return 0
    n1, n2 = (v.name for v in varies)
    rows = []
    for x1 in ds[n1].values:
        for x2 in ds[n2].values:
            sel = {"layout": m.name, n1: x1, n2: x2}
            rows.append(
                {n1: float(x1), n2: float(x2)}
                | {k: float(ds[k].sel(sel)) for k in (*_ride.CARPET_QUANTITIES, "dlc_max")}
            )
    if args.json:
        emit_json({"model": m.name, "params": args.params, "carpet": rows, "attrs": dict(ds.attrs)})
        return 0
    print(f"{m.name}: {ds.attrs['title']}, parameters {args.params}")
    print(f"  {n1:>12} {n2:>12} {'seat Wk RMS':>12} {'R1_dlc':>8} {'R2_dlc':>8}")
    for r in rows:
        print(
            f"  {r[n1]:>12.5g} {r[n2]:>12.5g} {r['seat_wk_accel']:>12.4g} "
            f"{r['R1_dlc']:>8.4f} {r['R2_dlc']:>8.4f}"
        )
    if args.out:
        print(f"  wrote {args.out}/carpet.nc and carpet.png")
    return 0
