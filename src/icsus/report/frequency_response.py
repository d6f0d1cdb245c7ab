"""Section 6: Bode magnitude of heave, pitch and front load per unit road height."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .document import COMFORT_BAND_HZ, DESIGNS, Report, Section, figure_data

__all__ = ["FrequencyResponseNumbers", "compute", "conclusions", "render", "SECTION"]


@dataclass
class FrequencyResponseNumbers:
    """The heave resonance of each layout under road input.

    Attributes
    ----------
    v_m_s : float
        Forward speed (sets the rear wheel's delay) [m/s].
    layouts : dict
        Layout -> ``heave_peak_hz`` and ``heave_peak_gain_m_per_m`` of |y/road|.
    """

    v_m_s: float
    layouts: dict[str, dict[str, float]]
    figure_data: dict[str, Any] = figure_data()


def compute(ps: Any) -> FrequencyResponseNumbers:
    """Frequency responses on 300 log-spaced points, 0.1-31.6 Hz, at 20 m/s."""
    from ..analysis import linear

    v = 20.0
    f = np.logspace(-1, 1.5, 300)
    frfs = [linear.frf(n, ps, ["road"], ["y", "theta", "R1"], f, v=v) for n in DESIGNS]
    layouts = {}
    for r in frfs:
        mag = np.abs(r("y", "road"))
        k = int(np.argmax(mag))
        layouts[r.model] = {"heave_peak_hz": float(f[k]), "heave_peak_gain_m_per_m": float(mag[k])}
    return FrequencyResponseNumbers(v_m_s=v, layouts=layouts, figure_data={"frfs": frfs})


def conclusions(nums: FrequencyResponseNumbers) -> list[str]:
    """The heave resonance of every layout."""
    return [
        f"Heave resonance per unit road height (at {nums.v_m_s:g} m/s): "
        + "; ".join(
            f"{n} {d['heave_peak_gain_m_per_m']:.2f} m/m at {d['heave_peak_hz']:.2f} Hz"
            for n, d in nums.layouts.items()
        )
        + "."
    ]


def render(rep: Report, nums: FrequencyResponseNumbers) -> None:
    """The Bode figure and the conclusion."""
    from . import figures

    rep.heading("6. Frequency response to the road")
    if "frfs" in nums.figure_data:
        path = figures.bode_compare(
            nums.figure_data["frfs"],
            [("y", "road"), ("theta", "road"), ("R1", "road")],
            rep.figures / "bode_road.png",
            title=f"Response to road height at {nums.v_m_s:g} m/s (rear delayed by a wheelbase)",
            band_hz=COMFORT_BAND_HZ,
        )
        rep.figure(
            path, "Magnitude of heave, pitch and front-load response per metre of road height."
        )
    for text in conclusions(nums):
        rep.conclude(text)
    rep.numbers["frequency_response"] = nums.layouts


SECTION = Section("frequency response", compute, render)
