"""The store: studies and evaluations in SQLite (or PostgreSQL) via SQLAlchemy 2.

The store is the source of truth of the service; the queue is only transport.
SQLite runs in WAL mode (readers never block the writer) with a busy timeout,
and every write transaction starts with ``BEGIN IMMEDIATE`` so that two
writers can never deadlock while upgrading a read lock to a write lock.
PostgreSQL is the same code with another URL. Opening a store brings its
schema to the current Alembic revision, in place; an SQLite file is created
on first use, in a directory that must exist.

The optimizer service writes through a fenced store (:meth:`Store.fenced`):
each of its write transactions first renews its lease, and fails with
:class:`LeaseLost` when another service has taken the lease since, so that a
deposed writer never writes. Evaluations go in chunks of
:data:`INSERT_CHUNK` rows, one short transaction each, so that no insert holds
the write lock for long.
"""

import copy
import hashlib
import json
import math
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path

from sqlalchemy import (
    bindparam,
    create_engine,
    event,
    func,
    inspect,
    or_,
    select,
    text,
    update,
)
from sqlalchemy.exc import OperationalError
from sqlalchemy.orm import Session

from services.states import ACTIVE_STUDY, OUTSTANDING, EvaluationState, StudyState
from services.store.models import Evaluation, Lease, StoreInfo, Study, result_digest, utcnow

#: How long a write waits for SQLite's write lock before it fails, s.
BUSY_TIMEOUT_S = 30.0
#: Evaluations inserted per write transaction.
INSERT_CHUNK = 500
#: The reason of the evaluations failed by their study's cancellation.
CANCELLED = "study cancelled"
MIGRATIONS = Path(__file__).parent / "migrations"
#: The schema version of the stores created before Alembic, and its revision.
LEGACY_VERSION, LEGACY_REVISION = 2, "0001"

# The writes of every job's path (the lease renewed by each fenced write, an attempt
# recorded, a result stored), built once as Core statements with bound parameters:
# SQLAlchemy then takes them from its compiled cache, without the ORM's per-statement
# work, about half of each write's CPU time.
_EVALUATIONS, _LEASES = Evaluation.__table__, Lease.__table__
#: An evaluation still outstanding (no expanding IN: the statements run as executemany).
_OUTSTANDING = or_(*(_EVALUATIONS.c.state == state for state in OUTSTANDING))
_RENEW = (
    update(_LEASES)
    .where(_LEASES.c.name == bindparam("b_name"), _LEASES.c.owner == bindparam("b_owner"),
           _LEASES.c.token == bindparam("b_token"))
    .values(expires_at=bindparam("b_expires"))
)
_SUBMITTED = (
    update(_EVALUATIONS)
    .where(_EVALUATIONS.c.id == bindparam("b_id"), _OUTSTANDING)
    .values(attempts=_EVALUATIONS.c.attempts + 1, job_id=bindparam("b_job"),
            state=EvaluationState.PENDING, enqueued_at=bindparam("b_at"))
)
_FINISHED = (
    update(_EVALUATIONS)
    .where(_EVALUATIONS.c.id == bindparam("b_id"), _OUTSTANDING)
    .values(state=bindparam("b_state"), result=bindparam("b_result"),
            objectives=bindparam("b_objectives"), converged=bindparam("b_converged"),
            feasible=bindparam("b_feasible"), reason=bindparam("b_reason"),
            wall_s=bindparam("b_wall"), finished_at=bindparam("b_at"))
)


def database_url(value: str) -> str:
    """An SQLAlchemy URL from ``--db``: a URL as given, or a path to an SQLite file."""
    if "://" in value:
        return value
    return f"sqlite:///{Path(value).expanduser().resolve()}"


def design_hash(problem: str, design: dict, config: dict, control: dict | None = None) -> str:
    """Hash of a design, its control setting and its configuration (identical -> same hash)."""
    payload = json.dumps(
        {"problem": problem, "design": design, "config": config, "control": control},
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(payload.encode()).hexdigest()


def json_safe(value):
    """``value`` with every NaN or infinite float replaced by None (strict JSON)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


@dataclass(frozen=True)
class Outcome:
    """How an evaluation ended: its state (done or failed), result, reason and wall time, s."""

    evaluation_id: int
    state: EvaluationState
    result: dict | None
    reason: str | None = None
    wall_s: float | None = None


class SchemaVersionError(RuntimeError):
    """The database has a schema this rotoropt cannot upgrade."""


class LeaseLost(RuntimeError):
    """A fenced write found its lease taken by another owner: this writer was deposed."""


@dataclass(frozen=True)
class Fence:
    """A held lease: its name, owner, fencing token and time to live, s."""

    name: str
    owner: str
    token: int
    ttl_s: float


def write_problem(err: OperationalError) -> str | None:
    """Why a write cannot be done now (lock held, read-only store), or None for another
    error."""
    text_ = str(err.orig if err.orig is not None else err).lower()
    if "locked" in text_ or "busy" in text_:
        return "the store's write lock is held by another writer; try again"
    if "readonly" in text_ or "read-only" in text_:
        return "the store is read-only"
    if "disk" in text_ or "unable to open" in text_:
        return f"the store cannot be written: {str(err.orig or err).splitlines()[0]}"
    return None


class Store:
    """Sessions on one database, its schema brought up to date on opening.

    Parameters
    ----------
    url : str
        SQLAlchemy URL, or a path to an SQLite file (created on first use, in an
        existing directory).
    busy_timeout_s : float
        How long an SQLite write waits for the write lock before it fails, s.
    """

    def __init__(self, url: str, busy_timeout_s: float = BUSY_TIMEOUT_S):
        self.url = database_url(url)
        self.is_sqlite = self.url.startswith("sqlite")
        self.busy_timeout_s = busy_timeout_s
        self._fence: Fence | None = None
        if self.is_sqlite:
            path = self.url.removeprefix("sqlite:///")
            if path.startswith("file:"):  # an SQLite URI (sqlite:///file:PATH?mode=ro&uri=true)
                path = path.removeprefix("file:").split("?")[0]
            self.path = Path(path)
            if not self.path.parent.is_dir():
                raise FileNotFoundError(
                    f"no directory {self.path.parent} to hold the SQLite file {self.path.name}"
                )
            self.engine = create_engine(self.url, connect_args={"timeout": busy_timeout_s})
            event.listen(self.engine, "connect", _sqlite_connect(busy_timeout_s))
            event.listen(self.engine, "begin", _sqlite_begin)
        else:
            self.engine = create_engine(self.url, pool_pre_ping=True)
        self._writer = self.engine.execution_options(rotoropt_write=True)
        self.migrate()
        with self.read() as session:
            self.instance = session.scalars(select(StoreInfo.instance)).one()

    def migrate(self) -> None:
        """Upgrade the schema to the newest revision, in place, in one write transaction.

        A store created before Alembic (``schema_info`` version 2) is stamped
        with the revision of that schema first.
        """
        from alembic import command
        from alembic.config import Config
        from alembic.runtime.migration import MigrationContext
        from alembic.script import ScriptDirectory
        from alembic.util import CommandError

        config = Config()
        config.set_main_option("script_location", str(MIGRATIONS))
        head = ScriptDirectory.from_config(config).get_current_head()
        with self._writer.begin() as connection:
            current = MigrationContext.configure(connection).get_current_revision()
            if current == head:
                return
            config.attributes["connection"] = connection
            tables = set(inspect(connection).get_table_names())
            if current is None and "schema_info" in tables:
                version = connection.execute(text("SELECT version FROM schema_info")).scalar()
                if version != LEGACY_VERSION:
                    raise SchemaVersionError(
                        f"database schema version {version}: this rotoropt upgrades "
                        f"version {LEGACY_VERSION} and later"
                    )
                command.stamp(config, LEGACY_REVISION)
            try:
                command.upgrade(config, "head")
            except CommandError as err:
                raise SchemaVersionError(
                    f"database schema revision {current!r} is unknown to this rotoropt "
                    f"(newest {head}): {err}"
                ) from None

    @contextmanager
    def read(self) -> Iterator[Session]:
        """A session for reading (deferred transaction, never blocks the writer)."""
        with Session(self.engine, expire_on_commit=False) as session:
            yield session

    @contextmanager
    def write(self) -> Iterator[Session]:
        """A session whose transaction takes the write lock up front and commits at the end.

        On a fenced store the transaction first renews the lease, and raises
        :class:`LeaseLost` (writing nothing) when another owner holds it now.
        """
        with Session(self._writer, expire_on_commit=False) as session, session.begin():
            if self._fence is not None:
                self._renew(session, self._fence)
            yield session

    def fenced(self, fence: Fence) -> "Store":
        """This store (same engine) with every write checking and renewing ``fence``."""
        store = copy.copy(self)
        store._fence = fence
        return store

    @staticmethod
    def _renew(session: Session, fence: Fence) -> None:
        renewed = session.connection().execute(_RENEW, {
            "b_name": fence.name, "b_owner": fence.owner, "b_token": fence.token,
            "b_expires": utcnow() + timedelta(seconds=fence.ttl_s),
        })
        if renewed.rowcount != 1:
            raise LeaseLost(f"the {fence.name} lease of {fence.owner} was taken by another")

    def ping(self) -> None:
        """Raise if the database does not answer."""
        with self.read() as session:
            session.execute(text("SELECT 1"))

    def check_writable(self, timeout_s: float = 1.0) -> str | None:
        """Why the store cannot be written now (read-only, its write lock held longer than
        ``timeout_s``), or None when a write would go through.

        Takes the write lock and makes a write that is rolled back: nothing changes.
        """
        probe = "UPDATE store_info SET instance = instance"
        if not self.is_sqlite:
            try:
                with self.engine.connect() as connection:
                    connection.execute(text(f"SET LOCAL lock_timeout = '{timeout_s}s'"))
                    connection.execute(text(probe))
                    connection.rollback()
            except OperationalError as err:
                return write_problem(err) or str(err.orig or err).splitlines()[0]
            return None
        raw = self.engine.raw_connection()  # the driver's connection: no SQLAlchemy autobegin
        try:
            raw.execute(f"PRAGMA busy_timeout={int(timeout_s * 1000)}")
            raw.execute("BEGIN IMMEDIATE")
            raw.execute(probe)
            raw.execute("ROLLBACK")
        except sqlite3.Error as err:
            return write_problem(OperationalError(probe, None, err)) or str(err)
        finally:
            if raw.in_transaction:
                raw.execute("ROLLBACK")
            raw.execute(f"PRAGMA busy_timeout={int(self.busy_timeout_s * 1000)}")
            raw.close()
        return None

    def close(self) -> None:
        self.engine.dispose()

    def acquire_lease(self, name: str, owner: str, ttl_s: float) -> Fence | str:
        """Take or renew the lease ``name`` for ``ttl_s`` seconds.

        Returns the :class:`Fence` when ``owner`` holds it now (its token grown
        by one when the lease changed hands), else the owner holding it.
        """
        now = utcnow()
        expires = now + timedelta(seconds=ttl_s)
        with Session(self._writer, expire_on_commit=False) as session, session.begin():
            lease = session.get(Lease, name)
            if lease is None:
                lease = Lease(name=name, owner=owner, expires_at=expires, token=1)
                session.add(lease)
            elif lease.owner != owner and lease.expires_at > now:
                return lease.owner
            elif lease.owner != owner:
                lease.owner, lease.expires_at, lease.token = owner, expires, lease.token + 1
            else:
                lease.expires_at = expires
            return Fence(name, owner, lease.token, ttl_s)

    def release_lease(self, fence: Fence) -> None:
        """Give up a held lease (nothing when it was taken meanwhile)."""
        with Session(self._writer, expire_on_commit=False) as session, session.begin():
            session.execute(
                Lease.__table__.delete().where(
                    Lease.name == fence.name, Lease.owner == fence.owner,
                    Lease.token == fence.token,
                )
            )

    # Studies ---------------------------------------------------------------

    def create_study(self, spec: dict, name: str = "") -> Study:
        with self.write() as session:
            study = Study(name=name, spec=spec, state=StudyState.QUEUED, summary={})
            session.add(study)
            session.flush()
            return study

    def get_study(self, study_id: int) -> Study | None:
        with self.read() as session:
            return session.get(Study, study_id)

    def list_studies(self, limit: int, offset: int) -> tuple[list[Study], int]:
        with self.read() as session:
            total = session.scalar(select(func.count(Study.id)))
            rows = session.scalars(
                select(Study).order_by(Study.id.desc()).limit(limit).offset(offset)
            ).all()
            return list(rows), int(total or 0)

    def studies(self, states=ACTIVE_STUDY) -> list[Study]:
        """Studies in any of ``states`` (default: queued or running), oldest first."""
        with self.read() as session:
            rows = session.scalars(select(Study).where(Study.state.in_(states)).order_by(Study.id))
            return list(rows)

    def set_study_state(
        self, study_id: int, state: StudyState, message: str = "", only_if_active: bool = True
    ) -> bool:
        """Set a study's state; with ``only_if_active`` a finished study is left alone."""
        now = utcnow()
        values = {"state": state, "message": message, "updated_at": now}
        if state not in ACTIVE_STUDY:
            values["finished_at"] = now
        stmt = update(Study).where(Study.id == study_id)
        if only_if_active:
            stmt = stmt.where(Study.state.in_(ACTIVE_STUDY))
        with self.write() as session:
            return session.execute(stmt.values(**values)).rowcount == 1

    def set_summary(self, study_id: int, summary: dict) -> None:
        with self.write() as session:
            session.execute(
                update(Study)
                .where(Study.id == study_id)
                .values(summary=json_safe(summary), updated_at=utcnow())
            )

    def set_batch_size(self, study_id: int, batch_size: int) -> None:
        """Fix the iteration size of a study's weight schedule (once)."""
        with self.write() as session:
            session.execute(
                update(Study)
                .where(Study.id == study_id, Study.batch_size.is_(None))
                .values(batch_size=batch_size)
            )

    def counts(self, study_id: int) -> dict[EvaluationState, int]:
        """Number of evaluations of a study in each state."""
        with self.read() as session:
            rows = session.execute(
                select(Evaluation.state, func.count(Evaluation.id))
                .where(Evaluation.study_id == study_id)
                .group_by(Evaluation.state)
            ).all()
        counts = dict.fromkeys(EvaluationState, 0)
        counts.update({state: int(n) for state, n in rows})
        return counts

    # Evaluations -----------------------------------------------------------

    def add_evaluations(self, rows: list[dict]) -> list[Evaluation]:
        """Insert pending evaluations; a design already in the study is not added twice.

        A design whose hash matches a finished evaluation elsewhere reuses its
        result. The rows go in :data:`INSERT_CHUNK` at a time, one transaction
        each, and the rows of a study stop going in once it is no longer
        queued or running (cancelled meanwhile): the added evaluations are
        returned.
        """
        added = []
        for start in range(0, len(rows), INSERT_CHUNK):
            chunk = rows[start:start + INSERT_CHUNK]
            with self.write() as session:
                if not self._active(session, {row.get("study_id") for row in chunk}):
                    break
                added += self._insert(session, chunk)
        return added

    @staticmethod
    def _active(session: Session, study_ids: set[int | None]) -> bool:
        """Whether every study among ``study_ids`` (None: single analyses) is active."""
        ids = study_ids - {None}
        if not ids:
            return True
        active = session.scalar(
            select(func.count(Study.id)).where(Study.id.in_(ids), Study.state.in_(ACTIVE_STUDY))
        )
        return active == len(ids)

    @staticmethod
    def _insert(session: Session, chunk: list[dict]) -> list[Evaluation]:
        hashes = {row["design_hash"] for row in chunk}
        studies = {row.get("study_id") for row in chunk} - {None}
        held = {
            (study_id, digest)
            for study_id, digest in session.execute(
                select(Evaluation.study_id, Evaluation.design_hash).where(
                    Evaluation.study_id.in_(studies), Evaluation.design_hash.in_(hashes)
                )
            )
        }
        earlier = {}
        for e in session.scalars(
            select(Evaluation)
            .where(Evaluation.design_hash.in_(hashes), Evaluation.state == EvaluationState.DONE)
            .order_by(Evaluation.id.desc())
        ):
            earlier[e.design_hash] = e  # the oldest last: it wins
        added = []
        for row in chunk:
            key = (row.get("study_id"), row["design_hash"])
            if key[0] is not None and key in held:
                continue
            held.add(key)
            evaluation = Evaluation(state=EvaluationState.PENDING, attempts=0, **row)
            reuse = earlier.get(row["design_hash"])
            if reuse is not None:
                evaluation.state = EvaluationState.DONE
                evaluation.result = reuse.result
                evaluation.objectives = reuse.objectives
                evaluation.converged = reuse.converged
                evaluation.feasible = reuse.feasible
                evaluation.wall_s = 0.0
                evaluation.reason = f"reused the result of evaluation {reuse.id}"
                evaluation.finished_at = utcnow()
            session.add(evaluation)
            added.append(evaluation)
        session.flush()
        return added

    def get_evaluation(self, evaluation_id: int) -> Evaluation | None:
        with self.read() as session:
            return session.get(Evaluation, evaluation_id)

    def list_evaluations(
        self, study_id: int | None, state: EvaluationState | None, limit: int, offset: int
    ) -> tuple[list[Evaluation], int]:
        where = [Evaluation.study_id == study_id]
        if state is not None:
            where.append(Evaluation.state == state)
        with self.read() as session:
            total = session.scalar(select(func.count(Evaluation.id)).where(*where))
            rows = session.scalars(
                select(Evaluation).where(*where).order_by(Evaluation.id).limit(limit).offset(offset)
            ).all()
            return list(rows), int(total or 0)

    def study_evaluations(self, study_id: int) -> list[Evaluation]:
        """Every evaluation of a study, in the order they were proposed."""
        with self.read() as session:
            rows = session.scalars(
                select(Evaluation).where(Evaluation.study_id == study_id).order_by(Evaluation.id)
            )
            return list(rows)

    def outstanding(self, submitted: bool = False) -> list[Evaluation]:
        """Pending and running evaluations of active studies and single analyses (with
        ``submitted``, only those enqueued at least once)."""
        with self.read() as session:
            active = select(Study.id).where(Study.state.in_(ACTIVE_STUDY))
            where = [
                Evaluation.state.in_(OUTSTANDING),
                (Evaluation.study_id.is_(None)) | (Evaluation.study_id.in_(active)),
            ]
            if submitted:
                where.append(Evaluation.job_id.is_not(None))
            rows = session.scalars(select(Evaluation).where(*where).order_by(Evaluation.id))
            return list(rows)

    def unsubmitted(self, take=None) -> list[Evaluation]:
        """Pending evaluations never enqueued, of active studies and single analyses, oldest
        first; with ``take`` (study id -> how many of its rows; counted down here), only
        as many of each of those studies' rows, and every single analysis: a study's
        long wait in the store is not read whole every pass."""
        with self.read() as session:
            active = select(Study.id).where(Study.state.in_(ACTIVE_STUDY))
            where = (
                Evaluation.state == EvaluationState.PENDING,
                Evaluation.job_id.is_(None),
                (Evaluation.study_id.is_(None)) | (Evaluation.study_id.in_(active)),
            )
            if take is None:
                query = select(Evaluation).where(*where)
            else:
                ids = session.execute(select(Evaluation.id, Evaluation.study_id).where(*where)
                                      .order_by(Evaluation.id)).all()
                chosen = []
                for evaluation_id, study_id in ids:
                    if study_id is None or take.get(study_id, 0) > 0:
                        chosen.append(evaluation_id)
                        if study_id is not None:
                            take[study_id] -= 1
                query = select(Evaluation).where(Evaluation.id.in_(chosen))
            return list(session.scalars(query.order_by(Evaluation.id)))

    def mark_submitted(self, submitted: list[tuple[int, str]]) -> None:
        """Record, in one transaction, that each (evaluation id, job id) was enqueued as
        attempt ``attempts + 1``."""
        now = utcnow()
        with self.write() as session:
            session.connection().execute(
                _SUBMITTED, [{"b_id": e, "b_job": j, "b_at": now} for e, j in submitted]
            )

    def mark_running(self, evaluation_ids: list[int]) -> None:
        """Record that a worker took each of these pending evaluations."""
        with self.write() as session:
            session.execute(
                update(Evaluation)
                .where(
                    Evaluation.id.in_(evaluation_ids), Evaluation.state == EvaluationState.PENDING
                )
                .values(state=EvaluationState.RUNNING)
            )

    def finish(self, outcomes: list[Outcome]) -> list[bool]:
        """Store outcomes in one transaction, each once: False where it was already finished."""
        now = utcnow()
        stored = []
        with self.write() as session:
            connection = session.connection()
            for o in outcomes:
                result = json_safe(o.result) if o.result is not None else None
                digest = result_digest(result)
                done = connection.execute(_FINISHED, {
                    "b_id": o.evaluation_id, "b_state": o.state, "b_result": result,
                    "b_objectives": digest["objectives"], "b_converged": digest["converged"],
                    "b_feasible": digest["feasible"], "b_reason": o.reason,
                    "b_wall": o.wall_s, "b_at": now,
                })
                stored.append(done.rowcount == 1)
        return stored

    def cancelled_outstanding(self) -> list[Evaluation]:
        """The pending and running evaluations of cancelled studies (none once cleaned up).

        Read through the (study, state) index: the cost does not grow with a
        cancelled study's finished evaluations.
        """
        with self.read() as session:
            rows = session.scalars(
                select(Evaluation)
                .join(Study, Study.id == Evaluation.study_id)
                .where(Study.state == StudyState.CANCELLED, Evaluation.state.in_(OUTSTANDING))
                .order_by(Evaluation.id)
            )
            return list(rows)

    def fail_outstanding(self, study_id: int, reason: str = CANCELLED) -> int:
        """Mark every pending or running evaluation of a study failed (cancellation)."""
        with self.write() as session:
            done = session.execute(
                update(Evaluation)
                .where(Evaluation.study_id == study_id, Evaluation.state.in_(OUTSTANDING))
                .values(state=EvaluationState.FAILED, reason=reason, finished_at=utcnow())
            )
            return done.rowcount

    def finished_since(self, since: datetime) -> int:
        """Number of evaluations finished after ``since`` (for evaluations per minute),
        not counting those failed by their study's cancellation."""
        with self.read() as session:
            return int(
                session.scalar(
                    select(func.count(Evaluation.id)).where(
                        Evaluation.finished_at >= since,
                        Evaluation.reason.is_(None) | (Evaluation.reason != CANCELLED),
                    )
                )
                or 0
            )


def _sqlite_connect(busy_timeout_s: float):
    def connect(dbapi_connection, _record) -> None:
        # The driver must not open transactions itself: _sqlite_begin does it.
        dbapi_connection.isolation_level = None
        cursor = dbapi_connection.cursor()
        if cursor.execute("PRAGMA journal_mode").fetchone()[0] != "wal":
            cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute(f"PRAGMA busy_timeout={int(busy_timeout_s * 1000)}")
        cursor.execute("PRAGMA synchronous=NORMAL")
        cursor.execute("PRAGMA foreign_keys=ON")
        cursor.close()

    return connect


def _sqlite_begin(conn) -> None:
    write = conn.get_execution_options().get("rotoropt_write", False)
    conn.exec_driver_sql("BEGIN IMMEDIATE" if write else "BEGIN")
