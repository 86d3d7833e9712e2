"""Labels of a mode shape: (m nodal diameters, n nodal circles, family).

Card
----
One rule labels the modes of both models (axisymmetric, pipeline.modal.axisym_solve,
and 3D, pipeline.modal.harmonics.classify_modes) and of the piezo stage's
wheel. Input: a section profile (U, V, W) of one harmonic m sampled at points
(r, y) with mass weights ρ r dA. Family from the kinetic energy split ∫ρ|u|²
dV: axle part > 50 % of the total → ``axle``; f < 1 Hz → ``rigid``; otherwise
the dominant component on the wheel: u_y → ``axial``, u_r → ``radial``, u_θ →
``circumferential``. n nodal circles = sign changes of the dominant
component's radial profile (the mass-weighted mean over thin radial bins, from
the hub-web junction to the tread) with a hysteresis of 10 % of its maximum,
so that noise near a node is not counted. The labels are geometric (energy
split and sign changes), not names taken from a reference.
"""

from __future__ import annotations

import numpy as np

F_RIGID_HZ = 1.0  # below this a mode is a rigid-body mode (numerically ~1e-3 Hz)


def _sign_changes(profile: np.ndarray, rel: float = 0.1) -> int:
    """Count sign changes of ``profile`` with hysteresis ``rel`` × max|profile|."""
    p = np.asarray(profile, float)
    p = p[np.isfinite(p)]
    if p.size == 0:
        return 0
    thr = rel * np.max(np.abs(p))
    state = 0
    count = 0
    for v in p:
        s = 1 if v > thr else (-1 if v < -thr else 0)
        if s and state and s != state:
            count += 1
        if s:
            state = s
    return count


def classify(r, y, u_r, u_theta, u_y, m: int, weight=None, axle=None, wheel=None,
             r_range: tuple[float, float] | None = None, f_hz: float | None = None,
             nbins: int = 40) -> tuple[int, int, str]:
    """Label one mode as (m nodal diameters, n nodal circles, family).

    Parameters
    ----------
    r, y : (p,) sample points of the section (m): quadrature points, or nodes.
    u_r, u_theta, u_y : (p,) amplitudes of the harmonic (U, V, W) at the points
        (a 3D mode projected on its dominant harmonic m works as well).
    m : nodal diameters (the harmonic).
    weight : (p,) mass weights ρ r dA (kg/rad) or any positive quadrature weight;
        uniform if None.
    axle : (p,) bool, True for points in the axle (not part of a wheel).
    wheel : (p,) bool, the points of the wheel whose shape is labelled (for a
        wheelset: the wheel holding most of the energy); default: not axle.
    r_range : (r_lo, r_hi) radii over which nodal circles are counted (m):
        hub-web junction to tread; default all wheel points.
    f_hz : frequency (Hz); below F_RIGID_HZ the mode is ``rigid``.

    Returns
    -------
    (m, n, family); n = −1 for rigid and axle modes.
    """
    r = np.asarray(r, float)
    w = np.ones_like(r) if weight is None else np.asarray(weight, float)
    ur, ut, uy = (np.asarray(a, float) for a in (u_r, u_theta, u_y))
    if f_hz is not None and f_hz < F_RIGID_HZ:
        return m, -1, "rigid"
    ek = w * (ur**2 + ut**2 + uy**2)
    ax = np.zeros(r.shape, bool) if axle is None else np.asarray(axle, bool)
    if ek[ax].sum() > 0.5 * ek.sum():
        return m, -1, "axle"
    wh = ~ax if wheel is None else np.asarray(wheel, bool)
    comps = np.array([np.sum(w[wh] * ur[wh] ** 2), np.sum(w[wh] * ut[wh] ** 2),
                      np.sum(w[wh] * uy[wh] ** 2)])
    family = ("radial", "circumferential", "axial")[int(np.argmax(comps))]
    dominant = {"radial": ur, "circumferential": ut, "axial": uy}[family]
    lo, hi = (r[wh].min(), r[wh].max()) if r_range is None else r_range
    sel = wh & (r >= lo) & (r <= hi)
    edges = np.linspace(lo, hi, nbins + 1)
    ib = np.clip(np.digitize(r[sel], edges) - 1, 0, nbins - 1)
    num = np.bincount(ib, weights=w[sel] * dominant[sel], minlength=nbins)
    den = np.bincount(ib, weights=w[sel], minlength=nbins)
    with np.errstate(invalid="ignore", divide="ignore"):
        prof = num / den
    n = _sign_changes(prof[den > 0])
    return m, n, family
