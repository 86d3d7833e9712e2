"""Track parameters: the schema of ``params/track.toml`` and its validation.

Card
----
What the track stage reads from its parameter file (paper Table 4 for the
supports, sleeper spacing L_s = 0.6 m of §3), each key with its unit, range and
source (:data:`SCHEMA`), and the checks that involve several keys
(:func:`load`): an even element count per bay (nodes at the rail seats and at
mid-span), the contact on a node, the fit-error band inside the frequency range,
even pole counts (conjugate pairs).

The bending-only lateral fit has its own pole count,
``fit.n_poles_lateral_bending`` (optional, default 32): its receptance is
smoother (fewer resonances) than the multiple-beam one, and a high order over-fits
it with spurious lightly damped poles far above the band, whose passivity then
changes from one order to the next; a moderate order fits it within the
error band and is passive over the frequency counts and contact positions tried.

Input: a TOML file. Output: a flat dict of validated values (one-line
``ParameterError`` naming the file and the key on bad input).
"""

from __future__ import annotations

from pathlib import Path

from pipeline.core import paths
from pipeline.core.errors import ParameterError
from pipeline.core.params import Spec
from pipeline.core.params import load as _load

TRACK = paths.ROOT / "params" / "track.toml"

SCHEMA = {
    "sleeper_spacing_m": Spec("m", 0.2, 2.0, "sleeper spacing L_s, paper §3"),
    "vertical.pad_stiffness_N_m": Spec("N/m", 1e5, 1e11, "vertical pad K_p, Table 4"),
    "vertical.pad_damping_N_s_m": Spec("N s/m", 0.0, 1e8, "vertical pad C_p, Table 4"),
    "vertical.sleeper_mass_kg": Spec("kg", 1.0, 5000.0, "sleeper mass M_s, Table 4"),
    "vertical.ballast_stiffness_N_m": Spec("N/m", 1e5, 1e11, "vertical ballast K_b, Table 4"),
    "vertical.ballast_damping_N_s_m": Spec("N s/m", 0.0, 1e8, "vertical ballast C_b, Table 4"),
    "lateral.pad_stiffness_N_m": Spec("N/m", 1e5, 1e11, "lateral pad K_p, Table 4"),
    "lateral.pad_damping_N_s_m": Spec("N s/m", 0.0, 1e8, "lateral pad C_p, Table 4"),
    "lateral.pad_rot_stiffness_N_m_rad": Spec("N m/rad", 1e2, 1e9, "rotational pad K_pr, Table 4"),
    "lateral.pad_rot_damping_N_m_s_rad": Spec("N m s/rad", 0.0, 1e6, "rotational pad C_pr"),
    "lateral.sleeper_mass_kg": Spec("kg", 1.0, 5000.0, "sleeper mass M_s, Table 4"),
    "lateral.ballast_stiffness_N_m": Spec("N/m", 1e5, 1e11, "lateral ballast K_b, Table 4"),
    "lateral.ballast_damping_N_s_m": Spec("N s/m", 0.0, 1e8, "lateral ballast C_b, Table 4"),
    "rail.loss_factor": Spec("-", 0.0, 0.5, "rail material loss factor (not in the paper)"),
    "contact.position_in_bay": Spec("-", 0.0, 1.0, "contact position: 0 sleeper, 0.5 mid-span"),
    "model.elements_per_bay": Spec("-", 4, 200, "beam elements per bay (even)", kind=int),
    "model.core_bays": Spec("-", 4, 1000, "undamped bays around the load (even)", kind=int),
    "model.absorbing_bays": Spec("-", 0, 1000, "damped bays at each end", kind=int),
    "model.absorbing_loss_factor": Spec("-", 0.0, 5.0, "loss factor at the free ends"),
    "frequency.f_min_hz": Spec("Hz", 1.0, 1e5, "lowest frequency"),
    "frequency.f_max_hz": Spec("Hz", 1.0, 1e5, "highest frequency"),
    "frequency.count": Spec("-", 10, 100000, "number of frequencies", kind=int),
    "fit.n_poles_vertical": Spec("-", 2, 200, "poles of the vertical fit (even)", kind=int),
    "fit.n_poles_lateral": Spec("-", 2, 200, "poles of the lateral fit (even)", kind=int),
    "fit.n_poles_lateral_bending": Spec("-", 2, 200, "poles of the bending-only lateral fit "
                                        "(even)", kind=int, required=False, default=32),
    "fit.iterations": Spec("-", 1, 100, "vector-fitting iterations", kind=int),
    "fit.err_f_min_hz": Spec("Hz", 1.0, 1e5, "lower end of the fit-error band"),
    "fit.err_f_max_hz": Spec("Hz", 1.0, 1e5, "upper end of the fit-error band"),
}


def load(path: str | Path = TRACK) -> dict:
    """Read and validate the track parameters (one-line ``ParameterError``)."""
    p = _load(path, SCHEMA)
    src = str(path)
    ne = p["model.elements_per_bay"]
    if ne % 2:
        raise ParameterError(f"{src}: model.elements_per_bay = {ne} must be even "
                             "(nodes at the rail seats and at mid-span)")
    if p["model.core_bays"] % 2:
        raise ParameterError(f"{src}: model.core_bays = {p['model.core_bays']} must be even")
    pos = p["contact.position_in_bay"] * ne
    if abs(pos - round(pos)) > 1e-9:
        raise ParameterError(f"{src}: contact.position_in_bay = {p['contact.position_in_bay']} "
                             f"is not on a node ({ne} elements per bay)")
    if not p["frequency.f_min_hz"] < p["frequency.f_max_hz"]:
        raise ParameterError(f"{src}: frequency.f_min_hz must be below frequency.f_max_hz")
    if not (p["frequency.f_min_hz"] <= p["fit.err_f_min_hz"] < p["fit.err_f_max_hz"]
            <= p["frequency.f_max_hz"]):
        raise ParameterError(f"{src}: fit.err_f_min_hz..fit.err_f_max_hz must lie inside "
                             "the frequency range")
    for d in ("vertical", "lateral", "lateral_bending"):
        if p[f"fit.n_poles_{d}"] % 2:
            raise ParameterError(f"{src}: fit.n_poles_{d} must be even (conjugate pairs)")
    return p
