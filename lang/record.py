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
compiled: ``__init__``, ``__eq__``, ``__hash__`` and ``__repr__`` are small functions
written here for each number of fields, with their parameters or attributes (and the
names in repr's text) renamed to the class's fields; the other methods are shared.
"""
from __future__ import annotations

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


# -- __eq__ and __hash__: the dataclass's own code, one function per number of fields -------
# written for fields named _f0, _f1 …, renamed to the class's fields (a code object's
# co_names): the same bytecode as the methods dataclasses compiles for the class.
def _eq0(self, other):
    if other.__class__ is self.__class__:
        return () == ()
    return NotImplemented


def _eq1(self, other):
    if other.__class__ is self.__class__:
        return (self._f0,) == (other._f0,)
    return NotImplemented


def _eq2(self, other):
    if other.__class__ is self.__class__:
        return (self._f0, self._f1) == (other._f0, other._f1)
    return NotImplemented


def _eq3(self, other):
    if other.__class__ is self.__class__:
        return (self._f0, self._f1, self._f2) == (other._f0, other._f1, other._f2)
    return NotImplemented


def _eq4(self, other):
    if other.__class__ is self.__class__:
        return (self._f0, self._f1, self._f2, self._f3) == \
            (other._f0, other._f1, other._f2, other._f3)
    return NotImplemented


def _eq5(self, other):
    if other.__class__ is self.__class__:
        return (self._f0, self._f1, self._f2, self._f3, self._f4) == \
            (other._f0, other._f1, other._f2, other._f3, other._f4)
    return NotImplemented


def _eq6(self, other):
    if other.__class__ is self.__class__:
        return (self._f0, self._f1, self._f2, self._f3, self._f4, self._f5) == \
            (other._f0, other._f1, other._f2, other._f3, other._f4, other._f5)
    return NotImplemented


def _eq7(self, other):
    if other.__class__ is self.__class__:
        return (self._f0, self._f1, self._f2, self._f3, self._f4, self._f5, self._f6) == \
            (other._f0, other._f1, other._f2, other._f3, other._f4, other._f5, other._f6)
    return NotImplemented


def _eq8(self, other):
    if other.__class__ is self.__class__:
        return (self._f0, self._f1, self._f2, self._f3, self._f4, self._f5, self._f6,
                self._f7) == (other._f0, other._f1, other._f2, other._f3, other._f4,
                              other._f5, other._f6, other._f7)
    return NotImplemented


def _hash0(self):
    return hash(())


def _hash1(self):
    return hash((self._f0,))


def _hash2(self):
    return hash((self._f0, self._f1))


def _hash3(self):
    return hash((self._f0, self._f1, self._f2))


def _hash4(self):
    return hash((self._f0, self._f1, self._f2, self._f3))


def _hash5(self):
    return hash((self._f0, self._f1, self._f2, self._f3, self._f4))


def _hash6(self):
    return hash((self._f0, self._f1, self._f2, self._f3, self._f4, self._f5))


def _hash7(self):
    return hash((self._f0, self._f1, self._f2, self._f3, self._f4, self._f5, self._f6))


def _hash8(self):
    return hash((self._f0, self._f1, self._f2, self._f3, self._f4, self._f5, self._f6,
                 self._f7))


def _repr0(self):
    return f"{self.__class__.__qualname__}()"


def _repr1(self):
    return f"{self.__class__.__qualname__}(_f0={self._f0!r})"


def _repr2(self):
    return f"{self.__class__.__qualname__}(_f0={self._f0!r}, _f1={self._f1!r})"


def _repr3(self):
    return f"{self.__class__.__qualname__}(_f0={self._f0!r}, _f1={self._f1!r}, _f2={self._f2!r})"


def _repr4(self):
    return (f"{self.__class__.__qualname__}(_f0={self._f0!r}, _f1={self._f1!r}, "
            f"_f2={self._f2!r}, _f3={self._f3!r})")


def _repr5(self):
    return (f"{self.__class__.__qualname__}(_f0={self._f0!r}, _f1={self._f1!r}, "
            f"_f2={self._f2!r}, _f3={self._f3!r}, _f4={self._f4!r})")


def _repr6(self):
    return (f"{self.__class__.__qualname__}(_f0={self._f0!r}, _f1={self._f1!r}, "
            f"_f2={self._f2!r}, _f3={self._f3!r}, _f4={self._f4!r}, _f5={self._f5!r})")


def _repr7(self):
    return (f"{self.__class__.__qualname__}(_f0={self._f0!r}, _f1={self._f1!r}, "
            f"_f2={self._f2!r}, _f3={self._f3!r}, _f4={self._f4!r}, _f5={self._f5!r}, "
            f"_f6={self._f6!r})")


def _repr8(self):
    return (f"{self.__class__.__qualname__}(_f0={self._f0!r}, _f1={self._f1!r}, "
            f"_f2={self._f2!r}, _f3={self._f3!r}, _f4={self._f4!r}, _f5={self._f5!r}, "
            f"_f6={self._f6!r}, _f7={self._f7!r})")


_EQS = (_eq0, _eq1, _eq2, _eq3, _eq4, _eq5, _eq6, _eq7, _eq8)
_HASHES = (_hash0, _hash1, _hash2, _hash3, _hash4, _hash5, _hash6, _hash7, _hash8)
_REPRS = (_repr0, _repr1, _repr2, _repr3, _repr4, _repr5, _repr6, _repr7, _repr8)
_function = type(_eq0)


def _label(const, names: tuple):
    """A constant of a repr template: each piece of its text ends with at most one ``_fI=``."""
    if type(const) is str and const.endswith("=") and "_f" in const:
        head, _, i = const[:-1].rpartition("_f")
        return f"{head}{names[int(i)]}="
    return const


_CODES: dict = {}    # (template, field names) → its code, renamed (classes share many)


def _renamed(template, names: tuple):
    """``template`` (written for ``_f0 _f1 …``) reading the fields ``names`` instead (and,
    in its text, ``_f0=`` … written as ``name=``)."""
    code = _CODES.get((template, names))
    if code is None:
        to = {f"_f{i}": n for i, n in enumerate(names)}
        code = template.__code__
        code = _CODES[template, names] = code.replace(
            co_names=tuple(to.get(n, n) for n in code.co_names),
            co_consts=tuple(_label(c, names) for c in code.co_consts))
    return _function(code, template.__globals__, template.__name__)


# -- what every record shares -----------------------------------------------------------
def __setattr__(self, name, value):
    raise FrozenInstanceError(f"cannot assign to field {name!r}")


def __delattr__(self, name):
    raise FrozenInstanceError(f"cannot delete field {name!r}")


def __getstate__(self):
    return [getattr(self, n) for n in self.__record_fields__]


def __setstate__(self, state):
    for (_, put), value in zip(self.__record_setters__, state):
        put(self, value)


_SHARED = {"__setattr__": __setattr__, "__delattr__": __delattr__,
           "__getstate__": __getstate__, "__setstate__": __setstate__}
del __setattr__, __delattr__, __getstate__, __setstate__


def record(cls):
    """The class made a frozen, slotted record (see the module's text).  A method the class
    writes itself stays (as dataclasses leaves it)."""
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
    qualname = cls.__qualname__
    if ns.get("__hash__", 0) is None and "__eq__" in ns:
        del ns["__hash__"]       # set to None by the class's own __eq__: not the class's hash
    for k, template, which in (("__eq__", _EQS, compared), ("__hash__", _HASHES, hashed),
                               ("__repr__", _REPRS, shown)):
        if k not in ns:
            f = ns[k] = _renamed(template[len(which)], tuple(which))
            f.__qualname__ = f"{qualname}.{k}"
    for k, f in _SHARED.items():
        ns.setdefault(k, f)
    ns.setdefault("__match_args__", names)
    ns["__record_fields__"] = names
    ns["__slots__"] = names
    ns["__qualname__"] = qualname
    new = type(cls)(cls.__name__, cls.__bases__, ns)
    setters = new.__record_setters__ = tuple((n, new.__dict__[n].__set__) for n in names)
    if "__init__" not in ns:
        new.__init__ = _make_init(new, names, tuple(s for _, s in setters), tuple(defaults))
    return new
