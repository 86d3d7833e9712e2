"""Contact mechanics (pipeline.squeal.contact): Hertz, Kalker, the friction law of eq 7-9, eq 10."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from pipeline.core import materials
from pipeline.core.errors import ParameterError
from pipeline.squeal import contact as ct

STEEL = materials.Solid(E=200e9, nu=0.3, rho=7850.0)
RAIL = materials.Solid(E=210e9, nu=0.3, rho=7850.0)


def table1_state():
    return ct.contact_state(N=42e3, V=12.25, gamma0=5.91e-3, mu_stat=0.398, rolling_radius=0.46,
                            wheel_transverse_curvature=0.0, rail_crown_radius=0.3,
                            rail_longitudinal_curvature=0.0, wheel=STEEL, rail=RAIL)


# --- Hertz ---------------------------------------------------------------------------

def test_sphere_on_plane_closed_form():
    """Sphere of radius R on a plane: a = (3PR/4E*)^(1/3), δ = a²/R (Johnson eq 4.22-4.23)."""
    P, R = 1e4, 0.05
    Es = ct.contact_modulus(STEEL.E, STEEL.nu, RAIL.E, RAIL.nu)
    hz = ct.hertz(P, 1 / (2 * R), 1 / (2 * R), Es)
    a = (3 * P * R / (4 * Es)) ** (1 / 3)
    assert hz.a == pytest.approx(a, rel=1e-12)
    assert hz.b == pytest.approx(a, rel=1e-12)
    assert hz.delta == pytest.approx(a * a / R, rel=1e-12)
    assert hz.k_h == pytest.approx(1.5 * P / (a * a / R), rel=1e-12)
    assert hz.p0 == pytest.approx(3 * P / (2 * math.pi * a * a), rel=1e-12)


def test_equal_radii_crossed_cylinders_are_circular():
    """Two equal cylinders crossed at 90°: A = B = 1/(2R), a circle of the sphere's radius."""
    R, P = 0.3, 42e3
    Es = ct.contact_modulus(STEEL.E, STEEL.nu, RAIL.E, RAIL.nu)
    hz = ct.hertz(P, 0.5 * (1 / R + 0), 0.5 * (0 + 1 / R), Es)
    assert hz.a == pytest.approx(hz.b, rel=1e-12)
    assert hz.a == pytest.approx((3 * P * R / (4 * Es)) ** (1 / 3), rel=1e-12)


def _K(e):
    return quad(lambda t: 1 / math.sqrt(1 - e * e * math.sin(t) ** 2), 0, math.pi / 2,
                epsabs=1e-14, epsrel=1e-13)[0]


def _E(e):
    return quad(lambda t: math.sqrt(1 - e * e * math.sin(t) ** 2), 0, math.pi / 2,
                epsabs=1e-14, epsrel=1e-13)[0]


@pytest.mark.parametrize("ratio", [1.533, 3.0, 20.0])
def test_elliptic_contact_satisfies_johnson_relations(ratio):
    """The solved ellipse reproduces A, B and δ of Johnson §3.7 with independent quadrature."""
    P, A = 42e3, 1.087
    B = ratio * A
    Es = 1.1e11
    hz = ct.hertz(P, A, B, Es)
    c_maj, c_min = max(hz.a, hz.b), min(hz.a, hz.b)
    assert hz.a > hz.b              # A < B: the major axis lies in the rolling direction
    e = math.sqrt(1 - (c_min / c_maj) ** 2)
    K, E = _K(e), _E(e)
    p0 = 3 * P / (2 * math.pi * c_maj * c_min)
    A_chk = p0 * c_min / (Es * c_maj**2) * (K - E) / e**2
    B_chk = p0 * c_min / (Es * c_maj**2) * ((c_maj / c_min) ** 2 * E - K) / e**2
    assert A_chk == pytest.approx(A, rel=1e-8)
    assert B_chk == pytest.approx(B, rel=1e-8)
    assert hz.delta == pytest.approx(p0 * c_min * K / Es, rel=1e-8)


def test_hamrock_brewe_approximation():
    """Hamrock & Brewe (1983): a/b ≈ 1.0339 (R_y/R_x)^0.636 (within their stated ~3 %)."""
    hz = ct.hertz(42e3, 1.087, 3 * 1.087, 1.1e11)
    assert hz.a / hz.b == pytest.approx(1.0339 * 3**0.636, rel=0.03)


def test_table1_contact_is_plausible():
    """Wheel r = 0.46 m on a 300 mm crown at 42 kN: a few mm, k_h ~ 1 GN/m (Thompson 2009 §5)."""
    cs = table1_state()
    assert 4e-3 < cs.hertz.a < 7e-3 and 3e-3 < cs.hertz.b < 6e-3
    assert cs.hertz.a > cs.hertz.b
    assert 0.5e9 < cs.hertz.k_h < 2e9
    assert cs.G == pytest.approx(2 / (2.6 / 200e9 + 2.6 / 210e9), rel=1e-12)


# --- Kalker --------------------------------------------------------------------------

@pytest.mark.parametrize("a_over_b,nu,c22", [
    (1.0, 0.0, 3.40), (1.0, 0.25, 3.67), (1.0, 0.5, 3.98),
    (0.5, 0.0, 2.88), (0.1, 0.5, 2.53), (0.8, 0.25, 3.41),
    (2.0, 0.5, 5.56), (1 / 0.7, 0.25, 4.21), (10.0, 0.25, 12.8), (1 / 0.3, 0.0, 5.57),
])
def test_kalker_at_tabulated_points(a_over_b, nu, c22):
    assert ct.kalker_c22(a_over_b, nu) == pytest.approx(c22, rel=1e-12)


def test_kalker_interpolation_between_neighbours():
    lo, hi = ct.kalker_c22(1 / 0.8, 0.3), ct.kalker_c22(1 / 0.7, 0.3)
    mid = ct.kalker_c22(1 / 0.75, 0.3)
    assert lo < mid < hi
    n0, n1 = ct.kalker_c22(1 / 0.75, 0.25), ct.kalker_c22(1 / 0.75, 0.5)
    assert n0 < mid < n1


@pytest.mark.parametrize("bad", [0.05, 20.0, -1.0])
def test_kalker_out_of_table(bad):
    with pytest.raises(ParameterError):
        ct.kalker_c22(bad, 0.3)


# --- friction law --------------------------------------------------------------------

LAW = ct.FrictionLaw(V=12.25, mu_stat=0.398, K=172.0)


def test_small_creepage_is_linear_kalker():
    """Γ → 0: μ2 → K γ (Kalker's linear creep, eq 9 with eq 7's first term)."""
    g = 1e-7
    G = LAW.K * g / LAW.mu_stat                    # μ0 = μ_stat exactly at 1.2 µm/s
    assert LAW.mu2(g) == pytest.approx(LAW.K * g, rel=G)             # O(Γ) from linear
    assert LAW.mu2(g) == pytest.approx(LAW.K * g * (1 - G / 3 + G * G / 27), rel=1e-12)
    assert LAW.slope(0.0) == pytest.approx(LAW.K, rel=1e-12)


def test_saturation_above_gamma_3():
    """Γ ≥ 3: μ2 = μ0(γ) exactly (eq 7), so μ2 follows the falling μ0 of eq 8."""
    g = np.array([0.01, 0.02, 0.05, 0.2])
    assert np.all(LAW.Gamma(g) >= 3)
    np.testing.assert_allclose(LAW.mu2(g), LAW.mu0(g), rtol=1e-14)
    assert np.all(np.diff(LAW.mu2(g)) < 0)          # falling with sliding velocity
    assert np.all(LAW.slope(g) < 0)


def test_large_sliding_velocity_limit():
    """γV → ∞: μ0 → μ_stat (c1 + c2)/(2 γ V) → 0 (eq 8 expanded)."""
    g = 100.0                                       # 1225 m/s sliding: far outside any use
    v = g * LAW.V
    assert LAW.mu0(g) == pytest.approx(LAW.mu_stat * (0.138 + 6.9) / (2 * v), rel=1e-2)
    assert LAW.mu0(1e-9) == pytest.approx(LAW.mu_stat, rel=1e-14)   # static limit


def test_law_is_odd_and_slope_matches_differences():
    g = np.array([-0.02, -3e-3, -1e-4, 1e-4, 2e-3, 5.91e-3, 0.03])
    np.testing.assert_allclose(LAW.mu2(-g), -LAW.mu2(g), rtol=1e-14)
    h = 1e-8
    fd = (LAW.mu2(g + h) - LAW.mu2(g - h)) / (2 * h)
    np.testing.assert_allclose(LAW.slope(g), fd, rtol=1e-5, atol=1e-6)


def test_table1_state_has_falling_friction():
    """At Table 1's state the slope dμ2/dγ (hence dF2/dγ) is negative: the squeal source."""
    cs = table1_state()
    assert cs.slope_0 < 0
    assert 0 < cs.mu2_0 < 0.398
    assert cs.Gamma_0 == pytest.approx(cs.law.K * 5.91e-3 / cs.mu0_0)


# --- vertical force (eq 10) ------------------------------------------------------------

def test_vertical_force_loses_contact():
    N, k = 42e3, 1.06e9
    dy = np.array([-1e-3, -N / k, 0.0, 1e-6])
    F = ct.vertical_force(dy, N, k)
    assert np.all(F >= 0) and F[0] == 0 and F[1] == 0
    assert F[3] == pytest.approx(N + k * 1e-6)
    Fh = ct.vertical_force(dy, N, k, law="hertz")
    assert np.all(Fh >= 0) and Fh[2] == pytest.approx(N)
    h = 1e-10
    slope = (ct.vertical_force(h, N, k, "hertz") - ct.vertical_force(-h, N, k, "hertz")) / (2 * h)
    assert slope == pytest.approx(k, rel=1e-6)


# --- bad input -------------------------------------------------------------------------

@pytest.mark.parametrize("kw", [{"N": 0.0}, {"N": -5.0}, {"V": 0.0}, {"V": -1.0},
                                {"gamma0": 0.5}, {"gamma0": -1e-3}, {"gamma0": float("nan")},
                                {"rail_crown_radius": 0.0}])
def test_bad_input_one_line_error(kw):
    args = dict(N=42e3, V=12.25, gamma0=5.91e-3, mu_stat=0.398, rolling_radius=0.46,
                wheel_transverse_curvature=0.0, rail_crown_radius=0.3,
                rail_longitudinal_curvature=0.0, wheel=STEEL, rail=RAIL)
    args.update(kw)
    with pytest.raises(ParameterError) as exc:
        ct.contact_state(**args)
    assert "\n" not in str(exc.value)


def test_concave_overall_geometry_rejected():
    with pytest.raises(ParameterError, match="curvature"):
        ct.hertz(42e3, 1.0, -0.5, 1e11)
    with pytest.raises(ParameterError, match="vertical_law"):
        ct.vertical_force(0.0, 1.0, 1.0, law="cubic")
