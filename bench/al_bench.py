"""AL compilation of big trees: seconds, and the growth exponent (log time against log n)."""
from __future__ import annotations

import inspect
import math

from .common import Figure, clock, cpu, median
from .trees import build

EXPONENT_MAX = 1.15   # "linear": the fitted exponent is about 1
PER_NODE_TARGET = 10e-6   # s a node (10⁵ nodes in a second)


def _compile():
    from pointing.lang.al import compile_al

    params = inspect.signature(compile_al).parameters
    if "units" in params:
        return lambda world: compile_al(world, world.root, units="inches")
    return lambda world: compile_al(world, world.root)  # pragma: no cover - an older signature


def fit_exponent(ns, ts) -> float:
    """Least-squares slope of log t against log n."""
    xs = [math.log(n) for n in ns]
    ys = [math.log(t) for t in ts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx


def al(quick: bool, log) -> list[Figure]:
    from pointing.lang.tree import initial_world

    compile_world = _compile()
    plan = ((300, 5), (1_000, 5), (3_000, 3)) if quick else ((1_000, 7), (10_000, 5), (100_000, 3))
    ns, ts, figs = [], [], []
    for n, repeats in plan:
        world = initial_world()
        build(world, n)
        out = compile_world(world)
        times, cpus = [], []
        for _ in range(repeats):
            c, t = cpu(), clock()
            compile_world(world)
            times.append(clock() - t)
            cpus.append(cpu() - c)
        t = median(times)
        ns.append(n)
        ts.append(t)
        log(f"  AL of {n:,} nodes: median {t:.3f} s ({t / n * 1e6:.1f} µs a node; "
            f"{len(out):,} characters, {out.count(chr(10)):,} lines; CPU time {median(cpus):.3f} s)")
        figs.append(Figure("al", f"AL compile, {n:,} nodes (µs/node)", t / n * 1e6, "µs",
                           ("<=", PER_NODE_TARGET * 1e6), fmt="{:.1f}",
                           shown_target=f"<= {PER_NODE_TARGET * 1e6:.0f} ({t:.3f} s)",
                           extra={"nodes": n, "times_s": times, "cpu_times_s": cpus,
                                  "chars": len(out)}))
        del world, out
    k = fit_exponent(ns, ts)
    figs.append(Figure("al", f"AL growth exponent, {ns[0]:,}..{ns[-1]:,} nodes", k, "",
                       ("<=", EXPONENT_MAX), fmt="{:.2f}", shown_target=f"≈ 1 (<= {EXPONENT_MAX})"))
    return figs
