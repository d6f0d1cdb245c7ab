"""Section 2: modes of the corrected layouts at static equilibrium, at every model fidelity."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from .document import COMFORT_BAND_HZ, DESIGNS, Report, Section, figure_data, numbers_of

__all__ = [
    "ModesNumbers",
    "compute",
    "conclusions",
    "exact_pitch_divergence_rate",
    "in_comfort_band",
    "render",
    "SECTION",
]

#: Chassis modes are those below this frequency (wheel hop is above) [Hz].
CHASSIS_BELOW_HZ = 5.0


@dataclass
class ModesNumbers:
    """Modal figures of each layout (linear rigid) and of each fidelity.

    Attributes
    ----------
    modes : dict
        Layout name -> list of modes, each ``kind``, ``wn_hz``, ``damping_ratio``,
        ``node_m`` and ``shape`` (state name -> component).
    modes_fidelity : dict
        ``"layout/kinematics/wheels"`` -> list of modes, each ``kind``, ``wn_hz`` and
        ``eigenvalues_1_per_s`` (pairs [Re, Im]).
    """

    modes: dict[str, list[dict[str, Any]]]
    modes_fidelity: dict[str, list[dict[str, Any]]]
    figure_data: dict[str, Any] = figure_data()
    #: The exact interconnected model's pitch stiffness the linear model drops, by term
    #: (``lever_arm``, ``contact_shift``) [N*m/rad], and the pitch inertia ``I`` [kg*m**2].
    exact_pitch_stiffness: dict[str, float] = field(default_factory=dict)


def compute(ps: Any) -> ModesNumbers:
    """Modes of every layout: linear rigid, then linear tyred, exact rigid and exact tyred."""
    from ..analysis import modes as _modes
    from ..engine.model import model

    lin: dict[str, list[dict[str, Any]]] = {}
    for name in DESIGNS:
        lin[name] = [
            {
                "kind": md.kind,
                "wn_hz": md.wn_hz,
                "damping_ratio": md.damping_ratio,
                "node_m": md.node_m,
                "shape": dict(md.shape),
            }
            for md in _modes.modes(model(name), ps).modes
        ]
    fid: dict[str, list[dict[str, Any]]] = {}
    for name in DESIGNS:
        for kin, wheels in (("linear", "tyred"), ("exact", "rigid"), ("exact", "tyred")):
            res = _modes.modes(model(name, kinematics=kin, wheels=wheels), ps)
            fid[f"{name}/{kin}/{wheels}"] = [
                {
                    "kind": md.kind,
                    "wn_hz": md.wn_hz,
                    "eigenvalues_1_per_s": [[z.real, z.imag] for z in md.eigenvalues],
                }
                for md in res.modes
            ]
    from ..engine.statics import equilibrium

    st = equilibrium(model("interconnected", kinematics="exact"), ps).statics
    stiffness = {
        "lever_arm": float(st["pitch_stiffness_lever_arm"]),
        "contact_shift": float(st["pitch_stiffness_contact_shift"]),
        "I": float(ps["I"]),
    }
    return ModesNumbers(
        modes=lin, modes_fidelity=fid, figure_data={"params": ps}, exact_pitch_stiffness=stiffness
    )


def in_comfort_band(f_hz: float) -> bool:
    """Whether a frequency lies in the thesis's comfort band (§2), ends included."""
    lo, hi = COMFORT_BAND_HZ
    return lo <= f_hz <= hi


def exact_pitch_divergence_rate(nums: ModesNumbers) -> float | None:
    """The largest real part among the exact rigid interconnected model's divergent modes [1/s].

    ``None`` when that model has no divergent mode.
    """
    div = [
        md
        for md in nums.modes_fidelity.get("interconnected/exact/rigid", [])
        if md["kind"] == "divergent"
    ]
    if not div:
        return None
    return max(abs(z[0]) for md in div for z in md["eigenvalues_1_per_s"])


def conclusion_interconnected(nums: ModesNumbers) -> str:
    """What the single spring carries: the rigid pitch mode and the heave frequency."""
    ic = nums.modes["interconnected"]
    rigid = [md for md in ic if md["kind"] == "rigid"]
    osc = [md for md in ic if md["kind"] == "oscillatory"]
    lo, hi = COMFORT_BAND_HZ
    if rigid and osc:
        f = osc[0]["wn_hz"]
        where = "inside" if in_comfort_band(f) else "outside"
        return (
            f"The interconnected layout has {len(rigid)} rigid (zero-stiffness) mode, pure pitch, and "
            f"one heave mode at {f:.3f} Hz (ζ = {osc[0]['damping_ratio']:.3f}), {where} the thesis's "
            f"{lo:g}-{hi:g} Hz comfort band: the single spring carries the weight but not pitch."
        )
    return f"The interconnected layout has {len(rigid)} rigid and {len(osc)} oscillatory modes."


def conclusions(nums: ModesNumbers) -> list[str]:
    """Every conclusion of the section, in the order the report states them."""
    out = [conclusion_interconnected(nums)]
    rate = exact_pitch_divergence_rate(nums)
    if rate is not None:
        text = (
            "With exact kinematics the interconnected pitch mode is not merely rigid but divergent "
            f"(a real eigenvalue pair ±{rate:.2f} 1/s): the static wheel loads give a negative "
            "pitch stiffness that the thesis's Taylor form (and the linear model) drops"
        )
        k = nums.exact_pitch_stiffness
        if k:
            lever, shift = k["lever_arm"], k["contact_shift"]
            text += (
                f", {lever + shift:.0f} N·m/rad in two terms: {lever:.0f} N·m/rad because the "
                "lever arms r_i = l_i cos α_i change with the swingarm angles "
                f"(dR_i = R_i0 tan α_i dα_i) and {shift:.0f} N·m/rad because the contact points "
                "shift horizontally (R_i0·dX_i about the centre of mass); the lever-arm term alone "
                f"would give ±{math.sqrt(max(-lever, 0.0) / k['I']):.2f} 1/s"
            )
        out.append(text + ".")
    for name in ("conventional", "hybrid"):
        fs = [md["wn_hz"] for md in nums.modes[name] if md["kind"] == "oscillatory"]
        others = len(nums.modes[name]) - len(fs)
        if not fs:
            out.append(f"The {name} layout has no oscillatory mode.")
            continue
        out.append(
            f"The {name} layout has {len(fs)} oscillatory modes at "
            f"{', '.join(f'{f:.3f}' for f in fs)} Hz"
            + (f" and {others} non-oscillatory" if others else "")
            + f"; its lowest pitch-heave mode is "
            f"{'inside' if in_comfort_band(min(fs)) else 'outside'} the comfort band."
        )
    return out


def render(rep: Report, nums: ModesNumbers) -> None:
    """The modal table with side-view mode shapes, then the other fidelities."""
    from ..engine.model import model
    from . import figures

    rep.heading("2. Modes at static equilibrium")
    rows = []
    for name in DESIGNS:
        for i, md in enumerate(nums.modes[name], 1):
            rows.append(
                (
                    name,
                    i,
                    md["kind"],
                    md["wn_hz"],
                    md["damping_ratio"],
                    md["node_m"],
                    ", ".join(f"{k} {v:+.3f}" for k, v in md["shape"].items()),
                )
            )
        if "params" in nums.figure_data:
            path = figures.mode_shapes(
                model(name), nums.figure_data["params"], rep.figures / f"modes_{name}.png"
            )
            rep.figure(path, f"Mode shapes of the {name} layout, ± along each shape.")
    rep.table(
        (
            "layout",
            "mode",
            "kind",
            "wn [Hz]",
            "ζ [-]",
            "node [m fwd of CoM]",
            "shape (y [m], θ [rad])",
        ),
        rows,
    )
    texts = conclusions(nums)
    rep.conclude(texts[0])
    rows = []
    for key, mds in nums.modes_fidelity.items():
        body = [md for md in mds if md["kind"] != "oscillatory" or md["wn_hz"] < CHASSIS_BELOW_HZ]
        rows.append(
            (
                *key.split("/"),
                "; ".join(
                    f"{md['kind']} {md['wn_hz']:.3f} Hz"
                    if md["kind"] == "oscillatory"
                    else md["kind"]
                    for md in body
                ),
            )
        )
    rep.para(
        f"Chassis modes (below {CHASSIS_BELOW_HZ:g} Hz; wheel-hop modes omitted) at the other "
        "model fidelities:"
    )
    rep.table(("layout", "kinematics", "wheels", "chassis modes"), rows)
    for text in texts[1:]:
        rep.conclude(text)
    rep.numbers.update(numbers_of(nums))


SECTION = Section("modes", compute, render)
