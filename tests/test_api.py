"""One test keeps the public surface consistent (STYLE.md 4.5).

Every name in ``ddgkit.__all__`` is unique, importable, a function or a
class, documented in numpydoc form with Parameters / Returns / Examples
(functions) and fully annotated.
"""

import inspect
import typing

import pytest

import ddgkit as ddg

PUBLIC = [n for n in ddg.__all__ if n not in ("__version__", "errors")]


def test_all_is_unique_and_importable():
    assert len(ddg.__all__) == len(set(ddg.__all__))
    for name in PUBLIC:
        assert hasattr(ddg, name), name


@pytest.mark.parametrize("name", PUBLIC)
def test_public_name_is_documented_and_annotated(name):
    obj = getattr(ddg, name)
    assert inspect.isfunction(obj) or inspect.isclass(obj), name
    doc = inspect.getdoc(obj) or ""
    assert doc.strip(), f"{name} has no docstring"
    if inspect.isfunction(obj):
        for section in ("Parameters", "Returns", "Examples"):
            if section == "Parameters" and not inspect.signature(obj).parameters:
                continue
            assert f"\n{section}\n" in "\n" + doc, f"{name}: docstring lacks {section}"
        hints = typing.get_type_hints(obj)
        sig = inspect.signature(obj)
        missing = [p for p in sig.parameters
                   if p not in hints and sig.parameters[p].kind not in (
                       inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)]
        assert not missing, f"{name}: parameters without annotations: {missing}"
        assert "return" in hints, f"{name}: no return annotation"


@pytest.mark.parametrize("name", [n for n in PUBLIC if n.endswith("Error")])
def test_errors_are_value_errors(name):
    assert issubclass(getattr(ddg, name), ValueError)


def test_every_public_name_has_a_page_in_the_api_reference():
    # docs/api/<module>.rst (written by tools/gen_api_docs.py) hold one autodoc directive per
    # public name; the Sphinx build (.ci/run, -W) fails if a directive does not resolve
    from pathlib import Path

    pages = Path(__file__).resolve().parents[1] / "docs" / "api"
    text = "\n".join(p.read_text(encoding="utf-8") for p in sorted(pages.glob("*.rst")))
    missing = [n for n in PUBLIC
               if f".. autofunction:: {n}\n" not in text and f".. autoclass:: {n}\n" not in text]
    assert not missing, f"run tools/gen_api_docs.py; missing: {missing}"
    index = (pages / "index.rst").read_text(encoding="utf-8")
    for page in pages.glob("*.rst"):
        assert page.name == "index.rst" or f"   {page.stem}\n" in index, page.name
