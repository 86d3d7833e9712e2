"""The 3D check of the wheel: one boundary-condition case solved, labelled and compared.

Card
----
:func:`run_case` assembles and solves the 3D model (pipeline.modal.solid_model)
for the free or the hub-clamped wheel, labels every mode (m, n, family,
purity) by its θ-harmonics (pipeline.modal.harmonics) and pairs the twins: for
m ≥ 1 the 3D model finds both partners (cos and sin) at almost the same
frequency; their split measures the 3D mesh's lack of rotational symmetry.

Agreement with the axisymmetric model: for each harmonic m the 3D modes
(twins averaged) and the axisymmetric modes of the same wheel
(pipeline.modal.axisym_solve, :func:`axisym_reference`) are matched by label
(n, family) and frequency (:func:`compare_with_axisym`); the relative
difference |f_3D − f_axi| / f_axi is reported per mode, with its maximum
(:func:`case_record`).

The production 3D mesh has the ``[mesh] solid_*`` sizes of
geometry/wheel.toml; the web size decides the agreement: the web-bending
modes (n ≥ 1) converge from above and are the stiffest with a coarse web,
while the (m, 0) rim modes converge first (pipeline.modal.convergence_3d).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from skfem import Basis, ElementTetP2

from pipeline.core.errors import ParameterError, ResultError
from pipeline.modal.axisym_model import build_model, load_section
from pipeline.modal.axisym_solve import solve_variant
from pipeline.modal.harmonics import classify_modes, probe_matrix, section_sampler
from pipeline.modal.solid_model import Solid3D, assemble, lift_p1_to_p2, solve_modes

FMAX_MARGIN = 0.05  # 3D modes are solved to (1 + margin) fmax for the comparison


def pair_twins(f_hz: np.ndarray, m_nd: np.ndarray, labels: list[tuple],
               rel_tol: float = 5e-3) -> np.ndarray:
    """Return ``twin`` (k,) int: the index of each mode's twin, or −1.

    Modes with the same m ≥ 1 and label whose frequencies differ by less than
    ``rel_tol`` (relative) are paired, closest first. Axisymmetry makes the
    twins degenerate; the 3D mesh breaks it slightly, so the split measures
    the 3D mesh's lack of rotational symmetry.
    """
    k = f_hz.size
    twin = -np.ones(k, dtype=int)
    cand = []
    for i in range(k):
        for j in range(i + 1, k):
            if m_nd[i] == m_nd[j] and m_nd[i] >= 1 and labels[i] == labels[j] and f_hz[i] > 0:
                d = abs(f_hz[j] - f_hz[i]) / f_hz[i]
                if d < rel_tol:
                    cand.append((d, i, j))
    for _, i, j in sorted(cand):
        if twin[i] < 0 and twin[j] < 0:
            twin[i], twin[j] = j, i
    return twin


def compare_with_axisym(f3d: np.ndarray, m3d: np.ndarray, lab3d: list[tuple], twin: np.ndarray,
                        f_axi: np.ndarray, m_axi: np.ndarray, lab_axi: list[tuple],
                        fmax_hz: float, rel_window: float = 0.03) -> list[dict]:
    """Match 3D modes (twins averaged) with the axisymmetric modes.

    Pass 1: within one (m, n, family) both lists are taken in frequency order
    and matched one to one (``matched_by = "label"``). Pass 2: an
    axisymmetric mode left without a partner is matched to the nearest
    unused 3D mode of the same m within ``rel_window`` (relative), and both
    labels are kept (``matched_by = "m_and_frequency"``, ``label_3d``): the
    two classifiers can disagree on in-plane modes whose radial and
    circumferential parts are comparable, and near avoided crossings. Returns
    one record per axisymmetric mode below ``fmax_hz``; ``f3d_hz`` is NaN if
    no 3D partner was found.
    """
    entries = []  # (m, label, f) of the distinct 3D modes
    seen = set()
    for i in range(f3d.size):
        if i in seen or lab3d[i] is None:
            continue
        j = twin[i]
        f = f3d[i] if j < 0 else 0.5 * (f3d[i] + f3d[j])
        seen.update({i, j})
        entries.append((int(m3d[i]), tuple(lab3d[i]), float(f)))
    used = np.zeros(len(entries), dtype=bool)
    order_a = np.argsort(f_axi)
    out: list[dict] = []
    rank: dict[tuple, int] = {}
    pending = []
    for i in order_a:
        key = (int(m_axi[i]),) + tuple(lab_axi[i])
        q = rank.get(key, 0)
        rank[key] = q + 1
        cand = sorted((e[2], k) for k, e in enumerate(entries) if (e[0],) + e[1] == key)
        f = float(f_axi[i])
        if q < len(cand):
            used[cand[q][1]] = True
            if f <= fmax_hz:
                g = cand[q][0]
                out.append({"m": key[0], "n": key[1], "family": key[2], "f_axisym_hz": f,
                            "f3d_hz": g, "rel_diff": (g - f) / f, "matched_by": "label"})
        elif f <= fmax_hz:
            pending.append((key, f))
    for key, f in pending:
        best, bk = float("nan"), -1
        for k, (m, _lab, g) in enumerate(entries):
            if not used[k] and m == key[0] and abs(g - f) / f <= rel_window:
                if bk < 0 or abs(g - f) < abs(best - f):
                    best, bk = g, k
        rec = {"m": key[0], "n": key[1], "family": key[2], "f_axisym_hz": f, "f3d_hz": best,
               "rel_diff": (best - f) / f if bk >= 0 else float("nan"),
               "matched_by": "m_and_frequency" if bk >= 0 else "none"}
        if bk >= 0:
            used[bk] = True
            rec["label_3d"] = [entries[bk][1][0], entries[bk][1][1]]
        out.append(rec)
    out.sort(key=lambda d: d["f_axisym_hz"])
    return out


def axisym_reference(section_path: str | Path, solid, fmax_hz: float, bc: str = "free",
                     order: int = 2, solver: str = "auto") -> dict:
    """Solve the axisymmetric model of the same wheel (pipeline.modal.axisym_solve).

    Every harmonic up to ``fmax_hz``, labelled by the axisymmetric model
    itself. Returns arrays ``f_hz``, ``m_nd``, ``n_nc``, ``family``, the wall
    time ``wall_s`` (assembly + all harmonics) and ``ndof`` (per harmonic).
    """
    t0 = time.perf_counter()
    sec = load_section(section_path)
    model = build_model(sec, solid.E, solid.nu, solid.rho, order=order)
    var = solve_variant(model, bc, f_max_hz=fmax_hz, solver=solver)
    return {"f_hz": np.asarray(var.f_hz), "m_nd": np.asarray(var.m_nd, dtype=int),
            "n_nc": np.asarray(var.n_nc, dtype=int), "family": np.asarray(var.family),
            "wall_s": time.perf_counter() - t0, "ndof": int(model.ndof)}


def nodal_r_range(solid3d: Solid3D) -> tuple[float, float]:
    """Radii over which nodal circles are counted (m): web root to tread.

    The same rule as the axisymmetric model (pipeline.modal.axisym_solve): from the
    smallest radius of the web faces (groups ``web*``) to the largest radius
    of the wheel; the whole radial extent if there are no web groups.
    """
    locs = Basis(solid3d.mesh, ElementTetP2(), intorder=1).doflocs
    r = np.hypot(locs[0], locs[2])
    web = [g for name, g in solid3d.groups.items() if name.startswith("web")]
    r_lo = float(r[np.concatenate(web)].min()) if web else float(r.min())
    return r_lo, float(r.max())


def label_strings(m_nd, n_nc, family) -> list[str]:
    """Return ``"<m>_<n>_<family>"`` per mode."""
    return [f"{m}_{n}_{fam}" for m, n, fam in zip(m_nd, n_nc, family, strict=True)]


def run_case(solid3d: Solid3D, solid, fmax_hz: float, bc: str = "free", solver: str = "auto",
             intorder: int = 2, n_theta: int = 48, m_max: int = 16, block: int = 12,
             classify_kw: dict | None = None, keep_matrices: bool = False,
             order: int = 2, progress=None) -> dict:
    """Assemble, solve to ``fmax_hz`` and classify one boundary-condition case.

    ``bc``: ``free`` or ``clamped`` (u = 0 on the P2 nodes of ``hub_bore``).
    ``order=1``: P1 tetrahedra on the straight mesh (p-refinement study; free
    only); the modes are returned lifted to P2 DOFs (:func:`lift_p1_to_p2`).
    Returns a dict with ``basis``, ``f_hz``, ``phi``, labels, twins, timings.
    ``progress``: a pipeline.core.progress.Progress advanced after the
    assembly, the eigensolve and the classification.
    """
    if bc not in ("free", "clamped"):
        raise ParameterError(f"bc = {bc!r}: expected 'free' or 'clamped'")
    if 2 * m_max >= n_theta:
        raise ParameterError(f"n_theta = {n_theta} must exceed 2 m_max = {2 * m_max} (Nyquist)")
    if order == 1 and (solid3d.curved or bc != "free"):
        raise ParameterError("P1: free wheel on a straight mesh (load_solid(curved=False)) only")
    basis, K, M, t_asm = assemble(solid3d.mesh, solid, intorder=intorder, order=order)
    _step(progress, f"assembled, {K.shape[0]} DOF")
    fixed = None
    if bc == "clamped":
        if "hub_bore" not in solid3d.groups:
            raise ResultError(f"{solid3d.path}: no surface 'hub_bore' for the clamped variant")
        nodes = solid3d.groups["hub_bore"]
        fixed = (3 * nodes[:, None] + np.arange(3)[None, :]).ravel()
    f_hz, lam, phi, info = solve_modes(K, M, fmax_hz, solver=solver, fixed=fixed, block=block)
    _step(progress, f"{f_hz.size} modes solved")
    if order == 1:
        phi = lift_p1_to_p2(solid3d.mesh, phi)
    t0 = time.perf_counter()
    sampler = section_sampler(solid3d.mesh, n_theta=n_theta)
    kw = {"r_range": nodal_r_range(solid3d), **(classify_kw or {})}
    m_nd, n_nc, family, purity, energy = classify_modes(sampler, phi, f_hz, m_max, **kw)
    t_cls = time.perf_counter() - t0
    _step(progress, "classified")
    labels = [(int(n), str(fam)) for n, fam in zip(n_nc, family, strict=True)]
    twin = pair_twins(f_hz, m_nd, labels)
    n_dof = int(K.shape[0])
    if not keep_matrices:
        del K, M
        K = M = None
    return {"basis": basis, "K": K, "M": M, "n_dof": n_dof, "f_hz": f_hz, "lam": lam, "phi": phi,
            "m_nd": m_nd,
            "n_nc": n_nc, "family": family, "purity": purity, "energy": energy, "twin": twin,
            "timings": {**t_asm, **info, "classification_s": t_cls}}


def case_record(c: dict, fmax_hz: float, ax: dict | None) -> dict:
    """Summarise one case (counts, purity, twin splitting) and its comparison with ``ax``."""
    f, twin, rigid = c["f_hz"], c["twin"], c["family"] == "rigid"
    below = f <= fmax_hz
    elastic = below & ~rigid
    splits = [abs(f[i] - f[j]) / f[i] for i, j in enumerate(twin) if j > i]
    rec = {"n_modes_below_fmax": int(below.sum()), "n_rigid": int(rigid.sum()),
           "timings_s": c["timings"],
           "min_purity": float(c["purity"][elastic].min()) if elastic.any() else None,
           "twin_split_max_rel": float(max(splits, default=0.0)),
           "unpaired_m_ge_1": [int(i) for i in np.flatnonzero(elastic & (c["m_nd"] >= 1)
                                                             & (twin < 0))],
           "modes_3d": [{"f_hz": float(f[i]), "m": int(c["m_nd"][i]), "n": int(c["n_nc"][i]),
                         "family": str(c["family"][i]), "purity": float(c["purity"][i]),
                         "twin": int(twin[i])} for i in range(f.size)]}
    if ax is None:
        return rec
    lab3 = [None if rigid[i] else (int(c["n_nc"][i]), str(c["family"][i])) for i in range(f.size)]
    oka = ax["family"] != "rigid"
    laba = [(int(n), str(fm)) for n, fm in zip(ax["n_nc"][oka], ax["family"][oka], strict=True)]
    table = compare_with_axisym(f, c["m_nd"], lab3, twin, ax["f_hz"][oka], ax["m_nd"][oka],
                                laba, fmax_hz)
    diffs = np.array([abs(t["rel_diff"]) for t in table])
    finite = np.isfinite(diffs)
    by_label = np.array([t["matched_by"] == "label" for t in table], dtype=bool)
    rec["max_abs_rel_diff_label_matched"] = float(diffs[by_label].max()) if by_label.any() else None
    rec["n_label_mismatch"] = int(sum(t["matched_by"] == "m_and_frequency" for t in table))
    rec["n_within_0p5_percent"] = int(np.sum(diffs[finite] <= 5e-3))
    rec.update({"axisym_wall_s": ax["wall_s"], "axisym_ndof_per_harmonic": ax["ndof"],
                "comparison": table, "n_compared": int(finite.sum()),
                "n_axisym_unmatched": int((~finite).sum()),
                "max_abs_rel_diff": float(diffs[finite].max()) if finite.any() else None,
                "worst_mode": table[int(np.nanargmax(diffs))] if finite.any() else None})
    return rec


def contact_displacement(solid3d: Solid3D, phi: np.ndarray) -> np.ndarray:
    """Return (k, 2) mass-normalised [u_2, u_3] = [u_y, u_z] at the point ``contact``.

    Direction 2 = +X2 (lateral, toward the field side), direction 3 = +X3
    (vertical, down; at θ = 0 the outward radial direction), pipeline.core.contracts.
    NaN if the mesh has no point ``contact``.
    """
    if "contact" not in solid3d.points:
        return np.full((phi.shape[1], 2), np.nan)
    P, _ = probe_matrix(solid3d.mesh, solid3d.points["contact"][:, None])
    return np.stack([P @ phi[1::3], P @ phi[2::3]], axis=-1)[0]


def _step(progress, note: str) -> None:
    """Advance ``progress`` by one step (no-op without one)."""
    if progress is not None:
        progress.update(1, note)
