"""The REST API's request and response bodies (the spec of a study is :class:`StudySpec`)."""

import math
from datetime import datetime
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from services.states import EvaluationState, StudyState
from services.store import Evaluation, Study
from services.studies import problems
from services.studies.results import Point, Summary
from services.studies.spec import EvalDelay, EvalTimeout, MaxAttempts, StudySpec
from simulator.errors import InputError


class EvaluationCreate(BaseModel):
    """One design of one problem, for a single analysis (``POST /evaluations``)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    problem: problems.ProblemName = "rotor"
    design: dict[str, Annotated[float, Field(strict=True)]] = Field(
        default_factory=dict, description="name -> value"
    )
    config: dict = Field(default_factory=dict, description="simulator configuration overrides")
    control: Literal["none"] | None = Field(
        None, description="rotor active control: none (HHC is not available yet)"
    )
    eval_delay_s: EvalDelay = 0.0
    eval_timeout_s: EvalTimeout = 3600.0
    max_attempts: MaxAttempts = 3

    def checked_design(self) -> dict:
        """The complete design, checked against the problem's bounds (InputError naming it)."""
        if self.problem == problems.ROTOR:
            from simulator import config_from_dict, validate_design

            try:
                config_from_dict(self.config)
            except InputError as err:
                raise InputError(f"config.{err.field}", err.message) from None
            return validate_design(self.design)
        if self.config:
            raise InputError("config", "analytic problems take no simulator configuration")
        if self.control is not None:
            raise InputError("control", "analytic problems take no active control")
        problem = problems.get_problem(self.problem)
        for name in self.design:
            if name not in problem.variables:
                raise InputError(f"design.{name}", "unknown design variable")
        design = {}
        for name, lo, hi in zip(problem.variables, problem.lower, problem.upper, strict=True):
            if name not in self.design:
                raise InputError(f"design.{name}", "missing")
            value = self.design[name]
            if not (math.isfinite(value) and lo <= value <= hi):
                raise InputError(
                    f"design.{name}", f"{value:g} is outside the bounds [{lo:g}, {hi:g}]"
                )
            design[name] = value
        return design


class EvaluationPublic(BaseModel):
    id: int
    study_id: int | None
    state: EvaluationState
    problem: str
    design: dict
    result: dict | None
    reason: str | None
    attempts: int
    phase: int
    batch: int
    created_at: datetime
    finished_at: datetime | None
    wall_s: float | None

    @classmethod
    def of(cls, e: Evaluation) -> "EvaluationPublic":
        return cls(
            id=e.id,
            study_id=e.study_id,
            state=e.state,
            problem=e.problem,
            design=e.design,
            result=e.result,
            reason=e.reason,
            attempts=e.attempts,
            phase=e.phase,
            batch=e.batch,
            created_at=e.created_at,
            finished_at=e.finished_at,
            wall_s=e.wall_s,
        )


class EvaluationsPublic(BaseModel):
    items: list[EvaluationPublic]
    total: int


class Counts(BaseModel):
    pending: int
    running: int
    done: int
    failed: int


class StudyPublic(BaseModel):
    id: int
    name: str
    state: StudyState
    message: str
    spec: dict
    counts: Counts
    budget: int
    best: dict[str, Point]
    pareto: list[Point]
    objectives: list[str]
    trust: dict | None
    created_at: datetime
    updated_at: datetime
    finished_at: datetime | None

    @classmethod
    def of(cls, s: Study, counts: dict) -> "StudyPublic":
        spec = StudySpec.model_validate(s.spec)
        summary = Summary.model_validate(s.summary or {})
        return cls(
            id=s.id,
            name=s.name,
            state=s.state,
            message=s.message,
            spec=s.spec,
            counts=Counts(**counts),
            budget=spec.budget,
            best=summary.best,
            pareto=summary.pareto,
            objectives=summary.objectives or list(spec.objective_names()),
            trust=summary.trust,
            created_at=s.created_at,
            updated_at=s.updated_at,
            finished_at=s.finished_at,
        )


class StudiesPublic(BaseModel):
    items: list[StudyPublic]
    total: int


class Health(BaseModel):
    status: str
    store: str
    queue: str


class Metrics(BaseModel):
    queue_depth: int | None
    workers_alive: int | None
    evaluations_per_minute: float
    studies_active: int


class EvaluationColumns(BaseModel):
    """Evaluations as the status page plots and lists them, one list per field.

    Entry ``i`` of every list (and of every list of ``objectives``) belongs
    to the evaluation ``id[i]``: no design, no full result. ``phase`` indexes
    ``roles``, the step of the study each phase belongs to (``ego``,
    ``baseline``, ``sweep``; an evaluation of a phase past the list, a single
    analysis, has none); ``w_alpha`` is the active-control weight of a
    controlled rotor evaluation (None: uncontrolled), ``feasible`` whether it
    converged with finite objectives and every constraint g <= 0; the
    objectives of an evaluation without a result (``converged`` None) are None.
    """

    total: int
    cursor: str | None = Field(
        None, description="pass as `after` for the evaluations that finished after these"
    )
    roles: list[str]
    id: list[int]
    state: list[EvaluationState]
    phase: list[int]
    batch: list[int]
    attempts: list[int]
    converged: list[bool | None]
    feasible: list[bool | None]
    reason: list[str | None]
    wall_s: list[float | None]
    w_alpha: list[float | None]
    objectives: dict[str, list[float | None]]


class VariableBar(BaseModel):
    """A design variable of one design against its bounds and the baseline blade's value."""

    name: str
    unit: str
    description: str
    lower: float
    upper: float
    baseline: float | None
    value: float | None


class ConstraintMargin(BaseModel):
    """One constraint of a design: g (g <= 0 feasible) and whether it is violated."""

    name: str
    g: float | None
    violated: bool


class Interval(BaseModel):
    lower: float
    upper: float


class FrequencyPlacement(BaseModel):
    """The frequency-placement box (paper Eqs. 5-6, 23-25) and the resonance margin, per rev."""

    lag: Interval
    flap: Interval
    torsion: Interval
    resonance_margin: float
    resonance_max_harmonic: int


class DesignDetail(BaseModel):
    """Everything the design panel of the status page shows of one evaluation.

    ``reductions`` are the paper's (Tables 3-6): 100 (J0 - J) / J0 of each
    objective against the study's uncontrolled baseline blade (positive: better),
    and for a controlled evaluation ``uncontrolled_reductions`` those of the same
    blade without its flap.
    """

    evaluation: EvaluationPublic
    role: str | None
    w_alpha: float | None
    variables: list[VariableBar]
    constraints: list[ConstraintMargin]
    frequency_placement: FrequencyPlacement | None
    baseline_id: int | None
    reductions: dict[str, float] | None
    uncontrolled_reductions: dict[str, float] | None
    simulate: str | None = Field(
        None, description="the rotoropt command that evaluates this design again"
    )
