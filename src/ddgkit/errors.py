"""The ddgkit exception hierarchy.

Every error ddgkit raises on bad input is a :class:`DDGError`, which subclasses
:class:`ValueError` so that generic ``except ValueError`` code keeps working.
Each error carries the offending element as a structured attribute (``face``,
``vertex``, ``edge``, ``index``, ``path``, ``line``, ``offset``, ``parameter``)
and names it in its message, so that both programs and people can act on it.

Hierarchy::

    ValueError
    └── DDGError
        ├── ParameterError        bad option or argument (names the parameter)
        ├── MeshError             bad V/F arrays (names the face/vertex/edge)
        │   ├── DegenerateError   zero-area or otherwise degenerate geometry
        │   ├── NonManifoldError  an operation needs a manifold and the mesh is not
        │   └── FileFormatError   a mesh file cannot be parsed (names path:line)
        └── CurveError            bad polyline (names the point or edge index)
"""

from __future__ import annotations

__all__ = [
    "DDGError",
    "ParameterError",
    "MeshError",
    "DegenerateError",
    "NonManifoldError",
    "FileFormatError",
    "CurveError",
]


class DDGError(ValueError):
    """Base class of every ddgkit error (a :class:`ValueError`).

    Parameters
    ----------
    message : str
        A sentence for people; it names the offending element.
    **elements
        Structured fields for programs, e.g. ``face=3`` or ``line=17``. Each
        becomes an attribute; fields not given are ``None``.

    Examples
    --------
    >>> from ddgkit.errors import MeshError
    >>> err = MeshError("face 3 refers to vertex 9", face=3, vertex=9)
    >>> (err.face, err.vertex, err.edge)
    (3, 9, None)
    >>> isinstance(err, ValueError)
    True
    """

    #: names of the structured fields every ddgkit error carries
    fields = ("face", "vertex", "edge", "index", "path", "line", "offset", "parameter")

    def __init__(self, message: str, **elements: object) -> None:
        super().__init__(message)
        unknown = set(elements) - set(self.fields)
        if unknown:  # a programming error inside ddgkit, not user input
            raise TypeError(f"unknown error fields {sorted(unknown)}")
        for name in self.fields:
            setattr(self, name, elements.get(name))
        self.message = message


class ParameterError(DDGError):
    """An option or scalar argument is out of its domain (``.parameter`` names it)."""


class MeshError(DDGError):
    """The vertex or face arrays are malformed (``.face``/``.vertex``/``.edge``)."""


class DegenerateError(MeshError):
    """Geometry is degenerate where a formula would divide by zero (``.face``)."""


class NonManifoldError(MeshError):
    """An operation needs a manifold mesh; names the ``.edge`` or ``.vertex``."""


class FileFormatError(MeshError):
    """A file cannot be parsed; the message starts with ``path:line:`` (or byte offset)."""


class CurveError(DDGError):
    """A polyline is malformed or irregular (``.index`` names the point or edge)."""
