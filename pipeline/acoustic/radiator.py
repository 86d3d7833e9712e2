"""The radiating surface: wheel faces or a piston revolved into panels (Rayleigh integral, eq 11).

Which faces radiate. The paper integrates the lateral acceleration ÿ2 over "the
outside wheel surface". The Rayleigh integral assumes a plane radiator in a rigid
baffle, so we use the **field-side faces** (outward normal with n_y > 0: rim
face, chamfers, web and hub faces seen from the field side, the field-side tilt
of the tread) **projected on the plane normal to the axle**: each surface element
dA with outward normal (n_r, n_y) contributes the area |n_y| dA, it moves with
the lateral (direction 2) acceleration u_y q̈, and it stays at its own position
X = (r sin θ, y, r cos θ) (its own baffle plane y = const). Field points must lie
in front of every radiating element: X2 > y_front, the outermost y of the
radiating surface; "distance from the wheel" means X2 − y_front.
Limits: (i) the wheel is not baffled; at low frequency (k r_wheel ≲ 1, i.e.
below about 120 Hz, and for m = 0, 1) the real unbaffled disc radiates as a
dipole and much less than this estimate; (ii) the flange-side faces, the other
wheel and the axle, and the radial tread motion (radial modes) are ignored, as in
the paper; (iii) no scattering or shadowing by the wheel's own relief or by the
rail and ground.

Per-mode formulation. Mode i has lateral shape u_y,i(s) cos(m_i θ) on section
segment s (contract: pipeline/core/contracts.py). Each stored segment (subdivided to
length ≤ h) is revolved into N_θ angular panels j at θ_j = 2πj/N_θ, so that

    p(P, t) = Σ_i Σ_j  W_ij(P) q̈_i(t − τ_j),   W_ij = (ρ0/2π) u_y,i(s_j) cos(m_i θ_j) A_j / R_j,
    τ_j = R_j / c0,   A_j = |n_y| ℓ_s r_s (2π/N_θ)   (projected panel area, m²).

The panel geometry, delays and weights depend only on the field point and the
modal file. The same code path serves a generic panel set: the baffled piston of
the verification (pipeline.acoustic.piston) is built by revolving radial segments
of a disc with one m = 0 "mode" of unit lateral shape.

Panel size. Panels are at most h = c0/(f_max · panels_per_wavelength) in both
directions (6 per wavelength at 7.08 kHz: 8 mm): each ring of radius r gets
the least multiple of 24 angular panels N_θ(r) ≥ max(2πr/h, 4 m_max + 4)
(≥ 8 panels per period of cos mθ; 24 | N_θ keeps 15° rotations exact
symmetries of the panel set).

Inputs: a modes.npz dictionary (surf_r, surf_y, surf_len, surf_normal, surf_face,
surf_u, m_nd). Output: a :class:`Radiator`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipeline.core.errors import ParameterError, ResultError


@dataclass(frozen=True)
class Radiator:
    """A revolved panel set radiating by the Rayleigh integral (eq 11).

    Attributes
    ----------
    xyz
        (P, 3) panel centres in the global frame X = (r sin θ, y, r cos θ) (m).
    area
        (P,) projected panel areas |n_y| dA (m²).
    seg
        (P,) index of the section segment each panel belongs to.
    theta
        (P,) panel angle θ (rad), from the contact point toward +X1.
    u_lat
        (n, S) lateral modal amplitude u_y of each mode on each segment (m per
        unit modal coordinate).
    m
        (n,) nodal diameters: the panel weight is u_lat[i, s] cos(m_i θ).
    y_front
        Outermost X2 of the radiating surface (m); field points need X2 > y_front.
    """

    xyz: np.ndarray
    area: np.ndarray
    seg: np.ndarray
    theta: np.ndarray
    u_lat: np.ndarray
    m: np.ndarray
    y_front: float
    n_theta: int
    faces: tuple
    ring_start: np.ndarray  # (R+1,) first panel of each ring (panels are ring-major)
    ring_seg: np.ndarray  # (R,) segment of each ring

    @property
    def n_panels(self) -> int:
        """Number of panels P."""
        return int(self.xyz.shape[0])

    @property
    def n_modes(self) -> int:
        """Number of source channels (modes) n."""
        return int(self.u_lat.shape[0])

    def cos_table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return harmonics m_u (M,), ``inv`` (mode i uses row inv[i]), cos(m_u θ_j) (M, P)."""
        mu, inv = np.unique(self.m, return_inverse=True)
        return mu, inv, np.cos(np.outer(mu, self.theta))

    def weights(self) -> np.ndarray:
        """(P, n) panel weights u_y,i(s_j) cos(m_i θ_j) A_j (m³ per unit modal coordinate)."""
        _, inv, cm = self.cos_table()
        return (self.u_lat[:, self.seg] * cm[inv]).T * self.area[:, None]


def revolve(
    r: np.ndarray,
    y: np.ndarray,
    length: np.ndarray,
    normal: np.ndarray,
    u_lat: np.ndarray,
    m: np.ndarray,
    n_theta: int,
    h_max: float,
    faces: tuple = (),
    adaptive: bool = False,
) -> Radiator:
    """Revolve section segments into a panel set (the one code path for wheel and piston).

    Parameters
    ----------
    r, y, length
        (S,) segment midpoints (m) and lengths (m) in the meridional section.
    normal
        (S, 2) outward unit normals (n_r, n_y).
    u_lat
        (n, S) lateral modal amplitudes at the segment midpoints.
    m
        (n,) nodal diameters of the modes.
    n_theta
        Angular panels per revolution (``adaptive``: the least number per ring).
    h_max
        Longest sub-segment (m): a longer segment is split into equal parts
        that carry its midpoint amplitude (piecewise-constant field).
    adaptive
        If true, each ring of radius r gets the least multiple of 24 angular
        panels ≥ max(n_theta, 2πr/h_max), so that every panel arc is ≤ h_max
        (24 | N_θ keeps rotations by 15° exact symmetries of the panel set).
    """
    r, y, length = (np.asarray(a, dtype=float) for a in (r, y, length))
    normal = np.asarray(normal, dtype=float)
    if np.any(length <= 0) or np.any(r < 0):
        raise ParameterError("radiating surface: segment lengths must be > 0 and radii >= 0")
    if n_theta < 4:
        raise ParameterError(f"n_theta = {n_theta}: need at least 4 angular panels")
    nsub = np.maximum(1, np.ceil(length / h_max - 1e-9)).astype(int)
    s_idx = np.repeat(np.arange(r.size), nsub)
    k = np.concatenate([np.arange(n) for n in nsub])
    frac = (k + 0.5) / nsub[s_idx] - 0.5
    tang = np.stack([-normal[:, 1], normal[:, 0]], axis=1)  # unit tangent (t_r, t_y)
    rs = r[s_idx] + tang[s_idx, 0] * length[s_idx] * frac
    ys = y[s_idx] + tang[s_idx, 1] * length[s_idx] * frac
    if np.any(rs < 0):
        raise ParameterError("radiating surface: a segment crosses the axis (r < 0)")
    if adaptive:
        nth = 24 * np.ceil(np.maximum(n_theta, 2 * np.pi * rs / h_max) / 24 - 1e-9).astype(int)
    else:
        nth = np.full(rs.size, int(n_theta))
    start = np.concatenate([[0], np.cumsum(nth)])
    ring = np.repeat(np.arange(rs.size), nth)
    th = 2 * np.pi * (np.arange(start[-1]) - start[ring]) / nth[ring]
    a_ring = np.abs(normal[s_idx, 1]) * (length[s_idx] / nsub[s_idx]) * rs * (2 * np.pi / nth)
    xyz = np.stack([rs[ring] * np.sin(th), ys[ring], rs[ring] * np.cos(th)], axis=1)
    return Radiator(
        xyz=np.ascontiguousarray(xyz),
        area=a_ring[ring],
        seg=s_idx[ring],
        theta=th,
        u_lat=np.ascontiguousarray(np.asarray(u_lat, dtype=float)),
        m=np.asarray(m, dtype=int),
        y_front=float(ys.max()),
        n_theta=int(nth.max()),
        faces=tuple(faces),
        ring_start=start,
        ring_seg=s_idx,
    )


def panel_size_m(c0: float, f_max_hz: float, panels_per_wavelength: float) -> float:
    """Largest panel dimension h = c0 / (f_max · panels per wavelength) (m)."""
    return c0 / (f_max_hz * panels_per_wavelength)


def default_n_theta(r_max: float, h_max: float, m_max: int) -> int:
    """Angular panels: arc length at r_max ≤ h and N_θ ≥ 4 m_max + 4, a multiple of 4."""
    n = max(math.ceil(2 * np.pi * r_max / h_max), 4 * int(m_max) + 4, 8)
    return int(4 * math.ceil(n / 4))


def wheel_radiator(
    modes: dict,
    c0: float,
    f_max_hz: float,
    panels_per_wavelength: float = 6.0,
    n_theta: int | None = None,
    faces: tuple | None = None,
) -> Radiator:
    """Radiator of the field-side faces of the wheel from a modes.npz dictionary.

    Segments with outward normal n_y > 0 radiate (see the module card); ``faces``
    restricts them further to the named physical groups. Angular panels per
    ring: adaptive (arc ≤ h) unless ``n_theta`` fixes one number for all rings.
    """
    ny = np.asarray(modes["surf_normal"])[:, 1]
    names = np.asarray(modes["surf_face"]).astype(str)
    mask = ny > 1e-9
    if faces is not None:
        unknown = set(faces) - set(names)
        if unknown:
            raise ParameterError(
                f"radiating faces: no surface named {sorted(unknown)[0]!r} "
                f"(known: {', '.join(sorted(set(names)))})"
            )
        mask &= np.isin(names, list(faces))
    if not np.any(mask):
        raise ResultError("modes: no field-side surface segment (n_y > 0) to radiate")
    h = panel_size_m(c0, f_max_hz, panels_per_wavelength)
    r = np.asarray(modes["surf_r"])[mask]
    m = np.asarray(modes["m_nd"]).astype(int)
    n_min = n_theta or 4 * int(m.max()) + 4
    return revolve(
        r,
        np.asarray(modes["surf_y"])[mask],
        np.asarray(modes["surf_len"])[mask],
        np.asarray(modes["surf_normal"])[mask],
        np.asarray(modes["surf_u"])[:, mask, 2],
        m,
        n_min,
        h,
        faces=tuple(sorted(set(names[mask]))),
        adaptive=n_theta is None,
    )


def piston_modes(a_m: float, n_r: int) -> dict:
    """Return a baffled circular piston of radius ``a_m`` as a one-mode "modal file".

    The disc y = 0, 0 ≤ r ≤ a, is cut into ``n_r`` radial segments with outward
    normal +y and one m = 0 mode of unit lateral shape, so that the modal
    acceleration is the piston's acceleration (m/s²).
    """
    h = a_m / n_r
    r = (np.arange(n_r) + 0.5) * h
    u = np.zeros((1, n_r, 3))
    u[0, :, 2] = 1.0
    return {
        "surf_r": r,
        "surf_y": np.zeros(n_r),
        "surf_len": np.full(n_r, h),
        "surf_normal": np.tile([0.0, 1.0], (n_r, 1)),
        "surf_face": np.array(["piston"] * n_r),
        "surf_u": u,
        "m_nd": np.array([0]),
        "f_hz": np.array([0.0]),
    }


def piston_radiator(a_m: float, n_r: int, n_theta: int) -> Radiator:
    """Panel set of a baffled piston through the same revolve path as the wheel."""
    pm = piston_modes(a_m, n_r)
    return revolve(
        pm["surf_r"],
        pm["surf_y"],
        pm["surf_len"],
        pm["surf_normal"],
        pm["surf_u"][:, :, 2],
        pm["m_nd"],
        n_theta,
        h_max=a_m / n_r,
        faces=("piston",),
    )
