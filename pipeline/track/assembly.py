"""Assembly of a 1D finite element model along the rail (x), banded or sparse.

Card
----
:func:`assemble` gathers the element blocks (beam elements, torsion bars) and the
node blocks (the web strip per tributary length) of a chain of nodes along x,
each element's stiffness carrying its hysteretic loss factor K(1 + iη), and the
support patterns S[kind] = g gᵀ at the rail seats (a share of a seat per support
node, so that half a seat sits at each end of a bay). It returns either a
:class:`Chain` in LAPACK band form (the finite track with absorbing ends) or the
sparse K, M, S (one periodic bay, densified by the caller).

Inputs: node positions (m), per-element loss factors, the model parts of
``pipeline.track.rail_model``. Outputs: matrices (SI); no files.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.linalg import solve_banded


@dataclass
class Chain:
    """A 1D FE model along x: n nodes, ``ndof`` unknowns per node, banded matrices.

    ``K`` (complex, includes hysteretic damping), ``C``, ``M`` and support
    patterns ``S[kind]`` are stored in LAPACK band form (l = u = 2 ndof − 1).
    """

    x: np.ndarray
    ndof: int
    K: np.ndarray
    C: np.ndarray
    M: np.ndarray
    S: dict
    support_nodes: np.ndarray

    @property
    def bw(self) -> int:
        """Half band width."""
        return 2 * self.ndof - 1

    def solve(self, omega: float, ks: dict, rhs: np.ndarray) -> np.ndarray:
        """Solve D(ω) u = rhs, D = K + iωC − ω²M + Σ_kind k_s[kind](ω) S[kind]."""
        ab = self.K + 1j * omega * self.C - omega**2 * self.M
        for kind, k in ks.items():
            ab = ab + k * self.S[kind]
        return solve_banded((self.bw, self.bw), ab, rhs, check_finite=False)


def _band(A: sp.spmatrix, bw: int) -> np.ndarray:
    A = sp.coo_matrix(A)
    ab = np.zeros((2 * bw + 1, A.shape[0]), dtype=complex)
    if A.nnz and np.max(np.abs(A.row - A.col)) > bw:
        raise ValueError("matrix wider than its band")
    np.add.at(ab, (bw + A.row - A.col, A.col), A.data)
    return ab


def assemble(x, eta, ndof, element_blocks, node_blocks, supports, patterns,
             support_share=None, banded=True):
    """Assemble a chain model (banded :class:`Chain`, or sparse K, M, S if not ``banded``).

    element_blocks(le) -> list of (dofs_local (k,), K (k,k), M (k,k)) with local dofs
    indexing the 2*ndof element unknowns; node_blocks(w) -> list of (dofs, K, M)
    per node with tributary length w; patterns: {kind: g (ndof,)} at support nodes,
    each support carrying the fraction ``support_share`` (default 1) of a rail seat.
    """
    n = len(x) * ndof
    supports = list(supports)
    support_share = [1.0] * len(supports) if support_share is None else list(support_share)
    rows, cols, kv, mv = [], [], [], []
    le_all = np.diff(x)
    cache = {}
    for e, le in enumerate(le_all):
        key = round(le, 12)
        if key not in cache:
            cache[key] = element_blocks(le)
        for dofs, Ke, Me in cache[key]:
            g = e * ndof + np.asarray(dofs)
            r, c = np.meshgrid(g, g, indexing="ij")
            rows.append(r.ravel())
            cols.append(c.ravel())
            kv.append((Ke * (1 + 1j * eta[e])).ravel())
            mv.append(Me.ravel())
    trib = np.zeros(len(x))
    trib[:-1] += le_all / 2
    trib[1:] += le_all / 2
    eta_node = np.zeros(len(x))
    eta_node[:-1] += eta / 2
    eta_node[1:] += eta / 2
    for i, w in enumerate(trib):
        for dofs, Kn, Mn in node_blocks(w):
            g = i * ndof + np.asarray(dofs)
            r, c = np.meshgrid(g, g, indexing="ij")
            rows.append(r.ravel())
            cols.append(c.ravel())
            kv.append((Kn * (1 + 1j * eta_node[i])).ravel())
            mv.append(Mn.ravel())
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    K = sp.coo_matrix((np.concatenate(kv), (rows, cols)), shape=(n, n)).tocsr()
    M = sp.coo_matrix((np.concatenate(mv).astype(complex), (rows, cols)), shape=(n, n)).tocsr()
    S = {}
    for kind, gvec in patterns.items():
        gvec = np.asarray(gvec, dtype=float)
        nz = np.flatnonzero(gvec)
        r, c, v = [], [], []
        for s_, share in zip(supports, support_share, strict=True):
            idx = s_ * ndof + nz
            rr, cc = np.meshgrid(idx, idx, indexing="ij")
            r.append(rr.ravel())
            c.append(cc.ravel())
            v.append(share * np.outer(gvec[nz], gvec[nz]).ravel())
        S[kind] = sp.coo_matrix((np.concatenate(v), (np.concatenate(r), np.concatenate(c))),
                                shape=(n, n)).tocsr()
    if not banded:
        return K, M, S
    bw = 2 * ndof - 1
    return Chain(x=x, ndof=ndof, K=_band(K, bw), C=np.zeros((2 * bw + 1, n), complex),
                 M=_band(M, bw), S={k: _band(v, bw) for k, v in S.items()},
                 support_nodes=np.asarray(supports))
