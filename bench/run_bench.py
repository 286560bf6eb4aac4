"""Whole ``ptr run``: statements per second end to end (read, parse, check, run).

The script is ``bench/scripts.py``'s generator without the arm (``generate(n, arm=False)``):
parts and features placed by typing their locations, the affixment editor's work (copy and
merge, kill and ``k:↑``, cursor moves), arithmetic, user macros and their calls, ``print`` and
``show``, comments.  Each run is a fresh ``python -m bench.run_child``, which imports the
command, then times ``pointing.runtime.cli.main(["run", "--no-arm", FILE])`` with its output
sent to /dev/null: everything the command does except the interpreter's own start-up and its
imports (those are the ``startup`` group's).  The child also reports its CPU time and its peak
memory (``ru_maxrss``).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from .common import Figure, child_env, median
from .scripts import editing, generate, statement_count

TARGET = 30_000      # statements per second
FLAT = 0.8           # the rate at the largest script over the rate at the smallest


def _child(path: Path, arm: bool) -> dict:
    env = child_env()
    args = [sys.executable, "-m", "bench.run_child", str(path)] + ([] if arm else ["--no-arm"])
    p = subprocess.run(args, capture_output=True, text=True, env=env,
                       cwd=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} exited {p.returncode}:\n{p.stderr[-3000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def run(quick: bool, log) -> list[Figure]:
    with tempfile.TemporaryDirectory(prefix="ptr-bench-") as d:
        return _run(quick, log, Path(d))


def _run(quick: bool, log, work: Path) -> list[Figure]:
    plan = ((1_000, 3), (10_000, 3)) if quick else ((1_000, 5), (10_000, 5), (100_000, 3))
    figs, rates = [], []
    for lines, repeats in plan:
        text = generate(lines, arm=False)
        path = work / f"run_{lines}.ptr"
        path.write_text(text, encoding="utf-8")
        n = statement_count(text)
        _child(path, arm=False)   # a warm-up, not timed: the first run after the script is
        # written pays for the file and the package's bytecode coming into the page cache
        res = [_child(path, arm=False) for _ in range(repeats)]
        for r in res:
            if r["status"] != 0:
                raise RuntimeError(f"ptr run --no-arm of the {lines}-line script exited "
                                   f"{r['status']}: {r['stderr'][-2000:]}")
        t = median(r["seconds"] for r in res)
        c = median(r["cpu_seconds"] for r in res)
        rss = max(r["maxrss_kb"] for r in res)
        g2 = max(r["gc_collections"][2] for r in res)
        gcs = median(r["gc_seconds"] for r in res)
        rates.append(n / c)
        log(f"  ptr run --no-arm, {lines:,} lines, {n:,} statements: CPU median {c:.3f} s "
            f"({n / c:,.0f} stmt/s; wall {t:.3f} s, {n / t:,.0f} stmt/s; "
            f"peak memory {rss / 1024:.0f} MB; collector {gcs:.3f} s, "
            f"{g2} full collection{'s' if g2 != 1 else ''} at most)")
        # By the CPU time: what the command costs, whatever else the machine is doing (CI's
        # machine is shared: there the wall clock measured the others' work too); the wall
        # clock of the same runs beside it (on a quiet machine the two agree).
        figs.append(Figure("run", f"ptr run --no-arm, {n:,} statements (stmts/s, CPU)", n / c,
                           "stmt/s", (">=", TARGET),
                           extra={"lines": lines, "statements": n, "runs": res}))
        figs.append(Figure("run", f"  the same, by the wall clock (stmts/s)", n / t, "stmt/s",
                           None, shown_target="(wall clock of the same runs)"))
    figs.append(Figure("run", f"flatness: {plan[-1][0]:,} vs {plan[0][0]:,} lines (ratio)",
                       rates[-1] / rates[0], "", (">=", FLAT), fmt="{:.2f}",
                       shown_target=f">= {FLAT:.2f} (flat)"))
    if len(plan) > 2:
        # Per statement, without the fixed costs that the smallest script spreads thinly:
        # the largest script against the one ten times smaller.
        figs.append(Figure("run", f"flatness: {plan[-1][0]:,} vs {plan[-2][0]:,} lines (ratio)",
                           rates[-1] / rates[-2], "", (">=", FLAT), fmt="{:.2f}",
                           shown_target=f">= {FLAT:.2f} (flat)"))
    # An editing session with the arm loaded and idle (bench/scripts.py: editing): parts
    # under one rack, features stored relative, cross, magn, inverse, cursor moves by name.
    # The arm is read after a statement only if its joints changed (issue #30).
    edit_rates = []
    for n_stmts, repeats in (((10_000, 3),) if quick else ((10_000, 3), (100_000, 3))):
        text = editing(n_stmts)
        path = work / f"edit_{n_stmts}.ptr"
        path.write_text(text, encoding="utf-8")
        n = statement_count(text)
        _child(path, arm=True)    # a warm-up, not timed (as above)
        res = [_child(path, arm=True) for _ in range(repeats)]
        if any(r["status"] != 0 for r in res):
            raise RuntimeError(f"ptr run of the {n:,}-statement editing session failed: "
                               f"{res[0]['stderr'][-2000:]}")
        c = median(r["cpu_seconds"] for r in res)
        edit_rates.append(n / c)
        log(f"  ptr run with the arm, editing session, {n:,} statements: CPU median {c:.3f} s "
            f"({n / c:,.0f} stmt/s; wall {median(r['seconds'] for r in res):.3f} s)")
        figs.append(Figure("run", f"ptr run with arm idle, editing session, {n:,} statements "
                                  "(stmts/s, CPU)", n / c, "stmt/s", (">=", TARGET),
                           extra={"statements": n, "runs": res}))
    if len(edit_rates) > 1:
        figs.append(Figure("run", "flatness: editing session, 10⁵ vs 10⁴ statements (ratio)",
                           edit_rates[-1] / edit_rates[0], "", (">=", FLAT), fmt="{:.2f}",
                           shown_target=f">= {FLAT:.2f} (flat)"))
    if not quick:
        # For reference: the same generator with the arm (pointing, touching, moving: IK
        # and collision checks), whose rate is set by the arm, not by the language.
        text = generate(1_000)
        path = work / "run_arm_1000.ptr"
        path.write_text(text, encoding="utf-8")
        n = statement_count(text)
        res = [_child(path, arm=True) for _ in range(3)]
        t = median(r["seconds"] for r in res)
        log(f"  ptr run with the arm, 1,000 lines, {n:,} statements: median {t:.3f} s "
            f"({n / t:,.0f} stmt/s, status {res[0]['status']})")
        figs.append(Figure("run", f"ptr run with arm, {n:,} statements (stmts/s)", n / t,
                           "stmt/s", None, shown_target="(reference: the arm's work)",
                           extra={"lines": 1_000, "statements": n, "runs": res}))
    return figs
