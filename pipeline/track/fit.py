"""State space of a point receptance by vector fitting (eq 4-5), stable and passive.

Card
----
H(s) is fitted by vector fitting (Gustavsen & Semlyen, IEEE Trans. Power
Delivery 14 (1999) 1052-1061) with poles in complex-conjugate pairs, flipped into
the left half plane at each iteration, and a strictly proper form
H(s) = Σ r_k/(s − a_k) with the constraint Σ r_k = 0 (C B = 0), so that the
velocity v = C A x is also strictly proper (no feed-through, no algebraic loop in
the squeal integrator). Real realisation: per pair a = α + iβ, r = c' + ic'':
A_k = [[α, β], [−β, α]], B_k = [2, 0]ᵀ, C_k = [c', c'']. Rows of C:
displacement, velocity.

Passivity: Im H(iω) ≤ 0, i.e. Re Y ≥ 0 with Y = iωH, checked on a dense grid
0.1 Hz-200 kHz (:func:`passivity_grid`). It is checked, never enforced by
perturbing the fit: vector fitting of 40-80 poles is ill-conditioned, and a
last-digit difference in the BLAS kernels of another processor can move one
spurious out-of-band pole across the passivity limit. When the configured order
is not passive the nearest even orders (:data:`FIT_POLE_OFFSETS`) are tried and
the order used is reported; none passive stops the stage with a one-line error
naming the pole-count parameter (:func:`passive_fit`).

Inputs: s = iω (rad/s), H (m/N). Outputs: (A, B, C) and fit errors; no files.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import null_space

from pipeline.core.errors import ParameterError, PipelineError


def _split(poles: np.ndarray):
    tol = 1e-9 * np.abs(poles)
    real = poles[np.abs(poles.imag) <= tol].real
    cplx = poles[poles.imag > tol]
    return real, cplx


def _basis(s: np.ndarray, real: np.ndarray, cplx: np.ndarray) -> np.ndarray:
    """Real-coefficient basis of VF: 1/(s−a) (real a); 1/(s−a)+1/(s−ā), i/(s−a)−i/(s−ā)."""
    cols = [1 / (s - a) for a in real]
    for a in cplx:
        cols.append(1 / (s - a) + 1 / (s - np.conj(a)))
        cols.append(1j / (s - a) - 1j / (s - np.conj(a)))
    return np.array(cols).T


def _realization(real, cplx):
    n = len(real) + 2 * len(cplx)
    A = np.zeros((n, n))
    B = np.zeros(n)
    k = 0
    for a in real:
        A[k, k], B[k] = a, 1.0
        k += 1
    for a in cplx:
        A[k:k + 2, k:k + 2] = [[a.real, a.imag], [-a.imag, a.real]]
        B[k] = 2.0
        k += 2
    return A, B


def vector_fit(s: np.ndarray, f: np.ndarray, n_poles: int, iterations: int,
               weight: np.ndarray | None = None):
    """Fit f(s) ≈ Σ r_k/(s − a_k), strictly proper with Σ r_k = 0 (Gustavsen & Semlyen 1999).

    The data are scaled (ŝ = s/s0, f̂ = f/f0) for conditioning; the columns of
    the least-squares matrices are equilibrated. Returns the state space
    (A, B, C), C one row (the fitted quantity), stable (every eigenvalue of A
    in the open left half plane, unstable ones flipped at each iteration) and
    C B = 0. Unscaling: A = s0 Â, B = B̂, C = s0 f0 Ĉ.
    """
    if n_poles % 2:
        raise ParameterError(f"vector_fit: n_poles = {n_poles} must be even")
    s0 = np.abs(s).max()
    f0 = np.median(np.abs(f))
    sh, fh = s / s0, f / f0
    w = np.ones(len(s)) if weight is None else np.asarray(weight, float) * f0
    # starting poles: log-spaced over the band and beyond (room for the 1/s² roll-off)
    beta = np.geomspace(np.abs(sh).min(), 2.0, n_poles // 2)
    poles = -beta / 100 + 1j * beta
    for _ in range(iterations):
        real, cplx = _split(poles)
        Phi = _basis(sh, real, cplx)
        Acols = w[:, None] * np.hstack([Phi, -fh[:, None] * Phi])
        Ar = np.vstack([Acols.real, Acols.imag])
        br = np.concatenate([(w * fh).real, (w * fh).imag])
        A, B = _realization(real, cplx)
        # Σ c = 0 on σf: since σ -> 1 at infinity, the fitted H then falls as 1/s²
        N = null_space(np.concatenate([B, np.zeros_like(B)])[None, :])
        AN = Ar @ N
        scale = np.linalg.norm(AN, axis=0)
        y, *_ = np.linalg.lstsq(AN / scale, br, rcond=None)
        ct = (N @ (y / scale))[Phi.shape[1]:]
        z = np.linalg.eigvals(A - np.outer(B, ct))
        z = np.where(z.real > 0, -z.real + 1j * z.imag, z)  # flip unstable poles
        z = np.where(np.abs(z.real) < 1e-8 * np.abs(z), -1e-8 * np.abs(z) + 1j * z.imag, z)
        poles = z
    real, cplx = _split(poles)
    Phi = _basis(sh, real, cplx)
    A, B = _realization(real, cplx)
    C = _residues(Phi, fh, w, B)
    return A * s0, B, C * s0 * f0


def _residues(Phi, f, w, B):
    """Least-squares residues x (real coefficients of the basis) with B·x = 0 (C B = 0)."""
    Ar = np.vstack([(w[:, None] * Phi).real, (w[:, None] * Phi).imag])
    br = np.concatenate([(w * f).real, (w * f).imag])
    N = null_space(B[None, :])
    AN = Ar @ N
    scale = np.linalg.norm(AN, axis=0)
    y, *_ = np.linalg.lstsq(AN / scale, br, rcond=None)
    return N @ (y / scale)


def ss_response(A, B, C, s: np.ndarray) -> np.ndarray:
    """C (sI − A)⁻¹ B for each s; C may have several rows -> (len(s), rows)."""
    C = np.atleast_2d(C)
    lam, V = np.linalg.eig(A)
    Bm = np.linalg.solve(V, B)
    Cm = C @ V
    return (Cm[None, :, :] * (Bm[None, None, :] / (s[:, None, None] - lam[None, None, :]))).sum(-1)


def passivity_grid(f_max_hz: float) -> np.ndarray:
    """Dense angular-frequency grid for the passivity check (0.1 Hz to 200 kHz or 30 f_max)."""
    return 2 * np.pi * np.geomspace(0.1, max(2e5, 30 * f_max_hz), 20000)


#: pole counts tried after the configured one when its fit is not passive, in this order
FIT_POLE_OFFSETS = (0, -2, 2, -4, 4, -6, 6)


def passive_fit(s, H, n_poles: int, iterations: int, band, f_max_hz: float, d: str, key: str):
    """Vector fit of H(s) (m/N) that is stable and passive (Re Y >= 0 on a dense grid).

    Tries the configured order, then the nearest even orders
    (:data:`FIT_POLE_OFFSETS`), and returns the first passive fit with the order
    used (``n_poles_used``, reported in the summary); none passive: a one-line
    error naming the parameter ``key`` (module card).
    """
    wgt = 1 / np.abs(H)  # relative error
    tried = []
    for off in FIT_POLE_OFFSETS:
        npol = n_poles + off
        if npol < 2:
            continue
        A, B, C = vector_fit(s, H, npol, iterations, wgt)
        Cfull = np.vstack([C, C @ A])
        Hfit = ss_response(A, B, Cfull, s)
        err_db = 20 * np.log10(np.abs(Hfit[:, 0] / H))
        err_deg = np.degrees(np.angle(Hfit[:, 0] / H))
        grid = passivity_grid(f_max_hz)
        Hdense = ss_response(A, B, C, 1j * grid)[:, 0]
        min_re_y = float(np.min(-grid * Hdense.imag))
        tried.append(f"{npol}: {min_re_y:.2e}")
        if min_re_y >= -1e-9 * np.abs(s * H).max():
            return dict(A=A, B=B[:, None], C=Cfull, H_fit=Hfit[:, 0],
                        max_err_db=float(np.max(np.abs(err_db[band]))),
                        max_err_deg=float(np.max(np.abs(err_deg[band]))),
                        max_pole_real=float(np.max(np.linalg.eigvals(A).real)),
                        min_re_mobility=min_re_y, CB=float(C @ B), n_poles_used=npol)
    raise PipelineError(f"track: no passive {d} state-space fit near {key} = {n_poles} "
                        f"(min Re Y in m/(N s) per pole count: {'; '.join(tried)}); "
                        f"change {key}")
