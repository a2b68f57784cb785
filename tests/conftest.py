"""Shared fixtures: analytic meshes, the shipped spot, and the shared real meshes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import ddgkit as ddg

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "meshes"

#: the shared real meshes and the counts their README lists (vertices, faces)
SHARED_COUNTS = {
    "spot.obj": (2930, 5856),
    "stanford-bunny.obj": (35947, 69451),
    "fandisk.obj": (6475, 12946),
    "rocker-arm.obj": (10044, 20088),
    "cow.obj": (2903, 5804),
    "nefertiti.obj": (49971, 99938),
    "ogre.obj": (62194, 124008),
    "cheburashka.obj": (6669, 13334),
    "homer.obj": (6002, 12000),
}


def _analytic_meshes():
    return {
        "icosphere": ddg.icosphere(radius=1.0, subdivisions=3),
        "uv_sphere": ddg.uv_sphere(radius=2.0, n_lat=12, n_lon=24),
        "torus": ddg.torus(major=2.0, minor=0.7, n_major=24, n_minor=12),
        "jittered_grid": ddg.grid(9, 9, jitter=0.3, seed=1),
        "cylinder": ddg.cylinder(radius=1.0, height=2.0, n_around=16, n_height=6),
    }


@pytest.fixture(params=sorted(_analytic_meshes()))
def mesh(request):
    """(V, F) of each analytic fixture mesh (closed, open, genus 0 and 1)."""
    return _analytic_meshes()[request.param]


@pytest.fixture
def flat_grid():
    """A jittered, irregular flat 9 x 9 grid in the z = 0 plane."""
    return ddg.grid(9, 9, jitter=0.3, seed=1)


@pytest.fixture(scope="session")
def shared_meshes_dir() -> Path:
    """The read-only folder of real meshes beside the project (skips when absent)."""
    if not SHARED.is_dir():
        pytest.skip("../shared/meshes is not present")
    return SHARED


@pytest.fixture
def rng():
    """A seeded NumPy generator, so random tests are reproducible."""
    return np.random.default_rng(12345)
