"""UIC60 (60E1) rail section: parametric outline and gmsh mesh with named regions.

Geometry card
-------------
Section coordinates (m): ``y`` lateral (positive toward the field side, the
contract's direction 2), ``z`` vertical, **upward**, from the underside of the
foot (``z = 0``) to the top of the crown (``z = height``). (The contract's
direction 3 is downward; the track stage changes the sign where needed.)

The outline is a polygon, symmetric about ``y = 0``, whose corners are rounded
by tangent circular fillets (radius per corner), and whose top is the R300
crown: starting at the bottom centre and running counter-clockwise

    foot underside -> foot tip (edge thickness) -> foot top (slope) ->
    web face (vertical, y = t_w/2) -> head underside (slope 1:4) ->
    head side (1:20) -> gauge corner (R13) -> crown (R300) -> mirror.

Dimensions come from ``geometry/rail_uic60.toml`` (EN 13674-1, 60E1; three
shape parameters calibrated, see that file). The section is cut by two
horizontal lines through the tangent points where the fillets meet the
straight web, giving the physical groups ``head``, ``web`` and ``foot``
(paper Fig 1), which are the contract between this file and
``pipeline/track/section.py`` / ``pipeline/track/rail_model.py``.

Functions
---------
``load(path)``         validated parameters (one-line ``ParameterError``).
``outline(p)``         the fillet outline: segments and the region cut heights.
``polygon(o, n)``      the outline sampled as a closed polygon (n points per arc).
``build_mesh(p)``      gmsh triangle mesh: points (n, 2) m, triangles (m, 3),
                       region index per triangle and the region names.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path

import gmsh
import numpy as np

from pipeline.core.errors import ParameterError
from pipeline.core.params import Spec
from pipeline.core.params import load as _load

PROFILE = Path(__file__).resolve().parent / "rail_uic60.toml"
REGIONS = ("head", "web", "foot")

SCHEMA = {
    "height_m": Spec("m", 0.05, 0.4, "rail height, EN 13674-1 dimension A"),
    "web_thickness_m": Spec("m", 0.003, 0.06, "web thickness, dimension D"),
    "head.width_m": Spec("m", 0.02, 0.2, "head width, dimension C"),
    "head.depth_at_web_m": Spec("m", 0.01, 0.2, "crown to the head-web intersection"),
    "head.underside_slope": Spec("-", 0.0, 1.0, "slope of the head underside (rise/run)"),
    "head.side_slope": Spec("-", 0.0, 0.5, "inward slope of the head side per unit rise"),
    "head.crown_radius_m": Spec("m", 0.05, 10.0, "crown radius"),
    "head.gauge_corner_radius_m": Spec("m", 0.0, 0.05, "gauge corner radius"),
    "head.lower_corner_radius_m": Spec("m", 0.0, 0.02, "lower head corner radius"),
    "head.web_fillet_radius_m": Spec("m", 0.0, 0.1, "head-web fillet radius"),
    "foot.width_m": Spec("m", 0.03, 0.4, "foot width, dimension B"),
    "foot.edge_thickness_m": Spec("m", 0.002, 0.05, "thickness of the foot tip"),
    "foot.top_slope": Spec("-", 0.0, 1.0, "slope of the foot top surface (rise/run)"),
    "foot.web_fillet_radius_m": Spec("m", 0.0, 0.1, "foot-web fillet radius"),
    "foot.edge_radius_m": Spec("m", 0.0, 0.01, "radius of the foot tip edges"),
    "mesh.size_m": Spec("m", 2e-4, 0.02, "target triangle size"),
}


def load(path: str | Path = PROFILE) -> dict:
    """Read and validate a rail profile file; check that it closes (see :func:`outline`)."""
    p = _load(path, SCHEMA)
    outline(p, source=str(path))
    return p


@dataclass(frozen=True)
class Outline:
    """Fillet outline of the section.

    ``segments`` is a closed chain of ``("line", P, Q)`` and
    ``("arc", P, C, Q)`` (start, centre, end; each arc shorter than π), points
    as (y, z) in m. ``z_head`` and ``z_foot`` are the region cut heights (m).
    """

    segments: list
    z_head: float
    z_foot: float


def _corners(p: dict, source: str) -> tuple[list, list, list]:
    """Half-outline corners (y >= 0), their fillet radii and the parameter each one checks."""
    H = p["height_m"]
    tw = p["web_thickness_m"] / 2
    bf = p["foot.width_m"] / 2
    bh = p["head.width_m"] / 2
    tf = p["foot.edge_thickness_m"]
    if not tw < bh < bf:
        raise ParameterError(f"{source}: need web_thickness_m < head.width_m < foot.width_m "
                             f"(got {2 * tw}, {2 * bh}, {2 * bf} m)")
    z_wf = tf + p["foot.top_slope"] * (bf - tw)          # foot top meets the web face
    z_wh = H - p["head.depth_at_web_m"]                  # head underside meets the web face
    z_hc = z_wh + p["head.underside_slope"] * (bh - tw)  # lower head corner
    if not z_wf < z_wh:
        raise ParameterError(f"{source}: head.depth_at_web_m = {p['head.depth_at_web_m']} m leaves "
                             "no web above the foot (foot.top_slope too steep or head too deep)")
    if not z_hc < H:
        raise ParameterError(f"{source}: head.underside_slope = {p['head.underside_slope']} "
                             "puts the lower head corner above the crown")
    # head side: y = bh - s (z - z_hc), up to the crown z = H - R + sqrt(R^2 - y^2)
    R, s = p["head.crown_radius_m"], p["head.side_slope"]
    zs = np.linspace(z_hc, H, 200001)
    ys = bh - s * (zs - z_hc)
    gap = zs - (H - R + np.sqrt(np.maximum(R**2 - ys**2, 0.0)))
    k = int(np.argmin(np.abs(gap)))
    if abs(gap[k]) > 1e-6 or ys[k] <= 0:
        raise ParameterError(f"{source}: head.side_slope = {s} and head.crown_radius_m = {R} m: "
                             "the head side does not meet the crown")
    y_top, z_top = ys[k], zs[k]
    # crown: points on the R arc between the gauge corner and the centre line
    # (the first one far enough from the corner for the gauge-corner fillet to fit)
    y_first = y_top - 2.5 * p["head.gauge_corner_radius_m"]
    if y_first <= 0:
        raise ParameterError(f"{source}: head.gauge_corner_radius_m = "
                             f"{p['head.gauge_corner_radius_m']} m is too large for the head")
    crown = [(y, H - R + np.sqrt(R**2 - y**2)) for y in np.linspace(y_first, 0.0, 7)[:-1]]
    corners = [(bf, 0.0), (bf, tf), (tw, z_wf), (tw, z_wh), (bh, z_hc), (y_top, z_top)] + crown
    radii = [p["foot.edge_radius_m"], p["foot.edge_radius_m"], p["foot.web_fillet_radius_m"],
             p["head.web_fillet_radius_m"], p["head.lower_corner_radius_m"],
             p["head.gauge_corner_radius_m"]] + [0.0] * len(crown)
    names = ["foot.edge_radius_m", "foot.edge_radius_m", "foot.web_fillet_radius_m",
             "head.web_fillet_radius_m", "head.lower_corner_radius_m",
             "head.gauge_corner_radius_m"] + ["head.crown_radius_m"] * len(crown)
    return corners, radii, names


def outline(p: dict, source: str = "rail profile") -> Outline:
    """Build the fillet outline; raise ``ParameterError`` if it does not close.

    A fillet of radius r at a corner of opening angle φ needs the tangent
    length d = r / tan(φ/2) on each side; the two tangent lengths on one edge
    must fit in it.
    """
    half, radii, names = _corners(p, source)
    pts = [(0.0, 0.0)] + half + [(0.0, p["height_m"])] + [(-y, z) for y, z in half[::-1]]
    rad = [0.0] + radii + [0.0] + radii[::-1]
    who = ["-"] + names + ["-"] + names[::-1]
    P = np.array(pts, dtype=float)
    n = len(P)
    fil = []  # per corner: (T_in, C, T_out) or None
    dist = np.zeros(n)
    for i in range(n):
        V, A, B = P[i], P[i - 1], P[(i + 1) % n]
        if rad[i] <= 0:
            fil.append(None)
            continue
        u1, u2 = (A - V) / np.linalg.norm(A - V), (B - V) / np.linalg.norm(B - V)
        phi = np.arccos(np.clip(u1 @ u2, -1.0, 1.0))
        d = rad[i] / np.tan(phi / 2)
        dist[i] = d
        bis = (u1 + u2) / np.linalg.norm(u1 + u2)
        fil.append((V + u1 * d, V + bis * rad[i] / np.sin(phi / 2), V + u2 * d))
    for i in range(n):
        j = (i + 1) % n
        if dist[i] + dist[j] > np.linalg.norm(P[j] - P[i]) * (1 + 1e-9):
            bad = who[i] if rad[i] >= rad[j] else who[j]
            a_, b_ = tuple(np.round(P[i], 4).tolist()), tuple(np.round(P[j], 4).tolist())
            raise ParameterError(f"{source}: {bad} is too large: the fillets do not fit on the "
                                 f"edge from {a_} to {b_} m")
    seg = []
    for i in range(n):
        j = (i + 1) % n
        start = P[i] if fil[i] is None else fil[i][2]
        end = P[j] if fil[j] is None else fil[j][0]
        if fil[i] is not None:
            seg.append(("arc", fil[i][0], fil[i][1], fil[i][2]))
        if np.linalg.norm(end - start) > 1e-12:
            seg.append(("line", start, end))
    # region cuts: the tangent points of the fillets on the right web face
    i_wf, i_wh = 3, 4  # indices of the web-foot and web-head corners in pts
    z_foot = fil[i_wf][2][1] if fil[i_wf] is not None else P[i_wf][1]
    z_head = fil[i_wh][0][1] if fil[i_wh] is not None else P[i_wh][1]
    return Outline(segments=seg, z_head=float(z_head), z_foot=float(z_foot))


def polygon(o: Outline, n_arc: int = 64) -> np.ndarray:
    """Sample the outline as a closed polygon (counter-clockwise), (k, 2) in m."""
    out = []
    for s in o.segments:
        if s[0] == "line":
            out.append(s[1])
        else:
            _, P, C, Q = s
            a1 = np.arctan2(P[1] - C[1], P[0] - C[0])
            a2 = np.arctan2(Q[1] - C[1], Q[0] - C[0])
            da = (a2 - a1 + np.pi) % (2 * np.pi) - np.pi
            r = np.linalg.norm(P - C)
            for t in np.linspace(0.0, 1.0, n_arc, endpoint=False):
                out.append(C + r * np.array([np.cos(a1 + da * t), np.sin(a1 + da * t)]))
    return np.array(out)


@contextlib.contextmanager
def _gmsh():
    gmsh.initialize(readConfigFiles=False)
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        yield gmsh
    finally:
        gmsh.finalize()


def build_mesh(p: dict, size_m: float | None = None):
    """Mesh the section with gmsh (linear triangles).

    Returns
    -------
    points : (n, 2) node coordinates (y, z) in m
    triangles : (m, 3) node indices, counter-clockwise
    region : (m,) index into ``REGIONS`` (head, web, foot)
    outline : the :class:`Outline`
    """
    o = outline(p)
    h = float(size_m if size_m is not None else p["mesh.size_m"])
    with _gmsh() as gmsh:
        occ = gmsh.model.occ
        gmsh.model.add("rail")
        tag = {}

        def pt(xy):
            key = (round(float(xy[0]), 12), round(float(xy[1]), 12))
            if key not in tag:
                tag[key] = occ.addPoint(key[0], key[1], 0.0)
            return tag[key]

        curves = []
        for s in o.segments:
            if s[0] == "line":
                curves.append(occ.addLine(pt(s[1]), pt(s[2])))
            else:
                curves.append(occ.addCircleArc(pt(s[1]), pt(s[2]), pt(s[3])))
        surf = occ.addPlaneSurface([occ.addCurveLoop(curves)])
        wide = p["foot.width_m"]
        cuts = [occ.addLine(occ.addPoint(-wide, z, 0), occ.addPoint(wide, z, 0))
                for z in (o.z_foot, o.z_head)]
        occ.fragment([(2, surf)], [(1, c) for c in cuts])
        occ.synchronize()
        groups = {name: [] for name in REGIONS}
        for dim, s in gmsh.model.getEntities(2):
            zc = gmsh.model.occ.getCenterOfMass(dim, s)[1]
            name = "head" if zc > o.z_head else "foot" if zc < o.z_foot else "web"
            groups[name].append(s)
        for k, name in enumerate(REGIONS):
            if len(groups[name]) != 1:
                raise ParameterError(f"rail profile: region {name!r} is not one surface")
            gmsh.model.addPhysicalGroup(2, groups[name], k + 1, name=name)
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.MeshSizeMin", h / 4)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 12)
        gmsh.option.setNumber("Mesh.Algorithm", 6)
        gmsh.model.mesh.generate(2)
        ntag, xyz, _ = gmsh.model.mesh.getNodes()
        index = {int(t): i for i, t in enumerate(ntag)}
        points = xyz.reshape(-1, 3)[:, :2]
        tris, region = [], []
        for k, name in enumerate(REGIONS):
            for s in groups[name]:
                types, _, nodes = gmsh.model.mesh.getElements(2, s)
                for et, nd in zip(types, nodes, strict=True):
                    if et != 2:
                        continue
                    t = np.array([index[int(v)] for v in nd]).reshape(-1, 3)
                    tris.append(t)
                    region.append(np.full(len(t), k))
    t = np.vstack(tris)
    region = np.concatenate(region)
    # orient counter-clockwise
    a = points[t[:, 1]] - points[t[:, 0]]
    b = points[t[:, 2]] - points[t[:, 0]]
    cw = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] < 0
    t[cw] = t[cw][:, [0, 2, 1]]
    used = np.unique(t)
    remap = -np.ones(len(points), dtype=int)
    remap[used] = np.arange(len(used))
    return points[used], remap[t], region, o


def mesh_polygon(poly: np.ndarray, size_m: float):
    """Mesh any simple closed polygon (k, 2) in m with gmsh; return (points, triangles).

    Used to verify the section integrals on shapes with closed forms.
    """
    poly = np.asarray(poly, dtype=float)
    with _gmsh() as gmsh:
        occ = gmsh.model.occ
        gmsh.model.add("polygon")
        tags = [occ.addPoint(y, z, 0.0) for y, z in poly]
        lines = [occ.addLine(tags[i], tags[(i + 1) % len(tags)]) for i in range(len(tags))]
        occ.addPlaneSurface([occ.addCurveLoop(lines)])
        occ.synchronize()
        gmsh.option.setNumber("Mesh.MeshSizeMax", size_m)
        gmsh.option.setNumber("Mesh.MeshSizeMin", size_m / 4)
        gmsh.model.mesh.generate(2)
        ntag, xyz, _ = gmsh.model.mesh.getNodes()
        index = {int(t): i for i, t in enumerate(ntag)}
        _, _, nodes = gmsh.model.mesh.getElements(2)
        t = np.array([index[int(v)] for v in nodes[0]]).reshape(-1, 3)
    points = xyz.reshape(-1, 3)[:, :2]
    used = np.unique(t)
    remap = -np.ones(len(points), dtype=int)
    remap[used] = np.arange(len(used))
    return points[used], remap[t]
