"""The grid runner that comparisons, studies and scenarios share: a failure is logged and
left for the next start, the other jobs go on."""

from __future__ import annotations

from tol.execution.grid import Job, run_grid
from tol.execution.local import ProcessExecutor


def half(x: int) -> float:
    if x == 3:
        raise ValueError("three is odd here")
    return x / 2


def test_a_failure_is_logged_and_the_others_go_on():
    lines: list[str] = []
    jobs = [Job(f"job {i}", i, resumed=i == 1) for i in range(5)]
    ended = run_grid(jobs, half, lines.append, "jobs", stored=2, announce=True,
                     describe=lambda r: f"half {r:g}")
    assert [(j.label, r) for j, r in ended] == [("job 0", 0.0), ("job 1", 0.5),
                                                 ("job 2", 1.0), ("job 4", 2.0)]
    assert lines[0] == "2 jobs stored, 5 to run (1 resumed)"
    assert lines[1] == "job 0: starting" and lines[3] == "job 1: resuming"
    assert any(line.startswith("  job 3 failed (ValueError: three is odd here); it runs "
                               "again on the next start (4/5,") for line in lines)
    assert any(line.startswith("  job 4 done: half 2 (5/5,") for line in lines)


def test_jobs_on_worker_processes_end_in_any_order_and_keep_their_labels():
    lines: list[str] = []
    executor = ProcessExecutor(2)
    try:
        ended = run_grid([Job(f"job {i}", i) for i in range(4)], half, lines.append,
                         "jobs", executor=executor)
    finally:
        executor.close()
    assert sorted((j.label, r) for j, r in ended) == [("job 0", 0.0), ("job 1", 0.5),
                                                      ("job 2", 1.0)]
    assert lines[0] == "4 jobs to run with 2 workers"
    assert sum("failed (ValueError" in line for line in lines) == 1
