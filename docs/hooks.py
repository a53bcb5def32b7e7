"""MkDocs hooks: the reference pages are generated from the code at build time, so they
cannot drift from it, and the committed results (under ``experiments/results/``) are
served or tabulated as they are, never copied into the docs. A page asks for a part with
a marker line, ``<!-- generated: NAME -->``: ``triangle`` (the figure of the Triangle of
Life, with the packages that make each stage), ``gallery`` (the champions' pictures, from
``experiments/results/gallery/gallery.json``), ``parts`` (every replaceable part, with
the built-in names its registry holds), ``extras`` (``pyproject.toml``'s), ``debian``
(the packages ``.ci/run`` installs), ``cli`` (every command's help, from the
argparse parsers), ``settings`` (the configuration tree, as ``tol config --defaults``
prints it), ``schema`` (the database tables, from the SQLAlchemy models), and tables made
from committed results files: ``learned`` (the shipped controllers' files),
``scenarios`` and ``scenario_details`` (the scenario JSON files), ``compare_seeds`` and
``gain_seeds`` (each run of the committed comparison database), ``es_seeds`` (each run of
the ES study), ``bench`` (``tol bench --json``'s committed output), ``fidelity_learned``
(``tol bench --learned``'s: the ranking of learned gaits), ``vision_timing``
(``tol vision eval --json``'s detection times).

Equations are TeX between ``$$`` lines (a display) or inside ``\\( \\)`` (inline),
drawn at build time by matplotlib's mathtext into SVG inside the page: offline, with no
script, the TeX kept as the picture's text for search and screen readers."""

from __future__ import annotations

import argparse
import functools
import json
import re
from pathlib import Path

MARKER = re.compile(r"^<!-- generated: (\w+) -->$", re.M)


def _cli() -> str:
    from tol.cli.main import build_parser

    parser = build_parser()
    out = ["```text", parser.format_help().rstrip(), "```"]
    for name, sub in _commands(parser):
        out += ["", f"## tol {name}", "", "```text", sub.format_help().rstrip(), "```"]
    return "\n".join(out)


def _commands(parser: argparse.ArgumentParser, prefix: str = ""):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                full = f"{prefix}{name}"
                nested = any(isinstance(a, argparse._SubParsersAction) for a in sub._actions)
                if not nested:
                    yield full, sub
                yield from _commands(sub, f"{full} ")


def _settings() -> str:
    """One anchored entry per key of every kind of file: type, default, bounds, meaning
    and the files that take it, by table; then the template ``tol config --defaults``
    prints."""
    from dataclasses import fields

    from tol.core.settings import describe, hints, is_node, to_dict, toml_value
    from tol.evolution.experiment import ExperimentConfig
    from tol.lab.comparison.config import ComparisonConfig
    from tol.lab.settings_files import template
    from tol.lab.study.config import StudyConfig

    roots = {"experiment": ExperimentConfig, "comparison": ComparisonConfig,
             "study": StudyConfig}
    tables: dict[str, tuple[str, list]] = {}  # table -> (its meaning, its keys)
    files: dict[str, list[str]] = {}

    def walk(cls, where: str, kind: str, about: str) -> None:
        entry = tables.setdefault(where, (about, []))
        defaults = to_dict(cls())
        for f in fields(cls):
            key = f"{where}.{f.name}" if where else f.name
            hint = hints(cls)[f.name]
            if is_node(hint):
                walk(hint, key, kind, f.metadata.get("help", ""))
                continue
            files.setdefault(key, [])
            if kind not in files[key]:
                files[key].append(kind)
            if all(k != key for k, *_ in entry[1]):
                entry[1].append((key, hint, defaults[f.name], f.metadata))

    for kind, cls in roots.items():
        walk(cls, "", kind, cls.__doc__.strip().splitlines()[0])

    def number(v) -> str:
        return str(v) if isinstance(v, int) else f"{v:g}"

    def bounds(meta) -> str:
        lo, hi = meta.get("low"), meta.get("high")
        parts = (["above 0"] if meta.get("positive") else []) + \
            ([f"at least {number(lo)}"] if lo is not None else []) + \
            ([f"at most {number(hi)}"] if hi is not None else [])
        return ", ".join(parts)

    out = []
    for table, (about, keys) in tables.items():
        if not keys:
            continue
        out += ["", f"## [{table}]" if table else "## Top level", "", about, "",
                "| key | type | default | bounds | meaning | in |", "|---|---|---|---|---|---|"]
        for key, hint, default, meta in keys:
            value = "" if default is None else toml_value(default)
            cells = [f'<a id="{key}"></a>`{key.rsplit(".", 1)[-1]}`', describe(hint),
                     f"`{value}`" if value else "", bounds(meta), meta.get("help", ""),
                     ", ".join(files[key])]
            out.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return ("\n".join(out).strip() + "\n\n## The template\n\n`tol config --defaults` "
            "prints an experiment's (`--defaults comparison` and `--defaults study` the "
            "others'):\n\n```toml\n" + template() + "```")


def _schema() -> str:
    """Every table from the models: each column's type, nullability, key and meaning (the
    comment beside it, or just above it, in ``tol/db/models.py``), then the table's
    unique constraints and indexes."""
    from sqlalchemy import UniqueConstraint

    from tol.db import models
    from tol.db.migrations import SCHEMA_VERSION

    meanings = _column_comments(Path(models.__file__))
    out = [f"Schema version {SCHEMA_VERSION} (`meta.schema_version`).", "",
           "```text", models.__doc__.strip(), "```"]
    for table in models.Base.metadata.sorted_tables:
        out += ["", f"## {table.name}", "", "| column | type | null | key | meaning |",
                "|---|---|---|---|---|"]
        for c in table.columns:
            key = "primary" if c.primary_key else (
                f"-> {next(iter(c.foreign_keys)).target_fullname}" if c.foreign_keys else "")
            meaning = meanings.get((table.name, c.name)) or (
                "the row's id" if c.primary_key and c.name == "id" else
                f"its row in {next(iter(c.foreign_keys)).column.table.name}"
                if c.foreign_keys else
                {"created_at": "when the row was made (UTC)",
                 "finished_at": "when it ended (UTC)"}.get(c.name, ""))
            meaning = meaning.replace("|", "\\|")
            out.append(f"| `{c.name}` | {c.type} | {'yes' if c.nullable else 'no'} | {key} "
                       f"| {meaning} |")
        unique = [", ".join(f"`{c.name}`" for c in u.columns) for u in table.constraints
                  if isinstance(u, UniqueConstraint)]
        unique += [f"`{c.name}`" for c in table.columns if c.unique]
        indexes = [", ".join(f"`{c.name}`" for c in ix.columns) for ix in table.indexes]
        if unique:
            out += ["", "Unique: " + "; ".join(unique) + "."]
        if indexes:
            out += ["", "Indexed: " + "; ".join(sorted(indexes)) + "."]
    return "\n".join(out)


def _column_comments(path: Path) -> dict[tuple[str, str], str]:
    """(table, column) -> the comment on a model attribute's line, or the comment lines
    right above it."""
    out: dict[tuple[str, str], str] = {}
    table, above = None, []
    for line in path.read_text().splitlines():
        stripped = line.strip()
        if m := re.match(r'__tablename__ = "(\w+)"', stripped):
            table, above = m.group(1), []
        elif stripped.startswith("#"):
            above.append(stripped.lstrip("# "))
        elif (m := re.match(r"(\w+): Mapped\[", stripped)) and table:
            inline = line.split("  # ", 1)[1].strip() if "  # " in line else ""
            out[(table, m.group(1))] = inline or " ".join(above)
            above = []
        else:
            above = [] if stripped else above
    return out


RESULTS = "experiments/results"
ROOT = Path(__file__).resolve().parent.parent


@functools.cache
def _paper_comparison():
    """The robots and learners of the paper-budget comparison, as its file names them."""
    from tol.lab.comparison.config import load_comparison

    return load_comparison(ROOT / "experiments" / "bea_vs_bo_vs_ea.toml").compare


def _table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def _learned() -> str:
    rows = []
    for robot in _paper_comparison().robots:
        # written by an older tol: its learner under the old key, its command with the old
        # flag (which tol still reads, with a note)
        d = json.loads((ROOT / "tol" / "data" / "learned" / f"{robot}.json").read_text())
        replay = json.loads((ROOT / RESULTS / "learned_replay" / f"{robot}.json").read_text())
        same = "identical" if replay["fitness"] == d["fitness"] else \
            f"differs by {replay['fitness'] - d['fitness']:.1e}"
        rows.append([robot, f"{d['fitness']:.3f}", f"{replay['fitness']:.3f} ({same})",
                     f"{replay['displacement']:.2f}", d["algorithm"].upper(), str(d["budget"]),
                     str(d["seed"]), f"`{d['command']}`"])
    return _table(["robot", "best fitness", "replayed", "moved (m)", "learner", "evaluations",
                   "seed", "command"], rows)


def _scenarios() -> str:
    """The table ``python experiments/scenario_table.py`` prints (run here, not copied)."""
    import contextlib
    import io
    import runpy

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        runpy.run_path(str(ROOT / "experiments" / "scenario_table.py"), run_name="__main__")
    return out.getvalue().rstrip()


def _scenario(robot: str, scenario: str, suffix: str) -> dict:
    folder = ROOT / RESULTS / "scenarios" / ("baselines" if suffix else "")
    return json.loads((folder / f"{robot}_{scenario}{suffix}.json").read_text())["groups"]


def _span(values: list[float]) -> str:
    return f"{min(values):.3f}-{max(values):.3f}"


def _scenario_details() -> str:
    """Per repetition, from the same files: the spread of the times to a fixed target, the
    closest approach (core to core) and the follower's final distance."""
    import statistics

    rows = []
    for robot in _paper_comparison().robots:
        for mode, suffix in (("camera, 20 Hz", ""), ("camera, 5 Hz", "_camera5"),
                             ("open loop", "_open")):
            fixed = _scenario(robot, "fixed", suffix)
            times = []
            for side in ("left", "ahead", "right"):
                t = [r["time_to_reach"] for r in fixed[side]["repetitions"] if r["reached"]]
                times.append(f"{statistics.stdev(t):.1f}" if len(t) > 1 else "n/a")
            moving = _scenario(robot, "moving", suffix)["moving"]["repetitions"]
            double = _scenario(robot, "double", suffix)["double"]["repetitions"]
            rows.append([robot, mode, " / ".join(times),
                         _span([r["min_distance"] for r in moving]),
                         _span([r["min_distance"] for r in double]),
                         _span([r["follower_min_distance"] for r in double]),
                         f"{statistics.mean(r['follower_final_distance'] for r in double):.2f}"])
    return _table(["robot", "sensing", "fixed: sd of the time, left / ahead / right (s)",
                   "moving: closest (m)", "double: A closest (m)", "double: B closest (m)",
                   "double: B final, mean (m)"], rows)


@functools.cache
def _compare_db():
    """The committed comparison database (``compare.db.gz``), unpacked to a temporary file
    for this build (a WAL database cannot be opened from memory), read through tol."""
    import atexit
    import gzip
    import shutil
    import tempfile

    from tol.db.session import open_database

    folder = tempfile.mkdtemp(prefix="tol-docs-")
    atexit.register(shutil.rmtree, folder, True)
    path = Path(folder) / "compare.db"
    with gzip.open(ROOT / RESULTS / "bea_vs_bo_vs_ea" / "compare.db.gz") as src, \
            path.open("wb") as dst:
        shutil.copyfileobj(src, dst)
    return open_database(path, create=False, upgrade=True)  # a copy: migrated as tol reads it


def _runs(switch: str) -> dict[tuple[str, str], list[dict]]:
    """The finished runs by (robot, learner), in seed order; BEA runs of ``switch`` only."""
    from sqlalchemy import select

    from tol.db.models import LearningRun, Status
    from tol.lab.comparison.stats import curves

    db = _compare_db()
    with db.session() as s:
        done = s.scalars(select(LearningRun).where(LearningRun.status == Status.DONE)
                         .order_by(LearningRun.seed)).all()
    runs: dict[tuple[str, str], list[dict]] = {}
    for run in done:
        if run.learner == "bea" and run.config["learning"]["bea"]["switch"] != switch:
            continue
        curve = curves(db, [run.id], run.evaluations)[0]  # best so far, as the learner saw it
        runs.setdefault((run.robot, run.learner), []).append(
            {"seed": run.seed, "best": run.best_fitness, "at": lambda n, c=curve: float(c[n - 1]),
             "seconds": run.simulation_seconds + run.learner_seconds,
             "switch_at": (run.record or {}).get("switch_at")})
    return runs


def _per_seed(values) -> str:
    return " / ".join(values)


def _pairs(values) -> str:
    return ", ".join(values)


def _compare_seeds() -> str:
    runs = _runs("evaluations")
    rows = []
    for robot in _paper_comparison().robots:
        row = [robot]
        row += [_per_seed(f"{r['best']:.3f}" for r in runs[robot, x])
                for x in _paper_comparison().learners]
        bea, bo = runs[robot, "bea"], runs[robot, "bo"]
        shared = [f"{a['at'](300):.2f}" if a["at"](300) == b["at"](300) else "differ"
                  for a, b in zip(bea, bo, strict=True)]
        row += [_per_seed(shared), _per_seed(f"{r['at'](600):.2f}" for r in bea),
                _per_seed(f"{r['at'](600):.2f}" for r in bo),
                _pairs(f"{a['seconds']:.0f} / {b['seconds']:.0f}"
                       for a, b in zip(bea, bo, strict=True))]
        rows.append(row)
    learners = [x.upper() for x in _paper_comparison().learners]  # as tol's tables name them
    return _table(["robot", *learners, "BEA and BO at 300", "BEA at 600", "BO at 600",
                   "time (s), BEA / BO"], rows)


def _ten_seeds() -> str:
    """The paper's claim (the BEA ends above BO at the same budget) read from the ten-seed
    comparison's committed rank tests, robot by robot: decided where the Holm-corrected p
    is below the tests' level, either way, else not decided; the numbers as the tests file
    holds them, and each arm's n where fewer runs than seeds are stored."""
    from tol.lab.analysis import ALPHA
    from tol.lab.comparison.config import load_comparison

    name = "bea_vs_bo_ten_seeds"
    seeds = len(load_comparison(ROOT / "experiments" / f"{name}.toml").compare.seeds)
    tests = json.loads((ROOT / RESULTS / name / "tests.json").read_text())
    lines, decided, open_ = [], [], []
    for robot, pairs in tests.items():
        t = next(p for p in pairs if (p["a"], p["b"]) == ("bea", "bo"))
        stored = "" if t["n_a"] == t["n_b"] == seeds else \
            f" (runs stored so far: BEA {t['n_a']}, BO {t['n_b']} of {seeds})"
        better = "BEA" if t["a12"] > 0.5 else "BO"
        verdict = (f"decided at {ALPHA:g}: {better} ends higher" if t["p_holm"] < ALPHA
                   else f"not decided at {ALPHA:g}")
        (decided if t["p_holm"] < ALPHA else open_).append(robot)
        lines.append(f"- **{robot}**{stored}: median best {t['median_a']:.3f} (BEA) against "
                     f"{t['median_b']:.3f} (BO); A12 {t['a12']:.2f} (95 % interval "
                     f"{t['a12_low']:.2f}-{t['a12_high']:.2f}, {t['effect']}); Mann-Whitney p "
                     f"{t['p_mannwhitney']:.3f}, Holm {t['p_holm']:.3f}: {verdict}.")
    lines.append(f"\nDecided: {', '.join(decided) or 'none'}; not decided: "
                 f"{', '.join(open_) or 'none'}.")
    others = [f"{robot}: {(t['a'] if t['a12'] > 0.5 else t['b']).upper()} above "
              f"{(t['b'] if t['a12'] > 0.5 else t['a']).upper()} (A12 {t['a12']:.2f}, Holm "
              f"{t['p_holm']:.3f})" for robot, pairs in tests.items() for t in pairs
              if (t["a"], t["b"]) != ("bea", "bo") and t["p_holm"] < ALPHA]
    lines.append(f"The other pairs decided at {ALPHA:g}: {'; '.join(others) or 'none'}.")
    return "\n".join(lines)


def _gain_seeds() -> str:
    gain, fixed = _runs("gain"), _runs("evaluations")
    rows = []
    for robot in _paper_comparison().robots:
        g, f = gain[robot, "bea"], fixed[robot, "bea"]
        rows.append([robot, _per_seed(str(r["switch_at"]) for r in g),
                     _pairs(f"{a['best']:.3f} / {b['best']:.3f}"
                            for a, b in zip(g, f, strict=True)),
                     _pairs(f"{a['seconds']:.0f} / {b['seconds']:.0f}"
                            for a, b in zip(g, f, strict=True))])
    return _table(["robot", "switched after", "best, gain / at 300", "time (s), gain / at 300"],
                  rows)


def _es_seeds() -> str:
    """Each run of the ES study (``es_study/runs.json``): the best at the switch (the BO
    phase the variants share) and each variant's best at the end."""
    variants = (("comma", 0.1), ("plus", 0.1), ("plus", 0.05), ("plus", 0.02))
    runs, switch = {}, {}
    for r in json.loads((ROOT / RESULTS / "es_study" / "runs.json").read_text()):
        ea, at = r["config"]["learning"]["ea"], r["config"]["learning"]["bea"]["switch_after"]
        key = (r["robot"], r["config"]["seed"])
        runs[(*key, ea["survivors"], ea["sigma0"])] = r["best"]
        switch[key] = r["curve"][at // 100 - 1]  # the curve holds the best every 100
    rows = [[robot, str(seed), f"{switch[robot, seed]:.3f}",
             *(f"{runs[robot, seed, *v]:.3f}" for v in variants)]
            for robot in _paper_comparison().robots
            for seed in sorted({k[1] for k in switch if k[0] == robot})]
    return _table(["robot", "seed", "best at the switch",
                   *(f"{s}, sigma0 {g}" for s, g in variants)], rows)


def _bench() -> str:
    """``tol bench --json``'s committed output as a table, and the machine it ran on."""
    d = json.loads((ROOT / RESULTS / "bench" / "bench.json").read_text())
    rows = []
    for robot, r in d["robots"].items():
        rows.append([robot, f"{r['trial_seconds']:.3f}", f"{r['bare_physics_seconds']:.3f}",
                     f"{100 * r['overhead']:.1f} %", f"{r['microseconds_per_step']:.1f}",
                     f"{r['trials_per_second_1_worker']:.2f}",
                     f"{r['trials_per_second_2_workers']:.2f}", f"{r['speedup_2_workers']:.2f}x",
                     f"{r['fidelity']['spearman']:.3f}" if "fidelity" in r else "n/a"])
    m = d["machine"]
    return (f"On {m['cpu']} ({m['cores']} cores), Python {m['python']}, MuJoCo {m['mujoco']}; "
            f"{d['duration']:g}-s trials:\n\n" + _table(
                ["robot", "trial (s)", "bare physics (s)", "overhead", "physics per step (us)",
                 "trials/s, 1 worker", "2 workers", "speedup", "Spearman"], rows))


def _fidelity_learned() -> str:
    """``tol bench --learned``'s committed output: the ranking of learned gaits and of
    random controllers under the default physics against the reference."""
    d = json.loads((ROOT / RESULTS / "fidelity_learned" / "bench.json").read_text())
    rows = []
    for robot, r in d["robots"].items():
        learned, random = r.get("fidelity_learned"), r["fidelity"]
        rows.append([robot, str(learned["controllers"]) if learned else "n/a",
                     f"{learned['spearman']:.3f}" if learned else "n/a",
                     str(learned["largest_rank_change"]) if learned else "n/a",
                     f"{random['spearman']:.3f}", str(random["largest_rank_change"])])
    return _table(["robot", "learned gaits", "Spearman", "largest rank change",
                   "random controllers' Spearman", "largest rank change"], rows)


def _fast_physics() -> str:
    """The search for a faster physics profile (``benchmarks/fast_physics.py``'s committed
    lines): per candidate and robot, the speed-up over the default and the ranking of the
    learned gaits against the reference; the default's own ranking first."""
    from tol.core.settings import to_dict
    from tol.sim.physics import DEFAULT_PHYSICS

    default = to_dict(DEFAULT_PHYSICS)
    lines = (ROOT / RESULTS / "fast_physics" / "search.jsonl").read_text().splitlines()
    rows = [json.loads(line) for line in lines]
    robots = list(rows[0]["robots"])
    fidelity = json.loads((ROOT / RESULTS / "fidelity_learned" / "bench.json").read_text())
    body = [["the default"] + [
        f"1 / {fidelity['robots'][r]['fidelity_learned']['spearman']:.3f}" for r in robots]
        + [""]]
    for row in rows:
        label = ", ".join(f"{k} {v:.6g}" if isinstance(v, float) else f"{k} {v}"
                          for k, v in row["physics"].items() if v != default[k])
        body.append([label or "the default"]
                    + [f"{row['robots'][r]['speedup']:.2f}"
                       f"{'*' if row['robots'][r].get('retimed') else ''} / "
                       f"{row['robots'][r]['spearman']:.3f}" for r in robots]
                    + ["yes" if row["qualifies"] else "no"])
    return _table(["candidate (what differs from the default)",
                   *(f"{r}: speed-up / Spearman" for r in robots), "qualifies"], body) + (
        "\n\n\\* timed again with nothing else of ours running (the ten-seed comparison "
        "on the other core); the other speed-ups are the first pass's, rough.")


def _fast_learning() -> str:
    """``benchmarks/fast_physics_learning.py``'s committed lines: short BEA runs under the
    default and under the fast profile, each best controller scored under the default,
    with the rank test tol's tables use."""
    from tol.lab.analysis.statistics import pairwise

    rows = [json.loads(line) for line in
            (ROOT / RESULTS / "fast_physics" / "learning.jsonl").read_text().splitlines()]
    out = []
    for robot in dict.fromkeys(r["robot"] for r in rows):
        arms = {p: [r["fitness_under_default"] for r in rows
                    if r["robot"] == robot and r["physics_profile"] == p]
                for p in ("default", "fast")}
        walls = {p: [r["wall_seconds"] for r in rows
                     if r["robot"] == robot and r["physics_profile"] == p] for p in arms}
        (test,) = pairwise(arms, paired=True) if all(arms.values()) else [None]
        out.append([robot, str(len(arms["default"])),
                    f"{test['median_a']:.3f}" if test else "", f"{test['median_b']:.3f}"
                    if test else "", f"{test['a12']:.2f}" if test else "",
                    f"{test['p_mannwhitney']:.2f}" if test else "",
                    f"{sum(walls['default']) / max(sum(walls['fast']), 1e-9):.2f}"
                    if walls["fast"] else ""])
    return _table(["robot", "seeds", "median, learned under default", "median, learned "
                   "under fast", "A12 (default vs fast)", "Mann-Whitney p",
                   "learning time, default / fast"], out)


def _vision_timing() -> str:
    d = json.loads((ROOT / RESULTS / "vision" / "eval.json").read_text())
    return _table(["kind", "detection, median (ms per image)"],
                  [[k, f"{d[k]['detect_ms']:.2f}"] for k in ("target", "robot") if k in d])


# each replaceable part: its registry, what yours is, where it is named
_REPLACEABLE = (
    ("learner", "tol.learn.base:LEARNERS", "a class: `Class(dim, seed, **options)`",
     "`learning.learner`, `[learning.options]`"),
    ("brain", "tol.brain.registry:BRAINS", "an object with `n_params(body)` and "
     "`outputs(body, params, trial, n_steps)`", "`learning.trial.brain`"),
    ("task", "tol.trial.registry:TASKS", "a function: `f(trajectory)`, or `f(trial)` given the "
     "whole trial record if `f.takes_record = True`", "`world.task`"),
    ("terrain", "tol.sim.terrains:TERRAINS", "a function: `f(spec, seed, **options)`",
     "`world.terrain`, `[world.options]`"),
    ("module kind", "tol.genome.modules:KINDS", "a `ModuleKind`",
     "`[body] kinds = [\"module:NAME\"]` (or `register_kind` in Python)"),
    ("parent selection", "tol.evolution.config:PARENTS",
     "a function: `f(population, rng, selection)`", "`selection.parents`"),
    ("survivor selection", "tol.evolution.config:SURVIVORS",
     "a function: `f(parents, children, size, selection)`", "`selection.survivors`"),
    ("mutation operator", "tol.evolution.config:OPERATORS",
     "a function: `f(genome, rng)` returning a genome",
     "`[reproduction.mutation]` (tol's), `[reproduction.operators]` (yours)"),
    ("crossover", "tol.evolution.config:CROSSOVERS",
     "a function: `f(a, b, rng)` returning a genome",
     "`reproduction.recombination`, `reproduction.crossover`"),
    ("execution engine", "tol.execution.base:ENGINES", "a function: `f(execution)` giving "
     "an executor (`map_unordered`, `close`)", "`execution.engine`, `--executor`"),
)


def _parts() -> str:
    import importlib

    rows = []
    for part, where, yours, configured in _REPLACEABLE:
        module, _, name = where.partition(":")
        registry = getattr(importlib.import_module(module), name)
        rows.append([part, ", ".join(f"`{n}`" for n in registry.names()), yours, configured])
    return _table(["part", "built in", "yours", "configured by"], rows)


def _extras() -> str:
    import tomllib

    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]
    return _table(["extra", "brings"], [[f"`{name}`", ", ".join(f"`{p}`" for p in packages)]
                                        for name, packages in extras.items()])


def _debian() -> str:
    packages = re.findall(r"need\+=\(([\w.+-]+)\)", (ROOT / ".ci" / "run").read_text())
    return "```bash\nsudo apt-get install " + " ".join(packages) + "\n```"


# The Triangle of Life as tol builds it: each corner the stage of a life and the packages
# that make it, each side what one stage hands the next (the packages are checked to exist).
TRIANGLE = (("morphogenesis", "a genome becomes a body\nand its brain",
             ("tol.genome", "tol.body", "tol.brain")),
            ("infancy", "the newborn learns to walk\nin trials of its body",
             ("tol.trial", "tol.learn")),
            ("mature life", "the fittest survive\nand mate",
             ("tol.evolution",)))
HANDED = ("a body with\nits CPG", "a learned\nfitness", "two parents'\ngenomes")


def _triangle() -> str:
    """The figure of the Triangle of Life, drawn when the site is built."""
    import base64
    import importlib.util
    import io

    from matplotlib.figure import Figure

    corners = [(0.5, 0.93), (0.9, 0.2), (0.1, 0.2)]
    fig = Figure(figsize=(7.5, 5.6))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(-0.12, 1.12)
    ax.set_ylim(-0.05, 1.08)
    ax.axis("off")
    for k, ((name, what, packages), (x, y)) in enumerate(zip(TRIANGLE, corners, strict=True)):
        missing = [m for m in packages if importlib.util.find_spec(m) is None]
        assert not missing, f"the figure names packages that do not exist: {missing}"
        ax.text(x, y, f"{name}\n", ha="center", va="center", fontsize=13, weight="bold")
        ax.text(x, y - 0.05, f"{what}\n" + ", ".join(packages), ha="center", va="top",
                fontsize=9, family="sans-serif", linespacing=1.4,
                bbox={"boxstyle": "round,pad=0.5", "facecolor": "#eef3fb",
                      "edgecolor": "#4a6fa5"})
        (x0, y0), (x1, y1) = corners[k], corners[(k + 1) % 3]
        ax.annotate("", xy=(x0 + 0.72 * (x1 - x0), y0 + 0.72 * (y1 - y0)),
                    xytext=(x0 + 0.28 * (x1 - x0), y0 + 0.28 * (y1 - y0)),
                    arrowprops={"arrowstyle": "-|>", "color": "#4a6fa5", "lw": 2,
                                "mutation_scale": 18})
        mx, my = (x0 + x1) / 2, (y0 + y1) / 2
        away = ((mx - 0.5) * 0.35, (my - 0.45) * 0.35)
        ax.text(mx + away[0], my + away[1], HANDED[k], ha="center", va="center",
                fontsize=9, style="italic", color="#333333")
    ax.text(0.5, 0.47, "every individual, learning run\nand trial stored: tol.db",
            ha="center", va="center", fontsize=9, color="#555555")
    out = io.BytesIO()
    fig.savefig(out, format="svg")
    data = base64.b64encode(out.getvalue()).decode()
    return (f'<img class="figure" alt="The Triangle of Life: morphogenesis, infancy and '
            f'mature life, and the packages of tol that make each" '
            f'src="data:image/svg+xml;base64,{data}">\n')


def _gallery() -> str:
    """The champions' pictures (``experiments/gallery.py`` made them), grouped by study."""
    shown = json.loads((ROOT / RESULTS / "gallery" / "gallery.json").read_text())
    out = []
    for database in dict.fromkeys(c["database"] for c in shown):
        out.append(f"\n**`{database}`**\n\n<div class=\"gallery\">")
        out += [f'<figure><img src="../../experiments/results/gallery/{c["picture"]}" '
                f'alt="{c["experiment"]} {c["key"]}" width="240"><figcaption>'
                f'{c["experiment"]}: {c["key"]}, fitness {c["fitness"]:.3f} on '
                f'{c["terrain"]}, {c["modules"]} modules, {c["hinges"]} hinges'
                "</figcaption></figure>" for c in shown if c["database"] == database]
        out.append("</div>\n")
    return "\n".join(out)


def _version() -> str:
    """The version these pages describe, and where what changed is said."""
    from tol import __version__

    return f"This is tol {__version__}; [the changelog](changelog.md) says what came in.\n"


PARTS = {"triangle": _triangle, "gallery": _gallery, "parts": _parts, "extras": _extras,
         "debian": _debian, "cli": _cli,
         "settings": _settings, "schema": _schema, "learned": _learned,
         "scenarios": _scenarios, "scenario_details": _scenario_details,
         "compare_seeds": _compare_seeds, "ten_seeds": _ten_seeds, "gain_seeds": _gain_seeds,
         "es_seeds": _es_seeds,
         "bench": _bench, "fidelity_learned": _fidelity_learned,
         "vision_timing": _vision_timing, "fast_physics": _fast_physics,
         "fast_learning": _fast_learning, "version": _version}
SERVED = (".png", ".svg", ".webm")



SPHINX_ROLE = re.compile(r":(?:func|mod|data|class|meth|attr|exc):(<code>)")


def on_page_content(html, page, **_):
    """The docstrings' Sphinx roles (``:func:`x```) as plain code, which is what
    mkdocstrings renders them as, with the role left in front."""
    return SPHINX_ROLE.sub(r"\1", html)


def on_files(files, config, **_):
    """The results' figures as files of the site, at ``experiments/results/...``: a page
    links them as ``../experiments/results/NAME/FIGURE.png`` from a page one folder deep."""
    from mkdocs.structure.files import File

    root = Path(config["config_file_path"]).parent
    for path in sorted((root / RESULTS).rglob("*")):
        if path.suffix in SERVED:
            files.append(File(str(path.relative_to(root)), str(root), config["site_dir"],
                              config["use_directory_urls"]))
    return files


INCLUDE = re.compile(r'^--8<-- "(experiments/results/[^"]+\.md)"$')
HEADING = re.compile(r"^(#{1,6}) ")


def _nested(markdown: str) -> str:
    """Committed results files included under a section (``--8<-- "...table.md"``), their
    headings moved below that section's, so that a table's own ``# title`` does not
    break the page's contents; other includes are left to pymdownx.snippets."""
    out, level, fenced = [], 0, False
    for line in markdown.splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and (m := HEADING.match(line)):
            level = len(m.group(1))
        elif not fenced and (m := INCLUDE.match(line)):
            text = (ROOT / m.group(1)).read_text(encoding="utf-8")
            out += [("#" * level + row) if HEADING.match(row) else row
                    for row in text.splitlines()]
            continue
        out.append(line)
    return "\n".join(out) + "\n"


DISPLAY = re.compile(r"^\$\$\n(.+?)\n\$\$$", re.M | re.S)
INLINE = re.compile(r"\\\((.+?)\\\)")


@functools.cache
def _equation(tex: str, display: bool) -> str:
    """One equation as an SVG picture inside the page, set on the text's baseline."""
    import base64
    import html
    import io

    from matplotlib import mathtext
    from matplotlib.font_manager import FontProperties

    out = io.BytesIO()
    depth = mathtext.math_to_image(f"${tex}$", out, prop=FontProperties(
        size=14 if display else 12), format="svg")
    data = base64.b64encode(out.getvalue()).decode()
    picture = (f'<img class="math" alt="{html.escape(tex)}" src="data:image/svg+xml;'
               f'base64,{data}" style="vertical-align: -{depth:.1f}pt">')
    return f'<p class="math-display">{picture}</p>' if display else picture


def _equations(markdown: str) -> str:
    """Equations outside code blocks drawn (``$$`` displays, ``\\( \\)`` inline)."""
    parts = re.split(r"(^```.*?^```$)", markdown, flags=re.M | re.S)
    for i in range(0, len(parts), 2):  # the even parts lie outside fenced code
        parts[i] = DISPLAY.sub(lambda m: _equation(" ".join(m.group(1).split()), True),
                               parts[i])
        parts[i] = INLINE.sub(lambda m: _equation(m.group(1), False), parts[i])
    return "".join(parts)


def on_page_markdown(markdown: str, **_) -> str:
    return _equations(_nested(MARKER.sub(lambda m: PARTS[m.group(1)](), markdown)))
