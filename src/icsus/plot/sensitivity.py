"""Figure of a local sensitivity (:mod:`icsus.analysis.sensitivity`): the elasticity tornado."""

from __future__ import annotations

import math
import os

from ..analysis.sensitivity import Sensitivity
from ..io import atomic_path

__all__ = ["tornado_plot"]


def tornado_plot(s: Sensitivity, folder: str | os.PathLike) -> str:
    """The elasticities [-] of ``s.metric`` to at most 15 parameters, largest on top, as the
    PNG ``folder/tornado_<metric>.png`` (the folder is made; the file written atomically).

    ``s`` is a :class:`icsus.analysis.sensitivity.Sensitivity`; a parameter with a non-finite
    elasticity is left out. Returns the file's path.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [n for n in s.ranked() if math.isfinite(s.elasticity[n])][:15][::-1]
    fig, ax = plt.subplots(figsize=(6, 0.35 * len(names) + 1.2))
    ax.barh(names, [s.elasticity[n] for n in names], color="tab:blue")
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel(f"elasticity of {s.metric}  (p/metric * dmetric/dp)")
    fig.tight_layout()
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, f"tornado_{s.metric}.png")
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=120)
    finally:
        plt.close(fig)
    return path
