"""Poisson's equation on the sphere with discrete exterior calculus.

Solve :math:`-\\Delta u = f` on the unit sphere with :math:`f = 6\\,(3 z^2 - 1)/2`,
whose solution is the degree-2 spherical harmonic :math:`u = (3 z^2 - 1)/2`
(eigenvalue :math:`l(l+1) = 6`). In DEC the equation reads

.. math:: d_0^T \\star_1 d_0 \\, u = \\star_0 f,

i.e. "the divergence (``d0.T``) of the dual flux (``*1 d0 u``) equals the
integrated source (``*0 f``)". The system is singular (constants), so one
vertex is pinned and the mean is fixed afterwards. The error shrinks by
about 4 per subdivision (second order).

Run: ``python examples/dec_poisson.py``
"""

import numpy as np
import scipy.sparse.linalg as spla

from ddgkit.operators.dec import d0, hodge0, hodge1
from ddgkit.shapes import icosphere


def solve(subdivisions: int) -> float:
    V, F = icosphere(radius=1.0, subdivisions=subdivisions)
    z = V[:, 2]
    exact = (3 * z**2 - 1) / 2
    f = 6 * exact

    D0 = d0(F, n_vertices=len(V))  # primal 0-forms -> primal 1-forms
    star0 = hodge0(V, F)  # primal 0-forms -> dual 2-forms (vertex areas)
    star1 = hodge1(V, F)  # primal 1-forms -> dual 1-forms (cotan weights)
    W = (D0.T @ star1 @ D0).tocsc()  # = cotan_laplacian(V, F), PSD
    b = star0 @ f

    u = np.zeros(len(V))
    u[1:] = spla.spsolve(W[1:, 1:], b[1:])  # pin u[0] = 0
    a = star0.diagonal()
    u += (a @ (exact - u)) / a.sum()  # match the (area-weighted) mean of the exact solution
    return float(np.abs(u - exact).max())


if __name__ == "__main__":
    prev = None
    for k in range(1, 5):
        err = solve(k)
        rate = "" if prev is None else f"   ratio {prev / err:4.1f}"
        print(f"subdivisions {k}: max error {err:.2e}{rate}")
        prev = err
