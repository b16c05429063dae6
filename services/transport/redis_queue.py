"""Jobs on an RQ queue in Redis (JSON serializer, never pickle), workers known by heartbeat.

Every job carries two RQ callbacks (:mod:`services.transport.jobs`) that push
its id and outcome onto the queue's notification list when the job function
returns or raises; the optimizer service blocks on that list, so it stores a
result as soon as it exists. The list is a hint: what RQ says of a job (asked
in the service's full passes) remains the truth.
"""

import json
import logging
import math
import time

from services.states import JobStatus
from services.transport import jobs, redis_server
from services.transport.backend import (
    DEFAULT_QUEUE,
    NO_WORKER,
    Backend,
    Job,
    JobState,
    QueueUnavailable,
)

log = logging.getLogger("rotoropt.queue")

#: A worker writes its heartbeat this often, s ...
HEARTBEAT_S = 1.0
#: ... and one whose heartbeat is older than this is dead, s.
WORKER_TTL_S = 10.0
#: Results and failures are kept this long in Redis, s.
RESULT_TTL_S = 7 * 24 * 3600
#: Announcements of ended jobs taken from the notification list at once, at most.
NOTIFY_BATCH = 1000
#: ``ping`` (the API's ``/health``) gives up on a Redis that does not answer after this, s.
PROBE_TIMEOUT_S = 1.0


def _last_line(text: str | None, default: str) -> str:
    lines = [line.strip() for line in (text or "").strip().splitlines() if line.strip()]
    return lines[-1] if lines else default


class RQBackend(Backend):
    """Jobs on an RQ queue in Redis, with worker liveness from a heartbeat set.

    Parameters
    ----------
    url : str
        Redis URL, e.g. ``redis://127.0.0.1:6379/0``.
    queue : str
        Queue name (several services can share one Redis with different names).
    worker_ttl_s : float
        A worker whose heartbeat is older than this is dead, and its running
        job is lost; so is a job still running this long after its time limit.
    job_function : str
        Dotted name of the job function the workers run.
    """

    def __init__(
        self,
        url: str,
        queue: str = DEFAULT_QUEUE,
        worker_ttl_s: float = WORKER_TTL_S,
        job_function: str = jobs.EVALUATE,
    ):
        from redis import Redis
        from rq import Queue
        from rq.serializers import JSONSerializer

        self.url = url
        self.queue_name = queue
        self.worker_ttl_s = worker_ttl_s
        self.job_function = job_function
        self.connection = Redis.from_url(url, socket_timeout=10, socket_connect_timeout=5)
        self.probe = redis_server.client(url, PROBE_TIMEOUT_S)
        self.serializer = JSONSerializer
        self.queue = Queue(queue, connection=self.connection, serializer=JSONSerializer)
        self.notify_key = jobs.notify_key(queue)
        self._started: dict[str, float] = {}

    def _redis(self, call, *args, **kwargs):
        from redis.exceptions import ConnectionError as RedisConnectionError
        from redis.exceptions import TimeoutError as RedisTimeoutError

        try:
            return call(*args, **kwargs)
        except (RedisConnectionError, RedisTimeoutError, OSError) as err:
            where = redis_server.redacted(self.url)
            raise QueueUnavailable(f"redis at {where}: {err}") from None

    def submit(self, batch: list[Job]) -> None:
        """Enqueue the jobs in one round trip."""
        from rq import Callback, Queue

        if not batch:
            return
        data = [
            Queue.prepare_data(
                self.job_function,
                args=job.args(),
                job_id=job.id,
                timeout=max(1, math.ceil(job.timeout_s)),
                result_ttl=RESULT_TTL_S,
                failure_ttl=RESULT_TTL_S,
                on_success=Callback(jobs.NOTIFY_FINISHED),
                on_failure=Callback(jobs.NOTIFY_FAILED),
            )
            for job in batch
        ]
        pipe = self.connection.pipeline()
        self.queue.enqueue_many(data, pipeline=pipe)
        self._redis(pipe.execute)

    def states(self, job_ids: list[str]) -> dict[str, JobState]:

        if not job_ids:
            return {}
        found = self._fetch(job_ids)
        beats = None
        out = {}
        for jid, rq_job in zip(job_ids, found, strict=True):
            if rq_job is None:
                out[jid] = JobState(JobStatus.LOST, reason="job lost by the queue")
                continue
            if isinstance(rq_job, str):
                out[jid] = JobState(JobStatus.LOST, reason=rq_job)
                continue
            status = str(self._redis(rq_job.get_status, refresh=False).value)
            if status == "finished":
                out[jid] = JobState(
                    JobStatus.FINISHED,
                    output=self._redis(rq_job.return_value),
                    digest=jobs.digest(rq_job.id, rq_job.args),
                )
            elif status == "failed":
                latest = self._redis(rq_job.latest_result)
                reason = _last_line(latest.exc_string if latest else None, "job failed")
                out[jid] = JobState(JobStatus.FAILED, reason=reason)
            elif status == "started":
                if beats is None:
                    beats = self._heartbeats()
                overdue = self._overdue(rq_job)
                if self._dead(rq_job, beats):
                    reason = f"worker {rq_job.worker_name} died"
                    out[jid] = JobState(JobStatus.LOST, reason=reason)
                elif overdue:
                    self.stop(rq_job)
                    out[jid] = JobState(JobStatus.LOST, reason=overdue)
                else:
                    out[jid] = JobState(JobStatus.RUNNING)
                    continue
            elif status in ("stopped", "canceled"):
                out[jid] = JobState(JobStatus.LOST, reason=f"job {status}")
            else:
                out[jid] = JobState(JobStatus.QUEUED)
                continue
            self._started.pop(jid, None)
        return out

    def _fetch(self, job_ids: list[str]) -> list:
        """The RQ jobs of these ids (None where Redis has none, the reason where its hash
        cannot be read: it is then lost and run again)."""
        from rq.job import Job as RQJob

        try:
            return self._redis(
                RQJob.fetch_many, job_ids, connection=self.connection, serializer=self.serializer
            )
        except QueueUnavailable:
            raise
        except Exception:
            pass
        found = []
        for jid in job_ids:
            try:
                found.append(self._redis(
                    RQJob.fetch_many, [jid], connection=self.connection,
                    serializer=self.serializer,
                )[0])
            except QueueUnavailable:
                raise
            except Exception as err:
                found.append(f"unreadable job hash in Redis ({type(err).__name__})")
        return found

    def _heartbeats(self) -> dict[str, float]:
        """The last heartbeat of every worker in the set (worker name -> time)."""
        beats = self._redis(self.connection.zrange, self.heartbeat_key(), 0, -1, withscores=True)
        return {name.decode(): score for name, score in beats}

    def _dead(self, rq_job, beats: dict[str, float]) -> bool:
        """Whether the worker running a job is dead: its heartbeat older than
        ``worker_ttl_s``, or none for ``worker_ttl_s`` since this backend first saw the
        job running (a Redis restarted with its contents lost has no heartbeat until
        the workers' next beats, and their jobs are not lost for that)."""
        beat = beats.get(rq_job.worker_name)
        if beat is not None:
            return beat < time.time() - self.worker_ttl_s
        first = self._started.setdefault(rq_job.id, time.monotonic())
        return time.monotonic() - first > self.worker_ttl_s

    def _overdue(self, rq_job) -> str | None:
        """Why a running job is past its deadline (None while it is not).

        The deadline is the job's time limit plus ``worker_ttl_s`` after this
        backend first saw it running (its own clock: a worker's clock may be
        off). It holds whatever the worker does: a worker frozen, or a job
        its own time limit does not interrupt, loses the job here.
        """
        first = self._started.setdefault(rq_job.id, time.monotonic())
        limit = float(rq_job.timeout or 0) + self.worker_ttl_s
        if time.monotonic() - first <= limit:
            return None
        return (
            f"no result from worker {rq_job.worker_name} {limit:g} s after it started "
            f"(time limit {rq_job.timeout} s): the worker is frozen or its limit did not hold"
        )

    def stop(self, rq_job) -> None:
        """Ask the worker running a job to stop it (RQ's stop-job command)."""
        from rq.command import send_command

        if rq_job.worker_name:
            self._redis(send_command, self.connection, rq_job.worker_name, "stop-job",
                        job_id=rq_job.id)

    def wait(self, timeout_s: float) -> dict[str, JobState]:
        """The jobs announced ended since the last call, else block on the notification
        list until one ends (or ``timeout_s`` passes).

        One round trip whatever happens: the announcements already there are taken
        at once; else the blocking pop returns the first that arrives and the rest
        are taken by the next call (which the service makes straight after the pass
        that stores this one).
        """
        raws = self._redis(self.connection.lpop, self.notify_key, NOTIFY_BATCH)
        if not raws and timeout_s > 0:
            popped = self._redis(
                self.connection.blpop, [self.notify_key], timeout=max(timeout_s, 0.01)
            )
            raws = [popped[1]] if popped else []
        ended = {}
        for raw in raws or []:
            try:
                note = json.loads(raw)
                job, output, error = str(note["job"]), note.get("output"), note.get("error")
            except (ValueError, TypeError, KeyError, AttributeError) as err:
                log.warning("ignored a malformed job announcement (%s)", type(err).__name__)
                continue
            if "output" in note:
                ended[job] = JobState(JobStatus.FINISHED, output=output, digest=note.get("digest"))
            else:
                ended[job] = JobState(JobStatus.FAILED, reason=str(error))
        return ended

    def cancel(self, job_ids: list[str]) -> None:
        """Drop the jobs still queued, and tell the workers running the others to stop them."""
        from rq.exceptions import InvalidJobOperation
        from rq.job import Job as RQJob

        found = self._redis(
            RQJob.fetch_many, job_ids, connection=self.connection, serializer=self.serializer
        )
        for rq_job in found:
            if rq_job is None:
                continue
            self._started.pop(rq_job.id, None)
            if str(self._redis(rq_job.get_status, refresh=False).value) == "started":
                self.stop(rq_job)
                continue
            try:
                self._redis(rq_job.cancel)
            except InvalidJobOperation:
                continue

    def heartbeat_key(self) -> str:
        return self.queue.name + ":heartbeats"

    def live_workers(self) -> set[str]:
        now = time.time()
        names = self._redis(
            self.connection.zrangebyscore, self.heartbeat_key(), now - self.worker_ttl_s, "+inf"
        )
        return {n.decode() for n in names}

    def workers(self) -> int:
        return len(self.live_workers())

    def depth(self) -> int:
        return int(self._redis(lambda: self.queue.count))

    def ping(self) -> None:
        """Raise :class:`QueueUnavailable` unless Redis answers within about a second."""
        self._redis(self.probe.ping)

    def no_worker_reason(self) -> str | None:
        """Why no live worker takes this queue's jobs (None when one does).

        Names the queues that live workers of this Redis database serve
        instead, so that a worker started with another ``--queue`` (or on
        another database: then none is seen here) is found at once.
        """
        now = time.time()
        if self._redis(
            self.probe.zcount, self.heartbeat_key(), now - self.worker_ttl_s, "+inf"
        ):
            return None
        where = redis_server.redacted(self.url)
        reason = f"{NO_WORKER} {self.queue_name!r} on {where}"
        others = sorted(self._other_queues() - {self.queue_name})
        if others:
            return f"{reason} (live workers here serve {', '.join(map(repr, others))})"
        return f"{reason} (a worker started with another --redis database or --queue " \
            "does not take its jobs)"

    def _other_queues(self) -> set[str]:
        """Queue names that live rotoropt workers on this database serve (those RQ has
        registered whose queue's heartbeat set holds a recent beat)."""
        keys = sorted(self._redis(self.probe.smembers, "rq:workers") or [])
        pipe = self.probe.pipeline()
        for key in keys:
            pipe.hget(key, "queues")
        names = set()
        for queues in self._redis(pipe.execute):
            names.update(q for q in (queues or b"").decode(errors="replace").split(",") if q)
        names = sorted(names)
        since = time.time() - self.worker_ttl_s
        pipe = self.probe.pipeline()
        for name in names:
            pipe.zcount(f"{name}:heartbeats", since, "+inf")
        return {name for name, beats in zip(names, self._redis(pipe.execute), strict=True)
                if beats}

    def close(self) -> None:
        self.connection.close()
        self.probe.close()
