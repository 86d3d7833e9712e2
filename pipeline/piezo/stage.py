"""Stage ``piezo``: the piezo-shunted wheel (paper §2.6, §3, eq 13-17, Tables 5-8, Figs 5/12, 7, 8).

Physics card
------------
Model: the free 3D wheel (geometry/wheel.toml, steel of Table 2) with 15 + 15
PZT patches (Table 6, params/piezo.toml) bonded on the flat rim faces
(geometry/patches.py), P2 tetrahedra for u everywhere and φ in the patches
(pipeline.piezo.fe, forms in pipeline.core.forms); mesh: member ``h_scale`` of the
size family params/piezo_mesh.toml (every size times h; the bonded-face edges of
the patches, where the steel/PZT corner concentrates strain and charge, graded
finest; geometry/patches.py). Production (``cyclic``): the sector of one patch
pair, solved harmonic by harmonic and expanded exactly to the ring
(pipeline.piezo.cyclic; the same answers as the whole ring on the same mesh,
tests/test_piezo_ring.py, with 1/15 of the dofs per solve); else the whole
ring. Each patch's ground electrode is its bonded face (φ = 0); circuit j joins
the hot electrodes of the front and back patch at angle θ_j, the back one with
polarity ``circuits.back_polarity`` (one voltage unknown per circuit,
equipotential electrodes).

* Short circuit (all V_j = 0): ω_E, mass-normalised modes Φ (labels (m, n,
  family) by pipeline.modal.solid3d.classify_modes, i.e. pipeline.modal.axisym.classify).
* Open circuit (all Q_j = 0): ω_D. K² = (ω_D² − ω_E²)/ω_E² (eq 16) for every
  axial n = 0 mode below ``fmax_K_hz`` (twins averaged).
* Clamped capacitance C^S (u = 0) of each circuit, the free one, and the
  residual capacitance C_eff = C_free − Σ_retained θᵀθ/ω² that a model
  reduced to the retained short-circuit modes needs; modal coupling Θ (C per
  unit modal coordinate). Reduced model (pipeline.piezo.fe eq 3): its open-
  circuit frequencies are compared with the FE's, error / (ω_D² − ω_E²).
* Shunt design (pipeline.piezo.shunt): R shunt at (2,0) (eq 13 as printed, Hagood &
  von Flotow, exact single-mode), RL at (2,0) and (3,0) (eq 15 both variants,
  eq 14 corrected), each with the per-circuit capacitance C_eff.
* Shunted lateral receptance at the contact point (unit force in direction 2)
  by the reduced model with eq 1 modal damping for the four cases of Table 8
  (circuit groups as the paper defines them, piezo.CASES; case 4 split by
  pipeline.scenarios.resolve.suggest_split), and by the full FE
  (the circuit admittance on the circuit unknowns; structural damping 0 in
  both for this comparison): agreement in dB near the peaks. Added damping by
  eq 17 (half-power) and ζ_eq = 1/(2 max|H/H_static|), H_static = φ_c²/ω_E²
  of the target mode, minus the structural ζ of eq 1.

Outputs: ``results/piezo/coupling.npz`` (pipeline.core.contracts), ``summary.json``,
``response.npz`` (the receptances), figures fig12_patch_layout.png,
fig07_shunted_response.png, fig08_half_power.png.
"""

from __future__ import annotations

import argparse
import math
import resource
import time
from pathlib import Path

import numpy as np

from pipeline.core.paths import PARAMS
from pipeline.piezo import fe as pf
from pipeline.piezo import material as pm
from pipeline.piezo import shunt
from pipeline.core.cli import run
from pipeline.core.errors import ParameterError
from pipeline.core.io import provenance, write_json, write_npz, write_summary
from pipeline.core.materials import solid
from pipeline.core.progress import PeakMemory, Progress

TWO_PI = 2 * math.pi
MESH_TOML = PARAMS / "piezo_mesh.toml"
TARGETS = ((2, 0), (3, 0))
# Table 8's four cases, as the paper's §4.2 defines them: (shunt, target mode) per
# circuit group. They are defined here, not read from params/scenarios/, so that editing
# a scenario file reruns only that scenario's chain (each chain computes its own added
# damping in pipeline.scenarios.resolve); case 4's 8/7 split comes from the same rule,
# pipeline.scenarios.resolve.suggest_split, that params/scenarios/case4_rl_multi.toml is checked
# against in tests/test_scenarios.py.
CASES = {
    1: "RL tuned to (2,0) on all 15 circuits",
    2: "RL tuned to (3,0) on all 15 circuits",
    3: "R tuned to (2,0) on all 15 circuits",
    4: "RL multimode: 8 circuits tuned to (2,0), 7 to (3,0)",
}
PAPER = {  # paper values, for the side-by-side tables only (never an output value)
    "table7": {"R_2_0": 25000.0, "RL_2_0": (2100.0, 11.2), "RL_3_0": (600.0, 1.56)},
    "table8": {1: (0.037, 4.0e-5), 2: (4.0e-5, 0.04), 3: (9.89e-4, 7.76e-4), 4: (0.0227, 0.0332)},
}


def eq1_zeta(n_nc: np.ndarray, family: np.ndarray) -> np.ndarray:
    """Modal damping of eq 1 (η read as ζ, DESIGN.md §4): 0.001 (n = 0), 0.01 (n = 1), 1e-4."""
    z = np.where(n_nc == 0, 1e-3, np.where(n_nc == 1, 1e-2, 1e-4))
    return np.where(np.asarray(family) == "rigid", 0.0, z)


# ---------------------------------------------------------------------------
# model
# ---------------------------------------------------------------------------


def facet_index(mesh, tri: np.ndarray) -> np.ndarray:
    """Return the skfem facet indices of triangles ``tri`` (3, nf) (node indices)."""
    f = np.sort(mesh.facets, axis=0)
    key = {tuple(c): i for i, c in enumerate(f.T)}
    tri = np.sort(tri, axis=0)
    try:
        return np.array([key[tuple(c)] for c in tri.T], dtype=np.int64)
    except KeyError as exc:  # pragma: no cover - a non-conforming mesh
        raise RuntimeError(
            "electrode triangle is not a mesh facet (non-conforming fragment?)"
        ) from exc


def build_model(
    wheel_params: dict,
    pz: dict,
    mesh_params: dict,
    h_scale: float,
    d31_source: str | None = None,
    sector: bool = False,
):
    """Mesh the wheel with patches and assemble the coupled FE; return (geo, mesh, assembled, mat).

    ``mesh_params``: params/piezo_mesh.toml (geometry.patches.load_mesh), sizes at h = 1.
    ``sector``: the cyclic sector of patch pair 00 only (one circuit), for
    :func:`pipeline.piezo.fe.cyclic_harmonic`.
    """
    from geometry import patches as gp

    geo = gp.build(wheel_params, pz, mesh_params, h_scale=h_scale, sector=sector)
    mesh, a, mat = assemble_geo(geo, pz, d31_source)
    return geo, mesh, a, mat


def assemble_geo(geo: dict, pz: dict, d31_source: str | None = None):
    """Assemble the coupled FE on the mesh ``geo`` (geometry.patches.build); return (mesh, a, mat).

    Patch kk is wired to circuit kk (front +1, back ``circuits.back_polarity``);
    the number of circuits is the number of distinct patch indices.
    """
    import logging

    from skfem import MeshTet

    logging.getLogger("skfem").setLevel(logging.ERROR)
    mesh = MeshTet(geo["p"], geo["t"])
    steel = solid("wheel_steel")
    mat = pm.from_params(pz, d31_source)
    parts = [pf.ElasticPart(geo["volumes"]["wheel"], steel.lam, steel.mu, steel.rho)]
    pol = int(pz["circuits.back_polarity"])
    tens = {
        side: pm.rotated_tensors(mat, [0.0, 1.0 if side == "front" else -1.0, 0.0])
        for side in ("front", "back")
    }
    circuit = {k: c for c, k in enumerate(sorted({p.index for p in geo["patches"]}))}
    regions = []
    for p in geo["patches"]:
        C, e, eps = tens[p.side]
        hot = facet_index(mesh, geo["surfaces"][f"electrode_{p.index:02d}_{p.side}_hot"])
        gnd = facet_index(mesh, geo["surfaces"][f"electrode_{p.index:02d}_{p.side}_ground"])
        regions.append(
            pf.PiezoRegion(
                p.name,
                geo["volumes"][p.name],
                C,
                e,
                eps,
                mat.rho,
                hot,
                gnd,
                circuit=circuit[p.index],
                sign=1.0 if p.side == "front" else float(pol),
                material_key=p.side,
            )
        )
    a = pf.assemble(mesh, parts, regions, len(circuit))
    return mesh, a, mat


def contact_dofs(a: pf.Assembled, mesh, x_contact: np.ndarray) -> np.ndarray:
    """Return the u dofs (direction 2 = X2, direction 3 = X3) of the node at the contact point."""
    d = np.linalg.norm(mesh.p - x_contact[:, None], axis=0)
    node = int(np.argmin(d))
    if d[node] > 1e-6:
        raise RuntimeError(f"no mesh node at the contact point (nearest {d[node]:.2e} m)")
    nd = a.ubasis.nodal_dofs[:, node]
    return np.array([nd[1], nd[2]])


def section_points(mesh, geo, theta_grid: float = 0.0):
    """Return (r, y, weight) of the section sample points of ``mesh`` at θ = ``theta_grid``.

    Points inside patches are dropped (the patches exist only at their
    angles), so that the harmonic analysis sees the wheel alone.
    """
    from pipeline.modal import solid3d as modal3d

    s0 = modal3d.section_sampler(mesh, thetas=np.array([theta_grid]), theta_grid=theta_grid)
    keep = np.ones(s0.r.size, dtype=bool)
    for p in geo["patches"]:
        y0, y1 = sorted((p.y_bond, p.y_free))
        keep &= ~(
            (s0.r >= p.r_in - 1e-9)
            & (s0.r <= p.r_out + 1e-9)
            & (s0.y > y0 - 1e-9)
            & (s0.y < y1 + 1e-9)
        )
    return s0.r[keep], s0.y[keep], s0.weight[keep]


def label_modes(mesh, geo, phi, f_hz, m_max: int = 12):
    """Classify modes with the 3D model's rule (pipeline.modal.solid3d / pipeline.modal.axisym.classify)."""
    from pipeline.modal import solid3d as modal3d

    r, y, w = section_points(mesh, geo)
    s = modal3d.section_sampler(mesh, n_theta=48, points=(r, y))
    s.weight[:] = w
    m_nd, n_nc, fam, purity, _ = modal3d.classify_modes(s, phi, f_hz, m_max)
    return m_nd, n_nc, fam, purity


def model_full(a: pf.Assembled, geo: dict, mesh, n_modes: int, sigma: float):
    """Solve the whole ring: return (Ring, labels (m, n, family, purity), full-FE receptance).

    Short- and open-circuit modes from one factorisation
    (pipeline.piezo.fe.modes_short_open), Θ, C^S, C_free(σ), the patch
    charges and the residual terms for the unit X2 force at the contact.
    """
    from pipeline.piezo.cyclic import Ring

    cdofs = contact_dofs(a, mesh, geo["contact"])
    e2 = np.zeros(a.n_u)
    e2[cdofs[0]] = 1.0
    sol = pf.modes_short_open(a, n_modes, sigma, loads=e2)
    lam_s, phi_s = sol["short"]
    lam_o, phi_o = sol["open"]
    f_s = np.sign(lam_s) * np.sqrt(abs(lam_s)) / TWO_PI
    labels = label_modes(mesh, geo, phi_s, f_s)
    j_open, mac = pair_open(phi_s, phi_o, a.M)
    tp = pf.TwoPort.of(a)
    Theta = tp.theta(phi_s)
    qreg = tp.region_charges(phi_s)
    n_c = a.n_circuits
    circuit = {k: c for c, k in enumerate(sorted({p.index for p in geo["patches"]}))}
    q = {s_: np.zeros((len(lam_s), n_c)) for s_ in ("front", "back")}
    for r, p in enumerate(geo["patches"]):
        q[p.side][:, circuit[p.index]] += qreg[:, r]
    # residual terms of the truncated modes (pipeline.piezo.fe.truncation_residuals), u_f
    # from the same factor as the modes
    u_f = sol["u_loads"][:, 0]
    rho, h_res = pf.truncation_residuals(a.P.T @ tp.hot_charges(u_f[:, None])[:, 0],
                                         float(e2 @ u_f), Theta, phi_s.T @ e2, phi_s.T @ e2,
                                         lam_s, sigma)
    ring = Ring(lam_s=lam_s, lam_o=lam_o, j_open=j_open,
                mac=mac, phi_c=phi_s[cdofs].T, Theta=Theta, CS=tp.clamped_capacitance(),
                C_free=sol["C_free"], q_front=q["front"], q_back=q["back"], rho=rho,
                h_res=h_res, f_complete_hz=float(f_s[-1]), samples=np.zeros((3, 0, 0, 0)),
                n_dof_u=int(a.n_u))

    def full_fe(omega, Y):
        return full_fe_receptance(a, omega, Y, cdofs[0], cdofs[0])

    return ring, labels, full_fe


def model_cyclic(a: pf.Assembled, geo: dict, mesh, n_elastic: int, sigma: float,
                 progress=None, workers: int = 1):
    """Solve the cyclic sector harmonic by harmonic (pipeline.piezo.cyclic, exact).

    ``n_elastic`` elastic modes per harmonic, ``workers`` harmonics at a time.
    Returns (Ring, labels (m, n, family, purity), full-FE receptance for
    identical shunts on all circuits), as :func:`model_full` for the ring.
    """
    from pipeline.modal import solid3d as modal3d
    from pipeline.piezo import cyclic as pcy

    alpha = geo["sector_angle"]
    theta0 = float(np.mean([p.theta_c for p in geo["patches"]]))
    r, y, w = section_points(mesh, geo, theta0)
    sampler = modal3d.section_sampler(mesh, points=(r, y),
                                      thetas=theta0 + alpha * np.array([-1.0, 0.0, 1.0]) / 3)
    sampler.weight[:] = w
    note = None if progress is None else (lambda msg: progress.update(1, msg))
    ring = pcy.ring_from_sector(a, geo, n_elastic, sigma, sampler, note, workers)
    f_s = np.sign(ring.lam_s) * np.sqrt(abs(ring.lam_s)) / TWO_PI
    labels = modal3d.classify_modes(pcy.BlochSamples(r, y, w), ring.samples, f_s, 12)[:4]

    def full_fe(omega, Y):
        return pcy.full_fe_receptance(a, geo, omega, Y, workers)

    return ring, labels, full_fe


def pair_open(phi_s: np.ndarray, phi_o: np.ndarray, M) -> tuple[np.ndarray, np.ndarray]:
    """Return (j, mac): for each short-circuit mode the open-circuit mode of largest MAC.

    MAC_ij = (φ_iᵀ M ψ_j)² for mass-normalised modes; a pair of degenerate twins
    may rotate within its plane, so the MAC of a twin is the sum over the twin
    plane (reported, ≥ 0.9 expected).
    """
    mac = (phi_s.T @ (M @ phi_o)) ** 2
    return mac.argmax(axis=1), mac.max(axis=1)


def group_labels(f_s: np.ndarray, labels: list[tuple]) -> dict:
    """Return {(m, n, family): [short-mode indices]}: the first (m = 0) or first two (twins)."""
    res = {}
    for key in sorted(set(labels)):
        if key[2] == "rigid":
            continue
        idx = [i for i in np.argsort(f_s) if labels[i] == key]
        take = 2 if key[0] >= 1 else 1
        if len(idx) >= take:
            res[key] = idx[:take]
    return res


# ---------------------------------------------------------------------------
# harmonic responses
# ---------------------------------------------------------------------------


def case_groups(case: int, theta_rad: np.ndarray) -> list[tuple[str, tuple[int, int], list[int]]]:
    """Return the circuit groups (shunt, target mode, circuits) of Table 8 case ``case``."""
    every = list(range(len(theta_rad)))
    if case == 1:
        return [("RL", (2, 0), every)]
    if case == 2:
        return [("RL", (3, 0), every)]
    if case == 3:
        return [("R", (2, 0), every)]
    if case == 4:
        from pipeline.scenarios.resolve import suggest_split

        to_2_0, to_3_0 = suggest_split(theta_rad, 2, 3, n_a=8)
        return [("RL", (2, 0), to_2_0), ("RL", (3, 0), to_3_0)]
    raise ValueError(f"Table 8 has cases 1-4, not {case}")


def case_admittances(case: int, design: dict, theta_rad: np.ndarray):
    """Return (Y(ω) callable, description) for Table 8 case ``case`` (circuits at ``theta_rad``)."""
    n_c = len(theta_rad)
    R = np.full(n_c, np.inf)
    L = np.zeros(n_c)
    for kind, (m, n), circuits in case_groups(case, theta_rad):
        if kind == "R":
            R[circuits] = design[f"R_opt_R_{m}_{n}_ohm"]
        else:
            R[circuits] = design[f"R_opt_RL_{m}_{n}_ohm"]
            L[circuits] = design[f"L_opt_RL_{m}_{n}_H"]
    return shunt.admittance(R, L), CASES[case]


def full_fe_receptance(
    a: pf.Assembled, omega: np.ndarray, Y, f_dof: int, out_dof: int, solver: str = "auto"
) -> np.ndarray:
    """Full FE receptance u_out/f (m/N), undamped structure, shunts on the circuit unknowns.

    Unknowns y = (u, φ_i) and V; per frequency the real symmetric block
    A_yy(ω) = A_yy − ω² B is factorised once and the 15 circuit unknowns are
    eliminated exactly by their complex Schur complement
    S = A_VV − Y/(jω) − A_Vy A_yy⁻¹ A_yV.
    """
    import scipy.sparse as sp

    from pipeline.core.linalg import factorize

    A, d = pf.system(a, "open")  # scaled: A = D A_phys D (pipeline.piezo.fe.system)
    n = A.shape[0]
    n_c = a.n_circuits
    ny = n - n_c
    Ayy, AyV, AVV = A[:ny][:, :ny], A[:ny][:, ny:].toarray(), A[ny:][:, ny:].toarray()
    dV2 = d[ny:] ** 2
    B = sp.block_diag([a.M, sp.csr_matrix((ny - a.n_u, ny - a.n_u))], format="csr")
    f = np.zeros(ny)
    f[f_dof] = 1.0  # a u dof: d = 1 there
    res = np.empty(len(omega), dtype=complex)
    for k, w in enumerate(omega):
        solve = factorize((Ayy - w**2 * B).tocsr(), solver)
        X = solve(np.column_stack([f, AyV])).reshape(ny, -1)
        S = AVV - np.diag(dV2 * np.asarray(Y(w), dtype=complex) / (1j * w)) - AyV.T @ X[:, 1:]
        V = np.linalg.solve(S, -AyV.T @ X[:, 0])
        y = X[:, 0] - X[:, 1:] @ V
        res[k] = y[out_dof]
        if hasattr(solve, "free"):
            solve.free()
    return res


# ---------------------------------------------------------------------------
# figures
# ---------------------------------------------------------------------------


def fig_layout(path: Path, geo: dict, flat: dict) -> None:
    """Fig 5/12: the patch layout on both rim faces with the node lines of (2,0) and (3,0)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Wedge

    fig, axes = plt.subplots(1, 2, figsize=(10, 5.2))
    for ax, side, face in zip(
        axes, ("front", "back"), ("rim_face_field", "rim_face_flange"), strict=True
    ):
        r_lo, r_hi, _ = flat[face]
        ax.add_patch(
            Wedge(
                (0, 0),
                r_hi,
                0,
                360,
                width=r_hi - r_lo,
                color="0.85",
                label=f"{face} (r = {r_lo:.3f}-{r_hi:.3f} m)",
            )
        )
        for p in geo["patches"]:
            if p.side != side:
                continue
            # plot in the (X1, −X3) view from the field side: angle θ from the contact
            # point (bottom) toward +1; polar angle of the plot = θ − 90°
            a0 = math.degrees(p.theta_c - p.dtheta / 2) - 90
            ax.add_patch(
                Wedge(
                    (0, 0),
                    p.r_out,
                    a0,
                    a0 + math.degrees(p.dtheta),
                    width=p.r_out - p.r_in,
                    color="tab:orange",
                    ec="k",
                    lw=0.5,
                )
            )
            tx = 1.12 * p.r_out
            ax.text(
                tx * math.cos(math.radians(a0) + p.dtheta / 2),
                tx * math.sin(math.radians(a0) + p.dtheta / 2),
                f"{p.index}",
                ha="center",
                va="center",
                fontsize=7,
            )
        for m, col in ((2, "tab:blue"), (3, "tab:red")):
            # node lines of the squeal partner u_y ∝ cos mθ: θ = (2k+1)π/(2m)
            for k in range(m):
                th = (2 * k + 1) * math.pi / (2 * m)
                d = np.array([math.cos(th - math.pi / 2), math.sin(th - math.pi / 2)])
                ax.plot(
                    [-0.55 * d[0], 0.55 * d[0]],
                    [-0.55 * d[1], 0.55 * d[1]],
                    color=col,
                    lw=1.0,
                    ls="--",
                    label=f"node lines of ({m},0)" if k == 0 else None,
                )
        ax.plot(0, -0.46, "kv", ms=7, label="contact point (θ = 0)")
        ax.set_aspect("equal")
        ax.set_xlim(-0.6, 0.6)
        ax.set_ylim(-0.6, 0.6)
        ax.set_xlabel("X1 (m)")
        ax.set_ylabel("−X3 (m)")
        ax.set_title(f"{side} patches on {face}")
        ax.legend(loc="center", fontsize=7, framealpha=0.9)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def fig_response(path: Path, curves: dict) -> None:
    """Fig 7: lateral receptance at the contact, shunted vs short/open, around (2,0) and (3,0)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, mode in zip(axes, TARGETS, strict=True):
        c = curves[mode]
        f = c["f_hz"]
        for key, ls, col in (("short", "-", "k"), ("open", ":", "k"), ("case", "-", "tab:red")):
            ax.semilogy(f, np.abs(c[key]), ls=ls, color=col, label=c[f"label_{key}"])
        if "full_f_hz" in c:
            ax.semilogy(
                c["full_f_hz"],
                np.abs(c["full"]),
                "o",
                mfc="none",
                color="tab:blue",
                label="full FE, same shunt (no structural damping)",
            )
            ax.semilogy(
                f,
                np.abs(c["case_undamped"]),
                "--",
                color="tab:blue",
                lw=0.8,
                label="reduced model, no structural damping",
            )
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("|H22| lateral receptance at contact (m/N)")
        ax.set_title(f"around mode {mode}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def fig_half_power(path: Path, c: dict) -> None:
    """Fig 8: the half-power construction of eq 17 on a shunted response."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    f, H = c["f_hz"], np.abs(c["H"])
    ax.plot(f, H, "k-", label=c["label"])
    top = H.max()
    ax.axhline(top / math.sqrt(2), color="tab:blue", ls="--", lw=0.8, label="max/√2")
    for w, name in ((c["w1"], "ω₁"), (c["w2"], "ω₂"), (c["wn"], "ωₙ")):
        ax.axvline(w / TWO_PI, color="tab:red", lw=0.8)
        ax.text(w / TWO_PI, 1.02 * top, name, ha="center")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("|H22| (m/N)")
    ax.set_title(f"eq 17: ζ = (ω₂ − ω₁)/(2ωₙ) = {c['zeta']:.4f} (incl. structural ζ of eq 1)")
    ax.legend(fontsize=8, loc="lower center")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


# ---------------------------------------------------------------------------
# stage
# ---------------------------------------------------------------------------


def main(
    wheel_toml: str | Path,
    piezo_toml: str | Path,
    output: str | Path,
    h_scale: float = 1.0,
    n_modes: int = 45,
    fmax_K_hz: float = 3000.0,
    d31_source: str | None = None,
    full_fe_points: int = 5,
    figures: str | Path | None = "results/figures",
    bench: str | Path | None = None,
    mesh_toml: str | Path = MESH_TOML,
    cyclic: bool = True,
    modes_per_harmonic: int = 5,
    workers: int = 2,
) -> dict:
    """Run the stage; ``output`` is ``results/piezo/coupling.npz``. Returns the summary.

    ``mesh_toml``: the mesh-size family (params/piezo_mesh.toml), member ``h_scale``.
    ``cyclic``: solve the sector of one patch pair harmonic by harmonic
    (pipeline.piezo.cyclic; exact for the 15 identical pairs, 1/15 of the
    dofs per solve), ``modes_per_harmonic`` elastic modes each (plus the
    rigid-body modes), ``workers`` harmonics at a time; else the whole ring
    with ``n_modes`` modes.
    """
    from geometry import patches as gp
    from geometry import wheel

    t_start = time.perf_counter()
    wp = wheel.load_wheel(wheel_toml)
    pz = pm.load(piezo_toml)
    ms = gp.load_mesh(mesh_toml)
    if d31_source is not None:
        pz["material.d31_source"] = d31_source
    mat0 = pm.from_params(pz)  # validates the material before meshing
    out = Path(output)
    gp.layout(pz, wheel.flat_faces(wp))  # layout errors before any gmsh call
    with Progress("piezo: mesh + assemble"):
        t0 = time.perf_counter()
        geo, mesh, a, mat = build_model(wp, pz, ms, h_scale, d31_source, sector=cyclic)
        t_build = time.perf_counter() - t0
    sigma = -((TWO_PI * 20.0) ** 2)
    with Progress("piezo: short + open eigenproblems" + (" (cyclic harmonics)" if cyclic else "")
                  ) as prog, PeakMemory() as mem:
        t0 = time.perf_counter()
        if cyclic:
            ring, labels, full_fe = model_cyclic(a, geo, mesh, modes_per_harmonic, sigma, prog,
                                                 workers)
        else:
            ring, labels, full_fe = model_full(a, geo, mesh, n_modes, sigma)
        t_solve = time.perf_counter() - t0
    # peak of the process tree (the forked harmonic workers included), and of this process
    rss_gb = max(mem.peak_gb, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e9)
    if ring.f_complete_hz < fmax_K_hz:
        raise ParameterError(
            f"the computed modes are complete only up to {ring.f_complete_hz:.0f} Hz, below "
            f"fmax_K_hz = {fmax_K_hz:.0f} Hz: raise --modes-per-harmonic (or --modes)")
    n_c = ring.CS.shape[0]
    lam_s, lam_o = ring.lam_s, ring.lam_o
    f_s = np.sign(lam_s) * np.sqrt(abs(lam_s)) / TWO_PI
    f_o = np.sign(lam_o) * np.sqrt(abs(lam_o)) / TWO_PI
    m_s, n_s, fam_s, pur_s = labels
    lab_s = [(int(m), int(n), str(fm)) for m, n, fm in zip(m_s, n_s, fam_s, strict=True)]
    groups = group_labels(f_s, lab_s)
    j_open, mac = ring.j_open, ring.mac
    CS, Theta, C_free = ring.CS, ring.Theta, ring.C_free
    C_eff = C_free - Theta.T @ (Theta / (lam_s - sigma)[:, None])
    C_eff = 0.5 * (C_eff + C_eff.T)
    lam_r = pf.reduced_open_omega2(lam_s, Theta, C_eff)
    lam_r_cs = pf.reduced_open_omega2(lam_s, Theta, CS)
    rho, h_res = ring.rho, ring.h_res
    phi_c = ring.phi_c  # (n, 2)
    summary: dict = {
        "model": "cyclic sector (exact harmonics)" if cyclic else "full ring",
        "n_dof_u": int(ring.n_dof_u),  # of the whole ring
        "n_dof_phi": int(a.Kpp.shape[0]) * (n_c if cyclic else 1),  # φ lies inside the patches
        "n_dof_u_solved": int(a.n_u),  # per eigenproblem (real form: twice that)
        "n_circuits": n_c,
        "h_scale": h_scale,
        "n_modes": len(lam_s),  # retained (cyclic: complete below f_complete_hz)
        "d31_source": pz["material.d31_source"],
        "f_max_computed_hz": float(f_s[-1]),
        "f_complete_hz": ring.f_complete_hz,
    }
    summary.update({f"mesh_{k}_size_m": v for k, v in geo["sizes"].items()
                    if k not in ("rim_zone", "edge_zone")})

    def nearest(lams, target):
        return lams[int(np.argmin(abs(lams - target)))]

    # K² for every axial n = 0 mode below fmax_K_hz (eq 16), each twin with its own partner
    kdata = {}
    for (m, n, fam), idx in groups.items():
        if fam != "axial" or n != 0 or f_s[idx[0]] > fmax_K_hz:
            continue
        fo = np.array([f_o[j_open[i]] for i in idx])
        fs = f_s[idx]
        K2 = np.mean([shunt.K2_from_frequencies(a_, b_) for a_, b_ in zip(fo, fs, strict=True)])
        errs, errs_cs = [], []
        for i in idx:
            lo = lam_o[j_open[i]]
            d_fe = lo - lam_s[i]
            errs.append((nearest(lam_r, lo) - lo) / d_fe)
            errs_cs.append((nearest(lam_r_cs, lo) - lo) / d_fe)
        err = float(np.max(np.abs(errs)))
        kdata[(m, n)] = {
            "K2": K2,
            "fs": float(fs.mean()),
            "fo": float(fo.mean()),
            "idx": idx,
            "red_err": err,
        }
        summary[f"K2_{m}_{n}"] = float(K2)
        summary[f"f_short_hz_{m}_{n}"] = float(fs.mean())
        summary[f"f_open_hz_{m}_{n}"] = float(fo.mean())
        summary[f"twin_split_rel_{m}_{n}"] = float(np.ptp(fs) / fs.mean())
        summary[f"mac_open_short_{m}_{n}"] = float(np.min(mac[idx]))
        summary[f"reduced_open_err_rel_dw2_{m}_{n}"] = err
        summary[f"reduced_open_err_rel_dw2_CSonly_{m}_{n}"] = float(np.max(np.abs(errs_cs)))
    for mode in TARGETS:
        if mode not in kdata:
            raise RuntimeError(
                f"mode {mode} not found among the computed modes "
                f"(highest {f_s[-1]:.0f} Hz); raise --modes"
            )
    # polarity check: the front and back charges of (2,0) add with the chosen polarity
    i20 = kdata[(2, 0)]["idx"][0]
    qf = ring.q_front[i20]
    qb = ring.q_back[i20] * float(pz["circuits.back_polarity"])
    big = abs(qf) > 0.3 * abs(qf).max()
    summary["polarity_charges_add_2_0"] = bool(np.all(qf[big] * qb[big] > 0))
    summary["charge_ratio_back_front_2_0"] = float(np.sum(qb * qf) / np.sum(qf * qf))
    # capacitances
    summary["CS_circuit_F"] = float(np.mean(np.diag(CS)))
    summary["C_eff_circuit_F"] = float(np.mean(np.diag(C_eff)))
    summary["C_free_circuit_F"] = float(np.mean(np.diag(C_free)))
    layout_all = gp.layout(pz, wheel.flat_faces(wp))
    pf0 = [p for p in layout_all if p.index == 0]
    area = sum(p.dtheta * (p.r_out**2 - p.r_in**2) / 2 for p in pf0)
    t_p = pz["patches.thickness_m"]
    summary["CS_plate_formula_F"] = float(mat.epsS[2, 2] * area / t_p)
    summary["CT_plate_formula_F"] = float(mat.epsT[2, 2] * area / t_p)
    # shunt design, per circuit, with C_eff (the capacitance of the reduced model)
    Cd = summary["C_eff_circuit_F"]
    design = {}
    for m, n in TARGETS:
        K2, we = kdata[(m, n)]["K2"], TWO_PI * kdata[(m, n)]["fs"]
        for var in ("hvf", "paper"):
            R, L = shunt.RL_shunt(Cd, we, K2, var)
            design[f"RL_{var}_{m}_{n}"] = (R, L)
        design[f"R_exact_{m}_{n}"] = shunt.R_shunt_exact(Cd, we, K2)
        design[f"R_hvf_{m}_{n}"] = shunt.R_shunt_hvf(Cd, we, K2)
        design[f"R_paper_{m}_{n}"] = shunt.R_shunt_paper(Cd, kdata[(m, n)]["fs"], mat.k31_sq)
        summary[f"R_opt_R_{m}_{n}_ohm"] = design[f"R_exact_{m}_{n}"]
        summary[f"R_opt_R_hvf_{m}_{n}_ohm"] = design[f"R_hvf_{m}_{n}"]
        summary[f"R_opt_R_eq13_{m}_{n}_ohm"] = design[f"R_paper_{m}_{n}"]
        summary[f"R_opt_RL_{m}_{n}_ohm"], summary[f"L_opt_RL_{m}_{n}_H"] = design[f"RL_hvf_{m}_{n}"]
        (summary[f"R_opt_RL_eq15paper_{m}_{n}_ohm"], summary[f"L_opt_RL_eq15paper_{m}_{n}_H"]) = (
            design[f"RL_paper_{m}_{n}"]
        )
        summary[f"C_implied_by_paper_L_{m}_{n}_F"] = float(
            1.0
            / ((PAPER["table7"][f"RL_{m}_{n}"][1]) * (TWO_PI * (363.0 if m == 2 else 972.0)) ** 2)
        )
    # harmonic responses (reduced model, eq 1 damping), Table 8
    zeta = eq1_zeta(n_s, fam_s)
    om_s = np.sqrt(np.maximum(lam_s, 0.0))

    def visc(w):
        return np.diag(2j * zeta * om_s * w)

    res = {"rho": rho, "h_res": h_res}
    curves, table8 = {}, {}
    resp_arrays = {}
    theta_c = np.array([p.theta_c for p in layout_all if p.side == "front"])
    for case in (1, 2, 3, 4):
        Y, desc = case_admittances(case, summary, theta_c)
        for m, n in TARGETS:
            fs = kdata[(m, n)]["fs"]
            idx = kdata[(m, n)]["idx"]
            j = max(idx, key=lambda i: abs(phi_c[i, 0]))  # the twin seen at the contact
            w = TWO_PI * np.linspace(0.85 * fs, 1.15 * fs, 3001)
            H = pf.reduced_receptance(
                w, lam_s, Theta, C_eff, Y, phi_c[:, 0], phi_c[:, 0], visc, **res
            )
            Hst = phi_c[j, 0] ** 2 / lam_s[j]
            z_bare = zeta[j]
            try:
                z17 = shunt.half_power_damping(w, H)
            except ValueError:
                z17 = (float("nan"),) * 4
            zpk = shunt.peak_damping(H, Hst)
            summary[f"zeta_added_case{case}_{m}_{n}"] = float(zpk - z_bare)
            summary[f"zeta_eq17_case{case}_{m}_{n}"] = float(z17[0] - z_bare)
            table8[(case, m, n)] = (zpk - z_bare, z17[0] - z_bare)
            resp_arrays[f"H_case{case}_{m}_{n}"] = H
            resp_arrays[f"w_{m}_{n}"] = w
            if (case == 1 and (m, n) == (2, 0)) or (case == 2 and (m, n) == (3, 0)):
                Hs = pf.reduced_receptance(
                    w,
                    lam_s,
                    Theta,
                    C_eff,
                    lambda _w: np.full(n_c, 1e12),
                    phi_c[:, 0],
                    phi_c[:, 0],
                    visc,
                    **res,
                )
                Ho = pf.reduced_receptance(
                    w,
                    lam_s,
                    Theta,
                    C_eff,
                    lambda _w: np.zeros(n_c),
                    phi_c[:, 0],
                    phi_c[:, 0],
                    visc,
                    **res,
                )
                Hu = pf.reduced_receptance(
                    w, lam_s, Theta, C_eff, Y, phi_c[:, 0], phi_c[:, 0], **res
                )
                curves[(m, n)] = {
                    "f_hz": w / TWO_PI,
                    "short": Hs,
                    "open": Ho,
                    "case": H,
                    "case_undamped": Hu,
                    "label_short": "short circuit",
                    "label_open": "open circuit",
                    "label_case": f"case {case}: {desc}",
                    "w17": z17,
                    "Y": Y,
                    "case_no": case,
                }
    # full FE vs reduced (undamped structure) near the peaks
    t_full = 0.0
    if full_fe_points > 0:
        with Progress("piezo: full FE shunted receptance"):
            t0 = time.perf_counter()
            for mode, c in curves.items():
                Hu = np.abs(c["case_undamped"])
                f = c["f_hz"]
                # points spanning the target's peak region (|H| above half its maximum
                # within ±5 % of the mode: both RL peaks; other modes' peaks excluded)
                fs = kdata[mode]["fs"]
                near = (f > 0.95 * fs) & (f < 1.05 * fs)
                band = f[near & (Hu >= 0.5 * Hu[near].max())]
                fsel = (
                    np.linspace(band.min(), band.max(), full_fe_points)
                    if full_fe_points > 1
                    else np.array([f[np.argmax(Hu)]])
                )
                Hfull = full_fe(TWO_PI * fsel, c["Y"])
                Hred = np.abs(
                    pf.reduced_receptance(
                        TWO_PI * fsel, lam_s, Theta, C_eff, c["Y"], phi_c[:, 0], phi_c[:, 0], **res
                    )
                )
                db = 20 * np.log10(np.abs(Hfull) / Hred)
                c["full_f_hz"], c["full"] = fsel, Hfull
                summary[f"full_vs_reduced_max_db_{mode[0]}_{mode[1]}"] = float(np.max(np.abs(db)))
                resp_arrays[f"full_f_hz_{mode[0]}_{mode[1]}"] = fsel
                resp_arrays[f"full_H_{mode[0]}_{mode[1]}"] = Hfull
                resp_arrays[f"reduced_H_{mode[0]}_{mode[1]}"] = Hred
            t_full = time.perf_counter() - t0
    # outputs
    params_used = {
        "cyclic": cyclic,
        "h_scale": h_scale,
        "n_modes": None if cyclic else n_modes,
        "modes_per_harmonic": modes_per_harmonic if cyclic else None,
        "fmax_K_hz": fmax_K_hz,
        "d31_source": pz["material.d31_source"],
        "full_fe_points": full_fe_points,
    }
    inputs = [wheel_toml, piezo_toml, mesh_toml]
    prov = provenance(inputs, params_used)
    fam_arr = np.array([str(x) for x in fam_s])
    write_npz(
        out,
        {
            "f_short_hz": f_s,
            "f_open_hz": f_o,
            "m_nd": m_s,
            "n_nc": n_s,
            "family": fam_arr,
            "phi_contact": phi_c,
            "Theta": Theta,
            "CS_F": np.diag(C_eff).copy(),
            "CS_matrix_F": C_eff,
            "CS_clamped_F": CS,
            "C_free_F": C_free,
            "purity": pur_s,
            "circuit_theta_rad": theta_c,
        },
        prov,
    )
    write_npz(out.with_name("response.npz"), resp_arrays, prov)
    summary["piezo_build_s"] = t_build
    summary["piezo_solve_s"] = t_solve
    summary["piezo_full_fe_s"] = t_full
    summary["piezo_wall_s_total"] = time.perf_counter() - t_start
    summary["k31_sq_material"] = mat0.k31_sq
    for k, v in list(summary.items()):
        if isinstance(v, (np.floating, np.integer)):
            summary[k] = v.item()
    write_summary("piezo", summary, prov, results=out.parent.parent)
    write_json(
        out.with_name("tables.json"),
        {
            "table7_ours": {k: v for k, v in summary.items() if k.startswith(("R_opt", "L_opt"))},
            "table7_paper": PAPER["table7"],
            "table8_ours_peak_eq17": {f"case{c}_{m}_{n}": v for (c, m, n), v in table8.items()},
            "table8_paper": PAPER["table8"],
            "K2": {f"{m}_{n}": d["K2"] for (m, n), d in kdata.items()},
        },
        prov,
    )
    if figures is not None:
        fig_dir = Path(figures)
        fig_dir.mkdir(parents=True, exist_ok=True)
        fig_layout(fig_dir / "fig12_patch_layout.png", {"patches": layout_all},
                   wheel.flat_faces(wp))
        fig_response(fig_dir / "fig07_shunted_response.png", curves)
        c = curves[(2, 0)]
        z17 = c["w17"]
        fig_half_power(
            fig_dir / "fig08_half_power.png",
            {
                "f_hz": c["f_hz"],
                "H": c["case"],
                "label": c["label_case"],
                "zeta": z17[0],
                "w1": z17[1],
                "w2": z17[2],
                "wn": z17[3],
            },
        )
    if bench is not None:
        write_json(
            bench,
            {
                "piezo_wall_s": t_solve,
                "piezo_peak_rss_gb": rss_gb,
                "piezo_build_s": t_build,
                "n_dof_u": summary["n_dof_u"],
                "n_dof_phi": summary["n_dof_phi"],
                "n_dof_u_solved": int(a.n_u),
                "model": summary["model"],
                "h_scale": h_scale,
                "n_modes": len(lam_s),
                "modes_per_harmonic": modes_per_harmonic if cyclic else None,
                "workers": workers if cyclic else 1,
                "solver": "pardiso (pipeline.core.linalg auto)",
                "load_average_1min": __import__("os").getloadavg()[0],
            },
            prov,
        )
    return summary


def cli(argv: list[str] | None = None) -> dict:
    """Command line: ``python -m pipeline.piezo.stage WHEEL PIEZO -o results/piezo/coupling.npz``."""
    ap = argparse.ArgumentParser(
        prog="python -m pipeline.piezo.stage", description=__doc__.split("\n")[0]
    )
    ap.add_argument("wheel", help="geometry/wheel.toml")
    ap.add_argument("piezo", help="params/piezo.toml")
    ap.add_argument("-o", "--output", required=True, help="results/piezo/coupling.npz")
    ap.add_argument(
        "--h-scale", type=float, default=1.0,
        help="member of the mesh-size family: factor on every size of --mesh",
    )
    ap.add_argument("--mesh", default=str(MESH_TOML), help="params/piezo_mesh.toml (h = 1 sizes)")
    ap.add_argument("--full-ring", action="store_true",
                    help="solve the whole ring instead of the cyclic sector (same answers, slower)")
    ap.add_argument("--modes", type=int, default=45,
                    help="number of modes per condition (--full-ring)")
    ap.add_argument("--modes-per-harmonic", type=int, default=5,
                    help="elastic modes per cyclic harmonic and condition")
    ap.add_argument("--workers", type=int, default=2,
                    help="cyclic harmonics solved at a time in forked processes")
    ap.add_argument("--d31", choices=("paper", "dataset"), default=None, help="override d31_source")
    ap.add_argument(
        "--full-fe-points", type=int, default=5, help="full-FE frequencies per mode (0: skip)"
    )
    ap.add_argument("--figures", default="results/figures")
    ap.add_argument("--bench", default=None, help="write results/bench/piezo.json")
    a = ap.parse_args(argv)
    if a.h_scale <= 0 or a.modes < 10 or a.modes_per_harmonic < 2 or a.workers < 1:
        raise ParameterError("--h-scale must be positive, --modes at least 10, "
                             "--modes-per-harmonic at least 2 and --workers at least 1")
    return main(
        a.wheel,
        a.piezo,
        a.output,
        h_scale=a.h_scale,
        n_modes=a.modes,
        d31_source=a.d31,
        full_fe_points=a.full_fe_points,
        figures=a.figures,
        bench=a.bench,
        mesh_toml=a.mesh,
        cyclic=not a.full_ring,
        modes_per_harmonic=a.modes_per_harmonic,
        workers=a.workers,
    )


if __name__ == "__main__":
    raise SystemExit(run(cli))
