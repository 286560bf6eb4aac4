"""The session's side of shapes (an extension; docs/language.md, "Shapes").

The math is :mod:`pointing.lang.shapefits`, the value :mod:`pointing.lang.shapes`; a shape is
data on a node (``Node.shape``, in the session's unit), changed through the world's undo log.
:class:`ShapeStatements` (a part of the session) runs ``shape …`` and ``hand tip``; the
functions here do ``fit sphere|cylinder|box``, ``set tip`` and ``set obstacles``, and tell the
arm of the taught shapes (:func:`sync_obstacles`): the arm learns them as collision geometry
through the manipulator interface, never by reading the tree.  Everything runs inside the session's transaction.
"""
from __future__ import annotations

import math

import numpy as np

from pointing.lang import ast as A
from pointing.lang import shapefits
from pointing.lang.errors import PtrRuntimeError
from pointing.lang.evidence import Evidence, ShapeParams, shape_stats
from pointing.lang.fits import FitError
from pointing.lang.shapes import Shape, ShapeError, box_counts
from pointing.lang.tree import SYSTEM
from pointing.lang.values import Trans


def _g(x: float) -> str:
    return f"{x:.4g}"


# -- shape / shape none / shape ---------------------------------------------------------------
def make_shape(kind: str, dims, inner: bool = False, size: str = "") -> Shape:
    """A checked shape, or a PtrRuntimeError for a person."""
    try:
        return Shape.make(kind, dims, inner, size)
    except ShapeError as e:
        raise PtrRuntimeError(str(e), hint=e.hint) from None


def give_shape(session, node, shape: Shape | None) -> None:
    """``shape …`` / ``shape none``: N:'s shape is now ``shape``."""
    if node.flags & SYSTEM:
        raise PtrRuntimeError(f"{node.pname} is one of the system's own nodes and takes no shape",
                              hint="give the shape to a part: new wall; shape box 1 40 30")
    session.world.set_shape(node, shape)
    session.dirty = True


def shape_text(session, node) -> str:
    """``shape`` alone: N:'s shape in the spelling that types it back in."""
    if node.shape is None:
        return "none"
    return node.shape.typeout()


def show_line(session, node) -> str | None:
    """What ``show`` says of a node's shape."""
    s = node.shape
    if s is None:
        return None
    what = {"box": "a box", "cylinder": "a cylinder", "sphere": "a sphere",
            "screw": "a machine screw"}[s.kind]
    if s.inner:
        what = "a hole (" + what[2:] + ")" if s.kind == "cylinder" else "a pocket (box)"
    return f"  shape {s.typeout()}  ({what}, {session.units}, in {node.pname}'s frame)"


# -- set tip -------------------------------------------------------------------------------------
def set_tip(session, radius: float, pos=None) -> None:
    """``set tip R``: the model's tip is a ball of radius R (session units)."""
    if not (math.isfinite(radius) and radius >= 0):
        raise PtrRuntimeError("set tip takes the tip ball's radius, a length ≥ 0", pos)
    session.tip_m = radius * session.metres
    session.dirty = True


# -- the fits ------------------------------------------------------------------------------------
def fit_shape(session, reg: str, kind: str, counts: list[int], inner: bool = False) -> None:
    """``s:fit sphere N``, ``s:fit cylinder N [inner]``, ``s:fit box I J K L M [N]``: pop the
    points, push the shape's frame carrying the shape (in its evidence)."""
    n = sum(counts)
    what = f"fit {kind}"
    if kind != "box" and len(counts) != 1:
        raise PtrRuntimeError(f"{what} takes one count, the number of points")
    if kind == "box":
        try:
            box_counts(counts)
        except ShapeError as e:
            raise PtrRuntimeError(f"{what} {' '.join(map(str, counts))}: {e}") from None
    elif n < shapefits.MINIMUM[kind]:
        raise PtrRuntimeError(f"{what} needs at least {shapefits.MINIMUM[kind]} points, got {n}")
    from pointing.runtime.accuracy import _input_ev, fit_points
    vals = fit_points(session, reg, n, what)
    ref = session.world.abs_loc(session.cursor("R"))
    m = session.metres
    tip = session.tip_m / m
    try:
        g = shapefits.fit_shape(kind, np.array([v.v for v in vals]), Rref=ref.R,
                                counts=counts if kind == "box" else None, inner=inner, tip=tip,
                                Rref_origin=ref.p)
    except FitError as e:
        raise PtrRuntimeError(f"{what} {' '.join(map(str, counts))}: {e}") from None
    stats = shape_stats(g, m)
    params = (kind, tuple(counts), "zx", tuple(float(x) for x in ref.R.ravel()),
              ShapeParams(bool(inner), session.tip_m, tuple(float(x) for x in ref.p * m)))
    ev = Evidence("fit", tuple(_input_ev(session, v) for v in vals), params, stats=stats,
                  shape=g.shape.scaled(m))
    for _ in range(n):
        session.pop(reg)
    session.push(reg, Trans(g.R, g.p, ev=ev))
    session.last_fit = g
    session.out(report(session, what, g, counts))


def report(session, what: str, g, counts) -> str:
    """A shape fit's typeout: the shape, its form error, the predicted error of every
    dimension and of the location (session units)."""
    u = session.units
    n = sum(counts)
    head = f"{what} {' '.join(map(str, counts))}: {g.shape.typeout(digits=6)}"
    tip = session.tip_m / session.metres
    if tip:
        head += f" (the tip's ball of radius {_g(tip)} compensated)"
    name = {"sphere": "sphericity", "cylinder": "cylindricity", "box": "flatness"}[g.kind]
    if g.dof <= 0:
        return f"{head}; {n} points, the minimum: no redundancy (no form error, no predicted error)"
    if g.kind == "box":
        form = ", ".join(f"{f} {_g(x)}" for f, x in g.face_form)
        text = f"{head}; form error ({name}) {form} {u}; residuals rms {_g(g.rms)}"
    else:
        text = f"{head}; form error ({name}) {_g(g.form)} {u}, residuals rms {_g(g.rms)}"
    if g.dims_err is not None:
        names = {"sphere": ("R",), "cylinder": ("R", "L"), "box": ("X", "Y", "Z")}[g.kind]
        dims = ", ".join(f"{a} {_g(e)}" for a, e in zip(names, g.dims_err))
        where = "centre" if g.kind != "cylinder" else "origin"
        text += f"; predicted error (1σ): {dims}, {where} {_g(g.origin_err)} {u}"
        if g.axes_err_deg is not None:
            text += f", axes {_g(g.axes_err_deg)}°"
    return text


def after_store(session, node, ev) -> None:
    """A store of a shape fit's value gives the node the shape."""
    shape = getattr(ev, "shape", None)
    if shape is None or node.flags & SYSTEM:
        return
    session.world.set_shape(node, shape.scaled(1.0 / session.metres))


# -- obstacles -----------------------------------------------------------------------------------
def taught_obstacles(session, skip=(), moved=None) -> list[tuple]:
    """The taught shapes under WORLD that are obstacles, SI: (name, kind, sizes, pose 4x4) for
    every live node with a shape that is not ``inner``, not a system node and not carried by
    the arm.  ``replay`` says what the model does not know yet: the nodes in ``skip`` are in
    the hand (not obstacles), and ``moved`` maps a node's id to the move (a Trans, session
    units, world axes) that an earlier carry of the step has given it."""
    w = session.world
    m = session.metres
    out = []
    arm = session.node_arm
    for node, _ in w.walk(w.root):
        s = node.shape
        if s is None or s.inner or node.flags & SYSTEM:
            continue
        if w.is_ancestor(arm, node) or node.id in skip:
            continue
        kind, dims, dz = s.primitive(m)
        here = w.abs_loc(node)
        if moved and node.id in moved:
            here = moved[node.id] * here
        X = here.scaled(m).matrix()
        if dz:
            X = X @ np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, dz * m], [0, 0, 0, 1.0]])
        out.append((node.pname, kind, tuple(float(x) * m for x in dims), X))
    return out


def sync_obstacles(session, skip=(), moved=None) -> None:
    """Tell the arm what computer-made motions, the pointer and ``hand`` actions are checked
    against (before each of them; ``skip`` and ``moved``: see :func:`taught_obstacles`)."""
    if not session.has_arm:
        return
    mode = session.obstacles or session.arm.default_obstacles
    shapes = taught_obstacles(session, skip, moved) if mode != "scene" else []
    session.arm_call(lambda: session.arm.set_obstacles(mode, shapes))


def set_obstacles(session, mode: str, pos=None) -> None:
    if mode not in A.OBSTACLES:
        raise PtrRuntimeError(f"set obstacles takes scene, taught or both, not {mode}", pos)
    session.obstacles = mode


class ShapeStatements:
    """shape and hand tip (a part of the session, runtime/session.py)."""

    def _x_HandTip(self, st: A.HandTip) -> None:
        """``hand tip R`` (extension: shapes): the simulated person's pointer has a ball."""
        if self.has_arm and not self.arm.simulated_operator:
            raise PtrRuntimeError(f"hand tip: {self.arm.name} is a live robot; its pointer is "
                                  "what it is", hint="tell the model its ball: set tip R")
        r = self.atom(st.radius)
        self.arm_call(lambda: self.arm.set_ball(r * self.metres))
        self.hand_tip_m = r * self.metres

    def _x_Shape(self, st: A.Shape) -> None:
        """``shape …`` (extension: shapes): N:'s shape, typed out, removed or given."""
        node = self.cursor("N")
        if st.kind is None:
            self.out(shape_text(self, node))
            return
        if st.kind == "none":
            give_shape(self, node, None)
            return
        dims = [self.atom(a) for a in st.dims]
        give_shape(self, node, make_shape(st.kind, dims, st.inner is not None,
                                                st.size or ""))


