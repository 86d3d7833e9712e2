"""Numba kernels of the Rayleigh sum (pipeline.acoustic.rayleigh calls them).

* :func:`delay_sum`: direct delay-and-sum of panel signals at uniformly spaced
  output times (linear interpolation on the fine grid);
* :func:`panel_signals`: lateral acceleration of each panel from the per-segment
  harmonic amplitudes (Σ_m cos(m θ_j) a[s_j, m, k]).

The per-mode FIR kernels of pipeline.acoustic.rayleigh are a sparse product
instead (as fast, and a process that only computes spectra then never starts
numba's compiler, about 1 s).

Inputs and outputs are plain arrays (units in each docstring); nothing here reads
or writes files.
"""

from __future__ import annotations

import math

try:  # numba is a pinned dependency; the fallback keeps the module importable anywhere
    from numba import njit, prange
except ImportError:  # pragma: no cover

    def njit(*a, **k):  # noqa: D103
        return (lambda f: f) if not (a and callable(a[0])) else a[0]

    prange = range


@njit(parallel=True, cache=True, fastmath=True)
def delay_sum(points, xyz, wA, sig, x_first, stride, c0, fsf, nt, out, pblock):  # pragma: no cover
    """out[p, t] += Σ_j wA_j / R_pj · sig_j(x_first + t·stride − R_pj/c0 · fsf) (fine-grid units).

    Output times are uniform: the fine-grid position of time t is
    ``x_first + t·stride``; the signal is interpolated linearly between fine
    samples. One parallel region: each thread takes chunks of ``pblock`` points
    and sweeps all panels, so a panel's signal is read from cache by the whole
    chunk (rather than one parallel region per panel block).
    """
    npts = points.shape[0]
    P = xyz.shape[0]
    nchunks = (npts + pblock - 1) // pblock
    for ic in prange(nchunks):
        i0 = ic * pblock
        i1 = min(i0 + pblock, npts)
        for j in range(P):
            xj, yj, zj, wj = xyz[j, 0], xyz[j, 1], xyz[j, 2], wA[j]
            for ip in range(i0, i1):
                dx = points[ip, 0] - xj
                dy = points[ip, 1] - yj
                dz = points[ip, 2] - zj
                R = math.sqrt(dx * dx + dy * dy + dz * dz)
                w = wj / R
                base = x_first - R * (fsf / c0)
                for it in range(nt):
                    xf = base + it * stride
                    b = int(xf)  # xf > 0: truncation is the floor
                    f = xf - b
                    out[ip, it] += w * ((1.0 - f) * sig[j, b] + f * sig[j, b + 1])


@njit(parallel=True, cache=True)
def panel_signals(a, seg, theta, mu, out):  # pragma: no cover - numba
    """out[j, k] = Σ_m cos(mu_m θ_j) a[seg_j, m, k]: panel lateral accelerations (m/s²).

    In numba rather than BLAS: small GEMMs in OpenBLAS threads next to numba's
    own thread pool oversubscribe the cores.
    """
    P = seg.shape[0]
    M = mu.shape[0]
    nf = a.shape[2]
    for j in prange(P):
        s = seg[j]
        for k in range(nf):
            out[j, k] = 0.0
        for m in range(M):
            c = math.cos(mu[m] * theta[j])
            for k in range(nf):
                out[j, k] += c * a[s, m, k]
