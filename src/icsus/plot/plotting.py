"""One plotting style for every icsus figure: matplotlib Agg, legible fonts, units on axes, atomic PNGs."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["STYLE", "style", "figure", "save_figure", "axis_label", "COLORS"]

#: rcParams shared by all icsus figures.
STYLE = {
    "figure.figsize": (7.0, 4.2),
    "figure.dpi": 110,
    "savefig.dpi": 150,
    "font.size": 11,
    "axes.titlesize": 12,
    "axes.labelsize": 11,
    "legend.fontsize": 10,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "lines.linewidth": 1.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
}

#: Colours: front (1) and rear (2) wheel, then others.
COLORS = {"front": "#1f77b4", "rear": "#d62728", "body": "#2ca02c", "other": "#7f7f7f"}


@contextmanager
def style() -> Iterator[None]:
    """Context in which figures use the icsus style."""
    with plt.rc_context(STYLE):
        yield


def axis_label(quantity: str, unit: str) -> str:
    """``"quantity [unit]"`` (``[-]`` for dimensionless)."""
    return f"{quantity} [{unit or '-'}]"


def figure(nrows: int = 1, ncols: int = 1, **kw):
    """A new figure and axes in the icsus style (call inside :func:`style`)."""
    return plt.subplots(nrows, ncols, constrained_layout=True, **kw)


def save_figure(fig, path: str | os.PathLike) -> Path:
    """Write ``fig`` as PNG to ``path`` atomically (temporary file + ``os.replace``) and close it."""
    from ..io import atomic_path

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png")
    finally:
        plt.close(fig)
    return path
