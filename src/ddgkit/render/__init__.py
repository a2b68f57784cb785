"""Pictures of meshes and curves: PNG renders, curve plots and a WebGL viewer page.

The PNG renderer (:func:`render_mesh`) and the viewer writer
(:func:`write_viewer`) need only NumPy; :func:`plot_curve` needs matplotlib
(the ``plot`` extra) and imports it only when called.
"""

from __future__ import annotations

from .camera import VIEWS, view_rotation
from .colormaps import COLORMAPS, apply_colormap, color_limits, colormap_table
from .curveplot import plot_curve
from .panels import render_fields, render_fields_png, tile_images
from .png import read_png, save_png
from .raster import render_mesh, render_mesh_png
from .viewer import viewer_html, write_viewer

__all__ = [
    "render_mesh",
    "render_mesh_png",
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
    "colormap_table",
    "view_rotation",
    "COLORMAPS",
    "VIEWS",
]
