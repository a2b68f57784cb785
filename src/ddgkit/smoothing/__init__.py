r"""Surface smoothing by Laplacian flows and energy fairing (SCOPE A2, A6; thesis Sec. 4.1.2).

Every method here moves the vertices ``V`` (or smooths any per-vertex field)
with the stiffness matrix ``W`` and a lumped mass ``A``:

* :func:`explicit_smoothing` -- forward Euler ``u <- u - dt A^{-1} W u``
  (:mod:`~ddgkit.smoothing.explicit`);
* :class:`ImplicitSmoothingSolver` / :func:`implicit_smoothing` -- backward
  Euler ``(A + dt W) u_{k+1} = A u_k`` with one factorisation reused
  (:mod:`~ddgkit.smoothing.implicit`, the step is
  :class:`~ddgkit.backward_euler.BackwardEulerStepper`);
* :func:`mean_curvature_flow` -- the same step with the operators rebuilt
  from the current surface every step (Desbrun et al. 1999), or the
  conformalised variant of Kazhdan, Solomon and Ben-Chen 2012 (``W`` frozen,
  only ``A`` rebuilt; :mod:`~ddgkit.smoothing.flow`);
* :class:`FairingSolver` / :func:`fairing` -- the minimiser of
  :math:`\|L u\|_A^2 + w \|u - u_0\|_A^2` (:mod:`~ddgkit.smoothing.energy`);
* :func:`constrained_fairing` -- the bi-Laplacian energy minimised inside a
  region with everything outside it held fixed;
* :func:`polygon_implicit_smoothing` and :func:`point_cloud_smoothing` -- the
  backward-Euler step with the polygon Laplacian (SCOPE P5) and the
  point-cloud Laplacian (SCOPE P3).

Two Laplacians are offered (:func:`~ddgkit.laplacian_operators`),
``laplacian="cotan"`` (``W`` from :func:`~ddgkit.cotan_laplacian`, ``A`` the
mixed-Voronoi lumped mass) and ``laplacian="uniform"`` (``W = D - Adj`` the
graph Laplacian of the edge graph, ``A = D`` the vertex degrees, so
``A^{-1} W u`` is ``u`` minus the mean of its neighbours, the "umbrella"
operator). With the cotan Laplacian
``dt`` has units of length squared; with the uniform one it is dimensionless.

Vertices that no face uses are not part of the surface: every function and
solver here returns their rows exactly as given. Only the vertices that faces
use must be finite (as :func:`~ddgkit._validate.as_mesh` checks), so a NaN or
inf in an unused row is the caller's own data and comes back unchanged; it
never reaches a solver or another row.

:func:`enclosed_volume` (the volume that ``preserve_volume`` keeps) lives in
:mod:`ddgkit.geometry.volume`; it is re-exported here for older imports.
"""

from __future__ import annotations

from ..geometry.volume import enclosed_volume  # noqa: F401 (its older home)
from ..operators.lumped import LaplacianKind
from .energy import FairingSolver, constrained_fairing, fairing
from .explicit import explicit_smoothing, explicit_time_step_limit
from .flow import mean_curvature_flow
from .implicit import ImplicitSmoothingSolver, implicit_smoothing
from .point_cloud import point_cloud_smoothing
from .polygon import polygon_implicit_smoothing

__all__ = [
    "polygon_implicit_smoothing",
    "point_cloud_smoothing",
    "LaplacianKind",
    "explicit_smoothing",
    "explicit_time_step_limit",
    "ImplicitSmoothingSolver",
    "implicit_smoothing",
    "mean_curvature_flow",
    "FairingSolver",
    "fairing",
    "constrained_fairing",
]
