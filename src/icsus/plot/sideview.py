"""Side view of the motorcycle (chassis, swingarms, wheels): frame strips, GIF animations, mode diagrams."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import IcsusError

__all__ = ["Geometry", "Pose", "pose", "draw", "frame_strip", "animate", "mode_shape_diagram"]


@dataclass(frozen=True)
class Geometry:
    """Side-view geometry in the chassis frame: x forward, z up, origin at the sprung centre of mass.

    Attributes (all metres): ``L1, L2`` horizontal distances to the contacts, ``H`` centre-of-mass
    height, ``l1, l2`` swingarm lengths, ``rho1, rho2`` wheel radii, ``xp1, zp1, xp2, zp2`` pivots.
    """

    L1: float
    L2: float
    H: float
    l1: float
    l2: float
    rho1: float
    rho2: float
    xp1: float
    zp1: float
    xp2: float
    zp2: float

    @classmethod
    def from_params(cls, params: Mapping[str, float]) -> Geometry:
        """Geometry from a parameter set; pivots default to the thesis geometry (r_i, alpha_i)."""
        try:
            L1, L2, H = float(params["L1"]), float(params["L2"]), float(params["H"])
            l1, l2 = float(params["l1"]), float(params["l2"])
            a1, a2 = float(params["alpha1"]), float(params["alpha2"])
        except KeyError as exc:
            raise IcsusError(f"side view needs parameter {exc.args[0]}") from None
        rho1 = float(params.get("rho1", 0.3))
        rho2 = float(params.get("rho2", 0.3))
        r1 = float(params.get("r1", l1 * math.cos(a1)))
        r2 = float(params.get("r2", l2 * math.cos(a2)))
        xp1 = float(params.get("xp1", L1 - r1))
        xp2 = float(params.get("xp2", -L2 + r2))
        zp1 = float(params.get("zp1", -H + rho1 + l1 * math.sin(a1)))
        zp2 = float(params.get("zp2", -H + rho2 + l2 * math.sin(a2)))
        return cls(L1, L2, H, l1, l2, rho1, rho2, xp1, zp1, xp2, zp2)


@dataclass(frozen=True)
class Pose:
    """World coordinates (x forward, z up; ground at z = -H at rest) of the drawn points."""

    chassis: np.ndarray  # (n, 2) outline
    com: np.ndarray
    pivots: tuple[np.ndarray, np.ndarray]
    axles: tuple[np.ndarray, np.ndarray]
    radii: tuple[float, float]
    ground: float


def _rot(theta: float) -> np.ndarray:
    # theta positive front down: a clockwise rotation in the x-forward, z-up plane
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, s], [-s, c]])


def pose(geom: Geometry, y: float, theta: float, zr1: float = 0.0, zr2: float = 0.0) -> Pose:
    """Place the chassis at heave ``y`` (m) and pitch ``theta`` (rad, front down positive).

    The wheels stay on the road (axle height ``rho_i + zr_i`` above the ground); each axle lies on a
    circle of radius l_i about its pivot, ahead of the front pivot and behind the rear one.
    """
    R = _rot(theta)
    off = np.array([0.0, y])
    ground = -geom.H
    pts = np.array(
        [
            [geom.xp2, geom.zp2],
            [geom.xp2 - 0.05, geom.zp2 + 0.35],
            [-0.35, 0.45],
            [0.15, 0.40],
            [geom.xp1 + 0.05, geom.zp1 + 0.55],
            [geom.xp1, geom.zp1],
            [0.0, -0.25],
        ]
    )
    chassis = pts @ R.T + off
    pivots = tuple(
        np.array([x, z]) @ R.T + off for x, z in ((geom.xp1, geom.zp1), (geom.xp2, geom.zp2))
    )
    axles = []
    for i, (p, l, rho, zr, sgn) in enumerate(
        ((pivots[0], geom.l1, geom.rho1, zr1, 1.0), (pivots[1], geom.l2, geom.rho2, zr2, -1.0))
    ):
        za = ground + rho + zr
        dz = p[1] - za
        if abs(dz) > l:
            raise IcsusError(
                f"wheel {i + 1} cannot reach the road at this pose (|pivot height| > l{i + 1})"
            )
        axles.append(np.array([p[0] + sgn * math.sqrt(l * l - dz * dz), za]))
    return Pose(chassis, off.copy(), pivots, (axles[0], axles[1]), (geom.rho1, geom.rho2), ground)


def draw(ax, p: Pose, *, color: str = "C0", alpha: float = 1.0, label: str | None = None) -> list:
    """Draw one pose on a matplotlib axis; returns its artists (:func:`_move` places them
    at another pose)."""
    from matplotlib.patches import Circle, Polygon

    arts = [
        ax.add_patch(
            Polygon(p.chassis, closed=True, fill=True, alpha=0.25 * alpha, color=color, label=label)
        ),
        ax.add_patch(Polygon(p.chassis, closed=True, fill=False, alpha=alpha, color=color)),
    ]
    for piv, axle, rho in zip(p.pivots, p.axles, p.radii, strict=True):
        (arm,) = ax.plot([piv[0], axle[0]], [piv[1], axle[1]], color=color, lw=3, alpha=alpha)
        wheel = ax.add_patch(Circle(tuple(axle), rho, fill=False, lw=2, color=color, alpha=alpha))
        (pivot,) = ax.plot(*piv, "o", color=color, ms=4, alpha=alpha)
        arts += [arm, wheel, pivot]
    (com,) = ax.plot(*p.com, "+", color="k", ms=10, alpha=alpha)
    arts += [com, ax.axhline(p.ground, color="0.3", lw=1)]
    return arts


def _move(arts: list, p: Pose) -> None:
    """Put the artists :func:`draw` returned at the pose ``p`` (the same radii)."""
    arts[0].set_xy(p.chassis)
    arts[1].set_xy(p.chassis)
    for w, (piv, axle) in enumerate(zip(p.pivots, p.axles, strict=True)):
        arm, wheel, pivot = arts[2 + 3 * w : 5 + 3 * w]
        arm.set_data([piv[0], axle[0]], [piv[1], axle[1]])
        wheel.set_center(tuple(axle))
        pivot.set_data([piv[0]], [piv[1]])
    arts[-2].set_data([p.com[0]], [p.com[1]])
    arts[-1].set_ydata([p.ground, p.ground])


def _frame_axes(ax, geom: Geometry) -> None:
    ax.set_aspect("equal")
    ax.set_xlim(-geom.L2 - 0.5, geom.L1 + 0.5)
    ax.set_ylim(-geom.H - 0.1, 0.8)
    ax.set_xlabel("x forward from the centre of mass [m]")
    ax.set_ylabel("z [m]")


def _atomic_save(fig, path: Path, **kw) -> Path:
    from ..io import atomic_path

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, **kw)
    return path


def frame_strip(
    geom: Geometry,
    t: Sequence[float],
    y: Sequence[float],
    theta: Sequence[float],
    path: str | Path,
    *,
    frames: int = 5,
    zr1: Sequence[float] | None = None,
    zr2: Sequence[float] | None = None,
    exaggerate: float = 1.0,
    title: str = "",
) -> Path:
    """A PNG strip of ``frames`` side views at evenly spaced times; motion scaled by ``exaggerate``."""
    import matplotlib.pyplot as plt

    t = np.asarray(t, dtype=float)
    idx = np.linspace(0, len(t) - 1, frames).round().astype(int)
    fig, axes = plt.subplots(1, frames, figsize=(3.2 * frames, 3.0), sharey=True)
    axes = np.atleast_1d(axes)
    for ax, i in zip(axes, idx, strict=True):
        z1 = 0.0 if zr1 is None else exaggerate * zr1[i]
        z2 = 0.0 if zr2 is None else exaggerate * zr2[i]
        draw(ax, pose(geom, 0.0, 0.0), color="0.6", alpha=0.5)
        draw(ax, pose(geom, exaggerate * y[i], exaggerate * theta[i], z1, z2), color="C0")
        _frame_axes(ax, geom)
        ax.set_title(f"t = {t[i]:.2f} s", fontsize=9)
    if title:
        fig.suptitle(title + (f" (motion x{exaggerate:g})" if exaggerate != 1 else ""))
    fig.tight_layout()
    out = _atomic_save(fig, Path(path), dpi=110)
    plt.close(fig)
    return out


def animate(
    geom: Geometry,
    t: Sequence[float],
    y: Sequence[float],
    theta: Sequence[float],
    path: str | Path,
    *,
    fps: int = 10,
    max_frames: int = 60,
    exaggerate: float = 1.0,
    title: str = "",
) -> Path:
    """A GIF of the side view during a manoeuvre (matplotlib + Pillow)."""
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    t = np.asarray(t, dtype=float)
    idx = np.linspace(0, len(t) - 1, min(max_frames, len(t))).round().astype(int)
    fig, ax = plt.subplots(figsize=(5, 3.2))

    # the rest pose and the axes once; each frame moves the pose's artists and retitles
    draw(ax, pose(geom, 0.0, 0.0), color="0.6", alpha=0.5)
    moving = draw(ax, pose(geom, exaggerate * y[idx[0]], exaggerate * theta[idx[0]]), color="C0")
    _frame_axes(ax, geom)
    heading = ax.set_title("", fontsize=9)

    def frame(k: int):
        i = idx[k]
        _move(moving, pose(geom, exaggerate * y[i], exaggerate * theta[i]))
        heading.set_text(
            f"{title} t = {t[i]:.2f} s" + (f" (x{exaggerate:g})" if exaggerate != 1 else "")
        )
        return []

    anim = FuncAnimation(fig, frame, frames=len(idx), blit=False)
    from ..io import atomic_path

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with atomic_path(path) as tmp:
            anim.save(tmp, writer=PillowWriter(fps=fps))
    finally:
        plt.close(fig)
    return path


def mode_shape_diagram(
    geom: Geometry,
    shapes: Sequence[Mapping[str, float]],
    labels: Sequence[str],
    path: str | Path,
    *,
    amplitude_m: float = 0.08,
    nodes: Sequence[float | None] | None = None,
) -> Path:
    """Each mode as the chassis outline displaced along its shape (y [m], theta [rad]) with its node.

    The shape is scaled so the largest point displacement of the chassis outline is ``amplitude_m``.
    """
    import matplotlib.pyplot as plt

    n = len(shapes)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.2), squeeze=False)
    for j, (ax, shape, lab) in enumerate(zip(axes[0], shapes, labels, strict=True)):
        y, th = float(shape.get("y", 0.0)), float(shape.get("theta", 0.0))
        reach = abs(y) + max(geom.L1, geom.L2) * abs(th)
        s = amplitude_m / reach if reach > 0 else 0.0
        draw(ax, pose(geom, 0.0, 0.0), color="0.6", alpha=0.5)
        for sign, col in ((1.0, "C0"), (-1.0, "C3")):
            draw(ax, pose(geom, sign * s * y, sign * s * th), color=col, alpha=0.8)
        node = None if nodes is None else nodes[j]
        if node is not None and math.isfinite(node) and abs(node) < 5:
            ax.axvline(node, color="k", ls="--", lw=1)
            ax.annotate(f"node {node:+.2f} m", (node, 0.65), ha="center", fontsize=8)
        _frame_axes(ax, geom)
        ax.set_title(lab, fontsize=9)
    fig.tight_layout()
    out = _atomic_save(fig, Path(path), dpi=110)
    plt.close(fig)
    return out
