"""``python -m icsus.report``: the same as ``python -m icsus.report.demo``."""

from __future__ import annotations

import sys

from .assemble import main

sys.exit(main())
