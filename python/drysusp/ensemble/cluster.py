"""Where the members run: a local Dask cluster sized to the machine, or an existing scheduler,
and the progress lines."""

from __future__ import annotations

import logging
import os
import sys
import time
from collections.abc import Mapping
from typing import Any

from .plan import EnsembleError

# --- running on Dask -----------------------------------------------------------------------------


def available_cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _local_cluster_config() -> Any:
    """Dask config for the local cluster's workers, as a context around its start.

    Workers start through "forkserver" (half of "spawn"'s start-up time, and as safe: they fork
    from a clean server process) unless DASK_DISTRIBUTED__WORKER__MULTIPROCESSING_METHOD says
    otherwise; the worker's statistical profiler is off (it samples the member's Python stack
    every 10 ms, which tells nothing about a run that spends its time in Rust).
    """
    import multiprocessing

    import dask

    config: dict[str, Any] = {"distributed.worker.profile.enabled": False}
    if (
        not os.environ.get("DASK_DISTRIBUTED__WORKER__MULTIPROCESSING_METHOD")
        and "forkserver" in multiprocessing.get_all_start_methods()
    ):
        config["distributed.worker.multiprocessing-method"] = "forkserver"
    return dask.config.set(config)


class Cluster:
    """A Dask client: a new LocalCluster of worker processes, or an existing scheduler."""

    def __init__(
        self, workers: int | None, scheduler: str | None, tasks: int, threads_per_member: int | None
    ) -> None:
        from distributed import Client, LocalCluster

        self.cluster = None
        cores = available_cores()
        if scheduler is not None:
            self.client = Client(scheduler, timeout="30s")
            info = self.client.scheduler_info()
            slots = sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values())
            if slots < 1:
                self.client.close()
                raise EnsembleError(f"scheduler: the cluster at {scheduler} has no workers")
            self.slots = slots
            self.threads = threads_per_member or 1
            self.where = (
                f"scheduler {scheduler} ({len(info.get('workers', {}))} workers, {slots} threads)"
            )
        else:
            n = workers if workers is not None else max(1, min(cores, tasks))
            self.threads = threads_per_member or max(1, cores // n)
            with _local_cluster_config():
                self.cluster = LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
            self.client = Client(self.cluster)
            self.slots = n
            self.where = f"local cluster of {n} worker process{'es' if n != 1 else ''}, {self.threads} thread(s) per member"

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


class _Progress:
    def __init__(self, enabled: bool, total: int, skipped: int, slots: int) -> None:
        self.enabled = enabled and sys.stderr is not None
        self.total, self.todo, self.slots = total, total - skipped, slots
        self.done = skipped
        self.failed = 0
        self.ran = 0
        self.started = time.perf_counter()

    def note(self, text: str) -> None:
        if self.enabled:
            print(f"ensemble: {text}", file=sys.stderr, flush=True)

    def member(self, row: Mapping[str, Any]) -> None:
        self.done += 1
        self.ran += 1
        self.failed += row["status"] != "finished"
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.started
        waiting = self.todo - self.ran
        running = min(self.slots, waiting)
        left = elapsed / self.ran * waiting
        message = f" ({row['message'][:120]})" if row["status"] != "finished" else ""
        print(
            f"ensemble: {row['id']} {row['status']} in {row['wall_time_s']:.1f} s{message}; "
            f"{self.done}/{self.total} done, {self.failed} failed, {running} running, {waiting - running} waiting; "
            f"{elapsed:.0f} s elapsed, about {left:.0f} s left",
            file=sys.stderr,
            flush=True,
        )
