"""``icsus export mjcf``: a MuJoCo MJCF model of an exact rigid-wheel variant (:mod:`icsus.export.mjcf`)."""

from __future__ import annotations

import argparse

from ..errors import MissingExtraError
from ..export import mjcf
from ..params import linear_idealization
from .common import (
    EXIT_STATUS,
    HelpFormatter,
    add_model_options,
    add_output_options,
    add_param_options,
    emit_json,
    plan_out,
    resolve,
    write_out_text,
)

__all__ = ["register", "run"]


def register(targets: argparse._SubParsersAction) -> None:
    p = targets.add_parser(
        "mjcf",
        help="MuJoCo MJCF model of the exact rigid-wheel variant (independent multibody check)",
        description="Write a MuJoCo MJCF model of a layout with exact kinematics and rigid wheels: "
        "chassis (surge, heave, pitch), hinged near-massless swingarms, bilateral wheel-ground "
        "constraints directly below the axles, the spring-dampers as fixed tendons on the arm "
        "angles with icsus's static preloads, gravity, and actuators Ft2, Fb1, Fb2 (N) that act "
        "on the swingarms at the contact points. The modelling choices are listed in the "
        "icsus.export.mjcf docstring. Without --out the document is printed. When mujoco is installed "
        "the document is first loaded and evaluated once by MuJoCo as a check (its warnings go to "
        "stderr, never to a MUJOCO_LOG.TXT file).",
        epilog="examples:\n  icsus export mjcf --model conventional --out out/conventional.xml\n"
        "  icsus export mjcf --model interconnected --set 'k=50 N/mm' --json\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    add_model_options(p)
    p.set_defaults(kinematics="exact")  # the only variant MJCF describes (rigid wheels)
    add_param_options(p)
    add_output_options(p, out=True)
    p.add_argument(
        "--no-check", action="store_true", help="skip the check that MuJoCo loads the document"
    )
    p.add_argument(
        "--linear-idealization",
        action="store_true",
        help="export the set without its end stops, with symmetric dampers and linear springs "
        "(MJCF has the linear spring-dampers only; a set with them is refused otherwise)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    out = plan_out(args, "model.xml")  # FILE.xml, or a folder that receives model.xml
    model, ps = resolve(args)
    if args.linear_idealization:
        ps = linear_idealization(ps)
    doc = mjcf.mjcf_model(model, ps)
    checked = "not checked (--no-check)"
    if not args.no_check:
        try:
            checked = mjcf.check(doc)  # before writing: a rejected document is never written
        except MissingExtraError:
            checked = "not checked (mujoco not installed: pip install 'icsus[mujoco]')"
    write_out_text(out, doc.xml)
    if args.quiet:
        return 0
    if args.json:
        emit_json(
            {
                "model": model.name,
                "kinematics": model.kinematics,
                "wheels": model.wheels,
                "params": args.params,
                "out": out.paths()[0] if out is not None else None,
                "joints": list(doc.joints),
                "actuators": list(mjcf.ACTUATORS),
                "preloads_N": doc.preloads,
                "static_loads_N": doc.static_loads,
                "alpha0_rad": list(doc.alpha0),
                "mujoco_check": checked,
                **({} if args.out else {"xml": doc.xml}),
            }
        )
    elif out is not None:
        print(f"wrote {out.paths()[0]}: MJCF of {model.name} (exact kinematics, rigid wheels)")
        print(f"  {checked}")
    else:
        print(doc.xml, end="")
    return 0
