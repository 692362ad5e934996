r"""Compile-time objects for the numba kernels, and the closed-loop contract of the compiled integrator.

A leaf module (numpy and numba only), below ``geometry``: every layer that holds kernels uses it.

**Kernels.** ``kernel`` is the decorator of every per-state kernel: ``numba.njit`` with ``KERNEL_OPTIONS`` (on-disk
cache, IEEE arithmetic — no fastmath —, numpy's error model, so 1/0 = inf and a singular law yields non-finite values
instead of raising).

**Compile-time objects.** A manifold, an error map, a reading of a law, a closed loop … is a ``KernelObject``: a named
Python singleton whose numba type (``KernelObjectType``: ``<kind>[<name>]``) carries its methods. A kernel that takes
one as an argument is compiled for that object alone and calls its methods statically::

    LISSAJOUS = kernel_object("manifold", "lissajous", h=lissajous_h_k, Dh=lissajous_Dh_k, ...,
                              tangent_projector=bind(level_set_tangent_projector, SELF))
    @kernel
    def f(man, q, out):
        man.tangent_projector(q, out)      # resolved while typing f for LISSAJOUS: no runtime dispatch

A method is a kernel, or ``bind(kernel, *constants)``: the kernel called with the constants first — other kernel
objects, numbers, or ``SELF`` (the object itself, for generic methods such as the level-set formulas that call the
object's own ``Dh``). A method the object does not have is a typing error, and so is passing anything that is not a
kernel object where one is expected. Such a type is named by strings only, so numba's on-disk cache keys on it and a
kernel specialised for an object loads from the cache in the next process (``tests/test_kernel_cache.py``); a
function passed as an argument or captured in a closure would put its address into the key and recompile every time.
The type's key also holds a digest of the bindings (kernel qualnames, constants), so re-binding an object under the
same name is a new type, never a stale cache entry.

**The closed-loop contract.** A closed loop (``closed_loop``) is a kernel object of kind ``closed_loop`` with the
methods the integrator (``pipeline.sim``) calls, all on 1-D float64 arrays, ``p`` one record of the loop's parameter
dtype (``ClosedLoop.params``: named fields, no codes):

    field(t, x, p, dx, u)   -> None            ẋ into dx (length dim; dx must not alias x), the control u into u (3)
    project(x, p)           -> None            in place: the nearest state on the state manifold
    drift(x, p)             -> float           distance of x from the state manifold (max constraint violation)
    error(t, x, p)          -> float           the tracking error at t
    monitors(t, x, p)       -> (float, float)  optional: (gain, β), a law's gain and the distance from where its error
                                               map is not differentiable, recorded by basin batches; (nan, nan) if
                                               the loop defines none (``has_monitors`` False)

A singular law writes non-finite u; the integrator turns that into the status ``breakdown``.
"""
from __future__ import annotations

import hashlib
import inspect
from collections import namedtuple
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numba import types
from numba.core.imputils import lower_constant, lower_getattr_generic
from numba.core.typing.templates import AttributeTemplate, infer_getattr
from numba.extending import NativeValue, models, register_model, typeof_impl, unbox



# ------------------------------------------------------------------------------ the cache, one writer at a time --
def _lock_cache_index() -> None:
    """Make numba's on-disk cache safe for concurrent processes (the two branches of ``make reproduce``, pytest-xdist
    workers, a Hydra joblib multirun, the ``kernels`` stage's processes), which share this checkout's cache folder.

    numba's ``IndexDataCacheFile.save`` reads a function's index (key → data file), takes the first free file number,
    writes the index, then the data file — with no lock (numba issues #4807 and #10128, open). Two processes that
    compile two specialisations of one function (the integrator for two closed loops) at once both take number 1:
    the index ends up pointing one key at the other key's machine code, and the next process that loads it runs the
    wrong code (a segmentation fault: CI, sweep@lissajous_basin beside simulate-so3 in a cold cache). Here a save holds
    an exclusive ``flock`` on ``<index>.lock`` from reading the index to writing it, and writes the data file before
    the index names it; a load holds a shared one, so it never reads an index entry whose data is being replaced
    (after a source change numba starts numbering again from 1 over stale files). Both of numba's writes stay atomic
    (temporary name, then rename). Where ``fcntl`` does not exist (Windows) the cache is left as numba has it.
    ``tests/test_kernels_cache_lock.py`` runs the race."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not on POSIX
        return
    import contextlib
    import itertools
    import os

    from numba.core import caching

    cls = caching.IndexDataCacheFile
    if getattr(cls, "_agat_locked", False):
        return
    numba_load = cls.load

    @contextlib.contextmanager
    def locked(self, mode):
        os.makedirs(self._cache_path, exist_ok=True)
        with open(self._index_path + ".lock", "ab") as fh:
            fcntl.flock(fh, mode)
            try:
                yield
            finally:
                fcntl.flock(fh, fcntl.LOCK_UN)

    def save(self, key, data):
        with locked(self, fcntl.LOCK_EX):
            overloads = self._load_index()
            name = overloads.get(key)
            if name is None:
                taken = set(overloads.values())
                name = next(n for n in map(self._data_name, itertools.count(1)) if n not in taken)
            self._save_data(name, data)
            if overloads.get(key) != name:
                overloads[key] = name
                self._save_index(overloads)

    def load(self, key):
        with locked(self, fcntl.LOCK_SH):
            return numba_load(self, key)

    cls.save, cls.load, cls._agat_locked = save, load, True


_lock_cache_index()


def _cache_by_package_path() -> None:
    """File numba's on-disk cache of this package's kernels under their folder's place in the package
    (``pipeline.sim``, ``pipeline.control`` …) instead of numba's ``<folder>_<sha1 of the folder's absolute path>``,
    so that two copies of the same sources at different paths can share one cache directory (the end-to-end test's
    copy of the checkout loads the kernels ``make test`` compiled, instead of compiling them again). Safe because the
    directory is already one per state of the kernel sources (``pipeline._numba_cache_dir``) and numba's index of each
    function keeps a hash of its source file's content: a copy with other sources never loads this one's code.
    Functions outside the package are filed as numba files them."""
    import os

    from numba.core import caching

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # the folder that holds the package
    package = os.path.join(root, __name__.split(".")[0])

    class PackageCacheLocator(caching.UserProvidedCacheLocator):
        @classmethod
        def from_function(cls, py_func, py_file):
            if not os.path.abspath(py_file).startswith(package + os.sep):
                return None
            return super().from_function(py_func, py_file)

        @classmethod
        def get_suitable_cache_subpath(cls, py_file):
            return os.path.relpath(os.path.dirname(os.path.abspath(py_file)), root).replace(os.sep, ".")

    classes = caching.CacheImpl._locator_classes
    if not any(c.__name__ == PackageCacheLocator.__name__ for c in classes):
        classes.insert(0, PackageCacheLocator)


_cache_by_package_path()

KERNEL_OPTIONS = dict(cache=True, error_model="numpy")
"""numba.njit options of every per-state kernel (no fastmath; numpy error model: 1/0 = inf, never an exception)."""

kernel = numba.njit(**KERNEL_OPTIONS)
"""Decorator for a per-state kernel."""

inline_kernel = numba.njit(inline="always", **KERNEL_OPTIONS)
"""Decorator for a kernel that is inlined into its callers (numba IR level): a helper of a larger kernel that would
otherwise be compiled and linked on its own (every compiled function links and emits its callees' code again)."""


# ----------------------------------------------------------------------------------------- kernel objects --
class _Self:
    def __repr__(self) -> str:
        return "SELF"


SELF = _Self()
"""In ``bind``: stands for the kernel object the method belongs to."""


@dataclass(frozen=True)
class Bound:
    """A method: ``fn`` called with ``consts`` before the call's own arguments (``bind``)."""

    fn: Any
    consts: tuple = ()

    def describe(self) -> str:
        fn = f"{getattr(self.fn, '__module__', '?')}.{getattr(self.fn, '__qualname__', repr(self.fn))}"
        return fn + "".join(f",{c!r}" for c in self.consts)


def bind(fn, *consts) -> Bound:
    """The method ``fn(*consts, *args)``: ``consts`` are kernel objects, numbers or ``SELF`` (at most 3)."""
    if len(consts) > 3:
        raise ValueError("bind: at most 3 constants")
    for c in consts:
        if not (c is SELF or isinstance(c, (KernelObject, int, float))):
            raise TypeError(f"bind: constant {c!r} is not a kernel object, a number or SELF")
    return Bound(fn, tuple(consts))


class KernelObjectType(types.Opaque):
    """The numba type of one kernel object: ``<kind>[<name>]``, its key (kind, name, digest of the bindings)."""

    def __init__(self, kind: str, object_name: str, digest: str):
        self.kind = kind
        self.object_name = object_name
        self.digest = digest
        super().__init__(name=f"{kind}[{object_name}]")

    @property
    def key(self):
        return self.kind, self.object_name, self.digest


register_model(KernelObjectType)(models.OpaqueModel)

_OBJECTS: dict[tuple[str, str], "KernelObject"] = {}


def _lookup(kind: str, name: str) -> "KernelObject":
    return _OBJECTS[(kind, name)]


class KernelObject:
    """A named compile-time object (module docstring). ``kind``/``name`` identify it; ``methods`` maps a method name to
    its ``Bound`` kernel. Pickles (and compares) by (kind, name)."""

    def __init__(self, kind: str, name: str, methods: dict[str, Bound], **attrs):
        self.kind = kind
        self.name = name
        self.methods = dict(methods)
        for key, value in attrs.items():
            setattr(self, key, value)
        text = ";".join(f"{m}={b.describe()}" for m, b in sorted(self.methods.items()))
        self.numba_type = KernelObjectType(kind, name, hashlib.sha1(text.encode()).hexdigest()[:16])

    def has(self, method: str) -> bool:
        return method in self.methods

    def __reduce__(self):
        return _lookup, (self.kind, self.name)

    def __repr__(self) -> str:
        return f"{self.kind}[{self.name}]"


@typeof_impl.register(KernelObject)
def _typeof_kernel_object(val, c):
    return val.numba_type


@unbox(KernelObjectType)
def _unbox_kernel_object(typ, obj, c):
    return NativeValue(c.context.get_dummy_value())


@lower_constant(KernelObjectType)
def _constant_kernel_object(context, builder, ty, pyval):
    return context.get_dummy_value()


def _arity(bound: Bound) -> int:
    """The number of call arguments of a method: the kernel's parameters minus its bound constants."""
    fn = getattr(bound.fn, "py_func", bound.fn)
    params = inspect.signature(fn).parameters.values()
    if any(q.kind in (q.VAR_POSITIONAL, q.VAR_KEYWORD) for q in params):
        raise TypeError(f"{bound.describe()}: a method's kernel takes no *args or **kwargs")
    return len(params) - len(bound.consts)


def _method_dispatcher(obj: "KernelObject", method: str):
    """The kernel a method call compiles to: the bound kernel itself, or — with constants — a small kernel that calls
    it with them first (SELF → the object), inlined into its caller (numba IR), so a binding adds no function of its
    own to compile and link. Built once per (object, method); not cached on disk (a closure over a kernel has no
    stable cache key, and an inlined wrapper lives in its caller's cached code anyway)."""
    key = (obj.kind, obj.name, method)
    if key in _DISPATCHERS:
        return _DISPATCHERS[key]
    bound = obj.methods[method]
    if not bound.consts:
        disp = bound.fn
    else:
        nargs = _arity(bound)
        params = ", ".join(f"a{i}" for i in range(nargs))
        consts = ", ".join(f"c{i}" for i in range(len(bound.consts)))
        call = ", ".join(x for x in (consts, params) if x)
        env = {"fn": bound.fn, **{f"c{i}": (obj if c is SELF else c) for i, c in enumerate(bound.consts)}}
        name = f"{obj.kind}_{obj.name}_{method}".replace("/", "_").replace("-", "_").replace("[", "_").replace("]", "_")
        exec(f"def {name}({params}):\n    return fn({call})\n", env)  # noqa: S102
        disp = numba.njit(inline="always", error_model="numpy")(env[name])
    _DISPATCHERS[key] = disp
    return disp


_DISPATCHERS: dict[tuple[str, str, str], Any] = {}


@infer_getattr
class _KernelObjectAttributes(AttributeTemplate):
    """``obj.method`` in a kernel: the method's kernel as a numba Dispatcher type, so the call is an ordinary, static
    call of a compiled function; an unknown method is a typing error ("Unknown attribute")."""

    key = KernelObjectType

    def generic_resolve(self, typ, attr):
        obj = _OBJECTS.get((typ.kind, typ.object_name))
        if obj is None or attr not in obj.methods:
            return None
        return types.Dispatcher(_method_dispatcher(obj, attr))


@lower_getattr_generic(KernelObjectType)
def _lower_kernel_object_attribute(context, builder, typ, value, attr):
    return context.get_dummy_value()


def kernel_object(kind: str, name: str, attrs: dict | None = None, **methods) -> KernelObject:
    """Register the kernel object ``kind``/``name`` with ``methods`` (each a kernel or a ``bind(...)``); ``attrs`` are
    plain Python attributes for the Python side (shapes, dtypes, flags). Registering a (kind, name) twice with other
    bindings is refused (an object is registered once, at import of its module)."""
    bound = {m: (f if isinstance(f, Bound) else Bound(f)) for m, f in methods.items()}
    for b in bound.values():
        _arity(b)  # refuses *args kernels
    obj = KernelObject(kind, name, bound, **(attrs or {}))
    old = _OBJECTS.get((kind, name))
    if old is not None and old.numba_type.key != obj.numba_type.key:
        raise ValueError(f"kernel object {kind}[{name}] is already registered with other methods")
    if old is not None:
        return old
    _OBJECTS[(kind, name)] = obj
    return obj


# ----------------------------------------------------------------------------------- closed-loop contract --
LOOP_METHODS = ("field", "project", "drift", "error")
"""The methods every closed loop has (module docstring); ``monitors`` is optional."""

LoopFunctions = namedtuple("LoopFunctions", "field project drift error monitors")
"""A registered closed loop as the integrator calls it: its five methods compiled as C-callable functions
(``numba.cfunc``) of one fixed signature each — numba types them by that signature (``FunctionType``), not by their
identity, so the integrator that takes them is compiled once for every loop and cached —, the state as float64
pointers, the parameter record as a pointer to its bytes:

    field(t, x*, p*, dx*, u*)       project(x*, p*)       drift(x*, p*) -> float       error(t, x*, p*) -> float
    monitors(t, x*, p*, out*)       writes (gain, β) into out[0:2]
"""

_F8P = types.CPointer(types.float64)
LOOP_SIGNATURES = LoopFunctions(
    field=types.void(types.float64, _F8P, types.voidptr, _F8P, _F8P),
    project=types.void(_F8P, types.voidptr),
    drift=types.float64(_F8P, types.voidptr),
    error=types.float64(types.float64, _F8P, types.voidptr),
    monitors=types.void(types.float64, _F8P, types.voidptr, _F8P),
)


@kernel
def no_monitors(t, x, p):
    """The ``monitors`` of a loop that records none: (nan, nan)."""
    return np.nan, np.nan


def closed_loop(name: str, *, dim: int, params: np.dtype, field, project, drift, error, monitors=None
                ) -> KernelObject:
    """Register the closed loop ``name`` (module docstring): state dimension ``dim``, parameter record dtype
    ``params``; the returned object has ``.dim``, ``.params``, ``.has_monitors``; ``loop_functions(obj)`` compiles
    (or loads) its C-callable functions on first use."""
    dtype = np.dtype(params)
    if dtype.names is None:
        raise TypeError(f"closed loop {name!r}: params must be a structured dtype with named fields")
    return kernel_object("closed_loop", name, attrs=dict(dim=int(dim), params=dtype, has_monitors=monitors is not None),
                         field=field, project=project, drift=drift, error=error,
                         monitors=no_monitors if monitors is None else monitors)


_OPTS = dict(cache=True, error_model="numpy")

# The C-callable wrappers of a loop's methods: ``obj.<method>(*consts, state...)``, where obj is a kernel object whose
# method is the bare kernel and consts its bound constants (kernel objects or numbers): every name in a wrapper's
# closure is pickled by name or value, so numba's cache keys on it, and the call goes straight to the kernel.
def _field0(obj, dim, dtype):
    def field(t, xp, pp, dxp, up):
        obj.field(t, numba.carray(xp, (dim,)), numba.carray(pp, (1,), dtype)[0], numba.carray(dxp, (dim,)),
                  numba.carray(up, (3,)))
    return field


def _field1(obj, c0, dim, dtype):
    def field(t, xp, pp, dxp, up):
        obj.field(c0, t, numba.carray(xp, (dim,)), numba.carray(pp, (1,), dtype)[0], numba.carray(dxp, (dim,)),
                  numba.carray(up, (3,)))
    return field


def _field2(obj, c0, c1, dim, dtype):
    def field(t, xp, pp, dxp, up):
        obj.field(c0, c1, t, numba.carray(xp, (dim,)), numba.carray(pp, (1,), dtype)[0], numba.carray(dxp, (dim,)),
                  numba.carray(up, (3,)))
    return field


def _project(obj, dim, dtype):
    def project(xp, pp):
        obj.project(numba.carray(xp, (dim,)), numba.carray(pp, (1,), dtype)[0])
    return project


def _drift(obj, dim, dtype):
    def drift(xp, pp):
        return obj.drift(numba.carray(xp, (dim,)), numba.carray(pp, (1,), dtype)[0])
    return drift


def _error(obj, dim, dtype):
    def error(t, xp, pp):
        return obj.error(t, numba.carray(xp, (dim,)), numba.carray(pp, (1,), dtype)[0])
    return error


def _monitors(obj, dim, dtype):
    def monitors(t, xp, pp, op):
        g, b = obj.monitors(t, numba.carray(xp, (dim,)), numba.carray(pp, (1,), dtype)[0])
        out = numba.carray(op, (2,))
        out[0] = g
        out[1] = b
    return monitors


_WRAPPERS = {("field", 0): _field0, ("field", 1): _field1, ("field", 2): _field2, ("project", 0): _project,
             ("drift", 0): _drift, ("error", 0): _error, ("monitors", 0): _monitors}


_CFUNCS: dict[tuple, Any] = {}


def _loop_cfunc(loop: KernelObject, method: str):
    """The C-callable wrapper of one method of ``loop`` (``_CFUNC_TEMPLATES``), compiled (or loaded from numba's cache)
    once per process for each distinct binding: methods other than ``field`` are usually shared by the loops of a
    family (the same kernel, dimension and dtype) and compiled once for all of them."""
    bound = loop.methods[method]
    maker = _WRAPPERS.get((method, len(bound.consts)))
    if maker is None or any(c is SELF for c in bound.consts):
        raise TypeError(f"{loop!r}.{method}: a closed loop's field binds at most 2 constants, its other methods none "
                        "(and none is SELF)")
    key = (method, bound.describe(), loop.dim, repr(loop.params.descr))
    if key not in _CFUNCS:
        digest = hashlib.sha1(repr(key).encode()).hexdigest()[:16]
        obj = kernel_object("loop_part", f"{method}-{digest}", **{method: bound.fn})
        fn = maker(obj, *bound.consts, loop.dim, loop.params)
        _CFUNCS[key] = numba.cfunc(getattr(LOOP_SIGNATURES, method), **_OPTS)(fn)
    return _CFUNCS[key]


def _compile_loop_functions(loop: KernelObject) -> LoopFunctions:
    """The five C-callable functions of ``loop`` (``_loop_cfunc``)."""
    return LoopFunctions(*(_loop_cfunc(loop, m) for m in LoopFunctions._fields))


_FUNCTIONS: dict[tuple[str, str], LoopFunctions] = {}


def loop_functions(loop: KernelObject) -> LoopFunctions:
    """The C-callable functions of a registered closed loop (``LoopFunctions``), compiled or loaded from numba's cache
    on first use in a process; anything but a closed loop is refused."""
    if not isinstance(loop, KernelObject) or loop.kind != "closed_loop":
        raise TypeError(f"{loop!r} is not a registered closed loop (pipeline.kernels.closed_loop)")
    key = (loop.kind, loop.name)
    if key not in _FUNCTIONS:
        _FUNCTIONS[key] = _compile_loop_functions(loop)
    return _FUNCTIONS[key]


def params_record(dtype: np.dtype, **values) -> np.ndarray:
    """One parameter record of ``dtype`` as an array of shape (1,), every field given by name (none missing, none
    unknown)."""
    dtype = np.dtype(dtype)
    missing = set(dtype.names) - set(values)
    unknown = set(values) - set(dtype.names)
    if missing or unknown:
        raise ValueError(f"parameter record {dtype.names}: missing {sorted(missing)}, unknown {sorted(unknown)}")
    rec = np.zeros(1, dtype=dtype)
    for key, value in values.items():
        rec[key][0] = value
    return rec


# -------------------------------------------------------------------------------------------- batch calls --
def rows(*arrays, core: tuple[int, ...]) -> tuple[tuple, list[np.ndarray]]:
    """Broadcast ``arrays`` over their leading axes (array i has ``core[i]`` trailing core axes) and flatten them to
    C-contiguous float64 rows ``(K, *core shape)``. Returns (the broadcast leading shape, the row arrays)."""
    arrays = [np.asarray(a, dtype=np.float64) for a in arrays]
    lead = np.broadcast_shapes(*(a.shape[: a.ndim - c] for a, c in zip(arrays, core)))
    out = []
    for a, c in zip(arrays, core):
        cs = a.shape[a.ndim - c:]
        out.append(np.ascontiguousarray(np.broadcast_to(a, lead + cs).reshape((-1,) + cs)))
    return lead, out
