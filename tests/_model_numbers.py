"""The generated models' numbers at seeded random points, kept as test data across refactors.

``tests/data/model_numbers.json`` holds, for every generated model and for ``drive.py``, the
arguments (states, inputs, parameters by name) of a few seeded points and what ``ode``,
``outputs`` and ``statics`` (and the thesis readings' ``ode_*``) returned there before the derivation was moved onto
:mod:`derivation.components`. ``tests/test_model_numbers.py`` evaluates today's generated
functions at the same points. Regenerate the data only when a model's numbers are meant to
change: ``python -m tests._model_numbers OUT.json`` (from the repository root).
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "model_numbers.json"
POINTS = 4


def load_module(path: Path):
    """A generated module imported from its file (not through the installed package)."""
    spec = importlib.util.spec_from_file_location(f"_numbers_{path.stem}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _chain(rng: np.random.Generator) -> dict[str, float]:
    radius = lambda n: 0.015875 / (2 * np.sin(np.pi / n))  # noqa: E731
    return {
        "xs2": rng.uniform(0.02, 0.12),
        "zs2": rng.uniform(-0.03, 0.05),
        "rs1": radius(int(rng.integers(14, 19))),
        "rs2": radius(int(rng.integers(38, 49))),
    }


def point(names: tuple[str, ...], rng: np.random.Generator) -> dict[str, float]:
    """Plausible values for parameter names (geometry consistent for the exact models)."""
    v = {
        "m": rng.uniform(180, 300),
        "I": rng.uniform(30, 60),
        "g": 9.81,
        "L1": rng.uniform(0.6, 0.8),
        "L2": rng.uniform(0.6, 0.8),
        "H": rng.uniform(0.5, 0.65),
        "l1": rng.uniform(0.35, 0.55),
        "l2": rng.uniform(0.45, 0.6),
        "alpha1": rng.uniform(0.05, 0.35),
        "alpha2": rng.uniform(0.05, 0.35),
        "d1": rng.uniform(0.1, 0.2),
        "d2": rng.uniform(0.1, 0.2),
        "h1": rng.uniform(0.3, 0.5),
        "h2": rng.uniform(0.3, 0.5),
        "k": rng.uniform(2e4, 6e4),
        "c": rng.uniform(5e2, 3e3),
        "k1": rng.uniform(2e4, 6e4),
        "c1": rng.uniform(5e2, 3e3),
        "k2": rng.uniform(2e4, 6e4),
        "c2": rng.uniform(5e2, 3e3),
        "m1": rng.uniform(8, 20),
        "m2": rng.uniform(10, 25),
        "kt1": rng.uniform(1.5e5, 2.5e5),
        "kt2": rng.uniform(1.5e5, 2.5e5),
        "ct1": rng.uniform(50, 300),
        "ct2": rng.uniform(50, 300),
        "rho1": rng.uniform(0.28, 0.33),
        "rho2": rng.uniform(0.28, 0.33),
    }
    v["r1"] = v["l1"] * np.cos(v["alpha1"]) * rng.uniform(0.8, 1.2)
    v["r2"] = v["l2"] * np.cos(v["alpha2"]) * rng.uniform(0.8, 1.2)
    for i, sgn in ((1, 1), (2, -1)):
        l, a, rho = v[f"l{i}"], v[f"alpha{i}"], v[f"rho{i}"]
        v[f"zp{i}"] = rho + l * np.sin(a) - v["H"]
        v[f"xp{i}"] = sgn * (v[f"L{i}"] - l * np.cos(a))
    v |= _chain(rng)
    missing = sorted(set(names) - set(v))
    if missing:
        raise KeyError(f"no plausible value for parameters {missing}")
    return {n: float(v[n]) for n in names}


def _evaluate(mod, args: dict[str, list[float]]) -> dict[str, list[float]]:
    x, u, p = args["x"], args["u"], args["p"]
    return {
        "ode": np.array(mod.ode()(x, u, p)).ravel().tolist(),
        "outputs": np.array(mod.outputs()(x, u, p)).ravel().tolist(),
        "statics": np.array(mod.statics()(p)).ravel().tolist(),
    }


def snapshot(generated: Path) -> dict:
    """Arguments and values of every model module in ``generated`` at seeded points."""
    catalogue = load_module(generated / "__init__.py").CATALOGUE
    out: dict = {"models": {}, "drive": {}}
    for key, modname in sorted(catalogue.items()):
        mod = load_module(generated / f"{modname}.py")
        rng = np.random.default_rng(20261221)
        rows = []
        for _ in range(POINTS):
            p = point(mod.PARAMETER_NAMES, rng)
            args = {
                "x": rng.normal(scale=0.02, size=len(mod.STATE_NAMES)).tolist(),
                "u": [
                    float(rng.normal(scale=500.0 if n.startswith("F") else 0.01))
                    for n in mod.INPUT_NAMES
                ],
                "p": [p[n] for n in mod.PARAMETER_NAMES],
            }
            rows.append({"args": args, "values": _evaluate(mod, args)})
        out["models"]["/".join(key)] = {
            "module": modname,
            "names": {
                "x": list(mod.STATE_NAMES),
                "u": list(mod.INPUT_NAMES),
                "p": list(mod.PARAMETER_NAMES),
                "outputs": list(mod.OUTPUT_NAMES),
                "statics": list(mod.STATICS_NAMES),
            },
            "points": rows,
        }
    drive = load_module(generated / "drive.py")
    rng = np.random.default_rng(20261221)
    for name, params in sorted(drive.PARAMETER_NAMES.items()):
        rows = []
        for _ in range(POINTS):
            p = point(params, rng)
            rows.append({"p": p, "value": float(getattr(drive, name)()([p[n] for n in params]))})
        out["drive"][name] = rows
    readings = load_module(generated / "thesis_readings.py")
    rng = np.random.default_rng(20261221)
    out["readings"] = {}
    for name, _desc in readings.READINGS:
        fn = getattr(readings, "ode_" + name.replace("-", "_"))()
        rows = []
        for _ in range(POINTS):
            p = point(readings.PARAMETER_NAMES, rng)
            args = {
                "x": rng.normal(scale=0.02, size=len(readings.STATE_NAMES)).tolist(),
                "u": [float(rng.normal(scale=500.0))],
                "p": [p[n] for n in readings.PARAMETER_NAMES],
            }
            rows.append({"args": args, "xdot": np.array(fn(*args.values())).ravel().tolist()})
        out["readings"][name] = rows
    return out


if __name__ == "__main__":  # python -m tests._model_numbers [OUT.json [GENERATED_DIR]]
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else DATA
    tree = Path(sys.argv[2]) if len(sys.argv) > 2 else ROOT / "generated"
    target.write_text(json.dumps(snapshot(tree), indent=1, sort_keys=True) + "\n")
    print(f"wrote {target}")
