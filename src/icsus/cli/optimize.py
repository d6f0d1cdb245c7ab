"""``icsus optimize``: solve a design problem file with IPOPT and report the KKT check."""

from __future__ import annotations

import argparse

from ..io.formats import dumps_json
from .common import (
    EXIT_STATUS,
    HelpFormatter,
    add_output_options,
    emit_json,
    plan_out,
    write_out_text,
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "optimize",
        help="choose design parameters with IPOPT (CasADi) to minimize peak pitch under constraints",
        description="Read a TOML design problem (model, parameters, design variables with bounds, "
        "objective, manoeuvres, constraints), solve it with IPOPT through CasADi and report the "
        "optimum, the active constraints with their multipliers and the KKT residuals. It says "
        "in one line when the optimum removes an element of the suspension (a spring or "
        "damper rate at zero, e.g. k = 0: the interconnection) and names every design "
        "variable that ends on a bound.",
        epilog="examples:\n  icsus examples copy my_examples    # the shipped design problems\n"
        "  icsus optimize my_examples/optimize_hybrid.toml\n"
        "  icsus optimize my_examples/optimize_hybrid.toml --json --out out/optimum.json\n"
        "--out FILE.json writes the JSON result to FILE.json (--out DIR/: DIR/optimum.json). Exit status 1 also when IPOPT does not "
        "converge.\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    p.add_argument("problem", metavar="PROBLEM.toml", help="design problem file")
    add_output_options(p, out=True, names=("optimum.json",))
    p.add_argument("--verbose", action="store_true", help="show IPOPT's iterations")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..analysis.optimize import load_problem, optimize

    out = plan_out(args, "optimum.json")
    pb = load_problem(args.problem)
    res = optimize(pb, print_level=5 if args.verbose else 0)
    words = {
        "removed_elements": removed_elements(pb, res.design),
        "active_bounds": active_bounds(pb, res),
    }
    record = {**res.__dict__, **words}
    write_out_text(out, dumps_json(record))
    if args.quiet:
        pass
    elif args.json:
        emit_json(record)
    else:
        print(res.summary())
        for line in (*words["removed_elements"], *words["active_bounds"]):
            print(line)
    return 0 if res.success else 1


#: The suspension elements a design can remove by setting its rate to zero, and their words.
_ELEMENTS = {
    "k": "the interconnection spring",
    "c": "the interconnection damper",
    "k1": "the front spring",
    "c1": "the front damper",
    "k2": "the rear spring",
    "c2": "the rear damper",
}


def _zero(pb, design: dict, name: str) -> bool:
    """True when the optimum (or the fixed set) puts ``name`` at zero, to the solver's tolerance."""
    if name in design:
        (d,) = [d for d in pb.design if d.name == name]
        return d.lo <= 0.0 and design[name] <= 1e-6 * max(abs(d.hi), 1.0)
    return name in pb.params and float(pb.params[name]) == 0.0


def removed_elements(pb, design: dict) -> list[str]:
    """One line per element the optimum removes (a design rate at zero), saying which layout
    the optimum then is: "k = 0: the interconnection is removed; the optimum is the
    conventional layout"."""
    layout = pb.model.name
    names = set(pb.model.parameter_names)
    removed = [n for n in _ELEMENTS if n in design and n in names and _zero(pb, design, n)]
    if not removed:
        return []
    out = []
    independent = [n for n in ("k1", "k2") if n in names]
    if "k" in removed:
        rest = {
            "hybrid": "the conventional layout",
            "interconnected": "no suspension spring at all",
        }
        line = "k = 0: the interconnection is removed; the optimum is " + rest.get(
            layout, "without the interconnection"
        )
        if "c" in names and not _zero(pb, design, "c"):
            c = design.get("c", pb.params.get("c"))
            line += f" (its damper c = {c:.4g} N*s/m, kept, still couples the wheels)"
        out.append(line)
    if independent and all(n in removed for n in independent):
        rest = "the interconnected layout" if layout == "hybrid" else "without springs"
        out.append(f"k1 = k2 = 0: the independent springs are removed; the optimum is {rest}")
    both = bool(independent) and all(n in removed for n in independent)
    for n in removed:
        if n == "k" or (n in independent and both):
            continue
        out.append(f"{n} = 0: {_ELEMENTS[n]} is removed")
    return out


def active_bounds(pb, res) -> list[str]:
    """Every design variable on a bound of its range, with its multiplier when IPOPT reports one."""
    mult = {
        a["name"][len("bound of ") :]: a["multiplier"]
        for a in res.active
        if a["name"].startswith("bound of ")
    }
    out = []
    for d in pb.design:
        v = res.design[d.name]
        tol = 1e-6 * (d.hi - d.lo)
        for side, b in (("lower", d.lo), ("upper", d.hi)):
            if abs(v - b) <= tol:
                m = (
                    f" (multiplier {mult[d.name]:.3e})"
                    if d.name in mult
                    else " (multiplier below 1e-6)"
                )
                out.append(f"active bound: {d.name} = {v:.6g} at its {side} bound {b:.6g}{m}")
    if not out:
        out.append("active bounds: none (every design variable is inside its range)")
    return out
