"""Loading of libaeroserv through cffi (ABI mode) and the error and handle machinery.

The declarations are the library's public headers run through the C preprocessor at build
time (``_cdef.h``, written by CMake), so the Python view of every struct is the C one. The
shared library is found, in this order, at ``$AEROSERV_LIBRARY``, at the path CMake wrote
into ``_config.py`` (the build tree, or the install prefix relative to this package), and on
the loader's search path.
"""
import os
import weakref

import cffi

from . import _config

ffi = cffi.FFI()
with open(os.path.join(os.path.dirname(__file__), "_cdef.h"), encoding="utf-8") as _f:
    ffi.cdef(_f.read())


def _load():
    tried = []
    env = os.environ.get("AEROSERV_LIBRARY")
    candidates = [env] if env else []
    lib_path = _config.LIBRARY
    if lib_path and not os.path.isabs(lib_path):
        lib_path = os.path.normpath(os.path.join(os.path.dirname(__file__), lib_path))
    if lib_path:
        candidates.append(lib_path)
    candidates.append("libaeroserv.so.%d" % _config.SOVERSION)
    for c in candidates:
        try:
            return ffi.dlopen(c)
        except OSError as e:  # try the next one
            tried.append("%s (%s)" % (c, e))
    raise ImportError("aeroserv: cannot load libaeroserv: tried " + "; ".join(tried))


lib = _load()

ERROR_TEXT_MAX = 512


class AeroservError(Exception):
    """A failed library call: ``status`` (the aeroserv_status value), ``name`` (its symbol,
    e.g. ``"AEROSERV_ERR_OUT_OF_RANGE"``), ``message`` (the library's text, naming the
    parameter and value) and ``field`` (the refused parameter, where the library names one)."""

    def __init__(self, status, message="", field=None):
        self.status = int(status)
        self.name = ffi.string(lib.aeroserv_status_name(self.status)).decode()
        self.message = message or ffi.string(lib.aeroserv_strerror(self.status)).decode()
        self.field = field
        super().__init__("%s (%s)" % (self.message, self.name))


class NotConvergedError(AeroservError):
    """AEROSERV_ERR_NOT_CONVERGED: an iteration stopped at its cap."""


def error(status, message="", field=None):
    cls = NotConvergedError if status == lib.AEROSERV_ERR_NOT_CONVERGED else AeroservError
    return cls(status, message, field)


def text(p):
    """A C string (char *), or None."""
    return None if p == ffi.NULL else ffi.string(p).decode("utf-8", "replace")


class ErrorText:
    """An error-text buffer and an error-field pointer for a params struct."""

    def __init__(self, params=None):
        self.buf = ffi.new("char[]", ERROR_TEXT_MAX)
        self.field = ffi.new("const char **")
        if params is not None:
            if hasattr(params, "error_text"):
                params.error_text = self.buf
                params.error_text_size = ERROR_TEXT_MAX
            if hasattr(params, "error_field"):
                params.error_field = self.field

    def raise_for(self, status):
        if status != lib.AEROSERV_OK:
            raise error(status, text(self.buf), text(self.field[0]))


def check(status, handle=None, last_error=None):
    """Raise the AeroservError of a failed call, with the handle's last-error text."""
    if status == lib.AEROSERV_OK:
        return
    msg = ""
    if handle is not None and last_error is not None:
        msg = text(last_error(handle)) or ""
    raise error(status, msg)


def _strings(keep, value):
    if isinstance(value, str):
        c = ffi.new("char[]", value.encode())
        keep.append(c)
        return c
    return value


def _enum_value(t, member, name):
    """An enum member's value from its C name ("AEROSERV_FILTER_ANALOG_BUTTERWORTH") or the
    name's last words in any case ("analog_butterworth")."""
    if name in t.relements:
        return t.relements[name]
    hits = [v for n, v in t.relements.items() if n.endswith("_" + name.upper())]
    if len(hits) == 1:
        return hits[0]
    raise ValueError("%s: %r is none of %s" % (member, name, ", ".join(sorted(t.relements))))


def set_fields(cstruct, keep, kwargs):
    """Set the members of a cffi struct from keyword arguments: strings are kept alive in
    ``keep``, enum members take their symbolic names, arrays take sequences, and Handle
    objects pass their C pointer. An unknown member is a TypeError naming it."""
    fields = dict(ffi.typeof(cstruct[0]).fields)
    names = set(fields)
    for k, v in kwargs.items():
        if k not in names or k in ("struct_size", "error_text", "error_text_size", "error_field"):
            raise TypeError("%s has no settable member %r (members: %s)"
                            % (ffi.typeof(cstruct[0]).cname, k, ", ".join(sorted(names))))
        if isinstance(v, Handle):
            keep.append(v)
            v = v._ptr
        elif isinstance(v, Params):
            keep.append(v)
            v = v.c
        t = fields[k].type
        if t.kind == "array":
            arr = getattr(cstruct, k)
            vals = list(v)
            if len(vals) > len(arr):
                raise ValueError("%s: %d values for %d elements" % (k, len(vals), len(arr)))
            for i, x in enumerate(vals):
                arr[i] = x
            continue
        if t.kind == "enum" and isinstance(v, str):
            v = _enum_value(t, k, v)
        elif t.kind == "pointer" and t.item.cname == "char" and isinstance(v, str):
            v = _strings(keep, v)
        elif t.kind == "pointer" and t.item.cname == "double" and v is not None and not isinstance(v, ffi.CData):
            import numpy as np
            a = np.ascontiguousarray(v, dtype=np.float64)
            keep.append(a)
            v = ffi.cast("double *", ffi.from_buffer(a))
        if v is None:
            v = ffi.NULL
        setattr(cstruct, k, v)


class Params:
    """A library parameter struct, set to the library's defaults (``*_params_init``) and then
    to the keyword arguments: ``Params("flow", mach=0.8)``. Read and set its members as
    attributes; ``c`` is the cffi pointer."""

    _inits = {
        "airfoil": "aeroserv_airfoil_params",
        "mesh_gen": "aeroserv_mesh_gen_params",
        "mesh_read": "aeroserv_mesh_read_params",
        "flow": "aeroserv_flow_params",
        "steady": ("aeroserv_flow_steady_opts", "aeroserv_flow_steady_opts_init"),
        "dual": ("aeroserv_flow_dual_opts", "aeroserv_flow_dual_opts_init"),
        "deformer": "aeroserv_deformer_params",
        "structure": "aeroserv_structure_params",
        "coupled": "aeroserv_coupled_params",
        "filter": "aeroserv_filter_params",
        "actuator": "aeroserv_actuator_params",
        "estimator": "aeroserv_estimator_params",
        "controller": "aeroserv_controller_params",
        "identify": "aeroserv_identify_params",
        "adaptive": "aeroserv_adaptive_params",
        "closedloop": "aeroserv_closedloop_params",
        "openloop": "aeroserv_openloop_params",
        "forced": "aeroserv_forced_params",
        "flutter_search": "aeroserv_flutter_search_params",
        "linflutter": ("aeroserv_linflutter_section", "aeroserv_linflutter_section_init"),
    }

    def __init__(self, kind, _cdata=None, /, **kwargs):
        spec = self._inits[kind]
        ctype, init = (spec, spec + "_init") if isinstance(spec, str) else spec
        object.__setattr__(self, "_kind", kind)
        object.__setattr__(self, "_keep", [])
        if _cdata is None:
            _cdata = ffi.new(ctype + " *")
            getattr(lib, init)(_cdata)
        object.__setattr__(self, "c", _cdata)
        self.update(**kwargs)

    def update(self, **kwargs):
        set_fields(self.c, self._keep, kwargs)
        return self

    def __getattr__(self, name):
        if name in ("c", "_kind", "_keep"):
            raise AttributeError(name)
        v = getattr(self.c, name)
        if isinstance(v, ffi.CData) and ffi.typeof(v).kind == "array":
            return list(v)
        return v

    def __setattr__(self, name, value):
        set_fields(self.c, self._keep, {name: value})

    def as_dict(self):
        return {f: self.__getattr__(f) for f, _ in ffi.typeof(self.c[0]).fields}

    def __repr__(self):
        fields = ", ".join("%s=%r" % (f, self.__getattr__(f)) for f, t in ffi.typeof(self.c[0]).fields
                           if t.type.kind in ("primitive", "enum"))
        return "Params(%r, %s)" % (self._kind, fields)


def params(kind, given=None, /, **kwargs):
    """A Params of ``kind`` from a Params, a dict or None, updated by kwargs."""
    if isinstance(given, Params):
        if given._kind != kind:
            raise TypeError("expected %s parameters, got %s" % (kind, given._kind))
        return given.update(**kwargs)
    p = Params(kind)
    if given:
        p.update(**dict(given))
    return p.update(**kwargs)


class Handle:
    """Base of every library handle: freed by ``close()``, at the end of a ``with`` block, or
    by the garbage collector; keeps the handles it depends on alive, and refuses to be closed
    while a handle built on it is still open."""

    _destroy = None  # name of the library's destroy function
    _last_error = None  # name of the library's last-error function

    def __init__(self, ptr, parents=()):
        destroy = getattr(lib, self._destroy)
        self._owner = None
        self._ptr = ffi.gc(ptr, destroy)
        self._parents = [p for p in parents if p is not None]
        self._children = weakref.WeakSet()
        for p in self._parents:
            p._children.add(self)

    @staticmethod
    def _borrow(cls, ptr, owner):
        """A view of a handle owned by another (a run's coupled system or loop): it keeps the
        owner alive and is never destroyed itself."""
        self = cls.__new__(cls)
        self._owner = owner
        self._ptr = ptr
        self._parents = [owner]
        self._children = weakref.WeakSet()
        owner._children.add(self)
        return self

    def _check(self, status):
        if status != lib.AEROSERV_OK:
            msg = ""
            if self._last_error and self._ptr is not None:
                msg = text(getattr(lib, self._last_error)(self._ptr)) or ""
            raise error(status, msg)

    @property
    def closed(self):
        return self._ptr is None

    def _p(self):
        if self._ptr is None:
            raise AeroservError(lib.AEROSERV_ERR_STATE, "%s is closed" % type(self).__name__)
        return self._ptr

    def close(self):
        """Free the handle now (idempotent)."""
        if self._ptr is None:
            return
        if self._owner is not None:  # a view: the owner frees it
            self._ptr = None
            self._parents = []
            return
        for c in list(self._children):
            if c._owner is self:  # views into this handle end with it
                c._ptr = None
        live = [c for c in self._children if not c.closed]
        if live:
            raise AeroservError(lib.AEROSERV_ERR_STATE, "%s: close %s first (it is built on this one)"
                                % (type(self).__name__, ", ".join(type(c).__name__ for c in live)))
        ptr = self._ptr
        self._ptr = None
        ffi.release(ptr)  # runs the destroy function now
        self._parents = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __repr__(self):
        return "<aeroserv.%s%s>" % (type(self).__name__, " closed" if self.closed else "")


def new_array(n, dtype="float64"):
    import numpy as np
    return np.empty(int(n), dtype=dtype)


def dptr(a):
    """The double * of a contiguous float64 NumPy array (no copy)."""
    return ffi.cast("double *", ffi.from_buffer(a, require_writable=False))


def iptr(a):
    return ffi.cast("int *", ffi.from_buffer(a, require_writable=False))
