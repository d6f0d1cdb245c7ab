"""Comparison figures in the icsus style: time histories, mode shapes, Bode plots, tornado charts, heatmaps."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..plot import plotting as pl

__all__ = [
    "QUANTITIES",
    "time_histories",
    "mode_shapes",
    "bode_compare",
    "tornado",
    "heatmap",
    "model_color",
]

#: How each plotted quantity is labelled and scaled: name -> (label, display unit, factor from SI).
QUANTITIES: dict[str, tuple[str, str, float]] = {
    "y": ("heave y (up +)", "mm", 1e3),
    "theta": ("pitch θ (front down +)", "deg", 180.0 / math.pi),
    "R1": ("front load R1", "N", 1.0),
    "R2": ("rear load R2", "N", 1.0),
    "load_transfer": ("load transfer ΔR2", "N", 1.0),
    "yddot": ("heave accel. ÿ", "m/s²", 1.0),
    "Dh1": ("front travel Δh1", "mm", 1e3),
    "Dh2": ("rear travel Δh2", "mm", 1e3),
    "zr1": ("road, front zr1", "mm", 1e3),
    "zr2": ("road, rear zr2", "mm", 1e3),
    "Ft2": ("traction Ft2", "N", 1.0),
    "Fb1": ("front brake Fb1", "N", 1.0),
}

_MODEL_COLORS = {
    "thesis-as-printed": "#7f7f7f",
    "interconnected": "#1f77b4",
    "conventional": "#d62728",
    "hybrid": "#2ca02c",
}


def model_color(name: str) -> str:
    """The colour a model is drawn in on every comparison figure (stable across figures)."""
    return _MODEL_COLORS.get(name, pl.COLORS["other"])


def _label(q: str) -> str:
    label, unit, _ = QUANTITIES.get(q, (q, "SI", 1.0))
    return pl.axis_label(label, unit)


def time_histories(
    results: Sequence[Any],
    quantities: Sequence[str | tuple[str, Sequence[str]]],
    path: str | os.PathLike[str],
    *,
    labels: Sequence[str] | None = None,
    title: str = "",
    logy: Sequence[str] = (),
) -> Path:
    """One panel per quantity, one line per simulation, against time; written as a PNG.

    Parameters
    ----------
    results : sequence of SimResult
        Simulations (anything with ``t`` [s], ``model`` and ``result[name]`` in SI units).
    quantities : sequence of str or (str, sequence of str)
        State, input or output names, one panel each; a pair ``(name, models)`` draws only the
        results of those models in that panel (to keep a diverging run off the others' scale).
        Display units come from :data:`QUANTITIES` (heave in mm, pitch in degrees, ...).
    path : path-like
        PNG file to write (atomically).
    labels : sequence of str, optional
        Legend entries; default each result's model name.
    title : str
        Figure title.
    logy : sequence of str
        Quantities drawn as ``|value|`` on a logarithmic axis (for diverging runs).

    Returns
    -------
    Path
        The written file.
    """
    labels = list(labels) if labels is not None else [r.model for r in results]
    panels = [(q, None) if isinstance(q, str) else (q[0], tuple(q[1])) for q in quantities]
    with pl.style():
        fig, axes = pl.figure(
            len(panels), 1, sharex=True, squeeze=False, figsize=(7.5, 1.2 + 2.1 * len(panels))
        )
        for ax, (q, only) in zip(axes[:, 0], panels, strict=True):
            factor = QUANTITIES.get(q, (q, "", 1.0))[2]
            for r, lab in zip(results, labels, strict=True):
                if only is not None and r.model not in only:
                    continue
                v = factor * np.asarray(r[q])
                if q in logy:
                    ax.semilogy(r.t, np.abs(v), label=lab, color=model_color(r.model))
                else:
                    ax.plot(r.t, v, label=lab, color=model_color(r.model))
            ax.set_ylabel(("|" + _label(q) + "|") if q in logy else _label(q), fontsize=10)
            if only is not None:
                ax.legend(loc="best", fontsize=8)
        axes[-1, 0].set_xlabel(pl.axis_label("time t", "s"))
        if panels[0][1] is None:
            axes[0, 0].legend(loc="best", fontsize=8)
        fig.align_ylabels(axes[:, 0])
        if title:
            fig.suptitle(title, fontsize=11)
        return pl.save_figure(fig, path)


def mode_shapes(
    model: Any, params: Mapping[str, float], path: str | os.PathLike[str], *, title: str = ""
) -> Path:
    """The modes of ``model`` at static equilibrium drawn on the side view (frequency, ζ, node).

    Parameters
    ----------
    model : Model
        A rigid-wheel model with heave ``y`` and pitch ``theta`` coordinates.
    params : mapping
        Parameter set (SI); also gives the side-view geometry.
    path : path-like
        PNG file to write.
    title : str
        Prefix of each panel's title (default the model name).

    Returns
    -------
    Path
    """
    from ..analysis import modes as _modes
    from ..plot import sideview

    res = _modes.modes(model, params)
    geom = sideview.Geometry.from_params(params)
    labels = []
    for i, m in enumerate(res.modes, 1):
        if m.kind == "rigid":
            what = "rigid (zero stiffness), 0 Hz"
        else:
            what = f"{m.kind}, wn {m.wn_hz:.2f} Hz, ζ = {m.damping_ratio:.2f}"
        labels.append(f"{title or res.model} mode {i}: {what}")
    return sideview.mode_shape_diagram(
        geom,
        [m.shape for m in res.modes],
        labels,
        path,
        nodes=[m.node_m for m in res.modes],
    )


def bode_compare(
    frfs: Sequence[Any],
    pairs: Sequence[tuple[str, str]],
    path: str | os.PathLike[str],
    *,
    title: str = "",
    band_hz: tuple[float, float] | None = None,
) -> Path:
    """Magnitude of several models' frequency responses, one panel per (output, input) pair.

    Parameters
    ----------
    frfs : sequence of FRF
        Results of :func:`icsus.analysis.linear.frf` (``.f`` [Hz], ``.model``, ``frf(output, input)``).
    pairs : sequence of (output, input)
        The responses to draw; the y label carries the unit (e.g. m/m, rad/m, N/m).
    path : path-like
        PNG file to write.
    title : str
        Figure title.
    band_hz : (float, float), optional
        A frequency band shaded in every panel (e.g. the comfort band 1-1.5 Hz).

    Returns
    -------
    Path
    """
    with pl.style():
        fig, axes = pl.figure(1, len(pairs), squeeze=False, figsize=(4.6 * len(pairs), 3.8))
        for ax, (o, i) in zip(axes[0], pairs, strict=True):
            unit = "-"
            mags = [np.abs(r(o, i)) for r in frfs]
            top = max(float(np.max(mg)) for mg in mags)
            silent = []
            for r, mg in zip(frfs, mags, strict=True):
                unit = r.units[(o, i)]
                if np.max(mg) < 1e-9 * top:  # round-off only: the input does not reach the output
                    silent.append(r.model)
                    continue
                ax.loglog(r.f, mg, label=r.model, color=model_color(r.model))
            if silent:
                ax.text(
                    0.03,
                    0.04,
                    f"not excited (|H| < 1e-9 of the largest): {', '.join(silent)}",
                    transform=ax.transAxes,
                    fontsize=8,
                )
            if band_hz:
                ax.axvspan(*band_hz, color="0.85", zorder=0, label="comfort band")
            ax.set_xlabel(pl.axis_label("frequency f", "Hz"))
            ax.set_ylabel(pl.axis_label(f"|{o} / {i}|", unit))
            ax.set_title(f"{o} per unit {i}", fontsize=10)
        axes[0, 0].legend(loc="best", fontsize=8)
        if title:
            fig.suptitle(title, fontsize=11)
        return pl.save_figure(fig, path)


def tornado(
    names: Sequence[str],
    low: Sequence[float],
    high: Sequence[float],
    base: float,
    path: str | os.PathLike[str],
    *,
    xlabel: str,
    title: str = "",
    change: str = "±10 %",
    top: int = 10,
) -> Path:
    """A tornado chart: the figure of merit with each parameter low and high, largest swing on top.

    Parameters
    ----------
    names : sequence of str
        Parameter names.
    low, high : sequence of float
        The figure of merit with each parameter at its low and high value (same unit as ``base``).
    base : float
        The figure of merit at the nominal parameters.
    path : path-like
        PNG file to write.
    xlabel : str
        Axis label of the figure of merit, with its unit, e.g. ``"heave frequency [Hz]"``.
    title : str
        Figure title.
    change : str
        How low and high were obtained, for the legend (default ``"±10 %"``).
    top : int
        Number of parameters drawn.

    Returns
    -------
    Path
    """
    low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
    swing = np.abs(high - low)
    order = np.argsort(swing)[::-1][:top][::-1]
    with pl.style():
        fig, ax = pl.figure(figsize=(7.0, 0.45 * len(order) + 1.6))
        ypos = np.arange(len(order))
        ax.barh(
            ypos,
            low[order] - base,
            left=base,
            color=pl.COLORS["front"],
            label=f"parameter low ({change})",
        )
        ax.barh(
            ypos,
            high[order] - base,
            left=base,
            color=pl.COLORS["rear"],
            label=f"parameter high ({change})",
        )
        ax.axvline(base, color="k", lw=1)
        ax.set_yticks(ypos, [names[i] for i in order])
        ax.set_xlabel(xlabel)
        ax.set_ylabel("parameter")
        ax.legend(loc="lower right", fontsize=8)
        if title:
            ax.set_title(title, fontsize=10)
        return pl.save_figure(fig, path)


def heatmap(
    x: Sequence[float],
    y: Sequence[float],
    Z: np.ndarray,
    path: str | os.PathLike[str],
    *,
    xlabel: str,
    ylabel: str,
    zlabel: str,
    title: str = "",
    contours: Sequence[float] | None = None,
) -> Path:
    """A sweep over two parameters as a colour map, ``Z[j, i]`` at ``(x[i], y[j])``.

    Parameters
    ----------
    x, y : sequence of float
        Grid values of the two swept parameters (in the units given by the labels).
    Z : ndarray, shape (len(y), len(x))
        The figure of merit on the grid.
    path : path-like
        PNG file to write.
    xlabel, ylabel, zlabel : str
        Axis and colour-bar labels with units.
    title : str
        Figure title.
    contours : sequence of float, optional
        Levels of ``Z`` drawn as labelled contour lines (e.g. the comfort band edges).

    Returns
    -------
    Path
    """
    x, y, Z = np.asarray(x, float), np.asarray(y, float), np.asarray(Z, float)
    with pl.style():
        fig, ax = pl.figure(figsize=(6.4, 4.6))
        mesh = ax.pcolormesh(x, y, Z, shading="auto", cmap="viridis")
        cb = fig.colorbar(mesh, ax=ax)
        cb.set_label(zlabel)
        if contours is not None:
            cs = ax.contour(x, y, Z, levels=sorted(contours), colors="w", linewidths=1.2)
            ax.clabel(cs, fmt="%g", fontsize=8)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(False)
        if title:
            ax.set_title(title, fontsize=10)
        return pl.save_figure(fig, path)
