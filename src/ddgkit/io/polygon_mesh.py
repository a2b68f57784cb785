"""Polygon meshes read and written as polygons (SCOPE P4)."""

from __future__ import annotations

import numpy as np

from ..errors import FileFormatError, MeshError
from ..mesh.polygons import PolygonMesh
from ._common import format_floats, memory_guard, reading, write_bytes
from .obj import parse_obj_polygons
from .off import parse_off_polygons
from .ply import parse_ply_polygons

__all__: list[str] = []


def read_polygon_mesh(path: str, fmt: str) -> PolygonMesh:
    """The :class:`PolygonMesh` of an OBJ, OFF or PLY file (faces not triangulated)."""
    with reading(path) as buf:
        if fmt == "obj":
            V, flat, counts = parse_obj_polygons(buf, path, True)
        elif fmt == "off":
            V, flat, counts = parse_off_polygons(buf, path, True)
        else:
            V, flat, counts = parse_ply_polygons(buf, path)
    with memory_guard(path):
        offsets = np.zeros(counts.size + 1, dtype=np.int64)
        np.cumsum(counts, out=offsets[1:])
        try:
            return PolygonMesh(V, offsets, flat)
        except FileFormatError:
            raise
        except MeshError as e:  # a repeated corner: name the file as well
            raise FileFormatError(f"{path}: {e.message}", path=path,
                                  face=getattr(e, "face", None),
                                  vertex=getattr(e, "vertex", None)) from None


def _face_text(P: PolygonMesh, prefix: str, base: int, with_count: bool) -> str:
    """One line per face: ``prefix [k] i0 i1 ...`` (indices plus ``base``)."""
    m, c = P.n_faces, P.indices.size
    if m == 0:
        return ""
    seps = np.full(c, " ", dtype=object)
    seps[P.offsets[1:] - 1] = "\n"
    heads = np.full(c, "", dtype=object)
    heads[P.offsets[:-1]] = [f"{prefix}{k} " for k in P.counts.tolist()] if with_count \
        else prefix
    fmt = "".join((np.asarray(heads) + "%d" + seps).tolist())
    return fmt % tuple((P.indices + base).tolist())


def write_polygon_mesh(path: str, fmt: str, P: PolygonMesh, binary: bool) -> None:
    """Write ``P`` as OBJ, OFF or PLY, each face with its own number of corners."""
    V = P.V
    if fmt == "obj":
        text = ("# written by ddgkit\n" + ("v %s %s %s\n" * V.shape[0]) % tuple(format_floats(V))
                + _face_text(P, "f ", 1, False))
        write_bytes(path, text.encode("ascii"))
        return
    if fmt == "off":
        text = (f"OFF\n{V.shape[0]} {P.n_faces} 0\n"
                + ("%s %s %s\n" * V.shape[0]) % tuple(format_floats(V))
                + _face_text(P, "", 0, True))
        write_bytes(path, text.encode("ascii"))
        return
    if V.shape[0] > np.iinfo(np.int32).max:
        raise MeshError(f"PLY 'int' indices address at most {np.iinfo(np.int32).max} vertices, "
                        f"got {V.shape[0]}")
    wide = P.n_faces > 0 and int(P.counts.max()) > 255
    count_type = "int" if wide else "uchar"
    kind = "binary_little_endian" if binary else "ascii"
    header = (f"ply\nformat {kind} 1.0\ncomment written by ddgkit\n"
              f"element vertex {V.shape[0]}\nproperty double x\nproperty double y\n"
              f"property double z\nelement face {P.n_faces}\n"
              f"property list {count_type} int vertex_indices\nend_header\n").encode("ascii")
    if not binary:
        body = (("%s %s %s\n" * V.shape[0]) % tuple(format_floats(V))
                + _face_text(P, "", 0, True)).encode("ascii")
        write_bytes(path, header + body)
        return
    w = 4 if wide else 1
    c = P.indices.size
    buf = np.zeros(w * P.n_faces + 4 * c, dtype=np.uint8)
    start = w * np.arange(P.n_faces, dtype=np.int64) + 4 * P.offsets[:-1]
    cnt = P.counts.astype("<i4" if wide else "u1").view(np.uint8).reshape(-1, w)
    buf[start[:, None] + np.arange(w)] = cnt
    pos = w * (P.owner + 1) + 4 * np.arange(c, dtype=np.int64)
    buf[pos[:, None] + np.arange(4)] = P.indices.astype("<i4").view(np.uint8).reshape(-1, 4)
    write_bytes(path, header + V.astype("<f8").tobytes() + buf.tobytes())
