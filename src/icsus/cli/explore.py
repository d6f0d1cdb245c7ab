"""``icsus explore``: the explorer (icsus.explore) as a web page, served by Voila on 127.0.0.1."""

from __future__ import annotations

import argparse
import os
import socket
import subprocess
import sys
import tempfile

from ..errors import IcsusError
from .common import EXIT_STATUS, HelpFormatter, add_model_options, add_param_options

__all__ = ["register", "run", "notebook", "free_port"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "explore",
        help="serve the live explorer (sliders, modes, FRF, ride, responses) as a web page",
        description="Serve icsus.explore.Explorer for a parameter set and layout as a web page "
        "(Voila, a Jupyter kernel behind it) on 127.0.0.1 only, on a free port unless --port; "
        "the address is printed on the first line. Sliders for the parameters of the layout "
        "(within their valid ranges), the modes, the road FRF, seat comfort and DLC on an ISO "
        "8608 class, the traction, braking and bump responses and a tornado chart of the AD "
        "sensitivities follow every change; 'save as parameter file' writes the set. Ctrl-C "
        "stops the server. Needs pip install 'icsus[explore]'.",
        epilog="examples:\n  icsus explore\n"
        "  icsus explore --params my_bike.toml --model conventional --wheels tyred\n"
        "  icsus explore --model hybrid --compare conventional --port 8866\n" + EXIT_STATUS,
        formatter_class=HelpFormatter,
    )
    add_model_options(p, required=False)
    p.set_defaults(model="hybrid")
    add_param_options(p)
    p.add_argument(
        "--compare",
        action="append",
        default=[],
        metavar="NAME",
        help="a layout shown side by side (repeatable)",
    )
    p.add_argument("--port", type=int, default=0, help="port on 127.0.0.1 (default 0: a free one)")
    p.set_defaults(func=run)


def free_port() -> int:
    """A TCP port on 127.0.0.1 that is free now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def notebook(
    params: str, model: str, kinematics: str, wheels: str, compare, drive, overrides=()
) -> dict:
    """The one-cell notebook Voila runs: the explorer on these settings (a file as an absolute
    path, since the kernel runs in the notebook's own folder)."""
    import nbformat

    from ..params import is_file_spec

    spec = os.path.abspath(params) if is_file_spec(params) else params
    args = [
        f"params={spec!r}",
        f"model={model!r}",
        f"kinematics={kinematics!r}",
        f"wheels={wheels!r}",
        f"compare={tuple(compare)!r}",
        f"drive={drive!r}",
        f"overrides={list(overrides)!r}",
    ]
    src = "from icsus.explore import Explorer\n\nExplorer(" + ", ".join(args) + ")"
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(src)]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    return nb


def run(args: argparse.Namespace) -> int:
    from ..extras import require
    from .common import resolve

    require("explore", "icsus explore")
    if not 0 <= args.port <= 65535:
        raise IcsusError(f"--port {args.port}: must be 0 (a free port) or 1-65535")
    from ..explore import Explorer

    m, ps = resolve(args)  # bad input is one line before any server starts
    Explorer(ps, m.name, m.kinematics, m.wheels, compare=args.compare)  # starts, or one line
    port = args.port or free_port()
    import nbformat

    with tempfile.TemporaryDirectory(prefix="icsus-explore-") as folder:
        path = os.path.join(folder, "icsus-explore.ipynb")
        nbformat.write(
            notebook(
                args.params,
                m.name,
                m.kinematics,
                m.wheels,
                args.compare,
                args.drive,
                args.overrides,
            ),
            path,
        )
        cmd = [
            sys.executable,
            "-m",
            "voila",
            path,
            "--no-browser",
            f"--port={port}",
            "--Voila.ip=127.0.0.1",
            "--Voila.port_retries=0",
            "--show_tracebacks=False",
            "--VoilaConfiguration.file_allowlist=[]",
        ]
        print(f"icsus explore: serving on http://127.0.0.1:{port}/ (Ctrl-C stops it)", flush=True)
        proc = subprocess.Popen(cmd, cwd=folder, stdout=subprocess.DEVNULL, stderr=sys.stderr)
        try:
            return proc.wait()
        except KeyboardInterrupt:
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
            raise
