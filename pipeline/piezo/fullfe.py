"""Full-FE shunted receptance of a piezo model: the circuits' admittance on the circuit unknowns.

Unknowns y = (u, φ_i) and the circuit voltages V of the coupled system
(pipeline.piezo.fe eq 1, scaled, matrix A). Per frequency ω the whole shunted matrix

    A − ω² B − diag(0, Y/(jω)),      B = diag(M, 0),

(Y the shunt admittances on the V rows; the current into the shunt is −dQ/dt,
pipeline.piezo.fe) is factorised once, as a general (LU) matrix, and solved for
the unit force. Eliminating V by a Schur complement of the short-circuit block
instead would factorise A_yy − ω² B, which is singular at every short-circuit
eigenfrequency, where the check's centre points lie; the shunted matrix is
regular there. The structure is undamped: this is the reference the reduced
model (eq 3 of pipeline.piezo.fe) is checked against near the shunted peaks.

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
    ny = n - a.n_circuits
    B = sp.block_diag([a.M, sp.csr_matrix((n - a.n_u, n - a.n_u))], format="csr")
    f = np.zeros(n)
    f[f_dof] = 1.0  # a u dof: d = 1 there
    shunt = np.zeros(n, dtype=complex)
    res = np.empty(len(omega), dtype=complex)
    for k, w in enumerate(omega):
        shunt[ny:] = d[ny:] ** 2 * np.asarray(Y(w), dtype=complex) / (1j * w)
        solve = factorize((A - w**2 * B - sp.diags(shunt)).tocsr(), solver, general=True)
        res[k] = solve(f.astype(complex))[out_dof]
        if hasattr(solve, "free"):
            solve.free()
    return res
