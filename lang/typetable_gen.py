"""Regenerate lang/typetable.py from lang/values.py (a maintenance tool)."""
from __future__ import annotations

import pprint
import sys
from pathlib import Path

from . import ast as A
from .values import Scalar, Trans, ValueError_, Vector, binary, construct, unary

KINDS = ("scalar", "vector", "trans")


def tables():
    """The operator table computed by the values module, in typetable's form."""
    reps = {"scalar": Scalar(2.0), "vector": Vector(1.0, 2.0, 3.0),
            "trans": Trans.from_angles(10.0, 20.0, 30.0, 1.0, 2.0, 3.0)}

    def run(fn, *args):
        try:
            return ("ok", fn(*args).kind)
        except ValueError_ as e:
            return ("error", str(e))
    bin_t = {(op, ka, kb): run(binary, op, reps[ka], reps[kb])
             for op in A.BINARY_OPS for ka in KINDS for kb in KINDS}
    un_t = {(op, k): run(unary, op, reps[k]) for op in A.UNARY_OPS for k in KINDS}
    points = (Vector(0.0, 0.0, 0.0), Vector(0.0, 0.0, 1.0), Vector(1.0, 0.0, 0.0))
    con_t = {}
    for k2 in KINDS:
        for k1 in KINDS:
            for k0 in KINDS:
                args = [points[i] if k == "vector" else reps[k] for i, k in enumerate((k2, k1, k0))]
                con_t[k2, k1, k0] = run(construct, *args)
    return bin_t, un_t, con_t


HEAD = '''"""The operator table by types, for the checker: (op, kinds…) → ("ok", result kind) or
("error", message).

Written out so that ``ptr check`` need not load numpy.  It is what
:mod:`pointing.lang.values` computes: ``python -m pointing.lang.typetable_gen`` writes it
again, and tests/test_checker.py checks that the two agree.
"""
'''


def generate() -> str:
    b, u, c = tables()
    return (HEAD + "\nBINARY = " + pprint.pformat(b, width=100) + "\n\nUNARY = "
            + pprint.pformat(u, width=100) + "\n\nCONSTRUCT = " + pprint.pformat(c, width=100) + "\n")


if __name__ == "__main__":
    out = Path(__file__).with_name("typetable.py")
    out.write_text(generate(), encoding="utf-8")
    print(f"wrote {out}", file=sys.stderr)
