"""Parameter validation (pipeline.core.params): one-line errors naming the parameter."""

import pytest

from pipeline.core import materials
from pipeline.core.errors import ParameterError
from pipeline.core.params import Spec, load, validate

SCHEMA = {
    "rim.width_m": Spec("m", 0.05, 0.3, "rim width"),
    "count": Spec("-", 1, 99, "patch count", kind=int),
}


def test_valid_values_pass():
    assert validate({"rim.width_m": 0.135, "count": 15}, SCHEMA) == {
        "rim.width_m": 0.135,
        "count": 15,
    }


@pytest.mark.parametrize(
    "values, match",
    [
        ({"count": 15}, "missing parameter 'rim.width_m'"),
        ({"rim.width_m": 0.135, "count": 15, "extra": 1}, "unknown parameter 'extra'"),
        ({"rim.width_m": -0.1, "count": 15}, "rim.width_m = -0.1 m is outside"),
        ({"rim.width_m": 135.0, "count": 15}, "looks like millimetres"),
        ({"rim.width_m": "wide", "count": 15}, "not a number"),
        ({"rim.width_m": 0.135, "count": 15.5}, "must be an integer"),
    ],
)
def test_bad_values_name_the_parameter(values, match):
    with pytest.raises(ParameterError, match=match):
        validate(values, SCHEMA)


def test_toml_tables_become_dotted_keys(tmp_path):
    p = tmp_path / "w.toml"
    p.write_text("count = 3\n[rim]\nwidth_m = 0.135\n")
    assert load(p, SCHEMA)["rim.width_m"] == 0.135
    p.write_text("count = 3\n[rim\n")
    with pytest.raises(ParameterError, match="not valid TOML"):
        load(p, SCHEMA)


def test_materials_of_the_paper():
    steel = materials.solid("wheel_steel")
    assert (steel.E, steel.nu, steel.rho) == (200e9, 0.3, 7850.0)  # paper Table 2
    # Lamé constants against their definition for ν = 0.3: λ = 0.5769 E... μ = E/2.6
    assert steel.mu == pytest.approx(200e9 / 2.6)
    assert steel.lam == pytest.approx(200e9 * 0.3 / (1.3 * 0.4))
    assert materials.solid("rail_steel").E == 210e9  # paper Table 3
