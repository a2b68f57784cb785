"""Fuzzing: random meshes, random corruptions and byte-level file mutations (issue 8, item 6).

Each hypothesis example is one call: a public function drawn from the whole
``(V, F)`` / ``(F, n)`` / ``(lengths, F, n)`` / polyline API on a random or
randomly corrupted input, or a reader on a mutated file. It must either
return a finite result (``+inf`` only for unreachable geodesic distances) with
one row per vertex, or raise a :class:`~ddgkit.errors.DDGError`; a single bad
index must be named with its face. Nothing else may escape, nothing may print.

Every example runs under ``_fuzz_helpers.guarded``: a wall-clock timer
(``setitimer``) turns a hang into a failure, and tracemalloc caps the bytes
allocated, so a blow-up fails too (in-process for speed: a subprocess per case
costs more than the case; see the helper's docstring). ``test_rlimit_subprocess``
re-runs a batch in a child with ``RLIMIT_AS`` set, without tracemalloc, as a
second line of defence, and would also catch a segfault (a negative return code).

The default run is seeded (``derandomize=True``, no example database) and
draws a few thousand examples in all. ``-m slow`` runs the same targets with
``DDGKIT_FUZZ_EXAMPLES`` examples each (default 20000), e.g.::

    DDGKIT_FUZZ_EXAMPLES=200000 pytest -m slow tests/test_reliability_fuzz.py
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import _fuzz_helpers as H
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import CurveError, FileFormatError

FNS = H.public_callables()
#: left out of the fuzz loop: rendering and plotting are slow and validated by the API walk
NOT_FUZZED = {"render_mesh", "render_fields", "viewer_html", "plot_curve", "mesh_summary"}
MESH_FUNCS = sorted(n for n, f in FNS.items()
                    if H.kind_of(n, f) in ("VF", "F", "LF") and n not in NOT_FUZZED
                    and n not in H.SKIP)
CURVE_FUNCS = sorted(n for n, f in FNS.items() if H.kind_of(n, f) == "P" and n not in NOT_FUZZED)

DEFAULT = {"mesh": 2500, "file": 2000, "curve": 800}
SLOW = int(os.environ.get("DDGKIT_FUZZ_EXAMPLES", "20000"))
TIME_LIMIT = 10.0  # seconds per case (the slowest target takes ~50 ms here)
MEMORY_CAP = 256 * 2**20  # bytes traced per case; the inputs are a few kB
TRACE = True  # the RLIMIT_AS child turns tracemalloc off


@pytest.fixture(scope="module", autouse=True)
def _compiled(tmp_path_factory):
    """Each fuzzed function and reader once on clean input, without the time limit.

    The limit is there to catch hangs; the first call of a compiled kernel in a
    fresh environment (empty numba cache, as in CI) spends up to tens of seconds
    compiling, which is not one.
    """
    V, F = ddg.icosphere(1.0, 1)
    for name in MESH_FUNCS:
        fn = FNS[name]
        kind = H.kind_of(name, fn)
        if kind == "LF":
            args = (ddg.face_edge_lengths(V, F), F)
        elif kind == "F":
            args = (F,)
        else:
            args = (V, F)
        H.guarded(lambda name=name, fn=fn, kind=kind, args=args: H.call(name, fn, kind, *args,
                                                                        n=len(V)),
                  seconds=600.0)
    th = np.linspace(0.0, 2.0 * np.pi, 40, endpoint=False)
    P = np.c_[np.cos(th), np.sin(th), 0.1 * np.sin(3.0 * th)]
    for name in CURVE_FUNCS:
        fn = FNS[name]
        args, kw = H.EXTRAS.get(name, lambda n: ((), {}))(len(P))
        if name not in H.POINT_CLOUD_FUNCS:
            kw = {**kw, "closed": True}
        H.guarded(lambda fn=fn, args=args, kw=kw: fn(P, *args, **kw), seconds=600.0)
    d = tmp_path_factory.mktemp("warm")
    for label, samples in SAMPLES.items():
        for which, data in enumerate(samples):
            p = d / f"{label}{which}{SUFFIX[label]}"
            p.write_bytes(data)
            for kw in ([{"merge_vertices": m} for m in (False, True)] if label.startswith("stl")
                       else [{"triangulate": t} for t in (False, True)]):
                H.guarded(lambda p=p, kw=kw: ddg.read_mesh(p, **kw), seconds=600.0)
    # polygons (a mutation can make one): the triangulation kernels
    poly = d / "poly.obj"
    poly.write_text(  # a cube of quads and an L-shaped hexagon: fans, rounds, ear clipping
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
        "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"
        "v 3 0 0\nv 5 0 0\nv 5 1 0\nv 4 1 0\nv 4 2 0\nv 3 2 0\nf 9 10 11 12 13 14\n")
    H.guarded(lambda: ddg.read_mesh(poly, triangulate=True), seconds=600.0)


def _settings(n: int):
    return settings(max_examples=n, derandomize=True, database=None, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# -- inputs --------------------------------------------------------------------------------


def _shape(rng: np.random.Generator, family: str) -> tuple[np.ndarray, np.ndarray]:
    if family == "icosphere":
        return ddg.icosphere(1.0, int(rng.integers(0, 2)))
    if family == "grid":
        return ddg.grid(int(rng.integers(2, 6)), int(rng.integers(2, 6)),
                        jitter=float(rng.uniform(0, 0.4)), seed=int(rng.integers(0, 99)))
    if family == "torus":
        return ddg.torus(1.0, 0.4, int(rng.integers(3, 7)), int(rng.integers(3, 6)))
    if family == "disk":
        return ddg.disk(1.0, int(rng.integers(1, 3)))
    # a random soup: any triples, possibly repeated corners
    n = int(rng.integers(3, 20))
    V = rng.normal(size=(n, 3))
    F = rng.integers(0, n, size=(int(rng.integers(1, 25)), 3))
    if rng.random() < 0.7:  # mostly distinct corners
        F = F[(F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])]
        if F.shape[0] == 0:
            F = np.array([[0, 1, 2]])
    return V, F


VALID_CORRUPTIONS = ("swap", "collapse", "coincident", "needle", "duplicate", "drop",
                     "unreferenced", "scale", "planar", "reverse_all",
                     # issue 23: no faces (item 3), thin in one direction (item 5),
                     # a face also present reversed (item 9), coordinates up to 1.7e308
                     # (item 8)
                     "no_faces", "thin", "fold", "near_max")
INVALID_CORRUPTIONS = ("negative", "index_n", "overflow", "uint64", "float_index",
                       "nan_vertex", "inf_vertex")


def _corrupt(rng, V, F, names):
    """Apply valid corruptions, then at most one invalid one; return V, F, culprit face."""
    V = np.array(V, dtype=float)
    F = np.array(F, dtype=np.int64)
    culprit = None
    for c in names:
        m, n = F.shape[0], V.shape[0]
        if m == 0:
            break
        i = int(rng.integers(0, m))
        k = int(rng.integers(0, 3))
        if c == "swap":
            F[i, [0, 1]] = F[i, [1, 0]]
        elif c == "reverse_all":
            F = F[:, ::-1].copy()
        elif c == "collapse":
            V[F[i]] = V[F[i, 0]]
        elif c == "coincident":
            V[F[i, 0]] = V[F[i, 1]]
        elif c == "needle":
            V[F[i, 0]] = V[F[i, 1]] + 1e-13 * (V[F[i, 2]] - V[F[i, 1]])
        elif c == "duplicate":
            F = np.vstack([F, F[rng.integers(0, m, size=int(rng.integers(1, 4)))]])
        elif c == "drop":
            keep = rng.random(m) > 0.3
            keep[0] = True
            F = F[keep]
        elif c == "unreferenced":
            V = np.vstack([V, rng.normal(size=(int(rng.integers(1, 4)), 3))])
        elif c == "scale":  # extreme scales: test_reliability_scale.py
            with np.errstate(over="ignore"):  # after "near_max": inf, a named bad vertex
                V = V * 10.0 ** float(rng.uniform(-30, 30))
        elif c == "planar":
            V[:, 2] = 0.0
        elif c == "no_faces":
            F = F[:0]
        elif c == "thin":
            V[:, k] *= 10.0 ** float(rng.uniform(-12, -6))
        elif c == "fold":
            F = np.vstack([F, F[i, [1, 0, 2]]])
        elif c == "near_max":
            big = float(np.abs(V).max())
            if 0 < big < np.inf:
                V = V / big * (float(rng.uniform(0.1, 1.0)) * 1.7e308)
        elif c == "negative":
            F[i, k] = -int(rng.integers(1, n + 2))
            culprit = i
        elif c == "index_n":
            F[i, k] = n + int(rng.integers(0, 3))
            culprit = i
        elif c == "overflow":
            F[i, k] = int(rng.choice([2**31, 2**32 + 1, 2**62, 2**63 - 1]))
            culprit = i
        elif c == "uint64":
            G = F.astype(np.uint64)
            G[i, k] = np.uint64(2**63 + int(rng.integers(0, 1000)))
            return V, G, i
        elif c == "float_index":
            G = F.astype(float)
            G[i, k] += 0.5
            return V, G, i
        elif c == "nan_vertex":
            V[F[i, k]] = np.nan
        elif c == "inf_vertex":
            V[F[i, k]] = -np.inf
    return V, F, culprit


mesh_cases = st.tuples(
    st.sampled_from(MESH_FUNCS),
    st.sampled_from(["icosphere", "grid", "torus", "disk", "soup"]),
    st.lists(st.sampled_from(VALID_CORRUPTIONS), max_size=3),
    st.one_of(st.none(), st.sampled_from(INVALID_CORRUPTIONS)),
    st.integers(0, 2**32 - 1),
)


def check_mesh_case(name, family, valid, invalid, seed) -> None:
    rng = np.random.default_rng(seed)
    V, F = _shape(rng, family)
    with np.errstate(over="ignore", invalid="ignore"):  # near_max + needle can give inf:
        V, F, culprit = _corrupt(rng, V, F, [*valid, *([invalid] if invalid else [])])
    fn = FNS[name]
    kind = H.kind_of(name, fn)
    n = len(V)
    if kind == "LF":
        if invalid is None or invalid in ("nan_vertex", "inf_vertex"):
            try:
                L = ddg.face_edge_lengths(np.nan_to_num(V, posinf=0, neginf=0), F)
            except ddg.DDGError:
                return
            if invalid is not None and len(L):  # corrupt a length instead of a vertex
                L[int(rng.integers(0, len(L))), int(rng.integers(0, 3))] = np.nan
                culprit = None
        else:
            L = rng.uniform(0.5, 1.0, size=(len(F), 3))
        thunk = lambda: H.call(name, fn, kind, L, F, n=n)  # noqa: E731
    elif kind == "F":
        thunk = lambda: H.call(name, fn, kind, F, n=n)  # noqa: E731
    elif name == "explicit_smoothing":
        thunk = lambda: fn(V, F, dt=1e-300, allow_unstable=True)  # noqa: E731
    else:
        thunk = lambda: H.call(name, fn, kind, V, F)  # noqa: E731
    o = H.guarded(thunk, seconds=TIME_LIMIT, max_bytes=MEMORY_CAP)
    where = f"{name} on {family}+{valid}+{invalid} seed={seed}"
    assert o.status in ("ok", "ddg"), f"{where}: {H.describe(o)}"
    assert not o.printed, f"{where}: printed {o.printed[:200]!r}"
    if o.status == "ddg":
        if culprit is not None and kind != "LF":
            assert re.search(rf"face {culprit}\b", str(o.exc)), f"{where}: {o.exc}"
        return
    assert culprit is None or kind == "F" and invalid in ("nan_vertex", "inf_vertex"), \
        f"{where}: accepted an invalid input"
    assert H.all_finite(o.value, allow_inf=name in H.MAY_BE_INF), f"{where}: non-finite output"
    if name in H.PER_VERTEX:
        assert H.first_rows(o.value) == n, f"{where}: rows {H.first_rows(o.value)} != {n}"


@_settings(DEFAULT["mesh"])
@given(case=mesh_cases)
def test_fuzz_mesh_functions(case):
    check_mesh_case(*case)


@pytest.mark.slow
@_settings(SLOW)
@given(case=mesh_cases)
def test_fuzz_mesh_functions_slow(case):
    check_mesh_case(*case)


# -- files -------------------------------------------------------------------------------


SUFFIX = {"off": ".off", "obj": ".obj", "ply_ascii": ".ply", "ply_binary": ".ply",
          "stl_ascii": ".stl", "stl_binary": ".stl"}


def _sample_bytes() -> dict[str, list[bytes]]:
    import tempfile

    out: dict[str, list[bytes]] = {k: [] for k in SUFFIX}
    with tempfile.TemporaryDirectory() as d:
        for V, F in (ddg.icosphere(1.0, 0), ddg.grid(3, 3, jitter=0.2)):
            for label in SUFFIX:
                p = Path(d) / f"s{SUFFIX[label]}"
                if label.startswith("ply"):
                    ddg.write_ply(p, V, F, binary=label.endswith("binary"))
                elif label.startswith("stl"):
                    ddg.write_stl(p, V, F, binary=label.endswith("binary"))
                else:
                    ddg.write_mesh(p, V, F)
                out[label].append(p.read_bytes())
    return out


SAMPLES = _sample_bytes()
MUTATIONS = ("flip", "insert", "delete", "duplicate", "digit", "bignum", "truncate", "newline")


def _mutate(rng, data: bytes, ops) -> bytes:
    b = bytearray(data)
    for op in ops:
        if not b:
            break
        i = int(rng.integers(0, len(b)))
        if op == "flip":
            b[i] = int(rng.integers(0, 256))
        elif op == "insert":
            b[i:i] = rng.integers(0, 256, size=int(rng.integers(1, 8)), dtype=np.uint8).tobytes()
        elif op == "delete":
            del b[i:i + int(rng.integers(1, 16))]
        elif op == "duplicate":
            j = min(len(b), i + int(rng.integers(1, 64)))
            b[j:j] = b[i:j]
        elif op == "digit":
            digits = [k for k, c in enumerate(b) if 48 <= c <= 57]
            if digits:
                b[digits[int(rng.integers(0, len(digits)))]] = int(rng.integers(48, 58))
        elif op == "bignum":
            b[i:i] = rng.choice([b"999999999999", b"-1", b"1e999", b"nan", b"4294967295",
                                 b"18446744073709551616"]).tobytes()
        elif op == "truncate":
            del b[i:]
        elif op == "newline":
            b[i:i] = rng.choice([b"\n", b"\r", b"\r\n", b"\t", b"#"]).tobytes()
    return bytes(b)


file_cases = st.tuples(
    st.sampled_from(sorted(SUFFIX)),
    st.integers(0, 1),
    st.lists(st.sampled_from(MUTATIONS), min_size=1, max_size=4),
    st.integers(0, 2**32 - 1),
)


def check_file_case(label, which, ops, seed, tmp: Path) -> None:
    rng = np.random.default_rng(seed)
    data = _mutate(rng, SAMPLES[label][which], ops)
    p = tmp / f"fuzz{SUFFIX[label]}"
    p.write_bytes(data)
    merge = label.startswith("stl") and bool(rng.integers(0, 2))
    tri = not label.startswith("stl") and bool(rng.integers(0, 2))
    kw = {"merge_vertices": merge} if label.startswith("stl") else {"triangulate": tri}
    o = H.guarded(lambda: ddg.read_mesh(p, **kw), seconds=TIME_LIMIT,
                  max_bytes=MEMORY_CAP if TRACE else None)
    where = f"{label}[{which}] {ops} seed={seed} ({len(data)} bytes)"
    assert o.status in ("ok", "ddg"), f"{where}: {H.describe(o)}"
    assert not o.printed, where
    if o.status == "ok":
        V, F = o.value
        assert V.dtype == np.float64 and F.dtype == np.int64, where
        assert np.isfinite(V).all(), where
        assert F.size == 0 or (F.min() >= 0 and F.max() < len(V)), where
        return
    e = o.exc
    assert isinstance(e, FileFormatError), f"{where}: {type(e).__name__}: {e}"
    assert re.match(rf"{re.escape(str(p))}:(\d+:| byte \d+:)", str(e)), f"{where}: {e}"
    assert e.line is not None or e.offset is not None, where


@_settings(DEFAULT["file"])
@given(case=file_cases)
def test_fuzz_file_mutations(case, tmp_path_factory):
    check_file_case(*case, tmp=_tmp(tmp_path_factory))


@pytest.mark.slow
@_settings(SLOW)
@given(case=file_cases)
def test_fuzz_file_mutations_slow(case, tmp_path_factory):
    check_file_case(*case, tmp=_tmp(tmp_path_factory))


_TMP: dict[str, Path] = {}


def _tmp(factory) -> Path:
    if "d" not in _TMP:
        _TMP["d"] = factory.mktemp("fuzz")
    return _TMP["d"]


# -- curves -------------------------------------------------------------------------------


CURVE_CORRUPTIONS = ("repeat_point", "foldback", "collinear", "scale", "nan", "inf", "short",
                     "planar", "jitter")

curve_cases = st.tuples(
    st.sampled_from(CURVE_FUNCS),
    st.sampled_from(["circle", "helix", "random", "trefoil"]),
    st.booleans(),
    st.lists(st.sampled_from(CURVE_CORRUPTIONS), max_size=3),
    st.integers(0, 2**32 - 1),
)


def check_curve_case(name, family, closed, corruptions, seed) -> None:
    rng = np.random.default_rng(seed)
    k = int(rng.integers(3, 40))
    if family == "circle":
        P = ddg.circle(max(k, 3))
    elif family == "helix":
        P = ddg.helix(max(k, 3))
    elif family == "trefoil":
        P = ddg.trefoil(max(k, 3))
    else:
        P = rng.normal(size=(k, int(rng.integers(2, 4))))
    P = np.array(P, dtype=float)
    for c in corruptions:
        if len(P) == 0:
            break
        i = int(rng.integers(0, len(P)))
        if c == "repeat_point":
            P = np.insert(P, i, P[i], axis=0)
        elif c == "foldback" and len(P) > 2:
            P[(i + 1) % len(P)] = P[(i - 1) % len(P)]
        elif c == "collinear" and len(P) > 2:
            P[i] = 0.5 * (P[i - 1] + P[(i + 1) % len(P)])
        elif c == "scale":
            P = P * 10.0 ** float(rng.uniform(-30, 30))
        elif c == "nan":
            P[i, 0] = np.nan
        elif c == "inf":
            P[i, -1] = np.inf
        elif c == "short":
            P = P[: int(rng.integers(0, 3))]
        elif c == "planar":
            P = P[:, :2]
        elif c == "jitter":
            P = P + 1e-9 * rng.normal(size=P.shape)
    nonfinite = np.flatnonzero(~np.isfinite(P).all(axis=1))
    bad_point = int(nonfinite[0]) if nonfinite.size else None
    fn = FNS[name]
    args, kw = H.EXTRAS.get(name, lambda n: ((), {}))(len(P))
    if name in H.CLOSED_CURVES:
        closed = True
    if name in H.POINT_CLOUD_FUNCS:  # the curve's points as a point cloud
        follow = H.FOLLOW_UP.get(name, lambda out, n: out)
        thunk = lambda: follow(fn(P, *args, **kw), len(P))  # noqa: E731
    else:
        thunk = lambda: fn(P, *args, closed=closed, **kw)  # noqa: E731
    o = H.guarded(thunk, seconds=TIME_LIMIT, max_bytes=MEMORY_CAP)
    where = f"{name} on {family} closed={closed} {corruptions} seed={seed}"
    assert o.status in ("ok", "ddg"), f"{where}: {H.describe(o)}"
    assert not o.printed, where
    if o.status == "ddg":
        if bad_point is not None and isinstance(o.exc, CurveError) and "finite" in str(o.exc):
            assert re.search(rf"point {bad_point}\b", str(o.exc)), f"{where}: {o.exc}"
        return
    assert bad_point is None or len(P) < 2, f"{where}: accepted a non-finite point"
    assert o.value is not None or name == "check_regular", where
    assert H.all_finite(o.value), f"{where}: non-finite output"


@_settings(DEFAULT["curve"])
@given(case=curve_cases)
def test_fuzz_curve_functions(case):
    check_curve_case(*case)


@pytest.mark.slow
@_settings(SLOW)
@given(case=curve_cases)
def test_fuzz_curve_functions_slow(case):
    check_curve_case(*case)


# -- a second line of defence: RLIMIT_AS in a child, no tracemalloc ------------------------


def test_rlimit_subprocess(tmp_path):
    # a child with a 3 GiB address-space limit reads header bombs and a few
    # hundred mutated files; an allocation beyond the limit would be a
    # MemoryError (a failure), and a crash a negative return code
    script = textwrap.dedent(f"""
        import resource, sys
        resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, 3 * 2**30))
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        import numpy as np, ddgkit as ddg
        from pathlib import Path
        import test_reliability_fuzz as T
        T.TRACE = False
        tmp = Path({str(tmp_path)!r})
        bombs = {{
            "a.off": b"OFF\\n1000000000000 1000000000000 0\\n0 0 0\\n",
            "b.ply": b"ply\\nformat binary_little_endian 1.0\\nelement vertex 4000000000\\n"
                     b"property double x\\nproperty double y\\nproperty double z\\nend_header\\n",
            "c.stl": b"\\0" * 80 + (4294967295).to_bytes(4, "little"),
        }}
        for name, data in bombs.items():
            (tmp / name).write_bytes(data)
            try:
                ddg.read_mesh(tmp / name)
            except ddg.FileFormatError:
                pass
        rng = np.random.default_rng(7)
        for i in range(300):
            label = sorted(T.SUFFIX)[i % 6]
            T.check_file_case(label, i % 2, ["flip", "bignum", "insert"][: 1 + i % 3],
                              int(rng.integers(0, 2**32)), tmp)
        print("ok")
    """)
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.strip() == "ok"


# -- the guard itself ---------------------------------------------------------------------


def test_guard_turns_a_hang_into_a_failure():
    def spin():
        while True:
            pass

    o = H.guarded(spin, seconds=0.2)
    assert o.status == "timeout"


def test_guard_sees_a_numpy_blow_up():
    o = H.guarded(lambda: np.ones(50_000_000), seconds=20, max_bytes=MEMORY_CAP)
    assert o.status == "memory" and o.peak >= 400_000_000


def test_guard_sees_c_level_output():
    o = H.guarded(lambda: os.write(2, b"from C\n"), seconds=5)
    assert o.status == "ok" and "from C" in o.printed
