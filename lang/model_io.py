"""The saved-model format: a versioned JSON file holding one structure of the tree.

Layout (version 2; version 1 is the same without ``evidence`` and ``calibration``)::

    {
      "format": "pointing-model",
      "version": 1,
      "units": "inches",                    # the length unit of every "p"
      "nodes": [                            # pre-order; the first is the root
        {"name": "BRACKET", "dad": null, "how": "independent",
         "R": [r11, r12, r13, r21, r22, r23, r31, r32, r33],
         "p": [20.0, 40.0, 0.0],
         "t": "T 0 0 0 20 40 0"},           # informative only: ignored when read
        {"name": "BORE", "dad": 0, "how": "rigid", "R": [...], "p": [...],
         "evidence": {...}},                # optional: where its location came from
        ...
      ],
      "calibration": {...}                  # optional: the pointer's calibration
    }

Evidence and the calibration are in SI units (metres, radians), whatever ``units`` says;
their form is :mod:`pointing.lang.evidence`'s JSON.  Version 1 files are still read.

``dad`` is the index of an earlier node.  The root's XF is its absolute
location (it is loaded as an independent subpart of WORLD); every other XF is
as in the tree (relative to DAD unless independent).  Floats are written with
Python's shortest round-trip repr, so nothing is lost.  The list is flat so a
deep tree needs no deep nesting.

When the structure saved is WORLD itself, the root is named WORLD and its sons
are the model's top-level parts.  The system's own nodes (FIDUCIAL, ARM,
POINTER) and everything under them are not saved.

Writing is atomic: the text goes to a temporary file in the same folder, is
flushed to disk, then renamed over the target.  Reading checks everything
(format, version, types, links, finite numbers, rotations) and raises
:class:`ModelFileError` with the place in the file; nothing is changed on
failure, since reading builds a fresh :class:`World`.
"""
from __future__ import annotations

import json
import math
import os
import re
import tempfile
from pathlib import Path

import numpy as np

from . import evidence as E
from .tree import HOW_BY_NAME, HOW_NAMES, INDEPENDENT, SYSTEM, Node, World
from .values import Trans

FORMAT = "pointing-model"
VERSION = 2
READS = (1, 2)
MAX_BYTES = 512 * 1024 * 1024
NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
UNIT_METRES = {"inches": 0.0254, "cm": 0.01, "mm": 0.001, "m": 1.0}


class ModelFileError(Exception):
    """A saved-model file that cannot be read; ``where`` says where in it."""

    def __init__(self, path: str, message: str, line: int = 0, col: int = 0):
        self.path, self.line, self.col = path, line, col
        where = f"{path}:{line}:{col}" if line else path
        super().__init__(f"{where}: {message}")
        self.message = message


def dumps(world: World, root: Node, units: str, calibration=None) -> tuple[str, list[str]]:
    """The file's text, and the names of system subtrees that were left out."""
    nodes = []
    skipped = []
    index: dict[int, int] = {}
    for node, _depth in world.walk(root):
        if node is not root:
            if node.dad.id not in index:  # inside a subtree left out
                continue
            if node.flags & SYSTEM:
                parts = [n.pname for n, _ in world.walk(node) if not n.flags & SYSTEM]
                if parts:
                    skipped.append(f"{node.pname} (holding {', '.join(parts[:5])})")
                continue
        if node is root:
            xf = world.abs_loc(node)
            how, dad = "independent", None
        else:
            xf, how, dad = node.xf, HOW_NAMES[node.how], index[node.dad.id]
        index[node.id] = len(nodes)
        entry = {"name": node.pname, "dad": dad, "how": how,
                 "R": [float(x) for x in xf.R.ravel()],
                 "p": [float(x) for x in xf.p],
                 "t": xf.typeout(digits=6)}
        if isinstance(node.evidence, E.NodeEvidence):
            entry["evidence"] = E.node_to_json(node.evidence)
        nodes.append(entry)
    doc = {"format": FORMAT, "version": VERSION, "units": units, "nodes": nodes}
    # one node per line: readable, diffable, and still one JSON document
    lines = ",\n    ".join(json.dumps(n, allow_nan=False, ensure_ascii=False) for n in nodes)
    head = json.dumps({k: doc[k] for k in ("format", "version", "units")})[:-1]
    tail = ""
    if isinstance(calibration, E.Calibration):
        tail = ',\n"calibration": ' + json.dumps(E.calibration_to_json(calibration), allow_nan=False)
    return f'{head}, "nodes": [\n    {lines}\n]{tail}}}\n', skipped


def save(world: World, root: Node, path: str | os.PathLike, units: str,
         calibration=None) -> list[str]:
    """Write the structure at ``root`` atomically (with the pointer's ``calibration``, if
    given).  Returns skipped system subtrees."""
    text, skipped = dumps(world, root, units, calibration)
    write_atomic(path, text)
    return skipped


def write_atomic(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` so that ``path`` holds either its old content or all of the new."""
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _rotation(path: str, i: int, R) -> np.ndarray:
    M = np.array(R, dtype=float).reshape(3, 3)
    if not np.allclose(M @ M.T, np.eye(3), atol=1e-6) or np.linalg.det(M) < 0:
        raise ModelFileError(path, f"nodes[{i}].R is not a rotation matrix")
    return M


def loads(text: str, path: str = "<model>") -> tuple[World, Node, str]:
    """Read a model: (a fresh World holding it, the structure's root there, its units)."""
    try:
        doc = json.loads(text, parse_constant=_no_constants)
    except json.JSONDecodeError as e:
        raise ModelFileError(path, f"not valid JSON: {e.msg}", e.lineno, e.colno) from None
    except RecursionError:
        raise ModelFileError(path, "nested too deeply to be a saved model") from None
    except ValueError as e:
        raise ModelFileError(path, str(e)) from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise ModelFileError(path, f'not a saved model (no "format": "{FORMAT}")')
    version = doc.get("version")
    if version not in READS or isinstance(version, bool):
        raise ModelFileError(path, f"saved-model version {version!r} is not one this program reads "
                                   f"(it reads versions {', '.join(map(str, READS))})")
    units = doc.get("units")
    if units not in UNIT_METRES:
        raise ModelFileError(path, f"units {units!r} is not one of {', '.join(UNIT_METRES)}")
    nodes = doc.get("nodes")
    if not isinstance(nodes, list) or not nodes:
        raise ModelFileError(path, '"nodes" must be a non-empty list')
    world = World()
    made: list[Node] = []
    root: Node | None = None
    for i, n in enumerate(nodes):
        if not isinstance(n, dict):
            raise ModelFileError(path, f"nodes[{i}] is not an object")
        name = n.get("name")
        if not isinstance(name, str) or not NAME_RE.match(name) or len(name) > 200:
            raise ModelFileError(path, f"nodes[{i}].name {name!r} is not a valid name")
        how = n.get("how")
        if how not in HOW_BY_NAME:
            raise ModelFileError(path, f"nodes[{i}].how {how!r} is not rigid, nonrigid or independent")
        R, p = n.get("R"), n.get("p")
        if not (isinstance(R, list) and len(R) == 9 and all(_num(x) for x in R)):
            raise ModelFileError(path, f"nodes[{i}].R must be a list of 9 finite numbers")
        if not (isinstance(p, list) and len(p) == 3 and all(_num(x) for x in p)):
            raise ModelFileError(path, f"nodes[{i}].p must be a list of 3 finite numbers")
        xf = Trans(_rotation(path, i, R), p)
        dad = n.get("dad")
        if i == 0:
            if dad is not None:
                raise ModelFileError(path, "nodes[0] is the root: its dad must be null")
            if name.upper() == "WORLD":
                root = world.root
            else:
                root = world.add(name, world.root, INDEPENDENT, xf)
            made.append(root)
            continue
        if not (isinstance(dad, int) and not isinstance(dad, bool) and 0 <= dad < i):
            raise ModelFileError(path, f"nodes[{i}].dad must be the index of an earlier node, got {dad!r}")
        made.append(world.add(name, made[dad], HOW_BY_NAME[how], xf))
    for i, n in enumerate(nodes):
        if "evidence" in n:
            if version < 2:
                raise ModelFileError(path, f"nodes[{i}].evidence is not part of version {version}")
            try:
                made[i].evidence = E.node_from_json(n["evidence"])
            except (E.EvidenceError, TypeError, ValueError) as e:
                raise ModelFileError(path, f"nodes[{i}].evidence: {e}") from None
    world.calibration = None
    if doc.get("calibration") is not None:
        try:
            world.calibration = E.calibration_from_json(doc["calibration"])
        except (E.EvidenceError, TypeError, ValueError) as e:
            raise ModelFileError(path, f"calibration: {e}") from None
    assert root is not None
    return world, root, units


def convert_units(world: World, from_units: str, to_units: str) -> None:
    """Rescale every length of a freshly read world (not logged: no transaction is open)."""
    f = UNIT_METRES[from_units] / UNIT_METRES[to_units]
    if f != 1.0:
        for n, _ in world.walk(world.root):
            n.xf = n.xf.scaled(f)


def _num(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _no_constants(name):
    raise ValueError(f"{name} is not a number a saved model may hold")


def load(path: str | os.PathLike) -> tuple[World, Node, str]:
    p = Path(path)
    try:
        if p.is_dir():
            raise ModelFileError(str(path), "is a folder, not a saved model")
        size = p.stat().st_size
        if size > MAX_BYTES:
            raise ModelFileError(str(path), f"is {size} bytes: too large for a saved model")
        raw = p.read_bytes()
    except FileNotFoundError:
        raise ModelFileError(str(path), "no such file") from None
    except PermissionError:
        raise ModelFileError(str(path), "permission denied") from None
    except OSError as e:
        raise ModelFileError(str(path), e.strerror or str(e)) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ModelFileError(str(path), f"is not UTF-8 text (byte {e.start})") from None
    return loads(text, str(path))
