"""Execute the notebooks on any parameter set, keeping their outputs, without touching the sources.

Each ``notebooks/NN_*.py`` (jupytext percent format) starts with a cell tagged ``parameters``
(``PARAMS = "sport"``). This runner reads a source with jupytext, inserts after that cell a cell
tagged ``injected-parameters`` with ``PARAMS = <your set>`` (papermill's convention), executes the
notebook with nbclient in the output folder (where its figures go, under ``out/``) and writes
``OUT/NN_name.ipynb`` with every output. The ``.py`` sources are only read.

    python notebooks/_run.py                              # all of them on sport, into out/notebooks
    python notebooks/_run.py --params my_bike.toml 03_sensitivity.py
    make notebooks PARAMS=my_bike.toml                    # the same through make

Needs ``pip install 'icsus[notebooks]'``; notebook 01 also needs this repository's
``derivation/`` folder (it puts the repository on ``PYTHONPATH`` for the kernel).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
NOTEBOOKS = sorted(HERE.glob("[0-9][0-9]_*.py"))


def with_params(nb, params: str):
    """``nb`` with ``PARAMS = params`` injected after its ``parameters`` cell (papermill's way)."""
    import nbformat

    idx = next(
        (
            i
            for i, c in enumerate(nb.cells)
            if "parameters" in c.get("metadata", {}).get("tags", [])
        ),
        None,
    )
    if idx is None:
        raise ValueError("the notebook has no cell tagged 'parameters'")
    cell = nbformat.v4.new_code_cell(f"PARAMS = {params!r}")
    cell.metadata["tags"] = ["injected-parameters"]
    nb.cells.insert(idx + 1, cell)
    return nb


def params_spec(params: str) -> str:
    """A built-in name as is; a file as an absolute path (the kernel runs in the output folder)."""
    from icsus.params import is_file_spec

    return str(Path(params).resolve()) if is_file_spec(params) else params


def prepare(path: Path, params: str | None = None):
    """The notebook of a jupytext source, on ``params`` when given."""
    import jupytext

    nb = jupytext.read(path)
    return nb if params is None else with_params(nb, params_spec(params))


def execute(nb, workdir: Path, *, timeout: int = 900):
    """Execute ``nb`` in place with ``workdir`` as its working directory (figures go there)."""
    import nbclient

    env = os.environ.get("PYTHONPATH", "")
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env) if p)  # derivation/
    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        nbclient.NotebookClient(
            nb,
            timeout=timeout,
            kernel_name="python3",
            resources={"metadata": {"path": str(workdir)}},
        ).execute()
    finally:
        os.environ["PYTHONPATH"] = env
    return nb


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("notebooks", nargs="*", help="notebook sources (default: all)")
    ap.add_argument("--params", default=None, help="built-in set or parameter file (default sport)")
    ap.add_argument("--out", default="out/notebooks", help="output folder (default out/notebooks)")
    args = ap.parse_args(argv)
    import nbformat

    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    paths = [HERE / Path(p).name for p in args.notebooks] or NOTEBOOKS
    failed = []
    for path in paths:
        print(f"{path.name} -> {out / (path.stem + '.ipynb')}", flush=True)
        nb = prepare(path, args.params)
        try:
            execute(nb, out)
        except Exception as exc:  # a failing cell: say which, keep the outputs up to it
            failed.append(path.name)
            lines = str(exc).strip().splitlines()
            print(f"  failed: {lines[-1] if lines else type(exc).__name__}")
        nbformat.write(nb, out / f"{path.stem}.ipynb")
    if failed:
        print(f"failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
