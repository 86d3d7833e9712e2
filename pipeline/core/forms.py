"""Weak forms, in one place (scikit-fem ``BilinearForm`` factories).

Notation follows the maths: ε(u) = sym ∇u, σ = 2μ ε + λ tr(ε) I (isotropic
Hooke's law, e.g. Timoshenko & Goodier §6). Material constants enter through
the factory's closure; every form is SI (Pa, kg/m³), so assembled stiffness is
N/m and mass is kg.

3D elasticity (this file): stiffness  a(u, v) = ∫ σ(u) : ε(v) dV,
                           mass       m(u, v) = ∫ ρ u · v dV.
Other models (axisymmetric Fourier harmonics, piezo-elasticity) add their own
named forms below, each with the equation it discretises.
"""

from __future__ import annotations

import math

import numpy as np
from skfem import BilinearForm
from skfem.helpers import ddot, dot, eye, sym_grad, trace


def elastic_stiffness(lam: float, mu: float) -> BilinearForm:
    """Return a(u, v) = ∫ σ(u) : ε(v) dV for Lamé constants λ, μ (Pa)."""

    def σ(ε):
        return 2.0 * mu * ε + lam * eye(trace(ε), ε.shape[0])

    @BilinearForm
    def stiffness(u, v, w):
        return ddot(σ(sym_grad(u)), sym_grad(v))

    return stiffness


def mass(rho: float) -> BilinearForm:
    """Return m(u, v) = ∫ ρ u · v dV for density ρ (kg/m³)."""

    @BilinearForm
    def mass_form(u, v, w):
        return rho * dot(u, v)

    return mass_form


# ---------------------------------------------------------------------------
# Axisymmetric solid under non-symmetric loading: Fourier harmonic m
# (used by the modal stage). Zienkiewicz & Taylor, The Finite Element
# Method, vol. 1 (5th ed.), ch. 15 "Semi-analytical finite element processes
# - use of orthogonal functions", §15.5 axisymmetric solids with
# non-symmetric load; Bathe, Finite Element Procedures (1996), §5.3 / ex. 6.
# ---------------------------------------------------------------------------
#
# Section coordinates (pipeline.core.contracts): x = r (m), y = axial (m); the
# cylindrical angle θ about the y axis. The displacement of harmonic m is
#
#     u_r = U(r, y) cos mθ,   u_θ = V(r, y) sin mθ,   u_y = W(r, y) cos mθ,
#
# and for m = 0 the torsional field u_θ = V(r, y) (θ-independent) is carried
# in the same unknowns (the m → 0 limit of the formulas below, with weight 2π
# on every term). Strains in cylindrical coordinates (engineering shears,
# Timoshenko & Goodier §84), after removing the factor cos mθ or sin mθ:
#
#     ε_rr = ∂U/∂r                            (× cos mθ)
#     ε_θθ = (U + m V) / r                    (× cos mθ)
#     ε_yy = ∂W/∂y                            (× cos mθ)
#     γ_ry = ∂U/∂y + ∂W/∂r                    (× cos mθ)
#     γ_rθ = ∂V/∂r − (V + m U) / r            (× sin mθ)
#     γ_θy = ∂V/∂y − m W / r                  (× sin mθ)
#
# i.e. ε = ε⁰ + m ε¹ with ε¹ = (0, V/r, 0, 0, −U/r, −W/r). The 3D strain
# energy and kinetic energy integrate over θ with
#     c_m = ∫₀^{2π} cos² mθ dθ = ∫₀^{2π} sin² mθ dθ = π     (m ≥ 1),
#     c_0 = 2π                                              (m = 0),
# so, with dV = r dr dθ dy,
#     K_m = c_m ∫ ε(v)ᵀ D ε(u) r dr dy = c_m (A + m S + m² C),
#     M_m = c_m ∫ ρ (U_u U_v + V_u V_v + W_u W_v) r dr dy,
# where A, S, C are the m-independent parts (assembled once; see
# :func:`axisym_stiffness_parts`). Because c_m is included, K_m is in N/m and
# M_m in kg *of the 3D body*: a section vector φ with φᵀ M_m φ = 1 is the
# mass-normalised 3D mode u(r, θ, y) = (U cos mθ, V sin mθ, W cos mθ).
# D is isotropic Hooke's law in the Voigt order (rr, θθ, yy, ry, rθ, θy):
# normal block λ + 2μ on the diagonal, λ off it; shear block μ.


def _axisym_strain_parts(u, r):
    """Return (ε⁰, ε¹) of the harmonic ansatz, Voigt order (rr, θθ, yy, ry, rθ, θy).

    ``u`` is a 3-component field (U, V, W) = amplitudes of (u_r, u_θ, u_y);
    gradients are taken with respect to (r, y).
    """
    U, V, W = u[0], u[1], u[2]
    dU, dV, dW = u.grad
    e0 = (dU[0], U / r, dW[1], dU[1] + dW[0], dV[0] - V / r, dV[1])
    e1 = (0.0 * U, V / r, 0.0 * U, 0.0 * U, -U / r, -W / r)
    return e0, e1


def _voigt_energy(ea, eb, lam: float, mu: float):
    """Return ε_aᵀ D ε_b for isotropic D (Voigt, engineering shears)."""
    tra = ea[0] + ea[1] + ea[2]
    trb = eb[0] + eb[1] + eb[2]
    normal = 2.0 * mu * (ea[0] * eb[0] + ea[1] * eb[1] + ea[2] * eb[2]) + lam * tra * trb
    shear = mu * (ea[3] * eb[3] + ea[4] * eb[4] + ea[5] * eb[5])
    return normal + shear


def axisym_weight(m: int) -> float:
    """Return c_m = ∫₀^{2π} cos² mθ dθ: 2π for m = 0, π for m ≥ 1 (rad)."""
    return 2.0 * math.pi if m == 0 else math.pi


def axisym_stiffness_parts(lam: float, mu: float) -> tuple[BilinearForm, ...]:
    """Return the forms (A, S, C) with K_m = c_m (A + m S + m² C) (N/m after c_m).

    A(u, v) = ∫ ε⁰(v)ᵀ D ε⁰(u) r dA,  S = ∫ [ε⁰(v)ᵀ D ε¹(u) + ε¹(v)ᵀ D ε⁰(u)] r dA,
    C = ∫ ε¹(v)ᵀ D ε¹(u) r dA, over the section (x = r, y), Lamé λ, μ in Pa.
    """

    @BilinearForm
    def stiff_A(u, v, w):
        r = w.x[0]
        eu0, _ = _axisym_strain_parts(u, r)
        ev0, _ = _axisym_strain_parts(v, r)
        return _voigt_energy(eu0, ev0, lam, mu) * r

    @BilinearForm
    def stiff_S(u, v, w):
        r = w.x[0]
        eu0, eu1 = _axisym_strain_parts(u, r)
        ev0, ev1 = _axisym_strain_parts(v, r)
        return (_voigt_energy(eu1, ev0, lam, mu) + _voigt_energy(eu0, ev1, lam, mu)) * r

    @BilinearForm
    def stiff_C(u, v, w):
        r = w.x[0]
        _, eu1 = _axisym_strain_parts(u, r)
        _, ev1 = _axisym_strain_parts(v, r)
        return _voigt_energy(eu1, ev1, lam, mu) * r

    return stiff_A, stiff_S, stiff_C


def axisym_stiffness(lam: float, mu: float, m: int) -> BilinearForm:
    """Return K_m(u, v) = c_m ∫ ε_m(v)ᵀ D ε_m(u) r dr dy for harmonic m (N/m).

    Direct form of the same operator as ``c_m (A + m S + m² C)``; used to
    check the split.
    """
    c = axisym_weight(m)

    @BilinearForm
    def stiff_m(u, v, w):
        r = w.x[0]
        eu0, eu1 = _axisym_strain_parts(u, r)
        ev0, ev1 = _axisym_strain_parts(v, r)
        eu = tuple(a + m * b for a, b in zip(eu0, eu1, strict=True))
        ev = tuple(a + m * b for a, b in zip(ev0, ev1, strict=True))
        return c * _voigt_energy(eu, ev, lam, mu) * r

    return stiff_m


def axisym_mass(rho: float, m: int | None = None) -> BilinearForm:
    """Return M(u, v) = c_m ∫ ρ u·v r dr dy (kg); ``m=None`` omits c_m (M₀)."""
    c = 1.0 if m is None else axisym_weight(m)

    @BilinearForm
    def mass_m(u, v, w):
        return c * rho * dot(u, v) * w.x[0]

    return mass_m


# ---------------------------------------------------------------------------
# Linear piezo-elasticity, 3D (used by the piezo stage). Allik & Hughes,
# "Finite element method for piezoelectric vibration", Int. J. Numer. Meth.
# Eng. 2 (1970) 151-157; IEEE Std 176-1987 eq (13).
# ---------------------------------------------------------------------------
#
# Unknowns: displacement u (m) and electric potential φ (V), E = −∇φ.
# Stress-charge form (pipeline.piezo.material): T_ij = C_ijkl S_kl − e_kij E_k,
# D_k = e_kij S_ij + ε_kl E_l, with C = c^E (Pa), e (C/m²), ε = ε^S (F/m), all
# full tensors in the global frame. The electric enthalpy
#     H = ½ ∫ S:C:S dV + ∫ S_ij e_kij ∂_kφ dV − ½ ∫ ∇φ·ε·∇φ dV
# is stationary at the solution; its second variation gives the symmetric,
# indefinite block system
#     [ K_uu   K_uφ ] [u]   [ f ]          K_uu = ∫ ε(v):C:ε(u)
#     [ K_φu  −K_φφ ] [φ] = [−q ],         K_uφ = ∫ ε_ij(v) e_kij ∂_kφ
#                                          K_φφ = ∫ ∂_iψ ε_ij ∂_jφ
# with f the nodal forces (N) and q the nodal free charges on electrodes (C);
# K_φu = K_uφᵀ. The charge on an equipotential electrode is
# Q = Σ q = ψᵀ(K_φφ φ − K_φu u) with ψ its indicator.


def piezo_stiffness(C):
    """Return ∫ ε(v) : C : ε(u) dV for a full stiffness tensor C_ijkl (Pa), shape (3,3,3,3)."""
    C = np.asarray(C, dtype=float)

    @BilinearForm
    def stiffness_aniso(u, v, w):
        σ = np.einsum("ijkl,kl...->ij...", C, sym_grad(u))
        return ddot(σ, sym_grad(v))

    return stiffness_aniso


def piezo_coupling(e):
    """Return K_uφ: ∫ ε_ij(v) e_kij ∂_kφ dV for stress constants e_kij (C/m²); K_uφ in N/V.

    Assemble as ``asm(form, potential_basis, displacement_basis)``: trial φ
    (scalar), test v (vector); the result has rows u and columns φ.
    """
    e = np.asarray(e, dtype=float)

    @BilinearForm
    def coupling(phi, v, w):
        τ = np.einsum("kij,k...->ij...", e, phi.grad)
        return ddot(τ, sym_grad(v))

    return coupling


def permittivity(eps):
    """Return K_φφ: ∫ ∇ψ · ε · ∇φ dV for a permittivity tensor ε_ij (F/m); K_φφ in F."""
    eps = np.asarray(eps, dtype=float)

    @BilinearForm
    def dielectric(phi, psi, w):
        return dot(np.einsum("ij,j...->i...", eps, phi.grad), psi.grad)

    return dielectric
