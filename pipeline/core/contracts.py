"""Contracts between stages: the shared frame and the layout of result files.

Coordinate frame (paper Fig 3, the right wheel of the leading wheelset)
-----------------------------------------------------------------------
Contact frame 1-2-3, used by the wheel, the track and the contact law:

* direction 1: longitudinal, the rolling direction;
* direction 2: lateral, along the axle, positive toward the wheel's **field
  side** (away from the flange; out of the track for the right wheel);
* direction 3: vertical, positive **downward**, into the rail, so that the
  penetration in eq 10 is Δy3 = y3^w − y3^r (wheel minus rail).

(1, 2, 3) is right-handed. Forces: ``F2``, ``F3`` are the forces the wheel
exerts on the rail, in +2 and +3; the wheel receives −F2, −F3.

Wheel section coordinates (gmsh 2D mesh, axisymmetric models): ``x = r``, the
radius from the axle axis (m); ``y``, the axial coordinate along direction 2
(m), with ``y = 0`` in the plane of the nominal rolling circle (radius
``r0 = 0.46 m``). The contact point lies on the tread at ``y = x_c`` (Table 1:
x_c = +13.4 mm, toward the field side; for the inner wheel in a curve the
wheelset's outward shift moves the contact toward the field side).

Cylindrical angle θ is measured about the axle from the contact point (the
bottom of the wheel, direction +3) toward direction +1. For a harmonic with m
nodal diameters the mode stored is the partner with u_r, u_y ∝ cos mθ and
u_θ ∝ sin mθ; its twin (cos ↔ sin) has the same frequency and zero lateral and
vertical displacement at θ = 0, so a contact force in 2 or 3 does not excite it
and it is omitted from the squeal model (it is kept in the 3D model files).

Global Cartesian frame for acoustics: origin on the axle axis in the plane
``y = 0``; ``X1`` along 1, ``X2`` along 2 (the paper's "X" distance from the
wheel is X2 on the field side), ``X3`` along 3 (down). A section point (r, y)
at angle θ is at ``X = (r sin θ, y, r cos θ)``.

Result files (all written by :func:`pipeline.core.io.write_npz`)
-----------------------------------------------------------
``results/modal/modes.npz`` — the production modal model (free wheelset,
axisymmetric), modes sorted by frequency:

=================  ===========  ==============================================
key                shape        meaning (SI)
=================  ===========  ==============================================
f_hz               (n,)         natural frequency (Hz)
zeta               (n,)         modal damping ratio, eq 1 (η read as ζ)
m_nd               (n,) int     nodal diameters m
n_nc               (n,) int     nodal circles n (−1 if not a wheel mode)
family             (n,) str     axial | radial | circumferential | axle | rigid
phi_contact        (n, 2)       mass-normalised displacement at the contact
                                point of wheel 1, [direction 2, direction 3]
                                (m per unit modal coordinate, kg^-1/2)
surf_r, surf_y     (s,)         radiating-surface segment midpoints (m)
surf_len           (s,)         segment lengths in the section (m)
surf_normal        (s, 2)       outward unit normal, (n_r, n_y)
surf_face          (s,) str     physical-group name of the face
surf_u             (n, s, 3)    mass-normalised (u_r, u_θ, u_y) at the
                                segment midpoints (θ-dependence as above)
=================  ===========  ==============================================

``results/track/statespace.npz`` — track receptance at the contact point, for
``d`` in ``lat`` (direction 2) and ``vert`` (direction 3): ``A_<d>`` (k, k),
``B_<d>`` (k, 1), ``C_<d>`` (2, k) whose rows give rail displacement (m) and
velocity (m/s) at the contact point per unit force (N) on the rail in +d;
``f_hz`` (p,) and ``H_<d>`` (p,) complex: the directly computed receptance
(m/N) the model was fitted to. The alternative lateral rail, bending only:
``A_lat_bending`` (k', k'), ``B_lat_bending`` (k', 1), ``C_lat_bending``
(2, k'), the whole section as one Timoshenko beam in lateral bending on the
same supports, without head roll or web flexibility (force and displacement
at the beam axis; module card of ``pipeline/track/rail_model.py``), with the same row
semantics (displacement, velocity per unit force in +2) and the same
properties as ``A_lat``: strictly proper (C B = 0), stable, passive. Its directly computed
receptance is ``H_lat_bending_contact`` in ``results/track/receptance.npz``
(the fit's own response there: ``H_fit_lat_bending``).

``results/piezo/coupling.npz`` — the piezo-wheel's short-circuit modal model:
``f_short_hz`` (n,), ``m_nd``, ``n_nc``, ``family``, ``phi_contact`` (n, 2) as
for modes.npz; ``Theta`` (n, c) modal electromechanical coupling (C per unit
modal coordinate: charge on circuit j per unit q_i at zero voltage);
``CS_F`` (c,) clamped capacitance of each circuit (F); ``f_open_hz`` (n,).

``results/squeal/<scenario>/response.npz`` — the transient's wheel: ``t_s`` (k,),
``q``, ``qdot``, ``qddot`` (k, n) wheel modal coordinates in the order of the
modal file named in its provenance, ``retained`` (n,) the modes the model kept.
``results/squeal/<scenario>/contact.npz`` — the transient at the contact point:
``t_s`` (k,); ``v_wheel``, ``v_rail`` (k, 2) contact velocities [2, 3] (m/s);
``F`` (k, 2) contact forces [F2, F3] (N).
"""

from __future__ import annotations

import numpy as np

from pipeline.core.errors import ResultError

MODES_KEYS = {
    "f_hz": 1,
    "zeta": 1,
    "m_nd": 1,
    "n_nc": 1,
    "family": 1,
    "phi_contact": 2,
    "surf_r": 1,
    "surf_y": 1,
    "surf_len": 1,
    "surf_normal": 2,
    "surf_face": 1,
    "surf_u": 3,
}
FAMILIES = ("axial", "radial", "circumferential", "axle", "rigid")


def check_modes(arrays: dict[str, np.ndarray], source: str = "modes") -> None:
    """Raise ``ResultError`` unless ``arrays`` follows the modes.npz contract."""
    for key, ndim in MODES_KEYS.items():
        if key not in arrays:
            raise ResultError(f"{source}: missing array {key!r}")
        if arrays[key].ndim != ndim:
            raise ResultError(
                f"{source}: {key!r} has {arrays[key].ndim} dimensions, expected {ndim}"
            )
    n = arrays["f_hz"].shape[0]
    s = arrays["surf_r"].shape[0]
    if arrays["phi_contact"].shape != (n, 2) or arrays["surf_u"].shape != (n, s, 3):
        raise ResultError(f"{source}: inconsistent mode or surface counts")
    if np.any(np.diff(arrays["f_hz"]) < 0):
        raise ResultError(f"{source}: modes are not sorted by frequency")
    bad = set(map(str, arrays["family"])) - set(FAMILIES)
    if bad:
        raise ResultError(f"{source}: unknown mode family {sorted(bad)[0]!r}")
