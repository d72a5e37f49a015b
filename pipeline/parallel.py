"""Run many independent experiment runs: in this process, in local processes, or on Dask.

``map_runs(fn, items)`` returns ``[fn(item) for item in items]`` in order, with a progress
bar. ``workers > 1`` uses a local process pool; ``scheduler`` (an address such as
``tcp://10.0.0.5:8786``) sends the same runs to a Dask distributed cluster, whose workers
must have this package installed. ``fn`` must be a module-level function (picklable).
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor, as_completed

from uavplan.pipeline.progress import progress


def map_runs(fn, items: list, *, workers: int = 1, scheduler: str | None = None, desc: str = "runs") -> list:
    """``[fn(item) for item in items]`` in order, with a progress bar: here, in local processes or on Dask.

    Parameters
    ----------
    fn : callable
        A module-level (picklable) function.
    items : list
        Its arguments.
    workers : int
        Worker processes (1: in this process).
    scheduler : str, optional
        A Dask scheduler address (``tcp://host:8786``) to run on; None: local.
    desc : str
        The progress bar's label.

    Returns
    -------
    list
        The results, in the order of ``items``.

    Raises
    ------
    InputError
        ``scheduler`` given without dask distributed installed.
    """
    if scheduler:
        try:
            from distributed import Client
            from distributed import as_completed as dask_completed
        except ImportError:
            from uavplan.mapping.errors import InputError

            raise InputError(
                "needs dask distributed: pip install 'uavplan[cluster]'", "command line", "--scheduler"
            ) from None
        with Client(scheduler) as client:
            futures = client.map(fn, items, pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            out = [None] * len(items)
            for f in progress(dask_completed(futures), total=len(items), desc=desc, unit="run"):
                out[index[f.key]] = f.result()
            return out
    if workers <= 1:
        return [fn(item) for item in progress(items, desc=desc, unit="run")]
    out = [None] * len(items)
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(fn, item): i for i, item in enumerate(items)}
        for f in progress(as_completed(futures), total=len(items), desc=desc, unit="run"):
            out[futures[f]] = f.result()
    return out
