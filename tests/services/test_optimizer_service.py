"""The optimizer service loop on the embedded pool: phases, batches, cancel, reuse."""

import time
from collections import Counter

import pytest
from fastapi.testclient import TestClient
from service_helpers import assert_complete, new_study, service_thread, wait_for

from services.api import create_app
from services.studies import loop
from services.studies.loop import OptimizerService, propose
from services.studies.phases import plan
from services.studies.spec import parse_spec
from services.transport import EmbeddedBackend

pytestmark = pytest.mark.timeout(240)


@pytest.fixture
def pool():
    backend = EmbeddedBackend(2)
    yield backend
    backend.close()


def test_plan_of_two_objectives():
    spec = parse_spec({"problem": "zdt1", "method": ["weighted-sum", "pareto-weif"],
                       "weights": [0.0, 1.0], "initial_samples": 10, "budget": 20})
    phases = plan(spec)
    assert [p.weight for p in phases] == [0.0, 1.0, None]
    assert phases[-1].infill == "pareto-weif"
    assert plan(parse_spec({"problem": "zdt1", "initial_samples": 10, "budget": 20}))[0] \
        .infill == "ehvi"
    assert {p.group for p in phases} == {0}
    assert plan(parse_spec({"problem": "branin", "initial_samples": 4, "budget": 8}))[0].weight \
        is None


def test_weighted_sum_phases_share_the_initial_design(store, pool):
    study = new_study(store, problem="zdt1", method="weighted-sum", weights=[0.0, 1.0],
                      initial_samples=8, budget=16)
    OptimizerService(store, pool, poll_s=0.05).run(until_idle=True, deadline_s=200)
    rows = assert_complete(store, study, 16)
    assert sum(r.batch == 0 for r in rows) == 8
    assert {r.phase for r in rows if r.batch > 0} == {0, 1}
    assert sum(r.phase == 1 for r in rows) == 4
    finished = store.get_study(study)
    assert finished.batch_size == 2 and finished.summary["pareto"]


def test_a_long_initial_design_does_not_hold_back_another_study(store, pool):
    long = new_study(store, initial_samples=40, budget=40, eval_delay_s=0.2)
    short = new_study(store, initial_samples=4, budget=4, eval_delay_s=0.2, seed=2)
    _, thread = service_thread(store, pool)
    wait_for(lambda: store.get_study(short).state == "done", what="the short study")
    assert store.counts(long)["done"] <= 20  # the short one did not wait for the 40
    thread.join(120)
    assert not thread.is_alive() and not thread.errors
    assert_complete(store, long, 40)
    assert_complete(store, short, 4)


def test_cancel_stops_the_study_and_fails_what_was_outstanding(store, pool):
    study = new_study(store, initial_samples=12, budget=12, eval_delay_s=0.5)
    _, thread = service_thread(store, pool)
    wait_for(lambda: store.counts(study)["done"] >= 1, what="a first result")
    assert store.set_study_state(study, "cancelled", "cancelled by the user")
    thread.join(60)
    assert not thread.is_alive() and not thread.errors
    counts = store.counts(study)
    assert counts["pending"] == counts["running"] == 0 and counts["failed"] >= 1
    assert store.get_study(study).state == "cancelled"
    reasons = {e.reason for e in store.study_evaluations(study) if e.state == "failed"}
    assert reasons == {"study cancelled"}


def test_identical_designs_are_evaluated_once(store, pool):
    first = new_study(store, initial_samples=6, budget=6)
    OptimizerService(store, pool, poll_s=0.05).run(until_idle=True, deadline_s=100)
    second = new_study(store, initial_samples=6, budget=6)
    OptimizerService(store, pool, poll_s=0.05).run(until_idle=True, deadline_s=100)
    rows = assert_complete(store, second, 6)
    assert all(r.reason and r.reason.startswith("reused the result") for r in rows)
    assert [r.result for r in rows] == [r.result for r in store.study_evaluations(first)]
    assert all(r.attempts == 0 for r in rows)


def test_one_optimizer_service_drives_a_store_at_a_time(store, pool):
    study = new_study(store, initial_samples=4, budget=4)
    first = OptimizerService(store, pool, poll_s=0.05, lease_s=60)
    second = OptimizerService(store, pool, poll_s=0.05, lease_s=60)
    assert first.tick() is True
    assert second.tick() is False
    wait_for(lambda: first.tick() and len(store.study_evaluations(study)) == 4, what="designs")
    assert second.tick() is False
    first.run(until_idle=True, deadline_s=60)
    assert second.tick() is True
    assert store.get_study(study).state == "done"


def test_branin_on_two_workers_reaches_the_optimum_and_says_which_rule_ended_it(store, pool):
    # the default stopping: the paper's rule ended this study after 14 evaluations at
    # f = 4.36, iterations being one batch of two designs
    spec = parse_spec({"problem": "branin", "initial_samples": 10, "budget": 30})
    study = store.create_study(spec.model_dump(mode="json"), spec.name).id
    OptimizerService(store, pool, poll_s=0.05).run(until_idle=True, deadline_s=200)
    finished = store.get_study(study)
    rows = store.study_evaluations(study)
    assert finished.state == "done" and len(rows) <= 30
    assert finished.message == "budget of 30 evaluations reached" or (
        finished.message.startswith("converged (learned: the largest expected improvement")
    )
    f = [r.result["objectives"]["f"] for r in rows if r.state == "done"]
    assert min(f) <= 1.01 * 0.397887
    with TestClient(create_app(store)) as client:
        body = client.get(f"/studies/{study}").json()
    (model,) = body["trust"]["models"]
    assert model["name"] == "f" and model["n"] == len(rows) and 0 < model["r2"] <= 1
    assert {i["variable"] for i in model["importance"]} == {"x1", "x2"}
    assert body["trust"]["lines"][0].startswith("f: LOO R^2")


def test_branin_with_asks_slower_than_its_evaluations_asks_one_design_per_worker(
    store, pool, monkeypatch
):
    # a loaded machine: every ask takes a quarter of a second more, against evaluations
    # of milliseconds; no lead can keep the workers busy, so none is taken and the study
    # keeps learning from every batch
    def slow(*args):
        time.sleep(0.25)
        return propose(*args)

    monkeypatch.setattr(loop, "propose", slow)
    spec = parse_spec({"problem": "branin", "initial_samples": 10, "budget": 30})
    study = store.create_study(spec.model_dump(mode="json"), spec.name).id
    OptimizerService(store, pool, poll_s=0.05).run(until_idle=True, deadline_s=200)
    rows = store.study_evaluations(study)
    asks = Counter((r.phase, r.batch) for r in rows if r.batch > 0)
    assert max(asks.values()) <= 2 and len(asks) >= 5, asks
    f = [r.result["objectives"]["f"] for r in rows if r.state == "done"]
    assert min(f) <= 1.01 * 0.397887


def test_the_lead_covers_an_ask_unless_asks_take_many_evaluations(store, pool):
    service = OptimizerService(store, pool)
    service._workers = 8
    assert service.target(1, 1) == 8 + 1  # a design per worker, and one, until measured
    service._eval_s[1] = 1.0
    service._ask_s[1] = [1.0, 2.0]
    assert service.target(1, 1) == 16 + 2 * 8 * 2  # share + twice what ends in the slowest ask
    service._ask_s[1] = [0.3]
    assert service.target(1, 1) == 16 + 5  # 2 x 2.4 designs, rounded up
    service._ask_s[1] = [10.0]
    assert service.target(1, 1) == 16 + 8 * 8  # at most 8 per worker
    assert service.target(1, 2) == 8 + 4 * 8  # two studies share the workers
    service._eval_s[1] = 0.01  # asks of 1000 evaluations: one design per worker
    assert service.target(1, 1) == 8 and service.target(1, 2) == 4


def test_the_papers_stopping_rule_is_available_by_name(store, pool):
    spec = parse_spec({"problem": "branin", "initial_samples": 10, "budget": 30,
                       "stopping": "paper"})
    study = store.create_study(spec.model_dump(mode="json"), spec.name).id
    OptimizerService(store, pool, poll_s=0.05).run(until_idle=True, deadline_s=200)
    finished = store.get_study(study)
    assert finished.message.startswith(
        "converged (paper's rule: an iteration of 2 designs at w = 0.8 did not improve"
    ), finished.message
    assert len(store.study_evaluations(study)) < 30


def test_an_initial_design_cut_short_is_completed_not_taken_as_whole(store):
    from services.studies.driver import Driver, design_dict
    from services.studies.loop import OptimizerService

    spec = parse_spec({"problem": "branin", "initial_samples": 10, "budget": 20, "seed": 3,
                       "schedule": "synchronous"})
    study = store.create_study(spec.model_dump(mode="json"), spec.name)
    driver = Driver(spec)
    full = driver.initial_design(0)
    service = OptimizerService(store, None)
    first = driver.next([], 2)
    assert (first.X == full).all()
    service._add(study, type(first)(first.X[:4], first.phase, 0))  # stopped after 4 rows
    step = driver.next(store.study_evaluations(study.id), 2)
    assert step.batch == 0 and len(step.X) == 6
    assert sorted(map(tuple, step.X)) == sorted(map(tuple, full[4:]))
    service._add(study, step)
    rows = store.study_evaluations(study.id)
    assert sorted(tuple(design_dict(("x1", "x2"), x).values()) for x in full) == sorted(
        (e.design["x1"], e.design["x2"]) for e in rows)


def test_a_cancelled_study_is_cleaned_up_once_and_passes_do_not_grow_with_its_rows(store):
    from sqlalchemy import event

    from services.store import Evaluation

    study = new_study(store, initial_samples=4, budget=4)
    store.add_evaluations([{"study_id": study, "problem": "branin", "phase": 0,
                            "design": {"x1": i / 3000, "x2": 0.0}, "design_hash": f"h{i}"}
                           for i in range(3000)])
    store.fail_outstanding(study, "an earlier failure")  # 3000 finished rows
    store.add_evaluations([{"study_id": study, "problem": "branin", "phase": 0,
                            "design": {"x1": 1.0, "x2": i / 50}, "design_hash": f"p{i}"}
                           for i in range(50)])
    store.set_study_state(study, "cancelled", "cancelled by the user")
    loaded = []

    def count(*_):
        loaded.append(1)

    event.listen(Evaluation, "load", count)
    backend = EmbeddedBackend(1)
    try:
        service = OptimizerService(store, backend, poll_s=0.05)
        service.tick()
        assert len(loaded) <= 50  # the cleanup reads the 50 outstanding rows, once
        assert store.counts(study)["pending"] == 0
        loaded.clear()
        for _ in range(3):
            service.tick()
        assert loaded == []  # later passes read none of its 3050 rows
    finally:
        event.remove(Evaluation, "load", count)
        backend.close()


@pytest.mark.slow
def test_a_huge_initial_design_does_not_delay_a_small_study_beside_it(store, pool):
    # the bound: a study's ask runs on a proposer thread of its own and the other's
    # proposal is written 500 rows per transaction, so the small study is done before
    # the huge one's initial design (1000 designs, seconds of Latin-hypercube
    # optimization) is even written
    huge = new_study(store, initial_samples=1000, budget=1000)
    small = new_study(store, initial_samples=4, budget=4, seed=2)
    _, thread = service_thread(store, pool)
    wait_for(lambda: store.get_study(small).state == "done", timeout_s=60, what="small study")
    assert store.counts(huge)["pending"] == 0 and not store.study_evaluations(huge)
    assert store.set_study_state(huge, "cancelled", "cancelled by the user")
    thread.join(60)
    assert not thread.is_alive() and not thread.errors
    assert_complete(store, small, 4)
