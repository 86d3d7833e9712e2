"""The piezo wheel end to end (pipeline.piezo.run.stage) on coarse meshes.

Two models: the cyclic sector solved harmonic by harmonic (the production
path, h = 6) and the whole ring (h = 4, slow: `make test-slow`).
"""

import json

import numpy as np
import pytest
from reads import Reads, recording

from geometry import patches as gp
from pipeline.piezo import material as pm

#: the keys of params/piezo.toml and params/piezo_mesh.toml the stage read (filled by the fixture)
SEEN: set = set()


@pytest.fixture(scope="module", params=[
    pytest.param("cyclic"), pytest.param("full", marks=pytest.mark.slow)])
def summary(request, tmp_path_factory):
    d = tmp_path_factory.mktemp("pz")
    out = d / "piezo" / "coupling.npz"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(pm, "load", recording(pm.load, SEEN))
        mp.setattr(gp, "load_mesh", recording(gp.load_mesh, SEEN))
        _run_stage(request.param, out)
    return json.loads((d / "piezo" / "summary.json").read_text())


def _run_stage(kind, out):
    from pipeline.piezo import run as piezo

    if kind == "cyclic":
        piezo.stage("geometry/wheel.toml", "params/piezo.toml", out, h_scale=6.0, cyclic=True,
                   modes_per_harmonic=5, full_fe_points=2, workers=2)
    else:
        piezo.stage("geometry/wheel.toml", "params/piezo.toml", out, h_scale=4.0, n_modes=40,
                   full_fe_points=3, cyclic=False)


#: validated keys the stage does not read with the shipped d31_source = "paper": the data
#: set's d31 (read when d31_source = "dataset") and the data set's compliances and
#: eps33 (the pure PZT-5A of pipeline.piezo.material.dataset_material, which the
#: closed-form material tests use; the stage takes those constants from Table 5)
ALTERNATIVES = {"material.dataset.d31_C_N", "material.dataset.eps33T_rel",
                *(f"material.dataset.s{ij}E_m2_N" for ij in ("11", "12", "13", "33", "44"))}


def test_every_piezo_key_the_schemas_validate_is_read(summary):
    assert pm.load()["material.d31_source"] == "paper"
    unread = (set(pm.SCHEMA) | set(gp.MESH_SCHEMA)) - SEEN
    assert unread == ALTERNATIVES
    seen = set()
    values = Reads(pm.load(), seen=seen)
    pm.from_params(values, "dataset")
    pm.dataset_material(values)
    assert ALTERNATIVES <= seen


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
