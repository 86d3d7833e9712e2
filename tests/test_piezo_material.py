"""Piezo material conversions (pipeline.piezo.material): round trips and published values."""

import numpy as np
import pytest

from pipeline.core.errors import ParameterError
from pipeline.piezo import material as pm


@pytest.fixture(scope="module")
def values():
    return pm.load()


@pytest.fixture(scope="module")
def ds(values):
    return pm.dataset_material(values)


def test_round_trips(values):
    mat = pm.from_params(values)
    sE, d, epsT = mat.sE, mat.d, mat.epsT
    np.testing.assert_allclose(np.linalg.inv(mat.cE), sE, rtol=1e-12, atol=1e-25)
    np.testing.assert_allclose(pm.d_from_e(mat.e, sE), d, rtol=1e-10, atol=1e-22)
    np.testing.assert_allclose(pm.epsT_from_epsS(mat.epsS, mat.e, sE), epsT, rtol=1e-10)
    C = pm.voigt_to_tensor4(mat.cE)
    np.testing.assert_array_equal(pm.tensor4_to_voigt(C), mat.cE)
    # major and minor symmetries of C_ijkl
    np.testing.assert_array_equal(C, C.transpose(1, 0, 2, 3))
    np.testing.assert_array_equal(C, C.transpose(2, 3, 0, 1))
    E3 = pm.voigt_to_tensor3(mat.e)
    np.testing.assert_array_equal(pm.tensor3_to_voigt(E3), mat.e)


def test_stress_charge_constants_match_published_pzt5a(ds):
    # Berlincourt et al. (1964) / Vernitron PZT-5A stress-charge constants as tabulated
    # e.g. in Ikeda, Fundamentals of Piezoelectricity, and the IEEE UFFC material tables:
    # c11E 12.1, c12E 7.54, c13E 7.52, c33E 11.1 (1e10 Pa); e31 -5.4, e33 15.8 C/m^2;
    # eps33S/eps0 830. The data sets are rounded to 3 digits and were measured on
    # different batches: a 3 % agreement is what the rounding of s^E allows
    # (c = s^-1 amplifies relative errors of s by the condition number ~ 5).
    c = ds.cE / 1e10
    assert c[0, 0] == pytest.approx(12.1, rel=0.03)
    assert c[0, 1] == pytest.approx(7.54, rel=0.03)
    assert c[0, 2] == pytest.approx(7.52, rel=0.03)
    assert c[2, 2] == pytest.approx(11.1, rel=0.03)
    assert ds.e[2, 0] == pytest.approx(-5.4, rel=0.03)
    assert ds.e[2, 2] == pytest.approx(15.8, rel=0.03)
    assert ds.epsS[2, 2] / pm.EPS0_F_M == pytest.approx(830, rel=0.03)


def test_uniaxial_reduction_gives_beam_constants(ds):
    # Erturk & Inman (2011) Table E.2 (Euler-Bernoulli beam): c11 = 1/s11E = 61.0 GPa,
    # e31 = d31/s11E = -10.4 C/m^2, eps33S = eps33T - d31^2/s11E = 13.3 nF/m. Recover them
    # from the 3D stress-charge form by imposing T2..T6 = 0 with E = (0, 0, E3):
    # a test of c^E, e and eps^S together (independent route).
    cE, e, epsS = ds.cE, ds.e, ds.epsS
    free = [1, 2, 3, 4, 5]
    # T = c S - e^T E; T_free = 0 -> S_free = c_ff^-1 (e_f^T E - c_f1 S1)
    A = np.linalg.inv(cE[np.ix_(free, free)])
    c11_bar = cE[0, 0] - cE[0, free] @ A @ cE[free, 0]
    e31_bar = e[2, 0] - cE[0, free] @ A @ e[2, free]
    eps33_bar = epsS[2, 2] + e[2, free] @ A @ e[2, free]
    assert c11_bar / 1e9 == pytest.approx(61.0, rel=2e-3)
    assert e31_bar == pytest.approx(-10.4, rel=5e-3)
    assert eps33_bar * 1e9 == pytest.approx(13.3, rel=5e-3)
    # and exactly the strain-charge expressions
    assert c11_bar == pytest.approx(1 / ds.sE[0, 0], rel=1e-10)
    assert eps33_bar == pytest.approx(ds.epsT[2, 2] - ds.d[2, 0] ** 2 / ds.sE[0, 0], rel=1e-10)


def test_rotation_about_poling_axis_is_invariant_and_maps_axis(values):
    mat = pm.from_params(values)
    C, e, eps = pm.rotated_tensors(mat, [0.0, 0.0, 1.0])
    np.testing.assert_allclose(pm.tensor4_to_voigt(C), mat.cE, rtol=1e-12, atol=1e-3)
    # poling along global y: e_yyy is e33, D_y from S_xx is e31 (x, z transverse)
    C, e, eps = pm.rotated_tensors(mat, [0.0, 1.0, 0.0])
    assert e[1, 1, 1] == pytest.approx(mat.e[2, 2], rel=1e-12)
    assert e[1, 0, 0] == pytest.approx(mat.e[2, 0], rel=1e-12)
    assert e[1, 2, 2] == pytest.approx(mat.e[2, 0], rel=1e-12)
    assert eps[1, 1] == pytest.approx(mat.epsS[2, 2], rel=1e-12)
    assert C[1, 1, 1, 1] == pytest.approx(mat.cE[2, 2], rel=1e-12)
    # reversed poling flips e, not C or eps
    C2, e2, eps2 = pm.rotated_tensors(mat, [0.0, -1.0, 0.0])
    np.testing.assert_allclose(e2, -e, atol=1e-9)
    np.testing.assert_allclose(C2, C, rtol=1e-9, atol=1e-2)


def test_d31_switch(values):
    paper = pm.from_params(values, "paper")
    data = pm.from_params(values, "dataset")
    assert paper.d[2, 0] == -190e-12 and data.d[2, 0] == -171e-12
    # k31^2 = d31^2/(s11 eps33T): 0.146 vs 0.118 (ratio (190/171)^2 = 1.235)
    assert paper.k31_sq / data.k31_sq == pytest.approx((190 / 171) ** 2, rel=1e-12)
    assert data.k31_sq == pytest.approx(0.1185, rel=2e-3)
    with pytest.raises(ParameterError, match="d31_source"):
        pm.from_params(values, "vendor")


def test_bad_material_is_a_clear_error(values, tmp_path):
    bad = dict(values)
    bad["material.paper.s66E_m2_N"] = 47.5e-12  # the printed S55 in S66's place
    with pytest.raises(ParameterError, match="s66E_m2_N"):
        pm.from_params(bad)
    with pytest.raises(ParameterError, match="positive definite"):
        s = pm.compliance_6mm(16.4e-12, -5.74e-12, -17e-12, 18.8e-12, 47.5e-12)
        pm.stiffness_from_compliance(s)
    p = tmp_path / "piezo.toml"
    p.write_text(pm.PIEZO.read_text().replace("s11E_m2_N = 16.4e-12", "s11E_m2_N = 16.4", 1))
    with pytest.raises(ParameterError, match="s11E_m2_N"):
        pm.load(p)
