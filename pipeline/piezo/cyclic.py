"""The patched wheel's full-ring model from ONE cyclic sector (exact; paper §3's N identical pairs).

Physics card
------------
The wheel with N identical patch pairs (15, Table 6) is N identical sectors of
angle α = 2π/N about X2. Its modes and circuit quantities split exactly into
cyclic harmonics k = 0..⌊N/2⌋ (Thomas, "Dynamics of rotationally periodic
structures", Int. J. Numer. Meth. Eng. 14, 1979): on copy j of the sector
(rotated by jα, circuit j) a harmonic-k field is U_j = e^{ikαj} R_j w, with w =
T z the field of the sector problem of pipeline.piezo.harmonic.cyclic_harmonic
(complex Hermitian, z^H M z = 1). Per harmonic one factorisation gives the
short-circuit (all V_j = 0) and open-circuit (all Q_j = 0) modes
(pipeline.piezo.fe.modes_short_open; each once: a complex mode z stands for
its cos and sin twins), the harmonic's free capacitance ĉ_k and its static
response to the contact force.
The full ring's reduced model (pipeline.piezo.fe eq 3) then follows with no
approximation:

* modes: for 0 < k < N/2 the twins Φ_c, Φ_s = √(2/N) Re, Im (U) (mass-
  normalised and orthogonal because Σ_j e^{2ikαj} = 0), for k = 0 and k = N/2
  one real mode √(1/N) U with w real;
* Θ_{mode, j} = √(2/N) Re/Im (e^{ikαj} θ(w)), θ(w) the charge of the sector's
  circuit at V = 0 per unit modal coordinate (C kg^-1/2);
* C^S = c^S I: with u clamped the circuits do not interact (F);
* C_free(σ) = circulant with eigenvalues ĉ_k (Hermitian 1 × 1, so real):
  C_free[j, l] = (1/N) Σ_{k=0}^{N−1} ĉ_k e^{ikα(j−l)}, ĉ_{N−k} = ĉ_k (F);
* the static short-circuit response to the unit force at the contact (copy
  j_c, direction X2), needed by the residual terms of the reduced model: the
  force is Σ_k of Bloch loads f e^{ikα(j−j_c)}/N, each solved on the sector;
* labels (m, n, family): section samples at 3 angles per sector, extended by
  the Bloch phase to 3N equally spaced angles, classified by the 3D model's
  rule (pipeline.modal.harmonics.classify_modes).

With identical shunts on all circuits (Table 8 cases 1-3) the shunted
full-FE receptance splits by harmonic too (:func:`full_fe_receptance`).
Checked against the full ring made of the N copies of the same sector mesh
(tests/test_piezo_ring.py): identical frequencies, K², capacitances and
reduced receptances to solver precision.

Inputs: the sector model (pipeline.piezo.model.build_model(sector=True)). Output:
:class:`Ring`, the same quantities pipeline.piezo.solve.model_full computes on the full ring.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pipeline.core.parallel import fork_map
from pipeline.modal.harmonics import fourier_harmonics
from pipeline.piezo import fe as pf
from pipeline.piezo.fullfe import full_fe_receptance as harmonic_receptance
from pipeline.piezo.harmonic import cyclic_harmonic, rotation_x2

TWO_PI = 2 * math.pi


@dataclass
class Ring:
    """Full-ring modal and circuit data (SI), ascending short-circuit frequency."""

    lam_s: np.ndarray        # (n,) short-circuit ω² (rad/s)²
    lam_o: np.ndarray        # (n_o,) open-circuit ω², ascending
    j_open: np.ndarray       # (n,) index in lam_o of each mode's open-circuit partner
    mac: np.ndarray          # (n,) MAC of that pairing (twin plane)
    phi_c: np.ndarray        # (n, 2) modal displacement at the contact, X2 and X3 (kg^-1/2)
    Theta: np.ndarray        # (n, N) modal coupling (C kg^-1/2)
    CS: np.ndarray           # (N, N) clamped capacitance (F)
    C_free: np.ndarray       # (N, N) free capacitance at the shift σ (F)
    q_front: np.ndarray      # (n, N) front-patch charges at V = 0 (C kg^-1/2), no polarity
    q_back: np.ndarray       # (n, N) back-patch charges
    rho: np.ndarray          # (N,) circuit charges of the truncated modes' static response (C/N)
    h_res: float             # residual flexibility at the contact, X2 (m/N)
    f_complete_hz: float     # every mode below this frequency is included
    samples: np.ndarray = field(repr=False)  # (3, p, 3N, n) cylindrical section samples
    n_dof_u: int = 0         # displacement dofs of the whole ring


def n_sectors(geo: dict) -> int:
    """Return N = 2π/α of the sector mesh ``geo`` (geometry.patches.build(sector=True))."""
    n = TWO_PI / geo["sector_angle"]
    if abs(n - round(n)) > 1e-9 or round(n) < 3:
        raise ValueError(f"sector angle {geo['sector_angle']} is not 2π/N")
    return int(round(n))


def harmonics(N: int) -> list[int]:
    """Return the cyclic harmonics k = 0..⌊N/2⌋ of N sectors."""
    return list(range(N // 2 + 1))


def _real(k: int, N: int) -> bool:
    return k == 0 or 2 * k == N


def _weight(k: int, N: int) -> float:
    """Multiplicity of harmonic k in a real field: 1 (k = 0, N/2) or 2 (k and N − k)."""
    return 1.0 if _real(k, N) else 2.0


def orthonormal_clusters(lam: np.ndarray, Z: np.ndarray, M, sigma: float) -> np.ndarray:
    """Return the modes ``Z`` with every cluster of eigenvalues made M-orthonormal (z^H M z = I).

    Eigenvalues within 1e-6 (|λ|max + |σ|) form a cluster: the near-zero
    rigid-body modes of the free wheel (two per harmonic 0 and 1), whose
    Arnoldi vectors need not come out M-orthogonal to each other. Each
    cluster's span is kept and orthonormalised in the M inner product
    (the modes of distinct eigenvalues are M-orthogonal already).
    """
    scale = np.abs(lam).max() + abs(sigma)
    Z = Z.copy()
    for g in np.split(np.arange(lam.size), np.flatnonzero(np.diff(lam) > 1e-6 * scale) + 1):
        if g.size > 1:
            B = Z[:, g]
            w, U = np.linalg.eigh(B.conj().T @ (M @ B))
            Z[:, g] = B @ (U / np.sqrt(w))
    return Z


#: ARPACK's stopping tolerance (relative Ritz residual) of the harmonic eigensolves. For a
#: Hermitian pencil the eigenvalue error is of the order of the squared residual over the gap
#: to the next eigenvalue (B. N. Parlett, The Symmetric Eigenvalue Problem, SIAM 1998, §11-7),
#: so ω² and K² stay at rounding level while the Arnoldi runs stop a restart or two earlier
#: than at machine precision (tests/test_piezo_ring.py compares with tol = 0)
ARPACK_TOL = 1e-8

#: rigid-body modes of the free wheel per harmonic (distinct ω² ≈ 0): k = 0 the axial
#: translation and the spin, k = 1 the transverse translation and the rocking (twins each)
RIGID = {0: 2, 1: 2}


def solve_harmonic(a: pf.Assembled, geo: dict, k: int, n_modes: int, sigma: float,
                   sampler=None, tol: float = ARPACK_TOL) -> dict:
    """Solve harmonic ``k`` of the sector model ``a``: its modes and the sector quantities.

    ``n_modes`` distinct short- and open-circuit modes (one factorisation,
    pipeline.piezo.fe.modes_short_open, with the static response to the Bloch
    share 1/N of the unit X2 force at the contact; ARPACK tolerance ``tol``). Returns complex sector
    quantities per mode (each complex mode turned so that its cos twin, the
    real part, alone moves the contact in X2): θ (circuit charge), the
    front/back patch charges, the contact displacement (X2, X3, global frame of
    the contact's copy), the section samples; the open–short MAC |z_sᴴ M z_o|²
    (over the twin plane); ĉ_k; and the static response's contact displacement
    and circuit charge.
    """
    N = n_sectors(geo)
    alpha = geo["sector_angle"]
    j_c, Rc, cd = _contact(a, geo)
    ac = cyclic_harmonic(a, geo["cut_faces"]["master"], geo["cut_faces"]["slave"], alpha, k)
    T = ac.T
    nx = T.shape[1]
    col = T[cd].tocsr()
    if np.any(np.diff(col.indptr) != 1) or np.any(col.data != 1.0):
        raise RuntimeError("cyclic: the contact node lies on a cut plane")
    load = np.zeros(nx)
    load[col.indices[1]] = 1.0 / N  # Bloch share of the unit X2 force at the contact
    sol = pf.modes_short_open(ac, n_modes, sigma, loads=load, tol=tol)
    real = _real(k, N)
    lam_s, z_s = sol["short"][0], orthonormal_clusters(*sol["short"], ac.M, sigma)
    lam_o, z_o = sol["open"][0], orthonormal_clusters(*sol["open"], ac.M, sigma)
    z_s, z_o = z_s.astype(complex), z_o.astype(complex)
    ph_c = np.exp(1j * k * alpha * j_c)
    # orient each mode by its contact motion in X2, c2: for 0 < k < N/2 turn it so that the
    # c twin (real part) alone moves the contact in X2, positively; a real mode (k = 0, N/2)
    # gets the sign that makes c2 >= 0 (the eigensolver's sign is arbitrary)
    c2 = ph_c * (Rc @ (T[cd] @ z_s))[1]
    if real:
        z_s = z_s * np.where(c2.real < 0, -1.0, 1.0)
    else:
        z_s = z_s * np.exp(-1j * np.angle(np.where(np.abs(c2) > 0, c2, 1.0)))
    tp = pf.TwoPort.of(ac)
    th = tp.theta(z_s)[:, 0]  # the sector circuit's charge per unit modal coordinate
    qz = tp.hot_charges(z_s)
    q_side = {s_: np.zeros(len(lam_s), dtype=complex) for s_ in ("front", "back")}
    for r, p in enumerate(geo["patches"]):  # region r of the sector is its r-th patch
        q_side[p.side] += qz[a.h_region == r].sum(axis=0)
    W = T @ z_s  # the sector fields
    uf = sol["u_loads"]
    return {
        "k": k, "real": real, "lam_s": lam_s, "lam_o": lam_o, "n_indep": nx,
        "theta": th, "q_front": q_side["front"], "q_back": q_side["back"],
        "contact": ph_c * (Rc @ W[cd])[[1, 2]],
        "samples": None if sampler is None else sampler.cylindrical(W),
        "mac": np.abs(z_s.conj().T @ (ac.M @ z_o)) ** 2,
        "c_free": float(sol["C_free"][0, 0].real),
        "u_c_static": complex((Rc @ (T[cd] @ uf))[1, 0]),
        "Q_static": complex((ac.P.T @ tp.hot_charges(uf))[0, 0]),
    }


def ring_from_sector(a: pf.Assembled, geo: dict, n_elastic: int, sigma: float,
                     sampler=None, progress=None, workers: int = 1) -> Ring:
    """Solve every harmonic of the sector model ``a`` and assemble the full ring's data.

    ``n_elastic`` distinct elastic modes per harmonic (plus its rigid-body
    modes, :data:`RIGID`); the ring keeps the modes below the lowest of the
    harmonics' highest frequencies (``f_complete_hz``), so that no mode below
    it is missing. ``sampler``: a pipeline.modal.harmonics.SectionSampler on the sector
    mesh at the 3 angles θ_0 + (−1, 0, 1) α/3 (pipeline.piezo.solve.model_cyclic).
    ``workers`` > 1 solves that many harmonics at a time in forked processes.
    """
    N = n_sectors(geo)
    alpha = geo["sector_angle"]
    j_c, _, _ = _contact(a, geo)
    j = np.arange(N)

    def one(k):
        return solve_harmonic(a, geo, k, n_elastic + RIGID.get(k, 0), sigma, sampler)

    sols = fork_map(one, harmonics(N), workers,
                    None if progress is None else (lambda k: progress(f"harmonic {k} of "
                                                                      f"0..{N // 2}")))
    rows, opens = [], []
    u_c, Q = 0.0, np.zeros(N)
    C_free = np.zeros((N, N))
    d = (j[:, None] - j[None, :]) % N
    for h in sols:
        k = h["k"]
        wk = _weight(k, N)
        # free capacitance: circulant of the harmonics' ĉ_k (ĉ_{N−k} = ĉ_k)
        C_free += wk * h["c_free"] * np.cos(k * alpha * d) / N
        u_c += wk * h["u_c_static"].real
        Q += wk * (np.exp(1j * k * alpha * (j - j_c)) * h["Q_static"]).real
        ph = np.exp(1j * k * alpha * j)
        parts = (("r", np.real),) if h["real"] else (("c", np.real), ("s", np.imag))
        nrm = math.sqrt(wk / N)
        for i, lam in enumerate(h["lam_s"]):
            smp = None
            if h["samples"] is not None:
                cyl = h["samples"][..., i]  # (3, p, 3) at the sector's angles
                smp = (ph[None, None, :, None] * cyl[:, :, None, :]).reshape(3, cyl.shape[1], 3 * N)
            io = int(np.argmax(h["mac"][i]))
            for tag, part in parts:
                rows.append({
                    "k": k, "lam": lam, "contact": nrm * part(h["contact"][:, i]),
                    "theta": nrm * part(ph * h["theta"][i]),
                    "q_front": nrm * part(ph * h["q_front"][i]),
                    "q_back": nrm * part(ph * h["q_back"][i]),
                    "samples": None if smp is None else nrm * part(smp),
                    "open": (k, io, tag), "mac": float(h["mac"][i, io])})
        for i, lam in enumerate(h["lam_o"]):
            opens.extend((lam, (k, i, tag)) for tag, _ in parts)
    lam_cut = min(min(h["lam_s"][-1], h["lam_o"][-1]) for h in sols)
    keep = sorted((r for r in rows if r["lam"] <= lam_cut * (1 + 1e-12)), key=lambda r: r["lam"])
    opens.sort(key=lambda o: o[0])
    open_index = {o[1]: n for n, o in enumerate(opens)}
    lam = np.array([r["lam"] for r in keep])
    n = len(keep)

    def stack(key, width):
        return np.array([r[key] for r in keep]).reshape(n, width)

    phi_c, Theta = stack("contact", 2), stack("theta", N)
    rho, h_res = pf.truncation_residuals(Q, u_c, Theta, phi_c[:, 0], phi_c[:, 0], lam, sigma)
    samples = (np.stack([r["samples"] for r in keep], axis=-1) if sampler is not None
               else np.zeros((3, 0, 3 * N, n)))
    return Ring(
        lam_s=lam, lam_o=np.array([o[0] for o in opens]),
        j_open=np.array([open_index[r["open"]] for r in keep]),
        mac=np.array([r["mac"] for r in keep]), phi_c=phi_c, Theta=Theta,
        CS=pf.TwoPort.of(a).clamped_capacitance()[0, 0] * np.eye(N), C_free=C_free,
        q_front=stack("q_front", N), q_back=stack("q_back", N), rho=rho, h_res=h_res,
        f_complete_hz=math.sqrt(max(lam_cut, 0.0)) / TWO_PI, samples=samples,
        n_dof_u=N * sols[0]["n_indep"],  # the N copies of the sector less their shared planes
    )


def _contact(a: pf.Assembled, geo: dict) -> tuple[int, np.ndarray, np.ndarray]:
    """Return (j_c, R_{j_c}, sector dofs (3,) of the contact node): the copy j_c holds θ = 0."""
    N = n_sectors(geo)
    alpha = geo["sector_angle"]
    theta0 = float(np.mean([p.theta_c for p in geo["patches"]]))
    j_c = int(round(-theta0 / alpha)) % N
    Rc = rotation_x2(j_c * alpha)
    X0 = Rc.T @ geo["contact"]
    p = a.ubasis.mesh.p
    node = int(np.argmin(np.linalg.norm(p - X0[:, None], axis=0)))
    if np.linalg.norm(p[:, node] - X0) > 1e-6:
        raise RuntimeError("cyclic: no sector node at the contact point")
    return j_c, Rc, a.ubasis.nodal_dofs[:, node]


def full_fe_receptance(a: pf.Assembled, geo: dict, omega: np.ndarray, Y,
                       workers: int = 1) -> np.ndarray:
    """Full FE receptance at the contact (X2 per unit X2 force, m/N), one shunt on every circuit.

    ``Y(ω)`` gives the circuit admittances (N,), all equal (Table 8 cases 1-3):
    then the shunted structure is still cyclic and H = Σ_k w_k H_k / N, H_k the
    harmonic-k response of the sector to the unit force (w_k = 1 for k = 0,
    N/2, else 2; pipeline.piezo.fullfe.full_fe_receptance on each harmonic),
    ``workers`` harmonics at a time (:func:`fork_map`).
    """
    N = n_sectors(geo)
    y0 = np.asarray(Y(float(omega[0])), dtype=complex)
    if y0.size != N or not np.allclose(y0, y0[0]):
        raise ValueError("cyclic full FE: the shunts must be identical on all circuits")
    _, _, cd = _contact(a, geo)

    def one(k):
        ac = cyclic_harmonic(a, geo["cut_faces"]["master"], geo["cut_faces"]["slave"],
                                geo["sector_angle"], k)
        ci = ac.T[cd].tocsr().indices[1]
        return _weight(k, N) * harmonic_receptance(
            ac, omega, lambda w: np.full(1, np.asarray(Y(w), dtype=complex)[0]), ci, ci) / N

    return np.sum(fork_map(one, harmonics(N), workers), axis=0)


@dataclass
class BlochSamples:
    """Return section samples of full-ring modes, as pipeline.modal.harmonics.classify_modes takes.

    ``harmonics(u, m_max)``: u (3, p, 3N, n) are the cylindrical samples
    (:attr:`Ring.samples`) at 3N equally spaced angles.
    """

    r: np.ndarray
    y: np.ndarray
    weight: np.ndarray

    def harmonics(self, u: np.ndarray, m_max: int):
        """Return (energy, z) of the θ-Fourier series (modal.harmonics.fourier_harmonics)."""
        return fourier_harmonics(u, self.weight, m_max)
