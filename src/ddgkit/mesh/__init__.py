"""ddgkit.mesh."""
