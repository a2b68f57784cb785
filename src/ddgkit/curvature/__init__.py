"""ddgkit.curvature."""
