"""Smoke tests of the gallery: every examples/plot_*.py writes non-blank PNGs.

Each script is imported by path and its ``main(out=...)`` run into a temporary
folder. The images must exist, be valid PNG files that ddgkit can read back,
and show something: more than a few hundred pixels that differ from the
background and more than a handful of distinct colours. All scripts run with
``-m slow``; the cheapest also runs by default so that the default test run
covers the gallery at least once.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import ddgkit as ddg

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: every gallery script, with the number of images it writes
SCRIPTS = {
    "plot_curves_smoothing.py": 3,
    "plot_curves_reconstruction.py": 2,
    "plot_surfaces_curvature_maps.py": 2,
    "plot_surfaces_convergent_curvature.py": 1,
    "plot_smoothing_explicit_vs_implicit.py": 1,
    "plot_spectral_eigenfunctions.py": 2,
    "plot_heat_bunny.py": 1,
    "plot_geodesics_comparison.py": 1,
}
CHEAPEST = "plot_surfaces_curvature_maps.py"  # about 3 s, no matplotlib figure

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def load_script(name: str):
    """Import ``examples/<name>`` as a fresh module (not via sys.path)."""
    path = EXAMPLES / name
    spec = importlib.util.spec_from_file_location(f"ddgkit_gallery_{path.stem}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    try:
        spec.loader.exec_module(module)
    finally:
        sys.modules.pop(spec.name, None)
    return module


def check_image(path: Path) -> None:
    """Assert that ``path`` is a readable, non-blank PNG."""
    assert path.is_file(), f"{path} was not written"
    assert path.read_bytes()[:8] == PNG_MAGIC, f"{path} is not a PNG file"
    img = ddg.read_png(path)
    assert img.ndim == 3 and img.shape[2] in (3, 4) and min(img.shape[:2]) >= 100, img.shape
    rgb = img[..., :3].reshape(-1, 3)
    if img.shape[2] == 4:  # count only pixels that are drawn
        rgb = rgb[img[..., 3].ravel() > 0]
    background = img[0, 0, :3]
    foreground = np.count_nonzero((rgb != background).any(axis=1))
    assert foreground > 500, f"{path.name}: only {foreground} non-background pixels"
    colours = len(np.unique(rgb, axis=0))
    assert colours > 20, f"{path.name}: only {colours} distinct colours"


def run_script(name: str, out: Path) -> list[Path]:
    import matplotlib.pyplot as plt

    module = load_script(name)
    lines = (module.__doc__ or "").splitlines()
    # sphinx-gallery: the docstring opens with a reST title, underlined
    assert len(lines) > 3 and lines[0].strip(), "module docstring must open with a title"
    assert lines[1] == "=" * len(lines[0]), "the title must be underlined with '='"
    try:
        paths = [Path(p) for p in module.main(out=out)]
    finally:
        plt.close("all")
    assert len(paths) == SCRIPTS[name]
    assert all(p.parent == out for p in paths), paths
    assert len(set(paths)) == len(paths)
    for p in paths:
        check_image(p)
    return paths


def test_every_script_is_listed():
    found = {p.name for p in EXAMPLES.glob("plot_*.py")}
    assert found == set(SCRIPTS)


def test_cheapest_script(tmp_path):
    run_script(CHEAPEST, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_gallery_script(name, tmp_path):
    run_script(name, tmp_path)


def test_check_image_rejects_a_blank_picture(tmp_path):
    path = ddg.save_png(tmp_path / "blank.png", np.full((120, 160, 3), 255, dtype=np.uint8))
    with pytest.raises(AssertionError, match="non-background"):
        check_image(path)
