"""The Make DAG: a wheel parameter change rebuilds the mesh and the modal data and
what depends on them, and nothing else (not the track); a code change reruns only the
commands that import it.

Cheap: the result tree is faked in a temporary directory with ``make -t`` (touch,
no recipe runs; ``R`` and ``ENV`` are overridden on the command line), then
``make -n -W geometry/wheel.toml`` asks what a change of the geometry file would
rebuild. Targets of stages that are not defined yet are skipped with a reason.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MODAL = "results/modal/summary.json"
MODAL_FIGS = ("results/figures/fig09_axial_modes.png", "results/figures/fig10_mobility.png")
TRACK = "results/track/statespace.npz"

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="GNU make not installed")


def _make(tmp: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = ["make", "--no-print-directory", f"R={tmp}/results", f"ENV={tmp}/env.stamp", *args]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=60)


def _local(tmp: Path, target: str) -> str:
    return str(tmp / target)


def _defined(tmp: Path, target: str) -> bool:
    p = _make(tmp, "-n", _local(tmp, target))
    return p.returncode == 0 and "No rule to make target" not in p.stderr


@pytest.fixture()
def tree(tmp_path):
    for d in ("mesh", "modal", "track", "figures"):
        (tmp_path / "results" / d).mkdir(parents=True)
    if not _defined(tmp_path, MODAL):
        pytest.skip(f"{MODAL} has no rule yet")
    targets = [MODAL, *MODAL_FIGS] + ([TRACK] if _defined(tmp_path, TRACK) else [])
    p = _make(tmp_path, "-t", *(_local(tmp_path, t) for t in targets))
    assert p.returncode == 0, p.stderr
    q = _make(tmp_path, "-q", *(_local(tmp_path, t) for t in targets))
    assert q.returncode == 0, "the faked tree should be up to date:\n" + q.stdout
    return tmp_path


def test_geometry_change_rebuilds_mesh_and_modal(tree):
    p = _make(tree, "-n", "-W", "geometry/wheel.toml", _local(tree, MODAL))
    assert p.returncode == 0, p.stderr
    assert "pipeline modal mesh " in p.stdout and "wheelset_section" in p.stdout
    assert "pipeline modal run" in p.stdout


def test_new_modes_redraw_the_figures(tree):
    # (make -n does not propagate "would be remade" through a grouped target's
    # other members, so the second link of the chain is asked separately)
    p = _make(tree, "-n", "-W", _local(tree, "results/modal/modes.npz"),
              *(_local(tree, f) for f in MODAL_FIGS))
    assert "pipeline modal fig09" in p.stdout and "pipeline modal fig10" in p.stdout
    assert "pipeline modal run" not in p.stdout


def test_geometry_change_leaves_the_track_alone(tree):
    if not _defined(tree, TRACK):
        pytest.skip(f"{TRACK} has no rule yet (track stage not merged)")
    p = _make(tree, "-n", "-W", "geometry/wheel.toml", _local(tree, TRACK))
    assert p.returncode == 0, p.stderr
    assert "pipeline track" not in p.stdout
    assert "pipeline modal mesh" not in p.stdout


def test_modal_code_change_rebuilds_modal_not_mesh(tree):
    p = _make(tree, "-n", "-W", "pipeline/modal/axisym_solve.py", _local(tree, MODAL))
    assert "pipeline modal run" in p.stdout
    assert "pipeline modal mesh" not in p.stdout


def test_figure_code_change_redraws_only_its_figure(tree):
    p = _make(tree, "-n", "-W", "pipeline/modal/fig09_axial_modes.py", _local(tree, MODAL),
              *(_local(tree, f) for f in MODAL_FIGS))
    assert "pipeline modal fig09" in p.stdout
    assert "pipeline modal fig10" not in p.stdout
    assert "pipeline modal run" not in p.stdout
