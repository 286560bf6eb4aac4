"""Big world trees, built fast through ``World.add`` (no interpreter).

The shape is the same at every size, so only the breadth grows: WORLD holds assemblies
``ASMi`` (nonrigid), each with 9 parts ``PARTj`` (rigid or nonrigid, every name unique), each
part with up to 10 features: three whose names repeat in every part (``BORE``, ``HANDLE``,
``GRASP``, as in the memo) and seven unique ones (``Fj_k``), all rigid.  So about 100 nodes
per assembly, depth 3 below WORLD, and as many BOREs as parts.  Every XF is a different random
trans (seeded), as when every frame was taught by pointing, so nothing that caches by
rotation (the AL backend does) gets a free ride.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from pointing.lang.tree import NONRIGID, RIGID, World
from pointing.lang.values import Trans

REPEATED = ("BORE", "HANDLE", "GRASP")


@dataclass
class Built:
    parts: list = field(default_factory=list)     # (part name, assembly name)
    leaves: list = field(default_factory=list)    # (unique feature name, part name)
    nodes: int = 0


def _transes(seed: int, n: int, span: float) -> list[Trans]:
    """n random transes: uniform random rotations, displacements in a box of ``span``."""
    import numpy as np

    g = np.random.default_rng(seed)
    q = g.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    w, x, y, z = q.T
    R = np.empty((n, 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - z * w)
    R[:, 0, 2] = 2 * (x * z + y * w)
    R[:, 1, 0] = 2 * (x * y + z * w)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - x * w)
    R[:, 2, 0] = 2 * (x * z - y * w)
    R[:, 2, 1] = 2 * (y * z + x * w)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    p = g.uniform(-span, span, size=(n, 3))
    p[:, 2] = np.abs(p[:, 2])
    p = np.round(p, 4)
    return [Trans(R[i], p[i]) for i in range(n)]


def build(world: World, n: int, seed: int = 1) -> Built:
    """Add ``n`` nodes under ``world.root``; returns the names the benchmarks touch."""
    big, mid, small = (_transes(seed + i, n // f + 1, span)
                       for i, (f, span) in enumerate(((100, 40.0), (11, 6.0), (1, 2.0))))
    out = Built()
    add = world.add
    count = 0
    i = 0
    while count < n:
        asm = add(f"ASM{i}", world.root, NONRIGID, big[i])
        count += 1
        for j in range(9):
            if count >= n:
                break
            pi = len(out.parts)
            part = add(f"PART{pi}", asm, RIGID if j % 2 else NONRIGID, mid[pi])
            count += 1
            out.parts.append((part.pname, asm.pname))
            for k in range(10):
                if count >= n:
                    break
                name = REPEATED[k] if k < 3 else f"F{pi}_{k}"
                add(name, part, RIGID, small[count])
                count += 1
                if k >= 3:
                    out.leaves.append((name, part.pname))
        i += 1
    out.nodes = count
    return out
