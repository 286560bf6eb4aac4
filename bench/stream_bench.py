"""``ptr check`` of long files: peak memory against the number of lines, and throughput.

``ptr check`` streams (lang/stream.py): it reads, parses and checks a run of statements at a
time, so its memory should not grow with the file.  Each check runs in a child process
(``ptr check FILE``, its output to /dev/null) and its peak resident set is the child's
``VmHWM`` (/proc/self/status) as it exits.  The same is measured for the
whole-text check that ``ptr check`` was before it streamed (read the file, ``check_text``,
render every problem), for reference.  Throughput is the streamed check against the
whole-text one in this process, alternated, on the same text.

Two texts: the benchmark's realistic script (bench/scripts.py, no problems) and a hostile
one in which every line is a problem (``+`` with A: empty, and ``hand touch bracket`` that
no ``free`` carries out: a warning each, all waiting to the end of the file).
"""
from __future__ import annotations

import io
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from .common import Figure, child_env, clock, cpu, median

RSS_RATIO_TARGET = 1.2     # peak RSS at the larger size over the smaller
THROUGHPUT_TARGET = 0.9    # streamed check's statements per second over the whole-text check's

WHOLE = """\
import sys
from pathlib import Path
from pointing.lang.tools import read_script
from pointing.lang.checker import check_text
name, text = read_script(sys.argv[1])
for p in check_text(text, name, base_dir=Path(name).parent):
    print(p.render())
"""


def hostile(lines: int) -> str:
    """Every line a problem: an error (+ needs two values) or a warning (an action never
    carried out)."""
    return "+\nhand touch bracket\n" * (lines // 2) + ("+\n" if lines % 2 else "")


# The child's own peak: VmHWM of /proc/self/status, read as it exits.  (Its ru_maxrss would
# not do: Linux starts a child's at the RSS of the parent it was forked from.)
HWM = """\
import atexit, os, runpy, sys
def _hwm():
    try:
        with open("/proc/self/status") as f:
            kb = next(int(line.split()[1]) for line in f if line.startswith("VmHWM:"))
    except (OSError, StopIteration):  # not Linux: the process's own high-water mark
        import resource
        kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        kb //= 1024 if sys.platform == "darwin" else 1
    with open(os.environ["PTR_BENCH_HWM"], "w") as f:
        f.write(str(kb))
atexit.register(_hwm)
args = sys.argv[1:]
if args[0] == "-c":
    sys.argv = ["<whole>"] + args[2:]
    exec(compile(args[1], "<whole>", "exec"), {"__name__": "__main__"})
else:
    sys.argv = ["ptr"] + args
    runpy.run_module("pointing.runtime.cli", run_name="__main__")
"""


def peak_rss(args: list[str], cwd: Path) -> tuple[float, float, float]:
    """(peak RSS in MiB, CPU seconds, wall seconds) of a child that runs ``ptr ARGS`` (or
    ``-c CODE ARGS``)."""
    hwm = cwd / "hwm.txt"
    env = child_env(PTR_BENCH_HWM=str(hwm))
    t = clock()
    p = subprocess.Popen([sys.executable, "-c", HWM, *args], cwd=cwd, env=env,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, ru = os.wait4(p.pid, 0)
    wall = clock() - t
    err = p.stderr.read().decode("utf-8", "replace")
    p.stderr.close()
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode not in (0, 1) or not hwm.exists():
        raise RuntimeError(f"{' '.join(args)} exited {p.returncode}: {err[-2000:]}")
    kb = int(hwm.read_text())
    hwm.unlink()
    return kb / 1024, ru.ru_utime + ru.ru_stime, wall


def stream(quick: bool, log) -> list[Figure]:
    with tempfile.TemporaryDirectory(prefix="ptr-bench-stream-") as d:
        return _stream(quick, log, Path(d))


def _stream(quick: bool, log, work: Path) -> list[Figure]:
    from .scripts import generate
    small, large = (10_000, 100_000) if quick else (100_000, 1_000_000)
    figs: list[Figure] = []
    for kind, make in (("script", generate), ("every line a problem", hostile)):
        rss = {}
        for n in (small, large):
            path = work / f"{kind.split()[0]}_{n}.ptr"
            path.write_text(make(n), encoding="utf-8")
            mib, c, w = peak_rss(["check", path.name], work)
            rss[n] = mib
            log(f"  ptr check, {kind}, {n:,} lines ({path.stat().st_size / 2**20:.1f} MiB): "
                f"peak RSS {mib:.1f} MiB, CPU {c:.1f} s, wall {w:.1f} s")
            figs.append(Figure("stream", f"ptr check {kind}, {n:,} lines: peak RSS (MiB)", mib,
                               "MiB", None, fmt="{:.1f}", extra={"cpu_s": c, "wall_s": w,
                                                                   "bytes": path.stat().st_size}))
            if kind == "script":    # the whole-text check, for reference
                whole, c, w = peak_rss(["-c", WHOLE, path.name], work)
                log(f"    whole-text check (before streaming): peak RSS {whole:.1f} MiB, "
                    f"CPU {c:.1f} s, wall {w:.1f} s")
                figs.append(Figure("stream", f"whole-text check, {n:,} lines: peak RSS (MiB)",
                                   whole, "MiB", None, fmt="{:.1f}", shown_target="(reference)",
                                   extra={"cpu_s": c, "wall_s": w}))
            path.unlink()
        ratio = rss[large] / rss[small]
        per_line = (rss[large] - rss[small]) * 2**20 / (large - small)
        figs.append(Figure("stream", f"ptr check {kind}: peak RSS {large:,} / {small:,} lines",
                           ratio, "", ("<=", RSS_RATIO_TARGET), fmt="{:.2f}"))
        figs.append(Figure("stream", f"ptr check {kind}: growth (bytes per line)", per_line,
                           "B", None, fmt="{:.1f}", shown_target="~0 (whole text: ~500)"))
    figs += _throughput(quick, log, work)
    return figs


def _throughput(quick: bool, log, work: Path) -> list[Figure]:
    from pointing.lang.checker import check_text
    from pointing.lang.stream import check_stream
    from pointing.lang.tools import stream_script

    from .scripts import generate, statement_count
    lines = 10_000 if quick else 100_000
    repeats = 3 if quick else 5
    text = generate(lines)
    path = work / "throughput.ptr"
    path.write_text(text, encoding="utf-8")
    n = statement_count(text)

    def whole():
        out = io.StringIO()
        for p in check_text(path.read_text(encoding="utf-8"), str(path)):
            print(p.render(), file=out)

    def streamed():
        name, pieces = stream_script(str(path))
        check_stream(pieces, name, out=io.StringIO())

    times = {"whole": [], "stream": []}
    cpus = {"whole": [], "stream": []}
    for i in range(repeats + 1):            # the first round is the warm-up
        for word, fn in (("whole", whole), ("stream", streamed)):
            c, t = cpu(), clock()
            fn()
            dt, dc = clock() - t, cpu() - c
            if i:
                times[word].append(dt)
                cpus[word].append(dc)
    figs = []
    for word in ("whole", "stream"):
        log(f"  {word} check {lines:,} lines, {n:,} statements: median {median(times[word]):.2f} s "
            f"wall, {median(cpus[word]):.2f} s CPU ({n / median(cpus[word]):,.0f} stmt/s CPU)")
    ratio = median(cpus["whole"]) / median(cpus["stream"])
    figs.append(Figure("stream", f"streamed check, {lines:,} lines (stmts/s, CPU)",
                       n / median(cpus["stream"]), "stmt/s", None,
                       extra={"times_s": times["stream"], "cpu_times_s": cpus["stream"]}))
    figs.append(Figure("stream", f"whole-text check, {lines:,} lines (stmts/s, CPU)",
                       n / median(cpus["whole"]), "stmt/s", None, shown_target="(reference)",
                       extra={"times_s": times["whole"], "cpu_times_s": cpus["whole"]}))
    figs.append(Figure("stream", "streamed / whole-text throughput (CPU)", ratio, "",
                       (">=", THROUGHPUT_TARGET), fmt="{:.2f}"))
    return figs
