"""Service benchmarks, printed as JSON (medians).

- ``queue_overhead_ms``: enqueue -> result stored for a no-op job (a branin
  single analysis, no delay), one job at a time through the running
  optimizer service: the store's ``enqueued_at`` (the service recording the
  attempt, just before the enqueue) to ``finished_at`` (the result committed).
  On RQ (one worker, real Redis) and on the embedded pool.
- ``throughput``: CPU-bound jobs per second with 1 and W workers (RQ), as
  single analyses through the running service.
- ``utilization``: a ZDT1 study with 1 s sleep-bound evaluations, run as an
  operator runs it: ``rotoropt serve``, ``rotoropt optimizer`` and W
  ``rotoropt worker`` processes, the study posted over REST;
  completed x delay / (W x wall), wall from the POST to the last result stored.
  Two studies per W: ``design: lhs``, the whole budget one Latin hypercube
  (what the service itself costs: queue, store, workers), and ``design: ego``,
  the initial hypercube of 2 W then EGO proposals (bounded also by the
  proposer: W designs per second of asks at 1 s evaluations).
- ``get_study_ms``: ``GET /studies/{id}`` with 10,000 stored evaluations.

Run: ``.venv/bin/python benchmarks/service.py [--workers 2] [--utilization 8 16]``
"""

import argparse
import json
import os
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from datetime import UTC
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from services.states import EvaluationState  # noqa: E402
from services.store import Store, design_hash  # noqa: E402
from services.studies.loop import OptimizerService  # noqa: E402
from services.transport import EmbeddedBackend, RQBackend, redis_server  # noqa: E402

ENV = dict(os.environ, PYTHONPATH=str(ROOT))


def busy(evaluation_id, problem, design, config, options):
    """A CPU-bound job: spin for ``options["busy_s"]`` seconds of process time."""
    end = time.process_time() + float(options["busy_s"])
    n = 0
    while time.process_time() < end:
        n += 1
    return {
        "evaluation_id": evaluation_id,
        "result": {"converged": True, "objectives": {"f": float(n)}, "constraints": {}},
        "wall_s": float(options["busy_s"]),
    }


def rotoropt(*args) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "services.cli", *args], cwd=ROOT, env=ENV,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )


def start_workers(url, queue, n):
    allow = ("--allow-job", "benchmarks.service.busy")
    return [rotoropt("worker", "--redis", url, "--queue", queue, *allow) for _ in range(n)]


def stop(procs):
    for p in procs:
        p.terminate()
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def rows(n, start=0, options=None):
    out = []
    for i in range(start, start + n):
        design = {
            "x1": -5.0 + 15.0 * ((i * 0.6180339887) % 1.0),
            "x2": 15.0 * ((i * 0.7548776662) % 1.0),
        }
        out.append(
            {
                "study_id": None,
                "problem": "branin",
                "design": design,
                "options": options or {},
                "design_hash": design_hash("branin", design, {}, {"i": i}),
            }
        )
    return out


class Running:
    """An optimizer service looping in a thread of this process, until stopped."""

    def __init__(self, store, backend, poll_s):
        self.service = OptimizerService(store, backend, poll_s=poll_s)
        self.stopping = False
        self.thread = threading.Thread(target=self._loop, daemon=True)
        self.thread.start()

    def _loop(self):
        while not self.stopping:
            self.service.run(deadline_s=0.5)

    def stop(self):
        self.stopping = True
        self.thread.join(30)


def wait_done(store, ids, timeout_s=600):
    """The evaluations ``ids`` once all are done.

    Polled with the sqlite3 module's own connection, whose queries release the
    GIL, every 5 ms: the optimizer service runs in a thread of this process, and
    an ORM query every few milliseconds would hold it back in its own timings.
    """
    path = store.engine.url.database
    placeholders = ",".join("?" * len(ids))
    deadline = time.monotonic() + timeout_s
    with sqlite3.connect(path) as db:
        while time.monotonic() < deadline:
            states = db.execute(
                f"SELECT state FROM evaluations WHERE id IN ({placeholders})", ids
            ).fetchall()
            if len(states) == len(ids) and all(s == EvaluationState.DONE for (s,) in states):
                return [store.get_evaluation(i) for i in ids]
            time.sleep(0.005)
    raise RuntimeError("jobs did not finish")


class Stamps:
    """When each stage of a job's path ended (epoch s), by evaluation id or job id."""

    def __init__(self):
        self.at = {"recorded": {}, "submitted": {}, "announced": {}, "stored": {}}

    def mark(self, stage, keys):
        now = time.time()
        for key in keys:
            self.at[stage].setdefault(key, now)


class TimedStore(Store):
    """The store, noting when an attempt's record and a result's write committed (a fenced
    copy made by the service keeps the notes)."""

    stamps: Stamps

    def mark_submitted(self, submitted):
        super().mark_submitted(submitted)
        self.stamps.mark("recorded", [e for e, _ in submitted])

    def finish(self, outcomes):
        stored = super().finish(outcomes)
        self.stamps.mark("stored", [o.evaluation_id for o in outcomes])
        return stored


class TimedRQBackend(RQBackend):
    """RQ, noting when jobs were enqueued and when their end was announced to the service."""

    stamps: Stamps

    def submit(self, batch):
        super().submit(batch)
        self.stamps.mark("submitted", [job.id for job in batch])

    def wait(self, timeout_s):
        ended = super().wait(timeout_s)
        self.stamps.mark("announced", list(ended))
        return ended


def _epoch(stamp):
    return stamp.replace(tzinfo=stamp.tzinfo or UTC).timestamp()


def breakdown(stamps, done, backend):
    """Median ms of each stage of a job's path, from the service's notes and RQ's job hash.

    ``record``: the attempt written to the store; ``start``: from there to the
    job function starting on the worker (RQ's enqueue, the worker woken, its
    fetch and bookkeeping); ``job``: the function; ``announce``: its end
    announced and the service woken; ``store``: the result checked and
    committed; ``committed``: the whole path. ``enqueue_reply``: the service's
    enqueue round trip, which the worker's start overlaps.
    """
    from rq.job import Job as RQJob

    jobs = RQJob.fetch_many([e.job_id for e in done], connection=backend.connection,
                            serializer=backend.serializer)
    at = stamps.at
    names = ("record", "start", "job", "announce", "store")
    stages = {name: [] for name in (*names, "committed", "enqueue_reply")}
    for e, job in zip(done, jobs, strict=True):
        try:
            points = [_epoch(e.enqueued_at), at["recorded"][e.id], _epoch(job.started_at),
                      _epoch(job.ended_at), at["announced"][e.job_id], at["stored"][e.id]]
            reply = at["submitted"][e.job_id] - at["recorded"][e.id]
        except (KeyError, AttributeError):
            continue  # collected by a full pass, not by its announcement
        for name, a, b in zip(names, points, points[1:], strict=False):
            stages[name].append(1000 * (b - a))
        stages["committed"].append(1000 * (points[-1] - points[0]))
        stages["enqueue_reply"].append(1000 * reply)
    out = {name: round(statistics.median(v), 2) for name, v in stages.items() if v}
    out["announced_jobs"] = len(stages["committed"])
    return out


def overhead(store, backend, n, start):
    """Median ms from enqueue to result stored, one no-op job at a time; with the stages'
    medians where the backend notes them."""
    running = Running(store, backend, poll_s=0.02)
    times, done = [], []
    try:
        for k in range(n):
            (e,) = store.add_evaluations(rows(1, start=start + k))
            done += wait_done(store, [e.id])
            times.append(1000 * (done[-1].finished_at - done[-1].enqueued_at).total_seconds())
    finally:
        running.stop()
    stamps = getattr(backend, "stamps", None)
    return statistics.median(times), stamps and breakdown(stamps, done, backend)


def throughput(store, url, queue, workers, jobs, busy_s, start):
    backend = RQBackend(url, queue, job_function="benchmarks.service.busy")
    procs = start_workers(url, queue, workers)
    try:
        while backend.workers() < workers:
            time.sleep(0.1)
        # The service at its default full-pass period (``rotoropt optimizer --poll``):
        # results are collected as the workers announce them, and a full pass asks
        # Redis for every outstanding job, which at 20 passes/s takes CPU from the
        # workers measured.
        running = Running(store, backend, poll_s=0.5)
        try:
            added = store.add_evaluations(rows(jobs, start=start, options={"busy_s": busy_s}))
            done = wait_done(store, [e.id for e in added])
        finally:
            running.stop()
        wall = max(e.finished_at for e in done) - min(e.enqueued_at for e in done)
        return jobs / wall.total_seconds()
    finally:
        stop(procs)
        backend.close()


def _request(url, body=None):
    data = None if body is None else json.dumps(body).encode()
    request = urllib.request.Request(url, data, {"Content-Type": "application/json"})
    with urllib.request.urlopen(request, timeout=10) as response:
        return json.loads(response.read())


def utilization(url, workers, design, delay_s=1.0, evaluations_per_worker=20):
    """The sleep-bound study through serve + optimizer + W workers (separate processes).

    ``design``: "lhs" (the budget as one initial design) or "ego" (2 W initial designs,
    then proposals).
    """
    queue = f"bench-util-{os.getpid()}-{workers}"
    db = str(Path(tempfile.mkdtemp()) / "util.db")
    port = redis_server.free_port()
    backend = RQBackend(url, queue)
    procs = start_workers(url, queue, workers)
    procs.append(rotoropt("serve", "--redis", url, "--queue", queue, "--db", db,
                          "--port", str(port)))
    procs.append(rotoropt("optimizer", "--redis", url, "--queue", queue, "--db", db))
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 600  # W interpreters importing numba on a loaded machine
        while backend.workers() < workers or not _up(base):
            if time.monotonic() > deadline:
                raise RuntimeError("workers or api did not start")
            time.sleep(0.1)
        budget = evaluations_per_worker * workers
        study = _request(base + "/studies", {
            "problem": "zdt1", "budget": budget,
            "initial_samples": budget if design == "lhs" else 2 * workers,
            "eval_delay_s": delay_s, "seed": 1, "stopping": "budget",
        })
        while _request(f"{base}/studies/{study['id']}")["state"] in ("queued", "running"):
            time.sleep(0.5)
        store = Store(db)
        done = store.list_evaluations(study["id"], EvaluationState.DONE, 10_000, 0)[0]
        created = store.get_study(study["id"]).created_at
        wall = (max(e.finished_at for e in done) - created)
        wall_s = wall.total_seconds()
        return {
            "workers": workers,
            "design": design,
            "evaluations_per_worker": evaluations_per_worker,
            "completed": len(done),
            "wall_s": round(wall_s, 2),
            "utilization": round(len(done) * delay_s / (workers * wall_s), 3),
            "idle": idle_split(done, created, workers),
        }
    finally:
        stop(procs)
        backend.close()


def idle_split(done, created, workers, step_s=0.005):
    """Where the workers' idle time went, as fractions of workers x wall.

    From the stored times: an evaluation is proposed at its row's creation
    and runs for its measured ``wall_s`` up to its result; a worker idle while
    no proposed design waits to run is waiting for the proposer
    (``no_design``: the asks, and the study's start before its first designs);
    one idle while designs wait is held up by the service (``designs_waiting``:
    the queue share, transport, collection and the store).
    """
    t0 = created.timestamp()
    proposed = np.array([e.created_at.timestamp() - t0 for e in done])
    end = np.array([e.finished_at.timestamp() - t0 for e in done])
    start = end - np.array([e.wall_s or 0.0 for e in done])
    t = np.arange(0.0, end.max(), step_s)
    running = ((start[:, None] <= t) & (t < end[:, None])).sum(axis=0)
    ready = ((proposed[:, None] <= t) & (t < start[:, None])).sum(axis=0)
    idle = np.maximum(0, workers - running)
    starved = np.minimum(idle, np.maximum(0, workers - running - ready))
    total = workers * len(t)
    return {"no_design": round(float(starved.sum()) / total, 3),
            "designs_waiting": round(float((idle - starved).sum()) / total, 3)}


def _up(base):
    try:
        return _request(base + "/health")["status"] == "ok"
    except OSError:
        return False


def get_study_latency(n_evaluations=10_000, repeats=200):
    from fastapi.testclient import TestClient

    from services.api import create_app
    from services.store import Evaluation, utcnow
    from services.studies.driver import Driver
    from services.studies.spec import parse_spec

    store = Store(str(Path(tempfile.mkdtemp()) / "big.db"))
    spec = parse_spec({"problem": "zdt1", "initial_samples": 100, "budget": n_evaluations})
    study = store.create_study(spec.model_dump(mode="json"), "big").id
    now = utcnow()
    f = np.random.default_rng(0).random((n_evaluations, 2))
    with store.write() as session:
        session.execute(
            Evaluation.__table__.insert(),
            [
                {
                    "study_id": study,
                    "problem": "zdt1",
                    "design": {f"x{j + 1}": 0.1 for j in range(6)},
                    "config": {},
                    "options": {},
                    "design_hash": f"h{i}",
                    "state": "done",
                    "attempts": 1,
                    "max_attempts": 3,
                    "phase": 0,
                    "batch": i // 100,
                    "created_at": now,
                    "finished_at": now,
                    "wall_s": 0.0,
                    "result": {
                        "converged": True,
                        "objectives": {"f1": float(f[i, 0]), "f2": float(f[i, 1])},
                        "constraints": {},
                    },
                }
                for i in range(n_evaluations)
            ],
        )
    summary = Driver(spec).summary(store.study_evaluations(study))
    store.set_summary(study, summary.model_dump(mode="json"))
    times = []
    with TestClient(create_app(store)) as client:
        for _ in range(repeats):
            t0 = time.perf_counter()
            response = client.get(f"/studies/{study}")
            times.append(1000 * (time.perf_counter() - t0))
            assert response.status_code == 200
    return statistics.median(times), response.json()["counts"]["done"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2, help="W of the throughput test")
    parser.add_argument("--jobs", type=int, default=40, help="jobs per throughput run")
    parser.add_argument("--busy", type=float, default=0.25, help="CPU seconds per job")
    parser.add_argument("--overhead-jobs", type=int, default=200)
    parser.add_argument("--utilization", type=int, nargs="*", default=[8, 16],
                        help="worker counts of the sleep-bound study")
    parser.add_argument("--per-worker", type=int, default=20,
                        help="evaluations per worker of the sleep-bound study")
    parser.add_argument("--redis", default="auto",
                        help="Redis URL, 'auto' (the local one, else started), or 'private' (a "
                        "server of its own, e.g. to run the whole service at another priority)")
    parser.add_argument("--only", choices=["overhead", "throughput", "utilization", "api"],
                        nargs="*", default=None, help="run only these parts")
    args = parser.parse_args()
    parts = set(args.only or ["overhead", "throughput", "utilization", "api"])

    load = os.getloadavg()
    private = redis_server.start_server() if args.redis == "private" else None
    url = private.url if private else redis_server.resolve(args.redis)
    queue = f"bench-{os.getpid()}"
    store = Store(str(Path(tempfile.mkdtemp()) / "bench.db"))
    out = {}
    if "overhead" in parts:
        stamps = Stamps()
        timed = TimedStore(str(Path(tempfile.mkdtemp()) / "overhead.db"))
        timed.stamps = stamps
        backend = TimedRQBackend(url, queue)
        backend.stamps = stamps
        procs = start_workers(url, queue, 1)
        while backend.workers() < 1:
            time.sleep(0.1)
        rq_ms, stages = overhead(timed, backend, args.overhead_jobs, 0)
        stop(procs)
        embedded = EmbeddedBackend(1)
        embedded_ms, _ = overhead(store, embedded, args.overhead_jobs, 5_000)
        embedded.close()
        out["queue_overhead_ms"] = {
            "rq_median": round(rq_ms, 2),
            "rq_stages_median": stages,
            "embedded_median": round(embedded_ms, 2),
            "jobs": args.overhead_jobs,
            "goal_ms": 10,
        }
    if "throughput" in parts:
        one = throughput(store, url, queue + "-t1", 1, args.jobs, args.busy, 10_000)
        many = throughput(store, url, queue + "-tw", args.workers, args.jobs, args.busy, 20_000)
        out["throughput"] = {
            "jobs_per_s_1_worker": round(one, 3),
            f"jobs_per_s_{args.workers}_workers": round(many, 3),
            "speedup": round(many / one, 3),
            "goal_speedup": 0.9 * args.workers,
            "cpu_s_per_job": args.busy,
            "jobs": args.jobs,
            "cores": os.cpu_count(),
        }
    if "utilization" in parts:
        out["utilization"] = [utilization(url, w, design, evaluations_per_worker=args.per_worker)
                              for w in args.utilization for design in ("lhs", "ego")]
        out["utilization_goal"] = 0.9
    if "api" in parts:
        latency, n = get_study_latency()
        out["get_study_ms"] = {"median": round(latency, 2), "evaluations": n, "goal_ms": 20}
    out["load_average_1min"] = {"before": round(load[0], 2), "after": round(os.getloadavg()[0], 2)}
    out["niceness"] = os.nice(0)
    if private:
        private.stop()
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
