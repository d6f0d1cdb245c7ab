"""``icsus simulate``: run a manoeuvre on a model; write CSV and plots, print the summary."""

from __future__ import annotations

import argparse
import math

from ..engine import simulate as _sim
from ..engine import validity
from ..errors import ManeuverError
from ..inputs import maneuvers as _man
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

__all__ = ["register", "run", "parse_settings"]

EPILOG = (
    """manoeuvres and their settings (--setting KEY=VALUE, repeatable):
"""
    + "\n".join(
        f"  {name:<14} {cls.summary}\n  {'':<14} settings: {', '.join(cls.setting_names())}"
        for name, cls in sorted(_man.MANEUVERS.items())
    )
    + """

the thesis's Figs 4.2-4.5 (heave and pitch over 10 s and 20 s, constant traction force at t = 0):
  icsus simulate --model thesis-as-printed --maneuver traction-step --duration 10 --stop-on-divergence --out out/thesis-10s
  icsus simulate --model thesis-as-printed --maneuver traction-step --duration 20 --stop-on-divergence --out out/thesis-20s
  icsus simulate --model interconnected --maneuver traction-step --duration 10 --out out/interconnected-10s
  icsus simulate --model interconnected --maneuver traction-step --duration 20 --out out/interconnected-20s
  (thesis-as-printed has no static equilibrium and starts from x0 = 0 as the thesis's Simulink run;
  its equations diverge, so the run ends where a state passes 1e6 SI units)

more examples:
  icsus simulate --model conventional --maneuver braking --duration 3 --json
  icsus simulate --model hybrid --maneuver bump --setting height=0.03 --setting v=15 --duration 2 --out out/bump
  icsus simulate --model interconnected --maneuver road --setting cls=D --setting v=25 --duration 20 --json

--out DIR writes DIR/simulation.csv (column t in s, then one column per quantity as 'name [unit]')
and DIR/heave.png, DIR/pitch.png, DIR/wheel_loads.png.
"""
    + EXIT_STATUS
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "simulate",
        help="simulate a manoeuvre (traction step, braking, bump, road, harmonic)",
        description="Integrate the model (CasADi CVODES by default) from static equilibrium under a "
        "manoeuvre and report final and peak heave y, pitch theta, wheel loads R1, R2 and lift-off.",
        epilog=EPILOG,
        formatter_class=HelpFormatter,
    )
    add_model_options(p)
    add_rider_option(p)
    add_param_options(p)
    g = p.add_argument_group("manoeuvre and integration")
    add_maneuver_options(g, _man.maneuver_names(), "e.g. --setting v=20 (repeatable; see below)")
    g.add_argument(
        "--duration", type=float, default=10.0, metavar="S", help="run length in s (default 10)"
    )
    g.add_argument(
        "--dt", type=float, default=None, metavar="S", help="output spacing in s (default 0.001)"
    )
    g.add_argument(
        "--method",
        default="cvodes",
        choices=_sim.METHODS,
        help="CasADi integrator (default cvodes)",
    )
    g.add_argument("--rtol", type=float, default=1e-8, help="relative tolerance (default 1e-8)")
    g.add_argument("--atol", type=float, default=1e-10, help="absolute tolerance (default 1e-10)")
    g.add_argument(
        "--stop-on-divergence",
        action="store_true",
        help="end the run where a state passes 1e6 SI units instead of failing (exit 1)",
    )
    add_output_options(p, out=False)
    p.add_argument(
        "--out", metavar="DIR", default=None, help="write simulation.csv and the PNG plots here"
    )
    p.set_defaults(func=run)


def add_maneuver_options(group, names, setting_help: str) -> None:
    """``--maneuver NAME`` (one of ``names``) and the repeatable ``--setting KEY=VALUE`` (read by
    :func:`parse_settings`): the manoeuvre options of ``simulate`` and the batch commands."""
    group.add_argument("--maneuver", required=True, metavar="NAME", help=", ".join(names))
    group.add_argument(
        "--setting",
        dest="settings",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help=f"a manoeuvre setting, {setting_help}",
    )


def parse_settings(items: list[str]) -> dict[str, str]:
    """``["v=20", "cls=D"]`` -> ``{"v": "20", "cls": "D"}``; a malformed item is a ManeuverError."""
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ManeuverError(f"--setting {item!r} is not KEY=VALUE")
        out[key] = value.strip()
    return out


def _fmt(x: float | None, unit: str = "") -> str:
    if x is None:
        return "none"
    return f"{x:.6g}{(' ' + unit) if unit else ''}"


OUT_FILES = ("simulation.csv", "heave.png", "pitch.png", "wheel_loads.png")


def run(args: argparse.Namespace) -> int:
    out = plan_out(args, *OUT_FILES)
    man = _man.maneuver(args.maneuver, **parse_settings(args.settings))
    m, ps = resolve(args)
    for name in ("duration", "dt", "rtol", "atol"):
        v = getattr(args, name)
        if v is not None and not math.isfinite(v):
            raise ManeuverError(f"--{name} {v} is not finite")
    res = _sim.simulate(
        m,
        ps,
        man,
        duration=args.duration,
        dt=args.dt,
        method=args.method,
        rtol=args.rtol,
        atol=args.atol,
        on_divergence="stop" if args.stop_on_divergence else "error",
    )
    summary = res.summary()
    summary["params"] = args.params
    if out is not None:
        from ..io.formats import provenance
        from ..plot.simulate import plot_simulation

        record = provenance(
            params=args.params, overrides=args.overrides, maneuver=man, argv=args.argv
        )
        with out.staging() as folder:
            res.to_csv(folder / "simulation.csv", provenance=record)
            plot_simulation(res, folder)
    if args.quiet:
        return 0
    validity.emit(res.warnings)  # one stderr line per kind; the exit status stays 0
    if args.json:
        emit_json(summary)
        return 0
    print(f"{m.name} ({m.variant}), parameters {args.params}")
    print(f"  {res.description}; {summary['duration_s']:g} s, {len(res.t)} samples, {res.method}")
    for n in ("y", "theta", "R1", "R2"):
        s = summary[n]
        print(
            f"  {n:<6} final {_fmt(s['final'], s['unit']):>18}   peak {_fmt(s['peak'], s['unit']):>18} at {s['t_peak']:.4g} s"
        )
    lo = res.lift_off
    print(f"  lift-off: front {_fmt(lo['front'], 's')}, rear {_fmt(lo['rear'], 's')}")
    stops = {k: v for k, v in summary["stop_contact_s"].items() if v is not None}
    if stops:
        reached = ", ".join(f"{k.replace('_', ' ')} {v:.4g} s" for k, v in stops.items())
        print(
            f"  end stops reached: {reached}; peak stop force {summary['peak_stop_force_N']:.6g} N"
        )
    print(f"  minimum wheel load: {summary['min_wheel_load_N']:.6g} N")
    if res.wk_rms is not None:
        print(f"  ISO 2631-1 Wk-weighted RMS heave acceleration: {res.wk_rms:.4g} m/s^2")
    for note in res.notes:
        print(f"  note: {note}")
    if args.out:
        print(f"  wrote {args.out}/simulation.csv, heave.png, pitch.png, wheel_loads.png")
    return 0
