"""Where a sweep's batches run: in this process (:func:`serial`), on a local process pool
(:func:`pool`, :mod:`concurrent.futures`) or on a dask.distributed cluster (:func:`dask`,
``--scheduler tcp://HOST:PORT`` or ``local``).  Each returns an :class:`Executor`: submit a
batch, wait for finished ones, close (cancelling what is left on an interrupt)."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass

from . import worker
from .grid import SweepError

CONNECT_TIMEOUT = "10s"     # to reach a --scheduler tcp://... address
_MP_KEY = "distributed.worker.multiprocessing-method"


@dataclass(frozen=True)
class Executor:
    """``submit(batch) -> future``, ``wait(futures) -> the finished ones``, ``close(cancel=False)``,
    and the number of batches it runs at once (``workers``)."""

    submit: Callable
    wait: Callable
    close: Callable
    workers: int


def serial(base_json: str) -> Executor:
    """Batches run here, one at a time, when submitted (``--workers 1``, or a sweep of one batch)."""

    def submit(b) -> Future:
        f: Future = Future()
        f.set_result(worker.run_batch(base_json, b))   # an error in a batch is a bug: it propagates
        return f

    return Executor(submit, lambda fs: set(fs), lambda cancel=False: None, 1)


def pool(workers: int, base_json: str, warm) -> Executor:
    """A local process pool: forked workers (Linux) inherit the prepared sweep process; others
    prepare themselves (:func:`compare.sweep.worker.prepare_worker`)."""
    import concurrent.futures as cf
    import multiprocessing as mp

    method = "fork" if "fork" in mp.get_all_start_methods() and sys.platform == "linux" else "spawn"
    ex = cf.ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context(method),
                                initializer=worker.pool_worker_init, initargs=(base_json, warm, method))

    def close(cancel: bool = False) -> None:
        ex.shutdown(wait=not cancel, cancel_futures=cancel)

    def wait(fs):
        return cf.wait(fs, return_when=cf.FIRST_COMPLETED).done

    return Executor(lambda b: ex.submit(worker.run_batch, base_json, b), wait, close, workers)


def dask(workers: int, base_json: str, warm, scheduler: str) -> Executor:
    """A dask.distributed cluster at ``scheduler`` (``"local"``: a LocalCluster of ``workers``
    processes started here); a worker plugin prepares workers that were not forked from here."""
    try:
        import distributed
    except ImportError:
        raise SweepError("--scheduler needs dask.distributed: pip install 'tubeflow[sweep]'") from None
    import logging

    cluster = None
    try:
        if scheduler == "local":
            import dask

            # forked workers inherit the imported solver and its tables (spawn: ~1.5 s more per
            # sweep); an explicit DASK_DISTRIBUTED__WORKER__MULTIPROCESSING_METHOD wins
            method = "fork" if sys.platform == "linux" else dask.config.get(_MP_KEY)
            if "DASK_DISTRIBUTED__WORKER__MULTIPROCESSING_METHOD" in os.environ:
                method = dask.config.get(_MP_KEY)
            with dask.config.set({_MP_KEY: method}):
                cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                                   dashboard_address=None, silence_logs=logging.ERROR)
            client = distributed.Client(cluster)
            forked = method == "fork"
        else:
            client = distributed.Client(scheduler, timeout=CONNECT_TIMEOUT)
            forked = False
    except (OSError, TimeoutError, ValueError) as e:
        if cluster is not None:
            cluster.close()
        raise SweepError(f"--scheduler {scheduler}: cannot connect ({worker.error_text(e)})") from None
    if not forked:   # forked LocalCluster workers inherit the prepared process (as the pool's do)
        plugin = worker.plugin_class()(base_json, warm, cluster is not None)
        if hasattr(client, "register_plugin"):
            client.register_plugin(plugin)
        else:  # pragma: no cover - older distributed
            client.register_worker_plugin(plugin)

    def close(cancel: bool = False) -> None:
        client.close()
        if cluster is not None:
            cluster.close()

    def submit(b):
        return client.submit(worker.run_batch, base_json, b, pure=False)

    def wait(fs):
        return distributed.wait(list(fs), return_when="FIRST_COMPLETED").done

    return Executor(submit, wait, close, workers)
