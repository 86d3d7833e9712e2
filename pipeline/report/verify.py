"""Action ``report verify``: the verdicts of ``make verify``, one per independent check.

Card
----
The two checks that cost most and that no figure or table of ``make all`` reads:

* the full 3D model of the wheel (P2 tetrahedra, pipeline.modal.solid3d_run)
  against the axisymmetric one: the largest relative frequency difference of
  the classified modes below the 3D check's highest frequency, free and
  hub-clamped (``results/modal3d/summary.json``, keys
  ``max_abs_rel_diff_3d_axisym_<bc>``), within ``--tol-3d`` (default 0.5 %);
* the full-FE shunted receptance against the reduced modal model of the piezo
  stage, near the (2,0) and (3,0) peaks with the tuned shunts and no
  structural damping (``results/verify/piezo/summary.json``, keys
  ``full_vs_reduced_max_db_<m>_<n>``), within ``--tol-db`` (default 1 dB).

When every check passes it writes ``--out`` (``results/verify/summary.json``:
per check the value, the tolerance and ``pass``) and prints the verdicts.
When one fails it prints the verdicts, writes the same record to
``failed.json`` beside ``--out`` (and removes an older ``--out``), and ends
with the pipeline's one-line error (status 2), so that ``make verify`` fails,
and keeps failing, until the check passes.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pipeline.core.errors import ParameterError, PipelineError, ResultError
from pipeline.core.io import provenance, read_json, write_json

#: (summary key, what it measures) of each check, by the file it is read from
CHECKS_3D = (("max_abs_rel_diff_3d_axisym_free", "3D vs axisymmetric frequencies, free wheel"),
             ("max_abs_rel_diff_3d_axisym_clamped",
              "3D vs axisymmetric frequencies, hub-clamped wheel"))
CHECKS_FE = (("full_vs_reduced_max_db_2_0", "full FE vs reduced receptance near (2,0) (dB)"),
             ("full_vs_reduced_max_db_3_0", "full FE vs reduced receptance near (3,0) (dB)"))


class VerificationFailed(PipelineError):
    """A verification check is outside its tolerance."""


def verdicts(modal3d: dict, piezo: dict, tol_3d: float, tol_db: float) -> dict:
    """Return the flat verdict record: per check its value, tolerance and pass flag."""
    out: dict = {}
    for source, checks, tol in (("modal3d", CHECKS_3D, tol_3d), ("piezo", CHECKS_FE, tol_db)):
        values = modal3d if source == "modal3d" else piezo
        for key, _ in checks:
            if key not in values:
                raise ResultError(f"{source} summary: no {key!r} (did its check run?)")
            v = abs(float(values[key]))
            out[key] = v
            out[f"{key}_tol"] = tol
            out[f"{key}_pass"] = bool(v <= tol)
    out["all_pass"] = all(v for k, v in out.items() if k.endswith("_pass"))
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``report verify``."""
    parser.add_argument("--modal3d", required=True, help="results/modal3d/summary.json")
    parser.add_argument("--piezo", required=True,
                        help="the piezo summary of the run with the full-FE check")
    parser.add_argument("--tol-3d", type=float, default=0.005,
                        help="largest relative 3D vs axisymmetric frequency difference")
    parser.add_argument("--tol-db", type=float, default=1.0,
                        help="largest full-FE vs reduced receptance difference (dB)")
    parser.add_argument("--out", required=True, help="results/verify/summary.json")


def main(args: argparse.Namespace) -> None:
    """Run ``report verify``."""
    if not (0 < args.tol_3d < 1 and 0 < args.tol_db < 40):
        raise ParameterError(f"--tol-3d {args.tol_3d} must be in (0, 1) and "
                             f"--tol-db {args.tol_db} in (0, 40)")
    rec = verdicts(read_json(args.modal3d), read_json(args.piezo), args.tol_3d, args.tol_db)
    for key, what in CHECKS_3D + CHECKS_FE:
        print(f"{'pass' if rec[key + '_pass'] else 'FAIL'}  {what}: {rec[key]:.4g} "
              f"(tolerance {rec[key + '_tol']:.4g})")
    out = Path(args.out)
    prov = provenance([args.modal3d, args.piezo], {"tol_3d": args.tol_3d, "tol_db": args.tol_db})
    if rec["all_pass"]:
        write_json(out, rec, prov)
        out.with_name("failed.json").unlink(missing_ok=True)
        return
    write_json(out.with_name("failed.json"), rec, prov)
    out.unlink(missing_ok=True)
    raise VerificationFailed(f"verification failed: see {out.with_name('failed.json')}")
