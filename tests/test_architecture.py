"""The package's architecture as a test: layers, import direction, private names, function size.

The layer map below is the one place the architecture is written down (ARCHITECTURE.md explains
it): every module of ``src/icsus`` has a layer and the subpackage it lives in (checked: a module
outside its subpackage fails, so the layout cannot drift back to flat modules). A module may
import modules of its own layer or of lower layers only; ``generated/`` (``icsus_generated``) is
read by the model layer and the documented exceptions; nothing imports sympy or ``derivation``
at run time except where documented here; no module imports another module's private
(``_underscore``) names or a private module. The checkers take a source root, so each is shown
failing on a synthetic package planted in ``tmp_path``.
"""

from __future__ import annotations

import ast
import functools
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "icsus"

#: Layers from the bottom: a module imports its own layer and the ones before it.
LAYERS = ("core", "inputs", "engine", "analysis", "plot", "interface")

#: module (dotted path inside the package) -> (layer, subpackage it lives in; "" for the package
#: root). A subpackage's own entry covers the modules in it that have none (``cli.sweep``).
LAYER_MAP: dict[str, tuple[str, str]] = {
    # core: errors, limits and the output layer every other layer writes through
    "errors": ("core", ""),
    "interrupt": ("core", ""),  # the Ctrl-C policy, installed before anything heavy is imported
    "limits": ("core", ""),
    "quantity": ("core", ""),
    "extras": ("core", ""),
    "io": ("core", "io"),  # the package io/ is the output layer itself (io/__init__.py)
    # inputs: what a run is asked (parameters, manoeuvres, road, the metrics it reports)
    "params": ("inputs", "params"),  # the parameter sets (params/__init__.py)
    "inputs": ("inputs", "inputs"),
    "params.formula": (
        "inputs",
        "params",
    ),  # derived values as formulas ([derived]), an ast whitelist
    "inputs.road": ("inputs", "inputs"),
    "inputs.maneuvers": ("inputs", "inputs"),
    "inputs.metrics": ("inputs", "inputs"),
    "inputs.comfort": ("inputs", "inputs"),
    "io.formats": ("inputs", "io"),
    # engine: the generated models and the one trajectory builder
    "engine": ("engine", "engine"),
    "engine.model": ("engine", "engine"),
    "engine.numeric": ("engine", "engine"),
    "engine.statics": ("engine", "engine"),
    "engine.trajectory": ("engine", "engine"),
    "engine.simulate": ("engine", "engine"),
    "engine.compiled": ("engine", "engine"),
    "engine.compiled_sweep": ("engine", "engine"),
    "engine.verification": ("engine", "engine"),
    # the one definition of the validity warnings and the bounded suspension's run figures:
    # every run reports them (simulate), so they sit with the engine, below the analyses
    "engine.validity": ("engine", "engine"),
    "engine.bounded": ("engine", "engine"),
    "engine.monoshock": (
        "engine",
        "engine",
    ),  # the rear linkage's curves and checks (numeric calls it)
    # analysis: one module per analysis
    "analysis": ("analysis", "analysis"),
    "analysis.linear": ("analysis", "analysis"),
    "analysis.modes": ("analysis", "analysis"),
    "analysis.sensitivity": ("analysis", "analysis"),
    "analysis.sweep": ("analysis", "analysis"),
    "analysis.optimize": ("analysis", "analysis"),
    "analysis.gsa": ("analysis", "analysis"),
    "analysis.distributed": ("analysis", "analysis"),
    "analysis.ride": ("analysis", "analysis"),
    "analysis.verdict": (
        "analysis",
        "analysis",
    ),  # the layouts of one set compared (compare, report)
    "analysis.steering": ("analysis", "analysis"),
    "analysis.checkup": ("analysis", "analysis"),
    "analysis.thesis_figures": ("analysis", "analysis"),
    "export": ("analysis", "export"),
    "export.mjcf": ("analysis", "export"),
    # plot: every figure, above what it draws (the engine and the analyses compute, only plot
    # draws: nothing below imports it, and matplotlib is imported here only)
    "plot": ("plot", "plot"),
    "plot.plotting": ("plot", "plot"),  # the one style and the atomic PNG
    "plot.sideview": ("plot", "plot"),
    "plot.simulate": ("plot", "plot"),
    "plot.linear": ("plot", "plot"),
    "plot.ride": ("plot", "plot"),
    "plot.sensitivity": ("plot", "plot"),
    "plot.steering": ("plot", "plot"),
    "plot.explore": ("plot", "plot"),  # the explorer's SVG figures
    # interface: the report, the command line, the package's re-exports, the explorer, bench
    "": ("interface", ""),
    "__main__": ("interface", ""),
    "report.demo": ("interface", "report"),
    "report": ("interface", "report"),
    "cli": ("interface", "cli"),
    "explore": ("interface", ""),  # the explorer: ipywidgets over the analyses and their figures
    # make bench times every layer, up to the explorer's slider update (in analysis/ by name)
    "analysis.bench": ("interface", "analysis"),
}

#: Modules that read the generated package, and why.
GENERATED_READERS = {
    "engine.model": "loads the generated models",
    "params": "reads the generated parameter table (the one symbol table)",
    "engine.verification": "reads the generated verification records",
    "analysis.checkup": "reads the chain drive's citation from the generated drive module",
}

#: Modules that import sympy or the derivation at run time, and why.
SYMBOLIC_AT_RUN_TIME = {
    "analysis.bench": "the naive route of `make bench` (lambdify of the derived equations) is its baseline",
    "engine.verification": "`icsus verify --rederive` derives again to compare; optional, imported late",
}

#: Functions over :data:`MAX_LINES` lines, and why (a docstring saying why is the other way).
MAX_LINES = 80
#: Empty: the long functions left (an argparse table, a test's independent reference) say why.
LONG_FUNCTIONS: dict[str, str] = {}


@dataclass(frozen=True)
class Import:
    """One import of a module: the module it names (resolved) and the names it takes."""

    module: str
    names: tuple[str, ...]
    line: int


def modules(src: Path, package: str) -> dict[str, Path]:
    """``{dotted name relative to the package ("" for the package): file}``."""
    out = {}
    for f in sorted((src / package).rglob("*.py")):
        parts = list(f.relative_to(src / package).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = f
    return out


def _absolute(name: str, package: str) -> str:
    return package if not name else f"{package}.{name}"


def _parse(path: Path) -> ast.Module:
    return _parse_text(path.read_text(encoding="utf-8"))


@functools.cache
def _parse_text(text: str) -> ast.Module:
    return ast.parse(text)


def imports(src: Path, package: str, name: str, path: Path, known=None) -> list[Import]:
    """Every import in the module (top level and inside functions), resolved to absolute names;
    ``from . import x`` names the submodule ``x`` when there is one."""
    if known is None:
        known = {_absolute(m, package) for m in modules(src, package)}
    here = _absolute(name, package).split(".")
    pkg = here if path.name == "__init__.py" else here[:-1]
    out = []
    for node in ast.walk(_parse(path)):
        if isinstance(node, ast.Import):
            out += [Import(a.name, (), node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(pkg[: len(pkg) - node.level + 1] + ([base] if base else []))
            for a in node.names:
                sub = f"{base}.{a.name}"
                if sub in known:
                    out.append(Import(sub, (), node.lineno))
                else:
                    out.append(Import(base, (a.name,), node.lineno))
    return out


def layer_of(name: str, layer_map: dict[str, tuple[str, str]]) -> str | None:
    """The layer of a module: its own entry, else its package's (``cli.sweep`` -> ``cli``)."""
    parts = name.split(".")
    for k in range(len(parts), -1, -1):
        key = ".".join(parts[:k])
        if key in layer_map and (k or not name):
            return layer_map[key][0]
    return None


def direction_violations(
    src: Path, package: str, layer_map: dict[str, tuple[str, str]], layers=LAYERS
) -> list[str]:
    """Imports from a lower layer into a higher one, and modules missing from the map."""
    bad = []
    mods = modules(src, package)
    known = {_absolute(m, package) for m in mods}
    for name, path in mods.items():
        mine = layer_of(name, layer_map)
        if mine is None:
            bad.append(f"{name or package}: not in the layer map")
            continue
        for imp in imports(src, package, name, path, known):
            if imp.module != package and not imp.module.startswith(package + "."):
                continue
            other = imp.module[len(package) + 1 :]
            theirs = layer_of(other, layer_map)
            if theirs is not None and layers.index(theirs) > layers.index(mine):
                bad.append(
                    f"{name or package} ({mine}) imports {other or package} ({theirs}), line {imp.line}"
                )
    return bad


def entry_of(
    name: str, layer_map: dict[str, tuple[str, str]]
) -> tuple[str, tuple[str, str]] | None:
    """The map entry that covers a module: its own, else its package's (as :func:`layer_of`)."""
    parts = name.split(".")
    for k in range(len(parts), -1, -1):
        key = ".".join(parts[:k])
        if key in layer_map and (k or not name):
            return key, layer_map[key]
    return None


def layout_violations(src: Path, package: str, layer_map: dict[str, tuple[str, str]]) -> list[str]:
    """Modules that do not live in the subpackage their map entry gives (and map entries that
    name a module outside it): ``engine.model`` must be in ``engine/``, a root module at the root."""
    bad = []
    names = set(modules(src, package)) | set(layer_map)
    for name in sorted(names):
        found = entry_of(name, layer_map)
        if found is None:
            continue  # not in the layer map: the direction test says so
        sub = found[1][1]
        inside = "." not in name if not sub else name == sub or name.startswith(sub + ".")
        if not inside:
            where = name.rpartition(".")[0].replace(".", "/") or "the package root"
            want = f"{sub}/" if sub else "the package root"
            bad.append(f"{name or package}: in {where}, its subpackage is {want}")
    return bad


def private_violations(src: Path, package: str) -> list[str]:
    """Private names taken from another module, and private modules imported at all:
    ``from x import _y``, ``x._y`` on an imported module, ``from pkg import _mod``. (Plugins
    found by name, like ``cli/_export_*.py``, are imported by ``importlib``, not by a statement.)"""
    bad = []
    mods = modules(src, package)
    known = {_absolute(m, package) for m in mods}
    for name, path in mods.items():
        me = _absolute(name, package)
        aliases: dict[str, str] = {}
        tree = _parse(path)
        for imp in imports(src, package, name, path, known):
            if not (imp.module == package or imp.module.startswith(package + ".")):
                continue
            leaf = imp.module.rsplit(".", 1)[-1]
            if not imp.names and _private(leaf):
                bad.append(f"{me} imports the private module {imp.module}, line {imp.line}")
            for n in imp.names:
                if _private(n) and imp.module != me:
                    bad.append(f"{me} imports the private name {imp.module}.{n}, line {imp.line}")
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom | ast.Import):
                for a in node.names:
                    aliases[a.asname or a.name.split(".")[0]] = a.name
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Attribute)
                and isinstance(node.value, ast.Name)
                and node.value.id in aliases
                and _private(node.attr)
                and _is_module(known, me, aliases[node.value.id])
            ):
                bad.append(
                    f"{me} reads the private name {node.value.id}.{node.attr}, line {node.lineno}"
                )
    return bad


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _is_module(known: set[str], me: str, imported: str) -> bool:
    """Whether an imported name (``x`` of ``from . import x``) is a module of the package."""
    if imported in known:
        return True
    pkg = me.rsplit(".", 1)[0]
    return any(c.endswith("." + imported) and c.startswith(pkg) for c in known)


def reader_violations(
    src: Path, package: str, forbidden: str, allowed: dict[str, str]
) -> list[str]:
    """Imports of ``forbidden`` (a top-level package) from modules not in ``allowed``."""
    bad = []
    mods = modules(src, package)
    known = {_absolute(m, package) for m in mods}
    for name, path in mods.items():
        for imp in imports(src, package, name, path, known):
            if imp.module.split(".")[0] == forbidden and name not in allowed:
                bad.append(f"{name or package} imports {imp.module}, line {imp.line}")
    return bad


def long_functions(
    root: Path, folders: tuple[str, ...], max_lines: int = MAX_LINES
) -> dict[str, int]:
    """``{"path::name": lines}`` of the functions over ``max_lines`` whose docstring does not say
    why (a docstring containing "long because")."""
    out = {}
    for folder in folders:
        for f in sorted((root / folder).rglob("*.py")):
            for node in ast.walk(_parse(f)):
                if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                    continue
                n = node.end_lineno - node.lineno + 1
                if n > max_lines and "long because" not in (ast.get_docstring(node) or "").lower():
                    out[f"{f.relative_to(root).as_posix()}::{node.name}"] = n
    return out


# -- the package -----------------------------------------------------------------------------
SRC = ROOT / "src"


def test_every_module_is_in_the_layer_map_and_imports_downwards():
    assert direction_violations(SRC, PACKAGE, LAYER_MAP) == []


def test_the_layer_map_names_only_existing_modules():
    names = set(modules(SRC, PACKAGE))
    assert not [m for m in LAYER_MAP if m not in names]
    assert {layer for layer, _ in LAYER_MAP.values()} <= set(LAYERS)


def test_every_module_lives_in_its_subpackage():
    assert layout_violations(SRC, PACKAGE, LAYER_MAP) == []


def test_no_module_imports_a_private_name_of_another():
    assert private_violations(SRC, PACKAGE) == []


def test_generated_code_is_read_by_the_model_layer_and_the_documented_readers():
    assert reader_violations(SRC, PACKAGE, "icsus_generated", GENERATED_READERS) == []


def test_matplotlib_is_imported_by_the_plot_layer_only():
    plot = {m: "the plot layer" for m in modules(SRC, PACKAGE) if layer_of(m, LAYER_MAP) == "plot"}
    assert "plot.plotting" in plot
    assert reader_violations(SRC, PACKAGE, "matplotlib", plot) == []


@pytest.mark.parametrize("symbolic", ["sympy", "derivation"])
def test_no_symbolic_code_at_run_time_except_where_documented(symbolic):
    assert reader_violations(SRC, PACKAGE, symbolic, SYMBOLIC_AT_RUN_TIME) == []


def test_no_function_over_80_lines_unless_it_says_why():
    found = long_functions(ROOT, ("src/icsus", "derivation", "tests"))
    assert sorted(set(found) - set(LONG_FUNCTIONS)) == [], "split them, or say why"
    stale = sorted(set(LONG_FUNCTIONS) - set(found))
    assert stale == [], "no longer over the limit: take them off the allow-list"


# -- the checkers catch what they are for (a synthetic package) ------------------------------
def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    for rel, text in {"__init__.py": "", **files}.items():
        f = tmp_path / "pkg" / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(text, encoding="utf-8")
    return tmp_path


SYNTHETIC = {
    "": ("interface", ""),
    "low": ("core", ""),
    "mid": ("engine", ""),
    "top": ("analysis", ""),
}


def test_an_upward_import_is_caught(tmp_path):
    ok = {"low.py": "X = 1\n", "mid.py": "from .low import X\n", "top.py": "from . import mid\n"}
    src = _package(tmp_path, ok)
    assert direction_violations(src, "pkg", SYNTHETIC) == []
    (src / "pkg" / "low.py").write_text("def f():\n    from .top import g\n", encoding="utf-8")
    bad = direction_violations(src, "pkg", SYNTHETIC)
    assert bad == ["low (core) imports top (analysis), line 2"]
    (src / "pkg" / "new.py").write_text("", encoding="utf-8")
    assert "new: not in the layer map" in direction_violations(src, "pkg", SYNTHETIC)


def test_an_analysis_or_engine_module_importing_plot_is_caught(tmp_path):
    """The layers of the package: plot above analysis. A figure drawn from a result's method,
    however late the import (inside a method, absolute or relative), is an upward import."""
    layers = {
        "": ("interface", ""),
        "analysis": ("analysis", "analysis"),
        "engine": ("engine", "engine"),
        "plot": ("plot", "plot"),
    }
    files = {
        "analysis/__init__.py": "",
        "analysis/ride.py": "class RideResult:\n    pass\n",
        "engine/__init__.py": "",
        "engine/simulate.py": "class SimResult:\n    pass\n",
        "plot/__init__.py": "",
        "plot/ride.py": "from ..analysis.ride import RideResult\n",
        "plot/simulate.py": "from pkg.engine import simulate\n",
    }
    src = _package(tmp_path, files)
    assert direction_violations(src, "pkg", layers) == []  # plot draws what lies below it
    lazy = "class RideResult:\n    def plot(self, path):\n        from ..plot import ride\n"
    (src / "pkg" / "analysis" / "ride.py").write_text(lazy, encoding="utf-8")
    late = "def run():\n    if True:\n        import pkg.plot.simulate\n"
    (src / "pkg" / "engine" / "simulate.py").write_text(late, encoding="utf-8")
    assert direction_violations(src, "pkg", layers) == [
        "analysis.ride (analysis) imports plot.ride (plot), line 3",
        "engine.simulate (engine) imports plot.simulate (plot), line 3",
    ]


def test_a_module_outside_its_subpackage_is_caught(tmp_path):
    layout = {
        "": ("interface", ""),
        "low": ("core", ""),
        "eng": ("engine", "eng"),
        "eng.run": ("engine", "eng"),
    }
    files = {"low.py": "", "eng/__init__.py": "", "eng/run.py": "", "eng/more.py": ""}
    src = _package(tmp_path, files)
    assert layout_violations(src, "pkg", layout) == []
    # a module moved back to the root under its old name, with its entry
    assert layout_violations(src, "pkg", {**layout, "run": ("engine", "eng")}) == [
        "run: in the package root, its subpackage is eng/"
    ]
    # a root module planted in a subpackage
    assert layout_violations(src, "pkg", {**layout, "eng.low": ("core", "")}) == [
        "eng.low: in eng, its subpackage is the package root"
    ]


def test_a_private_name_of_another_module_is_caught(tmp_path):
    files = {
        "low.py": "_helper = 1\nPUBLIC = 2\n",
        "mid.py": "from .low import PUBLIC\nfrom . import low\nY = low.PUBLIC\n",
        "sub/__init__.py": "",
        "sub/_private.py": "",
        "sub/user.py": "import importlib\nM = importlib.import_module('pkg.sub._private')\n",
    }
    src = _package(tmp_path, files)
    assert private_violations(src, "pkg") == []
    (src / "pkg" / "sub" / "user.py").write_text("from . import _private\n", encoding="utf-8")
    assert private_violations(src, "pkg") == [
        "pkg.sub.user imports the private module pkg.sub._private, line 1"
    ]
    (src / "pkg" / "sub" / "user.py").write_text("", encoding="utf-8")
    (src / "pkg" / "mid.py").write_text("from .low import _helper\n", encoding="utf-8")
    assert private_violations(src, "pkg") == [
        "pkg.mid imports the private name pkg.low._helper, line 1"
    ]
    (src / "pkg" / "mid.py").write_text("from . import low\nY = low._helper\n", encoding="utf-8")
    assert private_violations(src, "pkg") == ["pkg.mid reads the private name low._helper, line 2"]
    (src / "pkg" / "mid.py").write_text("from .sub import _private\n", encoding="utf-8")
    assert private_violations(src, "pkg") == [
        "pkg.mid imports the private module pkg.sub._private, line 1"
    ]


def test_a_reader_of_generated_or_symbolic_code_is_caught(tmp_path):
    src = _package(
        tmp_path, {"model.py": "import gen\n", "sweep.py": "def f():\n    import sympy\n"}
    )
    assert reader_violations(src, "pkg", "gen", {"model": "loads it"}) == []
    assert reader_violations(src, "pkg", "sympy", {}) == ["sweep imports sympy, line 2"]


def test_a_long_function_is_caught_unless_it_says_why(tmp_path):
    body = "".join(f"    x{i} = {i}\n" for i in range(80))
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "a.py").write_text(
        f"def short():\n    pass\n\n\ndef long():\n{body}", encoding="utf-8"
    )
    assert long_functions(tmp_path, ("m",)) == {"m/a.py::long": 81}
    why = '    """Long because it is a table."""\n'
    (tmp_path / "m" / "a.py").write_text(f"def long():\n{why}{body}", encoding="utf-8")
    assert long_functions(tmp_path, ("m",)) == {}
