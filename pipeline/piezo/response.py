"""Shunted lateral receptance at the contact and the added damping of Table 8.

Reduced model (pipeline.piezo.fe eq 3 with the static residuals of the
truncated modes): unit force in direction 2 at the contact, response in
direction 2, circuits shunted as Table 8's four cases define them
(pipeline.piezo.design.case_admittances), viscous modal damping of eq 1 (the
loss factor η of eq 1 read as the damping ratio ζ: 1e-3 for n = 0, 1e-2 for
n = 1, 1e-4 otherwise, rigid-body modes 0; pipeline.modal.damping.damping_ratio),
over ±15 % of each target mode (3001 points).

Added damping: eq 17 (half-power, pipeline.piezo.shunt.half_power_damping) and
ζ_eq = 1/(2 max|H/H_static|), H_static = φ_c²/ω_E² of the target's twin seen at
the contact, each minus the structural ζ of eq 1 of that mode.

Full-FE check: for the tuned case of each target (case 1 at (2,0), case 2 at
(3,0)) the full FE with the same shunts (pipeline.piezo.fullfe, undamped
structure) at ``full_fe_points`` frequencies spanning the target's peak region
(|H| above half its maximum within ±5 % of the mode, so both RL peaks and no
other mode's), against the reduced model without structural damping: the
largest difference in dB.

Outputs: the response arrays (``results/piezo/response.npz``) and summary entries.
"""

from __future__ import annotations

import math

import numpy as np

from pipeline.piezo import shunt
from pipeline.piezo.design import TARGETS, case_admittances

TWO_PI = 2 * math.pi
#: the case whose curves are drawn (Fig 7) and checked by the full FE, per target mode
TUNED_CASE = {(2, 0): 1, (3, 0): 2}


class ReducedModel:
    """The reduced model of the shunted wheel at the contact, X2 force to X2 response."""

    def __init__(self, ring, C_eff: np.ndarray, zeta: np.ndarray):
        self.lam_s, self.Theta, self.C_eff = ring.lam_s, ring.Theta, C_eff
        self.phi = ring.phi_c[:, 0]
        self.res = {"rho": ring.rho, "h_res": ring.h_res}
        self.om_s = np.sqrt(np.maximum(ring.lam_s, 0.0))
        self.zeta = zeta

    def _visc(self, w):
        return 2j * self.zeta * self.om_s * w

    def receptance(self, w: np.ndarray, Y, damped: bool = True) -> np.ndarray:
        """Return H(ω) for admittances ``Y``; ``damped``: with eq 1's modal damping."""
        if damped:
            return shunt.reduced_receptance(w, self.lam_s, self.Theta, self.C_eff, Y, self.phi,
                                         self.phi, self._visc, **self.res)
        return shunt.reduced_receptance(w, self.lam_s, self.Theta, self.C_eff, Y, self.phi,
                                     self.phi, **self.res)


def _curves(model: ReducedModel, w: np.ndarray, Y, H: np.ndarray, n_c: int) -> dict:
    """Return the short, open and undamped curves drawn beside a tuned case's H."""
    return {
        "f_hz": w / TWO_PI,
        "short": model.receptance(w, lambda _w: np.full(n_c, 1e12)),
        "open": model.receptance(w, lambda _w: np.zeros(n_c)),
        "case": H,
        "case_undamped": model.receptance(w, Y, damped=False),
        "Y": Y,
    }


def table8(model: ReducedModel, kdata: dict, design: dict, theta_c: np.ndarray):
    """Return (summary entries, table8 {(case, m, n): (ζ peak, ζ eq 17)}, arrays, curves).

    ``design``: the shunt values (pipeline.piezo.design.shunt_design entries).
    """
    n_c = len(theta_c)
    summary, table, arrays, curves = {}, {}, {}, {}
    for case in (1, 2, 3, 4):
        Y, desc = case_admittances(case, design, theta_c)
        for m, n in TARGETS:
            fs = kdata[(m, n)]["fs"]
            idx = kdata[(m, n)]["idx"]
            j = max(idx, key=lambda i: abs(model.phi[i]))  # the twin seen at the contact
            w = TWO_PI * np.linspace(0.85 * fs, 1.15 * fs, 3001)
            H = model.receptance(w, Y)
            Hst = model.phi[j] ** 2 / model.lam_s[j]
            z_bare = model.zeta[j]
            try:
                z17 = shunt.half_power_damping(w, H)
            except ValueError:
                z17 = (float("nan"),) * 4
            zpk = shunt.peak_damping(H, Hst)
            summary[f"zeta_added_case{case}_{m}_{n}"] = float(zpk - z_bare)
            summary[f"zeta_eq17_case{case}_{m}_{n}"] = float(z17[0] - z_bare)
            table[(case, m, n)] = (zpk - z_bare, z17[0] - z_bare)
            arrays[f"H_case{case}_{m}_{n}"] = H
            arrays[f"w_{m}_{n}"] = w
            if TUNED_CASE[(m, n)] == case:
                c = _curves(model, w, Y, H, n_c)
                c.update(case_no=case, label_case=f"case {case}: {desc}", w17=z17)
                curves[(m, n)] = c
                arrays[f"short_H_{m}_{n}"] = c["short"]
                arrays[f"open_H_{m}_{n}"] = c["open"]
                arrays[f"undamped_H_{m}_{n}"] = c["case_undamped"]
                # eq 17's construction on the tuned case: (ζ incl. eq 1, ω1, ω2, ωn)
                arrays[f"half_power_{m}_{n}"] = np.array(z17, dtype=float)
    return summary, table, arrays, curves


def full_fe_frequencies(c: dict, fs: float, points: int) -> np.ndarray:
    """Return the full-FE check frequencies (Hz) of curve ``c`` around target ``fs``."""
    Hu = np.abs(c["case_undamped"])
    f = c["f_hz"]
    near = (f > 0.95 * fs) & (f < 1.05 * fs)
    band = f[near & (Hu >= 0.5 * Hu[near].max())]
    if points > 1:
        return np.linspace(band.min(), band.max(), points)
    return np.array([f[np.argmax(Hu)]])


def full_fe_check(model: ReducedModel, curves: dict, kdata: dict, full_fe,
                  points: int) -> tuple[dict, dict]:
    """Return (summary entries, arrays): full FE against the undamped reduced model."""
    summary, arrays = {}, {}
    for mode, c in curves.items():
        fsel = full_fe_frequencies(c, kdata[mode]["fs"], points)
        Hfull = full_fe(TWO_PI * fsel, c["Y"])
        Hred = np.abs(model.receptance(TWO_PI * fsel, c["Y"], damped=False))
        db = 20 * np.log10(np.abs(Hfull) / Hred)
        key = f"{mode[0]}_{mode[1]}"
        summary[f"full_vs_reduced_max_db_{key}"] = float(np.max(np.abs(db)))
        arrays[f"full_f_hz_{key}"] = fsel
        arrays[f"full_H_{key}"] = Hfull
        arrays[f"reduced_H_{key}"] = Hred
    return summary, arrays
