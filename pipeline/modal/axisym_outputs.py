"""What the axisymmetric modes hand on: modes.npz arrays, the ParaView file, the axial table.

Card
----
Arrays of ``modes.npz`` (pipeline.core.contracts MODES_KEYS and extras) for one
:class:`pipeline.modal.axisym_solve.Variant`:

* ``f_hz``, ``zeta``, ``m_nd``, ``n_nc``, ``family``, ``twin``, ``wheel1_share``;
* ``phi_contact`` = [W, U] at the mesh point ``contact`` of wheel 1 at θ = 0 =
  [direction 2 (lateral, toward the field side), direction 3 (vertical, down:
  at θ = 0 the outward radial direction is +3)], ``contact_ry``;
* the radiating surface of wheel 1 (not the axle, not the wheel-axle
  interface): one sample per boundary facet at its curved midpoint,
  ``surf_r``, ``surf_y``, ``surf_len``, ``surf_normal``, ``surf_face``, and
  ``surf_u`` the (U, V, W) of every mode there (acoustic stage).

``modes_section.vtu``: the section mesh with one point field (U, V, W) per
mode (ParaView). :func:`axial_table`: the lowest axial (m, n) frequencies for
the summary.
"""

from __future__ import annotations

from pathlib import Path

import meshio
import numpy as np
import scipy.sparse as sp
from skfem import ElementVector, FacetBasis

from pipeline.core.errors import ResultError
from pipeline.core.io import atomic_path
from pipeline.modal.axisym_model import Model, element
from pipeline.modal.axisym_solve import Variant, wheel1_name


def _boundary_chain(mesh, facets: np.ndarray) -> np.ndarray:
    """Order boundary facets into chains (walk along shared vertices)."""
    fv = mesh.facets[:, facets]
    adj: dict[int, list[int]] = {}
    for i, (a, b) in enumerate(fv.T):
        adj.setdefault(int(a), []).append(i)
        adj.setdefault(int(b), []).append(i)
    ends = [v for v, lst in adj.items() if len(lst) == 1]
    seen = np.zeros(facets.size, bool)
    order = []
    starts = ends + [int(fv[0, i]) for i in range(facets.size)]
    for v0 in starts:
        cand = [i for i in adj[v0] if not seen[i]]
        if not cand:
            continue
        v, i = v0, cand[0]
        while True:
            seen[i] = True
            order.append(i)
            a, b = fv[:, i]
            v = int(b) if int(a) == v else int(a)
            nxt = [j for j in adj[v] if not seen[j]]
            if not nxt:
                break
            i = nxt[0]
        if seen.all():
            break
    return facets[np.array(order, int)]


def radiating_surface(model: Model) -> dict[str, np.ndarray]:
    """Boundary segments of wheel 1 (not the axle, not the wheel-axle interface).

    One sample per boundary facet, at its (curved) midpoint: surf_r, surf_y (m),
    surf_len (facet length, m), surf_normal (outward unit normal), surf_face
    (physical-curve name, ``unnamed`` if none), ordered along the outline; and
    ``basis``, the one-point facet basis that evaluates (U, V, W) there.
    """
    mesh = model.section.mesh
    w1 = np.zeros(mesh.t.shape[1], bool)
    w1[model.section.subdomains[wheel1_name(model.section)]] = True
    f2t = mesh.f2t
    bnd = np.flatnonzero((f2t[1] == -1) & w1[f2t[0]])
    bnd = _boundary_chain(mesh, bnd)
    names = np.full(mesh.facets.shape[1], "unnamed", dtype="<U32")
    for name, fs in model.section.boundaries.items():
        names[fs] = name
    fb = FacetBasis(mesh, ElementVector(element(model.order), 3), facets=bnd, intorder=1)
    x = np.asarray(fb.global_coordinates())[:, :, 0]  # (2, s) midpoints
    nrm = np.asarray(fb.normals)[:, :, 0]              # outward unit normals
    length = fb.dx[:, 0]                            # 1-point rule weight = facet length
    return {"surf_r": x[0], "surf_y": x[1], "surf_len": length, "surf_normal": nrm.T,
            "surf_face": names[bnd], "basis": fb}


def _surface_values(fb, phi: np.ndarray) -> np.ndarray:
    """Return (n, s, 3) values of (U, V, W) of the modes ``phi`` (N, n) at the facet midpoints."""
    out = np.empty((phi.shape[1], fb.nelems, 3))
    for j in range(phi.shape[1]):
        out[j] = np.asarray(fb.interpolate(phi[:, j]))[:, :, 0].T
    return out


def _vector_probe(model: Model, Ps: sp.spmatrix) -> sp.csr_matrix:
    """Turn a scalar probe matrix (p, Ns) into the (3p, N) one for (U, V, W), rows interleaved."""
    Ps = sp.coo_matrix(Ps)
    rows, cols, vals = [], [], []
    for c, idx in enumerate(model.comp):
        rows.append(3 * Ps.row + c)
        cols.append(idx[Ps.col])
        vals.append(Ps.data)
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(3 * Ps.shape[0], model.ndof))


def contact_dofs(model: Model) -> np.ndarray:
    """Return the DOF indices (U, V, W) of the node at wheel 1's contact point.

    The contact point is a mesh node (the gmsh point ``contact`` on the tread).
    """
    rc = contact_point(model)
    d = np.hypot(*(model.sbasis.doflocs - rc[:, None]))
    i = int(np.argmin(d))
    if d[i] > 1e-6:
        raise ResultError(f"{model.section.path}: the point 'contact' is not a mesh node")
    return np.array([idx[i] for idx in model.comp])


def contact_point(model: Model) -> np.ndarray:
    """Return (r, y) of wheel 1's contact point (the mesh point ``contact``), m."""
    pts = model.section.points
    if "contact" not in pts:
        raise ResultError(f"{model.section.path}: no physical point 'contact'")
    return np.asarray(pts["contact"], float)


def variant_arrays(var: Variant) -> dict[str, np.ndarray]:
    """Return the modes.npz arrays of a variant (contracts.MODES_KEYS + extras)."""
    model = var.model
    surf = radiating_surface(model)
    surf_u = _surface_values(surf.pop("basis"), var.phi)
    uc = var.phi[contact_dofs(model)].T  # (n, 3): U, V, W at the contact point
    phi_contact = np.stack([uc[:, 2], uc[:, 0]], axis=1)  # [direction 2 = u_y, direction 3 = u_r]
    return {
        "f_hz": var.f_hz, "zeta": var.zeta, "m_nd": var.m_nd, "n_nc": var.n_nc,
        "family": var.family.astype("<U16"), "phi_contact": phi_contact,
        **surf, "surf_u": surf_u,
        "twin": var.twin, "wheel1_share": var.wheel1_share,
        "contact_ry": contact_point(model),
    }


def write_vtu(path: str | Path, var: Variant) -> None:
    """Write the section mesh with one point field (U, V, W) per mode (ParaView).

    Fields in float32 (7 significant digits, half the size of float64).
    """
    model = var.model
    sb = model.sbasis
    pts = np.column_stack([sb.doflocs.T, np.zeros(sb.N)])
    if model.order == 2:  # VTK quadratic triangle: 3 vertices, then edges 01, 12, 20
        cells = [("triangle6", sb.element_dofs[:6].T)]
    else:
        cells = [("triangle", sb.element_dofs[:3].T)]
    data = {}
    for i in range(var.f_hz.size):
        name = f"mode{i:03d}_m{var.m_nd[i]}_n{var.n_nc[i]}_{var.family[i]}_{var.f_hz[i]:.1f}Hz"
        data[name] = np.stack([var.phi[idx, i] for idx in model.comp], axis=1).astype(np.float32)
    out = meshio.Mesh(pts, cells, point_data=data)
    with atomic_path(path) as tmp:
        meshio.write(str(tmp), out, file_format="vtu")


def axial_table(var: Variant, m_max: int = 6, n_max: int = 1) -> dict[str, float]:
    """Return {f_hz_<m>_<n>: lowest axial (m, n) frequency} for m ≤ m_max, n ≤ n_max (Hz)."""
    out = {}
    for m in range(m_max + 1):
        for n in range(n_max + 1):
            sel = (var.m_nd == m) & (var.n_nc == n) & (var.family == "axial")
            if sel.any():
                out[f"f_hz_{m}_{n}"] = float(var.f_hz[sel].min())
    return out
