"""`make verify` end to end on coarse meshes: the 3D modal check and the full-FE piezo check.

The real Makefile runs with ``R=<tmp>/results`` and coarse settings (the 3D wheel at
a bulk size of 0.1 m compared to 500 Hz, the piezo stage at mesh member h = 8 with
one full-FE frequency per mode), so the numbers are not the production ones: the
test checks the target itself. A tolerance below any attainable value makes the
verdict fail (make fails, failed.json holds the measured values, no summary.json);
tolerances just above the measured values make it pass without recomputing the
checks, and make then knows the target is up to date.
"""

import json
import subprocess
from pathlib import Path

import pytest

from pipeline.core.io import read_json

ROOT = Path(__file__).resolve().parents[1]


def _make(results: Path, *extra: str) -> subprocess.CompletedProcess:
    coarse = [f"R={results}", "SOLID_H=0.1", "MODAL3D_FMAX=500", "PIEZO_H=8",
              "VERIFY_FULL_FE_POINTS=1"]
    return subprocess.run(["make", "-C", str(ROOT), "-j2", *extra, *coarse],
                          capture_output=True, text=True)


@pytest.fixture(scope="module")
def failed_run(tmp_path_factory):
    results = tmp_path_factory.mktemp("verify") / "results"
    r = _make(results, "verify", "VERIFY_TOL_3D=1e-12", "VERIFY_TOL_DB=1e-12")
    return results, r


def test_a_check_outside_its_tolerance_fails_make_verify(failed_run):
    results, r = failed_run
    assert r.returncode != 0
    assert "error: verification failed" in r.stderr
    v = results / "verify"
    assert not (v / "summary.json").exists()
    rec = read_json(v / "failed.json")
    assert rec["all_pass"] is False
    m3 = read_json(results / "modal3d" / "summary.json")
    pz = read_json(v / "piezo" / "summary.json")
    for key, src in (("max_abs_rel_diff_3d_axisym_free", m3),
                     ("max_abs_rel_diff_3d_axisym_clamped", m3),
                     ("full_vs_reduced_max_db_2_0", pz), ("full_vs_reduced_max_db_3_0", pz)):
        assert rec[key] == pytest.approx(abs(src[key]), rel=1e-12)
        assert rec[f"{key}_pass"] is False
    assert (v / "figures" / "fig07_shunted_response.png").stat().st_size > 10_000


def test_tolerances_above_the_values_pass_without_recomputing(failed_run):
    results, _ = failed_run
    v = results / "verify"
    rec = json.loads((v / "failed.json").read_text())
    tol3d = 1.01 * max(rec["max_abs_rel_diff_3d_axisym_free"],
                       rec["max_abs_rel_diff_3d_axisym_clamped"])
    toldb = 1.01 * max(rec["full_vs_reduced_max_db_2_0"], rec["full_vs_reduced_max_db_3_0"])
    checks = [results / "modal" / "modes_3d.npz", v / "piezo" / "coupling.npz"]
    before = [p.stat().st_mtime_ns for p in checks]
    tols = (f"VERIFY_TOL_3D={tol3d!r}", f"VERIFY_TOL_DB={toldb!r}")
    r = _make(results, "verify", *tols)
    assert r.returncode == 0, r.stderr
    assert [p.stat().st_mtime_ns for p in checks] == before  # only the verdict ran again
    ok = read_json(v / "summary.json")
    assert ok["all_pass"] is True and not (v / "failed.json").exists()
    assert _make(results, "-q", "verify", *tols).returncode == 0
