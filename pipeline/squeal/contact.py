r"""Wheel/rail contact: Hertz ellipse, Kalker's C22, the falling friction law (paper eq 6-10).

Physics card
------------
Frame 1-2-3 of :mod:`pipeline.core.contracts`: 1 rolling, 2 lateral (toward the
field side), 3 vertical (down, into the rail).

**Hertz** (Johnson, *Contact Mechanics*, CUP 1985, §4.2 and §3.7 (ellipsoidal
pressure)). With the relative curvatures in the rolling (x = 1) and lateral
(y = 2) planes

    A = ½ (κ_w,1 + κ_r,1),   B = ½ (κ_w,2 + κ_r,2)            (1/m, convex > 0)

and the contact modulus 1/E* = (1 − ν_w²)/E_w + (1 − ν_r²)/E_r (Johnson eq 4.22),
the contact is an ellipse of semi-axes c_maj ≥ c_min, k = c_min/c_maj,
e² = 1 − k², the major axis along the direction of the smaller curvature. With
the complete elliptic integrals K(e), E(e) (scipy's ``ellipk(m = e²)``):

    A_max / A_min = [E(e)/k² − K(e)] / [K(e) − E(e)]        fixes e,
    c_maj³ = 3 P [K(e) − E(e)] / (2π E* A_min e²),
    δ = 3 P K(e) / (2π c_maj E*)                             (approach, m),
    p0 = 3 P / (2π a b).

For e → 0 these reduce to the sphere, c³ = 3 P R / (4 E*), δ = c²/R with
A = B = 1/(2R). Since P ∝ δ^{3/2}, the linearised contact stiffness at the
static load is k_h = dP/dδ = 3P/(2δ) (N/m), used in eq 10. ``a`` is the
semi-axis along 1 (rolling), ``b`` along 2 (lateral), as in eq 8-9.

**Kalker** (Kalker, *On the rolling contact of two elastic bodies in the
presence of dry friction*, PhD thesis, Delft 1967, Table 1; reprinted in
Kalker, *Three-dimensional elastic bodies in rolling contact*, Kluwer 1990,
Table E3): the lateral creep coefficient C22(g, ν), tabulated for
g = a/b = 0.1 … 1 and g = b/a = 1 … 0.1 and ν = 0, 0.25, 0.5 (a along the rolling
direction). Interpolated linearly in g within the branch and quadratically
(Lagrange through the three ν) in 1/C22, as Kalker's LINROL routine does.
Quasi-identical bodies: 1/G = ½ (1/G_w + 1/G_r), ν/G = ½ (ν_w/G_w + ν_r/G_r)
(Kalker 1990, §1.5).

**Friction** (paper eq 7-9, from its ref. [13]; μ_stat of Table 1 supersedes
eq 8's shear-strength formula: the paper prints both, and Table 1's value is the
one it uses). Sliding velocity v = γ V (m/s):

    μ0(γ) = μ_stat [1 − ½ exp(−c1/|γV|) − ½ exp(−c2/|γV|)],  c1 = 0.138, c2 = 6.9 m/s
    Γ = K γ / μ0,  K = G C22 a b / N                                   (eq 9)
    μ2 = sign(γ) μ0 f(|Γ|),  f(x) = x − x²/3 + x³/27 (x < 3),  f = 1 (x ≥ 3)   (eq 7)

The law is extended to γ < 0 as an odd function (friction opposes the slip).
For Γ → 0, μ2 → K γ (Kalker's linear creep); for |Γ| ≥ 3 it saturates at μ0(γ),
which falls with the sliding velocity: the source of the squeal instability.
f is C² at x = 3 (f' = f'' = 0), and μ0 is C^∞ at v = 0.

**Vertical force** (eq 10) with loss of contact: F3 = max(0, N + k_h Δy3) with
Δy3 = y3^w − y3^r (m); optionally the nonlinear Hertz law
F3 = N max(0, 1 + Δy3/δ0)^{3/2}, whose slope at Δy3 = 0 is k_h.

All functions take and return SI units; invalid input raises a one-line
:class:`~pipeline.core.errors.ParameterError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from pipeline.core.errors import ParameterError

# --- Kalker's table (Kalker 1967 Table 1 = Kalker 1990 Table E3): C22 -------------
# rows: g = 0.1, 0.2, ..., 1.0 ; columns: nu = 0, 0.25, 0.5
_KALKER_NU = (0.0, 0.25, 0.5)
_KALKER_G = np.round(np.arange(1, 11) / 10.0, 10)
#: C22 for a/b = g <= 1 (contact ellipse narrow in the rolling direction)
KALKER_C22_A_OVER_B = np.array([
    [2.51, 2.52, 2.53], [2.59, 2.63, 2.66], [2.68, 2.75, 2.81], [2.78, 2.88, 2.98],
    [2.88, 3.01, 3.14], [2.98, 3.14, 3.31], [3.09, 3.28, 3.48], [3.19, 3.41, 3.65],
    [3.29, 3.54, 3.82], [3.40, 3.67, 3.98],
])
#: C22 for b/a = g <= 1 (contact ellipse long in the rolling direction)
KALKER_C22_B_OVER_A = np.array([
    [10.7, 12.8, 16.0], [6.96, 8.14, 9.79], [5.57, 6.40, 7.51], [4.84, 5.48, 6.31],
    [4.37, 4.90, 5.56], [4.06, 4.50, 5.04], [3.82, 4.21, 4.67], [3.65, 3.99, 4.39],
    [3.51, 3.81, 4.16], [3.40, 3.67, 3.98],
])


def _require(cond: bool, msg: str) -> None:
    if not cond:
        raise ParameterError(msg)


def _positive(name: str, value: float, unit: str) -> float:
    value = float(value)
    _require(math.isfinite(value) and value > 0,
             f"{name} = {value} {unit} must be positive and finite")
    return value


# --- elastic constants ----------------------------------------------------------------

def contact_modulus(E1: float, nu1: float, E2: float, nu2: float) -> float:
    """Hertz contact modulus E* (Pa): 1/E* = (1−ν1²)/E1 + (1−ν2²)/E2 (Johnson 1985, eq 4.22)."""
    _positive("E1", E1, "Pa")
    _positive("E2", E2, "Pa")
    return 1.0 / ((1 - nu1**2) / E1 + (1 - nu2**2) / E2)


def combined_shear(E1: float, nu1: float, E2: float, nu2: float) -> tuple[float, float]:
    """Kalker's combined shear modulus G (Pa) and Poisson ratio ν (quasi-identical bodies).

    1/G = ½ (1/G1 + 1/G2), ν = ½ G (ν1/G1 + ν2/G2), G_i = E_i / (2(1+ν_i))
    (Kalker 1990, §1.5).
    """
    G1 = _positive("E1", E1, "Pa") / (2 * (1 + nu1))
    G2 = _positive("E2", E2, "Pa") / (2 * (1 + nu2))
    G = 2.0 / (1 / G1 + 1 / G2)
    nu = 0.5 * G * (nu1 / G1 + nu2 / G2)
    return G, nu


# --- Hertz -------------------------------------------------------------------------

@dataclass(frozen=True)
class Hertz:
    """Hertz contact ellipse (SI).

    Attributes
    ----------
    a, b
        Semi-axes along the rolling direction 1 and the lateral direction 2 (m).
    delta
        Normal approach at the load (m).
    k_h
        Linearised contact stiffness dP/dδ = 3P/(2δ) (N/m).
    p0
        Peak pressure (Pa).
    e
        Eccentricity of the ellipse, sqrt(1 − (minor/major)²) (-).
    """

    a: float
    b: float
    delta: float
    k_h: float
    p0: float
    e: float


def _ratio_of_curvatures(k: float) -> float:
    """A_max/A_min as a function of the axis ratio k = minor/major (Johnson 1985 §3.7)."""
    m = 1.0 - k * k
    K, E = ellipk(m), ellipe(m)
    return (E / (k * k) - K) / (K - E)


def hertz(P: float, A: float, B: float, E_star: float) -> Hertz:
    """Solve the Hertz elliptical contact (Johnson 1985, §4.2 with §3.7).

    Parameters
    ----------
    P
        Normal load (N), > 0.
    A, B
        Relative curvatures in the rolling (1) and lateral (2) planes (1/m),
        A = ½(κ_w1 + κ_r1), B = ½(κ_w2 + κ_r2); both > 0.
    E_star
        Contact modulus (Pa).
    """
    P = _positive("normal force N", P, "N")
    A = _positive("relative curvature A (rolling plane)", A, "1/m")
    B = _positive("relative curvature B (lateral plane)", B, "1/m")
    E_star = _positive("contact modulus E*", E_star, "Pa")
    lo, hi = min(A, B), max(A, B)
    ratio = hi / lo
    if ratio - 1.0 < 1e-9:  # circular contact: K = E = π/2, (K−E)/e² → π/4
        k, e = 1.0, 0.0
        c_maj = (3 * P / (8 * E_star * lo)) ** (1 / 3)
        Kint = math.pi / 2
    else:
        _require(ratio < 1e6,
                 f"curvature ratio B/A = {ratio:.3g} is outside the Hertz solver's range")
        k = brentq(lambda kk: _ratio_of_curvatures(kk) - ratio, 1e-5, 1 - 1e-10,
                   xtol=1e-15, rtol=1e-14)
        m = 1 - k * k
        e = math.sqrt(m)
        Kint, Eint = float(ellipk(m)), float(ellipe(m))
        c_maj = (3 * P * (Kint - Eint) / (2 * math.pi * E_star * lo * m)) ** (1 / 3)
    c_min = k * c_maj
    delta = 3 * P * Kint / (2 * math.pi * c_maj * E_star)
    a, b = (c_maj, c_min) if A <= B else (c_min, c_maj)
    return Hertz(a=a, b=b, delta=delta, k_h=1.5 * P / delta, p0=3 * P / (2 * math.pi * a * b), e=e)


# --- Kalker ------------------------------------------------------------------------

def kalker_c22(a_over_b: float, nu: float) -> float:
    """Kalker's lateral creep coefficient C22 (-) for a/b (a along rolling) and Poisson's ν.

    Linear in g = min(a/b, b/a) inside each branch of Kalker's table (0.1 ≤ g ≤ 1)
    and quadratic (Lagrange through ν = 0, 0.25, 0.5) in 1/C22. Exact at the
    tabulated points.
    """
    r = _positive("contact ellipse ratio a/b", a_over_b, "-")
    _require(0.0 <= nu <= 0.5, f"Poisson's ratio nu = {nu} is outside Kalker's table [0, 0.5]")
    table = KALKER_C22_A_OVER_B if r <= 1 else KALKER_C22_B_OVER_A
    g = r if r <= 1 else 1 / r
    _require(g >= 0.1 - 1e-12, f"contact ellipse ratio a/b = {r:.4g} is outside Kalker's table "
             "(0.1 <= a/b <= 10)")
    col = np.array([np.interp(g, _KALKER_G, table[:, j]) for j in range(3)])
    n0, n1, n2 = _KALKER_NU
    L0 = (nu - n1) * (nu - n2) / ((n0 - n1) * (n0 - n2))
    L1 = (nu - n0) * (nu - n2) / ((n1 - n0) * (n1 - n2))
    L2 = (nu - n0) * (nu - n1) / ((n2 - n0) * (n2 - n1))
    return float(1.0 / (L0 / col[0] + L1 / col[1] + L2 / col[2]))


# --- friction law (eq 7-9) ---------------------------------------------------------

def mu0_scalar(gamma: float, V: float, mu_stat: float, c1: float, c2: float) -> tuple[float, float]:
    """Eq 8: falling friction coefficient μ0 and dμ0/dγ at creepage γ (scalar, numba-safe).

    μ0 = μ_stat [1 − ½ e^{−c1/|γV|} − ½ e^{−c2/|γV|}]; V (m/s), c1, c2 (m/s).
    """
    v = abs(gamma * V)
    if v < 1e-300 or c1 / v > 700.0:
        e1, d1 = 0.0, 0.0
    else:
        e1 = math.exp(-c1 / v)
        d1 = e1 * c1 / (v * v)
    if v < 1e-300 or c2 / v > 700.0:
        e2, d2 = 0.0, 0.0
    else:
        e2 = math.exp(-c2 / v)
        d2 = e2 * c2 / (v * v)
    mu0 = mu_stat * (1.0 - 0.5 * e1 - 0.5 * e2)
    sgn = 1.0 if gamma >= 0 else -1.0
    dmu0 = -mu_stat * 0.5 * (d1 + d2) * V * sgn
    return mu0, dmu0


def mu2_scalar(gamma: float, V: float, mu_stat: float, K: float, c1: float, c2: float
               ) -> tuple[float, float]:
    """Eq 7 and 9: lateral friction coefficient μ2(γ) and its slope dμ2/dγ (scalar, numba-safe).

    K = G C22 a b / N (-); odd extension to γ < 0. Returns (μ2, dμ2/dγ).
    """
    # eq 8 inlined (same as mu0_scalar) so that numba can compile this function alone
    v = abs(gamma * V)
    e1 = 0.0 if v < 1e-300 or c1 / v > 700.0 else math.exp(-c1 / v)
    e2 = 0.0 if v < 1e-300 or c2 / v > 700.0 else math.exp(-c2 / v)
    mu0 = mu_stat * (1.0 - 0.5 * e1 - 0.5 * e2)
    sgn = 1.0 if gamma >= 0 else -1.0
    m0 = 0.0 if v < 1e-300 else -mu_stat * 0.5 * (e1 * c1 + e2 * c2) / (v * v) * V  # dμ0/d|γ| ≤ 0
    x = K * abs(gamma) / mu0                # |Γ|, eq 9
    if x < 3.0:
        f = x - x * x / 3.0 + x * x * x / 27.0
        fp = (1.0 - x / 3.0) ** 2
    else:
        f, fp = 1.0, 0.0
    mu2 = sgn * mu0 * f
    slope = m0 * (f - x * fp) + K * fp      # d/dγ of sign(γ) μ0 f(K|γ|/μ0), even in γ
    return mu2, slope


@dataclass(frozen=True)
class FrictionLaw:
    """The saturated falling-friction law of eq 7-9 (parameters SI).

    Attributes
    ----------
    V
        Train speed (m/s).
    mu_stat
        Static friction coefficient (-), Table 1.
    K
        G C22 a b / N (-): initial creep slope dμ2/dγ at γ = 0 (eq 9).
    c1, c2
        Velocity constants of eq 8 (m/s).
    """

    V: float
    mu_stat: float
    K: float
    c1: float = 0.138
    c2: float = 6.9

    def __post_init__(self):
        _positive("speed V", self.V, "m/s")
        _positive("mu_stat", self.mu_stat, "-")
        _positive("creep coefficient K = G C22 a b / N", self.K, "-")
        _positive("friction constant c1", self.c1, "m/s")
        _positive("friction constant c2", self.c2, "m/s")

    def mu0(self, gamma):
        """Eq 8: μ0(γ) (-), array-valued."""
        g = np.asarray(gamma, dtype=float)
        return np.vectorize(lambda x: mu0_scalar(x, self.V, self.mu_stat, self.c1, self.c2)[0])(g)

    def mu2(self, gamma):
        """Eq 7: μ2(γ) (-), array-valued."""
        g = np.asarray(gamma, dtype=float)
        args = (self.V, self.mu_stat, self.K, self.c1, self.c2)
        return np.vectorize(lambda x: mu2_scalar(x, *args)[0])(g)

    def slope(self, gamma):
        """dμ2/dγ (-), array-valued."""
        g = np.asarray(gamma, dtype=float)
        args = (self.V, self.mu_stat, self.K, self.c1, self.c2)
        return np.vectorize(lambda x: mu2_scalar(x, *args)[1])(g)

    def Gamma(self, gamma):
        """Eq 9: normalised creepage Γ = K γ / μ0 (-)."""
        return self.K * np.asarray(gamma, dtype=float) / self.mu0(gamma)


def vertical_force(dy3, N: float, k_h: float, law: str = "linear", delta0: float | None = None):
    """Eq 10 with loss of contact: F3 (N) from the relative vertical displacement Δy3 (m).

    ``law="linear"``: F3 = max(0, N + k_h Δy3); ``law="hertz"``: F3 = N max(0, 1 + Δy3/δ0)^{3/2}
    with δ0 = 3N/(2 k_h) the static Hertz approach (same slope k_h at Δy3 = 0).
    """
    _positive("normal force N", N, "N")
    _positive("contact stiffness k_h", k_h, "N/m")
    dy3 = np.asarray(dy3, dtype=float)
    if law == "linear":
        return np.maximum(0.0, N + k_h * dy3)
    if law == "hertz":
        d0 = 1.5 * N / k_h if delta0 is None else _positive("delta0", delta0, "m")
        return N * np.maximum(0.0, 1.0 + dy3 / d0) ** 1.5
    raise ParameterError(f"vertical_law = {law!r} must be 'linear' or 'hertz'")


@dataclass(frozen=True)
class ContactState:
    """Contact at the steady curving state (Table 1), SI.

    Attributes
    ----------
    hertz
        The Hertz ellipse at N.
    G, nu
        Combined shear modulus (Pa) and Poisson ratio (-).
    C22
        Kalker's lateral creep coefficient (-).
    law
        The friction law of eq 7-9.
    N, gamma0
        Static normal force (N) and steady lateral creepage (-).
    """

    hertz: Hertz
    G: float
    nu: float
    C22: float
    law: FrictionLaw
    N: float
    gamma0: float

    @property
    def mu2_0(self) -> float:
        """μ2 at the steady state (-)."""
        return mu2_scalar(self.gamma0, self.law.V, self.law.mu_stat, self.law.K, self.law.c1,
                          self.law.c2)[0]

    @property
    def slope_0(self) -> float:
        """dμ2/dγ at the steady state (-)."""
        return mu2_scalar(self.gamma0, self.law.V, self.law.mu_stat, self.law.K, self.law.c1,
                          self.law.c2)[1]

    @property
    def mu0_0(self) -> float:
        """μ0 at the steady state (-)."""
        return mu0_scalar(self.gamma0, self.law.V, self.law.mu_stat, self.law.c1, self.law.c2)[0]

    @property
    def Gamma_0(self) -> float:
        """Γ2 at the steady state (-), eq 9."""
        return self.law.K * self.gamma0 / self.mu0_0


#: admissible steady creepage: eq 8 is a fit for sliding velocities of
#: mm/s to ~1 m/s; a creepage above 10 % is gross sliding, not curving.
GAMMA_RANGE = (1e-6, 0.1)


def contact_state(N: float, V: float, gamma0: float, mu_stat: float, rolling_radius: float,
                  wheel_transverse_curvature: float, rail_crown_radius: float,
                  rail_longitudinal_curvature: float, wheel, rail,
                  c1: float = 0.138, c2: float = 6.9) -> ContactState:
    """Hertz, Kalker and the friction law at the curving state (Table 1).

    Parameters
    ----------
    N, V, gamma0, mu_stat
        Normal force (N), speed (m/s), steady lateral creepage (-), μ_stat (-).
    rolling_radius, rail_crown_radius
        Wheel rolling radius and rail head crown radius (m).
    wheel_transverse_curvature, rail_longitudinal_curvature
        1/m, convex positive (0: straight generator).
    wheel, rail
        :class:`pipeline.core.materials.Solid` of wheel and rail.
    """
    N = _positive("normal force N", N, "N")
    V = _positive("speed V", V, "m/s")
    _require(math.isfinite(gamma0) and GAMMA_RANGE[0] <= gamma0 <= GAMMA_RANGE[1],
             f"lateral creepage gamma_2 = {gamma0} is outside the valid range "
             f"[{GAMMA_RANGE[0]}, {GAMMA_RANGE[1]}]")
    R0 = _positive("rolling radius", rolling_radius, "m")
    Rc = _positive("rail crown radius", rail_crown_radius, "m")
    A = 0.5 * (1 / R0 + rail_longitudinal_curvature)
    B = 0.5 * (wheel_transverse_curvature + 1 / Rc)
    E_star = contact_modulus(wheel.E, wheel.nu, rail.E, rail.nu)
    hz = hertz(N, A, B, E_star)
    G, nu = combined_shear(wheel.E, wheel.nu, rail.E, rail.nu)
    C22 = kalker_c22(hz.a / hz.b, nu)
    law = FrictionLaw(V=V, mu_stat=mu_stat, K=G * C22 * hz.a * hz.b / N, c1=c1, c2=c2)
    return ContactState(hertz=hz, G=G, nu=nu, C22=C22, law=law, N=N, gamma0=gamma0)
