"""The verification lab pins the convergence orders the literature establishes.

A regression in any operator shows up here as a changed order. Non-convergent
cases are asserted as such (not skipped), with the reason.
"""

import numpy as np
import pytest

from ddgkit.errors import ParameterError
from ddgkit.verify import (
    CURVE_QUANTITIES,
    convergence_study,
    plot_convergence,
    verification_table,
    verify,
)

LEVELS = (2, 3, 4)


def study(q, surface="sphere", family="regular", levels=LEVELS):
    return convergence_study(q, surface=surface, family=family, levels=levels)


@pytest.mark.parametrize("surface", ["sphere", "torus", "ellipsoid"])
def test_area_is_second_order(surface):
    s = study("area", surface)
    assert np.all(s.orders_linf > 1.9)


def test_cotan_mean_curvature_second_order_on_icospheres():
    # Xu 2004 / STYLE.md 4.9: second order with mixed Voronoi areas on regular meshes
    s = study("H_cotan")
    assert np.all(s.orders_linf > 1.8)
    assert s.linf[-1] < 1e-5


def test_dihedral_mean_curvature_second_order_on_icospheres():
    assert np.all(study("H_dihedral").orders_linf > 1.8)


@pytest.mark.parametrize("surface", ["torus", "catenoid"])
def test_mean_and_gaussian_curvature_second_order_on_regular_grids(surface):
    assert np.all(study("H_cotan", surface, levels=(1, 2, 3)).orders_linf > 1.8)
    assert np.all(study("K_voronoi", surface, levels=(1, 2, 3)).orders_linf > 1.8)


def test_angle_defect_over_voronoi_area_second_order_on_icospheres():
    assert np.all(study("K_voronoi").orders_linf > 1.8)


def test_barycentric_pointwise_curvature_does_not_converge_on_icospheres():
    # documented non-convergence: the barycentric cell is not the right dual area at
    # the valence-5/6 pattern of an icosphere, so the max error stays near 15 %
    s = study("K_barycentric")
    assert np.all(s.linf > 0.1)
    assert s.linf[-1] > 0.9 * s.linf[0]


def test_cotan_mean_curvature_does_not_converge_pointwise_on_jittered_meshes():
    # Hildebrandt, Polthier, Wardetzky 2006: only weak convergence on irregular meshes
    s = study("H_cotan", family="jittered")
    assert s.linf[-1] > 0.2 and s.linf[-1] > 0.5 * s.linf[0]


def test_uv_sphere_mean_curvature_converges_despite_needles():
    assert np.all(study("H_cotan", family="uv", levels=(2, 3, 4)).orders_linf > 1.8)


def test_laplacian_of_z_first_order_pointwise_on_icospheres():
    # the tangential part of A^-1 W z is only first order at the irregular vertices
    s = study("laplacian_z")
    assert np.all(s.orders_linf > 0.9) and np.all(s.orders_linf < 1.5)


def test_sphere_eigenvalues_second_order():
    s = study("eigenvalues", levels=(2, 3, 4))
    assert np.all(s.orders_linf > 1.8)
    assert s.linf[-1] < 5e-3


def test_dijkstra_does_not_converge_and_fast_marching_is_first_order():
    dj = study("geodesic_dijkstra", levels=(2, 3, 4))
    fm = study("geodesic_fmm", levels=(2, 3, 4))
    assert np.all(dj.l2 > 0.05)  # metrication error of the edge graph
    assert np.all(fm.orders_l2 > 0.8)
    assert fm.l2[-1] < 0.1 * dj.l2[-1]


def test_heat_method_error_falls_with_refinement():
    s = study("geodesic_heat", levels=(2, 3, 4))
    assert s.l2[-1] < 0.6 * s.l2[0]
    assert s.l2[-1] < 0.02


@pytest.mark.parametrize("q", sorted(CURVE_QUANTITIES))
def test_curve_quantities_second_order_or_exact(q):
    s = convergence_study(q, levels=(1, 2, 3))
    if s.linf.max() < 1e-10:  # 2 sin(a/2)/l and the length variation are exact on circles
        assert q in ("circle_osculating_circle", "circle_length_variation")
    else:
        assert np.all(s.orders_linf > 1.9)


def test_table_and_plot(tmp_path):
    studies = verify(quick=True, quantities=["circle_tangent", "area"])
    t = verification_table(studies)
    assert t.count("\n") == 2 + len(studies)
    assert "| circle_tangent | circle | uniform |" in t
    plot_convergence(studies, str(tmp_path / "c.png"))
    assert (tmp_path / "c.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_errors_name_the_argument():
    with pytest.raises(ParameterError, match="quantity"):
        convergence_study("nope")
    with pytest.raises(ParameterError, match="surface"):
        convergence_study("laplacian_z", surface="torus")
    with pytest.raises(ParameterError, match="levels"):
        convergence_study("area", levels=(2,))
    with pytest.raises(ParameterError, match="quantities"):
        verify(quantities=["bogus"])


def test_cli_verify(tmp_path, capsys):
    from ddgkit.cli import main

    assert main(["verify", "--quick", "--quantity", "circle_tangent", "-o",
                 str(tmp_path / "v.md")]) == 0
    assert (tmp_path / "v.md").read_text().startswith("# ddgkit verification")
    assert (tmp_path / "v_convergence_curves.png").exists()
    assert "circle_tangent" in capsys.readouterr().out


def test_cotan_mean_curvature_is_exact_on_a_regular_cylinder():
    # every vertex of the regular cylinder grid sees the same symmetric star
    s = study("H_cotan", "cylinder", levels=(1, 2, 3))
    assert s.linf.max() < 1e-10


def test_principal_directions_second_order_on_the_torus():
    s = study("principal_directions", "torus", levels=(1, 2, 3))
    assert np.all(s.orders_linf > 1.8)


def test_flat_disk_curvature_is_zero_to_rounding_even_when_jittered():
    assert study("K_voronoi", "disk", "jittered", levels=(1, 2)).linf.max() < 1e-10
    assert study("H_cotan", "disk", "jittered", levels=(1, 2)).linf.max() < 1e-10


def test_area_second_order_on_cylinder_and_disk():
    for surface in ("cylinder", "disk"):
        assert np.all(study("area", surface, levels=(1, 2, 3)).orders_linf > 1.9)


def test_fast_marching_converges_on_a_jittered_disk_and_dijkstra_lags():
    fm = study("geodesic_fmm", "disk", "jittered", levels=(1, 2, 3))
    dj = study("geodesic_dijkstra", "disk", "jittered", levels=(1, 2, 3))
    assert fm.l2[-1] < 0.4 * fm.l2[0]
    assert fm.l2[-1] < 0.5 * dj.l2[-1]


def test_every_normal_weighting_is_first_order_in_l2_on_jittered_spheres():
    for q in ("normal_area", "normal_vector_area", "normal_angle", "normal_uniform",
              "normal_mean_curvature"):
        s = study(q, "sphere", "jittered", levels=(2, 3, 4))
        assert np.all(s.orders_l2 > 0.85), q


def test_log_map_is_second_order_on_the_flat_disk():
    # the affine log map is exact on a flat mesh up to the heat's truncation: measured
    # L2 orders 2.5-2.6 (regular), 2.3-2.8 (jittered)
    for family in ("regular", "jittered"):
        s = study("log_map", "disk", family, levels=(1, 2, 3))
        assert np.all(s.orders_l2 > 2.0) and np.all(s.orders_linf > 1.5), family
        assert s.linf[-1] < 2e-4


def test_log_map_converges_on_the_sphere():
    # |log| against the great-circle distance, direction against the initial bearing:
    # measured L2 3.6e-2, 1.3e-2, 5.2e-3 (orders 1.5, 1.4) on icospheres 2-4
    s = study("log_map", "sphere", levels=(2, 3, 4))
    assert np.all(s.orders_l2 > 1.2) and np.all(s.orders_linf > 0.9)
    assert s.l2[-1] < 6e-3 and s.linf[-1] < 0.03


def test_transport_against_great_circle_transport():
    # measured L2 angle errors 7.4e-3, 3.5e-3, 1.9e-3 rad (orders 1.1, 0.9) on icospheres 2-4
    s = study("transport", "sphere", levels=(2, 3, 4))
    assert np.all(s.orders_l2 > 0.8)
    assert s.l2[-1] < 2.5e-3 and s.linf[-1] < 0.008
    j = study("transport", "sphere", "jittered", levels=(2, 3, 4))
    assert np.all(j.orders_l2 > 0.7) and j.linf[-1] < 0.04


@pytest.mark.parametrize(("surface", "levels"), [("ellipsoid", (2, 3, 4, 5)),
                                                 ("torus", (1, 2, 3, 4))])
def test_approximate_distances_against_the_exact_polyhedral_one(surface, levels):
    """Against ddgkit's own exact distance on the same jittered mesh (SCOPE G1): fast
    marching is first order, the heat method converges more slowly and refine=True is
    more accurate than the plain heat method at every level (measured L2, jittered
    ellipsoid levels 2-5: fmm 6.9e-3 -> 1.1e-3, heat 4.3e-2 -> 1.4e-2, refined
    2.3e-2 -> 9.7e-3; torus levels 1-4: fmm 4.6e-3 -> 8.7e-4, heat 5.1e-2 -> 1.9e-2,
    refined 3.2e-2 -> 7.3e-3)."""
    got = {m: convergence_study(f"geodesic_{m}_polyhedral", surface=surface,
                                family="jittered", levels=levels)
           for m in ("fmm", "heat", "heat_refine")}
    fmm, heat, ref = (np.array(got[m].l2) for m in ("fmm", "heat", "heat_refine"))
    assert np.all(np.diff(fmm) < 0) and np.all(np.diff(ref) < 0)
    assert np.log2(fmm[0] / fmm[-1]) / (len(levels) - 1) > 0.75  # first order
    assert heat[-1] < 0.5 * heat[0]
    assert np.all(ref < heat)
    assert fmm[-1] < 1.5e-3 and ref[-1] < 1.2e-2 and heat[-1] < 2.5e-2
