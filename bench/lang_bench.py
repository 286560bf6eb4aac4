"""``ptr check`` and ``ptr fmt``: statements per second in-process, and start-up of the commands."""
from __future__ import annotations

import io
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

from .common import Figure, child_env, clock, cpu, median
from .scripts import generate, statement_count

THROUGHPUT_TARGET = 20_000      # statements per second
CHECK_STARTUP_TARGET = 0.3      # seconds
RUN_STARTUP_TARGET = 1.5        # seconds
RATIO_TARGET = 4.0              # ptr check of one line over python -c pass


def throughput(quick: bool, log) -> list[Figure]:
    with tempfile.TemporaryDirectory(prefix="ptr-bench-") as d:
        return _throughput(quick, log, Path(d))


def _throughput(quick: bool, log, work: Path) -> list[Figure]:
    from pointing.lang.tools import cmd_check, cmd_fmt

    sizes = (1_000, 2_000) if quick else (1_000, 10_000)
    repeats = 3 if quick else 5
    figs = []
    for lines in sizes:
        text = generate(lines)
        path = work / f"script_{lines}.ptr"
        path.write_text(text, encoding="utf-8")
        n = statement_count(text)
        for word, fn in (("check", cmd_check), ("fmt", cmd_fmt)):
            times, cpus, status, problems = [], [], None, ""
            for i in range(repeats + 1):      # the first call is the warm-up
                out, err = io.StringIO(), io.StringIO()
                c, t = cpu(), clock()
                status = fn([str(path)], stdout=out, stderr=err)
                dt, c = clock() - t, cpu() - c
                if i:
                    times.append(dt)
                    cpus.append(c)
                problems = out.getvalue() if word == "check" else err.getvalue()
            if status != 0:
                raise RuntimeError(f"ptr {word} of the generated {lines}-line script failed "
                                   f"(status {status}):\n{problems[:2000]}")
            t_med = median(times)
            log(f"  {word} {lines} lines, {n} statements: median {t_med * 1e3:.1f} ms "
                f"({n / t_med:,.0f} stmt/s; CPU time {median(cpus) * 1e3:.1f} ms, "
                f"{n / median(cpus):,.0f} stmt/s)")
            figs.append(Figure("lang", f"{word}, {lines:,} lines (stmts/s)", n / t_med, "stmt/s",
                               (">=", THROUGHPUT_TARGET),
                               extra={"lines": lines, "statements": n, "times_s": times,
                                      "cpu_times_s": cpus}))
    return figs


def _cmd_times(args: list[str], runs: int, cwd: Path, warmup: int = 1,
               cpus: list | None = None) -> list[float]:
    """Wall times of ``runs`` runs of a child Python (after ``warmup`` runs not counted); the
    children's CPU times (user and system, from getrusage) are appended to ``cpus``."""
    env = child_env()
    out = []
    for i in range(warmup + runs):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = clock()
        p = subprocess.run([sys.executable, *args], cwd=cwd, env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
        dt = clock() - t
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        if p.returncode != 0:
            raise RuntimeError(f"{' '.join(args)} exited {p.returncode}: {p.stderr[-2000:]}")
        if i >= warmup:
            out.append(dt)
            if cpus is not None:
                cpus.append(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)
    return out


def startup(quick: bool, log) -> list[Figure]:
    with tempfile.TemporaryDirectory(prefix="ptr-bench-") as d:
        return _startup(quick, log, Path(d))


def _startup(quick: bool, log, work: Path) -> list[Figure]:
    one = work / "one_line.ptr"
    one.write_text("print 1\n", encoding="utf-8")
    runs = 3 if quick else 7
    figs = []
    cpu_of = {}
    for word in ("check", "fmt"):
        cs: list = []
        ts = _cmd_times(["-m", "pointing.runtime.cli", word, one.name], runs, work, cpus=cs)
        cpu_of[word] = cs
        log(f"  ptr {word} start-up: {', '.join(f'{t:.3f}' for t in ts)} s "
            f"(CPU time {', '.join(f'{c:.3f}' for c in cs)} s)")
        figs.append(Figure("startup", f"ptr {word} one line, start-up (s)", median(ts), "s",
                           ("<", CHECK_STARTUP_TARGET), fmt="{:.3f}",
                           extra={"times_s": ts, "cpu_times_s": cs}))
    # For comparison: the bare interpreter.
    cs = []
    ts = _cmd_times(["-c", "pass"], runs, work, cpus=cs)
    log(f"  python -c pass: {', '.join(f'{t:.3f}' for t in ts)} s "
        f"(CPU time {', '.join(f'{c:.3f}' for c in cs)} s)")
    figs.append(Figure("startup", "python -c pass, start-up (s)", median(ts), "s", None,
                       fmt="{:.3f}", shown_target="(reference)",
                       extra={"times_s": ts, "cpu_times_s": cs}))
    check = figs[0].value
    figs.append(Figure("startup", "ptr check one line / python -c pass (ratio)", check / median(ts),
                       "", ("<=", RATIO_TARGET), fmt="{:.1f}",
                       shown_target=f"<= {RATIO_TARGET:.0f} (the same run)"))
    # The same runs by the children's CPU time: what the commands cost, whatever else the
    # machine is doing (on a quiet machine the two agree); information beside the figure above.
    if median(cs) > 0:
        figs.append(Figure("startup", "  the same, by CPU time (ratio)",
                           median(cpu_of["check"]) / median(cs), "", None, fmt="{:.1f}",
                           shown_target="(CPU time of the same runs)"))
    runs = 3 if quick else 5
    ts = _cmd_times(["-m", "pointing.runtime.cli", "run", one.name], runs, work)
    log(f"  ptr run start-up: {', '.join(f'{t:.3f}' for t in ts)} s")
    figs.append(Figure("startup", "ptr run 'print 1' with arm, start-up (s)", median(ts), "s",
                       ("<", RUN_STARTUP_TARGET), fmt="{:.3f}", extra={"times_s": ts}))
    return figs
