"""Material constants, read from ``params/materials.toml`` (SI units).

Isotropic elastic solids are described by Young's modulus E (Pa), Poisson's
ratio ν (-) and density ρ (kg/m³); the Lamé constants follow as
λ = Eν/((1+ν)(1−2ν)) and μ = E/(2(1+ν)) (e.g. Timoshenko & Goodier, Theory of
Elasticity, §6).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pipeline.core.errors import ParameterError
from pipeline.core.params import Spec, flatten, read_toml, validate
from pipeline.core.paths import PARAMS

MATERIALS = PARAMS / "materials.toml"
DATA_FILES = ("params/materials.toml",)  # read by every user of this module (Make prerequisite)

_SOLID = {
    "E_Pa": Spec("Pa", 1e9, 1e12, "Young's modulus"),
    "rho_kg_m3": Spec("kg/m^3", 100.0, 30000.0, "density"),
    "nu": Spec("-", 0.0, 0.499, "Poisson's ratio"),
}
_AIR = {
    "rho_kg_m3": Spec("kg/m^3", 0.1, 10.0, "density of air"),
    "c_m_s": Spec("m/s", 100.0, 1000.0, "speed of sound"),
    "p_ref_Pa": Spec("Pa", 1e-6, 1e-3, "reference sound pressure"),
}


@dataclass(frozen=True)
class Solid:
    """Isotropic linear elastic solid (SI)."""

    E: float
    nu: float
    rho: float

    @property
    def lam(self) -> float:
        """First Lamé constant λ (Pa)."""
        return self.E * self.nu / ((1 + self.nu) * (1 - 2 * self.nu))

    @property
    def mu(self) -> float:
        """Shear modulus μ = G (Pa)."""
        return self.E / (2 * (1 + self.nu))


@dataclass(frozen=True)
class Air:
    """Air at rest: density ρ0 (kg/m³), sound speed c0 (m/s), reference pressure (Pa)."""

    rho: float
    c: float
    p_ref: float


def _table(name: str, path: Path) -> dict:
    tree = read_toml(path)
    if name not in tree:
        raise ParameterError(f"{path}: no table [{name}]")
    return flatten(tree[name])


def solid(name: str, path: str | Path = MATERIALS) -> Solid:
    """Return the solid ``name`` (``wheel_steel``, ``rail_steel``) from the materials file."""
    v = validate(_table(name, Path(path)), _SOLID, f"{path} [{name}]")
    return Solid(E=v["E_Pa"], nu=v["nu"], rho=v["rho_kg_m3"])


def air(path: str | Path = MATERIALS) -> Air:
    """Return the air constants from the materials file."""
    v = validate(_table("air", Path(path)), _AIR, f"{path} [air]")
    return Air(rho=v["rho_kg_m3"], c=v["c_m_s"], p_ref=v["p_ref_Pa"])
