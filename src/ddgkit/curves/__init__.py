"""ddgkit.curves."""
