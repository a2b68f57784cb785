"""Geodesic distance on triangle meshes (SCOPE A8).

* :func:`dijkstra_distance`: shortest paths along edges (a first baseline);
* :func:`exact_geodesic_distance` / :class:`ExactGeodesicSolver`: the exact
  polyhedral distance by window propagation (SCOPE G1);
* :func:`fast_marching_distance` / :class:`FastMarchingDistanceSolver`: the
  eikonal equation by fast marching (Kimmel and Sethian 1998);
* :func:`heat_method_distance` / :class:`HeatMethodDistanceSolver`: the heat
  method (Crane, Weischedel and Wardetzky 2013);
* :func:`geodesic_path` and :func:`isolines`: pictures of a distance field;
* :class:`VectorHeatSolver` (:func:`vector_heat_transport`,
  :func:`vector_heat_extend`, :func:`log_map`): the vector heat method (SCOPE V2);
* :class:`GeodesicTracer` (:func:`trace_geodesic`): straightest geodesics, the
  exponential map (SCOPE V3).
* :class:`EdgeFlipGeodesicSolver` (:func:`flip_geodesic_path`): shortest
  geodesic paths and loops by intrinsic edge flips, FlipOut (SCOPE V4).
* :func:`point_cloud_heat_distance` / :class:`PointCloudHeatSolver`: the heat
  method on point clouds (SCOPE P3).
* :func:`polygon_heat_distance` / :class:`PolygonHeatSolver`: the heat method
  on polygon meshes with the polygon Laplacian (SCOPE P5).
* :func:`signed_heat_distance` / :class:`SignedHeatSolver`: signed distance
  to curves by the signed heat method (Feng and Crane 2024; issue 28, G2).
"""

from .dijkstra import dijkstra_distance
from .exact import ExactGeodesicSolver, exact_geodesic_distance
from .fast_marching import FastMarchingDistanceSolver, fast_marching_distance
from .flip_paths import EdgeFlipGeodesicSolver, GeodesicPath, flip_geodesic_path
from .heat_method import HeatBoundary, HeatMethodDistanceSolver, heat_method_distance
from .paths import geodesic_path, isolines
from .point_cloud import PointCloudHeatSolver, point_cloud_heat_distance
from .polygon_heat import PolygonHeatSolver, polygon_heat_distance
from .signed_heat import LevelSetConstraint, SignedHeatSolver, signed_heat_distance
from .tracing import GeodesicTrace, GeodesicTracer, trace_geodesic
from .vector_heat import VectorHeatSolver, log_map, vector_heat_extend, vector_heat_transport

__all__ = [
    "PolygonHeatSolver",
    "polygon_heat_distance",
    "dijkstra_distance",
    "exact_geodesic_distance",
    "ExactGeodesicSolver",
    "fast_marching_distance",
    "FastMarchingDistanceSolver",
    "heat_method_distance",
    "HeatMethodDistanceSolver",
    "HeatBoundary",
    "geodesic_path",
    "isolines",
    "VectorHeatSolver",
    "vector_heat_transport",
    "vector_heat_extend",
    "log_map",
    "GeodesicTracer",
    "GeodesicTrace",
    "trace_geodesic",
    "PointCloudHeatSolver",
    "point_cloud_heat_distance",
    "SignedHeatSolver",
    "signed_heat_distance",
    "LevelSetConstraint",
    "EdgeFlipGeodesicSolver",
    "GeodesicPath",
    "flip_geodesic_path",
]
