"""ddgkit.operators: sparse operators on triangle meshes (SCOPE S15, S16).

Laplacians (cotan, FEM, uniform, intrinsic Delaunay and its refinement), mass matrices and the
discrete exterior calculus (``d0``, ``d1``, Hodge stars).
"""

from .dec import (
    d0,
    d1,
    hodge0,
    hodge0_intrinsic,
    hodge1,
    hodge1_intrinsic,
    hodge2,
    hodge2_intrinsic,
)
from .fem import divergence_operator, fem_stiffness_matrix, gradient_operator
from .intrinsic_delaunay import (
    IntrinsicTriangulation,
    LaplaceOperators,
    intrinsic_delaunay,
    intrinsic_delaunay_laplacian,
    intrinsic_delaunay_laplacian_intrinsic,
    intrinsic_delaunay_lengths,
)
from .intrinsic_refinement import (
    RefinedTriangulation,
    intrinsic_delaunay_refine,
    intrinsic_refined_laplacian,
)
from .laplacian import cotan_laplacian, cotan_laplacian_intrinsic
from .mass import mass_matrix, mass_matrix_intrinsic
from .polygon import (
    PolygonOperators,
    polygon_laplacian,
    polygon_mass,
    polygon_mean_curvature_normal,
    polygon_operators,
    virtual_vertex_weights,
)
from .uniform import uniform_laplacian

__all__ = [
    "PolygonOperators",
    "polygon_laplacian",
    "polygon_mass",
    "polygon_mean_curvature_normal",
    "polygon_operators",
    "virtual_vertex_weights",
    "cotan_laplacian",
    "cotan_laplacian_intrinsic",
    "mass_matrix",
    "mass_matrix_intrinsic",
    "fem_stiffness_matrix",
    "gradient_operator",
    "divergence_operator",
    "uniform_laplacian",
    "d0",
    "d1",
    "hodge0",
    "hodge1",
    "hodge2",
    "hodge0_intrinsic",
    "hodge1_intrinsic",
    "hodge2_intrinsic",
    "intrinsic_delaunay",
    "intrinsic_delaunay_lengths",
    "intrinsic_delaunay_laplacian",
    "intrinsic_delaunay_laplacian_intrinsic",
    "IntrinsicTriangulation",
    "LaplaceOperators",
    "intrinsic_delaunay_refine",
    "intrinsic_refined_laplacian",
    "RefinedTriangulation",
]
