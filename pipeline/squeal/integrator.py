r"""The production integrator of the squeal transient (the loop of paper Fig 4).

Card
----
Each linear subsystem of pipeline.squeal.model is diagonalised (complex modal
form z' = λ z + b u, outputs Re(c z); wheel modes analytically, z_r with
q_r = 2 Re z_r, q̇_r = 2 Re λ_r z_r). Over a step h the force is taken piecewise
linear (first-order hold), which is integrated exactly:

    z_{k+1} = e^{λh} z_k + b [Γ0 u_k + Γ1 (u_{k+1} − u_k)],
    Γ0 = (e^{λh} − 1)/λ,   Γ1 = (e^{λh} − 1 − λh)/(λ² h),

and u_{k+1} is found by Newton each step (pipeline.squeal.kernel). The linear
dynamics are exact for any h; h only has to resolve the contact force's
variation: h = 1/(store_rate · s), s the smallest integer giving at least
``points_per_period`` steps per period of the highest retained mode. Second
order in h (trapezoidal-like force quadrature).

**Initial disturbance**: a lateral impulse I (N s) on the wheel at the contact
at t = 0 (a tap on the tread): q̇_r(0+) = φ_r2 I, q(0) = 0, rail at rest.

**Creep relaxation** (opt-in, pipeline.squeal.model): the lateral force is one
more state, integrated exactly by the same first-order hold with λ = −1/τ; it
starts at its steady value (u2 = 0: it cannot jump).

Inputs: a :class:`pipeline.squeal.model.Model` and the simulation settings.
Outputs: a :class:`Response` (stored states, the six contact outputs, forces)
and the modal histories q, q̇, q̈ in the modal file's order.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from pipeline.core.errors import ParameterError, PipelineError, ResultError
from pipeline.squeal.kernel import INSTANTANEOUS, _loop, law_id
from pipeline.squeal.model import Model, contact_forces, real_system

#: a time step must give at least this many steps per period of the highest mode
MIN_POINTS_PER_PERIOD = 10.0


class DivergenceError(PipelineError):
    """The transient left the physical range (non-finite or runaway state)."""


@dataclass
class Diag:
    """z' = lam z + Bz u (u: force on the rail), outputs Re(Cz z) (rows OUT)."""

    lam: np.ndarray
    Bz: np.ndarray
    Cz: np.ndarray
    n_wz: int  # number of wheel states (first in z)
    to_real: list = field(default_factory=list)  # per block: (slice_z, slice_x, T, P)
    Wq: np.ndarray | None = None  # (n, n_wz): q = Re(Wq z_w)
    Wqd: np.ndarray | None = None
    Wqdd: np.ndarray | None = None
    Bqdd: np.ndarray | None = None  # q̈ = Re(Wqdd z_w) + Bqdd f^w


def _eig_block(A, B, C, name):
    """Diagonalise a real block, keeping one eigenvalue of each conjugate pair.

    x = V z_full with z_j̄ = conj(z_j) for real x, so x = Re(T z) with
    T = V_sel · w (w = 2 for Im λ > 0, 1 for real λ) and z = P x, P = V⁻¹_sel.
    Returns (λ_sel, P B, Re-weighted C V_sel, T, P).
    """
    lam, V = np.linalg.eig(A)
    cond = np.linalg.cond(V)
    if not np.isfinite(cond) or cond > 1e10:
        raise ResultError(
            f"{name} state space is not diagonalisable (eigenvector condition {cond:.2e})"
        )
    Vi = np.linalg.inv(V)
    sel = lam.imag >= 0
    w = np.where(lam.imag[sel] > 0, 2.0, 1.0)
    if np.count_nonzero(lam.imag > 0) != np.count_nonzero(lam.imag < 0):
        raise ResultError(f"{name} state space: eigenvalues are not in conjugate pairs")
    T = V[:, sel] * w
    P = Vi[sel]
    return lam[sel], P @ B, C @ T, T, P


def diagonalise(model: Model) -> Diag:
    """Complex modal form of wheel, rail lat and rail vert (module card)."""
    wh, t = model.wheel, model.track
    n = wh.n
    if wh.ss is None:
        w, z = wh.omega, wh.zeta
        wd = w * np.sqrt(1 - z**2)
        lam_w = -z * w + 1j * wd
        beta = 1.0 / (2j * wd)
        Bw = -(beta[:, None] * wh.phi)  # wheel receives −u
        Cv = 2 * (lam_w[None, :] * wh.phi.T)  # velocities [2, 3]
        Cd = 2 * wh.phi.T.astype(complex)
        Wq = np.diag(2 * np.ones(n)).astype(complex)
        Wqd = np.diag(2 * lam_w)
        Wqdd = np.diag(2 * lam_w**2)
        Bqdd = wh.phi
        # x = [q̇; q] = [2Re(λ z); 2Re(z)];  z = (q̇ − λ̄ q)/(λ − λ̄)
        T = 2 * np.vstack([np.diag(lam_w), np.eye(n)]).astype(complex)
        d = 1.0 / (lam_w - lam_w.conj())
        P = np.hstack([np.diag(d), np.diag(-lam_w.conj() * d)])
        to_real = [(slice(0, n), slice(0, 2 * n), T, P)]
        nwz = n
    else:
        A, B, Cvr, Cdr = wh.state_space()
        lam_w, Bwz, CV, T, P = _eig_block(A, B, np.vstack([Cvr, Cdr]), "coupled wheel")
        Bw = -Bwz
        Cv, Cd = CV[:2], CV[2:]
        Wq, Wqd = T[n : 2 * n], T[:n]
        Aq, Bqdd = wh.qdd_map()
        Wqdd = Aq @ T
        nwz = len(lam_w)
        to_real = [(slice(0, nwz), slice(0, T.shape[0]), T, P)]
    lam = [lam_w]
    Bz = [Bw]
    cols = [np.vstack([Cv[0], Cd[1], Cv[0], Cv[1], np.zeros(nwz), np.zeros(nwz)])]
    zoff, xoff = nwz, to_real[0][1].stop
    for d, row_in, A, B, C in (
        ("lat", 0, t.A_lat, t.B_lat, t.C_lat),
        ("vert", 1, t.A_vert, t.B_vert, t.C_vert),
    ):
        k = A.shape[0]
        if k == 0:
            continue
        lk, bk, ck, Tk, Pk = _eig_block(A, B, C, f"track {d}")
        kz = len(lk)
        Bk = np.zeros((kz, 2), complex)
        Bk[:, row_in] = bk[:, 0]
        Ck = np.zeros((6, kz), complex)
        if d == "lat":
            Ck[0], Ck[4] = -ck[1], ck[1]
        else:
            Ck[1], Ck[5] = -ck[0], ck[1]
        lam.append(lk)
        Bz.append(Bk)
        cols.append(Ck)
        to_real.append((slice(zoff, zoff + kz), slice(xoff, xoff + k), Tk, Pk))
        zoff += kz
        xoff += k
    return Diag(
        lam=np.concatenate(lam),
        Bz=np.vstack(Bz),
        Cz=np.hstack(cols),
        n_wz=nwz,
        to_real=to_real,
        Wq=Wq,
        Wqd=Wqd,
        Wqdd=Wqdd,
        Bqdd=Bqdd,
    )


def z_to_x(dg: Diag, z: np.ndarray, n_x: int) -> np.ndarray:
    """Real paper-basis state from the complex modal state, x = Re(T z) per block."""
    x = np.zeros(n_x)
    for sz, sx, T, _ in dg.to_real:
        x[sx] = (T @ z[sz]).real
    return x


def x_to_z(dg: Diag, x: np.ndarray) -> np.ndarray:
    """Complex modal state from the real paper-basis state, z = P x per block."""
    z = np.zeros(len(dg.lam), complex)
    for sz, sx, _, P in dg.to_real:
        z[sz] = P @ x[sx]
    return z


def _phi01(lam: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """e^{λh}, Γ0 = (e^{λh}−1)/λ, Γ1 = (e^{λh}−1−λh)/(λ²h), with series for small |λh|."""
    x = lam * h
    E = np.exp(x)
    small = np.abs(x) < 1e-4
    xs = np.where(small, 1.0, x)
    G0 = np.where(small, h * (1 + x / 2 + x**2 / 6 + x**3 / 24), (E - 1) / np.where(small, 1, lam))
    G1 = np.where(small, h * (0.5 + x / 6 + x**2 / 24 + x**3 / 120), (E - 1 - xs) / xs**2 * h)
    return E, G0, G1


def _kernel():
    """Return the compiled time-step loop."""
    return _loop


def choose_step(
    f_max_hz: float, store_rate_hz: float, points_per_period: float
) -> tuple[float, int]:
    """Time step h and storage stride s: h = 1/(store_rate s), s minimal with h ≤ 1/(ppp f_max)."""
    s = max(1, math.ceil(points_per_period * f_max_hz / store_rate_hz - 1e-9))
    return 1.0 / (store_rate_hz * s), s


def top_frequency(model: Model) -> float:
    """Highest natural frequency (Hz) of the retained wheel modes and the track models."""
    f = [float(model.wheel.f_hz.max())]
    for A in (model.track.A_lat, model.track.A_vert):
        if A.shape[0]:
            f.append(float(np.max(np.abs(np.linalg.eigvals(A).imag))) / (2 * np.pi))
    return max(f)


def check_step(dt: float, f_top_hz: float, store_rate_hz: float) -> int:
    """Validate a time step; return the storage stride. One-line errors."""
    if not (math.isfinite(dt) and dt > 0):
        raise ParameterError(f"time step dt = {dt} s must be positive")
    if dt > 1.0 / (MIN_POINTS_PER_PERIOD * f_top_hz):
        raise ParameterError(
            f"time step dt = {dt:.3g} s does not resolve the highest retained mode "
            f"({f_top_hz:.0f} Hz): need dt <= {1 / (MIN_POINTS_PER_PERIOD * f_top_hz):.3g} s"
        )
    s = 1.0 / (store_rate_hz * dt)
    if abs(s - round(s)) > 1e-6 * s or round(s) < 1:
        raise ParameterError(
            f"time step dt = {dt:.6g} s must divide the storage interval "
            f"1/{store_rate_hz:g} s exactly"
        )
    return int(round(s))


@dataclass
class Response:
    """A transient: stored samples (SI)."""

    t: np.ndarray
    Zw: np.ndarray
    Zt: np.ndarray
    Y: np.ndarray
    U: np.ndarray
    z_end: np.ndarray
    dt: float
    wall_s: float
    u_end: np.ndarray | None = None  # relaxed runs: (u2, u3, g2) at the end (restart state)

    def F(self, model: Model) -> np.ndarray:
        """Total contact forces [F2, F3] (N)."""
        return np.column_stack([self.U[:, 0] + model.F20, self.U[:, 1] + model.N])


def _start_state(model: Model, dg: Diag, impulse: float, z0) -> np.ndarray:
    """Complex modal start state: ``z0``, or the lateral impulse on the wheel at the contact."""
    if z0 is None:
        # lateral impulse I on the wheel at the contact: Δx_w = B^w e_2 I (q̇_r = φ_r2 I)
        x = np.zeros(real_system(model).A.shape[0])
        Bw = model.wheel.state_space()[1]
        x[: Bw.shape[0]] = Bw[:, 0] * impulse
        z0 = x_to_z(dg, x)
    return np.array(z0, dtype=np.complex128)


def _relaxation(tau_s: float, dt: float, u0: np.ndarray, u_start):
    """Step factors ``rl`` of the lateral force, its start g2_0, and the start forces u0.

    τ = 0: the paper's law (:data:`INSTANTANEOUS`; g2_0 is then not used). τ > 0:
    τ u̇2 + u2 = g2 integrated exactly for g2 piecewise linear (first-order hold);
    the relaxed force starts at its steady value (u2 = 0) unless ``u_start``
    = (u2, u3, g2) of a previous run's ``u_end`` is given.
    """
    if tau_s == 0.0:
        return INSTANTANEOUS, 0.0, u0
    Er, G0r, G1r = _phi01(np.array([-1.0 / tau_s + 0j]), dt)
    rl = np.array([Er[0].real, (G0r[0] - G1r[0]).real / tau_s, G1r[0].real / tau_s])
    if u_start is None:
        return rl, u0[0], np.array([0.0, u0[1]])
    return rl, float(u_start[2]), np.array(u_start[:2], float)


def _diverged(status: int, t_bad: float, dt: float, vmax: float) -> None:
    """Raise the one-line :class:`DivergenceError` of a kernel status."""
    why = (
        "the contact force equation had no solution (Newton failed)"
        if status == 1
        else f"a contact velocity exceeded {vmax} m/s, the penetration 10 mm, or a value "
        "became non-finite"
    )
    raise DivergenceError(
        f"transient diverged at t = {t_bad:.6g} s: {why}; nothing written "
        f"(check dt = {dt:.3g} s and the model inputs)"
    )


def simulate(
    model: Model,
    t_end: float,
    dt: float,
    every: int,
    impulse: float = 0.0,
    z0: np.ndarray | None = None,
    dg: Diag | None = None,
    t0: float = 0.0,
    vmax: float = 50.0,
    tau_s: float = 0.0,
    u_start: np.ndarray | None = None,
) -> Response:
    """Production integrator (module card). Raises :class:`DivergenceError` on a runaway.

    Parameters
    ----------
    t_end, dt
        End time and step (s); ``every`` steps between stored samples.
    impulse
        Lateral impulse on the wheel at the contact at t = t0 (N s).
    z0
        Optional complex modal start state (replaces the impulse).
    vmax
        Contact velocity (m/s) beyond which the run is declared diverged (also: a
        penetration |Δy3| above 10 mm, or any non-finite value).
    tau_s
        Creep relaxation time τ = L/V (s) of the lateral force (module card, "Creep
        relaxation"); 0 (default) is the paper's instantaneous law (the kernel's
        ``rl`` = :data:`INSTANTANEOUS`, bit for bit the arithmetic of the law alone).
        With τ > 0 the lateral force starts at its steady value
        (u2 = 0: it cannot jump) unless ``u_start`` = (u2, u3, g2) of a previous
        run's ``u_end`` is given.
    """
    if not (math.isfinite(t_end) and t_end > t0):
        raise ParameterError(f"t_end = {t_end} s must be after t0 = {t0} s")
    dg = dg or diagonalise(model)
    E, G0, G1 = _phi01(dg.lam, dt)
    W0 = dg.Bz * (G0 - G1)[:, None]
    W1 = dg.Bz * G1[:, None]
    D = (dg.Cz @ W1).real
    z = _start_state(model, dg, impulse, z0)
    y = (dg.Cz @ z).real
    u0 = np.array(contact_forces(model, y[0], y[1]))
    if not (math.isfinite(tau_s) and tau_s >= 0):
        raise ParameterError(f"creep relaxation time tau = {tau_s} s must be >= 0")
    c = model.contact
    cp = np.array(
        [c.gamma0, c.law.V, c.law.mu_stat, c.law.K, c.law.c1, c.law.c2, c.N, model.k_h, model.F20]
    )
    nsteps = int(round((t_end - t0) / dt))
    rl, g2_0, u0 = _relaxation(tau_s, dt, u0, u_start)
    loop = _kernel()
    w0 = time.perf_counter()
    Zs, Ys, Us, z_end, g2_end, status, bad = loop(
        E, np.ascontiguousarray(W0), np.ascontiguousarray(W1), np.ascontiguousarray(dg.Cz),
        D, z, u0, g2_0, rl, nsteps, every, dg.n_wz, cp, law_id(model.vertical_law), vmax,
    )
    wall = time.perf_counter() - w0
    u_end = None if tau_s == 0.0 else np.array([Us[-1, 0], Us[-1, 1], g2_end])
    if status:
        _diverged(status, t0 + (bad + 1) * dt, dt, vmax)
    t = t0 + np.arange(Zs.shape[0]) * dt * every
    return Response(
        t=t,
        Zw=Zs[:, : dg.n_wz],
        Zt=Zs[:, dg.n_wz :],
        Y=Ys,
        U=Us,
        z_end=z_end,
        dt=dt,
        wall_s=wall,
        u_end=u_end,
    )


def real_states(dg: Diag, resp: Response, n_x: int) -> np.ndarray:
    """Paper-basis real states x(t) (k, n_x) at the stored samples."""
    Z = np.hstack([resp.Zw, resp.Zt])
    X = np.zeros((Z.shape[0], n_x))
    for sz, sx, T, _ in dg.to_real:
        X[:, sx] = _real_product(Z[:, sz], T.T)
    return X


def real_projection(dg: Diag, resp: Response, W: np.ndarray) -> np.ndarray:
    """x(t) W (k, m) for a real (n_x, m) matrix W, without forming the states x(t).

    Each block of x is Re(Z_b T_bᵀ), and Re(Z_b T_bᵀ) W_b = Re(Z_b (T_bᵀ W_b)) for a real
    W_b: a product with m columns instead of n_x (what a modal filter needs of x).
    """
    W = np.asarray(W, dtype=float)
    Z = np.hstack([resp.Zw, resp.Zt])
    out = np.zeros((Z.shape[0], W.shape[1]))
    for sz, sx, T, _ in dg.to_real:
        out += _real_product(Z[:, sz], T.T @ W[sx])
    return out


def _real_product(Z: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Re(Z W) = Re Z Re W − Im Z Im W as one real product.

    The complex Z is read in place as a real array of interleaved (Re, Im) columns
    against W's rows interleaved as (Re W, −Im W): half the work of the complex product,
    and no copies of Re Z and Im Z (strided views, which BLAS cannot read directly).
    """
    W = np.asarray(W)
    Z = np.ascontiguousarray(Z, dtype=complex)
    if not np.iscomplexobj(W):
        return Z.real @ W
    Wf = np.empty((2 * W.shape[0], W.shape[1]))
    Wf[0::2], Wf[1::2] = W.real, -W.imag
    return Z.view(np.float64) @ Wf


def modal_histories(model: Model, dg: Diag, resp: Response) -> tuple[np.ndarray, ...]:
    """q, q̇, q̈ (k, n_file) in the modal file's order (zero columns for dropped modes)."""
    k, n = resp.Zw.shape[0], model.wheel.n
    fw = -resp.U  # force on the wheel
    q = _real_product(resp.Zw, dg.Wq.T)
    qd = _real_product(resp.Zw, dg.Wqd.T)
    qdd = _real_product(resp.Zw, dg.Wqdd.T) + fw @ np.asarray(dg.Bqdd).T
    out = []
    for a in (q, qd, qdd):
        full = np.zeros((k, model.wheel.n_file))
        full[:, model.wheel.index] = a[:, :n]
        out.append(full)
    return tuple(out)


def run_transient(
    model: Model,
    p: dict,
    dt: float | None = None,
    t_end: float | None = None,
    tau_s: float = 0.0,
):
    """Simulate with the parameter file's settings; returns (resp, dg, dt, every, fs)."""
    fs = p["simulation.store_rate_hz"]
    f_top = top_frequency(model)
    if dt is None:
        dt, every = choose_step(f_top, fs, p["simulation.points_per_period"])
    every = check_step(dt, f_top, fs)
    dg = diagonalise(model)
    # compile or load the cache
    simulate(model, 2 * dt * every, dt, every, impulse=0.0, dg=dg, tau_s=tau_s)
    resp = simulate(
        model,
        t_end or p["simulation.t_end_s"],
        dt,
        every,
        impulse=p["simulation.impulse_lat_Ns"],
        dg=dg,
        tau_s=tau_s,
    )
    return resp, dg, dt, every, fs
