"""Pictures of meshes, point clouds and curves: PNG renders, curve plots and a WebGL viewer.

The PNG renderer (:func:`render_mesh`) and the viewer writer
(:func:`write_viewer`) need NumPy and Pillow (text and PNG encoding);
:func:`plot_curve` needs matplotlib (the ``plot`` extra) and imports it only
when called. Both share :func:`color_scale`, the one rule for colour limits
and maps, and :func:`front_view`, the front of a mesh.
"""

from __future__ import annotations

from .camera import VIEWS, front_view, view_rotation
from .colormaps import (
    COLORMAPS,
    UNREACHABLE_COLOR,
    ColorScale,
    apply_colormap,
    color_limits,
    color_scale,
    colormap_table,
    noise_floor,
)
from .curveplot import plot_curve
from .overlays import path_segments, tangent_arrows
from .panels import render_fields, render_fields_png, tile_images
from .png import read_png, save_png
from .points import render_points, render_points_png
from .polygons import (
    fan_triangles,
    polygon_edge_segments,
    render_polygon_mesh,
    render_polygon_mesh_png,
)
from .raster import RenderedImage, render_mesh, render_mesh_png
from .viewer import viewer_html, write_viewer

__all__ = [
    "render_mesh",
    "render_mesh_png",
    "render_points",
    "render_points_png",
    "render_polygon_mesh",
    "render_polygon_mesh_png",
    "fan_triangles",
    "polygon_edge_segments",
    "tangent_arrows",
    "path_segments",
    "RenderedImage",
    "render_fields",
    "render_fields_png",
    "tile_images",
    "plot_curve",
    "write_viewer",
    "viewer_html",
    "save_png",
    "read_png",
    "apply_colormap",
    "color_limits",
    "color_scale",
    "ColorScale",
    "noise_floor",
    "colormap_table",
    "view_rotation",
    "front_view",
    "COLORMAPS",
    "UNREACHABLE_COLOR",
    "VIEWS",
]
