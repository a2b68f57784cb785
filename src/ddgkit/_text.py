"""Text that is safe to show: file names and labels on a terminal.

A file name may hold any byte but ``/`` and NUL, including the escape character that starts
a terminal control sequence. ddgkit never writes such a name raw to a terminal, a progress
line or an error message: :func:`printable` replaces every control character by a visible
escape.
"""

from __future__ import annotations

import re

__all__ = ["printable"]

# C0 controls, DEL, C1 controls, and the two Unicode line and paragraph separators
_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029]")


def _escape(match: re.Match[str]) -> str:
    code = ord(match.group())
    return f"\\x{code:02x}" if code <= 0xFF else f"\\u{code:04x}"


def printable(text: object) -> str:
    r"""``str(text)`` with each control character shown as a ``\xNN`` or ``\uNNNN`` escape.

    Parameters
    ----------
    text : object
        A file name, a path or any label; it is converted with ``str``.

    Returns
    -------
    str
        The same text with C0 and C1 control characters, DEL, U+2028 and U+2029 replaced by
        backslash escapes; every other character (including non-ASCII letters) is kept.

    Examples
    --------
    >>> printable("mesh\x1b[2J.obj")
    'mesh\\x1b[2J.obj'
    >>> printable("bunny.obj")
    'bunny.obj'
    """
    return _CONTROL.sub(_escape, str(text))
