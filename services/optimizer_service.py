"""The optimizer service loop: the single writer of every study's evaluations.

Each pass of :meth:`OptimizerService.tick`

1. reconciles the store with the queue: every outstanding evaluation is asked
   for by its job id; results are collected (idempotently, by evaluation id),
   failures and lost jobs are enqueued again up to the retry limit and then
   marked failed with the reason, evaluations never enqueued are enqueued
   (each study a fair share of the queue at a time);
2. for every active study with nothing outstanding, rebuilds the EGO state
   from the stored evaluations (told in the order they were proposed, so a
   restarted service asks exactly what the first one would have), and asks for
   the next batch, or finishes the study on its budget or the paper's stopping
   rule.

Nothing lives only in memory: killing and restarting the service loses nothing.
"""

import logging
import math
import os
import socket
import time
import uuid
from collections import Counter
from dataclasses import dataclass

import numpy as np
from sqlalchemy.exc import OperationalError

from optimizer import EGO, DesignSpace
from optimizer.pareto import non_dominated
from services.queue import Job, JobState, QueueUnavailable
from services.store import Evaluation, Store, Study, design_hash
from services.study import StudySpec

log = logging.getLogger("rotoropt.optimizer")

#: Name of the store's lease held by the one optimizer service driving it.
LEASE = "optimizer"
#: Jobs one study may have in the queue per live worker (the rest wait in the store).
QUEUED_PER_WORKER = 2


#: What a phase evaluates: an EGO run, the baseline blade, or a W_alpha sweep.
ROLES = ("ego", "baseline", "sweep")
#: The W_alpha settings of the paper's sweeps (sections IV.C and IV.D).
PAPER_W_ALPHA = (0.0, 0.25, 0.5, 0.75, 1.0)


@dataclass(frozen=True)
class Phase:
    """One step of a study: an EGO run, the baseline, or a sweep of W_alpha.

    ``group`` indexes the evaluations that an EGO run is told: phases of one
    group share their evaluations (and the group's initial design); the
    baseline and every sweep have a group of their own. ``weight`` is W of the
    weighted sum of two objectives, None for Pareto EGO or one objective.
    ``role`` is one of :data:`ROLES`: ``"baseline"`` evaluates the baseline
    blade (the reference of every reduction; with ``control`` for the
    baseline's controlled points of Fig. 7), ``"sweep"`` adds the flap with
    the control's W_alpha to the best designs of group 0 (sequential: the
    passive Pareto designs; combined: the combined Pareto designs, the paper's
    local search).
    """

    index: int
    group: int
    control: dict | None
    weight: float | None
    role: str = "ego"
    w_alpha: float | None = None


def plan(spec: StudySpec) -> list[Phase]:
    """The steps of a study, in order.

    Analytic problems: the EGO runs. Rotor: the baseline blade first, then the
    EGO runs (passive and sequential: uncontrolled, over the 15 blade
    variables; combined: controlled, with W_alpha the 16th variable), then for
    sequential and combined one sweep per W_alpha setting, and for sequential
    the baseline blade under control at the same settings.
    """
    two = len(spec.objective_names()) == 2
    weights: list[float | None] = []
    for method in spec.method if two else ["single"]:
        weights.extend(spec.weights if method == "weighted-sum" else [None])
    rotor = spec.problem == "rotor" and spec.kind != "single"
    control = {"mode": "hhc"} if spec.problem == "rotor" and spec.kind == "combined" else None
    phases: list[Phase] = []

    def add(group, control, weight, role, w_alpha=None) -> None:
        phases.append(Phase(len(phases), group, control, weight, role, w_alpha))

    if rotor:
        add(1, None, None, "baseline")
    for weight in weights:
        add(0, control, weight, "ego")
    if rotor and spec.kind in ("sequential", "combined"):
        for w in spec.w_alpha or PAPER_W_ALPHA:
            w = float(w)
            hhc = control or {"mode": "hhc", "w_alpha": w}
            add(max(p.group for p in phases) + 1, hhc, None, "sweep", w)
            if spec.kind == "sequential":
                add(max(p.group for p in phases) + 1, hhc, None, "baseline", w)
    return phases


@dataclass
class Proposal:
    """Designs to evaluate next (physical units), with their phase and batch index."""

    X: np.ndarray
    phase: Phase
    batch: int


def objective_vector(evaluation: Evaluation, names: tuple[str, ...]) -> np.ndarray:
    """Objectives of a finished evaluation; NaN when it failed or did not converge."""
    result = evaluation.result or {}
    if evaluation.state != "done" or not result.get("converged", False):
        return np.full(len(names), np.nan)
    objectives = result.get("objectives") or {}
    return np.array([_number(objectives.get(n)) for n in names])


def constraint_vector(evaluation: Evaluation, names: tuple[str, ...]) -> np.ndarray:
    result = evaluation.result or {}
    if evaluation.state != "done" or not result.get("converged", False):
        return np.full(len(names), np.nan)
    constraints = result.get("constraints") or {}
    return np.array([_number(constraints.get(n)) for n in names])


def _number(value) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return math.nan
    return value if math.isfinite(value) else math.nan


class Driver:
    """The EGO runs of one study, rebuilt from its stored evaluations.

    Parameters
    ----------
    spec : StudySpec
        The validated study spec.
    """

    def __init__(self, spec: StudySpec):
        self.spec = spec
        self.problem = spec.problem_space()
        self.space = DesignSpace(
            names=self.problem.variables, lower=self.problem.lower, upper=self.problem.upper
        )
        self.objectives = spec.objective_names()
        self.phases = plan(spec)
        ego_phases = [p for p in self.phases if p.role == "ego"]
        n_groups = len({p.group for p in ego_phases})
        spare = max(0, spec.budget - n_groups * spec.initial_samples)
        self.phase_budget = {p.index: spare // len(ego_phases) for p in ego_phases}
        self.phase_budget[ego_phases[-1].index] += spare - sum(self.phase_budget.values())

    def initial_design(self, group: int) -> np.ndarray:
        ego = EGO(self.space, seed=self.spec.seed + group)
        return ego.initial_design(self.spec.initial_samples)

    def baseline_design(self) -> np.ndarray:
        """The baseline blade as one row (physical units; W_alpha from the control)."""
        from simulator.design import W_ALPHA, baseline_design

        base = {**baseline_design(), W_ALPHA.name: W_ALPHA.baseline}
        return np.array([[base[n] for n in self.space.names]])

    def best_designs(self, evaluations: list[Evaluation]) -> list[Evaluation]:
        """The feasible non-dominated evaluations of group 0, at most ``sweep_designs``.

        When the front has more, they are taken evenly spaced along it (sorted
        by the first objective, both ends included). Identical designs count once.
        """
        rows = [
            e
            for e in evaluations
            if self.phases[e.phase].group == 0 and is_feasible(e, self.objectives)
        ]
        if not rows:
            return []
        Y = np.array([objective_vector(e, self.objectives) for e in rows])
        front = [rows[i] for i in np.flatnonzero(non_dominated(Y))]
        unique = {}
        for e in sorted(front, key=lambda e: (objective_vector(e, self.objectives)[0], e.id)):
            unique.setdefault(e.design_hash, e)
        front = list(unique.values())
        n = self.spec.sweep_designs
        if len(front) > n:
            front = [front[i] for i in np.unique(np.round(np.linspace(0, len(front) - 1, n)))
                     .astype(int)]
        return front

    def fixed_rows(self, evaluations: list[Evaluation], phase: Phase) -> np.ndarray:
        """What a baseline or sweep phase still has to evaluate (none once it is done).

        A sweep evaluates the best designs of group 0 with the phase's W_alpha
        (it starts once every EGO run has ended, so it comes after them in
        :func:`plan`). A row that the study already holds (a combined design
        found at that very W_alpha) is not evaluated again.
        """
        if any(e.phase == phase.index for e in evaluations):
            return np.empty((0, len(self.space.names)))
        if phase.role == "baseline":
            X = self.baseline_design()
        else:
            rows = self.best_designs(evaluations)
            X = np.array([[e.design[n] for n in self.space.names] for e in rows])
            X = X.reshape(len(rows), len(self.space.names))
            if "w_alpha" in self.space.names:
                X[:, self.space.names.index("w_alpha")] = phase.w_alpha
        held = {e.design_hash for e in evaluations}
        keep = [
            design_hash(self.spec.problem, design_dict(self.space.names, x), self.spec.config,
                        phase.control) not in held
            for x in X
        ]
        return X[np.array(keep, dtype=bool)] if len(X) else X

    def _constraint_names(self, rows: list[Evaluation]) -> tuple[str, ...]:
        for row in rows:
            if row.state == "done" and (row.result or {}).get("converged"):
                return tuple(sorted((row.result.get("constraints") or {}).keys()))
        return ()

    def ego(self, phase: Phase, evaluations: list[Evaluation], batch_size: int) -> EGO:
        """The EGO of ``phase``, told the group's earlier data then its own batches in order.

        An uncontrolled rotor EGO run is also told the baseline blade (evaluated
        first, under the same conditions): the design it is to improve on.
        """
        group_rows = [
            e for e in evaluations
            if self.phases[e.phase].group == phase.group or (
                self.phases[e.phase].role == "baseline" and phase.control is None
                and self.phases[e.phase].control is None)
        ]
        prior = [e for e in group_rows if e.phase < phase.index or e.batch == 0]
        own = [e for e in group_rows if e.phase == phase.index and e.batch > 0]
        constraints = self._constraint_names(group_rows)
        ego = EGO(
            self.space,
            n_objectives=len(self.objectives),
            n_constraints=len(constraints),
            batch_size=batch_size,
            seed=self.spec.seed + 1000 * (phase.index + 1),
            n_initial=len(prior),
            objective_weight=phase.weight,
            weights=tuple(self.spec.weif_schedule),
        )
        for rows in [prior] + [
            [e for e in own if e.batch == b] for b in sorted({e.batch for e in own})
        ]:
            if rows:
                X = np.array([[e.design[n] for n in self.space.names] for e in rows])
                Y = np.array([objective_vector(e, self.objectives) for e in rows])
                G = (
                    np.array([constraint_vector(e, constraints) for e in rows])
                    if constraints
                    else None
                )
                ego.tell(X, Y, G)
        return ego

    def next(self, evaluations: list[Evaluation], batch_size: int) -> Proposal | str:
        """The next batch to evaluate, or the reason the study is finished.

        The EGO runs share ``budget``; the baseline and the sweeps come on top.
        """
        total = sum(1 for e in evaluations if self.phases[e.phase].role == "ego")
        budget_hit = False
        for phase in self.phases:
            own = [e for e in evaluations if e.phase == phase.index]
            if phase.role != "ego":
                X = self.fixed_rows(evaluations, phase)
                if len(X):
                    return Proposal(X, phase, 0)
                continue
            first_of_group = all(
                p.group != phase.group for p in self.phases[: phase.index] if p.role == "ego"
            )
            if first_of_group and not any(e.batch == 0 for e in own):
                if total + self.spec.initial_samples > self.spec.budget:
                    budget_hit = True
                    continue
                return Proposal(self.initial_design(phase.group), phase, 0)
            used = sum(1 for e in own if e.batch > 0)
            ego = self.ego(phase, evaluations, batch_size)
            if ego.converged or used >= self.phase_budget[phase.index]:
                continue
            n = min(batch_size, self.phase_budget[phase.index] - used, self.spec.budget - total)
            if n <= 0:
                budget_hit = True
                continue
            batch = max((e.batch for e in own), default=0) + 1
            return Proposal(ego.ask(n), phase, batch)
        if budget_hit or total >= self.spec.budget:
            return f"budget of {self.spec.budget} evaluations reached"
        return "converged (stopping rule: an iteration at the local weight did not improve)"

    def summary(self, evaluations: list[Evaluation], batch_size: int | None) -> dict:
        """Best designs and Pareto set of the finished evaluations, for ``GET /studies/{id}``."""
        done = [e for e in evaluations if e.state == "done"]
        feasible = [e for e in done if is_feasible(e, self.objectives)]
        Yf = np.array([objective_vector(e, self.objectives) for e in feasible]).reshape(
            -1, len(self.objectives)
        )
        best = {}
        for j, name in enumerate(self.objectives):
            if feasible:
                i = int(np.argmin(Yf[:, j]))
                best[name] = _point(feasible[i], self.objectives)
        pareto = []
        if len(self.objectives) == 2 and feasible:
            front = np.flatnonzero(non_dominated(Yf))
            pareto = sorted(
                (_point(feasible[i], self.objectives) for i in front),
                key=lambda p: p["objectives"][self.objectives[0]],
            )
        return {
            "objectives": list(self.objectives),
            "batch_size": batch_size,
            "best": best,
            "pareto": pareto,
            "feasible": len(feasible),
        }


def design_dict(names: tuple[str, ...], x: np.ndarray) -> dict:
    """A design row as the name -> value dict that is stored and hashed."""
    return {n: float(v) for n, v in zip(names, x, strict=True)}


def is_feasible(e: Evaluation, names: tuple[str, ...]) -> bool:
    if not np.all(np.isfinite(objective_vector(e, names))):
        return False
    g = (e.result or {}).get("constraints") or {}
    return all(_number(v) <= 0 for v in g.values())


def _point(e: Evaluation, names: tuple[str, ...]) -> dict:
    objectives = (e.result or {}).get("objectives") or {}
    return {
        "evaluation_id": e.id,
        "design": e.design,
        "objectives": {n: objectives[n] for n in names},
        "control": (e.options or {}).get("control"),
    }


def nan_objective(result: dict) -> str | None:
    """The reason a returned result is unusable (a NaN or infinite objective), else None."""
    objectives = result.get("objectives") if isinstance(result, dict) else None
    if not isinstance(objectives, dict):
        return "the result has no objectives"
    for name, value in objectives.items():
        if value is None or (isinstance(value, float) and not math.isfinite(value)):
            return f"objective {name} is {value} (not a finite number)"
    return None


class OptimizerService:
    """Reconcile the store with the queue and drive every active study.

    Parameters
    ----------
    store : Store
        The database (source of truth).
    backend : RQBackend or EmbeddedBackend
        The job transport.
    poll_s : float
        Longest wait between passes (a finished job wakes the loop earlier).
    study_ids : set of int, optional
        Drive only these studies (``rotoropt run``); default: all.
    lease_s : float
        The service holds the store's ``optimizer`` lease, renewed every pass;
        a second service on the same store waits until it expires.
    """

    def __init__(
        self, store: Store, backend, poll_s: float = 0.5, study_ids=None, lease_s: float = 30.0
    ):
        self.store = store
        self.backend = backend
        self.poll_s = poll_s
        self.study_ids = set(study_ids) if study_ids is not None else None
        self.lease_s = max(lease_s, 4 * poll_s)
        self.owner = f"{socket.gethostname()}-{os.getpid()}-{uuid.uuid4().hex[:6]}"

    # Reconciliation ---------------------------------------------------------

    def _job(self, e: Evaluation) -> Job:
        options = dict(e.options or {})
        timeout = float(options.pop("eval_timeout_s", 3600.0))
        return Job(
            e.id,
            e.attempts + 1,
            e.problem,
            e.design,
            e.config or {},
            options,
            timeout,
            namespace=f"rotoropt-{self.store.instance[:12]}",
        )

    def submit(self, e: Evaluation) -> None:
        job = self._job(e)
        self.store.mark_submitted(e.id, job.id)
        self.backend.submit(job)

    def _retry_or_fail(self, e: Evaluation, reason: str) -> None:
        if e.attempts < e.max_attempts:
            log.info("evaluation %d: %s; enqueued again", e.id, reason)
            self.submit(e)
        else:
            self.store.finish(e.id, "failed", None, f"{reason} (after {e.attempts} attempts)")

    def collect(self, e: Evaluation, state: JobState) -> bool:
        """Apply one job state to its evaluation; True when the evaluation finished now."""
        if state.status == "finished":
            output = state.output if isinstance(state.output, dict) else {}
            result = output.get("result")
            if output.get("evaluation_id") != e.id or not isinstance(result, dict):
                return self.store.finish(e.id, "failed", None, "malformed job output")
            bad = nan_objective(result)
            if bad is not None:
                return self.store.finish(e.id, "failed", result, bad, output.get("wall_s"))
            return self.store.finish(e.id, "done", result, None, output.get("wall_s"))
        if state.status in ("failed", "lost"):
            self._retry_or_fail(e, state.reason or state.status)
            return e.attempts >= e.max_attempts
        if state.status == "running" and e.state == "pending":
            self.store.mark_running(e.id)
        return False

    def queue_share(self) -> int:
        """Jobs of one study in the queue at once (:data:`QUEUED_PER_WORKER` per live worker)."""
        return QUEUED_PER_WORKER * max(1, self.backend.workers())

    def reconcile(self) -> set[int | None]:
        """One reconciliation pass; returns the ids of studies whose evaluations finished.

        Evaluations not yet enqueued are enqueued, oldest first, while their
        study has fewer than :meth:`queue_share` jobs in the queue, so that one
        study's long initial design does not hold back the batches of the
        others (single analyses are always enqueued).
        """
        outstanding = self.store.outstanding()
        if self.study_ids is not None:
            outstanding = [
                e for e in outstanding if e.study_id in self.study_ids or e.study_id is None
            ]
        submitted = [e for e in outstanding if e.job_id]
        states = self.backend.states([e.job_id for e in submitted])
        changed = set()
        queued = Counter()
        for e in submitted:
            if self.collect(e, states[e.job_id]):
                changed.add(e.study_id)
            else:
                queued[e.study_id] += 1
        share = self.queue_share()
        for e in outstanding:
            if not e.job_id and (e.study_id is None or queued[e.study_id] < share):
                self.submit(e)
                queued[e.study_id] += 1
        return changed

    def _cancel_stopped(self) -> None:
        for study in self._studies(("cancelled",)):
            rows = [
                e
                for e in self.store.study_evaluations(study.id)
                if e.state in ("pending", "running")
            ]
            if rows:
                self.backend.cancel([e.job_id for e in rows if e.job_id])
                self.store.fail_outstanding(study.id, "study cancelled")

    def _studies(self, states) -> list[Study]:
        rows = self.store.studies(states)
        return [s for s in rows if self.study_ids is None or s.id in self.study_ids]

    # Studies ----------------------------------------------------------------

    def advance(self, study: Study, changed: bool) -> None:
        """Propose the next batch of a study when nothing of it is outstanding."""
        if study.state == "queued":
            self.store.set_study_state(study.id, "running")
        counts = self.store.counts(study.id)
        if study.summary and not changed and counts["pending"] + counts["running"]:
            return
        spec = StudySpec.model_validate(study.spec)
        driver = Driver(spec)
        evaluations = self.store.study_evaluations(study.id)
        batch_size = (study.summary or {}).get("batch_size")
        if changed or not study.summary:
            self.store.set_summary(study.id, driver.summary(evaluations, batch_size))
        if any(e.state in ("pending", "running") for e in evaluations):
            return
        if batch_size is None and any(e.batch == 0 for e in evaluations):
            batch_size = spec.batch_size or max(1, self.backend.workers())
        step = driver.next(evaluations, batch_size or 1)
        if isinstance(step, str):
            self.store.set_summary(study.id, driver.summary(evaluations, batch_size))
            self.store.set_study_state(study.id, "done", step)
            log.info("study %d done: %s", study.id, step)
            return
        self._add(study, spec, step)
        self.store.set_summary(
            study.id, driver.summary(self.store.study_evaluations(study.id), batch_size)
        )

    def _add(self, study: Study, spec: StudySpec, step: Proposal) -> None:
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
        added = self.store.add_evaluations(rows)
        queued = sum(
            1 for e in self.store.study_evaluations(study.id)
            if e.job_id and e.state in ("pending", "running")
        )
        for e in added:
            if e.state == "pending" and queued < self.queue_share():
                self.submit(e)
                queued += 1

    def tick(self) -> bool:
        """One pass: cancellations, reconciliation, then every active study.

        Returns False (and does nothing) while another service holds the lease.
        """
        holder = self.store.acquire_lease(LEASE, self.owner, self.lease_s)
        if holder is not None:
            log.warning("optimizer service %s drives this store; waiting", holder)
            return False
        self._cancel_stopped()
        changed = self.reconcile()
        for study in self._studies(("queued", "running")):
            try:
                self.advance(study, study.id in changed)
            except (QueueUnavailable, OperationalError):
                raise
            except Exception as err:  # a broken study must not stop the others
                log.exception("study %d failed", study.id)
                self.store.set_study_state(study.id, "failed", f"{type(err).__name__}: {err}")
        return True

    def active(self) -> bool:
        """Whether any driven study is still queued or running, or a single analysis pending."""
        if self._studies(("queued", "running")):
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
        try:
            while True:
                try:
                    if self.tick() and until_idle and not self.active():
                        self._cancel_stopped()  # a study cancelled during that pass
                        return
                    if on_tick is not None:
                        on_tick()
                    self.backend.wait(self.poll_s)
                except (QueueUnavailable, OperationalError) as err:
                    log.warning("%s; retrying", str(err).splitlines()[0])
                    time.sleep(self.poll_s)
                if deadline_s is not None and time.monotonic() - start > deadline_s:
                    return
        finally:
            self.store.release_lease(LEASE, self.owner)
