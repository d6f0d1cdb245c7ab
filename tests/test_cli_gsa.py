"""``icsus gsa``: Sobol/Morris through the CLI; indices sum sensibly; bad ranges exit 2."""

from __future__ import annotations

import json

import pytest

from icsus.cli import main

BASE = [
    "gsa",
    "--model",
    "conventional",
    "--maneuver",
    "traction-step",
    "--duration",
    "3",
    "--samples",
    "301",
]


def test_sobol_json_ranks_the_front_spring_first(capsys):
    code = main(
        BASE
        + [
            "--range",
            "k1=150e3:250e3",
            "--range",
            "c2=10e3:25e3",
            "--metric",
            "peak_abs_theta",
            "--n",
            "64",
            "--json",
        ]
    )
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    (est,) = out["estimates"]
    assert est["n_base"] == 64 and est["n_evaluations"] == 64 * 4
    # the rear damper barely matters for the peak pitch under traction; the front spring does
    assert est["ST"]["k1"] > 10 * est["ST"]["c2"]
    assert sum(est["S1"].values()) <= 1.1


def test_morris_and_convergence_table(capsys):
    assert (
        main(
            BASE
            + [
                "--range",
                "k1=150e3:250e3",
                "--range",
                "c1=5e3:15e3",
                "--metric",
                "min_R2",
                "--method",
                "morris",
                "--trajectories",
                "6",
            ]
        )
        == 0
    )
    assert "mu*" in capsys.readouterr().out
    assert (
        main(
            BASE
            + ["--range", "k1=150e3:250e3", "--metric", "peak_abs_theta", "--convergence", "32,64"]
        )
        == 0
    )
    assert "convergence with the base sample size" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("extra", "word"),
    [
        (["--range", "k1=1:2:3"], "--range"),
        (["--range", "k1=2:1"], "LO < HI"),
        (["--range", "nope=1:2"], "nope"),
        (["--range", "k1=1:2", "--n", "100"], "power of 2"),
        (["--range", "k1=1:2", "--convergence", "a,b"], "--convergence"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, extra, word):
    code = main(BASE + extra + ["--metric", "peak_abs_theta"])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and word in err
