"""``/studies/{id}/finished`` and ``/studies/{id}/latest``: evaluations as compact columns.

What the status page plots and lists, without designs or results: a rotor
result is several kilobytes, and the page must draw 10,000 of them at once.
The rows come from the store's columns (:func:`services.store.result_digest`),
never from the stored results, read as Core rows (no ORM objects), and go
out as one list per field (:class:`services.api.schemas.EvaluationColumns`).

``finished`` lists the finished evaluations (done or failed) in the order
they finished, from an opaque ``after`` cursor: a client that keeps the rows
it has asks only for those finished since. Its ``total`` is the number of
finished evaluations in the same read, so that a client can tell that it
holds them all.
"""

import json
from datetime import datetime
from typing import Annotated

from fastapi import APIRouter, Query, Response
from fastapi.exceptions import RequestValidationError
from sqlalchemy import String, and_, func, or_, select, type_coerce

from services.api.deps import LargeRead, StoreDep, StudyDep
from services.api.schemas import EvaluationColumns
from services.states import EvaluationState
from services.store import Evaluation
from services.studies.phases import plan
from services.studies.spec import StudySpec

router = APIRouter(prefix="/studies", tags=["studies"])

FINISHED = (EvaluationState.DONE, EvaluationState.FAILED)
CURSOR = r"^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d{1,6})?_\d{1,19}$"
_COLUMNS = (
    Evaluation.id,
    type_coerce(Evaluation.state, String),  # the stored value as it is
    Evaluation.phase,
    Evaluation.batch,
    Evaluation.attempts,
    Evaluation.converged,
    Evaluation.feasible,
    Evaluation.reason,
    Evaluation.wall_s,
)
_FIELDS = ("id", "state", "phase", "batch", "attempts", "converged", "feasible", "reason", "wall_s")
_CONTROL = (
    Evaluation.options["control"]["mode"].as_string(),
    func.coalesce(
        Evaluation.options["control"]["w_alpha"].as_float(), Evaluation.design["w_alpha"].as_float()
    ),
)


def _controlled(spec: StudySpec) -> bool:
    return spec.problem == "rotor" and spec.kind in ("sequential", "combined")


def _columns(spec: StudySpec) -> tuple:
    """The row columns, each objective read from the store as a number (no JSON parsing here);
    the control only for the studies that have one."""
    objectives = (Evaluation.objectives[n].as_float() for n in spec.objective_names())
    return (*_COLUMNS, *objectives, *(_CONTROL if _controlled(spec) else ()))


def _cursor(session, evaluation_id: int, after: str | None) -> str | None:
    """The cursor after the evaluation ``evaluation_id`` (``after`` if it has no finishing time)."""
    stamp = session.scalar(select(Evaluation.finished_at).where(Evaluation.id == evaluation_id))
    return after if stamp is None else f"{stamp.isoformat()}_{evaluation_id}"


def _parse_cursor(text: str) -> tuple[datetime, int]:
    stamp, _, evaluation_id = text.rpartition("_")
    try:
        return datetime.fromisoformat(stamp), int(evaluation_id)
    except ValueError:
        raise RequestValidationError(
            [{"loc": ("query", "after"), "msg": f"not a cursor: {text!r}", "type": "value_error"}]
        ) from None


def _answer(spec: StudySpec, rows, total: int | None, cursor: str | None) -> Response:
    """The rows as the JSON of :class:`EvaluationColumns`: one list per field.

    One list of 10,000 numbers is encoded and parsed in a fraction of the time
    of 10,000 objects with the same fields (the names are not repeated, and the
    client builds no object it does not need).
    """
    names = spec.objective_names()
    n, k = len(_COLUMNS), len(names)
    columns = list(zip(*rows, strict=True)) if rows else [()] * (n + k + 2)
    fields = dict(zip(_FIELDS, columns[:n], strict=True))
    if _controlled(spec):
        mode, w_alpha = columns[n + k], columns[n + k + 1]
        fields["w_alpha"] = [None if m is None else w for m, w in zip(mode, w_alpha, strict=True)]
    else:
        fields["w_alpha"] = [None] * len(rows)
    body = {
        "total": int(total or 0),
        "cursor": cursor,
        "roles": [p.role for p in plan(spec)],
        **fields,
        "objectives": dict(zip(names, columns[n:n + k], strict=True)),
    }
    return Response(json.dumps(body, separators=(",", ":")), media_type="application/json")


@router.get("/{study_id}/finished", response_model=EvaluationColumns, responses={404: {}, 503: {}})
def finished_rows(
    study: StudyDep,
    store: StoreDep,
    _slot: LargeRead,
    after: Annotated[str | None, Query(pattern=CURSOR, description="a previous cursor")] = None,
    limit: Annotated[int, Query(ge=1, le=100_000, description="page size")] = 20_000,
):
    """The study's finished evaluations in finishing order, after the cursor ``after``."""
    spec = StudySpec.model_validate(study.spec)
    where = [Evaluation.study_id == study.id, Evaluation.state.in_(FINISHED)]
    total_query = select(func.count(Evaluation.id)).where(*where)
    if after is not None:
        stamp, last_id = _parse_cursor(after)
        where.append(
            or_(
                Evaluation.finished_at > stamp,
                and_(Evaluation.finished_at == stamp, Evaluation.id > last_id),
            )
        )
    query = (
        select(*_columns(spec))
        .where(*where)
        .order_by(Evaluation.finished_at.asc().nulls_first(), Evaluation.id)
        .limit(limit)
    )
    with store.read() as session:
        rows = session.connection().execute(query).all()  # Core rows: no ORM loading
        total = session.scalar(total_query)
        cursor = _cursor(session, rows[-1][0], after) if rows else after
    return _answer(spec, rows, total, cursor)


@router.get("/{study_id}/latest", response_model=EvaluationColumns, responses={404: {}, 503: {}})
def latest_rows(
    study: StudyDep,
    store: StoreDep,
    _slot: LargeRead,
    limit: Annotated[int, Query(ge=1, le=1000, description="how many")] = 50,
):
    """The study's ``limit`` newest evaluations in any state, newest first."""
    spec = StudySpec.model_validate(study.spec)
    where = Evaluation.study_id == study.id
    # the ids first, from the index alone: only the rows asked for are read from the table
    newest = select(Evaluation.id).where(where).order_by(Evaluation.id.desc()).limit(limit)
    query = select(*_columns(spec)).where(Evaluation.id.in_(newest)).order_by(Evaluation.id.desc())
    with store.read() as session:
        rows = session.connection().execute(query).all()
        total = session.scalar(select(func.count(Evaluation.id)).where(where))
    return _answer(spec, rows, total, None)
