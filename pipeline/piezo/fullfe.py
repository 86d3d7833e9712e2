"""Full-FE shunted receptance of a piezo model: the circuits' admittance on the circuit unknowns.

Unknowns y = (u, φ_i) and the circuit voltages V of the coupled system
(pipeline.piezo.fe eq 1, scaled). Per frequency ω the symmetric (for a cyclic
harmonic, complex Hermitian) block
A_yy(ω) = A_yy − ω² B (B = diag(M, 0)) is factorised once, and the circuit
unknowns are eliminated exactly by their complex Schur complement

    S = A_VV − Y/(jω) − A_yVᴴ A_yy⁻¹ A_yV,

Y the shunt admittances (the current into the shunt is −dQ/dt, pipeline.piezo.fe).
The structure is undamped: this is the reference the reduced model (eq 3 of
pipeline.piezo.fe) is checked against near the shunted peaks.

Input: an assembled model (whole ring, or one cyclic harmonic,
pipeline.piezo.harmonic), the force and response dofs, Y(ω). Output: u_out/f (m/N).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from pipeline.core.linalg import factorize
from pipeline.piezo import fe as pf


def full_fe_receptance(
    a: pf.Assembled, omega: np.ndarray, Y, f_dof: int, out_dof: int, solver: str = "auto"
) -> np.ndarray:
    """Full FE receptance u_out/f (m/N), undamped structure, shunts on the circuit unknowns."""
    A, d = pf.system(a, "open")  # scaled: A = D A_phys D (pipeline.piezo.fe.system)
    n = A.shape[0]
    n_c = a.n_circuits
    ny = n - n_c
    Ayy, AyV, AVV = A[:ny][:, :ny], A[:ny][:, ny:].toarray(), A[ny:][:, ny:].toarray()
    dV2 = d[ny:] ** 2
    B = sp.block_diag([a.M, sp.csr_matrix((ny - a.n_u, ny - a.n_u))], format="csr")
    f = np.zeros(ny)
    f[f_dof] = 1.0  # a u dof: d = 1 there
    res = np.empty(len(omega), dtype=complex)
    for k, w in enumerate(omega):
        solve = factorize((Ayy - w**2 * B).tocsr(), solver)
        X = solve(np.column_stack([f, AyV])).reshape(ny, -1)
        S = (AVV - np.diag(dV2 * np.asarray(Y(w), dtype=complex) / (1j * w))
             - AyV.conj().T @ X[:, 1:])
        V = np.linalg.solve(S, -AyV.conj().T @ X[:, 0])
        y = X[:, 0] - X[:, 1:] @ V
        res[k] = y[out_dof]
        if hasattr(solve, "free"):
            solve.free()
    return res
