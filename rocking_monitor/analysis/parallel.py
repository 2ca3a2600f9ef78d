"""Run one function over many independent inputs: on local processes (default: every core),
in this process, or on a Dask distributed cluster, with an optional resumable checkpoint.

A checkpoint is a JSON-lines file: a first line with the run's signature, then one line per
finished item (``{"index": i, "result": ...}``). A run started again with the same checkpoint
skips the items already there; one with another signature is refused.
"""

from __future__ import annotations

import json
import os
import pathlib
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context


def read_checkpoint(path: pathlib.Path, signature: str) -> dict[int, object]:
    """The results already in checkpoint ``path`` (ValueError if it is another run's)."""
    done: dict[int, object] = {}
    if not path.exists():
        return done
    with open(path) as f:
        lines = f.read().splitlines()
    if not lines or json.loads(lines[0]).get('signature') != signature:
        raise ValueError(f'checkpoint {path} belongs to another run; remove it or choose '
                         f'another file')
    for line in lines[1:]:
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:
            break  # a line cut short by a kill: that item runs again
        done[entry['index']] = entry['result']
    return done


def run_many(fn: Callable, args: Sequence[tuple], signature: str,
             checkpoint: str | pathlib.Path | None = None, workers: int | None = None,
             scheduler: str | None = None, label: str = 'run',
             on_progress: Callable[[str, float], None] | None = None) -> list:
    """``[fn(*a) for a in args]`` (results JSON-serializable when checkpointed), in parallel:
    ``workers`` local spawned processes (default: all cores; 1 runs here), or the Dask
    cluster at ``scheduler`` (``tcp://host:port``)."""
    results: dict[int, object] = {}
    ck = None
    if checkpoint is not None:
        ck_path = pathlib.Path(checkpoint)
        results = read_checkpoint(ck_path, signature)
        fresh = not ck_path.exists()
        ck = open(ck_path, 'a')
        if fresh:
            ck.write(json.dumps({'signature': signature}) + '\n')
            ck.flush()
    todo = [i for i in range(len(args)) if i not in results]
    total = len(args)

    def done(i: int, res: object) -> None:
        results[i] = res
        if ck is not None:
            ck.write(json.dumps({'index': i, 'result': res}) + '\n')
            ck.flush()
        if on_progress is not None:
            on_progress(label, len(results) / max(total, 1))

    try:
        if scheduler:
            _run_dask(fn, scheduler, todo, [args[i] for i in todo], done)
        elif (workers or os.cpu_count() or 1) == 1 or len(todo) <= 1:
            for i in todo:
                done(i, fn(*args[i]))
        else:
            n = min(workers or os.cpu_count() or 1, len(todo))
            try:
                with ProcessPoolExecutor(n, mp_context=get_context('spawn')) as pool:
                    futures = {pool.submit(fn, *args[i]): i for i in todo}
                    for fut in as_completed(futures):
                        done(futures[fut], fut.result())
            except BrokenProcessPool as err:
                raise RuntimeError(
                    'the worker processes died at start-up: a script that runs a sweep on '
                    'workers (workers != 1) must put it under `if __name__ == "__main__":`, '
                    'since each spawned worker imports the script') from err
    finally:
        if ck is not None:
            ck.close()
    return [results[i] for i in range(total)]


def _run_dask(fn: Callable, scheduler: str, todo: list[int], args: list, done) -> None:
    from distributed import Client
    from distributed import as_completed as dask_completed
    with Client(scheduler, timeout='20s') as client:
        futures = client.map(fn, *zip(*args), pure=False)
        index = {f.key: i for f, i in zip(futures, todo)}
        for fut in dask_completed(futures):
            done(index[fut.key], fut.result())
