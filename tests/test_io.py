"""Atomic result files, provenance and corruption detection (pipeline.core.io)."""

import json

import numpy as np
import pytest

from pipeline.core import io
from pipeline.core.errors import ResultError


def test_npz_round_trip_keeps_arrays_and_provenance(tmp_path):
    src = tmp_path / "in.toml"
    src.write_text("a = 1\n")
    prov = io.provenance([src], {"h_m": 0.01})
    arrays = {"f_hz": np.array([1.0, 2.0]), "family": np.array(["axial", "radial"])}
    out = io.write_npz(tmp_path / "r" / "x.npz", arrays, prov)
    back, p2 = io.read_npz(out)
    np.testing.assert_array_equal(back["f_hz"], arrays["f_hz"])
    assert list(back["family"]) == ["axial", "radial"]
    assert p2["inputs"][str(src)] == io.file_sha256(src)
    assert p2["params"] == {"h_m": 0.01}


def test_failed_write_leaves_no_file(tmp_path):
    target = tmp_path / "x.json"
    with pytest.raises(RuntimeError):
        with io.atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("crash mid-write")
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []


def test_truncated_npz_is_detected(tmp_path):
    out = io.write_npz(tmp_path / "x.npz", {"a": np.arange(1000.0)}, io.provenance())
    data = out.read_bytes()
    out.write_bytes(data[: len(data) // 2])
    with pytest.raises(ResultError, match="unreadable or truncated"):
        io.read_npz(out)


def test_edited_payload_is_detected(tmp_path):
    out = io.write_npz(tmp_path / "x.npz", {"a": np.arange(10.0)}, io.provenance())
    arrays, prov = io.read_npz(out)
    # rewrite with a changed array but the old checksum: what a silent edit looks like
    with np.load(out) as z:
        stored = {k: z[k] for k in z.files}
    stored["a"] = stored["a"] + 1.0
    np.savez(out, **stored)
    with pytest.raises(ResultError, match="checksum"):
        io.read_npz(out)


def test_summary_is_flat_json_with_provenance(tmp_path):
    path = io.write_summary("modal", {"f_hz_2_0": 363.0}, io.provenance(), results=tmp_path)
    data = json.loads(path.read_text())
    assert data["f_hz_2_0"] == 363.0
    assert "_provenance" in data
    with pytest.raises(TypeError):
        io.write_summary("modal", {"bad": [1, 2]}, io.provenance(), results=tmp_path)


def test_json_result_without_provenance_is_refused(tmp_path):
    p = tmp_path / "r.json"
    io.write_json(p, {"R_ohm": 5216.0}, io.provenance())
    assert io.read_json(p)["R_ohm"] == 5216.0
    data = json.loads(p.read_text())
    data.pop("_provenance")
    data["R_ohm"] = 10432.0  # an edit that drops the provenance block
    p.write_text(json.dumps(data))
    with pytest.raises(ResultError, match="no valid provenance") as e:
        io.read_json(p)
    assert "\n" not in str(e.value)
    p.write_text(json.dumps({"R_ohm": 1.0, "_provenance": "x"}))
    with pytest.raises(ResultError, match="no valid provenance"):
        io.read_json(p)
