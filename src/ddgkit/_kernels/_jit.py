"""The ``njit`` decorator of the compiled kernels (internal).

Importing this module imports numba (a core dependency); only the kernel
modules import it, and the functions that use them import those lazily, so
``import ddgkit`` never imports numba. Every kernel is compiled with
``cache=True``: a process after the first loads the machine code from
numba's cache instead of compiling it.
"""

from __future__ import annotations

from numba import njit

__all__ = ["njit"]
