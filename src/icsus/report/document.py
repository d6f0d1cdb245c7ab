"""The report document (HTML built section by section) and what every section shares."""

from __future__ import annotations

import html
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from ..io.formats import dumps_json, jsonable

__all__ = [
    "COMFORT_BAND_HZ",
    "DESIGNS",
    "Report",
    "Section",
    "figure_data",
    "fmt_t",
    "jsonable",
    "numbers_of",
    "signed_peak",
    "simulate_design",
]

#: The corrected layouts compared throughout (thesis-as-printed is run only where the thesis ran it).
DESIGNS = ("interconnected", "conventional", "hybrid")
#: The thesis's comfort band for the heave frequency (§2) [Hz].
COMFORT_BAND_HZ = (1.0, 1.5)


@dataclass
class Report:
    """An HTML report assembled section by section; figures are referenced relative to it.

    Attributes
    ----------
    out : Path
        Folder of ``report.html``; figures go to ``out/figures``.
    numbers : dict
        Every number the report states, by section (also written as ``numbers.json``).
    """

    out: Path
    parts: list[str] = field(default_factory=list)
    numbers: dict[str, Any] = field(default_factory=dict)
    conclusions: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    #: The short list at the top (the verdict's findings that differ between layouts); empty:
    #: every conclusion.
    summary: list[str] = field(default_factory=list)

    @property
    def figures(self) -> Path:
        """Folder of the figures."""
        return self.out / "figures"

    def heading(self, text: str, level: int = 2) -> None:
        """Add a section heading."""
        self.parts.append(f"<h{level}>{html.escape(text)}</h{level}>")

    def para(self, text: str) -> None:
        """Add a paragraph (plain text, escaped)."""
        self.parts.append(f"<p>{html.escape(text)}</p>")

    def conclude(self, text: str) -> None:
        """Add a conclusion (computed from numbers) to the section and to the summary at the top."""
        self.conclusions.append(text)
        self.parts.append(f'<p class="finding">{html.escape(text)}</p>')

    def table(self, header: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
        """Add a table; floats are printed with 4 significant digits."""

        def cell(v: Any) -> str:
            if isinstance(v, float):
                return "–" if not math.isfinite(v) else f"{v:.4g}"
            return html.escape("–" if v is None else str(v))

        head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
        body = "".join("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in r) + "</tr>" for r in rows)
        self.parts.append(f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")

    def figure(self, path: Path, caption: str) -> None:
        """Add a figure written under :attr:`out` (referenced by its relative path)."""
        rel = Path(path).resolve().relative_to(self.out.resolve()).as_posix()
        self.parts.append(
            f'<figure><img src="{html.escape(rel)}" alt="{html.escape(caption)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )

    def pre(self, text: str) -> None:
        """Add preformatted text."""
        self.parts.append(f"<pre>{html.escape(text)}</pre>")

    def html(self, title: str) -> str:
        """The whole report as one HTML document."""
        summary = "".join(f"<li>{html.escape(c)}</li>" for c in self.summary or self.conclusions)
        timing = ", ".join(f"{k} {v:.1f} s" for k, v in self.timings.items())
        return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>
body {{ font-family: sans-serif; max-width: 70em; margin: 2em auto; line-height: 1.45; color: #222; }}
table {{ border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }}
th, td {{ border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }}
th {{ background: #eee; }} td:first-child, th:first-child {{ text-align: left; }}
figure {{ margin: 1em 0; }} img {{ max-width: 100%; border: 1px solid #ddd; }}
figcaption {{ font-size: 0.9em; color: #555; }}
.finding {{ border-left: 4px solid #1f77b4; padding-left: 0.6em; }}
pre {{ background: #f6f6f6; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }}
</style></head><body>
<h1>{html.escape(title)}</h1>
<p>Written by <code>icsus report</code> (<code>python -m icsus.report</code>, <code>make
demo</code>). Every statement in the summary and in the highlighted paragraphs is composed from the
numbers computed in this run; they are also in <code>numbers.json</code>. Section timings:
{html.escape(timing)}.</p>
<h2>Findings that differ between the layouts</h2><ul>{summary}</ul>
{"".join(self.parts)}
</body></html>
"""

    def write(self, title: str) -> Path:
        """Write ``report.html`` and ``numbers.json`` atomically; return the report's path."""
        from ..cli.common import write_text_atomic

        path = self.out / "report.html"
        write_text_atomic(path, self.html(title))
        write_text_atomic(
            self.out / "numbers.json",
            dumps_json(self.numbers),
        )
        return path


def fmt_t(t: float | None) -> str:
    """A time of an event for a table cell: ``at 1.234 s`` or ``never``."""
    return "never" if t is None else f"at {t:.3f} s"


def figure_data() -> Any:
    """A dataclass field for what only the figures need (runs, parameters): not a stated number.

    It is left out of :func:`numbers_of`, of ``==`` and of ``repr``, and defaults to empty, so a
    section's numbers can be built by hand (planted) to test its conclusions.
    """
    return field(default_factory=dict, compare=False, repr=False, metadata={"figure_data": True})


def numbers_of(nums: Any) -> dict[str, Any]:
    """The stated numbers of a section's dataclass, by field name (its figure data left out)."""
    return {
        f.name: getattr(nums, f.name) for f in fields(nums) if not f.metadata.get("figure_data")
    }


@dataclass(frozen=True)
class Section:
    """One section of the report: its name, a compute step and a render step.

    Attributes
    ----------
    name : str
        Shown in the progress line and the timings.
    compute : callable
        ``compute(params) -> numbers``: a dataclass of every number the section states.
    render : callable
        ``render(report, numbers)``: headings, tables, figures and the conclusions drawn from
        ``numbers``; it stores ``numbers_of(numbers)`` in ``report.numbers``.
    """

    name: str
    compute: Callable[[Any], Any]
    render: Callable[[Report, Any], None]


def signed_peak(a: Any) -> float:
    """The sample of ``a`` largest in magnitude, with its sign (the first such sample)."""
    a = np.asarray(a, dtype=float)
    return float(a[np.argmax(np.abs(a))])


def simulate_design(name: str, ps: Any, man: Any, duration: float, **kw: Any) -> Any:
    """:func:`icsus.engine.simulate.simulate` with the report's default output step (2 ms)."""
    from ..engine.simulate import simulate

    return simulate(name, ps, man, duration=duration, dt=kw.pop("dt", 2e-3), **kw)
