"""Writing a comparison's report: table.csv, table.md and one figure per robot."""

from __future__ import annotations

import json
from typing import Any

from tol.core.provenance import machine, made_by
from tol.core.writing import atomic_path, file_stem, write_atomic
from tol.db.models import LearningRun
from tol.db.rows import stored_versions
from tol.db.session import open_database
from tol.lab.comparison.against import against, against_markdown
from tol.lab.comparison.config import ComparisonConfig
from tol.lab.comparison.figures import curves_figure
from tol.lab.comparison.run import RunKey
from tol.lab.comparison.stats import robot_tests, statistics, table_rows
from tol.lab.comparison.table import csv_text, markdown_text


def report(cmp: ComparisonConfig, runs: dict[RunKey, int], command: str = "tol compare"
           ) -> dict[str, Any]:
    """Write the table (Markdown, CSV) and the figures; returns the rows and the folder.
    ``command`` (without the file's name) goes into made.md."""
    c = cmp.compare
    db = open_database(c.db)
    stats = statistics(db, runs, cmp.robot_names, c.learners, c.seeds, cmp.learning.budget)
    rows = table_rows(stats, c.learners[0])
    tests = robot_tests(stats)
    others = against(cmp, runs) if c.against else {}
    out = cmp.output
    out.mkdir(parents=True, exist_ok=True)
    write_atomic(out / "table.csv", csv_text(rows))
    write_atomic(out / "table.md", markdown_text(cmp, rows, machine(), tests)
                 + "".join(f"{line}\n" for line in against_markdown(others)))
    write_atomic(out / "tests.json", json.dumps(tests, indent=1) + "\n")
    if others:
        write_atomic(out / "against.json", json.dumps(others, indent=1) + "\n")
    stored = stored_versions(db, LearningRun, list(runs.values()))
    write_atomic(out / "made.md", made_by(f"{command} {c.name}", stored=stored))
    for robot, per_learner in stats.items():
        with atomic_path(out / f"{file_stem(robot)}.png") as tmp:
            curves_figure(robot, per_learner, len(c.seeds)).savefig(tmp, dpi=120)
    return {"rows": rows, "tests": tests, "against": others, "output": str(out)}
