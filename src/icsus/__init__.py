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
``params/``, ``inputs/``, ``plot/``, ``engine/``, ``analysis/``, ``export/``, ``report/`` and
``cli/``.

Naming rule: a function whose name is also the name of its submodule (``simulate``, ``modes``,
``sensitivity``, ``sweep``, ``optimize``) is *not* bound at package level, because binding it
would shadow the submodule (``icsus.simulate.SimResult`` would stop working). Reach those as
``from icsus.engine.simulate import simulate`` or through the alias above. The one deliberate
exception is :func:`model`, the established entry point, which hides the ``icsus.model``
submodule (import from it as ``from icsus.engine.model import Model``). The batch modules
(``sweep``, ``sensitivity``, ``gsa``, ``optimize``, ``bench``) are imported on first use.
"""

from __future__ import annotations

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
