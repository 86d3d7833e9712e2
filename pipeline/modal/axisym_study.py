"""Building blocks of the axisymmetric studies: a section mesh on demand, the (m, 0) modes.

Card
----
:func:`mesh_section` meshes the wheel(set) section for a parameter set with
the production builder (geometry.wheel_mesh.build_section) at a given bulk
size and loads it; :func:`axial_n0` solves a few harmonics and returns the
lowest axial mode with no nodal circle of each, the modes the paper names
(2,0) and (3,0) (§4.2, Table 7) and the convergence study follows.
Used by the calibration (pipeline.modal.calibrate) and the convergence study
(pipeline.modal.convergence_axisym).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from geometry.wheel_mesh import build_section
from pipeline.modal.axisym_model import Model, Section, load_section
from pipeline.modal.axisym_solve import (
    nodal_r_range,
    quad_fields,
    sample_fields,
    solve_harmonic,
    wheel1_name,
)
from pipeline.modal.classify import classify


def mesh_section(params: Mapping, path: Path, h: float | None, wheelset: bool) -> Section:
    """Mesh the section of ``params`` (bulk size ``h``, m; P2) into ``path`` and load it."""
    build_section(params, path, h=h, order=2, wheelset=wheelset)
    return load_section(path)


def axial_n0(model: Model, ms: Sequence[int], f_max_hz: float = 2500.0, bc: str = "free",
             solver: str = "superlu") -> dict[tuple[int, int], float]:
    """Return {(m, 0): f_hz} of the lowest axial n = 0 mode of each harmonic in ``ms``."""
    r, y, wq, masks = sample_fields(model)
    axle = masks.get("axle", np.zeros(r.shape, bool))
    w1 = masks[wheel1_name(model.section)]
    w2 = masks.get("wheel_2")
    rr = nodal_r_range(model.section)
    out = {}
    for m in ms:
        f, phi = solve_harmonic(model, m, f_max_hz, bc=bc, solver=solver)
        Ua, Va, Wa = quad_fields(model, phi)
        for j in range(f.size):
            U, V, W = Ua[:, j], Va[:, j], Wa[:, j]
            ek = wq * (U**2 + V**2 + W**2)
            wheel = w1 if (w2 is None or ek[w1].sum() >= ek[w2].sum()) else w2
            _, n, fam = classify(r, y, U, V, W, m, weight=wq, axle=axle, wheel=wheel,
                                 r_range=rr, f_hz=f[j])
            if fam == "axial" and n == 0:
                out[(m, 0)] = float(f[j])
                break
    return out
