"""icsus: derive, check and explore motorcycles with interconnected suspensions.

Public names
------------
Models: :func:`model`, :func:`model_names`, :func:`catalogue`, :class:`Model`.
Parameters: :func:`load_params`, :func:`builtin`, :func:`builtin_names`, :class:`ParameterSet`.
Statics and linear analysis: :func:`equilibrium`, :func:`linearize`, :func:`frf`,
:func:`modal_analysis` (alias of :func:`icsus.analysis.modes.modes`), :func:`mode_sensitivities`.
Simulation: :func:`maneuver`, :func:`maneuver_names`, :class:`SimResult`; the integrator itself
is :func:`icsus.engine.simulate.simulate`.
Errors: :class:`IcsusError` and its subclasses, :class:`SimulationError`.

Layout: the modules live in the subpackages of their layer (ARCHITECTURE.md): ``io/``,
``params/``, ``inputs/``, ``engine/``, ``analysis/``, ``export/``, ``plot/``, ``report/`` and
``cli/``. Their flat paths from before (``icsus.simulate``, ``icsus.sweep``, ``python -m
icsus.bench``) still import the same module objects (:data:`MOVED`, at the end of this file).

Naming rule: a function whose name is also the name of its submodule (``simulate``, ``modes``,
``sensitivity``, ``sweep``, ``optimize``) is *not* bound at package level, because binding it
would shadow the submodule (``icsus.simulate.SimResult`` would stop working). Reach those as
``from icsus.engine.simulate import simulate`` or through the alias above. The one deliberate
exception is :func:`model`, the established entry point, which hides the ``icsus.model``
submodule (import from it as ``from icsus.engine.model import Model``). The batch modules
(``sweep``, ``sensitivity``, ``gsa``, ``optimize``, ``bench``) are imported on first use.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import sys

# first: when icsus is the program, a Ctrl-C during the heavy imports is one line, exit 130
from . import (
    interrupt,  # noqa: F401  (icsus.interrupt.during_startup runs on import)
    params,
)
from .analysis import linear, modes
from .analysis.linear import FRF, StateSpace, frf, linearize
from .analysis.modes import ModalResult, Mode, mode_sensitivities
from .analysis.modes import modes as modal_analysis
from .engine import simulate as simulate  # the submodule (see the naming rule above)
from .engine import statics
from .engine.model import Model, catalogue, model, model_names
from .engine.simulate import SimResult
from .engine.statics import Equilibrium, equilibrium
from .errors import (
    EquilibriumError,
    GeneratedCodeError,
    IcsusError,
    ManeuverError,
    ModelError,
    ParameterError,
    SimulationError,
)
from .inputs import maneuvers, metrics
from .inputs.maneuvers import maneuver, maneuver_names
from .params import ParameterSet, builtin, builtin_names, load_params

__all__ = [
    # models
    "Model",
    "model",
    "model_names",
    "catalogue",
    # parameters
    "ParameterSet",
    "load_params",
    "builtin",
    "builtin_names",
    # statics, linear analysis, modes
    "Equilibrium",
    "equilibrium",
    "StateSpace",
    "FRF",
    "linearize",
    "frf",
    "Mode",
    "ModalResult",
    "modal_analysis",
    "mode_sensitivities",
    # simulation
    "maneuver",
    "maneuver_names",
    "SimResult",
    # submodules
    "params",
    "statics",
    "metrics",
    "linear",
    "modes",
    "maneuvers",
    "simulate",
    # errors
    "IcsusError",
    "ParameterError",
    "ModelError",
    "ManeuverError",
    "EquilibriumError",
    "GeneratedCodeError",
    "SimulationError",
]


# -- the module paths before the subpackages ------------------------------------------------
#: Old module path -> the module's path in the subpackages (ARCHITECTURE.md, "Package layout").
#: Each old path is a second name of the same module object (never a copy): ``import
#: icsus.sweep``, ``from icsus.simulate import simulate``, ``python -m icsus.bench`` and pickles
#: that name a class by its old module keep working. Docs, tests and the package itself use
#: the new paths.
MOVED = {
    "icsus.formats": "icsus.io.formats",
    "icsus.formula": "icsus.params.formula",
    "icsus.road": "icsus.inputs.road",
    "icsus.maneuvers": "icsus.inputs.maneuvers",
    "icsus.metrics": "icsus.inputs.metrics",
    "icsus.comfort": "icsus.inputs.comfort",
    "icsus.report.plotting": "icsus.plot.plotting",
    "icsus.report.sideview": "icsus.plot.sideview",
    "icsus.model": "icsus.engine.model",
    "icsus.numeric": "icsus.engine.numeric",
    "icsus.statics": "icsus.engine.statics",
    "icsus.trajectory": "icsus.engine.trajectory",
    "icsus.simulate": "icsus.engine.simulate",
    "icsus.compiled": "icsus.engine.compiled",
    "icsus.compiled_sweep": "icsus.engine.compiled_sweep",
    "icsus.verification": "icsus.engine.verification",
    "icsus.validity": "icsus.engine.validity",
    "icsus.bounded": "icsus.engine.bounded",
    "icsus.monoshock": "icsus.engine.monoshock",
    "icsus.linear": "icsus.analysis.linear",
    "icsus.modes": "icsus.analysis.modes",
    "icsus.sensitivity": "icsus.analysis.sensitivity",
    "icsus.sweep": "icsus.analysis.sweep",
    "icsus.optimize": "icsus.analysis.optimize",
    "icsus.gsa": "icsus.analysis.gsa",
    "icsus.distributed": "icsus.analysis.distributed",
    "icsus.ride": "icsus.analysis.ride",
    "icsus.verdict": "icsus.analysis.verdict",
    "icsus.steering": "icsus.analysis.steering",
    "icsus.checkup": "icsus.analysis.checkup",
    "icsus.thesis_figures": "icsus.analysis.thesis_figures",
    "icsus.bench": "icsus.analysis.bench",
    "icsus.mjcf": "icsus.export.mjcf",
    "icsus.demo": "icsus.report.demo",
}


class _MovedLoader(importlib.abc.Loader):
    """Loads an old module path as the module at its new path (imported there, once)."""

    def __init__(self, new: str) -> None:
        self.new = new
        self.spec: importlib.machinery.ModuleSpec | None = None

    def create_module(self, spec):
        module = importlib.import_module(self.new)
        self.spec = module.__spec__
        return module

    def exec_module(self, module) -> None:
        # the import system has just set the alias's spec on the module: it keeps its own
        module.__spec__ = self.spec

    def is_package(self, fullname: str) -> bool:
        return False

    def get_code(self, fullname: str):
        """What ``python -m <old path>`` runs: the module at its new path, as ``__main__``."""
        source = (
            f"import runpy\nrunpy.run_module({self.new!r}, run_name='__main__', alter_sys=True)\n"
        )
        return compile(source, f"<{fullname}, moved to {self.new}>", "exec")


class _MovedFinder(importlib.abc.MetaPathFinder):
    """Finds the old module paths of :data:`MOVED` (last on ``sys.meta_path``: a module that
    exists at a path is always found there first)."""

    def find_spec(self, fullname, path=None, target=None):
        new = MOVED.get(fullname)
        return None if new is None else importlib.util.spec_from_loader(fullname, _MovedLoader(new))


if not any(isinstance(f, _MovedFinder) for f in sys.meta_path):
    sys.meta_path.append(_MovedFinder())
# the modules imported above answer to their old paths already, so that importing an old path
# never rebinds a package attribute (``import icsus.model`` must leave the function icsus.model)
for _old, _new in MOVED.items():
    if _new in sys.modules:
        sys.modules.setdefault(_old, sys.modules[_new])
del _old, _new
