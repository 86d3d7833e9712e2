"""The infinite periodic track: one sleeper bay, cyclic doubling, receptances and decay.

Card
----
The track is exactly periodic (a rail seat every L_s), so it is solved as an
infinite periodic structure. Per frequency one bay (rail seat to rail seat, half
a seat at each end; :func:`make_cell`) is assembled,
D(ω) = K(1 + iη) − ω²M + Σ k_s(ω) S, and condensed on its two end nodes,
[[LL, LR], [RL, RR]]. Cyclic doubling (combine two equal chains through their
common node: X = (RR + LL)⁻¹, LL' = LL − LR X RL, LR' = −LR X LR,
RL' = −RL X RL, RR' = RR − RL X LR) gives after k steps a chain of 2^k bays; its
free far end is condensed out to give the impedance of a semi-infinite track
seen from its end, Z_R = LL − LR RR⁻¹ RL (and Z_L = RR − RL LL⁻¹ LR). k grows
until Z changes by less than 1e-12 (relative): an infinite track to machine
precision. The loaded bay is then solved between the two semi-infinite tracks.
All frequencies are done as batched dense solves of 50-150 unknowns (no sparse
solver needed).

*Length independence*: with k fixed the same code gives a finite track of
2^(k+1) + 1 bays with free ends (``doublings``), the length study of the stage.

*Decay*: the EN 15461 decay rate of the contact-point response for the load at
mid-span, summed over ``decay_cells`` bays by the bay-to-bay transfer
P = −(RR + Z_R)⁻¹ RL, and the decay rate of the least attenuated Bloch wave,
−20 log10 max|μ| / L_s, μ the eigenvalues of P.

Inputs: the model parts of ``pipeline.track.rail_model``, the track parameters.
Outputs: receptances (m/N) and decay rates (dB/m); no files.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.track.assembly import assemble
from pipeline.track.rail_model import support_stiffness

#: relative change of the semi-infinite impedance at which the doubling stops
Z_TOL = 1e-12
#: doublings after which a non-converged impedance is an error
MAX_DOUBLINGS = 60


@dataclass
class Cell:
    """One sleeper bay, rail seat to rail seat, half a rail seat at each end (dense, SI).

    Node 0 and node ``ne`` are the rail seats; node ne/2 is mid-span.
    """

    K: np.ndarray
    M: np.ndarray
    S: dict
    ndof: int
    ne: int


def make_cell(parts, p: dict, supported: bool = True) -> Cell:
    """Dense matrices of one bay from the model parts (rail loss factor of ``p``)."""
    ndof, elem, node, pat = parts
    ne = p["model.elements_per_bay"]
    x = np.linspace(0.0, p["sleeper_spacing_m"], ne + 1)
    eta = np.full(ne, p["rail.loss_factor"])
    K, M, S = assemble(x, eta, ndof, elem, node, [0, ne] if supported else [],
                       pat if supported else {}, [0.5, 0.5] if supported else [], banded=False)
    return Cell(K=K.toarray(), M=M.toarray(), S={k: v.toarray() for k, v in S.items()},
                ndof=ndof, ne=ne)


def _inv_mul(A, B):
    return np.linalg.solve(A, B)


def _bay_stiffness(cell: Cell, p: dict, om: np.ndarray, kinds: tuple) -> np.ndarray:
    """Dynamic stiffness D(ω) of the bay for each ω of ``om``, shape (F, n, n)."""
    D = cell.K[None] * (1 + 0j) - om[:, None, None] ** 2 * cell.M[None]
    for kind in kinds:
        ks = np.array([support_stiffness(p, w)[kind] for w in om])
        D = D + ks[:, None, None] * cell.S[kind][None]
    return D


def _semi_infinite(LL, LR, RL, RR, doublings: int | None):
    """Impedances (Z_L, Z_R) of the two semi-infinite tracks by cyclic doubling, and k used."""
    ZR_old = None
    k = 0
    while True:
        ZR = LL - LR @ _inv_mul(RR, RL)
        ZL = RR - RL @ _inv_mul(LL, LR)
        if doublings is not None:
            if k == doublings:
                break
        elif ZR_old is not None and np.max(np.abs(ZR - ZR_old)) <= Z_TOL * np.max(np.abs(ZR)):
            break
        if k > MAX_DOUBLINGS:
            raise RuntimeError("periodic track: semi-infinite impedance did not converge")
        ZR_old = ZR
        Xm = np.linalg.inv(RR + LL)
        LL, LR, RL, RR = LL - LR @ Xm @ RL, -LR @ Xm @ LR, -RL @ Xm @ RL, RR - RL @ Xm @ LR
        k += 1
    return ZL, ZR, k


def _decay_midspan(u, X, P, g, nd: int, ne: int, iR, le: float, decay_cells: int):
    """EN 15461 decay rate (dB/m) of the response to the mid-span load, over ``decay_cells``."""
    F = u.shape[0]
    gu = u.reshape(F, ne + 1, nd) @ g
    mid = ne // 2
    w = np.full(ne + 1 - mid, le)
    w[0] = le / 2
    tot = (np.abs(gu[:, mid:]) ** 2 * w).sum(axis=1)
    uB = u[:, iR]
    for _ in range(decay_cells):
        uN = (P @ uB[:, :, None])[:, :, 0]
        uI = -(X @ np.concatenate([uB, uN], axis=1)[:, :, None])[:, :, 0]
        gI = uI.reshape(F, ne - 1, nd) @ g
        tot += (np.abs(gI) ** 2).sum(axis=1) * le + np.abs(uN @ g) ** 2 * le
        uB = uN
    return 10 * np.log10(np.e) / (tot / np.abs(gu[:, mid]) ** 2)


def periodic_responses(cell: Cell, p: dict, omegas: np.ndarray, g: np.ndarray, kinds: tuple,
                       positions: dict, doublings: int | None = None, decay_cells: int = 100,
                       chunk: int = 50) -> tuple[dict, np.ndarray, int, np.ndarray]:
    """Point receptances of the infinite periodic track, and its decay rates (module card).

    ``g`` (ndof,) maps the node unknowns to the contact-point displacement (and the
    contact force to nodal forces, by reciprocity); ``kinds`` the rail-seat kinds
    of :func:`pipeline.track.rail_model.support_stiffness` the bay is seated on.
    With ``doublings=None`` the track is infinite; a fixed k gives a finite track
    of 2^(k+1) + 1 bays with free ends.

    Returns the receptances {name: (F,)} at the node indices ``positions`` (in
    the bay), the EN 15461 decay rate (dB/m) for the load at mid-span (NaN with
    ``decay_cells=0``), the number of doublings used, and the decay rate (dB/m) of
    the least attenuated Bloch wave.
    """
    nd, ne = cell.ndof, cell.ne
    n = (ne + 1) * nd
    iL, iR = np.arange(nd), np.arange(ne * nd, n)
    iB = np.concatenate([iL, iR])
    iI = np.arange(nd, ne * nd)
    names = list(positions)
    H = {k: np.empty(len(omegas), complex) for k in names}
    decay = np.empty(len(omegas))
    least = np.empty(len(omegas))
    used = 0
    le = p["sleeper_spacing_m"] / ne
    for c0 in range(0, len(omegas), chunk):
        om = omegas[c0:c0 + chunk]
        F = len(om)
        D = _bay_stiffness(cell, p, om, kinds)
        # condensation of the bay on its two end nodes
        X = _inv_mul(D[:, iI][:, :, iI], D[:, iI][:, :, iB])
        Dc = D[:, iB][:, :, iB] - D[:, iB][:, :, iI] @ X
        LL, LR, RL, RR = Dc[:, :nd, :nd], Dc[:, :nd, nd:], Dc[:, nd:, :nd], Dc[:, nd:, nd:]
        ZL, ZR, k = _semi_infinite(LL, LR, RL, RR, doublings)
        used = max(used, k)
        # loaded bay with the two semi-infinite tracks on its ends
        Dl = D.copy()
        Dl[:, iL[:, None], iL[None, :]] += ZL
        Dl[:, iR[:, None], iR[None, :]] += ZR
        rhs = np.zeros((F, n, len(names)), complex)
        for j, name in enumerate(names):
            rhs[:, positions[name] * nd: (positions[name] + 1) * nd, j] = g
        u = np.linalg.solve(Dl, rhs)
        for j, name in enumerate(names):
            i0 = positions[name] * nd
            H[name][c0:c0 + F] = u[:, i0:i0 + nd, j] @ g
        P = -_inv_mul(RR + ZR, RL)   # u_{n+1} = P u_n along the right semi-infinite track
        mu = np.abs(np.linalg.eigvals(P)).max(axis=1)
        least[c0:c0 + F] = -20 * np.log10(mu) / p["sleeper_spacing_m"]
        if decay_cells == 0:
            decay[c0:c0 + F] = np.nan
            continue
        decay[c0:c0 + F] = _decay_midspan(u[:, :, names.index("midspan")], X, P, g, nd, ne, iR,
                                          le, decay_cells)
    return H, decay, used, least
