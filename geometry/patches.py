"""Piezoelectric patches on the flat rim faces of the wheel (paper §3, Table 6, Figs 5 and 12).

Layout card
-----------
``count_per_side`` patches (15, odd: paper §3) on each flat rim face, evenly
spaced in the cylindrical angle θ of pipeline.core.contracts (θ from the contact
point, direction +3, toward +1): patch k (k = 0..N−1) is centred at
θ_k = angular_offset + 2πk/N on both faces. Each patch is an annular sector
bonded on the face:

* radially from r_c − w/2 to r_c + w/2, w = ``width_front_m`` on the field-side
  face (``rim_face_field``, "front") and ``width_back_m`` on the flange-side face
  (``rim_face_flange``, "back"); r_c is the face's outer edge minus the radial
  inset (``radial_inset_*_m``; negative: centred on the face);
* along the circumference over Δθ = L_p / r_c (arc length L_p at mid-radius);
* along the axle over the thickness t_p, outward from the face (+y on the field
  side, −y on the flange side). The poling axis is the thickness direction,
  outward (from the bonded to the free face).

Electrodes: ``electrode_kk_<side>_ground`` is the bonded face (on the rim face,
at the wheel's potential, φ = 0), ``electrode_kk_<side>_hot`` the free face.

Layout errors are reported before any gmsh call: an even count (node lines of
(m, 0) modes would pass through symmetric pairs of patches, paper §3), patches
overlapping their neighbours (Δθ ≥ 2π/N), a patch leaving its rim face.

Mesh (params/piezo_mesh.toml, :func:`mesh_sizes`): member h of a family in
which EVERY size is its h = 1 value times h (bulk, tread/flange, web, rim zone,
patches, the edges of the bonded faces and the grading length there), so the
members are geometrically similar and K² converges at an observable order. The
edges of each bonded face are lines of a steel/PZT bimaterial corner, where the
strain and the charge density concentrate (singular field); they get the
finest size.

Physical groups (pipeline.core.contracts: the names are the contract): ``wheel``
(volume), ``patch_kk_front``/``patch_kk_back`` (volumes), the electrodes
above (surfaces), ``contact`` (point) and the wheel surfaces named by
:func:`geometry.wheel_mesh.name_surfaces`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import gmsh
import numpy as np
from scipy.spatial import cKDTree

from geometry.wheel import contact_point, flat_faces
from geometry.wheel_mesh import add_wheel_solid, gmsh_session, name_surfaces
from pipeline.core.errors import ParameterError
from pipeline.core.params import Spec
from pipeline.core.params import load as load_params

SIDES = ("front", "back")
FACE = {"front": "rim_face_field", "back": "rim_face_flange"}


@dataclass(frozen=True)
class Patch:
    """One patch: angular position, radial and axial extent (m, rad)."""

    index: int
    side: str
    theta_c: float  # centre angle (rad)
    dtheta: float  # angular span (rad)
    r_in: float
    r_out: float
    y_bond: float  # y of the bonded face (m)
    y_free: float  # y of the free (hot) face (m)

    @property
    def name(self) -> str:
        """Physical-group name of the volume, e.g. ``patch_07_front``."""
        return f"patch_{self.index:02d}_{self.side}"

    @property
    def poling(self) -> np.ndarray:
        """Unit poling vector (global frame): outward from the bonded face, ±X2."""
        return np.array([0.0, math.copysign(1.0, self.y_free - self.y_bond), 0.0])

    @property
    def r_c(self) -> float:
        """Mid radius (m)."""
        return 0.5 * (self.r_in + self.r_out)


def layout(
    pz: Mapping[str, Any], flat_faces: Mapping[str, tuple[float, float, float]]
) -> list[Patch]:
    """Return the patches of ``pz`` (validated params/piezo.toml values) on the rim faces.

    ``flat_faces``: name -> (r_lo, r_hi, y) of the flat rim faces
    (:func:`geometry.wheel.flat_faces`). Raises ``ParameterError`` naming the
    parameter on any layout error.
    """
    n = int(pz["patches.count_per_side"])
    if n % 2 == 0:
        raise ParameterError(
            f"patches.count_per_side = {n} must be odd (paper §3: with an even "
            "count, node lines of the (m, 0) modes cross pairs of patches together)"
        )
    t = pz["patches.thickness_m"]
    L = pz["patches.length_m"]
    out = []
    for side in SIDES:
        key = "front" if side == "front" else "back"
        w = pz[f"patches.width_{key}_m"]
        inset = pz[f"patches.radial_inset_{key}_m"]
        r_lo, r_hi, y_face = flat_faces[FACE[side]]
        r_c = 0.5 * (r_lo + r_hi) if inset < 0 else r_hi - inset
        r_in, r_out = r_c - w / 2, r_c + w / 2
        if r_in < r_lo - 1e-12 or r_out > r_hi + 1e-12:
            raise ParameterError(
                f"patches.width_{key}_m / radial_inset_{key}_m: the {side} patch spans "
                f"r = {r_in:.4f}..{r_out:.4f} m, outside its rim face {FACE[side]} "
                f"(r = {r_lo:.4f}..{r_hi:.4f} m)"
            )
        dtheta = L / r_c
        if dtheta >= 2 * math.pi / n:
            raise ParameterError(
                f"patches.length_m = {L} m: {n} patches of arc length {L} m at r = {r_c:.4f} m "
                f"overlap (span {dtheta:.4f} rad >= pitch {2 * math.pi / n:.4f} rad)"
            )
        sgn = 1.0 if side == "front" else -1.0
        # front face is the field side (+y), back the flange side (−y): patches stand outward
        for k in range(n):
            th = pz["patches.angular_offset_rad"] + 2 * math.pi * k / n
            out.append(Patch(k, side, th, dtheta, r_in, r_out, y_face, y_face + sgn * t))
    return out


def add_patches(patches: list[Patch]) -> dict[str, int]:
    """Add the patch volumes to the CURRENT gmsh OCC model; return name -> volume tag.

    Each is the (r, y) rectangle at θ = θ_c − Δθ/2 revolved by Δθ about the X2
    axis (a positive rotation about +X2 increases θ, since X = (r sin θ, y, r cos θ)).
    """
    occ = gmsh.model.occ
    tags = {}
    for p in patches:
        th0 = p.theta_c - p.dtheta / 2

        def xyz(r, y, th0=th0):
            return (r * math.sin(th0), y, r * math.cos(th0))

        y0, y1 = sorted((p.y_bond, p.y_free))
        pts = [
            occ.addPoint(*xyz(r, y))
            for r, y in ((p.r_in, y0), (p.r_out, y0), (p.r_out, y1), (p.r_in, y1))
        ]
        lines = [occ.addLine(pts[i], pts[(i + 1) % 4]) for i in range(4)]
        surf = occ.addPlaneSurface([occ.addCurveLoop(lines)])
        out = occ.revolve([(2, surf)], 0, 0, 0, 0, 1, 0, p.dtheta)
        vol = [t for d, t in out if d == 3]
        tags[p.name] = vol[0]
    return tags


def electrode_surfaces(patches: list[Patch], volumes: Mapping[str, int], tol: float = 1e-4) -> dict:
    """Return ``electrode_kk_<side>_{hot,ground}`` -> surface tag, from each volume's boundary.

    The ground electrode is the boundary face lying in the plane y = y_bond,
    the hot one in y = y_free (bounding boxes, after synchronisation).
    """
    out = {}
    for p in patches:
        bnd = gmsh.model.getBoundary([(3, volumes[p.name])], oriented=False)
        for d, s in bnd:
            x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(d, abs(s))
            for which, yy in (("ground", p.y_bond), ("hot", p.y_free)):
                if abs(y0 - yy) < tol and abs(y1 - yy) < tol:
                    out[f"electrode_{p.index:02d}_{p.side}_{which}"] = abs(s)
        for which in ("ground", "hot"):
            if f"electrode_{p.index:02d}_{p.side}_{which}" not in out:
                raise RuntimeError(f"{p.name}: no {which} electrode face found")
    return out


# Mesh-size family of the patched wheel (params/piezo_mesh.toml, owned by this stage so that
# a change of geometry/wheel.toml's solid sizes does not change the refinement study).
MESH_SCHEMA = {
    "mesh.bulk_size_m": Spec("m", 1e-3, 1.0, "bulk element size at h = 1 (hub)"),
    "mesh.tread_size_m": Spec("m", 1e-3, 1.0, "element size at the tread and flange at h = 1"),
    "mesh.web_size_m": Spec("m", 1e-3, 1.0, "element size in the web at h = 1"),
    "mesh.rim_size_m": Spec("m", 1e-3, 1.0, "element size in the rim zone at h = 1"),
    "mesh.rim_zone_m": Spec("m", 0.0, 1.0, "distance from the flat rim faces refined to rim_size"),
    "mesh.patch_size_m": Spec("m", 1e-4, 1.0, "element size in the patches at h = 1"),
    "mesh.edge_size_m": Spec("m", 1e-4, 1.0,
                             "element size at the edges of the bonded faces at h = 1"),
    "mesh.edge_zone_m": Spec("m", 0.0, 1.0,
                             "grading distance from those edges at h = 1 (scaled with h)"),
}


def load_mesh(path) -> dict:
    """Read and validate ``params/piezo_mesh.toml`` (sizes at h = 1, m); return flat values."""
    return load_params(path, MESH_SCHEMA)


def mesh_sizes(ms: Mapping[str, float], h_scale: float) -> dict[str, float]:
    """Return the element sizes (m) of family member ``h_scale``: EVERY size is size(h=1)·h.

    A uniform factor on every size (bulk, tread, web, rim zone, patches; the
    grading distances too) makes the members geometrically similar meshes, so
    that an error expansion in h (and Richardson extrapolation) applies.
    Sizes are capped by the bulk size.
    """
    b = ms["mesh.bulk_size_m"] * h_scale
    return {
        "bulk": b,
        "tread": min(ms["mesh.tread_size_m"] * h_scale, b),
        "web": min(ms["mesh.web_size_m"] * h_scale, b),
        "rim": min(ms["mesh.rim_size_m"] * h_scale, b),
        "patch": min(ms["mesh.patch_size_m"] * h_scale, b),
        "edge": min(ms["mesh.edge_size_m"] * h_scale, b),
        "edge_zone": ms["mesh.edge_zone_m"] * h_scale,
        "rim_zone": ms["mesh.rim_zone_m"],
    }


def _mesh_sizes(sz: Mapping[str, float], named, patch_vols, bond_edges=(),
                angle: float = 2 * math.pi, r_max: float = 0.5) -> None:
    """Size fields of the patched wheel (straight P1-geometry tetrahedra carrying P2 fields).

    ``sz`` from :func:`mesh_sizes`: the bulk size everywhere, graded (linear
    threshold over one bulk size) down to the tread size near the tread and
    flange (the contact point's receptance), to the web size in the web, to the
    rim size within ``rim_zone`` of the flat rim faces (the rim under and around
    the patches, which carries the patches' strain), and the patch size inside
    the patches. geometry.wheel_mesh's own sizing is not used: its curved-P2
    safeguards (curvature sizing, flange cap) are not needed for straight
    elements and would make the mesh independent of the scale.

    The distance fields sample their surfaces at a spacing of at most a
    quarter of the target size (``angle`` · ``r_max`` is the longest extent,
    the revolved arc): a fixed sample count would make the refined zones of
    the full ring coarser than those of a 2π/N sector, i.e. not one family.
    """
    h = sz["bulk"]
    f = gmsh.model.mesh.field
    fields = []
    for faces, size, dmin in (
        (named.get("tread", []) + named.get("flange", []), sz["tread"], 0.5 * sz["tread"]),
        (named.get("web_face_field", []) + named.get("web_face_flange", []), sz["web"],
         0.5 * sz["web"]),
        (named.get("rim_face_field", []) + named.get("rim_face_flange", []), sz["rim"],
         max(sz["rim_zone"], 0.5 * sz["rim"])),
    ):
        if not faces:
            continue
        d = f.add("Distance")
        f.setNumbers(d, "SurfacesList", faces)
        f.setNumber(d, "Sampling", math.ceil(max(angle * r_max, 0.3) / (0.25 * size)))
        t = f.add("Threshold")
        f.setNumber(t, "InField", d)
        f.setNumber(t, "SizeMin", size)
        f.setNumber(t, "SizeMax", h)
        f.setNumber(t, "DistMin", dmin)
        f.setNumber(t, "DistMax", dmin + h)
        fields.append(t)
    if bond_edges and sz["edge"] < sz["patch"]:
        d = f.add("Distance")
        f.setNumbers(d, "CurvesList", list(bond_edges))
        f.setNumber(d, "Sampling", 100)
        t = f.add("Threshold")
        f.setNumber(t, "InField", d)
        f.setNumber(t, "SizeMin", sz["edge"])
        f.setNumber(t, "SizeMax", h)
        f.setNumber(t, "DistMin", 0.5 * sz["edge"])
        f.setNumber(t, "DistMax", 0.5 * sz["edge"] + sz["edge_zone"])
        fields.append(t)
    cst = f.add("Constant")
    f.setNumber(cst, "VIn", sz["patch"])
    f.setNumber(cst, "VOut", 1e22)
    f.setNumbers(cst, "VolumesList", patch_vols)
    fields.append(cst)
    fm = f.add("Min")
    f.setNumbers(fm, "FieldsList", fields)
    f.setAsBackgroundMesh(fm)
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    gmsh.option.setNumber("Mesh.MeshSizeMin", 0.2 * min(sz["tread"], sz["web"], sz["rim"],
                                                        sz["patch"], sz["edge"]))
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)


def _sector_wedge(occ, wvol: int, theta_c: float, n_side: int) -> tuple[int, float, float]:
    """Cut the wheel volume to the sector θ_c ± π/N; return (volume, θ_0, α = 2π/N)."""
    alpha = 2 * math.pi / n_side
    th0 = theta_c - alpha / 2
    c, s_ = math.cos(th0), math.sin(th0)
    corners = ((0.01, -1.0), (2.0, -1.0), (2.0, 1.0), (0.01, 1.0))
    pts = [occ.addPoint(r * s_, y, r * c) for r, y in corners]
    lines = [occ.addLine(pts[i], pts[(i + 1) % 4]) for i in range(4)]
    rect = occ.addPlaneSurface([occ.addCurveLoop(lines)])
    wedge = [t for d, t in occ.revolve([(2, rect)], 0, 0, 0, 0, 1, 0, alpha) if d == 3]
    cut, _ = occ.intersect([(3, wvol)], [(3, wedge[0])])
    return [t for d, t in cut if d == 3][0], th0, alpha


def _fragment(gmsh, wvol: int, vols: Mapping[str, int], tools) -> tuple[list[int], dict]:
    """Fragment the wheel with the patches (shared nodes); return (wheel volume, patch volumes)."""
    occ = gmsh.model.occ
    occ.synchronize()
    out, out_map = occ.fragment([(3, wvol)], tools)
    occ.synchronize()
    wheel_vol = [t for d, t in out_map[0] if d == 3]
    new_vols = {}
    for (name, _), mapped in zip(vols.items(), out_map[1:1 + len(vols)], strict=True):
        vt = [t for d, t in mapped if d == 3]
        if len(vt) != 1:
            raise RuntimeError(f"{name}: fragment split the patch ({vt})")
        new_vols[name] = vt[0]
    if len(wheel_vol) != 1:
        raise RuntimeError("fragment split the wheel volume")
    return wheel_vol, new_vols


def _add_groups(gmsh, wheel_vol, new_vols, electrodes, named) -> None:
    """Physical groups: the wheel and patch volumes, the electrodes, the named wheel faces."""
    gmsh.model.addPhysicalGroup(3, wheel_vol, name="wheel")
    for name, v in new_vols.items():
        gmsh.model.addPhysicalGroup(3, [v], name=name)
    for name, s in electrodes.items():
        gmsh.model.addPhysicalGroup(2, [s], name=name)
    for name, ss in named.items():
        if name is not None:
            gmsh.model.addPhysicalGroup(2, sorted(set(ss)), name=name)


def _periodic_cut(gmsh, wheel_bnd, th0: float, alpha: float) -> dict[str, list[int]]:
    """Find the sector's two cut planes and make the slave plane's mesh the master's copy."""
    cut_tags: dict[str, list[int]] = {}
    for _, sf in wheel_bnd:
        cm = gmsh.model.occ.getCenterOfMass(2, abs(sf))
        th = math.atan2(cm[0], cm[2])
        for which, tt in (("master", th0), ("slave", th0 + alpha)):
            if abs(math.remainder(th - tt, 2 * math.pi)) < 1e-6:
                cut_tags.setdefault(which, []).append(abs(sf))
    if len(cut_tags.get("master", [])) != 1 or len(cut_tags.get("slave", [])) != 1:
        raise RuntimeError(f"sector: cut planes not found ({cut_tags})")
    ca, sa = math.cos(alpha), math.sin(alpha)
    rot = [ca, 0, sa, 0, 0, 1, 0, 0, -sa, 0, ca, 0, 0, 0, 0, 1]
    gmsh.model.mesh.setPeriodic(2, cut_tags["slave"], cut_tags["master"], rot)
    return cut_tags


def _extract(gmsh, wheel_vol, new_vols, electrodes, cut_tags) -> tuple:
    """Read the generated mesh: (p, tets, volumes, surfaces, cut nodes), gmsh node order."""
    tags, coords, _ = gmsh.model.mesh.getNodes()
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[tags.astype(np.int64)] = np.arange(len(tags))
    p = coords.reshape(-1, 3).T.copy()
    tets, volumes, start = [], {}, 0
    for name, vt in [("wheel", wheel_vol[0])] + list(new_vols.items()):
        et, en = gmsh.model.mesh.getElementsByType(4, vt)
        conn = index[en.astype(np.int64)].reshape(-1, 4)
        tets.append(conn)
        volumes[name] = np.arange(start, start + len(conn))
        start += len(conn)
    cut_nodes = {}
    for which, tt in cut_tags.items():
        nt, _, _ = gmsh.model.mesh.getNodes(2, tt[0], includeBoundary=True)
        cut_nodes[which] = index[nt.astype(np.int64)]
    surfaces = {}
    for name, s in electrodes.items():
        _, en = gmsh.model.mesh.getElementsByType(2, s)
        surfaces[name] = index[en.astype(np.int64)].reshape(-1, 3).T
    return p, tets, volumes, surfaces, cut_nodes


def build(
    wheel_params: Mapping[str, Any],
    pz: Mapping[str, Any],
    mesh_params: Mapping[str, float],
    h_scale: float = 1.0,
    verbose: bool = False,
    sector: bool = False,
) -> dict[str, Any]:
    """Build and mesh (linear tetrahedra) the wheel with its patches; return the mesh data.

    ``sector``: mesh only the cyclic sector θ_0 ± π/N around patch pair 00
    (N = count_per_side) with a periodic mesh on its two cut planes (the face
    at θ_0 + π/N is the copy of the one at θ_0 − π/N rotated by 2π/N about X2);
    ``cut_faces`` then gives the node indices on the two planes.

    ``mesh_params``: validated params/piezo_mesh.toml (sizes at h = 1); every
    size is multiplied by ``h_scale`` (:func:`mesh_sizes`). Returns a dict with
    ``p`` (3, n) node coordinates (m), ``t`` (4, ne) tets (0-based), ``volumes``
    name -> element index array, ``surfaces`` name -> (3, nf) triangles,
    ``contact`` (3,), ``patches`` (the layout), ``sizes`` (the element sizes, m).
    """
    patches = layout(pz, flat_faces(wheel_params))
    n_side = int(pz["patches.count_per_side"])
    if sector:
        patches = [p for p in patches if p.index == 0]
    with gmsh_session(verbose, "wheel_patches") as gmsh:
        w = add_wheel_solid(wheel_params)
        occ = gmsh.model.occ
        wvol = w["volume"]
        if sector:
            wvol, th0, alpha = _sector_wedge(occ, wvol, patches[0].theta_c, n_side)
        vols = add_patches(patches)
        tools = [(3, v) for v in vols.values()]
        if sector:  # the contact point (θ = 0) must be a node; the full ring has it on its seam
            rc0, yc0 = contact_point(wheel_params)
            tools.append((0, occ.addPoint(0.0, yc0, rc0)))
        wheel_vol, new_vols = _fragment(gmsh, wvol, vols, tools)
        electrodes = electrode_surfaces(patches, new_vols)
        wheel_bnd = gmsh.model.getBoundary([(3, wheel_vol[0])], oriented=False)
        named = name_surfaces(wheel_params, [(2, abs(s)) for _, s in wheel_bnd])
        _add_groups(gmsh, wheel_vol, new_vols, electrodes, named)
        sizes = mesh_sizes(mesh_params, h_scale)
        bond_edges = sorted({abs(c) for name, sf in electrodes.items() if name.endswith("ground")
                             for _, c in gmsh.model.getBoundary([(2, sf)], oriented=False)})
        r_max = float(np.max([p.r_out for p in patches] + [contact_point(wheel_params)[0]]))
        _mesh_sizes(sizes, named, list(new_vols.values()), bond_edges,
                    2 * math.pi / n_side if sector else 2 * math.pi, r_max + 0.05)
        cut_tags = _periodic_cut(gmsh, wheel_bnd, th0, alpha) if sector else {}
        gmsh.model.mesh.generate(3)
        p, tets, volumes, surfaces, cut_nodes = _extract(gmsh, wheel_vol, new_vols, electrodes,
                                                         cut_tags)
        rc, yc = contact_point(wheel_params)
    t = np.concatenate(tets).T
    used = np.unique(t)
    remap = -np.ones(p.shape[1], dtype=np.int64)
    remap[used] = np.arange(len(used))
    return {
        "p": np.ascontiguousarray(p[:, used]),
        "t": np.ascontiguousarray(remap[t]),
        "volumes": volumes,
        "surfaces": {k: remap[v] for k, v in surfaces.items()},
        "contact": np.array([0.0, yc, rc]),
        "patches": patches,
        "sizes": sizes,
        "cut_faces": {k: remap[v] for k, v in cut_nodes.items()},
        "sector_angle": 2 * math.pi / n_side if sector else 2 * math.pi,
    }


def replicate_sector(geo: Mapping[str, Any], n: int) -> dict[str, Any]:
    """Return the full-ring mesh made of ``n`` rotated copies of the sector mesh ``geo``.

    Copy j is the sector rotated by 2πj/n about X2, its patches renamed
    ``patch_jj_<side>``; the nodes of the shared cut planes are merged (the
    sector mesh is periodic). Used to check the cyclic-symmetry reduction
    against the full model on the very same mesh.
    """
    alpha = geo["sector_angle"]
    p0, t0 = geo["p"], geo["t"]
    n0 = p0.shape[1]
    ps, ts = [], []
    for j in range(n):
        c, s = math.cos(j * alpha), math.sin(j * alpha)
        R = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        ps.append(R @ p0)
        ts.append(t0 + j * n0)
    P = np.hstack(ps)
    scale = float(np.ptp(p0, axis=1).max())
    pairs = cKDTree(P.T).query_pairs(1e-9 * scale, output_type="ndarray")
    rep = np.arange(P.shape[1])
    for a, b in sorted(map(tuple, np.sort(pairs, axis=1))):  # map every duplicate onto its first
        rep[b] = rep[a]
    used, new = np.unique(rep, return_inverse=True)
    T = new[np.hstack(ts)]
    ne = t0.shape[1]
    volumes = {"wheel": np.concatenate([geo["volumes"]["wheel"] + j * ne for j in range(n)])}
    surfaces, patches = {}, []
    for j in range(n):
        for pt in geo["patches"]:
            q = Patch(j, pt.side, pt.theta_c + j * alpha, pt.dtheta, pt.r_in, pt.r_out,
                      pt.y_bond, pt.y_free)
            patches.append(q)
            volumes[q.name] = geo["volumes"][pt.name] + j * ne
            for which in ("hot", "ground"):
                tri = geo["surfaces"][f"electrode_{pt.index:02d}_{pt.side}_{which}"]
                surfaces[f"electrode_{j:02d}_{pt.side}_{which}"] = new[tri + j * n0]
    return {"p": P[:, used], "t": T, "volumes": volumes, "surfaces": surfaces,
            "contact": geo["contact"], "patches": patches, "sizes": geo["sizes"],
            "cut_faces": {}, "sector_angle": 2 * math.pi}
