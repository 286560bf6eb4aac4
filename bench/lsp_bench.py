"""The language server (``ptr lsp``): start-up, and diagnostics latency after an edit.

Measured over a real connection: the server is started as a process
(``python -m pointing.runtime.lsp``) and driven by a small JSON-RPC client over its
stdin/stdout (the protocol's Content-Length framing).

* start-up: from starting the process to the answer to ``initialize`` (the server
  has imported pygls and the language and can take requests), and the CPU time of the
  whole process from start to exit (what the machine's other load changes least);
* latency: a 1,000-line script (bench/scripts.py) is opened; then edits are sent
  one at a time, each an incremental ``didChange``, and the time is from sending it
  to receiving the ``publishDiagnostics`` of that version.  The edits cycle through
  four kinds: a number changed in a line, a line inserted, a syntax error typed
  (``n:←`` with nothing after it) and that error taken out again (with the line
  inserted, so that the text is as it was).  The figure is
  the median over all edits; the 90th percentile and each kind's median are given
  beside it.
* in-process: the same analysis (parse with recovery, check, diagnostics) called
  directly, without the protocol, to show what the connection adds: of the whole text
  from scratch, and after a one-character edit through the document's incremental
  parser (as the server does), each in wall-clock and CPU time (the CPU time is what
  the machine's other load changes least).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from .common import Figure, child_env, clock, cpu, median, percentile
from .scripts import generate

LATENCY_TARGET = 0.050   # seconds, for a 1,000-line file


class _Client:
    """A blocking JSON-RPC client over a server's stdin/stdout."""

    def __init__(self, module: str = "pointing.runtime.lsp"):
        env = child_env()
        self.proc = subprocess.Popen([sys.executable, "-m", module],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, env=env,
                                     cwd=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        self.next_id = 0

    def cpu(self) -> float:
        """The server process's CPU time so far (s), from /proc (in clock ticks)."""
        with open(f"/proc/{self.proc.pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def send(self, method: str, params, request: bool = False) -> int | None:
        msg = {"jsonrpc": "2.0", "method": method, "params": params}
        rid = None
        if request:
            self.next_id += 1
            rid = msg["id"] = self.next_id
        body = json.dumps(msg).encode("utf-8")
        self.proc.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.proc.stdin.flush()
        return rid

    def read(self) -> dict:
        length = None
        while True:
            line = self.proc.stdout.readline()
            if not line:
                raise RuntimeError("the language server closed its output")
            line = line.strip()
            if not line:
                break
            if line.lower().startswith(b"content-length:"):
                length = int(line.split(b":")[1])
        return json.loads(self.proc.stdout.read(length))

    def wait_response(self, rid: int) -> dict:
        while True:
            msg = self.read()
            if msg.get("id") == rid and "method" not in msg:
                return msg

    def wait_diagnostics(self, uri: str, version: int) -> dict:
        while True:
            msg = self.read()
            if msg.get("method") == "textDocument/publishDiagnostics":
                p = msg["params"]
                if p["uri"] == uri and p.get("version") == version:
                    return p

    def initialize(self, root: Path) -> None:
        rid = self.send("initialize", {"processId": os.getpid(), "rootUri": root.as_uri(),
                                       "capabilities": {}}, request=True)
        self.wait_response(rid)
        self.send("initialized", {})

    def close(self) -> None:
        try:
            rid = self.send("shutdown", None, request=True)
            self.wait_response(rid)
            self.send("exit", None)
            self.proc.wait(timeout=10)
        except Exception:  # pragma: no cover
            self.proc.kill()
            self.proc.wait()


def _edits(lines: list[str]):
    """(kind, change) edits to apply in turn; each keeps the text a valid script except
    the syntax error, which the next edit takes out."""
    numbered = [i for i, t in enumerate(lines) if t.startswith("a:←") and t[3:4].isdigit()] or [0]
    k = 0
    while True:
        i = numbered[k % len(numbered)]
        k += 1
        yield "number changed", {"range": {"start": {"line": i, "character": 3},
                                           "end": {"line": i, "character": 4}},
                                 "text": str(k % 9 + 1)}
        yield "line inserted", {"range": {"start": {"line": i + 1, "character": 0},
                                          "end": {"line": i + 1, "character": 0}},
                                "text": "print 1\n"}
        yield "syntax error typed", {"range": {"start": {"line": i + 1, "character": 0},
                                               "end": {"line": i + 1, "character": 0}},
                                     "text": "n:←\n"}
        yield "syntax error taken out", {"range": {"start": {"line": i + 1, "character": 0},
                                                   "end": {"line": i + 3, "character": 0}},
                                         "text": ""}  # and the line inserted: as it was


def lsp(quick: bool, log) -> list[Figure]:
    import tempfile
    with tempfile.TemporaryDirectory(prefix="ptr-bench-") as d:
        return _lsp(quick, log, Path(d))


def _lsp(quick: bool, log, work: Path) -> list[Figure]:
    figs = []
    # -- start-up -------------------------------------------------------------------
    import resource
    starts, start_cpus = [], []
    for _ in range(3 if quick else 5):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = clock()
        c = _Client()
        c.initialize(work)
        starts.append(clock() - t)
        c.close()
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        start_cpus.append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
    log(f"  start-up to the initialize answer: {', '.join(f'{s:.3f}' for s in starts)} s "
        f"(CPU time of the whole server process: {', '.join(f'{s:.3f}' for s in start_cpus)} s)")
    figs.append(Figure("lsp", "ptr lsp start-up, to initialize (s)", median(starts), "s", None,
                       fmt="{:.3f}", shown_target="(figure)", extra={"times_s": starts}))
    figs.append(Figure("lsp", "ptr lsp start-up to exit, CPU time (s)", median(start_cpus), "s",
                       None, fmt="{:.3f}", shown_target="(figure)", extra={"cpu_s": start_cpus}))
    # -- latency after an edit ------------------------------------------------------------
    text = generate(1000)
    path = work / "script_1000.ptr"
    path.write_text(text, encoding="utf-8")
    uri = path.as_uri()
    c = _Client()
    try:
        c.initialize(work)
        t = clock()
        c.send("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "ptr",
                                                         "version": 1, "text": text}})
        first = c.wait_diagnostics(uri, 1)
        t_open = clock() - t
        if first["diagnostics"]:
            raise RuntimeError(f"the generated script has problems: {first['diagnostics'][:3]}")
        n_edits = 12 if quick else 48
        times: dict[str, list[float]] = {}
        edits = _edits(text.split("\n"))
        version = 1
        for _ in range(n_edits):
            kind, change = next(edits)
            version += 1
            t = clock()
            c.send("textDocument/didChange", {"textDocument": {"uri": uri, "version": version},
                                              "contentChanges": [change]})
            got = c.wait_diagnostics(uri, version)
            times.setdefault(kind, []).append(clock() - t)
            if (kind == "syntax error typed") != bool(got["diagnostics"]):
                raise RuntimeError(f"after '{kind}' the diagnostics were {got['diagnostics'][:2]}")
    finally:
        c.close()
    every = [x for v in times.values() for x in v]
    per_kind = ", ".join(f"{k} {median(v) * 1e3:.1f}" for k, v in times.items())
    log(f"  first diagnostics after opening: {t_open * 1e3:.1f} ms; after an edit: median "
        f"{median(every) * 1e3:.1f} ms, p90 {percentile(every, 90) * 1e3:.1f} ms ({per_kind} ms)")
    figs.append(Figure("lsp", "diagnostics after an edit, 1,000 lines (ms)", median(every) * 1e3,
                       "ms", ("<=", LATENCY_TARGET * 1e3), fmt="{:.1f}",
                       note=f"p90 {percentile(every, 90) * 1e3:.1f} ms; {per_kind} ms",
                       extra={"times_s": times, "open_s": t_open}))
    figs.append(Figure("lsp", "diagnostics after an edit, 1,000 lines, p90 (ms)",
                       percentile(every, 90) * 1e3, "ms", None, fmt="{:.1f}",
                       shown_target="(figure)"))
    # -- the same analysis in-process ---------------------------------------------------
    from pointing.lang import ide
    ide.diagnostics(ide.analyse(text, str(path)))
    from pointing.lang.recover import IncrementalParser
    inproc, cpus, inc, inc_cpus = [], [], [], []
    parser = IncrementalParser(str(path))
    ide.analyse(text, str(path), parser=parser)
    lines = text.split("\n")
    for k in range(5 if quick else 15):
        c, t = cpu(), clock()
        ide.diagnostics(ide.analyse(text, str(path)))
        inproc.append(clock() - t)
        cpus.append(cpu() - c)
        # an edit (a number changed) through the document's incremental parser
        i = next(j for j, x in enumerate(lines) if x.startswith("a:←") and x[3:4].isdigit())
        lines[i] = "a:←" + str(k % 9 + 1) + lines[i][4:]
        edited = "\n".join(lines)
        c, t = cpu(), clock()
        ide.diagnostics(ide.analyse(edited, str(path), parser=parser))
        inc.append(clock() - t)
        inc_cpus.append(cpu() - c)
    log(f"  in-process analysis of 1,000 lines: whole text median {median(inproc) * 1e3:.1f} ms "
        f"(CPU {median(cpus) * 1e3:.1f} ms); after an edit, incremental parse, median "
        f"{median(inc) * 1e3:.1f} ms (CPU {median(inc_cpus) * 1e3:.1f} ms)")
    figs.append(Figure("lsp", "analysis in-process, 1,000 lines, whole (ms)", median(inproc) * 1e3,
                       "ms", None, fmt="{:.1f}", shown_target="(figure)",
                       note=f"CPU time {median(cpus) * 1e3:.1f} ms",
                       extra={"times_s": inproc, "cpu_s": cpus}))
    figs.append(Figure("lsp", "analysis in-process after an edit, 1,000 lines (ms)",
                       median(inc) * 1e3, "ms", ("<=", LATENCY_TARGET * 1e3), fmt="{:.1f}",
                       note=f"CPU time {median(inc_cpus) * 1e3:.1f} ms",
                       extra={"times_s": inc, "cpu_s": inc_cpus}))
    figs.append(Figure("lsp", "analysis in-process after an edit, CPU time (ms)",
                       median(inc_cpus) * 1e3, "ms", ("<=", LATENCY_TARGET * 1e3), fmt="{:.1f}"))
    figs += _big_edits(quick, log, work)
    return figs


BIG_LINES = 10_000
BARE_RATIO = 5.0     # ptr lsp's CPU for a one-character edit, over the bare pygls server's


def _change(version: int, uri: str, line: int, c0: int, c1: int, text: str) -> dict:
    return {"textDocument": {"uri": uri, "version": version},
            "contentChanges": [{"range": {"start": {"line": line, "character": c0},
                                          "end": {"line": line if c1 >= 0 else line + 1,
                                                  "character": max(c1, 0)}},
                                "text": text}]}


def _edit_cpu(module: str, text: str, uri: str, work: Path, n_edits: int,
              lines_too: bool = False) -> tuple:
    """(CPU seconds of the server per one-character edit, the mean over ``n_edits``; wall
    seconds from sending an edit to its diagnostics, the median), for the server ``module``;
    with ``lines_too``, then the same two of ``n_edits`` edits that add or take away a line
    (a line ``a:←1`` inserted before another line, then taken away again, in turn)."""
    lines = text.split("\n")
    numbered = [i for i, t in enumerate(lines) if t.startswith("a:←") and t[3:4].isdigit()]
    c = _Client(module)
    try:
        c.initialize(work)
        c.send("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "ptr",
                                                         "version": 1, "text": text}})
        c.wait_diagnostics(uri, 1)
        walls = []
        for version in range(2, 6):        # a few edits first: what is made once is made
            c.send("textDocument/didChange", {"textDocument": {"uri": uri, "version": version},
                                              "contentChanges": [{"range": {
                                                  "start": {"line": 0, "character": 0},
                                                  "end": {"line": 0, "character": 0}},
                                                  "text": ""}]})
            c.wait_diagnostics(uri, version)
        before = c.cpu()
        for k in range(n_edits):           # a digit replaced, each time in another line
            i = numbered[(k * 37) % len(numbered)]
            version = 6 + k
            t = clock()
            c.send("textDocument/didChange", {"textDocument": {"uri": uri, "version": version},
                                              "contentChanges": [{"range": {
                                                  "start": {"line": i, "character": 3},
                                                  "end": {"line": i, "character": 4}},
                                                  "text": str(k % 9 + 1)}]})
            c.wait_diagnostics(uri, version)
            walls.append(clock() - t)
        spent = c.cpu() - before
        if not lines_too:
            return spent / n_edits, median(walls)
        line_walls = []
        before = c.cpu()
        version = 6 + n_edits
        for k in range(n_edits):           # a line added, then (the next edit) taken away
            i = numbered[(k // 2 * 37) % len(numbered)]
            version += 1
            t = clock()
            if k % 2 == 0:
                c.send("textDocument/didChange", _change(version, uri, i, 0, 0, "a:←1\n"))
            else:
                c.send("textDocument/didChange", _change(version, uri, i, 0, -1, ""))
            c.wait_diagnostics(uri, version)
            line_walls.append(clock() - t)
        line_spent = c.cpu() - before
    finally:
        c.close()
    return spent / n_edits, median(walls), line_spent / n_edits, median(line_walls)


def _big_edits(quick: bool, log, work: Path) -> list[Figure]:
    """A one-character edit in a 10,000-line script: ptr lsp's CPU beside a bare pygls
    server's (bench/lsp_bare.py), the same edits over the same connection."""
    text = generate(BIG_LINES)
    path = work / "script_10000.ptr"
    path.write_text(text, encoding="utf-8")
    uri = path.as_uri()
    n = 40 if quick else 100
    ours, ours_wall, ours_l, ours_l_wall = _edit_cpu("pointing.runtime.lsp", text, uri, work, n,
                                                     lines_too=True)
    bare, bare_wall, bare_l, bare_l_wall = _edit_cpu("bench.lsp_bare", text, uri, work, n,
                                                     lines_too=True)
    return (_beside_bare(log, "one-character edit", n, ours, ours_wall, bare, bare_wall) +
            _beside_bare(log, "a line added or taken away", n, ours_l, ours_l_wall, bare_l,
                         bare_l_wall))


def _beside_bare(log, what: str, n: int, ours: float, ours_wall: float, bare: float,
                 bare_wall: float) -> list[Figure]:
    """The figures of one kind of edit at 10,000 lines: ptr lsp's CPU, the bare server's, the
    ratio (CPU seconds an edit; wall seconds to the diagnostics, medians)."""
    log(f"  {what}, {BIG_LINES:,} lines: ptr lsp {ours * 1e3:.1f} ms of CPU an edit "
        f"(mean of {n}; {ours_wall * 1e3:.1f} ms to the diagnostics, median), the bare pygls "
        f"server {bare * 1e3:.1f} ms ({bare_wall * 1e3:.1f} ms)")
    return [
        Figure("lsp", f"{what}, {BIG_LINES:,} lines, ptr lsp CPU (ms)", ours * 1e3,
               "ms", ("<=", BARE_RATIO * bare * 1e3), fmt="{:.1f}",
               shown_target=f"<= {BARE_RATIO:.0f}x the bare pygls server's",
               note=f"to the diagnostics {ours_wall * 1e3:.1f} ms (median)",
               extra={"cpu_s": ours, "wall_s": ours_wall, "edits": n}),
        Figure("lsp", f"{what}, {BIG_LINES:,} lines, bare pygls server CPU (ms)",
               bare * 1e3, "ms", None, fmt="{:.1f}", shown_target="(peer, same run)",
               note=f"to the diagnostics {bare_wall * 1e3:.1f} ms (median)",
               extra={"cpu_s": bare, "wall_s": bare_wall, "edits": n}),
        Figure("lsp", f"{what}, {BIG_LINES:,} lines, ptr lsp / bare (ratio)",
               ours / bare if bare > 0 else float("inf"), "", ("<=", BARE_RATIO), fmt="{:.2f}"),
    ]
