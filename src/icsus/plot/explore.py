"""The explorer's figures (:mod:`icsus.explore`) as SVG: road FRF, responses, elasticity tornado."""

# SVG drawn here, not matplotlib: a slider update redraws them in about a millisecond, where
# matplotlib takes tenths of a second per figure. The figures read the explorer's results by
# their attributes (:class:`icsus.explore.LayoutResult`): the explorer sits above this layer.

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["frf_figure", "response_figure", "tornado_figure"]

_COLORS = {"interconnected": "#2ca02c", "conventional": "#1f77b4", "hybrid": "#d62728"}
_W, _H = 300, 190  # one panel [px]
_ML, _MR, _MT, _MB = 58, 10, 22, 38  # margins


def _nice_ticks(lo: float, hi: float, log: bool) -> list[float]:
    if log:
        a, b = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
        step = max(1, (b - a) // 4)
        return [
            10.0**e
            for e in range(a, b + 1, step)
            if lo <= 10.0**e * (1 + 1e-9) and 10.0**e <= hi * (1 + 1e-9)
        ]
    if hi <= lo:
        return [lo]
    raw = (hi - lo) / 4
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    first = math.ceil(lo / step) * step
    return [first + i * step for i in range(int((hi - first) / step + 1e-9) + 1)]


def _fmt_tick(v: float) -> str:
    return f"{v:.3g}" if v != 0 else "0"


def _panel(x0: float, y0: float, series, *, logx=False, logy=False, xlabel="", ylabel="", title=""):
    """One panel's SVG elements: ``series`` is a list of ``(x, y, colour, label)``."""
    xs = np.concatenate([np.asarray(s[0], float) for s in series])
    ys = np.concatenate([np.asarray(s[1], float) for s in series])
    ok = np.isfinite(xs) & np.isfinite(ys)
    if logx:
        ok &= xs > 0
    if logy:
        ok &= ys > 0
    if not ok.any():
        return [f"<text x='{x0 + _W / 2}' y='{y0 + _H / 2}' text-anchor='middle'>no data</text>"]
    xlo, xhi = float(xs[ok].min()), float(xs[ok].max())
    ylo, yhi = float(ys[ok].min()), float(ys[ok].max())
    if yhi - ylo <= 1e-12 * max(abs(yhi), 1e-300):
        pad = abs(yhi) * 0.1 or 1.0
        ylo, yhi = ylo - pad, yhi + pad
    if not logy:
        pad = 0.05 * (yhi - ylo)
        ylo, yhi = ylo - pad, yhi + pad
    fx = np.log10 if logx else (lambda v: v)
    fy = np.log10 if logy else (lambda v: v)
    ax0, ax1, ay0, ay1 = fx(xlo), fx(xhi), fy(ylo), fy(yhi)
    pw, ph = _W - _ML - _MR, _H - _MT - _MB
    if ax1 == ax0:
        ax1 = ax0 + 1.0

    def px(v):
        return x0 + _ML + (fx(v) - ax0) / (ax1 - ax0) * pw

    def py(v):
        return y0 + _MT + ph - (fy(v) - ay0) / (ay1 - ay0) * ph

    el = [
        f"<rect x='{x0 + _ML}' y='{y0 + _MT}' width='{pw}' height='{ph}' fill='none' stroke='#888'/>",
        f"<text x='{x0 + _ML + pw / 2}' y='{y0 + 14}' text-anchor='middle' font-size='11'>{_esc(title)}</text>",
        f"<text x='{x0 + _ML + pw / 2}' y='{y0 + _H - 6}' text-anchor='middle' font-size='10'>{_esc(xlabel)}</text>",
        f"<text transform='translate({x0 + 11},{y0 + _MT + ph / 2}) rotate(-90)' text-anchor='middle' font-size='10'>{_esc(ylabel)}</text>",
    ]
    for t in _nice_ticks(xlo, xhi, logx):
        X = px(t)
        el.append(
            f"<line x1='{X:.1f}' y1='{y0 + _MT}' x2='{X:.1f}' y2='{y0 + _MT + ph}' stroke='#ddd'/>"
        )
        el.append(
            f"<text x='{X:.1f}' y='{y0 + _MT + ph + 12}' text-anchor='middle' font-size='9'>{_fmt_tick(t)}</text>"
        )
    for t in _nice_ticks(ylo, yhi, logy):
        Y = py(t)
        el.append(
            f"<line x1='{x0 + _ML}' y1='{Y:.1f}' x2='{x0 + _ML + pw}' y2='{Y:.1f}' stroke='#ddd'/>"
        )
        el.append(
            f"<text x='{x0 + _ML - 3}' y='{Y + 3:.1f}' text-anchor='end' font-size='9'>{_fmt_tick(t)}</text>"
        )
    for k, (x, y, colour, label) in enumerate(series):
        x, y = np.asarray(x, float), np.asarray(y, float)
        keep = (
            np.isfinite(x)
            & np.isfinite(y)
            & ((x > 0) if logx else True)
            & ((y > 0) if logy else True)
        )
        X, Y = np.round(px(x[keep]), 1).tolist(), np.round(py(y[keep]), 1).tolist()
        pts = " ".join(f"{a},{b}" for a, b in zip(X, Y, strict=True))
        el.append(
            f"<polyline fill='none' stroke='{colour}' stroke-width='1.5' points='{pts}'>"
            f"<title>{_esc(label)}</title></polyline>"
        )
        if label:
            el.append(
                f"<text x='{x0 + _ML + pw - 4}' y='{y0 + _MT + 12 + 11 * k}' text-anchor='end' "
                f"font-size='9' fill='{colour}'>{_esc(label)}</text>"
            )
    return el


def _svg(panels: list[list[str]], ncols: int, css: str) -> str:
    nrows = -(-len(panels) // ncols)
    body = "".join("".join(p) for p in panels)
    return (
        f"<svg class='{css}' xmlns='http://www.w3.org/2000/svg' width='{ncols * _W}' "
        f"height='{nrows * _H}' font-family='sans-serif'>{body}</svg>"
    )


def frf_figure(results: Mapping[str, Any]) -> str:
    """Road FRF magnitudes of heave and pitch, one line per layout, as SVG.

    ``results`` maps a layout name to its :class:`icsus.explore.LayoutResult`; one panel per
    output of its ``frf`` (heave ``y`` [m/m], pitch ``theta`` [rad/m]) against frequency [Hz],
    log-log.
    """
    panels = []
    outputs = next(iter(results.values())).frf.outputs
    for j, o in enumerate(outputs):
        unit = next(iter(results.values())).frf.units[(o, "road")]
        series = [
            (r.frf.f, np.abs(r.frf(o, "road")), _COLORS.get(n, "#555"), n)
            for n, r in results.items()
        ]
        panels.append(
            _panel(j * _W, 0, series, logx=True, logy=True, xlabel="frequency f [Hz]",
                   ylabel=f"|{o}/road| [{unit}]", title=f"road FRF: {o}")
        )  # fmt: skip
    return _svg(panels, len(outputs), "icsus-frf-svg")


def response_figure(results: Mapping[str, Any], maneuvers: Sequence[str]) -> str:
    """Pitch [deg] and front wheel load [N] against time [s] under each response manoeuvre, one
    line per layout, as SVG.

    ``results`` maps a layout name to its :class:`icsus.explore.LayoutResult`; ``maneuvers``
    are the columns in order (:data:`icsus.explore.RESPONSES`), a manoeuvre no layout ran an
    empty column.
    """
    panels = []
    for j, man in enumerate(maneuvers):
        for i, (sig, label, scale) in enumerate(
            (("theta", "pitch θ [deg]", 180 / math.pi), ("R1", "R1 [N]", 1.0))
        ):
            series = [
                (
                    r.responses[man]["t"],
                    r.responses[man][sig] * scale,
                    _COLORS.get(n, "#555"),
                    n if i == 0 else "",
                )
                for n, r in results.items()
                if man in r.responses
            ]
            if not series:
                panels.append([])
                continue
            panels.append(
                _panel(
                    j * _W,
                    i * _H,
                    series,
                    xlabel="t [s]",
                    ylabel=label,
                    title=man if i == 0 else "",
                )
            )
    return _svg(panels, len(maneuvers), "icsus-responses-svg")


def tornado_figure(result: Any, top: int = 10) -> str:
    """Elasticities [-] of the chosen metric, largest on top: the bar's sign says which way
    moving a slider up moves the metric, its length how strongly (per cent per per cent), as
    SVG.

    ``result`` is one layout's :class:`icsus.explore.LayoutResult` (its ``elasticity``,
    ``metric`` and ``value``); ``top`` bars at the most.
    """
    el = {n: v for n, v in result.elasticity.items() if math.isfinite(v)}
    names = sorted(el, key=lambda n: -abs(el[n]))[:top]
    w, row = 420, 18
    h = 40 + row * max(len(names), 1)
    big = max((abs(el[n]) for n in names), default=1.0) or 1.0
    mid, half = 70 + (w - 80) / 2, (w - 80) / 2 - 45  # room for the value beside each bar
    parts = [
        f"<text x='{w / 2}' y='14' text-anchor='middle' font-size='11'>"
        f"elasticity (p/q) dq/dp of {_esc(result.metric)} = {result.value:.5g}</text>",
        f"<line x1='{mid}' y1='22' x2='{mid}' y2='{h - 14}' stroke='#000'/>",
    ]
    for k, n in enumerate(names):
        v = el[n]
        y = 26 + k * row
        length = abs(v) / big * half
        x = mid if v >= 0 else mid - length
        colour = "#d62728" if v > 0 else "#1f77b4"
        parts.append(
            f"<rect x='{x:.1f}' y='{y}' width='{max(length, 0.5):.1f}' height='{row - 4}' fill='{colour}'>"
            f"<title>{_esc(n)}: {v:+.4g}</title></rect>"
        )
        parts.append(f"<text x='4' y='{y + 11}' font-size='10'>{_esc(n)}</text>")
        tx = x + length + 3 if v >= 0 else x - 3
        anchor = "start" if v >= 0 else "end"
        parts.append(
            f"<text x='{tx:.1f}' y='{y + 11}' font-size='9' text-anchor='{anchor}'>{v:+.3g}</text>"
        )
    parts.append(
        f"<text x='{w / 2}' y='{h - 2}' text-anchor='middle' font-size='9'>red: raising the slider "
        "raises the metric; blue: lowers it</text>"
    )
    return (
        f"<svg class='icsus-tornado-svg' xmlns='http://www.w3.org/2000/svg' width='{w}' height='{h}' "
        f"font-family='sans-serif'>{''.join(parts)}</svg>"
    )


def _esc(s: str) -> str:
    return html.escape(str(s), quote=True)
