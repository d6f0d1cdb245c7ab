"""Verification statuses are recomputed here, not trusted from the shipped file.

The records are the session's derivation (the derive cache's entry: computed by
:func:`derivation.verify.verify_all` from the current sources, never read from generated/).
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import pytest
import sympy as sp

from derivation import thesis, verify
from derivation.symbols import S
from icsus.engine import verification
from tests import _derived


@pytest.fixture(scope="module")
def records():
    return {r.equation: r for r in _derived.records()}


@pytest.mark.slow
def test_every_numbered_equation_has_a_computed_status(records):
    numbers = {int("".join(c for c in k if c.isdigit())) for k in records}
    assert numbers == set(range(1, 38))
    assert all(r.status in ("identical", "equivalent", "differs") for r in records.values())


@pytest.mark.slow
def test_shipped_report_matches_recomputation(records):
    shipped = {r["equation"]: r for r in verification.load_records()}
    assert set(shipped) == set(records)
    for key, r in records.items():
        assert shipped[key]["status"] == r.status, key
        assert shipped[key]["residual"] == r.residual, key
        assert shipped[key]["dimensionally_consistent"] == r.dimensionally_consistent, key


@pytest.mark.slow
@pytest.mark.parametrize(
    ("key", "status"),
    [
        ("1", "identical"),
        ("2", "identical"),
        ("4", "identical"),
        ("7", "identical"),
        ("9", "equivalent"),
        ("16", "differs"),
        ("21", "identical"),
        ("29", "differs"),
        ("30", "equivalent"),
        ("31", "differs"),
        ("33", "identical"),
        ("35", "identical"),
        ("36", "differs"),
        ("37", "differs"),
    ],
)
def test_known_statuses(records, key, status):
    assert records[key].status == status


@pytest.mark.slow
def test_thesis_errors_found_by_computation(records):
    # sign and missing preload in the spring force
    names = ("F0", "Ds1", "Ds2", "Ds1dot", "Ds2dot", "k", "c", "c_rebound", "blowoff", "prog")
    res16 = sp.sympify(records["16"].residual, locals={s: getattr(S, s) for s in names})
    # the derivation's spring-damper is the bounded one: at its linear law (symmetric damper,
    # no blow-off knee, linear spring) the residual is the thesis's sign and preload
    res16 = sp.piecewise_fold(res16.subs(_derived.linear_law(res16)))
    res16 = res16.args[0][0] if isinstance(res16, sp.Piecewise) else res16
    assert (
        sp.expand(res16 - (2 * S.k * (S.Ds1 + S.Ds2) + 2 * S.c * (S.Ds1dot + S.Ds2dot) - S.F0)) == 0
        or sp.expand(res16 + (2 * S.k * (S.Ds1 + S.Ds2) + 2 * S.c * (S.Ds1dot + S.Ds2dot) - S.F0))
        == 0
    )
    # the substitution into (29) drops a lever ratio: dimensionally inconsistent, and it does not follow from (24)
    assert not records["29"].dimensionally_consistent
    assert records["29"].follows_from_thesis is False
    # (36) has l1 where (29) had l2
    assert records["36"].follows_from_thesis is False
    assert records["37"].follows_from_thesis is True
    # (31): y printed for I
    assert not records["31"].dimensionally_consistent
    assert "status equivalent" in records["31"].note
    # correct statements are dimensionally consistent
    for key in ("1", "2", "9", "9b", "21", "30", "33"):
        assert records[key].dimensionally_consistent, key


@pytest.mark.slow
def test_planted_error_is_caught():
    planted = dict(thesis.TRANSCRIPTION)
    p = planted["21"]
    planted["21"] = dataclasses.replace(p, eq=sp.Eq(p.eq.lhs, S.R1 + 2 * S.R2 - S.m * S.g))
    recs = {r.equation: r for r in verify.verify_all(planted)}
    assert recs["21"].status == "differs"
    assert sp.sympify(recs["21"].residual) != 0


def test_planted_dimension_error_is_caught():
    bad = sp.Eq(S.R1, S.F1 * S.d1)  # a force equated to force times length
    ok, why = verify.dimensions(bad)
    assert not ok and "left side" in why
    ok, why = verify.dimensions(sp.Eq(S.R1, S.F1 + S.d1))
    assert not ok and "adds" in why


def test_cli_verify_json_and_exit_status():
    out = subprocess.run(
        [sys.executable, "-m", "icsus.cli.__main__", "verify", "--json"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert {"equation", "status", "dimensionally_consistent", "residual"} <= set(data[0])
    keys = {d["equation"] for d in data}
    assert {str(n) for n in range(1, 38)} <= keys
    out = subprocess.run(
        [sys.executable, "-m", "icsus.cli.__main__", "verify"], capture_output=True, text=True
    )
    assert out.returncode == 0 and "differs" in out.stdout
