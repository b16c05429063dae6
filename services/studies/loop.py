"""The optimizer service loop: the single writer of every study's evaluations.

Each pass of :meth:`OptimizerService.tick`

1. collects what the queue says of the outstanding evaluations: results are
   stored (once, by evaluation id, all of a pass in one transaction), failures
   and lost jobs are enqueued again up to the retry limit and then marked
   failed with the reason. A pass woken by ended jobs asks only for those
   (the service remembers what it enqueued, so such a pass reads nothing from
   the store); a full pass (every ``poll_s``) reads every outstanding
   evaluation from the store and asks for all of them, and so finds jobs lost
   with a dead worker or a restarted Redis, and cancelled studies;
2. for every active study, hands the proposer (a thread of its own, so that
   an ask never holds up the collection) the stored evaluations to rebuild
   the study's EGO runs from (:class:`~services.studies.driver.Driver`), and
   writes what it proposed, or finishes the study on its budget or the
   paper's stopping rule;
3. enqueues the pending evaluations, each study within its fair share of the
   queue.

Two schedules (``StudySpec.schedule``): ``synchronous`` asks for a batch
once the previous one is complete (deterministic: a restarted service asks
exactly what the first one would have); ``asynchronous`` keeps each study's
share of the queue full, asking as results arrive with the outstanding designs
as pending points.

Nothing lives only in memory: killing and restarting the service loses nothing.

One service drives a store at a time: it holds the store's ``optimizer``
lease, renewed every pass and by each of its writes, which are fenced (they
check the lease's token in the same transaction, :meth:`Store.fenced`). A
service whose lease was taken while it was stalled (a long pass, a frozen
process) finds its next write refused with :class:`LeaseLost`, forgets what it
held in memory and stands by. Each study's asks run on a proposer thread of
their own (up to :data:`PROPOSERS`), so one study's slow ask (a large initial
design, a fit on many evaluations) never holds up another's.
"""

import logging
import math
import os
import socket
import statistics
import time
import uuid
from collections import Counter
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass

from pydantic import ValidationError
from sqlalchemy.exc import OperationalError

from services.states import ACTIVE_STUDY, OUTSTANDING, EvaluationState, JobStatus, StudyState
from services.store import Evaluation, Fence, LeaseLost, Outcome, Store, Study, design_hash
from services.studies.driver import Driver, Finished, Proposal, design_dict
from services.studies.results import MalformedResult, Summary, parse_result
from services.studies.spec import Schedule, StudySpec
from services.transport import Backend, Job, JobState, QueueUnavailable
from services.transport.backend import NO_WORKER
from services.transport.jobs import JobOutput

log = logging.getLogger("rotoropt.optimizer")

#: Name of the store's lease held by the one optimizer service driving it.
LEASE = "optimizer"
#: Jobs a study may have in the queue per live worker, shared among the active studies:
#: one running and one waiting for each worker, so that a worker finishing a job finds
#: the next one while the proposer asks for more.
QUEUED_PER_WORKER = 2
#: An asynchronous study also holds, pending in the store, the designs its workers take
#: while its next ask runs: LEAD_MARGIN times what they finish during the slowest of
#: its recent asks, at most MAX_LEAD_PER_WORKER each. A study whose asks take longer
#: than ASK_BOUND of its evaluations holds one design per worker and no lead: such a
#: lead would cover at most a quarter of an ask, so its workers idle through its asks
#: anyway, and a deeper one would only propose more designs without the results still
#: to come (a Branin study of millisecond evaluations and asks of a second).
LEAD_MARGIN = 2.0
MAX_LEAD_PER_WORKER = 8
ASK_BOUND = 4 * MAX_LEAD_PER_WORKER
#: Infill asks whose times measure a study's proposer.
RECENT_ASKS = 3
#: A study's summary alone (results arrived, no designs wanted) is rebuilt at most this
#: often, s: each rebuild reads the study's evaluations and refits its models, which for
#: a long initial design would otherwise take the loop's time from every result.
SUMMARY_EVERY_S = 2.0
#: Evaluations whose median wall time measures a study's evaluation time.
RECENT = 16
#: While the proposer works, the loop looks for its answer this often, s.
ASK_POLL_S = 0.05
#: Proposer threads: studies asking at once, each on its own thread (the numerical work
#: of an ask releases the GIL).
PROPOSERS = 4


@dataclass
class Asked:
    """What the proposer made of a study's evaluations: its summary and the next step."""

    summary: Summary
    step: Proposal | Finished | None
    eval_s: float | None

    @property
    def infill(self) -> int:
        """Designs an EGO run proposed (0 for an initial design, a sweep or no proposal)."""
        step = self.step
        return len(step.X) if isinstance(step, Proposal) and step.batch > 0 else 0


def propose(spec: StudySpec, evaluations: list[Evaluation], want: int,
            batch_size: int | None) -> Asked:
    """The proposer's work on one study (pure: the evaluations in, the step out).

    ``want`` designs are wanted now (asynchronous schedule), or 0 for the
    synchronous schedule's next batch (asked only when nothing is outstanding)
    or for a summary alone.
    """
    driver = Driver(spec)
    step = None
    if spec.schedule == Schedule.SYNCHRONOUS:
        if want and not any(e.state in OUTSTANDING for e in evaluations):
            step = driver.next(evaluations, batch_size or 1)
    elif want:
        step = driver.next_async(evaluations, want, batch_size or 1)
    walls = [e.wall_s for e in evaluations if e.wall_s and e.state == EvaluationState.DONE]
    eval_s = statistics.median(walls[-RECENT:]) if walls else None
    return Asked(driver.summary(evaluations), step, eval_s)


class OptimizerService:
    """Reconcile the store with the queue and drive every active study.

    Parameters
    ----------
    store : Store
        The database (source of truth).
    backend : Backend
        The job transport.
    poll_s : float
        Longest wait between passes, and the period of the full passes (a
        finished job wakes the loop earlier).
    study_ids : set of int, optional
        Drive only these studies (``rotoropt run``); default: all.
    lease_s : float
        The service holds the store's ``optimizer`` lease, renewed every pass
        and by every write; a second service on the same store waits until it
        expires, and once it has taken it the first one's writes fail.
    """

    def __init__(
        self,
        store: Store,
        backend: Backend,
        poll_s: float = 0.5,
        study_ids=None,
        lease_s: float = 30.0,
    ):
        self.base_store = store
        self.store = store
        self.backend = backend
        self.poll_s = poll_s
        self.study_ids = set(study_ids) if study_ids is not None else None
        self.lease_s = max(lease_s, 4 * poll_s)
        self.owner = f"{socket.gethostname()}-{os.getpid()}-{uuid.uuid4().hex[:6]}"
        self._proposer: ThreadPoolExecutor | None = None
        self._asks: dict[int, Future] = {}
        self._waiting: set[int] = set()
        self._jobs: dict[str, Evaluation] = {}
        self._workers = 0
        self._asked_at: dict[int, float] = {}
        self._ask_s: dict[int, list[float]] = {}
        self._eval_s: dict[int, float] = {}
        self._changed: set[int | None] = set()
        self._last_full = -math.inf
        self._lease_due = -math.inf
        self._fence: Fence | None = None
        self._standby_for: str | None = None

    # The lease ------------------------------------------------------------------

    def _hold_lease(self) -> bool:
        """Take or renew the store's lease (every quarter of its time); False while
        another service holds it (said once per holder, not every pass)."""
        now = time.monotonic()
        if self._fence is not None and now < self._lease_due:
            return True
        held = self.base_store.acquire_lease(LEASE, self.owner, self.lease_s)
        if isinstance(held, str):
            if self._fence is not None:
                log.warning("optimizer service %s took this store's lease; standing by", held)
                self._stand_by()
            elif held != self._standby_for:
                log.warning("optimizer service %s drives this store; standing by", held)
            self._standby_for = held
            return False
        if self._fence is not None and held.token != self._fence.token:
            self._stand_by()  # held by another meanwhile: what this one knew is stale
        if self._standby_for is not None:
            log.info("took this store's lease (from %s)", self._standby_for)
            self._standby_for = None
        self._fence = held
        self.store = self.base_store.fenced(held)
        self._lease_due = now + self.lease_s / 4
        return True

    def _stand_by(self) -> None:
        """Forget everything held in memory (the store and the new holder have it)."""
        self._close_proposer()
        self._fence = None
        self.store = self.base_store
        self._lease_due = self._last_full = -math.inf
        self._jobs.clear()
        self._waiting.clear()
        self._changed.clear()

    # Reconciliation -------------------------------------------------------------

    def _job(self, e: Evaluation, attempt: int | None = None) -> Job:
        """The job of an evaluation's ``attempt`` (default: its next one)."""
        options = dict(e.options or {})
        timeout = float(options.pop("eval_timeout_s", 3600.0))
        return Job(
            e.id,
            e.attempts + 1 if attempt is None else attempt,
            e.problem,
            e.design,
            e.config or {},
            options,
            timeout,
            namespace=f"rotoropt-{self.store.instance[:12]}",
        )

    def submit(self, rows: list[Evaluation]) -> None:
        """Enqueue the next attempt of each evaluation (recorded in the store first)."""
        if not rows:
            return
        jobs = [self._job(e) for e in rows]
        self.store.mark_submitted([(job.evaluation_id, job.id) for job in jobs])
        for e, job in zip(rows, jobs, strict=True):
            self._jobs.pop(e.job_id, None)
            e.attempts, e.job_id, e.state = job.attempt, job.id, EvaluationState.PENDING
            self._jobs[job.id] = e
        self.backend.submit(jobs)

    def _outcome(self, e: Evaluation, state: JobState) -> Outcome:
        """The stored outcome of a finished job: done, or failed with the reason."""
        try:
            output = JobOutput.model_validate(state.output)
            if output.evaluation_id != e.id:
                raise MalformedResult(f"the output of evaluation {output.evaluation_id}")
            result = parse_result(output.result)
        except (ValidationError, MalformedResult) as err:
            reason = f"malformed job output: {str(err).splitlines()[0]}"
            return Outcome(e.id, EvaluationState.FAILED, None, reason)
        bad = result.unusable()
        state = EvaluationState.FAILED if bad else EvaluationState.DONE
        return Outcome(e.id, state, output.result, bad, output.wall_s)

    def collect(self, seen: list[tuple[Evaluation, JobState]]) -> set[int | None]:
        """Apply job states to their evaluations; the studies with evaluations finished now.

        Results are stored in one transaction, each at most once, and only
        from the job enqueued for the evaluation's current attempt, with the
        arguments it was enqueued with (:attr:`Job.digest`); failed and lost
        jobs are enqueued again until their evaluation's last attempt.
        """
        outcomes, again, running = [], [], []
        for e, state in seen:
            enqueued = self._job(e, e.attempts)
            if state.status == JobStatus.FINISHED and state.digest != enqueued.digest:
                reason = "a result not from the job enqueued for this evaluation and attempt"
                log.warning("evaluation %d: refused %s", e.id, reason)
                state = JobState(JobStatus.FAILED, reason=reason)
            if state.status == JobStatus.FINISHED:
                outcomes.append((e, self._outcome(e, state)))
            elif state.status in (JobStatus.FAILED, JobStatus.LOST):
                reason = state.reason or state.status
                if e.attempts < e.max_attempts:
                    log.info("evaluation %d: %s; enqueued again", e.id, reason)
                    again.append(e)
                else:
                    reason = f"{reason} (after {e.attempts} attempts)"
                    outcomes.append((e, Outcome(e.id, EvaluationState.FAILED, None, reason)))
            elif state.status == JobStatus.RUNNING and e.state == EvaluationState.PENDING:
                running.append(e)
        stored = self.store.finish([o for _, o in outcomes]) if outcomes else []
        for e, _ in outcomes:
            self._jobs.pop(e.job_id, None)
        self.submit(again)
        if running:
            self.store.mark_running([e.id for e in running])
            for e in running:
                e.state = EvaluationState.RUNNING
        return {e.study_id for (e, _), new in zip(outcomes, stored, strict=True) if new}

    def queue_share(self, studies: int) -> int:
        """Jobs of one study in the queue at once: :data:`QUEUED_PER_WORKER` per live
        worker, shared among ``studies`` active studies (at least one each)."""
        return max(1, math.ceil(QUEUED_PER_WORKER * max(1, self._workers) / studies))

    def ask_in_evaluations(self, study_id: int) -> float | None:
        """The slowest of a study's recent infill asks, in its recent evaluations'
        median time; None before both are measured."""
        asks, eval_s = self._ask_s.get(study_id), self._eval_s.get(study_id)
        return max(asks) / eval_s if asks and eval_s else None

    def target(self, study_id: int, studies: int) -> int:
        """Designs an asynchronous study holds outstanding (the driver keeps the budget).

        Its share of the queue plus a lead deep enough for its workers to stay busy
        through an ask (:data:`LEAD_MARGIN` times the designs they finish during its
        slowest recent ask); one design per worker while its asks take longer than
        :data:`ASK_BOUND` evaluations, and one more until its first infill ask is
        measured (that ask, of a design per worker, then starts when a worker's
        worth of the initial design is left to run).
        """
        workers = max(1, self._workers) / studies
        ask = self.ask_in_evaluations(study_id)
        if ask is None:
            return math.ceil(workers) + 1  # its first ask starts once a wave has finished
        if ask > ASK_BOUND:
            return math.ceil(workers)
        lead = math.ceil(workers * min(MAX_LEAD_PER_WORKER, LEAD_MARGIN * ask))
        return self.queue_share(studies) + lead

    def reconcile(
        self, ended: dict[str, JobState] | None = None, full: bool = True
    ) -> set[int | None]:
        """One reconciliation pass; returns the ids of studies whose evaluations finished.

        ``ended``: the jobs the backend reported ended (their states), of
        which those this service enqueued are collected first. A ``full``
        pass then reads the outstanding evaluations from the store and asks
        the queue for all of them.
        """
        ended = ended or {}
        changed = self.collect([(self._jobs[j], s) for j, s in ended.items() if j in self._jobs])
        if full:
            outstanding = [e for e in self.store.outstanding(submitted=True)
                           if self._drives(e.study_id)]
            self._jobs = {e.job_id: e for e in outstanding if e.job_id}
            states = self.backend.states(list(self._jobs))
            changed |= self.collect([(e, states[j]) for j, e in self._jobs.items()])
        return changed

    def enqueue(self, studies: list[Study]) -> None:
        """Enqueue evaluations never enqueued, oldest first, within each study's share.

        So one study's long initial design does not hold back the others'
        proposals (single analyses are always enqueued at once); only the rows
        that fit in a share are read from the store.
        """
        share = self.queue_share(len(studies) or 1)
        queued = Counter(e.study_id for e in self._jobs.values())
        take = {s.id: share - queued[s.id] for s in studies if queued[s.id] < share}
        self.submit(self.store.unsubmitted(take))

    def _say_if_no_worker(self, studies: list[Study]) -> None:
        """Put in each active study's message that no live worker serves the queue (a
        worker on another Redis database or queue name), and take it out once one does."""
        reason = None if self._workers else self.backend.no_worker_reason()
        for study in studies:
            if reason and study.message != reason:
                self.store.set_study_state(study.id, study.state, reason)
            elif not reason and (study.message or "").startswith(NO_WORKER):
                self.store.set_study_state(study.id, study.state, "")

    def _drives(self, study_id: int | None) -> bool:
        return study_id is None or self.study_ids is None or study_id in self.study_ids

    def _cancel_stopped(self) -> None:
        """Cancel the jobs and fail the outstanding evaluations of cancelled studies (once:
        the store's query reads only outstanding rows, so a pass does not grow with a
        cancelled study's finished evaluations)."""
        rows = [e for e in self.store.cancelled_outstanding() if self._drives(e.study_id)]
        if rows:
            self.backend.cancel([e.job_id for e in rows if e.job_id])
            for study_id in sorted({e.study_id for e in rows}):
                self.store.fail_outstanding(study_id)

    def _studies(self, states) -> list[Study]:
        return [s for s in self.store.studies(states) if self._drives(s.id)]

    # Studies --------------------------------------------------------------------

    def advance(self, study: Study, studies: int) -> None:
        """Write what the proposer made of a study, and hand it the study again if needed.

        The proposer gets the study when it wants designs (synchronous: nothing
        outstanding; asynchronous: fewer outstanding than its share of the queue
        plus its lead, out of ``studies`` active ones: :meth:`target`) or, for the summary,
        when results arrived since its last look (at most every
        :data:`SUMMARY_EVERY_S`). A study whose last ask had nothing to propose
        waits for results.
        """
        if study.state == StudyState.QUEUED:
            self.store.set_study_state(study.id, StudyState.RUNNING)
        asking = self._asks.get(study.id)
        if asking is not None:
            if not asking.done():
                return
            del self._asks[study.id]
            took = time.monotonic() - self._asked_at[study.id]
            asked = asking.result()
            if asked.infill:
                recent = self._ask_s.get(study.id, [])[1 - RECENT_ASKS:]
                self._ask_s[study.id] = [*recent, took]
            if asked.eval_s:
                self._eval_s[study.id] = asked.eval_s
            self._apply(study, asked)
            if asked.step is None:
                self._waiting.add(study.id)
        fresh = study.id in self._changed
        if fresh:
            self._waiting.discard(study.id)
        counts = self.store.counts(study.id)
        outstanding = counts[EvaluationState.PENDING] + counts[EvaluationState.RUNNING]
        spec = StudySpec.model_validate(study.spec)
        if study.id in self._waiting:
            want = 0
        elif spec.schedule == Schedule.SYNCHRONOUS:
            want = 0 if outstanding else 1
        else:
            want = max(0, self.target(study.id, studies) - outstanding)
            if want and self.ask_in_evaluations(study.id) is None:
                # its first infill ask, while its initial design runs: a design per
                # worker rather than the one missing when it starts
                want = max(want, math.ceil(max(1, self._workers) / studies))
        if not (want or fresh or not study.summary):
            return
        since = time.monotonic() - self._asked_at.get(study.id, -math.inf)
        if not want and study.summary and since < SUMMARY_EVERY_S:
            return  # its summary alone, at most every SUMMARY_EVERY_S: looked at again then
        self._changed.discard(study.id)
        evaluations = self.store.study_evaluations(study.id)
        batch_size = study.batch_size
        if batch_size is None and want and any(e.batch == 0 for e in evaluations):
            batch_size = spec.batch_size or max(1, self.backend.workers())
            self.store.set_batch_size(study.id, batch_size)
        if self._proposer is None:
            self._proposer = ThreadPoolExecutor(PROPOSERS, thread_name_prefix="rotoropt-propose")
        self._asked_at[study.id] = time.monotonic()
        self._asks[study.id] = self._proposer.submit(
            propose, spec, evaluations, want, batch_size
        )

    def _due(self, study_id: int) -> bool:
        """Whether a study needs looking at between full passes: results arrived, or the
        proposer answered."""
        asking = self._asks.get(study_id)
        return study_id in self._changed or (asking is not None and asking.done())

    def _close_proposer(self) -> None:
        if self._proposer is not None:
            self._proposer.shutdown(wait=False, cancel_futures=True)
            self._proposer = None
        self._asks.clear()

    def _apply(self, study: Study, asked: Asked) -> None:
        self.store.set_summary(study.id, asked.summary.model_dump(mode="json"))
        if isinstance(asked.step, Finished):
            self.store.set_study_state(study.id, StudyState.DONE, asked.step.message)
            log.info("study %d done: %s", study.id, asked.step.message)
        elif isinstance(asked.step, Proposal):
            self._add(study, asked.step)

    def _add(self, study: Study, step: Proposal) -> None:
        spec = StudySpec.model_validate(study.spec)
        names = spec.problem_space().variables
        options = {"eval_delay_s": spec.eval_delay_s, "eval_timeout_s": spec.eval_timeout_s}
        control = step.phase.control
        if control is not None:
            options["control"] = control
        rows = []
        for x in step.X:
            design = design_dict(names, x)
            rows.append(
                {
                    "study_id": study.id,
                    "problem": spec.problem,
                    "design": design,
                    "config": spec.config,
                    "options": options,
                    "design_hash": design_hash(spec.problem, design, spec.config, control),
                    "max_attempts": spec.max_attempts,
                    "phase": step.phase.index,
                    "batch": step.batch,
                }
            )
        self.store.add_evaluations(rows)

    def tick(self, ended: dict[str, JobState] | None = None, full: bool = True) -> bool:
        """One pass: cancellations, reconciliation, every active study, then the queue.

        ``ended``: the jobs reported ended since the last pass; a pass that is
        not ``full`` looks only at them and at the studies they concern. Returns
        False (and does nothing) while another service holds the lease.
        """
        if not self._hold_lease():
            return False
        self._changed |= self.reconcile(ended, full=False)  # the ended jobs first
        if full:
            self._cancel_stopped()
            self._changed |= self.reconcile(full=True)
        studies = self._studies(ACTIVE_STUDY)
        if full:
            self._workers = self.backend.workers()
            self._say_if_no_worker(studies)
        for study in studies:
            if not full and not self._due(study.id):
                continue
            try:
                self.advance(study, len(studies))
            except (QueueUnavailable, OperationalError, LeaseLost):
                raise
            except Exception as err:  # a broken study must not stop the others
                log.exception("study %d failed", study.id)
                self._asks.pop(study.id, None)
                message = f"{type(err).__name__}: {err}"
                self.store.set_study_state(study.id, StudyState.FAILED, message)
        self.enqueue(studies)
        return True

    def active(self) -> bool:
        """Whether any driven study is still queued or running, or a single analysis pending."""
        if self._studies(ACTIVE_STUDY):
            return True
        return any(e.study_id is None for e in self.store.outstanding())

    def run(self, until_idle: bool = False, deadline_s: float | None = None, on_tick=None) -> None:
        """Loop until stopped (or, with ``until_idle``, until no study is active).

        Parameters
        ----------
        until_idle : bool
            Return when every driven study is finished.
        deadline_s : float, optional
            Return after this many seconds.
        on_tick : callable, optional
            Called after each pass (progress bars).
        """
        start = time.monotonic()
        ended, full = {}, True
        try:
            while True:
                try:
                    if full:
                        self._last_full = time.monotonic()
                    if self.tick(ended, full) and until_idle and full and not self.active():
                        self._cancel_stopped()  # a study cancelled during that pass
                        return
                    if on_tick is not None:
                        on_tick()
                    ended = self.backend.wait(self._wait_s())
                    full = time.monotonic() - self._last_full >= self.poll_s
                except (QueueUnavailable, OperationalError) as err:
                    log.warning("%s; retrying", str(err).splitlines()[0])
                    time.sleep(self.poll_s)
                    ended, full = {}, True
                except LeaseLost as err:
                    log.warning("%s: its writes are refused; standing by", err)
                    self._stand_by()
                    time.sleep(self.poll_s)
                    ended, full = {}, True
                if deadline_s is not None and time.monotonic() - start > deadline_s:
                    return
        finally:
            self._close_proposer()
            if self._fence is not None:
                self.base_store.release_lease(self._fence)
                self._fence, self.store = None, self.base_store

    def _wait_s(self) -> float:
        """How long to wait for a job's end: until the next full pass, shorter while asking."""
        until_full = max(0.0, self._last_full + self.poll_s - time.monotonic())
        return min(until_full, ASK_POLL_S) if self._asks else until_full
