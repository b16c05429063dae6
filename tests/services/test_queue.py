"""One contract suite over both job transports: the embedded pool and RQ on a real Redis."""

import contextlib
import threading
import time
import uuid

import pytest
from redis import Redis
from redis.exceptions import RedisError
from service_helpers import wait_for

from services.transport import EmbeddedBackend, Job, RQBackend, redis_server

TERMINAL = ("finished", "failed", "lost")


@pytest.fixture(params=["embedded", "rq"])
def backend(request, processes, tmp_path):
    if request.param == "embedded":
        b = EmbeddedBackend(2, job_function="faulty_jobs.evaluate")
    else:
        url = request.getfixturevalue("redis_url")
        queue = request.getfixturevalue("queue_name")
        b = RQBackend(url, queue=queue, worker_ttl_s=3, job_function="faulty_jobs.evaluate")
        for _ in range(2):
            processes.worker(url, queue, tmp_path / "worker.log")
        wait_for(lambda: b.workers() == 2, what="two live workers")
    yield b
    b.close()


def settle(backend, ids, timeout_s=30.0):
    deadline = time.monotonic() + timeout_s
    out = {}
    while time.monotonic() < deadline:
        out.update({k: v for k, v in backend.states([i for i in ids if i not in out]).items()
                    if v.status in TERMINAL})
        if len(out) == len(ids):
            return out
        out.update({k: v for k, v in backend.wait(0.2).items() if k in ids})
    pytest.fail(f"jobs not settled: {set(ids) - set(out)}")


NAMESPACE = f"test-{uuid.uuid4().hex[:8]}"


def job(evaluation_id, x1=1.0, x2=2.0, timeout_s=30.0, attempt=1):
    return Job(evaluation_id, attempt, "branin", {"x1": x1, "x2": x2}, {}, {}, timeout_s,
               namespace=NAMESPACE)


def test_result_comes_back_with_its_evaluation_id(backend):
    jobs = [job(i, x1=float(i)) for i in range(1, 5)]
    backend.submit(jobs)
    states = settle(backend, [j.id for j in jobs])
    for j in jobs:
        state = states[j.id]
        assert state.status == "finished"
        assert state.output["evaluation_id"] == j.evaluation_id
        assert state.output["result"]["converged"] is True
        assert state.output["result"]["objectives"]["f"] > 0


def test_raising_job_fails_with_its_reason(backend):
    j = job(1, x1=-4.5)
    backend.submit([j])
    state = settle(backend, [j.id])[j.id]
    assert state.status == "failed"
    assert "simulated solver crash" in state.reason


def test_job_over_its_time_limit_fails(backend):
    j = job(1, x2=14.5, timeout_s=1.0)
    backend.submit([j])
    state = settle(backend, [j.id])[j.id]
    assert state.status == "failed"
    assert "time" in state.reason.lower()


def test_unknown_job_is_lost(backend):
    unknown = job(999).id
    assert backend.states([unknown])[unknown].status == "lost"


def test_reports_live_workers_and_depth(backend):
    assert backend.workers() == 2
    assert backend.depth() >= 0
    backend.ping()


def test_a_worker_takes_four_round_trips_from_a_job_to_its_announcement(processes, tmp_path):
    # each round trip is a wake-up of Redis and of the worker, the queue overhead of a
    # short job on a loaded machine: the fetch, one heartbeat, one transaction of
    # bookkeeping, the announcement (RQ alone makes nine)
    server = redis_server.start_server()
    try:
        backend = RQBackend(server.url, "trips", job_function="faulty_jobs.evaluate")
        processes.worker(server.url, "trips", tmp_path / "worker.log")
        wait_for(lambda: backend.workers() == 1, what="a live worker")
        monitor = Redis.from_url(server.url).monitor()
        monitor.__enter__()
        seen = []

        def read():
            with contextlib.suppress(RedisError):
                for command in monitor.listen():
                    seen.append(command)

        threading.Thread(target=read, daemon=True).start()
        time.sleep(0.2)
        backend.submit([job(1)])
        assert settle(backend, [job(1).id])[job(1).id].status == "finished"
        time.sleep(0.2)
        worker_port = next(c["client_port"] for c in seen  # the one that announced
                           if c["command"].startswith(f"RPUSH {backend.notify_key}"))
        mine = [c["command"].split()[0] for c in seen if c["client_port"] == worker_port]
        fetch = next(i for i, c in enumerate(mine) if c == "HGETALL")
        announce = next(i for i, c in enumerate(mine) if c == "RPUSH" and i > fetch)
        trips, in_transaction = 0, False
        for command in mine[fetch:announce + 1]:
            if command == "MULTI":
                in_transaction = True
            elif command == "EXEC":
                in_transaction = False
            if not in_transaction:
                trips += 1
        assert trips == 4, mine[fetch:announce + 1]
    finally:
        server.stop()
