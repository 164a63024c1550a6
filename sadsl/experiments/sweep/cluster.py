"""Sweeps on Dask: a running scheduler, a ``LocalCluster``, or a batch system (dask-jobqueue).

Everything here imports Dask lazily: without the ``cluster`` extra the CLI says so in one
line (S010, exit 3).  A cluster's ``[cluster]`` table (a TOML file) holds the keyword
arguments of the dask-jobqueue class (``cores``, ``memory``, ``walltime``, ``queue``,
``account``, ``job_extra_directives``, ...; dashes may stand for underscores) plus two
of sadsl's own: ``max_jobs`` (the cluster adapts between 0 and that many jobs) and
``numba_cache_dir`` (``NUMBA_CACHE_DIR`` on the workers).  See docs/cluster.md.
"""

from __future__ import annotations

import difflib
import inspect
import logging
import os
import tomllib
from concurrent.futures import Future
from pathlib import Path
from typing import Any

from ...errors import SweepError
from ...rl.tasks import Task
from ...support.inputs import read_input
from ...support.tomls import loads as toml_loads
from .executors import ExecutorBackend
from .plan import Job
from .worker import execute

__all__ = [
    "JOBQUEUE_KINDS",
    "ClusterConfig",
    "DaskBackend",
    "dask_backend",
    "job_script",
    "read_cluster_config",
]

JOBQUEUE_KINDS = ("slurm", "pbs", "sge", "lsf")
_OWN_KEYS = ("max_jobs", "numba_cache_dir")
_SCHEDULER_PLACEHOLDER = "tcp://SCHEDULER:8786"
# Dask's statistical profiler samples each worker's stack every 10 ms: it slows the
# Python parts of a run by up to 2x (measured; docs/cluster.md).  Off on the workers we start.
NO_PROFILER = {"DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED": "False"}


def _missing_extra(what: str) -> SweepError:
    return SweepError.single(
        "S010",
        f"{what} needs the 'cluster' extra (dask[distributed], dask-jobqueue): "
        "pip install 'sadsl[cluster]'",
    )


def _job_class(kind: str) -> Any:
    try:
        import dask_jobqueue
    except ImportError:
        raise _missing_extra(f"--cluster {kind}") from None
    return {
        "slurm": dask_jobqueue.SLURMCluster,
        "pbs": dask_jobqueue.PBSCluster,
        "sge": dask_jobqueue.SGECluster,
        "lsf": dask_jobqueue.LSFCluster,
    }[kind]


class ClusterConfig:
    """The ``[cluster]`` table: jobqueue keyword arguments and sadsl's own keys."""

    def __init__(self, path: Path, kwargs: dict[str, Any], max_jobs: int, cache: str | None):
        self.path = path
        self.kwargs = kwargs
        self.max_jobs = max_jobs
        self.numba_cache_dir = cache


def _bad(path: Path, message: str, hint: str | None = None) -> SweepError:
    return SweepError.single("S011", f"{path}: {message}", None, hint)


def read_cluster_config(path: str | Path, kind: str) -> ClusterConfig:
    """Read and check ``[cluster]`` of a TOML file for a dask-jobqueue ``kind`` (S011)."""
    p = Path(path)
    try:
        data = toml_loads(read_input(p).decode("utf-8-sig"))
    except OSError as exc:
        raise _bad(p, f"cannot read the cluster configuration: {exc.strerror or exc}") from None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise _bad(p, f"not a valid TOML file: {exc}") from None
    table = data.get("cluster")
    if not isinstance(table, dict):
        raise _bad(p, "no [cluster] table", "add '[cluster]' with cores, memory, walltime...")
    extra = sorted(set(data) - {"cluster"})
    if extra:
        raise _bad(p, f"unknown table or key {extra[0]!r}", "everything goes under [cluster]")
    cls = _job_class(kind)
    known = set(_OWN_KEYS)
    for c in (cls.job_cls.__init__, cls.job_cls.__mro__[1].__init__):
        known |= set(inspect.signature(c).parameters) - {"self", "scheduler", "name"}
    known -= {"config_name", "security", "job_extra", "env_extra", "extra", "header_skip"}
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        name = key.replace("-", "_")
        if name not in known:
            close = difflib.get_close_matches(name, sorted(known), n=1)
            raise _bad(
                p,
                f"[cluster] {key}: not a setting of {cls.__name__}",
                f"did you mean {close[0]!r}?" if close else None,
            )
        kwargs[name] = value
    for need in ("cores", "memory"):
        if need not in kwargs:
            raise _bad(p, f"[cluster] {need} is missing", "e.g. cores = 4, memory = '8GB'")
    if type(kwargs["cores"]) is not int or kwargs["cores"] < 1:
        raise _bad(p, "[cluster] cores must be a whole number of at least 1")
    max_jobs = kwargs.pop("max_jobs", 1)
    if type(max_jobs) is not int or max_jobs < 1:
        raise _bad(p, "[cluster] max_jobs must be a whole number of at least 1")
    cache = kwargs.pop("numba_cache_dir", None)
    if cache is not None and not isinstance(cache, str):
        raise _bad(p, "[cluster] numba_cache_dir must be a string (a directory)")
    kwargs.setdefault("processes", kwargs["cores"])  # one single-threaded worker per core
    prologue = list(kwargs.get("job_script_prologue", []))
    prologue += [f"export {k}={v}" for k, v in NO_PROFILER.items()]
    if cache:
        prologue.append(f"export NUMBA_CACHE_DIR={cache}")
    kwargs["job_script_prologue"] = prologue
    return ClusterConfig(p, kwargs, max_jobs, cache)


def job_script(kind: str, config: ClusterConfig) -> str:
    """The job script that ``--cluster KIND`` submits (the scheduler's address is filled
    in when the sweep starts)."""
    cls = _job_class(kind)
    try:
        job = cls.job_cls(scheduler=_SCHEDULER_PLACEHOLDER, name="sadsl-worker", **config.kwargs)
        return str(job.job_script())
    except (TypeError, ValueError) as exc:
        raise _bad(config.path, f"{cls.__name__} refused the configuration: {exc}") from None


class DaskBackend(ExecutorBackend):
    """A ``distributed.Client`` (and the cluster this backend started, if any)."""

    def __init__(
        self, client: Any, description: str, cluster: Any = None, cache: str | None = None
    ) -> None:
        from distributed import KilledWorker

        super().__init__(client.get_executor(pure=False), description, lost=(KilledWorker,))
        self.client = client
        self.cluster = cluster
        self.numba_cache_dir = cache

    def submit(self, job: Job, task: Task | None) -> Future[dict[str, Any]]:
        # The task travels with the run: workers need no shared file system.
        return self.executor.submit(execute, job, task, self.numba_cache_dir)

    def abort(self) -> None:
        self.executor.shutdown(wait=False)  # cancels what is still outstanding
        self.close()

    def close(self) -> None:
        try:
            self.client.close()
        finally:
            if self.cluster is not None:
                self.cluster.close()


def _client(address: Any, what: str, timeout: float = 20.0) -> Any:
    try:
        from distributed import Client
    except ImportError:
        raise _missing_extra(what) from None
    logs = [
        logging.getLogger(n) for n in logging.root.manager.loggerDict if n.startswith("distributed")
    ]
    levels = [log.level for log in logs]
    for log in logs:  # a refused connection is reported below, once
        log.setLevel(logging.CRITICAL)
    try:
        client = Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError) as exc:
        # The client's cancelled reconnection logs as it is collected: keep it quiet.
        raise SweepError.single(
            "S012",
            f"cannot connect to the Dask scheduler at {address}: {exc}",
            None,
            "start one with 'dask scheduler' and workers with 'dask worker ADDRESS'",
        ) from None
    for log, level in zip(logs, levels, strict=True):
        log.setLevel(level)
    return client


def dask_backend(
    *,
    scheduler: str | None = None,
    cluster: str | None = None,
    config: ClusterConfig | None = None,
    n_workers: int = 2,
    connect_timeout: float = 20.0,
) -> DaskBackend:
    """Connect to ``scheduler``, or start ``cluster`` ("local" or a JOBQUEUE_KINDS kind
    with its ``config``)."""
    cache = os.environ.get("NUMBA_CACHE_DIR")
    if scheduler is not None:
        client = _client(scheduler, "--scheduler", connect_timeout)
        return DaskBackend(client, f"the Dask scheduler at {scheduler}", cache=cache)
    if cluster == "local":
        try:
            from distributed import LocalCluster
        except ImportError:
            raise _missing_extra("--cluster local") from None
        env = {var: "1" for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
        env.update(NO_PROFILER)
        if cache:
            env["NUMBA_CACHE_DIR"] = cache
        import dask

        with dask.config.set({"distributed.worker.profile.enabled": False}):
            local = LocalCluster(
                n_workers=n_workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                env=env,
                silence_logs=logging.CRITICAL,  # teardown chatter of the workers
            )
        client = _client(local, "--cluster local")
        desc = f"a local Dask cluster of {n_workers} workers"
        return DaskBackend(client, desc, local, cache)
    if cluster in JOBQUEUE_KINDS and config is not None:
        cls = _job_class(cluster)
        try:
            jq = cls(**config.kwargs)
        except (TypeError, ValueError) as exc:
            raise _bad(config.path, f"{cls.__name__} refused the configuration: {exc}") from None
        jq.adapt(minimum_jobs=0, maximum_jobs=config.max_jobs)
        client = _client(jq, f"--cluster {cluster}")
        desc = f"{cluster.upper()} jobs (at most {config.max_jobs}) via {jq.scheduler_address}"
        return DaskBackend(client, desc, jq, cache)  # the job script exports its own
    raise ValueError(f"no Dask backend for scheduler={scheduler!r}, cluster={cluster!r}")
