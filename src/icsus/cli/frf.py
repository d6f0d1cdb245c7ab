"""``icsus frf``: frequency responses of the model linearized at static equilibrium."""

from __future__ import annotations

import argparse
import csv
import io
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis import linear as _lin
from ..engine import validity
from ..errors import IcsusError, SimulationError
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
        "frf",
        help="frequency responses (road -> heave/pitch/wheel load, force -> pitch)",
        description="Linearize the model at static equilibrium by CasADi AD and print the frequency "
        "response magnitudes: the peak of each output/input pair and its frequency. Road inputs "
        "(zr1, zr2, road) carry their rate zr_dot = s*zr; 'road' drives both wheels from one profile, "
        "the rear delayed by (L1+L2)/v when --v is given. Validity warnings of the linearization "
        "point (a negative static wheel load in a bilateral model, a static pitch beyond the "
        "small-angle bound) go to stderr, one line per kind, and into the JSON 'warnings' list.",
        epilog="examples:\n"
        "  icsus frf --model conventional --input road --output y --output theta --output R1 --v 20\n"
        "  icsus frf --model interconnected --input Ft2 --input Fb1 --output theta --fmin 0.2 --out out/frf\n"
        "--out DIR writes DIR/frf.csv (f [Hz], then |H| and phase per pair) and DIR/bode.png.\n"
        + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    add_model_options(p)
    add_rider_option(p)
    add_param_options(p)
    g = p.add_argument_group("frequency response")
    g.add_argument(
        "--input",
        dest="inputs",
        action="append",
        default=[],
        metavar="NAME",
        help="input: road, zr1, zr2, Ft2, Fb1, Fb2 (repeatable; default road)",
    )
    g.add_argument(
        "--output",
        dest="outputs",
        action="append",
        default=[],
        metavar="NAME",
        help="output: y, theta, R1, R2, ... (repeatable; default y, theta, R1, R2)",
    )
    g.add_argument("--fmin", type=float, default=0.1, help="lowest frequency in Hz (default 0.1)")
    g.add_argument("--fmax", type=float, default=20.0, help="highest frequency in Hz (default 20)")
    g.add_argument(
        "--n", type=int, default=400, help="number of log-spaced frequencies (default 400)"
    )
    g.add_argument("--v", type=float, default=None, help="speed in m/s for the rear road delay")
    add_output_options(p, out=False)
    p.add_argument("--out", metavar="DIR", default=None, help="write frf.csv and bode.png here")
    p.set_defaults(func=run)


def _write_csv(path: Path, res: _lin.FRF, args: argparse.Namespace) -> None:
    from ..io import atomic_write_text
    from ..io.formats import csv_header, provenance

    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    pairs = [(o, n) for o in res.outputs for n in res.inputs]
    record = {
        "model": res.model,
        **provenance(params=args.params, overrides=args.overrides, argv=args.argv),
    }
    units = {"f": "Hz"}
    for o, n in pairs:
        units.update({f"|{o}/{n}|": res.units[(o, n)], f"phase {o}/{n}": "deg"})
    buf.write(csv_header(record, units))
    w.writerow(
        ["f [Hz]"]
        + [
            h
            for o, n in pairs
            for h in (f"|{o}/{n}| [{res.units[(o, n)]}]", f"phase {o}/{n} [deg]")
        ]
    )
    for k, f in enumerate(res.f):
        row = [repr(float(f))]
        for o, n in pairs:
            h = res(o, n)[k]
            row += [repr(float(abs(h))), repr(float(np.degrees(np.angle(h))))]
        w.writerow(row)
    atomic_write_text(path, buf.getvalue())


def run(args: argparse.Namespace) -> int:
    out = plan_out(args, "frf.csv", "bode.png")
    _check_band(args)
    m, ps = resolve(args)
    inputs = args.inputs or ["road"]
    outputs = args.outputs or ["y", "theta", "R1", "R2"]
    with np.errstate(all="ignore"):
        f = np.geomspace(args.fmin, args.fmax, args.n)
    if not (np.all(np.isfinite(f)) and np.all(np.diff(f) > 0)):
        raise IcsusError(
            f"--fmin {args.fmin:g} .. --fmax {args.fmax:g} with --n {args.n} is a degenerate band "
            "(the frequencies are not distinct); widen it or lower --n"
        )
    if args.v is not None and not (math.isfinite(args.v) and 0 <= args.v <= 1000):
        raise IcsusError(f"--v {args.v} must be a speed between 0 and 1000 m/s")
    ss = _lin.linearize(m, ps)
    warnings = validity.check_operating_point(m, ps, ss)
    res = _lin.frf(ss, ps, inputs, outputs, f, v=args.v)
    if not all(np.all(np.isfinite(res(o, n))) for o in res.outputs for n in res.inputs):
        raise SimulationError("the frequency response is not finite on this band")
    peaks = _peaks(res, f)
    if out is not None:
        from ..plot.linear import bode_plot

        with out.staging() as folder:
            _write_csv(folder / "frf.csv", res, args)
            bode_plot(
                res,
                folder / "bode.png",
                title=f"{m.name}: frequency response (parameters {args.params})",
            )
    if args.quiet:
        return 0
    validity.emit(warnings)
    if args.json:
        emit_json(
            {
                "model": m.name,
                "params": args.params,
                "v": args.v,
                "peaks": peaks,
                "linearized_branch": ss.branch,
                "warnings": validity.as_json(warnings),
            }
        )
        return 0
    _print_peaks(m, args, peaks)
    if args.out:
        print(f"  wrote {args.out}/frf.csv and bode.png")
    return 0


def _check_band(args: argparse.Namespace) -> None:
    """Raise :class:`IcsusError` when ``--fmin``, ``--fmax`` or ``--n`` is not usable."""
    for name in ("fmin", "fmax"):
        v = getattr(args, name)
        if not math.isfinite(v) or v <= 0:
            raise IcsusError(f"--{name} {v} must be a positive, finite frequency in Hz")
    if args.fmax <= args.fmin:
        raise IcsusError(f"--fmax {args.fmax} must exceed --fmin {args.fmin}")
    if args.n < 2 or args.n > 100000:
        raise IcsusError(f"--n {args.n} must be between 2 and 100000")


def _peaks(res: Any, f: np.ndarray) -> list[dict[str, Any]]:
    """Each output/input pair's peak magnitude and its frequency, and the band edges' magnitudes."""
    peaks = []
    for o in res.outputs:
        for n in res.inputs:
            mag = np.abs(res(o, n))
            k = int(np.argmax(mag))
            peaks.append(
                {
                    "output": o,
                    "input": n,
                    "unit": res.units[(o, n)],
                    "peak": float(mag[k]),
                    "f_peak_hz": float(f[k]),
                    "at_fmin": float(mag[0]),
                    "at_fmax": float(mag[-1]),
                }
            )
    return peaks


def _print_peaks(m: Any, args: argparse.Namespace, peaks: list[dict[str, Any]]) -> None:
    """Print the table of the peaks (the text output of ``icsus frf``)."""
    print(
        f"{m.name} ({m.variant}), parameters {args.params}, "
        f"{args.fmin:g}-{args.fmax:g} Hz" + (f", v = {args.v:g} m/s" if args.v else "")
    )
    print(
        f"  {'output/input':<16} {'peak |H|':>12} {'at f [Hz]':>10}  {'|H|(fmin)':>11} {'|H|(fmax)':>11}  unit"
    )
    for r in peaks:
        print(
            f"  {r['output'] + '/' + r['input']:<16} {r['peak']:>12.5g} {r['f_peak_hz']:>10.4g}  "
            f"{r['at_fmin']:>11.5g} {r['at_fmax']:>11.5g}  {r['unit']}"
        )
