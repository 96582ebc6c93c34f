/* A forced-motion run (include/aeroserv/forced.h, docs/aeroelastic-runs.md). */
#include "aeroserv/forced.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/common_internal.h"
#include "halving.h"
#include "stepconv.h"

#define PI 3.14159265358979323846
#define MAX_STEPS 20000000L

struct aeroserv_forced {
    aeroserv__err err;
    aeroserv_forced_params p;
    aeroserv_flow *flow;
    aeroserv_deformer *def;
    size_t nn;
    double *gx, *gy;                 /* a grid of nn nodes (the starting position) */
    double pivot_x, pivot_y;         /* the deformer's */
    double mx, my, hx, hy;           /* moment and hinge points, body frame */
    double t0;                       /* flow time at the start */
    int begun, failed;
    long spc, total, nstep, inner_total, unconverged, spring_unconverged, halved;
    double dt, dt_stable;
    aeroserv_status def_status;      /* the deformer's latest failure in a step */
    aeroserv_forced_row *hist;       /* total rows: step s at s - 1 */
    aeroserv_step_convergence *conv; /* total: how step s's inner iterations went, at s - 1 */
};

void aeroserv_forced_params_init(aeroserv_forced_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->scheme = AEROSERV_COUPLED_DUAL;
    p->cycles = 3;
    p->dual_max_inner = AEROSERV__DUAL_MAX_INNER;
    p->dual_orders = AEROSERV__DUAL_ORDERS;
    p->dual_scheme = AEROSERV__DUAL_SCHEME;
    p->dual_cfl = 1000.0;
    p->dual_start = AEROSERV_DUAL_START_EXTRAPOLATED;
    p->dual_halvings = AEROSERV__DUAL_HALVINGS;
}

void aeroserv_forced_destroy(aeroserv_forced *r)
{
    if (!r) return;
    free(r->gx);
    free(r->hist);
    free(r->conv);
    free(r);
}

const char *aeroserv_forced_last_error(const aeroserv_forced *r) { return r ? r->err.text : ""; }

/* The motion at time tau since the start: alpha, h/b, beta. */
static void motion_at(const aeroserv_forced_params *p, double tau, double *a, double *h, double *b)
{
    const double s = p->omega * tau;
    *a = p->alpha0 + p->alpha1 * sin(s);
    *h = p->h1 * sin(s + p->phase_h);
    *b = p->beta0 + p->beta1 * sin(s + p->phase_beta);
}

/* Rigid pitch (nose up = clockwise) about the pivot and plunge h/b (down) of a point. */
static void rigid(const aeroserv_forced *r, double a, double h, double x, double y, double *xo, double *yo)
{
    const double rx = x - r->pivot_x, ry = y - r->pivot_y, c = cos(a), s = sin(a);
    *xo = r->pivot_x + c * rx + s * ry;
    *yo = r->pivot_y - s * rx + c * ry - 0.5 * h;
}

static void move_points(aeroserv_forced *r, double a, double h)
{
    double rmx, rmy, rhx, rhy;
    rigid(r, a, h, r->mx, r->my, &rmx, &rmy);
    rigid(r, a, h, r->hx, r->hy, &rhx, &rhy);
    aeroserv_flow_set_reference_points(r->flow, rmx, rmy, rhx, rhy);
}

static aeroserv_status motion_cb(void *user, int stage, double t, const aeroserv_flow *flow, double *x, double *y)
{
    (void)flow;
    aeroserv_forced *r = user;
    double a, h, b;
    motion_at(&r->p, t - r->t0, &a, &h, &b);
    aeroserv_status st = AEROSERV_OK;
    /* dual time moves the grid once per (large) step: converge the springs each time; the
     * explicit scheme's many small stages keep them converged with the deformer's sweeps */
    if (stage == 0 && b != 0) st = aeroserv_deformer_solve_springs(r->def, b, 1e-10, 100000, NULL);
    if (st == AEROSERV_ERR_NOT_CONVERGED) r->spring_unconverged++; /* counted; the last sweep's grid is used */
    if (st != AEROSERV_OK && st != AEROSERV_ERR_NOT_CONVERGED) {
        r->def_status = st;
        return st;
    }
    st = aeroserv_deformer_step(r->def, a, h, b, x, y, r->nn);
    if (st != AEROSERV_OK) r->def_status = st;
    return st;
}

#define REFUSE(fld, ...)                                                             \
    do {                                                                             \
        st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, fld, __VA_ARGS__); \
        goto fail;                                                                   \
    } while (0)

aeroserv_status aeroserv_forced_create(const aeroserv_forced_params *pp, aeroserv_forced **out)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    if (!pp || pp->struct_size < offsetof(aeroserv_forced_params, error_text_size) + sizeof(size_t))
        return AEROSERV_ERR_INVALID_ARG;
    aeroserv_forced_params p;
    aeroserv_forced_params_init(&p);
    memcpy(&p, pp, pp->struct_size < sizeof p ? pp->struct_size : sizeof p);
    p.struct_size = sizeof p;
    aeroserv__err_init(&e, p.log, p.log_user);
    aeroserv_status st = AEROSERV_OK;
    aeroserv_forced *r = NULL;
    if (!p.flow || !p.deformer) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "forced: flow and deformer are both required");
        goto fail;
    }
    if (!(isfinite(p.omega) && p.omega > 0)) REFUSE("omega", "forced: omega = %g: must be > 0", p.omega);
    {
        const double v[8] = {p.alpha0, p.alpha1, p.h1, p.phase_h, p.beta0, p.beta1, p.phase_beta, 0};
        static const char *const name[7] = {"alpha0", "alpha1", "h1", "phase_h", "beta0", "beta1", "phase_beta"};
        for (int k = 0; k < 7; k++)
            if (!isfinite(v[k])) REFUSE(name[k], "forced: %s = %g: must be finite", name[k], v[k]);
    }
    if (p.scheme != AEROSERV_COUPLED_DUAL && p.scheme != AEROSERV_COUPLED_EXPLICIT)
        REFUSE("scheme", "forced: scheme = %d: unknown", p.scheme);
    if (p.cycles < 1) REFUSE("cycles", "forced: cycles = %ld: must be >= 1", p.cycles);
    if (p.steps_per_cycle < 0)
        REFUSE("steps_per_cycle", "forced: steps_per_cycle = %ld: must be >= 0 (0: chosen)", p.steps_per_cycle);
    if (p.dual_max_inner < 1) REFUSE("dual_max_inner", "forced: dual_max_inner = %d: must be >= 1", p.dual_max_inner);
    if (!(p.dual_orders > 0)) REFUSE("dual_orders", "forced: dual_orders = %g: must be > 0", p.dual_orders);
    if (!(p.dual_cfl > 0)) REFUSE("dual_cfl", "forced: dual_cfl = %g: must be > 0", p.dual_cfl);
    if (p.dual_scheme != AEROSERV_STEADY_LUSGS && p.dual_scheme != AEROSERV_STEADY_NEWTON)
        REFUSE("dual_scheme", "forced: dual_scheme = %d: unknown", p.dual_scheme);
    if (p.dual_start != AEROSERV_DUAL_START_PREVIOUS && p.dual_start != AEROSERV_DUAL_START_EXTRAPOLATED)
        REFUSE("dual_start", "forced: dual_start = %d: unknown", p.dual_start);
    if (p.dual_halvings < 0 || p.dual_halvings > AEROSERV__MAX_HALVINGS)
        REFUSE("dual_halvings", "forced: dual_halvings = %d: out of range (0 to %d)", p.dual_halvings,
               AEROSERV__MAX_HALVINGS);

    r = calloc(1, sizeof *r);
    if (!r) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "forced: out of memory");
        goto fail;
    }
    r->p = p;
    r->flow = p.flow;
    r->def = p.deformer;
    r->nn = aeroserv_flow_get_n_nodes(p.flow);
    r->gx = aeroserv__malloc_array(2 * r->nn, sizeof(double));
    if (!r->gx) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "forced: out of memory");
        goto fail;
    }
    r->gy = r->gx + r->nn;
    double dhx = 0, dhy = 0;
    aeroserv_deformer_get_points(r->def, &r->pivot_x, &r->pivot_y, &dhx, &dhy);
    aeroserv_flow_get_body_points(r->flow, &r->mx, &r->my, &r->hx, &r->hy);
    if (!aeroserv__same_point(dhx, dhy, r->hx, r->hy)) {
        st = aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE,
                            "forced: the flow's hinge is (%.15g, %.15g), the deformer's (%.15g, %.15g): give both the "
                            "same point",
                            r->hx, r->hy, dhx, dhy);
        goto fail;
    }

    /* the grid at the starting position (the motion at t = 0): springs converged first */
    double as, hs, bs;
    motion_at(&p, 0.0, &as, &hs, &bs);
    if (bs != 0) {
        st = aeroserv_deformer_solve_springs(r->def, bs, 1e-12, 100000, NULL);
        if (st != AEROSERV_OK && st != AEROSERV_ERR_NOT_CONVERGED) {
            st = aeroserv__fail(&e, st, "forced: %s", aeroserv_deformer_last_error(r->def));
            goto fail;
        }
    }
    st = aeroserv_deformer_step(r->def, as, hs, bs, r->gx, r->gy, r->nn);
    if (st != AEROSERV_OK) {
        st = aeroserv__fail(&e, st, "forced: starting position (alpha %g deg, h/b %g, beta %g deg): %s",
                            as * 180.0 / PI, hs, bs * 180.0 / PI, aeroserv_deformer_last_error(r->def));
        goto fail;
    }
    /* the freestream there (a reset puts it on the initial grid; the grid move keeps it) */
    if ((st = aeroserv_flow_reset(r->flow)) != AEROSERV_OK ||
        (st = aeroserv_flow_set_grid(r->flow, r->gx, r->gy, r->nn)) != AEROSERV_OK) {
        st = aeroserv__fail(&e, st, "forced: moving the grid to the starting position: %s",
                            aeroserv_flow_last_error(r->flow));
        goto fail;
    }
    move_points(r, as, hs);
    r->err = e;
    *out = r;
    return AEROSERV_OK;
fail:
    aeroserv_forced_destroy(r);
    aeroserv__export_error(&e, p.error_text, p.error_text_size);
    aeroserv__export_field(&e, p.error_field);
    return st;
}

aeroserv_status aeroserv_forced_begin(aeroserv_forced *r)
{
    if (!r) return AEROSERV_ERR_INVALID_ARG;
    if (r->begun) return aeroserv__fail(&r->err, AEROSERV_ERR_STATE, "forced: the run has begun already");
    aeroserv_status st = aeroserv_flow_get_stable_dt(r->flow, &r->dt_stable);
    if (st != AEROSERV_OK) return aeroserv__fail(&r->err, st, "forced: %s", aeroserv_flow_last_error(r->flow));
    const double period = 2.0 * PI / r->p.omega;
    long spc = r->p.steps_per_cycle;
    const int dual = r->p.scheme == AEROSERV_COUPLED_DUAL;
    if (spc == 0 && dual) spc = 64;
    if (spc == 0) {
        const double s = ceil(period / r->dt_stable);
        if (!(s <= 1e8))
            return aeroserv__fail_field(&r->err, AEROSERV_ERR_OUT_OF_RANGE, "omega",
                                        "forced: stable time step %g: %g steps per period of %g (omega too small?)",
                                        r->dt_stable, s, period);
        spc = s < 1 ? 1 : (long)s;
    }
    const double dt = period / (double)spc;
    if (!dual && dt > r->dt_stable * (1.0 + 1e-9))
        return aeroserv__fail_field(&r->err, AEROSERV_ERR_OUT_OF_RANGE, "steps_per_cycle",
                                    "forced: steps_per_cycle = %ld: the time step %.6g exceeds the explicit stability "
                                    "limit %.6g (at least %.0f steps per cycle, or the dual scheme)",
                                    spc, dt, r->dt_stable, ceil(period / r->dt_stable));
    if (r->p.cycles > MAX_STEPS / spc)
        return aeroserv__fail_field(&r->err, AEROSERV_ERR_OUT_OF_RANGE, "cycles",
                                    "forced: %ld cycles of %ld steps: too many steps (at most %ld)", r->p.cycles, spc,
                                    MAX_STEPS);
    r->hist = aeroserv__malloc_array((size_t)(r->p.cycles * spc), sizeof *r->hist);
    r->conv = aeroserv__calloc_array((size_t)(r->p.cycles * spc), sizeof *r->conv);
    if (!r->hist || !r->conv) return aeroserv__fail(&r->err, AEROSERV_ERR_NO_MEMORY, "forced: out of memory");
    r->spc = spc;
    r->total = r->p.cycles * spc;
    r->dt = dt;
    r->t0 = aeroserv_flow_get_time(r->flow);
    r->begun = 1;
    return AEROSERV_OK;
}

/* The options of the run's dual-time steps, for dual_substep. */
typedef struct forced_sub {
    aeroserv_forced *r;
    aeroserv_flow_dual_opts o;
    int inner;     /* the step's inner iterations, its halves and redone attempts included */
    double orders; /* the last (sub)step's residual drop */
} forced_sub;

/* One dual-time (sub)step over [sa, sb] of the step (an aeroserv__substep_fn, halving.h). */
static aeroserv_status dual_substep(void *user, double sa, double sb, int depth, int on_cap, int *capped)
{
    (void)depth;
    forced_sub *fs = user;
    aeroserv_forced *r = fs->r;
    aeroserv_flow_dual_report drep;
    memset(&drep, 0, sizeof drep);
    fs->o.on_cap = on_cap;
    r->def_status = AEROSERV_OK;
    aeroserv_status st = aeroserv_flow_step_dual(r->flow, (sb - sa) * r->dt, motion_cb, r, &fs->o, &drep);
    r->inner_total += drep.inner;
    fs->inner += drep.inner;
    fs->orders = drep.orders;
    *capped = st == AEROSERV_OK && !drep.converged;
    return st;
}

aeroserv_status aeroserv_forced_step(aeroserv_forced *r)
{
    if (!r) return AEROSERV_ERR_INVALID_ARG;
    if (!r->begun) {
        aeroserv_status st = aeroserv_forced_begin(r);
        if (st != AEROSERV_OK) return st;
    }
    if (r->failed) return aeroserv__fail(&r->err, AEROSERV_ERR_STATE, "forced: a step failed before");
    if (r->nstep >= r->total) return aeroserv__fail(&r->err, AEROSERV_ERR_STATE, "forced: the run is complete");
    const long s = r->nstep + 1;
    const double period = 2.0 * PI / r->p.omega;
    aeroserv_status st;
    r->def_status = AEROSERV_OK;
    aeroserv_step_convergence conv = {sizeof conv, 1, 0, 0.0, 0, 0, 0};
    if (r->p.scheme == AEROSERV_COUPLED_DUAL) {
        forced_sub fs = {r, {0}, 0, 0.0};
        aeroserv_flow_dual_opts_init(&fs.o);
        fs.o.max_inner = r->p.dual_max_inner;
        fs.o.orders = r->p.dual_orders;
        fs.o.scheme = r->p.dual_scheme;
        fs.o.cfl = r->p.dual_cfl;
        fs.o.start = r->p.dual_start;
        aeroserv__halving hv = {dual_substep, &fs, r->flow, r->p.dual_halvings, &r->halved, &r->err, "forced", s, 0};
        const long halved0 = r->halved, entropy0 = aeroserv_flow_get_entropy_redo_total(r->flow);
        st = aeroserv__halving_step(&hv);
        if (st == AEROSERV_OK && hv.capped) r->unconverged++; /* the step counts once */
        conv.inner = fs.inner;
        conv.orders = fs.orders;
        conv.at_cap = hv.capped > 0;
        conv.halved = (int)(r->halved - halved0);
        conv.entropy_redone = (int)(aeroserv_flow_get_entropy_redo_total(r->flow) - entropy0);
    } else {
        st = aeroserv_flow_step(r->flow, r->dt, motion_cb, r);
    }
    if (st != AEROSERV_OK) {
        r->failed = 1;
        const double tf = aeroserv_flow_get_time(r->flow) - r->t0;
        if (r->def_status != AEROSERV_OK)
            return aeroserv__fail(&r->err, st, "forced: step %ld (t = %g, omega t/2pi = %.4f): %s; deformer: %s", s, tf,
                                  tf / period, aeroserv_flow_last_error(r->flow), aeroserv_deformer_last_error(r->def));
        return aeroserv__fail(&r->err, st, "forced: step %ld (t = %g, omega t/2pi = %.4f): %s", s, tf, tf / period,
                              aeroserv_flow_last_error(r->flow));
    }
    const double tau = (double)s * r->dt;
    double a, h, b;
    motion_at(&r->p, tau, &a, &h, &b);
    move_points(r, a, h);
    aeroserv_flow_loads L;
    aeroserv_flow_get_loads(r->flow, &L);
    aeroserv_forced_row *row = &r->hist[s - 1];
    row->t = tau;
    row->alpha = a;
    row->h = h;
    row->beta = b;
    row->cl = L.cl;
    row->cd = L.cd;
    row->cm = L.cm;
    row->ch = L.ch;
    r->conv[s - 1] = conv;
    r->nstep = s;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_forced_run(aeroserv_forced *r, aeroserv_forced_step_fn fn, void *user)
{
    if (!r) return AEROSERV_ERR_INVALID_ARG;
    if (!r->begun) {
        aeroserv_status st = aeroserv_forced_begin(r);
        if (st != AEROSERV_OK) return st;
    }
    while (r->nstep < r->total) {
        aeroserv_status st = aeroserv_forced_step(r);
        if (st != AEROSERV_OK) return st;
        if (fn && fn(user, r, r->nstep)) break;
    }
    return AEROSERV_OK;
}

long aeroserv_forced_get_steps_per_cycle(const aeroserv_forced *r) { return r ? r->spc : 0; }
long aeroserv_forced_get_total_steps(const aeroserv_forced *r) { return r ? r->total : 0; }
long aeroserv_forced_get_step_count(const aeroserv_forced *r) { return r ? r->nstep : 0; }
double aeroserv_forced_get_dt(const aeroserv_forced *r) { return r ? r->dt : 0.0; }
double aeroserv_forced_get_stable_dt(const aeroserv_forced *r) { return r ? r->dt_stable : 0.0; }
long aeroserv_forced_get_inner_total(const aeroserv_forced *r) { return r ? r->inner_total : 0; }
long aeroserv_forced_get_unconverged(const aeroserv_forced *r) { return r ? r->unconverged : 0; }
long aeroserv_forced_get_halved(const aeroserv_forced *r) { return r ? r->halved : 0; }
long aeroserv_forced_get_spring_unconverged(const aeroserv_forced *r) { return r ? r->spring_unconverged : 0; }

aeroserv_status aeroserv_forced_get_row(const aeroserv_forced *r, long step, aeroserv_forced_row *row)
{
    if (!r || !row) return AEROSERV_ERR_INVALID_ARG;
    if (step < 1 || step > r->nstep) return AEROSERV_ERR_OUT_OF_RANGE;
    *row = r->hist[step - 1];
    return AEROSERV_OK;
}

aeroserv_status aeroserv_forced_get_step_convergence(const aeroserv_forced *r, long step, aeroserv_step_convergence *sc)
{
    if (!r || !sc) return AEROSERV_ERR_INVALID_ARG;
    if (step < 1 || step > r->nstep) return AEROSERV_ERR_OUT_OF_RANGE;
    return aeroserv__stepconv_copy(&r->conv[step - 1], sc);
}

/* Fourier projection of one load over the n samples of a cycle at omega tau. */
static void harmonic(const aeroserv_forced_row *rows, size_t n, size_t off, double omega, double ref_phase,
                     aeroserv_forced_harmonic *out)
{
    double s0 = 0, ss = 0, sc = 0;
    for (size_t j = 0; j < n; j++) {
        double v;
        memcpy(&v, (const char *)&rows[j] + off, sizeof v);
        const double wt = omega * rows[j].t;
        s0 += v;
        ss += v * sin(wt);
        sc += v * cos(wt);
    }
    out->mean = s0 / (double)n;
    const double a = 2.0 * ss / (double)n, b = 2.0 * sc / (double)n;
    out->amplitude = hypot(a, b);
    double ph = atan2(b, a) - ref_phase;
    out->phase = fmod(ph + 3.0 * PI, 2.0 * PI) - PI;
}

aeroserv_status aeroserv_forced_get_cycle(const aeroserv_forced *r, long cycle, aeroserv_forced_cycle *out)
{
    if (!r || !out || out->struct_size < offsetof(aeroserv_forced_cycle, ch) + sizeof out->ch)
        return AEROSERV_ERR_INVALID_ARG;
    if (cycle < 0 || !r->spc || (cycle + 1) * r->spc > r->nstep) return AEROSERV_ERR_OUT_OF_RANGE;
    const aeroserv_forced_params *p = &r->p;
    /* the phase reference: the first of alpha, h, beta that moves */
    double ref = 0;
    int which = 0;
    if (p->alpha1 != 0) {
        ref = p->alpha1 > 0 ? 0 : PI;
    } else if (p->h1 != 0) {
        ref = p->phase_h + (p->h1 > 0 ? 0 : PI);
        which = 1;
    } else if (p->beta1 != 0) {
        ref = p->phase_beta + (p->beta1 > 0 ? 0 : PI);
        which = 2;
    }
    aeroserv_forced_cycle c;
    memset(&c, 0, sizeof c);
    c.struct_size = out->struct_size;
    c.cycle = cycle;
    c.reference = which;
    const aeroserv_forced_row *rows = r->hist + (size_t)(cycle * r->spc);
    const size_t n = (size_t)r->spc;
    harmonic(rows, n, offsetof(aeroserv_forced_row, cl), p->omega, ref, &c.cl);
    harmonic(rows, n, offsetof(aeroserv_forced_row, cm), p->omega, ref, &c.cm);
    harmonic(rows, n, offsetof(aeroserv_forced_row, ch), p->omega, ref, &c.ch);
    memcpy(out, &c, out->struct_size < sizeof c ? out->struct_size : sizeof c);
    return AEROSERV_OK;
}
