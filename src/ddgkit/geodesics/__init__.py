"""Geodesic distance on triangle meshes (SCOPE A8).

* :func:`dijkstra_distance`: shortest paths along edges (a first baseline);
* :func:`fast_marching_distance` / :class:`FastMarchingDistanceSolver`: the
  eikonal equation by fast marching (Kimmel and Sethian 1998);
* :func:`heat_method_distance` / :class:`HeatMethodDistanceSolver`: the heat
  method (Crane, Weischedel and Wardetzky 2013);
* :func:`geodesic_path` and :func:`isolines`: pictures of a distance field;
* :func:`point_cloud_heat_distance` / :class:`PointCloudHeatSolver`: the heat
  method on point clouds (SCOPE P3).
"""

from .dijkstra import dijkstra_distance
from .fast_marching import FastMarchingDistanceSolver, fast_marching_distance
from .heat_method import HeatBoundary, HeatMethodDistanceSolver, heat_method_distance
from .paths import geodesic_path, isolines
from .point_cloud import PointCloudHeatSolver, point_cloud_heat_distance

__all__ = [
    "dijkstra_distance",
    "fast_marching_distance",
    "FastMarchingDistanceSolver",
    "heat_method_distance",
    "HeatMethodDistanceSolver",
    "HeatBoundary",
    "geodesic_path",
    "isolines",
    "PointCloudHeatSolver",
    "point_cloud_heat_distance",
]
