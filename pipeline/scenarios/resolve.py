"""Shunt scenarios resolved against the piezo results: circuits (R, L) and added damping.

Card
----
* Per circuit (R_j, L_j) from the piezo stage's shunt design in
  ``results/piezo/summary.json``: ``R_opt_R_<m>_<n>_ohm`` for an R shunt (paper
  eq 13), ``R_opt_RL_<m>_<n>_ohm`` and ``L_opt_RL_<m>_<n>_H`` for an RL shunt
  (paper eq 14-15; eq 14 read as R = r_opt/(C_p^S ω_n^E), L = 1/(C_p^S (δ_opt
  ω_n^E)²), its printed form being dimensionally wrong), times the detuning
  factors. ``open`` is R = ∞, L = 0; ``short`` is R = 0, L = 0. These feed the
  fully coupled model (``pipeline.scenarios.coupled``).
* The scenario's circuit count must be the piezo model's number of patch circuits
  (``n_circuits`` of the summary, the circuits of ``coupling.npz``), and its
  circuit angles (eq 1 of ``pipeline.scenarios.schema``) the model's.
* "The paper's method" (§4.2): the shunts are replaced by an added modal damping
  ratio per mode, added to eq 1's ζ of the matching axial mode (m, n) of the bare
  wheel. It is computed here for *this* scenario's circuits, for (2,0), (3,0) and
  every group's target, the way the piezo stage computes Table 8: the lateral
  receptance H(ω) at the contact of the reduced piezo-wheel model
  (``pipeline.piezo.shunt.reduced_receptance``: short-circuit modes, Θ, the
  capacitance matrix, eq 1 damping, the circuit admittances Y = 1/(R + jωL)) over
  ±15 % of the mode, and ζ_added = 1/(2 max|H/H_static|) − ζ_eq1 with
  H_static = φ_c²/Ω² of the mode's twin seen at the contact. This equivalent
  damping is used because eq 17's half-power bandwidth is ill-defined for the
  two-peaked optimal RL response. Eq 1's η is read as a damping ratio ζ, as the
  piezo stage applies it. So any scenario file (and a detuned one) gets its own
  added damping, and a scenario's chain does not wait for the other scenarios.
  Without ``coupling.npz`` the damping falls back to the summary's
  ``zeta_added_case<k>_<m>_<n>`` (the paper's Table 8 analogue).

Inputs: a :class:`pipeline.scenarios.schema.Scenario`, the piezo summary and
coupling arrays. Output: :class:`Resolved` (written by
``pipeline.scenarios.write_resolved``).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pipeline.core.errors import ParameterError, ResultError
from pipeline.modal.damping import damping_ratios
from pipeline.piezo.shunt import reduced_receptance
from pipeline.scenarios.schema import Scenario

#: half width of the band around a mode searched for the peak receptance (relative)
DAMPING_BAND = 0.15
#: frequencies of that band
DAMPING_POINTS = 3001


@dataclass
class Resolved:
    """A scenario resolved against the piezo stage's shunt design.

    ``R_ohm[j]``, ``L_H[j]``: circuit j's series resistance and inductance
    (R = inf: open; R = 0 and L = 0: short). ``zeta_added``: the paper's method,
    added modal damping ratio per axial mode (m, n).
    """

    scenario: Scenario
    R_ohm: np.ndarray
    L_H: np.ndarray
    zeta_added: dict[tuple[int, int], float] = field(default_factory=dict)
    zeta_added_raw: dict[tuple[int, int], float] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """Flat JSON form (inf written as the string "inf")."""
        return {
            "scenario": self.scenario.name,
            "paper_case": self.scenario.paper_case,
            "patches": self.scenario.patches,
            "R_ohm": [("inf" if math.isinf(r) else float(r)) for r in self.R_ohm],
            "L_H": [float(v) for v in self.L_H],
            "circuit_theta_rad": self.scenario.circuit_angles_rad().tolist(),
            **{f"zeta_added_{m}_{n}": z for (m, n), z in sorted(self.zeta_added.items())},
            **{f"zeta_added_raw_{m}_{n}": z for (m, n), z in sorted(self.zeta_added_raw.items())},
        }


def _design(piezo: dict[str, Any], key: str, source: str, mode: tuple[int, int]) -> float:
    if key not in piezo:
        raise ParameterError(f"{source}: no shunt design for mode {mode} ({key!r} missing from "
                             "results/piezo/summary.json): unknown mode")
    v = float(piezo[key])
    if not (math.isfinite(v) and v > 0):
        raise ResultError(f"results/piezo/summary.json: {key} = {v} must be positive")
    return v


def paper_method_damping(coupling: dict[str, np.ndarray], R_ohm: np.ndarray, L_H: np.ndarray,
                         mode: tuple[int, int], n_freq: int = DAMPING_POINTS,
                         band: float = DAMPING_BAND) -> float:
    """Return the added damping ratio of axial mode ``mode`` by these circuits (module card)."""
    f = np.asarray(coupling["f_short_hz"], float)
    fam = np.asarray(coupling["family"]).astype(str)
    phi = np.asarray(coupling["phi_contact"], float)[:, 0]
    m, n = mode
    cand = np.flatnonzero((np.asarray(coupling["m_nd"]) == m) & (np.asarray(coupling["n_nc"]) == n)
                          & (fam == "axial"))
    if not cand.size:
        raise ResultError(f"results/piezo/coupling.npz: no axial mode ({m},{n})")
    j = int(cand[np.argmax(np.abs(phi[cand]))])          # the twin seen at the contact
    lam = (2 * np.pi * f) ** 2
    zeta = damping_ratios(coupling["n_nc"], fam)  # eq 1, as the piezo stage applies it
    om = np.sqrt(lam)
    C = np.asarray(coupling["CS_matrix_F"] if "CS_matrix_F" in coupling
                   else np.diag(coupling["CS_F"]), float)
    R = np.asarray(R_ohm, float)
    L = np.asarray(L_H, float)

    def Y(w):
        with np.errstate(divide="ignore"):
            return np.where(np.isinf(R), 0.0, 1.0 / (R + 1j * w * L))

    # band centred on the pair's mean frequency, as the piezo stage does for Table 8
    twins = cand[np.abs(f[cand] - f[j]) <= 0.02 * f[j]]
    fc = float(np.mean(f[twins]))
    w = 2 * np.pi * np.linspace((1 - band) * fc, (1 + band) * fc, n_freq)
    H = reduced_receptance(w, lam, np.asarray(coupling["Theta"], float), C, Y, phi, phi,
                           lambda wk: 2j * zeta * om * wk)
    H_static = phi[j] ** 2 / lam[j]
    return float(1.0 / (2.0 * np.max(np.abs(H / H_static))) - zeta[j])


def _circuits(sc: Scenario, piezo: dict[str, Any] | None) -> tuple[np.ndarray, np.ndarray]:
    """Series R (Ω, inf = open) and L (H) of every circuit of the scenario."""
    R = np.full(sc.n_circuits, np.inf)
    L = np.zeros(sc.n_circuits)
    for g in sc.groups:
        idx = list(g.circuits)
        if g.shunt == "open":
            continue
        if g.shunt == "short":
            R[idx], L[idx] = 0.0, 0.0
            continue
        m, n = g.mode
        if g.shunt == "R":
            r = g.R_ohm if g.R_ohm is not None else _design(piezo, f"R_opt_R_{m}_{n}_ohm",
                                                            sc.source, g.mode)
            R[idx], L[idx] = r * g.detune_R, 0.0
        else:
            r = g.R_ohm if g.R_ohm is not None else _design(piezo, f"R_opt_RL_{m}_{n}_ohm",
                                                            sc.source, g.mode)
            ind = g.L_H if g.L_H is not None else _design(piezo, f"L_opt_RL_{m}_{n}_H",
                                                          sc.source, g.mode)
            R[idx], L[idx] = r * g.detune_R, ind * g.detune_L
    return R, L


def check_circuits(sc: Scenario, piezo: dict[str, Any] | None,
                   coupling: dict[str, np.ndarray] | None) -> None:
    """Refuse a scenario whose circuits are not the piezo model's (count, then angles, eq 1)."""
    if not sc.patches:
        return
    counts = []
    if piezo is not None and "n_circuits" in piezo:
        counts.append((int(piezo["n_circuits"]), "results/piezo/summary.json n_circuits"))
    if coupling is not None and "CS_F" in coupling:
        counts.append((int(np.asarray(coupling["CS_F"]).shape[0]),
                       "results/piezo/coupling.npz CS_F"))
    for n, where in counts:
        if n != sc.n_circuits:
            raise ParameterError(f"{sc.source}: n_circuits = {sc.n_circuits}, but the piezo "
                                 f"model has {n} patch circuits ({where})")
    if coupling is not None and "circuit_theta_rad" in coupling:
        th_p = np.asarray(coupling["circuit_theta_rad"], float)
        th_s = sc.circuit_angles_rad()
        if th_p.shape != th_s.shape or np.max(np.abs(np.angle(np.exp(1j * (th_p - th_s))))) > 1e-6:
            raise ParameterError(f"{sc.source}: circuit angles (theta0_rad = {sc.theta0_rad}, "
                                 f"{sc.n_circuits} circuits) differ from the piezo model's "
                                 "(results/piezo/coupling.npz circuit_theta_rad)")


def resolve(sc: Scenario, piezo: dict[str, Any] | None,
            coupling: dict[str, np.ndarray] | None = None) -> Resolved:
    """Per-circuit (R, L) and the paper's added damping per mode.

    ``piezo``: the contents of ``results/piezo/summary.json`` (may be ``None``
    only for a scenario without shunts); ``coupling``: the arrays of
    ``results/piezo/coupling.npz``, for this scenario's own added damping.
    """
    zeta: dict[tuple[int, int], float] = {}
    raw: dict[tuple[int, int], float] = {}
    shunted = any(g.shunt in ("R", "RL") for g in sc.groups)
    if shunted and piezo is None:
        raise ResultError(f"{sc.source}: needs results/piezo/summary.json (build it with "
                          "`make results/piezo/summary.json`)")
    check_circuits(sc, piezo, coupling)
    R, L = _circuits(sc, piezo)
    if shunted and coupling is not None:
        targets = [g.mode for g in sc.groups if g.mode is not None]
        have = set(zip(np.asarray(coupling["m_nd"]).tolist(), np.asarray(coupling["n_nc"]).tolist(),
                       strict=True))
        # the paper's two squealing modes where the piezo model has them, and every target
        modes = [md for md in ((2, 0), (3, 0)) if md in have]
        for mode in dict.fromkeys(modes + targets):
            zeta[mode] = paper_method_damping(coupling, R, L, mode)
        # a passive shunt cannot remove damping: a negative value is the artefact of the
        # static normalisation (the shunt also shifts the frequency); kept as *_raw
        raw.update(zeta)
        zeta = {k: max(v, 0.0) for k, v in zeta.items()}
    elif shunted and sc.paper_case > 0:
        prefix = f"zeta_added_case{sc.paper_case}_"
        for key, v in piezo.items():
            if key.startswith(prefix):
                m, n = (int(s) for s in key[len(prefix):].split("_"))
                zeta[(m, n)] = float(v)
        if not zeta:
            raise ResultError(f"results/piezo/summary.json: no {prefix}<m>_<n> keys for {sc.name}")
    return Resolved(sc, R, L, zeta, raw)


def added_zeta_vector(res: Resolved, m_nd: np.ndarray, n_nc: np.ndarray,
                      family: np.ndarray) -> np.ndarray:
    """Return the added damping ratio per mode of a modes.npz model (the paper's method).

    Each (m, n) in ``res.zeta_added`` is added to every axial mode with that label
    (the stored cos partner; contracts.py). A label absent from the modal model is
    an error: the damping would silently go nowhere.
    """
    out = np.zeros(len(m_nd))
    axial = np.asarray(family).astype(str) == "axial"
    for (m, n), z in res.zeta_added.items():
        hit = axial & (np.asarray(m_nd) == m) & (np.asarray(n_nc) == n)
        if not hit.any():
            raise ResultError(f"{res.scenario.name}: mode ({m},{n}) has added damping but is not "
                              "in the modal model")
        out[hit] += z
    return out


ZETA_KEY = re.compile(r"^zeta_added_(\d+)_(\d+)$")


def zeta_added_from(resolved: dict[str, Any]) -> dict[tuple[int, int], float]:
    """Return the ``zeta_added_<m>_<n>`` entries of a resolved scenario as {(m, n): ζ}."""
    out = {}
    for key, v in resolved.items():
        mt = ZETA_KEY.match(str(key))
        if mt:
            out[(int(mt.group(1)), int(mt.group(2)))] = float(v)
    return out
