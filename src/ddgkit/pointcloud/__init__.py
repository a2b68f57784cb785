"""ddgkit.pointcloud: point clouds and their Laplacian (SCOPE P1, P2).

Points ``P`` (n, 3) with optional normals; k nearest neighbours, oriented PCA
normals and tangent frames (:mod:`.points`) and the tufted local-Delaunay Laplacian and mass of
Sharp and Crane 2020 (:mod:`.laplacian`). Files are read in
:mod:`ddgkit.io.points`; the heat method and eigenpairs on points live with
the applications (:mod:`ddgkit.geodesics.point_cloud`, :mod:`ddgkit.spectral`).
"""

from .laplacian import (
    PointCloudTriangulation,
    point_cloud_laplacian,
    point_cloud_triangles,
    point_cloud_triangulation,
)
from .points import (
    Neighbors,
    as_points,
    k_nearest_neighbors,
    orient_normals,
    pca_normals,
    point_tangent_bases,
)

__all__ = [
    "Neighbors",
    "as_points",
    "k_nearest_neighbors",
    "pca_normals",
    "orient_normals",
    "point_tangent_bases",
    "PointCloudTriangulation",
    "point_cloud_triangles",
    "point_cloud_triangulation",
    "point_cloud_laplacian",
]
