"""The piezo wheel end to end (pipeline.piezo.run.stage) on coarse meshes.

Two models: the cyclic sector solved harmonic by harmonic (the production
path, h = 6) and the whole ring (h = 4, slow: `make test-slow`).
"""

import json

import numpy as np
import pytest


@pytest.fixture(scope="module", params=[
    pytest.param("cyclic"), pytest.param("full", marks=pytest.mark.slow)])
def summary(request, tmp_path_factory):
    from pipeline.piezo import run as piezo

    d = tmp_path_factory.mktemp("pz")
    out = d / "piezo" / "coupling.npz"
    if request.param == "cyclic":
        piezo.stage("geometry/wheel.toml", "params/piezo.toml", out, h_scale=6.0, cyclic=True,
                   modes_per_harmonic=5, full_fe_points=2, workers=2)
    else:
        piezo.stage("geometry/wheel.toml", "params/piezo.toml", out, h_scale=4.0, n_modes=40,
                   full_fe_points=3, cyclic=False)
    return json.loads((d / "piezo" / "summary.json").read_text())


def test_reduced_model_reproduces_open_circuit(summary):
    for mode in ("2_0", "3_0"):
        assert abs(summary[f"reduced_open_err_rel_dw2_{mode}"]) < 0.01
        # the strictly clamped C^S alone is far off: the residual capacitance matters
        assert abs(summary[f"reduced_open_err_rel_dw2_CSonly_{mode}"]) > 0.1


def test_full_fe_and_reduced_receptances_agree_near_the_peaks(summary):
    for mode in ("2_0", "3_0"):
        assert summary[f"full_vs_reduced_max_db_{mode}"] < 1.0


def test_polarity_adds_the_charges_and_CS_is_the_plate_value(summary):
    assert summary["polarity_charges_add_2_0"]
    assert 0.2 < summary["charge_ratio_back_front_2_0"] < 5
    # clamped patches: uniform field between full electrodes, C^S = ε33^S A / t
    assert summary["CS_circuit_F"] == pytest.approx(summary["CS_plate_formula_F"], rel=1e-3)
    assert summary["CS_circuit_F"] < summary["C_eff_circuit_F"] < summary["C_free_circuit_F"]
    assert summary["C_free_circuit_F"] < summary["CT_plate_formula_F"]


def test_K2_positive_and_design_consistent(summary):
    for m in (2, 3):
        K2 = summary[f"K2_{m}_0"]
        assert 1e-4 < K2 < 0.1
        fs, fo = summary[f"f_short_hz_{m}_0"], summary[f"f_open_hz_{m}_0"]
        assert fo > fs
        # L = 1/(C (δ ω_E)²), δ = √(1+K²)  ⇒ L C ω_E² (1 + K²) = 1
        L = summary[f"L_opt_RL_{m}_0_H"]
        C = summary["C_eff_circuit_F"]
        assert L * C * (2 * np.pi * fs) ** 2 * (1 + K2) == pytest.approx(1.0, rel=1e-9)
