"""The full-ring model from one cyclic sector (pipeline.piezo.cyclic) against the full ring.

Both models are built on the SAME mesh: the full ring is the N = 15 rotated copies
of the periodic sector mesh (geometry.patches.replicate_sector), so every
quantity must agree to solver precision, not merely within a discretisation
tolerance. Coarse member h = 8 of params/piezo_mesh.toml (a few thousand dofs per
sector). Tolerances: eigenvalues from shift-invert Lanczos to ~1e-10 relative
(1e-8 asserted); derived static quantities (C_free, ρ, h_res; a residual is a
difference of terms ~1e3 times larger) 1e-6.
"""

import numpy as np
import pytest

H_SCALE = 8.0
SIGMA = -((2 * np.pi * 20.0) ** 2)


@pytest.fixture(scope="module")
def models():
    from geometry import patches as gp
    from geometry import wheel
    from pipeline.piezo import fe as pf
    from pipeline.piezo import material as pm
    from pipeline.piezo import model as piezo
    from pipeline.piezo import solve

    wp = wheel.load_wheel("geometry/wheel.toml")
    pz = pm.load("params/piezo.toml")
    ms = gp.load_mesh(piezo.MESH_TOML)
    geo, mesh, a, _ = piezo.build_model(wp, pz, ms, H_SCALE, sector=True)
    ring, labels, full_fe_cyc = solve.model_cyclic(a, geo, mesh, 2, SIGMA, workers=2)
    full = gp.replicate_sector(geo, 15)
    mf, af, _ = piezo.assemble_geo(full, pz)
    ring_f, labels_f, full_fe = solve.model_full(af, full, mf, len(ring.lam_s), SIGMA)
    return {"ring": ring, "labels": labels, "full_fe_cyc": full_fe_cyc, "ring_f": ring_f,
            "labels_f": labels_f, "full_fe": full_fe, "pf": pf, "sector": (a, geo)}


def _rel(a, b):
    return np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b))


def test_frequencies_and_capacitances_equal_the_full_ring(models):
    r, f = models["ring"], models["ring_f"]
    n = len(r.lam_s)
    assert n > 12  # several harmonics, twins included
    assert np.max(np.abs(r.lam_s - f.lam_s[:n]) / (np.abs(f.lam_s[:n]) + abs(SIGMA))) < 1e-8
    no = 12
    assert np.max(np.abs(r.lam_o[:no] - f.lam_o[:no]) / (np.abs(f.lam_o[:no]) + abs(SIGMA))) < 1e-8
    assert _rel(r.CS, f.CS) < 1e-10
    assert _rel(r.C_free, f.C_free) < 1e-6


def test_coupling_and_residuals_equal_the_full_ring(models):
    """Θ, φ_c of twins are defined up to a rotation in the twin plane: compare invariants."""
    r, f = models["ring"], models["ring_f"]
    n = len(r.lam_s)

    def gram(R):  # Σ_modes [Θ, φ_c]ᵀ [Θ, φ_c] / (ω² − σ): invariant under twin rotations
        X = np.hstack([R.Theta[:n], R.phi_c[:n, :1] * 1e3])
        return X.T @ (X / (R.lam_s[:n] - SIGMA)[:, None])

    assert _rel(gram(r), gram(f)) < 1e-6
    assert _rel(r.rho, f.rho) < 1e-6
    assert r.h_res == pytest.approx(f.h_res, rel=1e-5)


def test_labels_equal_the_full_ring(models):
    m, n, fam, _ = models["labels"]
    mf, nf, famf, _ = models["labels_f"]
    k = len(m)
    got = sorted(zip(m, n, fam, strict=True))
    ref = sorted(zip(mf[:k], nf[:k], famf[:k], strict=True))
    assert [g for g in got if g[2] != "rigid"] == [g for g in ref if g[2] != "rigid"]
    assert (2, 0, "axial") in got and (3, 0, "axial") in got


def test_shunted_receptances_equal_the_full_ring(models):
    """Reduced model with different shunts per circuit (case 4 style), and the full FE (case 1)."""
    from pipeline.piezo import shunt

    r, f = models["ring"], models["ring_f"]
    n = len(r.lam_s)
    w = 2 * np.pi * np.linspace(300.0, 1000.0, 7)
    R = np.where(np.arange(15) % 2 == 0, 5e3, 2e3)
    L = np.where(np.arange(15) % 2 == 0, 20.0, 2.8)
    Y = shunt.admittance(R, L)
    H = []
    for R_ in (r, f):
        C_eff = R_.C_free - R_.Theta[:n].T @ (R_.Theta[:n] / (R_.lam_s[:n] - SIGMA)[:, None])
        H.append(shunt.reduced_receptance(w, R_.lam_s[:n], R_.Theta[:n], C_eff, Y,
                                       R_.phi_c[:n, 0], R_.phi_c[:n, 0], rho=R_.rho,
                                       h_res=R_.h_res))
    assert _rel(H[0], H[1]) < 1e-6
    Y1 = shunt.admittance(np.full(15, 5e3), np.full(15, 20.0))
    w1 = w[[0, 3]]
    assert _rel(models["full_fe_cyc"](w1, Y1), models["full_fe"](w1, Y1)) < 1e-7
    with pytest.raises(ValueError, match="identical"):
        models["full_fe_cyc"](w1, Y)


def test_too_few_modes_per_harmonic_is_a_clear_error_and_writes_nothing(tmp_path):
    """K² is asked for every axial n = 0 mode below fmax_K_hz: an incomplete set must stop."""
    from pipeline.core.errors import ParameterError
    from pipeline.piezo import run as piezo

    out = tmp_path / "piezo" / "coupling.npz"
    with pytest.raises(ParameterError, match="modes-per-harmonic"):
        piezo.stage("geometry/wheel.toml", "params/piezo.toml", out, h_scale=H_SCALE,
                   cyclic=True, modes_per_harmonic=2, full_fe_points=0,
                   workers=1)
    assert not any(tmp_path.rglob("*.*"))


@pytest.mark.parametrize("k", [0, 2])
def test_the_harmonic_tolerance_leaves_k2_and_coupling_at_rounding_level(models, k):
    """The production ARPACK tolerance against machine precision (tol = 0), harmonic by harmonic.

    Eigenvalue error ~ residual² / gap (Parlett §11-7): K² = (ω_D² − ω_E²)/ω_E² to 1e-9
    relative, and Θ (from the eigenvectors, error ~ residual) to 1e-6.
    """
    from pipeline.piezo import cyclic as pcy

    a, geo = models["sector"]
    n = 3 + pcy.RIGID.get(k, 0)
    loose = pcy.solve_harmonic(a, geo, k, n, SIGMA)
    tight = pcy.solve_harmonic(a, geo, k, n, SIGMA, tol=0.0)
    el = slice(pcy.RIGID.get(k, 0), n)
    j = np.argmax(tight["mac"], axis=1)[el]  # the open-circuit partner of each mode

    def k2(h):
        return (h["lam_o"][j] - h["lam_s"][el]) / h["lam_s"][el]

    assert np.all(k2(tight) > 0)
    assert np.max(np.abs(k2(loose) - k2(tight)) / k2(tight)) < 1e-9
    assert np.max(np.abs(np.abs(loose["theta"][el]) - np.abs(tight["theta"][el]))) < (
        1e-6 * np.max(np.abs(tight["theta"][el])))
