"""Two results trees compared number by number (pipeline.core.compare)."""

import json

import numpy as np

from pipeline.core.compare import compare_trees, main


def _tree(root, cell="2.5", text="rail", extra=0.0, memo="a"):
    (root / "sweep").mkdir(parents=True)
    (root / ".make" / "memo").mkdir(parents=True)
    (root / "bench").mkdir()
    (root / "sweep" / "t.csv").write_text(f"scenario,metric,value\ns1,{text},{cell}\ns2,f,nan\n")
    (root / "sweep" / "t.json").write_text(json.dumps({"csv_sha256": cell, "n": 2,
                                                       "_provenance": {"time": memo}}))
    np.savez(root / "a.npz", x=np.array([1.0, 2.0 + extra]))
    (root / ".make" / "memo" / "r.json").write_text(json.dumps({"size": memo}))
    (root / "bench" / "b.json").write_text(json.dumps({"n": memo}))
    return root


def test_equal_trees_agree_and_bookkeeping_is_not_compared(tmp_path):
    """make's records (.make/), the benchmarks and a CSV's checksum may differ."""
    a = _tree(tmp_path / "a")
    b = _tree(tmp_path / "b", cell="2.5000000000001", memo="b")
    files, values, bad = compare_trees(a, b, 1e-9)
    assert bad == [] and files == 3
    assert values == 1 + 1 + 6   # one JSON number, one array, six CSV cells
    assert main([str(a), str(b)]) == 0


def test_csv_cells_numbers_to_the_tolerance_and_text_exactly(tmp_path):
    a = _tree(tmp_path / "a")
    b = _tree(tmp_path / "b", cell="2.5000000001")      # 4e-11 relative
    assert compare_trees(a, b, 1e-9)[2] == []
    assert compare_trees(a, b, 1e-12)[2] == ["sweep/t.csv:1:value: 2.5 vs 2.5000000001"]
    c = _tree(tmp_path / "c", text="wheel")
    assert compare_trees(a, c, 1e-9)[2] == ["sweep/t.csv:1:metric: 'rail' vs 'wheel'"]
    d = _tree(tmp_path / "d", extra=1e-6)
    assert compare_trees(a, d, 1e-9)[2][0].startswith("a.npz:x: max |diff|")
    (d / "sweep" / "t.csv").unlink()
    assert "sweep/t.csv: missing in new" in compare_trees(a, d, 1e-9)[2]
    assert main([str(a), str(d)]) == 1
