"""Generate ``docs/api.md``, the API reference, from the docstrings.

Nothing in the reference is written by hand: each public name of
``ddgkit.__all__`` gets its signature and its full numpydoc docstring, grouped
by the module that defines it, in the order of the thesis chapters (the order
of ``tools/gen_init.py``'s MODULES). ``tests/test_api.py`` checks that every
public name appears, so the page cannot fall behind the code.

Run: ``python tools/gen_api_docs.py`` from the project root.
"""

from __future__ import annotations

import inspect
import sys
from pathlib import Path

import ddgkit as ddg

sys.path.insert(0, str(Path(__file__).resolve().parent))
from gen_init import MODULES  # noqa: E402


def main() -> int:
    root = Path(__file__).resolve().parents[1]
    by_module: dict[str, list[str]] = {}
    for name in ddg.__all__:
        if name in ("__version__", "errors"):
            continue
        obj = getattr(ddg, name)
        mod = obj.__module__.removeprefix("ddgkit.")
        by_module.setdefault(mod, []).append(name)
    order = {m: i for i, m in enumerate(MODULES)}

    def rank(mod: str) -> tuple[int, str]:
        for m in sorted(order, key=len, reverse=True):
            if mod == m or mod.startswith(m + "."):
                return order[m], mod
        return len(order), mod

    out = [
        "# ddgkit API reference",
        "",
        "Generated from the docstrings by `tools/gen_api_docs.py`; do not edit by hand.",
        "Every name is also available flat as `ddgkit.<name>`. Conventions:",
        "[conventions.md](conventions.md); errors: [errors.md](errors.md).",
        "",
        "## Contents",
        "",
    ]
    mods = sorted(by_module, key=rank)
    for mod in mods:
        out.append(f"- `ddgkit.{mod}`: " + ", ".join(f"`{n}`" for n in by_module[mod]))
    for mod in mods:
        out += ["", f"## `ddgkit.{mod}`", ""]
        for name in by_module[mod]:
            obj = getattr(ddg, name)
            try:
                sig = str(inspect.signature(obj))
            except (TypeError, ValueError):
                sig = ""
            kind = "class " if inspect.isclass(obj) else ""
            out += [f"### `{name}`", "", f"```python\n{kind}{name}{sig}\n```", ""]
            out += ["```text", inspect.getdoc(obj) or "", "```", ""]
    (root / "docs" / "api.md").write_text("\n".join(out) + "\n", encoding="utf-8")
    print(f"docs/api.md: {sum(len(v) for v in by_module.values())} names, {len(mods)} modules")
    return 0


if __name__ == "__main__":
    sys.exit(main())
