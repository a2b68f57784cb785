"""Regenerate the explicit flat re-exports in ``src/ddgkit/__init__.py``.

ddgkit re-exports every public function and class under a unique flat name
(``ddgkit.cotan_laplacian``). Writing those imports by hand across a dozen
modules invites drift, so this script reads each module's ``__all__`` and
writes explicit ``from .x import (a, b)`` lines (no star imports, sorted by
module as ruff's isort rule wants them) between the markers in ``__init__.py``;
``__all__`` follows the order of ``MODULES``. Constants stay in their modules.
It fails on a name exported by two modules.

Run: ``python tools/gen_init.py`` (from the project root, with ddgkit installed
in editable mode).
"""

from __future__ import annotations

import importlib
import inspect
import re
import subprocess
import sys
from pathlib import Path

MODULES = [
    "errors",
    "mesh.edges",
    "mesh.halfedge",
    "mesh.topology",
    "mesh.checks",
    "mesh.polygons",
    "io",
    "datasets",
    "geometry.metric",
    "geometry.intrinsic",
    "geometry.areas",
    "geometry.angles",
    "geometry.cotan",
    "geometry.normals",
    "geometry.embedding",
    "geometry.volume",
    "geometry.tangent",
    "operators.laplacian",
    "operators.mass",
    "operators.fem",
    "operators.lumped",
    "operators.uniform",
    "operators.dec",
    "operators.intrinsic_delaunay",
    "operators.intrinsic_refinement",
    "operators.connection",
    "operators.polygon",
    "pointcloud",
    "curvature.gaussian",
    "curvature.mean",
    "curvature.principal",
    "curvature.jets",
    "curvature.normal_cycle",
    "curves",
    "solvers",
    "backward_euler",
    "smoothing",
    "denoise",
    "spectral",
    "heat",
    "geodesics",
    "render",
    "summary",
    "shapes",
    "verify",
    "_mesh",
]

BEGIN = "# --- generated re-exports (tools/gen_init.py) ---"
END = "# --- end generated re-exports ---"


def main() -> int:
    root = Path(__file__).resolve().parents[1]
    init = root / "src" / "ddgkit" / "__init__.py"
    tracked = set(
        subprocess.run(["git", "ls-files", "src/ddgkit"], cwd=root, capture_output=True,
                       text=True, check=True).stdout.split()
    )
    seen: dict[str, str] = {}
    blocks: list[tuple[str, str]] = []
    names: list[str] = []
    for mod in MODULES:
        path = root / "src" / "ddgkit" / Path(*mod.split("."))
        rel = [str(p.relative_to(root)) for p in (path.with_suffix(".py"), path / "__init__.py")]
        if not any(r in tracked for r in rel):  # only modules that have been committed
            continue
        m = importlib.import_module(f"ddgkit.{mod}")
        public = [
            n for n in getattr(m, "__all__", [])
            if inspect.isfunction(getattr(m, n)) or inspect.isclass(getattr(m, n))
        ]
        for n in public:
            if n in seen:
                print(f"error: {n} exported by both {seen[n]} and {mod}", file=sys.stderr)
                return 1
            seen[n] = mod
        if public:
            body = "".join(f"    {n},\n" for n in sorted(public))
            blocks.append((mod, f"from .{mod} import (  # noqa: F401\n{body})\n"))
            names.append(f"    # {mod}\n" + "".join(f'    "{n}",\n' for n in public))
    text = init.read_text()
    head, rest = text.split(BEGIN)
    # a formatter may have moved generated import blocks above the marker: drop them
    head = re.sub(r"from \.[\w.]+ import \(  # noqa: F401\n(?:    \w+,\n)*\)\n", "", head)
    _, tail = rest.split(END)
    gen = (
        BEGIN + "\n" + "".join(b for _, b in sorted(blocks))
        + "\n__all__ = [\n" + '    "__version__",\n    "errors",\n'
        + "".join(names) + "]\n" + END
    )
    init.write_text(head + gen + tail)
    print(f"{len(seen)} names from {len(blocks)} modules")
    return 0


if __name__ == "__main__":
    sys.exit(main())
