"""Side-by-side workers (pipeline.core.parallel): results in order, and the cores shared."""

import os

import pytest

from pipeline.core.parallel import fork_map, openblas_threads


def _blas_threads(_item) -> list[int]:
    return [int(get()) for _, get in openblas_threads._libs() if get is not None]


def test_fork_map_keeps_the_order_of_the_items():
    assert fork_map(lambda x: x * x, list(range(7)), workers=2) == [x * x for x in range(7)]


def test_each_worker_runs_openblas_on_its_share_of_the_cores():
    """Two workers: each OpenBLAS gets cores // 2 threads (at least one), not one per core."""
    if not _blas_threads(None):
        pytest.skip("no OpenBLAS with a thread-count getter is loaded in this process")
    share = max(1, (os.cpu_count() or 1) // 2)
    seen = fork_map(_blas_threads, [0, 1, 2, 3], workers=2)
    assert all(counts and set(counts) == {share} for counts in seen), seen
    with openblas_threads(1):  # and the context manager sets and restores the count
        assert set(_blas_threads(None)) == {1}
