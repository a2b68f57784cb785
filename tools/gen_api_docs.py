"""Generate ``docs/api/``, the API pages of the Sphinx site, from ``ddgkit.__all__``.

One page per module (in the order of ``tools/gen_init.py``'s MODULES, the
order of the thesis chapters), each holding an ``autofunction`` or
``autoclass`` directive for every public name the module defines, plus
``docs/api/index.rst`` with the table of contents. The text itself comes from
the docstrings when Sphinx builds the site (``sphinx-build -W docs
docs/_build``), so nothing is written by hand; ``tests/test_api.py`` checks
that every public name has its directive, so the pages cannot fall behind the
code. Run after adding or moving a public name.

Run: ``python tools/gen_api_docs.py`` from the project root.
"""

from __future__ import annotations

import inspect
import sys
from pathlib import Path

import ddgkit as ddg

sys.path.insert(0, str(Path(__file__).resolve().parent))
from gen_init import MODULES  # noqa: E402

#: page titles where the module name alone says little
TITLES = {"_mesh": "ddgkit.Mesh: the cached mesh view"}


def group(mod: str) -> str:
    """The MODULES entry a defining module belongs to (``io.obj`` -> ``io``)."""
    for m in sorted(MODULES, key=len, reverse=True):
        if mod == m or mod.startswith(m + "."):
            return m
    return mod


def main() -> int:
    root = Path(__file__).resolve().parents[1]
    out = root / "docs" / "api"
    out.mkdir(exist_ok=True)
    by_module: dict[str, list[str]] = {}
    for name in ddg.__all__:
        if name in ("__version__", "errors"):
            continue
        obj = getattr(ddg, name)
        by_module.setdefault(group(obj.__module__.removeprefix("ddgkit.")), []).append(name)
    order = {m: i for i, m in enumerate(MODULES)}
    mods = sorted(by_module, key=lambda m: (order.get(m, len(order)), m))
    for old in out.glob("*.rst"):
        old.unlink()
    for mod in mods:
        title = TITLES.get(mod, f"ddgkit.{mod}")
        module = sys.modules[f"ddgkit.{mod}"]
        summary = (inspect.getdoc(module) or "").split("\n\n")[0].replace("\n", " ")
        lines = [title, "=" * len(title), "", ".. currentmodule:: ddgkit", ""]
        if summary:
            lines += [summary, ""]
        lines += [
            "Every name is also available flat, as ``ddgkit.<name>``.",
            "",
            ".. autosummary::",
            "",
        ]
        lines += [f"   {name}" for name in by_module[mod]]
        lines.append("")
        for name in by_module[mod]:
            if inspect.isclass(getattr(ddg, name)):
                lines += [f".. autoclass:: {name}", "   :members:", ""]
            else:
                lines += [f".. autofunction:: {name}", ""]
        (out / f"{mod}.rst").write_text("\n".join(lines), encoding="utf-8")
    index = ["API reference", "=============", "",
             "One page per module, in the order of the thesis chapters. Conventions "
             "(signs, units, shapes) are on :doc:`../conventions`, the exceptions on "
             ":doc:`../errors`.", "",
             ".. toctree::", "   :maxdepth: 1", ""]
    index += [f"   {mod}" for mod in mods]
    (out / "index.rst").write_text("\n".join(index) + "\n", encoding="utf-8")
    print(f"docs/api: {sum(len(v) for v in by_module.values())} names, {len(mods)} pages")
    return 0


if __name__ == "__main__":
    sys.exit(main())
