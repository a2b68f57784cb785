"""Curvatures of triangle meshes (thesis Sec. 3.6; SCOPE S12-S14).

* :mod:`~ddgkit.curvature.gaussian`: angle defect (integrated Gaussian
  curvature), pointwise Gaussian curvature, boundary geodesic curvature and
  the discrete Gauss-Bonnet check;
* :mod:`~ddgkit.curvature.mean`: the cotan mean-curvature normal and the
  edge (dihedral) form of the mean curvature, integrated and pointwise;
* :mod:`~ddgkit.curvature.principal`: principal curvatures and directions;
* :mod:`~ddgkit.curvature.jets`: osculating jets (Cazals and Pouget), a
  local polynomial fit that converges on irregular meshes (SCOPE K1);
* :mod:`~ddgkit.curvature.normal_cycle`: normal-cycle curvature measures
  (Cohen-Steiner and Morvan) averaged over balls (SCOPE K2).

Integrated quantities keep their discrete names (``angle_defect``,
``integrated_mean_curvature``); the plain names are pointwise.
"""

from __future__ import annotations

from .gaussian import (
    GaussBonnet,
    angle_defect,
    angle_defect_intrinsic,
    boundary_geodesic_curvature,
    boundary_geodesic_curvature_intrinsic,
    gauss_bonnet,
    gauss_bonnet_intrinsic,
    gaussian_curvature,
    gaussian_curvature_intrinsic,
)
from .jets import CurvatureEstimate, jet_curvatures
from .mean import integrated_mean_curvature, mean_curvature, mean_curvature_normal
from .normal_cycle import normal_cycle_curvatures
from .principal import PrincipalCurvatures, principal_curvatures

__all__ = [
    "angle_defect",
    "angle_defect_intrinsic",
    "boundary_geodesic_curvature",
    "boundary_geodesic_curvature_intrinsic",
    "gaussian_curvature",
    "gaussian_curvature_intrinsic",
    "gauss_bonnet",
    "gauss_bonnet_intrinsic",
    "GaussBonnet",
    "mean_curvature_normal",
    "integrated_mean_curvature",
    "mean_curvature",
    "principal_curvatures",
    "PrincipalCurvatures",
    "jet_curvatures",
    "CurvatureEstimate",
    "normal_cycle_curvatures",
]
