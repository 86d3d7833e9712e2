"""Short- and open-circuit solves of the piezo wheel: the full-ring modal and circuit data.

* Short circuit (all V_j = 0): ω_E, mass-normalised modes Φ, labels (m, n,
  family) by pipeline.modal.harmonics.classify_modes.
* Open circuit (all Q_j = 0): ω_D, each short-circuit mode paired with the
  open-circuit mode of largest MAC.
* Modal coupling Θ (C per unit modal coordinate), clamped capacitance C^S
  (u = 0), free capacitance C_free at the shift σ, the front/back patch
  charges, and the static residual terms for the unit X2 force at the contact
  (pipeline.piezo.fe.truncation_residuals).

Production solves the cyclic sector of one patch pair harmonic by harmonic and
expands it exactly to the ring (:func:`model_cyclic`, pipeline.piezo.cyclic; the
same answers as the whole ring on the same mesh with 1/15 of the dofs per
solve); :func:`model_full` solves the whole ring with one factorisation
(pipeline.piezo.fe.modes_short_open). Both return (Ring, labels, full-FE
receptance callable).
"""

from __future__ import annotations

import math

import numpy as np

from pipeline.modal import harmonics
from pipeline.piezo import cyclic as pcy
from pipeline.piezo import fe as pf
from pipeline.piezo.fullfe import full_fe_receptance
from pipeline.piezo.model import (
    circuit_of_index,
    contact_dofs,
    label_modes,
    pair_open,
    section_points,
)

TWO_PI = 2 * math.pi
#: shift of the shift-invert eigensolves (below the rigid-body modes), (rad/s)²
SIGMA = -((TWO_PI * 20.0) ** 2)


def frequencies_hz(lam: np.ndarray) -> np.ndarray:
    """Return signed frequencies sign(ω²) √|ω²| / 2π (Hz) of eigenvalues ω²."""
    return np.sign(lam) * np.sqrt(abs(lam)) / TWO_PI


def model_full(a: pf.Assembled, geo: dict, mesh, n_modes: int, sigma: float):
    """Solve the whole ring: return (Ring, labels (m, n, family, purity), full-FE receptance).

    Short- and open-circuit modes from one factorisation
    (pipeline.piezo.fe.modes_short_open), Θ, C^S, C_free(σ), the patch
    charges and the residual terms for the unit X2 force at the contact.
    """
    cdofs = contact_dofs(a, mesh, geo["contact"])
    e2 = np.zeros(a.n_u)
    e2[cdofs[0]] = 1.0
    sol = pf.modes_short_open(a, n_modes, sigma, loads=e2)
    lam_s, phi_s = sol["short"]
    lam_o, phi_o = sol["open"]
    f_s = frequencies_hz(lam_s)
    labels = label_modes(mesh, geo, phi_s, f_s)
    j_open, mac = pair_open(phi_s, phi_o, a.M)
    tp = pf.TwoPort.of(a)
    Theta = tp.theta(phi_s)
    qreg = tp.region_charges(phi_s)
    n_c = a.n_circuits
    circuit = circuit_of_index(geo["patches"])
    q = {s_: np.zeros((len(lam_s), n_c)) for s_ in ("front", "back")}
    for r, p in enumerate(geo["patches"]):
        q[p.side][:, circuit[p.index]] += qreg[:, r]
    # residual terms of the truncated modes, u_f from the same factor as the modes
    u_f = sol["u_loads"][:, 0]
    rho, h_res = pf.truncation_residuals(a.P.T @ tp.hot_charges(u_f[:, None])[:, 0],
                                         float(e2 @ u_f), Theta, phi_s.T @ e2, phi_s.T @ e2,
                                         lam_s, sigma)
    ring = pcy.Ring(lam_s=lam_s, lam_o=lam_o, j_open=j_open,
                    mac=mac, phi_c=phi_s[cdofs].T, Theta=Theta, CS=tp.clamped_capacitance(),
                    C_free=sol["C_free"], q_front=q["front"], q_back=q["back"], rho=rho,
                    h_res=h_res, f_complete_hz=float(f_s[-1]), samples=np.zeros((3, 0, 0, 0)),
                    n_dof_u=int(a.n_u))

    def full_fe(omega, Y):
        return full_fe_receptance(a, omega, Y, cdofs[0], cdofs[0])

    return ring, labels, full_fe


def model_cyclic(a: pf.Assembled, geo: dict, mesh, n_elastic: int, sigma: float,
                 progress=None, workers: int = 1):
    """Solve the cyclic sector harmonic by harmonic (pipeline.piezo.cyclic, exact).

    ``n_elastic`` elastic modes per harmonic, ``workers`` harmonics at a time.
    Returns (Ring, labels (m, n, family, purity), full-FE receptance for
    identical shunts on all circuits), as :func:`model_full` for the ring.
    """
    alpha = geo["sector_angle"]
    theta0 = float(np.mean([p.theta_c for p in geo["patches"]]))
    r, y, w = section_points(mesh, geo, theta0)
    sampler = harmonics.section_sampler(mesh, points=(r, y),
                                      thetas=theta0 + alpha * np.array([-1.0, 0.0, 1.0]) / 3)
    sampler.weight[:] = w
    note = None if progress is None else (lambda msg: progress.update(1, msg))
    ring = pcy.ring_from_sector(a, geo, n_elastic, sigma, sampler, note, workers)
    f_s = frequencies_hz(ring.lam_s)
    labels = harmonics.classify_modes(pcy.BlochSamples(r, y, w), ring.samples, f_s, 12)[:4]

    def full_fe(omega, Y):
        return pcy.full_fe_receptance(a, geo, omega, Y, workers)

    return ring, labels, full_fe
