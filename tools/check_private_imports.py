"""Fail on imports of another package's underscore names (``from ..x import _name``).

ddgkit's rule (docs STYLE 4.11): a name that starts with one underscore is private
to the package that defines it. A *package* here is a child of ``ddgkit``:
``ddgkit.geometry`` (all its modules), ``ddgkit.smoothing`` (a module or a package),
``ddgkit._validate``. So ``geometry/angles.py`` may import ``_dot3`` from
``geometry/normals.py``, but ``curvature/principal.py`` may not. Importing a private
*module* (``from .. import _kernels``) is not checked here: import-linter's
``private-modules`` contract in ``pyproject.toml`` does that.

Every ``from ... import`` in ``src/ddgkit`` counts, including those inside functions.
The imports that break the rule today are listed in
``tools/private_imports_allowlist.txt`` (one ``importer -> module.name`` a line); the
check fails on any import not listed there, and on any listed line that no longer
matches an import, so the list can only shrink (``--prune`` deletes such lines).

Run: ``python tools/check_private_imports.py [--prune]`` from the project root.
Exit status 0 when clean, 1 otherwise.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
ALLOWLIST = Path(__file__).resolve().parent / "private_imports_allowlist.txt"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_private(name: str) -> bool:
    return name.startswith("_") and not name.endswith("__")


def _unit(module: str) -> str:
    """The child of ``ddgkit`` that holds ``module`` (``ddgkit`` itself for the root)."""
    return ".".join(module.split(".")[:2])


def _is_module(module: str) -> bool:
    base = SRC.joinpath(*module.split("."))
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


def _resolve(importer: str, is_package: bool, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    parts = importer.split(".")
    base = parts if is_package else parts[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def violations() -> dict[str, list[str]]:
    """``{"importer -> module.name": ["path:line", ...]}`` for every cross-package import."""
    found: dict[str, list[str]] = {}
    for path in sorted((SRC / "ddgkit").rglob("*.py")):
        importer = _module_name(path)
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node in ast.walk(tree):
            if not isinstance(node, ast.ImportFrom):
                continue
            module = _resolve(importer, path.name == "__init__.py", node)
            if not module.startswith("ddgkit"):
                continue
            for alias in node.names:
                name = alias.name
                if not _is_private(name) or _is_module(f"{module}.{name}"):
                    continue
                if _unit(module) == _unit(importer) and _unit(module) != "ddgkit":
                    continue
                key = f"{importer} -> {module}.{name}"
                where = f"{path.relative_to(ROOT)}:{node.lineno}"
                found.setdefault(key, []).append(where)
    return found


def _read_allowlist() -> list[str]:
    if not ALLOWLIST.is_file():
        return []
    return ALLOWLIST.read_text(encoding="utf-8").splitlines()


def main(argv: list[str]) -> int:
    prune = "--prune" in argv
    found = violations()
    lines = _read_allowlist()
    allowed = {ln.strip() for ln in lines if ln.strip() and not ln.lstrip().startswith("#")}
    new = sorted(set(found) - allowed)
    stale = sorted(allowed - set(found))
    if prune and stale:
        ALLOWLIST.write_text(
            "".join(ln + "\n" for ln in lines if ln.strip() not in stale), encoding="utf-8"
        )
        print(f"pruned {len(stale)} line(s) from {ALLOWLIST.relative_to(ROOT)}")
        stale = []
    for key in new:
        for where in found[key]:
            print(f"{where}: {key}: imports another package's private name")
    for key in stale:
        print(f"{ALLOWLIST.relative_to(ROOT)}: '{key}' no longer occurs; delete the line "
              "(or run with --prune)")
    n_allowed = len(allowed & set(found))
    print(f"private-name imports across packages: {len(new)} new, {n_allowed} allowlisted, "
          f"{len(stale)} stale")
    return 1 if new or stale else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
