"""Cyclic symmetry (pipeline.piezo_fe.cyclic_harmonic) against the full ring on the same mesh.

Slow (~1 min): `make convergence` or by hand. The full ring is built from the 15
rotated copies of the periodic sector mesh (geometry.patches.replicate_sector),
so both models have exactly the same discretisation: the (2,0) and (3,0)
short/open frequencies and K² must agree to solver precision (1e-8), not
merely within a discretisation tolerance.
"""

import numpy as np
import pytest

pytestmark = pytest.mark.slow


def test_cyclic_sector_equals_full_ring_on_the_same_mesh():
    from geometry import patches as gp
    from geometry import wheel
    from pipeline import piezo, shunt
    from pipeline import piezo_fe as pf
    from pipeline import piezo_material as pm

    wp = wheel.load_wheel("geometry/wheel.toml")
    pz = pm.load("params/piezo.toml")
    ms = gp.load_mesh(piezo.MESH_TOML)
    geo, _, a, _ = piezo.build_model(wp, pz, ms, 6.0, sector=True)
    sigma = -((2 * np.pi * 20.0) ** 2)
    full = gp.replicate_sector(geo, 15)
    _, a_full, _ = piezo.assemble_geo(full, pz)
    assert a_full.n_circuits == 15 and a_full.n_u < 15 * a.n_u
    sol = pf.modes_short_open(a_full, 16, sigma)
    fs = np.sqrt(np.abs(sol["short"][0])) / (2 * np.pi)
    fo = np.sqrt(np.abs(sol["open"][0])) / (2 * np.pi)
    for m in (2, 3):
        c = pf.modes_short_open(pf.cyclic_harmonic(a, geo["cut_faces"]["master"],
                                                   geo["cut_faces"]["slave"],
                                                   geo["sector_angle"], m), 4, sigma)
        s_c, o_c = np.sqrt(c["short"][0][:2]) / (2 * np.pi), np.sqrt(c["open"][0][:2]) / (2 * np.pi)
        # every eigenvalue of the real form comes twice (the cos and sin twins)
        assert s_c[1] == pytest.approx(s_c[0], rel=1e-9)
        i = np.argsort(abs(fs - s_c[0]))[:2]
        j = np.argsort(abs(fo - o_c[0]))[:2]
        assert fs[i] == pytest.approx(s_c, rel=1e-8)
        assert fo[j] == pytest.approx(o_c, rel=1e-8)
        k_full = shunt.K2_from_frequencies(fo[j[0]], fs[i[0]])
        assert shunt.K2_from_frequencies(o_c[0], s_c[0]) == pytest.approx(k_full, rel=1e-6)
