"""``ddgkit verify``: convergence of every discrete quantity on analytic shapes."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``verify`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers of the top-level parser.

    Returns
    -------
    argparse.ArgumentParser
    """
    p = sub.add_parser(
        "verify",
        help="measure errors and convergence orders of each quantity on analytic shapes",
        description="Run the verification lab: each discrete quantity on spheres, ellipsoids, "
        "tori, catenoids, circles, ellipses and helices at increasing refinement; writes a "
        "Markdown table and log-log plots.",
    )
    p.add_argument("-o", "--out", default="ddgkit-verify", help="output folder")
    p.add_argument("--quick", action="store_true", help="drop the finest level (seconds)")
    p.add_argument("--quantity", action="append", default=None,
                   help="only this quantity (repeatable)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.set_defaults(func=run)
    return p


_GROUPS = {
    "curvature": ("K_", "H_", "principal"),
    "first_order": ("area", "normal_"),
    "operators": ("laplacian_", "eigenvalues"),
    "geodesics": ("geodesic_",),
    "curves": ("circle_", "ellipse_", "helix_"),
}


def run(args: argparse.Namespace) -> int:
    """Run the studies, print the table, write table and plots.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.

    Returns
    -------
    int
        0 on success.
    """
    from ..verify import plot_convergence, verification_table, verify

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    studies = verify(quick=args.quick, quantities=args.quantity,
                     progress=lambda s: print(f"verify: {s}", file=sys.stderr, flush=True))
    table = verification_table(studies)
    (out / "verify.md").write_text("# ddgkit verification\n\n" + table)
    print(table, end="")
    if not args.no_plots:
        for group, prefixes in _GROUPS.items():
            sel = [s for s in studies if s.quantity.startswith(prefixes)]
            if sel:
                plot_convergence(sel, str(out / f"convergence_{group}.png"), title=group)
    print(f"wrote {out / 'verify.md'}" + ("" if args.no_plots else " and convergence_*.png"))
    return 0
