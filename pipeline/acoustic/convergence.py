"""Action ``acoustic convergence``: piston error against radial panel size (observed order).

On-axis harmonic pressure of a baffled piston (pipeline.acoustic.piston),
a = 0.2 m, f = 2 kHz (ka = 7.3), z = 0.3 m, with n_r = 4, 8, 16, 32 radial
panels; the interpolation error is made negligible (1e-4 dB) so that only the
surface discretisation is measured. Input: air properties (params/materials.toml).
Output: ``--out`` JSON with the panel sizes, the relative errors and the
observed orders log(e_i/e_i+1)/log(h_i/h_i+1).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from pipeline.acoustic.piston import piston_harmonic_on_axis
from pipeline.acoustic.radiator import piston_radiator
from pipeline.acoustic.signals import upsample_factor
from pipeline.core.io import provenance, write_json
from pipeline.core.materials import air


def convergence(output: str | Path) -> dict:
    """Relative on-axis error against radial panel size h = a/n_r; write ``output``."""
    air_ = air()
    a, f, z, fs = 0.2, 2000.0, np.array([0.3]), 50000.0
    U = upsample_factor(fs, f, 1e-4)
    hs, errs = [], []
    for n_r in (4, 8, 16, 32):
        rad = piston_radiator(a, n_r, 16)
        num, ex = piston_harmonic_on_axis(rad, a, f, z, air_.rho, air_.c, fs, U)
        hs.append(a / n_r)
        errs.append(float(abs(num[0] / ex[0] - 1)))
    orders = [
        math.log(errs[i] / errs[i + 1]) / math.log(hs[i] / hs[i + 1]) for i in range(len(hs) - 1)
    ]
    res = {
        "h_m": hs,
        "rel_err": errs,
        "observed_order": orders,
        "f_hz": f,
        "a_m": a,
        "z_m": float(z[0]),
    }
    write_json(output, res, provenance([], {"a_m": a, "f_hz": f}))
    return res


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline acoustic convergence``."""
    p.add_argument("--out", required=True, help="the JSON file to write")


def main(args: argparse.Namespace) -> None:
    """Run the convergence study."""
    print(convergence(args.out))
