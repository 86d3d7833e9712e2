"""The rail and its seats as model parts: section beams, the multiple-beam lateral rail, pads.

Card
----
* *Vertical* (direction 3): the whole section as one Timoshenko beam
  (Thompson, Railway Noise and Vibration, 2009, §3.2): unknowns w(x) and the
  section rotation ψ(x); EI = E I_vert, κ_v G A, ρA, ρ I_vert of the FE section
  (:func:`section_beam`). Below 6 kHz the vertical cross-section deformation
  (foot flapping, web compression) is weak for a 60E1 rail on stiff pads, so the
  single beam is the standard model; the three-beam split matters laterally,
  where the head rolls on the flexible web.
* *Lateral* (direction 2): the paper's multiple-beam model (§2.2, Figs 1-2, after
  Wu & Thompson, JASA 106 (1999) 1369-1376): head and foot are each a
  Timoshenko beam in lateral bending (u, β) plus a Saint-Venant torsion bar
  (roll θ), with the head/foot region properties of the FE section; the web
  couples them as a continuous Timoshenko plate strip bending in the section
  plane (height h_w between the fillet tangent points, thickness t_w,
  D = E t_w³/(12(1−ν²)), shear κ = 5/6), clamped to the rigid head and foot:
  its end displacements are u_h − (z_t − z_h) θ_h, u_f − (z_b − z_f) θ_f and its
  end rotations −θ_h, −θ_f. Six unknowns per node (u_h, β_h, θ_h, u_f, β_f, θ_f).
  The torsion constants of head and foot share the part of the FE whole-section J
  that the separate regions miss (junction fillets), so that uniform twist has
  the whole-section stiffness G J (:func:`rail_beams`).
* *Lateral, bending only* (the alternative lateral rail): the whole section as
  one Timoshenko beam in lateral bending (Thompson 2009 §3.2 and §3.4), seated on
  the lateral rail seats (no rotational pad: the section does not roll), force
  and displacement at the beam axis. It is the rigid-section limit of the
  multiple-beam model; the difference of the two isolates the effect of head
  roll on the lateral contact receptance, which decides whether the
  friction-driven instability is led by the rail or by the wheel.
* *Rail seats* (:func:`support_stiffness`): pad k_p + iωc_p in series with the
  sleeper mass M_s on the ballast k_b + iωc_b, the sleeper condensed exactly per
  frequency, k_s(ω) = k_p*(k_b* − ω²M_s) / (k_p* + k_b* − ω²M_s), k* = k + iωc.
  Laterally the pad acts at the foot underside (u_f + z_f θ_f) and the
  rotational pad K_pr + iωC_pr on the foot roll θ_f (the sleeper does not roll).
  Check: K_pr ≈ K_p,vert b²/12 = 350 MN/m × (0.15 m)²/12 = 656 kN m, the
  vertical pad spread over the foot width, as Table 4 gives 654 kN m.
* *Contact point*: the top of the railhead on the rail's centre line. Lateral:
  u_h − (H − z_h) θ_h (:func:`lateral_contact_vector`).

Inputs: FE section properties (SI dicts of ``pipeline.track.section``), the rail
steel, the track parameters. Outputs: model parts (ndof, element blocks, node
blocks, support patterns) for ``pipeline.track.assembly``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.core.errors import ParameterError
from pipeline.track.beam import Beam, timoshenko_element


def single_beam_parts(beam: Beam, kf: complex = 0.0, seat: str = "vert"):
    """Model parts of one Timoshenko beam (w, ψ per node) seated on the rail seats ``seat``.

    ``seat`` is the key of :func:`support_stiffness` the beam's displacement w
    loads: "vert" for the vertical rail, "lat" for the bending-only lateral rail.
    """
    def elem(le):
        K, M, F = timoshenko_element(beam, le, kf)
        return [([0, 1, 2, 3], K + F, M)]

    return 2, elem, (lambda w: []), {seat: [1.0, 0.0]}


@dataclass(frozen=True)
class LateralRail:
    """Multiple-beam rail for the lateral direction (SI). z are heights above the foot."""

    head: Beam
    foot: Beam
    GJ_head: float
    GJ_foot: float
    rhoIp_head: float
    rhoIp_foot: float
    z_head: float        # head centroid
    z_foot: float        # foot centroid
    z_web_top: float
    z_web_bottom: float
    web: Beam            # plate strip per unit length of rail (bending in the section plane)
    height: float        # rail height (contact point at the top)


def web_coupling(r: LateralRail):
    """Web strip stiffness and mass per unit rail length on (u_h, θ_h, u_f, θ_f)."""
    h = r.z_web_top - r.z_web_bottom
    K, M, _ = timoshenko_element(r.web, h)
    # strip DOFs (w_b, ψ_b, w_t, ψ_t) in terms of (u_h, θ_h, u_f, θ_f)
    T = np.array([[0, 0, 1, -(r.z_web_bottom - r.z_foot)],
                  [0, 0, 0, -1],
                  [1, -(r.z_web_top - r.z_head), 0, 0],
                  [0, -1, 0, 0]], dtype=float)
    return T.T @ K @ T, T.T @ M @ T


def lateral_parts(r: LateralRail):
    """Model parts of the multiple-beam lateral rail: 6 unknowns per node, seats lat and rot."""
    Kw, Mw = web_coupling(r)
    node_dofs = [0, 2, 3, 5]  # u_h, θ_h, u_f, θ_f

    def elem(le):
        out = []
        for beam, (iu, ib), GJ, rIp, it in ((r.head, (0, 1), r.GJ_head, r.rhoIp_head, 2),
                                            (r.foot, (3, 4), r.GJ_foot, r.rhoIp_foot, 5)):
            K, M, _ = timoshenko_element(beam, le)
            out.append(([iu, ib, 6 + iu, 6 + ib], K, M))
            Kt = GJ / le * np.array([[1.0, -1.0], [-1.0, 1.0]])
            Mt = rIp * le / 6 * np.array([[2.0, 1.0], [1.0, 2.0]])
            out.append(([it, 6 + it], Kt, Mt))
        return out

    def node(w):
        return [(node_dofs, Kw * w, Mw * w)]

    g_lat = np.zeros(6)
    g_lat[3], g_lat[5] = 1.0, r.z_foot   # foot underside: u_f − θ_f (0 − z_f)
    g_rot = np.zeros(6)
    g_rot[5] = 1.0
    return 6, elem, node, {"lat": g_lat, "rot": g_rot}


def support_stiffness(p: dict, omega: float) -> dict:
    """Dynamic stiffness of a rail seat (N/m, N m/rad) with the sleeper condensed."""
    out = {}
    for d, kind in (("vertical", "vert"), ("lateral", "lat")):
        kp = p[f"{d}.pad_stiffness_N_m"] + 1j * omega * p[f"{d}.pad_damping_N_s_m"]
        kb = p[f"{d}.ballast_stiffness_N_m"] + 1j * omega * p[f"{d}.ballast_damping_N_s_m"]
        m = p[f"{d}.sleeper_mass_kg"]
        out[kind] = kp * (kb - omega**2 * m) / (kp + kb - omega**2 * m)
    out["rot"] = p["lateral.pad_rot_stiffness_N_m_rad"] + 1j * omega * \
        p["lateral.pad_rot_damping_N_m_s_rad"]
    return out


def section_beam(props: dict, solid, direction: str) -> Beam:
    """Return the whole section as one Timoshenko beam bending in ``direction``.

    ``direction`` is "vertical" or "lateral": EI = E I, κGA = κ G A, ρA, ρI
    from the FE section properties (SI dict).
    """
    i2 = props[f"I_{direction}_bending_m4"]
    return Beam(EI=solid.E * i2, kGA=props[f"kappa_{direction}"] * solid.mu * props["area_m2"],
                rhoA=solid.rho * props["area_m2"], rhoI=solid.rho * i2)


def rail_beams(props: dict, regions: dict, outline, solid, height: float):
    """Vertical Beam and LateralRail from FE section properties (SI dicts)."""
    E, G, rho, nu = solid.E, solid.mu, solid.rho, solid.nu
    w = props
    vert = section_beam(w, solid, "vertical")
    hd, wb, ft = regions["head"], regions["web"], regions["foot"]
    tw = wb["area_m2"] / (outline.z_head - outline.z_foot)
    hw = outline.z_head - outline.z_foot
    # the web's own lateral-bending stiffness, mass and torsion are split between head and foot
    J_web = hw * tw**3 / 3 * (1 - 0.63 * tw / hw)      # thin plate, Roark Table 10.7 case 4
    J_extra = w["J_torsion_m4"] - hd["J_torsion_m4"] - ft["J_torsion_m4"]
    if J_extra < 0:
        raise ParameterError("rail section: regional torsion constants exceed the whole section's")

    def beam(q):
        return Beam(EI=E * (q["I_lateral_bending_m4"] + wb["I_lateral_bending_m4"] / 2),
                    kGA=q["kappa_lateral"] * G * q["area_m2"],
                    rhoA=rho * q["area_m2"], rhoI=rho * q["I_lateral_bending_m4"])

    D = E * tw**3 / (12 * (1 - nu**2))
    web = Beam(EI=D, kGA=5 / 6 * G * tw, rhoA=rho * tw, rhoI=rho * tw**3 / 12)
    lat = LateralRail(
        head=beam(hd), foot=beam(ft),
        GJ_head=G * (hd["J_torsion_m4"] + J_extra / 2),
        GJ_foot=G * (ft["J_torsion_m4"] + J_extra / 2),
        rhoIp_head=rho * hd["polar_m4"], rhoIp_foot=rho * ft["polar_m4"],
        z_head=hd["centroid_z_m"], z_foot=ft["centroid_z_m"],
        z_web_top=outline.z_head, z_web_bottom=outline.z_foot, web=web, height=height)
    # consistency of the idealisation with the FE section (Vlasov two-flange beam):
    # shear centre z_s = Σ I_i z_i / Σ I_i, warping constant Γ = Σ I_i (z_i − z_s)²
    Ih, If = lat.head.EI / E, lat.foot.EI / E
    zs = (Ih * lat.z_head + If * lat.z_foot) / (Ih + If)
    gamma = Ih * (lat.z_head - zs) ** 2 + If * (lat.z_foot - zs) ** 2
    return vert, lat, {"web_thickness_m": tw, "web_height_m": hw, "J_web_m4": J_web,
                       "J_junction_m4": J_extra, "multibeam_shear_centre_height_m": zs,
                       "multibeam_warping_constant_m6": gamma}


def lateral_contact_vector(r: LateralRail) -> np.ndarray:
    """Contact-point lateral displacement in terms of the node unknowns: u_h − (H − z_h) θ_h."""
    g = np.zeros(6)
    g[0], g[2] = 1.0, -(r.height - r.z_head)
    return g
