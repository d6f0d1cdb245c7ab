"""Figures of the linear analysis (:mod:`icsus.analysis.linear`): Bode magnitude and phase."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..analysis.linear import FRF
from . import plotting as pl

__all__ = ["bode_plot"]


def bode_plot(
    result: FRF, path: str | os.PathLike, *, title: str | None = None, phase: bool = False
) -> Path:
    """Magnitude (and optionally phase [deg]) of every pair of ``result`` against frequency
    [Hz], as a PNG; returns ``path``.

    One panel per input (responses to different inputs have different units); log-log axes.
    ``result`` is an :class:`icsus.analysis.linear.FRF`; ``title`` replaces "<model>:
    frequency response".
    """
    with pl.style():
        nrow = 2 if phase else 1
        fig, axes = pl.figure(
            nrow, len(result.inputs), squeeze=False, figsize=(5.5 * len(result.inputs), 3.8 * nrow)
        )
        for j, n in enumerate(result.inputs):
            ax = axes[0, j]
            for i, o in enumerate(result.outputs):
                ax.loglog(result.f, np.abs(result.H[i, j]), label=f"{o} [{result.units[(o, n)]}]")
            ax.set_xlabel(pl.axis_label("frequency f", "Hz"))
            ax.set_ylabel("magnitude |H| [output unit / input unit]")
            ax.set_title(f"input {n}", fontsize=10)
            ax.legend(loc="best")
            if phase:
                axp = axes[1, j]
                for i, _o in enumerate(result.outputs):
                    axp.semilogx(result.f, np.degrees(np.unwrap(np.angle(result.H[i, j]))))
                axp.set_xlabel(pl.axis_label("frequency f", "Hz"))
                axp.set_ylabel(pl.axis_label("phase", "deg"))
        fig.suptitle(title or f"{result.model}: frequency response", fontsize=11)
        return pl.save_figure(fig, path)
