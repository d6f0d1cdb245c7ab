"""Figures of the ride analysis (:mod:`icsus.analysis.ride`): response PSDs, layout comparisons, carpet plots."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

from ..analysis.ride import RIDE_QUANTITIES, RideResult
from ..errors import IcsusError
from . import plotting as pl

__all__ = ["plot_ride", "carpet_plot", "psd_compare_plot"]


def plot_ride(result: RideResult, path: str | os.PathLike) -> Path:
    """Log-log PSDs of the seat accelerations, wheel loads and travel, as a PNG.

    Parameters
    ----------
    result : RideResult
        One ride run (:func:`icsus.analysis.ride.ride`); its PSDs over ``result.f`` [Hz] in
        [unit^2/Hz] of each quantity's unit (:data:`icsus.analysis.ride.RIDE_QUANTITIES`).
    path : path-like
        The PNG to write (atomically; its folder is made).

    Returns
    -------
    Path
        ``path``. (``RideResult.plot(path)`` before the figures left the analysis.)
    """
    groups = (
        ("acceleration", ("cg_accel", "seat_accel", "seat_wk_accel", "seat_wd_accel_x")),
        ("dynamic load coefficient", ("R1_dlc", "R2_dlc")),
        ("suspension travel", ("travel1", "travel2")),
    )
    with pl.style():
        fig, axes = pl.figure(1, len(groups), squeeze=False, figsize=(15, 4))
        for ax, (title, names) in zip(axes[0], groups, strict=True):
            for k in names:
                if k in result.psd and math.isfinite(result.rms[k]):
                    ax.loglog(result.f, result.psd[k], label=f"{k}: RMS {result.rms[k]:.3g}")
            ax.set_xlabel(pl.axis_label("frequency f", "Hz"))
            ax.set_ylabel(f"PSD [({RIDE_QUANTITIES[names[0]][0]})^2/Hz]")
            ax.set_title(title, fontsize=10)
            ax.legend(loc="best", fontsize=8)
        fig.suptitle(
            f"{result.model}: ISO 8608 class {result.road_class}, {result.speed:g} m/s "
            f"({result.method}, {result.band[0]:g}-{result.band[1]:g} Hz)",
            fontsize=11,
        )
        return pl.save_figure(fig, path)


def carpet_plot(ds, path: str | os.PathLike, *, title: str | None = None) -> Path:
    """Carpet plot of :func:`icsus.analysis.ride.ride_carpet`: seat Wk RMS [m/s^2] against the
    worse wheel's DLC [-], as a PNG.

    ``ds`` is one carpet dataset or a sequence of them (e.g. each layout over its own
    parameters). One curve per value of each parameter (the carpet's threads: solid with the
    first parameter fixed, dashed with the second), one colour per layout. ``title`` replaces
    the first dataset's title. Returns ``path``.
    """
    sets = [ds] if hasattr(ds, "data_vars") else list(ds)
    with pl.style():
        fig, ax = pl.figure(1, 1, figsize=(7.5, 5.5))
        colour = 0
        for one in sets:
            n1, n2 = (d for d in one["seat_wk_accel"].dims if d != "layout")
            for lay in one["layout"].values:
                c = f"C{colour}"
                colour += 1
                x = one["dlc_max"].sel(layout=lay).values
                y = one["seat_wk_accel"].sel(layout=lay).values
                for a in range(x.shape[0]):
                    ax.plot(x[a], y[a], "-", color=c, lw=1.0)
                for b in range(x.shape[1]):
                    ax.plot(x[:, b], y[:, b], "--", color=c, lw=0.8)
                ax.plot(x.ravel(), y.ravel(), "o", color=c, ms=3, label=f"{lay} ({n1}, {n2})")
                for a, b in ((0, 0), (-1, -1)):
                    ax.annotate(
                        f"{n1}={one[n1].values[a]:.3g}\n{n2}={one[n2].values[b]:.3g}",
                        (x[a, b], y[a, b]),
                        fontsize=7,
                        color=c,
                    )
        ax.set_xlabel("dynamic load coefficient of the worse wheel, sigma(R)/R_static [-]")
        ax.set_ylabel(pl.axis_label("seat acceleration, Wk weighted RMS", "m/s^2"))
        ax.set_title(
            title
            or f"{sets[0].attrs.get('title', 'ride carpet')}\nsolid: first parameter fixed, "
            "dashed: second fixed",
            fontsize=10,
        )
        ax.legend(loc="best", fontsize=8)
        return pl.save_figure(fig, path)


def psd_compare_plot(results: Sequence[RideResult], quantity: str, path: str | os.PathLike) -> Path:
    """Log-log PSD [unit^2/Hz] of one ride quantity against frequency [Hz] for several results
    (e.g. layouts), as a PNG; returns ``path``.

    Raises
    ------
    IcsusError
        When ``quantity`` is not one of :data:`icsus.analysis.ride.RIDE_QUANTITIES` (nothing
        is written).
    """
    if quantity not in RIDE_QUANTITIES:
        raise IcsusError(
            f"unknown ride quantity {quantity!r}; choose from {', '.join(RIDE_QUANTITIES)}"
        )
    unit, meaning = RIDE_QUANTITIES[quantity]
    with pl.style():
        fig, ax = pl.figure(1, 1, figsize=(7.5, 4.5))
        for r in results:
            rms = r.rms[quantity]
            label = f"{r.model}: RMS " + ("inf" if math.isinf(rms) else f"{rms:.3g} {unit}")
            ax.loglog(r.f, r.psd[quantity], label=label)
        ax.set_xlabel(pl.axis_label("frequency f", "Hz"))
        ax.set_ylabel(f"PSD [({unit})^2/Hz]")
        r0 = results[0]
        ax.set_title(f"{meaning}: ISO 8608 class {r0.road_class} at {r0.speed:g} m/s", fontsize=10)
        ax.legend(loc="best", fontsize=8)
        return pl.save_figure(fig, path)
