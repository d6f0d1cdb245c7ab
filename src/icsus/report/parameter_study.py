"""Section 7: which parameters matter: AD elasticities as tornado charts, a k-c sweep as a heatmap."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .document import COMFORT_BAND_HZ, Report, Section, figure_data
from .modal import in_comfort_band

__all__ = ["SensitivityNumbers", "comfort_k_band", "compute", "conclusions", "render", "SECTION"]

#: The modes whose frequency is studied: (layout, mode index, what it is called).
STUDIED = (("interconnected", -1, "heave"), ("conventional", 0, "lowest"))


@dataclass
class SensitivityNumbers:
    """Elasticities of a mode frequency and the interconnection spring-damper sweep.

    Attributes
    ----------
    elasticities : dict
        Layout -> {"mode": what, "wn_hz": f0 (natural frequency |s|), "by_parameter": {name: d ln f / d ln p}}
        ordered by decreasing magnitude (g left out).
    k_N_per_m, c_N_s_per_m : list of float
        The sweep's grid of the interconnection spring and damper.
    heave_hz, heave_zeta : list of list of float
        Heave frequency and damping ratio on the grid (rows: c, columns: k).
    pitch_kinds : list of str
        The distinct kinds of the pitch mode over the whole grid.
    """

    elasticities: dict[str, dict[str, Any]]
    k_N_per_m: list[float]
    c_N_s_per_m: list[float]
    heave_hz: list[list[float]]
    heave_zeta: list[list[float]]
    pitch_kinds: list[str]
    figure_data: dict[str, Any] = figure_data()


def compute(ps: Any) -> SensitivityNumbers:
    """Elasticities by AD of the studied modes; the interconnected modes on a 31 x 25 k-c grid."""
    from ..analysis import modes as _modes
    from ..engine.model import model

    el_out: dict[str, dict[str, Any]] = {}
    for name, idx, what in STUDIED:
        m = model(name)
        sens = _modes.mode_sensitivities(m, ps)
        p = ps.vector(m.parameter_names)
        f0 = float(sens.modes.modes[idx].wn_hz)
        el = sens.wn_hz[idx] * p / f0  # d ln f / d ln p
        keep = [j for j, nm in enumerate(m.parameter_names) if nm != "g"]
        order = sorted(keep, key=lambda j: -abs(el[j]))
        el_out[name] = {
            "mode": what,
            "wn_hz": f0,
            "by_parameter": {m.parameter_names[j]: float(el[j]) for j in order},
        }
    m = model("interconnected")
    ks = np.linspace(30e3, 120e3, 31)
    cs = np.linspace(1e3, 10e3, 25)
    F = np.empty((cs.size, ks.size))
    Z = np.empty_like(F)
    kinds = set()
    for j, c in enumerate(cs):
        for i, k in enumerate(ks):
            res = _modes.modes(m, ps.with_values(k=float(k), c=float(c))).modes
            F[j, i], Z[j, i] = res[-1].wn_hz, res[-1].damping_ratio
            kinds.update(md.kind for md in res[:-1])
    return SensitivityNumbers(
        elasticities=el_out,
        k_N_per_m=ks.tolist(),
        c_N_s_per_m=cs.tolist(),
        heave_hz=F.tolist(),
        heave_zeta=Z.tolist(),
        pitch_kinds=sorted(kinds),
    )


def comfort_k_band(nums: SensitivityNumbers) -> tuple[float, float] | None:
    """The smallest and largest k [N/mm] whose heave frequency is in the comfort band for every c.

    ``None`` when no k on the grid is.
    """
    ks = np.asarray(nums.k_N_per_m)
    F = np.asarray(nums.heave_hz)
    ok = np.array([all(in_comfort_band(f) for f in F[:, i]) for i in range(ks.size)])
    if not ok.any():
        return None
    return float(ks[ok].min() / 1e3), float(ks[ok].max() / 1e3)


def heave_depends_on_c(nums: SensitivityNumbers, rtol: float = 1e-9) -> bool:
    """Whether the heave frequency changes along c anywhere on the grid."""
    F = np.asarray(nums.heave_hz)
    return bool(np.any(np.abs(F - F[0]) > rtol * np.abs(F[0])))


def conclusions(nums: SensitivityNumbers) -> list[str]:
    """The three largest elasticities of each studied mode, and the comfort range of k."""
    out = []
    for name, e in nums.elasticities.items():
        top = list(e["by_parameter"].items())[:3]
        out.append(
            f"The {name} {e['mode']}-mode frequency ({e['wn_hz']:.3f} Hz) is most sensitive "
            "to " + ", ".join(f"{t} (elasticity {v:+.2f})" for t, v in top) + "."
        )
    band = comfort_k_band(nums)
    lo, hi = COMFORT_BAND_HZ
    c_part = (
        ("it depends on c too" if heave_depends_on_c(nums) else "it does not depend on c")
        + "); the pitch mode "
        + (
            "stays rigid for every k and c."
            if nums.pitch_kinds == ["rigid"]
            else f"is {', '.join(nums.pitch_kinds)} on the grid."
        )
    )
    out.append(
        f"The interconnected heave frequency stays in the {lo:g}-{hi:g} Hz band for k between "
        f"{band[0]:.0f} and {band[1]:.0f} N/mm on this grid ({c_part}"
        if band
        else "No k on the grid puts the interconnected heave frequency in the comfort band "
        f"({c_part}"
    )
    return out


def render(rep: Report, nums: SensitivityNumbers) -> None:
    """Tornado charts, the k-c heatmap and the conclusions."""
    from . import figures

    rep.heading("7. Which parameters matter")
    texts = conclusions(nums)
    for (name, e), text in zip(nums.elasticities.items(), texts, strict=False):
        names = list(e["by_parameter"])
        el = np.array(list(e["by_parameter"].values()))
        f0 = e["wn_hz"]
        path = figures.tornado(
            names,
            f0 * (1 - 0.1 * el),
            f0 * (1 + 0.1 * el),
            f0,
            rep.figures / f"tornado_{name}.png",
            xlabel=f"{e['mode']} mode frequency [Hz] (first-order, from AD)",
            title=f"{name}: {e['mode']} mode frequency {f0:.3f} Hz, each parameter ±10 %",
        )
        rep.figure(path, f"Tornado chart of the {name} {e['mode']}-mode frequency.")
        rep.conclude(text)
    path = figures.heatmap(
        np.asarray(nums.k_N_per_m) / 1e3,
        np.asarray(nums.c_N_s_per_m) / 1e3,
        np.asarray(nums.heave_zeta),
        rep.figures / "sweep_k_c_interconnected.png",
        xlabel="interconnection spring k [N/mm]",
        ylabel="interconnection damper c [kN·s/m]",
        zlabel="heave damping ratio ζ [-]",
        title="interconnected: heave damping ratio (white: levels of ζ)",
        contours=[0.2, 0.3, 0.5, 0.7, 1.0],
    )
    rep.figure(path, "Sweep of the interconnection spring and damper: heave damping ratio.")
    rep.conclude(texts[-1])
    rep.numbers["sensitivity"] = {
        **{name: e["by_parameter"] for name, e in nums.elasticities.items()},
        "k_band_for_comfort_N_per_mm": comfort_k_band(nums),
    }


SECTION = Section("sensitivity", compute, render)
