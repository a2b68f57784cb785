"""Subcommands of the ``ddgkit`` command line, one module each (see ``ddgkit.cli``)."""
