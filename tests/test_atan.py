"""The corner-angle kernel's first-quadrant ``atan2`` (a vectorised Cephes atan) against NumPy's."""

from __future__ import annotations

import numpy as np
import pytest

from ddgkit._kernels.geometry import atan_first_quadrant as atan_kernel


def _arguments(rng, n=400_000):
    y = np.abs(rng.standard_normal(n)) * 10.0 ** rng.uniform(-150, 150, n)
    x = np.abs(rng.standard_normal(n)) * 10.0 ** rng.uniform(-150, 150, n)
    near = slice(0, n // 2)  # ratios around 1 and tan(3 pi / 8), 0.66
    x[near] = y[near] / rng.choice([1.0, 2.41421356237309504880, 0.66], n // 2) * (
        1.0 + rng.uniform(-1e-6, 1e-6, n // 2)
    )
    y[:50], x[50:100] = 0.0, 0.0  # on the axes
    y[100:110], x[100:110] = 0.0, 0.0  # both zero
    y[110:120], x[110:120] = 2.0**-1074, 1.0  # subnormal over one
    y[120:130], x[120:130] = 1.0, 2.0**-1074
    return y, x


def _atan(y, x):
    out = x.copy()
    atan_kernel(y, out, out.shape[0])
    return out


def test_within_one_ulp_of_numpy(rng):
    y, x = _arguments(rng)
    got = _atan(y, x)
    ref = np.arctan2(y, x)
    assert np.isfinite(got).all() and (got >= 0).all() and (got <= np.pi / 2 + 1e-16).all()
    ulps = np.abs(got - ref) / np.spacing(np.maximum(ref, np.finfo(float).tiny))
    assert ulps.max() <= 1.0
    assert 0.0 < np.mean(got != ref) < 0.2  # not NumPy's own bits (else this tests nothing)
    np.testing.assert_array_equal(got[:130][ref[:130] == 0], 0.0)  # atan2(0, x) = 0 exactly


@pytest.mark.parametrize("y, x, want", [(0.0, 0.0, 0.0), (0.0, 3.0, 0.0), (3.0, 0.0, np.pi / 2),
                                        (1.0, 1.0, np.pi / 4), (4.0, 3.0, np.arctan2(4.0, 3.0))])
def test_closed_forms(y, x, want):
    got = _atan(np.array([y]), np.array([x]))[0]
    assert got == pytest.approx(want, rel=2.3e-16, abs=0.0)


def test_only_the_first_k_are_written(rng):
    y, x = _arguments(rng, 100_000)
    out = x.copy()
    atan_kernel(y, out, 60_000)
    ref = np.arctan2(y[:60_000], x[:60_000])
    np.testing.assert_allclose(out[:60_000], ref, rtol=2.3e-16, atol=0)
    np.testing.assert_array_equal(out[60_000:], x[60_000:])
