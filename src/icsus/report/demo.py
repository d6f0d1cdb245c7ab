"""The main job end to end (``make demo``): ``python -m icsus.report.demo`` runs :mod:`icsus.report`."""

from __future__ import annotations

import sys

from .assemble import SECTIONS, main, run
from .document import DESIGNS, Report

__all__ = ["Report", "main", "run", "SECTIONS", "DESIGNS"]

if __name__ == "__main__":
    sys.exit(main())
