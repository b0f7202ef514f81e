"""Evaluation backends: split a batch into chunks and evaluate them serially, in a
local process pool, or on a Dask cluster (``--scheduler ADDRESS`` or a LocalCluster).

Every chunk runs the same compiled kernel on rows that never interact, so the
concatenated result is bit-identical to one serial batch (tested).
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp

import numpy as np

from ..validation import ParameterError, require_int_range


def _call(fn, chunk):
    return fn(chunk)


class Evaluator:
    """``Evaluator(fn, backend)(X)`` = ``np.concatenate([fn(c) for c in chunks(X)])``.

    backend: 'serial' | 'processes' | 'dask'. ``scheduler``: a Dask scheduler address
    (tcp://host:8786) or None for a LocalCluster of ``workers`` processes.
    """

    def __init__(self, fn, backend: str = 'serial', workers: int = 2, scheduler: str | None = None,
                 chunks: int | None = None):
        if backend not in ('serial', 'processes', 'dask'):
            raise ParameterError(f"backend={backend!r} is invalid: allowed ['dask', 'processes', 'serial']")
        self.fn = fn
        self.backend = backend
        self.workers = require_int_range('workers', workers, 1)
        self.n_chunks = chunks or (1 if backend == 'serial' else 2 * self.workers)
        self._pool = None
        self._client = None
        self._cluster = None
        if backend == 'processes':
            self._pool = cf.ProcessPoolExecutor(self.workers, mp_context=mp.get_context('spawn'))
        elif backend == 'dask':
            from dask.distributed import Client, LocalCluster
            if scheduler:
                self._client = Client(scheduler)
            else:
                self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                             processes=True, dashboard_address=None)
                self._client = Client(self._cluster)
            self._fn_future = self._client.scatter(fn, broadcast=True)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, float)
        if self.backend == 'serial' and self.n_chunks == 1:
            return np.asarray(self.fn(x))
        parts = np.array_split(x, min(self.n_chunks, len(x)))
        if self.backend == 'serial':
            outs = [self.fn(c) for c in parts]
        elif self.backend == 'processes':
            outs = list(self._pool.map(_call, [self.fn] * len(parts), parts))
        else:
            futs = self._client.map(_call, [self._fn_future] * len(parts), parts, pure=False)
            outs = self._client.gather(futs)
        return np.concatenate(outs)

    def close(self):
        if self._pool is not None:
            self._pool.shutdown()
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
