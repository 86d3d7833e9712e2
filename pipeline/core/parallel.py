"""One home for running independent work side by side and for BLAS thread counts.

* :func:`fork_map`: ``[fn(x) for x in items]``, ``workers`` at a time in forked
  processes. ``fn`` and whatever it closes over reach the workers by fork (not by
  pickling); results come back pickled, in the order of ``items``. Each worker
  shares the cores with the others: MKL (PARDISO) and OpenBLAS get cores / workers
  threads each (pipeline.core.linalg.set_threads, :class:`openblas_threads`), and
  ``init`` (optional) runs once in each worker before its first item. Serial when
  ``workers`` is 1, there is one item, or fork is not available.
* :class:`openblas_threads`: run OpenBLAS (numpy's and scipy's) with ``n``
  threads inside a block. Small dense problems (ARPACK's orthogonalisation,
  batched 50-150-unknown solves, 200-400-state eigenvalue problems) gain
  nothing from BLAS threads and lose a lot to them on a shared 2-core machine,
  where the threads wait for each other; ``make bench`` measures each use.
  Restores the previous counts on exit; a no-op where the library or its
  symbols are not found (Linux: found through /proc/self/maps).
"""

from __future__ import annotations

import ctypes
import multiprocessing as mp
import os

from pipeline.core.linalg import set_threads

_JOB: dict = {}


def _run_job(item):
    if not _JOB.get("threads_set"):  # in the worker: share the cores among the workers
        set_threads(_JOB["threads"])
        # OpenBLAS too, for the life of the worker: with its default (one thread per core)
        # in every worker, the workers' BLAS threads outnumber the cores and spin-wait
        # (the piezo harmonics, whose ARPACK runs call BLAS, then ran slower with two
        # workers than with one)
        openblas_threads(_JOB["threads"]).__enter__()
        if _JOB.get("init") is not None:
            _JOB["init"]()
        _JOB["threads_set"] = True
    return _JOB["fn"](item)


def fork_map(fn, items, workers: int = 1, progress=None, init=None) -> list:
    """Return [fn(x) for x in items], ``workers`` at a time in forked processes (module card).

    ``progress(x)`` is called in the parent after each item.
    """
    out = []
    _JOB.update(fn=fn, init=init, threads=max(1, (os.cpu_count() or 1) // max(1, workers)))
    try:
        if workers <= 1 or len(items) <= 1 or "fork" not in mp.get_all_start_methods():
            it = map(fn, items)
            pool = None
        else:
            pool = mp.get_context("fork").Pool(workers)
            it = pool.imap(_run_job, items)
        for x, r in zip(items, it, strict=True):
            out.append(r)
            if progress is not None:
                progress(x)
        if pool is not None:
            pool.close()
            pool.join()
    finally:
        _JOB.clear()
    return out


class openblas_threads:
    """Context manager: run OpenBLAS with ``n`` threads inside the block (module card)."""

    _SET = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads",
            "openblas_set_num_threads64_", "openblas_set_num_threads")

    def __init__(self, n: int = 1):
        self.n = n
        self.saved: list[tuple[object, int]] = []

    @classmethod
    def _libs(cls):
        try:
            with open("/proc/self/maps") as f:
                paths = sorted({ln.split()[-1] for ln in f if "openblas" in ln.lower()})
        except OSError:
            return []
        out = []
        for p in paths:
            try:
                lib = ctypes.CDLL(p)
            except OSError:
                continue
            for name in cls._SET:
                if hasattr(lib, name):
                    get = getattr(lib, name.replace("set_", "get_"), None)
                    out.append((getattr(lib, name), get))
                    break
        return out

    def __enter__(self):
        for setter, getter in self._libs():
            old = int(getter()) if getter is not None else 0
            setter(self.n)
            self.saved.append((setter, old))
        return self

    def __exit__(self, *exc):
        for setter, old in self.saved:
            if old > 0:
                setter(old)
        self.saved.clear()
