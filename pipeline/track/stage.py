"""Track dynamics stage: UIC60 rail on discrete supports, receptances and state space (eq 4-5).

Physics card
------------
Rail section properties come from the FE section of ``geometry/rail.py``
(``pipeline/track/section.py``); the rail steel from ``params/materials.toml``
[rail_steel] (paper Table 3); the supports from ``params/track.toml`` (paper
Table 4, sleeper spacing L_s = 0.6 m).

**Model choice.** The paper (§2.2, Fig 1-2, after its ref. [36]) models the
rail as Timoshenko beams for the head and the foot joined by the web, on
discrete pads, sleepers and ballast. We build a model that contains it, as a
finite element model along the rail (x), solved in the frequency domain:

* *Vertical* (direction 3): the whole section as one Timoshenko beam
  (Thompson, Railway Noise and Vibration, 2009, §3.2): unknowns w(x) (m) and
  the section rotation ψ(x) (rad); EI = E I_vert, shear stiffness κ_v G A,
  mass ρA, rotary inertia ρ I_vert. Below 6 kHz the vertical cross-section
  deformation (foot flapping, web compression) is weak for a 60E1 rail on
  stiff pads, so the single beam is the standard model; the three-beam split
  matters laterally, where the head rolls on the flexible web.
* *Lateral* (direction 2): the paper's multiple-beam model (Wu & Thompson,
  JASA 106 (1999) 1369-1376, "Analysis of lateral vibration behavior of
  railway track at high frequencies using a continuously supported multiple
  beam model"): head and foot are each a Timoshenko beam in lateral bending
  (u, β) plus a Saint-Venant torsion bar (roll θ), with the head/foot region
  properties of the FE section; the web couples them as a continuous
  Timoshenko plate strip bending in the section plane (height h_w between the
  fillet tangent points, thickness t_w, D = E t_w³/(12(1−ν²)), shear κ=5/6),
  clamped to the rigid head and foot: its end displacements are
  u_h − (z_t − z_h) θ_h, u_f − (z_b − z_f) θ_f and its end rotations −θ_h,
  −θ_f. Six unknowns per node: (u_h, β_h, θ_h, u_f, β_f, θ_f). The torsion
  constants of head and foot share the part of the FE whole-section J that
  the separate regions miss (junction fillets), so that uniform twist has
  the whole-section stiffness G J.
* *Lateral, bending only* (the alternative lateral rail; outputs ``*_lat_bending``):
  the whole section as one Timoshenko beam in lateral bending, the
  single-beam lateral rail model (Thompson 2009 §3.2 and §3.4): unknowns u(x)
  and β(x), EI = E I_lateral, κ_lat G A, ρA, ρ I_lateral of the FE section
  (:func:`section_beam`), on the same lateral rail seats (pad, sleeper mass
  and ballast condensed per frequency as below; no rotational pad, since the
  section does not roll); the lateral force and displacement are taken at the
  beam axis (no head roll about the shear centre, no web flexibility). It is
  built from the vertical beam's parts (:func:`_single_beam_parts`, seated on
  the lateral seat) and goes through the same periodic solver and vector
  fit. Purpose: the two lateral models differ by the section's deformation
  and roll (and, little below 1 kHz, by the flanges' shear stiffness), so
  their difference isolates the effect of head roll on the lateral contact
  receptance, the quantity that decides whether the friction-driven
  instability of curve squeal is led by the rail or by the wheel. It is the
  rigid-section limit of the multiple-beam model (tests: web, torsion and
  rotational pad stiffened 1000× reproduce it within 0.7 % up to 1 kHz).
  At Table 4's supports the head-roll model is about 2.1× (6.5 dB) more
  compliant at 200 Hz and 2.9× at 1 kHz; the bending-only model is the more
  compliant one only at its own pinned-pinned peak (≈ 555 Hz).
* *Supports* every L_s (rail seats at x = (j + ½) L_s): pad k_p + iωc_p in
  series with the sleeper mass M_s on the ballast k_b + iωc_b; the sleeper is
  condensed exactly per frequency,
  k_s(ω) = k_p*(k_b* − ω²M_s) / (k_p* + k_b* − ω²M_s), k* = k + iωc.
  Laterally the pad acts at the foot underside (displacement u_f + z_f θ_f),
  and the rotational pad K_pr + iωC_pr on the foot roll θ_f (the sleeper does
  not roll). Check: K_pr ≈ K_p,vert b²/12 = 350 MN/m × (0.15 m)²/12 = 656 kN m,
  the vertical pad spread over the foot width, as Table 4 gives 654 kN m.
* *Infinite track* (production): the track is exactly periodic, so it is
  solved as an infinite periodic structure (:func:`periodic_responses`). Per
  frequency one bay (24 elements, rail seat to rail seat, half a seat at each
  end) is assembled, D(ω) = K(1 + iη) − ω²M + Σ k_s(ω) S, and condensed on
  its two end nodes; cyclic doubling gives the dynamic stiffness of a chain
  of 2^k bays, and hence the impedance of a semi-infinite track to machine
  precision (k ≈ 18, i.e. 2.6·10⁵ bays); the loaded bay is solved between the
  two semi-infinite tracks. All 500 frequencies are done as batched dense
  solves of 50-150 unknowns, which is why no sparse solver is needed here
  (the whole track response takes about 1-2 s).
  *Length independence*: with k fixed the same code gives a finite track of
  2^(k+1) + 1 bays with free ends; the summary reports the change of the
  contact receptance for 65, 257 and 1025 bays against the infinite track.
  Because the rail itself is undamped (the paper gives no rail loss factor;
  ``rail.loss_factor`` = 0), some waves decay by less than 0.02 dB/m near the
  pinned-pinned frequencies, so a finite track needs hundreds of bays: this is
  why the periodic solution is the production method.
  *Independent check*: a finite rail of ``core_bays`` undamped bays plus
  ``absorbing_bays`` at each end whose loss factor grows quadratically to
  ``absorbing_loss_factor``, one banded complex symmetric matrix per
  frequency solved by LAPACK ``gbsv`` (:func:`vertical_model`,
  :func:`lateral_model`, :func:`responses`); it agrees with the periodic
  solution where the decay exceeds a few dB/m (tests).
* *Frequency domain*: e^{iωt}; 500 frequencies, 50 Hz-6 kHz, log-spaced.

**Contact point** (where the receptances are defined): the top of the
railhead on the rail's centre line (y = 0, z = rail height). Vertical: the
beam's vertical displacement per vertical force there. Lateral: the lateral
displacement of that point, u_h − (H − z_h) θ_h, per lateral force at that
point (which also rolls the head, with lever H − z_h). Lateral, bending only:
the beam's lateral displacement u per lateral force at its axis. Point
receptances H = u/F (m/N) do not depend on the sign convention of the axis,
so they hold for the contract's +2 (field side) and +3 (down). Mobility
Y = iωH (m/(N s)).

**State space (eq 4-5).** H(s) is fitted by vector fitting (Gustavsen &
Semlyen, IEEE Trans. Power Delivery 14 (1999) 1052-1061) with poles in
complex-conjugate pairs, flipped into the left half plane at each iteration,
and a strictly proper form H(s) = Σ r_k/(s − a_k) with the constraint
Σ r_k = 0 (C B = 0), so that the velocity v = C A x is also strictly proper
(no feed-through, no algebraic loop in the squeal integrator). Real
realisation: per pair a = α + iβ, r = c' + ic'': A_k = [[α, β], [−β, α]],
B_k = [2, 0]ᵀ, C_k = [c', c'']. Rows of C: displacement, velocity.
Passivity: Im H(iω) ≤ 0, i.e. Re Y ≥ 0, checked on a dense grid 0.1 Hz-200 kHz;
it is not enforced: when the configured order is not passive the nearest even
orders are tried (:func:`passive_fit`), and none passive stops the stage with
a message naming the pole-count parameter. The bending-only lateral fit has
its own order, ``fit.n_poles_lateral_bending`` (optional, default 32): its
receptance is smoother (fewer resonances), and 80 poles over-fit it (< 1e-4 dB)
with spurious lightly damped poles at 30-90 kHz whose passivity is a matter of
chance: from 38 to 90 poles passivity changed from one even order to the next
and with the frequency count (80 passive with 500 frequencies, not with 250 or
400; with 250 none of 74-86 either), while 26-36 poles were passive in all but
one of eight cases (frequency counts 250-600, contact above a sleeper, rail loss
factor 0.01). 32 poles fit it within 0.3 dB and 2.5° in the error band.

**Verification** (tests/test_track.py): a Timoshenko beam on a continuous
Winkler foundation against its closed form (:func:`winkler_timoshenko_receptance`,
Thompson 2009 §3.2; Grassie et al., J. Mech. Eng. Sci. 24 (1982) 77-90);
pinned-pinned frequencies of a 0.6 m span against the simply supported
Timoshenko beam (:func:`pinned_pinned_frequency`); decay rates along the rail
(EN 15461 estimator) against the closed-form wavenumber; the fit. The
bending-only lateral rail: with each rail seat split into n seats of 1/n the
stiffness, damping and sleeper mass at L_s/n, the discrete track tends to the
Winkler closed form with k_f = k_s(ω)/L_s (0.1 % at n = 8 up to 2 kHz; 3.7 %
at n = 1, 50-100 Hz, where the lateral decay length ≈ L_s makes the seats
felt); its mid-span/sleeper peak at the closed-form pinned-pinned frequency
of the whole section; the rigid-section limit of the multiple-beam model.

Outputs: ``results/track/statespace.npz`` (contract in ``pipeline/core/contracts.py``),
``results/track/receptance.npz`` (all computed receptances and decay rates),
``results/track/summary.json``, Fig 1 and Fig 11.
"""

from __future__ import annotations

import argparse
import json
import resource
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.linalg import null_space, solve_banded

from pipeline.core import io
from pipeline.core import materials, paths
from pipeline.core.cli import run
from pipeline.core.errors import ParameterError, PipelineError
from pipeline.core.parallel import openblas_threads
from pipeline.core.params import Spec
from pipeline.core.params import load as _load
from pipeline.core.progress import Progress

ROOT = paths.ROOT
TRACK = ROOT / "params" / "track.toml"

SCHEMA = {
    "sleeper_spacing_m": Spec("m", 0.2, 2.0, "sleeper spacing L_s, paper §3"),
    "vertical.pad_stiffness_N_m": Spec("N/m", 1e5, 1e11, "vertical pad K_p, Table 4"),
    "vertical.pad_damping_N_s_m": Spec("N s/m", 0.0, 1e8, "vertical pad C_p, Table 4"),
    "vertical.sleeper_mass_kg": Spec("kg", 1.0, 5000.0, "sleeper mass M_s, Table 4"),
    "vertical.ballast_stiffness_N_m": Spec("N/m", 1e5, 1e11, "vertical ballast K_b, Table 4"),
    "vertical.ballast_damping_N_s_m": Spec("N s/m", 0.0, 1e8, "vertical ballast C_b, Table 4"),
    "lateral.pad_stiffness_N_m": Spec("N/m", 1e5, 1e11, "lateral pad K_p, Table 4"),
    "lateral.pad_damping_N_s_m": Spec("N s/m", 0.0, 1e8, "lateral pad C_p, Table 4"),
    "lateral.pad_rot_stiffness_N_m_rad": Spec("N m/rad", 1e2, 1e9, "rotational pad K_pr, Table 4"),
    "lateral.pad_rot_damping_N_m_s_rad": Spec("N m s/rad", 0.0, 1e6, "rotational pad C_pr"),
    "lateral.sleeper_mass_kg": Spec("kg", 1.0, 5000.0, "sleeper mass M_s, Table 4"),
    "lateral.ballast_stiffness_N_m": Spec("N/m", 1e5, 1e11, "lateral ballast K_b, Table 4"),
    "lateral.ballast_damping_N_s_m": Spec("N s/m", 0.0, 1e8, "lateral ballast C_b, Table 4"),
    "rail.loss_factor": Spec("-", 0.0, 0.5, "rail material loss factor (not in the paper)"),
    "contact.position_in_bay": Spec("-", 0.0, 1.0, "contact position: 0 sleeper, 0.5 mid-span"),
    "model.elements_per_bay": Spec("-", 4, 200, "beam elements per bay (even)", kind=int),
    "model.core_bays": Spec("-", 4, 1000, "undamped bays around the load (even)", kind=int),
    "model.absorbing_bays": Spec("-", 0, 1000, "damped bays at each end", kind=int),
    "model.absorbing_loss_factor": Spec("-", 0.0, 5.0, "loss factor at the free ends"),
    "frequency.f_min_hz": Spec("Hz", 1.0, 1e5, "lowest frequency"),
    "frequency.f_max_hz": Spec("Hz", 1.0, 1e5, "highest frequency"),
    "frequency.count": Spec("-", 10, 100000, "number of frequencies", kind=int),
    "fit.n_poles_vertical": Spec("-", 2, 200, "poles of the vertical fit (even)", kind=int),
    "fit.n_poles_lateral": Spec("-", 2, 200, "poles of the lateral fit (even)", kind=int),
    "fit.n_poles_lateral_bending": Spec("-", 2, 200, "poles of the bending-only lateral fit "
                                        "(even; module card)", kind=int, required=False,
                                        default=32),
    "fit.iterations": Spec("-", 1, 100, "vector-fitting iterations", kind=int),
    "fit.err_f_min_hz": Spec("Hz", 1.0, 1e5, "lower end of the fit-error band"),
    "fit.err_f_max_hz": Spec("Hz", 1.0, 1e5, "upper end of the fit-error band"),
}


def load(path: str | Path = TRACK) -> dict:
    """Read and validate the track parameters (one-line ``ParameterError``)."""
    p = _load(path, SCHEMA)
    src = str(path)
    ne = p["model.elements_per_bay"]
    if ne % 2:
        raise ParameterError(f"{src}: model.elements_per_bay = {ne} must be even "
                             "(nodes at the rail seats and at mid-span)")
    if p["model.core_bays"] % 2:
        raise ParameterError(f"{src}: model.core_bays = {p['model.core_bays']} must be even")
    pos = p["contact.position_in_bay"] * ne
    if abs(pos - round(pos)) > 1e-9:
        raise ParameterError(f"{src}: contact.position_in_bay = {p['contact.position_in_bay']} "
                             f"is not on a node ({ne} elements per bay)")
    if not p["frequency.f_min_hz"] < p["frequency.f_max_hz"]:
        raise ParameterError(f"{src}: frequency.f_min_hz must be below frequency.f_max_hz")
    if not (p["frequency.f_min_hz"] <= p["fit.err_f_min_hz"] < p["fit.err_f_max_hz"]
            <= p["frequency.f_max_hz"]):
        raise ParameterError(f"{src}: fit.err_f_min_hz..fit.err_f_max_hz must lie inside "
                             "the frequency range")
    for d in ("vertical", "lateral", "lateral_bending"):
        if p[f"fit.n_poles_{d}"] % 2:
            raise ParameterError(f"{src}: fit.n_poles_{d} must be even (conjugate pairs)")
    return p


# ----------------------------------------------------------------------------- beams

@dataclass(frozen=True)
class Beam:
    """Timoshenko beam: EI (N m²), κGA (N), ρA (kg/m), ρI (kg m)."""

    EI: float
    kGA: float
    rhoA: float
    rhoI: float


def _shape(xi: np.ndarray, L: float, Phi: float):
    """Interdependent-interpolation Timoshenko element shape functions.

    Friedman & Kosmatka, Computers & Structures 47 (1993) 473-481; exact for
    the static homogeneous beam. DOFs (w1, ψ1, w2, ψ2), Φ = 12EI/(κGA L²).
    Returns N_w, dN_w/dx, N_ψ, dN_ψ/dx, each (4, len(xi)).
    """
    mu = 1.0 / (1.0 + Phi)
    x1, x2, x3 = xi, xi**2, xi**3
    Nw = mu * np.array([2 * x3 - 3 * x2 - Phi * x1 + 1 + Phi,
                        L * (x3 - (2 + Phi / 2) * x2 + (1 + Phi / 2) * x1),
                        -(2 * x3 - 3 * x2 - Phi * x1),
                        L * (x3 - (1 - Phi / 2) * x2 - (Phi / 2) * x1)])
    dNw = mu / L * np.array([6 * x2 - 6 * x1 - Phi,
                             L * (3 * x2 - (4 + Phi) * x1 + 1 + Phi / 2),
                             -(6 * x2 - 6 * x1 - Phi),
                             L * (3 * x2 - (2 - Phi) * x1 - Phi / 2)])
    Np = mu * np.array([6 / L * (x2 - x1), 3 * x2 - (4 + Phi) * x1 + 1 + Phi,
                        -6 / L * (x2 - x1), 3 * x2 - (2 - Phi) * x1])
    dNp = mu / L * np.array([6 / L * (2 * x1 - 1), 6 * x1 - (4 + Phi),
                             -6 / L * (2 * x1 - 1), 6 * x1 - (2 - Phi)])
    return Nw, dNw, Np, dNp


def timoshenko_element(b: Beam, L: float, kf: complex = 0.0):
    """Element stiffness K, consistent mass M and foundation matrix (4×4) by 5-point Gauss.

    Strain energy ½∫[EI ψ'² + κGA (w' − ψ)²] dx, kinetic ½∫[ρA ẇ² + ρI ψ̇²] dx,
    Winkler foundation ½∫ k_f w² dx (k_f in N/m per m).
    """
    g, wg = np.polynomial.legendre.leggauss(5)
    xi, wq = (g + 1) / 2, wg / 2 * L
    Phi = 12 * b.EI / (b.kGA * L**2)
    Nw, dNw, Np, dNp = _shape(xi, L, Phi)
    gam = dNw - Np
    K = b.EI * (dNp * wq) @ dNp.T + b.kGA * (gam * wq) @ gam.T
    M = b.rhoA * (Nw * wq) @ Nw.T + b.rhoI * (Np * wq) @ Np.T
    F = kf * (Nw * wq) @ Nw.T
    return K, M, F


def winkler_timoshenko_receptance(omega, b: Beam, kf: complex) -> np.ndarray:
    """Point receptance (m/N) of an infinite Timoshenko beam on a Winkler foundation.

    Closed form (Thompson 2009 §3.2; Grassie et al. 1982): with s = κGA and
    e^{λx} waves, (sλ² − k')(EIλ² − s + ρIω²) + s²λ² = 0, k' = k_f − ρAω², a
    quadratic in λ²; for x > 0 take the two roots with Re λ < 0; ψ_j =
    (sλ_j² − k')/(sλ_j) w_j; symmetry and the shear jump give Σψ_j = 0,
    Σ λ_j w_j = −F/(2s). Needs a damped foundation (Im k_f ≠ 0) for an
    unambiguous root choice.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    out = np.empty(omega.shape, dtype=complex)
    s = b.kGA
    for i, w in enumerate(omega):
        kp = kf - b.rhoA * w**2
        c4 = b.EI * s
        c2 = s * b.rhoI * w**2 - kp * b.EI
        c0 = -kp * (b.rhoI * w**2 - s)
        lam2 = np.roots([c4, c2, c0]).astype(complex)
        lam = -np.sqrt(lam2)
        lam = np.where(lam.real > 0, -lam, lam)
        ratio = (s * lam**2 - kp) / (s * lam)          # ψ_j / w_j
        Amat = np.array([ratio, lam])
        wj = np.linalg.solve(Amat, np.array([0.0, -1.0 / (2 * s)]))
        out[i] = wj.sum()
    return out


def winkler_timoshenko_wavenumbers(omega: float, b: Beam, kf: complex) -> np.ndarray:
    """Return the two decaying roots λ (1/m, Re λ < 0) of the Winkler-Timoshenko dispersion."""
    kp = kf - b.rhoA * omega**2
    s = b.kGA
    lam2 = np.roots([b.EI * s, s * b.rhoI * omega**2 - kp * b.EI,
                     -kp * (b.rhoI * omega**2 - s)]).astype(complex)
    lam = -np.sqrt(lam2)
    return np.where(lam.real > 0, -lam, lam)


def pinned_pinned_frequency(L: float, b: Beam, n: int = 1) -> float:
    """n-th natural frequency (Hz) of a simply supported Timoshenko beam of span L.

    Timoshenko (1921): with k = nπ/L,
    ρAρI ω⁴ − ω²[ρA(EIk² + s) + ρI s k²] + EI s k⁴ = 0, lower root
    (s = κGA). Euler-Bernoulli limit ω = k² √(EI/ρA).
    """
    k = n * np.pi / L
    s = b.kGA
    a2, a1, a0 = b.rhoA * b.rhoI, -(b.rhoA * (b.EI * k**2 + s) + b.rhoI * s * k**2), b.EI * s * k**4
    w2 = 2 * a0 / (-a1 + np.sqrt(a1**2 - 4 * a2 * a0))   # the lower root, without cancellation
    return float(np.sqrt(w2) / (2 * np.pi))


# ----------------------------------------------------------------------------- banded model

@dataclass
class Chain:
    """A 1D FE model along x: n nodes, ``ndof`` unknowns per node, banded matrices.

    ``K`` (complex, includes hysteretic damping), ``C``, ``M`` and support
    patterns ``S[kind]`` are stored in LAPACK band form (l = u = 2 ndof − 1).
    """

    x: np.ndarray
    ndof: int
    K: np.ndarray
    C: np.ndarray
    M: np.ndarray
    S: dict
    support_nodes: np.ndarray

    @property
    def bw(self) -> int:
        """Half band width."""
        return 2 * self.ndof - 1

    def solve(self, omega: float, ks: dict, rhs: np.ndarray) -> np.ndarray:
        """Solve D(ω) u = rhs, D = K + iωC − ω²M + Σ_kind k_s[kind](ω) S[kind]."""
        ab = self.K + 1j * omega * self.C - omega**2 * self.M
        for kind, k in ks.items():
            ab = ab + k * self.S[kind]
        return solve_banded((self.bw, self.bw), ab, rhs, check_finite=False)


def _band(A: sp.spmatrix, bw: int) -> np.ndarray:
    A = sp.coo_matrix(A)
    ab = np.zeros((2 * bw + 1, A.shape[0]), dtype=complex)
    if A.nnz and np.max(np.abs(A.row - A.col)) > bw:
        raise ValueError("matrix wider than its band")
    np.add.at(ab, (bw + A.row - A.col, A.col), A.data)
    return ab


def _mesh(p: dict):
    Ls = p["sleeper_spacing_m"]
    ne = p["model.elements_per_bay"]
    nb = p["model.core_bays"] + 2 * p["model.absorbing_bays"]
    x = np.linspace(0.0, nb * Ls, nb * ne + 1)
    supports = (np.arange(nb) * ne + ne // 2).astype(int)
    # loss factor per element: rail material plus the absorbing ramp
    xm = 0.5 * (x[1:] + x[:-1])
    La = p["model.absorbing_bays"] * Ls
    depth = np.maximum(La - xm, 0) + np.maximum(xm - (nb * Ls - La), 0)
    eta = p["rail.loss_factor"] + (p["model.absorbing_loss_factor"] * (depth / La) ** 2
                                   if La > 0 else 0.0 * xm)
    return x, supports, eta


def _assemble(x, eta, ndof, element_blocks, node_blocks, supports, patterns,
              support_share=None, banded=True):
    """Assemble a chain model (banded :class:`Chain`, or sparse K, M, S if not ``banded``).

    element_blocks(le) -> list of (dofs_local (k,), K (k,k), M (k,k)) with local dofs
    indexing the 2*ndof element unknowns; node_blocks(w) -> list of (dofs, K, M)
    per node with tributary length w; patterns: {kind: g (ndof,)} at support nodes,
    each support carrying the fraction ``support_share`` (default 1) of a rail seat.
    """
    n = len(x) * ndof
    supports = list(supports)
    support_share = [1.0] * len(supports) if support_share is None else list(support_share)
    rows, cols, kv, mv = [], [], [], []
    le_all = np.diff(x)
    cache = {}
    for e, le in enumerate(le_all):
        key = round(le, 12)
        if key not in cache:
            cache[key] = element_blocks(le)
        for dofs, Ke, Me in cache[key]:
            g = e * ndof + np.asarray(dofs)
            r, c = np.meshgrid(g, g, indexing="ij")
            rows.append(r.ravel())
            cols.append(c.ravel())
            kv.append((Ke * (1 + 1j * eta[e])).ravel())
            mv.append(Me.ravel())
    trib = np.zeros(len(x))
    trib[:-1] += le_all / 2
    trib[1:] += le_all / 2
    eta_node = np.zeros(len(x))
    eta_node[:-1] += eta / 2
    eta_node[1:] += eta / 2
    for i, w in enumerate(trib):
        for dofs, Kn, Mn in node_blocks(w):
            g = i * ndof + np.asarray(dofs)
            r, c = np.meshgrid(g, g, indexing="ij")
            rows.append(r.ravel())
            cols.append(c.ravel())
            kv.append((Kn * (1 + 1j * eta_node[i])).ravel())
            mv.append(Mn.ravel())
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    K = sp.coo_matrix((np.concatenate(kv), (rows, cols)), shape=(n, n)).tocsr()
    M = sp.coo_matrix((np.concatenate(mv).astype(complex), (rows, cols)), shape=(n, n)).tocsr()
    S = {}
    for kind, gvec in patterns.items():
        gvec = np.asarray(gvec, dtype=float)
        nz = np.flatnonzero(gvec)
        r, c, v = [], [], []
        for s_, share in zip(supports, support_share, strict=True):
            idx = s_ * ndof + nz
            rr, cc = np.meshgrid(idx, idx, indexing="ij")
            r.append(rr.ravel())
            c.append(cc.ravel())
            v.append(share * np.outer(gvec[nz], gvec[nz]).ravel())
        S[kind] = sp.coo_matrix((np.concatenate(v), (np.concatenate(r), np.concatenate(c))),
                                shape=(n, n)).tocsr()
    if not banded:
        return K, M, S
    bw = 2 * ndof - 1
    return Chain(x=x, ndof=ndof, K=_band(K, bw), C=np.zeros((2 * bw + 1, n), complex),
                 M=_band(M, bw), S={k: _band(v, bw) for k, v in S.items()},
                 support_nodes=np.asarray(supports))


def _single_beam_parts(beam: Beam, kf: complex = 0.0, seat: str = "vert"):
    """Model parts of one Timoshenko beam (w, ψ per node) seated on the rail seats ``seat``.

    ``seat`` is the key of :func:`support_stiffness` the beam's displacement w
    loads: "vert" for the vertical rail, "lat" for the bending-only lateral rail.
    """
    def elem(le):
        K, M, F = timoshenko_element(beam, le, kf)
        return [([0, 1, 2, 3], K + F, M)]

    return 2, elem, (lambda w: []), {seat: [1.0, 0.0]}


def vertical_model(beam: Beam, p: dict, kf: complex = 0.0, supported: bool = True) -> Chain:
    """Finite vertical rail: one Timoshenko beam (w, ψ per node) on discrete supports.

    ``kf`` adds a continuous Winkler foundation (N/m²) — used by the verification.
    """
    x, supports, eta = _mesh(p)
    ndof, elem, node, pat = _single_beam_parts(beam, kf)
    return _assemble(x, eta, ndof, elem, node, supports if supported else [],
                     pat if supported else {})


@dataclass(frozen=True)
class LateralRail:
    """Multiple-beam rail for the lateral direction (SI). z are heights above the foot."""

    head: Beam
    foot: Beam
    GJ_head: float
    GJ_foot: float
    rhoIp_head: float
    rhoIp_foot: float
    z_head: float        # head centroid
    z_foot: float        # foot centroid
    z_web_top: float
    z_web_bottom: float
    web: Beam            # plate strip per unit length of rail (bending in the section plane)
    height: float        # rail height (contact point at the top)


def _web_coupling(r: LateralRail):
    """Web strip stiffness and mass per unit rail length on (u_h, θ_h, u_f, θ_f)."""
    h = r.z_web_top - r.z_web_bottom
    K, M, _ = timoshenko_element(r.web, h)
    # strip DOFs (w_b, ψ_b, w_t, ψ_t) in terms of (u_h, θ_h, u_f, θ_f)
    T = np.array([[0, 0, 1, -(r.z_web_bottom - r.z_foot)],
                  [0, 0, 0, -1],
                  [1, -(r.z_web_top - r.z_head), 0, 0],
                  [0, -1, 0, 0]], dtype=float)
    return T.T @ K @ T, T.T @ M @ T


def _lateral_parts(r: LateralRail):
    Kw, Mw = _web_coupling(r)
    node_dofs = [0, 2, 3, 5]  # u_h, θ_h, u_f, θ_f

    def elem(le):
        out = []
        for beam, (iu, ib), GJ, rIp, it in ((r.head, (0, 1), r.GJ_head, r.rhoIp_head, 2),
                                            (r.foot, (3, 4), r.GJ_foot, r.rhoIp_foot, 5)):
            K, M, _ = timoshenko_element(beam, le)
            out.append(([iu, ib, 6 + iu, 6 + ib], K, M))
            Kt = GJ / le * np.array([[1.0, -1.0], [-1.0, 1.0]])
            Mt = rIp * le / 6 * np.array([[2.0, 1.0], [1.0, 2.0]])
            out.append(([it, 6 + it], Kt, Mt))
        return out

    def node(w):
        return [(node_dofs, Kw * w, Mw * w)]

    g_lat = np.zeros(6)
    g_lat[3], g_lat[5] = 1.0, r.z_foot   # foot underside: u_f − θ_f (0 − z_f)
    g_rot = np.zeros(6)
    g_rot[5] = 1.0
    return 6, elem, node, {"lat": g_lat, "rot": g_rot}


def lateral_model(r: LateralRail, p: dict) -> Chain:
    """Finite lateral rail: head and foot (u, β, θ each) joined by the web, on discrete supports."""
    x, supports, eta = _mesh(p)
    ndof, elem, node, pat = _lateral_parts(r)
    return _assemble(x, eta, ndof, elem, node, supports, pat)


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
    K, M, S = _assemble(x, eta, ndof, elem, node, [0, ne] if supported else [],
                        pat if supported else {}, [0.5, 0.5] if supported else [], banded=False)
    return Cell(K=K.toarray(), M=M.toarray(), S={k: v.toarray() for k, v in S.items()},
                ndof=ndof, ne=ne)


def _inv_mul(A, B):
    return np.linalg.solve(A, B)


def periodic_responses(cell: Cell, p: dict, omegas: np.ndarray, g: np.ndarray, kinds: tuple,
                       positions: dict, doublings: int | None = None, decay_cells: int = 100,
                       chunk: int = 50) -> tuple[dict, np.ndarray, int]:
    """Point receptances of the infinite periodic track, and its decay rate.

    Method: per frequency the bay's dynamic stiffness D(ω) is condensed on its
    two end nodes, [[LL, LR], [RL, RR]]. Cyclic doubling (combine two equal
    chains through their common node: X = (RR + LL)⁻¹, LL' = LL − LR X RL,
    LR' = −LR X LR, RL' = −RL X RL, RR' = RR − RL X LR) gives after k steps a
    chain of 2^k bays; its free far end is condensed out to give the impedance
    of a semi-infinite track seen from its end, Z_R = LL − LR RR⁻¹ RL (and
    Z_L = RR − RL LL⁻¹ LR). The loaded bay is then solved with Z_L and Z_R on
    its end nodes. With ``doublings=None`` k grows until Z changes by less than
    1e-12 (relative) — an infinite track to machine precision; a fixed k gives
    a finite track of 2^(k+1) + 1 bays with free ends (the length study).

    Returns the receptances {name: (F,)} at the node indices ``positions`` (in
    the bay), the EN 15461 decay rate (dB/m) of the contact-point response for
    the load at mid-span (over ``decay_cells`` bays), the number of doublings
    used, and the decay rate (dB/m) of the least attenuated Bloch wave,
    −20 log10 max|μ| / L_s with μ the eigenvalues of the bay-to-bay transfer
    P = −(RR + Z_R)⁻¹ RL.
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
        D = cell.K[None] * (1 + 0j) - om[:, None, None] ** 2 * cell.M[None]
        for kind in kinds:
            ks = np.array([support_stiffness(p, w)[kind] for w in om])
            D = D + ks[:, None, None] * cell.S[kind][None]
        DII = D[:, iI][:, :, iI]
        DIB = D[:, iI][:, :, iB]
        DBI = D[:, iB][:, :, iI]
        X = _inv_mul(DII, DIB)
        Dc = D[:, iB][:, :, iB] - DBI @ X
        LL, LR, RL, RR = Dc[:, :nd, :nd], Dc[:, :nd, nd:], Dc[:, nd:, :nd], Dc[:, nd:, nd:]
        cRL, cRR = RL, RR
        ZR_old = None
        k = 0
        while True:
            ZR = LL - LR @ _inv_mul(RR, RL)
            ZL = RR - RL @ _inv_mul(LL, LR)
            if doublings is not None:
                if k == doublings:
                    break
            elif ZR_old is not None and np.max(np.abs(ZR - ZR_old)) <= 1e-12 * np.max(np.abs(ZR)):
                break
            if k > 60:
                raise RuntimeError("periodic track: semi-infinite impedance did not converge")
            ZR_old = ZR
            Xm = np.linalg.inv(RR + LL)
            LL, LR, RL, RR = LL - LR @ Xm @ RL, -LR @ Xm @ LR, -RL @ Xm @ RL, RR - RL @ Xm @ LR
            k += 1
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
        # decay rate (EN 15461) for the mid-span load: response out to decay_cells bays
        jm = names.index("midspan")
        um = u[:, :, jm]
        gu = um.reshape(F, ne + 1, nd) @ g
        mid = ne // 2
        w = np.full(ne + 1 - mid, le)
        w[0] = le / 2
        tot = (np.abs(gu[:, mid:]) ** 2 * w).sum(axis=1)
        uB = um[:, iR]
        P = -_inv_mul(cRR + ZR, cRL)   # u_{n+1} = P u_n along the right semi-infinite track
        mu = np.abs(np.linalg.eigvals(P)).max(axis=1)
        least[c0:c0 + F] = -20 * np.log10(mu) / p["sleeper_spacing_m"]
        if decay_cells == 0:
            decay[c0:c0 + F] = np.nan
            continue
        for _ in range(decay_cells):
            uN = (P @ uB[:, :, None])[:, :, 0]
            uI = -(X @ np.concatenate([uB, uN], axis=1)[:, :, None])[:, :, 0]
            gI = uI.reshape(F, ne - 1, nd) @ g
            tot += (np.abs(gI) ** 2).sum(axis=1) * le + np.abs(uN @ g) ** 2 * le
            uB = uN
        decay[c0:c0 + F] = 10 * np.log10(np.e) / (tot / np.abs(gu[:, mid]) ** 2)
    return H, decay, used, least


def support_stiffness(p: dict, omega: float) -> dict:
    """Dynamic stiffness of a rail seat (N/m, N m/rad) with the sleeper condensed."""
    out = {}
    for d, kind in (("vertical", "vert"), ("lateral", "lat")):
        kp = p[f"{d}.pad_stiffness_N_m"] + 1j * omega * p[f"{d}.pad_damping_N_s_m"]
        kb = p[f"{d}.ballast_stiffness_N_m"] + 1j * omega * p[f"{d}.ballast_damping_N_s_m"]
        m = p[f"{d}.sleeper_mass_kg"]
        out[kind] = kp * (kb - omega**2 * m) / (kp + kb - omega**2 * m)
    out["rot"] = p["lateral.pad_rot_stiffness_N_m_rad"] + 1j * omega * \
        p["lateral.pad_rot_damping_N_m_s_rad"]
    return out


def load_nodes(p: dict, x: np.ndarray) -> dict:
    """Node indices of the loads: mid-span, above a sleeper, the contact position."""
    ne = p["model.elements_per_bay"]
    nb = p["model.core_bays"] + 2 * p["model.absorbing_bays"]
    centre = (nb // 2) * ne            # an inter-sleeper mid-point (seats at (j+½)L_s)
    return {"midspan": centre, "sleeper": centre + ne // 2,
            "contact": centre + int(round((p["contact.position_in_bay"] - 0.5) * ne))}


def responses(chain: Chain, p: dict, omegas: np.ndarray, g: np.ndarray, kinds: tuple,
              label: str = "track") -> tuple[dict, np.ndarray]:
    """Point receptances (m/N) at the load nodes and |u| along the rail for the mid-span load.

    ``g`` (ndof,) maps the node unknowns to the contact-point displacement (and the
    contact force to generalized nodal forces, by reciprocity).
    """
    nodes = load_nodes(p, chain.x)
    names = list(nodes)
    n = len(chain.x) * chain.ndof
    rhs = np.zeros((n, len(names)), dtype=complex)
    for j, name in enumerate(names):
        rhs[nodes[name] * chain.ndof: (nodes[name] + 1) * chain.ndof, j] = g
    H = {name: np.empty(len(omegas), complex) for name in names}
    along = np.empty((len(omegas), len(chain.x)), dtype=complex)
    with Progress(label, len(omegas)) as prog:
        for i, w in enumerate(omegas):
            ks = support_stiffness(p, w)
            u = chain.solve(w, {k: ks[k] for k in kinds}, rhs)
            for j, name in enumerate(names):
                i0 = nodes[name] * chain.ndof
                H[name][i] = g @ u[i0: i0 + chain.ndof, j]
            along[i] = u[:, 0].reshape(-1, chain.ndof) @ g
            prog.update()
    return H, along


def decay_rate(along: np.ndarray, x: np.ndarray, i0: int, x_end: float) -> np.ndarray:
    """Decay rate (dB/m) from the response along the rail, EN 15461 estimator.

    Δ = 10 log10(e) / Σ_n |u(x_n)/u(x_0)|² Δx_n over x_0 ≤ x_n ≤ x_end (one side);
    for a single wave e^{−βx} this is 20 log10(e) β.
    """
    sel = (x >= x[i0]) & (x <= x_end)
    xs = x[sel]
    r2 = np.abs(along[:, sel] / along[:, [i0]]) ** 2
    dx = np.gradient(xs)
    return 10 * np.log10(np.e) / (r2 * dx).sum(axis=1)


# ----------------------------------------------------------------------------- rail beams

def section_beam(props: dict, solid, direction: str) -> Beam:
    """Return the whole section as one Timoshenko beam bending in ``direction``.

    ``direction`` is "vertical" or "lateral": EI = E I, κGA = κ G A, ρA, ρI
    from the FE section properties (SI dict).
    """
    i2 = props[f"I_{direction}_bending_m4"]
    return Beam(EI=solid.E * i2, kGA=props[f"kappa_{direction}"] * solid.mu * props["area_m2"],
                rhoA=solid.rho * props["area_m2"], rhoI=solid.rho * i2)


def rail_beams(props: dict, regions: dict, outline, solid, height: float):
    """Vertical Beam and LateralRail from FE section properties (SI dicts)."""
    E, G, rho, nu = solid.E, solid.mu, solid.rho, solid.nu
    w = props
    vert = section_beam(w, solid, "vertical")
    hd, wb, ft = regions["head"], regions["web"], regions["foot"]
    tw = wb["area_m2"] / (outline.z_head - outline.z_foot)
    hw = outline.z_head - outline.z_foot
    # the web's own lateral-bending stiffness, mass and torsion are split between head and foot
    J_web = hw * tw**3 / 3 * (1 - 0.63 * tw / hw)      # thin plate, Roark Table 10.7 case 4
    J_extra = w["J_torsion_m4"] - hd["J_torsion_m4"] - ft["J_torsion_m4"]
    if J_extra < 0:
        raise ParameterError("rail section: regional torsion constants exceed the whole section's")

    def beam(q):
        return Beam(EI=E * (q["I_lateral_bending_m4"] + wb["I_lateral_bending_m4"] / 2),
                    kGA=q["kappa_lateral"] * G * q["area_m2"],
                    rhoA=rho * q["area_m2"], rhoI=rho * q["I_lateral_bending_m4"])

    D = E * tw**3 / (12 * (1 - nu**2))
    web = Beam(EI=D, kGA=5 / 6 * G * tw, rhoA=rho * tw, rhoI=rho * tw**3 / 12)
    lat = LateralRail(
        head=beam(hd), foot=beam(ft),
        GJ_head=G * (hd["J_torsion_m4"] + J_extra / 2),
        GJ_foot=G * (ft["J_torsion_m4"] + J_extra / 2),
        rhoIp_head=rho * hd["polar_m4"], rhoIp_foot=rho * ft["polar_m4"],
        z_head=hd["centroid_z_m"], z_foot=ft["centroid_z_m"],
        z_web_top=outline.z_head, z_web_bottom=outline.z_foot, web=web, height=height)
    # consistency of the idealisation with the FE section (Vlasov two-flange beam):
    # shear centre z_s = Σ I_i z_i / Σ I_i, warping constant Γ = Σ I_i (z_i − z_s)²
    Ih, If = lat.head.EI / E, lat.foot.EI / E
    zs = (Ih * lat.z_head + If * lat.z_foot) / (Ih + If)
    gamma = Ih * (lat.z_head - zs) ** 2 + If * (lat.z_foot - zs) ** 2
    return vert, lat, {"web_thickness_m": tw, "web_height_m": hw, "J_web_m4": J_web,
                       "J_junction_m4": J_extra, "multibeam_shear_centre_height_m": zs,
                       "multibeam_warping_constant_m6": gamma}


def lateral_contact_vector(r: LateralRail) -> np.ndarray:
    """Contact-point lateral displacement in terms of the node unknowns: u_h − (H − z_h) θ_h."""
    g = np.zeros(6)
    g[0], g[2] = 1.0, -(r.height - r.z_head)
    return g


# ----------------------------------------------------------------------------- vector fitting

def _split(poles: np.ndarray):
    tol = 1e-9 * np.abs(poles)
    real = poles[np.abs(poles.imag) <= tol].real
    cplx = poles[poles.imag > tol]
    return real, cplx


def _basis(s: np.ndarray, real: np.ndarray, cplx: np.ndarray) -> np.ndarray:
    """Real-coefficient basis of VF: 1/(s−a) (real a); 1/(s−a)+1/(s−ā), i/(s−a)−i/(s−ā)."""
    cols = [1 / (s - a) for a in real]
    for a in cplx:
        cols.append(1 / (s - a) + 1 / (s - np.conj(a)))
        cols.append(1j / (s - a) - 1j / (s - np.conj(a)))
    return np.array(cols).T


def _realization(real, cplx):
    n = len(real) + 2 * len(cplx)
    A = np.zeros((n, n))
    B = np.zeros(n)
    k = 0
    for a in real:
        A[k, k], B[k] = a, 1.0
        k += 1
    for a in cplx:
        A[k:k + 2, k:k + 2] = [[a.real, a.imag], [-a.imag, a.real]]
        B[k] = 2.0
        k += 2
    return A, B


def vector_fit(s: np.ndarray, f: np.ndarray, n_poles: int, iterations: int,
               weight: np.ndarray | None = None):
    """Fit f(s) ≈ Σ r_k/(s − a_k), strictly proper with Σ r_k = 0 (Gustavsen & Semlyen 1999).

    The data are scaled (ŝ = s/s0, f̂ = f/f0) for conditioning; the columns of
    the least-squares matrices are equilibrated. Returns the state space
    (A, B, C), C one row (the fitted quantity), stable (every eigenvalue of A
    in the open left half plane, unstable ones flipped at each iteration) and
    C B = 0. Unscaling: A = s0 Â, B = B̂, C = s0 f0 Ĉ.
    """
    if n_poles % 2:
        raise ParameterError(f"vector_fit: n_poles = {n_poles} must be even")
    s0 = np.abs(s).max()
    f0 = np.median(np.abs(f))
    sh, fh = s / s0, f / f0
    w = np.ones(len(s)) if weight is None else np.asarray(weight, float) * f0
    # starting poles: log-spaced over the band and beyond (room for the 1/s² roll-off)
    beta = np.geomspace(np.abs(sh).min(), 2.0, n_poles // 2)
    poles = -beta / 100 + 1j * beta
    for _ in range(iterations):
        real, cplx = _split(poles)
        Phi = _basis(sh, real, cplx)
        Acols = w[:, None] * np.hstack([Phi, -fh[:, None] * Phi])
        Ar = np.vstack([Acols.real, Acols.imag])
        br = np.concatenate([(w * fh).real, (w * fh).imag])
        A, B = _realization(real, cplx)
        # Σ c = 0 on σf: since σ -> 1 at infinity, the fitted H then falls as 1/s²
        N = null_space(np.concatenate([B, np.zeros_like(B)])[None, :])
        AN = Ar @ N
        scale = np.linalg.norm(AN, axis=0)
        y, *_ = np.linalg.lstsq(AN / scale, br, rcond=None)
        ct = (N @ (y / scale))[Phi.shape[1]:]
        z = np.linalg.eigvals(A - np.outer(B, ct))
        z = np.where(z.real > 0, -z.real + 1j * z.imag, z)  # flip unstable poles
        z = np.where(np.abs(z.real) < 1e-8 * np.abs(z), -1e-8 * np.abs(z) + 1j * z.imag, z)
        poles = z
    real, cplx = _split(poles)
    Phi = _basis(sh, real, cplx)
    A, B = _realization(real, cplx)
    C = _residues(Phi, fh, w, B)
    return A * s0, B, C * s0 * f0


def _residues(Phi, f, w, B):
    """Least-squares residues x (real coefficients of the basis) with B·x = 0 (C B = 0)."""
    Ar = np.vstack([(w[:, None] * Phi).real, (w[:, None] * Phi).imag])
    br = np.concatenate([(w * f).real, (w * f).imag])
    N = null_space(B[None, :])
    AN = Ar @ N
    scale = np.linalg.norm(AN, axis=0)
    y, *_ = np.linalg.lstsq(AN / scale, br, rcond=None)
    return N @ (y / scale)


def ss_response(A, B, C, s: np.ndarray) -> np.ndarray:
    """C (sI − A)⁻¹ B for each s; C may have several rows -> (len(s), rows)."""
    C = np.atleast_2d(C)
    lam, V = np.linalg.eig(A)
    Bm = np.linalg.solve(V, B)
    Cm = C @ V
    return (Cm[None, :, :] * (Bm[None, None, :] / (s[:, None, None] - lam[None, None, :]))).sum(-1)


def passivity_grid(f_max_hz: float) -> np.ndarray:
    """Dense angular-frequency grid for the passivity check (0.1 Hz to 200 kHz or 30 f_max)."""
    return 2 * np.pi * np.geomspace(0.1, max(2e5, 30 * f_max_hz), 20000)


#: pole counts tried after the configured one when its fit is not passive, in this order
FIT_POLE_OFFSETS = (0, -2, 2, -4, 4, -6, 6)


def passive_fit(s, H, n_poles: int, iterations: int, band, f_max_hz: float, d: str, key: str):
    """Vector fit of H(s) (m/N) that is stable and passive (Re Y >= 0 on a dense grid).

    Vector fitting of 40-80 poles is ill-conditioned: a last-digit difference in
    the BLAS kernels of another processor can move one spurious out-of-band pole
    across the passivity limit (seen: 80 lateral poles non-passive at 12.7 Hz on
    one machine, passive on another, 78 and 82 passive on both). Passivity is
    checked, never enforced by perturbing the fit; when the configured order
    fails, the nearest even orders (:data:`FIT_POLE_OFFSETS`) are tried and the
    order used is returned (``n_poles_used``, reported in the summary). None
    passive: a one-line error naming the parameter.
    """
    wgt = 1 / np.abs(H)  # relative error
    tried = []
    for off in FIT_POLE_OFFSETS:
        npol = n_poles + off
        if npol < 2:
            continue
        A, B, C = vector_fit(s, H, npol, iterations, wgt)
        Cfull = np.vstack([C, C @ A])
        Hfit = ss_response(A, B, Cfull, s)
        err_db = 20 * np.log10(np.abs(Hfit[:, 0] / H))
        err_deg = np.degrees(np.angle(Hfit[:, 0] / H))
        grid = passivity_grid(f_max_hz)
        Hdense = ss_response(A, B, C, 1j * grid)[:, 0]
        min_re_y = float(np.min(-grid * Hdense.imag))
        tried.append(f"{npol}: {min_re_y:.2e}")
        if min_re_y >= -1e-9 * np.abs(s * H).max():
            return dict(A=A, B=B[:, None], C=Cfull, H_fit=Hfit[:, 0],
                        max_err_db=float(np.max(np.abs(err_db[band]))),
                        max_err_deg=float(np.max(np.abs(err_deg[band]))),
                        max_pole_real=float(np.max(np.linalg.eigvals(A).real)),
                        min_re_mobility=min_re_y, CB=float(C @ B), n_poles_used=npol)
    raise PipelineError(f"track: no passive {d} state-space fit near {key} = {n_poles} "
                        f"(min Re Y in m/(N s) per pole count: {'; '.join(tried)}); "
                        f"change {key}")


# ----------------------------------------------------------------------------- stage


def _section(solid, profile_path: Path, size_m: float | None = None):
    from geometry import rail

    from pipeline.track import section

    prm = rail.load(profile_path)
    pts, tri, reg, outline = rail.build_mesh(prm, size_m)
    whole = section.properties(pts, tri, solid.nu).as_dict()
    regions = {name: section.properties(pts, tri[reg == k], solid.nu).as_dict()
               for k, name in enumerate(rail.REGIONS)}
    return prm, (pts, tri, reg, outline), whole, regions


def compute(track_path: Path = TRACK, profile_path: Path | None = None,
            materials_path: Path = materials.MATERIALS, p_override: dict | None = None) -> dict:
    """Run the whole track computation (no files written); return arrays, scalars and timings."""
    with openblas_threads(1):
        return _compute(track_path, profile_path, materials_path, p_override)


def _compute(track_path, profile_path, materials_path, p_override) -> dict:
    from geometry import rail

    p = load(track_path)
    if p_override:
        p.update(p_override)
    solid = materials.solid("rail_steel", materials_path)
    timings = {}
    c0 = time.process_time()
    t0 = time.perf_counter()
    prm, mesh, whole, regions = _section(solid, profile_path or rail.PROFILE)
    timings["section_wall_s"] = time.perf_counter() - t0

    vert, lat, extra = rail_beams(whole, regions, mesh[3], solid, prm["height_m"])
    lat_whole = section_beam(whole, solid, "lateral")   # the bending-only lateral rail
    f = np.geomspace(p["frequency.f_min_hz"], p["frequency.f_max_hz"], p["frequency.count"])
    om = 2 * np.pi * f
    ne = p["model.elements_per_bay"]
    pos = {"midspan": ne // 2, "sleeper": 0,
           "contact": int(round(p["contact.position_in_bay"] * ne))}
    gv = np.array([1.0, 0.0])
    gl = lateral_contact_vector(lat)
    t0 = time.perf_counter()
    with Progress("track response", 3) as prog:
        cv = make_cell(_single_beam_parts(vert), p)
        Hv, dec_v, k_v, least_v = periodic_responses(cv, p, om, gv, ("vert",), pos)
        prog.update()
        t1 = time.perf_counter()
        cl = make_cell(_lateral_parts(lat), p)
        Hl, dec_l, k_l, least_l = periodic_responses(cl, p, om, gl, ("lat", "rot"), pos)
        t2 = time.perf_counter()
        prog.update()
        # bending only: one beam on the lateral seats, force and displacement at its axis
        cb = make_cell(_single_beam_parts(lat_whole, seat="lat"), p)
        Hb, dec_b, _, least_b = periodic_responses(cb, p, om, gv, ("lat",), pos)
        prog.update()
    timings["response_wall_s"] = time.perf_counter() - t0
    timings["response_lateral_wall_s"] = t2 - t1
    timings["response_lateral_bending_wall_s"] = time.perf_counter() - t2
    c1 = time.process_time()

    # length study: finite tracks of 2^(k+1)+1 bays with free ends against the infinite one
    band_l = (f >= p["fit.err_f_min_hz"]) & (f <= p["fit.err_f_max_hz"])
    length = {}
    for k in (5, 7, 9):
        dv = periodic_responses(cv, p, om, gv, ("vert",), pos, doublings=k, decay_cells=0)[0]
        dl = periodic_responses(cl, p, om, gl, ("lat", "rot"), pos, doublings=k, decay_cells=0)[0]
        bays = 2 ** (k + 1) + 1
        length[f"length_change_vertical_{bays}_bays_db"] = float(np.max(np.abs(
            20 * np.log10(np.abs(dv["contact"][band_l] / Hv["contact"][band_l])))))
        length[f"length_change_lateral_{bays}_bays_db"] = float(np.max(np.abs(
            20 * np.log10(np.abs(dl["contact"][band_l] / Hl["contact"][band_l])))))
    length["semi_infinite_doublings"] = int(max(k_v, k_l))

    c2 = time.process_time()
    t0 = time.perf_counter()
    fits = {}
    band = (f >= p["fit.err_f_min_hz"]) & (f <= p["fit.err_f_max_hz"])
    for d, H, key in (("vert", Hv["contact"], "fit.n_poles_vertical"),
                      ("lat", Hl["contact"], "fit.n_poles_lateral"),
                      ("lat_bending", Hb["contact"], "fit.n_poles_lateral_bending")):
        fits[d] = passive_fit(1j * om, H, p[key], p["fit.iterations"], band, f[-1], d, key)
    timings["fit_wall_s"] = time.perf_counter() - t0
    timings["track_total_wall_s"] = (timings["section_wall_s"] + timings["response_wall_s"]
                                     + timings["fit_wall_s"])
    # CPU time of the three timed parts (the length study between them excluded)
    timings["track_total_cpu_s"] = (c1 - c0) + (time.process_time() - c2)

    Ls = p["sleeper_spacing_m"]
    fpp_v = pinned_pinned_frequency(Ls, vert)
    fpp_l = pinned_pinned_frequency(Ls, lat_whole)

    def peak_ratio(H, f0):
        sel = (f > 0.5 * f0) & (f < 1.6 * f0)
        r = np.abs(H["midspan"][sel] / H["sleeper"][sel])
        return float(f[sel][np.argmax(r)])

    return dict(dofs={"vert": cv.K.shape[0], "lat": cl.K.shape[0], "lat_bending": cb.K.shape[0]},
                length=length, p=p, prm=prm, mesh=mesh, whole=whole, regions=regions,
                extra=extra, vert=vert, lat=lat, lat_whole=lat_whole, f=f, Hv=Hv, Hl=Hl, Hb=Hb,
                dec_v=dec_v, dec_l=dec_l, dec_b=dec_b, fits=fits,
                least_v=least_v, least_l=least_l, least_b=least_b,
                fpp_lb_track=peak_ratio(Hb, fpp_l),
                fpp_v=fpp_v, fpp_l=fpp_l, fpp_v_track=peak_ratio(Hv, fpp_v),
                fpp_l_track=peak_ratio(Hl, fpp_l), timings=timings, solid=solid)


DIRS = ("vert", "lat")
PUBLISHED = {  # EN 13674-1 60E1 (see geometry/rail_uic60.toml for the sources)
    "rail_area_m2": 76.70e-4,
    "rail_I_vertical_bending_m4": 3038.3e-8,
    "rail_I_lateral_bending_m4": 512.3e-8,
    "rail_mass_kg_per_m": 60.21,
}


def _interp_db(f, H, f0):
    return float(np.exp(np.interp(np.log(f0), np.log(f), np.log(np.abs(H)))))


def summary(r: dict) -> dict:
    """Flat SI headline numbers of the stage."""
    w, f = r["whole"], r["f"]
    out = {
        "rail_area_m2": w["area_m2"],
        "rail_I_vertical_bending_m4": w["I_vertical_bending_m4"],
        "rail_I_lateral_bending_m4": w["I_lateral_bending_m4"],
        "rail_J_torsion_m4": w["J_torsion_m4"],
        "rail_mass_kg_per_m": r["solid"].rho * w["area_m2"],
        "rail_centroid_height_m": w["centroid_z_m"],
        "rail_shear_centre_height_m": w["shear_centre_z_m"],
        "rail_warping_constant_m6": w["warping_constant_m6"],
        "rail_kappa_vertical": w["kappa_vertical"],
        "rail_kappa_lateral": w["kappa_lateral"],
        "f_pinned_pinned_vertical_hz": r["fpp_v"],
        "f_pinned_pinned_lateral_hz": r["fpp_l"],
        "f_pinned_pinned_vertical_track_model_hz": r["fpp_v_track"],
        "f_pinned_pinned_lateral_track_model_hz": r["fpp_l_track"],
        "receptance_vertical_1khz_m_per_n": _interp_db(f, r["Hv"]["contact"], 1000.0),
        "receptance_lateral_1khz_m_per_n": _interp_db(f, r["Hl"]["contact"], 1000.0),
        "decay_rate_vertical_1khz_db_per_m": float(np.interp(1000.0, f, r["dec_v"])),
        "decay_rate_lateral_1khz_db_per_m": float(np.interp(1000.0, f, r["dec_l"])),
        "fit_max_err_db": max(r["fits"][d]["max_err_db"] for d in ("vert", "lat")),
        "fit_max_err_deg": max(r["fits"][d]["max_err_deg"] for d in ("vert", "lat")),
        "fit_max_pole_real_part_1_per_s": max(r["fits"][d]["max_pole_real"] for d in DIRS),
        "fit_min_re_mobility_m_per_n_s": min(r["fits"][d]["min_re_mobility"] for d in DIRS),
        "fit_order_vertical": int(r["fits"]["vert"]["A"].shape[0]),
        "fit_order_lateral": int(r["fits"]["lat"]["A"].shape[0]),
        "contact_position_in_bay": r["p"]["contact.position_in_bay"],
    }
    for name in ("head", "web", "foot"):
        q = r["regions"][name]
        out[f"{name}_area_m2"] = q["area_m2"]
        out[f"{name}_centroid_height_m"] = q["centroid_z_m"]
        out[f"{name}_I_lateral_bending_m4"] = q["I_lateral_bending_m4"]
        out[f"{name}_I_vertical_bending_m4"] = q["I_vertical_bending_m4"]
        out[f"{name}_J_torsion_m4"] = q["J_torsion_m4"]
        out[f"{name}_kappa_lateral"] = q["kappa_lateral"]
    for k, v in PUBLISHED.items():
        out[k + "_published"] = v
    out.update(r["length"])
    out["lateral_multibeam_shear_centre_height_m"] = r["extra"]["multibeam_shear_centre_height_m"]
    out["lateral_multibeam_warping_constant_m6"] = r["extra"]["multibeam_warping_constant_m6"]
    out["lateral_multibeam_web_height_m"] = r["extra"]["web_height_m"]
    out["least_decay_vertical_min_db_per_m"] = float(np.min(r["least_v"]))
    out["least_decay_lateral_min_db_per_m"] = float(np.min(r["least_l"]))
    out["fit_max_pole_modulus_hz"] = max(float(np.abs(np.linalg.eigvals(r["fits"][d]["A"])).max())
                                         for d in DIRS) / (2 * np.pi)
    # the bending-only lateral rail (no head roll) next to the multiple-beam one
    fb = r["fits"]["lat_bending"]
    out.update({
        "fit_order_lateral_bending": int(fb["A"].shape[0]),
        "fit_max_err_db_lateral_bending": fb["max_err_db"],
        "fit_max_err_deg_lateral_bending": fb["max_err_deg"],
        "fit_min_re_mobility_lateral_bending_m_per_n_s": fb["min_re_mobility"],
        "f_pinned_pinned_lateral_bending_track_model_hz": r["fpp_lb_track"],
    })
    out["receptance_lateral_200hz_m_per_n"] = _interp_db(f, r["Hl"]["contact"], 200.0)
    for f0, tag in ((200.0, "200hz"), (1000.0, "1khz")):
        hb = _interp_db(f, r["Hb"]["contact"], f0)
        out[f"receptance_lateral_bending_{tag}_m_per_n"] = hb
        out[f"receptance_lateral_head_roll_over_bending_{tag}"] = \
            out[f"receptance_lateral_{tag}_m_per_n"] / hb
    out.update({k: float(v) for k, v in r["timings"].items()})
    return out


def main(track: Path = TRACK, profile: Path | None = None, out: Path = io.RESULTS / "track",
         figures: Path | None = io.RESULTS / "figures", bench: Path | None = None) -> dict:
    """Compute the track stage and write its results (nothing is written on bad input)."""
    from geometry import rail

    profile = Path(profile or rail.PROFILE)
    r = compute(track, profile)
    inputs = [track, profile, materials.MATERIALS]
    prov = io.provenance(inputs, {"track": r["p"], "profile": r["prm"]})
    f = r["f"]
    arrays = {"f_hz": f, "H_lat": r["Hl"]["contact"], "H_vert": r["Hv"]["contact"]}
    for d in ("lat", "vert", "lat_bending"):
        arrays[f"A_{d}"] = r["fits"][d]["A"]
        arrays[f"B_{d}"] = r["fits"][d]["B"]
        arrays[f"C_{d}"] = r["fits"][d]["C"]
    out = Path(out)
    io.write_npz(out / "statespace.npz", arrays, prov)
    rec = {"f_hz": f, "decay_vertical_db_per_m": r["dec_v"], "decay_lateral_db_per_m": r["dec_l"],
           "least_decay_vertical_db_per_m": r["least_v"],
           "least_decay_lateral_db_per_m": r["least_l"],
           "H_fit_vert": r["fits"]["vert"]["H_fit"], "H_fit_lat": r["fits"]["lat"]["H_fit"]}
    for name in ("midspan", "sleeper", "contact"):
        rec[f"H_vert_{name}"] = r["Hv"][name]
        rec[f"H_lat_{name}"] = r["Hl"][name]
    rec.update({f"H_lat_bending_{name}": r["Hb"][name]
                for name in ("midspan", "sleeper", "contact")})
    rec["H_fit_lat_bending"] = r["fits"]["lat_bending"]["H_fit"]
    rec["decay_lateral_bending_db_per_m"] = r["dec_b"]
    rec["least_decay_lateral_bending_db_per_m"] = r["least_b"]
    io.write_npz(out / "receptance.npz", rec, prov)
    summ = summary(r)
    io.write_json(out / "summary.json", summ, prov)
    if figures is not None:
        fig_section(r, Path(figures) / "fig01_rail_section.png")
        fig_mobility(r, Path(figures) / "fig11_track_mobility.png")
    if bench is not None:
        b = dict(r["timings"])
        b["frequencies"] = int(len(f))
        b["dofs_vertical"] = int(r["dofs"]["vert"])
        b["dofs_lateral"] = int(r["dofs"]["lat"])
        b["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        b.update(_bench_finite(r))
        io.write_json(Path(bench), b, prov)
    return summ


def _bench_finite(r: dict, n_freq: int = 20) -> dict:
    """Side by side: the finite banded model with absorbing ends vs the periodic solver.

    Lateral model, same parameters, ``n_freq`` frequencies; seconds per frequency
    and their ratio (one run, same machine load).
    """
    p, lat = r["p"], r["lat"]
    om = 2 * np.pi * np.geomspace(p["frequency.f_min_hz"], p["frequency.f_max_hz"], n_freq)
    with openblas_threads(1):
        t0 = time.perf_counter()
        chain = lateral_model(lat, p)
        responses(chain, p, om, lateral_contact_vector(lat), ("lat", "rot"), "bench finite")
        t_fin = (time.perf_counter() - t0) / n_freq
    t_per = r["timings"]["response_lateral_wall_s"] / len(r["f"])
    return {"finite_lateral_dofs": int(chain.K.shape[1]),
            "finite_lateral_s_per_frequency": t_fin,
            "periodic_lateral_s_per_frequency": t_per,
            "finite_over_periodic_time_ratio": t_fin / t_per}


# ----------------------------------------------------------------------------- figures

def fig_section(r: dict, path: Path) -> None:
    """Fig 1: the UIC60 section, its head/web/foot regions and main dimensions."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts, tri, reg, o = r["mesh"]
    prm = r["prm"]
    mm = 1e3
    fig, ax = plt.subplots(figsize=(5.2, 6.2))
    colors = ["#c44e52", "#8c8c8c", "#4c72b0"]
    for k, name in enumerate(("head", "web", "foot")):
        ax.tripcolor(pts[:, 0] * mm, pts[:, 1] * mm, tri[reg == k],
                     facecolors=np.ones((reg == k).sum()),
                     cmap=matplotlib.colors.ListedColormap([colors[k]]), edgecolors="w",
                     linewidth=0.08, alpha=0.85)
        ax.plot([], [], "s", color=colors[k], label=name)
    w = r["whole"]
    ax.plot(0, w["centroid_z_m"] * mm, "k+", ms=10,
            label=f"centroid ({w['centroid_z_m'] * mm:.1f} mm)")
    ax.plot(0, w["shear_centre_z_m"] * mm, "kx", ms=8,
            label=f"shear centre ({w['shear_centre_z_m'] * mm:.1f} mm)")
    H, bh = prm["height_m"], prm["head.width_m"]
    bf, tw = prm["foot.width_m"], prm["web_thickness_m"]

    def dim(x0, y0, x1, y1, text, off=(0, 0)):
        ax.annotate("", (x0, y0), (x1, y1), arrowprops=dict(arrowstyle="<->", lw=0.8))
        ax.text((x0 + x1) / 2 + off[0], (y0 + y1) / 2 + off[1], text, ha="center", va="center",
                fontsize=8, bbox=dict(fc="w", ec="none", pad=0.5))

    dim(-bh / 2 * mm, (H + 0.008) * mm, bh / 2 * mm, (H + 0.008) * mm, f"{bh * mm:.0f}")
    dim(-bf / 2 * mm, -0.010 * mm, bf / 2 * mm, -0.010 * mm, f"{bf * mm:.0f}")
    dim(0.085 * mm, 0, 0.085 * mm, H * mm, f"{H * mm:.0f}", off=(4, 0))
    zc = 0.5 * (o.z_head + o.z_foot)
    dim(-tw / 2 * mm, zc * mm, tw / 2 * mm, zc * mm, "", off=(0, 0))
    ax.text(tw / 2 * mm + 3, zc * mm, f"{tw * mm:.1f}", fontsize=8, va="center")
    for z in (o.z_head, o.z_foot):
        ax.axhline(z * mm, color="k", lw=0.4, ls=":")
    ax.text(-0.074 * mm, o.z_head * mm + 2, f"z = {o.z_head * mm:.1f}", fontsize=7)
    ax.text(-0.074 * mm, o.z_foot * mm + 2, f"z = {o.z_foot * mm:.1f}", fontsize=7)
    ax.set_aspect("equal")
    ax.set_xlim(-0.095 * mm, 0.1 * mm)
    ax.set_ylim(-0.02 * mm, 0.19 * mm)
    ax.set_xlabel("lateral y (mm)")
    ax.set_ylabel("height z above the foot (mm)")
    ax.set_title(f"UIC60 (60E1): A = {w['area_m2'] * 1e4:.2f} cm², "
                 f"I_y = {w['I_vertical_bending_m4'] * 1e8:.0f} cm⁴,\n"
                 f"I_z = {w['I_lateral_bending_m4'] * 1e8:.1f} cm⁴, "
                 f"J = {w['J_torsion_m4'] * 1e8:.0f} cm⁴ "
                 f"({len(tri)} triangles, P2)", fontsize=9)
    ax.legend(loc="center left", bbox_to_anchor=(0.0, 0.52), fontsize=7, frameon=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    with io.atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=200, bbox_inches="tight", format="png")
    plt.close(fig)


def fig_mobility(r: dict, path: Path) -> None:
    """Fig 11: track point mobility at mid-span and above a sleeper, fit, decay rates.

    The bending-only lateral rail's contact mobility is drawn as a thin dashed line
    next to the multiple-beam (head roll) one.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = r["f"]
    om = 2 * np.pi * f
    fig, axs = plt.subplots(3, 1, figsize=(6.4, 8.4), sharex=True,
                            gridspec_kw={"height_ratios": [3, 1.6, 1.6]})
    styles = {"vert": ("C0", "vertical"), "lat": ("C3", "lateral")}
    for d, H in (("vert", r["Hv"]), ("lat", r["Hl"])):
        c, lab = styles[d]
        for name, ls in (("midspan", "-"), ("sleeper", "--")):
            Y = 1j * om * H[name]
            where = "mid-span" if name == "midspan" else "above a sleeper"
            axs[0].loglog(f, np.abs(Y), ls, color=c, lw=1.2, label=f"{lab}, {where}")
            axs[1].semilogx(f, np.degrees(np.angle(Y)), ls, color=c, lw=1.0)
        Yf = 1j * om * r["fits"][d]["H_fit"]
        axs[0].loglog(f, np.abs(Yf), ":", color="k", lw=1.0,
                      label="state-space fit (contact)" if d == "vert" else None)
        axs[2].semilogx(f, r["dec_v" if d == "vert" else "dec_l"], color=c, label=lab)
    # the bending-only lateral rail (no head roll, no web): thin dashed, its own colour
    Yb = 1j * om * r["Hb"]["contact"]
    axs[0].loglog(f, np.abs(Yb), "--", color="C1", lw=0.7,
                  label="lateral, bending only (no head roll), contact")
    axs[1].semilogx(f, np.degrees(np.angle(Yb)), "--", color="C1", lw=0.7)
    for fpp, d in ((r["fpp_v_track"], "vert"), (r["fpp_l_track"], "lat")):
        axs[0].axvline(fpp, color=styles[d][0], lw=0.5, alpha=0.6)
    axs[0].set_ylabel("point mobility |Y| (m/(N s))")
    axs[0].legend(fontsize=7, ncol=2, frameon=False)
    axs[0].set_title("UIC60 track, L_s = 0.6 m (Table 4): point mobility at the railhead",
                     fontsize=9)
    axs[1].set_ylabel("phase of Y (°)")
    axs[1].set_ylim(-100, 100)
    axs[2].set_ylabel("decay rate (dB/m)")
    axs[2].set_yscale("log")
    axs[2].legend(fontsize=7, frameon=False)
    axs[2].set_xlabel("frequency (Hz)")
    axs[2].set_xlim(f[0], f[-1])
    for a in axs:
        a.grid(True, which="both", lw=0.3, alpha=0.5)
    path.parent.mkdir(parents=True, exist_ok=True)
    with io.atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=200, bbox_inches="tight", format="png")
    plt.close(fig)


def cli(argv: list[str] | None = None) -> None:
    """Command line: ``python -m pipeline.track.stage [--track ...] [--out ...]``."""
    ap = argparse.ArgumentParser(prog="python -m pipeline.track.stage",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--track", type=Path, default=TRACK, help="track parameters (TOML)")
    ap.add_argument("--profile", type=Path, default=None, help="rail profile (TOML)")
    ap.add_argument("--out", type=Path, default=io.RESULTS / "track", help="output folder")
    ap.add_argument("--figures", type=Path, default=io.RESULTS / "figures", help="figure folder")
    ap.add_argument("--no-figures", action="store_true", help="skip the figures")
    ap.add_argument("--bench", type=Path, default=None, help="also write timings here (JSON)")
    a = ap.parse_args(argv)
    s = main(a.track, a.profile, a.out, None if a.no_figures else a.figures, a.bench)
    print(json.dumps({k: s[k] for k in ("rail_area_m2", "f_pinned_pinned_vertical_hz",
                                         "f_pinned_pinned_lateral_hz", "fit_max_err_db",
                                         "track_total_wall_s")}, indent=1))


if __name__ == "__main__":
    raise SystemExit(run(cli))
