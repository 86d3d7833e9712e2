"""Beam section properties by finite elements (scikit-fem, P2 triangles). Pure functions.

Physics card
------------
Section in the (y, z) plane (m): y lateral, z vertical; primes denote
coordinates relative to the centroid (y_c, z_c).

* Area and centroid: A = ∫ dA, y_c = ∫ y dA / A, z_c = ∫ z dA / A.
* Second moments about centroidal axes: I_vert = ∫ z'² dA (vertical bending,
  the rail's "I_y"), I_lat = ∫ y'² dA (lateral bending, "I_z"), I_yz = ∫ y'z' dA.
* Saint-Venant torsion (Timoshenko & Goodier, Theory of Elasticity, 3rd ed.,
  §104-105): warping u_x = θ' ψ(y', z') with ∇²ψ = 0 in the section and
  ∂ψ/∂n = z' n_y − y' n_z on its boundary (traction-free). Weak form, for all v:
  ∫ ∇ψ·∇v dA = ∫ (z' ∂v/∂y − y' ∂v/∂z) dA (the right side is the divergence
  theorem applied to v (z', −y'), whose divergence is zero). Pure Neumann: ψ
  is fixed by ∫ψ dA = 0. Torsion constant
  J = ∫ (y'² + z'² + y' ∂ψ/∂z − z' ∂ψ/∂y) dA.
* Shear centre (Trefftz definition, independent of ν; Pilkey, Analysis and
  Design of Elastic Beams, 2002, §6.3): the warping function about a pole S,
  ψ_S = ψ − z_s y' + y_s z' + c, is orthogonal to y' and z':
  ∫ψ_S y' = ∫ψ_S z' = 0 (a 2×2 system for y_s, z_s); c makes ∫ψ_S = 0.
  Warping constant Γ = ∫ ψ_S² dA (m⁶).
* Timoshenko shear coefficients (energy definition: Cowper 1966 discussion;
  Pilkey 2002 §6.4): Saint-Venant flexure by a shear force V along a
  principal axis. With g = V/I, the shear stress τ = g b, where b satisfies
  div b = −s (s the coordinate along V), curl b = ∂b_z/∂y − ∂b_y/∂z =
  ±ν/(1+ν) t (t the other coordinate; Beltrami-Michell compatibility, no twist)
  and b·n = 0 on the boundary. Write b = ∇χ + a with the particular field
  a = (0, −z'²/2 + ν y'²/(2(1+ν))) for V along z (and y ↔ z for V along y);
  χ solves ∫ ∇χ·∇v = −∫ a·∇v + ∫ s v. The energy equivalence
  ∫ |τ|²/(2G) dA = V²/(2 κ G A) gives κ = I² / (A ∫ |b|² dA).
  Checks: κ = 5/6 for a rectangle at ν = 0 (parabolic shear stress), and
  κ = 6(1+ν)²/(7+12ν+4ν²) for a solid circle.

Inputs: node coordinates (n, 2) m, triangles (m, 3), Poisson's ratio ν.
Outputs: :class:`Properties` (SI).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import scipy.sparse as sp
from skfem import Basis, BilinearForm, ElementTriP2, Functional, LinearForm, MeshTri, solve
from skfem.helpers import dot, grad

from pipeline.core.errors import ParameterError


@dataclass(frozen=True)
class Properties:
    """Section properties (SI). Coordinates as given to :func:`properties`."""

    area_m2: float
    centroid_y_m: float
    centroid_z_m: float
    I_vertical_bending_m4: float   # ∫ z'² dA
    I_lateral_bending_m4: float    # ∫ y'² dA
    I_yz_m4: float
    polar_m4: float                # ∫ (y'² + z'²) dA about the centroid
    J_torsion_m4: float
    shear_centre_y_m: float
    shear_centre_z_m: float
    warping_constant_m6: float
    kappa_vertical: float          # shear coefficient for a vertical shear force (along z)
    kappa_lateral: float           # shear coefficient for a lateral shear force (along y)

    def as_dict(self) -> dict:
        """Return the properties as a flat dict of floats."""
        return {k: float(v) for k, v in asdict(self).items()}


@BilinearForm
def _laplace(u, v, w):
    return dot(grad(u), grad(v))


@BilinearForm
def _mass(u, v, w):
    return u * v


def _check_mesh(points: np.ndarray, triangles: np.ndarray) -> None:
    if points.ndim != 2 or points.shape[1] != 2 or len(points) < 3:
        raise ParameterError("section: points must be an (n, 2) array of (y, z) in m")
    if triangles.ndim != 2 or triangles.shape[1] != 3 or len(triangles) == 0:
        raise ParameterError("section: triangles must be an (m, 3) integer array")
    if triangles.min() < 0 or triangles.max() >= len(points):
        raise ParameterError("section: a triangle refers to a node that does not exist")
    a = points[triangles[:, 1]] - points[triangles[:, 0]]
    b = points[triangles[:, 2]] - points[triangles[:, 0]]
    area = 0.5 * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    if np.any(np.abs(area) <= 1e-14 * max(np.ptp(points, axis=0)) ** 2):
        raise ParameterError("section: degenerate (zero-area) triangle in the mesh")


def _neumann_solve(basis: Basis, K, rhs: np.ndarray, ones: np.ndarray) -> np.ndarray:
    """Solve the pure-Neumann problem K u = rhs with ∫u dA = 0 (Lagrange multiplier)."""
    n = K.shape[0]
    c = sp.csr_matrix(ones.reshape(1, n))
    A = sp.bmat([[K, c.T], [c, None]], format="csr")
    x = solve(A, np.concatenate([rhs, [0.0]]))
    return x[:n]


def _basis(points: np.ndarray, triangles: np.ndarray, nu: float) -> Basis:
    """P2 basis (4th-order quadrature) on the used nodes, triangles counter-clockwise."""
    _check_mesh(points, triangles)
    used = np.unique(triangles)  # a sub-region may leave nodes unused: drop them
    remap = np.full(len(points), -1)
    remap[used] = np.arange(len(used))
    points, triangles = points[used], remap[triangles]
    if not 0.0 <= nu < 0.5:
        raise ParameterError(f"section: Poisson's ratio nu = {nu} is outside [0, 0.5)")
    a = points[triangles[:, 1]] - points[triangles[:, 0]]
    b = points[triangles[:, 2]] - points[triangles[:, 0]]
    cw = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] < 0
    triangles = triangles.copy()
    triangles[cw] = triangles[cw][:, [0, 2, 1]]
    mesh = MeshTri(points.T.copy(), triangles.T.copy())
    return Basis(mesh, ElementTriP2(), intorder=4)


def _torsion(basis: Basis, K, ones, yc: float, zc: float):
    """Saint-Venant warping function ψ about the centroid (interpolated) and J."""
    @LinearForm
    def torsion_rhs(v, w):
        y, z = w.x[0] - yc, w.x[1] - zc
        return z * grad(v)[0] - y * grad(v)[1]

    psi = _neumann_solve(basis, K, torsion_rhs.assemble(basis), ones)
    gpsi = basis.interpolate(psi)

    @Functional
    def torsion_J(w):
        y, z = w.x[0] - yc, w.x[1] - zc
        return y**2 + z**2 + y * grad(w["psi"])[1] - z * grad(w["psi"])[0]

    return gpsi, float(torsion_J.assemble(basis, psi=gpsi))


def _shear_centre(basis: Basis, gpsi, A, yc, zc, Iv, Il, Iyz):
    """Shear centre offsets (y_s, z_s) from the centroid (Trefftz) and the warping constant."""
    Qy = float(Functional(lambda w: w["psi"] * (w.x[0] - yc)).assemble(basis, psi=gpsi))
    Qz = float(Functional(lambda w: w["psi"] * (w.x[1] - zc)).assemble(basis, psi=gpsi))
    # Qy - z_s Il + y_s Iyz = 0 ;  Qz - z_s Iyz + y_s Iv = 0
    ys, zs = np.linalg.solve(np.array([[Iyz, -Il], [Iv, -Iyz]]), np.array([-Qy, -Qz]))

    @Functional
    def warp2(w):
        y, z = w.x[0] - yc, w.x[1] - zc
        return (w["psi"] - zs * y + ys * z) ** 2

    @Functional
    def warp1(w):
        y, z = w.x[0] - yc, w.x[1] - zc
        return w["psi"] - zs * y + ys * z

    mean = float(warp1.assemble(basis, psi=gpsi)) / A
    gamma = float(warp2.assemble(basis, psi=gpsi)) - A * mean**2
    return ys, zs, gamma


def _kappa(basis: Basis, K, ones, nu: float, A, yc, zc, second_moment, along_z: bool) -> float:
    """Timoshenko shear coefficient for a shear force along z (or y) (module card)."""
    beta = nu / (2 * (1 + nu))

    def a_field(y, z):
        if along_z:
            return 0.0 * y, -(z**2) / 2 + beta * y**2
        return -(y**2) / 2 + beta * z**2, 0.0 * y

    @LinearForm
    def rhs(v, w):
        y, z = w.x[0] - yc, w.x[1] - zc
        ay, az = a_field(y, z)
        s = z if along_z else y
        return -(ay * grad(v)[0] + az * grad(v)[1]) + s * v

    chi = _neumann_solve(basis, K, rhs.assemble(basis), ones)

    @Functional
    def energy(w):
        y, z = w.x[0] - yc, w.x[1] - zc
        ay, az = a_field(y, z)
        by = grad(w["chi"])[0] + ay
        bz = grad(w["chi"])[1] + az
        return by**2 + bz**2

    return second_moment**2 / (A * float(energy.assemble(basis, chi=basis.interpolate(chi))))


def properties(points: np.ndarray, triangles: np.ndarray, nu: float) -> Properties:
    """Compute all section properties on a triangle mesh (P2 elements, 4th-order quadrature).

    Parameters
    ----------
    points : (n, 2) node coordinates (y, z), m
    triangles : (m, 3) node indices
    nu : Poisson's ratio (enters the shear coefficients only)
    """
    basis = _basis(np.asarray(points, dtype=float), np.asarray(triangles, dtype=int), nu)

    def integral(f) -> float:
        return float(Functional(lambda w: f(w.x[0], w.x[1])).assemble(basis))

    A = integral(lambda y, z: 1.0 + 0 * y)
    yc = integral(lambda y, z: y) / A
    zc = integral(lambda y, z: z) / A
    Iv = integral(lambda y, z: (z - zc) ** 2)
    Il = integral(lambda y, z: (y - yc) ** 2)
    Iyz = integral(lambda y, z: (y - yc) * (z - zc))

    K = _laplace.assemble(basis)
    ones = LinearForm(lambda v, w: v).assemble(basis)
    gpsi, J = _torsion(basis, K, ones, yc, zc)
    ys, zs, gamma = _shear_centre(basis, gpsi, A, yc, zc, Iv, Il, Iyz)
    # Timoshenko shear coefficients (principal axes required)
    if abs(Iyz) > 1e-6 * np.sqrt(Iv * Il):
        raise ParameterError("section: shear coefficients need y and z to be principal axes "
                             f"(I_yz = {Iyz:.3e} m^4)")
    return Properties(
        area_m2=A, centroid_y_m=yc, centroid_z_m=zc,
        I_vertical_bending_m4=Iv, I_lateral_bending_m4=Il, I_yz_m4=Iyz, polar_m4=Iv + Il,
        J_torsion_m4=J, shear_centre_y_m=yc + ys, shear_centre_z_m=zc + zs,
        warping_constant_m6=gamma,
        kappa_vertical=_kappa(basis, K, ones, nu, A, yc, zc, Iv, True),
        kappa_lateral=_kappa(basis, K, ones, nu, A, yc, zc, Il, False),
    )


def polygon_properties(poly: np.ndarray) -> dict:
    """Area, centroid and centroidal second moments of a closed polygon (Green's theorem).

    An independent check of the FE integrals (exact for the polygon; e.g.
    Steger, "On the calculation of arbitrary moments of polygons", 1996).
    ``poly`` (k, 2) counter-clockwise vertices (y, z) in m.
    """
    y, z = poly[:, 0], poly[:, 1]
    y1, z1 = np.roll(y, -1), np.roll(z, -1)
    c = y * z1 - y1 * z
    A = c.sum() / 2
    yc = ((y + y1) * c).sum() / (6 * A)
    zc = ((z + z1) * c).sum() / (6 * A)
    Iv = ((z * z + z * z1 + z1 * z1) * c).sum() / 12 - A * zc**2
    Il = ((y * y + y * y1 + y1 * y1) * c).sum() / 12 - A * yc**2
    return {"area_m2": A, "centroid_y_m": yc, "centroid_z_m": zc,
            "I_vertical_bending_m4": Iv, "I_lateral_bending_m4": Il}


def rectangle_torsion_constant(b: float, h: float, terms: int = 50) -> float:
    """Saint-Venant J of a b × h rectangle (b ≥ h), Timoshenko & Goodier §109 series.

    J = (b h³/3) [1 − (192/π⁵)(h/b) Σ_{n odd} tanh(nπb/(2h))/n⁵].
    """
    b, h = max(b, h), min(b, h)
    n = np.arange(1, 2 * terms, 2)
    series = np.sum(np.tanh(n * np.pi * b / (2 * h)) / n**5)
    return b * h**3 / 3 * (1 - 192 / np.pi**5 * h / b * series)
