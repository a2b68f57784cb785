"""ddgkit.geometry."""
