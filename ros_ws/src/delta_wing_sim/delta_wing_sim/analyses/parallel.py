"""Parameter studies on Dask: a LocalCluster (default 2 workers) or an existing scheduler.

``map_chunks(fn, chunks, ...)`` submits fn(chunk) per chunk and shows a rich
progress bar (on stderr) while they complete; results come back in chunk order.  Tasks build
their own plant (cached structural model and eigen-analysis on disk), so nothing
but plain parameters crosses the wire.
"""
from __future__ import annotations

import logging
from contextlib import contextmanager


@contextmanager
def dask_client(scheduler: str | None = None, n_workers: int = 2):
    """A dask.distributed Client on ``scheduler`` or on a new LocalCluster (processes, 1 thread)."""
    from dask.distributed import Client, LocalCluster
    if scheduler:
        client = Client(scheduler)
        try:
            yield client
        finally:
            client.close()
        return
    # the workers' own log lines (a task cancelled by Ctrl-C, a failed task: its error comes back
    # through the future and is reported once, by the command) stay off the user's terminal
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.CRITICAL)
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def map_chunks(client, fn, chunks, label: str = "tasks", progress: bool = True) -> list:
    """fn(chunk) for every chunk on the cluster, with a progress bar; ordered results."""
    from dask.distributed import as_completed
    futures = [client.submit(fn, c, pure=False) for c in chunks]
    index = {f.key: i for i, f in enumerate(futures)}
    out = [None] * len(futures)
    if progress:
        from rich.console import Console
        from rich.progress import Progress
        with Progress(console=Console(stderr=True), transient=True) as bar:
            task = bar.add_task(label, total=len(futures))
            for f in as_completed(futures):
                out[index[f.key]] = f.result()
                bar.advance(task)
    else:
        for f in as_completed(futures):
            out[index[f.key]] = f.result()
    return out


def split(items, n_chunks: int) -> list:
    """items in n_chunks interleaved chunks (balances cost that grows with the index)."""
    items = list(items)
    n = max(1, min(n_chunks, len(items)))
    return [items[i::n] for i in range(n)]
