"""gmsh builders of the wheel(set): the 2D meridional sections and the 3D free wheel.

Card
----
Geometry, frame and named faces: geometry.wheel (the validated parameters and
the section outline). This module turns them into OCC entities and meshes.

Meshing: the section is meshed with triangles (Frontal-Delaunay), the solid
with tetrahedra; the element size is ``mesh.size_m`` in the bulk, refined to
``mesh.size_tread_m`` near the tread, flange and contact point and to
``mesh.size_web_m`` in the web (gmsh Distance + Threshold fields, combined
with Min), and at least 8 elements per 2π of arc on curved boundaries
(``Mesh.MeshSizeFromCurvature``: fillets, flange tip); in 3D the flange
is never coarser than 0.4 × flange thickness. ``order=2`` gives curved P2
elements (gmsh ``SetOrder(2)``: the mid-edge nodes are placed on the CAD
curves/surfaces). Where curving inverts an element (detJ <= 0 at a Gauss
point or vertex), the curving displacement of its edge nodes is halved until
it is valid (straightened after 10 halvings); the count is returned as
``n_straightened`` (a few elements in 3D at most). Files: MSH 4.1
ASCII, only elements of physical groups saved, written atomically.

API for other builders (geometry.patches)
-----------------------------------------
``add_wheel_solid(params) -> dict`` builds the wheel in the CURRENT gmsh model
(OCC kernel, synchronized, not meshed) and returns::

    {"volume": int,                          # the wheel volume tag
     "surfaces": {name: [tags]},             # the names of the table above
     "curves": {"contact_circle": [tag]},
     "points": {"contact": tag},
     "flat_faces": {"rim_face_field": (r_lo, r_hi, y),
                    "rim_face_flange": (r_lo, r_hi, y)}}   # flat annuli (m)

After ``occ.fragment`` with patch volumes every tag may change: rename the
wheel's boundary surfaces with ``name_surfaces(params, dim_tags)``, which
classifies each given surface by the section curve nearest to a point of it
(robust to splitting of faces), and add physical groups yourself. Use
``gmsh_session()`` around everything and ``set_mesh_sizes(params, dim=3)``
for the wheel's own size fields.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import gmsh
import numpy as np
from scipy.optimize import linear_sum_assignment

from geometry.wheel import (
    Segment,
    contact_point,
    flat_faces,
    sample_segment,
    section_outlines,
    wheel_outline,
)
from pipeline.core.errors import ParameterError
from pipeline.core.io import atomic_path


@contextlib.contextmanager
def gmsh_session(verbose: bool = False, model: str = "wheel") -> Iterator[Any]:
    """Initialise gmsh (no GUI, terminal quiet unless ``verbose``), finalise on exit.

    If gmsh is already initialised (a caller's session), a new model is added
    and removed on exit instead, so builders nest.
    """
    owner = not gmsh.isInitialized()
    previous = None
    if owner:
        gmsh.initialize(readConfigFiles=False, interruptible=False)
    else:
        previous = gmsh.model.getCurrent()
    try:
        gmsh.option.setNumber("General.Terminal", 1 if verbose else 0)
        gmsh.option.setNumber("General.Verbosity", 5 if verbose else 1)
        gmsh.model.add(model)
        yield gmsh
    finally:
        if owner:
            gmsh.finalize()
        else:
            with contextlib.suppress(Exception):
                gmsh.model.remove()
                if previous:
                    gmsh.model.setCurrent(previous)


class _Emitter:
    """Create OCC points/curves from outline segments, sharing identical ones."""

    def __init__(self, gmsh, to_xyz):
        self.g = gmsh
        self.occ = gmsh.model.occ
        self.to_xyz = to_xyz
        self.points: dict[tuple[int, int], int] = {}
        self.curves: dict[tuple, int] = {}

    def point(self, ry):
        key = (round(ry[0] * 1e9), round(ry[1] * 1e9))
        if key not in self.points:
            self.points[key] = self.occ.addPoint(*self.to_xyz(*ry))
        return self.points[key]

    def drop_construction_points(self, segs: list[Segment]) -> None:
        """Remove arc centres and interior spline points: only curve end points stay."""
        ends = {self.point(s.points[0]) for s in segs} | {self.point(s.points[-1]) for s in segs}
        loose = set(self.points.values()) - ends
        self.occ.remove([(0, t) for t in sorted(loose)])
        self.points = {k: v for k, v in self.points.items() if v not in loose}

    def curve(self, seg: Segment) -> int:
        """Return a signed curve tag for ``seg`` (negative when reusing it reversed)."""
        tags = [self.point(q) for q in seg.points]
        key = (seg.kind, tuple(tags))
        rkey = (seg.kind, tuple(reversed(tags)))
        if key in self.curves:
            return self.curves[key]
        if rkey in self.curves:
            return -self.curves[rkey]
        if seg.kind == "line":
            t = self.occ.addLine(tags[0], tags[1])
        elif seg.kind == "spline":
            t = self.occ.addSpline(tags)
        elif seg.kind == "arc":
            t = self.occ.addCircleArc(tags[0], tags[1], tags[2])
        else:  # pragma: no cover - internal
            raise ValueError(seg.kind)
        self.curves[key] = t
        return t


def _add_section_surfaces(gmsh, p, wheelset, to_xyz):
    """Add the section surfaces to the current OCC model; return name maps."""
    em = _Emitter(gmsh, to_xyz)
    outlines = section_outlines(p, wheelset)
    surfaces: dict[str, int] = {}
    curves: dict[str, list[int]] = {}
    for sname, segs in outlines.items():
        tags = []
        for seg in segs:
            t = em.curve(seg)
            tags.append(t)
            lst = curves.setdefault(seg.name, [])
            if abs(t) not in lst:
                lst.append(abs(t))
        loop = gmsh.model.occ.addCurveLoop(tags)
        surfaces[sname] = gmsh.model.occ.addPlaneSurface([loop])
    em.drop_construction_points([s for segs in outlines.values() for s in segs])
    contact = em.point(contact_point(p))
    gmsh.model.occ.synchronize()
    return surfaces, curves, contact


def _threshold(f, ents: str, tags: list[int], size_min: float, size_max: float,
               d_min: float, d_max: float, points: list[int] | None = None) -> int:
    """Add a gmsh Threshold on the distance from ``tags`` (and ``points``); return its tag.

    Size ``size_min`` within ``d_min`` of the entities, ``size_max`` beyond
    ``d_max``, linear in between (gmsh reference manual, mesh size fields).
    """
    d = f.add("Distance")
    f.setNumbers(d, ents, tags)
    if points:
        f.setNumbers(d, "PointsList", points)
    f.setNumber(d, "Sampling", 100)
    t = f.add("Threshold")
    f.setNumber(t, "InField", d)
    for key, val in (("SizeMin", size_min), ("SizeMax", size_max),
                     ("DistMin", d_min), ("DistMax", d_max)):
        f.setNumber(t, key, val)
    return t


def set_mesh_sizes(p: Mapping[str, Any], dim: int, scale: float = 1.0,
                   tread: list[int] | None = None, web: list[int] | None = None,
                   contact: int | None = None, curvature_n: int | None = None,
                   axle: tuple[list[int], list[int], list[int]] | None = None,
                   similar: bool = False) -> None:
    """Size fields: fine at the tread/flange/contact, medium in the web, bulk elsewhere.

    ``tread``/``web`` are curve tags (dim 2) or surface tags (dim 3) to measure
    the distance from; ``scale`` multiplies every size (the ``h`` override);
    ``curvature_n`` (default ``mesh.curvature_n``, 8) elements per 2π of arc.
    ``axle`` = (wheel surface tags, axle surface tags, wheel-seat curve tags) of
    a 2D wheelset: the wheels keep exactly the fields above (gmsh ``Restrict``),
    the axle grades from the bulk size at the wheel seats to ``mesh.size_axle_m``
    (scaled). The axle is a slender shaft whose modes below
    6 kHz have wavelengths of tens of centimetres, so it needs no wheel-size mesh.
    """
    if curvature_n is None:
        curvature_n = int(p.get("mesh.curvature_n", 8))
    pre = "" if dim == 2 else "solid_"
    h = p[f"mesh.{pre}size_m"] * scale
    # at least ~2.5 elements across the flange, whatever the scale: a coarser
    # flange gives inverted curved elements and a wrong flange mass. A refinement
    # study (``similar``) drops the cap and scales the curvature sizing too, so
    # that every size of the family is proportional to ``scale``.
    h_t = min(p[f"mesh.{pre}size_tread_m"] * scale, h)
    if similar:
        curvature_n = max(1, round(curvature_n / scale))
    else:
        h_t = min(h_t, 0.4 * p["flange.thickness_m"])
    h_w = min(p[f"mesh.{pre}size_web_m"] * scale, h)
    f = gmsh.model.mesh.field
    ents = "CurvesList" if dim == 2 else "SurfacesList"
    fields = []
    if tread:
        pts = [contact] if contact is not None else None
        fields.append(_threshold(f, ents, tread, h_t, h, 1.5 * h_t, 1.5 * h_t + 2 * h, pts))
    if web:
        t_max = max(p["web.thickness_rim_m"], p["web.thickness_hub_m"])
        # 2D: the calibrated section mesh (refined zone reaching one web thickness
        # beyond the web faces). 3D: every web point lies within t/2 of a web face,
        # so the fine zone stops there and grades to the bulk size over 2h; the
        # thin web then gets h_w without paying for it in the rim and hub.
        d_in, d_grade = (t_max, 3 * h) if dim == 2 else (0.5 * t_max, 2 * h)
        fields.append(_threshold(f, ents, web, h_w, h, d_in, d_in + d_grade))
    h_max = h
    if axle is not None and p.get("mesh.size_axle_m") is not None:
        h_a = p["mesh.size_axle_m"] * scale
        h_max = max(h, h_a)
        cw = f.add("Constant")  # the bulk size in the wheels (MeshSizeMax no longer caps it)
        f.setNumber(cw, "VIn", h)
        fw = f.add("Min")
        f.setNumbers(fw, "FieldsList", [cw] + fields)
        # graded from the wheel size at the wheel seats (the press fit carries the
        # wheel-axle coupling) to h_a along the axle body
        ca = _threshold(f, "CurvesList", axle[2], h, h_a, 2 * h, 2 * h + 3 * h_a)
        fields = []
        for field, surfs in ((fw, axle[0]), (ca, axle[1])):
            r = f.add("Restrict")
            f.setNumber(r, "InField", field)
            f.setNumbers(r, "SurfacesList", surfs)
            fields.append(r)
    if fields:
        fm = f.add("Min")
        f.setNumbers(fm, "FieldsList", fields)
        f.setAsBackgroundMesh(fm)
    gmsh.option.setNumber("Mesh.MeshSizeMax", h_max)
    gmsh.option.setNumber("Mesh.MeshSizeMin", 0.25 * min(h_t, h_w))
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    # curved boundaries (fillets, flange tip): >= N elements per 2π of arc, so that
    # curving P2 edges onto them cannot invert elements
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", curvature_n)


def _mesh_and_write(gmsh, dim: int, order: int, out_msh: str | Path) -> dict[str, int]:
    gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
    gmsh.option.setNumber("Mesh.Binary", 0)
    gmsh.option.setNumber("Mesh.SaveAll", 0)
    gmsh.model.mesh.generate(dim)
    if order > 1:
        gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 0)
        gmsh.model.mesh.setOrder(order)
        # curving P2 edges onto the CAD can invert a few coarse elements where the
        # boundary curvature radius is below the element size (flange tip, fillets):
        # their edge nodes are pulled back toward the straight edges (detJ > 0 is tested)
        n_straight = straighten_inverted(gmsh, dim)
    else:
        n_straight = 0
    with atomic_path(out_msh) as tmp:
        gmsh.write(str(tmp))
    nodes, _, _ = gmsh.model.mesh.getNodes()
    types, tags, _ = gmsh.model.mesh.getElements(dim)
    return {"n_nodes": int(len(nodes)), "n_elements": int(sum(len(t) for t in tags)),
            "n_straightened": n_straight}


def _min_det(gmsh, et: int) -> tuple[np.ndarray, np.ndarray]:
    """Element tags and their smallest Jacobian determinant (Gauss points and vertices)."""
    _, dim, _, _, _, nprim = gmsh.model.mesh.getElementProperties(et)
    lc, _ = gmsh.model.mesh.getIntegrationPoints(et, "Gauss4")
    verts = np.vstack([np.zeros(3), np.eye(3)])[: nprim].copy()
    verts[:, dim:] = 0.0
    lc = np.concatenate([lc, verts.ravel()])
    _, det, _ = gmsh.model.mesh.getJacobians(et, lc)
    tags, _ = gmsh.model.mesh.getElementsByType(et)
    return tags, det.reshape(len(tags), -1).min(axis=1)


def straighten_inverted(gmsh, dim: int, passes: int = 12) -> int:
    """Pull the edge nodes of inverted curved elements toward their straight-edge midpoints.

    Each pass halves the curving displacement of the edge nodes of every element
    whose Jacobian determinant is not positive somewhere; returns how many
    elements were touched.
    """
    fixed: set[int] = set()
    for k in range(passes):
        keep = 0.5 if k < passes - 2 else 0.0   # the last passes straighten fully
        bad_any = False
        for et in gmsh.model.mesh.getElementTypes(dim):
            _, _, _, nnod, _, nprim = gmsh.model.mesh.getElementProperties(et)
            tags, mind = _min_det(gmsh, et)
            bad = tags[mind <= 0]
            if len(bad) == 0:
                continue
            bad_any = True
            for e in bad:
                _, enodes, _, _ = gmsh.model.mesh.getElement(int(e))
                vx = [np.asarray(gmsh.model.mesh.getNode(int(n))[0]) for n in enodes[:nprim]]
                pairs = [(i, j) for i in range(nprim) for j in range(i + 1, nprim)]
                mids = np.array([0.5 * (vx[i] + vx[j]) for i, j in pairs])
                xs = np.array([gmsh.model.mesh.getNode(int(n))[0] for n in enodes[nprim:nnod]])
                # each edge node belongs to one distinct edge: optimal assignment
                rows, cols = linear_sum_assignment(
                    np.linalg.norm(xs[:, None, :] - mids[None, :, :], axis=2))
                for a, b in zip(rows, cols, strict=True):
                    # halve the curving displacement (the least geometric change that works)
                    new = mids[b] + keep * (xs[a] - mids[b])
                    gmsh.model.mesh.setNode(int(enodes[nprim + a]), list(new), [])
                fixed.add(int(e))
        if not bad_any:
            return len(fixed)
    raise ParameterError("mesh sizes: the curved mesh has inverted elements that straightening "
                         "cannot fix; use smaller mesh sizes (--h or [mesh])")


def _groups(gmsh, dim: int, names: Mapping[str, list[int]]) -> None:
    for name, tags in names.items():
        if tags:
            gmsh.model.addPhysicalGroup(dim, sorted(set(tags)), name=name)


def build_section(params: Mapping[str, Any], out_msh: str | Path, h: float | None = None,
                  order: int = 2, wheelset: bool = False, verbose: bool = False) -> dict[str, Any]:
    """Mesh the meridional section (x = r, y = axial, metres) and write MSH 4.1.

    Parameters
    ----------
    params
        validated parameters (:func:`load_wheel`).
    out_msh
        destination ``.msh`` (written atomically).
    h
        bulk element size override (m); all sizes scale by ``h / mesh.size_m``.
    order
        element order (2: curved P2 triangles).
    wheelset
        the free wheelset (two wheels and the axle) instead of one wheel.

    Returns
    -------
    dict
        ``area_m2`` (wheel section; wheel 1 for a wheelset), ``centroid_r_m``,
        ``volume_m3`` (Pappus), ``axle_area_m2``/``axle_volume_m3`` (wheelset),
        ``n_nodes``, ``n_elements``, ``flat_faces``, ``contact_r_m``,
        ``contact_y_m``.
    """
    scale = 1.0 if h is None else h / params["mesh.size_m"]
    with gmsh_session(verbose, "wheel_section") as gmsh:
        surfaces, curves, contact = _add_section_surfaces(
            gmsh, params, wheelset, lambda r, y: (r, y, 0.0))
        sfx = "_1" if wheelset else ""
        info = _area_info(gmsh, surfaces["wheel" + sfx])
        if wheelset:
            ax = _area_info(gmsh, surfaces["axle"])
            info["axle_area_m2"] = ax["area_m2"]
            info["axle_volume_m3"] = ax["volume_m3"]
        _groups(gmsh, 2, {k: [v] for k, v in surfaces.items()})
        _groups(gmsh, 1, curves)
        gmsh.model.addPhysicalGroup(0, [contact], name="contact")
        tread = [t for k in ("tread", "flange", "tread_2", "flange_2") for t in curves.get(k, [])]
        web = [t for k in ("web_face_field", "web_face_flange", "web_face_field_2",
                           "web_face_flange_2") for t in curves.get(k, [])]
        axle = None
        if wheelset:
            axle = ([surfaces["wheel_1"], surfaces["wheel_2"]], [surfaces["axle"]],
                    curves["hub_bore"] + curves["hub_bore_2"])
        set_mesh_sizes(params, 2, scale, tread, web, contact, axle=axle)
        gmsh.option.setNumber("Mesh.Algorithm", 6)
        info.update(_mesh_and_write(gmsh, 2, order, out_msh))
    rc, yc = contact_point(params)
    info.update(flat_faces=flat_faces(params), contact_r_m=rc, contact_y_m=yc)
    return info


def _area_info(gmsh, surf: int) -> dict[str, float]:
    a = gmsh.model.occ.getMass(2, surf)
    rbar = gmsh.model.occ.getCenterOfMass(2, surf)[0]
    return {"area_m2": a, "centroid_r_m": rbar, "volume_m3": 2 * math.pi * rbar * a}


def add_wheel_solid(params: Mapping[str, Any]) -> dict[str, Any]:
    """Build the free wheel solid in the CURRENT gmsh model (OCC), synchronized, unmeshed.

    The section is placed at θ = 0 (X1 = 0, X2 = y, X3 = r) and revolved by
    2π about the X2 axis. See the module docstring for the returned names.
    """
    occ = gmsh.model.occ
    em = _Emitter(gmsh, lambda r, y: (0.0, y, r))
    segs = wheel_outline(params)
    tags = [em.curve(s) for s in segs]
    loop = occ.addCurveLoop(tags)
    surf = occ.addPlaneSurface([loop])
    em.drop_construction_points(segs)
    out = occ.revolve([(2, surf)], 0, 0, 0, 0, 1, 0, 2 * math.pi)
    vol = [t for d, t in out if d == 3]
    lateral = [t for d, t in out[2:] if d == 2]
    if len(vol) != 1 or len(lateral) != len(segs):
        raise RuntimeError("unexpected OCC revolve result")
    occ.remove([(2, out[0][1])])  # the seam copy of the section is not part of the solid
    occ.synchronize()
    surfaces: dict[str, list[int]] = {}
    for seg, t in zip(segs, lateral, strict=True):
        surfaces.setdefault(seg.name, []).append(t)
    rc, yc = contact_point(params)
    contact = _find_point(gmsh, (0.0, yc, rc))
    circle = _find_circle(gmsh, yc, rc)
    return {"volume": vol[0], "surfaces": surfaces, "curves": {"contact_circle": [circle]},
            "points": {"contact": contact}, "flat_faces": flat_faces(params)}


def _find_point(gmsh, xyz, tol=1e-7) -> int:
    for _, t in gmsh.model.getEntities(0):
        if np.allclose(gmsh.model.getValue(0, t, []), xyz, atol=tol):
            return t
    raise RuntimeError(f"no geometric point at {xyz}")


def _find_circle(gmsh, y, r, tol=1e-7) -> int:
    for _, t in gmsh.model.getEntities(1):
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(1, t)
        if abs(y0 - y) < tol and abs(y1 - y) < tol and abs(z1 - r) < 1e-5 and abs(z0 + r) < 1e-5:
            return t
    raise RuntimeError(f"no circle at y = {y}, r = {r}")


def name_surfaces(params: Mapping[str, Any], dim_tags, tol: float = 1e-5) -> dict[str, list[int]]:
    """Name 3D boundary surfaces by the wheel-section curve they lie on.

    For each surface (dim 2) a point inside it is mapped to the section
    (r = sqrt(X1² + X3²), y = X2) and compared with the outline; the surface
    takes the name of the segment within ``tol`` (m). Surfaces off the wheel
    boundary (e.g. a patch's free faces) are returned under ``None``.
    """
    segs = [(seg.name, sample_segment(seg)) for seg in wheel_outline(params)]
    out: dict[str, list[int]] = {}
    for d, t in dim_tags:
        if d != 2:
            continue
        votes: dict[str | None, int] = {}
        x = np.array(_inside_points(gmsh, t)).reshape(-1, 3)
        ry = np.column_stack([np.hypot(x[:, 0], x[:, 2]), x[:, 1]])
        # each point takes the first segment at the least distance below tol
        dist = np.column_stack([_dist_to_polyline(ry, pts) for _, pts in segs] or
                               [np.full(len(ry), np.inf)])
        near = np.argmin(dist, axis=1)
        for i, k in enumerate(near):
            best = segs[k][0] if dist[i, k] < tol else None
            votes[best] = votes.get(best, 0) + 1
        name = max(votes, key=votes.get) if votes else None
        out.setdefault(name, []).append(t)
    return out


def _inside_points(gmsh, tag: int, n: int = 7) -> list[np.ndarray]:
    """Return points of surface ``tag`` (parametric grid points inside its trimmed domain)."""
    lo, hi = gmsh.model.getParametrizationBounds(2, tag)
    pts = []
    for fu in (np.arange(n) + 0.5) / n:
        for fv in (np.arange(n) + 0.5) / n:
            uv = [lo[0] + fu * (hi[0] - lo[0]), lo[1] + fv * (hi[1] - lo[1])]
            if gmsh.model.isInside(2, tag, uv, parametric=True):
                pts.append(np.asarray(gmsh.model.getValue(2, tag, uv)))
    return pts


def _dist_to_polyline(q: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Distance (m) of each point q (m, 2) to the polyline through pts (p, 2)."""
    a, b = pts[:-1], pts[1:]
    ab = b - a
    qa = q[:, None, :] - a[None]  # (m, p − 1, 2)
    t = np.clip(np.einsum("mij,ij->mi", qa, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-30),
                0, 1)
    return np.min(np.linalg.norm(qa - t[..., None] * ab, axis=2), axis=1)


def build_solid(params: Mapping[str, Any], out_msh: str | Path, h: float | None = None,
                order: int = 2, verbose: bool = False, similar: bool = False) -> dict[str, Any]:
    """Mesh the free 3D wheel (P2 tetrahedra when ``order=2``) and write MSH 4.1.

    ``h`` overrides the bulk size ``mesh.solid_size_m`` (all 3D sizes scale);
    ``similar``: a member of a geometrically similar refinement family
    (:func:`set_mesh_sizes`; identical to the production mesh at h = solid_size_m
    when the flange cap does not bind there).
    Returns ``volume_m3`` (OCC, exact geometry), ``n_nodes``, ``n_elements``.
    """
    scale = 1.0 if h is None else h / params["mesh.solid_size_m"]
    with gmsh_session(verbose, "wheel_solid") as gmsh:
        w = add_wheel_solid(params)
        vol = gmsh.model.occ.getMass(3, w["volume"])
        gmsh.model.addPhysicalGroup(3, [w["volume"]], name="wheel")
        _groups(gmsh, 2, w["surfaces"])
        _groups(gmsh, 1, w["curves"])
        gmsh.model.addPhysicalGroup(0, [w["points"]["contact"]], name="contact")
        s = w["surfaces"]
        set_mesh_sizes(params, 3, scale, s["tread"] + s["flange"],
                       s["web_face_field"] + s["web_face_flange"], w["points"]["contact"],
                       similar=similar)
        info = {"volume_m3": vol}
        info.update(_mesh_and_write(gmsh, 3, order, out_msh))
    return info
