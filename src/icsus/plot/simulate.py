"""Figures of a time simulation (:mod:`icsus.engine.simulate`): heave, pitch and wheel loads."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..engine.simulate import SimResult
from . import plotting as pl

__all__ = ["plot_simulation"]


def plot_simulation(result: SimResult, outdir: str | os.PathLike) -> list[Path]:
    """Write ``heave.png``, ``pitch.png`` and ``wheel_loads.png`` into ``outdir``.

    Parameters
    ----------
    result : SimResult
        One run (:func:`icsus.engine.simulate.simulate`): heave is drawn in mm, pitch in deg,
        the wheel loads in N (with each wheel's lift-off time, if any) against time in s.
    outdir : path-like
        The folder the three PNGs go to (made if missing; each written atomically).

    Returns
    -------
    list of Path
        The three files, in that order. (``SimResult.plot(outdir)`` before the figures left
        the engine.)
    """
    outdir = Path(outdir)
    title = f"{result.model} ({result.kinematics}, {result.wheels}): {result.description}"
    paths = []
    with pl.style():
        fig, ax = pl.figure()
        ax.plot(result.t, 1e3 * result.y, color=pl.COLORS["body"])
        ax.set_xlabel(pl.axis_label("time t", "s"))
        ax.set_ylabel(pl.axis_label("heave y of the centre of mass", "mm"))
        ax.set_title(title, fontsize=9)
        paths.append(pl.save_figure(fig, outdir / "heave.png"))

        fig, ax = pl.figure()
        ax.plot(result.t, np.degrees(result.theta), color=pl.COLORS["body"])
        ax.set_xlabel(pl.axis_label("time t", "s"))
        ax.set_ylabel(pl.axis_label("pitch θ (front down +)", "deg"))
        ax.set_title(title, fontsize=9)
        paths.append(pl.save_figure(fig, outdir / "pitch.png"))

        fig, ax = pl.figure()
        ax.plot(result.t, result.R1, color=pl.COLORS["front"], label="front R1")
        ax.plot(result.t, result.R2, color=pl.COLORS["rear"], label="rear R2")
        ax.axhline(0.0, color="k", lw=0.8)
        for wheel, tl in result.lift_off.items():
            if tl is not None:
                ax.axvline(
                    tl,
                    color=pl.COLORS[wheel],
                    ls="--",
                    lw=1.0,
                    label=f"{wheel} lift-off {tl:.3f} s",
                )
        ax.set_xlabel(pl.axis_label("time t", "s"))
        ax.set_ylabel(pl.axis_label("wheel load", "N"))
        ax.legend(loc="best")
        ax.set_title(title, fontsize=9)
        paths.append(pl.save_figure(fig, outdir / "wheel_loads.png"))
    return paths
