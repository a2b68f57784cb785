"""ddgkit.plot."""
