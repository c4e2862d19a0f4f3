"""A verified batch study as a pipeline: while the CFD runs of one airfoil go on, the next is optimised."""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from tqdm.auto import tqdm

from aero_opt.study import optimise, verify
from aero_opt.study.context import StudyContext
from aero_opt.study.report import finish_airfoil


def wait_for_one_more(pending: dict[int, tuple[dict, list]]) -> None:
    """Block until one more of the pending CFD futures ends.

    Only the futures still running are waited on: ``concurrent.futures.wait`` with ``FIRST_COMPLETED``
    returns at once when any future given is already done, so waiting on an airfoil whose first run has
    ended while its second goes on would spin a core that the solvers need.
    """
    import concurrent.futures as cf

    running = [f for _, fs in pending.values() for f in fs if not f.done()]
    if running:
        cf.wait(running, return_when=cf.FIRST_COMPLETED)


def run_batch_verified(ctx: StudyContext, folders: list[tuple[str, Path]], progress: bool) -> list[dict]:
    """A verified batch as a pipeline: while the CFD runs of one airfoil go on (``verify.workers`` at once,
    across airfoils), the next airfoil is already encoded and optimised, so no core waits for the slowest
    run of an airfoil. Each airfoil is finished as soon as both its runs are; returns the rows in order."""
    rows: list[dict | None] = [None] * len(folders)
    pending: dict[int, tuple[dict, list]] = {}
    todo = [i for i, (_, folder) in enumerate(folders) if not (folder / "summary.json").is_file()]
    for i, (_, folder) in enumerate(folders):
        if i not in todo:
            rows[i] = json.loads((folder / "summary.json").read_text())
    bar = tqdm(total=2 * len(todo), desc=f"{ctx.cfg.name}: CFD runs", unit="run", disable=not progress or not todo)

    def collect(block: bool) -> None:
        while pending:
            ready = [i for i, (_, fs) in pending.items() if all(f.done() for f in fs)]
            if not ready and block:
                wait_for_one_more(pending)
                continue
            if not ready:
                return
            for i in ready:
                stage, fs = pending.pop(i)
                rows[i] = finish_airfoil(ctx, folders[i][1], stage, tuple(f.result() for f in fs))

    pool = ThreadPoolExecutor(max(1, ctx.cfg.verify.workers))
    try:
        for i in todo:
            spec, folder = folders[i]
            stage = optimise.optimise_design(ctx, spec, folder, progress)
            fs = verify.submit_verify(pool, ctx, folder, spec)
            for f in fs:
                f.add_done_callback(lambda _f: bar.update(1))
            pending[i] = (stage, fs)
            collect(block=False)
        collect(block=True)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)  # queued runs never start; finished ones are on disk
        raise
    finally:
        bar.close()
    pool.shutdown()
    return rows
