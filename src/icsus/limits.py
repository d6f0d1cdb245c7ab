"""One resource estimator: memory is estimated before it is allocated and refused beyond a limit.

The limit is :data:`DEFAULT_FRACTION` of the machine's RAM (or of the process's address-space limit
when one is set, e.g. by ``ulimit -v``), changed with :func:`set_max_memory` (the CLI's
``--max-memory 8GB``). Parameter and problem files are read by :func:`read_text_file`, which
refuses anything that is not a regular file (a device, a FIFO) and anything larger than
:data:`MAX_INPUT_FILE_BYTES`.
"""

from __future__ import annotations

import math
import os
import stat

from .errors import ParameterError, ResourceError

__all__ = [
    "DEFAULT_FRACTION",
    "MIN_DURATION",
    "MAX_VARIANTS",
    "estimate_batch",
    "MAX_INPUT_FILE_BYTES",
    "memory_limit",
    "set_max_memory",
    "parse_bytes",
    "check_memory",
    "check_count",
    "read_text_file",
    "fmt_bytes",
    "interruptible",
    "MAX_SPEED",
    "MIN_SPEED",
    "MAX_ROAD_HEIGHT",
    "check_speed",
    "check_road_height",
]

DEFAULT_FRACTION = 0.5
"""Share of the RAM (or of RLIMIT_AS) one request may take by default."""
MAX_INPUT_FILE_BYTES = 1 << 20
"""Largest parameter or problem file read (1 MiB; the built-in sets are about 3 kB)."""

MIN_DURATION = 1.0e-6
"""Shortest run accepted [s]: far above the integrators' time resolution, below any manoeuvre."""
MAX_VARIANTS = 100_000_000
"""Most variants of one sweep or sample (before the memory estimate)."""

MAX_SPEED = 170.0
"""Fastest forward speed accepted [m/s]: above the motorcycle land-speed record (605 km/h)."""
MIN_SPEED = 0.01
"""Slowest forward speed accepted [m/s]: below it a road's delay and wavelengths are unphysical."""
MAX_ROAD_HEIGHT = 1.0
"""Largest height of a road feature (bump, pothole, harmonic road amplitude) accepted [m]."""

_override: float | None = None


def check_speed(value: object, label: str = "--speed") -> float:
    """A forward speed in m/s within the physical range [:data:`MIN_SPEED`, :data:`MAX_SPEED`].

    The one range of every way a speed is given (``ride --speed``, the ``v`` setting of a
    road manoeuvre, the API).

    Raises
    ------
    ParameterError
        ``"{label} 1e+30 m/s is outside the physical range 0.01 to 170 m/s"``.
    """
    if isinstance(value, bool):
        raise ParameterError(f"{label} {value!r} must be a speed in m/s")
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"{label} {value!r:.40} must be a speed in m/s") from None
    if not math.isfinite(v):
        raise ParameterError(f"{label} {v:g} must be a finite speed in m/s")
    if not MIN_SPEED <= v <= MAX_SPEED:
        raise ParameterError(
            f"{label} {v:g} m/s is outside the physical range {MIN_SPEED:g} to {MAX_SPEED:g} m/s"
        )
    return v


def check_road_height(value: float, label: str) -> float:
    """A road feature's height [m] with ``|value| <=`` :data:`MAX_ROAD_HEIGHT`."""
    v = float(value)
    if not (math.isfinite(v) and abs(v) <= MAX_ROAD_HEIGHT):
        raise ParameterError(
            f"{label} {v:g} m is outside the physical range of a road: |height| <= "
            f"{MAX_ROAD_HEIGHT:g} m"
        )
    return v


def _machine_bytes() -> float:
    try:
        ram = float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        ram = 8.0 * 2**30
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft not in (resource.RLIM_INFINITY, -1) and soft > 0:
            ram = min(ram, float(soft))
    except (ImportError, ValueError, OSError):
        pass
    return ram


def memory_limit() -> float:
    """Bytes one request may allocate: ``--max-memory`` if set, else the default fraction."""
    return _override if _override is not None else DEFAULT_FRACTION * _machine_bytes()


def set_max_memory(limit: float | str | None) -> None:
    """Set (a byte count or a string such as ``"4 GB"``) or reset (None) the memory limit."""
    global _override
    _override = None if limit is None else parse_bytes(limit, "--max-memory")


def parse_bytes(text: float | str, label: str = "--max-memory") -> float:
    """``"4 GB"``, ``"512MiB"``, ``"1e9"`` (bytes) as a positive number of bytes.

    Read by the one quantity parser (:mod:`icsus.quantity`) in the unit ``byte``.
    """
    from .quantity import to_unit

    value = float(text) if not isinstance(text, str) else to_unit(text, "byte", label)
    if not (math.isfinite(value) and value >= 1):
        raise ParameterError(f"{label} {text!r} must be a positive number of bytes, e.g. 4GB")
    return value


def fmt_bytes(n: float) -> str:
    """``3.2 GB`` style (decimal units)."""
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} B"


def check_memory(nbytes: float, what: str) -> None:
    """Refuse a request whose estimated memory ``nbytes`` exceeds :func:`memory_limit`.

    Raises
    ------
    ResourceError
        One line with the estimate, the limit and how to change it.
    """
    limit = memory_limit()
    if not math.isfinite(nbytes) or nbytes > limit:
        shown = fmt_bytes(nbytes) if math.isfinite(nbytes) else "an unbounded amount"
        raise ResourceError(
            f"{what} needs about {shown} of memory (estimate), above the limit "
            f"{fmt_bytes(limit)}; reduce it or raise --max-memory"
        )


def estimate_batch(n_variants: int, n_samples: int, rows: int = 32) -> float:
    """Bytes a batched evaluation of ``n_variants`` runs of ``n_samples`` samples needs: the
    signals (``rows`` per variant, float64) and their workspace, about three copies."""
    return 3.0 * 8.0 * float(n_variants) * float(n_samples) * float(rows)


def check_count(value: int, label: str, lo: int = 1, hi: int | None = None) -> int:
    """An integer option in ``lo..hi``, refused in one line otherwise (no huge-int arithmetic)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ParameterError(f"{label} must be an integer, not {value!r:.40}")
    if value < lo or (hi is not None and value > hi):
        shown = str(value) if value.bit_length() < 64 else f"a {len(str(value))}-digit number"
        rng = f">= {lo}" if hi is None else f"between {lo} and {hi}"
        raise ParameterError(f"{label} {shown} must be {rng}")
    return value


def read_text_file(path: str | os.PathLike[str], what: str = "parameter file") -> str:
    """The UTF-8 text of a regular file of at most :data:`MAX_INPUT_FILE_BYTES`.

    Raises
    ------
    ParameterError
        Not a regular file (never opened, so a FIFO cannot block), too large, unreadable, not
        UTF-8; the message names the file.
    """
    label = os.fspath(path)
    try:
        st = os.stat(path)
    except OSError as err:
        raise ParameterError(f"{label}: cannot read {what} ({err.strerror})") from None
    if not stat.S_ISREG(st.st_mode):
        raise ParameterError(f"{label}: {what} is not a regular file")
    if st.st_size > MAX_INPUT_FILE_BYTES:
        raise ParameterError(
            f"{label}: {what} of {fmt_bytes(st.st_size)} exceeds {fmt_bytes(MAX_INPUT_FILE_BYTES)}"
        )
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_INPUT_FILE_BYTES + 1)
    except OSError as err:
        raise ParameterError(f"{label}: cannot read {what} ({err.strerror})") from None
    if len(data) > MAX_INPUT_FILE_BYTES:
        raise ParameterError(f"{label}: {what} exceeds {fmt_bytes(MAX_INPUT_FILE_BYTES)}")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ParameterError(f"{label}: {what} is not UTF-8 text") from None


def interruptible(fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` in a helper thread, so Ctrl-C reaches the caller at once even
    while ``fn`` runs long C++ code (CasADi spline construction) that holds off Python signals.
    The abandoned thread is a daemon: it cannot keep the interrupted process alive."""
    import threading

    box: dict[str, object] = {}

    def target() -> None:
        try:
            box["value"] = fn(*args, **kwargs)
        except BaseException as exc:  # handed to the caller below
            box["error"] = exc

    if threading.current_thread() is not threading.main_thread():
        return fn(*args, **kwargs)  # signals only reach the main thread anyway
    worker = threading.Thread(target=target, daemon=True, name="icsus-prepare")
    worker.start()
    while worker.is_alive():
        worker.join(0.05)
    if "error" in box:
        raise box["error"]  # type: ignore[misc]
    return box["value"]
