"""The ``njit`` decorator of the compiled kernels (internal).

Importing this module imports numba; only the kernel modules import it, and
they are imported lazily by the functions that use them, so ``import ddgkit``
never imports numba. Without numba the kernels run as plain Python (correct,
very slow).
"""

from __future__ import annotations

try:  # numba is a declared dependency; the fallback keeps ddgkit usable without it
    from numba import njit
except ImportError:  # pragma: no cover - exercised only without numba

    def njit(*args, **kwargs):  # type: ignore[no-redef]
        if len(args) == 1 and callable(args[0]) and not kwargs:
            return args[0]
        return lambda f: f


HAVE_NUMBA = njit.__module__.startswith("numba")

__all__ = ["njit", "HAVE_NUMBA"]
