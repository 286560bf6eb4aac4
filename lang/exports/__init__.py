"""Exports: the taught model in today's formats, as further backends beside the AL backend.

Modelled on sqlglot's dialects: one generator per target over one input, the
structure at a node flattened by :func:`.frames.collect` (which names every node
through the AL backend's naming walk), and the differences between the targets
in one table, the class attributes of each :class:`Dialect`:

==============  ========  ============  ==================  ====================  ==========
format          output    rotation      parent of an        parent of an object   names
                                        independent node
==============  ========  ============  ==================  ====================  ==========
``sdf``         XML text  rpy (rad)     the model's root,   the model's root      as in AL
                                        absolute location   link
``urdf``        XML text  rpy (rad)     its subpart parent  link ``world``        as in AL
``directives``  YAML text rpy (deg)     ``world``,          ``world``             ``MODEL::NAME``
                                        absolute location
``tf``          rosbag2   quaternion    its subpart parent  frame ``world``       as in AL
                folder
==============  ========  ============  ==================  ====================  ==========

Lengths are metres in every format.  The AL names (``[A-Z][A-Z0-9_]*``, never
WORLD, never one of AL's reserved words, unique) are valid as they are in all
four; what each format adds of its own (the root link ``WORLD``, the link
``world``, the joints ``NAME_joint``, the model instance's scope) is spelled so
that it can never equal an AL name.  :meth:`Dialect.check_names` checks every
name against the format's rule all the same.

``export_text(world, root, fmt, units)`` returns the text of a text format;
``export_file(world, root, fmt, path, units)`` writes any format (text through
:func:`pointing.lang.model_io.write_atomic`, the bag as a folder put in place
whole).  Bad input raises :class:`PtrRuntimeError` and writes nothing.
"""
from __future__ import annotations

import os
import re
from pathlib import Path

from ..ast import EXPORT_FORMATS
from ..errors import PtrRuntimeError
from ..tree import Node, World
from .frames import Frames, collect

__all__ = ["FORMATS", "DIALECTS", "Dialect", "export_text", "export_file", "dialect",
           "collect", "Frames"]

FORMATS = EXPORT_FORMATS


class Dialect:
    """One target format: its row of the table of differences and its generator."""

    name = ""
    description = ""
    text = True                 # a text file (else a folder: the tf bag)
    suffix = ""                 # the usual file name ending
    relative = False            # independent nodes written relative to their subpart parent
    name_rule = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
    lost = ""                   # what the format cannot say (the docs repeat it)

    def generate(self, frames: Frames) -> str:  # pragma: no cover - every dialect has one
        raise NotImplementedError

    def check_names(self, frames: Frames) -> None:
        rule = self.name_rule
        for name in frames.names:
            if not rule.fullmatch(name):  # the AL names never fail this; a guard, not a path
                raise PtrRuntimeError(f"{name} is not a valid {self.name} name")

    def frames(self, world: World, root: Node, units: str) -> Frames:
        f = collect(world, root, units, relative=self.relative, what=f"{self.name} export")
        self.check_names(f)
        return f


def dialect(fmt: str) -> Dialect:
    """The dialect called ``fmt`` (any case); an unknown format is a clear error."""
    d = DIALECTS.get(fmt.lower()) if isinstance(fmt, str) else None
    if d is None:
        raise PtrRuntimeError(f"there is no export format {fmt!r}",
                              hint="formats are: " + ", ".join(FORMATS))
    return d


def export_text(world: World, root: Node, fmt: str, units: str) -> str:
    """The structure at ``root`` as ``fmt`` text (sdf, urdf, directives)."""
    d = dialect(fmt)
    if not d.text:
        raise PtrRuntimeError(f"a {d.name} export is a {d.description}, a folder and not text, "
                              "so it cannot be printed",
                              hint=f"give it a folder name to write: export {d.name} cell_{d.name}")
    return d.generate(d.frames(world, root, units))


def export_file(world: World, root: Node, fmt: str, path: str | os.PathLike, units: str,
                **options) -> int:
    """Write the structure at ``root`` as ``fmt`` to ``path``.  Returns the number of frames.

    OSError (the folder is missing, not writable …) propagates with nothing written."""
    d = dialect(fmt)
    frames = d.frames(world, root, units)
    if d.text:
        from ..model_io import write_atomic
        write_atomic(path, d.generate(frames))
    else:
        d.write(frames, Path(path), **options)
    return len(frames)


def _dialects() -> dict[str, Dialect]:
    from .directives import Directives
    from .sdf import Sdf
    from .tf import Tf
    from .urdf import Urdf
    table = {d.name: d for d in (Sdf(), Urdf(), Directives(), Tf())}
    assert tuple(table) == FORMATS
    return table


DIALECTS = _dialects()
