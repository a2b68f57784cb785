"""ddgkit.datasets."""
