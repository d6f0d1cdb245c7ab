"""Figures of the steering linkage (:mod:`icsus.analysis.steering`): the 3D view, steer and bump steer curves."""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np

from ..analysis.steering import Linkage, SteeringResult

__all__ = ["plot_linkage", "plot_curves", "plot_travel_curves"]


def plot_linkage(res: SteeringResult, path: str | os.PathLike[str]) -> None:
    """3D view of the linkage straight ahead at full droop, static and full bump."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io import atomic_path

    lk = Linkage(res.geometry)
    fig = plt.figure(figsize=(7.5, 6.0))
    ax = fig.add_subplot(projection="3d")
    j0 = int(np.argmin(np.abs(res.phi)))
    picks = [0, int(np.argmin(np.abs(res.travel))), len(res.travel) - 1]
    chains = [("pivot", "axle"), ("axle", "kingpin"), ("head", "b")]
    if "carrier" in lk.mod.POINT_NAMES:  # the parallelogram: lower arm, upright, upper arm
        chains[0] = ("pivot", "carrier")
        chains += [("carrier", "upper_joint"), ("carrier", "kingpin")]
    for _, a, b in (*lk.mod.RODS, *lk.mod.MIRRORED_RODS, *lk.mod.LINKS):
        chains.append((a, b))
    if "relay" in lk.mod.POINT_NAMES:
        chains += [("relay", "d"), ("relay", "e")]
    chains.append(("kingpin", "f"))
    chains += [
        (c, j + "m") for c, j in (("head", "b"), ("relay", "d"), ("relay", "e"), ("kingpin", "f"))
    ]
    lows, highs = [], []
    for i, colour in zip(picks, ("tab:blue", "black", "tab:red"), strict=False):
        q = np.array([res.grids[n][i, j0] for n in lk.mod.Q_NAMES])
        pts = lk.points(q, float(res.phi[j0]), float(res.travel[i]))
        for a, b in chains:
            if a in pts and b in pts:
                xyz = np.c_[pts[a], pts[b]]
                ax.plot(xyz[0], xyz[1], xyz[2], color=colour, lw=1.5, marker="o", ms=2.5)
                lows.append(xyz.min(axis=1))
                highs.append(xyz.max(axis=1))
        ax.plot([], [], color=colour, label=f"travel {res.travel[i] * 1e3:+.0f} mm")
    span = np.max(highs, axis=0) - np.min(lows, axis=0)
    ax.set_box_aspect(tuple(np.maximum(span, 0.05 * span.max())))  # true proportions
    from matplotlib.ticker import MaxNLocator

    for axis, share in ((ax.xaxis, span[0]), (ax.yaxis, span[1]), (ax.zaxis, span[2])):
        # a few ticks on a short axis, so the labels of the narrow y span do not overlap
        axis.set_major_locator(MaxNLocator(max(2, int(round(6 * share / span.max())))))
    ax.set_xlabel("x forward [m]")
    ax.set_ylabel("y left [m]")
    ax.set_zlabel("z up [m]")
    ax.set_title(f"steering linkage {res.layout}, straight ahead")
    ax.legend(loc="upper left")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)


def plot_curves(res: SteeringResult, path: str | os.PathLike[str]) -> None:
    """Steer angle against wheel travel at several handlebar angles, and bump steer."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io import atomic_path

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    n = len(res.phi)
    for j in sorted({0, n // 4, n // 2, 3 * n // 4, n - 1}):
        lab = f"phi_h {np.degrees(res.phi[j]):+.0f} deg"
        a1.plot(
            res.travel * 1e3,
            np.degrees(
                res.grids["delta"][:, j] - res.grids["delta"][:, j][np.argmin(np.abs(res.travel))]
            ),
            label=lab,
        )
        a2.plot(res.travel * 1e3, np.degrees(res.grids["bump_steer"][:, j]) * 0.01, label=lab)
    a1.set_xlabel("wheel travel [mm], bump positive")
    a1.set_ylabel("delta - delta(static) [deg]")
    a1.set_title("steer angle against travel")
    a2.set_xlabel("wheel travel [mm], bump positive")
    a2.set_ylabel("bump steer [deg per 10 mm]")
    a2.set_title("bump steer")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)


def plot_travel_curves(results: Mapping[str, SteeringResult], path: str | os.PathLike[str]) -> None:
    """Bump steer (straight ahead and at both locks), trail and caster against travel, per design."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io import atomic_path

    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for (label, res), colour in zip(
        results.items(), plt.rcParams["axes.prop_cycle"].by_key()["color"], strict=False
    ):
        s = res.travel * 1e3
        b = np.degrees(res.grids["bump_steer"]) * 0.01
        axes[0].plot(s, b[:, res.j0], color=colour, label=f"{label}, straight ahead")
        axes[0].plot(s, b[:, 0], color=colour, ls="--", lw=1, label=f"{label}, at the locks")
        axes[0].plot(s, b[:, -1], color=colour, ls="--", lw=1)
        axes[1].plot(s, res.grids["trail"][:, res.j0] * 1e3, color=colour, label=label)
        axes[2].plot(s, np.degrees(res.grids["caster"][:, res.j0]), color=colour, label=label)
    for ax, ylab, title in zip(
        axes,
        ("bump steer [deg per 10 mm]", "trail [mm]", "caster [deg]"),
        ("bump steer", "trail, handlebar straight", "caster"),
        strict=True,
    ):
        ax.set_xlabel("wheel travel [mm], bump positive")
        ax.set_ylabel(ylab)
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
