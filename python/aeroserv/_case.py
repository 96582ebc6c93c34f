"""Case files: the INI input of the aeroserv program, and the library's binding of it."""
from ._lib import AeroservError, ErrorText, Handle, Params, error, ffi, lib, text

BIND = {
    "flow": lib.AEROSERV_CASE_BIND_FLOW,
    "flow_aeroelastic": lib.AEROSERV_CASE_BIND_FLOW_AEROELASTIC,
    "steady": lib.AEROSERV_CASE_BIND_STEADY,
    "deformer": lib.AEROSERV_CASE_BIND_DEFORMER,
    "deformer_aeroelastic": lib.AEROSERV_CASE_BIND_DEFORMER_AEROELASTIC,
    "structure": lib.AEROSERV_CASE_BIND_STRUCTURE,
    "structure_servo": lib.AEROSERV_CASE_BIND_STRUCTURE_SERVO,
    "adaptive": lib.AEROSERV_CASE_BIND_ADAPTIVE,
    "linflutter": lib.AEROSERV_CASE_BIND_LINFLUTTER,
    "forced": lib.AEROSERV_CASE_BIND_FORCED,
    "openloop": lib.AEROSERV_CASE_BIND_OPENLOOP,
    "closedloop": lib.AEROSERV_CASE_BIND_CLOSEDLOOP,
}


def _split(name):
    sec, _, key = name.partition(".")
    if not sec or not key:
        raise ValueError("expected 'section.key', got %r" % name)
    return sec.encode(), key.encode()


class Case(Handle):
    """A case file (``Case("cases/demo_suppression.ini")``) or text (``Case.from_string(...)``):
    every key of the schema with its default, the file's values, and overrides
    (``case.set("control.samples", 40)``, ``case["flow.mach"]``). ``*_params()`` give the
    library's parameters bound from it (units converted at this edge, docs/cases.md)."""

    _destroy = "aeroserv_case_destroy"
    _last_error = "aeroserv_case_last_error"

    def __init__(self, path=None, overrides=None):
        p = ffi.new("aeroserv_case_params *")
        lib.aeroserv_case_params_init(p)
        keep = ffi.new("char[]", str(path).encode()) if path is not None else ffi.NULL
        p.path = keep
        err = ErrorText(p)
        out = ffi.new("aeroserv_case **")
        err.raise_for(lib.aeroserv_case_create(p, out))
        super().__init__(out[0])
        for k, v in (overrides or {}).items():
            self.set(k, v)

    @classmethod
    def from_string(cls, text_, name="<string>", overrides=None):
        p = ffi.new("aeroserv_case_params *")
        lib.aeroserv_case_params_init(p)
        err = ErrorText(p)
        out = ffi.new("aeroserv_case **")
        err.raise_for(lib.aeroserv_case_create_from_string(p, text_.encode(), name.encode(), out))
        self = cls.__new__(cls)
        Handle.__init__(self, out[0])
        for k, v in (overrides or {}).items():
            self.set(k, v)
        return self

    def set(self, name, value):
        """Override ``section.key`` (checked against the schema, as ``--set`` is)."""
        if isinstance(value, bool):
            value = "true" if value else "false"
        self._check(lib.aeroserv_case_set_override(self._p(), ("%s=%s" % (name, value)).encode()))

    def __setitem__(self, name, value):
        self.set(name, value)

    def get(self, name):
        """The value of ``section.key``: int, float, bool or str after the schema's type."""
        sec, key = _split(name)
        p = self._p()
        iv = ffi.new("long *")
        if lib.aeroserv_case_get_int(p, sec, key, iv) == lib.AEROSERV_OK:
            return int(iv[0])
        rv = ffi.new("double *")
        if lib.aeroserv_case_get_real(p, sec, key, rv) == lib.AEROSERV_OK:
            return float(rv[0])
        bv = ffi.new("int *")
        if lib.aeroserv_case_get_bool(p, sec, key, bv) == lib.AEROSERV_OK:
            return bool(bv[0])
        sv = ffi.new("const char **")
        st = lib.aeroserv_case_get_string(p, sec, key, sv)
        if st != lib.AEROSERV_OK:
            raise error(st, "no key [%s] %s in the case schema" % (sec.decode(), key.decode()))
        return text(sv[0])

    __getitem__ = get

    def path(self, name):
        """A path key resolved against the case file's folder."""
        sec, key = _split(name)
        buf = ffi.new("char[]", 4096)
        self._check(lib.aeroserv_case_get_path(self._p(), sec, key, buf, 4096))
        return text(buf)

    def describe(self, name):
        """Where a key's value comes from and what it is, e.g. "case.ini:12: [flow] mach = 0.8"."""
        sec, key = _split(name)
        buf = ffi.new("char[]", 1024)
        self._check(lib.aeroserv_case_describe_key(self._p(), sec, key, buf, 1024))
        return text(buf)

    def write(self, path):
        """Write every key (defaults included) as a case file that reproduces this one."""
        self._check(lib.aeroserv_case_write(self._p(), str(path).encode()))

    def refusal(self, binding, exc):
        """An AeroservError whose text names the case key of a refused parameter."""
        if not isinstance(exc, AeroservError) or not exc.field:
            return exc
        buf = ffi.new("char[]", 2048)
        st = lib.aeroserv_case_describe_refusal(self._p(), BIND[binding], exc.field.encode(),
                                                exc.message.encode(), buf, 2048)
        if st != lib.AEROSERV_OK:
            return exc
        return error(exc.status, text(buf), exc.field)

    # ---- the binding ----------------------------------------------------------------------
    def _bound(self, kind, fn, *args):
        p = Params(kind)
        self._check(fn(self._p(), *args, p.c))
        return p

    def flow_params(self, aeroelastic=True):
        """aeroserv_flow_params of [flow]; aeroelastic: moments about the elastic axis and the
        hinge of [structure] (the open and closed loops'), else [flow]'s points."""
        b = BIND["flow_aeroelastic" if aeroelastic else "flow"]
        return self._bound("flow", lib.aeroserv_case_get_flow_params, b)

    def steady_params(self):
        return self._bound("steady", lib.aeroserv_case_get_steady_opts)

    def deformer_params(self, aeroelastic=True):
        b = BIND["deformer_aeroelastic" if aeroelastic else "deformer"]
        return self._bound("deformer", lib.aeroserv_case_get_deformer_params, b)

    def structure_params(self):
        return self._bound("structure", lib.aeroserv_case_get_structure_params)

    def linflutter_section(self):
        return self._bound("linflutter", lib.aeroserv_case_get_linflutter_section)

    def adaptive_params(self):
        return self._bound("adaptive", lib.aeroserv_case_get_adaptive_params)

    def forced_params(self):
        return self._bound("forced", lib.aeroserv_case_get_forced_params)

    def openloop_params(self, structure=None):
        """[openloop]: the initial velocities converted with the structure's ω_α (or the case's)."""
        sp = structure._p() if structure is not None else ffi.NULL
        return self._bound("openloop", lib.aeroserv_case_get_openloop_params, sp)

    def closedloop_params(self):
        return self._bound("closedloop", lib.aeroserv_case_get_closedloop_params)

    def mesh(self):
        """The mesh of [mesh]: generated about [airfoil], or read from [mesh] file."""
        from ._geometry import Mesh
        buf = ffi.new("char[]", 512)
        out = ffi.new("aeroserv_mesh **")
        st = lib.aeroserv_case_create_mesh(self._p(), out, buf, 512)
        if st != lib.AEROSERV_OK:
            raise error(st, text(buf))
        return Mesh._wrap(out[0])
