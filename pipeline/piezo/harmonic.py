"""Cyclic-symmetry reduction of a sector model to one harmonic (complex Hermitian).

A structure of N identical sectors (angle α = 2π/N about the X2 axis) has modes
u(R X) = e^{ikα} R u(X), k = 0..N−1 (Thomas, "Dynamics of rotationally periodic
structures", Int. J. Numer. Meth. Eng. 14, 1979). On one sector, the
displacement dofs of the cut plane at θ_0 + α are written as u_s = e^{ikα} R u_m
of their rotated copies on the plane at θ_0 (u = T x); the Hermitian matrices
T^H K T, T^H M T, T^H K_uφ (φ lies inside the sector) then give exactly the
modes of harmonic k of the whole structure. A circuit of the sector stands for
the N circuits with voltages V_j = V e^{ikαj}, so "all circuits short (open)" is
V = 0 (Q = 0) of the sector.

The harmonic is kept complex: each eigenvalue of a harmonic 0 < k < N/2 appears
once (its cos and sin twins of the full structure are the real and imaginary
parts of one complex mode), and the factorisation is a complex LDLᴴ of half the
unknowns of the equivalent real form [[A, −B], [B, A]] (which would carry every
eigenvalue twice). For k = 0 and k = N/2 the phase e^{ikα} is ±1 and the
matrices are real (the rounding-level imaginary part of e^{iπ} is dropped).

Input: a sector model (:class:`pipeline.piezo.fe.Assembled`, one circuit) and the
node sets of its two cut planes. Output: an :class:`~pipeline.piezo.fe.Assembled`
(complex, or real for k = 0, N/2) usable by :func:`pipeline.piezo.fe.modes` and
:func:`pipeline.piezo.fe.modes_short_open`, with ``T`` (complex, sector dofs ×
independent dofs) the map u = T x back to the sector's dofs.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from pipeline.piezo.fe import Assembled


def _components(ub) -> np.ndarray:
    """Return the vector component (0, 1, 2) of every displacement dof of basis ``ub``."""
    comp = np.empty(ub.N, dtype=np.int64)
    for arr in (ub.nodal_dofs, ub.edge_dofs, ub.facet_dofs, ub.interior_dofs):
        arr = np.asarray(arr)
        if arr.size:
            for c in range(arr.shape[0]):
                comp[arr[c]] = c
    return comp


def _on_plane(pts: np.ndarray, loc: np.ndarray, nodes: np.ndarray, scale: float) -> np.ndarray:
    """Return the mask of dof locations ``loc`` on the plane fitted through mesh ``nodes``.

    A dof lies on a cut plane at a node or an edge midpoint of the plane.
    """
    X = pts[:, nodes]
    c0 = X.mean(axis=1)
    _, _, vt = np.linalg.svd((X - c0[:, None]).T, full_matrices=False)
    return np.abs(vt[-1] @ (loc - c0[:, None])) < 1e-9 * scale


def _by_location(loc: np.ndarray, comp: np.ndarray, dofs: np.ndarray, scale: float):
    """Return (table (p, 3) of the dof of each component, positions (p, 3)) per unique location."""
    keys, inv = np.unique(np.round(loc[:, dofs].T / (1e-9 * scale)).astype(np.int64),
                          axis=0, return_inverse=True)
    table = -np.ones((len(keys), 3), dtype=np.int64)
    table[inv.ravel(), comp[dofs]] = dofs
    pos = np.zeros((len(keys), 3))
    pos[inv.ravel()] = loc[:, dofs].T
    return table, pos


def rotation_x2(alpha: float) -> np.ndarray:
    """Return the rotation by ``alpha`` about the X2 axis."""
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array([[ca, 0.0, sa], [0.0, 1.0, 0.0], [-sa, 0.0, ca]])


def bloch_map(ub, master_nodes: np.ndarray, slave_nodes: np.ndarray, alpha: float,
              k: int) -> tuple[sp.csr_matrix, np.ndarray]:
    """Return (T, slave dofs): u = T x with the slave plane's dofs u_s = e^{ikα} R u_m.

    T is complex (sector dofs × independent dofs); the slave dofs are those
    eliminated.
    """
    N = ub.N
    comp = _components(ub)
    loc = ub.doflocs
    pts = ub.mesh.p
    scale = float(np.ptp(pts, axis=1).max())
    on_m = _on_plane(pts, loc, np.unique(master_nodes), scale)
    on_s = _on_plane(pts, loc, np.unique(slave_nodes), scale)
    R = rotation_x2(alpha)
    tm, pm_ = _by_location(loc, comp, np.flatnonzero(on_m), scale)
    tsl, ps_ = _by_location(loc, comp, np.flatnonzero(on_s), scale)
    if np.any(tm < 0) or np.any(tsl < 0) or len(tm) != len(tsl):
        raise ValueError("cyclic: cut planes do not carry matching dof sets")
    d, j = cKDTree((R @ pm_.T).T).query(ps_)
    if d.max() > 1e-7 * scale:
        raise ValueError(f"cyclic: cut-plane meshes are not periodic (mismatch {d.max():.2e} m)")
    slave = tsl.ravel()
    keep = np.ones(N, dtype=bool)
    keep[slave] = False
    indep = np.flatnonzero(keep)
    col = -np.ones(N, dtype=np.int64)
    col[indep] = np.arange(len(indep))
    ph = np.exp(1j * k * alpha)
    rows = [indep]
    cols = [col[indep]]
    vals = [np.ones(len(indep), dtype=complex)]
    for c in range(3):
        for dd in range(3):
            if R[c, dd] == 0.0:
                continue
            rows.append(tsl[:, c])
            cols.append(col[tm[j, dd]])
            vals.append(np.full(len(tsl), ph * R[c, dd]))
    T = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(N, len(indep)))
    return T, slave


def cyclic_harmonic(a: Assembled, master_nodes: np.ndarray, slave_nodes: np.ndarray,
                    alpha: float, k: int, axis: int = 1) -> Assembled:
    """Return the cyclic-symmetry reduction of sector model ``a`` for harmonic k (module card).

    ``master_nodes`` / ``slave_nodes`` are the mesh nodes of the cut planes at
    θ_0 and θ_0 + α.
    """
    if axis != 1:
        raise ValueError("cyclic axis must be X2")
    T, slave = bloch_map(a.ubasis, master_nodes, slave_nodes, alpha, k)
    if np.any(np.asarray(abs(a.Kup[slave]).sum(axis=1)).ravel() != 0):
        raise ValueError("cyclic: piezo regions touch the cut planes")
    TH = T.conj().T.tocsr()
    Kc = (TH @ a.K @ T).tocsr()
    Mc = (TH @ a.M @ T).tocsr()
    Cc = (TH @ a.Kup).tocsr()
    if a.P.shape[1] != 1:
        raise ValueError("cyclic: the sector must carry exactly one circuit")
    if np.isclose(np.cos(k * alpha) ** 2, 1.0, rtol=0, atol=1e-12):  # k = 0 or N/2: real
        Kc, Mc, Cc = Kc.real.tocsr(), Mc.real.tocsr(), Cc.real.tocsr()
    return Assembled(
        K=Kc, M=Mc, Kup=Cc, Kpp=a.Kpp, g=a.g, h=a.h, i=a.i, P=a.P, h_region=a.h_region,
        n_circuits=1, ubasis=a.ubasis, n_regions=a.n_regions, T=T,
    )
