"""Tests for ddgkit.curves.io: curve files (CSV/TXT and NPY)."""

import numpy as np
import pytest

from ddgkit.curves import read_curve, write_curve
from ddgkit.errors import CurveError
from ddgkit.shapes import helix


@pytest.mark.parametrize("suffix", [".csv", ".txt", ".dat", ".xyz", ".npy", ".CSV"])
@pytest.mark.parametrize("d", [2, 3])
def test_round_trip_is_exact(tmp_path, suffix, d, rng):
    P = rng.normal(size=(25, d)) * 10.0 ** rng.integers(-8, 8, size=(25, 1))
    f = tmp_path / f"curve{suffix}"
    write_curve(f, P)
    Q = read_curve(f)
    assert Q.dtype == np.float64 and Q.shape == P.shape
    np.testing.assert_array_equal(Q, P)


def test_path_may_be_a_string(tmp_path):
    f = str(tmp_path / "h.npy")
    write_curve(f, helix(10))
    np.testing.assert_array_equal(read_curve(f), helix(10))


def test_separators_comments_and_header(tmp_path):
    f = tmp_path / "mixed.txt"
    f.write_text(
        "# exported by hand\n"
        "x, y, z\n"
        "\n"
        "0,0,0\n"
        "1 2\t3   # trailing comment\n"
        "  4 ,\t5 , 6e-1\n"
        "#7 8 9\n"
    )
    np.testing.assert_array_equal(read_curve(f), [[0, 0, 0], [1, 2, 3], [4, 5, 0.6]])


def test_written_text_names_the_columns(tmp_path):
    f = tmp_path / "c.txt"
    write_curve(f, [[1, 2, 3], [4, 5, 6]])
    assert f.read_text().splitlines() == ["# x y z", "1 2 3", "4 5 6"]


@pytest.mark.parametrize(
    "text, line, message",
    [
        ("0 0\n1 one\n", 2, r"'one' is not a number"),
        ("0 0\n1 1\n\n2 2 2\n", 4, r"3 coordinates, but line 1 has 2"),
        ("# c\n5\n", 2, r"expected 2 or 3 coordinates"),
        ("0 0 0 0\n", 1, r"got 4"),
        ("0 0\nnan 1\n", 2, r"finite"),
        ("0 0\n1 inf\n", 2, r"finite"),
        ("x y\n0 0\nx y\n", 3, r"'x' is not a number"),  # only the first line may be a header
    ],
)
def test_parse_errors_give_path_and_line(tmp_path, text, line, message):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(CurveError, match=message) as e:
        read_curve(f)
    assert str(e.value).startswith(f"{f}:{line}: ")
    assert e.value.line == line and e.value.path == str(f)


def test_empty_and_unknown_files(tmp_path):
    empty = tmp_path / "e.txt"
    empty.write_text("# nothing here\n\n")
    with pytest.raises(CurveError, match="no points"):
        read_curve(empty)
    with pytest.raises(CurveError, match="unknown curve file type '.obj'"):
        read_curve(tmp_path / "c.obj")
    with pytest.raises(CurveError, match="unknown curve file type"):
        write_curve(tmp_path / "c", [[0, 0], [1, 1]])
    with pytest.raises(FileNotFoundError):
        read_curve(tmp_path / "missing.csv")


def test_bad_npy_files(tmp_path):
    f = tmp_path / "a.npy"
    np.save(f, np.zeros((4, 5)))
    with pytest.raises(CurveError, match=r"shape \(4, 5\)"):
        read_curve(f)
    np.save(f, np.array([[0.0, 1.0], [np.inf, 0.0]]))
    with pytest.raises(CurveError, match="point 1 is not finite") as e:
        read_curve(f)
    assert e.value.index == 1
    np.save(f, np.array([["a", "b"], ["c", "d"]]))
    with pytest.raises(CurveError, match="dtype"):
        read_curve(f)
    g = tmp_path / "junk.npy"
    g.write_bytes(b"not an array")
    with pytest.raises(CurveError, match="not a readable"):
        read_curve(g)


def test_binary_text_is_refused(tmp_path):
    f = tmp_path / "b.txt"
    f.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(CurveError, match="UTF-8"):
        read_curve(f)


def test_write_validates_points(tmp_path):
    with pytest.raises(CurveError, match="point 0 is not finite"):
        write_curve(tmp_path / "c.csv", [[np.nan, 0], [1, 1]])
