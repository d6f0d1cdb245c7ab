"""Last section: the three layouts on the built-in sets `sport` and `sport-chain`, and where they differ."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .document import DESIGNS, Report, Section, numbers_of

__all__ = [
    "SETS",
    "REALISTIC_BAND_HZ",
    "SetsNumbers",
    "compute",
    "conclusions",
    "direction",
    "render",
    "SECTION",
]

#: The built-in sets compared (whatever set the rest of the report runs on).
SETS = ("sport", "sport-chain")
#: Bounce and pitch frequencies of real sport bikes, the target of `sport-chain` [Hz].
REALISTIC_BAND_HZ = (1.5, 2.5)
#: Road of the comfort comparison: ISO 8608 class, speed [m/s], wheels (as section 8).
ROAD_CLASS, SPEED, WHEELS = "C", 20.0, "tyred"
#: A steady suspension travel below this is no travel at all [m].
NO_TRAVEL_M = 1e-4


@dataclass
class SetsNumbers:
    """Per built-in set: its geometry figures and, per layout, modes, steady travel and comfort.

    Attributes
    ----------
    road : dict
        ``cls``, ``v_m_s``, ``wheels`` of the comfort comparison.
    sets : dict
        Set -> ``drive`` (the set's rear drive), ``model_drive`` (the drive the generated models
        compute with: ``shaft`` until they take the sprocket geometry), ``anti_squat_pct``,
        ``anti_dive_pct``, ``Ft2_N``, ``Fb1_N`` and ``layouts``:
        layout -> ``heave_hz``, ``pitch_hz`` (undamped, rigid wheels; 0 for a rigid mode),
        ``traction_travel2_m`` and ``braking_travel1_m`` (steady rear travel under the set's
        traction force, front travel under its front brake force, linear model with rigid
        wheels, extension positive; None where a rigid pitch mode leaves no steady state),
        ``traction_theta_deg``, ``braking_theta_deg`` (steady pitch, front down positive, or
        None), ``seat_wk_accel`` [m/s^2] (spectral, at the seat) and ``dlc_max`` (worse wheel).
    """

    road: dict[str, Any]
    sets: dict[str, dict[str, Any]]


def _steady(name: str, ps: Any) -> dict[str, float | None]:
    """Steady travel and pitch under the set's traction and front brake forces, by static gain."""
    import math

    from ..analysis.linear import linearize
    from ..errors import IcsusError

    ss = linearize(name, ps)
    try:
        G = ss.static_gain()
    except IcsusError:  # a rigid-body mode: no steady state under a pitching moment
        return dict.fromkeys(
            ("traction_travel2_m", "traction_theta_deg", "braking_travel1_m", "braking_theta_deg")
        )
    out, inp = ss.output_names.index, ss.input_names.index
    ft, fb = float(ps["Ft2"]), float(ps["Fb1"])
    return {
        "traction_travel2_m": float(G[out("Dh2"), inp("Ft2")] * ft),
        "traction_theta_deg": math.degrees(G[out("theta"), inp("Ft2")] * ft),
        "braking_travel1_m": float(G[out("Dh1"), inp("Fb1")] * fb),
        "braking_theta_deg": math.degrees(G[out("theta"), inp("Fb1")] * fb),
    }


def compute(ps: Any) -> SetsNumbers:
    """Every figure of the comparison on each of :data:`SETS` (``ps`` is not used)."""
    from ..analysis import ride
    from ..analysis.checkup import checkup
    from ..engine.model import model
    from ..params import builtin

    sets = {}
    for set_name in SETS:
        p = builtin(set_name)
        ck = checkup(p)
        modes = {c.layout: c for c in ck.layouts}
        layouts = {}
        for name in DESIGNS:
            r = ride.ride_spectral(model(name, wheels=WHEELS), p, ROAD_CLASS, SPEED).rms
            layouts[name] = {
                "heave_hz": modes[name].heave_hz,
                "pitch_hz": modes[name].pitch_hz,
                **_steady(name, p),
                "seat_wk_accel": float(r["seat_wk_accel"]),
                "dlc_max": float(max(r["R1_dlc"], r["R2_dlc"])),
            }
        takes_chain = "xs2" in model("conventional").parameter_names
        sets[set_name] = {
            "drive": p.drive,
            "model_drive": p.drive if takes_chain else "shaft",
            "anti_squat_pct": ck.anti_squat_pct,
            "anti_dive_pct": ck.anti_dive_pct,
            "Ft2_N": float(p["Ft2"]),
            "Fb1_N": float(p["Fb1"]),
            "layouts": layouts,
        }
    return SetsNumbers(road={"cls": ROAD_CLASS, "v_m_s": SPEED, "wheels": WHEELS}, sets=sets)


def direction(travel_m: float | None) -> str:
    """What a steady suspension travel does: ``extends``, ``compresses``, ``stays`` or ``has no
    steady state`` (None: a rigid pitch mode)."""
    if travel_m is None:
        return "has no steady state"
    if abs(travel_m) < NO_TRAVEL_M:
        return "stays"
    return "extends" if travel_m > 0 else "compresses"


def _differ(a: Any, b: Any) -> str:
    return "the two sets differ" if a != b else "the two sets agree"


def _travels(
    nums: SetsNumbers, travel: str, figure: str, words: dict[str, str]
) -> tuple[str, bool]:
    """The sentence: per set, what the conventional suspension's steady ``travel`` does
    (:func:`direction`, renamed by ``words``) next to the set's ``figure`` [%], and whether the
    sets differ; with it, whether a front rises on either set."""
    parts, seen = [], []
    for s in SETS:
        t = nums.sets[s]["layouts"]["conventional"][travel]
        d = direction(t)
        w = words.get(d, d)
        seen.append(w)
        moved = f" by {abs(t) * 1e3:.1f} mm" if d in ("extends", "compresses") else ""
        pct = nums.sets[s][figure.replace("-", "_") + "_pct"]  # anti_squat_pct, anti_dive_pct
        parts.append(f"on {s} ({figure} {pct:.0f} %) it {w}{moved}")
    return "; ".join(parts) + f" — {_differ(*seen)}", "rises" in seen


def conclusion_squat(nums: SetsNumbers) -> str:
    """Whether the conventional rear squats or extends under traction, on each set."""
    text, _ = _travels(nums, "traction_travel2_m", "anti-squat", {})
    shaft_only = [s for s in SETS if nums.sets[s]["drive"] != nums.sets[s]["model_drive"]]
    caveat = (
        f" ({', '.join(shaft_only)} has a chain drive, but the models still compute with a "
        "shaft drive: its figures are those of the same rear with a shaft)"
        if shaft_only
        else ""
    )
    return f"Under the steady traction force the conventional rear suspension: {text}{caveat}."


def conclusion_dive(nums: SetsNumbers) -> str:
    """Whether the conventional front dives or rises under the front brake, on each set."""
    words = {"extends": "rises", "compresses": "dives", "stays": "stays level"}
    text, rises = _travels(nums, "braking_travel1_m", "anti-dive", words)
    why = " (a front that rises under braking is the anti-dive above 100 %)" if rises else ""
    return f"Under hard front braking the conventional front: {text}{why}."


def in_band(f_hz: float | None) -> bool:
    """Whether a frequency lies in :data:`REALISTIC_BAND_HZ`."""
    lo, hi = REALISTIC_BAND_HZ
    return f_hz is not None and lo <= f_hz <= hi


def conclusion_pitch(nums: SetsNumbers) -> str:
    """The conventional bounce and pitch frequencies on each set against the realistic band."""
    lo, hi = REALISTIC_BAND_HZ
    parts = []
    for s in SETS:
        c = nums.sets[s]["layouts"]["conventional"]
        inside = [n for n in ("heave_hz", "pitch_hz") if in_band(c[n])]
        where = (
            "both inside"
            if len(inside) == 2
            else "bounce inside, pitch outside"
            if inside == ["heave_hz"]
            else "pitch inside, bounce outside"
            if inside == ["pitch_hz"]
            else "both outside"
        )
        parts.append(f"{s} {c['heave_hz']:.2f} / {c['pitch_hz']:.2f} Hz ({where})")
    a, b = (nums.sets[s]["layouts"]["conventional"]["pitch_hz"] for s in SETS)
    lower = SETS[0] if a < b else SETS[1]
    return (
        f"Conventional bounce / pitch against the {lo:g}-{hi:g} Hz of real sport bikes: "
        + "; ".join(parts)
        + f"; the pitch mode is softer on {lower} by {abs(a - b):.2f} Hz."
    )


def ranking(layouts: dict[str, dict[str, Any]]) -> list[str]:
    """Layouts from the most to the least comfortable at the seat."""
    return sorted(layouts, key=lambda n: layouts[n]["seat_wk_accel"])


def conclusion_comfort(nums: SetsNumbers) -> str:
    """The comfort ranking of the layouts at the seat on each set, and whether it changes."""
    ranks = {s: ranking(nums.sets[s]["layouts"]) for s in SETS}
    parts = [
        f"{s}: "
        + " < ".join(f"{n} {nums.sets[s]['layouts'][n]['seat_wk_accel']:.3f}" for n in ranks[s])
        for s in SETS
    ]
    same = ranks[SETS[0]] == ranks[SETS[1]]
    return (
        f"Seat Wk RMS on the class {nums.road['cls']} road at {nums.road['v_m_s']:g} m/s [m/s²], "
        + "; ".join(parts)
        + (
            " — the same comfort ranking on both sets."
            if same
            else " — the comfort ranking changes between the sets."
        )
    )


def conclusions(nums: SetsNumbers) -> list[str]:
    """Every conclusion of the section, in the order the report states them."""
    return [
        conclusion_squat(nums),
        conclusion_dive(nums),
        conclusion_pitch(nums),
        conclusion_comfort(nums),
    ]


def render(rep: Report, nums: SetsNumbers) -> None:
    """One table row per set and layout, then the conclusions."""

    def mm(v: float | None) -> Any:
        return "unbounded" if v is None else 1e3 * v

    rep.heading("The three layouts on two sets: sport and sport-chain")
    rep.para(
        "The same three layouts on the built-in `sport` set and on `sport-chain`, the same machine "
        "with a chain drive, the wheel rates of real springs, a low front pivot and a re-estimated "
        "pitch inertia. Frequencies are undamped (rigid wheels); the steady travels are the linear "
        "model's response to the set's traction force Ft2 and front brake force Fb1 (extension "
        f"positive); comfort is the seat's Wk RMS on the class {nums.road['cls']} road at "
        f"{nums.road['v_m_s']:g} m/s ({nums.road['wheels']} wheels)."
    )
    rep.table(
        (
            "set",
            "layout",
            "anti-squat [%]",
            "anti-dive [%]",
            "heave [Hz]",
            "pitch [Hz]",
            "rear travel, traction [mm]",
            "front travel, braking [mm]",
            "seat a_w,Wk [m/s²]",
            "worse DLC",
        ),
        [
            (
                s,
                n,
                d["anti_squat_pct"],
                d["anti_dive_pct"],
                c["heave_hz"],
                c["pitch_hz"],
                mm(c["traction_travel2_m"]),
                mm(c["braking_travel1_m"]),
                c["seat_wk_accel"],
                c["dlc_max"],
            )
            for s, d in nums.sets.items()
            for n, c in d["layouts"].items()
        ],
    )
    for text in conclusions(nums):
        rep.conclude(text)
    rep.numbers["two_sets"] = numbers_of(nums)


SECTION = Section("two parameter sets", compute, render)
