r"""Transient curve squeal: wheel + track + nonlinear contact, the loop of paper Fig 4.

Physics card
------------
Frame 1-2-3 of :mod:`pipeline.core.contracts` (2 lateral toward the field side,
3 vertical down). Forces u = (u2, u3) are the *dynamic* contact forces the
wheel exerts on the rail, about the steady curving state of Table 1; the rail
receives +u, the wheel −u (contracts.py), so action and reaction are applied
with opposite signs.

**Wheel** (eq 1-3). Retained modes r (mass-normalised, f_min ≤ f_r ≤ f_max;
rigid-body modes of the free wheelset are dropped: their motion is set by the
vehicle suspension, not by the contact, and would drift under a constant force;
production f_min = 150 Hz also drops the free wheelset's (1,0)/axle-bending modes,
see "Sensitivity" below):

    q̈_r + 2 ζ_r ω_r q̇_r + ω_r² q_r = φ_r · f^w,      f^w = −u,      (eq 2 per mode)

ζ_r from eq 1 (η read as ζ, DESIGN.md §4) plus the optional added damping of a
shunt scenario. State (eq 3) y^w = [q̇_1..q̇_n, q_1..q_n]; A^w = [[−2ZΩ, −Ω²],
[I, 0]], B^w = [[Φ], [0]], C^w = [Φᵀ, 0] (velocities), with Φ (n, 2) =
``phi_contact`` [direction 2, direction 3] at the contact point y = x_c (the
contact offset x_c enters here: an axial mode's rim rotation gives vertical
motion at x_c, which couples lateral and vertical). A shunted wheel's coupled
state space (pipeline.scenarios.coupled) can replace it.

**Track** (eq 4-5): engineer C's state spaces per direction d ∈ {lat, vert},
ẋ_d = A_d x_d + B_d u_d, [y_d, v_d] = C_d x_d (rail displacement, velocity).

**Contact** (eq 6-10, pipeline.squeal.contact): with Δv2 = v2^w − v2^r the relative
lateral velocity at the contact (wheel minus rail; positive when the wheel
slides toward +2 faster than the rail) and Δy3 = y3^w − y3^r (penetration),

    γ = γ2 + Δv2 / V,                                      (Fig 4 loop)
    F3 = max(0, N + k_h Δy3)    (or nonlinear Hertz),      (eq 10)
    F2 = μ2(γ) F3,                                          (eq 6-9)
    u = (F2 − μ2(γ2) N,  F3 − N).

Linear stability about the steady state (Δv2 = Δy3 = 0):
δu2 = μ2'(γ2) N/V · Δv2 + μ2(γ2) k_h Δy3, δu3 = k_h Δy3. With μ2' < 0 (the
falling friction of eq 8) the lateral force is a negative damper on the
relative lateral velocity; the vertical-lateral coupling (through Φ at x_c and
the μ2 k_h term) adds non-symmetric stiffness (mode coupling).

**Time integration (production)**. Each linear subsystem is diagonalised
(complex modal form z' = λ z + b u, outputs Re(c z); wheel modes analytically,
z_r with q_r = 2 Re z_r, q̇_r = 2 Re λ_r z_r). Over a step h the force is taken
piecewise linear (first-order hold), which is integrated exactly:

    z_{k+1} = e^{λh} z_k + b [Γ0 u_k + Γ1 (u_{k+1} − u_k)],
    Γ0 = (e^{λh} − 1)/λ,   Γ1 = (e^{λh} − 1 − λh)/(λ² h).

u_{k+1} = g(outputs(z_{k+1})) is a 2 × 2 nonlinear equation solved by Newton
each step (implicit in the contact, so the stiff adhesion branch of eq 7, slope
K N/V ≈ 6 × 10⁵ N s/m, is stable). The linear dynamics are exact for any h; h
only has to resolve the contact force's variation: h = 1/(store_rate · s), with
s the smallest integer giving at least ``points_per_period`` steps per period of
the highest retained mode (10 kHz, 20 points: h = 1/204800 s ≈ 4.9 µs). Second
order in h (trapezoidal-like force quadrature). Compiled with numba.

**Initial disturbance**: a lateral impulse I (N s) on the wheel at the contact
at t = 0 (a tap on the tread): q̇_r(0+) = φ_r2 I, q(0) = 0, rail at rest.

**Independent check** (issue #5 item 4): the eigenvalues of the system linearised
about the steady state (:func:`stability`) against the transient's early growth.
Transient rates come from the modal filter η_j(t) = w_j · x(t) (w_j the left
eigenvector), fitted over the first quarter of the linear phase (|Δv2| < 1 % of
γ2 V); a band-passed envelope of the dominant wheel coordinate is kept as a
diagnostic only (``linear.json``), because with growth times of ~1 ms and mode
spacings of ~100 Hz the eigenvalues cannot be separated by filtering.

**Reading Table 1.** Eq 7-9 with μ_stat = 0.398 give at Table 1's state
Γ2 ≈ 2.76 (just below saturation), μ2 ≈ 0.368, dμ2/dγ ≈ −8.3 and dμ0/dγ ≈ −9.5
(the fully saturated slope); the initial creep slope is K ≈ 172. Table 1's
"dμ2/dλ2 = 11.7" is positive and matches none of these; read as the magnitude
of the falling slope it is 20-40 % above ours. It is reported beside ours
(``friction_slope_table1``) and not used. The sign of γ2 is taken as printed,
in the frame of contracts.py; it enters the linearisation only through the
coupling term μ2(γ2) k_h φ2 φ3 (the sign of the lateral force change with the
penetration), so flipping it is the same as flipping x_c.

**Creep relaxation** (opt-in, ``--relaxation-length-a``; default off = the
paper's instantaneous law of eq 6-9, the same arithmetic as before the option). In
rolling contact the creep force does not follow the creepage instantly: after a
change of creepage the traction builds up over a rolled distance of the order of
the contact length (Kalker's transient rolling theory; Knothe & Gross-Thebing,
"Derivation of frequency dependent creep coefficients based on an elastic
half-space model", Vehicle System Dynamics 15 (1986) 133-153, whose creep
coefficients vary with the reduced frequency ωa/V). The simplest model with that
property, and the one D2's linear diagnostic used, is a first-order lag of the
lateral force with time constant τ = L/V, L the relaxation length:

    τ dF2/dt + F2 = μ2(γ) F3,      τ = L/V,   L = ℓ a          (one extra state)

with a the Hertz semi-axis along the rolling direction and ℓ = L/a the option's
value (swept 0.25, 1, 2, 4; no single value is asserted here). Caveat: L ~ a is
the small-creepage (mostly sticking) result; at Table 1's state the contact is
nearly saturated (Γ2 ≈ 2.76 of 3, eq 7: μ2/μ0 ≈ 0.9995), i.e. almost all in slip,
where the traction follows the friction bound μ0(sliding velocity) locally without
memory, so the applicable lag is expected to be well below a, and a lag of the
whole force (including its falling-friction part) overstates the relaxation. The
vertical force stays instantaneous (eq 10: a Hertz spring). In dynamic variables u2 = F2 − μ2(γ2) N,
τ u̇2 + u2 = g2(Δv2, Δy3) with g2 = μ2(γ) F3 − μ2(γ2) N. Integrated exactly for g2
piecewise linear over a step (first-order hold, as the modal states), λ = −1/τ:

    u2_{k+1} = e^{−h/τ} u2_k + [(Γ0 − Γ1) g2_k + Γ1 g2_{k+1}] / τ,

and g2_{k+1} = g2(y(u_{k+1})) makes it the first row of the implicit 2 × 2 Newton
system (``_loop``; the second row is unchanged). τ → 0 gives
u2_{k+1} = g2_{k+1} + O(τ/h) (test: error ∝ τ). The relaxed force starts at its
steady value (u2 = 0). Linearisation (:func:`stability` with ``tau_s``,
:func:`relaxed_matrix`): state [x, u2], τ u̇2 = −u2 + J[0]·(Δv2, Δy3); for the
rail alone the criterion |c| Re Y_rail > 1 becomes |c| Re[Y_rail/(1 + iωτ)] > 1
(:func:`rail_friction_eigenvalues` with ``tau_s``).

Measured (real case, f_min = 150 Hz, ``make squeal-sensitivity``, variants
``fmin150_relax_L*a``, 2.5 s runs, limit cycle = second half; a = 5.41 mm,
V = 12.25 m/s, τ = 0.11, 0.44, 0.88, 1.77 ms). Linear: the rail-alone roots
shrink to one (187 Hz, σ 392 s⁻¹ at L = a/4; 151 Hz, 210 s⁻¹ at a; 139 Hz, 48 s⁻¹
at 2a; none at 4a); the fastest coupled root is rail-led at every L < 4a (205, 158,
141 Hz; σ 742, 304, 103 s⁻¹), nothing is unstable at 4a (the impulse decays).
The relaxed transient's modal-filter growth rates match these eigenvalues within
0.1 %. Limit cycle: at L = a/4, a and 2a the wheel's (0,0) mode (≈ 220 Hz, 87-97 %
of the wheel's modal energy) takes over from the rail-led start after ~0.5-1 s
(it is not among the fastest linear roots: a nonlinear selection), with
wheel/rail lateral r.m.s. 0.98, 0.97, 0.73 (0.037, 0.024, 0.0043 m/s at the wheel);
instantaneous law: (0,1) at 335 Hz, wheel/rail 0.39 over the same 2.5 s. Rigid
rail + L = 2a: (0,0) at 221 Hz, saturating only at ≈ 2 s (σ ≈ 14 s⁻¹).

**Sensitivity** (``sensitivity`` command, ``make squeal-sensitivity``,
``results/squeal/sensitivity.json``, Fig 14c). Why the baseline does not squeal
like the paper's: the friction law at Table 1's state is a negative damper
c = N μ2'(γ2)/V ≈ −28.5 kN s/m acting on the *relative* velocity, so the rail
under a wheel held still obeys 1 + c Y_rail(ω) = 0. C's lateral point mobility
has |c| Re Y_rail > 1 in 140-250 Hz, 370-510 Hz, near 840 Hz and 2.1-2.2 kHz
(up to 5.5 at 840 Hz with η_rail = 0; the bands stay with η_rail = 0.01-0.02), and
:func:`rail_friction_eigenvalues` finds the rail alone unstable at ≈ 230 Hz
(σ ≈ 450 s⁻¹) and ≈ 2.13 kHz (σ ≈ 600 s⁻¹), whatever the wheel does. Coupled
wheel-rail roots (σ ≈ 1300-1700 s⁻¹ at 70-260 Hz) grow ten times faster than
the wheel's own (m,0) roots (σ ≈ 100-170 s⁻¹ on a rigid rail), and the limit
cycle keeps the rail moving as much as or more than the wheel. Measured
(0.5 s runs): all modes → 74 Hz, wheel energy led by (0,0)/(1,0), rail/wheel
lateral r.m.s. ≈ 1.1; f_min = 150 Hz → 335 Hz, led by (0,1) (85 % of the wheel's
modal energy), rail/wheel ≈ 2.6; rail loss factor 0.01-0.02: wheel r.m.s. within 3 %, rail
within 10 %, same frequencies (it removes only the 6.7 kHz rail root); nonlinear
Hertz: no change (F3 stays within 4 % of N); φ3 = 0: no change with
f_min = 150 Hz (129 Hz, (1,0), with all modes); γ2 reversed (with
f_min = 150 Hz): 353 Hz led by (2,0), rail/wheel ≈ 1.7; only a rigid rail
gives a wheel-only (2,0) squeal (358 Hz).
Creep relaxation (above) is the one variant that moves the limit cycle to a mode
the paper names ((0,0)), with the wheel moving about as much as the rail.
The production choice f_min = 150 Hz rests on the validity of the free-free
modal model below it (params/curving.toml), not on these outcomes.

**Outputs** (``results/squeal/<scenario>/``): ``response.npz`` per contracts.py
(``t_s``, ``q``, ``qdot``, ``qddot`` (k, n_file) in the modal file's order, zero
columns for modes not retained, ``retained`` mask; ``v_wheel``, ``v_rail``
[2, 3] (m/s); ``F`` = [F2, F3] total contact forces (N)), stored at
``store_rate_hz`` (25.6 kHz); ``summary.json`` (flat, SI); ``linear.json`` (the
eigenvalue analysis). The baseline also writes ``results/squeal/summary.json``
and Figs 13, 14a.
"""

from __future__ import annotations

import argparse
import math
import re
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numba
import numpy as np

from pipeline.core import paths
from pipeline.squeal import contact as ct
from pipeline.core import materials
from pipeline.squeal import operating_point as opmod
from pipeline.core.cli import run
from pipeline.core.errors import ParameterError, PipelineError, ResultError
from pipeline.core.io import provenance, read_json, read_npz, write_json, write_npz, write_summary
from pipeline.core.params import Spec, flatten, load, read_toml
from pipeline.core.progress import Progress

PARAMS = paths.PARAMS / "curving.toml"

SCHEMA = {
    "curving.normal_force_N": Spec("N", 1.0, 1e6, "static normal force N, Table 1"),
    "curving.lateral_creepage": Spec(
        "-", ct.GAMMA_RANGE[0], ct.GAMMA_RANGE[1], "steady lateral creepage gamma_2, Table 1"
    ),
    "curving.mu_stat": Spec("-", 0.01, 2.0, "static friction coefficient, Table 1"),
    "curving.friction_slope_table1": Spec("-", None, None, "Table 1 slope, reported only"),
    "curving.speed_m_s": Spec("m/s", 0.1, 150.0, "train speed V, paper section 3"),
    "curving.curve_radius_m": Spec("m", 10.0, 1e5, "curve radius, paper section 3"),
    "contact.wheel_transverse_curvature_per_m": Spec(
        "1/m", -3.0, 100.0, "transverse curvature of the tread"
    ),
    "contact.rail_crown_radius_m": Spec("m", 0.005, 10.0, "rail head crown radius"),
    "contact.rail_longitudinal_curvature_per_m": Spec(
        "1/m", 0.0, 1.0, "rail curvature in the rolling plane"
    ),
    "contact.friction_c1_m_s": Spec("m/s", 1e-4, 100.0, "eq 8 constant"),
    "contact.friction_c2_m_s": Spec("m/s", 1e-4, 1000.0, "eq 8 constant"),
    "contact.vertical_law": Spec("-", doc="linear | hertz", kind=str),
    "simulation.t_end_s": Spec("s", 1e-4, 10.0, "end of the transient"),
    "simulation.f_max_hz": Spec("Hz", 10.0, 50e3, "highest retained wheel mode"),
    "simulation.f_min_hz": Spec(
        "Hz", 0.0, 5e3, "lowest retained wheel mode (sensitivity)", required=False, default=0.0
    ),
    "simulation.points_per_period": Spec("-", 10.0, 1000.0, "steps per period of f_max"),
    "simulation.store_rate_hz": Spec("Hz", 1e3, 1e6, "stored sample rate"),
    "simulation.impulse_lat_Ns": Spec("N s", 1e-15, 1.0, "initial lateral impulse on the wheel"),
    **opmod.SCHEMA,
}
#: a time step must give at least this many steps per period of the highest mode
MIN_POINTS_PER_PERIOD = 10.0


class DivergenceError(PipelineError):
    """The transient left the physical range (non-finite or runaway state)."""


def load_params(path: str | Path = PARAMS, case: str | Path | None = None) -> dict:
    """Read and validate ``params/curving.toml`` (one-line ``ParameterError`` on bad input).

    ``case``: an operating case file whose ``[operating_point]`` keys replace the
    curving file's (pipeline.squeal.operating_point.overlay), e.g. params/paper_case.toml.
    """
    p = load(path, SCHEMA)
    if case is not None:
        p = opmod.overlay(p, case)
    if p["contact.vertical_law"] not in ("linear", "hertz"):
        raise ParameterError(
            f"{path}: contact.vertical_law = {p['contact.vertical_law']!r} "
            "must be 'linear' or 'hertz'"
        )
    opmod.from_params(p, str(path))  # the choices; a prescribed slope is checked
    return p  # against the law when the contact is built (with_contact_point), before any write


#: the wheel's radius at the contact point, from the modal file (never a parameter here)
RADIUS_KEY = "contact.rolling_radius_m"


def with_contact_point(p: dict, modes: dict, source: str = "the modal file") -> dict:
    """Parameters ``p`` with the contact point's rolling radius of the modal file.

    The wheel geometry (geometry/wheel.toml: rolling radius r0, conicity, contact
    position x_c of Table 1) has one home; the modal stage writes the contact
    point it used, ``contact_ry`` = (r_c, y_c) with r_c = r0 − conicity·x_c
    (contracts.py), and the Hertz contact takes its rolling-plane radius from
    there, so a wheel edit reaches the contact with the mode shapes at x_c.
    Checks that a prescribed slope is reachable by eq 7-9 at this state.
    """
    try:
        r_c = float(np.asarray(modes["contact_ry"], float)[0])
    except (KeyError, IndexError, TypeError, ValueError) as exc:
        raise ResultError(f"{source}: no contact point (contact_ry, contracts.py)") from exc
    out = {**p, RADIUS_KEY: r_c}
    op = opmod.from_params(out)
    if op.friction_slope == "prescribed":  # reachable by the law at this state?
        opmod.apply(as_printed_contact(out), op)
    return out


def operating_point(p: dict) -> opmod.OperatingPoint:
    """Return the operating point of loaded parameters (pipeline.squeal.operating_point)."""
    return opmod.from_params(p)


def contact_from_params(p: dict, wheel=None, rail=None) -> ct.ContactState:
    """Return the contact state at the operating point (Table 1, eq 6-9, ``[operating_point]``)."""
    return opmod.apply(as_printed_contact(p, wheel, rail), operating_point(p))


def as_printed_contact(p: dict, wheel=None, rail=None) -> ct.ContactState:
    """Return the contact state of Table 1 with the steels of Tables 2, 3 (materials.toml).

    Eq 7-9 as printed: Kalker's creep coefficient without reduction.
    """
    if RADIUS_KEY not in p:
        raise ParameterError(
            "the contact's rolling radius comes from the modal file's contact point: "
            "pass the parameters through squeal.with_contact_point"
        )
    wheel = wheel or materials.solid("wheel_steel")
    rail = rail or materials.solid("rail_steel")
    return ct.contact_state(
        N=p["curving.normal_force_N"],
        V=p["curving.speed_m_s"],
        gamma0=p["curving.lateral_creepage"],
        mu_stat=p["curving.mu_stat"],
        rolling_radius=p[RADIUS_KEY],
        wheel_transverse_curvature=p["contact.wheel_transverse_curvature_per_m"],
        rail_crown_radius=p["contact.rail_crown_radius_m"],
        rail_longitudinal_curvature=p["contact.rail_longitudinal_curvature_per_m"],
        wheel=wheel,
        rail=rail,
        c1=p["contact.friction_c1_m_s"],
        c2=p["contact.friction_c2_m_s"],
    )


# --- subsystems ------------------------------------------------------------------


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
    """Rail state spaces at the contact per direction (engineer C; contracts.py).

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


def parse_added_damping(tree: dict, case: int | None = None) -> dict[str, float]:
    """Return the added modal damping per mode label of a scenario file (JSON/TOML tree).

    Accepted keys: ``zeta_added_<m>_<n>`` (pipeline.scenarios.resolve resolved files),
    ``zeta_added_case<k>_<m>_<n>`` (engineer B's summary, with ``case = k``), or
    plain ``<m>_<n>`` / ``<m>_<n>_<family>``. Other keys are ignored only when
    they do not look like damping keys.
    """
    flat = flatten(tree)
    out: dict[str, float] = {}
    pat_case = re.compile(r"^zeta_added_case(\d+)_(\d+)_(\d+)$")
    pat = re.compile(r"^(?:zeta_added_)?(\d+)_(\d+)(?:_([a-z]+))?$")
    for key, v in flat.items():
        mc = pat_case.match(key)
        if mc:
            if case is not None and int(mc.group(1)) == case:
                label = f"{mc.group(2)}_{mc.group(3)}"
            else:
                continue
        else:
            mp = pat.match(key)
            if not mp or mc:
                continue
            label = f"{mp.group(1)}_{mp.group(2)}" + (f"_{mp.group(3)}" if mp.group(3) else "")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v < 1:
            raise ParameterError(f"added damping {key} = {v!r} must be a number in [0, 1)")
        out[label] = out.get(label, 0.0) + float(v)
    if case is not None and not out:
        raise ParameterError(f"added damping: no key zeta_added_case{case}_<m>_<n> found")
    return out


def load_wheel(
    modes: dict,
    f_max_hz: float,
    added: dict[str, float] | None = None,
    ss: dict | None = None,
    f_min_hz: float = 0.0,
    eq1_factor: float = 1.0,
) -> Wheel:
    """Retained modes of a modes.npz dict (contracts.py), with optional added damping.

    ``eq1_factor`` multiplies the file's eq 1 damping (1: η read as ζ; 0.5: η a loss
    factor, pipeline.squeal.operating_point); a coupled state space ``ss`` carries its own.
    """
    f = np.asarray(modes["f_hz"], float)
    fam = np.asarray(modes["family"]).astype(str)
    m_nd, n_nc = np.asarray(modes["m_nd"]), np.asarray(modes["n_nc"])
    phi_all = np.asarray(modes["phi_contact"], float)
    # modes the contact cannot excite (zero amplitude at the contact: the sin twins of
    # contracts.py) stay exactly at rest; dropping them is exact and saves time
    if ss is not None and eq1_factor != 1.0:
        raise ParameterError(
            "operating_point.wheel_damping = 'loss_factor' cannot be applied to a coupled "
            "wheel state space (pipeline.scenarios.coupled builds eq 1's damping into it as zeta)"
        )
    coupled = np.abs(phi_all).max(axis=1) > 1e-9 * np.abs(phi_all).max()
    keep = (f <= f_max_hz) & (f >= f_min_hz) & (fam != "rigid") & (f > 1.0) & coupled
    if ss is not None:
        keep = np.ones(len(f), bool) if ss.get("index") is None else np.zeros(len(f), bool)
        if ss.get("index") is not None:
            keep[np.asarray(ss["index"])] = True
        if f_min_hz > 0 and ss.get("index") is None:
            # the same modal truncation as the bare wheel's: the states [q̇_r, q_r] of the
            # modes below f_min leave the coupled state space with their coupling rows
            keep &= f >= f_min_hz
            ss = truncate_ss(ss, keep)
    idx = np.flatnonzero(keep)
    if idx.size == 0:
        raise ResultError(f"no wheel mode below f_max = {f_max_hz} Hz")
    zeta = eq1_factor * np.asarray(modes["zeta"], float)[idx]
    labels = [mode_label(int(m_nd[i]), int(n_nc[i]), fam[i]) for i in idx]
    for lab, z in (added or {}).items():
        hit = [j for j, L in enumerate(labels) if L == lab]
        if not hit:
            raise ParameterError(
                f"added damping names mode {lab}, which is not among the "
                f"retained modes (f <= {f_max_hz} Hz)"
            )
        zeta[hit] += z
    if np.any(zeta >= 1) or np.any(zeta < 0):
        raise ParameterError("modal damping ratio outside [0, 1)")
    phi = np.asarray(modes["phi_contact"], float)[idx]
    return Wheel(f_hz=f[idx], zeta=zeta, phi=phi, labels=labels, index=idx, n_file=len(f), ss=ss)


def truncate_ss(ss: dict, keep: np.ndarray) -> dict:
    """Drop the modes ``~keep`` from a coupled wheel state space (first 2n states [q̇, q]).

    Removes the states q̇_r, q_r of each dropped mode r (rows and columns of A, rows
    of B, columns of C_disp, C_vel, A_qdd, rows of A_qdd, B_qdd): exactly what
    dropping the mode from the bare wheel does, including its piezo coupling terms.
    Returns a new dict with ``index`` = the kept modes.
    """
    keep = np.asarray(keep, bool)
    n, N = len(keep), ss["A"].shape[0]
    k = np.flatnonzero(keep)
    st = np.concatenate([k, n + k, np.arange(2 * n, N)])
    out = {
        "A": ss["A"][np.ix_(st, st)],
        "B": ss["B"][st],
        "C_disp": ss["C_disp"][:, st],
        "C_vel": ss["C_vel"][:, st],
        "A_qdd": ss["A_qdd"][np.ix_(k, st)],
        "B_qdd": ss["B_qdd"][k],
        "index": k,
    }
    return out


#: lateral arrays of ``statespace.npz`` per rail model (pipeline.squeal.operating_point)
RAIL_ARRAYS = {"head_roll": "lat", "bending_only": "lat_bending"}


def load_track(arrays: dict, rail_model: str = "head_roll") -> Track:
    """Track from ``results/track/statespace.npz`` arrays (contracts.py).

    ``rail_model`` picks the lateral rail (pipeline.squeal.operating_point): ``head_roll``
    (``A_lat``...), ``bending_only`` (``A_lat_bending``...) or ``rigid`` (no lateral
    rail states); the vertical rail is the same in all three.
    """
    if rail_model not in opmod.RAIL_MODELS:
        raise ParameterError(f"rail model {rail_model!r} must be one of {opmod.RAIL_MODELS}")
    try:
        vert = [np.atleast_2d(np.asarray(arrays[k], float)) for k in ("A_vert", "B_vert", "C_vert")]
        if rail_model == "rigid":
            lat = [np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((2, 0))]
        else:
            d = RAIL_ARRAYS[rail_model]
            lat = [np.atleast_2d(np.asarray(arrays[f"{k}_{d}"], float)) for k in "ABC"]
        t = Track(*lat, *vert)
    except KeyError as exc:
        raise ResultError(f"track state space ({rail_model} rail): missing array {exc}") from exc
    for d in ("lat", "vert"):
        A, B, C = getattr(t, f"A_{d}"), getattr(t, f"B_{d}"), getattr(t, f"C_{d}")
        k = A.shape[0]
        if A.shape != (k, k) or B.shape != (k, 1) or C.shape != (2, k):
            raise ResultError(
                f"track state space {d}: shapes A {A.shape}, B {B.shape}, C {C.shape}"
            )
        if k and np.max(np.linalg.eigvals(A).real) >= 0:
            raise ResultError(f"track state space {d} is not asymptotically stable")
    return t


# --- the real (paper-basis) coupled system ---------------------------------------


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


# --- linear stability (independent check) ----------------------------------------


def stability(model: Model, tau_s: float = 0.0) -> list[dict]:
    """Complex eigenvalues of the system linearised about the steady curving state.

    Returns one entry per oscillatory eigenvalue (Im λ > 0) and per real one,
    sorted by decreasing growth rate: ``sigma_per_s`` (Re λ), ``f_hz`` (Im λ/2π),
    ``zeta`` (−Re λ/|λ|), ``mode`` (label of the wheel mode with the largest
    share of the eigenvector's modal energy ω²|q|² + |q̇|²), ``share``.
    With ``tau_s`` > 0 the lateral force is relaxed (τ u̇2 = −u2 + J[0]·(Δv2, Δy3),
    module card) and u2 is the last state (the left vectors ``_left`` then act on
    [x, u2]).
    """
    rs = real_system(model)
    if tau_s > 0:
        Acl = relaxed_matrix(model, tau_s)
    else:
        Acl = rs.A + rs.B @ contact_jacobian(model) @ rs.C[:2]
    lam, V = np.linalg.eig(Acl)
    Vinv = np.linalg.inv(V)
    n = model.wheel.n
    w = model.wheel.omega
    out = []
    for j in np.argsort(-lam.real):
        L = lam[j]
        if L.imag < 0:
            continue
        v = V[:, j]
        e = np.abs(v[:n]) ** 2 + (w * np.abs(v[n : 2 * n])) ** 2
        r = int(np.argmax(e))
        out.append(
            {
                "sigma_per_s": float(L.real),
                "f_hz": float(L.imag / (2 * np.pi)),
                "zeta": float(-L.real / abs(L)) if abs(L) > 0 else 0.0,
                "mode": model.wheel.labels[r],
                "mode_index": r,
                "share": float(e[r] / e.sum()) if e.sum() > 0 else 0.0,
                "_left": Vinv[j],
            }
        )
    return out


# --- diagonal (complex modal) forms ---------------------------------------------


@dataclass
class Diag:
    """z' = lam z + Bz u (u: force on the rail), outputs Re(Cz z) (rows OUT)."""

    lam: np.ndarray
    Bz: np.ndarray
    Cz: np.ndarray
    n_wz: int  # number of wheel states (first in z)
    to_real: list = field(default_factory=list)  # per block: (slice_z, slice_x, T, P)
    Wq: np.ndarray | None = None  # (n, n_wz): q = Re(Wq z_w)
    Wqd: np.ndarray | None = None
    Wqdd: np.ndarray | None = None
    Bqdd: np.ndarray | None = None  # q̈ = Re(Wqdd z_w) + Bqdd f^w


def _eig_block(A, B, C, name):
    """Diagonalise a real block, keeping one eigenvalue of each conjugate pair.

    x = V z_full with z_j̄ = conj(z_j) for real x, so x = Re(T z) with
    T = V_sel · w (w = 2 for Im λ > 0, 1 for real λ) and z = P x, P = V⁻¹_sel.
    Returns (λ_sel, P B, Re-weighted C V_sel, T, P).
    """
    lam, V = np.linalg.eig(A)
    cond = np.linalg.cond(V)
    if not np.isfinite(cond) or cond > 1e10:
        raise ResultError(
            f"{name} state space is not diagonalisable (eigenvector condition {cond:.2e})"
        )
    Vi = np.linalg.inv(V)
    sel = lam.imag >= 0
    w = np.where(lam.imag[sel] > 0, 2.0, 1.0)
    if np.count_nonzero(lam.imag > 0) != np.count_nonzero(lam.imag < 0):
        raise ResultError(f"{name} state space: eigenvalues are not in conjugate pairs")
    T = V[:, sel] * w
    P = Vi[sel]
    return lam[sel], P @ B, C @ T, T, P


def diagonalise(model: Model) -> Diag:
    """Complex modal form of wheel, rail lat and rail vert (module card)."""
    wh, t = model.wheel, model.track
    n = wh.n
    if wh.ss is None:
        w, z = wh.omega, wh.zeta
        wd = w * np.sqrt(1 - z**2)
        lam_w = -z * w + 1j * wd
        beta = 1.0 / (2j * wd)
        Bw = -(beta[:, None] * wh.phi)  # wheel receives −u
        Cv = 2 * (lam_w[None, :] * wh.phi.T)  # velocities [2, 3]
        Cd = 2 * wh.phi.T.astype(complex)
        Wq = np.diag(2 * np.ones(n)).astype(complex)
        Wqd = np.diag(2 * lam_w)
        Wqdd = np.diag(2 * lam_w**2)
        Bqdd = wh.phi
        # x = [q̇; q] = [2Re(λ z); 2Re(z)];  z = (q̇ − λ̄ q)/(λ − λ̄)
        T = 2 * np.vstack([np.diag(lam_w), np.eye(n)]).astype(complex)
        d = 1.0 / (lam_w - lam_w.conj())
        P = np.hstack([np.diag(d), np.diag(-lam_w.conj() * d)])
        to_real = [(slice(0, n), slice(0, 2 * n), T, P)]
        nwz = n
    else:
        A, B, Cvr, Cdr = wh.state_space()
        lam_w, Bwz, CV, T, P = _eig_block(A, B, np.vstack([Cvr, Cdr]), "coupled wheel")
        Bw = -Bwz
        Cv, Cd = CV[:2], CV[2:]
        Wq, Wqd = T[n : 2 * n], T[:n]
        Aq, Bqdd = wh.qdd_map()
        Wqdd = Aq @ T
        nwz = len(lam_w)
        to_real = [(slice(0, nwz), slice(0, T.shape[0]), T, P)]
    lam = [lam_w]
    Bz = [Bw]
    cols = [np.vstack([Cv[0], Cd[1], Cv[0], Cv[1], np.zeros(nwz), np.zeros(nwz)])]
    zoff, xoff = nwz, to_real[0][1].stop
    for d, row_in, A, B, C in (
        ("lat", 0, t.A_lat, t.B_lat, t.C_lat),
        ("vert", 1, t.A_vert, t.B_vert, t.C_vert),
    ):
        k = A.shape[0]
        if k == 0:
            continue
        lk, bk, ck, Tk, Pk = _eig_block(A, B, C, f"track {d}")
        kz = len(lk)
        Bk = np.zeros((kz, 2), complex)
        Bk[:, row_in] = bk[:, 0]
        Ck = np.zeros((6, kz), complex)
        if d == "lat":
            Ck[0], Ck[4] = -ck[1], ck[1]
        else:
            Ck[1], Ck[5] = -ck[0], ck[1]
        lam.append(lk)
        Bz.append(Bk)
        cols.append(Ck)
        to_real.append((slice(zoff, zoff + kz), slice(xoff, xoff + k), Tk, Pk))
        zoff += kz
        xoff += k
    return Diag(
        lam=np.concatenate(lam),
        Bz=np.vstack(Bz),
        Cz=np.hstack(cols),
        n_wz=nwz,
        to_real=to_real,
        Wq=Wq,
        Wqd=Wqd,
        Wqdd=Wqdd,
        Bqdd=Bqdd,
    )


def z_to_x(dg: Diag, z: np.ndarray, n_x: int) -> np.ndarray:
    """Real paper-basis state from the complex modal state, x = Re(T z) per block."""
    x = np.zeros(n_x)
    for sz, sx, T, _ in dg.to_real:
        x[sx] = (T @ z[sz]).real
    return x


def x_to_z(dg: Diag, x: np.ndarray) -> np.ndarray:
    """Complex modal state from the real paper-basis state, z = P x per block."""
    z = np.zeros(len(dg.lam), complex)
    for sz, sx, _, P in dg.to_real:
        z[sz] = P @ x[sx]
    return z


def _phi01(lam: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """e^{λh}, Γ0 = (e^{λh}−1)/λ, Γ1 = (e^{λh}−1−λh)/(λ²h), with series for small |λh|."""
    x = lam * h
    E = np.exp(x)
    small = np.abs(x) < 1e-4
    xs = np.where(small, 1.0, x)
    G0 = np.where(small, h * (1 + x / 2 + x**2 / 6 + x**3 / 24), (E - 1) / np.where(small, 1, lam))
    G1 = np.where(small, h * (0.5 + x / 6 + x**2 / 24 + x**3 / 120), (E - 1 - xs) / xs**2 * h)
    return E, G0, G1


# --- the compiled step loop ----------------------------------------------------------

# numba-compiled at first call and cached on disk (pipeline/__pycache__)
_mu2_nb = numba.njit(cache=True)(ct.mu2_scalar)


@numba.njit(cache=True)
def _forces(y0, y1, gamma0, V, mu_stat, K, c1, c2, N, k_h, law, F20):
    if law == 0:
        F3 = N + k_h * y1
        dF3 = k_h
        if F3 <= 0.0:
            F3, dF3 = 0.0, 0.0
    else:
        d0 = 1.5 * N / k_h
        s = 1.0 + y1 / d0
        if s > 0.0:
            F3 = N * s**1.5
            dF3 = 1.5 * N * math.sqrt(s) / d0
        else:
            F3, dF3 = 0.0, 0.0
    mu2, slope = _mu2_nb(gamma0 + y0 / V, V, mu_stat, K, c1, c2)
    return mu2 * F3 - F20, F3 - N, slope * F3 / V, mu2 * dF3, dF3


@numba.njit(cache=True)
def _store_sample(s, z, Cz, Zs, Ys, Us, u2, u3, vmax):
    """Store output sample ``s`` (states, the six outputs Cz z, the contact forces).

    Returns False when the run has diverged: penetration beyond 10 mm, or an
    output beyond ``vmax`` (False for NaN too).
    """
    nz = z.shape[0]
    for i in range(nz):
        Zs[s, i] = z[i]
    for r in range(6):
        acc = 0.0
        for j in range(nz):
            acc += (Cz[r, j] * z[j]).real
        Ys[s, r] = acc
    Us[s, 0], Us[s, 1] = u2, u3
    ok = abs(Ys[s, 1]) < 0.01  # penetration beyond 10 mm: nonsense
    for r in (0, 2, 3, 4, 5):
        ok = ok and abs(Ys[s, r]) < vmax
    return ok


@numba.njit(cache=True)
def _trial_forces(yp0, yp1, D, w2, w3, gamma0, V, mu_stat, K, c1, c2, N, k_h, law, F20):
    """Contact outputs y = yp + D w at the trial forces w = (u2, u3), and g(y) (see _forces)."""
    y0 = yp0 + D[0, 0] * w2 + D[0, 1] * w3
    y1 = yp1 + D[1, 0] * w2 + D[1, 1] * w3
    return _forces(y0, y1, gamma0, V, mu_stat, K, c1, c2, N, k_h, law, F20)


#: ``rl`` of the paper's instantaneous law (eq 6-9): the τ → 0 limit of the relaxed
#: step, e^{−h/τ} → 0, (Γ0 − Γ1)/τ → 0, Γ1/τ → 1, i.e. u2 = g2(y(u)).
INSTANTANEOUS = np.array([0.0, 0.0, 1.0])


@numba.njit(cache=True)
def _loop(E, W0, W1, Cz, D, z, u0, g2_0, rl, nsteps, every, nwz, cp, law, vmax):
    """Step the transient: exact modal update, then Newton on the 2 × 2 force equation.

    ``rl`` = (e^{−h/τ}, (Γ0 − Γ1)/τ, Γ1/τ) of λ = −1/τ relaxes the lateral creep
    force (module card, "Creep relaxation"); ``g2_0`` is the quasi-static lateral
    force g2 = μ2(γ) F3 − F20 at the start. Newton solves
    u2 = e^{−h/τ} u2_k + (Γ0−Γ1)/τ g2_k + Γ1/τ g2(y(u)),  u3 = g3(y(u)).
    With ``rl`` = :data:`INSTANTANEOUS` (the paper's law, u2 = g2(y(u))) the known
    part is exactly 0.0 and the factors 1.0, so every operation gives the same
    floating-point result as an instantaneous-only loop (x − 0.0 = x, 1.0 · x = x).
    """
    nz = z.shape[0]
    nst = nsteps // every + 1
    Zs = np.zeros((nst, nz), np.complex128)
    Ys = np.zeros((nst, 6))
    Us = np.zeros((nst, 2))
    er, r0, r1 = rl[0], rl[1], rl[2]
    relaxed = er != 0.0 or r0 != 0.0
    gamma0, V, mu_stat, K, c1, c2, N, k_h, F20 = (
        cp[0],
        cp[1],
        cp[2],
        cp[3],
        cp[4],
        cp[5],
        cp[6],
        cp[7],
        cp[8],
    )
    tol = 1e-12 * N
    u2, u3 = u0[0], u0[1]
    g2k = g2_0
    zp = np.empty(nz, np.complex128)
    status, bad_step = 0, -1
    _store_sample(0, z, Cz, Zs, Ys, Us, u2, u3, vmax)  # the start is stored, not checked
    for k in range(nsteps):
        yp0, yp1 = 0.0, 0.0
        for j in range(nz):
            zp[j] = E[j] * z[j] + W0[j, 0] * u2 + W0[j, 1] * u3
            yp0 += (Cz[0, j] * zp[j]).real
            yp1 += (Cz[1, j] * zp[j]).real
        # known part of the (relaxed) lateral force at the end of the step
        ar = er * u2 + r0 * g2k if relaxed else 0.0
        # Newton on u = g(yp + D u), 2 unknowns, from the previous force; the force
        # evaluation of an accepted trial point is reused by the next iteration
        v2, v3 = u2, u3
        ok = False
        g2, g3, a, b, c = _trial_forces(
            yp0, yp1, D, v2, v3, gamma0, V, mu_stat, K, c1, c2, N, k_h, law, F20
        )
        for _it in range(60):
            r2, r3 = v2 - ar - r1 * g2, v3 - g3
            J11 = 1.0 - r1 * (a * D[0, 0] + b * D[1, 0])
            J12 = -r1 * (a * D[0, 1] + b * D[1, 1])
            J21 = -c * D[1, 0]
            J22 = 1.0 - c * D[1, 1]
            det = J11 * J22 - J12 * J21
            if det == 0.0 or not math.isfinite(det):
                break
            d2 = (J22 * r2 - J12 * r3) / det
            d3 = (-J21 * r2 + J11 * r3) / det
            # backtracking: never accept a step that increases the residual
            res0 = abs(r2) + abs(r3)
            lam_ = 1.0
            for _ls in range(30):
                w2, w3 = v2 - lam_ * d2, v3 - lam_ * d3
                g2, g3, a, b, c = _trial_forces(
                    yp0, yp1, D, w2, w3, gamma0, V, mu_stat, K, c1, c2, N, k_h, law, F20
                )
                if abs(w2 - ar - r1 * g2) + abs(w3 - g3) <= res0 or lam_ < 1e-6:
                    break
                lam_ *= 0.5
            v2, v3 = w2, w3
            if abs(lam_ * d2) + abs(lam_ * d3) <= tol:
                ok = True
                break
        if not ok:
            status, bad_step = 1, k
            break
        u2, u3 = v2, v3
        g2k = g2
        for j in range(nz):
            z[j] = zp[j] + W1[j, 0] * u2 + W1[j, 1] * u3
        if (k + 1) % every == 0:
            if not _store_sample((k + 1) // every, z, Cz, Zs, Ys, Us, u2, u3, vmax):
                status, bad_step = 2, k
                break
    return Zs, Ys, Us, z, g2k, status, bad_step


def _kernel():
    """Return the compiled time-step loop."""
    return _loop


def law_id(law: str) -> int:
    """0: linear eq 10, 1: nonlinear Hertz."""
    return 0 if law == "linear" else 1


def choose_step(
    f_max_hz: float, store_rate_hz: float, points_per_period: float
) -> tuple[float, int]:
    """Time step h and storage stride s: h = 1/(store_rate s), s minimal with h ≤ 1/(ppp f_max)."""
    s = max(1, math.ceil(points_per_period * f_max_hz / store_rate_hz - 1e-9))
    return 1.0 / (store_rate_hz * s), s


def top_frequency(model: Model) -> float:
    """Highest natural frequency (Hz) of the retained wheel modes and the track models."""
    f = [float(model.wheel.f_hz.max())]
    for A in (model.track.A_lat, model.track.A_vert):
        if A.shape[0]:
            f.append(float(np.max(np.abs(np.linalg.eigvals(A).imag))) / (2 * np.pi))
    return max(f)


def check_step(dt: float, f_top_hz: float, store_rate_hz: float) -> int:
    """Validate a time step; return the storage stride. One-line errors."""
    if not (math.isfinite(dt) and dt > 0):
        raise ParameterError(f"time step dt = {dt} s must be positive")
    if dt > 1.0 / (MIN_POINTS_PER_PERIOD * f_top_hz):
        raise ParameterError(
            f"time step dt = {dt:.3g} s does not resolve the highest retained mode "
            f"({f_top_hz:.0f} Hz): need dt <= {1 / (MIN_POINTS_PER_PERIOD * f_top_hz):.3g} s"
        )
    s = 1.0 / (store_rate_hz * dt)
    if abs(s - round(s)) > 1e-6 * s or round(s) < 1:
        raise ParameterError(
            f"time step dt = {dt:.6g} s must divide the storage interval "
            f"1/{store_rate_hz:g} s exactly"
        )
    return int(round(s))


@dataclass
class Response:
    """A transient: stored samples (SI)."""

    t: np.ndarray
    Zw: np.ndarray
    Zt: np.ndarray
    Y: np.ndarray
    U: np.ndarray
    z_end: np.ndarray
    dt: float
    wall_s: float
    u_end: np.ndarray | None = None  # relaxed runs: (u2, u3, g2) at the end (restart state)

    def F(self, model: Model) -> np.ndarray:
        """Total contact forces [F2, F3] (N)."""
        return np.column_stack([self.U[:, 0] + model.F20, self.U[:, 1] + model.N])


def simulate(
    model: Model,
    t_end: float,
    dt: float,
    every: int,
    impulse: float = 0.0,
    z0: np.ndarray | None = None,
    dg: Diag | None = None,
    t0: float = 0.0,
    vmax: float = 50.0,
    tau_s: float = 0.0,
    u_start: np.ndarray | None = None,
) -> Response:
    """Production integrator (module card). Raises :class:`DivergenceError` on a runaway.

    Parameters
    ----------
    t_end, dt
        End time and step (s); ``every`` steps between stored samples.
    impulse
        Lateral impulse on the wheel at the contact at t = t0 (N s).
    z0
        Optional complex modal start state (replaces the impulse).
    vmax
        Contact velocity (m/s) beyond which the run is declared diverged (also: a
        penetration |Δy3| above 10 mm, or any non-finite value).
    tau_s
        Creep relaxation time τ = L/V (s) of the lateral force (module card, "Creep
        relaxation"); 0 (default) is the paper's instantaneous law (the kernel's
        ``rl`` = :data:`INSTANTANEOUS`, bit for bit the arithmetic of the law alone).
        With τ > 0 the lateral force starts at its steady value
        (u2 = 0: it cannot jump) unless ``u_start`` = (u2, u3, g2) of a previous
        run's ``u_end`` is given.
    """
    if not (math.isfinite(t_end) and t_end > t0):
        raise ParameterError(f"t_end = {t_end} s must be after t0 = {t0} s")
    dg = dg or diagonalise(model)
    E, G0, G1 = _phi01(dg.lam, dt)
    W0 = dg.Bz * (G0 - G1)[:, None]
    W1 = dg.Bz * G1[:, None]
    D = (dg.Cz @ W1).real
    if z0 is None:
        # lateral impulse I on the wheel at the contact: Δx_w = B^w e_2 I (q̇_r = φ_r2 I)
        x = np.zeros(real_system(model).A.shape[0])
        Bw = model.wheel.state_space()[1]
        x[: Bw.shape[0]] = Bw[:, 0] * impulse
        z0 = x_to_z(dg, x)
    z = np.array(z0, dtype=np.complex128)
    y = (dg.Cz @ z).real
    u0 = np.array(contact_forces(model, y[0], y[1]))
    if not (math.isfinite(tau_s) and tau_s >= 0):
        raise ParameterError(f"creep relaxation time tau = {tau_s} s must be >= 0")
    c = model.contact
    cp = np.array(
        [c.gamma0, c.law.V, c.law.mu_stat, c.law.K, c.law.c1, c.law.c2, c.N, model.k_h, model.F20]
    )
    nsteps = int(round((t_end - t0) / dt))
    if tau_s == 0.0:
        rl, g2_0 = INSTANTANEOUS, 0.0  # the paper's law; g2_0 is then not used
    else:
        # τ u̇2 + u2 = g2 integrated exactly for g2 piecewise linear (first-order hold)
        Er, G0r, G1r = _phi01(np.array([-1.0 / tau_s + 0j]), dt)
        rl = np.array([Er[0].real, (G0r[0] - G1r[0]).real / tau_s, G1r[0].real / tau_s])
        if u_start is None:
            g2_0 = u0[0]
            u0 = np.array([0.0, u0[1]])
        else:
            u0, g2_0 = np.array(u_start[:2], float), float(u_start[2])
    loop = _kernel()
    w0 = time.perf_counter()
    Zs, Ys, Us, z_end, g2_end, status, bad = loop(
        E,
        np.ascontiguousarray(W0),
        np.ascontiguousarray(W1),
        np.ascontiguousarray(dg.Cz),
        D,
        z,
        u0,
        g2_0,
        rl,
        nsteps,
        every,
        dg.n_wz,
        cp,
        law_id(model.vertical_law),
        vmax,
    )
    wall = time.perf_counter() - w0
    u_end = None if tau_s == 0.0 else np.array([Us[-1, 0], Us[-1, 1], g2_end])
    if status:
        tb = t0 + (bad + 1) * dt
        why = (
            "the contact force equation had no solution (Newton failed)"
            if status == 1
            else f"a contact velocity exceeded {vmax} m/s, the penetration 10 mm, or a value "
            "became non-finite"
        )
        raise DivergenceError(
            f"transient diverged at t = {tb:.6g} s: {why}; nothing written "
            f"(check dt = {dt:.3g} s and the model inputs)"
        )
    t = t0 + np.arange(Zs.shape[0]) * dt * every
    return Response(
        t=t,
        Zw=Zs[:, : dg.n_wz],
        Zt=Zs[:, dg.n_wz :],
        Y=Ys,
        U=Us,
        z_end=z_end,
        dt=dt,
        wall_s=wall,
        u_end=u_end,
    )


def real_states(dg: Diag, resp: Response, n_x: int) -> np.ndarray:
    """Paper-basis real states x(t) (k, n_x) at the stored samples."""
    Z = np.hstack([resp.Zw, resp.Zt])
    X = np.zeros((Z.shape[0], n_x))
    for sz, sx, T, _ in dg.to_real:
        X[:, sx] = (Z[:, sz] @ T.T).real
    return X


def modal_histories(model: Model, dg: Diag, resp: Response) -> tuple[np.ndarray, ...]:
    """q, q̇, q̈ (k, n_file) in the modal file's order (zero columns for dropped modes)."""
    k, n = resp.Zw.shape[0], model.wheel.n
    fw = -resp.U  # force on the wheel
    q = (resp.Zw @ dg.Wq.T).real
    qd = (resp.Zw @ dg.Wqd.T).real
    qdd = (resp.Zw @ dg.Wqdd.T).real + fw @ np.asarray(dg.Bqdd).T
    out = []
    for a in (q, qd, qdd):
        full = np.zeros((k, model.wheel.n_file))
        full[:, model.wheel.index] = a[:, :n]
        out.append(full)
    return tuple(out)


# --- the straightforward reference ------------------------------------------------


def simulate_reference(
    model: Model,
    x0: np.ndarray,
    t0: float,
    t_end: float,
    t_eval: np.ndarray,
    rtol: float = 1e-9,
    method: str = "DOP853",
):
    """``scipy.integrate.solve_ivp`` of x' = A x + B g(C x) in the paper's real basis."""
    from scipy.integrate import solve_ivp

    rs = real_system(model)
    A, B, C2 = rs.A, rs.B, rs.C[:2]

    def rhs(_t, x):
        y = C2 @ x
        return A @ x + B @ np.array(contact_forces(model, y[0], y[1]))

    scale = np.maximum(np.abs(x0), 1e-30)
    atol = rtol * np.maximum(scale, np.max(scale) * 1e-6)
    sol = solve_ivp(rhs, (t0, t_end), x0, method=method, t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise DivergenceError(f"solve_ivp failed: {sol.message}")
    return sol.y.T @ rs.C.T, sol


# --- analysis of a transient -----------------------------------------------------


def spectrum(x: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """Single-sided amplitude spectrum with a Hann window (amplitude-corrected)."""
    n = len(x)
    w = np.hanning(n)
    X = np.fft.rfft((x - x.mean()) * w)
    return np.fft.rfftfreq(n, 1 / fs), 2 * np.abs(X) / w.sum()


def peak_frequency(x: np.ndarray, fs: float) -> float:
    """Frequency of the largest spectral peak (Hann, parabolic interpolation of log |X|)."""
    f, A = spectrum(x, fs)
    i = int(np.argmax(A[1:-1])) + 1
    a, b, c = np.log(A[i - 1 : i + 2] + 1e-300)
    p = 0.5 * (a - c) / (a - 2 * b + c)
    return float(f[i] + p * (f[1] - f[0]))


def spectral_peaks(x: np.ndarray, fs: float, model: Model, n: int = 5, sep_hz: float = 20.0):
    """Return the ``n`` largest local maxima of the Hann spectrum, ≥ ``sep_hz`` apart.

    Each as (f_hz, amplitude m/s, label of the nearest retained wheel mode).
    """
    f, A = spectrum(x, fs)
    loc = np.flatnonzero((A[1:-1] > A[:-2]) & (A[1:-1] >= A[2:])) + 1
    out: list = []
    for i in loc[np.argsort(-A[loc])]:
        if all(abs(f[i] - g) >= sep_hz for g, _, _ in out):
            r = int(np.argmin(np.abs(model.wheel.f_hz - f[i])))
            out.append((float(f[i]), float(A[i]), model.wheel.labels[r]))
        if len(out) == n:
            break
    return out


def growth_rate(
    signal: np.ndarray,
    fs: float,
    f0: float,
    t_stop: float,
    bw_hz: float,
) -> tuple[float, float, float]:
    """Exponential growth rate (1/s) of ``signal`` near ``f0`` from its band-passed envelope.

    The record [0, t_stop] is tapered to zero over its last 4σ_t (so that its abrupt
    end does not leak into the band), zero-padded and filtered by a Gaussian band
    of standard deviation ``bw_hz`` (σ_t = 1/(2π bw)) on the analytic signal; the
    rate is the least-squares slope of log |envelope| over
    [max(3σ_t, 0.3 t_stop), t_stop − 7σ_t]. Exponentials are eigenfunctions of the
    convolution, so away from the edges the filter does not bias the rate.
    Returns (σ, t_a, t_b); σ is NaN when that window is shorter than 2σ_t or when
    log |envelope| departs from a straight line by more than 0.05 (r.m.s.).
    """
    n_stop = int(t_stop * fs)
    sig_t = 1 / (2 * np.pi * bw_hz)
    t = np.arange(n_stop) / fs
    taper = np.clip((t_stop - t) / (4 * sig_t), 0.0, 1.0)
    x = signal[:n_stop] * np.sin(0.5 * np.pi * taper) ** 2
    nfft = 1 << int(np.ceil(np.log2(2 * max(len(x), 2))))
    X = np.fft.fft(x, nfft)
    f = np.fft.fftfreq(nfft, 1 / fs)
    H = np.where(f > 0, 2 * np.exp(-0.5 * ((f - f0) / bw_hz) ** 2), 0.0)
    env = np.abs(np.fft.ifft(X * H)[: len(x)])
    ta, tb = max(3 * sig_t, 0.3 * t_stop), t_stop - 7 * sig_t
    sel = (t >= ta) & (t <= tb) & (env > 0)
    if sel.sum() < 10 or tb - ta < 2 * sig_t:
        return float("nan"), ta, tb
    coef = np.polyfit(t[sel], np.log(env[sel]), 1)
    resid = np.log(env[sel]) - np.polyval(coef, t[sel])
    if np.std(resid) > 0.05:  # not one clean exponential: another mode is in the band
        return float("nan"), ta, tb
    return float(coef[0]), ta, tb


def modal_filter_rate(eta: np.ndarray, t: np.ndarray, t_lin: float) -> float:
    """Growth rate (1/s) of a modal-filter output η(t) = w·x(t).

    Slope of log|η| on [0, 0.25 t_lin], early in the linear phase, before a
    faster-growing eigenvalue can leak into η through the O(h²) difference
    between the discrete and the continuous eigenvectors.
    """
    sel = (t <= 0.25 * t_lin) & (np.abs(eta) > 0)
    if sel.sum() < 10:
        return float("nan")
    return float(np.polyfit(t[sel], np.log(np.abs(eta[sel])), 1)[0])


def analyse(
    model: Model,
    resp: Response,
    q: np.ndarray,
    stab: list[dict],
    fs: float,
    dg: Diag | None = None,
    linear_fraction: float = 0.01,
) -> dict:
    """Growth rates from the transient, limit-cycle amplitude and dominant frequency.

    The linear phase ends when |Δv2| first reaches ``linear_fraction`` of the steady
    sliding velocity γ2 V (1 %: the slope of μ2 then still differs from its
    linearisation by well under 10 %). Two transient growth rates per unstable
    eigenvalue: ``sigma_transient_per_s`` from the modal filter η = w·x(t) (w the
    left eigenvector; separates every eigenvalue exactly, as long as the transient
    follows the linearised dynamics) and ``sigma_bandpass_per_s`` from the
    band-passed envelope of the dominant wheel mode's coordinate (what a
    measurement would give; NaN where the modes cannot be separated in time).
    """
    c = model.contact
    v2w = resp.Y[:, 2]
    t = resp.t
    thresh = linear_fraction * c.gamma0 * c.law.V
    above = np.flatnonzero(np.abs(resp.Y[:, 0]) >= thresh)
    above = above[t[above] > 0.002] if above.size else above
    t_lin = float(t[above[0]]) if above.size else float(t[-1])
    out: dict = {"t_linear_end_s": t_lin}
    f_modes = model.wheel.f_hz
    X = real_states(dg or diagonalise(model), resp, real_system(model).A.shape[0])
    if stab and len(stab[0]["_left"]) == X.shape[1] + 1:  # relaxed: the state is [x, u2]
        X = np.hstack([X, resp.U[:, :1]])
    rates = []
    for e in stab:
        if e["sigma_per_s"] <= 0 or e["f_hz"] <= 0 or e["f_hz"] > fs / 2:
            continue
        r = e["mode_index"]
        # band: narrow enough to separate the neighbouring modes, wide enough that the
        # filter's time scale σ_t = 1/(2π bw) fits 20 times into the linear phase
        others = np.abs(np.delete(f_modes, r) - e["f_hz"]) if model.wheel.n > 1 else np.array([1e9])
        bw = float(max(20.0 / (2 * np.pi * t_lin), min(0.3 * others.min(), 0.05 * e["f_hz"])))
        col = model.wheel.index[r]
        s_bp, ta, tb = growth_rate(q[:, col], fs, e["f_hz"], t_lin, bw)
        # a faster-growing eigenvalue that the band does not suppress by 100 x over the
        # linear phase swamps the envelope: then this mode is not separable by filtering
        for o in stab:
            if o is not e and o["sigma_per_s"] > e["sigma_per_s"] and o["f_hz"] > 0:
                att = -0.5 * ((o["f_hz"] - e["f_hz"]) / bw) ** 2
                if att + (o["sigma_per_s"] - e["sigma_per_s"]) * t_lin > math.log(0.01):
                    s_bp = float("nan")
                    break
        s_mf = modal_filter_rate(X @ e["_left"], t, t_lin)
        rates.append(
            {
                **{k: v for k, v in e.items() if not k.startswith("_")},
                "sigma_transient_per_s": s_mf,
                "sigma_bandpass_per_s": s_bp,
                "fit_from_s": ta,
                "fit_to_s": tb,
                "bandwidth_hz": bw,
            }
        )
    out["unstable"] = rates
    t_lc = t[-1] / 2
    lc = t >= t_lc
    out["lc_from_s"] = float(t_lc)
    out["v_lat_wheel_rms_m_per_s"] = float(np.sqrt(np.mean((v2w[lc] - v2w[lc].mean()) ** 2)))
    half = t >= 0.75 * t[-1]
    first = lc & ~half
    r1 = np.sqrt(np.mean(v2w[first] ** 2)) if first.any() else 0.0
    r2 = np.sqrt(np.mean(v2w[half] ** 2)) if half.any() else 0.0
    out["lc_rms_drift"] = float(abs(r2 - r1) / max(r2, 1e-300))
    out["squeal_freq_hz"] = peak_frequency(v2w[lc], fs) if lc.sum() > 8 else float("nan")
    out["peaks"] = spectral_peaks(v2w[lc], fs, model) if lc.sum() > 8 else []
    out["v_lat_rail_rms_m_per_s"] = float(np.std(resp.Y[lc, 4]))
    out["v_vert_wheel_rms_m_per_s"] = float(np.std(resp.Y[lc, 3]))
    out["F3_min_N"] = float(np.min(resp.U[:, 1] + c.N))
    return out


# --- figures -------------------------------------------------------------------------


def figures(
    model: Model,
    resp: Response,
    fig_dir: Path,
    fs: float,
    stab: list[dict],
    suffix: str = "",
    case_label: str = "inputs as printed",
) -> list[Path]:
    """Fig 13 (contact velocities in time) and Fig 14a (spectrum of the wheel lateral velocity)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pipeline.core.io import atomic_path

    fig_dir = Path(fig_dir)
    out = []
    t, Y = resp.t, resp.Y
    fig, ax = plt.subplots(3, 1, figsize=(7.5, 8.2), gridspec_kw={"height_ratios": [1, 1, 1]})
    # envelope: min and max over blocks of 5 ms (longer than a period above 200 Hz)
    blk = max(1, int(round(0.005 / (t[1] - t[0])))) if len(t) > 1 else 1
    nb = len(t) // blk
    tb = t[: nb * blk].reshape(nb, blk)[:, 0]
    for a, (iw, ir, name) in zip(ax[:2], ((2, 4, "lateral (2)"), (3, 5, "vertical (3)")),
                                 strict=True):
        pair = [(iw, "wheel", "tab:blue"), (ir, "rail", "tab:orange")]
        pair.sort(key=lambda x: -np.abs(Y[:, x[0]]).max())  # the larger behind, both visible
        for (i, lab, col), alpha in zip(pair, (0.35, 0.85), strict=True):
            y = Y[: nb * blk, i].reshape(nb, blk)
            a.fill_between(tb, y.min(axis=1), y.max(axis=1), color=col, alpha=alpha, lw=0,
                           label=f"{lab} (envelope)")
        a.set_ylabel(f"{name} velocity (m/s)")
        a.grid(alpha=0.3)
        a.set_xlim(t[0], t[-1])
    ax[1].set_xlabel("time t (s)")
    ax[0].legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
    zoom = t >= t[-1] - 0.02
    ax[2].plot(t[zoom], Y[zoom, 4], lw=0.8, color="tab:orange", label="rail")
    ax[2].plot(t[zoom], Y[zoom, 2], lw=0.8, color="tab:blue", label="wheel")
    ax[2].set_xlabel("time t (s), the last 20 ms")
    ax[2].set_ylabel("lateral (2) velocity (m/s)")
    ax[2].grid(alpha=0.3)
    ax[2].legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
    ax[0].set_title(f"Fig 13: velocities at the contact point, no shunts ({case_label})",
                    fontsize=10)
    fig.tight_layout()
    p = fig_dir / f"fig13_velocity_time{suffix}.png"
    with atomic_path(p) as tmp:
        fig.savefig(tmp, dpi=150, format="png")
    plt.close(fig)
    out.append(p)

    lc = t >= t[-1] / 2
    f, A = spectrum(Y[lc, 2], fs)
    T = t[lc][-1] - t[lc][0]
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    ax.semilogy(f, np.maximum(A, 1e-12), lw=0.6, color="k")
    ax.set_ylim(max(A.max() * 1e-7, 1e-12), A.max() * 3)
    top = min(fs / 2, max(6000.0, 1.1 * float(model.wheel.f_hz.max())))
    for r, lab in enumerate(model.wheel.labels):
        if lab.count("_") == 1 and lab.endswith("_0") and model.wheel.f_hz[r] < top:
            ax.axvline(model.wheel.f_hz[r], color="tab:blue", lw=0.5, alpha=0.5)
            ax.text(
                model.wheel.f_hz[r],
                ax.get_ylim()[1],
                f"({lab.replace('_', ',')})",
                rotation=90,
                va="top",
                ha="right",
                fontsize=7,
                color="tab:blue",
            )
    for e in stab:
        if e["sigma_per_s"] > 0:
            ax.axvline(e["f_hz"], color="tab:red", lw=0.8, ls="--")
    ax.set_xlim(0, top)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("amplitude of wheel lateral velocity (m/s)")
    ax.set_title(
        f"Fig 14a: spectrum of v2 (wheel, {case_label}), Hann window "
        f"{t[lc][0]:.2f}-{t[lc][-1]:.2f} s, Δf = {1 / T:.2f} Hz\n"
        "blue: axial (m,0) modes; red dashed: unstable eigenvalues",
        fontsize=9,
    )
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    p = fig_dir / f"fig14a_velocity_spectrum{suffix}.png"
    with atomic_path(p) as tmp:
        fig.savefig(tmp, dpi=150, format="png")
    plt.close(fig)
    out.append(p)
    return out


# --- the stage ------------------------------------------------------------------------


def build(
    modes_path,
    track_path,
    params_path,
    added=None,
    f_max_hz=None,
    wheel_ss_path=None,
    f_min_hz=None,
    case_path=None,
) -> tuple[Model, dict, list]:
    """Load inputs and assemble the model. Returns (model, params, input files).

    ``case_path``: optional operating case file (see :func:`load_params`).
    """
    p = load_params(params_path, case_path)
    op = operating_point(p)
    modes, _ = read_npz(modes_path)
    from pipeline.core.contracts import check_modes

    check_modes(modes, str(modes_path))
    p = with_contact_point(p, modes, str(modes_path))
    contact = contact_from_params(p)
    inputs = [params_path, modes_path] + ([case_path] if case_path is not None else [])
    ss = None
    if wheel_ss_path is not None:
        arr, _ = read_npz(wheel_ss_path)
        n = int(arr["n_modes"])
        if n != len(modes["f_hz"]):
            raise ResultError(
                f"{wheel_ss_path}: {n} modes, but {modes_path} has {len(modes['f_hz'])}"
            )
        ss = {k: arr[k] for k in ("A", "B", "C_disp", "C_vel", "A_qdd", "B_qdd")}
        inputs.append(wheel_ss_path)
    f_min = p["simulation.f_min_hz"] if f_min_hz is None else f_min_hz
    wheel = load_wheel(modes, f_max_hz or p["simulation.f_max_hz"], added, ss, f_min,
                       eq1_factor=op.eq1_factor)
    if ss is not None:  # frequencies/phi of the shunted wheel for labels and bandwidths
        wheel.f_hz = np.asarray(read_npz(wheel_ss_path)[0]["f_hz"], float)[wheel.index]
    if track_path is None:
        track = Track.rigid()
    else:
        arr, _ = read_npz(track_path)
        track = load_track(arr, op.rail_model)
        inputs.append(track_path)
    return Model(wheel, track, contact, p["contact.vertical_law"]), p, inputs


def relaxation_time(model: Model, length_over_a: float) -> float:
    """Creep relaxation time τ = L/V (s), L = ``length_over_a`` · a (Hertz semi-axis, rolling)."""
    if not (math.isfinite(length_over_a) and length_over_a >= 0):
        raise ParameterError(f"creep relaxation length L/a = {length_over_a} must be a number >= 0")
    return length_over_a * model.contact.hertz.a / model.contact.law.V


def run_transient(
    model: Model,
    p: dict,
    dt: float | None = None,
    t_end: float | None = None,
    tau_s: float = 0.0,
):
    """Simulate with the parameter file's settings; returns (resp, dg, dt, every, fs)."""
    fs = p["simulation.store_rate_hz"]
    f_top = top_frequency(model)
    if dt is None:
        dt, every = choose_step(f_top, fs, p["simulation.points_per_period"])
    every = check_step(dt, f_top, fs)
    dg = diagonalise(model)
    # compile or load the cache
    simulate(model, 2 * dt * every, dt, every, impulse=0.0, dg=dg, tau_s=tau_s)
    resp = simulate(
        model,
        t_end or p["simulation.t_end_s"],
        dt,
        every,
        impulse=p["simulation.impulse_lat_Ns"],
        dg=dg,
        tau_s=tau_s,
    )
    return resp, dg, dt, every, fs


def main(
    modes,
    track,
    params,
    output,
    added_damping=None,
    case=None,
    f_max_hz=None,
    dt_s=None,
    t_end_s=None,
    fig_dir=None,
    wheel_ss=None,
    f_min_hz=None,
    relaxation_length_a=0.0,
    case_path=None,
    fig_suffix="",
) -> Path:
    """Run one scenario; write ``<output>/response.npz``, ``summary.json``, ``linear.json``.

    ``relaxation_length_a`` > 0 (opt-in) relaxes the lateral creep force with
    L = relaxation_length_a · a (module card, "Creep relaxation"); 0 is the paper's model.
    """
    out = Path(output)
    added = None
    extra = []
    if added_damping is not None:
        path = Path(added_damping)
        tree = read_toml(path) if path.suffix == ".toml" else read_json(path)
        tree = {k: v for k, v in tree.items() if not str(k).startswith("_")}
        added = parse_added_damping(tree, case)
        extra.append(path)
    model, p, inputs = build(modes, track, params, added, f_max_hz, wheel_ss, f_min_hz, case_path)
    inputs += extra
    tau = relaxation_time(model, relaxation_length_a or 0.0)
    with Progress(f"squeal transient {out.name}, {t_end_s or p['simulation.t_end_s']:g} s"):
        resp, dg, dt, every, fs = run_transient(model, p, dt_s, t_end_s, tau_s=tau)
    stab = stability(model, tau)
    ana = analyse(model, resp, modal_histories(model, dg, resp)[0], stab, fs, dg)
    q, qd, qdd = modal_histories(model, dg, resp)
    settings = {
        "scenario": out.name,
        "dt_s": dt,
        "store_rate_hz": fs,
        "f_max_hz": f_max_hz or p["simulation.f_max_hz"],
        "f_min_hz": p["simulation.f_min_hz"] if f_min_hz is None else f_min_hz,
        "added_damping": added or {},
        "t_end_s": float(resp.t[-1]),
        "vertical_law": model.vertical_law,
        "operating_point": operating_point(p).as_dict(),
    }
    if tau > 0:  # opt-in keys only: the paper-model outputs stay as they were
        settings["creep_relaxation_length_over_a"] = float(relaxation_length_a)
    prov = provenance(inputs, settings)
    retained = np.zeros(model.wheel.n_file, bool)
    retained[model.wheel.index] = True
    arrays = {
        "t_s": resp.t,
        "q": q,
        "qdot": qd,
        "qddot": qdd,
        "v_wheel": resp.Y[:, 2:4],
        "v_rail": resp.Y[:, 4:6],
        "F": resp.F(model),
        "retained": retained,
    }
    summ = summary_values(model, p, ana, stab, resp, dt)
    if tau > 0:
        summ["creep_relaxation_length_m"] = relaxation_length_a * model.contact.hertz.a
        summ["creep_relaxation_time_s"] = tau
    # everything is computed before anything is written
    eig = [{k: v for k, v in e.items() if not k.startswith("_")} for e in stab[:60]]
    write_json(out / "linear.json", {"eigenvalues": eig, "transient": ana["unstable"]}, prov)
    write_json(out / "summary.json", summ, prov)
    if out.parent.name == "squeal" and out.name == "baseline":
        write_summary("squeal", summ, prov, results=out.parent.parent)
    if fig_dir is not None:
        label = p["case.name"].replace("_", " ") if "case.name" in p else "inputs as printed"
        figures(model, resp, Path(fig_dir), fs, stab, fig_suffix, label)
    return write_npz(out / "response.npz", arrays, prov)


def summary_values(
    model: Model, p: dict, ana: dict, stab: list[dict], resp: Response, dt: float
) -> dict:
    """Flat SI summary (issue #5 item 7)."""
    c = model.contact
    unstable = [e for e in stab if e["sigma_per_s"] > 0]
    labels = []
    for e in unstable:
        if e["mode"] not in labels:
            labels.append(e["mode"])
    s = {
        "squeal_freq_hz": ana["squeal_freq_hz"],
        "unstable_modes": ",".join(labels),
        "n_unstable_eigenvalues": len(unstable),
        "v_lat_wheel_rms_m_per_s": ana["v_lat_wheel_rms_m_per_s"],
        "v_lat_rail_rms_m_per_s": ana["v_lat_rail_rms_m_per_s"],
        "v_vert_wheel_rms_m_per_s": ana["v_vert_wheel_rms_m_per_s"],
        "limit_cycle_from_s": ana["lc_from_s"],
        "limit_cycle_rms_drift": ana["lc_rms_drift"],
        "linear_regime_end_s": ana["t_linear_end_s"],
        "F3_min_N": ana["F3_min_N"],
        "hertz_a_m": c.hertz.a,
        "hertz_b_m": c.hertz.b,
        "hertz_delta_m": c.hertz.delta,
        "hertz_p0_Pa": c.hertz.p0,
        "k_hertz_n_per_m": c.hertz.k_h,
        "kalker_c22": c.C22,
        "shear_modulus_Pa": c.G,
        "creep_coefficient_K": c.law.K,
        "mu0_steady": c.mu0_0,
        "mu2_steady": c.mu2_0,
        "Gamma2_steady": c.Gamma_0,
        "dmu2_dgamma_steady": c.slope_0,
        "dmu0_dgamma_steady": ct.mu0_scalar(c.gamma0, c.law.V, c.law.mu_stat, c.law.c1, c.law.c2)[
            1
        ],
        "friction_slope_table1": p["curving.friction_slope_table1"],
        "negative_damping_N_s_per_m": -c.slope_0 * c.N / c.law.V,
        "creep_reduction_factor": opmod.creep_factor(as_printed_contact(p), c),
        "contact_rolling_radius_m": p[RADIUS_KEY],
        **{f"operating_point_{k}": v for k, v in operating_point(p).as_dict().items()},
        "v_lat_rail_over_wheel_rms": ana["v_lat_rail_rms_m_per_s"]
        / ana["v_lat_wheel_rms_m_per_s"],
        "dt_s": dt,
        "n_modes_retained": model.wheel.n,
        "f_max_retained_hz": float(model.wheel.f_hz.max()),
        "wall_s": resp.wall_s,
        "sim_s_per_wall_s": float(resp.t[-1] - resp.t[0]) / resp.wall_s,
    }
    best: dict[str, dict] = {}
    for e in ana["unstable"]:
        lab = e["mode"]
        if lab not in best or e["sigma_per_s"] > best[lab]["sigma_per_s"]:
            best[lab] = e
    worst = 0.0
    for lab, e in best.items():
        s[f"growth_rate_per_s_{lab}_linear"] = e["sigma_per_s"]
        s[f"growth_rate_per_s_{lab}_transient"] = e["sigma_transient_per_s"]
        s[f"unstable_freq_hz_{lab}"] = e["f_hz"]
        if np.isfinite(e["sigma_transient_per_s"]):
            worst = max(worst, abs(e["sigma_transient_per_s"] / e["sigma_per_s"] - 1))
    s["growth_rate_max_rel_difference"] = worst
    f_unst = np.array([e["f_hz"] for e in unstable]) if unstable else np.array([np.nan])

    def nearest(f):
        j = int(np.nanargmin(np.abs(f_unst - f))) if unstable else 0
        return float(f_unst[j]), float(abs(f / f_unst[j] - 1)) if unstable else float("nan")

    s["squeal_freq_nearest_unstable_hz"], s["squeal_freq_rel_difference_to_linear"] = nearest(
        ana["squeal_freq_hz"]
    )
    for k, (f, A, lab) in enumerate(ana["peaks"], start=1):
        s[f"spectral_peak_{k}_hz"] = f
        s[f"spectral_peak_{k}_m_per_s"] = A
        s[f"spectral_peak_{k}_nearest_mode"] = lab
        s[f"spectral_peak_{k}_nearest_unstable_hz"] = nearest(f)[0]
    if unstable:
        top = unstable[0]
        s["fastest_unstable_mode"] = top["mode"]
        s["fastest_unstable_freq_hz"] = top["f_hz"]
        s["fastest_growth_rate_per_s"] = top["sigma_per_s"]
    return s


# --- bench and convergence -----------------------------------------------------------


def bench(modes, track, params, output, window_s: float = 0.01) -> Path:
    """Production vs solve_ivp over the same window (in the limit cycle); write bench JSON."""
    model, p, inputs = build(modes, track, params)
    fs = p["simulation.store_rate_hz"]
    dt, every = choose_step(top_frequency(model), fs, p["simulation.points_per_period"])
    dg = diagonalise(model)
    simulate(model, 2 * dt * every, dt, every, impulse=1e-9, dg=dg)  # compile / warm up
    t_end = p["simulation.t_end_s"]
    full = simulate(model, t_end, dt, every, impulse=p["simulation.impulse_lat_Ns"], dg=dg)
    t0 = t_end / 2
    pre = simulate(model, t0, dt, every, impulse=p["simulation.impulse_lat_Ns"], dg=dg)
    z0 = pre.z_end.copy()
    nx = real_system(model).A.shape[0]
    x0 = z_to_x(dg, z0, nx)
    w = time.perf_counter()
    prod = simulate(model, t0 + window_s, dt, every, z0=z0.copy(), dg=dg, t0=t0)
    wall_prod = time.perf_counter() - w
    t_eval = prod.t
    w = time.perf_counter()
    Yref, sol = simulate_reference(model, x0, t0, t0 + window_s, t_eval)
    wall_ref = time.perf_counter() - w
    a, b = prod.Y[:, 2], Yref[:, 2]
    rel_l2 = float(np.linalg.norm(a - b) / np.linalg.norm(b))
    rms_rel = float(abs(np.std(a) - np.std(b)) / np.std(b))
    res = {
        "sim_s_per_wall_s": (t_end) / full.wall_s,
        "production_wall_s_full_run": full.wall_s,
        "t_end_s": t_end,
        "speedup_vs_solve_ivp": wall_ref / wall_prod,
        "window_s": window_s,
        "window_from_s": t0,
        "production_wall_s_window": wall_prod,
        "solve_ivp_wall_s_window": wall_ref,
        "solve_ivp_method": "DOP853",
        "solve_ivp_rtol": 1e-9,
        "solve_ivp_nfev": int(sol.nfev),
        "dt_s": dt,
        "n_states": int(nx),
        "n_modes": model.wheel.n,
        "v_lat_wheel_rel_l2_difference": rel_l2,
        "v_lat_wheel_rms_rel_difference": rms_rel,
        "agree_within_1_percent": bool(rel_l2 < 0.01),
    }
    return write_json(output, res, provenance(inputs, {"window_s": window_s}))


def convergence(modes, track, params, output, f_low_hz: float = 6000.0) -> Path:
    """Time-step halving and mode-count study; write JSON."""
    model, p, inputs = build(modes, track, params)
    fs = p["simulation.store_rate_hz"]
    res: dict = {}
    runs = {}
    dt, _ = choose_step(top_frequency(model), fs, p["simulation.points_per_period"])
    for name, h in (("dt", dt), ("dt_half", dt / 2), ("dt_quarter", dt / 4)):
        resp, dg, _, _, _ = run_transient(model, p, dt=h)
        q = modal_histories(model, dg, resp)[0]
        runs[name] = analyse(model, resp, q, stability(model), fs, dg)
        res[f"{name}_s"] = h
        res[f"lc_rms_{name}_m_per_s"] = runs[name]["v_lat_wheel_rms_m_per_s"]
        res[f"squeal_freq_{name}_hz"] = runs[name]["squeal_freq_hz"]
        res[f"wall_s_{name}"] = resp.wall_s
    a, b, c4 = runs["dt"], runs["dt_half"], runs["dt_quarter"]
    key = "v_lat_wheel_rms_m_per_s"
    res["lc_rms_rel_change"] = abs(a[key] - b[key]) / b[key]
    res["squeal_freq_rel_change"] = (
        abs(a["squeal_freq_hz"] - b["squeal_freq_hz"]) / b["squeal_freq_hz"]
    )
    d1, d2 = abs(a[key] - b[key]), abs(b[key] - c4[key])
    # observed order of the limit-cycle amplitude (Richardson); NaN at round-off level
    res["lc_rms_observed_order"] = (
        math.log2(d1 / d2) if d2 > 0 and d1 > 1e-9 * b[key] else float("nan")
    )
    res["dt_converged"] = bool(
        res["lc_rms_rel_change"] < 0.01 and res["squeal_freq_rel_change"] < 1e-3
    )
    modes_arr, _ = read_npz(modes)
    low = replace(model, wheel=load_wheel(modes_arr, f_low_hz, f_min_hz=p["simulation.f_min_hz"]))
    resp, dg, h, _, _ = run_transient(low, p)
    c = analyse(low, resp, modal_histories(low, dg, resp)[0], stability(low), fs, dg)
    st_lo, st_hi = stability(low), stability(model)
    res.update(
        {
            "f_max_low_hz": f_low_hz,
            "f_max_high_hz": float(model.wheel.f_hz.max()),
            "n_modes_low": low.wheel.n,
            "n_modes_high": model.wheel.n,
            "lc_rms_low_m_per_s": c["v_lat_wheel_rms_m_per_s"],
            "squeal_freq_low_hz": c["squeal_freq_hz"],
            "unstable_low": ",".join(sorted({e["mode"] for e in st_lo if e["sigma_per_s"] > 0})),
            "unstable_high": ",".join(sorted({e["mode"] for e in st_hi if e["sigma_per_s"] > 0})),
            "max_growth_low_per_s": max([e["sigma_per_s"] for e in st_lo] + [0.0]),
            "max_growth_high_per_s": max([e["sigma_per_s"] for e in st_hi] + [0.0]),
            "lc_rms_rel_difference_low_vs_high": abs(c[key] - a[key]) / a[key],
            "squeal_freq_rel_difference_low_vs_high": abs(
                c["squeal_freq_hz"] / a["squeal_freq_hz"] - 1
            ),
        }
    )
    return write_json(output, res, provenance(inputs))


# --- sensitivity study (why the baseline squeals where it does) ----------------------


def rail_mobility(track: Track, f_hz: np.ndarray) -> np.ndarray:
    """Lateral point mobility of the rail at the contact, Y = v2/F2 (m/(N s)), from eq 4-5."""
    A, B, C = track.A_lat, track.B_lat, track.C_lat[1]
    eye = np.eye(A.shape[0])
    return np.array([(C @ np.linalg.solve(2j * np.pi * f * eye - A, B))[0] for f in f_hz])


def rail_friction_eigenvalues(
    model: Model, track: Track | None = None, tau_s: float = 0.0
) -> list[tuple[float, float]]:
    """Unstable eigenvalues (f_hz, sigma_per_s) of the rail under the contact, wheel held still.

    With the wheel rigid, Δv2 = −v2^r and the linearised lateral force is
    u2 = c Δv2, c = N dμ2/dγ / V (< 0, falling friction): ẋ = (A_lat − c B_lat C_v) x.
    The vertical loop does not feed back into it (u3 depends on Δy3 only). An
    unstable root means the track itself squeals under the friction law,
    whatever the wheel does; its condition near a frequency is
    |c| Re Y_rail(ω) > 1 (the Nyquist criterion for 1 + c Y_rail = 0).
    With ``tau_s`` > 0 the force is relaxed, τ u̇2 = −u2 − c v2^r (state [x, u2]):
    the criterion becomes |c| Re[Y_rail/(1 + iωτ)] > 1.
    """
    t = track or model.track
    if t.A_lat.shape[0] == 0:
        return []
    c = model.contact.slope_0 * model.N / model.contact.law.V
    if tau_s > 0:
        k = t.A_lat.shape[0]
        M = np.zeros((k + 1, k + 1))
        M[:k, :k] = t.A_lat
        M[:k, k] = t.B_lat[:, 0]
        M[k, :k] = -c * t.C_lat[1] / tau_s
        M[k, k] = -1.0 / tau_s
        lam = np.linalg.eigvals(M)
    else:
        lam = np.linalg.eigvals(t.A_lat - c * t.B_lat @ t.C_lat[1:2])
    lam = lam[(lam.real > 0) & (lam.imag >= 0)]
    return [(float(x.imag / (2 * np.pi)), float(x.real)) for x in lam[np.argsort(-lam.real)]]


def modal_participation(model: Model, q: np.ndarray, qd: np.ndarray, sel, n: int = 3):
    """Wheel modes with the largest mean modal energy (ω² q² + q̇²)/2 over ``sel`` (share)."""
    cols = model.wheel.index
    e = 0.5 * np.mean(model.wheel.omega**2 * q[sel][:, cols] ** 2 + qd[sel][:, cols] ** 2, axis=0)
    order = np.argsort(-e)[:n]
    tot = e.sum() if e.sum() > 0 else 1.0
    return [(model.wheel.labels[r], float(model.wheel.f_hz[r]), float(e[r] / tot)) for r in order]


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


def relaxed_stability(model: Model, tau_s: float) -> list[tuple[str, float, float]]:
    """Unstable roots (mode, f_hz, sigma_per_s) with a creep-force lag τ u̇2 = −u2 + δu2.

    A diagnostic of what the loop leaves out (module card): the lateral force
    follows its linearised value δu2 = J[0]·(Δv2, Δy3) with a first-order lag
    τ = L/V (relaxation length L); u3 stays instantaneous. τ = 0 is :func:`stability`.
    """
    rs = real_system(model)
    J = contact_jacobian(model)
    if tau_s <= 0:
        M = rs.A + rs.B @ J @ rs.C[:2]
    else:
        M = relaxed_matrix(model, tau_s)
    lam, vec = np.linalg.eig(M)
    nw, w = model.wheel.n, model.wheel.omega
    out = []
    for j in np.argsort(-lam.real):
        if lam[j].real <= 0 or lam[j].imag < 0:
            continue
        e = np.abs(vec[:nw, j]) ** 2 + (w * np.abs(vec[nw : 2 * nw, j])) ** 2
        lab = model.wheel.labels[int(np.argmax(e))]
        out.append((lab, float(lam[j].imag / (2 * np.pi)), float(lam[j].real)))
    return out


#: sensitivity variants: label -> settings (f_min_hz, rail loss-factor track key,
#: flip = sign of γ2 reversed, law = vertical contact law, rigid rail, no_vert = φ3 = 0,
#: relax_L_a = creep relaxation length in units of the Hertz semi-axis a)
SENSITIVITY_VARIANTS = {
    "all_modes": {},
    "fmin150": {"f_min_hz": 150.0},
    "fmin240": {"f_min_hz": 240.0},
    "all_modes_eta0.01": {"eta": "0.01"},
    "all_modes_eta0.02": {"eta": "0.02"},
    "fmin150_eta0.01": {"f_min_hz": 150.0, "eta": "0.01"},
    "fmin150_eta0.02": {"f_min_hz": 150.0, "eta": "0.02"},
    "all_modes_gamma2_flipped": {"flip": True},
    "fmin150_gamma2_flipped": {"f_min_hz": 150.0, "flip": True},
    "all_modes_hertz": {"law": "hertz"},
    "fmin150_hertz": {"f_min_hz": 150.0, "law": "hertz"},
    "all_modes_phi3_zero": {"no_vert": True},
    "fmin150_phi3_zero": {"f_min_hz": 150.0, "no_vert": True},
    "all_modes_rigid_rail": {"rigid": True},
    "fmin150_rigid_rail": {"f_min_hz": 150.0, "rigid": True},
    # creep relaxation of the lateral force (D3), L = relax_L_a · a, module card
    # (run 5 x longer: the relaxed roots grow 5-100 x slower)
    "fmin150_relax_L0.25a": {"f_min_hz": 150.0, "relax_L_a": 0.25, "t_end_factor": 5},
    "fmin150_relax_L1a": {"f_min_hz": 150.0, "relax_L_a": 1.0, "t_end_factor": 5},
    "fmin150_relax_L2a": {"f_min_hz": 150.0, "relax_L_a": 2.0, "t_end_factor": 5},
    "fmin150_relax_L4a": {"f_min_hz": 150.0, "relax_L_a": 4.0, "t_end_factor": 5},
    "fmin150_rigid_rail_relax_L2a": {
        "f_min_hz": 150.0,
        "rigid": True,
        "relax_L_a": 2.0,
        "t_end_factor": 5,
    },
}


def variant_model(base: Model, modes: dict, f_max_hz: float, tracks: dict, v: dict) -> Model:
    """Return the baseline model with one sensitivity variant applied (see SENSITIVITY_VARIANTS).

    Reversing γ2 is applied exactly as reversing φ3 of every wheel mode (mirroring
    direction 2 flips φ2, F2 and the rail's lateral B, C together; only the sign of
    φ2 φ3 relative to μ2(γ2) is left, module card).
    """
    w = load_wheel(modes, f_max_hz, f_min_hz=v.get("f_min_hz", 0.0))
    if v.get("flip") or v.get("no_vert"):
        w.phi = w.phi.copy()
        w.phi[:, 1] = 0.0 if v.get("no_vert") else -w.phi[:, 1]
    if v.get("rigid"):
        track = Track.rigid()
    else:
        key = v.get("eta", "0")
        if key not in tracks:
            raise ResultError(f"sensitivity: no track state space for rail loss factor {key}")
        track = tracks[key]
    return replace(base, wheel=w, track=track, vertical_law=v.get("law", base.vertical_law))


def sensitivity(
    modes,
    track,
    params,
    output,
    t_end_s: float = 0.5,
    track_variants: dict[str, str] | None = None,
    fig: str | None = None,
) -> Path:
    """Short transients + linear stability per variant; write JSON (and a figure).

    ``track_variants`` maps a rail loss factor label (e.g. "0.01") to a track
    state space computed with that ``rail.loss_factor`` (pipeline.track.stage); variants
    needing a missing one are skipped and listed under ``skipped``.
    """
    base, p, inputs = build(modes, track, params)
    modes_arr, _ = read_npz(modes)
    tracks = {"0": base.track}
    for key, path in (track_variants or {}).items():
        tracks[key] = load_track(read_npz(path)[0])
        inputs.append(path)
    fs = p["simulation.store_rate_hz"]
    f_max = p["simulation.f_max_hz"]
    c = base.contact.slope_0 * base.N / base.contact.law.V
    rows, skipped = [], []
    for name, v in SENSITIVITY_VARIANTS.items():
        if not v.get("rigid") and v.get("eta", "0") not in tracks:
            skipped.append(name)
            continue
        m = variant_model(base, modes_arr, f_max, tracks, v)
        tau = relaxation_time(m, v.get("relax_L_a", 0.0))
        stab = stability(m, tau)
        t_run = t_end_s * v.get("t_end_factor", 1)
        resp, dg, dt, _, _ = run_transient(m, p, t_end=t_run, tau_s=tau)
        q, qd, _ = modal_histories(m, dg, resp)
        a = analyse(m, resp, q, stab, fs, dg)
        lc = resp.t >= resp.t[-1] / 2
        part = modal_participation(m, q, qd, lc)
        unst = [e for e in stab if e["sigma_per_s"] > 0]
        rows.append(
            {
                "variant": name,
                **{k: v[k] for k in v},
                "n_modes": m.wheel.n,
                "creep_relaxation_time_s": tau,
                "t_end_s": t_run,
                "squeal_freq_hz": a["squeal_freq_hz"],
                "dominant_mode_energy": part[0][0],
                "dominant_mode_energy_share": part[0][2],
                "second_mode_energy": part[1][0] if len(part) > 1 else "",
                "nearest_mode_to_peak": a["peaks"][0][2] if a["peaks"] else "",
                "v_lat_wheel_rms_m_per_s": a["v_lat_wheel_rms_m_per_s"],
                "v_lat_rail_rms_m_per_s": a["v_lat_rail_rms_m_per_s"],
                "v_vert_wheel_rms_m_per_s": a["v_vert_wheel_rms_m_per_s"],
                "wheel_to_rail_lateral_rms": (
                    a["v_lat_wheel_rms_m_per_s"] / a["v_lat_rail_rms_m_per_s"]
                    if a["v_lat_rail_rms_m_per_s"] > 0
                    else None
                ),
                "limit_cycle_rms_drift": a["lc_rms_drift"],
                "unstable": [
                    [e["mode"], e["f_hz"], e["sigma_per_s"], e["share"]] for e in unst[:12]
                ],
                "unstable_axial_n0_modes": sorted(
                    {e["mode"] for e in unst if e["mode"].endswith("_0") and e["share"] > 0.8}
                ),
                "rail_alone_unstable": (
                    rail_friction_eigenvalues(m, tau_s=tau) if not v.get("rigid") else []
                ),
                "growth_rates_linear_vs_transient": [
                    [e["mode"], e["f_hz"], e["sigma_per_s"], e["sigma_transient_per_s"]]
                    for e in a["unstable"][:6]
                ],
            }
        )
    relax = {}
    prod = variant_model(base, modes_arr, f_max, tracks, {"f_min_hz": p["simulation.f_min_hz"]})
    a_m = base.contact.hertz.a
    for name, m in (("track", prod), ("rigid_rail", replace(prod, track=Track.rigid()))):
        for L in (0.0, 0.5, 1.0, 2.0, 4.0):
            roots = relaxed_stability(m, L * a_m / base.contact.law.V)
            relax[f"{name}_L{L:g}a"] = [list(r) for r in roots[:8]]
    f = np.geomspace(50.0, 6000.0, 400)
    mob = {k: rail_mobility(t, f) for k, t in tracks.items()}
    res = {
        "t_end_s": t_end_s,
        "negative_damping_N_s_per_m": c,
        "rail_impedance_threshold_m_per_N_s": 1.0 / abs(c),
        "variants": rows,
        "skipped": skipped,
        "creep_relaxation_f_min_hz": p["simulation.f_min_hz"],
        "creep_relaxation_unstable": relax,
        "mobility_f_hz": f.tolist(),
        **{f"rail_re_mobility_eta{k}_m_per_N_s": Y.real.tolist() for k, Y in mob.items()},
        "rail_im_mobility_eta0_m_per_N_s": mob["0"].imag.tolist(),
    }
    for k, Y in mob.items():  # frequency bands (on this grid) where |c| Re Y_rail > 1
        over = np.concatenate([[False], np.abs(c) * Y.real > 1, [False]]).astype(int)
        i0, i1 = np.flatnonzero(np.diff(over) == 1), np.flatnonzero(np.diff(over) == -1) - 1
        res[f"rail_negative_resistance_bands_eta{k}_hz"] = [
            [float(f[a]), float(f[b])] for a, b in zip(i0, i1, strict=True)
        ]
    out = write_json(output, res, provenance(inputs, {"t_end_s": t_end_s}))
    if fig:
        sensitivity_figure(res, Path(fig))
    return out


def sensitivity_figure(res: dict, path: Path) -> Path:
    """Two panels: |c| Re Y_rail against 1 (why), and wheel/rail lateral r.m.s. per variant."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pipeline.core.io import atomic_path

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [1, 1.4]})
    f = np.asarray(res["mobility_f_hz"])
    c = abs(res["negative_damping_N_s_per_m"])
    for key in sorted(k for k in res if k.startswith("rail_re_mobility_eta")):
        lab = key.removeprefix("rail_re_mobility_eta").removesuffix("_m_per_N_s")
        ax[0].semilogx(f, c * np.asarray(res[key]), label=f"η_rail = {lab}")
    # creep relaxation (module card): |c| Re[Y/(1 + iωτ)] for the relaxed variants, η = 0
    if "rail_im_mobility_eta0_m_per_N_s" in res:
        re0 = np.asarray(res["rail_re_mobility_eta0_m_per_N_s"])
        im0 = np.asarray(res["rail_im_mobility_eta0_m_per_N_s"])
        relaxed = [
            r
            for r in res["variants"]
            if r.get("creep_relaxation_time_s", 0.0) > 0 and not r.get("rigid")
        ]
        for i, r in enumerate(relaxed):
            wt = 2 * np.pi * f * r["creep_relaxation_time_s"]
            ax[0].semilogx(
                f,
                c * (re0 + wt * im0) / (1 + wt**2),
                lw=1.0,
                ls=":",
                color=plt.cm.plasma(i / max(len(relaxed), 1)),
                label=f"η = 0, relaxed L = {r['relax_L_a']:g} a",
            )
    ax[0].axhline(1.0, color="k", ls="--", lw=0.8)
    ax[0].set_xlabel("frequency (Hz)")
    ax[0].set_ylabel("|N dμ2/dγ / V| · Re Y_rail,lat (-)")
    ax[0].set_title(
        "rail under the friction contact (wheel held still):\n"
        "> 1: the friction's negative resistance exceeds the rail's",
        fontsize=9,
    )
    ax[0].legend(fontsize=7)
    ax[0].grid(alpha=0.3, which="both")
    rows = res["variants"]
    x = np.arange(len(rows))
    ax[1].bar(x - 0.2, [r["v_lat_wheel_rms_m_per_s"] for r in rows], 0.4, label="wheel")
    ax[1].bar(x + 0.2, [r["v_lat_rail_rms_m_per_s"] for r in rows], 0.4, label="rail")
    for i, r in enumerate(rows):
        if not r["unstable"]:
            lab = "stable"
        elif r["limit_cycle_rms_drift"] > 0.1:
            lab = "still\ngrowing"  # no limit cycle within the run
        else:
            lab = f"{r['squeal_freq_hz']:.0f} Hz\n({r['dominant_mode_energy'].replace('_', ',')})"
        ax[1].text(
            i,
            1.02 * max(r["v_lat_wheel_rms_m_per_s"], r["v_lat_rail_rms_m_per_s"]),
            lab,
            ha="center",
            va="bottom",
            fontsize=6,
        )
    ax[1].set_xticks(x, [r["variant"] for r in rows], rotation=60, ha="right", fontsize=7)
    ax[1].set_ylabel("lateral velocity r.m.s., limit cycle (m/s)")
    ax[1].set_title(
        f"squeal sensitivity ({res['t_end_s']} s transients, relaxed: longer, see t_end_s);"
        "\nlabel: peak frequency, wheel mode with most energy (limit cycle = 2nd half)",
        fontsize=9,
    )
    ax[1].legend()
    ax[1].grid(alpha=0.3, axis="y")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=150, format="png")
    plt.close(fig)
    return path


# --- command line --------------------------------------------------------------------


def cli(argv: list[str] | None = None) -> None:
    """Command line (``python -m pipeline.squeal.stage {run,bench,convergence} ...``)."""
    ap = argparse.ArgumentParser(
        prog="python -m pipeline.squeal.stage", description=__doc__.split("\n")[0]
    )
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name in ("run", "bench", "convergence", "sensitivity"):
        s = sub.add_parser(name)
        s.add_argument("--modes", required=True, help="results/modal/modes.npz")
        s.add_argument(
            "--track", default=None, help="results/track/statespace.npz (omit: rigid rail)"
        )
        s.add_argument("--params", default=str(PARAMS), help="params/curving.toml")
        s.add_argument(
            "-o",
            "--output",
            required=True,
            help="run: results/squeal/<scenario>/ ; bench/convergence: a JSON file",
        )
        if name == "run":
            s.add_argument(
                "--operating-point",
                default=None,
                help="operating case file whose [operating_point] keys replace the curving "
                "file's (e.g. params/paper_case.toml)",
            )
            s.add_argument(
                "--added-damping",
                default=None,
                help="added modal damping: a resolved scenario (results/scenarios/<name>.json, "
                "read with its provenance), the piezo summary with --case, or a TOML file of "
                "zeta_added_<m>_<n> or <m>_<n> keys",
            )
            s.add_argument(
                "--case",
                type=int,
                default=None,
                help="pick zeta_added_case<k>_<m>_<n> keys from --added-damping",
            )
            s.add_argument(
                "--wheel-ss",
                default=None,
                help="coupled wheel+shunt state space (results/coupled/<s>/wheel_ss.npz)",
            )
            s.add_argument("--f-max-hz", type=float, default=None, help="override f_max_hz")
            s.add_argument(
                "--f-min-hz", type=float, default=None, help="drop wheel modes below (Hz)"
            )
            s.add_argument("--dt-s", type=float, default=None)
            s.add_argument("--t-end-s", type=float, default=None)
            s.add_argument("--fig-dir", default=None, help="write Figs 13 and 14a here")
            s.add_argument(
                "--fig-suffix", default="", help="appended to the figure names (e.g. _as_printed)"
            )
            s.add_argument(
                "--relaxation-length-a",
                type=float,
                default=0.0,
                help="opt-in creep relaxation of the lateral force, L in units of the Hertz "
                "semi-axis a (tau = L/V); default 0: the paper's instantaneous law",
            )
        if name == "bench":
            s.add_argument("--window-s", type=float, default=0.01)
        if name == "sensitivity":
            s.add_argument("--t-end-s", type=float, default=0.5)
            s.add_argument(
                "--track-variant",
                action="append",
                default=[],
                metavar="ETA=PATH",
                help="track state space computed with rail.loss_factor = ETA (repeatable)",
            )
            s.add_argument("--fig", default=None, help="write the sensitivity figure here")
    a = ap.parse_args(argv)
    if a.cmd == "run":
        main(
            a.modes,
            a.track,
            a.params,
            a.output,
            a.added_damping,
            a.case,
            a.f_max_hz,
            a.dt_s,
            a.t_end_s,
            a.fig_dir,
            a.wheel_ss,
            a.f_min_hz,
            a.relaxation_length_a,
            a.operating_point,
            a.fig_suffix,
        )
    elif a.cmd == "bench":
        bench(a.modes, a.track, a.params, a.output, a.window_s)
    elif a.cmd == "sensitivity":
        tv = {}
        for item in a.track_variant:
            key, sep, path = item.partition("=")
            if not sep:
                raise ParameterError(f"--track-variant {item!r} must be ETA=PATH")
            tv[key] = path
        sensitivity(a.modes, a.track, a.params, a.output, a.t_end_s, tv, a.fig)
    else:
        convergence(a.modes, a.track, a.params, a.output)


if __name__ == "__main__":
    raise SystemExit(run(cli))
