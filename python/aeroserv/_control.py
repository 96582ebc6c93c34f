"""The sampled-data loop's parts (filter, actuator, estimator, controller), the closed-loop
run with pluggable control laws, the open-loop run, the flutter search and the linear
(Theodorsen) reference."""

import numpy as np

from ._case import Case
from ._flow import Coupled, Deformer, Flow, Structure, _create
from ._geometry import _struct_dict
from ._lib import AeroservError, ErrorText, Handle, dptr, error, ffi, lib, params, text

RESPONSE = {lib.AEROSERV_RESPONSE_DECAYING: "decaying", lib.AEROSERV_RESPONSE_GROWING: "growing",
            lib.AEROSERV_RESPONSE_LIMIT_CYCLE: "limit cycle", lib.AEROSERV_RESPONSE_DIVERGENCE: "divergence",
            lib.AEROSERV_RESPONSE_NEUTRAL: "neutral", lib.AEROSERV_RESPONSE_UNKNOWN: "unknown"}
VERDICT = {lib.AEROSERV_ADAPTIVE_SUPPRESSED: "suppressed", lib.AEROSERV_ADAPTIVE_NOT_SUPPRESSED: "not suppressed",
           lib.AEROSERV_ADAPTIVE_UNDECIDED_EARLY: "undecided (before the disturbance)",
           lib.AEROSERV_ADAPTIVE_UNDECIDED_SHORT: "undecided (too short after the disturbance)"}
PHASE = {lib.AEROSERV_ADAPTIVE_LEARNING: "learning", lib.AEROSERV_ADAPTIVE_ENGAGED: "engaged",
         lib.AEROSERV_ADAPTIVE_OPEN_LOOP: "open", lib.AEROSERV_ADAPTIVE_HOLD: "hold",
         lib.AEROSERV_ADAPTIVE_LAW: "law"}


def _as_case(case, overrides):
    """A Case from a path or a Case, with the overrides applied (to a given Case itself)."""
    if not isinstance(case, Case):
        return Case(case, overrides)
    for k, v in (overrides or {}).items():
        case.set(k, v)
    return case


class Filter(Handle):
    """An anti-aliasing filter: ``Filter(kind="AEROSERV_FILTER_ANALOG_BUTTERWORTH", order=10,
    omega_c=2.0, dt=0.1)``; keywords are members of aeroserv_filter_params."""

    _destroy = "aeroserv_filter_destroy"
    _last_error = "aeroserv_filter_last_error"

    def __init__(self, params_=None, **kwargs):
        p = params("filter", params_, **kwargs)
        super().__init__(_create("filter", lib.aeroserv_filter_create, p, "aeroserv_filter"))

    def step(self, x):
        """One step of the filter's own interval dt: the output for input x."""
        y = ffi.new("double *")
        self._check(lib.aeroserv_filter_step(self._p(), float(x), y))
        return y[0]

    def feed(self, x, span):
        """Advance by ``span`` (flow time) to input x at its end; the output there."""
        y = ffi.new("double *")
        self._check(lib.aeroserv_filter_feed(self._p(), float(x), float(span), y))
        return y[0]

    def response(self, omega):
        """(|H|, arg H) at angular frequency omega (rad per flow time)."""
        m, p = ffi.new("double *"), ffi.new("double *")
        self._check(lib.aeroserv_filter_get_response(self._p(), float(omega), m, p))
        return m[0], p[0]

    def reset(self):
        self._check(lib.aeroserv_filter_reset(self._p()))


class Actuator(Handle):
    """The flap actuator: first-order lag tau, rate and amplitude limits (radians, flow time)."""

    _destroy = "aeroserv_actuator_destroy"
    _last_error = "aeroserv_actuator_last_error"

    def __init__(self, params_=None, **kwargs):
        p = params("actuator", params_, **kwargs)
        super().__init__(_create("actuator", lib.aeroserv_actuator_create, p, "aeroserv_actuator"))

    def step(self, command, dt):
        """(beta, beta_dot) after dt toward the command."""
        b, bd = ffi.new("double *"), ffi.new("double *")
        self._check(lib.aeroserv_actuator_step(self._p(), float(command), float(dt), b, bd))
        return b[0], bd[0]


class Estimator(Handle):
    """The U-D recursive least-squares estimator of the ARMA model (2M coefficients each)."""

    _destroy = "aeroserv_estimator_destroy"
    _last_error = "aeroserv_estimator_last_error"

    def __init__(self, params_=None, **kwargs):
        p = params("estimator", params_, **kwargs)
        super().__init__(_create("estimator", lib.aeroserv_estimator_create, p, "aeroserv_estimator"))

    def step(self, u_prev, y):
        """One update with the previous command and the new output; the prediction error."""
        e = ffi.new("double *")
        self._check(lib.aeroserv_estimator_step(self._p(), float(u_prev), float(y), e))
        return e[0]

    @property
    def theta(self):
        na, nb = ffi.new("int *"), ffi.new("int *")
        self._check(lib.aeroserv_estimator_get_orders(self._p(), na, nb))
        th = np.empty(na[0] + nb[0])
        self._check(lib.aeroserv_estimator_get_theta(self._p(), dptr(th), th.size))
        return th


class Controller(Handle):
    """The LQ (discrete Riccati) controller of an ARMA model."""

    _destroy = "aeroserv_controller_destroy"
    _last_error = "aeroserv_controller_last_error"

    def __init__(self, params_=None, **kwargs):
        p = params("controller", params_, **kwargs)
        super().__init__(_create("controller", lib.aeroserv_controller_create, p, "aeroserv_controller"))

    def engage(self, theta):
        th = np.ascontiguousarray(theta, dtype=np.float64)
        self._check(lib.aeroserv_controller_engage(self._p(), dptr(th)))

    def gain(self):
        n = lib.aeroserv_controller_get_order(self._p())
        k = np.empty(n)
        self._check(lib.aeroserv_controller_get_gain(self._p(), dptr(k), n))
        return k


class ControlInput:
    """What a control law sees at each sample: ``k``, ``t`` and ``t_e`` (flow time), ``y`` (the
    raw sensor), ``y_filtered``, ``u_prev`` (the previous command, rad), ``beta_max``, the
    section's ``q`` and ``qdot`` (h/b, α, β and rates, NumPy copies) and the estimator's model
    ``theta``."""

    __slots__ = ("k", "t", "t_e", "y", "y_filtered", "u_prev", "beta_max", "q", "qdot", "theta")

    def __init__(self, c):
        self.k, self.t, self.t_e = c.k, c.t, c.t_e
        self.y, self.y_filtered, self.u_prev, self.beta_max = c.y, c.y_filtered, c.u_prev, c.beta_max
        self.q = np.array(list(c.q))
        self.qdot = np.array(list(c.qdot))
        self.theta = np.array([c.theta[i] for i in range(c.n_theta)]) if c.theta != ffi.NULL else np.empty(0)


def _records(get, count, ctype):
    """The records 0..count-1 of a getter as a dict of NumPy arrays (struct members)."""
    rec = ffi.new(ctype + " *")
    fields = [f for f, t in ffi.typeof(rec[0]).fields]
    cols = {f: [] for f in fields}
    for i in range(count):
        get(i, rec)
        for f in fields:
            v = getattr(rec, f)
            cols[f].append(list(v) if isinstance(v, ffi.CData) else v)
    return {f: np.array(v) for f, v in cols.items()}


def _convergence(get, first, count):
    """Steps first..first+count-1 of a step-convergence getter (aeroserv_step_convergence) as a
    dict of NumPy arrays: known, inner, orders, at_cap, halved, entropy_redone (docs/theory.md
    §7.7)."""
    rec = ffi.new("aeroserv_step_convergence *")
    fields = [f for f, t in ffi.typeof(rec[0]).fields if f != "struct_size"]
    cols = {f: [] for f in fields}
    for i in range(first, first + count):
        rec.struct_size = ffi.sizeof("aeroserv_step_convergence")
        get(i, rec)
        for f in fields:
            cols[f].append(getattr(rec, f))
    return {f: np.array(v) for f, v in cols.items()}


class _Run(Handle):
    """Shared by the open-loop, closed-loop and forced runs: the library's run-to-the-end with
    a per-step Python callback ``fn(run, step)`` (True stops; an exception is re-raised after
    the run returns)."""

    _run_fn = None    # the library's aeroserv_<run>_run
    _step_type = None  # its callback type

    def _run(self, fn):
        box = {"error": None}

        def cb(user, run, step):
            try:
                return 1 if fn(self, int(step)) else 0
            except BaseException as e:  # re-raised after the run returns
                box["error"] = e
                return 1

        c = ffi.callback(self._step_type, cb) if fn is not None else ffi.NULL
        st = getattr(lib, self._run_fn)(self._p(), c, ffi.NULL)
        if box["error"] is not None:
            raise box["error"]
        return st


class ClosedLoop(_Run):
    """The sampled-data loop on the coupled system: sensor, anti-aliasing filter, sampler at T_e,
    estimator and controller (or ``control_law``, a Python function of a ControlInput that
    returns the flap command in radians, still clamped to beta_max and sent through the
    actuator), from the steady state of ``flow``.

    ``ClosedLoop(flow, structure, deformer, adaptive=case.adaptive_params(), steps_per_sample=8)``
    or, as the aeroserv program builds it, ``ClosedLoop.from_case(case)``."""

    _destroy = "aeroserv_closedloop_destroy"
    _last_error = "aeroserv_closedloop_last_error"
    _run_fn = "aeroserv_closedloop_run"
    _step_type = "aeroserv_closedloop_step_fn"

    def __init__(self, flow, structure, deformer, adaptive=None, control_law=None, params_=None, **kwargs):
        ap = params("adaptive", adaptive)
        self._law_error = None
        self._law = None
        if control_law is not None:
            def law(user, inp, command):
                try:
                    u = float(control_law(ControlInput(inp)))
                except BaseException as e:  # re-raised by step()
                    self._law_error = e
                    return lib.AEROSERV_ERR_STATE
                command[0] = u
                return lib.AEROSERV_OK
            self._law = ffi.callback("aeroserv_control_law_fn", law)
            ap.c.control_law = self._law
        p = params("closedloop", params_, flow=flow, structure=structure, deformer=deformer, **kwargs)
        p.c.adaptive = ap.c
        p._keep.append(ap)
        err = ErrorText(p.c)
        out = ffi.new("aeroserv_closedloop **")
        st = lib.aeroserv_closedloop_create(p.c, out)
        if st != lib.AEROSERV_OK:
            raise error(st, text(err.buf), text(err.field[0]))
        self._params = p
        super().__init__(out[0], [flow, structure, deformer])
        self.flow, self.structure, self.deformer = flow, structure, deformer

    @classmethod
    def from_case(cls, case, control_law=None, open_loop=False, overrides=None):
        """The run of ``aeroserv closedloop CASE``: the mesh, the steady start, the section
        (2 DOF with the kinematic actuator, 3 with the servo), the deformer and the loop, all
        bound from the case (a path, a Case, and ``overrides`` as ``--set``)."""
        case = _as_case(case, overrides)
        sp = case.structure_params()
        if not sp.flap_servo:
            sp.n_dof = 2  # kinematic: the flap is the actuator's output, its inertia neglected
        try:  # the section first: a refused parameter is told before the mesh and the steady start
            structure = Structure(sp)
        except AeroservError as e:
            raise case.refusal("structure_servo" if sp.flap_servo else "structure", e) from None
        mesh = case.mesh()
        flow = Flow(mesh, case.flow_params(aeroelastic=True))
        flow.solve_steady(case.steady_params())
        w0 = flow.state()
        flow.reset()
        flow.set_state(w0)
        deformer = Deformer(mesh, case.deformer_params(aeroelastic=True))
        cp = case.closedloop_params()
        cp.open_loop = 1 if open_loop else 0
        try:
            run = cls(flow, structure, deformer, case.adaptive_params(), control_law, cp)
        except AeroservError as e:
            raise case.refusal("adaptive" if e.field not in ("steps_per_sample",) else "closedloop", e) from None
        run.mesh = mesh
        return run

    def _raise_law(self, st):
        if self._law_error is not None:
            e, self._law_error = self._law_error, None
            raise e
        self._check(st)

    def step(self):
        """One flow step (a sample every steps_per_sample steps)."""
        self._raise_law(lib.aeroserv_closedloop_step(self._p()))

    def run(self, callback=None):
        """Run to the end (adaptive max_samples samples); ``callback(run, step)`` after each step
        may return True to stop. Returns result()."""
        self._raise_law(self._run(callback))
        return self.result()

    @property
    def steps_per_sample(self):
        return int(lib.aeroserv_closedloop_get_steps_per_sample(self._p()))

    @property
    def dt(self):
        return lib.aeroserv_closedloop_get_dt(self._p())

    @property
    def sampling_time(self):
        return lib.aeroserv_adaptive_get_sampling_time(lib.aeroserv_closedloop_get_adaptive(self._p()))

    @property
    def coupled(self):
        return Coupled._borrowed(lib.aeroserv_closedloop_get_coupled(self._p()), self)

    def result(self):
        """Counts (samples, steps, inner_total, unconverged, halved), the pitch envelope with its
        ``verdict`` (a word) and the actuator loads."""
        r = ffi.new("aeroserv_closedloop_result *")
        r.struct_size = ffi.sizeof("aeroserv_closedloop_result")
        self._check(lib.aeroserv_closedloop_get_result(self._p(), r))
        d = {f: getattr(r, f) for f in ("samples", "steps", "total_steps", "restart_step", "inner_total",
                                        "unconverged", "spring_unconverged", "halved")}
        d["envelope"] = {f: getattr(r.envelope, f) for f, _ in ffi.typeof(r.envelope).fields if f != "struct_size"}
        d["verdict"] = VERDICT.get(r.envelope.verdict, "unknown")
        d["loads"] = {f: getattr(r.loads, f) for f, _ in ffi.typeof(r.loads).fields if f != "struct_size"}
        return d

    def samples(self):
        """The sample records as a dict of NumPy arrays: k, t, y, y_filtered, command, beta, h,
        alpha, phase (see PHASE), theta (samples × 64), ..."""
        a = lib.aeroserv_closedloop_get_adaptive(self._p())
        n = lib.aeroserv_adaptive_get_sample_count(a)
        return _records(lambda i, rec: lib.aeroserv_adaptive_get_sample(a, i, rec), n, "aeroserv_adaptive_sample")

    def steps(self):
        """The per-step records (t, h, alpha, beta, command, y, y_filtered, ch, torque, ...)."""
        a = lib.aeroserv_closedloop_get_adaptive(self._p())
        n = lib.aeroserv_adaptive_get_step_count(a)
        return _records(lambda i, rec: lib.aeroserv_adaptive_get_step_record(a, i, rec), n,
                        "aeroserv_adaptive_step_record")

    def convergence(self):
        """How each step's inner iterations went, in the order of steps(): known (0 for steps
        restored from a checkpoint), inner, orders, at_cap, halved, entropy_redone."""
        a = lib.aeroserv_closedloop_get_adaptive(self._p())
        n = lib.aeroserv_adaptive_get_step_count(a)
        return _convergence(lambda i, rec: self._check(lib.aeroserv_adaptive_get_step_convergence(a, i, rec)), 0, n)

    def period_envelope(self):
        """max |alpha| (rad) over each pitch period p (t in (pP, (p+1)P]) of the record so far."""
        a = lib.aeroserv_closedloop_get_adaptive(self._p())
        n = ffi.new("long *")
        self._check(lib.aeroserv_adaptive_get_period_envelope(a, ffi.NULL, 0, n))
        out = np.zeros(n[0])
        self._check(lib.aeroserv_adaptive_get_period_envelope(a, dptr(out), n[0], n))
        return out

    def checkpoint_write(self, path):
        self._check(lib.aeroserv_closedloop_checkpoint_write(self._p(), str(path).encode()))

    def checkpoint_read(self, path):
        self._check(lib.aeroserv_closedloop_checkpoint_read(self._p(), str(path).encode()))


def _stat(s):
    return {f: getattr(s, f) for f, _ in ffi.typeof(s).fields}


class Ensemble(Handle):
    """Closed-loop runs of several learning-excitation seeds: ``add(run)`` after each run
    (any order), then ``summary()`` (the verdict counts and the mean, sd, std_error, min and
    max of the envelope figures, in radians), ``members()`` (in the order of the seeds) and
    ``periods()`` (the envelope's statistics per pitch period) -- what ``aeroserv
    closedloop --seeds N`` reports."""

    _destroy = "aeroserv_closedloop_ensemble_destroy"
    _last_error = "aeroserv_closedloop_ensemble_last_error"

    def __init__(self):
        out = ffi.new("aeroserv_closedloop_ensemble **")
        st = lib.aeroserv_closedloop_ensemble_create(out)
        if st != lib.AEROSERV_OK:
            raise error(st, "ensemble")
        super().__init__(out[0])

    def add(self, run, failed=False, wall_s=0.0):
        """Add a ClosedLoop run as it stands (``failed``: a step of it failed)."""
        self._check(lib.aeroserv_closedloop_ensemble_add_run(self._p(), run._p(), 1 if failed else 0, float(wall_s)))

    def __len__(self):
        return int(lib.aeroserv_closedloop_ensemble_get_member_count(self._p()))

    def members(self):
        """One dict a run: seed, failed, verdict (a word), envelope, steps, inner_total,
        unconverged, halved, wall_s, period_max (a NumPy array, rad)."""
        out = []
        m = ffi.new("aeroserv_closedloop_member *")
        for i in range(len(self)):
            m.struct_size = ffi.sizeof("aeroserv_closedloop_member")
            self._check(lib.aeroserv_closedloop_ensemble_get_member(self._p(), i, m))
            d = {f: getattr(m, f) for f in ("seed", "steps", "inner_total", "unconverged", "halved", "wall_s")}
            d["failed"] = bool(m.failed)
            d["envelope"] = {f: getattr(m.envelope, f) for f, _ in ffi.typeof(m.envelope).fields
                             if f != "struct_size"}
            d["verdict"] = "failed" if m.failed else VERDICT.get(m.envelope.verdict, "unknown")
            d["period_max"] = np.array([m.period_max[p] for p in range(m.n_periods)])
            out.append(d)
        return out

    def summary(self):
        """The verdict counts, the summed counts and the statistics (dicts of n, mean, sd,
        std_error, min, max) of before, first_after, last (rad), last_over_first and t_half
        (pitch periods, over the runs that halved)."""
        s = ffi.new("aeroserv_closedloop_ensemble_summary *")
        s.struct_size = ffi.sizeof("aeroserv_closedloop_ensemble_summary")
        self._check(lib.aeroserv_closedloop_ensemble_get_summary(self._p(), s))
        d = {}
        for f, _ in ffi.typeof(s[0]).fields:
            if f == "struct_size":
                continue
            v = getattr(s, f)
            d[f] = _stat(v) if isinstance(v, ffi.CData) else v
        return d

    def periods(self):
        """The envelope per pitch period over the runs that reach it: a dict of NumPy arrays
        n, mean, sd, std_error, min, max (rad)."""
        n = int(lib.aeroserv_closedloop_ensemble_get_period_count(self._p()))
        st = ffi.new("aeroserv_closedloop_stat *")
        rows = []
        for p in range(n):
            self._check(lib.aeroserv_closedloop_ensemble_get_period_stat(self._p(), p, st))
            rows.append(_stat(st[0]))
        return {f: np.array([r[f] for r in rows]) for f in ("n", "mean", "sd", "std_error", "min", "max")}


class OpenLoop(_Run):
    """An open-loop aeroelastic run from an initial disturbance: ``OpenLoop(flow, structure,
    deformer, periods=15, qdot0=[...])`` or ``OpenLoop.from_case(case)``; ``run()`` returns the
    result with its classification (decaying, growing, limit cycle, divergence)."""

    _destroy = "aeroserv_openloop_destroy"
    _last_error = "aeroserv_openloop_last_error"
    _run_fn = "aeroserv_openloop_run"
    _step_type = "aeroserv_openloop_step_fn"

    def __init__(self, flow, structure, deformer, params_=None, **kwargs):
        p = params("openloop", params_, flow=flow, structure=structure, deformer=deformer, **kwargs)
        super().__init__(_create("openloop", lib.aeroserv_openloop_create, p, "aeroserv_openloop"),
                         [flow, structure, deformer])
        self.flow, self.structure, self.deformer = flow, structure, deformer

    @classmethod
    def from_case(cls, case, u_reduced=None, overrides=None, mesh=None):
        """The run of ``aeroserv openloop CASE`` (at ``u_reduced`` if given): section, mesh (or
        ``mesh``, to reuse one over a search), the steady start when [openloop] start = steady,
        deformer and run, bound from the case."""
        case = _as_case(case, overrides)
        sp = case.structure_params()
        if u_reduced is not None:
            sp.u_reduced = float(u_reduced)
        try:
            structure = Structure(sp)
        except AeroservError as e:
            raise case.refusal("structure", e) from None
        mesh = mesh if mesh is not None else case.mesh()
        flow = Flow(mesh, case.flow_params(aeroelastic=True))
        if case.get("openloop.start") == "steady":
            flow.solve_steady(case.steady_params())
            w0 = flow.state()
            flow.reset()
            flow.set_state(w0)
        deformer = Deformer(mesh, case.deformer_params(aeroelastic=True))
        run = cls(flow, structure, deformer, case.openloop_params(structure))
        run.mesh = mesh
        return run

    def step(self):
        self._check(lib.aeroserv_openloop_step(self._p()))

    def run(self, callback=None):
        """Run to the end; ``callback(run, step)`` may return True to stop. Returns result()."""
        self._check(self._run(callback))
        return self.result()

    @property
    def dt(self):
        return lib.aeroserv_openloop_get_dt(self._p())

    @property
    def omega_alpha(self):
        return lib.aeroserv_openloop_get_omega_alpha(self._p())

    @property
    def coupled(self):
        return Coupled._borrowed(lib.aeroserv_openloop_get_coupled(self._p()), self)

    def history(self):
        """Rows 0..steps (t, h, alpha, beta, cl, cm, ch) as a dict of NumPy arrays."""
        n = lib.aeroserv_openloop_get_step_count(self._p()) + 1
        return _records(lambda i, rec: self._check(lib.aeroserv_openloop_get_row(self._p(), i, rec)), n,
                        "aeroserv_openloop_row")

    def convergence(self):
        """How each step's inner iterations went, rows 0..steps as history()'s (row 0 and the
        steps before a restart have known 0): known, inner, orders, at_cap, halved,
        entropy_redone."""
        n = lib.aeroserv_openloop_get_step_count(self._p()) + 1
        return _convergence(lambda i, rec: self._check(lib.aeroserv_openloop_get_step_convergence(self._p(), i, rec)),
                            0, n)

    def result(self):
        """steps, inner_total, unconverged, halved; the pitch history's kind (a word), zeta, omega and
        lco_amplitude; the modal classification (every degree of freedom); and the verdict
        (unstable, from the modes when they could be told apart: verdict, verdict_zeta,
        verdict_omega, verdict_modal). After a failed step (``run()`` raised), breakdown is True
        and unstable is True when the record grew before it (breakdown_growing), else None."""
        r = ffi.new("aeroserv_openloop_result *")
        r.struct_size = ffi.sizeof("aeroserv_openloop_result")
        self._check(lib.aeroserv_openloop_get_result(self._p(), r))
        d = {"steps": r.steps, "inner_total": r.inner_total, "unconverged": r.unconverged, "halved": r.halved,
             "classified": bool(r.classified), "kind": RESPONSE.get(r.kind, "unknown"), "kind_code": int(r.kind),
             "zeta": r.dominant.zeta, "omega": r.dominant.omega, "lco_amplitude": r.lco_amplitude,
             "unstable": None if r.unstable < 0 else bool(r.unstable), "verdict": RESPONSE.get(r.verdict, "unknown"),
             "verdict_code": int(r.verdict), "verdict_zeta": r.verdict_zeta, "verdict_omega": r.verdict_omega,
             "verdict_modal": bool(r.verdict_modal), "breakdown": bool(r.breakdown),
             "breakdown_growing": bool(r.breakdown_growing)}
        if r.modal_classified:
            m = r.modal
            d["modal"] = {"kind": RESPONSE.get(m.kind), "transient": RESPONSE.get(m.transient),
                          "end_state": RESPONSE.get(m.end_state), "dominant": m.dominant,
                          "end_amplitude": [m.end_amplitude[i] for i in range(m.n_modes)]}
        return d


class Forced(_Run):
    """A prescribed motion (pitch, plunge, flap: ``omega``, ``alpha0``, ``alpha1``, ...) of the
    airfoil through the flow, with the first harmonics of the loads per cycle:
    ``Forced(flow, deformer, omega=..., alpha1=...)`` or ``Forced.from_case(case)`` (the run
    of ``aeroserv forced CASE``, e.g. cases/naca0012_ct5.ini)."""

    _destroy = "aeroserv_forced_destroy"
    _last_error = "aeroserv_forced_last_error"
    _run_fn = "aeroserv_forced_run"
    _step_type = "aeroserv_forced_step_fn"

    def __init__(self, flow, deformer, params_=None, **kwargs):
        p = params("forced", params_, flow=flow, deformer=deformer, **kwargs)
        err = ErrorText(p.c)
        out = ffi.new("aeroserv_forced **")
        st = lib.aeroserv_forced_create(p.c, out)
        if st != lib.AEROSERV_OK:
            raise error(st, text(err.buf), text(err.field[0]))
        super().__init__(out[0], [flow, deformer])
        self.flow, self.deformer = flow, deformer
        self.cycles = int(p.cycles)

    @classmethod
    def from_case(cls, case, overrides=None):
        """Mesh, flow and deformer of [flow] and [motion], the run, and the steady start when
        [motion] start = steady (at the motion's starting position)."""
        case = _as_case(case, overrides)
        mesh = case.mesh()
        flow = Flow(mesh, case.flow_params(aeroelastic=False))
        deformer = Deformer(mesh, case.deformer_params(aeroelastic=False))
        try:
            run = cls(flow, deformer, case.forced_params())
        except AeroservError as e:
            raise case.refusal("forced", e) from None
        if case.get("motion.start") == "steady":
            flow.solve_steady(case.steady_params())
        run.mesh = mesh
        return run

    def step(self):
        self._check(lib.aeroserv_forced_step(self._p()))

    def run(self, callback=None):
        """Run to the end; ``callback(run, step)`` may return True to stop. Returns cycles()."""
        self._check(self._run(callback))
        return self.harmonics()

    @property
    def dt(self):
        return lib.aeroserv_forced_get_dt(self._p())

    @property
    def steps_per_cycle(self):
        return int(lib.aeroserv_forced_get_steps_per_cycle(self._p()))

    @property
    def unconverged(self):
        """Dual-time steps whose inner iterations stopped at their cap."""
        return int(lib.aeroserv_forced_get_unconverged(self._p()))

    @property
    def halved(self):
        """Dual-time steps (or halves) at the cap redone as two halves (docs/theory.md §7.7)."""
        return int(lib.aeroserv_forced_get_halved(self._p()))

    def history(self):
        """Rows 1..steps (t, alpha, h, beta, cl, cd, cm, ch) as a dict of NumPy arrays."""
        n = lib.aeroserv_forced_get_step_count(self._p())
        return _records(lambda i, rec: self._check(lib.aeroserv_forced_get_row(self._p(), i + 1, rec)), n,
                        "aeroserv_forced_row")

    def convergence(self):
        """How each step's inner iterations went, rows 1..steps as history()'s: known, inner,
        orders, at_cap, halved, entropy_redone."""
        n = lib.aeroserv_forced_get_step_count(self._p())
        return _convergence(lambda i, rec: self._check(lib.aeroserv_forced_get_step_convergence(self._p(), i, rec)),
                            1, n)

    def harmonics(self):
        """Per complete cycle: {"cycle", "reference", "cl", "cm", "ch"} with each load's first
        harmonic (mean, amplitude, phase in radians against the motion)."""
        out = []
        spc = self.steps_per_cycle
        done = lib.aeroserv_forced_get_step_count(self._p()) // spc if spc > 0 else 0
        for k in range(done):
            c = ffi.new("aeroserv_forced_cycle *")
            c.struct_size = ffi.sizeof("aeroserv_forced_cycle")
            self._check(lib.aeroserv_forced_get_cycle(self._p(), k, c))
            h = {"cycle": c.cycle, "reference": c.reference}
            for name in ("cl", "cm", "ch"):
                x = getattr(c, name)
                h[name] = {"mean": x.mean, "amplitude": x.amplitude, "phase": x.phase}
            out.append(h)
        return out


class FlutterSearch(Handle):
    """The flutter-boundary search (a bracket refined by the Illinois false position): ask
    ``next()`` for a reduced velocity, answer with ``feed(u, unstable, kind, zeta, omega)``, until
    ``next()`` is None; then ``result()``. ``search(run_at)`` does the loop for a function
    ``run_at(u)`` that returns an OpenLoop result (a dict with unstable and verdict_code,
    verdict_zeta, verdict_omega, or kind_code, zeta, omega)."""

    _destroy = "aeroserv_flutter_search_destroy"
    _last_error = "aeroserv_flutter_search_last_error"

    def __init__(self, params_=None, **kwargs):
        p = params("flutter_search", params_, **kwargs)
        super().__init__(_create("flutter_search", lib.aeroserv_flutter_search_create, p, "aeroserv_flutter_search"))

    def next(self):
        u = ffi.new("double *")
        return u[0] if lib.aeroserv_flutter_search_next(self._p(), u) else None

    def feed(self, u, unstable, kind=lib.AEROSERV_RESPONSE_UNKNOWN, zeta=0.0, omega=0.0):
        """One run's answer; ``unstable`` -1 for a failed run."""
        r = ffi.new("aeroserv_flutter_run *", {"u": u, "unstable": int(unstable), "kind": kind, "zeta": zeta,
                                              "omega": omega})
        self._check(lib.aeroserv_flutter_search_feed(self._p(), r))

    def search(self, run_at):
        """Drive the search with ``run_at(u)``; a run that raises AeroservError, or whose result's
        unstable is None (a breakdown that did not grow), counts as failed."""
        while True:
            u = self.next()
            if u is None:
                return self.result()
            try:
                r = run_at(u)
                self.feed(u, -1 if r["unstable"] is None else 1 if r["unstable"] else 0,
                          r.get("verdict_code", r.get("kind_code", lib.AEROSERV_RESPONSE_UNKNOWN)),
                          r.get("verdict_zeta", r.get("zeta", 0.0)), r.get("verdict_omega", r.get("omega", 0.0)))
            except AeroservError:
                self.feed(u, -1)

    def result(self):
        """status (searching, bracketed, none in range, failed), u_flutter, its bracket, omega,
        static_divergence (the boundary is a divergence, not flutter) and runs."""
        r = ffi.new("aeroserv_flutter_result *")
        r.struct_size = ffi.sizeof("aeroserv_flutter_result")
        self._check(lib.aeroserv_flutter_search_get_result(self._p(), r))
        names = {lib.AEROSERV_FLUTTER_SEARCHING: "searching", lib.AEROSERV_FLUTTER_BRACKETED: "bracketed",
                 lib.AEROSERV_FLUTTER_NONE_IN_RANGE: "none in range", lib.AEROSERV_FLUTTER_FAILED: "failed"}
        d = {f: getattr(r, f) for f, _ in ffi.typeof(r[0]).fields if f != "struct_size"}
        d["status"] = names.get(r.status, "unknown")
        d["kind"] = RESPONSE.get(r.kind, "unknown")
        d["static_divergence"] = bool(r.static_divergence)
        return d


def _section(section, kwargs):
    return params("linflutter", section, **kwargs)


def linflutter(section=None, method="pk", exact=True, **kwargs):
    """The linear (Theodorsen) flutter point of a typical section: u_flutter (U / (b ω_α)),
    k_flutter, omega_ratio, mode. ``section``: a Params("linflutter") (e.g.
    ``case.linflutter_section()``) or keywords of aeroserv_linflutter_section."""
    s = _section(section, kwargs)
    out = ffi.new("aeroserv_linflutter_result *")
    err = ErrorText()
    s.c.error_field = err.field
    m = lib.AEROSERV_LINFLUTTER_PK if method == "pk" else lib.AEROSERV_LINFLUTTER_K
    st = lib.aeroserv_linflutter_solve(s.c, m, 1 if exact else 0, out, err.buf, 512)
    if st != lib.AEROSERV_OK:
        raise error(st, text(err.buf), text(err.field[0]))
    return _struct_dict(out[0])


def pk_sweep(u, section=None, exact=True, **kwargs):
    """(damping, frequency): arrays (len(u), n_dof) of the p-k roots at the reduced speeds u."""
    s = _section(section, kwargs)
    u = np.ascontiguousarray(u, dtype=np.float64)
    n = s.n_dof
    g, f = np.empty((u.size, n)), np.empty((u.size, n))
    err = ErrorText()
    st = lib.aeroserv_linflutter_pk_sweep(s.c, 1 if exact else 0, dptr(u), u.size, dptr(g), dptr(f), err.buf, 512)
    if st != lib.AEROSERV_OK:
        raise error(st, text(err.buf))
    return g, f


def theodorsen(k, exact=True):
    """Theodorsen's function C(k) as a complex number."""
    re, im = ffi.new("double *"), ffi.new("double *")
    st = lib.aeroserv_linflutter_theodorsen(float(k), 1 if exact else 0, re, im)
    if st != lib.AEROSERV_OK:
        raise error(st)
    return complex(re[0], im[0])


def classify(y, dt, **kwargs):
    """Classify a response history: (kind, zeta, omega, lco_amplitude)."""
    y = np.ascontiguousarray(y, dtype=np.float64)
    p = params("identify", **kwargs)
    kind, dom, lco = ffi.new("aeroserv_response_kind *"), ffi.new("aeroserv_damping_estimate *"), ffi.new("double *")
    st = lib.aeroserv_identify_classify(dptr(y), y.size, float(dt), kind, dom, lco, p.c)
    if st != lib.AEROSERV_OK:
        raise error(st, text(p.c.error_text) if p.c.error_text != ffi.NULL else "")
    return RESPONSE.get(kind[0], "unknown"), dom.zeta, dom.omega, lco[0]


