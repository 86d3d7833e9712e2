r"""The squeal model: wheel, track and contact as one linear system with a nonlinear contact.

Card
----
Frame 1-2-3 of :mod:`pipeline.core.contracts` (2 lateral toward the field side,
3 vertical down). Forces u = (u2, u3) are the *dynamic* contact forces the
wheel exerts on the rail, about the steady curving state of Table 1; the rail
receives +u, the wheel −u (contracts.py), so action and reaction are applied
with opposite signs.

**Wheel** (paper eq 1-3). Retained modes r (mass-normalised, f_min ≤ f_r ≤ f_max;
rigid-body modes of the free wheelset are dropped: their motion is set by the
vehicle suspension, not by the contact, and would drift under a constant force):

    q̈_r + 2 ζ_r ω_r q̇_r + ω_r² q_r = φ_r · f^w,      f^w = −u,      (eq 2 per mode)

ζ_r from eq 1 plus the optional added damping of a shunt scenario. Eq 1 prints
η, which reads either as a damping ratio or as a loss factor (ζ = η/2); the
default reads it as ζ (the reading eq 17's half-bandwidth formula implies),
``operating_point.wheel_damping = "loss_factor"`` switches to η/2. State
(eq 3) y^w = [q̇_1..q̇_n, q_1..q_n]; A^w = [[−2ZΩ, −Ω²], [I, 0]], B^w = [[Φ], [0]],
C^w = [Φᵀ, 0] (velocities), with Φ (n, 2) = ``phi_contact`` [direction 2,
direction 3] at the contact point y = x_c (an axial mode's rim rotation gives
vertical motion at x_c, which couples lateral and vertical). A shunted wheel's
coupled state space (pipeline.scenarios.coupled) can replace it.

**Track** (eq 4-5): the track stage's state spaces per direction d ∈ {lat, vert},
ẋ_d = A_d x_d + B_d u_d, [y_d, v_d] = C_d x_d (rail displacement, velocity).

**Contact** (eq 6-10, pipeline.squeal.contact): with Δv2 = v2^w − v2^r the relative
lateral velocity at the contact (wheel minus rail) and Δy3 = y3^w − y3^r
(penetration),

    γ = γ2 + Δv2 / V,                                      (Fig 4 loop)
    F3 = max(0, N + k_h Δy3)    (or nonlinear Hertz),      (eq 10: the contact can open)
    F2 = μ2(γ) F3,                                          (eq 6-9)
    u = (F2 − μ2(γ2) N,  F3 − N).

Linearised about the steady state (Δv2 = Δy3 = 0):
δu2 = μ2'(γ2) N/V · Δv2 + μ2(γ2) k_h Δy3, δu3 = k_h Δy3. With μ2' < 0 (the
falling friction of eq 8) the lateral force is a negative damper on the
relative lateral velocity; the vertical-lateral coupling (through Φ at x_c and
the μ2 k_h term) adds non-symmetric stiffness (mode coupling).

**Creep relaxation** (opt-in; default off = the paper's instantaneous law). In
rolling contact the creep force follows a change of creepage only after a rolled
distance of the order of the contact length (Knothe & Gross-Thebing, Vehicle
System Dynamics 15 (1986) 133-153). The simplest model with that property is a
first-order lag of the lateral force, τ dF2/dt + F2 = μ2(γ) F3, τ = L/V,
L = ℓ a (a the Hertz semi-axis along the rolling direction, ℓ the option's
value); the vertical force stays instantaneous. Linearised, the state is [x, u2]
with τ u̇2 = −u2 + J[0]·(Δv2, Δy3) (:func:`relaxed_matrix`).

Inputs: the retained modes, the track state spaces, the contact state
(pipeline.squeal.inputs builds them from files). Outputs: the assembled
matrices and the contact force law used by the integrator and the linear analysis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipeline.core.errors import ParameterError
from pipeline.squeal import contact as ct


@dataclass
class Wheel:
    """Retained wheel modes (SI) and, optionally, a replacement coupled state space.

    ``index`` maps the retained modes to rows of the modal file (``n_file`` modes).
    ``ss`` (optional): dict with real A (N, N), B (N, 2) (force on the wheel),
    C_disp, C_vel (2, N), A_qdd (n, N), B_qdd (n, 2) whose first 2n states are
    [q̇, q] of the retained modes (pipeline.scenarios.coupled).
    """

    f_hz: np.ndarray
    zeta: np.ndarray
    phi: np.ndarray
    labels: list[str]
    index: np.ndarray
    n_file: int
    ss: dict | None = None

    @property
    def n(self) -> int:
        """Number of retained modes."""
        return len(self.f_hz)

    @property
    def omega(self) -> np.ndarray:
        """Angular frequencies (rad/s)."""
        return 2 * np.pi * self.f_hz

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Eq 2-3: (A^w, B^w, C^w velocities, C^w displacements), state [q̇; q]."""
        if self.ss is not None:
            return self.ss["A"], self.ss["B"], self.ss["C_vel"], self.ss["C_disp"]
        n, w = self.n, self.omega
        A = np.zeros((2 * n, 2 * n))
        A[:n, :n] = -np.diag(2 * self.zeta * w)
        A[:n, n:] = -np.diag(w**2)
        A[n:, :n] = np.eye(n)
        B = np.vstack([self.phi, np.zeros((n, 2))])
        Cv = np.hstack([self.phi.T, np.zeros((2, n))])
        Cd = np.hstack([np.zeros((2, n)), self.phi.T])
        return A, B, Cv, Cd

    def qdd_map(self) -> tuple[np.ndarray, np.ndarray]:
        """(A_qdd (n, N), B_qdd (n, 2)): q̈ = A_qdd x + B_qdd f^w."""
        if self.ss is not None:
            return self.ss["A_qdd"], self.ss["B_qdd"]
        A = self.state_space()[0]
        return A[: self.n], self.phi


@dataclass
class Track:
    """Rail state spaces at the contact per direction (the track stage; contracts.py).

    ``A_lat`` (k, k), ``B_lat`` (k, 1), ``C_lat`` (2, k) rows [displacement,
    velocity]; the same for ``vert``. ``k = 0`` is a rigid rail.
    """

    A_lat: np.ndarray
    B_lat: np.ndarray
    C_lat: np.ndarray
    A_vert: np.ndarray
    B_vert: np.ndarray
    C_vert: np.ndarray

    @staticmethod
    def rigid() -> Track:
        """Return a rail that does not move."""
        z = np.zeros((0, 0))
        return Track(z, np.zeros((0, 1)), np.zeros((2, 0)), z, np.zeros((0, 1)), np.zeros((2, 0)))


@dataclass
class Model:
    """The coupled wheel-track-contact model."""

    wheel: Wheel
    track: Track
    contact: ct.ContactState
    vertical_law: str = "linear"

    @property
    def N(self) -> float:
        """Static normal force (N)."""
        return self.contact.N

    @property
    def k_h(self) -> float:
        """Linearised Hertz stiffness (N/m)."""
        return self.contact.hertz.k_h

    @property
    def F20(self) -> float:
        """Steady lateral force μ2(γ2) N (N)."""
        return self.contact.mu2_0 * self.contact.N


def mode_label(m: int, n: int, family: str) -> str:
    """Label ``m_n`` for axial modes, ``m_n_<family>`` otherwise."""
    return f"{m}_{n}" if family == "axial" else f"{m}_{n}_{family}"


@dataclass
class RealSystem:
    """x' = A x + B u (u: force on the rail), outputs Y = C x (rows, see OUT)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    n_w: int
    n_l: int


#: output rows: relative lateral velocity, relative vertical displacement,
#: wheel lateral/vertical velocity, rail lateral/vertical velocity at the contact
OUT = ("dv2", "dy3", "v2w", "v3w", "v2r", "v3r")


def real_system(model: Model) -> RealSystem:
    """Assemble wheel (−u) + rail lat (+u2) + rail vert (+u3) in the paper's real basis."""
    Aw, Bw, Cvw, Cdw = model.wheel.state_space()
    t = model.track
    nw, nl, nv = Aw.shape[0], t.A_lat.shape[0], t.A_vert.shape[0]
    N = nw + nl + nv
    A = np.zeros((N, N))
    A[:nw, :nw] = Aw
    A[nw : nw + nl, nw : nw + nl] = t.A_lat
    A[nw + nl :, nw + nl :] = t.A_vert
    B = np.zeros((N, 2))
    B[:nw] = -Bw
    B[nw : nw + nl, 0] = t.B_lat[:, 0]
    B[nw + nl :, 1] = t.B_vert[:, 0]
    C = np.zeros((6, N))
    C[0, :nw] = Cvw[0]
    C[0, nw : nw + nl] = -t.C_lat[1]
    C[1, :nw] = Cdw[1]
    C[1, nw + nl :] = -t.C_vert[0]
    C[2, :nw] = Cvw[0]
    C[3, :nw] = Cvw[1]
    C[4, nw : nw + nl] = t.C_lat[1]
    C[5, nw + nl :] = t.C_vert[1]
    return RealSystem(A, B, C, nw, nl)


def contact_jacobian(model: Model) -> np.ndarray:
    """d(u2, u3)/d(Δv2, Δy3) at the steady state (linearised eq 6-10)."""
    c = model.contact
    return np.array([[c.slope_0 * c.N / c.law.V, c.mu2_0 * model.k_h], [0.0, model.k_h]])


def contact_forces(model: Model, dv2: float, dy3: float) -> tuple[float, float]:
    """Dynamic contact forces (u2, u3) (N) from Δv2 (m/s), Δy3 (m) (eq 6-10)."""
    c, law = model.contact, model.contact.law
    if model.vertical_law == "linear":
        F3 = max(0.0, c.N + model.k_h * dy3)
    else:
        s = 1.0 + dy3 / (1.5 * c.N / model.k_h)
        F3 = c.N * s**1.5 if s > 0 else 0.0
    mu2 = ct.mu2_scalar(c.gamma0 + dv2 / law.V, law.V, law.mu_stat, law.K, law.c1, law.c2)[0]
    return mu2 * F3 - model.F20, F3 - c.N


def relaxed_matrix(model: Model, tau_s: float) -> np.ndarray:
    """System matrix of [x, u2] with the lateral force lagged: τ u̇2 = −u2 + J[0]·(Δv2, Δy3)."""
    rs = real_system(model)
    J = contact_jacobian(model)
    n = rs.A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = rs.A + np.outer(rs.B[:, 1], J[1] @ rs.C[:2])
    M[:n, n] = rs.B[:, 0]
    M[n, :n] = (J[0] @ rs.C[:2]) / tau_s
    M[n, n] = -1.0 / tau_s
    return M


def relaxation_time(model: Model, length_over_a: float) -> float:
    """Creep relaxation time τ = L/V (s), L = ``length_over_a`` · a (Hertz semi-axis, rolling)."""
    if not (math.isfinite(length_over_a) and length_over_a >= 0):
        raise ParameterError(f"creep relaxation length L/a = {length_over_a} must be a number >= 0")
    return length_over_a * model.contact.hertz.a / model.contact.law.V
