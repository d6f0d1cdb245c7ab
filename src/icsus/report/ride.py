"""Section 8: ride on a random road in the frequency domain: comfort at the seat, road holding, carpets."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .document import DESIGNS, Report, Section, figure_data

__all__ = [
    "RideNumbers",
    "CARPET_AXES",
    "compute",
    "conclusions",
    "render",
    "SECTION",
]

#: Road class, speed [m/s], wheels and rider of the section's runs (the rigid rider's seat
#: figure is shown once beside the seated rider's).
ROAD_CLASS, SPEED, WHEELS, RIDER = "C", 20.0, "tyred", "seated"
#: The two parameters each layout's carpet varies (its own spring and damper), 0.5x to 1.5x the set.
CARPET_AXES = {"interconnected": ("k", "c"), "conventional": ("k2", "c2"), "hybrid": ("k2", "c2")}
CARPET_N = 4


@dataclass
class RideNumbers:
    """Spectral ride figures of each layout and the extremes of its carpet.

    Attributes
    ----------
    road : dict
        ``cls``, ``v_m_s``, ``band_hz``, ``wheels``, ``x_seat_m``, ``z_seat_m``.
    layouts : dict
        Layout -> RMS ``cg_accel``, ``seat_accel``, ``seat_wk_accel``, ``seat_wd_accel_x``
        [m/s^2], ``R1_dlc``, ``R2_dlc`` [-], ``lift1``, ``lift2`` (Gaussian probabilities),
        ``comfort`` (ISO 2631-1 Annex C label of a_v), ``a_v`` (the vibration total value),
        ``infinite`` and ``refused`` (names), ``notes``; and the same machine on point contacts
        (``patch1 = patch2 = 0``), shown once beside: ``point_seat_wk_accel``,
        ``point_R2_dlc`` (NaN where the point contact's figure is refused); the seated rider's
        upper body ``rider_wk_accel`` and the rigid rider's seat ``rigid_seat_wk_accel``.
    carpets : dict
        Layout -> ``axes`` (the two parameters), ``best_comfort`` and ``best_holding`` (grid
        points: parameter values, ``seat_wk_accel``, ``dlc_max``).
    """

    road: dict[str, Any]
    layouts: dict[str, dict[str, Any]]
    carpets: dict[str, dict[str, Any]]
    figure_data: dict[str, Any] = figure_data()


def _point(ds: Any, layout: str, flat: int) -> dict[str, float]:
    import numpy as np

    names = [d for d in ds["seat_wk_accel"].dims if d != "layout"]
    sub = ds.sel(layout=layout)
    idx = np.unravel_index(flat, sub["seat_wk_accel"].shape)
    out = {n: float(ds[n].values[i]) for n, i in zip(names, idx, strict=True)}
    out["seat_wk_accel"] = float(sub["seat_wk_accel"].values[idx])
    out["dlc_max"] = float(sub["dlc_max"].values[idx])
    return out


def compute(ps: Any) -> RideNumbers:
    """Spectral ride of each layout (tyred wheels, class C, 20 m/s) and a 4 x 4 carpet each."""
    import numpy as np

    from ..analysis import ride
    from ..analysis.sweep import Vary
    from ..engine.model import model
    from ..inputs import comfort

    layouts, carpets, results, datasets = {}, {}, {}, []
    for name in DESIGNS:
        m = model(name, wheels=WHEELS, rider=RIDER)
        res = ride.ride_spectral(m, ps, ROAD_CLASS, SPEED)
        rigid = ride.ride_spectral(model(name, wheels=WHEELS), ps, ROAD_CLASS, SPEED)
        point = ride.ride_spectral(m, ps.with_values(patch1=0.0, patch2=0.0), ROAD_CLASS, SPEED)
        results[name] = res
        r = res.rms
        a_v = r["a_v"]
        layouts[name] = {
            **{k: r[k] for k in ("cg_accel", "seat_accel", "seat_wk_accel", "seat_wd_accel_x")},
            "R1_dlc": r["R1_dlc"],
            "R2_dlc": r["R2_dlc"],
            "a_v": a_v,
            "lift1": res.lift_probability["1"],
            "lift2": res.lift_probability["2"],
            "comfort": comfort.comfort_label(a_v) if np.isfinite(a_v) else "unbounded",
            "infinite": sorted(res.infinite),
            "refused": sorted(res.refused),
            "notes": list(res.notes),
            "warnings": [w.kind for w in res.warnings],
            "patch_m": list(res.patch),
            "point_seat_wk_accel": point.rms["seat_wk_accel"],
            "point_R2_dlc": point.rms["R2_dlc"],
            "rider_wk_accel": r["rider_wk_accel"],
            "rigid_seat_wk_accel": rigid.rms["seat_wk_accel"],
        }
        a, b = CARPET_AXES[name]
        varies = [Vary(p, 0.5 * ps[p], 1.5 * ps[p], CARPET_N, "lin") for p in (a, b)]
        ds = ride.ride_carpet([m], ps, varies, ROAD_CLASS, SPEED)
        datasets.append(ds)
        wk_grid = ds["seat_wk_accel"].sel(layout=m.name).values
        dlc_grid = ds["dlc_max"].sel(layout=m.name).values
        carpets[name] = {
            "axes": [a, b],
            # None where no grid point has the figure (a DLC that converges nowhere is refused)
            "best_comfort": _point(ds, m.name, int(np.nanargmin(wk_grid)))
            if np.isfinite(wk_grid).any()
            else None,
            "best_holding": _point(ds, m.name, int(np.nanargmin(dlc_grid)))
            if np.isfinite(dlc_grid).any()
            else None,
        }
    res0 = next(iter(results.values()))
    return RideNumbers(
        road={
            "cls": ROAD_CLASS,
            "v_m_s": SPEED,
            "band_hz": list(res0.band),
            "wheels": WHEELS,
            "rider": RIDER,
            "x_seat_m": float(ps["x_seat"]),
            "z_seat_m": float(ps["z_seat"]),
        },
        layouts=layouts,
        carpets=carpets,
        figure_data={"results": results, "carpets": datasets},
    )


def _patches(nums: RideNumbers) -> str:
    p = next((d.get("patch_m") for d in nums.layouts.values() if d.get("patch_m")), None)
    return "point contact" if not p else f"patch1 = {p[0]:g} m, patch2 = {p[1]:g} m"


def _shown(v: Any) -> Any:
    """A figure for the table: 'refused' where it is NaN (not converged with the band)."""
    if v is None:
        return "-"
    return "refused" if v != v else v


def conclusion_seat(nums: RideNumbers) -> str:
    """Which layout is most and least comfortable at the seat, and what the seat adds to the CoM."""
    L = {n: d for n, d in nums.layouts.items() if "seat_wk_accel" not in d["infinite"]}
    best = min(L, key=lambda n: L[n]["seat_wk_accel"])
    worst = max(L, key=lambda n: L[n]["seat_wk_accel"])
    extra = {n: 100.0 * (d["seat_accel"] / d["cg_accel"] - 1.0) for n, d in L.items()}
    most = max(extra, key=lambda n: abs(extra[n]))
    return (
        f"At the rider's seat on the class {nums.road['cls']} road at {nums.road['v_m_s']:g} m/s "
        f"the Wk-weighted RMS is lowest on the {best} layout ({L[best]['seat_wk_accel']:.3f} m/s², "
        f"{L[best]['comfort']}) and highest on the {worst} layout "
        f"({L[worst]['seat_wk_accel']:.3f} m/s², {L[worst]['comfort']}); pitch makes the seat's "
        f"unweighted RMS differ from the centre of mass's by {extra[most]:+.0f} % on the {most} "
        "layout"
        + (
            ", by less than 1 % where pitch is not excited."
            if any(abs(e) < 1.0 for e in extra.values())
            else "."
        )
    )


def conclusion_holding(nums: RideNumbers) -> str:
    """Which layout holds the road best (lowest worst-wheel DLC) and the wheel-lift probability."""
    L = nums.layouts
    dlc = {n: max(d["R1_dlc"], d["R2_dlc"]) for n, d in L.items()}
    best, worst = min(dlc, key=dlc.get), max(dlc, key=dlc.get)
    lift = {n: max(L[n]["lift1"], L[n]["lift2"]) for n in L}
    return (
        f"Road holding: the worse wheel's dynamic load coefficient is lowest on the {best} layout "
        f"({dlc[best]:.3f}, wheel-lift probability {lift[best]:.2g} for a Gaussian load) and "
        f"highest on the {worst} layout ({dlc[worst]:.3f}, {lift[worst]:.2g})."
    )


def conclusion_carpet(nums: RideNumbers) -> str:
    """Whether the comfort-best grid point is also the road-holding-best one, per layout."""
    parts = []
    for name, c in nums.carpets.items():
        a, b = c["axes"]
        bc, bh = c["best_comfort"], c["best_holding"]
        if bc is None or bh is None:
            missing = "comfort" if bc is None else "road-holding"
            parts.append(f"{name}: no {missing} figure converges on the grid, so no best point")
            continue
        where = f"{a} = {bc[a]:.3g}, {b} = {bc[b]:.3g}"
        if (bc[a], bc[b]) == (bh[a], bh[b]):
            parts.append(f"{name}: the most comfortable point ({where}) also holds the road best")
        else:
            parts.append(
                f"{name}: the most comfortable point ({where}, {bc['seat_wk_accel']:.3f} m/s²) has "
                f"DLC {bc['dlc_max']:.3f} against the best {bh['dlc_max']:.3f} at "
                f"{a} = {bh[a]:.3g}, {b} = {bh[b]:.3g}, a trade-off"
            )
    return (
        "On the carpets (each layout's own spring and damper at 0.5-1.5 times the set): "
        + "; ".join(parts)
        + "."
    )


def conclusion_rider(nums: RideNumbers) -> str | None:
    """What the seated rider changes at the seat and what its upper body feels (None without
    the rigid rider's figure)."""
    L = {n: d for n, d in nums.layouts.items() if d.get("rigid_seat_wk_accel") is not None}
    L = {n: d for n, d in L.items() if "seat_wk_accel" not in d["infinite"]}
    if not L:
        return None
    up = {n: 100.0 * (d["seat_wk_accel"] / d["rigid_seat_wk_accel"] - 1.0) for n, d in L.items()}
    body = {n: 100.0 * (d["rider_wk_accel"] / d["seat_wk_accel"] - 1.0) for n, d in L.items()}
    return (
        "The seated rider (upper body on its seat spring-damper) changes the seat's Wk RMS from "
        "the rigid rider's by "
        + ", ".join(f"{up[n]:+.0f} % ({n})" for n in L)
        + "; the upper body feels "
        + ", ".join(f"{body[n]:+.0f} % ({n})" for n in L)
        + " against the seat pan it sits on."
    )


def conclusions(nums: RideNumbers) -> list[str]:
    """Every conclusion of the section, in the order the report states them."""
    out = [conclusion_seat(nums), conclusion_rider(nums), conclusion_holding(nums)]
    return [c for c in (*out, conclusion_carpet(nums)) if c is not None]


def _caveats(rep: Report, nums: RideNumbers) -> None:
    """Add each layout's caveats to ``rep``: a note once, where it first applies; a DLC above 1/3."""
    caveats = sorted({note for d in nums.layouts.values() for note in d.get("notes", [])})
    for name, d in nums.layouts.items():
        for note in d.get("notes", []):
            if note in caveats:
                rep.para(f"Caveat ({name}): {note}.")
                caveats.remove(note)
        if "dlc_above_third" in d.get("warnings", []):
            rep.para(
                f"Caveat ({name}): a DLC above 1/3; the wheel load reaches zero within three "
                "standard deviations, so the Gaussian lift probability is indicative only."
            )


def render(rep: Report, nums: RideNumbers) -> None:
    """The table, the seat PSD and carpet figures, the conclusions."""
    from ..plot import ride
    from .document import numbers_of

    r = nums.road
    rep.heading("8. Ride in the frequency domain: comfort at the seat, road holding")
    rep.para(
        f"The ISO 8608 class {r['cls']} road PSD at {r['v_m_s']:g} m/s through each layout's "
        f"frequency response ({r['wheels']} wheels, {r.get('rider', 'rigid')} rider, linearized at "
        "static equilibrium; the rear wheel "
        f"sees the front's road a wheelbase later), integrated over {r['band_hz'][0]:g}-"
        f"{r['band_hz'][1]:g} Hz. Comfort is read at the seat, {r['x_seat_m']:+.3f} m ahead of and "
        f"{r['z_seat_m']:+.3f} m above the sprung centre of mass (ISO 2631-1 Wk vertical, Wd "
        "fore-aft, and their vector sum a_v with the comfort factors kx = ky = kz = 1, read on "
        "Annex C); road holding by the dynamic load coefficient σ(ΔR)/R_static per wheel. Each "
        "tyre feels the road averaged over its contact patch (the enveloping filter, "
        f"{_patches(nums)}); the columns marked 'point' give the same machine on point contacts "
        "once, to show what the filter changes (a point-contact DLC that does not converge with "
        "the band is marked 'refused'). The rider sits on its seat spring-damper (its upper "
        "body's Wk figure is 'rider'); the last column gives the rigid rider's seat figure once."
    )
    rep.table(
        (
            "layout",
            "CoM a [m/s²]",
            "seat a [m/s²]",
            "seat a_w,Wk [m/s²]",
            "seat a_w,Wd x [m/s²]",
            "a_v [m/s²]",
            "DLC front",
            "DLC rear",
            "P(lift) rear",
            "ISO 2631-1 Annex C (a_v)",
            "point: seat a_w,Wk",
            "point: DLC rear",
            "rider a_w,Wk [m/s²]",
            "rigid rider: seat a_w,Wk",
        ),
        [
            (
                n,
                d["cg_accel"],
                d["seat_accel"],
                d["seat_wk_accel"],
                d["seat_wd_accel_x"],
                d.get("a_v", float("nan")),
                d["R1_dlc"],
                d["R2_dlc"],
                d["lift2"],
                d["comfort"],
                _shown(d.get("point_seat_wk_accel")),
                _shown(d.get("point_R2_dlc")),
                _shown(d.get("rider_wk_accel")),
                _shown(d.get("rigid_seat_wk_accel")),
            )
            for n, d in nums.layouts.items()
        ],
    )
    _caveats(rep, nums)
    fd = nums.figure_data
    if fd:
        path = ride.psd_compare_plot(
            list(fd["results"].values()), "seat_wk_accel", rep.figures / "ride_seat_psd.png"
        )
        rep.figure(path, "Wk-weighted seat acceleration PSD of the three layouts.")
        path = ride.carpet_plot(fd["carpets"], rep.figures / "ride_carpet.png")
        rep.figure(
            path,
            "Carpet plots: seat Wk RMS against the worse wheel's DLC over each layout's own "
            "spring and damper (0.5-1.5 times the set).",
        )
    for text in conclusions(nums):
        rep.conclude(text)
    rep.numbers["ride"] = numbers_of(nums)


SECTION = Section("ride spectra", compute, render)
