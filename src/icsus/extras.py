"""Optional features and the extras that install them; one check used by every optional feature."""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import MissingExtraError

__all__ = ["EXTRAS", "require"]

#: extra -> (the feature it enables, {importable module: distribution name}). Each extra in
#: ``pyproject.toml`` installs exactly what its feature imports (a test keeps the two in step).
EXTRAS: dict[str, tuple[str, dict[str, str]]] = {
    "gsa": ("icsus gsa", {"SALib": "SALib"}),
    "distributed": (
        "icsus sweep --store/--scheduler (Dask)",
        {"dask": "dask", "distributed": "distributed", "zarr": "zarr"},
    ),
    "control": ("icsus.analysis.linear.to_control", {"control": "control"}),
    "mujoco": ("icsus export mjcf", {"mujoco": "mujoco"}),
    "derive": ("make derive", {"sympy": "sympy"}),
    "notebooks": (
        "the notebooks",
        {
            "sympy": "sympy",
            "jupytext": "jupytext",
            "nbclient": "nbclient",
            "nbconvert": "nbconvert",
            "ipykernel": "ipykernel",
            "SALib": "SALib",
        },
    ),
    "explore": (
        "icsus explore",
        {"ipywidgets": "ipywidgets", "voila": "voila", "nbformat": "nbformat"},
    ),
}


def require(extra: str, feature: str | None = None) -> ModuleType:
    """Import the packages of an optional feature, or say in one line which extra installs them.

    Parameters
    ----------
    extra : str
        A key of :data:`EXTRAS`, e.g. ``"gsa"``.
    feature : str, optional
        What the user asked for, as the message should name it (default: the extra's feature).

    Returns
    -------
    module
        The first module of the extra (e.g. ``SALib``), imported.

    Raises
    ------
    MissingExtraError
        ``icsus gsa needs SALib: pip install 'icsus[gsa]'`` when a package is missing
        (the CLI prints it as is and exits with status 2).
    """
    what, modules = EXTRAS[extra]
    loaded: list[ModuleType] = []
    missing: list[str] = []
    for module, dist in modules.items():
        try:
            loaded.append(importlib.import_module(module))
        except ImportError:
            missing.append(dist)
    if missing:
        raise MissingExtraError(
            f"{feature or what} needs {', '.join(missing)}: pip install 'icsus[{extra}]'"
        )
    return loaded[0]
