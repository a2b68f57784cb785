"""ddgkit.operators."""
