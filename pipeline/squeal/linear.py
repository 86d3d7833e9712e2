r"""Linear stability of the squeal system about the steady curving state.

Card
----
The model of pipeline.squeal.model linearised about Δv2 = Δy3 = 0:
x' = (A + B J C) x with the contact Jacobian J = [[c, μ2(γ2) k_h], [0, k_h]],
c = N (dμ2/dγ)(γ2)/V (N s/m), acting on (Δv2, Δy3) (eq 6-10 linearised). Its
complex eigenvalues λ = σ + iω give the growth rate σ (squeal where σ > 0) and
frequency of each root; the eigenvector says which wheel mode carries it.

The rail alone, the wheel held still, obeys 1 + c Y_rail(ω) = 0 (Y_rail the
lateral point mobility of eq 4-5): it is unstable under the friction damper
where |c| Re Y_rail > 1 (Nyquist criterion), whatever the wheel does
(:func:`rail_friction_eigenvalues`). With creep relaxation (τ = L/V) the
criterion becomes |c| Re[Y_rail/(1 + iωτ)] > 1.

This analysis is the independent check of the transient (its early growth,
pipeline.squeal.analysis) and the basis of the regime map and the sweeps.
"""

from __future__ import annotations

import numpy as np

from pipeline.squeal.model import Model, Track, contact_jacobian, real_system, relaxed_matrix


def stability(model: Model, tau_s: float = 0.0, left: bool = True) -> list[dict]:
    """Complex eigenvalues of the system linearised about the steady curving state.

    Returns one entry per oscillatory eigenvalue (Im λ > 0) and per real one,
    sorted by decreasing growth rate: ``sigma_per_s`` (Re λ), ``f_hz`` (Im λ/2π),
    ``zeta`` (−Re λ/|λ|), ``mode`` (label of the wheel mode with the largest
    share of the eigenvector's modal energy ω²|q|² + |q̇|²), ``share``.
    With ``tau_s`` > 0 the lateral force is relaxed (τ u̇2 = −u2 + J[0]·(Δv2, Δy3),
    pipeline.squeal.model) and u2 is the last state (the left vectors ``_left`` then act on
    [x, u2]). ``_right`` is the (right) eigenvector; ``left=False`` skips the left ones
    (the inverse of the eigenvector matrix), for callers that only need the roots.
    """
    rs = real_system(model)
    if tau_s > 0:
        Acl = relaxed_matrix(model, tau_s)
    else:
        Acl = rs.A + rs.B @ contact_jacobian(model) @ rs.C[:2]
    lam, V = np.linalg.eig(Acl)
    Vinv = np.linalg.inv(V) if left else None
    E = wheel_energy(model, V)
    out = []
    for j in np.argsort(-lam.real):
        L = lam[j]
        if L.imag < 0:
            continue
        v = V[:, j]
        e = E[:, j]
        r = int(np.argmax(e))
        out.append(
            {
                "sigma_per_s": float(L.real),
                "f_hz": float(L.imag / (2 * np.pi)),
                "zeta": float(-L.real / abs(L)) if abs(L) > 0 else 0.0,
                "mode": model.wheel.labels[r],
                "mode_index": r,
                "share": float(e[r] / e.sum()) if e.sum() > 0 else 0.0,
                "_left": Vinv[j] if left else None,
                "_right": v,
            }
        )
    return out


def wheel_energy(model: Model, vectors: np.ndarray) -> np.ndarray:
    """Energy ω²|q|² + |q̇|² of each wheel mode in each eigenvector (columns): (n, k).

    The label of a root is the wheel mode of the largest share (:func:`stability`).
    """
    n, w = model.wheel.n, model.wheel.omega
    return np.abs(vectors[:n]) ** 2 + (w[:, None] * np.abs(vectors[n : 2 * n])) ** 2


def relaxed_stability(model: Model, tau_s: float) -> list[tuple[str, float, float]]:
    """Unstable roots (mode, f_hz, sigma_per_s) with a creep-force lag τ u̇2 = −u2 + δu2.

    A diagnostic of what the loop leaves out (pipeline.squeal.model): the lateral force
    follows its linearised value δu2 = J[0]·(Δv2, Δy3) with a first-order lag
    τ = L/V (relaxation length L); u3 stays instantaneous. τ = 0 is :func:`stability`.
    """
    rs = real_system(model)
    J = contact_jacobian(model)
    if tau_s <= 0:
        M = rs.A + rs.B @ J @ rs.C[:2]
    else:
        M = relaxed_matrix(model, tau_s)
    lam, vec = np.linalg.eig(M)
    E = wheel_energy(model, vec)
    out = []
    for j in np.argsort(-lam.real):
        if lam[j].real <= 0 or lam[j].imag < 0:
            continue
        lab = model.wheel.labels[int(np.argmax(E[:, j]))]
        out.append((lab, float(lam[j].imag / (2 * np.pi)), float(lam[j].real)))
    return out


def rail_mobility(track: Track, f_hz: np.ndarray) -> np.ndarray:
    """Lateral point mobility of the rail at the contact, Y = v2/F2 (m/(N s)), from eq 4-5."""
    A, B, C = track.A_lat, track.B_lat, track.C_lat[1]
    eye = np.eye(A.shape[0])
    return np.array([(C @ np.linalg.solve(2j * np.pi * f * eye - A, B))[0] for f in f_hz])


def rail_friction_eigenvalues(
    model: Model, track: Track | None = None, tau_s: float = 0.0
) -> list[tuple[float, float]]:
    """Unstable eigenvalues (f_hz, sigma_per_s) of the rail under the contact, wheel held still.

    With the wheel rigid, Δv2 = −v2^r and the linearised lateral force is
    u2 = c Δv2, c = N dμ2/dγ / V (< 0, falling friction): ẋ = (A_lat − c B_lat C_v) x.
    The vertical loop does not feed back into it (u3 depends on Δy3 only). An
    unstable root means the track itself squeals under the friction law,
    whatever the wheel does; its condition near a frequency is
    |c| Re Y_rail(ω) > 1 (the Nyquist criterion for 1 + c Y_rail = 0).
    With ``tau_s`` > 0 the force is relaxed, τ u̇2 = −u2 − c v2^r (state [x, u2]):
    the criterion becomes |c| Re[Y_rail/(1 + iωτ)] > 1.
    """
    t = track or model.track
    if t.A_lat.shape[0] == 0:
        return []
    c = model.contact.slope_0 * model.N / model.contact.law.V
    if tau_s > 0:
        k = t.A_lat.shape[0]
        M = np.zeros((k + 1, k + 1))
        M[:k, :k] = t.A_lat
        M[:k, k] = t.B_lat[:, 0]
        M[k, :k] = -c * t.C_lat[1] / tau_s
        M[k, k] = -1.0 / tau_s
        lam = np.linalg.eigvals(M)
    else:
        lam = np.linalg.eigvals(t.A_lat - c * t.B_lat @ t.C_lat[1:2])
    lam = lam[(lam.real > 0) & (lam.imag >= 0)]
    return [(float(x.imag / (2 * np.pi)), float(x.real)) for x in lam[np.argsort(-lam.real)]]
