"""``icsus optimize`` in words: the element an optimum removes and every active bound."""

from __future__ import annotations

import json
from types import SimpleNamespace

import pytest

import icsus
from icsus.analysis.optimize import DesignVariable
from icsus.cli import main
from icsus.cli.optimize import active_bounds, removed_elements


def problem(layout, design, params=None):
    return SimpleNamespace(
        model=icsus.model(layout),
        design=[DesignVariable(n, lo, hi) for n, (lo, hi) in design.items()],
        params=params or icsus.builtin("sport"),
    )


BOUNDS = {"k1": (0.0, 4e5), "k2": (0.0, 6e5), "k": (0.0, 2e5), "d1": (0.08, 0.14)}


def test_k_at_zero_removes_the_interconnection():
    pb = problem("hybrid", BOUNDS)
    lines = removed_elements(pb, {"k1": 1e5, "k2": 1.5e5, "k": 0.0, "d1": 0.1})
    (line,) = lines
    assert line.startswith(
        "k = 0: the interconnection is removed; the optimum is the conventional layout"
    )
    assert "c = 5000 N*s/m" in line  # the damper, not designed, stays
    pb = problem("hybrid", BOUNDS, icsus.builtin("sport").with_values(c=0.0))
    (line,) = removed_elements(pb, {"k1": 1e5, "k2": 1.5e5, "k": 1e-9, "d1": 0.1})
    assert line == "k = 0: the interconnection is removed; the optimum is the conventional layout"


def test_nothing_removed_and_the_independent_springs():
    pb = problem("hybrid", BOUNDS)
    assert removed_elements(pb, {"k1": 1e5, "k2": 1.5e5, "k": 10.0, "d1": 0.1}) == []
    (line,) = removed_elements(pb, {"k1": 0.0, "k2": 0.0, "k": 5e4, "d1": 0.1})
    assert line == (
        "k1 = k2 = 0: the independent springs are removed; the optimum is the interconnected layout"
    )
    (line,) = removed_elements(pb, {"k1": 0.0, "k2": 1e5, "k": 5e4, "d1": 0.1})
    assert line == "k1 = 0: the front spring is removed"
    # a bound above zero is not a removal, even when the optimum sits on it
    pb = problem("hybrid", {**BOUNDS, "k": (1e3, 2e5)})
    assert removed_elements(pb, {"k1": 1e5, "k2": 1e5, "k": 1e3, "d1": 0.1}) == []


def test_every_active_bound_is_named():
    pb = problem("hybrid", BOUNDS)
    res = SimpleNamespace(
        design={"k1": 1e5, "k2": 6e5, "k": 0.0, "d1": 0.14},
        active=[{"name": "bound of k", "value": 0.0, "bound": 0.0, "multiplier": -1.95}],
    )
    lines = active_bounds(pb, res)
    assert lines == [
        "active bound: k2 = 600000 at its upper bound 600000 (multiplier below 1e-6)",
        "active bound: k = 0 at its lower bound 0 (multiplier -1.950e+00)",
        "active bound: d1 = 0.14 at its upper bound 0.14 (multiplier below 1e-6)",
    ]
    res.design = {"k1": 1e5, "k2": 1e5, "k": 1e4, "d1": 0.1}
    assert active_bounds(pb, res) == [
        "active bounds: none (every design variable is inside its range)"
    ]


@pytest.mark.slow
def test_optimize_says_k_is_removed_on_the_shipped_problem(tmp_path, capsys):
    assert main(["examples", "copy", str(tmp_path / "ex")]) == 0
    capsys.readouterr()
    assert main(["optimize", str(tmp_path / "ex" / "optimize_hybrid.toml"), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["design"]["k"] == pytest.approx(0.0, abs=1e-3)
    assert rec["removed_elements"][0].startswith(
        "k = 0: the interconnection is removed; the optimum is the conventional layout"
    )
    assert any(line.startswith("active bound: k = 0") for line in rec["active_bounds"])
