"""Safe output: atomic files, pre-flight checks of ``--out`` and whole-folder swaps.

The one convention of ``--out PATH`` (:func:`plan_output`): a path whose suffix is the command's
file format (``.json``, ``.nc``) is that one file; any other path, and every path ending in ``/``,
is a folder that receives the command's fixed file names. Nothing that is not a regular file is
ever replaced: a symlink is resolved and its target written (the link stays); a device, FIFO,
socket or folder where a file should go is refused before anything is computed.
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import stat
import tempfile
import uuid
from collections.abc import Iterator, Sequence
from pathlib import Path

from ..errors import OutputError

__all__ = [
    "atomic_write_text",
    "atomic_write_bytes",
    "atomic_path",
    "Output",
    "plan_output",
    "safe_file_target",
    "describe_kind",
    "user_cache",
]


def user_cache(name: str) -> Path:
    """The folder of one of icsus's caches: ``$XDG_CACHE_HOME/icsus/<name>`` (default
    ``~/.cache``), outside any checkout. Not created here."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "icsus" / name


#: Suffixes that name a file, never a folder, in ``--out`` (a command's own suffix is its file).
FILE_SUFFIXES = frozenset(
    ".json .nc .csv .png .pdf .svg .xml .toml .txt .c .h .md .zarr .npz .npy .html".split()
)

_KINDS = {
    stat.S_IFDIR: "a folder",
    stat.S_IFCHR: "a character device",
    stat.S_IFBLK: "a block device",
    stat.S_IFIFO: "a FIFO",
    stat.S_IFSOCK: "a socket",
}


def _kind(st: os.stat_result) -> str:
    return _KINDS.get(stat.S_IFMT(st.st_mode), "not a regular file")


def describe_kind(path: str | os.PathLike[str]) -> str:
    """What ``path`` is, in words: ``"a FIFO"``, ``"a folder"``, ``"a regular file"``,
    ``"a dangling symlink"``..."""
    try:
        st = os.stat(path)
    except OSError:
        return "a dangling symlink" if os.path.islink(path) else "missing"
    return "a regular file" if stat.S_ISREG(st.st_mode) else _kind(st)


def _resolve(path: Path, label: str) -> Path:
    """``path`` with every symlink resolved (a dangling link resolves to where it points)."""
    try:
        return Path(os.path.realpath(path, strict=False))
    except OSError as err:  # symlink loop
        raise OutputError(f"{label} {path}: cannot resolve ({err.strerror})") from None


def _check_ancestor(target: Path, label: str, shown: str) -> None:
    """The nearest existing ancestor of ``target`` must be a writable folder."""
    anc = target.parent
    while not os.path.lexists(anc) and anc != anc.parent:
        anc = anc.parent
    if not anc.is_dir():
        raise OutputError(f"{label} {shown}: {anc} is not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise OutputError(f"{label} {shown}: {anc} is not writable")
    try:  # the permission bits do not tell (root, /proc, a read-only mount): try it
        fd, probe = tempfile.mkstemp(prefix=".icsus-probe-", dir=anc)
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise OutputError(f"{label} {shown}: {anc} is not writable ({err.strerror})") from None


def safe_file_target(path: str | os.PathLike[str], label: str = "--out") -> Path:
    """Where a file for ``path`` may be written: the symlink's target or ``path`` itself.

    Raises
    ------
    OutputError
        ``path`` (or what its link points to) exists and is not a regular file, or its folder
        is a file or not writable.
    """
    shown = os.fspath(path)
    real = _resolve(Path(path), label)
    try:
        st = os.stat(real)
    except (FileNotFoundError, NotADirectoryError):
        st = None
    except OSError as err:
        raise OutputError(f"{label} {shown}: cannot inspect ({err.strerror})") from None
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise OutputError(f"{label} {shown} is {_kind(st)}; only a regular file is ever replaced")
    _check_ancestor(real, label, shown)
    return real


def _short(name: str) -> str:
    """A file name cut to fit a temporary name next to it (names are limited to 255 bytes)."""
    return name.encode("utf-8", "surrogateescape")[:80].decode("utf-8", "ignore")


def os_error(label: str, shown: str, err: OSError) -> OutputError:
    why = err.strerror or (str(err).splitlines() or [type(err).__name__])[0]
    if err.errno == errno.ENOSPC:
        why = "no space left on the device"
    return OutputError(f"{label} {shown}: cannot write ({why})")


@contextlib.contextmanager
def atomic_path(final: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path next to ``final`` that replaces ``final`` only if the block succeeds.

    Use it for writers that want a file name (``savefig``, ``to_netcdf``, ``np.save``). The
    temporary name keeps the final suffix, so writers that choose a format by suffix still work.
    On an exception the temporary file is removed and ``final`` is left as it was (a previous
    good file stays intact, no partial file appears).

    Parameters
    ----------
    final : str or path-like
        The file to produce. Its folder must exist.

    Yields
    ------
    pathlib.Path
        Where to write. Nothing exists there yet.

    Examples
    --------
    >>> with atomic_path("out/run.nc") as tmp:  # doctest: +SKIP
    ...     dataset.to_netcdf(tmp)

    Every writer goes through here, so the output rule holds for all of them: a symlink is
    followed (its target is replaced, the link stays) and anything that is not a regular file is
    refused with :class:`OutputError` before the temporary file is made.
    """
    final = safe_file_target(final, "output file")
    folder = final.parent if str(final.parent) else Path(".")
    try:
        fd, name = tempfile.mkstemp(
            prefix=f".{_short(final.stem)}.", suffix=f".tmp{final.suffix[:16]}", dir=folder
        )
    except OSError as err:
        raise os_error("output file", os.fspath(final), err) from None
    os.close(fd)
    tmp = Path(name)
    tmp.unlink()  # writers such as zarr or some netCDF back ends refuse an existing file
    try:
        yield tmp
        if not tmp.exists():
            raise FileNotFoundError(f"the writer did not create {final}")
        os.replace(tmp, final)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


def atomic_write_bytes(final: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``final`` atomically (flushed and fsynced before the rename).

    Parameters
    ----------
    final : str or path-like
        The file to produce; its folder must exist.
    data : bytes
        The whole content.

    Returns
    -------
    pathlib.Path
        ``final``.
    """
    final = Path(final)
    with atomic_path(final) as tmp:
        with open(tmp, "xb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
    return final


def atomic_write_text(final: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``final`` atomically; see :func:`atomic_write_bytes`.

    Parameters
    ----------
    final : str or path-like
        The file to produce; its folder must exist.
    text : str
        The whole content.
    encoding : str
        Text encoding (default UTF-8).

    Returns
    -------
    pathlib.Path
        ``final``.
    """
    return atomic_write_bytes(final, text.encode(encoding))


class Output:
    """A checked ``--out`` destination; made by :func:`plan_output`.

    Attributes
    ----------
    spec : str
        The path as given.
    target : pathlib.Path
        The resolved file (file mode) or folder (folder mode) that will hold the results.
    is_folder : bool
        Folder mode: the command's fixed file names go into ``target``.
    names : tuple of str
        The file names the command writes.
    """

    def __init__(
        self, spec: str, target: Path, is_folder: bool, names: tuple[str, ...], label: str
    ):
        self.spec, self.target, self.is_folder, self.names, self.label = (
            spec,
            target,
            is_folder,
            names,
            label,
        )

    def paths(self) -> list[str]:
        """The user-facing paths written (for ``wrote ...`` lines)."""
        if not self.is_folder:
            return [self.spec]
        return [os.path.join(self.spec, n) for n in self.names]

    @contextlib.contextmanager
    def staging(self) -> Iterator[Path]:
        """A fresh temporary folder next to the destination; the block writes the files named
        :attr:`names` into it. On success they replace the destination as a whole; on any error
        the destination is left exactly as it was. File-system errors become one-line
        :class:`OutputError` s (e.g. a full disk)."""
        base = self.target if self.is_folder else self.target.parent
        parent = base.parent if self.is_folder else base
        try:
            parent.mkdir(parents=True, exist_ok=True)
            name = base.name if self.is_folder else self.target.name
            tmp = parent / f".{_short(name)}.{uuid.uuid4().hex[:12]}.tmp"
            tmp.mkdir()
        except OSError as err:
            raise os_error(self.label, self.spec, err) from None
        try:
            yield tmp
            missing = [n for n in self.names if not (tmp / n).is_file()]
            if missing:
                raise RuntimeError(f"the writer did not create {', '.join(missing)}")
            self._commit(tmp)
        except OSError as err:
            raise os_error(self.label, self.spec, err) from None
        finally:
            shutil.rmtree(tmp, ignore_errors=True)

    def _commit(self, tmp: Path) -> None:
        if not self.is_folder:
            os.replace(tmp / self.names[0], safe_file_target(self.target, self.label))
            return
        final = self.target
        if not os.path.lexists(final):
            os.rename(tmp, final)
            return
        held = set(os.listdir(final))
        ours = held <= set(self.names) and all(
            stat.S_ISREG(os.lstat(final / n).st_mode) for n in held
        )
        if ours:  # a previous run's output only: swap the folder in whole
            old = final.parent / f".{_short(final.name)}.{uuid.uuid4().hex[:12]}.old"
            os.rename(final, old)
            os.rename(tmp, final)
            shutil.rmtree(old, ignore_errors=True)
            return
        # the folder also holds other files: keep them, replace ours (each checked, atomic)
        targets = {n: safe_file_target(final / n, self.label) for n in self.names}
        for n in self.names:
            os.replace(tmp / n, targets[n])


def plan_output(
    spec: str | os.PathLike[str] | None,
    names: Sequence[str],
    *,
    label: str = "--out",
    store: str | os.PathLike[str] | None = None,
    command: str = "this command",
    folder: bool = False,
) -> Output | None:
    """Check ``--out`` before anything is computed and decide what it means.

    Parameters
    ----------
    spec : str, path-like or None
        The ``--out`` value; None means no output (returns None).
    names : sequence of str
        The fixed file names the command writes (e.g. ``("modes.json",)``). A command with one
        file also accepts ``spec`` ending in that file's suffix as the file itself.
    label : str
        The option name used in messages.
    store : path, optional
        A ``--store`` that must neither equal nor contain the output, nor lie inside it.
    command : str
        The command, for the message that a multi-file command needs a folder.
    folder : bool
        ``spec`` is always a folder (``export c``, ``examples copy``), whatever its suffix.

    Returns
    -------
    Output or None

    Raises
    ------
    OutputError
        A device, FIFO, socket or folder where the file should go; a regular file where the
        folder should go; a parent that is a file or not writable; an output inside ``--store``.
    """
    if spec is None:
        return None
    spec = os.fspath(spec)
    names = tuple(names)
    try:
        return _plan(spec, names, label, store, command, folder)
    except OSError as err:  # a name too long, a path the file system refuses to look at
        why = err.strerror or type(err).__name__
        raise OutputError(f"{label} {spec[:200]}: cannot use this path ({why})") from None


def _plan(spec, names, label, store, command, folder) -> Output:
    if not spec.strip():
        raise OutputError(f"{label} is empty")
    if "\0" in spec:
        raise OutputError(f"{label} {spec!r} contains a NUL byte")
    slash = folder or spec.endswith(("/", os.sep))
    suffix = Path(spec).suffix.lower()
    suffixes = {Path(n).suffix.lower() for n in names}
    if len(names) == 1 and not slash and suffix == Path(names[0]).suffix.lower():
        target = safe_file_target(spec, label)
        is_folder = False
    else:
        if not slash and len(names) > 1 and suffix in suffixes:
            raise OutputError(
                f"{label} {spec}: {command} writes several files ({', '.join(names)}); "
                "give a folder"
            )
        if not slash and suffix in FILE_SUFFIXES and suffix not in suffixes:
            # o.json for a command that writes model.xml: a folder named like a file of another
            # format would surprise everyone; say what the command writes instead
            what = f"a *{Path(names[0]).suffix} file or a folder" if len(names) == 1 else "a folder"
            raise OutputError(
                f"{label} {spec}: {command} writes {', '.join(names)}, not a {suffix} file; "
                f"give {what}"
            )
        target = _resolve(Path(spec), label)
        if os.path.lexists(target) and not target.is_dir():
            raise OutputError(f"{label} {spec} exists and is not a folder")
        _check_ancestor(target / "x", label, spec) if target.is_dir() else _check_ancestor(
            target, label, spec
        )
        for n in names:
            if os.path.lexists(target / n):
                safe_file_target(target / n, label)
        is_folder = True
    if store is not None:
        st = _resolve(Path(store), "--store")
        if target == st or st in target.parents:
            raise OutputError(f"{label} {spec} is inside --store {os.fspath(store)}")
        if target in st.parents:
            raise OutputError(f"--store {os.fspath(store)} is inside {label} {spec}")
    return Output(spec, target, is_folder, names, label)
