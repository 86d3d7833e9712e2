"""The piezo wheel's FE model: mesh, assembly, contact dofs and mode labels.

The free 3D wheel (geometry/wheel.toml, steel of Table 2) with 15 + 15 PZT
patches (Table 6, params/piezo.toml) bonded on the flat rim faces
(geometry.patches), P2 tetrahedra for u everywhere and φ in the patches
(pipeline.piezo.fe, forms in pipeline.core.forms). The mesh is member
``h_scale`` of the size family params/piezo_mesh.toml (every size times h; the
bonded-face edges of the patches, where the steel/PZT corner concentrates strain
and charge, graded finest). Either the whole ring, or the cyclic sector of one
patch pair (pipeline.piezo.cyclic solves it harmonic by harmonic).

Wiring: each patch's ground electrode is its bonded face (φ = 0); circuit j
joins the hot electrodes of the front and back patch at angle θ_j, the back one
with polarity ``circuits.back_polarity`` (one voltage unknown per circuit,
equipotential electrodes).

Mode labels (m, n, family) follow the 3D model's rule
(pipeline.modal.harmonics.classify_modes) on section samples of the wheel alone
(points inside the patches dropped).

Inputs: wheel, piezo and mesh parameters. Outputs: the geometry dict of
geometry.patches.build, the skfem mesh, :class:`pipeline.piezo.fe.Assembled`, the
material.
"""

from __future__ import annotations

import logging

import numpy as np
from skfem import MeshTet

from geometry import patches as gp
from pipeline.core.materials import solid
from pipeline.core.paths import PARAMS
from pipeline.modal import harmonics
from pipeline.piezo import fe as pf
from pipeline.piezo import material as pm

MESH_TOML = PARAMS / "piezo_mesh.toml"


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
    :func:`pipeline.piezo.harmonic.cyclic_harmonic`.
    """
    geo = gp.build(wheel_params, pz, mesh_params, h_scale=h_scale, sector=sector)
    mesh, a, mat = assemble_geo(geo, pz, d31_source)
    return geo, mesh, a, mat


def circuit_of_index(patches) -> dict[int, int]:
    """Return {patch index: circuit}: one circuit per distinct patch index, in order."""
    return {k: c for c, k in enumerate(sorted({p.index for p in patches}))}


def _region(mesh, geo: dict, p, tens: dict, rho: float, circuit: int, pol: int) -> pf.PiezoRegion:
    """Return the piezo region of patch ``p`` with its electrodes, wired to ``circuit``."""
    C, e, eps = tens[p.side]
    hot = facet_index(mesh, geo["surfaces"][f"electrode_{p.index:02d}_{p.side}_hot"])
    gnd = facet_index(mesh, geo["surfaces"][f"electrode_{p.index:02d}_{p.side}_ground"])
    return pf.PiezoRegion(p.name, geo["volumes"][p.name], C, e, eps, rho, hot, gnd,
                          circuit=circuit, sign=1.0 if p.side == "front" else float(pol),
                          material_key=p.side)


def assemble_geo(geo: dict, pz: dict, d31_source: str | None = None):
    """Assemble the coupled FE on the mesh ``geo`` (geometry.patches.build); return (mesh, a, mat).

    Patch kk is wired to circuit kk (front +1, back ``circuits.back_polarity``);
    the number of circuits is the number of distinct patch indices.
    """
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
    circuit = circuit_of_index(geo["patches"])
    regions = [_region(mesh, geo, p, tens, mat.rho, circuit[p.index], pol)
               for p in geo["patches"]]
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
    s0 = harmonics.section_sampler(mesh, thetas=np.array([theta_grid]), theta_grid=theta_grid)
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
    """Classify modes with the 3D model's rule (pipeline.modal.harmonics.classify_modes)."""
    r, y, w = section_points(mesh, geo)
    s = harmonics.section_sampler(mesh, n_theta=48, points=(r, y))
    s.weight[:] = w
    m_nd, n_nc, fam, purity, _ = harmonics.classify_modes(s, phi, f_hz, m_max)
    return m_nd, n_nc, fam, purity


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
