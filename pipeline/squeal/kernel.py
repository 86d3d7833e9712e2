r"""The compiled time-step loop of the squeal transient (numba).

Card
----
One step of the production integrator (pipeline.squeal.integrator): the exact
modal update of every linear state over h with a first-order hold on the
contact force,

    z_{k+1} = e^{λh} z_k + b [Γ0 u_k + Γ1 (u_{k+1} − u_k)],

then u_{k+1} = g(outputs(z_{k+1})), a 2 × 2 nonlinear equation (eq 6-10) solved
by Newton with backtracking, implicit in the contact, so the stiff adhesion
branch of eq 7 is stable. With creep relaxation the lateral force obeys
τ u̇2 + u2 = g2, integrated exactly for g2 piecewise linear:

    u2_{k+1} = e^{−h/τ} u2_k + [(Γ0 − Γ1) g2_k + Γ1 g2_{k+1}] / τ,

the first row of the Newton system (the second row is unchanged). With the
paper's instantaneous law, ``rl`` = :data:`INSTANTANEOUS` makes the known part
exactly 0.0 and the factors 1.0, so every operation gives the same
floating-point result as an instantaneous-only loop. Compiled at first call and
cached on disk (pipeline/__pycache__).

Inputs: the step matrices of the diagonal form and the contact parameters.
Outputs: stored states, outputs and forces, and a status (0 ok, 1 Newton failed,
2 runaway).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from pipeline.squeal import contact as ct

# numba-compiled at first call and cached on disk (pipeline/__pycache__)
_mu2_nb = numba.njit(cache=True)(ct.mu2_scalar)


@numba.njit(cache=True)
def _forces(y0, y1, gamma0, V, mu_stat, K, c1, c2, N, k_h, law, F20):
    if law == 0:
        F3 = N + k_h * y1
        dF3 = k_h
        if F3 <= 0.0:
            F3, dF3 = 0.0, 0.0
    else:
        d0 = 1.5 * N / k_h
        s = 1.0 + y1 / d0
        if s > 0.0:
            F3 = N * s**1.5
            dF3 = 1.5 * N * math.sqrt(s) / d0
        else:
            F3, dF3 = 0.0, 0.0
    mu2, slope = _mu2_nb(gamma0 + y0 / V, V, mu_stat, K, c1, c2)
    return mu2 * F3 - F20, F3 - N, slope * F3 / V, mu2 * dF3, dF3


@numba.njit(cache=True)
def _store_sample(s, z, Cz, Zs, Ys, Us, u2, u3, vmax):
    """Store output sample ``s`` (states, the six outputs Cz z, the contact forces).

    Returns False when the run has diverged: penetration beyond 10 mm, or an
    output beyond ``vmax`` (False for NaN too).
    """
    nz = z.shape[0]
    for i in range(nz):
        Zs[s, i] = z[i]
    for r in range(6):
        acc = 0.0
        for j in range(nz):
            acc += (Cz[r, j] * z[j]).real
        Ys[s, r] = acc
    Us[s, 0], Us[s, 1] = u2, u3
    ok = abs(Ys[s, 1]) < 0.01  # penetration beyond 10 mm: nonsense
    for r in (0, 2, 3, 4, 5):
        ok = ok and abs(Ys[s, r]) < vmax
    return ok


@numba.njit(cache=True)
def _trial_forces(yp0, yp1, D, w2, w3, gamma0, V, mu_stat, K, c1, c2, N, k_h, law, F20):
    """Contact outputs y = yp + D w at the trial forces w = (u2, u3), and g(y) (see _forces)."""
    y0 = yp0 + D[0, 0] * w2 + D[0, 1] * w3
    y1 = yp1 + D[1, 0] * w2 + D[1, 1] * w3
    return _forces(y0, y1, gamma0, V, mu_stat, K, c1, c2, N, k_h, law, F20)


@numba.njit(cache=True)
def _newton(yp0, yp1, D, u2, u3, ar, r1, gamma0, V, mu_stat, K, c1, c2, N, k_h, law, F20, tol):
    """Solve u2 = ar + r1 g2(y(u)), u3 = g3(y(u)), y = yp + D u, by Newton from (u2, u3).

    Backtracking never accepts a step that increases the residual; the force
    evaluation of an accepted trial point is reused by the next iteration.
    Returns (u2, u3, g2 at the solution, converged).
    """
    v2, v3 = u2, u3
    ok = False
    g2, g3, a, b, c = _trial_forces(
        yp0, yp1, D, v2, v3, gamma0, V, mu_stat, K, c1, c2, N, k_h, law, F20
    )
    for _it in range(60):
        r2, r3 = v2 - ar - r1 * g2, v3 - g3
        J11 = 1.0 - r1 * (a * D[0, 0] + b * D[1, 0])
        J12 = -r1 * (a * D[0, 1] + b * D[1, 1])
        J21 = -c * D[1, 0]
        J22 = 1.0 - c * D[1, 1]
        det = J11 * J22 - J12 * J21
        if det == 0.0 or not math.isfinite(det):
            break
        d2 = (J22 * r2 - J12 * r3) / det
        d3 = (-J21 * r2 + J11 * r3) / det
        # backtracking: never accept a step that increases the residual
        res0 = abs(r2) + abs(r3)
        lam_ = 1.0
        for _ls in range(30):
            w2, w3 = v2 - lam_ * d2, v3 - lam_ * d3
            g2, g3, a, b, c = _trial_forces(
                yp0, yp1, D, w2, w3, gamma0, V, mu_stat, K, c1, c2, N, k_h, law, F20
            )
            if abs(w2 - ar - r1 * g2) + abs(w3 - g3) <= res0 or lam_ < 1e-6:
                break
            lam_ *= 0.5
        v2, v3 = w2, w3
        if abs(lam_ * d2) + abs(lam_ * d3) <= tol:
            ok = True
            break
    return v2, v3, g2, ok


#: ``rl`` of the paper's instantaneous law (eq 6-9): the τ → 0 limit of the relaxed
#: step, e^{−h/τ} → 0, (Γ0 − Γ1)/τ → 0, Γ1/τ → 1, i.e. u2 = g2(y(u)).
INSTANTANEOUS = np.array([0.0, 0.0, 1.0])


@numba.njit(cache=True)
def _loop(E, W0, W1, Cz, D, z, u0, g2_0, rl, nsteps, every, nwz, cp, law, vmax):
    """Step the transient: exact modal update, then Newton on the 2 × 2 force equation.

    ``rl`` = (e^{−h/τ}, (Γ0 − Γ1)/τ, Γ1/τ) of λ = −1/τ relaxes the lateral creep
    force (module card, "Creep relaxation"); ``g2_0`` is the quasi-static lateral
    force g2 = μ2(γ) F3 − F20 at the start. Newton solves
    u2 = e^{−h/τ} u2_k + (Γ0−Γ1)/τ g2_k + Γ1/τ g2(y(u)),  u3 = g3(y(u)).
    With ``rl`` = :data:`INSTANTANEOUS` (the paper's law, u2 = g2(y(u))) the known
    part is exactly 0.0 and the factors 1.0, so every operation gives the same
    floating-point result as an instantaneous-only loop (x − 0.0 = x, 1.0 · x = x).
    """
    nz = z.shape[0]
    nst = nsteps // every + 1
    Zs = np.zeros((nst, nz), np.complex128)
    Ys = np.zeros((nst, 6))
    Us = np.zeros((nst, 2))
    er, r0, r1 = rl[0], rl[1], rl[2]
    relaxed = er != 0.0 or r0 != 0.0
    gamma0, V, mu_stat, K, c1, c2, N, k_h, F20 = (
        cp[0],
        cp[1],
        cp[2],
        cp[3],
        cp[4],
        cp[5],
        cp[6],
        cp[7],
        cp[8],
    )
    tol = 1e-12 * N
    u2, u3 = u0[0], u0[1]
    g2k = g2_0
    zp = np.empty(nz, np.complex128)
    status, bad_step = 0, -1
    _store_sample(0, z, Cz, Zs, Ys, Us, u2, u3, vmax)  # the start is stored, not checked
    for k in range(nsteps):
        yp0, yp1 = 0.0, 0.0
        for j in range(nz):
            zp[j] = E[j] * z[j] + W0[j, 0] * u2 + W0[j, 1] * u3
            yp0 += (Cz[0, j] * zp[j]).real
            yp1 += (Cz[1, j] * zp[j]).real
        # known part of the (relaxed) lateral force at the end of the step
        ar = er * u2 + r0 * g2k if relaxed else 0.0
        # Newton on u = g(yp + D u), 2 unknowns, from the previous force
        v2, v3, g2, ok = _newton(yp0, yp1, D, u2, u3, ar, r1, gamma0, V, mu_stat, K, c1, c2, N,
                                 k_h, law, F20, tol)
        if not ok:
            status, bad_step = 1, k
            break
        u2, u3 = v2, v3
        g2k = g2
        for j in range(nz):
            z[j] = zp[j] + W1[j, 0] * u2 + W1[j, 1] * u3
        if (k + 1) % every == 0:
            if not _store_sample((k + 1) // every, z, Cz, Zs, Ys, Us, u2, u3, vmax):
                status, bad_step = 2, k
                break
    return Zs, Ys, Us, z, g2k, status, bad_step


def law_id(law: str) -> int:
    """0: linear eq 10, 1: nonlinear Hertz."""
    return 0 if law == "linear" else 1
