"""Compiled (numba) kernels for the hot loops of ddgkit (internal).

Kernels are leaves: they take arrays and constants (tolerances, the
mollification factor) from their callers and import nothing from ddgkit
outside this package. The library has one route per hot loop, the kernel;
the plain NumPy formulation of each lives in the tests as its oracle
(``tests/test_kernels.py``).

This package's ``__init__`` imports no numba: the kernel modules
(:mod:`.geometry`, :mod:`.assembly`, ...) do, and the functions that use
them import them lazily, so ``import ddgkit`` never imports numba. Every
kernel is compiled with ``cache=True``: with an empty numba cache the first
call of each operation compiles its kernels, once per install; a later
process loads them from the cache.
"""

