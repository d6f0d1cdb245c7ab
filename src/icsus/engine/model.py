"""Load a generated model: CasADi functions, ordered names and the symbol table."""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import re
from dataclasses import dataclass, field
from functools import cached_property
from types import ModuleType

import casadi as ca

from ..errors import GeneratedCodeError, ModelError

__all__ = [
    "Model",
    "model",
    "model_names",
    "catalogue",
    "seated_catalogue",
    "generated_module",
    "KINEMATICS",
    "WHEELS",
    "FRONTS",
    "RIDERS",
]

KINEMATICS = ("linear", "exact")
WHEELS = ("rigid", "tyred")
#: Front suspensions: the thesis's swingarm, or the telescopic fork (derivation/fork.py), whose
#: models are the layout's name with ``-fork`` (``conventional`` -> ``conventional-fork``).
FRONTS = ("swingarm", "fork")
#: The rider: part of the sprung mass (the thesis), or its upper body on a seat spring-damper
#: (derivation/rider.py; generated with linear kinematics).
RIDERS = ("rigid", "seated")
_FINGERPRINT = re.compile(r"^# Body fingerprint \(sha256\): ([0-9a-f]{64})\n", re.M)


def _generated_table(name: str, what: str) -> dict[tuple[str, str, str], str]:
    """The table ``name`` of the generated package (``(name, kinematics, wheels) -> module``)."""
    try:
        table = getattr(importlib.import_module("icsus_generated"), name)
    except (ImportError, AttributeError) as exc:  # pragma: no cover - broken installation
        raise GeneratedCodeError(
            f"generated {what} are missing ({exc}); run `make derive`"
        ) from exc
    return dict(table)


def catalogue() -> dict[tuple[str, str, str], str]:
    """All generated models: ``(name, kinematics, wheels) -> module name``."""
    return _generated_table("CATALOGUE", "models")


def seated_catalogue() -> dict[tuple[str, str, str], str]:
    """The models generated with a seated rider: ``(name, kinematics, wheels) -> module name``."""
    return _generated_table("SEATED", "seated-rider models")


def model_names() -> list[str]:
    """Names of the generated models (any kinematics/wheels)."""
    return sorted({name for name, _, _ in catalogue()})


def _check_fingerprint(module_name: str) -> None:
    """Refuse a generated file whose body does not match its fingerprint, before running it."""
    try:
        spec = importlib.util.find_spec(f"icsus_generated.{module_name}")
    except ImportError as exc:  # pragma: no cover - broken package
        raise GeneratedCodeError(
            f"generated model {module_name} is missing ({exc}); run `make derive`"
        ) from exc
    if spec is None or spec.origin is None or not os.path.isfile(spec.origin):
        raise GeneratedCodeError(f"generated model {module_name} is missing; run `make derive`")
    try:
        with open(spec.origin, "rb") as fh:
            text = fh.read().decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise GeneratedCodeError(
            f"generated file {module_name} cannot be read ({type(exc).__name__}); run `make derive`"
        ) from exc
    match = _FINGERPRINT.search(text)
    if match is None:
        raise GeneratedCodeError(
            f"generated file {module_name} has no fingerprint header; run `make derive`"
        )
    body = text[match.end() :]
    if hashlib.sha256(body.encode()).hexdigest() != match.group(1):
        raise GeneratedCodeError(
            f"generated file {module_name} was edited by hand or is corrupted (fingerprint mismatch); "
            "run `make derive`"
        )


@dataclass(frozen=True)
class Model:
    """A generated model.

    Attributes
    ----------
    name, kinematics, wheels : str
        The catalogue key.
    rider : {"rigid", "seated"}
        The rider model (:data:`RIDERS`).
    state_names, input_names, parameter_names, output_names : tuple of str
        Ordered exactly as the arguments and results of the CasADi functions.
    symbols : dict
        ``{name: {"description", "unit", "equation"}}`` for every state, input, parameter and output.
    """

    name: str
    kinematics: str
    wheels: str
    module: ModuleType = field(repr=False)
    rider: str = "rigid"

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(self.module.STATE_NAMES)

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(self.module.INPUT_NAMES)

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return tuple(self.module.PARAMETER_NAMES)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(self.module.OUTPUT_NAMES)

    @property
    def output_units(self) -> dict[str, str]:
        return dict(self.module.OUTPUT_UNITS)

    @property
    def statics_names(self) -> tuple[str, ...]:
        return tuple(self.module.STATICS_NAMES)

    @property
    def symbols(self) -> dict[str, dict[str, str]]:
        return {k: dict(v) for k, v in self.module.SYMBOLS.items()}

    @property
    def doc(self) -> str:
        return self.module.DOC

    @property
    def variant(self) -> str:
        """``"linear kinematics, tyred wheels"`` (and ``", seated rider"`` for a seated one)."""
        rider = "" if self.rider == "rigid" else f", {self.rider} rider"
        return f"{self.kinematics} kinematics, {self.wheels} wheels{rider}"

    @property
    def title(self) -> str:
        return self.module.TITLE

    @property
    def equilibrium_condition(self) -> str:
        return self.module.EQUILIBRIUM_CONDITION

    @property
    def has_static_equilibrium(self) -> bool:
        """False for equations with no static equilibrium at all (thesis-as-printed): a run
        starts from x0 = 0 (the thesis's Simulink run); see :func:`icsus.engine.statics.start_state`."""
        return bool(self.module.HAS_STATIC_EQUILIBRIUM)

    @cached_property
    def ode(self) -> ca.Function:
        """``ode(x, u, p) -> xdot``."""
        return self.module.ode()

    @cached_property
    def outputs(self) -> ca.Function:
        """``outputs(x, u, p) -> out`` in :attr:`output_names` order."""
        return self.module.outputs()

    @cached_property
    def statics(self) -> ca.Function:
        """``statics(p) -> static`` in :attr:`statics_names` order."""
        return self.module.statics()

    @property
    def unilateral(self) -> bool:
        """True when the wheel-road contact cannot pull: the tyred models' ``max(0, P)``."""
        return self.wheels == "tyred"

    @property
    def nx(self) -> int:
        return len(self.state_names)

    @property
    def nu(self) -> int:
        return len(self.input_names)

    @property
    def np(self) -> int:
        return len(self.parameter_names)

    def unit(self, name: str) -> str:
        """SI unit string of a state, input, parameter or output."""
        try:
            return self.module.SYMBOLS[name]["unit"]
        except KeyError:
            raise ModelError(f"model {self.name!r} has no quantity {name!r}") from None


def model(
    name: str,
    kinematics: str = "linear",
    wheels: str = "rigid",
    front: str = "swingarm",
    rider: str = "rigid",
) -> Model:
    """The generated model ``name`` with the given kinematic fidelity and wheel model.

    Parameters
    ----------
    name : str
        A model name, e.g. ``"interconnected"``, ``"conventional"``, ``"hybrid"``,
        ``"thesis-as-printed"``; :func:`model_names` lists them.
    kinematics : {"linear", "exact"}
        The thesis's Taylor form, or exact trigonometry.
    wheels : {"rigid", "tyred"}
        Rigid wheels as in the thesis, or unsprung masses on tyre springs.
    front : {"swingarm", "fork"}
        The front suspension: the layout's swingarm, or a telescopic fork (the model
        ``name + "-fork"``, e.g. ``conventional-fork``; the conventional layout has one).
    rider : {"rigid", "seated"}
        The rider as part of the sprung mass (the thesis), or its upper body ``m_r`` on a
        vertical seat spring-damper (``f_r``, ``zeta_r``) at the seat point ``x_seat``; the
        seated rider is generated with linear kinematics.
    """
    cat = catalogue()
    names = sorted({n for n, _, _ in cat})
    if front not in FRONTS:
        raise ModelError(f"unknown front {front!r}; choose one of: {', '.join(FRONTS)}")
    if front == "fork" and isinstance(name, str) and not name.endswith("-fork"):
        forks = sorted(n.removesuffix("-fork") for n in names if n.endswith("-fork"))
        if f"{name}-fork" not in names:
            raise ModelError(
                f"--front fork: model {name!r} has no telescopic-fork front; "
                f"available with a fork: {', '.join(forks)}"
            )
        name = f"{name}-fork"
    if not isinstance(name, str) or name not in names:
        raise ModelError(f"unknown model {name!r}; available models: {', '.join(names)}")
    if kinematics not in KINEMATICS:
        raise ModelError(
            f"unknown kinematics {kinematics!r}; choose one of: {', '.join(KINEMATICS)}"
        )
    if wheels not in WHEELS:
        raise ModelError(f"unknown wheels {wheels!r}; choose one of: {', '.join(WHEELS)}")
    key = (name, kinematics, wheels)
    if key not in cat:
        have = sorted(f"{k}/{w}" for n, k, w in cat if n == name)
        raise ModelError(
            f"model {name!r} is not generated with {kinematics} kinematics and {wheels} wheels; "
            f"available for it: {', '.join(have)}"
        )
    if rider not in RIDERS:
        raise ModelError(f"unknown rider {rider!r}; choose one of: {', '.join(RIDERS)}")
    if rider == "seated":
        seated = seated_catalogue()
        if key not in seated:
            have = sorted(f"{n}/{k}/{w}" for n, k, w in seated)
            raise ModelError(
                f"model {name!r} with {kinematics} kinematics has no seated rider (it is "
                f"generated with linear kinematics, for: {', '.join(have)})"
            )
        return Model(name, kinematics, wheels, generated_module(seated[key]), rider="seated")
    return Model(name=name, kinematics=kinematics, wheels=wheels, module=generated_module(cat[key]))


def generated_module(module_name: str) -> ModuleType:
    """Import one generated module after checking its fingerprint (a tampered file never runs)."""
    _check_fingerprint(module_name)
    try:
        return importlib.import_module(f"icsus_generated.{module_name}")
    except SyntaxError as exc:  # pragma: no cover - caught by the fingerprint first
        raise GeneratedCodeError(
            f"generated file {module_name} does not parse ({exc.msg}); run `make derive`"
        ) from exc
    except ImportError as exc:
        raise GeneratedCodeError(
            f"generated model {module_name} is missing ({exc}); run `make derive`"
        ) from exc
