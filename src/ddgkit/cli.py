"""The ``ddgkit`` command line: a thin argparse front end over the public API.

Each subcommand lives in ``ddgkit.commands.<name>`` and provides
``register(subparsers)``, which adds its parser and sets ``func`` to a
function ``run(args) -> int``. The grammar they share (``MESH`` defaulting
to ``spot``, ``--triangulate``, ``-o``, ``--plot``, ``--json``, ``--quiet``,
the field names) is in :mod:`ddgkit.commands._common`. Exit codes: 0 on success, 1 on a
:class:`~ddgkit.errors.DDGError` (its one-line message goes to stderr), 2 on a
usage error (argparse).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from . import __version__
from ._text import printable
from .errors import DDGError

__all__ = ["main", "build_parser"]

#: subcommand modules under ddgkit.commands, in the order ``--help`` lists them
COMMANDS: tuple[str, ...] = (
    "report",
    "info",
    "curvature",
    "curve",
    "smooth",
    "heat",
    "spectrum",
    "geodesic",
    "transport",
    "logmap",
    "trace",
    "path",
    "view",
    "render",
    "batch",
    "verify",
)


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every subcommand registered.

    Returns
    -------
    argparse.ArgumentParser

    Examples
    --------
    >>> build_parser().prog
    'ddgkit'
    """
    parser = argparse.ArgumentParser(
        prog="ddgkit",
        description="Discrete differential geometry of curves and triangle meshes.",
        epilog="Every command: MESH is a mesh file or 'spot' (the built-in cow, the default); "
        "--triangulate splits polygons; -o names the output (a folder only for report, "
        "default ddgkit-report/), never an input; --plot FILE.png "
        "renders the computed field; --json prints a summary as JSON; --quiet prints only "
        "errors; progress goes to stderr when it is a terminal. Fields are named "
        "gaussian_curvature, mean_curvature, k1, k2, ... everywhere (old spellings work).",
    )
    parser.add_argument("--version", action="version", version=f"ddgkit {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(f"ddgkit.commands.{name}").register(sub)
        # each command's own parser, so that errors can be worded in its options
        sub.choices[name].set_defaults(command_parser=sub.choices[name])
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line and return its exit code.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success, 1 on a ddgkit error; argparse exits with 2 on bad usage.

    Examples
    --------
    >>> main(["--version"])  # doctest: +SKIP
    ddgkit 0.1.0
    """
    from .commands import cli_message

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except DDGError as exc:
        msg = cli_message(exc, getattr(args, "command_parser", parser))
        print(f"ddgkit {args.command}: error: {printable(msg)}", file=sys.stderr)
        return 1
    except OSError as exc:  # missing file, permission denied, disk full
        print(f"ddgkit {args.command}: error: {printable(exc)}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
