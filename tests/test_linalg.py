"""Sparse factorisations (pipeline.core.linalg.factorize): PARDISO's modes against SciPy.

Each matrix type the pipeline factorises, solved by PARDISO and by SciPy's
general sparse solver on a random, well-conditioned sparse matrix of that type
(fixed seed): real symmetric indefinite, complex Hermitian indefinite (a cyclic
harmonic), and general real or complex (the full-FE shunted matrix). Tolerance
1e-10 relative, for matrices with condition numbers of a few hundred.
"""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from pipeline.core import linalg

pytestmark = pytest.mark.skipif(not linalg._pardiso_available(), reason="PARDISO (MKL) absent")


def _matrix(kind: str, n: int = 400) -> sp.csr_matrix:
    rng = np.random.default_rng(7)
    R = sp.random(n, n, density=0.01, random_state=rng, format="csr")
    if kind != "real":
        R = R + 1j * sp.random(n, n, density=0.01, random_state=rng, format="csr")
    D = sp.diags(np.where(np.arange(n) % 3 == 0, -4.0, 4.0))  # indefinite
    if kind == "general":
        return (R + D + 0.5j * sp.eye(n)).tocsr()
    if kind == "real-general":
        return (R.real + D).tocsr()
    return (R + R.conj().T + D).tocsr()  # symmetric (real) or Hermitian (complex)


@pytest.mark.parametrize("kind,general", [("real", False), ("hermitian", False),
                                          ("general", True), ("real-general", True)])
def test_pardiso_solves_as_scipy(kind, general):
    A = _matrix(kind)
    b = np.random.default_rng(3).standard_normal((A.shape[0], 2)) + (
        0j if np.iscomplexobj(A.data) else 0.0)
    ref = spla.spsolve(A.tocsc(), b)
    x = linalg.factorize(A, "pardiso", general=general)(b)
    assert np.abs(x - ref).max() < 1e-10 * np.abs(ref).max()
    # a real factor solves a complex right-hand side part by part
    if not np.iscomplexobj(A.data):
        xc = linalg.factorize(A, "pardiso", general=general)(b[:, 0] + 1j * b[:, 1])
        assert np.abs(xc - (ref[:, 0] + 1j * ref[:, 1])).max() < 1e-10 * np.abs(ref).max()
