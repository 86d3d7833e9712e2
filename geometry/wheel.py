"""Parametric UIC 920 mm freight wheel(set): validated parameters and the section outline.

Geometry card
-------------
The wheel is a solid of revolution. Its meridional section lives in the plane
(r, y): ``r`` the radius from the axle axis (m), ``y`` the axial coordinate (m),
``y = 0`` in the plane of the nominal rolling circle (radius r0), ``+y`` toward
the field side, the flange on the ``-y`` side (frame of ``pipeline/core/contracts.py``).
The section outline, traversed once, is (names are the gmsh physical groups):

==================  ========================================================
``hub_bore``        r = bore/2, the axle wheel seat (interference fit taken
                    as a perfect bond in the wheelset)
``hub_face_field``  plane hub face y = hub.offset + hub.length/2
``hub_outer_field`` r = hub.outer/2, from the hub face to the web fillet
``web_face_field``  web surface (straight or curved mid-surface ± t/2, with
                    the fillets to hub and rim)
``rim_inner_field`` r = r0 − rim.depth, from the web fillet to the field face
``rim_face_field``  plane y = rim.width − flange.back_to_rolling_circle, flat
                    from the rim inner radius to the chamfer (patch seat)
``tread``           field chamfer, field slope, 1:40 cone through the contact
                    point (a geometric vertex, hence a mesh node), to the throat
``flange``          throat, flank (angle, thickness Sd at 10 mm), tip, back
                    rounding: an interpolating spline through S1002-like
                    points built from the flange parameters (an
                    approximation of EN 13715's S1002, not its tabulated
                    coordinates: only stiffness, mass and the contact
                    location matter for the modes)
``rim_face_flange`` plane flange back y = −flange.back_to_rolling_circle, flat
                    from the rim inner radius to the back rounding
``rim_inner_flange``, ``web_face_flange``, ``hub_outer_flange``,
``hub_face_flange``  the same on the flange side
==================  ========================================================

Point ``contact``: (r_c, y_c) = (r0 − conicity·x_c, x_c) on the tread (Table 1,
x_c = 13.4 mm). Volume by Pappus' second theorem: V = 2π r̄ A, r̄ the
centroid radius of the section area A; mass m = ρ V with ρ of
``wheel_steel`` (paper Table 2).

Wheelset section (``wheelset=True``): surfaces ``wheel_1`` (the squealing
wheel, at y ≈ 0), ``wheel_2`` (its mirror image in the plane y_m midway
between the flange backs, back-to-back distance 1.360 m: y_m = −d_fb − b2b/2),
``axle``; the second wheel's curves carry the suffix ``_2``; the axle's free
boundary is ``axle_surface``; its curves on r = 0 are ``axis``. The axle is a
stepped solid of revolution: journal (simplified cylinder, optional), wheel
seat = hub bore, body between the hubs. All three share nodes on the bores.

3D solid (geometry.wheel_mesh.build_solid): the section placed in the plane X1 = 0 of the
global frame (X1 longitudinal, X2 = y axial, X3 = r cos θ downward) and
revolved by 2π about the X2 axis (OCC), so a section point (r, y) at angle θ
is at X = (r sin θ, y, r cos θ). Surface groups carry the curve names above;
volume ``wheel``; point ``contact`` at θ = 0 (the bottom, X = (0, x_c, r_c));
curve ``contact_circle`` (the circle r = r_c, y = x_c).

The gmsh builders of these sections and of the 3D solid are in
geometry.wheel_mesh.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from pipeline.core.errors import ParameterError
from pipeline.core.params import Spec, load

GEOMETRY = Path(__file__).resolve().parent / "wheel.toml"

#: Parameter schema (dotted keys = TOML tables). Ranges are what a 920 mm-class
#: freight wheel can have; anything outside is a typo or a unit error.
SCHEMA: dict[str, Spec] = {
    # tread
    "tread.rolling_radius_m": Spec("m", 0.30, 0.60, "rolling radius r0 [UIC 510-2]"),
    "tread.conicity": Spec("-", 0.0, 0.10, "tread cone slope [EN 13715: 1/40]"),
    "tread.cone_field_end_m": Spec("m", 0.005, 0.060, "field-side end of the cone (y)"),
    "tread.field_slope": Spec("-", 0.0, 0.5, "radius drop per axial length beyond the cone"),
    "tread.field_chamfer_m": Spec("m", 0.0, 0.010, "45 deg chamfer at the field edge"),
    "tread.cone_flange_end_m": Spec("m", 0.005, 0.040, "distance from y = 0 to the throat"),
    # flange
    "flange.back_to_rolling_circle_m": Spec("m", 0.050, 0.090, "flange back to r0 [EN 13715]"),
    "flange.height_m": Spec("m", 0.020, 0.036, "flange height Sh [EN 15313: <= 0.036]"),
    "flange.thickness_m": Spec("m", 0.020, 0.0345, "flange thickness Sd [EN 15313]"),
    "flange.thickness_ref_height_m": Spec("m", 0.005, 0.015, "height of the Sd measurement"),
    "flange.flank_angle_deg": Spec("deg", 50.0, 85.0, "flank angle to the axis [S1002: 70]"),
    "flange.tip_from_back_m": Spec("m", 0.005, 0.030, "flange tip from the back"),
    "flange.back_round_height_m": Spec("m", 0.002, 0.025, "back rounding below the tip"),
    # rim
    "rim.width_m": Spec("m", 0.100, 0.160, "rim width [EN 13262: 0.135]"),
    "rim.depth_m": Spec("m", 0.030, 0.120, "rolling radius minus rim inner radius"),
    "rim.patch_width_field_m": Spec("m", 0.0, 0.100, "flat width needed, field [Table 6]"),
    "rim.patch_width_flange_m": Spec("m", 0.0, 0.100, "flat width needed, flange [Table 6]"),
    # web
    "web.shape": Spec("-", doc="'straight' or 'curved'", kind=str),
    "web.thickness_rim_m": Spec("m", 0.008, 0.060, "axial web thickness at the rim"),
    "web.thickness_hub_m": Spec("m", 0.008, 0.080, "axial web thickness at the hub"),
    "web.rim_position_m": Spec("m", -0.065, 0.065, "y of the web mid-surface at the rim"),
    "web.offset_m": Spec("m", -0.150, 0.150, "web mid-surface y at the hub minus at the rim"),
    "web.sagitta_m": Spec("m", -0.080, 0.080, "axial bulge of a curved web at mid-span"),
    "web.fillet_radius_m": Spec("m", 0.0, 0.060, "web fillet radius (0: sharp)"),
    # hub
    "hub.bore_diameter_m": Spec("m", 0.10, 0.30, "hub bore = axle wheel-seat diameter [EN 13103]"),
    "hub.outer_diameter_m": Spec("m", 0.12, 0.50, "hub outer diameter"),
    "hub.length_m": Spec("m", 0.08, 0.30, "hub length"),
    "hub.offset_m": Spec("m", -0.15, 0.15, "y of the hub mid-plane"),
    # contact
    "contact.x_c_m": Spec("m", -0.030, 0.060, "contact position [Table 1]"),
    # mesh
    "mesh.size_m": Spec("m", 5e-4, 0.08, "2D bulk element size"),
    "mesh.size_tread_m": Spec("m", 2e-4, 0.08, "2D size at the tread"),
    "mesh.size_web_m": Spec("m", 2e-4, 0.08, "2D element size in the web"),
    "mesh.solid_size_m": Spec("m", 1e-3, 0.15, "3D bulk element size"),
    "mesh.solid_size_tread_m": Spec("m", 5e-4, 0.15, "3D size at the tread"),
    "mesh.solid_size_web_m": Spec("m", 5e-4, 0.15, "3D element size in the web"),
    "mesh.size_axle_m": Spec("m", 5e-4, 0.15, "2D element size in the axle (wheelset only)",
                             required=False, default=None),
    "mesh.curvature_n": Spec("-", 0, 100, "elements per 2π of arc on curved boundaries (0: off)",
                             kind=int, required=False, default=8),
    # wheelset
    "wheelset.back_to_back_m": Spec("m", 1.30, 1.45, "back-to-back [EN 15313]"),
    "wheelset.axle_body_diameter_m": Spec("m", 0.08, 0.30, "axle body diameter [EN 13103]"),
    "wheelset.axle_journal_diameter_m": Spec("m", 0.05, 0.30, "journal diameter [EN 13103]"),
    "wheelset.axle_journal_length_m": Spec("m", 0.0, 0.50, "journal length (0: none)"),
}

WHEEL_CURVES = (
    "hub_bore", "hub_face_field", "hub_outer_field", "web_face_field", "rim_inner_field",
    "rim_face_field", "tread", "flange", "rim_face_flange", "rim_inner_flange",
    "web_face_flange", "hub_outer_flange", "hub_face_flange",
)
#: The names the brief requires in every model (the others are extra, documented above).
REQUIRED_CURVES = (
    "tread", "flange", "rim_face_field", "rim_face_flange", "web_face_field",
    "web_face_flange", "hub_face_field", "hub_face_flange", "hub_bore",
)

_MIN_WALL_M = 0.005  # thinnest ligament accepted between two faces (m)


# ----------------------------------------------------------------- parameters
def load_wheel(path: str | Path = GEOMETRY) -> dict[str, Any]:
    """Read and validate a wheel parameter file; return flat dotted parameters.

    Raises
    ------
    ParameterError
        one line naming the first missing, unknown, mistyped, out-of-range or
        geometrically impossible parameter.
    """
    p = load(path, SCHEMA)
    check_wheel(p, str(path))
    return p


def check_wheel(p: Mapping[str, Any], source: str = "wheel") -> None:
    """Cross-check validated parameters for a buildable, consistent section."""

    def fail(key: str, msg: str) -> None:
        raise ParameterError(f"{source}: {key} = {p[key]}: {msg}")

    if p["web.shape"] not in ("straight", "curved"):
        fail("web.shape", "must be 'straight' or 'curved'")
    if p["web.shape"] == "straight" and p["web.sagitta_m"] != 0.0:
        fail("web.sagitta_m", "must be 0 for a straight web (set web.shape = 'curved')")
    g = _derived(p)
    # flange
    if not g.y_back + 0.002 < g.y_tip < g.y_flank_top - 0.002:
        fail("flange.tip_from_back_m", f"the flange tip must lie between the flange back "
             f"(y = {g.y_back:.4f} m) and the flank (y = {g.y_flank_top:.4f} m)")
    if g.y_flank_ref > g.y_throat - 0.003:
        fail("tread.cone_flange_end_m", f"the throat (y = {g.y_throat:.4f} m) must be >= 3 mm "
             f"on the tread side of the flank at Sd height (y = {g.y_flank_ref:.4f} m); "
             "check flange.thickness_m")
    if p["flange.back_round_height_m"] >= p["flange.height_m"] - 0.002:
        fail("flange.back_round_height_m", "must be smaller than flange.height_m")
    # tread
    if g.y_field_edge - p["tread.field_chamfer_m"] <= p["tread.cone_field_end_m"] + 0.002:
        fail("tread.cone_field_end_m", f"the cone must end before the field chamfer "
             f"(y < {g.y_field_edge - p['tread.field_chamfer_m'] - 0.002:.4f} m)")
    xc = p["contact.x_c_m"]
    if not -p["tread.cone_flange_end_m"] + 0.001 < xc < p["tread.cone_field_end_m"] - 0.001:
        fail("contact.x_c_m", "the contact point must lie on the tread cone, between "
             f"y = {-p['tread.cone_flange_end_m']} m and y = {p['tread.cone_field_end_m']} m")
    # rim and flat faces
    if g.r_rim_in <= g.r_hub_out + 0.02:
        fail("rim.depth_m", f"the rim inner radius {g.r_rim_in:.4f} m must exceed the hub outer "
             f"radius {g.r_hub_out:.4f} m by at least 0.02 m (room for the web)")
    if g.flat_field < p["rim.patch_width_field_m"]:
        fail("rim.depth_m", f"the flat field-side rim face is {g.flat_field:.4f} m wide, less than "
             f"rim.patch_width_field_m = {p['rim.patch_width_field_m']} m")
    if g.flat_flange < p["rim.patch_width_flange_m"]:
        fail("rim.depth_m", f"the flat flange-side rim face is {g.flat_flange:.4f} m wide, < "
             f"rim.patch_width_flange_m = {p['rim.patch_width_flange_m']} m")
    # hub
    if g.r_bore >= g.r_hub_out - _MIN_WALL_M:
        fail("hub.bore_diameter_m", f"the bore must be smaller than the hub outer diameter "
             f"{p['hub.outer_diameter_m']} m by at least {2 * _MIN_WALL_M} m")
    # web inside rim and hub, with room for the fillets
    for side, sgn in (("field", 1.0), ("flange", -1.0)):
        y_rim = g.y_web_rim + sgn * g.t_rim / 2
        y_hub = g.y_web_hub + sgn * g.t_hub / 2
        if not g.y_back + _MIN_WALL_M < y_rim < g.y_field_face - _MIN_WALL_M:
            fail("web.rim_position_m", f"the web's {side} face meets the rim at y = {y_rim:.4f} m, "
                 f"outside the rim [{g.y_back:.4f}, {g.y_field_face:.4f}] m")
        if not g.y_hub0 + _MIN_WALL_M < y_hub < g.y_hub1 - _MIN_WALL_M:
            fail("web.offset_m", f"the web's {side} face meets the hub at y = {y_hub:.4f} m, "
                 f"outside the hub [{g.y_hub0:.4f}, {g.y_hub1:.4f}] m")
    if g.y_web_hub - g.t_hub / 2 >= g.y_web_hub + g.t_hub / 2:
        fail("web.thickness_hub_m", "must be positive")
    try:
        outline = wheel_outline(p, g)
    except _FilletError as exc:
        fail("web.fillet_radius_m", str(exc))
    for seg in outline:
        if seg.kind == "spline":
            pts = np.asarray(seg.points)
            if np.any(np.linalg.norm(np.diff(pts, axis=0), axis=1) < 1e-6):
                fail("web.sagitta_m", f"degenerate {seg.name} curve")
    span = g.r_rim_in - g.r_hub_out
    if p["web.shape"] == "curved" and abs(p["web.sagitta_m"]) > 0.5 * span:
        fail("web.sagitta_m", "bulge larger than half the web's radial span")
    # wheelset
    if p["wheelset.axle_body_diameter_m"] > p["hub.bore_diameter_m"]:
        fail("wheelset.axle_body_diameter_m", "must not exceed hub.bore_diameter_m")
    if p["wheelset.axle_journal_diameter_m"] > p["hub.bore_diameter_m"]:
        fail("wheelset.axle_journal_diameter_m", "must not exceed hub.bore_diameter_m")
    y_mid = mirror_plane_y(p)
    if g.y_hub0 <= y_mid + 0.05:
        fail("wheelset.back_to_back_m", "the hubs overlap or leave < 0.1 m of axle body")


def mirror_plane_y(p: Mapping[str, Any]) -> float:
    """Y of the wheelset's symmetry plane (m): midway between the two flange backs."""
    return -p["flange.back_to_rolling_circle_m"] - p["wheelset.back_to_back_m"] / 2


@dataclass(frozen=True)
class _Derived:
    r0: float
    y_back: float
    y_field_face: float
    y_field_edge: float
    r_rim_in: float
    r_bore: float
    r_hub_out: float
    y_hub0: float
    y_hub1: float
    y_web_rim: float
    y_web_hub: float
    t_rim: float
    t_hub: float
    y_throat: float
    y_flank_ref: float
    y_flank_top: float
    y_tip: float
    r_back_top: float
    r_field_top: float
    flat_field: float
    flat_flange: float


def _tread_r(p: Mapping[str, Any], y: float) -> float:
    """Tread radius r(y) (m) on the cone and the field slope (piecewise linear)."""
    r0, c = p["tread.rolling_radius_m"], p["tread.conicity"]
    ye = p["tread.cone_field_end_m"]
    if y <= ye:
        return r0 - c * y
    return r0 - c * ye - p["tread.field_slope"] * (y - ye)


def _derived(p: Mapping[str, Any]) -> _Derived:
    r0 = p["tread.rolling_radius_m"]
    y_back = -p["flange.back_to_rolling_circle_m"]
    y_field_face = y_back + p["rim.width_m"]
    ch = p["tread.field_chamfer_m"]
    # flank line: through (y_back + Sd, r0 + h_ref), dr/d(-y) = tan(alpha)
    ta = math.tan(math.radians(p["flange.flank_angle_deg"]))
    h_ref, hf = p["flange.thickness_ref_height_m"], p["flange.height_m"]
    y_flank_ref = y_back + p["flange.thickness_m"]
    h_top = hf - 0.25 * (hf - h_ref)
    y_flank_top = y_flank_ref - (h_top - h_ref) / ta
    r_field_top = _tread_r(p, y_field_face - ch) - ch  # bottom of the chamfer on the field face
    r_rim_in = r0 - p["rim.depth_m"]
    r_back_top = r0 + hf - p["flange.back_round_height_m"]
    return _Derived(
        r0=r0, y_back=y_back, y_field_face=y_field_face, y_field_edge=y_field_face,
        r_rim_in=r_rim_in, r_bore=p["hub.bore_diameter_m"] / 2,
        r_hub_out=p["hub.outer_diameter_m"] / 2,
        y_hub0=p["hub.offset_m"] - p["hub.length_m"] / 2,
        y_hub1=p["hub.offset_m"] + p["hub.length_m"] / 2,
        y_web_rim=p["web.rim_position_m"], y_web_hub=p["web.rim_position_m"] + p["web.offset_m"],
        t_rim=p["web.thickness_rim_m"], t_hub=p["web.thickness_hub_m"],
        y_throat=-p["tread.cone_flange_end_m"], y_flank_ref=y_flank_ref, y_flank_top=y_flank_top,
        y_tip=y_back + p["flange.tip_from_back_m"], r_back_top=r_back_top,
        r_field_top=r_field_top, flat_field=r_field_top - r_rim_in,
        flat_flange=r_back_top - r_rim_in,
    )


# ------------------------------------------------------------------- outline
@dataclass(frozen=True)
class Segment:
    """One curve of the section outline: points are (r, y) in metres.

    ``kind`` is ``line`` (2 points), ``spline`` (interpolating, >= 3 points)
    or ``arc`` (3 points: start, centre, end).
    """

    name: str
    kind: str
    points: tuple[tuple[float, float], ...]


class _FilletError(ValueError):
    pass


def _web_face(g: _Derived, p: Mapping[str, Any], sgn: float, s: np.ndarray) -> np.ndarray:
    """Points (r, y) of a web face at parameters s in [0, 1] (0 hub, 1 rim); sgn +1 field."""
    r = g.r_hub_out + (g.r_rim_in - g.r_hub_out) * s
    y_mid = g.y_web_hub + (g.y_web_rim - g.y_web_hub) * s + 4 * p["web.sagitta_m"] * s * (1 - s)
    t = g.t_hub + (g.t_rim - g.t_hub) * s
    return np.column_stack([r, y_mid + sgn * t / 2])


def _fillet(corner, d, r_line, sgn_air_y, rho, r_air_sign):
    """Fillet of radius rho between a web face (tangent d at corner) and the line r = r_line.

    ``r_air_sign`` is -1 at the rim (air below the rim inner surface), +1 at the
    hub; ``sgn_air_y`` the side of the web face where the air is (+1 field).
    Returns (tangent point on web, centre, tangent point on the line).
    """
    d = d / np.linalg.norm(d)
    n = np.array([-d[1], d[0]])
    if n[1] * sgn_air_y < 0:
        n = -n
    # centre C = P + a d + rho n with C_r = r_line + r_air_sign * rho
    a = (r_air_sign * rho - rho * n[0]) / d[0]
    tw = corner + a * d
    c = tw + rho * n
    tl = np.array([r_line, c[1]])
    return tw, c, tl


def wheel_outline(p: Mapping[str, Any], g: _Derived | None = None) -> list[Segment]:
    """Return the closed section outline of the wheel near y = 0, in order."""
    g = g or _derived(p)
    rho = p["web.fillet_radius_m"]
    segs: list[Segment] = []

    def add(name, kind, *pts):
        segs.append(Segment(name, kind, tuple((float(a), float(b)) for a, b in pts)))

    s = np.linspace(0.0, 1.0, 9)
    faces = {}
    for side, sgn in (("field", 1.0), ("flange", -1.0)):
        pts = _web_face(g, p, sgn, s)
        hub_pt, rim_pt = pts[0], pts[-1]
        if rho > 0:
            d_hub = pts[1] - pts[0]
            d_rim = pts[-1] - pts[-2]
            tw_h, c_h, tl_h = _fillet(hub_pt, d_hub, g.r_hub_out, sgn, rho, +1.0)
            tw_r, c_r, tl_r = _fillet(rim_pt, d_rim, g.r_rim_in, sgn, rho, -1.0)
            span = np.linalg.norm(rim_pt - hub_pt)
            a_h = np.linalg.norm(tw_h - hub_pt) / span
            a_r = np.linalg.norm(tw_r - rim_pt) / span
            if a_h + a_r > 0.8:
                raise _FilletError("fillets longer than the web")
            y_hub_lim = g.y_hub1 if sgn > 0 else g.y_hub0
            y_rim_lim = g.y_field_face if sgn > 0 else g.y_back
            if sgn * (y_hub_lim - tl_h[1]) < 0.002:
                raise _FilletError(f"the {side} hub fillet runs past the hub face")
            if sgn * (y_rim_lim - tl_r[1]) < 0.002:
                raise _FilletError(f"the {side} rim fillet runs past the rim face")
            inner = _web_face(g, p, sgn, np.linspace(a_h, 1 - a_r, 9)[1:-1]) \
                if p["web.shape"] == "curved" else np.empty((0, 2))
            face = np.vstack([tw_h, inner, tw_r])
            faces[side] = (tl_h, c_h, face, c_r, tl_r)
        else:
            face = pts if p["web.shape"] == "curved" else pts[[0, -1]]
            faces[side] = (hub_pt, None, face, None, rim_pt)

    def web(side, reverse):
        tl_h, c_h, face, c_r, tl_r = faces[side]
        name = f"web_face_{side}"
        items = []
        if c_h is not None:
            items.append(("arc", (tl_h, c_h, face[0])))
        kind = "spline" if len(face) > 2 else "line"
        items.append((kind, tuple(face)))
        if c_r is not None:
            items.append(("arc", (face[-1], c_r, tl_r)))
        if reverse:
            items = [(k, tuple(reversed(pt))) for k, pt in reversed(items)]
        for k, pt in items:
            add(name, k, *pt)
        return (tl_r if not reverse else tl_h)

    rb, rh, rr = g.r_bore, g.r_hub_out, g.r_rim_in
    add("hub_bore", "line", (rb, g.y_hub0), (rb, g.y_hub1))
    add("hub_face_field", "line", (rb, g.y_hub1), (rh, g.y_hub1))
    add("hub_outer_field", "line", (rh, g.y_hub1), tuple(faces["field"][0]))
    end = web("field", reverse=False)
    add("rim_inner_field", "line", tuple(end), (rr, g.y_field_face))
    add("rim_face_field", "line", (rr, g.y_field_face), (g.r_field_top, g.y_field_face))
    # tread: chamfer, field slope, cone through the contact point to the throat
    ch = p["tread.field_chamfer_m"]
    y_ch = g.y_field_face - ch
    if ch > 0:
        add("tread", "line", (g.r_field_top, g.y_field_face), (_tread_r(p, y_ch), y_ch))
    ye = p["tread.cone_field_end_m"]
    xc = p["contact.x_c_m"]
    add("tread", "line", (_tread_r(p, y_ch), y_ch), (_tread_r(p, ye), ye))
    add("tread", "line", (_tread_r(p, ye), ye), (_tread_r(p, xc), xc))
    add("tread", "line", (_tread_r(p, xc), xc), (_tread_r(p, g.y_throat), g.y_throat))
    add("flange", "spline", *_flange_points(p, g))
    add("rim_face_flange", "line", (g.r_back_top, g.y_back), (rr, g.y_back))
    start = faces["flange"][4]
    add("rim_inner_flange", "line", (rr, g.y_back), tuple(start))
    web("flange", reverse=True)
    add("hub_outer_flange", "line", tuple(faces["flange"][0]), (rh, g.y_hub0))
    add("hub_face_flange", "line", (rh, g.y_hub0), (rb, g.y_hub0))
    return segs


def _flange_points(p: Mapping[str, Any], g: _Derived) -> list[tuple[float, float]]:
    """S1002-like flange points (r, y) from the throat to the top of the flat back.

    Throat (end of the 1:40 cone), a concave throat point, the flank line at
    the Sd reference height and at 3/4 of the way to the tip, the tip apex at
    r0 + Sh, a point of the back rounding (quarter ellipse), and the top of the
    flat flange back. An approximation of EN 13715 S1002 built from its
    defining dimensions (Sh, Sd, flank angle), not its tabulated points.
    """
    r0, c = g.r0, p["tread.conicity"]
    hf, h_ref = p["flange.height_m"], p["flange.thickness_ref_height_m"]
    ta = math.tan(math.radians(p["flange.flank_angle_deg"]))
    y_a, r_a = g.y_throat, r0 - c * g.y_throat
    h_a = r_a - r0
    # concave throat: 40 % of the way in y, 20 % of the rise
    y_t = y_a + 0.4 * (g.y_flank_ref - y_a)
    r_t = r_a + 0.2 * (r0 + h_ref - r_a)
    h_top = hf - 0.25 * (hf - h_ref)
    brh = p["flange.back_round_height_m"]
    ay = g.y_tip - g.y_back
    q = math.radians(45.0)
    pts = [
        (r_a, y_a),
        (r_t, y_t),
        (r0 + h_ref, g.y_flank_ref),
        (r0 + h_top, g.y_flank_top),
        (r0 + hf, g.y_tip),
        (r0 + hf - brh + brh * math.sin(q), g.y_tip - ay * math.cos(q)),
        (g.r_back_top, g.y_back),
    ]
    del h_a, ta
    return pts


def flat_faces(p: Mapping[str, Any]) -> dict[str, tuple[float, float, float]]:
    """Flat (plane, axial-normal) rim faces: name -> (r_lo, r_hi, y) in metres."""
    g = _derived(p)
    return {"rim_face_field": (g.r_rim_in, g.r_field_top, g.y_field_face),
            "rim_face_flange": (g.r_rim_in, g.r_back_top, g.y_back)}


def contact_point(p: Mapping[str, Any]) -> tuple[float, float]:
    """Contact point (r_c, y_c) on the tread (m): y_c = x_c (Table 1), r_c on the cone."""
    xc = p["contact.x_c_m"]
    return _tread_r(p, xc), xc


def section_outlines(p: Mapping[str, Any], wheelset: bool = False) -> dict[str, list[Segment]]:
    """Return closed outlines by surface name (``wheel`` or ``wheel_1``, ``wheel_2``, ``axle``).

    The axle outline reuses the bore segments of both wheels (shared curves).
    """
    w = wheel_outline(p)
    if not wheelset:
        return {"wheel": w}
    ym = mirror_plane_y(p)
    w2 = [Segment(s.name + "_2", s.kind, tuple((r, 2 * ym - y) for r, y in s.points))
          for s in reversed(w)]
    w2 = [Segment(s.name, s.kind, tuple(reversed(s.points))) for s in w2]
    g = _derived(p)
    rb = g.r_bore
    rj = p["wheelset.axle_journal_diameter_m"] / 2
    rbody = p["wheelset.axle_body_diameter_m"] / 2
    lj = p["wheelset.axle_journal_length_m"]
    y1h0, y1h1 = g.y_hub0, g.y_hub1           # wheel 1 hub (y increasing)
    y2h0, y2h1 = 2 * ym - g.y_hub0, 2 * ym - g.y_hub1  # wheel 2 hub: y2h1 < y2h0
    ax: list[Segment] = []

    def add(name, kind, *pts):
        ax.append(Segment(name, kind, tuple(pts)))

    # traverse: axis (r = 0) from wheel 2's end to wheel 1's end, then back along the surface
    y_end1 = y1h1 + lj
    y_end2 = y2h1 - lj
    add("axis", "line", (0.0, y_end2), (0.0, y_end1))
    if lj > 0:
        add("axle_surface", "line", (0.0, y_end1), (rj, y_end1))
        add("axle_surface", "line", (rj, y_end1), (rj, y1h1))
        if rj < rb:
            add("axle_surface", "line", (rj, y1h1), (rb, y1h1))
    else:
        add("axle_surface", "line", (0.0, y1h1), (rb, y1h1))
    add("hub_bore", "line", (rb, y1h1), (rb, y1h0))
    if rbody < rb:
        add("axle_surface", "line", (rb, y1h0), (rbody, y1h0))
    add("axle_surface", "line", (rbody, y1h0), (rbody, y2h0))
    if rbody < rb:
        add("axle_surface", "line", (rbody, y2h0), (rb, y2h0))
    add("hub_bore_2", "line", (rb, y2h0), (rb, y2h1))
    if lj > 0:
        if rj < rb:
            add("axle_surface", "line", (rb, y2h1), (rj, y2h1))
        add("axle_surface", "line", (rj, y2h1), (rj, y_end2))
        add("axle_surface", "line", (rj, y_end2), (0.0, y_end2))
    else:
        add("axle_surface", "line", (rb, y2h1), (0.0, y2h1))
    return {"wheel_1": w, "wheel_2": w2, "axle": ax}


def sample_segment(seg: Segment, n: int = 400) -> np.ndarray:
    """Return (n, 2) points (r, y) along an outline segment (m); a line keeps its two ends."""
    pts = np.asarray(seg.points)
    if seg.kind == "arc":
        a, c, b = pts
        t0 = math.atan2(*(a - c)[::-1])
        t1 = math.atan2(*(b - c)[::-1])
        dt = (t1 - t0 + math.pi) % (2 * math.pi) - math.pi
        th = t0 + dt * np.linspace(0, 1, n)
        rad = np.linalg.norm(a - c)
        return c + rad * np.column_stack([np.cos(th), np.sin(th)])
    if seg.kind == "spline":  # a dense polyline is close enough for classification
        s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        cs = CubicSpline(s, pts)
        return cs(np.linspace(0, s[-1], n))
    return pts
