"""``ddgkit verify``: convergence of every discrete quantity on analytic shapes."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .._text import printable
from ._common import Reporter, add_output, add_reporting, check_output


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
        "Markdown table (-o, default verify.md in the current directory) and, beside it, "
        "log-log plots named after it (verify_convergence_<group>.png).",
    )
    add_output(p, "the Markdown table (.md); the plots go beside it as "
               "STEM_convergence_<group>.png", default="verify.md", metavar="FILE.md")
    p.add_argument("--quick", action="store_true", help="drop the finest level (seconds)")
    p.add_argument("--quantity", action="append", default=None,
                   help="only this quantity (repeatable)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    add_reporting(p)
    p.set_defaults(func=run)
    return p


_GROUPS = {
    "curvature": ("K_", "H_", "principal"),
    # the convergent estimators (issue 29), one plot per method beside the cotan one
    "curvature_jet": ("K_", "H_", "principal"),
    "curvature_normal_cycle": ("K_", "H_", "principal"),
    "curvature_igl": ("K_", "H_", "principal"),
    "first_order": ("area", "normal_"),
    "operators": ("laplacian_", "eigenvalues"),
    "geodesics": ("geodesic_",),
    "curves": ("circle_", "ellipse_", "helix_"),
}


def _method(quantity: str) -> str:
    """The convergent-curvature method a quantity's name ends in ("" for the others)."""
    for suffix, method in (("_jet", "jet"), ("_jet4", "jet"), ("_normal_cycle", "normal_cycle"),
                           ("_normal_cycle_3h", "normal_cycle"), ("_igl", "igl")):
        if quantity.endswith(suffix):
            return method
    return ""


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

    rep = Reporter("verify", args)
    check_output(args.output, (".md",), [])
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    studies = verify(quick=args.quick, quantities=args.quantity, progress=rep.step)
    table = verification_table(studies)
    out.write_text("# ddgkit verification\n\n" + table)
    plots: list[str] = []
    if not args.no_plots:
        for group, prefixes in _GROUPS.items():
            want = group.removeprefix("curvature").lstrip("_") if group.startswith(
                "curvature") else ""
            sel = [s for s in studies if s.quantity.startswith(prefixes)
                   and _method(s.quantity) == want]
            if sel:
                rep.step(f"plotting {group}")
                plots.append(str(out.with_name(f"{out.stem}_convergence_{group}.png")))
                plot_convergence(sel, plots[-1], title=group)
    lines = [table.rstrip("\n"), f"wrote {printable(out)}"
             + ("" if args.no_plots else f" and {out.stem}_convergence_*.png")]
    summary = {"output": str(out), "table": str(out), "plots": plots,
               "studies": [{"quantity": s.quantity, "surface": s.surface, "family": s.family,
                            "h": s.h, "l2": s.l2, "linf": s.linf} for s in studies]}
    return rep.done(summary, lines)
