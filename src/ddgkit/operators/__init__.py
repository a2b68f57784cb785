"""ddgkit.operators: sparse operators on triangle meshes (SCOPE S15, S16).

Laplacians (cotan, FEM, uniform, intrinsic Delaunay), mass matrices and the
discrete exterior calculus (``d0``, ``d1``, Hodge stars).
"""

from .fem import divergence_operator, fem_stiffness_matrix, gradient_operator
from .laplacian import cotan_laplacian, cotan_laplacian_intrinsic
from .mass import mass_matrix, mass_matrix_intrinsic

__all__ = [
    "cotan_laplacian",
    "cotan_laplacian_intrinsic",
    "mass_matrix",
    "mass_matrix_intrinsic",
    "fem_stiffness_matrix",
    "gradient_operator",
    "divergence_operator",
]
