"""``icsus modes``: natural frequencies, damping ratios, shapes and nodes at static equilibrium."""

from __future__ import annotations

import argparse
import textwrap

from ..analysis import modes as _modes
from ..analysis.linear import linearize
from ..engine.model import Model
from ..io.formats import dumps_json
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
    write_out_text,
)

__all__ = ["register", "run", "record", "table"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "modes",
        help="modal analysis at static equilibrium: frequencies, damping ratios, shapes, nodes",
        description="Linearize the model at its static equilibrium and report every mode: kind "
        "(oscillatory, overdamped, divergent, or rigid for a zero-stiffness mode), natural "
        "frequency wn = |s|, damping ratio -Re(s)/|s| and damped frequency |Im s| of its "
        "eigenvalue pair s (the convention of control.damp), the undamped natural frequency of the "
        "undamped mode paired with it by mode-shape correlation (MAC), mode shape and the "
        "heave-pitch node (the chassis point with no vertical motion, in m forward of the centre "
        "of mass). --json keys: wn_hz, damping_ratio, damped_frequency_hz, undamped_frequency_hz.",
        epilog="examples:\n  icsus modes --model interconnected\n"
        "  icsus modes --model conventional --params sport --set 'k2=60 N/mm' --json\n"
        "  icsus modes --model hybrid --params my_bike.toml --out out/hybrid-modes.json\n"
        "--out FILE.json writes the JSON record to FILE.json; --out DIR/ writes DIR/modes.json.\n"
        + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    add_model_options(p)
    add_rider_option(p)
    add_param_options(p)
    add_output_options(p, out=True, names=("modes.json",))
    p.set_defaults(func=run)


def record(res: _modes.ModalResult, params_label: str) -> dict:
    """The JSON record printed by ``--json``."""
    out = res.to_dict()
    out["params"] = params_label
    return out


def _fmt_node(node: float | None) -> str:
    return "-" if node is None else f"{node:+.4f}"


def table(res: _modes.ModalResult, model: Model) -> str:
    """Human-readable table of the modes (``model`` gives the coordinates' units)."""
    units = {c: model.unit(c) for c in res.coordinates}
    head = (
        f"{'mode':>4}  {'kind':<11}  {'wn [Hz]':>9}  {'zeta':>7}  {'f_d [Hz]':>9}  "
        f"{'undamped':>9}  {'node [m]':>9}  "
        f"shape ({', '.join(f'{c} [{units[c]}]' for c in res.coordinates)})"
    )
    lines = [head, "-" * len(head)]
    for i, m in enumerate(res.modes, 1):
        shape = ", ".join(f"{m.shape[c]:+.4f}" for c in res.coordinates)
        lines.append(
            f"{i:>4}  {m.kind:<11}  {m.wn_hz:>9.4f}  {m.damping_ratio:>7.4f}  "
            f"{m.damped_frequency_hz:>9.4f}  {m.undamped_frequency_hz:>9.4f}  "
            f"{_fmt_node(m.node_m):>9}  {shape}"
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    out = plan_out(args, "modes.json")
    model, ps = resolve(args)
    res = _modes.modes(model, ps)
    rec = record(res, args.params)
    # the bounded suspension's branch the modes are of (stops open or engaged, the damping)
    rec["linearized_branch"] = linearize(model, ps).branch
    # the suspension's wheel rates at static (icsus.analysis.modes.wheel_rates)
    rates = _modes.wheel_rates(model, ps)
    rec["wheel_rate_front_N_per_m"] = rates["front"]
    rec["wheel_rate_rear_N_per_m"] = rates["rear"]
    write_out_text(out, dumps_json(rec))
    if args.quiet:
        return 0
    if args.json:
        emit_json(rec)
        return 0
    branch = rec["linearized_branch"]
    stops = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in branch.items() if k != "damping")
    print(f"linearized at rest: end stops {stops}; {branch['damping']} damping")
    print(f"modes of {model.name} ({model.variant}), parameters {args.params}")
    print(table(res, model))
    print(
        f"wheel rates at static: front {rates['front']:.6g} N/m, rear {rates['rear']:.6g} N/m "
        "(the chassis and the other wheel held)"
    )
    print(
        "wn = |s|, zeta = -Re(s)/|s|, f_d = |Im s| of the mode's eigenvalue pair s (as control.damp);"
        "\nundamped [Hz]: sqrt(eig(M^-1 K)) of the undamped mode with the best-correlated shape (MAC)"
        "\nnode: chassis point with no vertical motion, m forward of the centre of mass "
        "(negative = behind; '-' = pure heave)"
    )
    print()
    print(textwrap.fill(" ".join(model.doc.split()), width=100))
    return 0
