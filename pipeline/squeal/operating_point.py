r"""The squeal operating point: the inputs that decide whether, and how, the wheel squeals.

Physics card
------------
Linearised about the steady curving state, the friction law of eq 6-9 acts on
the relative lateral velocity Δv2 at the contact as a damper

    c = N dμ2/dγ (γ2) / V        (N s/m; negative on the falling branch),

and the lateral rail receptance decides how much of the energy it feeds goes
into the rail instead of a wheel mode. Two inputs the paper leaves open decide
the outcome (none / wheel-led / rail-led squeal), so they are explicit here,
in ``[operating_point]`` of the curving parameter file:

**friction_slope** — how dμ2/dγ at γ2 is set:

* ``"eq7-9"``: as printed. Kalker's C22 gives K = G C22 a b / N, eq 9 gives
  Γ2 = K γ2 / μ0, close to saturation (Γ = 3), where eq 7 falls with μ0.
* ``"creep_reduction"``: K → k K, Kalker's creep coefficient multiplied by the
  reduction factor k = ``creep_reduction_factor``. Kalker's coefficients hold
  for clean, dry, elastic surfaces; measured creep curves rise less steeply.
  Polach's creep-force method (O. Polach, "Creep forces in simulations of
  traction vehicles running on adhesion limit", Wear 258 (2005) 992-1000)
  multiplies Kalker's coefficient by a reduction factor in the area of
  adhesion, from about 0.3 (wet, contaminated) to 1.0 (dry). Because Γ2 sits in
  the tail of eq 7, a modest reduction moves the operating point off
  saturation, and the slope rises through zero to positive values.
* ``"prescribed"``: dμ2/dγ (γ2) = ``prescribed_slope``, reached within the same
  law by the creep reduction factor that gives it on the falling branch of
  eq 7 (between the slope's maximum and saturation, where slope(k) is
  monotonic); the factor is solved for (brentq) and reported. μ2(γ2) = μ0 f(Γ2)
  then changes only through f(Γ2), which is flat near saturation (reported as
  ``mu2_steady``). A slope outside the law's attainable range is a one-line
  error naming the key.

In all three the transient uses the same nonlinear eq 6-9 with the resulting
K, so the linear map and the transient describe one law.

**rail_model** — the lateral rail at the contact (the track stage builds all):

* ``"head_roll"``: the multiple-beam rail (head and foot Timoshenko beams with
  torsion, joined by the flexible web); the contact moves with the head's roll
  about the shear centre;
* ``"bending_only"``: the whole section as one Timoshenko beam in lateral
  bending on the same supports (no roll, no web flexibility);
* ``"rigid"``: the rail does not move laterally (vertical rail unchanged).

**wheel_damping** — how eq 1's η is read:

* ``"zeta"`` (default): ζ = η, the modal damping ratio. Eq 17 and Table 8 give
  the shunts' added damping as damping ratios, and the paper adds them to, and
  compares them with ("more than 2 %"), the values of eq 1 as one quantity;
  the piezo stage's Table 8 subtracts eq 1's ζ the same way.
* ``"loss_factor"``: η is a loss factor, ζ = η/2 (the usual meaning of the
  symbol): every wheel mode has half the damping, so the falling friction
  needs half the negative damping to destabilise it.

The factor applies to eq 1's damping only; a shunt's added damping is a damping
ratio in both readings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from scipy.optimize import brentq, minimize_scalar

from pipeline.core.errors import ParameterError
from pipeline.core.params import Spec, flatten, read_toml, validate
from pipeline.squeal import contact as ct

FRICTION_SLOPE = ("eq7-9", "creep_reduction", "prescribed")
RAIL_MODELS = ("head_roll", "bending_only", "rigid")
WHEEL_DAMPING = ("zeta", "loss_factor")

SCHEMA = {
    "operating_point.friction_slope": Spec(
        "-", doc="eq7-9 | creep_reduction | prescribed", kind=str, required=False, default="eq7-9"
    ),
    "operating_point.creep_reduction_factor": Spec(
        "-", 0.05, 1.0, "factor on Kalker's C22 (Polach 2005)", required=False, default=1.0
    ),
    "operating_point.prescribed_slope": Spec(
        "-", -50.0, 50.0, "d mu2/d gamma at gamma_2", required=False, default=0.0
    ),
    "operating_point.rail_model": Spec(
        "-", doc="head_roll | bending_only | rigid", kind=str, required=False, default="head_roll"
    ),
    "operating_point.wheel_damping": Spec(
        "-", doc="zeta | loss_factor (eq 1)", kind=str, required=False, default="zeta"
    ),
}


#: an operating case file (e.g. params/paper_case.toml): a name, the reason for the
#: choice, and the ``[operating_point]`` keys it sets over the curving file's
CASE_SCHEMA = {
    "case.name": Spec("-", doc="short name of the case", kind=str),
    "case.why": Spec("-", doc="the physical argument for the choice", kind=str),
    "case.calibration": Spec("-", doc="what was calibrated to what", kind=str, required=False,
                             default=""),
    **SCHEMA,
}


def overlay(p: dict, case_path: str | Path) -> dict:
    """Parameters ``p`` with the ``[operating_point]`` keys of an operating case file set.

    Only the keys the case file names are replaced; unknown or bad keys are a
    one-line error naming the key and the file.
    """
    raw = flatten(read_toml(case_path))
    checked = validate(raw, CASE_SCHEMA, source=str(case_path))
    out = dict(p)
    out.update({k: checked[k] for k in raw if k.startswith("operating_point.")})
    out["case.name"] = checked["case.name"]
    return out


@dataclass(frozen=True)
class OperatingPoint:
    """The choices of the module card, validated."""

    friction_slope: str = "eq7-9"
    creep_reduction_factor: float = 1.0
    prescribed_slope: float = 0.0
    rail_model: str = "head_roll"
    wheel_damping: str = "zeta"

    def as_dict(self) -> dict:
        """Return the choices as a flat dict (for provenance and summaries)."""
        d = {"friction_slope": self.friction_slope, "rail_model": self.rail_model,
             "wheel_damping": self.wheel_damping}
        if self.friction_slope == "creep_reduction":
            d["creep_reduction_factor"] = self.creep_reduction_factor
        if self.friction_slope == "prescribed":
            d["prescribed_slope"] = self.prescribed_slope
        return d

    @property
    def eq1_factor(self) -> float:
        """Factor on eq 1's damping: 1 (η read as ζ) or 1/2 (η a loss factor)."""
        return 1.0 if self.wheel_damping == "zeta" else 0.5


def _choice(p: dict, key: str, allowed: tuple, source: str) -> str:
    v = p[key]
    if v not in allowed:
        raise ParameterError(f"{source}: {key} = {v!r} must be one of {', '.join(allowed)}")
    return v


def from_params(p: dict, source: str = "curving parameters") -> OperatingPoint:
    """Return the operating point of a loaded, schema-checked parameter dict (one-line errors)."""
    return OperatingPoint(
        friction_slope=_choice(p, "operating_point.friction_slope", FRICTION_SLOPE, source),
        creep_reduction_factor=float(p["operating_point.creep_reduction_factor"]),
        prescribed_slope=float(p["operating_point.prescribed_slope"]),
        rail_model=_choice(p, "operating_point.rail_model", RAIL_MODELS, source),
        wheel_damping=_choice(p, "operating_point.wheel_damping", WHEEL_DAMPING, source),
    )


def with_creep_factor(state: ct.ContactState, k: float) -> ct.ContactState:
    """Return the contact state with Kalker's coefficient multiplied by ``k`` (K → k K)."""
    if not (math.isfinite(k) and k > 0):
        raise ParameterError(f"creep reduction factor {k} must be positive")
    return replace(state, law=replace(state.law, K=k * state.law.K))


def _slope(state: ct.ContactState, k: float) -> float:
    law = state.law
    return ct.mu2_scalar(state.gamma0, law.V, law.mu_stat, k * law.K, law.c1, law.c2)[1]


def falling_branch(state: ct.ContactState) -> tuple[float, float]:
    """(k_peak, k_sat): creep factors of the slope's maximum and of saturation (Γ2 = 3).

    On [k_peak, k_sat] the slope dμ2/dγ(γ2) falls monotonically from its maximum to
    the saturated value dμ0/dγ; beyond k_sat it stays there.
    """
    k_sat = 3.0 * state.mu0_0 / (state.law.K * state.gamma0)
    res = minimize_scalar(lambda k: -_slope(state, k), bounds=(1e-3 * k_sat, k_sat),
                          method="bounded", options={"xatol": 1e-10 * k_sat})
    return float(res.x), float(k_sat)


def creep_factor_for_slope(state: ct.ContactState, slope: float, key: str = "slope") -> float:
    """Creep reduction factor k giving dμ2/dγ(γ2) = ``slope`` on the falling branch."""
    k_peak, k_sat = falling_branch(state)
    s_max, s_sat = _slope(state, k_peak), _slope(state, k_sat)
    if not (math.isfinite(slope) and s_sat <= slope <= s_max):
        raise ParameterError(
            f"{key} = {slope} is outside the range eq 7-9 can reach at this state "
            f"[{s_sat:.4g}, {s_max:.4g}]"
        )
    if slope == s_sat:
        return k_sat
    return float(brentq(lambda k: _slope(state, k) - slope, k_peak, k_sat, xtol=1e-14,
                        rtol=1e-13))


def apply(state: ct.ContactState, op: OperatingPoint) -> ct.ContactState:
    """Return the contact state at the operating point (module card)."""
    if op.friction_slope == "eq7-9":
        return state
    if op.friction_slope == "creep_reduction":
        return with_creep_factor(state, op.creep_reduction_factor)
    k = creep_factor_for_slope(state, op.prescribed_slope, "operating_point.prescribed_slope")
    return with_creep_factor(state, k)


def creep_factor(base: ct.ContactState, state: ct.ContactState) -> float:
    """Return the creep reduction factor of ``state`` relative to the as-printed ``base``."""
    return state.law.K / base.law.K
