"""Schema migrations: how a database written by an older tol is brought up to date.

The schema version is ``meta.schema_version``, read on every open. Version 1 is the first
versioned schema; each later version is one function here, applied in order with
Alembic's operations (``tol db upgrade DB``), in one transaction where the database
makes DDL transactional (PostgreSQL); SQLite commits each ALTER TABLE by itself, so
every step can be run again after an interruption. New databases are
made at the latest version directly from the models, so the models and these steps must
agree: a test upgrades a version-1 database and compares it with a new one.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import sqlalchemy as sa
from sqlalchemy.engine import Connection

if TYPE_CHECKING:
    from alembic.operations import Operations

FIRST_VERSION = 1


def wide_seeds_and_names(op: Operations, dialect: str) -> None:
    """Version 2: seeds as 64-bit integers (they go up to 2**63 - 1) and names of up to
    255 characters. SQLite stores both already (its integers are 64-bit, its text
    unbounded), so only server databases change."""
    if dialect == "sqlite":
        return
    for table in ("experiments", "learning_runs"):
        op.alter_column(table, "seed", type_=sa.BigInteger(), existing_nullable=False)
    for table, column in (("genomes", "name"), ("experiments", "name"),
                          ("individuals", "origin"), ("learning_runs", "robot"),
                          ("scenario_runs", "robot")):
        op.alter_column(table, column, type_=sa.String(255), existing_nullable=False)


def births_and_leases(op: Operations, dialect: str) -> None:
    """Version 3: an individual's inherited starting weights and the order in which
    asynchronous evolution's results came back; the lease (holder and heartbeat) of the
    process running an experiment or a learning run."""
    _add_column(op, "individuals", sa.Column("initial", sa.JSON(), nullable=True))
    _add_column(op, "individuals", sa.Column("arrival", sa.Integer(), nullable=True))
    for table in ("experiments", "learning_runs"):
        _add_column(op, table, sa.Column("lease", sa.String(255), nullable=True))
        _add_column(op, table, sa.Column("heartbeat", sa.DateTime(), nullable=True))


TASK_PARTS = ("delta", "e1", "e2", "e3")  # the directed task's parts, columns until version 4


def open_parts(op: Operations, dialect: str) -> None:
    """Version 4: learners, tasks, terrains and module kinds as plug-ins. A learner's own
    record moves out of a generic column (``switch_at``) into ``learning_runs.record``;
    the directed task's parts (``delta``, ``e1``-``e3``) into ``trials.parts``; runs and
    experiments gain the code of their parts (``sources``) and the package versions they
    ran with; genomes and individuals their module counts per kind; trials the terrain's
    seed; individuals the world they learned in; a new table holds controllers replayed
    on other worlds (``world_replays``). Rows written before keep every value (the BEA's
    switch point, the parts); their sources are the built-ins that were all there was
    then."""
    bind = op.get_bind()
    json_object = "json_object" if dialect == "sqlite" else "json_build_object"
    if "world_replays" not in sa.inspect(bind).get_table_names():
        op.create_table(
            "world_replays", sa.Column("id", sa.Integer(), primary_key=True),
            sa.Column("experiment_id", sa.Integer(), sa.ForeignKey("experiments.id"),
                      nullable=False, index=True),
            sa.Column("individual_id", sa.Integer(), sa.ForeignKey("individuals.id"),
                      nullable=False),
            sa.Column("terrain", sa.String(255), nullable=False),
            sa.Column("world", sa.JSON(), nullable=False),
            sa.Column("fitness", sa.Float(), nullable=False),
            sa.Column("failure", sa.Text(), nullable=True),
            sa.Column("created_at", sa.DateTime(), nullable=False))
    for table in ("experiments", "learning_runs"):
        _add_column(op, table, sa.Column("sources", sa.JSON(), nullable=True))
        _add_column(op, table, sa.Column("versions", sa.JSON(), nullable=True))
    _add_column(op, "learning_runs", sa.Column("record", sa.JSON(), nullable=True))
    _add_column(op, "trials", sa.Column("parts", sa.JSON(), nullable=True))
    _add_column(op, "trials", sa.Column("world_seed", sa.BigInteger(), nullable=True))
    _add_column(op, "individuals", sa.Column("world", sa.JSON(), nullable=True))
    for table in ("genomes", "individuals"):
        _add_column(op, table, sa.Column("counts", sa.JSON(), nullable=True))
        op.execute(f"UPDATE {table} SET counts = {json_object}('core', 1, 'brick', bricks, "
                   "'hinge', hinges) WHERE counts IS NULL")
    if dialect != "sqlite":
        op.alter_column("learning_runs", "algorithm", type_=sa.String(255),
                        existing_nullable=False)

    def named(value: str) -> str:
        return f"{json_object}('name', {value})"

    builtins = f"'task', {named(repr('directed'))}, 'terrain', {named(repr('flat'))}"
    op.execute(f"UPDATE learning_runs SET sources = {json_object}('learner', "
               f"{named('algorithm')}, {builtins}) WHERE sources IS NULL")
    algorithm = ("json_extract(config, '$.learning.algorithm')" if dialect == "sqlite"
                 else "config->'learning'->>'algorithm'")
    op.execute(f"UPDATE experiments SET sources = {json_object}('learner', "
               f"{named(algorithm)}, {builtins}) WHERE sources IS NULL")
    columns = {c["name"] for c in sa.inspect(bind).get_columns("learning_runs")}
    if "switch_at" in columns:
        op.execute(f"UPDATE learning_runs SET record = {json_object}('switch_at', switch_at) "
                   "WHERE record IS NULL AND switch_at IS NOT NULL")
        op.drop_column("learning_runs", "switch_at")
    columns = {c["name"] for c in sa.inspect(bind).get_columns("trials")}
    if "e1" in columns:
        _move_parts(bind)
        for c in TASK_PARTS:
            op.drop_column("trials", c)


def _move_parts(bind: Connection) -> None:
    """The directed task's parts into ``trials.parts``, written by Python's JSON (every
    digit of a float kept: SQLite's json_object rounds to 15)."""
    import json

    names = ", ".join(TASK_PARTS)
    rows = bind.execute(sa.text(f"SELECT id, {names} FROM trials "
                                "WHERE parts IS NULL AND e1 IS NOT NULL")).all()
    value = _json_parameter(bind, "parts")
    if rows:
        bind.execute(sa.text(f"UPDATE trials SET parts = {value} WHERE id = :id"),
                     [{"id": r[0], "parts": json.dumps(dict(zip(TASK_PARTS, r[1:], strict=True)))}
                      for r in rows])


def _json_parameter(bind: Connection, name: str) -> str:
    """A bound parameter holding JSON text, as the database takes it into a JSON column."""
    return f":{name}" if bind.dialect.name == "sqlite" else f"CAST(:{name} AS JSON)"


def _add_column(op: Operations, table: str, column: sa.Column) -> None:
    """Add a column unless an interrupted upgrade already did: SQLite commits each ALTER
    TABLE on its own, so a step must be safe to run again."""
    if column.name not in {c["name"] for c in sa.inspect(op.get_bind()).get_columns(table)}:
        op.add_column(table, column)


def rescored_members(op: Operations, dialect: str) -> None:
    """Version 5: a population member's fitness in its generation's world (a survivor
    re-scored after the world changed); NULL, as for every member before, is its learned
    fitness."""
    _add_column(op, "population", sa.Column("fitness", sa.Float(), nullable=True))


def failed_trials_without_fitness(op: Operations, dialect: str) -> None:
    """Version 6: a failed trial is stored without a fitness (it was stored as -1.0, what
    its learner was told, and entered averages of trials)."""
    if dialect == "sqlite":
        with op.batch_alter_table("trials") as batch:  # SQLite rebuilds the table
            batch.alter_column("fitness", existing_type=sa.Float(), nullable=True)
    else:
        op.alter_column("trials", "fitness", existing_type=sa.Float(), nullable=True)
    op.execute("UPDATE trials SET fitness = NULL WHERE failure IS NOT NULL")


def archive_cells(op: Operations, dialect: str) -> None:
    """Version 7: a population member's cell in a MAP-Elites archive (NULL: no archive)."""
    _add_column(op, "population", sa.Column("cell", sa.Integer(), nullable=True))


def run_starts(op: Operations, dialect: str) -> None:
    """Version 8: each start of a learning run (host, cores, load, when), so that times are
    read beside what the machine was doing; NULL for runs started before."""
    _add_column(op, "learning_runs", sa.Column("starts", sa.JSON(), nullable=True))


def one_name_for_the_learner(op: Operations, dialect: str) -> None:
    """Version 9: one name for the learner. ``learning_runs.algorithm`` becomes
    ``learner``, the learner's seconds (``optimizer_seconds`` of a run,
    ``wall_optimizer_seconds`` of a trial) ``learner_seconds`` and ``wall_learner_seconds``,
    and the key ``learning.algorithm`` of every stored run's and experiment's settings
    ``learning.learner``. Safe to run again after an interruption."""
    bind = op.get_bind()
    for table, old, new in (("learning_runs", "algorithm", "learner"),
                            ("learning_runs", "optimizer_seconds", "learner_seconds"),
                            ("trials", "wall_optimizer_seconds", "wall_learner_seconds")):
        if old in {c["name"] for c in sa.inspect(bind).get_columns(table)}:
            op.execute(f"ALTER TABLE {table} RENAME COLUMN {old} TO {new}")
    for table in ("learning_runs", "experiments"):
        _rename_learning_key(bind, table)


def _rename_learning_key(bind: Connection, table: str) -> None:
    """``learning.algorithm`` -> ``learning.learner`` in ``table``'s stored settings, by
    Python's JSON (every digit of a float kept), the key in its place. Settings stored in
    the flat layout from before the settings tree have no ``learning`` table; they are read
    as they are (:func:`tol.learn.config.upgrade_stored`)."""
    import json

    value = _json_parameter(bind, "config")
    rows = bind.execute(sa.text(f"SELECT id, config FROM {table}")).all()
    changed = []
    for row_id, stored in rows:
        try:
            config = json.loads(stored) if isinstance(stored, str) else stored
        except ValueError:  # not settings tol wrote: left as it is, for the reader to refuse
            continue
        learning = config.get("learning") if isinstance(config, dict) else None
        if isinstance(learning, dict) and "algorithm" in learning:
            config["learning"] = {("learner" if k == "algorithm" else k): v
                                  for k, v in learning.items()}
            changed.append({"id": row_id, "config": json.dumps(config)})
    if changed:
        bind.execute(sa.text(f"UPDATE {table} SET config = {value} WHERE id = :id"), changed)


# version -> the step that makes it from the one before
MIGRATIONS: dict[int, Callable[[Operations, str], None]] = {
    2: wide_seeds_and_names,
    3: births_and_leases,
    4: open_parts,
    5: rescored_members,
    6: failed_trials_without_fitness,
    7: archive_cells,
    8: run_starts,
    9: one_name_for_the_learner,
}
SCHEMA_VERSION = max(MIGRATIONS)


def migrate(connection: Connection, version: int) -> None:
    """Apply every step after ``version`` on ``connection`` (the caller commits)."""
    from alembic.migration import MigrationContext  # only here: it takes 0.15 s to import
    from alembic.operations import Operations

    op = Operations(MigrationContext.configure(connection))
    for v in range(version + 1, SCHEMA_VERSION + 1):
        MIGRATIONS[v](op, connection.dialect.name)
    connection.execute(sa.text("UPDATE meta SET value = :v WHERE key = 'schema_version'"),
                       {"v": str(SCHEMA_VERSION)})
