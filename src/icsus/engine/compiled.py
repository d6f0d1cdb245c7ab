"""Compiled models: a generated model as self-contained C (CasADi CodeGenerator), built with ``cc``."""

from __future__ import annotations

import atexit
import contextlib
import errno
import hashlib
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path

import casadi as ca

from ..errors import IcsusError, SimulationError
from ..io import user_cache
from .model import Model

__all__ = [
    "CompileError",
    "ExportError",
    "export_c",
    "c_stem",
    "compiler",
    "compiler_id",
    "compile_shared",
    "cache_dir",
    "model_fingerprint",
    "cached_library",
    "load_library",
]


class CompileError(SimulationError):
    """The C compiler failed (the message carries its first error line): exit status 1."""


class ExportError(IcsusError):
    """A bad export request (e.g. a target folder that is not empty): exit status 2."""


#: Flags of the build line the export's README prints (and of its compile check).
CFLAGS = ("-O2", "-fPIC", "-shared")
#: Flags of the cached libraries of the sweep route: -fno-math-errno lets sqrt be one
#: instruction (the same correctly rounded result, about 15 % faster here, bit for bit equal).
CACHE_CFLAGS = ("-O3", "-fno-math-errno", "-fPIC", "-shared")


def c_stem(model: Model) -> str:
    """File stem of a model's C export, e.g. ``hybrid_exact_rigid`` (a valid C and CasADi name)."""
    return "_".join((model.name.replace("-", "_"), model.kinematics, model.wheels))


def compiler() -> list[str] | None:
    """The C compiler command: ``$CC`` (split like a shell word list) or ``cc``; None when absent."""
    cmd = shlex.split(os.environ.get("CC", "") or "cc")
    if not cmd or shutil.which(cmd[0]) is None:
        return None
    return cmd


def compiler_id() -> str | None:
    """Which compiler :func:`compiler` runs, as its ``--version`` line says, with the flags of
    the sweep route's libraries (:data:`CACHE_CFLAGS`); None when there is none.

    Two machines whose ``cc`` differ (another compiler or version) may round differently, so a
    sweep store records this (:func:`icsus.analysis.sweep.route`).
    """
    cmd = compiler()
    return None if cmd is None else _compiler_id(tuple(cmd))


@lru_cache(maxsize=8)
def _compiler_id(cmd: tuple[str, ...]) -> str:
    try:
        proc = subprocess.run(
            [*cmd, "--version"], capture_output=True, text=True, check=False, timeout=30
        )
        lines = (proc.stdout or proc.stderr).strip().splitlines()
        version = lines[0].strip() if lines else "no version"
    except (OSError, subprocess.SubprocessError) as exc:
        version = f"no version ({type(exc).__name__})"
    return f"{shlex.join(cmd)} ({version}) {' '.join(CACHE_CFLAGS)}"


def _first_error(text: str) -> str:
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    for ln in lines:
        if "error" in ln.lower():
            return ln
    return lines[0] if lines else "no message"


def compile_shared(
    source: Path,
    library: Path,
    cc: Sequence[str] | None = None,
    flags: Sequence[str] = CFLAGS,
) -> Path:
    """Compile one C file into a shared library with ``flags`` (default :data:`CFLAGS`).

    Raises
    ------
    CompileError
        No compiler, or the compiler failed; the message names the source and quotes the
        compiler's first error line.
    """
    cmd = list(cc) if cc is not None else compiler()
    if cmd is None:
        raise CompileError("no C compiler found (set CC or install cc)")
    proc = subprocess.run(
        [*cmd, *flags, str(source), "-o", str(library), "-lm"],
        capture_output=True,
        text=True,
        check=False,
    )
    if proc.returncode != 0 or not library.exists():
        raise CompileError(
            f"compiling {source.name} failed: {_first_error(proc.stderr or proc.stdout)}"
        )
    return library


def _names_header(model: Model, stem: str) -> str:
    """``<stem>_names.h``: the ordered names and SI units of states, inputs, parameters, outputs."""
    groups = (
        ("state", model.state_names),
        ("input", model.input_names),
        ("parameter", model.parameter_names),
        ("output", model.output_names),
        ("statics", model.statics_names),
    )
    guard = f"{stem.upper()}_NAMES_H"
    lines = [
        f"/* Names and SI units of the arguments and results of {stem}.c, in argument order. */",
        "/* Written by icsus export c; do not edit by hand. */",
        f"#ifndef {guard}",
        f"#define {guard}",
        "",
    ]
    for kind, names in groups:
        lines.append(f"#define {stem.upper()}_N_{kind.upper()} {len(names)}")
        units = [_unit(model, n) for n in names]
        for what, vals in (("names", names), ("units", units)):
            body = ", ".join(f'"{v}"' for v in vals)
            lines.append(
                f"static const char *const {stem}_{kind}_{what}[{len(vals)}] = {{{body}}};"
            )
        lines.append("")
    lines.append(f"#endif /* {guard} */")
    return "\n".join(lines) + "\n"


def _unit(model: Model, name: str) -> str:
    sym = model.symbols.get(name)
    if sym is not None:
        return sym["unit"]
    return model.output_units.get(name, "1")


def _header_comment(model: Model, stem: str) -> str:
    """The comment block put at the top of ``<stem>.h``: what each argument row means."""
    out = [
        "/*",
        f" * {model.title}",
        f" * Exported by icsus export c from the generated model {stem} (do not edit by hand).",
        " *",
        " * Functions (CasADi calling convention, see README.md):",
        " *   ode(x, u, p)     -> xdot",
        " *   outputs(x, u, p) -> out",
        " *   statics(p)       -> static",
        " *",
    ]
    groups = (
        ("x (states)", model.state_names),
        ("u (inputs)", model.input_names),
        ("p (parameters)", model.parameter_names),
        ("out (outputs)", model.output_names),
        ("static (statics results)", model.statics_names),
    )
    for title, names in groups:
        out.append(f" * {title}:")
        for i, n in enumerate(names):
            desc = model.symbols.get(n, {}).get("description", "")
            out.append(f" *   [{i:2d}] {n:<16s} [{_unit(model, n)}] {desc}".rstrip())
        out.append(" *")
    out.append(f" * The same names as C arrays: {stem}_names.h")
    out.append(" */")
    return "\n".join(out) + "\n"


def _readme(model: Model, stem: str) -> str:
    return f"""# {stem}: {model.title}

Self-contained C of the icsus model `{model.name}` ({model.kinematics} kinematics, {model.wheels}
wheels), written by CasADi's CodeGenerator through `icsus export c`. It needs only a C compiler
and the maths library.

Build a shared library:

    cc {" ".join(CFLAGS)} {stem}.c -o {stem}.so -lm

or compile `{stem}.c` into your own program. Load the library in CasADi with
`casadi.external("ode", "./{stem}.so")` (likewise `outputs`, `statics`).

Functions (CasADi's calling convention, declared in `{stem}.h`):

| function | arguments | results |
|---|---|---|
| `ode` | x ({model.nx}), u ({model.nu}), p ({model.np}) | xdot ({model.nx}) |
| `outputs` | x, u, p | out ({len(model.output_names)}) |
| `statics` | p | static ({len(model.statics_names)}) |

Each is called as `f(arg, res, iw, w, mem)` with `arg`/`res` arrays of pointers to dense
column vectors; the work-array sizes are `f_work(...)` or the macros `f_SZ_ARG`, `f_SZ_RES`,
`f_SZ_IW`, `f_SZ_W` of the header.
The order and SI units of every element are listed at the top of `{stem}.h` and, as C
string arrays, in `{stem}_names.h`.
"""


def export_c(
    model: Model,
    out_dir: str | os.PathLike[str],
    *,
    force: bool = False,
    check: Sequence[str] | None = None,
    label: str = "export folder",
) -> list[Path]:
    """Write ``model`` as self-contained C: ``<stem>.c``, ``<stem>.h``, ``<stem>_names.h``, README.

    The files go through the one output layer (:func:`icsus.io.plan_output`): they are written
    into a staging folder next to ``out_dir`` and swapped in whole, so a full disk, an
    interruption or a failed compile check leaves ``out_dir`` as it was (no half-written export).

    Parameters
    ----------
    model : Model
        Any generated model; its ``ode``, ``outputs`` and ``statics`` are exported under those
        names with the same arguments ``(x, u, p)`` (``p`` for statics).
    out_dir : path
        Target folder; created when missing.
    force : bool
        Write into a folder that exists and is not empty (files of the same names are replaced,
        others left alone).
    check : sequence of str, optional
        A C compiler command: the staged ``<stem>.c`` is compiled with it before anything is
        swapped in (a :class:`CompileError` then writes nothing).
    label : str
        How ``out_dir`` is named in messages (the CLI's ``--out``).

    Returns
    -------
    list of Path
        The files written, as ``out_dir`` joined with each name.

    Raises
    ------
    ExportError
        ``out_dir`` exists and is not empty without ``force``.
    icsus.errors.OutputError
        ``out_dir`` cannot be written (a file, a FIFO, an unwritable or full file system...).
    """
    from ..io import plan_output

    stem = c_stem(model)
    names = (f"{stem}.c", f"{stem}.h", f"{stem}_names.h", "README.md")
    out = plan_output(out_dir, names, label=label, command="icsus export c", folder=True)
    target = out.target
    try:
        busy = target.is_dir() and any(target.iterdir())
    except OSError as err:
        from ..errors import OutputError

        raise OutputError(f"{label} {os.fspath(out_dir)}: cannot list ({err.strerror})") from None
    if busy and not force:
        raise ExportError(
            f"{label} {os.fspath(out_dir)} exists and is not empty; use --force to write into it"
        )
    texts = c_sources(model)
    texts[f"{stem}_names.h"] = _names_header(model, stem)
    texts["README.md"] = _readme(model, stem)
    with out.staging() as folder:
        for name in names:
            (folder / name).write_text(texts[name], encoding="utf-8")
        if check is not None:
            with tempfile.TemporaryDirectory() as tmp:
                compile_shared(folder / f"{stem}.c", Path(tmp) / f"{stem}.so", check)
    return [Path(out_dir) / n for n in sorted(names)]


def c_sources(model: Model) -> dict[str, str]:
    """``{"<stem>.c": ..., "<stem>.h": ...}``: CasADi's CodeGenerator output for the model,
    with the symbol-table comment at the top of the header."""
    stem = c_stem(model)
    cg = ca.CodeGenerator(f"{stem}.c", {"with_header": True})
    for f in (model.ode, model.outputs, model.statics):
        cg.add(f)
    with tempfile.TemporaryDirectory() as tmp:
        cg.generate(tmp + os.sep)
        c_text = Path(tmp, f"{stem}.c").read_text()
        h_text = Path(tmp, f"{stem}.h").read_text()
    return {f"{stem}.c": c_text, f"{stem}.h": _header_comment(model, stem) + h_text}


def model_fingerprint(model: Model) -> str:
    """sha256 of the generated model's file: changes whenever ``make derive`` changes the model."""
    path = model.module.__file__
    with open(path, "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()


def cache_dir() -> Path:
    """Where compiled libraries are kept: ``$XDG_CACHE_HOME/icsus/compiled`` (default ``~/.cache``)."""
    return user_cache("compiled")


_FALLBACK: dict[str, Path] = {}  # the private folder used when the cache cannot be written


def _usable_cache() -> Path:
    """:func:`cache_dir`, or (with one warning line per process) a private temporary folder
    when the cache cannot be created or written: a read-only file system, a cache path that
    is a file, a FIFO or a dangling link."""
    folder = cache_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if not folder.is_dir():
            raise NotADirectoryError(errno.ENOTDIR, "not a folder")
        probe = tempfile.TemporaryDirectory(dir=folder)  # writable by this process?
        probe.cleanup()
        return folder
    except OSError as err:
        if "dir" not in _FALLBACK:
            why = err.strerror or type(err).__name__
            if os.path.lexists(folder) and not os.path.isdir(folder):
                from ..io import describe_kind

                why = f"it is {describe_kind(folder)}"
            print(
                f"icsus: warning: cache {folder} is not usable ({why}); compiled libraries "
                "are built in a temporary folder for this run",
                file=sys.stderr,
            )
            _FALLBACK["dir"] = Path(tempfile.mkdtemp(prefix="icsus-compiled-"))
            atexit.register(shutil.rmtree, _FALLBACK["dir"], True)
        return _FALLBACK["dir"]


def _file_digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _verified(lib: Path) -> bool:
    """The cached library is the one this cache built under its name: a regular file whose
    SHA-256 and name are those recorded beside it (``<lib>.sha256``). A corrupt, truncated,
    replaced or foreign file, or one without its record, is not used."""
    try:
        if not (lib.is_file() and not lib.is_symlink()):
            return False
        record = json.loads(Path(f"{lib}.sha256").read_text(encoding="utf-8"))
        return record == {"name": lib.name, "sha256": _file_digest(lib)}
    except (OSError, ValueError):
        return False


def cached_library(functions: Sequence[ca.Function], key: str) -> Path:
    """A shared library of ``functions`` (CodeGenerator + cc), built once per source.

    The library's name is a digest of ``key`` (callers include :func:`model_fingerprint`), of
    the generated C source itself, the CasADi version and the compiler command, so a changed
    model, code, CasADi or compiler builds a new one and an unchanged one is reused. Nothing on
    disk is trusted: the library's SHA-256 is stored beside it (``<name>.so.sha256``) and
    checked before every use, so a corrupt, truncated or foreign file is rebuilt, never loaded.
    The build goes to a temporary name and is renamed into place (the record after the
    library), so concurrent processes never load half a file. A cache that cannot be written
    falls back to a temporary folder with one warning line.

    Raises
    ------
    CompileError
        No compiler or a failed build.
    """
    cc = compiler()
    if cc is None:
        raise CompileError("no C compiler found (set CC or install cc)")
    folder = _usable_cache()
    with tempfile.TemporaryDirectory(dir=folder) as tmp:
        cg = ca.CodeGenerator("icsus_lib.c", {"with_header": False})
        for f in functions:
            cg.add(f)
        cg.generate(tmp + os.sep)
        source = Path(tmp, "icsus_lib.c")
        digest = hashlib.sha256(
            "\n".join([key, ca.__version__, " ".join(cc), " ".join(CACHE_CFLAGS)]).encode()
            + source.read_bytes()
        ).hexdigest()[:24]
        lib = folder / f"icsus_{digest}.so"
        if not _verified(lib):
            built = compile_shared(source, Path(tmp, "icsus_lib.so"), cc, CACHE_CFLAGS)
            record = json.dumps({"name": lib.name, "sha256": _file_digest(built)})
            Path(tmp, "record").write_text(record, encoding="utf-8")
            with contextlib.suppress(FileNotFoundError):
                os.unlink(f"{lib}.sha256")  # no record names a library being replaced
            if os.path.lexists(lib) and not os.path.isfile(lib) or os.path.islink(lib):
                _remove(lib)  # a FIFO, folder or link where the library goes
            os.replace(built, lib)
            os.replace(Path(tmp, "record"), f"{lib}.sha256")
    return lib


def _remove(path: Path) -> None:
    if os.path.isdir(path) and not os.path.islink(path):
        shutil.rmtree(path)
    else:
        os.unlink(path)


def load_library(functions: Sequence[ca.Function], key: str, name: str) -> ca.Function:
    """``casadi.external(name, ...)`` of :func:`cached_library`'s verified library.

    Should the loader still refuse the file (it changed between the check and the load), it is
    rebuilt once; a second refusal is a :class:`CompileError` naming the library.
    """
    for attempt in (0, 1):
        lib = cached_library(functions, key)
        try:
            return ca.external(name, str(lib))
        except RuntimeError as exc:
            with contextlib.suppress(OSError):
                os.unlink(f"{lib}.sha256")  # not trusted any more: the next call rebuilds
            if attempt:
                first = (str(exc).strip().splitlines() or ["no message"])[0]
                raise CompileError(
                    f"the compiled library {lib} cannot be loaded: {first}"
                ) from None
    raise AssertionError("unreachable")  # pragma: no cover
