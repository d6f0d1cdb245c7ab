"""The representative cases ``make test`` runs of a test matrix (tests/conftest.py): every value
of every axis among them, at most ``keep`` of them, the same ones every run."""

from __future__ import annotations

import itertools
import json
from types import SimpleNamespace

from tests.conftest import representative


def _cases(*sizes: int) -> list:
    names = [f"a{i}" for i in range(len(sizes))]
    return [
        SimpleNamespace(callspec=SimpleNamespace(indices=dict(zip(names, combo, strict=True))))
        for combo in itertools.product(*(range(n) for n in sizes))
    ]


def _values(chosen: list) -> set:
    return {pair for c in chosen for pair in c.callspec.indices.items()}


def test_every_value_of_every_axis_is_covered_when_keep_allows():
    cases = _cases(3, 4, 2)  # 24 cases, each-choice needs 4
    chosen = representative(cases, keep=4)
    assert len(chosen) == 4 and _values(chosen) == _values(cases)
    assert representative(cases, keep=4) == chosen  # deterministic


def test_keep_bounds_the_count_and_keeps_the_ends():
    cases = _cases(25)
    chosen = representative(cases, keep=3)
    assert chosen == [cases[0], cases[12], cases[24]]
    assert representative(cases, keep=1) == [cases[0]]
    assert representative(cases, keep=30) == cases  # a one-axis matrix: all values, all cases


def test_a_planted_gap_is_seen():
    """The check above can fail: dropping the case that alone holds a value loses that value."""
    cases = _cases(3, 4, 2)
    chosen = representative(cases, keep=4)
    assert _values(chosen[:-1]) != _values(cases)


def test_measured_durations_mark_the_slow_ones_and_leave_the_rest():
    """tests/_durations.py + conftest.mark_measured_slow: a test measured at SLOW_S or more is
    marked slow (so make test-fast leaves it out), a faster or unmeasured one is not, an already
    slow one is not marked twice; the JUnit reader names tests by their pytest node ids."""
    import xml.etree.ElementTree as ET

    from tests import _durations
    from tests.conftest import mark_measured_slow

    class Item:
        def __init__(self, nodeid, slow=False):
            self.nodeid, self.marks = nodeid, (["slow"] if slow else [])

        def get_closest_marker(self, name):
            return name if name in self.marks else None

        def add_marker(self, mark):
            self.marks.append(mark.name)

    items = [Item("a.py::t1"), Item("a.py::t2"), Item("a.py::t3"), Item("a.py::t4", slow=True)]
    measured = {"a.py::t1": 5.0, "a.py::t2": 0.3, "a.py::t4": 9.0}
    marked = mark_measured_slow(items, measured, 1.0)
    assert [i.nodeid for i in marked] == ["a.py::t1"]
    assert [i.marks for i in items] == [["slow"], [], [], ["slow"]]
    case = ET.fromstring('<testcase classname="tests.test_x" name="test_y[a-b]" time="1.5"/>')
    assert _durations.node_id(case) == "tests/test_x.py::test_y[a-b]"
    shipped = _durations.load()
    assert shipped and all(v >= _durations.KEEP_S for v in shipped.values())
    assert all(k.startswith("tests/test_") and "::" in k for k in shipped)


def test_a_merged_run_keeps_the_larger_figure_and_adds_new_tests(tmp_path):
    """``python -m tests._durations --merge``: a test measured faster on a quick host keeps its
    larger figure (its slow mark), a slower figure replaces the old one, a new test is added."""
    from tests import _durations

    out = tmp_path / "durations.json"
    out.write_text(json.dumps({"tests": {"tests/test_a.py::t": 5.0, "tests/test_a.py::u": 2.0}}))
    xml = tmp_path / "run.xml"
    xml.write_text(
        "<testsuites><testsuite>"
        '<testcase classname="tests.test_a" name="t" time="0.5"/>'
        '<testcase classname="tests.test_a" name="u" time="3.0"/>'
        '<testcase classname="tests.test_b" name="v" time="1.5"/>'
        "</testsuite></testsuites>"
    )
    assert _durations.main(["--merge", str(xml), str(out)]) == 0
    assert _durations.load(out) == {
        "tests/test_a.py::t": 5.0,
        "tests/test_a.py::u": 3.0,
        "tests/test_b.py::v": 1.5,
    }
    assert _durations.main([str(xml), str(out)]) == 0  # without --merge: this run only
    assert _durations.load(out)["tests/test_a.py::t"] == 0.5


def test_the_dearest_modules_run_first_with_their_tests_in_order():
    """conftest.dearest_modules_first: modules by their measured total, dearest first; a
    module's tests keep their order and stay together; unmeasured modules keep theirs, last."""
    from types import SimpleNamespace

    from tests.conftest import dearest_modules_first

    ids = ["a.py::1", "a.py::2", "b.py::1", "c.py::1", "c.py::2", "d.py::1", "e.py::1"]
    items = [SimpleNamespace(nodeid=i) for i in ids]
    dearest_modules_first(items, {"a.py::1": 1.0, "b.py::1": 0.5, "c.py::2": 9.0, "a.py::2": 1.0})
    got = [i.nodeid for i in items]
    assert got == ["c.py::1", "c.py::2", "a.py::1", "a.py::2", "b.py::1", "d.py::1", "e.py::1"]
