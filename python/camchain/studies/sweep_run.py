"""Run the cases of a sweep: validate them all, then hand the unfinished ones
to Dask workers (a local cluster of worker processes, or a running
``dask scheduler`` given by address), record each as it finishes, and show
progress on stderr."""

from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from camchain.config.base import ConfigError
from camchain.studies.sweep_case import CaseJob, CaseOutcome, compile_case, run_case
from camchain.studies.sweep_grid import Grid, Source, case_config
from camchain.studies.sweep_store import SweepStore


@dataclass
class SweepReport:
    """What a sweep did: cases run now, skipped (finished before), lost."""

    ran: list[int] = field(default_factory=list)
    skipped: list[int] = field(default_factory=list)
    failed: list[int] = field(default_factory=list)
    lost: list[int] = field(default_factory=list)
    wall_time: float = 0.0
    cpu_time: float = 0.0


def default_workers() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


def check_case(job: CaseJob) -> str:
    """The error of building the case's drive, or "" (run on a worker)."""
    try:
        compile_case(job)
    except ConfigError as exc:
        return str(exc)
    return ""


class Progress:
    """Cases done, failed, left and time to go, on one stderr line per case."""

    def __init__(self, total: int, done_before: int, enabled: bool = True):
        self.total = total
        self.done = done_before
        self.failed = 0
        self.started = time.perf_counter()
        self.finished_now = 0
        self.enabled = enabled

    def update(self, outcome: CaseOutcome, title: str) -> None:
        self.done += 1
        self.finished_now += 1
        self.failed += outcome.status != "ok"
        left = self.total - self.done
        elapsed = time.perf_counter() - self.started
        eta = elapsed / self.finished_now * left
        if not self.enabled:
            return
        what = "" if outcome.status == "ok" else f" {outcome.status.upper()}: {outcome.error}"
        print(
            f"sweep: {self.done}/{self.total} done, {self.failed} failed, {left} left, "
            f"{_duration(eta)} to go | {title} ({outcome.wall_time:.1f} s){what}",
            file=sys.stderr,
            flush=True,
        )


def _duration(seconds: float) -> str:
    if seconds < 60:
        return f"{seconds:.0f} s"
    return f"{math.floor(seconds / 60)} min {seconds % 60:02.0f} s"


def _client(workers: int, scheduler: str | None):
    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError) as exc:
            raise ConfigError(f"--scheduler {scheduler}: no Dask scheduler there ({exc})") from None
    cluster = LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=40,
    )
    return Client(cluster), cluster


def run_sweep(
    grid: Grid,
    source: Source,
    revs: float,
    out: Path,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    identity: dict | None = None,
    max_steps: float = math.inf,
) -> tuple[SweepStore, SweepReport]:
    """Run the unfinished cases of `grid`, recording each in `out` as it finishes."""
    jobs = [
        CaseJob(source, tuple(grid.axes), case, revs, max_steps=max_steps) for case in grid.cases
    ]
    for job in jobs:  # the schema first: quick, and before any worker starts
        case_config(source.data, list(grid.axes), job.case, source.label)
    store = SweepStore(out, grid, identity or {})
    finished = store.finished()
    report = SweepReport(skipped=sorted(finished))
    todo = [j for j in jobs if j.case.index not in finished]
    bar = Progress(len(jobs), len(finished), progress)
    if progress and finished:
        print(
            f"sweep: resuming in {out}: {len(finished)} of {len(jobs)} cases finished before",
            file=sys.stderr,
        )
    start = time.perf_counter()
    if todo:
        _execute(todo, workers or default_workers(), scheduler, store, bar, report)
    report.wall_time = time.perf_counter() - start
    return store, report


def _execute(todo, workers, scheduler, store, bar, report) -> None:
    from dask.distributed import as_completed
    from distributed import KilledWorker

    client, cluster = _client(workers, scheduler)
    try:
        # Every drive assembled (on the workers) before any case runs.
        errors = [e for e in client.gather(client.map(check_case, todo, pure=False)) if e]
        if errors:
            more = f" (and {len(errors) - 3} more)" if len(errors) > 3 else ""
            raise ConfigError("\n".join(errors[:3]) + more)
        store.create()
        futures = {client.submit(run_case, job, pure=False): job for job in todo}
        for future in as_completed(futures):
            job = futures[future]
            try:
                outcome = future.result()
            except KilledWorker:
                # Its workers died under it: not recorded, so a rerun runs it again.
                report.lost.append(job.case.index)
                print(f"sweep: {job.case.title}: lost with its worker", file=sys.stderr)
                continue
            store.record(outcome)
            report.ran.append(outcome.index)
            report.cpu_time += outcome.cpu_time
            if outcome.status != "ok":
                report.failed.append(outcome.index)
            bar.update(outcome, job.case.title)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
