"""The database schema (SQLAlchemy 2 declarative models).

genomes        one row per distinct body plan (graph JSON; the hash leaves out the name)
learning_runs  one learner on one body: its name, full configuration, seed, status,
               times, result, what its learner recorded of itself (``record``: the BEA's
               switch point, CMA-ES's step size), the code of its learner, task and
               terrain (``sources``) and the package versions it ran with; optionally the
               individual it taught
trials         every evaluation of a run: index, phase, parameters, fitness, what every
               trial has (displacement, path length) and the task's own parts (``parts``),
               the terrain's seed, simulated seconds, wall seconds of simulation and of
               the learner, failure
experiments    an evolution run: configuration, seed, status, sources, versions
individuals    a robot of an experiment: genome, generation of birth, parents, body
               statistics (modules per kind in ``counts``), learned fitness and weights,
               generation of death, status (conceived, learned, failed), order of arrival
               (asynchronous mode), the world it learned in
population     who was alive in each generation
world_replays  an individual's learned controller replayed on another world
scenario_runs  a test of a learned controller in a scenario, with its trajectories
"""

from __future__ import annotations

from datetime import UTC, datetime
from enum import StrEnum
from typing import Any, ClassVar

from sqlalchemy import (
    JSON,
    BigInteger,
    Float,
    ForeignKey,
    Integer,
    String,
    Text,
    UniqueConstraint,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship

from tol.core.text import MAX_NAME


class Status(StrEnum):
    """Where an experiment, a learning run or an individual stands (stored as its text)."""

    RUNNING = "running"  # experiments and learning runs under way (or killed while so)
    DONE = "done"
    FAILED = "failed"  # raised, or (an individual) could not learn
    INTERRUPTED = "interrupted"  # Ctrl-C or SIGTERM: resumable
    CONCEIVED = "conceived"  # an asynchronous newborn stored before it learned
    LEARNED = "learned"  # an individual with its learned brain


def now() -> datetime:
    return datetime.now(UTC).replace(tzinfo=None)


class Base(DeclarativeBase):
    type_annotation_map: ClassVar = {dict[str, Any]: JSON, list[Any]: JSON}


class Meta(Base):
    __tablename__ = "meta"
    # a fact about the database (schema_version)
    key: Mapped[str] = mapped_column(String(64), primary_key=True)
    value: Mapped[str] = mapped_column(Text)  # its value


class GenomeRecord(Base):
    __tablename__ = "genomes"
    id: Mapped[int] = mapped_column(primary_key=True)
    # SHA-256 of the canonical genome: one row per body
    hash: Mapped[str] = mapped_column(String(64), unique=True)
    # the name it was first stored under
    name: Mapped[str] = mapped_column(String(MAX_NAME))
    # the genome document (modules and connections)
    graph: Mapped[dict[str, Any]] = mapped_column(JSON)
    modules: Mapped[int] = mapped_column(Integer)  # modules in the body
    hinges: Mapped[int] = mapped_column(Integer)  # modules with a joint
    bricks: Mapped[int] = mapped_column(Integer)  # passive modules other than the core
    counts: Mapped[dict[str, Any] | None] = mapped_column(JSON, default=None)  # per kind


class Experiment(Base):
    __tablename__ = "experiments"
    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(MAX_NAME))  # the experiment file's name
    # its whole settings tree, as run (compared on resume)
    config: Mapped[dict[str, Any]] = mapped_column(JSON)
    seed: Mapped[int] = mapped_column(BigInteger)  # seeds go up to 2**63 - 1
    # running, done, failed or interrupted
    status: Mapped[str] = mapped_column(String(16), default=Status.RUNNING)
    generation: Mapped[int] = mapped_column(Integer, default=-1)  # last completed generation
    created_at: Mapped[datetime] = mapped_column(default=now)
    finished_at: Mapped[datetime | None] = mapped_column(default=None)
    # why it failed or stopped, in one line
    error: Mapped[str | None] = mapped_column(Text, default=None)
    # "host:pid" running it
    lease: Mapped[str | None] = mapped_column(String(MAX_NAME), default=None)
    heartbeat: Mapped[datetime | None] = mapped_column(default=None)  # the holder's last sign
    # the code of its learner, task and terrain: {"learner": {"name": ...}, ...}
    sources: Mapped[dict[str, Any] | None] = mapped_column(JSON, default=None)
    # package versions and tol's commit it ran under
    versions: Mapped[dict[str, Any] | None] = mapped_column(JSON, default=None)


class Individual(Base):
    __tablename__ = "individuals"
    __table_args__ = (UniqueConstraint("experiment_id", "key"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    experiment_id: Mapped[int] = mapped_column(ForeignKey("experiments.id"), index=True)
    key: Mapped[str] = mapped_column(String(64))  # identity within the experiment: "g3-i7"
    genome_id: Mapped[int] = mapped_column(ForeignKey("genomes.id"))
    born: Mapped[int] = mapped_column(Integer)  # generation of birth
    died: Mapped[int | None] = mapped_column(Integer, default=None)  # first generation absent
    parent1_id: Mapped[int | None] = mapped_column(ForeignKey("individuals.id"), default=None)
    parent2_id: Mapped[int | None] = mapped_column(ForeignKey("individuals.id"), default=None)
    origin: Mapped[str] = mapped_column(String(MAX_NAME))  # seed:..., random, crossover+add+...
    modules: Mapped[int] = mapped_column(Integer)  # modules in its body
    hinges: Mapped[int] = mapped_column(Integer)  # modules with a joint
    bricks: Mapped[int] = mapped_column(Integer)  # passive modules other than the core
    limbs: Mapped[int] = mapped_column(Integer)  # modules attached to the core, each a limb
    counts: Mapped[dict[str, Any] | None] = mapped_column(JSON, default=None)  # per kind
    # its learned best, in the world it lives in now (None: failed)
    fitness: Mapped[float | None] = mapped_column(Float, default=None)
    # the learned controller (unit cube)
    weights: Mapped[list[Any] | None] = mapped_column(JSON, default=None)
    inherited: Mapped[int] = mapped_column(Integer, default=0)  # weights taken from parents
    # learned, failed, or conceived (asynchronous, not yet learned)
    status: Mapped[str] = mapped_column(String(16), default=Status.LEARNED)
    failure: Mapped[str | None] = mapped_column(Text, default=None)  # why it could not learn
    # what its learning started from, inherited from the parents: a list of points (the
    # learned weights, then the parents' best trials); one point in rows stored before
    # schema 4; None: learned from scratch
    initial: Mapped[list[Any] | None] = mapped_column(JSON, default=None)
    # asynchronous evolution: the order in which results came back (0, 1, ...) and so
    # joined the population; None in generational evolution
    arrival: Mapped[int | None] = mapped_column(Integer, default=None)
    # the [world] it learned in, its terrain's seed resolved (None: the experiment's)
    world: Mapped[dict[str, Any] | None] = mapped_column(JSON, default=None)
    genome: Mapped[GenomeRecord] = relationship()


class PopulationMember(Base):
    __tablename__ = "population"
    experiment_id: Mapped[int] = mapped_column(ForeignKey("experiments.id"), primary_key=True)
    # the generation the individual is alive in
    generation: Mapped[int] = mapped_column(Integer, primary_key=True)
    individual_id: Mapped[int] = mapped_column(ForeignKey("individuals.id"), primary_key=True)
    # its fitness in this generation's world where that differs from the one it learned in
    # (a survivor re-scored after a world change); NULL: its learned fitness
    fitness: Mapped[float | None] = mapped_column(Float, default=None)
    # its cell in the generation's archive, with selection.mode = "map_elites"; else NULL
    cell: Mapped[int | None] = mapped_column(Integer, default=None)


class LearningRun(Base):
    __tablename__ = "learning_runs"
    id: Mapped[int] = mapped_column(primary_key=True)
    genome_id: Mapped[int] = mapped_column(ForeignKey("genomes.id"))
    individual_id: Mapped[int | None] = mapped_column(ForeignKey("individuals.id"), index=True,
                                                      default=None)
    robot: Mapped[str] = mapped_column(String(MAX_NAME))  # the genome's name
    learner: Mapped[str] = mapped_column(String(MAX_NAME))  # a name or module:Class
    # the run's settings tree (learning, world, seed, body)
    config: Mapped[dict[str, Any]] = mapped_column(JSON)
    seed: Mapped[int] = mapped_column(BigInteger)  # seeds go up to 2**63 - 1
    budget: Mapped[int] = mapped_column(Integer)  # evaluations asked for
    # running, done, failed or interrupted
    status: Mapped[str] = mapped_column(String(16), default=Status.RUNNING)
    created_at: Mapped[datetime] = mapped_column(default=now)
    finished_at: Mapped[datetime | None] = mapped_column(default=None)
    evaluations: Mapped[int] = mapped_column(Integer, default=0)  # trials stored so far
    # the best trial's fitness
    best_fitness: Mapped[float | None] = mapped_column(Float, default=None)
    # the best trial's parameters (unit cube)
    best_weights: Mapped[list[Any] | None] = mapped_column(JSON, default=None)
    # what the learner records of itself (the BEA's switch)
    record: Mapped[dict[str, Any] | None] = mapped_column(JSON, default=None)
    wall_seconds: Mapped[float] = mapped_column(Float, default=0.0)  # wall time of the whole run
    # time spent asking and telling the learner
    learner_seconds: Mapped[float] = mapped_column(Float, default=0.0)
    simulation_seconds: Mapped[float] = mapped_column(Float, default=0.0)  # time spent in trials
    # why it failed or stopped, in one line
    error: Mapped[str | None] = mapped_column(Text, default=None)
    # "host:pid" running it
    lease: Mapped[str | None] = mapped_column(String(MAX_NAME), default=None)
    heartbeat: Mapped[datetime | None] = mapped_column(default=None)  # the holder's last sign
    # the code of each part of the user's, by hash
    sources: Mapped[dict[str, Any] | None] = mapped_column(JSON, default=None)
    # package versions and tol's commit it ran under
    versions: Mapped[dict[str, Any] | None] = mapped_column(JSON, default=None)
    # each time the run started or resumed: the host, its cores, its 1-minute load, when,
    # and the package versions with tol's commit
    starts: Mapped[list[Any] | None] = mapped_column(JSON, default=None)
    genome: Mapped[GenomeRecord] = relationship()


class TrialRecord(Base):
    __tablename__ = "trials"
    __table_args__ = (UniqueConstraint("run_id", "index"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    run_id: Mapped[int] = mapped_column(ForeignKey("learning_runs.id"))
    index: Mapped[int] = mapped_column(Integer)  # its place in the run, from 0
    # the learner's label when it was asked (BO, EA, ...)
    phase: Mapped[str] = mapped_column(String(8))
    params: Mapped[list[Any]] = mapped_column(JSON)  # the parameters tried (unit cube)
    # the task's fitness; NULL for a failed trial (its learner was told FAILED_FITNESS)
    fitness: Mapped[float | None] = mapped_column(Float, nullable=True)
    # metres between the core's first and last position
    displacement: Mapped[float | None] = mapped_column(Float, default=None)
    # metres the core travelled
    path_length: Mapped[float | None] = mapped_column(Float, default=None)
    parts: Mapped[dict[str, Any] | None] = mapped_column(JSON, default=None)  # the task's
    world_seed: Mapped[int | None] = mapped_column(BigInteger, default=None)  # the terrain's
    sim_seconds: Mapped[float] = mapped_column(Float, default=0.0)  # simulated seconds
    # wall time of its simulation
    wall_sim_seconds: Mapped[float] = mapped_column(Float, default=0.0)
    # wall time the learner took for it
    wall_learner_seconds: Mapped[float] = mapped_column(Float, default=0.0)
    # why the trial failed (None: it scored)
    failure: Mapped[str | None] = mapped_column(Text, default=None)


class WorldReplay(Base):
    """An individual's learned controller replayed on another world (``tol db best
    --worlds``): how a gait carries over."""

    __tablename__ = "world_replays"
    id: Mapped[int] = mapped_column(primary_key=True)
    experiment_id: Mapped[int] = mapped_column(ForeignKey("experiments.id"), index=True)
    individual_id: Mapped[int] = mapped_column(ForeignKey("individuals.id"))
    terrain: Mapped[str] = mapped_column(String(MAX_NAME))  # the terrain it was replayed on
    world: Mapped[dict[str, Any]] = mapped_column(JSON)  # the whole [world] it ran in
    fitness: Mapped[float] = mapped_column(Float)  # its fitness there (None: failed)
    failure: Mapped[str | None] = mapped_column(Text, default=None)  # why the replay failed
    created_at: Mapped[datetime] = mapped_column(default=now)


class ScenarioRun(Base):
    __tablename__ = "scenario_runs"
    id: Mapped[int] = mapped_column(primary_key=True)
    scenario: Mapped[str] = mapped_column(String(16))  # fixed, moving or double
    robot: Mapped[str] = mapped_column(String(MAX_NAME))  # the genome's name
    genome_id: Mapped[int] = mapped_column(ForeignKey("genomes.id"))
    learning_run_id: Mapped[int | None] = mapped_column(ForeignKey("learning_runs.id"),
                                                        default=None)
    weights: Mapped[list[Any]] = mapped_column(JSON)  # the controller run (unit cube)
    sensing: Mapped[str] = mapped_column(String(16))  # camera, oracle or none
    settings: Mapped[dict[str, Any]] = mapped_column(JSON)  # the scenario's settings
    repetition: Mapped[int] = mapped_column(Integer)  # its index among the repetitions
    # what the repetition measured (distances, times)
    metrics: Mapped[dict[str, Any]] = mapped_column(JSON)
    # sampled paths of the robots and the target
    trajectories: Mapped[dict[str, Any]] = mapped_column(JSON)
    created_at: Mapped[datetime] = mapped_column(default=now)
