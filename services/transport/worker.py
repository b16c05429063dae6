"""An RQ worker for rotoropt jobs, with a heartbeat the optimizer service trusts.

The worker runs jobs in its own process (RQ's ``SimpleWorker``: no fork per
job, so the queue overhead of a short job stays in milliseconds) while a small
heartbeat process writes its name and the time into a sorted set every
second. A worker whose heartbeat is older than the service's ``worker_ttl_s``
is dead; the job it held is lost and is enqueued again from the store.

It runs only the job functions and callbacks of its
:class:`~services.transport.allow_list.AllowList`, whatever a job in Redis
names (:class:`RotorWorker`).
"""

import importlib
import logging
import multiprocessing
import os
import signal
import socket
import time
import uuid

from redis.exceptions import RedisError
from rq import Queue, SimpleWorker
from rq.executions import Execution
from rq.utils import now
from rq.worker import WorkerStatus

from services.transport.allow_list import AllowList
from services.transport.backend import DEFAULT_QUEUE, QueueUnavailable
from services.transport.redis_queue import HEARTBEAT_S, RQBackend

log = logging.getLogger("rotoropt.worker")

#: RQ's own worker heartbeat (its key in Redis) is sent at most this often, s.
RQ_HEARTBEAT_S = 1.0
#: Imported before the first job, so that no import runs under a job's time limit.
PRELOAD = ("services.transport.jobs",)


def stopped(pid: int) -> bool:
    """Whether process ``pid`` is stopped (SIGSTOP, a debugger): Linux ``/proc``; False
    where that cannot be read."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            stat = f.read()
    except OSError:
        return False
    return stat[stat.rfind(b")") + 2 : stat.rfind(b")") + 3] in (b"T", b"t")


def _beat(url: str, key: str, name: str, parent: int, period_s: float) -> None:
    """Heartbeat process: write ``name`` and the time into ``key`` while ``parent`` runs.

    A separate process, so that a job holding the GIL (compiled numerics) can
    never starve it; it exits within one period when its worker dies, and
    stops beating while its worker is stopped (frozen with SIGSTOP), so that
    a frozen worker's job is declared lost like a dead one's. A worker hung
    in any other way is caught by the optimizer service's job deadline
    (:class:`~services.transport.redis_queue.RQBackend`).
    """
    from redis import Redis
    from redis.exceptions import RedisError

    connection = Redis.from_url(url, socket_timeout=5, socket_connect_timeout=5)
    while os.getppid() == parent:
        now = time.time()
        if stopped(parent):
            time.sleep(period_s)
            continue
        try:
            pipe = connection.pipeline()
            pipe.zadd(key, {name: now})
            pipe.zremrangebyscore(key, "-inf", now - 3600)
            pipe.execute()
        except (RedisError, OSError):
            pass
        time.sleep(period_s)


class JobStopped(Exception):
    """Raised in a running job that RQ's stop-job command stops."""


#: The signal by which RQ's command thread interrupts the job running in the main thread.
STOP_SIGNAL = signal.SIGUSR1


class RotorWorker(SimpleWorker):
    """RQ's ``SimpleWorker`` that runs only the jobs its allow-list permits.

    RQ's ``stop-job`` command (``rq.command.send_stop_job_command``) stops
    the running job: ``SimpleWorker`` has no work horse to kill, so the
    command thread signals this process and the job raises
    :class:`JobStopped` (marked ``stopped``; the worker takes the next job).

    Parameters
    ----------
    allow_list : AllowList
        The job functions and callbacks this worker runs; any other job is
        marked failed with the reason, nothing it names imported or called.
    *args, **kwargs
        As ``rq.SimpleWorker``.
    """

    def __init__(self, *args, allow_list: AllowList, **kwargs):
        super().__init__(*args, **kwargs)
        self.allow_list = allow_list
        self._performing: str | None = None
        self._preparing = None
        signal.signal(STOP_SIGNAL, self._stop_job)

    def kill_horse(self, sig=None):
        """Stop the job a stop-job command named, if it is the one running."""
        if self._stopped_job_id is not None and self._stopped_job_id == self._performing:
            os.kill(os.getpid(), STOP_SIGNAL)

    def _stop_job(self, _signum, _frame):
        if self._performing is not None and self._performing == self._stopped_job_id:
            raise JobStopped(f"job {self._performing} stopped on request")

    # Round trips around a job: RQ makes nine from its fetch of a job to the
    # announcement of its end (the heartbeat's three commands, the execution's and the
    # job's bookkeeping in two transactions, the job's heartbeat after it returns); each
    # waits for Redis and then for this process to be scheduled again, which on a loaded
    # machine is most of a short job's queue overhead. These make it four: the fetch,
    # one heartbeat, one transaction, the announcement.

    def heartbeat(self, timeout=None, pipeline=None):
        """RQ's worker heartbeat, in one round trip when no pipeline is given, and none
        when the last one is younger than :data:`RQ_HEARTBEAT_S` and no longer time to
        live is asked (RQ beats before and after each wait for a job, and again before
        the job runs; its key lives ``worker_ttl`` + 60 s). Liveness as the optimizer
        service judges it comes from the heartbeat process, not from these."""
        if pipeline is not None:
            super().heartbeat(timeout, pipeline=pipeline)
            return
        last = self.last_heartbeat
        if timeout is None and last is not None and \
                (now() - last).total_seconds() < RQ_HEARTBEAT_S:
            return
        with self.connection.pipeline() as own:
            super().heartbeat(timeout, pipeline=own)
            own.execute()

    def prepare_execution(self, job):
        """RQ's execution record, sent with the job's bookkeeping in
        :meth:`prepare_job_execution` (one transaction instead of two)."""
        pipeline = self.connection.pipeline()
        execution = Execution.create(
            job, self.get_heartbeat_ttl(job), pipeline=pipeline, worker_name=self.name
        )
        self.executions[execution.id] = execution
        self.set_state(WorkerStatus.BUSY, pipeline=pipeline)
        self._preparing = pipeline
        return execution

    def prepare_job_execution(self, job, remove_from_intermediate_queue: bool = False) -> None:
        """RQ's bookkeeping before a job runs, in the transaction that records its execution."""
        pipeline, self._preparing = self._preparing or self.connection.pipeline(), None
        with pipeline:
            ttl = self.get_heartbeat_ttl(job)
            self.heartbeat(ttl, pipeline=pipeline)
            job.heartbeat(now(), ttl, pipeline=pipeline)
            job.prepare_for_execution(self.name, pipeline=pipeline)
            pipeline.persist(job.key)
            if remove_from_intermediate_queue:
                pipeline.lrem(Queue(job.origin, connection=self.connection)
                              .intermediate_queue_key, 1, job.id)
            pipeline.execute()

    def handle_execution_ended(self, job, queue, heartbeat_ttl):
        """The job's end time and heartbeat, set without RQ's round trip before the end
        is announced (the heartbeat is saved with a finished job; RQ reads it nowhere)."""
        job.ended_at = job.last_heartbeat = now()

    def perform_job(self, job, queue, execution) -> bool:
        self._performing = job.id
        try:
            return super().perform_job(job, queue, execution)
        finally:
            self._performing = None

    def dequeue_job_and_maintain_ttl(self, timeout, max_idle_time=None):
        """The next job; a job hash that cannot be read is skipped with a warning."""
        while True:
            try:
                return super().dequeue_job_and_maintain_ttl(timeout, max_idle_time)
            except (RedisError, OSError):
                raise
            except Exception as err:
                job_id = getattr(err, "job_id", None)
                if job_id is None:
                    raise
                log.warning("skipped malformed job %s: %s", job_id, _first_line(err))
                queue = getattr(err, "queue", None)
                if queue is not None:
                    self.connection.lrem(queue.intermediate_queue_key, 0, job_id)

    def run_maintenance_tasks(self):
        """RQ's registry cleaning; a malformed job hash met there is logged, not fatal."""
        try:
            super().run_maintenance_tasks()
        except (RedisError, OSError):
            raise
        except Exception as err:
            log.warning("registry maintenance: %s", _first_line(err))
            self.last_cleaned_at = now()

    def handle_payload(self, message):
        """A command sent to this worker (RQ's pubsub); a malformed one is ignored."""
        try:
            super().handle_payload(message)
        except Exception as err:
            log.warning("ignored malformed worker command: %s", _first_line(err))

    def execute_job(self, job, queue):
        refusal = self.allow_list.refusal(job)
        if refusal is None:
            super().execute_job(job, queue)
            return
        log.warning("refused job %s: %s", job.id, refusal)
        self.connection.lrem(queue.intermediate_queue_key, 0, job.id)
        try:
            self.handle_job_failure(
                job, queue, exc_string=f"refused by worker {self.name}: {refusal}"
            )
        except (RedisError, OSError):
            raise
        except Exception as err:  # a hash too broken to mark failed stays as it is
            log.warning("could not mark job %s failed: %s", job.id, _first_line(err))
        self.set_state(WorkerStatus.IDLE)


def _first_line(err: BaseException) -> str:
    lines = str(err).strip().splitlines()
    return f"{type(err).__name__}: {lines[0]}" if lines else type(err).__name__


def worker_name() -> str:
    """A unique worker name: host, process id and a random suffix."""
    return f"{socket.gethostname()}-{os.getpid()}-{uuid.uuid4().hex[:6]}"


def run_worker(
    redis_url: str,
    queue: str = DEFAULT_QUEUE,
    burst: bool = False,
    heartbeat_s: float = HEARTBEAT_S,
    allow: tuple[str, ...] = (),
) -> bool:
    """Work on the queue until stopped (or, with ``burst``, until it is empty).

    Parameters
    ----------
    redis_url : str
        Redis URL.
    queue : str
        Queue name, as given to the optimizer service.
    burst : bool
        Stop when the queue is empty.
    heartbeat_s : float
        Period of the liveness heartbeat.
    allow : tuple of str
        Dotted names of job functions allowed beside
        :data:`services.transport.jobs.EVALUATE`.

    Returns
    -------
    bool
        Whether any job was performed.
    """
    from redis.exceptions import ConnectionError as RedisConnectionError
    from redis.exceptions import TimeoutError as RedisTimeoutError
    allow_list = AllowList().with_functions(allow)
    for module in PRELOAD:
        importlib.import_module(module)
    backend = RQBackend(redis_url, queue=queue)
    backend.ping()
    name = worker_name()
    heartbeat = multiprocessing.get_context("fork").Process(
        target=_beat,
        args=(redis_url, backend.heartbeat_key(), name, os.getpid(), heartbeat_s),
        daemon=True,
        name="rotoropt-heartbeat",
    )
    heartbeat.start()
    wait_until_alive(backend, name)
    try:
        while True:
            worker = RotorWorker(
                [backend.queue],
                connection=backend.connection,
                serializer=backend.serializer,
                name=name,
                allow_list=allow_list,
            )
            try:
                return worker.work(burst=burst, logging_level="WARNING", with_scheduler=False)
            except (RedisConnectionError, RedisTimeoutError) as err:
                log.warning("lost Redis (%s); waiting for it to come back", err)
                _wait_for_redis(backend, heartbeat_s)
                backend._redis(backend.connection.delete, worker.key)
    finally:
        heartbeat.terminate()
        try:
            backend._redis(backend.connection.zrem, backend.heartbeat_key(), name)
        except QueueUnavailable:
            log.warning("could not unregister worker %s", name)


def wait_until_alive(backend: RQBackend, name: str, timeout_s: float = 30.0) -> None:
    """Wait until the heartbeat of ``name`` is visible."""
    deadline = time.monotonic() + timeout_s
    while name not in backend.live_workers():
        if time.monotonic() > deadline:
            raise QueueUnavailable(f"the heartbeat of worker {name} does not reach Redis")
        time.sleep(0.05)


def _wait_for_redis(backend: RQBackend, period_s: float) -> None:
    while True:
        try:
            backend.ping()
            return
        except QueueUnavailable:
            time.sleep(period_s)
