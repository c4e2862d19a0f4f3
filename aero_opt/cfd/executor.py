"""Run many CFD jobs: a local process pool, or a dask.distributed cluster.

Every finished job is committed to a :class:`SampleStore` by the coordinating
process as soon as it ends; jobs already in the store are skipped, so a
restarted batch finishes the rest.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass, field
from pathlib import Path

from tqdm.auto import tqdm

from aero_opt.cfd.conditions import SolverControls, make_conditions
from aero_opt.cfd.result import CFDResult, CFDStatus
from aero_opt.cfd.store import SampleStore
from aero_opt.errors import CFDError, ConfigError, MeshError
from aero_opt.openfoam_env import die_with_parent


@dataclass(frozen=True)
class CFDJob:
    """One run: a mesh source, a case and its settings.

    Attributes:
        mesh: ``template:NAME`` or a path to a ``mesh.npz`` file.
        case: ``euler`` or ``rans``.
        conditions: Keyword values for the case's conditions (e.g. ``{"alpha": 2.0}``).
        controls: Overrides of the case's default solver controls.
        key: Unique name in the store (derived from the settings when empty).
    """

    mesh: str
    case: str
    conditions: dict = field(default_factory=dict)
    controls: dict = field(default_factory=dict)
    key: str = ""

    def __post_init__(self) -> None:
        if not self.key:
            blob = json.dumps([self.mesh, self.case, self.conditions, self.controls], sort_keys=True)
            object.__setattr__(self, "key", hashlib.sha1(blob.encode()).hexdigest()[:16])


def load_job_mesh(source: str):
    from aero_opt.mesh.model import load_mesh
    from aero_opt.mesh.templates import build_template

    if source.startswith("template:"):
        return build_template(source.split(":", 1)[1])
    path = Path(source)
    if not path.exists():
        raise MeshError(f"{source}: no such mesh file (expected template:NAME or a mesh.npz path)")
    return load_mesh(path)


def run_job(job_dict: dict) -> str:
    """Run one job (in a worker process); returns the result as JSON. Never raises for CFD failures."""
    from aero_opt.cfd.runner import run_cfd
    from aero_opt.errors import AeroOptError

    job = CFDJob(**job_dict)
    try:
        conditions = make_conditions(job.case, **job.conditions)
        defaults = asdict(conditions.default_controls())
        controls = SolverControls(**{**defaults, **job.controls})
        result = run_cfd(load_job_mesh(job.mesh), conditions, controls, keep_case="on_failure")
    except AeroOptError as exc:
        result = CFDResult(status=CFDStatus.FAILED, case=job.case, conditions=dict(job.conditions), reason=str(exc))
    return result.to_json()


def run_batch(jobs: Iterable[CFDJob], store: SampleStore, workers: int = 1, scheduler: str | None = None,
              progress: bool = True) -> dict[str, int]:  # fmt: skip
    """Run the jobs not yet in ``store``; returns counts ``done``/``failed``/``skipped``.

    Args:
        jobs: The batch.
        store: Where each result is committed as it finishes.
        workers: Local worker processes (ignored with ``scheduler``).
        scheduler: Address of a dask.distributed scheduler (``tcp://host:port``), or a
            ``distributed.Client``-compatible object, to run on a cluster instead.
    """
    jobs = list(jobs)
    keys = [j.key for j in jobs]
    if len(set(keys)) != len(keys):
        raise ConfigError("the batch lists the same job twice (equal settings or keys)")
    if workers < 1:
        raise ConfigError(f"expected a positive integer for workers (got {workers})")
    finished = store.keys()
    todo = [j for j in jobs if j.key not in finished]
    counts = {"done": 0, "failed": 0, "skipped": len(jobs) - len(todo)}
    bar = tqdm(total=len(todo), desc="CFD batch", unit="case", disable=not progress)

    def record(key: str, text: str) -> None:
        result = CFDResult.from_json(text)
        store.put_result(key, result)
        counts["done" if result.ok else "failed"] += 1
        bar.update(1)
        bar.set_postfix(done=counts["done"], failed=counts["failed"], remaining=len(todo) - counts["done"] - counts["failed"])

    try:
        execute([(j.key, asdict(j)) for j in todo], run_job, record, workers=workers, scheduler=scheduler)
    finally:
        bar.close()
    return counts


SCHEDULER_TIMEOUT_S = 10  # seconds to reach a dask scheduler before giving up with one line


def execute(tasks: list[tuple[str, dict]], fn: Callable[[dict], str], on_done: Callable[[str, str], None],
            workers: int = 1, scheduler=None) -> None:  # fmt: skip
    """Run ``fn(payload)`` for every ``(key, payload)``; ``on_done(key, text)`` in this process as each ends.

    ``fn`` must be a picklable top-level function returning text (JSON) and must not raise for
    expected failures. Local processes by default; a dask.distributed cluster when ``scheduler``
    is an address (``tcp://host:port``) or a ``Client``.
    """
    if scheduler is not None:
        from distributed import Client, as_completed

        if isinstance(scheduler, str):
            try:
                client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
            except (OSError, TimeoutError, ValueError) as exc:
                first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                raise CFDError(f"--scheduler {scheduler}: cannot reach the dask scheduler ({first})") from None
        else:
            client = scheduler
        try:
            futures = {client.submit(fn, payload, key=f"aero-opt-{key}", pure=False): key for key, payload in tasks}
            for fut in as_completed(futures):
                on_done(futures[fut], fut.result())
        finally:
            if isinstance(scheduler, str):
                client.close()
        return
    if workers == 1:
        for key, payload in tasks:
            on_done(key, fn(payload))
        return
    with ProcessPoolExecutor(max_workers=workers, initializer=die_with_parent) as pool:
        pending = {pool.submit(fn, payload): key for key, payload in tasks}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                on_done(pending.pop(fut), fut.result())


def read_job_list(path: str | Path, case: str, conditions: dict, controls: dict) -> list[CFDJob]:
    """Parse a batch list: one job per line, ``MESH [key=value ...]``; ``#`` starts a comment.

    ``id=NAME`` sets the job key; ``max_iter``/``wall_time``/... set controls; other keys set conditions.
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the job list ({exc.strerror})") from None
    control_keys = set(SolverControls.__dataclass_fields__)
    jobs = []
    for lineno, line in enumerate(lines, start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        mesh, *pairs = text.split()
        cond, ctrl, key = dict(conditions), dict(controls), ""
        for pair in pairs:
            name, sep, value = pair.partition("=")
            if not sep:
                raise ConfigError(f"{path}:{lineno}: expected key=value (got {pair!r})")
            if name == "id":
                key = value
                continue
            try:
                num = float(value)
            except ValueError:
                raise ConfigError(f"{path}:{lineno}: expected a number for {name} (got {value!r})") from None
            target = ctrl if name in control_keys else cond
            target[name] = int(num) if name in control_keys and name not in ("cd_tol", "cd_abs_tol", "wall_time") else num
        jobs.append(CFDJob(mesh=mesh, case=case, conditions=cond, controls=ctrl, key=key))
    if not jobs:
        raise ConfigError(f"{path}: the job list is empty")
    return jobs
