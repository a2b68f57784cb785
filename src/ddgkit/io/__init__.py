"""ddgkit.io."""
