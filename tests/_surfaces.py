"""Test surfaces with known curvature, shared by the curvature estimator tests."""

import numpy as np

import ddgkit as ddg


def dots(A, B):
    """Row-wise dot products of two (n, 3) arrays."""
    return np.einsum("ij,ij->i", A, B)


def jittered_sphere(sub, seed, amount=0.3):
    """Unit icosphere with vertices moved tangentially by ``amount`` edge lengths.

    Returns ``V, F, h`` (``h``: mean edge length before the jitter); every
    vertex stays on the sphere, so the truth is still k1 = k2 = 1.
    """
    V, F = ddg.icosphere(1.0, sub)
    h = ddg.face_edge_lengths(V, F).mean()
    rng = np.random.default_rng(seed)
    d = rng.uniform(-1, 1, size=V.shape)
    d -= dots(d, V)[:, None] * V
    V = V + amount * h * d
    return V / np.linalg.norm(V, axis=1, keepdims=True), F, h


def torus_truth(R, r, nu, nv):
    """``ddg.torus`` with its closed-form curvatures and principal directions.

    Returns ``V, F, k1, k2, t_tube, t_ring``: k1 = 1/r around the tube,
    k2 = cos v / (R + r cos v) around the ring, and the unit directions.
    """
    V, F = ddg.torus(major=R, minor=r, n_major=nu, n_minor=nv)
    i = np.arange(len(V))
    u, v = 2 * np.pi * (i // nv) / nu, 2 * np.pi * (i % nv) / nv
    k1 = np.full(len(V), 1 / r)
    k2 = np.cos(v) / (R + r * np.cos(v))
    t_tube = np.stack([-np.sin(v) * np.cos(u), -np.sin(v) * np.sin(u), np.cos(v)], 1)
    t_ring = np.stack([-np.sin(u), np.cos(u), np.zeros_like(u)], 1)
    return V, F, k1, k2, t_tube, t_ring
