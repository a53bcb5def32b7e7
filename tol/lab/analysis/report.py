"""An experiment as a static web page (``tol report DB -o DIR``): nothing to serve.

``DIR/index.html`` and its files: the experiment's settings and the versions it ran
under, best, mean and median fitness per generation with the distribution of the
members' fitness, the learning delta by generation of birth, the body traits (mean and
quartiles) and the diversity per generation, pictures of the best bodies each with
its 3-D replay page (:mod:`tol.view`), the champion's ancestry, learning curve and, when
asked, its gait filmed (a VP9 WebM video, which browsers play), and the table of the best
individuals with the commands that replay them (their files are under ``DIR/best/``):
each body once, its clones counted. The folder appears whole or not at all.
"""

from __future__ import annotations

import html
from collections.abc import Callable
from pathlib import Path
from string import Template
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator, ScalarFormatter
from sqlalchemy import select

from tol.body.layout import build_body
from tol.core.errors import InputError
from tol.core.settings import from_dict, to_toml
from tol.core.text import counted
from tol.core.writing import atomic_folder, atomic_path, file_stem
from tol.db.models import Experiment, LearningRun, TrialRecord
from tol.db.rows import experiment_id
from tol.db.session import Database
from tol.evolution.experiment import WHERE, ExperimentConfig, upgrade_stored
from tol.genome.io import load_genome
from tol.lab.analysis.best import export_best
from tol.lab.analysis.generations import generation_table, world_change_note
from tol.lab.analysis.lineage import draw_lineage
from tol.lab.analysis.queries import (
    BEST_N,
    COUNTS,
    archive_grid,
    best,
    body_traits,
    fitness_by_generation,
    learning_delta,
    lineage,
    summary,
    trait_bands,
)
from tol.lab.analysis.terrain_swap import stored_replays
from tol.learn.config import RunConfig
from tol.learn.config import upgrade_stored as upgrade_run
from tol.learn.replay_file import check_replay_code, read_replay
from tol.trial.film import film_trial, picture_body

PICTURE = (320, 240)
# the page, with $name fields for what this module fills in (CSS and the page's script as
# they are; $$ is a plain dollar)
PAGE = Template((Path(__file__).parent / "report.html").read_text(encoding="utf-8"))
VIDEO = (480, 360)


def _figure(path: Path, draw: Callable[[Any], None], xlabel: str, ylabel: str) -> None:
    fig = Figure(figsize=(6, 3.4))
    ax = fig.subplots()
    draw(ax)
    ax.set_xlabel(xlabel)
    if xlabel == "generation":  # generations are whole numbers, labelled by their value
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # (a box plot labels 1..n)
        ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.set_ylabel(ylabel)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=path.suffix[1:], dpi=100)


def write_report(db: Database, out: str | Path, experiment: int | None = None,
                 n_best: int = BEST_N, log: Callable[[str], None] = print,
                 video: bool = False) -> Path:
    """Write the report of an experiment (default: the latest) into ``out``: each best
    body with its 3-D replay page, and with ``video`` the champion's gait filmed too (a
    60-s film takes minutes)."""
    out = Path(out)
    exp_id = experiment_id(db, experiment)
    if not best(db, 1, exp_id):
        raise InputError(f"experiment {exp_id} in {db.url} has no individual that has "
                         "learned yet: nothing to report")
    info = summary(db, exp_id)
    gens = info["generations"]
    with db.session() as s:
        row = s.get(Experiment, exp_id)
        stored, made_with = row.config, row.versions or {}
    settings = to_toml(from_dict(ExperimentConfig, upgrade_stored(stored)), skip=WHERE)
    steps = 4 + video + n_best
    with atomic_folder(out) as tmp:
        log(f"report 1/{steps}: fitness and diversity per generation")
        g = [r["generation"] for r in gens]

        def fitness_curves(ax) -> None:
            for k in ("best", "mean", "median"):
                ax.plot(g, [r[k] for r in gens], marker="o", label=k)
            ax.legend()

        _figure(tmp / "fitness.png", fitness_curves, "generation", "learned fitness")
        spread = fitness_by_generation(db, exp_id)

        def distributions(ax) -> None:
            ax.boxplot(list(spread.values()), positions=list(spread), widths=0.6)

        _figure(tmp / "distribution.png", distributions, "generation",
                "fitness of the members alive")
        delta = learning_delta(db, exp_id)
        _figure(tmp / "delta.png",
                lambda ax: ax.plot(list(delta), list(delta.values()), marker="o"),
                "generation of birth", "learning delta (learned - first trial)")
        traits, bands = body_traits(db, exp_id), trait_bands(db, exp_id)

        def trait_curves(ax) -> None:
            x = list(traits)
            for trait in COUNTS:
                line, = ax.plot(x, [t[trait] for t in traits.values()], marker="o",
                                label=trait)
                ax.fill_between(x, *zip(*(b[trait] for b in bands.values()), strict=True),
                                color=line.get_color(), alpha=0.2, linewidth=0)
            ax.legend()

        _figure(tmp / "traits.png", trait_curves, "generation",
                "population mean (band: quartiles)")
        _figure(tmp / "diversity.png",
                lambda ax: ax.plot(g, [r["diversity"] for r in gens], marker="o"),
                "generation", "morphological diversity")
        archive = archive_grid(db, exp_id)
        if archive is not None:
            _archive_figure(tmp / "archive.png", *archive)
        log(f"report 2/{steps}: the best individuals' files, 3-D replays and commands")
        rows = export_best(db, n_best, exp_id, tmp / "best", view=True, distinct=True)
        for r in rows:  # the champions are filmed and pictured with the code that made them
            replay = read_replay(r["weights_file"])
            if replay.run is not None:
                check_replay_code(replay, replay.run)
        for r in rows:  # the commands name the files where they end up, from DIR
            for k in ("simulate", "render", "view"):
                if k in r:
                    r[k] = r[k].replace(str(tmp / "best"), "best")
        (tmp / "bodies").mkdir()
        for k, r in enumerate(rows, 1):
            log(f"report {2 + k}/{steps}: picture of {r['key']}")
            body = build_body(load_genome(r["genome_file"]))
            run = read_replay(r["weights_file"]).run
            world = None if run is None else run.world
            picture_body(body, tmp / "bodies" / f"{file_stem(r['key'])}.png", *PICTURE,
                         world=world)
        champion = rows[0]
        log(f"report {3 + n_best}/{steps}: {champion['key']}'s ancestry and learning curve")
        draw_lineage(lineage(db, champion["key"], exp_id), tmp / "ancestry.png")
        with db.session() as s:
            fitness = np.array(s.scalars(select(TrialRecord.fitness).where(
                TrialRecord.run_id == champion["learning_run"])
                .order_by(TrialRecord.index)).all(), dtype=float)
            learned_with = s.get(LearningRun, champion["learning_run"]).config

        def learning_curve(ax) -> None:
            ax.plot(fitness, ".", alpha=0.4, label="trial")
            ax.plot(np.maximum.accumulate(fitness), label="best so far")
            ax.legend()

        _figure(tmp / "learning.png", learning_curve, "evaluation", "fitness")
        if video:
            log(f"report {4 + n_best}/{steps}: filming {champion['key']}'s gait")
            run = read_replay(champion["weights_file"]).run or from_dict(
                RunConfig, upgrade_run(learned_with))  # the trial that scored, its seed
            film_trial(build_body(load_genome(champion["genome_file"])),
                       np.array(champion["weights"], dtype=float), run.learning.trial,
                       tmp / "gait.webm", *VIDEO, world=run.world)
        log(f"report {steps}/{steps}: the page")
        (tmp / "settings.toml").write_text(settings)
        (tmp / "index.html").write_text(_page(info, settings, rows, champion,
                                              stored_replays(db, exp_id), archive, video,
                                              made_with))
    return out / "index.html"


def _archive_figure(path: Path, grid: dict[str, Any], fitness: np.ndarray) -> None:
    """The last archive as a heat map of its elites' fitness (two descriptors: a grid;
    one: a strip; more: the first two, each cell the best over the others)."""
    names = list(grid["descriptors"])
    cells = fitness.reshape(fitness.shape[0], -1) if fitness.ndim > 1 else fitness[:, None]
    if fitness.ndim > 2:
        with np.errstate(all="ignore"):
            cells = np.fmax.reduce(fitness.reshape(*fitness.shape[:2], -1), axis=2)
    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    lo, hi = grid["low"], grid["high"]
    extent = (lo[0], hi[0], lo[1] if len(lo) > 1 else 0, hi[1] if len(hi) > 1 else 1)
    shown = ax.imshow(np.ma.masked_invalid(cells.T), origin="lower", aspect="auto",
                      extent=extent, cmap="viridis")
    fig.colorbar(shown, ax=ax, label="elite's fitness")
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1] if len(names) > 1 else "")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=100)


def _clones(k: int) -> str:
    return f"{counted(k, 'clone')} elsewhere"


def _page(info: dict[str, Any], settings: str, rows: list[dict[str, Any]],
          champion: dict[str, Any], replays: dict[str, dict[str, float]],
          archive: tuple[dict[str, Any], np.ndarray] | None = None,
          video: bool = False, made_with: dict[str, Any] | None = None) -> str:
    e = html.escape
    head, cells = generation_table(info)
    summary_head = "".join(f"<th>{e(h)}</th>" for h in head)
    summary_rows = "".join("<tr>" + "".join(f"<td>{e(c)}</td>" for c in row) + "</tr>"
                           for row in cells)
    terrains = list(dict.fromkeys(t for per in replays.values() for t in per))
    replay_table = "" if not replays else (
        "<h2>The best on other worlds</h2><p>Each learned controller replayed on each terrain "
        "(<code>tol db best --worlds</code>).</p><table><tr><th>key</th>"
        + "".join(f"<th>{e(t)}</th>" for t in terrains) + "</tr>" + "".join(
            f"<tr><td>{e(k)}</td>" + "".join(
                f"<td>{per[t]:.3f}</td>" if t in per else "<td></td>" for t in terrains)
            + "</tr>" for k, per in replays.items()) + "</table>")
    bodies = "".join(
        f"<figure><img src=\"bodies/{e(file_stem(r['key']))}.png\" alt=\"{e(r['key'])}\">"
        f"<figcaption>{e(r['key'])}: {r['fitness']:.3f}, {r['modules']} modules"
        + (f", {_clones(r['clones'])}" if r["clones"] else "")
        + (f"<br><a class=\"view\" href=\"{e(r['view'])}\">watch it in 3-D</a>"
           if "view" in r else "") + "</figcaption></figure>" for r in rows)
    best_rows = "".join(
        f"<tr><td>{e(r['key'])}</td><td>{r['fitness']:.3f}</td><td>{r['generation']}</td>"
        f"<td>{r['modules']}</td><td>{r['hinges']}</td><td>{r['clones']}</td>"
        f"<td>{e(r['origin'])}</td>"
        f"<td><code>{e(r['simulate'])}</code><br><code>{e(r['render'])}</code></td></tr>"
        for r in rows)
    title = f"{info['name']}: experiment {info['experiment']}"
    note = world_change_note(info)
    filled = "" if archive is None else (
        f"<h2>The archive</h2><p>MAP-Elites: the fittest of each cell over "
        f"{e(' and '.join(archive[0]['descriptors']))}; {int(np.isfinite(archive[1]).sum())} "
        f"of {archive[1].size} cells filled in the last generation (coverage and QD-score "
        "per generation in the table above).</p>"
        "<img src=\"archive.png\" alt=\"the archive's elites by cell\">")
    versions = ", ".join(f"{k} {v}" for k, v in (made_with or {}).items())
    provenance = (f"<p>Made by <code>tol evolve</code> (experiment {e(info['name'])}, seed "
                  f"{info['seed']}) under {e(versions) or 'versions not recorded'}. "
                  "<code>tol evolve settings.toml --db NEW.db</code> makes it again from "
                  "the settings stored with it (<a href=\"settings.toml\">settings.toml</a> "
                  "in this folder, also at the end of this page), the same to the digit "
                  "under the same versions.</p>")
    return PAGE.substitute(
        provenance=provenance,
        world_note=f"<p>{e(note[0].upper() + note[1:])}.</p>" if note else "", archive=filled,
        title=e(title), seed=info["seed"], status=e(info["status"]),
        generations=info["generations_completed"], failed=info["failed_individuals"],
        summary_head=summary_head, summary_rows=summary_rows, bodies=bodies,
        champion=e(champion["key"]),
        video=(f"<video src=\"gait.webm\" controls loop muted preload=\"auto\" "
               f"width=\"{VIDEO[0]}\" height=\"{VIDEO[1]}\"></video>" if video else
               "<p>Watch it in 3-D from its picture above (<code>tol report --video</code> "
               "films it too).</p>"),
        best_rows=best_rows, replay_table=replay_table, settings=e(settings))
