"""The package namespace: every public name resolves, no submodule is shadowed, docstrings exist."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import types

import icsus


def test_every_public_name_resolves():
    for name in icsus.__all__:
        assert hasattr(icsus, name), name


def test_no_submodule_is_shadowed_by_a_function():
    for info in pkgutil.iter_modules(icsus.__path__):
        # icsus.model(name) is the established entry point and deliberately the one exception
        if info.name.startswith("_") or info.name in ("demo", "bench", "model"):
            continue
        importlib.import_module(f"icsus.{info.name}")
        assert isinstance(getattr(icsus, info.name), types.ModuleType), info.name


def test_public_callables_have_numpy_docstrings():
    for name in icsus.__all__:
        obj = getattr(icsus, name)
        if isinstance(obj, types.ModuleType):
            assert obj.__doc__ and len(obj.__doc__.strip().splitlines()[0]) > 10, name
            continue
        doc = inspect.getdoc(obj)
        assert doc, f"{name} has no docstring"
        if inspect.isfunction(obj):
            takes = [p for p in inspect.signature(obj).parameters.values() if p.name != "self"]
            if takes:
                assert "Parameters\n----------" in doc, f"{name}: no Parameters section"


def test_modal_analysis_is_the_modes_function():
    assert icsus.modal_analysis is icsus.analysis.modes.modes
