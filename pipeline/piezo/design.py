"""Shunt design steps of the piezo wheel: K² table, capacitances, R/RL shunts, Table 8 circuits.

* K² = (ω_D² − ω_E²)/ω_E² (eq 16) for every axial n = 0 mode below
  ``fmax_K_hz``, each twin with its own open-circuit partner (twins averaged).
  The reduced model (pipeline.piezo.fe eq 3) is checked on the same modes: its
  open-circuit ω² error per (ω_D² − ω_E²), with C_eff and with C^S alone.
* Capacitances per circuit: clamped C^S (u = 0), free C_free, and the residual
  capacitance C_eff = C_free − Σ_retained θᵀθ/(ω² − σ) that a model reduced to the
  retained short-circuit modes needs (the truncated modes' static share);
  plate formulas ε A / t for comparison.
* Polarity: the front and back charges of (2,0) add with the chosen back
  polarity.
* Shunts (pipeline.piezo.shunt), per circuit with C_eff: R at (2,0) and (3,0)
  (eq 13 as printed, Hagood & von Flotow, exact single mode), RL (eq 15 both
  variants, eq 14 corrected).
* Table 8's four cases as the paper's §4.2 defines them, (shunt, target mode) per
  circuit group (:data:`CASES`). They are defined here rather than read from the
  scenario files, so that editing a scenario reruns only that scenario's chain.
  Case 4 gives 8 circuits to (2,0) and 7 to (3,0) by :func:`suggest_split`, the
  rule the scenario files are checked against.

Case-4 split. For a mode with m nodal diameters the squeal partner has
u_y ∝ cos mθ, so the charge it puts on circuit j is Θ_j ∝ cos mθ_j and the share
of the mode's coupling a circuit carries is cos² mθ_j. The split maximising
Σ_{G2} cos² 2θ_j + Σ_{G3} cos² 3θ_j puts in G2 the 8 circuits with the largest
cos² 2θ_j − cos² 3θ_j (exchange argument); ties are broken by keeping the split
mirror-symmetric about the contact point (so the network couples no cos partner
to a sin partner) and then by maximising the smaller of the groups' shares.

Inputs: the solved ring (pipeline.piezo.solve), the material, the patch layout.
Outputs: summary entries (flat, SI), the per-mode data the responses need.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from pipeline.piezo import fe as pf
from pipeline.piezo import shunt

TWO_PI = 2 * math.pi
TARGETS = ((2, 0), (3, 0))  # the modes the shunts target (paper §3)
CASES = {
    1: "RL tuned to (2,0) on all 15 circuits",
    2: "RL tuned to (3,0) on all 15 circuits",
    3: "R tuned to (2,0) on all 15 circuits",
    4: "RL multimode: 8 circuits tuned to (2,0), 7 to (3,0)",
}


def effective_capacitance(C_free: np.ndarray, Theta: np.ndarray, lam_s: np.ndarray,
                          sigma: float) -> np.ndarray:
    """Return C_eff = C_free − Θᵀ diag(1/(ω² − σ)) Θ, symmetrised (module card)."""
    C_eff = C_free - Theta.T @ (Theta / (lam_s - sigma)[:, None])
    return 0.5 * (C_eff + C_eff.T)


def _nearest(lams: np.ndarray, target: float) -> float:
    return lams[int(np.argmin(abs(lams - target)))]


def k2_table(ring, groups: dict, f_s: np.ndarray, f_o: np.ndarray, C_eff: np.ndarray,
             fmax_K_hz: float) -> tuple[dict, dict]:
    """Return (kdata {(m, n): K2, fs, fo, idx, red_err}, summary entries) for axial n = 0 modes."""
    lam_s, lam_o, j_open = ring.lam_s, ring.lam_o, ring.j_open
    lam_r = pf.reduced_open_omega2(lam_s, ring.Theta, C_eff)
    lam_r_cs = pf.reduced_open_omega2(lam_s, ring.Theta, ring.CS)
    kdata, summary = {}, {}
    for (m, n, fam), idx in groups.items():
        if fam != "axial" or n != 0 or f_s[idx[0]] > fmax_K_hz:
            continue
        fo = np.array([f_o[j_open[i]] for i in idx])
        fs = f_s[idx]
        K2 = np.mean([shunt.K2_from_frequencies(a_, b_) for a_, b_ in zip(fo, fs, strict=True)])
        errs, errs_cs = [], []
        for i in idx:
            lo = lam_o[j_open[i]]
            d_fe = lo - lam_s[i]
            errs.append((_nearest(lam_r, lo) - lo) / d_fe)
            errs_cs.append((_nearest(lam_r_cs, lo) - lo) / d_fe)
        err = float(np.max(np.abs(errs)))
        kdata[(m, n)] = {"K2": K2, "fs": float(fs.mean()), "fo": float(fo.mean()), "idx": idx,
                         "red_err": err}
        summary[f"K2_{m}_{n}"] = float(K2)
        summary[f"f_short_hz_{m}_{n}"] = float(fs.mean())
        summary[f"f_open_hz_{m}_{n}"] = float(fo.mean())
        summary[f"twin_split_rel_{m}_{n}"] = float(np.ptp(fs) / fs.mean())
        summary[f"mac_open_short_{m}_{n}"] = float(np.min(ring.mac[idx]))
        summary[f"reduced_open_err_rel_dw2_{m}_{n}"] = err
        summary[f"reduced_open_err_rel_dw2_CSonly_{m}_{n}"] = float(np.max(np.abs(errs_cs)))
    for mode in TARGETS:
        if mode not in kdata:
            raise RuntimeError(
                f"mode {mode} not found among the computed modes "
                f"(highest {f_s[-1]:.0f} Hz); raise --modes"
            )
    return kdata, summary


def polarity(ring, kdata: dict, back_polarity: float) -> dict:
    """Return the polarity check (do the front and back charges of (2,0) add?)."""
    i20 = kdata[(2, 0)]["idx"][0]
    qf = ring.q_front[i20]
    qb = ring.q_back[i20] * float(back_polarity)
    big = abs(qf) > 0.3 * abs(qf).max()
    return {"polarity_charges_add_2_0": bool(np.all(qf[big] * qb[big] > 0)),
            "charge_ratio_back_front_2_0": float(np.sum(qb * qf) / np.sum(qf * qf))}


def capacitances(CS, C_eff, C_free, mat, layout_all, thickness_m: float) -> dict:
    """Return the mean per-circuit capacitances and the plate formulas ε A / t of one circuit."""
    pf0 = [p for p in layout_all if p.index == 0]
    area = sum(p.dtheta * (p.r_out**2 - p.r_in**2) / 2 for p in pf0)
    return {
        "CS_circuit_F": float(np.mean(np.diag(CS))),
        "C_eff_circuit_F": float(np.mean(np.diag(C_eff))),
        "C_free_circuit_F": float(np.mean(np.diag(C_free))),
        "CS_plate_formula_F": float(mat.epsS[2, 2] * area / thickness_m),
        "CT_plate_formula_F": float(mat.epsT[2, 2] * area / thickness_m),
    }


def shunt_design(Cd: float, kdata: dict, k31_sq: float, paper: dict) -> dict:
    """Return the R and RL shunts of both targets for capacitance ``Cd`` (summary entries).

    ``paper``: pipeline.piezo.paper.paper_tables(), for the capacitance the paper's
    printed inductances imply at the paper's frequencies.
    """
    out = {}
    for m, n in TARGETS:
        K2, fs = kdata[(m, n)]["K2"], kdata[(m, n)]["fs"]
        we = TWO_PI * fs
        out[f"R_opt_R_{m}_{n}_ohm"] = shunt.R_shunt_exact(Cd, we, K2)
        out[f"R_opt_R_hvf_{m}_{n}_ohm"] = shunt.R_shunt_hvf(Cd, we, K2)
        out[f"R_opt_R_eq13_{m}_{n}_ohm"] = shunt.R_shunt_paper(Cd, fs, k31_sq)
        out[f"R_opt_RL_{m}_{n}_ohm"], out[f"L_opt_RL_{m}_{n}_H"] = shunt.RL_shunt(Cd, we, K2,
                                                                                  "hvf")
        (out[f"R_opt_RL_eq15paper_{m}_{n}_ohm"],
         out[f"L_opt_RL_eq15paper_{m}_{n}_H"]) = shunt.RL_shunt(Cd, we, K2, "paper")
        L_paper = paper["table7"][f"RL_{m}_{n}"][1]
        out[f"C_implied_by_paper_L_{m}_{n}_F"] = float(
            1.0 / (L_paper * (TWO_PI * paper["f_hz"][f"{m}_{n}"]) ** 2))
    return out


def coupling_shares(theta_rad: np.ndarray, m: int) -> np.ndarray:
    """Share cos² mθ_j of mode m's coupling carried by each circuit (module card)."""
    return np.cos(m * np.asarray(theta_rad)) ** 2


def suggest_split(theta_rad: np.ndarray, m_a: int = 2, m_b: int = 3,
                  n_a: int = 8) -> tuple[list[int], list[int]]:
    """Split the circuits: n_a for mode m_a, the rest for m_b (see module card).

    Maximises Σ_A cos² m_a θ + Σ_B cos² m_b θ; among optimal splits prefers mirror
    symmetric ones (θ → −θ) and then the largest min(share_A, share_B).
    """
    theta = np.asarray(theta_rad, dtype=float)
    sa, sb = coupling_shares(theta, m_a), coupling_shares(theta, m_b)
    gain = sa - sb
    order = np.argsort(-gain, kind="stable")
    cut = gain[order[n_a - 1]]
    sure = [int(j) for j in order if gain[j] > cut + 1e-9]
    tied = [int(j) for j in order if abs(gain[j] - cut) <= 1e-9]
    need = n_a - len(sure)
    mirror = np.mod(-theta, 2 * np.pi)

    def partner(j: int) -> int:
        return int(np.argmin(np.abs(np.angle(np.exp(1j * (np.mod(theta, 2 * np.pi) - mirror[j]))))))

    best, best_key = None, None
    for pick in itertools.combinations(tied, need):
        A = set(sure) | set(pick)
        sym = all(partner(j) in A for j in A)
        B = set(range(len(theta))) - A
        key = (sym, min(sa[list(A)].sum() / sa.sum(), sb[list(B)].sum() / sb.sum()))
        if best_key is None or key > best_key:
            best, best_key = A, key
    A = sorted(best)
    return A, sorted(set(range(len(theta))) - set(A))


def case_groups(case: int, theta_rad: np.ndarray) -> list[tuple[str, tuple[int, int], list[int]]]:
    """Return the circuit groups (shunt, target mode, circuits) of Table 8 case ``case``."""
    every = list(range(len(theta_rad)))
    if case == 1:
        return [("RL", (2, 0), every)]
    if case == 2:
        return [("RL", (3, 0), every)]
    if case == 3:
        return [("R", (2, 0), every)]
    if case == 4:
        to_2_0, to_3_0 = suggest_split(theta_rad, 2, 3, n_a=8)
        return [("RL", (2, 0), to_2_0), ("RL", (3, 0), to_3_0)]
    raise ValueError(f"Table 8 has cases 1-4, not {case}")


def case_admittances(case: int, design: dict, theta_rad: np.ndarray):
    """Return (Y(ω) callable, description) for Table 8 case ``case`` (circuits at ``theta_rad``)."""
    n_c = len(theta_rad)
    R = np.full(n_c, np.inf)
    L = np.zeros(n_c)
    for kind, (m, n), circuits in case_groups(case, theta_rad):
        if kind == "R":
            R[circuits] = design[f"R_opt_R_{m}_{n}_ohm"]
        else:
            R[circuits] = design[f"R_opt_RL_{m}_{n}_ohm"]
            L[circuits] = design[f"L_opt_RL_{m}_{n}_H"]
    return shunt.admittance(R, L), CASES[case]
