"""Frozen, slotted record classes, made cheaply: what the AST (and a few other values) are.

A record class is written as a frozen, slotted dataclass is, and behaves as one::

    @record
    class Name:
        parts: tuple[str, ...]
        pos: Pos = field(default=NOWHERE, compare=False, hash=False, repr=False)

* the fields are the class's annotations, in order; a field with a value in the class body
  has that default (a plain value or :func:`field`); a field without one may not follow one
  with a default;
* ``__init__(self, parts, pos=NOWHERE)``: positional or keyword, in field order;
* ``__eq__``: true only for an object of the very same class whose compared fields are equal
  (compared as tuples, as dataclasses compare them); ``__hash__``: the hash of the tuple of
  the hashed fields (those compared, unless ``hash=`` says otherwise);
* ``__repr__``: ``Name(parts=('A',))``, the fields with ``repr=True``;
* frozen: setting or deleting an attribute raises :class:`FrozenInstanceError` (an
  AttributeError); slotted: no ``__dict__``, each field a slot;
* ``__match_args__``, and ``__getstate__``/``__setstate__`` for ``copy`` and ``pickle``.

:func:`fields` gives a record's field names, :func:`replace` a copy with some fields
changed, :func:`is_record` says whether something is a record or a record class.

Why not :mod:`dataclasses`: importing it takes about 12 ms (it imports :mod:`inspect`), and
making each class about 0.5 ms (it compiles half a dozen methods a class); ``ptr check``
starts in a few tens of milliseconds, and the AST alone has 45 classes.  Here no source is
compiled: ``__init__`` is a small function of the class's number of fields with its
parameters renamed, the other methods are closures.
"""
from __future__ import annotations

from operator import attrgetter

__all__ = ["FrozenInstanceError", "field", "fields", "is_record", "record", "replace"]


class FrozenInstanceError(AttributeError):
    """An attempt to set or delete a field of a record."""


_MISSING = object()


class Field:
    """What :func:`field` returns: a field's default and how it takes part."""

    __slots__ = ("default", "compare", "hash", "repr")

    def __init__(self, default, compare: bool, hash: bool | None, repr: bool):
        self.default, self.compare, self.hash, self.repr = default, compare, hash, repr


def field(default=_MISSING, *, compare: bool = True, hash: bool | None = None,
          repr: bool = True) -> Field:
    """A field's default, and whether equality (``compare``), the hash (``hash``; None: as
    ``compare``) and repr (``repr``) take it into account, as :func:`dataclasses.field`."""
    return Field(default, compare, hash, repr)


def fields(obj) -> tuple[str, ...]:
    """The field names of a record or a record class, in order."""
    return obj.__record_fields__


def is_record(obj) -> bool:
    """Whether ``obj`` is a record class or an instance of one."""
    return hasattr(obj if isinstance(obj, type) else type(obj), "__record_fields__")


def replace(obj, /, **changes):
    """A copy of the record ``obj`` with the fields named in ``changes`` changed, as
    :func:`dataclasses.replace` (an unknown name is a TypeError)."""
    cls = obj.__class__
    new = _new(cls)
    if changes:
        for name, put in cls.__record_setters__:
            put(new, changes.pop(name) if name in changes else getattr(obj, name))
        if changes:
            raise TypeError(f"{cls.__qualname__}.__init__() got an unexpected keyword "
                            f"argument {next(iter(changes))!r}")
    else:
        for name, put in cls.__record_setters__:
            put(new, getattr(obj, name))
    return new


_new = object.__new__


# -- __init__ without compiling: one function per number of fields ---------------------------
# Each sets its arguments through the slots' setters (the member descriptors' __set__, as
# object.__setattr__ would, without going through the class's frozen __setattr__); the
# parameters are renamed to the fields' names (a code object's co_varnames) and the defaults
# set, so that the function is what ``def __init__(self, parts, pos=NOWHERE)`` would be.
def _init0():
    def __init__(self):
        pass
    return __init__


def _init1(s0):
    def __init__(self, a):
        s0(self, a)
    return __init__


def _init2(s0, s1):
    def __init__(self, a, b):
        s0(self, a)
        s1(self, b)
    return __init__


def _init3(s0, s1, s2):
    def __init__(self, a, b, c):
        s0(self, a)
        s1(self, b)
        s2(self, c)
    return __init__


def _init4(s0, s1, s2, s3):
    def __init__(self, a, b, c, d):
        s0(self, a)
        s1(self, b)
        s2(self, c)
        s3(self, d)
    return __init__


def _init5(s0, s1, s2, s3, s4):
    def __init__(self, a, b, c, d, e):
        s0(self, a)
        s1(self, b)
        s2(self, c)
        s3(self, d)
        s4(self, e)
    return __init__


def _init6(s0, s1, s2, s3, s4, s5):
    def __init__(self, a, b, c, d, e, f):
        s0(self, a)
        s1(self, b)
        s2(self, c)
        s3(self, d)
        s4(self, e)
        s5(self, f)
    return __init__


def _init7(s0, s1, s2, s3, s4, s5, s6):
    def __init__(self, a, b, c, d, e, f, g):
        s0(self, a)
        s1(self, b)
        s2(self, c)
        s3(self, d)
        s4(self, e)
        s5(self, f)
        s6(self, g)
    return __init__


def _init8(s0, s1, s2, s3, s4, s5, s6, s7):
    def __init__(self, a, b, c, d, e, f, g, h):
        s0(self, a)
        s1(self, b)
        s2(self, c)
        s3(self, d)
        s4(self, e)
        s5(self, f)
        s6(self, g)
        s7(self, h)
    return __init__


_INITS = (_init0, _init1, _init2, _init3, _init4, _init5, _init6, _init7, _init8)


def _make_init(cls, names: tuple, setters: tuple, defaults: tuple):
    init = _INITS[len(names)](*setters)
    code = init.__code__
    qualname = f"{cls.__qualname__}.__init__"
    if hasattr(code, "co_qualname"):     # Python 3.11
        init.__code__ = code.replace(co_varnames=("self",) + names, co_qualname=qualname)
    else:  # pragma: no cover - Python 3.10
        init.__code__ = code.replace(co_varnames=("self",) + names)
    init.__defaults__ = defaults or None
    init.__qualname__ = qualname
    init.__module__ = cls.__module__
    return init


# -- the other methods: closures over the class's getters ------------------------------------
def _key(names: tuple):
    """A function of a record giving the tuple of the named fields."""
    if not names:
        return lambda self: ()
    if len(names) == 1:
        get = attrgetter(names[0])
        return lambda self: (get(self),)
    return attrgetter(*names)


def _methods(cls, names: tuple, compared: tuple, hashed: tuple, shown: tuple):
    key = _key(compared)
    hkey = key if hashed == compared else _key(hashed)

    def __eq__(self, other):
        if other.__class__ is self.__class__:
            return key(self) == key(other)
        return NotImplemented

    def __hash__(self):
        return hash(hkey(self))

    def __repr__(self):
        return f"{self.__class__.__qualname__}(" + ", ".join(
            [f"{n}={getattr(self, n)!r}" for n in shown]) + ")"

    def __setattr__(self, name, value):
        raise FrozenInstanceError(f"cannot assign to field {name!r}")

    def __delattr__(self, name):
        raise FrozenInstanceError(f"cannot delete field {name!r}")

    get_all = _key(names)
    setters = cls.__record_setters__

    def __getstate__(self):
        return list(get_all(self))

    def __setstate__(self, state):
        for (_, put), value in zip(setters, state):
            put(self, value)

    return {"__eq__": __eq__, "__hash__": __hash__, "__repr__": __repr__,
            "__setattr__": __setattr__, "__delattr__": __delattr__,
            "__getstate__": __getstate__, "__setstate__": __setstate__}


def record(cls):
    """The class made a frozen, slotted record (see the module's text)."""
    ns = dict(cls.__dict__)
    names = tuple(ns.get("__annotations__", {}))
    if len(names) >= len(_INITS):  # pragma: no cover - no record is that wide
        raise TypeError(f"{cls.__qualname__}: a record has at most {len(_INITS) - 1} fields")
    defaults, compared, hashed, shown = [], [], [], []
    for n in names:
        spec = ns.pop(n, _MISSING)
        if not isinstance(spec, Field):
            spec = Field(spec, True, None, True)
        if spec.default is not _MISSING:
            defaults.append(spec.default)
        elif defaults:
            raise TypeError(f"non-default argument {n!r} follows default argument")
        if spec.compare:
            compared.append(n)
        if spec.compare if spec.hash is None else spec.hash:
            hashed.append(n)
        if spec.repr:
            shown.append(n)
    for gone in ("__dict__", "__weakref__"):
        ns.pop(gone, None)
    ns["__slots__"] = names
    ns["__qualname__"] = cls.__qualname__
    new = type(cls)(cls.__name__, cls.__bases__, ns)
    new.__record_fields__ = names
    new.__record_setters__ = tuple((n, new.__dict__[n].__set__) for n in names)
    new.__match_args__ = names
    new.__init__ = _make_init(new, names, tuple(s for _, s in new.__record_setters__),
                              tuple(defaults))
    for k, f in _methods(new, names, tuple(compared), tuple(hashed), tuple(shown)).items():
        if k not in ns:  # a method the class writes itself stays
            f.__qualname__ = f"{new.__qualname__}.{k}"
            setattr(new, k, f)
    return new
