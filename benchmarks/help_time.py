"""How long ``tol --help`` and every command's help take, each in a fresh process, as a
user sees it (the console script, the interpreter's start-up included), and whether any
loaded numpy, SQLAlchemy, networkx or MuJoCo (the goal: none, under 0.3 s each).

    python benchmarks/help_time.py             # about 10 s: a markdown table
    python benchmarks/help_time.py --json
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import time

from tol.cli.main import build_parser

HEAVY = ("numpy", "sqlalchemy", "networkx", "mujoco")
PROBE = ("import sys, contextlib, io\n"
         "from tol.cli.main import main\n"
         "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
         "    main(sys.argv[1:])\n"
         f"print(','.join(m for m in {HEAVY!r} if m in sys.modules))\n")


def commands() -> list[list[str]]:
    """``[]`` (tol itself), every command, and every subcommand (``db export``)."""
    out: list[list[str]] = [[]]

    def walk(parser: argparse.ArgumentParser, prefix: list[str]) -> None:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    out.append([*prefix, name])
                    walk(sub, [*prefix, name])

    walk(build_parser(), [])
    return out


def measure(words: list[str], reps: int) -> dict[str, object]:
    """The median wall time of ``tol WORDS --help`` over ``reps`` fresh processes, and
    the heavy libraries its help loaded."""
    tol = shutil.which("tol") or "tol"
    times = []
    for _ in range(reps):
        t = time.perf_counter()
        subprocess.run([tol, *words, "--help"], capture_output=True, check=True)
        times.append(time.perf_counter() - t)
    loaded = subprocess.run([sys.executable, "-c", PROBE, *words, "--help"],
                            capture_output=True, text=True, check=True).stdout.strip()
    return {"command": " ".join(["tol", *words, "--help"]), "seconds": statistics.median(times),
            "heavy": loaded.split(",") if loaded else []}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--reps", type=int, default=5, help="processes per command (default 5)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    rows = [measure(words, args.reps) for words in commands()]
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print("| command | median wall time | heavy libraries loaded |")
    print("|---|---|---|")
    for r in rows:
        print(f"| `{r['command']}` | {r['seconds']:.3f} s | {', '.join(r['heavy']) or 'none'} |")


if __name__ == "__main__":
    main()
