"""The Euler flow, the mesh deformer, the typical section and the coupled system."""
import weakref

import numpy as np

from ._lib import ErrorText, Handle, dptr, error, ffi, lib, params, text
from ._geometry import _struct_dict

FIELDS = {
    "density": lib.AEROSERV_FIELD_DENSITY,
    "velocity_x": lib.AEROSERV_FIELD_VELOCITY_X,
    "velocity_y": lib.AEROSERV_FIELD_VELOCITY_Y,
    "pressure": lib.AEROSERV_FIELD_PRESSURE,
    "mach": lib.AEROSERV_FIELD_MACH,
    "cp": lib.AEROSERV_FIELD_CP,
    "entropy": lib.AEROSERV_FIELD_ENTROPY,
    "momentum_x": lib.AEROSERV_FIELD_MOMENTUM_X,
    "momentum_y": lib.AEROSERV_FIELD_MOMENTUM_Y,
    "energy": lib.AEROSERV_FIELD_ENERGY,
}


def _create(kind, fn, p, ctype):
    err = ErrorText(p.c)
    out = ffi.new(ctype + " **")
    err.raise_for(fn(p.c, out))
    return out[0]


class Flow(Handle):
    """The unsteady Euler solver on a mesh: ``Flow(mesh, mach=0.8, alpha_deg=1.25)``; keywords
    (or ``params=``, e.g. ``case.flow_params()``) are members of aeroserv_flow_params. Time is
    flow time (chord / a∞), as everywhere in the library (docs/theory.md)."""

    _destroy = "aeroserv_flow_destroy"
    _last_error = "aeroserv_flow_last_error"

    def __init__(self, mesh, params_=None, **kwargs):
        p = params("flow", params_, mesh=mesh, **kwargs)
        super().__init__(_create("flow", lib.aeroserv_flow_create, p, "aeroserv_flow"), [mesh])
        self.mesh = mesh
        self._views_alive = weakref.WeakSet()

    def _check(self, status):
        if status != lib.AEROSERV_OK:
            msg = text(lib.aeroserv_flow_last_error(self._ptr)) or ""
            raise error(status, msg, text(lib.aeroserv_flow_last_error_field(self._ptr)))

    def solve_steady(self, params_=None, **kwargs):
        """March to the steady state (keywords: aeroserv_flow_steady_opts, e.g. ``orders=8``).
        Returns the report (iterations, residual0, residual, orders, converged); a solve that
        stops at max_iter returns converged = 0 rather than raising."""
        o = params("steady", params_, **kwargs)
        r = ffi.new("aeroserv_flow_steady_report *")
        st = lib.aeroserv_flow_solve_steady(self._p(), o.c, r)
        if st not in (lib.AEROSERV_OK, lib.AEROSERV_ERR_NOT_CONVERGED):
            self._check(st)
        return _struct_dict(r[0])

    def stable_dt(self):
        """The explicit five-stage Runge–Kutta stability limit of the current state."""
        dt = ffi.new("double *")
        self._check(lib.aeroserv_flow_get_stable_dt(self._p(), dt))
        return dt[0]

    def step(self, dt):
        """One explicit RK5 step on the fixed grid."""
        self._check(lib.aeroserv_flow_step(self._p(), float(dt), ffi.NULL, ffi.NULL))

    def step_dual(self, dt, params_=None, **kwargs):
        """One dual-time (BDF2) step on the fixed grid; keywords: aeroserv_flow_dual_opts.
        Returns the report (inner, orders, converged, order)."""
        o = params("dual", params_, **kwargs)
        r = ffi.new("aeroserv_flow_dual_report *")
        st = lib.aeroserv_flow_step_dual(self._p(), float(dt), ffi.NULL, ffi.NULL, o.c, r)
        if st not in (lib.AEROSERV_OK, lib.AEROSERV_ERR_NOT_CONVERGED):
            self._check(st)
        return _struct_dict(r[0])

    def reset(self):
        """Back to the free stream at t = 0."""
        self._check(lib.aeroserv_flow_reset(self._p()))

    @property
    def time(self):
        return lib.aeroserv_flow_get_time(self._p())

    @property
    def mach(self):
        return lib.aeroserv_flow_get_mach(self._p())

    @property
    def n_nodes(self):
        return int(lib.aeroserv_flow_get_n_nodes(self._p()))

    @property
    def loads(self):
        """cl, cd, cm (about the moment point), ch (about the hinge), cx, cy."""
        l = ffi.new("aeroserv_flow_loads *")
        self._check(lib.aeroserv_flow_get_loads(self._p(), l))
        return _struct_dict(l[0])

    def residual(self):
        """RMS of the density residual of the current state."""
        r = ffi.new("double *")
        self._check(lib.aeroserv_flow_get_residual(self._p(), r))
        return r[0]

    def field(self, name, out=None):
        """A node field (``"mach"``, ``"cp"``, ``"pressure"``, ... see FIELDS) as a NumPy array,
        written by the library straight into the array's memory (``out`` to reuse one)."""
        n = self.n_nodes
        if out is None:
            out = np.empty(n)
        elif out.dtype != np.float64 or not out.flags.c_contiguous or out.size != n:
            raise ValueError("out must be a contiguous float64 array of %d values" % n)
        self._check(lib.aeroserv_flow_get_field(self._p(), FIELDS[name], dptr(out), n))
        return out

    def fields(self, names=("density", "velocity_x", "velocity_y", "pressure", "mach", "cp")):
        return {k: self.field(k) for k in names}

    def state(self):
        """The conservative state (rho, rho u, rho v, rho E), an (4, n) array."""
        n = self.n_nodes
        w = np.empty((4, n))
        self._check(lib.aeroserv_flow_get_state(self._p(), dptr(w[0]), dptr(w[1]), dptr(w[2]), dptr(w[3]), n))
        return w

    def state_view(self):
        """The flow's own state arrays as read-only NumPy views, no copy: (rho, rho u, rho v,
        rho E). They follow the flow as it steps (the library steps them in place) and keep
        the flow alive; read them between calls, copy what must not change."""
        return self._views()[:4]

    def grid_view(self):
        """The current grid (x, y) as read-only NumPy views of the flow's arrays, no copy."""
        return self._views()[4:]

    def _views(self):
        ptrs = [ffi.new("const double **") for _ in range(6)]
        n = ffi.new("size_t *")
        self._check(lib.aeroserv_flow_get_views(self._p(), *ptrs, n))
        out = []
        for p in ptrs:
            # a pointer whose (empty) destructor holds the flow: the array's buffer keeps it,
            # so the flow outlives every view of its memory
            keep = ffi.gc(p[0], lambda _, flow=self: None)
            self._views_alive.add(keep)
            a = np.frombuffer(ffi.buffer(keep, n[0] * 8), dtype=np.float64)
            a.flags.writeable = False
            out.append(a)
        return tuple(out)

    def close(self):
        if self._ptr is not None and len(self._views_alive):
            from ._lib import AeroservError
            raise AeroservError(lib.AEROSERV_ERR_STATE, "Flow: %d views of its arrays are alive (del them first)"
                                % len(self._views_alive))
        super().close()

    def set_state(self, w):
        w = np.ascontiguousarray(w, dtype=np.float64)
        n = self.n_nodes
        if w.shape != (4, n):
            raise ValueError("state must have shape (4, %d)" % n)
        self._check(lib.aeroserv_flow_set_state(self._p(), dptr(w[0]), dptr(w[1]), dptr(w[2]), dptr(w[3]), n))

    def grid(self):
        """(x, y) of the current (moved) grid."""
        n = self.n_nodes
        x, y = np.empty(n), np.empty(n)
        self._check(lib.aeroserv_flow_get_grid(self._p(), dptr(x), dptr(y), n))
        return x, y

    def wall_cp(self):
        """(x, y, cp) on the wall, from the trailing edge counter-clockwise."""
        n = self.mesh.counts["n_wall_nodes"]
        x, y, cp = np.empty(n), np.empty(n), np.empty(n)
        self._check(lib.aeroserv_flow_get_wall_cp(self._p(), dptr(x), dptr(y), dptr(cp), n))
        return x, y, cp

    def shocks(self):
        """(x_upper, x_lower, cp_star): shock positions (NaN where none) and the critical C_p."""
        a, b, c = ffi.new("double *"), ffi.new("double *"), ffi.new("double *")
        self._check(lib.aeroserv_flow_get_shocks(self._p(), a, b, c))
        return a[0], b[0], c[0]

    def write_vtu(self, path):
        self._check(lib.aeroserv_flow_write_vtu(self._p(), str(path).encode()))


class VtuSeries(Handle):
    """A ParaView time series: ``VtuSeries(dir, name)``; ``add(flow, time)`` writes one .vtu and
    rewrites the .pvd collection atomically."""

    _destroy = "aeroserv_vtu_series_destroy"
    _last_error = "aeroserv_vtu_series_last_error"

    def __init__(self, directory, name):
        buf = ffi.new("char[]", 512)
        out = ffi.new("aeroserv_vtu_series **")
        st = lib.aeroserv_vtu_series_create(str(directory).encode(), name.encode(), out, buf, 512)
        if st != lib.AEROSERV_OK:
            raise error(st, text(buf))
        super().__init__(out[0])

    def add(self, flow, time):
        self._check(lib.aeroserv_vtu_series_add(self._p(), flow._p(), float(time)))

    def __len__(self):
        return int(lib.aeroserv_vtu_series_get_count(self._p()))


class Structure(Handle):
    """The typical section (plunge, pitch, flap): keywords are members of
    aeroserv_structure_params (a, x_alpha, r_alpha2, mu, mach, u_reduced, ...)."""

    _destroy = "aeroserv_structure_destroy"
    _last_error = "aeroserv_structure_last_error"

    def __init__(self, params_=None, **kwargs):
        p = params("structure", params_, **kwargs)
        super().__init__(_create("structure", lib.aeroserv_structure_create, p, "aeroserv_structure"))

    @property
    def n_dof(self):
        return lib.aeroserv_structure_get_ndof(self._p())

    @property
    def omega_alpha(self):
        """The pitch frequency in flow time, 2 M / U*."""
        return lib.aeroserv_structure_get_omega_alpha(self._p())

    @property
    def has_servo(self):
        return bool(lib.aeroserv_structure_has_servo(self._p()))

    def frequencies(self):
        """(omega, modes): natural frequencies / ω_α and the mass-normalised mode shapes (columns)."""
        n = self.n_dof
        w, m = np.empty(n), np.empty((n, n))
        self._check(lib.aeroserv_structure_get_frequencies(self._p(), dptr(w), dptr(m)))
        return w, m  # row-major, column j = mode j


class Deformer(Handle):
    """Rigid motion near the airfoil blended into the far field, and the flap's spring
    analogy: ``Deformer(mesh, pivot_x=0.4, hinge_x=0.75)``."""

    _destroy = "aeroserv_deformer_destroy"
    _last_error = "aeroserv_deformer_last_error"

    def __init__(self, mesh, params_=None, **kwargs):
        p = params("deformer", params_, mesh=mesh, **kwargs)
        super().__init__(_create("deformer", lib.aeroserv_deformer_create, p, "aeroserv_deformer"), [mesh])
        self.mesh = mesh

    def move(self, alpha, h_b, beta):
        """Node coordinates (x, y) for pitch alpha (rad), plunge h/b and flap beta (rad)."""
        n = self.mesh.n_nodes
        x, y = np.empty(n), np.empty(n)
        self._check(lib.aeroserv_deformer_step(self._p(), float(alpha), float(h_b), float(beta), dptr(x), dptr(y), n))
        return x, y


class Coupled(Handle):
    """Flow, structure and deformer advanced together (explicit RK5 or dual time):
    ``Coupled(flow, structure, deformer, scheme=1, dt=0.05)``."""

    _destroy = "aeroserv_coupled_destroy"
    _last_error = "aeroserv_coupled_last_error"

    def __init__(self, flow, structure, deformer, params_=None, **kwargs):
        p = params("coupled", params_, flow=flow, structure=structure, deformer=deformer, **kwargs)
        super().__init__(_create("coupled", lib.aeroserv_coupled_create, p, "aeroserv_coupled"),
                         [flow, structure, deformer])

    @classmethod
    def _borrowed(cls, ptr, owner):
        """The coupled system inside a run (owned by it, never destroyed here)."""
        return Handle._borrow(cls, ptr, owner)

    def set_state(self, q, qdot):
        q = np.ascontiguousarray(q, dtype=np.float64)
        qd = np.ascontiguousarray(qdot, dtype=np.float64)
        self._check(lib.aeroserv_coupled_set_state(self._p(), dptr(q), dptr(qd)))

    def state(self):
        """(q, qdot): h/b, α, β and their rates per flow time."""
        q, qd = np.zeros(3), np.zeros(3)
        self._check(lib.aeroserv_coupled_get_state(self._p(), dptr(q), dptr(qd)))
        return q, qd

    def set_flap(self, beta):
        self._check(lib.aeroserv_coupled_set_flap(self._p(), float(beta)))

    def step(self):
        """One coupled step; returns the report (step, time, inner, inner_orders, converged)."""
        self._check(lib.aeroserv_coupled_step(self._p()))
        r = ffi.new("aeroserv_coupled_report *")
        self._check(lib.aeroserv_coupled_get_report(self._p(), r))
        d = _struct_dict(r[0])
        d["converged"] = bool(lib.aeroserv_coupled_last_step_converged(self._p()))
        return d

    @property
    def loads(self):
        l = ffi.new("aeroserv_flow_loads *")
        self._check(lib.aeroserv_coupled_get_loads(self._p(), l))
        return _struct_dict(l[0])

    @property
    def unconverged(self):
        """Steps whose inner iterations stopped at their cap."""
        return int(lib.aeroserv_coupled_get_unconverged(self._p()))

    @property
    def halved(self):
        """Steps (or halves) at the cap redone as two halves (docs/theory.md §7.7)."""
        return int(lib.aeroserv_coupled_get_halved(self._p()))

    def displacement(self, x_station):
        z = ffi.new("double *")
        self._check(lib.aeroserv_coupled_get_displacement(self._p(), float(x_station), z))
        return z[0]

    def acceleration(self, x_station):
        a = ffi.new("double *")
        self._check(lib.aeroserv_coupled_get_acceleration(self._p(), float(x_station), a))
        return a[0]
