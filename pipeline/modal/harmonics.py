"""A 3D mode field seen as Fourier harmonics in θ, and labelled by the axisymmetric rule.

Card
----
Cylindrical frame of pipeline.core.contracts: axis = X2 (the section's y), θ
from direction +3 toward +1, so X = (r sin θ, y, r cos θ) and
e_r = (sin θ, 0, cos θ), e_θ = (cos θ, 0, −sin θ), e_y = (0, 1, 0).
Each mode is sampled on N_θ equally spaced meridian half-planes at section
points (r_j, y_j) (:func:`section_sampler`, :func:`probe_matrix`) and
Fourier-analysed in θ (discrete Fourier series, exact for harmonics
|m| < N_θ/2, :func:`fourier_harmonics`). The energy of harmonic m is

    E_m = c_m Σ_j w_j Σ_c |ẑ_{c,m}(r_j, y_j)|²,   c_0 = 2π, c_m = π,
    w_j = r_j ΔA_j                                   (the kinetic-energy weight),

and the mode's nodal-diameter count m is argmax E_m; its purity is
E_m / Σ E. The harmonic-m part is then rotated to the contract's partner
(u_r, u_y ∝ cos mθ, u_θ ∝ sin mθ, :func:`harmonic_profile`) and handed, as a
section profile (U, V, W), to the axisymmetric model's classifier
(pipeline.modal.classify), which counts nodal circles n and names the family
(:func:`classify_modes`): both models are labelled by one rule. Used by the
3D model here and by the piezo stage (its ring and sector meshes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree
from skfem import Basis, ElementTetP2

from pipeline.modal.classify import classify as classify_section

TWO_PI = 2.0 * math.pi


def cylindrical_to_xyz(r, theta, y):
    """Return X = (r sin θ, y, r cos θ) (pipeline.core.contracts), shape (3, ...)."""
    return np.array([r * np.sin(theta), y * np.ones_like(theta), r * np.cos(theta)])


def cylindrical_basis(theta):
    """Return the unit vectors e_r, e_θ, e_y as arrays of shape (3, ...)."""
    s, c = np.sin(theta), np.cos(theta)
    z, o = np.zeros_like(theta), np.ones_like(theta)
    return np.array([s, z, c]), np.array([c, z, -s]), np.array([z, o, z])


def probe_matrix(mesh, x: np.ndarray,
                 outside_tol: float = 0.25) -> tuple[sp.csr_matrix, np.ndarray]:
    """Return (P, ok): P @ u_scalar gives a scalar P2 field at the points ``x`` (3, p).

    Each point is located in the straight tetrahedron (vertices of ``mesh``)
    whose barycentric coordinates are least negative among the 12 with the
    nearest centroids; points marginally outside the faceted mesh (curved
    surfaces) are evaluated by extrapolating that element's quadratic field.
    ``ok`` is False for points farther out than ``outside_tol`` in barycentric
    measure; their rows are zero.
    """
    p, t = mesh.p, mesh.t
    basis = Basis(mesh, ElementTetP2(), intorder=1)
    elem = ElementTetP2()
    cent = p[:, t].mean(axis=1)
    tree = cKDTree(cent.T)
    _, cand = tree.query(x.T, k=min(12, t.shape[1]))
    cand = np.atleast_2d(cand)
    p0 = p[:, t[0]]
    A = np.stack([p[:, t[1]] - p0, p[:, t[2]] - p0, p[:, t[3]] - p0], axis=-1)  # (3, ne, 3)
    Ainv = np.linalg.inv(np.moveaxis(A, 0, 1))  # (ne, 3, 3)
    best = np.full(x.shape[1], -np.inf)
    best_e = np.zeros(x.shape[1], dtype=np.int64)
    best_X = np.zeros((3, x.shape[1]))
    for j in range(cand.shape[1]):
        e = cand[:, j]
        X = np.einsum("pij,jp->ip", Ainv[e], x - p0[:, e])
        bary = np.vstack([1.0 - X.sum(axis=0), X])
        score = bary.min(axis=0)
        better = score > best
        best[better], best_e[better], best_X[:, better] = score[better], e[better], X[:, better]
    ok = best > -outside_tol
    rows, cols, vals = [], [], []
    for i in range(elem.doflocs.shape[0]):
        phi_i, _ = elem.lbasis(best_X, i)
        rows.append(np.arange(x.shape[1]))
        cols.append(basis.element_dofs[i, best_e])
        vals.append(np.where(ok, phi_i, 0.0))
    P = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(x.shape[1], basis.N))
    return P, ok


@dataclass
class SectionSampler:
    """Samples mode shapes on N_θ meridian half-planes at section points (r_j, y_j)."""

    r: np.ndarray          # (p,) m
    y: np.ndarray          # (p,) m
    weight: np.ndarray     # (p,) r ΔA (m³/rad)
    n_theta: int
    P: sp.csr_matrix       # (p·N_θ, n_scalar)
    theta: np.ndarray | None = None  # (N_θ,) sample angles (rad); None: 2πi/N_θ

    def cylindrical(self, phi: np.ndarray) -> np.ndarray:
        """Return (u_r, u_θ, u_y) of the vector P2 fields ``phi`` (3 n, k): shape (3, p, N_θ, k)."""
        k = phi.shape[1]
        ux = np.stack([self.P @ phi[c::3] for c in range(3)])          # (3, p·N_θ, k)
        ux = ux.reshape(3, self.r.size, self.n_theta, k)
        theta = self.theta
        if theta is None:
            theta = TWO_PI * np.arange(self.n_theta) / self.n_theta
        er, et, ey = cylindrical_basis(theta)
        return np.stack([np.einsum("ct,cptk->ptk", e, ux) for e in (er, et, ey)])

    def harmonics(self, phi: np.ndarray, m_max: int):
        """Return (energy (k, m_max+1), z (3, p, m_max+1, k) complex): :func:`fourier_harmonics`."""
        return fourier_harmonics(self.cylindrical(phi), self.weight, m_max)


def fourier_harmonics(u: np.ndarray, weight: np.ndarray, m_max: int):
    """Return (energy (k, m_max+1), z (3, p, m_max+1, k) complex) of the θ-Fourier series.

    ``u`` (3, p, N_θ, k): cylindrical components sampled at N_θ equally spaced
    angles θ_0 + 2πi/N_θ (θ_0 only rotates the phases of z, not the energies).
    z_{c,m} = (1/π) Σ_θ u_c e^{−imθ} Δθ (m ≥ 1), (1/2π) Σ ... (m = 0), so that
    u_c = Re Σ_m z_{c,m} e^{imθ}; energy E_m = c_m Σ_j w_j Σ_c |z_{c,m}|².
    """
    n_theta = u.shape[2]
    zf = np.fft.rfft(u, axis=2) / n_theta                              # (3, p, N_θ/2+1, k)
    z = 2.0 * zf[:, :, : m_max + 1]
    z[:, :, 0] *= 0.5
    cm = np.array([TWO_PI] + [math.pi] * m_max)
    energy = np.einsum("p,cpmk->km", weight, np.abs(z) ** 2) * cm
    return energy, z


def section_sampler(mesh, n_theta: int = 48, spacing: float | None = None,
                    points: tuple[np.ndarray, np.ndarray] | None = None,
                    thetas: np.ndarray | None = None, theta_grid: float = 0.0) -> SectionSampler:
    """Build a :class:`SectionSampler` for ``mesh`` (axis X2, θ per pipeline.core.contracts).

    Section points: ``points = (r, y)`` if given (weights: r, i.e. uniform
    area), else a uniform (r, y) grid of pitch ``spacing`` (default: a third
    of the median edge length) kept where it lies inside the mesh at
    θ = ``theta_grid``. Sample angles: ``thetas`` if given (a sector mesh,
    pipeline.piezo.cyclic), else the N_θ angles 2πi/N_θ.
    """
    X = mesh.p
    r_all = np.hypot(X[0], X[2])
    y_all = X[1]
    if points is None:
        if spacing is None:
            edges = mesh.p[:, mesh.edges]
            spacing = float(np.median(np.linalg.norm(edges[:, 1] - edges[:, 0], axis=0))) / 3.0
        rg = np.arange(r_all.min() + spacing / 2, r_all.max(), spacing)
        yg = np.arange(y_all.min() + spacing / 2, y_all.max(), spacing)
        R, Y = (a.ravel() for a in np.meshgrid(rg, yg, indexing="ij"))
        P0, ok = probe_matrix(mesh, cylindrical_to_xyz(R, np.full_like(R, theta_grid), Y),
                              outside_tol=1e-9)
        r, y = R[ok], Y[ok]
        w = r * spacing ** 2
    else:
        r, y = (np.asarray(a, dtype=float) for a in points)
        w = r.copy()
    theta = TWO_PI * np.arange(n_theta) / n_theta if thetas is None else np.asarray(thetas, float)
    n_theta = theta.size
    RR = np.repeat(r, n_theta)
    TT = np.tile(theta, r.size)
    YY = np.repeat(y, n_theta)
    P, _ = probe_matrix(mesh, cylindrical_to_xyz(RR, TT, YY))
    return SectionSampler(r=r, y=y, weight=w, n_theta=n_theta, P=P,
                          theta=None if thetas is None else theta)


def harmonic_profile(z: np.ndarray, m: int) -> np.ndarray:
    """Return the real section profile (U, V, W) (3, p) of harmonic ``m`` from ``z`` (3, p).

    The harmonic is rotated to the contract's partner u_r = U cos mθ,
    u_θ = V sin mθ, u_y = W cos mθ (m = 0: u_θ = V, θ-independent): with
    (ζ_r, ζ_θ, ζ_y) = (z_r, i z_θ, z_y) = (U, V, W) e^{−iβ}, β = ½ arg Σ ζ².
    """
    if m == 0:
        return z.real.copy()
    zeta = np.stack([z[0], 1j * z[1], z[2]])
    beta = 0.5 * np.angle(np.sum(zeta ** 2))
    prof = (zeta * np.exp(-1j * beta)).real
    return prof


def classify_modes(sampler: SectionSampler, phi: np.ndarray, f_hz: np.ndarray, m_max: int,
                   classify=None, **classify_kw):
    """Return (m_nd, n_nc, family, purity, energy) of the 3D modes ``phi``.

    m is the dominant θ-harmonic (module docstring); (n, family) come from
    ``classify(r, y, U, V, W, m, weight=..., f_hz=..., **classify_kw)``
    applied to the harmonic-m section profile (default
    :func:`pipeline.modal.classify.classify`, the axisymmetric model's own
    classifier, so both models are labelled by one rule).
    """
    if classify is None:
        classify = classify_section
    energy, z = sampler.harmonics(phi, m_max)
    m_nd = energy.argmax(axis=1)
    purity = energy.max(axis=1) / np.maximum(energy.sum(axis=1), 1e-300)
    n_nc = np.zeros(f_hz.size, dtype=int)
    family = []
    for i in range(f_hz.size):
        prof = harmonic_profile(z[:, :, m_nd[i], i], int(m_nd[i]))
        _, n, fam = classify(sampler.r, sampler.y, prof[0], prof[1], prof[2], int(m_nd[i]),
                             weight=sampler.weight,
                             f_hz=float(abs(f_hz[i])) if f_hz[i] > 0 else 0.0,
                             **classify_kw)
        n_nc[i] = n
        family.append(fam)
    return m_nd.astype(int), n_nc, np.array(family), purity, energy
