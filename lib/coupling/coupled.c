/* The coupled fluid-structure-mesh system. */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/common_internal.h"
#include "coupled_internal.h"
#include "coupled_setup.h"
#include "halving.h"
#include "stepconv.h"
#include "aeroserv/coupled.h"
#include "aeroserv/deform.h"
#include "aeroserv/structure.h"

void aeroserv_coupled_params_init(aeroserv_coupled_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->scheme = AEROSERV_COUPLED_DUAL; /* the program's defaults (since 0.3; 0.1-0.2: explicit, 100 inner) */
    p->pivot_x = 0.4;
    p->hinge_x = 0.75;
    p->dual_max_inner = AEROSERV__DUAL_MAX_INNER;
    p->dual_orders = AEROSERV__DUAL_ORDERS;
    p->dual_scheme = AEROSERV__DUAL_SCHEME;
    p->dual_cfl = 1000.0;
    p->dual_passes = 1;
    p->dual_start = AEROSERV_DUAL_START_EXTRAPOLATED;
    p->dual_halvings = AEROSERV__DUAL_HALVINGS;
}

long aeroserv_coupled_get_unconverged(const aeroserv_coupled *c) { return c ? c->unconverged : 0; }

long aeroserv_coupled_get_halved(const aeroserv_coupled *c) { return c ? c->halved : 0; }

long aeroserv_coupled_get_spring_unconverged(const aeroserv_coupled *c) { return c ? c->spring_unconverged : 0; }

int aeroserv_coupled_last_step_converged(const aeroserv_coupled *c) { return c && !c->last_unconverged; }

aeroserv_status aeroserv_coupled_get_step_convergence(const aeroserv_coupled *c, aeroserv_step_convergence *sc)
{
    if (!c) return AEROSERV_ERR_INVALID_ARG;
    return aeroserv__stepconv_copy(&c->last_conv, sc);
}

void aeroserv_coupled_destroy(aeroserv_coupled *c)
{
    if (!c) return;
    free(c->gx);
    free(c);
}


const char *aeroserv_coupled_last_error(const aeroserv_coupled *c) { return c ? c->err.text : ""; }

/* alpha, h/b, beta of a structural state at a flap value for 2-DOF */
static void motion_of(const aeroserv_coupled *c, const double *x, double beta2, double *al, double *h, double *be)
{
    *h = x[0];
    *al = x[1];
    *be = c->n == 3 ? x[2] : beta2;
}

/* Move the grid to a structural position and the flow's reference points with it. */
static aeroserv_status place(aeroserv_coupled *c, const double *x, double beta2, double *gx, double *gy)
{
    double al, h, be;
    motion_of(c, x, beta2, &al, &h, &be);
    aeroserv_status st = AEROSERV_OK;
    /* dual time moves the grid once per large step: converge the flap springs then */
    if (c->scheme == AEROSERV_COUPLED_DUAL && be != 0) {
        st = aeroserv_deformer_solve_springs(c->def, be, 1e-10, 100000, NULL);
        if (st == AEROSERV_ERR_NOT_CONVERGED) {
            c->spring_unconverged++; /* counted and logged; the last sweep's displacements are used */
            aeroserv__log(&c->err, AEROSERV_LOG_WARNING, "coupled: step %ld: %s", c->nstep + 1,
                          aeroserv_deformer_last_error(c->def));
            st = AEROSERV_OK;
        }
        if (st != AEROSERV_OK) return aeroserv__fail(&c->err, st, "coupled: %s", aeroserv_deformer_last_error(c->def));
    }
    st = aeroserv_deformer_step(c->def, al, h, be, gx, gy, c->nn);
    if (st != AEROSERV_OK)
        return aeroserv__fail(&c->err, st, "coupled: %s", aeroserv_deformer_last_error(c->def));
    double ca = cos(al), sa = sin(al);
    double dx = c->hx - c->px, dy = c->hy - c->py;
    const double hc = 0.5 * h; /* chords */
    double hx = c->px + dx * ca + dy * sa, hy = c->py - dx * sa + dy * ca - hc;
    return aeroserv_flow_set_reference_points(c->flow, c->px, c->py - hc, hx, hy);
}

static void loads_of(const aeroserv_flow *f, aeroserv_structure_loads *sl)
{
    aeroserv_flow_loads L;
    aeroserv_flow_get_loads(f, &L);
    sl->cl = L.cl;
    sl->cm = L.cm;
    sl->ch = L.ch;
}

aeroserv_status aeroserv_coupled_create(const aeroserv_coupled_params *p, aeroserv_coupled **out)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    if (!p || p->struct_size < offsetof(aeroserv_coupled_params, error_text_size) + sizeof(size_t))
        return AEROSERV_ERR_INVALID_ARG;
    aeroserv__err_init(&e, p->log, p->log_user);
    /* fields appended since 0.1 take their defaults when the caller's struct ends before them */
    aeroserv_coupled_params pp;
    aeroserv_coupled_params_init(&pp);
    memcpy(&pp, p, p->struct_size < sizeof pp ? p->struct_size : sizeof pp);
    p = &pp;
    aeroserv_status st;
    if (!p->flow || !p->structure || !p->deformer) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "coupled: flow, structure and deformer are all required");
        goto fail;
    }
    if (!(isfinite(p->dt) && p->dt > 0)) {
        st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, "dt", "coupled: dt = %g: must be > 0", p->dt);
        goto fail;
    }
    if (p->scheme != AEROSERV_COUPLED_EXPLICIT && p->scheme != AEROSERV_COUPLED_DUAL) {
        st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, "scheme", "coupled: scheme = %d: unknown", p->scheme);
        goto fail;
    }
    if (p->dual_max_inner < 1 || !(p->dual_orders > 0)) {
        st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, p->dual_max_inner < 1 ? "dual_max_inner" : "dual_orders",
                                  "coupled: dual_max_inner = %d, dual_orders = %g: out of range",
                            p->dual_max_inner, p->dual_orders);
        goto fail;
    }
    if (p->dual_start != AEROSERV_DUAL_START_PREVIOUS && p->dual_start != AEROSERV_DUAL_START_EXTRAPOLATED) {
        st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, "dual_start", "coupled: dual_start = %d: unknown",
                                  p->dual_start);
        goto fail;
    }
    if (p->dual_halvings < 0 || p->dual_halvings > AEROSERV__MAX_HALVINGS) {
        st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, "dual_halvings",
                                  "coupled: dual_halvings = %d: out of range (0 to %d)", p->dual_halvings,
                                  AEROSERV__MAX_HALVINGS);
        goto fail;
    }
    if (p->dual_passes < 1 || p->dual_passes > 8) {
        st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, "dual_passes",
                                  "coupled: dual_passes = %d: out of range (1 to 8)", p->dual_passes);
        goto fail;
    }
    if ((p->dual_scheme != AEROSERV_STEADY_LUSGS && p->dual_scheme != AEROSERV_STEADY_NEWTON) || !(p->dual_cfl > 0)) {
        st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, !(p->dual_cfl > 0) ? "dual_cfl" : "dual_scheme",
                                  "coupled: dual_scheme = %d, dual_cfl = %g: out of range",
                            p->dual_scheme, p->dual_cfl);
        goto fail;
    }
    /* what the three handles must agree on, each given to two of them */
    {
        const double mf = aeroserv_flow_get_mach(p->flow), ms = aeroserv_structure_get_mach(p->structure);
        if (fabs(mf - ms) > 1e-12 * fmax(1.0, fabs(mf))) {
            st = aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE,
                                "coupled: the flow is at mach = %.15g, the structure was made for mach = %.15g "
                                "(its omega_alpha = 2 M / U): give both the same Mach number",
                                mf, ms);
            goto fail;
        }
        double dpx = 0, dpy = 0, dhx = 0, dhy = 0;
        aeroserv_deformer_get_points(p->deformer, &dpx, &dpy, &dhx, &dhy);
        if (!aeroserv__same_point(dpx, dpy, p->pivot_x, p->pivot_y)) {
            st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, "pivot_x",
                                "coupled: pivot_x = %.15g, pivot_y = %.15g (the elastic axis), but the deformer "
                                "pivots about (%.15g, %.15g): give both the same point",
                                p->pivot_x, p->pivot_y, dpx, dpy);
            goto fail;
        }
        if (!aeroserv__same_point(dhx, dhy, p->hinge_x, p->hinge_y)) {
            st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, "hinge_x",
                                "coupled: hinge_x = %.15g, hinge_y = %.15g, but the deformer's hinge is (%.15g, "
                                "%.15g): give both the same point",
                                p->hinge_x, p->hinge_y, dhx, dhy);
            goto fail;
        }
    }
    if (p->scheme == AEROSERV_COUPLED_EXPLICIT) {
        /* the explicit scheme carries the structure in its five stages: its fastest mode must
         * lie well inside their stability limit on the imaginary axis (|z| < 2 kept) */
        double om[3] = {0, 0, 0};
        const int nd = aeroserv_structure_get_ndof(p->structure);
        const double wa = aeroserv_structure_get_omega_alpha(p->structure);
        if (aeroserv_structure_get_frequencies(p->structure, om, NULL) == AEROSERV_OK &&
            om[nd - 1] * wa * p->dt > 2.0) {
            st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, "dt",
                                      "coupled: dt = %g: the structure's fastest mode (omega/omega_alpha = %g, omega "
                                      "dt = %.3g) is beyond the explicit scheme's stability: a smaller dt, or the dual "
                                      "scheme",
                                      p->dt, om[nd - 1], om[nd - 1] * wa * p->dt);
            goto fail;
        }
    }
    aeroserv_coupled *c = calloc(1, sizeof *c);
    if (!c) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "coupled: out of memory");
        goto fail;
    }
    c->last_conv.struct_size = sizeof c->last_conv;
    c->err = e;
    c->flow = p->flow;
    c->st = p->structure;
    c->def = p->deformer;
    c->scheme = p->scheme;
    c->dt = p->dt;
    c->px = p->pivot_x;
    c->py = p->pivot_y;
    c->hx = p->hinge_x;
    c->hy = p->hinge_y;
    c->dual_max_inner = p->dual_max_inner;
    c->dual_orders = p->dual_orders;
    c->dual_scheme = p->dual_scheme;
    c->dual_cfl = p->dual_cfl;
    c->dual_passes = p->dual_passes;
    c->dual_start = p->dual_start;
    c->dual_halvings = p->dual_halvings;
    c->sb = 1.0;
    c->n = aeroserv_structure_get_ndof(c->st);
    c->nn = aeroserv_flow_get_n_nodes(p->flow);
    c->gx = aeroserv__malloc_array(2 * c->nn, sizeof(double));
    if (!c->gx) {
        free(c);
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "coupled: out of memory");
        goto fail;
    }
    c->gy = c->gx + c->nn;
    *out = c;
    double zero[3] = {0, 0, 0};
    st = aeroserv_coupled_set_state(c, zero, zero);
    if (st != AEROSERV_OK) {
        aeroserv__export_error(&c->err, p->error_text, p->error_text_size);
        aeroserv_coupled_destroy(c);
        *out = NULL;
        return st;
    }
    return AEROSERV_OK;
fail:
    aeroserv__export_error(&e, p ? p->error_text : NULL, p ? p->error_text_size : 0);
    if (p) aeroserv__export_field(&e, p->error_field);
    return st;
}

aeroserv_status aeroserv_coupled_set_state(aeroserv_coupled *c, const double *q, const double *qdot)
{
    if (!c || !q || !qdot) return AEROSERV_ERR_INVALID_ARG;
    for (int i = 0; i < c->n; i++) {
        if (!isfinite(q[i]) || !isfinite(qdot[i]))
            return aeroserv__fail(&c->err, AEROSERV_ERR_OUT_OF_RANGE, "coupled: state component %d not finite", i);
        c->xs[i] = q[i];
        c->xs[c->n + i] = qdot[i];
    }
    c->prev_level = 0;
    c->broken = 0;
    aeroserv_flow *f = c->flow;
    aeroserv_status st = place(c, c->xs, c->beta1, c->gx, c->gy);
    if (st != AEROSERV_OK) return st;
    st = aeroserv_flow_set_grid(f, c->gx, c->gy, c->nn); /* the grid jumps there */
    if (st != AEROSERV_OK) return aeroserv__fail(&c->err, st, "coupled: %s", aeroserv_flow_last_error(f));
    return AEROSERV_OK;
}

aeroserv_status aeroserv_coupled_add_velocity(aeroserv_coupled *c, const double *dqdot)
{
    if (!c || !dqdot) return AEROSERV_ERR_INVALID_ARG;
    for (int i = 0; i < c->n; i++) c->xs[c->n + i] += dqdot[i];
    c->prev_level = 0; /* the BDF2 history no longer holds */
    return AEROSERV_OK;
}

aeroserv_status aeroserv_coupled_get_state(const aeroserv_coupled *c, double *q, double *qdot)
{
    if (!c) return AEROSERV_ERR_INVALID_ARG;
    for (int i = 0; i < c->n; i++) {
        if (q) q[i] = c->xs[i];
        if (qdot) qdot[i] = c->xs[c->n + i];
    }
    return AEROSERV_OK;
}

aeroserv_status aeroserv_coupled_set_flap(aeroserv_coupled *c, double beta)
{
    if (!c) return AEROSERV_ERR_INVALID_ARG;
    if (!isfinite(beta)) return aeroserv__fail(&c->err, AEROSERV_ERR_OUT_OF_RANGE, "coupled: flap angle not finite");
    c->beta1 = beta;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_coupled_get_flap(const aeroserv_coupled *c, double *beta)
{
    if (!c || !beta) return AEROSERV_ERR_INVALID_ARG;
    *beta = c->n == 3 ? c->xs[2] : c->beta0;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_coupled_set_servo(aeroserv_coupled *c, const double now[2], const double next[2])
{
    if (!c || !now || !next) return AEROSERV_ERR_INVALID_ARG;
    if (!aeroserv_structure_has_servo(c->st))
        return aeroserv__fail(&c->err, AEROSERV_ERR_STATE, "coupled: set_servo: the structure has no servo (flap_servo)");
    if (!(isfinite(now[0]) && isfinite(now[1]) && isfinite(next[0]) && isfinite(next[1])))
        return aeroserv__fail(&c->err, AEROSERV_ERR_OUT_OF_RANGE, "coupled: servo reference not finite");
    memcpy(c->sv0, now, sizeof c->sv0);
    memcpy(c->sv1, next, sizeof c->sv1);
    return AEROSERV_OK;
}

/* The servo reference at the fraction s of the step (linear), into r; NULL without a servo
 * (the structure reads its beta argument only then: a 2-DOF model reads three values). */
static const double *servo_at(const aeroserv_coupled *c, double s, double r[2])
{
    if (!aeroserv_structure_has_servo(c->st)) return NULL;
    for (int i = 0; i < 2; i++) r[i] = c->sv0[i] + s * (c->sv1[i] - c->sv0[i]);
    return r;
}

/* Explicit monolithic stage: structure from the previous stage's loads, grid moved. */
static aeroserv_status explicit_stage(void *user, int stage, double t, const aeroserv_flow *f, double *x, double *y)
{
    (void)t;
    aeroserv_coupled *c = user;
    int m = 2 * c->n, k = stage - 1;
    aeroserv_structure_loads sl;
    loads_of(f, &sl);
    double d[6], sv[2];
    /* the stage's state is the previous stage's, at the fraction alpha_{k-1} of the step */
    const double *ref = servo_at(c, k == 0 ? 0.0 : aeroserv__rk5_alpha[k - 1], sv);
    aeroserv_structure_get_derivative(c->st, c->xsk, &sl, ref, d);
    for (int i = 0; i < m; i++) c->xsk[i] = c->xs0[i] + aeroserv__rk5_alpha[k] * c->dt * d[i];
    double beta2 = c->beta0 + aeroserv__rk5_alpha[k] * (c->beta1 - c->beta0);
    return place(c, c->xsk, beta2, x, y);
}

static aeroserv_status bdf_solve(aeroserv_coupled *c, const aeroserv_structure_loads *sl, double *out);

/* Dual time: stage 0 the predicted structure's grid; stage k > 0 (coupling pass k + 1) the
 * structure corrected with the loads of the pass just converged. */
static aeroserv_status dual_motion(void *user, int stage, double t, const aeroserv_flow *f, double *x, double *y)
{
    (void)t;
    aeroserv_coupled *c = user;
    if (stage > 0) {
        aeroserv_structure_loads sl;
        loads_of(f, &sl);
        aeroserv_status st = bdf_solve(c, &sl, c->xsk);
        if (st != AEROSERV_OK) return st;
    }
    /* a 2-DOF flap moves linearly from beta0 to beta1 over the step */
    const double beta = c->sb == 1.0 ? c->beta1 : c->beta0 + c->sb * (c->beta1 - c->beta0);
    return place(c, c->xsk, beta, x, y);
}

/* The (sub)step's size: (sb - sa) dt (dt itself for a whole step). */
static double step_size(const aeroserv_coupled *c) { return (c->sb - c->sa) * c->dt; }

/* BDF step of the linear structure with the loads sl and the servo at the (sub)step's end:
 * (a I - h A) x = b x^n - c x^{n-1} + h g, into out. The coefficients are the flow's
 * (variable-step BDF2 where the last step had another size, docs/theory.md §7.7). */
static aeroserv_status bdf_solve(aeroserv_coupled *c, const aeroserv_structure_loads *sl, double *out)
{
    int m = 2 * c->n;
    double A[36], g[6], e[6], col[6], rhs[6], sv[2];
    lapack_int piv[6];
    double zero[6] = {0, 0, 0, 0, 0, 0};
    aeroserv_structure_get_derivative(c->st, zero, sl, servo_at(c, c->sb, sv), g); /* loads, servo at the end */
    const double h = step_size(c);
    double ca, cb, cc;
    aeroserv__bdf_coefficients(h, c->prev_level > 0 ? ldexp(c->dt, 1 - c->prev_level) : 0.0, &ca, &cb, &cc);
    for (int j = 0; j < m; j++) {
        memset(e, 0, sizeof e);
        e[j] = 1.0;
        aeroserv_structure_get_derivative(c->st, e, NULL, NULL, col);
        for (int i = 0; i < m; i++) A[i * m + j] = (i == j ? ca : 0.0) - h * col[i];
    }
    for (int i = 0; i < m; i++)
        rhs[i] = (cc != 0 ? cb * c->xs[i] - cc * c->xsm1[i] : c->xs[i]) + h * g[i];
    lapack_int info = LAPACKE_dgesv(LAPACK_ROW_MAJOR, m, 1, A, m, piv, rhs, 1);
    if (info != 0)
        return aeroserv__fail(&c->err, AEROSERV_ERR_LAPACK, "coupled: structural BDF solve failed (info %d)", (int)info);
    memcpy(out, rhs, (size_t)m * sizeof(double));
    return AEROSERV_OK;
}

/* BDF corrector: the (sub)step with the loads of its end, the levels shifted; depth: the
 * halvings of the (sub)step. */
static aeroserv_status bdf_correct(aeroserv_coupled *c, const aeroserv_structure_loads *sl, int depth)
{
    double x[6];
    aeroserv_status st = bdf_solve(c, sl, x);
    if (st != AEROSERV_OK) return st;
    memcpy(c->xsm1, c->xs, sizeof c->xs);
    memcpy(c->xs, x, (size_t)(2 * c->n) * sizeof(double));
    c->prev_level = 1 + depth;
    return AEROSERV_OK;
}

/* What the dual (sub)steps of one step did together. */
typedef struct dual_tally {
    aeroserv_coupled *c;
    int inner;       /* inner iterations, of the attempts redone too */
    double orders;   /* the least drop of the (sub)steps taken */
} dual_tally;

/* One dual-time (sub)step over [sa, sb] of the step (an aeroserv__substep_fn, halving.h):
 * the structure predicted, the flow's inner iterations on the predicted grid, the structure
 * corrected. */
static aeroserv_status dual_substep(void *user, double sa, double sb, int depth, int on_cap, int *capped)
{
    dual_tally *t = user;
    aeroserv_coupled *c = t->c;
    c->sa = sa;
    c->sb = sb;
    const double h = step_size(c);
    memcpy(c->xsk, c->xs, sizeof c->xs);
    aeroserv_status st;
    aeroserv_structure_loads sl;
    loads_of(c->flow, &sl);
    if (aeroserv_structure_has_servo(c->st)) {
        /* a servo may be stiff (omega_s dt >> 1), where the Taylor predictor below is
         * unbounded: predict by the BDF step itself, the loads of now held */
        st = bdf_solve(c, &sl, c->xsk);
        if (st != AEROSERV_OK) return st;
    } else {
        /* predictor q + h q' + h^2/2 q'' with the loads of now */
        double d[6];
        aeroserv_structure_get_derivative(c->st, c->xs, &sl, NULL, d);
        for (int i = 0; i < c->n; i++) {
            c->xsk[i] = c->xs[i] + h * c->xs[c->n + i] + 0.5 * h * h * d[c->n + i];
            c->xsk[c->n + i] = c->xs[c->n + i] + h * d[c->n + i];
        }
    }
    aeroserv_flow_dual_opts o;
    aeroserv_flow_dual_opts_init(&o);
    o.max_inner = c->dual_max_inner;
    o.orders = c->dual_orders;
    o.scheme = c->dual_scheme;
    o.cfl = c->dual_cfl;
    o.passes = c->dual_passes;
    o.start = c->dual_start;
    o.on_cap = on_cap;
    aeroserv_flow_dual_report r;
    st = aeroserv_flow_step_dual(c->flow, h, dual_motion, c, &o, &r);
    t->inner += r.inner;
    if (st == AEROSERV_ERR_NOT_CONVERGED && on_cap == AEROSERV_DUAL_CAP_UNDO) return st; /* not taken */
    if (st != AEROSERV_OK) {
        if (c->err.text[0] == '\0' || c->err.status != st)
            aeroserv__fail(&c->err, st, "coupled: %s", aeroserv_flow_last_error(c->flow));
        return st;
    }
    *capped = !r.converged;
    if (r.orders < t->orders) t->orders = r.orders;
    loads_of(c->flow, &sl);
    return bdf_correct(c, &sl, depth);
}

aeroserv_status aeroserv_coupled_step(aeroserv_coupled *c)
{
    if (!c) return AEROSERV_ERR_INVALID_ARG;
    if (c->broken)
        return aeroserv__fail(&c->err, AEROSERV_ERR_STATE,
                              "coupled: step %ld failed after halves of it were taken (t = %g): set the state or "
                              "read a checkpoint before stepping on",
                              c->nstep + 1, aeroserv_flow_get_time(c->flow));
    int m = 2 * c->n;
    aeroserv_status st;
    memcpy(c->xs0, c->xs, sizeof c->xs);
    memcpy(c->xsk, c->xs, sizeof c->xs);
    c->rep.inner = 0;
    c->rep.inner_orders = 0;
    if (c->scheme == AEROSERV_COUPLED_EXPLICIT) {
        st = aeroserv_flow_step(c->flow, c->dt, explicit_stage, c);
        if (st != AEROSERV_OK) {
            memcpy(c->xs, c->xs0, sizeof c->xs);
            if (c->err.text[0] == '\0' || c->err.status != st)
                aeroserv__fail(&c->err, st, "coupled: %s", aeroserv_flow_last_error(c->flow));
            return st;
        }
        memcpy(c->xs, c->xsk, (size_t)m * sizeof(double));
        c->last_conv.inner = 0;
        c->last_conv.orders = 0;
        c->last_conv.at_cap = 0;
        c->last_conv.halved = 0;
        c->last_conv.entropy_redone = 0;
    } else {
        dual_tally t = {c, 0, HUGE_VAL};
        const long halved0 = c->halved, entropy0 = aeroserv_flow_get_entropy_redo_total(c->flow);
        aeroserv__halving hv = {dual_substep, &t, c->flow, c->dual_halvings, &c->halved, &c->err, "coupled",
                                c->nstep + 1, 0};
        const double t0 = aeroserv_flow_get_time(c->flow);
        st = aeroserv__halving_step(&hv);
        c->sa = 0.0;
        c->sb = 1.0;
        if (st != AEROSERV_OK) {
            /* halves taken before the failure: the system is inside the step */
            if (aeroserv_flow_get_time(c->flow) != t0) c->broken = 1;
            return st;
        }
        c->rep.inner = t.inner;
        c->rep.inner_orders = t.orders;
        c->last_unconverged = hv.capped > 0;
        if (hv.capped > 0) c->unconverged++; /* the step counts once */
        c->last_conv.inner = t.inner;
        c->last_conv.orders = t.orders;
        c->last_conv.at_cap = hv.capped > 0;
        c->last_conv.halved = (int)(c->halved - halved0);
        c->last_conv.entropy_redone = (int)(aeroserv_flow_get_entropy_redo_total(c->flow) - entropy0);
    }
    c->last_conv.known = 1;
    c->beta0 = c->beta1;
    memcpy(c->sv0, c->sv1, sizeof c->sv0);
    c->nstep++;
    c->rep.step = c->nstep;
    c->rep.time = aeroserv_flow_get_time(c->flow);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_coupled_get_report(const aeroserv_coupled *c, aeroserv_coupled_report *r)
{
    if (!c || !r) return AEROSERV_ERR_INVALID_ARG;
    *r = c->rep;
    r->time = aeroserv_flow_get_time(c->flow);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_coupled_get_loads(const aeroserv_coupled *c, aeroserv_flow_loads *loads)
{
    if (!c || !loads) return AEROSERV_ERR_INVALID_ARG;
    return aeroserv_flow_get_loads(c->flow, loads);
}

aeroserv_status aeroserv_coupled_get_displacement(const aeroserv_coupled *c, double x_station, double *z)
{
    if (!c || !z) return AEROSERV_ERR_INVALID_ARG;
    *z = -0.5 * c->xs[0] - (x_station - c->px) * c->xs[1];
    return AEROSERV_OK;
}

aeroserv_status aeroserv_coupled_get_acceleration(const aeroserv_coupled *c, double x_station, double *acc)
{
    if (!c || !acc) return AEROSERV_ERR_INVALID_ARG;
    aeroserv_structure_loads sl;
    loads_of(c->flow, &sl);
    double d[6], sv[2];
    aeroserv_structure_get_derivative(c->st, c->xs, &sl, servo_at(c, 0.0, sv), d);
    *acc = -0.5 * d[c->n] - (x_station - c->px) * d[c->n + 1];
    return AEROSERV_OK;
}

aeroserv_status aeroserv__coupled_create_about(aeroserv_flow *flow, aeroserv_structure *structure,
                                               aeroserv_deformer *deformer, const aeroserv__coupled_run *run,
                                               char *err, size_t n, const char **field, aeroserv_coupled **out)
{
    aeroserv_coupled_params cp;
    aeroserv_coupled_params_init(&cp);
    cp.flow = flow;
    cp.structure = structure;
    cp.deformer = deformer;
    cp.scheme = run->scheme;
    cp.dt = run->dt;
    if (deformer) aeroserv_deformer_get_points(deformer, &cp.pivot_x, &cp.pivot_y, &cp.hinge_x, &cp.hinge_y);
    cp.dual_max_inner = run->dual_max_inner;
    cp.dual_orders = run->dual_orders;
    cp.dual_scheme = run->dual_scheme;
    cp.dual_cfl = run->dual_cfl;
    cp.dual_passes = run->dual_passes > 0 ? run->dual_passes : 1;
    cp.dual_start = run->dual_start;
    cp.dual_halvings = run->dual_halvings;
    cp.log = run->log;
    cp.log_user = run->log_user;
    cp.error_text = err;
    cp.error_text_size = n;
    cp.error_field = field;
    return aeroserv_coupled_create(&cp, out);
}
