"""Action ``modal calibrate``: tune two knobs of geometry/wheel.toml to the paper's (2,0), (3,0).

Card
----
Newton iteration on f(knobs) − f_target with a forward-difference Jacobian
for the free wheelset's (2,0) and (3,0) axial modes (targets and knobs:
pipeline.modal.knobs), on a coarse section mesh (bulk size ``--h``, 24 mm by
default: the P2 error there is far below the 0.2 % tolerance, see the
convergence study). The meshes are built in a temporary folder that is
removed afterwards.

Output: REWRITES the geometry file (``--geometry``, a source file: only the
numbers of the knobs change, every comment is kept) unless ``--dry-run``, and
says what it rewrote; prints the knob values and frequencies. ``--out``
(optional) also writes them as JSON.
"""

from __future__ import annotations

import argparse
import re
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from geometry.wheel import check_wheel, load_wheel
from pipeline.core import materials
from pipeline.core.errors import ParameterError
from pipeline.core.io import atomic_path, write_json
from pipeline.modal.axisym_model import build_model
from pipeline.modal.axisym_study import axial_n0, mesh_section
from pipeline.modal.knobs import CALIB_KNOBS, calibration_targets


def wheelset_axial(params: Mapping, h: float | None, work: Path, ms: Sequence[int] = (2, 3),
                   order: int = 2) -> dict[tuple[int, int], float]:
    """Mesh the free wheelset for ``params`` (bulk size h, m) and return its (m, 0) (Hz)."""
    steel = materials.solid("wheel_steel")
    sec = mesh_section(params, work, h, wheelset=True)
    model = build_model(sec, steel.E, steel.nu, steel.rho, order)
    return axial_n0(model, ms, f_max_hz=1.3 * 972.0 * max(ms) / 3.0 + 200.0)


def set_toml_values(path: str | Path, values: Mapping[str, float]) -> None:
    """Rewrite the numeric values of dotted keys in a TOML file, keeping every comment.

    Only the number after ``key =`` on the key's line inside its ``[table]`` is
    replaced (atomically); a key that is not found raises ParameterError.
    """
    lines = Path(path).read_text().splitlines(keepends=True)
    todo = dict(values)
    table = ""
    for i, line in enumerate(lines):
        mt = re.match(r"\s*\[([^\]]+)\]", line)
        if mt:
            table = mt.group(1).strip()
            continue
        mk = re.match(r"(\s*)([A-Za-z0-9_]+)(\s*=\s*)([-+0-9.eE]+)(.*)", line, re.S)
        if mk and f"{table}.{mk.group(2)}" in todo:
            v = todo.pop(f"{table}.{mk.group(2)}")
            new = f"{v:.5f}"
            rest = mk.group(5)
            gap = len(rest) - len(rest.lstrip(" "))  # keep the comment's column
            width = len(mk.group(4)) + gap
            body = rest.lstrip(" ")
            sep = " " * max(1, width - len(new)) if body.strip() else ""
            lines[i] = mk.group(1) + mk.group(2) + mk.group(3) + new + sep + body
    if todo:
        raise ParameterError(f"{path}: parameter {sorted(todo)[0]!r} not found")
    with atomic_path(path) as tmp:
        tmp.write_text("".join(lines))


def calibrate(geometry: str | Path, knobs: Sequence[str] = CALIB_KNOBS,
              targets: Sequence[tuple[int, int, float]] | None = None, h: float | None = 0.024,
              rel_tol: float = 2e-3, max_iter: int = 6, step_m: float = 5e-4,
              write: bool = True, log=print) -> dict[str, float]:
    """Tune ``knobs`` (geometry parameters, m) so the free wheelset hits ``targets``.

    Newton iteration on f(knobs) − f_target with a forward-difference Jacobian
    (step ``step_m``), on meshes of bulk size ``h``, until every target
    (default: pipeline.modal.knobs.calibration_targets) is met within
    ``rel_tol``. Writes the values into the geometry file (comments kept) when
    ``write``. Returns knob values and frequencies.
    """
    if targets is None:
        targets = calibration_targets()
    if len(knobs) != len(targets):
        raise ParameterError(f"calibrate: {len(knobs)} knobs for {len(targets)} targets")
    params = dict(load_wheel(geometry))
    for k in knobs:
        if k not in params:
            raise ParameterError(f"calibrate: unknown knob {k!r}")
    ms = sorted({m for m, _, _ in targets})
    goal = np.array([f for _, _, f in targets])
    with tempfile.TemporaryDirectory(prefix="calib_") as tmp:
        x, f = _calibrate_loop(params, knobs, targets, goal, ms, h, rel_tol, max_iter, step_m,
                               Path(tmp) / "ws.msh", geometry, log)
    x = np.round(x, 5)
    if write:
        old = {k: params[k] for k in knobs}
        set_toml_values(geometry, dict(zip(knobs, x, strict=True)))
        log(f"[calibrate] rewrote {geometry}: " + ", ".join(
            f"{k} {old[k]:.5f} -> {v:.5f} m" for k, v in zip(knobs, x, strict=True)))
    out = {f"calib_{k.replace('.', '_')}": float(v) for k, v in zip(knobs, x, strict=True)}
    out.update({f"calib_f_hz_{m}_{n}": float(v) for (m, n, _), v in zip(targets, f, strict=True)})
    return out


def _calibrate_loop(params, knobs, targets, goal, ms, h, rel_tol, max_iter, step_m, work,
                    geometry, log):
    """Newton iteration of :func:`calibrate`; returns (knob values, frequencies)."""

    def evaluate(x):
        p = dict(params)
        p.update({k: float(v) for k, v in zip(knobs, x, strict=True)})
        check_wheel(p, f"{geometry} (calibration)")
        fr = wheelset_axial(p, h, work, ms)
        return np.array([fr[(m, n)] for m, n, _ in targets])

    x = np.array([params[k] for k in knobs], float)
    f = evaluate(x)
    log(f"[calibrate] start {dict(zip(knobs, x, strict=True))}: {f}")
    for it in range(max_iter):
        if np.all(np.abs(f / goal - 1) < rel_tol):
            break
        J = np.empty((len(targets), len(knobs)))
        for j in range(len(knobs)):
            dx = np.zeros_like(x)
            dx[j] = step_m
            J[:, j] = (evaluate(x + dx) - f) / step_m
        x = x + np.linalg.solve(J, goal - f)
        f = evaluate(x)
        log(f"[calibrate] iteration {it + 1}: {dict(zip(knobs, np.round(x, 6), strict=True))}"
            f" -> {np.round(f, 2)} Hz")
    if not np.all(np.abs(f / goal - 1) < rel_tol):
        raise ParameterError(f"calibrate: no convergence within {max_iter} iterations "
                             f"(last {f} Hz for targets {goal} Hz)")
    return x, f


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal calibrate``."""
    parser.add_argument("--geometry", default="geometry/wheel.toml",
                        help="wheel parameter file: REWRITTEN (knob values only)")
    parser.add_argument("--h", type=float, default=0.024, help="bulk mesh size for the search (m)")
    parser.add_argument("--dry-run", action="store_true", help="do not write the geometry file")
    parser.add_argument("--out", default=None,
                        help="optional JSON file of the knob values and frequencies")


def main(args: argparse.Namespace) -> None:
    """Run ``modal calibrate``."""
    out = calibrate(args.geometry, h=args.h, write=not args.dry_run)
    for k, v in out.items():
        print(f"{k} = {v}")
    if args.out:
        write_json(args.out, out)
