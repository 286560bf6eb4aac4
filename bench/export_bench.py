"""Exports of big trees, per format (sdf, urdf, directives, tf): seconds, growth exponent,
and how closely the rotation forms the formats use rebuild the rotations."""
from __future__ import annotations

import os
import shutil
import tempfile

from .al_bench import fit_exponent
from .common import Figure, clock, cpu, median
from .trees import build

EXPONENT_MAX = 1.15   # "linear": the fitted exponent is about 1
SECONDS_MAX = 1.0     # "at most about a second per format at 10⁵ nodes" (CPU time: on a
                      # shared machine the wall clock mostly measures the others' load)
ROUND_TRIP_MAX = 1e-12


def _round_trip(n: int, log) -> list[Figure]:
    """Largest matrix-entry error of R → numbers → R for rpy and quaternions, over uniform
    random rotations and rotations at and next to gimbal lock (pitch ±90°)."""
    import numpy as np

    from pointing.lang.exports.frames import quaternion_matrix, quaternions, rpy, rpy_matrix
    from pointing.lang.values import rot_x, rot_y, rot_z

    g = np.random.default_rng(5)
    q = g.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    uniform = np.array([quaternion_matrix(*row) for row in q.tolist()])
    near = np.array([rot_z(g.uniform(-180, 180)) @ rot_y(s * (90.0 - e)) @ rot_x(g.uniform(-180, 180))
                     for s, e in zip(g.choice([-1.0, 1.0], n), g.choice([0.0, 1e-12, 1e-9, 1e-6, 1e-3], n))])
    figs = []
    for label, R in (("uniform", uniform), ("at/near gimbal lock", near)):
        a = rpy(R)
        e_rpy = max(float(np.abs(rpy_matrix(*row) - M).max()) for row, M in zip(a.tolist(), R))
        qs = quaternions(R)
        e_q = max(float(np.abs(quaternion_matrix(*row) - M).max()) for row, M in zip(qs.tolist(), R))
        log(f"  rotations {label} ({n:,}): rpy rebuilds to {e_rpy:.1e}, quaternions to {e_q:.1e}")
        figs.append(Figure("exports", f"rpy round trip, {label} (max entry error)", e_rpy, "",
                           ("<=", ROUND_TRIP_MAX), fmt="{:.1e}"))
        figs.append(Figure("exports", f"quaternion round trip, {label} (max entry error)", e_q, "",
                           ("<=", ROUND_TRIP_MAX), fmt="{:.1e}"))
    return figs


def exports_bench(quick: bool, log) -> list[Figure]:
    from pointing.lang import exports
    from pointing.lang.tree import initial_world

    plan = ((300, 5), (1_000, 5), (3_000, 3)) if quick else ((1_000, 7), (10_000, 5), (100_000, 3))
    folder = tempfile.mkdtemp(prefix="ptr-bench-exports-")
    figs: list[Figure] = []
    try:
        times: dict[str, list[float]] = {f: [] for f in exports.FORMATS}
        for n, repeats in plan:
            world = initial_world()
            build(world, n)
            for fmt in exports.FORMATS:
                walls, cpus, size = [], [], 0
                for k in range(repeats):
                    path = os.path.join(folder, f"{fmt}-{n}-{k}")
                    c, t = cpu(), clock()
                    exports.export_file(world, world.root, fmt, path, "inches")
                    walls.append(clock() - t)
                    cpus.append(cpu() - c)
                    size = _size(path)
                    _remove(path)
                wall, cpu_s = median(walls), median(cpus)
                times[fmt].append(cpu_s)
                log(f"  {fmt} of {n:,} nodes: median {wall:.3f} s ({wall / n * 1e6:.1f} µs a node; "
                    f"CPU time {cpu_s:.3f} s; {size:,} bytes)")
                last = n == plan[-1][0] and not quick
                extra = {"nodes": n, "times_s": walls, "cpu_times_s": cpus, "bytes": size}
                figs.append(Figure("exports", f"{fmt} export, {n:,} nodes (s)", wall, "s", None,
                                   fmt="{:.3f}", shown_target=f"({wall / n * 1e6:.0f} µs/node)",
                                   extra=extra))
                if last:
                    figs.append(Figure("exports", f"{fmt} export, {n:,} nodes, CPU time (s)", cpu_s,
                                       "s", ("<=", SECONDS_MAX), fmt="{:.3f}",
                                       shown_target=f"<= about {SECONDS_MAX:g} s", extra=extra))
            del world
        ns = [n for n, _ in plan]
        for fmt in exports.FORMATS:
            k = fit_exponent(ns, times[fmt])
            figs.append(Figure("exports", f"{fmt} growth exponent (CPU time), {ns[0]:,}..{ns[-1]:,} nodes",
                               k, "", ("<=", EXPONENT_MAX), fmt="{:.2f}",
                               shown_target=f"≈ 1 (<= {EXPONENT_MAX})"))
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    figs += _round_trip(2_000 if quick else 20_000, log)
    return figs


def _size(path: str) -> int:
    if os.path.isdir(path):
        return sum(os.path.getsize(os.path.join(path, f)) for f in os.listdir(path))
    return os.path.getsize(path)


def _remove(path: str) -> None:
    if os.path.isdir(path):
        shutil.rmtree(path)
    else:
        os.unlink(path)

