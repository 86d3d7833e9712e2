r"""Eigenvalues of A + b gᵀ for many g: a rank-one update of one diagonalised matrix.

Card
----
The regime map solves x' = (A + B J C) x at some 70 friction slopes per variant,
where only the contact's lateral row of J changes with the slope:

    B J C = b0 (c c0 + μ2 k_h c1)ᵀ + k_h b1 c1ᵀ,    J = [[c, μ2 k_h], [0, k_h]]

(b0, b1 the columns of B, c0, c1 the rows of C), so A + B J C = A' + b0 gᵀ with the
fixed A' = A + k_h b1 c1ᵀ and g = c c0 + μ2 k_h c1. With A' = V Λ V⁻¹
diagonalised once, A' + b0 gᵀ is similar to the diagonal-plus-rank-one matrix
Λ + u wᵀ (u = V⁻¹ b0, w = Vᵀ g), whose eigenvalues are the zeros of the secular
function (matrix determinant lemma)

    f(z) = 1 − Σ_i u_i w_i / (z − λ_i),    p(z) = Π_i (z − λ_i) f(z).

They are found all at once by the Aberth–Ehrlich iteration on p (O. Aberth,
Math. Comp. 27 (1973) 339-344; D. A. Bini, Numer. Algorithms 13 (1996) 179-200),

    z_k ← z_k − N_k / (1 − N_k Σ_{j≠k} 1/(z_k − z_j)),
    N_k = p/p' (z_k) = f / (f Σ_i 1/(z_k − λ_i) + f'),   f' = Σ_i u_i w_i/(z_k − λ_i)²,

started from the roots at the previous slope (the roots move little between
neighbouring slopes), each root frozen once its step is below ``tol`` of its
modulus: O(n²) per step instead of LAPACK's O(n³) QR algorithm.

Deflation (as in the divide-and-conquer eigensolvers: J. J. Dongarra and
D. C. Sorensen, SIAM J. Sci. Stat. Comput. 8 (1987) s139-s154): a state the
contact does not reach or see has a residue u_i w_i at rounding level, and its
root sits on the pole λ_i, where the iteration's 1/(z − λ_i) is not finite. To
first order the root is λ_i + δ_i with δ_i = u_i w_i / (1 − Σ_{j≠i} u_j w_j/(λ_i − λ_j));
where |δ_i| is below ``TOL`` |λ_i| (the accuracy of a converged root) λ_i is taken as
the root and left out of the secular function, whose other roots are iterated. The result is
accepted only if every root converged within ``max_steps``, every step was finite,
and the roots sum to the trace of Λ + u wᵀ; otherwise :meth:`RankOne.roots`
returns None, the caller solves the matrix with LAPACK and restarts the iteration
from those roots (tests compare both over the map's slopes). The eigenvector of a root
z is V (z − Λ)⁻¹ u, from the same diagonal form (:meth:`RankOne.vectors`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: relative step below which a root is converged
TOL = 1e-14
#: Aberth steps allowed before the caller falls back to LAPACK
MAX_STEPS = 40
#: relative defect of the trace identity Σ z = Σ λ + uᵀw that is accepted
TRACE_TOL = 1e-9


@dataclass
class RankOne:
    """A' = V Λ V⁻¹ and the fixed parts of u wᵀ; ``last``: the roots of the previous call."""

    lam: np.ndarray   # (n,) eigenvalues of A'
    u: np.ndarray     # (n,) V⁻¹ b0
    Vc: np.ndarray    # (2, n) (c0, c1) V
    k_h: float        # the fixed J[1, 1] that A' contains
    last: np.ndarray  # (n,) starting roots of the next call
    V: np.ndarray     # (n, n) eigenvectors of A' (columns)

    @classmethod
    def of(cls, A: np.ndarray, B: np.ndarray, C: np.ndarray, J0: np.ndarray) -> RankOne:
        """Diagonalise A' = A + k_h b1 c1ᵀ (k_h = J0[1, 1]); start from the roots at J0."""
        k_h = float(J0[1, 1])
        lam, V = np.linalg.eig(A + k_h * np.outer(B[:, 1], C[1]))
        u = np.linalg.solve(V, B[:, 0].astype(complex))
        start = np.linalg.eigvals(A + B @ J0 @ C)
        return cls(lam, u, C @ V, k_h, start, V)

    def roots(self, J: np.ndarray) -> np.ndarray | None:
        """Eigenvalues of A + B J C (module card), or None where the iteration is not trusted.

        ``J`` must have the contact Jacobian's form, [[c, μ2 k_h], [0, k_h]] with this k_h.
        """
        if J[1, 0] != 0.0 or J[1, 1] != self.k_h:
            return None
        w = self._w(J)
        r = self.u * w
        fixed = _deflated(self.lam, r)
        z = _aberth(self.lam[~fixed], r[~fixed], _without_nearest(self.last, self.lam[fixed]))
        if z is None:
            return None
        z = np.concatenate([z, self.lam[fixed]])
        trace = self.lam.sum() + self.u @ w
        if abs(z.sum() - trace) > TRACE_TOL * np.abs(self.lam).sum():
            return None
        self.last = z
        return z

    def _w(self, J: np.ndarray) -> np.ndarray:
        """Return w = Vᵀ g, g = J[0, 0] c0 + J[0, 1] c1 (module card)."""
        return J[0, 0] * self.Vc[0] + J[0, 1] * self.Vc[1]

    def vectors(self, z: np.ndarray, J: np.ndarray, rows=slice(None)) -> np.ndarray:
        """Right eigenvectors of A + B J C at its roots ``z`` (columns, unnormalised, ``rows``).

        In the diagonal basis, (z − Λ) y = u (wᵀ y) gives y = (z − Λ)⁻¹ u, and the
        eigenvector is V y. A root on a pole λ_i (a deflated state) has y_i = 1 and,
        from the other rows, y_k = u_k s/(λ_i − λ_k) with s = wᵀ y =
        w_i/(1 − Σ_{k≠i} u_k w_k/(λ_i − λ_k)) (exact where u_i = 0, e_i where w_i = 0).
        """
        z = np.asarray(z, dtype=complex)
        w = self._w(J)
        with np.errstate(divide="ignore", invalid="ignore"):
            Y = self.u[:, None] / (z[None, :] - self.lam[:, None])
        for j in np.flatnonzero(~np.all(np.isfinite(Y), axis=0)):
            i = int(np.argmin(np.abs(z[j] - self.lam)))
            d = self.lam[i] - self.lam
            d[i] = np.inf
            s = w[i] / (1.0 - np.sum(self.u * w / d))
            Y[:, j] = self.u * s / d
            Y[i, j] = 1.0
        return self.V[rows] @ Y

    def restart(self, roots: np.ndarray) -> None:
        """Start the next call from ``roots`` (LAPACK's, where :meth:`roots` declined)."""
        self.last = np.asarray(roots, dtype=complex)


def _deflated(lam: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Mask of the poles that are roots to ``TOL`` (module card: |δ_i| ≤ TOL |λ_i|)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        D = 1.0 / (lam[:, None] - lam[None, :])
        np.fill_diagonal(D, 0.0)
        delta = np.abs(r) / np.abs(1.0 - D @ r)
    return np.isfinite(delta) & (delta <= TOL * np.abs(lam))


def _without_nearest(z: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Return a copy of the roots ``z`` less the one nearest each of ``poles`` (once each)."""
    left = np.ones(z.size, dtype=bool)
    for p in poles:
        d = np.where(left, np.abs(z - p), np.inf)
        left[int(np.argmin(d))] = False
    return z[left].copy()


def _aberth(lam: np.ndarray, r: np.ndarray, z: np.ndarray) -> np.ndarray | None:
    """Zeros of Π(z − λ_i)(1 − Σ r_i/(z − λ_i)) from the start ``z`` (module card), or None."""
    act = np.ones(z.size, dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(MAX_STEPS):
            idx = np.flatnonzero(act)
            za = z[idx]
            D = 1.0 / (za[:, None] - lam[None, :])
            f = 1.0 - D @ r
            N = f / (f * D.sum(axis=1) + (D * D) @ r)  # p/p', 0 at a root (f = 0)
            E = za[:, None] - z[None, :]
            E[np.arange(idx.size), idx] = np.inf  # leave out j = k
            dz = N / (1.0 - N * (1.0 / E).sum(axis=1))
            if not np.all(np.isfinite(dz)):
                return None
            z[idx] = za - dz
            act[idx[np.abs(dz) <= TOL * np.abs(za)]] = False
            if not act.any():
                return z
    return None
