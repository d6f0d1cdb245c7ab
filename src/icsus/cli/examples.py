"""``icsus examples``: list the example files shipped in the package, or copy them out."""

from __future__ import annotations

import argparse
from importlib import resources
from pathlib import Path

from ..errors import IcsusError
from .common import EXIT_STATUS, HelpFormatter, add_output_options, emit_json

__all__ = ["register", "example_files"]


def example_files() -> dict[str, str]:
    """Name -> text of every example shipped in ``icsus/examples``."""
    folder = resources.files("icsus").joinpath("examples")
    return {
        f.name: f.read_text(encoding="utf-8")
        for f in sorted(folder.iterdir(), key=lambda f: f.name)
        if f.is_file() and f.name.endswith((".toml", ".json"))
    }


def _summary(text: str) -> str:
    """The first comment line that is not the command that runs the example."""
    for line in text.splitlines():
        body = line.lstrip("#").strip()
        if line.startswith("#") and body and not body.startswith("icsus "):
            return body
    return ""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "examples",
        help="list the example files shipped with icsus, or copy them into a folder",
        description="The examples (design problems for icsus optimize) ship inside the package. "
        "Without an action, list them; `copy DIR` writes them into DIR, which must be new or "
        "empty unless --force is given (then files of the same name are replaced).",
        epilog="examples:\n"
        "  icsus examples\n"
        "  icsus examples copy my_examples && icsus optimize my_examples/optimize_hybrid.toml\n"
        "  icsus examples --json\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    p.add_argument(
        "action", nargs="?", choices=("list", "copy"), default="list", help="default: list"
    )
    p.add_argument("dir", nargs="?", metavar="DIR", help="copy: the destination folder")
    p.add_argument(
        "--force", action="store_true", help="copy into a non-empty DIR, replacing same names"
    )
    add_output_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.dir and args.out and args.dir != args.out:
        raise IcsusError(f"examples copy: two destinations given ({args.dir} and --out {args.out})")
    dest = args.dir or args.out
    if args.action == "list":
        if dest:
            raise IcsusError(f"examples: a folder ({dest}) is only for `icsus examples copy DIR`")
        files = example_files()
        if args.quiet:
            return 0
        if args.json:
            emit_json({name: _summary(text) for name, text in files.items()})
            return 0
        for name, text in files.items():
            print(f"{name:<28} {_summary(text)}")
        print("copy them out with: icsus examples copy DIR")
        return 0
    if not dest:
        raise IcsusError("examples copy: give the destination folder, e.g. icsus examples copy ex")
    return _copy(Path(dest), args)


def _copy(dest: Path, args: argparse.Namespace) -> int:
    from ..io import plan_output

    files = example_files()
    label = "--out" if args.out else "examples copy"
    # the one output layer: checked first, staged, swapped in whole (a full disk writes nothing)
    out = plan_output(dest, tuple(files), label=label, command="icsus examples copy", folder=True)
    try:
        busy = out.target.is_dir() and any(out.target.iterdir())
    except OSError as err:
        raise IcsusError(f"{label} {dest}: cannot list ({err.strerror})") from None
    if busy and not args.force:
        raise IcsusError(f"{label} {dest} is not empty; choose a new folder or add --force")
    with out.staging() as folder:
        for name, text in files.items():
            (folder / name).write_text(text, encoding="utf-8")
    if args.json:
        emit_json({"copied": [str(dest / n) for n in files]})
    elif not args.quiet:
        print(f"copied {len(files)} example(s) into {dest}: {', '.join(files)}")
    return 0
