"""Piezoceramic constants: strain-charge data → stress-charge form, rotated to the patch.

Constitutive relations (IEEE Std 176-1987, eq 4 and 13; Ikeda, Fundamentals of
Piezoelectricity, ch. 2), with S strain, T stress (Pa), E electric field (V/m),
D electric displacement (C/m²):

    strain-charge form   S = s^E T + dᵀ E,      D = d T + ε^T E
    stress-charge form   T = c^E S − eᵀ E,      D = e S + ε^S E

and the conversions used here (pure functions, tested by round trips):

    c^E = (s^E)⁻¹                     (Pa)
    e   = d c^E                       (C/m²)
    ε^S = ε^T − d c^E dᵀ = ε^T − e dᵀ (F/m)

Voigt order: 1 = 11, 2 = 22, 3 = 33, 4 = 23, 5 = 13, 6 = 12, with engineering
shear strains S4 = 2 S23 etc. (IEEE Std 176 §3.4); axis 3 is the poling axis.
Class 6mm (poled ceramic, transversely isotropic about 3): the non-zero data are
s11 = s22, s12, s13 = s23, s33, s44 = s55, s66 = 2 (s11 − s12); d31 = d32, d33,
d15 = d24; ε11 = ε22, ε33.

Material sets (``params/piezo.toml``): the paper's Table 5 gives s^E, d31 and
ε33^T; the constants it omits (d33, d15, ε11^T, ρ) come from the PZT-5A data set
of Erturk & Inman (2011), Table E.1. ``d31_source`` switches d31 between the
paper's −190e-12 C/N and the data set's −171e-12 C/N.

In the finite element forms the constants are used as full tensors, C_ijkl,
e_kij, ε_ij, rotated so that the local axis 3 lies along the patch's poling
direction: C'_ijkl = R_ia R_jb R_kc R_ld C_abcd, e'_kij = R_ka R_ib R_jc e_abc,
ε'_ij = R_ia R_jb ε_ab, with R's third column the poling unit vector.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.core.errors import ParameterError
from pipeline.core.params import Spec, flatten, read_toml, validate
from pipeline.core.paths import PARAMS

EPS0_F_M = 8.8541878128e-12  # vacuum permittivity (F/m), CODATA 2018
PIEZO = PARAMS / "piezo.toml"

# Voigt index → tensor index pair (0-based): 11, 22, 33, 23, 13, 12.
VOIGT = ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))

_COMPLIANCE = {
    "s11E_m2_N": Spec("m^2/N", 1e-12, 1e-10, "compliance s11 at constant E"),
    "s12E_m2_N": Spec("m^2/N", -1e-10, 0.0, "compliance s12 at constant E"),
    "s13E_m2_N": Spec("m^2/N", -1e-10, 0.0, "compliance s13 at constant E"),
    "s33E_m2_N": Spec("m^2/N", 1e-12, 1e-10, "compliance s33 at constant E"),
    "s44E_m2_N": Spec("m^2/N", 1e-12, 2e-10, "compliance s44 = s55 at constant E"),
}
_INSET = "radial inset of the patch centre from the rim face's outer edge; < 0: centred"
SCHEMA = {
    "material.d31_source": Spec("-", doc="paper | dataset", kind=str),
    **{f"material.paper.{k}": v for k, v in _COMPLIANCE.items()},
    "material.paper.s66E_m2_N": Spec("m^2/N", 1e-12, 2e-10,
                                     "printed s66, checked against 2(s11 - s12)"),
    "material.paper.eps33T_rel": Spec("-", 10.0, 1e5, "relative permittivity at constant stress"),
    "material.paper.d31_C_N": Spec("C/N", -1e-9, 0.0, "d31 (negative for PZT)"),
    **{f"material.dataset.{k}": v for k, v in _COMPLIANCE.items()},
    "material.dataset.d31_C_N": Spec("C/N", -1e-9, 0.0, "d31 (negative for PZT)"),
    "material.dataset.d33_C_N": Spec("C/N", 0.0, 2e-9, "d33"),
    "material.dataset.d15_C_N": Spec("C/N", 0.0, 2e-9, "d15"),
    "material.dataset.eps11T_rel": Spec("-", 10.0, 1e5, "relative permittivity ε11^T/ε0"),
    "material.dataset.eps33T_rel": Spec("-", 10.0, 1e5, "relative permittivity ε33^T/ε0"),
    "material.dataset.rho_kg_m3": Spec("kg/m^3", 1000.0, 20000.0, "density"),
    "patches.thickness_m": Spec("m", 1e-4, 0.1, "patch thickness t_p (Table 6)"),
    "patches.length_m": Spec("m", 1e-3, 1.0, "patch arc length L_p (Table 6)"),
    "patches.width_front_m": Spec("m", 1e-3, 0.3, "front patch radial width (Table 6)"),
    "patches.width_back_m": Spec("m", 1e-3, 0.3, "back patch radial width (Table 6)"),
    "patches.count_per_side": Spec("-", 1, 99, "patches per rim face", kind=int),
    "patches.angular_offset_rad": Spec("rad", -7.0, 7.0, "angle of patch 00"),
    "patches.radial_inset_front_m": Spec("m", -1.0, 0.3, _INSET),
    "patches.radial_inset_back_m": Spec("m", -1.0, 0.3, _INSET),
    "circuits.back_polarity": Spec("-", -1, 1, "sign of the back patch in its circuit", kind=int),
}


@dataclass(frozen=True)
class Piezo:
    """Piezoceramic in strain-charge form, crystal frame (axis 3 = poling), SI.

    Attributes
    ----------
    sE : (6, 6) compliance at constant field (m²/N), Voigt order above
    d : (3, 6) piezoelectric strain constants (C/N = m/V)
    epsT : (3, 3) permittivity at constant stress (F/m)
    rho : density (kg/m³)
    """

    sE: np.ndarray
    d: np.ndarray
    epsT: np.ndarray
    rho: float

    @property
    def cE(self) -> np.ndarray:
        """Stiffness at constant field c^E = (s^E)⁻¹ (Pa)."""
        return stiffness_from_compliance(self.sE)

    @property
    def e(self) -> np.ndarray:
        """Stress constants e = d c^E (C/m²)."""
        return e_from_d(self.d, self.cE)

    @property
    def epsS(self) -> np.ndarray:
        """Clamped permittivity ε^S = ε^T − d c^E dᵀ (F/m)."""
        return epsS_from_epsT(self.epsT, self.d, self.cE)

    @property
    def k31_sq(self) -> float:
        """Material coupling k31² = d31² / (s11^E ε33^T) (IEEE Std 176 Table 2)."""
        return self.d[2, 0] ** 2 / (self.sE[0, 0] * self.epsT[2, 2])

    @property
    def k33_sq(self) -> float:
        """Material coupling k33² = d33² / (s33^E ε33^T) (IEEE Std 176 Table 2)."""
        return self.d[2, 2] ** 2 / (self.sE[2, 2] * self.epsT[2, 2])


def compliance_6mm(s11: float, s12: float, s13: float, s33: float, s44: float) -> np.ndarray:
    """Return the (6, 6) Voigt compliance of class 6mm; s55 = s44, s66 = 2(s11 − s12)."""
    s = np.zeros((6, 6))
    s[0, 0] = s[1, 1] = s11
    s[0, 1] = s[1, 0] = s12
    s[0, 2] = s[2, 0] = s[1, 2] = s[2, 1] = s13
    s[2, 2] = s33
    s[3, 3] = s[4, 4] = s44
    s[5, 5] = 2.0 * (s11 - s12)
    return s


def d_6mm(d31: float, d33: float, d15: float) -> np.ndarray:
    """Return the (3, 6) strain constants of class 6mm: d31 = d32, d33, d15 = d24."""
    d = np.zeros((3, 6))
    d[2, 0] = d[2, 1] = d31
    d[2, 2] = d33
    d[0, 4] = d[1, 3] = d15
    return d


def stiffness_from_compliance(sE: np.ndarray) -> np.ndarray:
    """Return c^E = (s^E)⁻¹ (Pa); raise if s^E is not symmetric positive definite."""
    sE = np.asarray(sE, dtype=float)
    if not np.allclose(sE, sE.T, rtol=0, atol=1e-9 * np.abs(sE).max()):
        raise ParameterError("piezo compliance s^E is not symmetric")
    if np.linalg.eigvalsh(sE).min() <= 0:
        raise ParameterError("piezo compliance s^E is not positive definite "
                             "(check the signs in Table 5)")
    c = np.linalg.inv(sE)
    return 0.5 * (c + c.T)


def e_from_d(d: np.ndarray, cE: np.ndarray) -> np.ndarray:
    """Return e = d c^E (C/m²)."""
    return np.asarray(d) @ np.asarray(cE)


def d_from_e(e: np.ndarray, sE: np.ndarray) -> np.ndarray:
    """Return d = e s^E (C/N), the inverse of :func:`e_from_d`."""
    return np.asarray(e) @ np.asarray(sE)


def epsS_from_epsT(epsT: np.ndarray, d: np.ndarray, cE: np.ndarray) -> np.ndarray:
    """Return ε^S = ε^T − d c^E dᵀ (F/m); raise if not positive definite."""
    epsS = np.asarray(epsT) - np.asarray(d) @ np.asarray(cE) @ np.asarray(d).T
    epsS = 0.5 * (epsS + epsS.T)
    if np.linalg.eigvalsh(epsS).min() <= 0:
        raise ParameterError("piezo clamped permittivity ε^S is not positive definite "
                             "(coupling too strong for the given permittivity)")
    return epsS


def epsT_from_epsS(epsS: np.ndarray, e: np.ndarray, sE: np.ndarray) -> np.ndarray:
    """Return ε^T = ε^S + e s^E eᵀ (F/m), the inverse of :func:`epsS_from_epsT`."""
    return np.asarray(epsS) + np.asarray(e) @ np.asarray(sE) @ np.asarray(e).T


def voigt_to_tensor4(c: np.ndarray) -> np.ndarray:
    """Return C_ijkl (3, 3, 3, 3) of a Voigt stiffness c (6, 6) (engineering shears)."""
    C = np.zeros((3, 3, 3, 3))
    for a, (i, j) in enumerate(VOIGT):
        for b, (k, l) in enumerate(VOIGT):
            for p, q in {(i, j), (j, i)}:
                for r, s in {(k, l), (l, k)}:
                    C[p, q, r, s] = c[a, b]
    return C


def tensor4_to_voigt(C: np.ndarray) -> np.ndarray:
    """Return the Voigt stiffness (6, 6) of C_ijkl."""
    return np.array([[C[i, j, k, l] for (k, l) in VOIGT] for (i, j) in VOIGT])


def voigt_to_tensor3(e: np.ndarray) -> np.ndarray:
    """Return e_kij (3, 3, 3) of Voigt stress constants e (3, 6): T_ij = −e_kij E_k."""
    E = np.zeros((3, 3, 3))
    for a, (i, j) in enumerate(VOIGT):
        E[:, i, j] = e[:, a]
        E[:, j, i] = e[:, a]
    return E


def tensor3_to_voigt(E: np.ndarray) -> np.ndarray:
    """Return the Voigt (3, 6) form of e_kij."""
    return np.array([[E[k, i, j] for (i, j) in VOIGT] for k in range(3)])


def poling_rotation(axis: np.ndarray) -> np.ndarray:
    """Return a rotation R (3, 3) whose third column is the unit poling vector ``axis``.

    For a transversely isotropic material the choice of the other two columns
    does not matter.
    """
    p = np.asarray(axis, dtype=float)
    p = p / np.linalg.norm(p)
    helper = np.array([1.0, 0.0, 0.0]) if abs(p[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    a1 = np.cross(helper, p)
    a1 /= np.linalg.norm(a1)
    a2 = np.cross(p, a1)
    R = np.column_stack([a1, a2, p])
    return R


def rotated_tensors(mat: Piezo, axis) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (C_ijkl, e_kij, ε_ij) in the global frame for poling along ``axis``.

    ``axis`` is the unit vector of the local 3 axis in global coordinates
    (e.g. ±the axle direction for the wheel patches).
    """
    R = poling_rotation(axis)
    C = np.einsum("ia,jb,kc,ld,abcd->ijkl", R, R, R, R, voigt_to_tensor4(mat.cE))
    e = np.einsum("ka,ib,jc,abc->kij", R, R, R, voigt_to_tensor3(mat.e))
    eps = R @ mat.epsS @ R.T
    return C, e, eps


def from_params(values: dict, d31_source: str | None = None) -> Piezo:
    """Build the material from validated ``params/piezo.toml`` values.

    Table 5 (paper) supplies s^E, ε33^T and, when ``d31_source == "paper"``,
    d31; the data set supplies d33, d15, ε11^T and ρ always, and d31 when
    ``d31_source == "dataset"``.
    """
    src = d31_source if d31_source is not None else values["material.d31_source"]
    if src not in ("paper", "dataset"):
        raise ParameterError(f"material.d31_source = {src!r} must be 'paper' or 'dataset'")
    p = "material.paper."
    ds = "material.dataset."
    s66_printed = values[p + "s66E_m2_N"]
    s66 = 2.0 * (values[p + "s11E_m2_N"] - values[p + "s12E_m2_N"])
    if abs(s66_printed - s66) > 5e-3 * abs(s66):
        raise ParameterError(f"{p}s66E_m2_N = {s66_printed} differs from 2(s11 - s12) = {s66:.4g} "
                             "by more than 0.5 % (class 6mm)")
    sE = compliance_6mm(values[p + "s11E_m2_N"], values[p + "s12E_m2_N"], values[p + "s13E_m2_N"],
                        values[p + "s33E_m2_N"], values[p + "s44E_m2_N"])
    d31 = values[(p if src == "paper" else ds) + "d31_C_N"]
    d = d_6mm(d31, values[ds + "d33_C_N"], values[ds + "d15_C_N"])
    epsT = EPS0_F_M * np.diag([values[ds + "eps11T_rel"], values[ds + "eps11T_rel"],
                               values[p + "eps33T_rel"]])
    return Piezo(sE=sE, d=d, epsT=epsT, rho=values[ds + "rho_kg_m3"])


def dataset_material(values: dict) -> Piezo:
    """Return the pure data-set PZT-5A (Erturk & Inman Table E.1), all constants from it."""
    ds = "material.dataset."
    sE = compliance_6mm(*(values[ds + k] for k in ("s11E_m2_N", "s12E_m2_N", "s13E_m2_N",
                                                   "s33E_m2_N", "s44E_m2_N")))
    d = d_6mm(values[ds + "d31_C_N"], values[ds + "d33_C_N"], values[ds + "d15_C_N"])
    epsT = EPS0_F_M * np.diag([values[ds + "eps11T_rel"], values[ds + "eps11T_rel"],
                               values[ds + "eps33T_rel"]])
    return Piezo(sE=sE, d=d, epsT=epsT, rho=values[ds + "rho_kg_m3"])


def load(path: str | Path = PIEZO) -> dict:
    """Read and validate ``params/piezo.toml``; return the flat values."""
    return validate(flatten(read_toml(path)), SCHEMA, source=str(path))


def material(path: str | Path = PIEZO, d31_source: str | None = None) -> Piezo:
    """Return the patch material of ``path`` (optionally overriding ``d31_source``)."""
    return from_params(load(path), d31_source)
