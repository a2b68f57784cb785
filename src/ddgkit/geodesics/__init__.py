"""ddgkit.geodesics."""
