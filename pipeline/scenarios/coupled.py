"""Fully coupled shunted wheel: circuits as states, no equivalent-damping shortcut.

Physics card
------------
Reduced electromechanical model of the piezo-wheel (Hagood & von Flotow, J. Sound
Vib. 146 (1991) 243-268, eq 11-12; Thomas, Deü & Ducarne, Int. J. Numer. Meth.
Eng. 80 (2009) 235-268, eq 22-23) in the short-circuit modal basis of the piezo
stage (``results/piezo/coupling.npz``, pipeline/core/contracts.py)::

    q̈_i + 2 ζ_i Ω_i q̇_i + Ω_i² q_i − Σ_j Θ_ij V_j = φ_c,iᵀ f        (1)
    Q_j = Σ_i Θ_ij q_i + C_j V_j                                     (2)
    L_j Q̈_j + R_j Q̇_j + V_j = 0      (series R-L shunt on circuit j)  (3)

q_i: modal coordinate of short-circuit mode i (kg^½ m); Ω_i = 2π f_short_i (rad/s);
ζ_i: eq 1 of the paper; Θ_ij: charge on circuit j per unit q_i at V = 0 (C kg^-½
m^-1); C_j = C^S_j, clamped capacitance (F); V_j voltage (V); Q_j charge (C);
R_j (Ω), L_j (H); f = (f_2, f_3) force on the wheel at the contact (N); φ_c,i the
mass-normalised mode at the contact (m kg^-½). Eliminating V_j = (Q_j − Θ_jᵀ q)/C_j:

    q̈ = −2ZΩ q̇ − Ω² q − Σ_j Θ_j (Θ_jᵀ q − Q_j)/C_j + φ_cᵀ f
    RL circuit (L_j > 0):       Q̈_j = −(R_j Q̇_j + (Q_j − Θ_jᵀ q)/C_j)/L_j
    R circuit (L_j = 0 < R_j):  Q̇_j = −(Q_j − Θ_jᵀ q)/(R_j C_j)
    open (R_j = ∞):             Q_j = 0   → static stiffening Θ_j Θ_jᵀ/C_j
    short (R_j = L_j = 0):      V_j = 0   → no term

so the limits are exact: R → ∞ gives the open-circuit wheel (Ω² + Θ C⁻¹ Θᵀ,
eigenvalues ω_D) and R → 0 (L = 0) the short-circuit wheel (ω_E). Frequency
domain (s = iω, Z_j = R_j + s L_j): the circuits add the dynamic stiffness

    D(ω) = Ω² − ω² + 2iωZΩ + Σ_j Θ_j Θ_jᵀ Z_j s / (1 + Z_j C_j s)       (4)

(Hagood & von Flotow eq 19), used as an independent check of the state space.

State vector x = [q̇ (n), q (n), Q̇_RL (k), Q_RL (k), Q_R (r)]: the first 2n
entries are the paper's eq 3, so these blocks drop in for the bare wheel's
(A^w, B^w, C^w) of eq 2. Outputs: contact displacement and velocity
[direction 2, direction 3] (m, m/s).

Inputs: ``results/piezo/coupling.npz`` (Θ, C^S, f_short, phi_contact), the
scenario resolved by pipeline.scenarios.resolve (R_j, L_j), and ``results/modal/modes.npz``
for ζ (eq 1) and the mode order the acoustic stage uses. Output:
``results/coupled/<scenario>/wheel_ss.npz`` (A, B, C_disp, C_vel, A_qdd, B_qdd,
mode maps) and its summary of eigenvalue damping per target mode, both written by
``pipeline.scenarios.write_coupled``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipeline.core.errors import ParameterError, ResultError


@dataclass
class Blocks:
    """Linear state space of the shunted wheel, x' = A x + B f, y = C x."""

    A: np.ndarray       # (N, N)
    B: np.ndarray       # (N, 2) force on the wheel [f2, f3] (N)
    C_disp: np.ndarray  # (2, N) contact displacement [2, 3] (m)
    C_vel: np.ndarray   # (2, N) contact velocity [2, 3] (m/s)
    n_modes: int
    rl: np.ndarray      # circuit indices with a state pair (Q̇, Q)
    r: np.ndarray       # circuit indices with a state Q (R only)
    open: np.ndarray    # open circuit indices (Q = 0)
    Theta: np.ndarray   # (n, c) modal coupling (C kg^-½ m^-1)
    CS_F: np.ndarray    # (c, c) capacitance matrix (F)
    L_H: np.ndarray     # (c,) inductance (H)
    R_ohm: np.ndarray   # (c,) resistance (Ω, inf = open)
    Om: np.ndarray      # (n,) short-circuit angular frequencies (rad/s)

    @property
    def A_qdd(self) -> np.ndarray:
        """Rows of A giving the modal accelerations q̈ (n, N)."""
        return self.A[: self.n_modes]

    @property
    def B_qdd(self) -> np.ndarray:
        """Rows of B giving the modal accelerations q̈ (n, 2)."""
        return self.B[: self.n_modes]


def _cap_matrix(CS_F, c: int) -> np.ndarray:
    """Capacitance as a (c, c) matrix: a (c,) vector is a diagonal one."""
    C = np.asarray(CS_F, float)
    C = np.diag(C) if C.ndim == 1 else C
    if C.shape != (c, c):
        raise ResultError(f"coupled shunt: capacitance has shape {C.shape}, "
                          f"expected ({c},) or ({c}, {c})")
    if c and (np.any(np.diag(C) <= 0) or not np.allclose(C, C.T, rtol=1e-9, atol=0)):
        raise ResultError("coupled shunt: the capacitance must be symmetric, "
                          "with a positive diagonal")
    return C


def blocks(f_short_hz, zeta, phi_contact, Theta, CS_F, R_ohm, L_H) -> Blocks:
    """Assemble the coupled state space of eq (1)-(3) (module card).

    With a full capacitance matrix C (circuits coupled through the structure's
    truncated modes, the piezo stage's ``CS_matrix_F``) eq (2) reads Q = Θᵀq + C V. Short
    circuits (V = 0) drop out; on the others, r = dynamic ∪ open, V_r =
    G (Q_r − Θ_rᵀ q) with G = (C_rr)⁻¹ and Q = 0 on the open ones; so the
    wheel gets the stiffness Θ_r G Θ_rᵀ and each circuit j with a state sees
    V_j = [G (Q_r − Θ_rᵀ q)]_j. A diagonal C gives the module card's equations.

    Parameters
    ----------
    f_short_hz : (n,) short-circuit natural frequencies (Hz)
    zeta : (n,) modal damping ratios (eq 1 of the paper)
    phi_contact : (n, 2) mass-normalised mode at the contact, directions 2, 3 (m kg^-½)
    Theta : (n, c) modal coupling (C kg^-½ m^-1)
    CS_F : (c,) or (c, c) capacitance of the circuits (F), clamped in the retained modes
    R_ohm, L_H : (c,) series resistance (Ω, inf = open) and inductance (H)
    """
    Om = 2 * np.pi * np.asarray(f_short_hz, float)
    zeta = np.asarray(zeta, float)
    phi = np.asarray(phi_contact, float)
    Th = np.asarray(Theta, float)
    R = np.asarray(R_ohm, float)
    L = np.asarray(L_H, float)
    n, c = Th.shape
    if Om.shape != (n,) or zeta.shape != (n,) or phi.shape != (n, 2):
        raise ResultError("coupled shunt: mode arrays disagree in length with Theta")
    if R.shape != (c,) or L.shape != (c,):
        raise ResultError("coupled shunt: circuit arrays disagree in length with Theta")
    C = _cap_matrix(CS_F, c)
    if np.any(R < 0) or np.any(L < 0) or np.any(np.isnan(R)) or np.any(~np.isfinite(L)):
        raise ParameterError("coupled shunt: R must be ≥ 0 (inf = open) and L finite ≥ 0")
    openc = np.isinf(R)
    rl = np.flatnonzero(~openc & (L > 0))
    ro = np.flatnonzero(~openc & (L == 0) & (R > 0))
    op = np.flatnonzero(openc)
    live = np.concatenate([rl, ro, op])           # circuits with V ≠ 0, in state order
    G = np.linalg.inv(C[np.ix_(live, live)]) if live.size else np.zeros((0, 0))
    Thl = Th[:, live]
    k, r = len(rl), len(ro)
    N = 2 * n + 2 * k + r
    A = np.zeros((N, N))
    iv, iq = slice(0, n), slice(n, 2 * n)
    idot, iQ, iR = slice(2 * n, 2 * n + k), slice(2 * n + k, 2 * n + 2 * k), slice(2 * n + 2 * k, N)
    # V_live = G (Q_live − Θ_liveᵀ q), Q_live = [Q_RL, Q_R, 0]
    ThG = Thl @ G                                  # (n, live)
    A[iv, iv] = -np.diag(2 * zeta * Om)
    A[iv, iq] = -(np.diag(Om**2) + ThG @ Thl.T)
    A[iv, iQ] = ThG[:, :k]
    A[iv, iR] = ThG[:, k:k + r]
    A[iq, iv] = np.eye(n)
    # RL circuits, eq (3): Q̈_j = −(R_j Q̇_j + V_j)/L_j
    Grl = G[:k]                                    # rows of the RL circuits
    A[idot, idot] = -np.diag(R[rl] / L[rl])
    A[idot, iQ] = -Grl[:, :k] / L[rl][:, None]
    A[idot, iR] = -Grl[:, k:k + r] / L[rl][:, None]
    A[idot, iq] = (Grl @ Thl.T) / L[rl][:, None]
    A[iQ, idot] = np.eye(k)
    # R circuits: Q̇_j = −V_j/R_j
    Gr = G[k:k + r]
    A[iR, iQ] = -Gr[:, :k] / R[ro][:, None]
    A[iR, iR] = -Gr[:, k:k + r] / R[ro][:, None]
    A[iR, iq] = (Gr @ Thl.T) / R[ro][:, None]
    B = np.zeros((N, 2))
    B[iv] = phi
    Cd = np.zeros((2, N))
    Cv = np.zeros((2, N))
    Cd[:, iq] = phi.T
    Cv[:, iv] = phi.T
    return Blocks(A, B, Cd, Cv, n, rl, ro, op, Th, C, L, R, Om)


def receptance_ss(b: Blocks, f_hz) -> np.ndarray:
    """Contact receptance (p, 2, 2) (m/N) of the state space, C_disp (iωI − A)⁻¹ B."""
    out = np.empty((len(f_hz), 2, 2), complex)
    eye = np.eye(b.A.shape[0])
    for k, f in enumerate(np.asarray(f_hz, float)):
        out[k] = b.C_disp @ np.linalg.solve(2j * np.pi * f * eye - b.A, b.B)
    return out


def dynamic_stiffness(f_hz, f_short_hz, zeta, Theta, CS_F, R_ohm, L_H) -> np.ndarray:
    """Modal dynamic stiffness D(ω) of eq (4), shape (p, n, n).

    With the shunt admittances Y = 1/Z (Y = 0 open; short circuits drop out)
    and eq (2)-(3) in the frequency domain, V = −(Y + sC)⁻¹ s Θᵀ q, so the
    circuits add Θ (Y + sC)⁻¹ s Θᵀ (= Θ² Z s/(1 + Z C s) for one circuit).
    """
    Om = 2 * np.pi * np.asarray(f_short_hz, float)
    Th = np.asarray(Theta, float)
    n, c = Th.shape
    C = _cap_matrix(CS_F, c)
    R, L = np.asarray(R_ohm, float), np.asarray(L_H, float)
    short = ~np.isinf(R) & (R == 0) & (L == 0)
    live = np.flatnonzero(~short)
    Cl, Thl = C[np.ix_(live, live)], Th[:, live]
    w = 2 * np.pi * np.asarray(f_hz, float)
    D = np.zeros((len(w), n, n), complex)
    s = 1j * w[:, None]                                        # (p, 1)
    if live.size:
        with np.errstate(divide="ignore"):
            Y = np.where(np.isinf(R[live]), 0.0, 1.0 / (R[live] + s * L[live]))   # (p, l)
        M = s[:, :, None] * Cl[None] + Y[:, :, None] * np.eye(live.size)[None]
        rhs = s[:, :, None] * Thl.T[None]                       # (p, l, n)
        D += np.einsum("il,plk->pik", Thl, np.linalg.solve(M, rhs))
    idx = np.arange(n)
    D[:, idx, idx] += Om**2 - w[:, None] ** 2 + 2j * w[:, None] * np.asarray(zeta, float) * Om
    return D


def eigen_modes(b: Blocks) -> list[dict]:
    """Eigenvalues of the coupled system, each with its dominant wheel mode.

    Returns one dict per oscillatory eigenvalue (Im λ > 0): ``f_hz`` = |λ|/2π,
    ``zeta`` = −Re λ/|λ|, ``mode`` = index of the wheel mode with the largest
    share of the eigenvector's mechanical energy ½(|q̇_i|² + Ω_i²|q_i|²), and
    ``mech_share`` = mechanical / (mechanical + electrical) energy, the
    electrical part being ½ Σ_j (C_j |V_j|² + L_j |Q̇_j|²) with V_j from eq (2);
    a low share flags a circuit (electrical) mode.
    """
    lam, V = np.linalg.eig(b.A)
    n, k = b.n_modes, len(b.rl)
    Th, C, L = b.Theta, b.CS_F, b.L_H
    idx = np.flatnonzero(lam.imag > 1e-9 * np.abs(lam))
    v = V[:, idx]  # one column per oscillatory eigenvalue
    qd, q = v[:n], v[n:2 * n]
    e_mech_i = 0.5 * (np.abs(qd) ** 2 + (b.Om[:, None] * np.abs(q)) ** 2)   # (n, m)
    c = Th.shape[1]
    Q = np.zeros((c, idx.size), complex)
    Q[b.rl] = v[2 * n + k:2 * n + 2 * k]
    Q[b.r] = v[2 * n + 2 * k:]
    Qd = np.zeros((c, idx.size), complex)
    Qd[b.rl] = v[2 * n:2 * n + k]
    live = np.concatenate([b.rl, b.r, b.open]).astype(int)
    Vj = np.zeros((c, idx.size), complex)
    if live.size:
        Vj[live] = np.linalg.solve(C[np.ix_(live, live)], Q[live] - Th[:, live].T @ q)
    e_el = 0.5 * (np.einsum("im,ij,jm->m", Vj.conj(), C, Vj).real + L @ np.abs(Qd) ** 2)
    e_mech = e_mech_i.sum(axis=0)
    out = [{"f_hz": abs(lam[j]) / (2 * np.pi), "zeta": -lam[j].real / abs(lam[j]),
            "mode": int(np.argmax(e_mech_i[:, col])),
            "mech_share": float(e_mech[col] / (e_mech[col] + e_el[col])),
            "lambda": complex(lam[j])} for col, j in enumerate(idx)]
    return sorted(out, key=lambda d: d["f_hz"])


def least_damping(b: Blocks, f_short_hz, mode: int, band: float = 0.25) -> float:
    """Smallest −Re λ/|λ| among eigenvalues within ±band·f of wheel mode ``mode``.

    With an RL shunt a mode splits into two eigenvalue pairs (the two peaks of
    the tuned response); the least damped one decides the squeal stability, and
    is the coupled model's counterpart of the paper's single added damping.
    """
    f0 = float(np.asarray(f_short_hz)[mode])
    cand = [e["zeta"] for e in eigen_modes(b)
            if abs(e["f_hz"] - f0) <= band * f0 and e["mode"] == mode]
    if not cand:
        raise ResultError(f"coupled shunt: no eigenvalue near mode {mode} ({f0:.1f} Hz)")
    return float(min(cand))


def zeta_eq_frf(f_short_hz, zeta, Theta, CS_F, R_ohm, L_H, mode: int, n_freq: int = 4001,
                band: float = 0.3) -> float:
    """ζ_eq = 1/(2 max|H_ii/H_ii,static|) of the single-mode modal receptance.

    H_ii = [D(ω)⁻¹]_ii with D of eq (4) restricted to mode i, H_static = 1/Ω_i²;
    the maximum is searched over ±band around f_short (fine grid, n_freq points).
    """
    f0 = float(np.asarray(f_short_hz)[mode])
    f = np.linspace(f0 * (1 - band), f0 * (1 + band), n_freq)
    sel = [mode]
    D = dynamic_stiffness(f, np.asarray(f_short_hz)[sel], np.asarray(zeta)[sel],
                          np.asarray(Theta)[sel], CS_F, R_ohm, L_H)[:, 0, 0]
    H = np.abs((2 * np.pi * f0) ** 2 / D)
    return float(1 / (2 * H.max()))


def align_twins(coupling: dict, rel_tol: float = 0.02) -> dict:
    """Rotate each degenerate (m ≥ 1) pair of the 3D piezo modes into cos/sin partners.

    A 3D eigensolver returns an arbitrary orthonormal basis (a, b) of each pair.
    With p_a, p_b their lateral displacements at the contact, c = (p_a a + p_b b)/ρ
    and s = (−p_b a + p_a b)/ρ, ρ = √(p_a² + p_b²), are again mass-orthonormal,
    c is the partner seen at the contact (u ∝ cos mθ, contracts.py) and s has no
    lateral motion there. Θ and φ rotate with the modes. ``is_cos`` marks the kept
    partners; s is dropped: it couples to c through the circuits only via
    Σ_j cos mθ_j sin mθ_j over a group, which vanishes for the mirror-symmetric
    groups of params/scenarios (see pipeline.scenarios.schema).
    """
    out = {k: np.array(v, copy=True) for k, v in coupling.items()}
    f = np.asarray(out["f_short_hz"], float)
    fam = np.asarray(out["family"]).astype(str)
    is_cos = np.ones(len(f), bool)
    done: set[int] = set()
    for i in range(len(f)):
        if i in done or out["m_nd"][i] < 1:
            continue
        partners = [j for j in range(i + 1, len(f)) if j not in done
                    and out["m_nd"][j] == out["m_nd"][i] and out["n_nc"][j] == out["n_nc"][i]
                    and fam[j] == fam[i] and abs(f[j] - f[i]) <= rel_tol * f[i]]
        if not partners:
            continue
        j = partners[0]
        pa, pb = out["phi_contact"][i, 0], out["phi_contact"][j, 0]
        rho = math.hypot(pa, pb)
        done |= {i, j}
        if rho == 0:
            continue
        ca, cb = pa / rho, pb / rho
        for key in ("phi_contact", "Theta"):
            A, B = out[key][i].copy(), out[key][j].copy()
            out[key][i], out[key][j] = ca * A + cb * B, -cb * A + ca * B
        fi, fj = f[i], f[j]
        out["f_short_hz"][i] = out["f_short_hz"][j] = 0.5 * (fi + fj)
        is_cos[j] = False
    out["is_cos"] = is_cos
    return out


def match_modes(coupling: dict, modes: dict, tol: float = 0.15) -> np.ndarray:
    """For each mode of modes.npz, the index of the same (m, n, family) mode in coupling.npz.

    Only cos partners (``is_cos`` of :func:`align_twins`, if present) are matched,
    the nearest in frequency within ``tol`` (relative); −1 where there is none (the
    mode then gets no coupling). One piezo-wheel mode may serve several modes.npz
    modes: a wheelset's symmetric and antisymmetric combinations of one wheel mode.
    """
    out = np.full(len(modes["f_hz"]), -1)
    cf = np.asarray(coupling["f_short_hz"], float)
    ok = np.asarray(coupling.get("is_cos", np.ones(len(cf), bool)), bool)
    fam_c = np.asarray(coupling["family"]).astype(str)
    for i, (m, n, fam, f) in enumerate(zip(modes["m_nd"], modes["n_nc"], modes["family"],
                                           modes["f_hz"], strict=True)):
        cand = [k for k in range(len(cf)) if ok[k] and coupling["m_nd"][k] == m
                and coupling["n_nc"][k] == n and fam_c[k] == str(fam)
                and abs(cf[k] - f) <= tol * f]
        if cand:
            out[i] = min(cand, key=lambda k: abs(cf[k] - f))
    return out


def retained(modes: dict, f_max_hz: float) -> np.ndarray:
    """Modes the squeal stage retains: f ≤ f_max, not rigid, f > 1 Hz (pipeline.squeal.stage)."""
    f = np.asarray(modes["f_hz"], float)
    fam = np.asarray(modes["family"]).astype(str)
    return (f <= f_max_hz) & (fam != "rigid") & (f > 1.0)


#: placeholder for modes the squeal stage does not retain (rigid, above f_max): a
#: decoupled oscillator (no input, no output, no circuit) that stays at rest
PLACEHOLDER_F_HZ, PLACEHOLDER_ZETA = 1.0, 0.5


def wheel_model(modes: dict, coupling: dict | None, R_ohm, L_H, keep: np.ndarray | None = None,
                freq: str = "piezo", free_wheel: dict | None = None):
    """Coupled blocks in the mode order of modes.npz (what the squeal and acoustic stages use).

    The wheel keeps modes.npz's mass-normalised contact amplitudes φ (the
    production model, the wheelset) and eq 1's ζ. Each mode matched by label to a
    cos partner of the piezo wheel (:func:`align_twins`, :func:`match_modes`)
    takes its coupling row Θ, with

    * the sign of the piezo mode aligned to modes.npz's by the lateral contact
      amplitudes (a modal coordinate's sign is arbitrary; Θ and φ must share it);
    * the factor √(wheel1_share) when modes.npz is a wheelset: the patches are on
      wheel 1, the squealing wheel with the contact, and a wheelset mode whose
      kinetic energy is a share s in wheel 1 has √s of the single-wheel shape there;
    * ``freq = "piezo"``: the frequency shifted by what the patches do to the
      wheel, f = f_modes · f_short,piezo / f_free_wheel (the free bare wheel's
      same-label mode, ``free_wheel`` = results/modal/modes_free_wheel.npz; without
      it f_short,piezo itself), so that a wheelset pair split by the axle stays
      split and the shunts see the frequency the piezo stage tuned them to; or ``"bare"``:
      modes.npz's frequency (the paper's method's).

    Unmatched modes keep no coupling. Modes outside ``keep`` become decoupled
    placeholders (PLACEHOLDER_F_HZ, no input or output), as the squeal stage drops
    them from the bare wheel too. Returns (blocks, f_hz).
    """
    if freq not in ("piezo", "bare"):
        raise ParameterError(f"coupled shunt: freq = {freq!r} must be 'piezo' or 'bare'")
    f = np.asarray(modes["f_hz"], float).copy()
    phi = np.asarray(modes["phi_contact"], float).copy()
    zeta = np.asarray(modes["zeta"], float).copy()
    keep = np.ones(len(f), bool) if keep is None else np.asarray(keep, bool)
    c = 0 if coupling is None else np.asarray(coupling["CS_F"]).shape[0]
    Th = np.zeros((len(f), c))
    if coupling is not None:
        cp = align_twins(coupling)
        idx = match_modes(cp, modes)
        share = np.asarray(modes.get("wheel1_share", np.ones(len(f))), float)
        for i in np.flatnonzero((idx >= 0) & keep):
            k = idx[i]
            sign = 1.0 if phi[i, 0] * cp["phi_contact"][k, 0] >= 0 else -1.0
            Th[i] = sign * math.sqrt(max(share[i], 0.0)) * np.asarray(cp["Theta"])[k]
            if freq == "piezo":
                fk = float(cp["f_short_hz"][k])
                if free_wheel is None:
                    f[i] = fk
                else:
                    j = match_modes({"f_short_hz": free_wheel["f_hz"], "m_nd": free_wheel["m_nd"],
                                     "n_nc": free_wheel["n_nc"], "family": free_wheel["family"]},
                                    {"f_hz": np.array([fk]), "m_nd": modes["m_nd"][i:i + 1],
                                     "n_nc": modes["n_nc"][i:i + 1],
                                     "family": modes["family"][i:i + 1]})[0]
                    f[i] *= fk / float(free_wheel["f_hz"][j]) if j >= 0 else 1.0
        # the piezo stage's full capacitance of the reduced model (mutual terms from the truncated
        # modes) when it is there, else the contract's diagonal CS_F
        C = coupling["CS_matrix_F"] if "CS_matrix_F" in coupling else coupling["CS_F"]
    else:
        C, R_ohm, L_H = np.zeros(0), np.zeros(0), np.zeros(0)
    f[~keep], zeta[~keep], phi[~keep] = PLACEHOLDER_F_HZ, PLACEHOLDER_ZETA, 0.0
    return blocks(f, zeta, phi, Th, C, R_ohm, L_H), f
