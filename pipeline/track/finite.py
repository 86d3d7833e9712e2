"""Finite track with absorbing ends: the independent check of the periodic solver.

Card
----
A finite rail of ``model.core_bays`` bays (rail loss factor ``rail.loss_factor``)
plus ``model.absorbing_bays`` at each end whose loss factor grows quadratically
to ``model.absorbing_loss_factor``, rail seats at x = (j + ½) L_s; one banded
complex symmetric matrix per frequency, D(ω) = K(1 + iη) − ω²M + Σ k_s(ω) S,
solved by LAPACK ``gbsv``. It agrees with the infinite periodic track
(``pipeline.track.periodic``) where the decay along the rail exceeds a few dB/m;
with the undamped rail some waves decay by less than 0.02 dB/m near the
pinned-pinned frequencies, so a finite track needs hundreds of bays: that is why
the periodic solution is the production method and this one the check (tests,
and the finite-vs-periodic timing of ``python -m pipeline track bench``).

Decay rate along the rail: the EN 15461 estimator (:func:`decay_rate`).

Inputs: the model parts of ``pipeline.track.rail_model``, the track parameters.
Outputs: receptances (m/N) and responses along the rail; no files.
"""

from __future__ import annotations

import numpy as np

from pipeline.core.progress import Progress
from pipeline.track.assembly import Chain, assemble
from pipeline.track.beam import Beam
from pipeline.track.rail_model import (
    LateralRail,
    lateral_parts,
    single_beam_parts,
    support_stiffness,
)


def _mesh(p: dict):
    Ls = p["sleeper_spacing_m"]
    ne = p["model.elements_per_bay"]
    nb = p["model.core_bays"] + 2 * p["model.absorbing_bays"]
    x = np.linspace(0.0, nb * Ls, nb * ne + 1)
    supports = (np.arange(nb) * ne + ne // 2).astype(int)
    # loss factor per element: rail material plus the absorbing ramp
    xm = 0.5 * (x[1:] + x[:-1])
    La = p["model.absorbing_bays"] * Ls
    depth = np.maximum(La - xm, 0) + np.maximum(xm - (nb * Ls - La), 0)
    eta = p["rail.loss_factor"] + (p["model.absorbing_loss_factor"] * (depth / La) ** 2
                                   if La > 0 else 0.0 * xm)
    return x, supports, eta


def vertical_model(beam: Beam, p: dict, kf: complex = 0.0, supported: bool = True) -> Chain:
    """Finite vertical rail: one Timoshenko beam (w, ψ per node) on discrete supports.

    ``kf`` adds a continuous Winkler foundation (N/m²) — used by the verification.
    """
    x, supports, eta = _mesh(p)
    ndof, elem, node, pat = single_beam_parts(beam, kf)
    return assemble(x, eta, ndof, elem, node, supports if supported else [],
                    pat if supported else {})


def lateral_model(r: LateralRail, p: dict) -> Chain:
    """Finite lateral rail: head and foot (u, β, θ each) joined by the web, on discrete supports."""
    x, supports, eta = _mesh(p)
    ndof, elem, node, pat = lateral_parts(r)
    return assemble(x, eta, ndof, elem, node, supports, pat)


def load_nodes(p: dict, x: np.ndarray) -> dict:
    """Node indices of the loads: mid-span, above a sleeper, the contact position."""
    ne = p["model.elements_per_bay"]
    nb = p["model.core_bays"] + 2 * p["model.absorbing_bays"]
    centre = (nb // 2) * ne            # an inter-sleeper mid-point (seats at (j+½)L_s)
    return {"midspan": centre, "sleeper": centre + ne // 2,
            "contact": centre + int(round((p["contact.position_in_bay"] - 0.5) * ne))}


def responses(chain: Chain, p: dict, omegas: np.ndarray, g: np.ndarray, kinds: tuple,
              label: str = "track") -> tuple[dict, np.ndarray]:
    """Point receptances (m/N) at the load nodes and |u| along the rail for the mid-span load.

    ``g`` (ndof,) maps the node unknowns to the contact-point displacement (and the
    contact force to generalized nodal forces, by reciprocity).
    """
    nodes = load_nodes(p, chain.x)
    names = list(nodes)
    n = len(chain.x) * chain.ndof
    rhs = np.zeros((n, len(names)), dtype=complex)
    for j, name in enumerate(names):
        rhs[nodes[name] * chain.ndof: (nodes[name] + 1) * chain.ndof, j] = g
    H = {name: np.empty(len(omegas), complex) for name in names}
    along = np.empty((len(omegas), len(chain.x)), dtype=complex)
    with Progress(label, len(omegas)) as prog:
        for i, w in enumerate(omegas):
            ks = support_stiffness(p, w)
            u = chain.solve(w, {k: ks[k] for k in kinds}, rhs)
            for j, name in enumerate(names):
                i0 = nodes[name] * chain.ndof
                H[name][i] = g @ u[i0: i0 + chain.ndof, j]
            along[i] = u[:, 0].reshape(-1, chain.ndof) @ g
            prog.update()
    return H, along


def decay_rate(along: np.ndarray, x: np.ndarray, i0: int, x_end: float) -> np.ndarray:
    """Decay rate (dB/m) from the response along the rail, EN 15461 estimator.

    Δ = 10 log10(e) / Σ_n |u(x_n)/u(x_0)|² Δx_n over x_0 ≤ x_n ≤ x_end (one side);
    for a single wave e^{−βx} this is 20 log10(e) β.
    """
    sel = (x >= x[i0]) & (x <= x_end)
    xs = x[sel]
    r2 = np.abs(along[:, sel] / along[:, [i0]]) ** 2
    dx = np.gradient(xs)
    return 10 * np.log10(np.e) / (r2 * dx).sum(axis=1)
