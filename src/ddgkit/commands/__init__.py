"""The ``ddgkit`` subcommands, one module each; the grammar they share is in ``_common``."""

from ._common import cli_message

__all__ = ["cli_message"]
