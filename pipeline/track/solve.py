"""The track computation: section, three rail models, receptances, length study, fits.

Card
----
Rail section properties come from the FE section of ``geometry/rail.py``
(``pipeline.track.section``), the rail steel from ``params/materials.toml``
[rail_steel] (paper Table 3), the supports from ``params/track.toml`` (paper
Table 4; ``pipeline.track.schema``). The paper (§2.2, Figs 1-2, after its ref.
[36]) models the rail as Timoshenko beams for the head and the foot joined by the
web, on discrete pads, sleepers and ballast; the model here contains it, as a
finite element model along the rail solved in the frequency domain (e^{iωt}):

1. the section by FE, its head/web/foot regions, the beams of
   ``pipeline.track.rail_model`` (vertical beam, multiple-beam lateral rail, and
   the bending-only lateral rail);
2. the receptances of the infinite periodic track (``pipeline.track.periodic``)
   at mid-span, above a sleeper and at the contact position, and the decay
   rates, for the three models;
3. the length study: finite tracks of 65, 257 and 1025 bays with free ends
   against the infinite one (the change of the contact receptance in the
   fit-error band). The rail itself is undamped unless ``rail.loss_factor`` says
   otherwise (the paper gives no rail loss factor), so a finite track needs
   hundreds of bays; the periodic solution is the production method;
4. the passive state-space fits of the three contact receptances
   (``pipeline.track.fit``);
5. the pinned-pinned frequencies: of a simply supported 0.6 m span of the whole
   section (closed form) and the track model's (the frequency of the largest
   mid-span/sleeper receptance ratio near it).

Contact point (where the receptances are defined): the top of the railhead on the
rail's centre line (y = 0, z = rail height). Vertical: the beam's vertical
displacement per vertical force there. Lateral: the lateral displacement of that
point, u_h − (H − z_h) θ_h, per lateral force at that point (which also rolls the
head, with lever H − z_h). Lateral, bending only: the beam's lateral displacement
per lateral force at its axis. Point receptances H = u/F (m/N) do not depend on
the sign convention of the axis, so they hold for the contract's +2 (field side)
and +3 (down). Mobility Y = iωH (m/(N s)).

Verification (tests/test_track.py): a Timoshenko beam on a continuous Winkler
foundation against its closed form; pinned-pinned frequencies of a 0.6 m span
against the simply supported Timoshenko beam; decay rates along the rail (EN
15461) against the closed-form wavenumber; the periodic solver against the finite
track with absorbing ends; the bending-only rail with each seat split into n
seats of 1/n the stiffness, damping and sleeper mass at L_s/n tending to the
Winkler closed form; the rigid-section limit of the multiple-beam model (web,
torsion and rotational pad stiffened 1000×) against the bending-only rail; the
fit (stable, passive, C B = 0).

OpenBLAS runs single-threaded here: the work is many small dense solves.

Inputs: track parameters, rail profile, materials. Output: a dict of arrays,
scalars and wall/CPU times (:func:`compute`); files are written by
``pipeline.track.outputs``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from geometry import rail
from pipeline.core import materials
from pipeline.core.parallel import openblas_threads
from pipeline.core.progress import Progress
from pipeline.track import section
from pipeline.track.beam import pinned_pinned_frequency
from pipeline.track.fit import passive_fit
from pipeline.track.periodic import make_cell, periodic_responses
from pipeline.track.rail_model import (
    lateral_contact_vector,
    lateral_parts,
    rail_beams,
    section_beam,
    single_beam_parts,
)
from pipeline.track.schema import TRACK, load

#: doublings of the length study: finite tracks of 2^(k+1) + 1 bays
LENGTH_DOUBLINGS = (5, 7, 9)
#: the three fitted receptances: (model, pole-count parameter)
FITS = (("vert", "fit.n_poles_vertical"), ("lat", "fit.n_poles_lateral"),
        ("lat_bending", "fit.n_poles_lateral_bending"))


def section_properties(solid, profile_path: Path, size_m: float | None = None):
    """Profile parameters, mesh, whole-section and per-region FE properties of the rail."""
    prm = rail.load(profile_path)
    pts, tri, reg, outline = rail.build_mesh(prm, size_m)
    whole = section.properties(pts, tri, solid.nu).as_dict()
    regions = {name: section.properties(pts, tri[reg == k], solid.nu).as_dict()
               for k, name in enumerate(rail.REGIONS)}
    return prm, (pts, tri, reg, outline), whole, regions


def compute(track_path: Path = TRACK, profile_path: Path | None = None,
            materials_path: Path = materials.MATERIALS, p_override: dict | None = None) -> dict:
    """Run the whole track computation (no files written); return arrays, scalars and timings."""
    with openblas_threads(1):
        return _compute(track_path, profile_path, materials_path, p_override)


def _receptances(models: dict, p: dict, om: np.ndarray, pos: dict) -> dict:
    """Infinite-track receptances and decay rates of the three rail models."""
    out = {}
    with Progress("track response", len(models)) as prog:
        for d, (cell, g, kinds) in models.items():
            t0 = time.perf_counter()
            out[d] = periodic_responses(cell, p, om, g, kinds, pos)
            out[d + "_wall_s"] = time.perf_counter() - t0
            prog.update()
    return out


def _length_study(models: dict, resp: dict, p: dict, f: np.ndarray, om: np.ndarray,
                  pos: dict) -> dict:
    """Change (dB) of the contact receptance of finite free-ended tracks against the infinite."""
    band = (f >= p["fit.err_f_min_hz"]) & (f <= p["fit.err_f_max_hz"])
    length = {}
    for k in LENGTH_DOUBLINGS:
        bays = 2 ** (k + 1) + 1
        for d, name in (("vert", "vertical"), ("lat", "lateral")):
            cell, g, kinds = models[d]
            H = periodic_responses(cell, p, om, g, kinds, pos, doublings=k, decay_cells=0)[0]
            length[f"length_change_{name}_{bays}_bays_db"] = float(np.max(np.abs(
                20 * np.log10(np.abs(H["contact"][band] / resp[d][0]["contact"][band])))))
    length["semi_infinite_doublings"] = int(max(resp["vert"][2], resp["lat"][2]))
    return length


def _peak_ratio(f: np.ndarray, H: dict, f0: float) -> float:
    """Frequency of the largest mid-span/sleeper receptance ratio in 0.5-1.6 f0."""
    sel = (f > 0.5 * f0) & (f < 1.6 * f0)
    r = np.abs(H["midspan"][sel] / H["sleeper"][sel])
    return float(f[sel][np.argmax(r)])


def _compute(track_path, profile_path, materials_path, p_override) -> dict:
    p = load(track_path)
    if p_override:
        p.update(p_override)
    solid = materials.solid("rail_steel", materials_path)
    timings = {}
    c0 = time.process_time()
    t0 = time.perf_counter()
    prm, mesh, whole, regions = section_properties(solid, profile_path or rail.PROFILE)
    timings["section_wall_s"] = time.perf_counter() - t0

    vert, lat, extra = rail_beams(whole, regions, mesh[3], solid, prm["height_m"])
    lat_whole = section_beam(whole, solid, "lateral")   # the bending-only lateral rail
    f = np.geomspace(p["frequency.f_min_hz"], p["frequency.f_max_hz"], p["frequency.count"])
    om = 2 * np.pi * f
    ne = p["model.elements_per_bay"]
    pos = {"midspan": ne // 2, "sleeper": 0,
           "contact": int(round(p["contact.position_in_bay"] * ne))}
    gv = np.array([1.0, 0.0])
    t0 = time.perf_counter()
    # bending only: one beam on the lateral seats, force and displacement at its axis
    models = {"vert": (make_cell(single_beam_parts(vert), p), gv, ("vert",)),
              "lat": (make_cell(lateral_parts(lat), p), lateral_contact_vector(lat),
                      ("lat", "rot")),
              "lat_bending": (make_cell(single_beam_parts(lat_whole, seat="lat"), p), gv,
                              ("lat",))}
    resp = _receptances(models, p, om, pos)
    timings["response_wall_s"] = time.perf_counter() - t0
    timings["response_lateral_wall_s"] = resp["lat_wall_s"]
    timings["response_lateral_bending_wall_s"] = resp["lat_bending_wall_s"]
    c1 = time.process_time()

    length = _length_study(models, resp, p, f, om, pos)

    c2 = time.process_time()
    t0 = time.perf_counter()
    band = (f >= p["fit.err_f_min_hz"]) & (f <= p["fit.err_f_max_hz"])
    fits = {d: passive_fit(1j * om, resp[d][0]["contact"], p[key], p["fit.iterations"], band,
                           f[-1], d, key) for d, key in FITS}
    timings["fit_wall_s"] = time.perf_counter() - t0
    timings["track_total_wall_s"] = (timings["section_wall_s"] + timings["response_wall_s"]
                                     + timings["fit_wall_s"])
    # CPU time of the three timed parts (the length study between them excluded)
    timings["track_total_cpu_s"] = (c1 - c0) + (time.process_time() - c2)

    Ls = p["sleeper_spacing_m"]
    fpp_v = pinned_pinned_frequency(Ls, vert)
    fpp_l = pinned_pinned_frequency(Ls, lat_whole)
    (Hv, dec_v, _, least_v), (Hl, dec_l, _, least_l), (Hb, dec_b, _, least_b) = (
        resp[d] for d in ("vert", "lat", "lat_bending"))
    return dict(dofs={d: models[d][0].K.shape[0] for d in ("vert", "lat", "lat_bending")},
                length=length, p=p, prm=prm, mesh=mesh, whole=whole, regions=regions,
                extra=extra, vert=vert, lat=lat, lat_whole=lat_whole, f=f, Hv=Hv, Hl=Hl, Hb=Hb,
                dec_v=dec_v, dec_l=dec_l, dec_b=dec_b, fits=fits,
                least_v=least_v, least_l=least_l, least_b=least_b,
                fpp_lb_track=_peak_ratio(f, Hb, fpp_l),
                fpp_v=fpp_v, fpp_l=fpp_l, fpp_v_track=_peak_ratio(f, Hv, fpp_v),
                fpp_l_track=_peak_ratio(f, Hl, fpp_l), timings=timings, solid=solid)
