"""The subpackage layout keeps the flat module paths from before as second names.

``icsus.MOVED`` maps each old path to the module's path in its subpackage (ARCHITECTURE.md).
An old path is the same module object, never a copy: imports, ``python -m`` and pickles that
name a class by its old module keep working.
"""

from __future__ import annotations

import importlib
import json
import pickle
import subprocess
import sys
from pathlib import Path

import pytest

import icsus

SRC = Path(icsus.__file__).resolve().parent


def _file(dotted: str) -> Path | None:
    """The source file of ``icsus.<...>`` (a module or a package), None when there is none."""
    rel = Path(*dotted.split(".")[1:])
    for f in (SRC / rel.with_suffix(".py"), SRC / rel / "__init__.py"):
        if f.is_file():
            return f
    return None


def test_the_table_names_moved_modules_only():
    assert icsus.MOVED, "the table of old paths"
    for old, new in icsus.MOVED.items():
        assert _file(new) is not None, f"{new}: no such module"
        assert _file(old) is None, f"{old}: a file is there still (a copy?)"


@pytest.mark.parametrize("old", sorted(icsus.MOVED))
def test_an_old_path_is_the_module_at_its_new_path(old):
    new = icsus.MOVED[old]
    module = importlib.import_module(old)
    assert module is importlib.import_module(new)
    assert module.__name__ == new and module.__spec__.name == new
    assert sys.modules[old] is sys.modules[new]


def test_old_paths_imported_first_in_a_fresh_process(tmp_path):
    """Each old path imported before its new one (through the finder, not the table of modules
    the package imported itself), then ``from old import name`` and the package's names."""
    code = """
import importlib, json, sys
import icsus
out = {}
for old, new in icsus.MOVED.items():
    fresh = new not in sys.modules
    m = importlib.import_module(old)
    out[old] = [fresh, m is sys.modules[new], m.__spec__.name]
import icsus.model
from icsus.simulate import simulate
from icsus.engine.simulate import simulate as s2
out["model is the function"] = callable(icsus.model) and icsus.model is icsus.engine.model.model
out["simulate"] = simulate is s2 and icsus.simulate is icsus.engine.simulate
print(json.dumps(out))
"""
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, check=True
    )
    out = json.loads(res.stdout)
    assert out.pop("model is the function") is True
    assert out.pop("simulate") is True
    assert any(fresh for fresh, _, _ in out.values()), "some old paths load lazily"
    for old, (_, same, name) in out.items():
        assert same and name == icsus.MOVED[old], old


def test_a_pickle_naming_an_old_module_loads():
    from icsus.inputs.maneuvers import maneuver

    man = maneuver("braking")
    data = pickle.dumps(man, protocol=0)  # text protocol: the module path is a plain line
    assert b"icsus.inputs.maneuvers" in data
    old = data.replace(b"icsus.inputs.maneuvers", b"icsus.maneuvers")
    assert pickle.loads(old) == man


@pytest.mark.parametrize(
    "argv, expect",
    [
        (["icsus.report", "--help"], "python -m icsus.report.demo"),
        (["icsus.demo", "--help"], "python -m icsus.report.demo"),
        (["icsus.report.demo", "--help"], "python -m icsus.report.demo"),
        (["icsus.bench", "--linear-only"], '"walls"'),
    ],
)
def test_python_m_of_an_old_path_runs_the_module(tmp_path, argv, expect):
    res = subprocess.run(
        [sys.executable, "-m", *argv], capture_output=True, text=True, cwd=tmp_path
    )
    assert res.returncode == 0, res.stderr
    assert expect in res.stdout
    if argv[0] == "icsus.bench":
        assert set(json.loads(res.stdout)["walls"]) == {"interconnected", "hybrid"}
