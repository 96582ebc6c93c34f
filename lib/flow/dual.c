/* Dual time stepping: BDF2 in physical time (BDF1 on the first step; of variable step
 * where the step changes), pseudo-time
 * iterations by LU-SGS or RK5. On a moving grid the grid fluxes are the BDF2 combination
 * (3 S(n->n+1) - S(n-1->n)) / (2 dt) of the swept areas, whose sums are exactly the
 * BDF2 derivative of the dual areas V^{n+1} = V^n + sum S(n->n+1): the discrete geometric
 * conservation law holds for the implicit scheme too. */
#include <math.h>
#include <string.h>

#include "flow_internal.h"

void aeroserv_flow_dual_opts_init(aeroserv_flow_dual_opts *o)
{
    if (!o) return;
    memset(o, 0, sizeof *o);
    o->struct_size = sizeof *o;
    o->max_inner = 100;
    o->orders = 2.0;
    o->scheme = AEROSERV_STEADY_LUSGS;
    o->cfl = 1000.0;
    o->omega = 1.0;
    o->krylov_max = 30;
    o->krylov_tol = 0.05;
    o->passes = 1;
    o->mg_levels = 0;
    o->mg_cycle = 1;
    o->start = AEROSERV_DUAL_START_EXTRAPOLATED;
    o->floor = 1.0;
    o->on_cap = AEROSERV_DUAL_CAP_KEEP;
}

/* The start of a step's inner iterations (docs/theory.md §7.4): w^n extrapolated to t_{n+1}
 * through the last two or three time levels (quadratic where the last two steps had this
 * step's size, linear where only the last one had). Returns 0 where there is no history. */
static int extrapolate(aeroserv_flow *f, double dt)
{
    const size_t nn = f->nn;
    if (!(f->dt_prev > 0)) return 0;
    const double r = dt / f->dt_prev;
    const int quad = fabs(f->dt_prev - dt) <= 1e-12 * dt && fabs(f->dt_prev2 - dt) <= 1e-12 * dt;
    for (int q = 0; q < AEROSERV__NV; q++) {
        double *w = f->w[q];
        const double *w1 = f->wm1[q], *w2 = f->wm2[q];
        if (quad)
            for (size_t i = 0; i < nn; i++) w[i] = 3.0 * (w[i] - w1[i]) + w2[i];
        else
            for (size_t i = 0; i < nn; i++) w[i] += r * (w[i] - w1[i]);
    }
    return 1;
}

/* p/rho^gamma of node i */
static inline double entropy_at(double g, double *const w[AEROSERV__NV], long i)
{
    const double r = w[0][i], mx = w[1][i], my = w[2][i];
    return (g - 1.0) * (w[3][i] - 0.5 * (mx * mx + my * my) / r) / pow(r, g);
}

/* The least entropy p/rho^gamma of a state over the freestream's (docs/theory.md §7.3); the
 * lowest node of the least in *at when at is not NULL. */
static double entropy_min(const aeroserv_flow *f, double *const w[AEROSERV__NV], long *at)
{
    const double g = f->gamma;
    const long nn = (long)f->nn;
    double m = HUGE_VAL;
    const int nt = aeroserv__flow_threads(f);
    (void)nt;
    AEROSERV__OMP(omp parallel for num_threads(nt) schedule(static) reduction(min : m))
    for (long i = 0; i < nn; i++) {
        const double s = entropy_at(g, w, i);
        if (s < m) m = s;
    }
    if (at) {
        long i = 0;
        while (i < nn - 1 && entropy_at(g, w, i) != m) i++;
        *at = i;
    }
    return m / (f->pinf / pow(f->winf[0], g));
}

/* The largest |R_rho| / V over the nodes (the max norm of what aeroserv__flow_rms_density
 * measures). */
static double max_density_residual(const aeroserv_flow *f)
{
    double m = 0;
    for (size_t i = 0; i < f->nn; i++) {
        const double q = fabs(f->res[0][i]) / f->vol[i];
        if (q > m) m = q;
    }
    return m;
}

/* Put the grid of t_{n+1} from the motion callback (stage) in place: swept areas S(n->n+1)
 * from the step's start, the dual areas V^{n+1}, the normals of the new grid, the BDF2
 * grid fluxes. AEROSERV_OK, the callback's failure, or BAD_MESH (a folded dual cell). */
static aeroserv_status place_grid(aeroserv_flow *f, aeroserv_flow_motion_fn motion, void *user, int stage, double t,
                                  double ca, double cc)
{
    const size_t nn = f->nn;
    memcpy(f->xs, f->x, nn * sizeof(double));
    memcpy(f->ys, f->y, nn * sizeof(double));
    aeroserv_status st = motion(user, stage, t, f, f->xs, f->ys);
    if (st != AEROSERV_OK) {
        if (f->err.text[0] == '\0' || f->err.status != st)
            aeroserv__fail(&f->err, st, "dual step: the motion callback failed: %s", aeroserv_strerror(st));
        return st;
    }
    aeroserv__flow_metrics(f, f->x0, f->y0, f->xs, f->ys); /* se, sw = S(n->n+1); vol = V^{n+1} */
    memcpy(f->x, f->xs, nn * sizeof(double));
    memcpy(f->y, f->ys, nn * sizeof(double));
    f->moving = 1;
    for (size_t i = 0; i < nn; i++) {
        if (!(f->vol[i] > 0))
            return aeroserv__fail(&f->err, AEROSERV_ERR_BAD_MESH,
                                  "dual step: moved grid folds at node %zu (%.6g, %.6g): dual area %.3g", i, f->x[i],
                                  f->y[i], f->vol[i]);
    }
    /* keep S(n->n+1) for the next step, combine with S(n-1->n) for BDF2 */
    memcpy(f->se_now, f->se, f->ne * sizeof(double));
    memcpy(f->sw_now_wall, f->wall.sw, f->wall.n * sizeof(double));
    memcpy(f->sw_now_far, f->far.sw, f->far.n * sizeof(double));
    /* the spatial residual of BDF2 lives at t_{n+1}: normals of the new grid (any
     * closed set of normals keeps uniform flow exact); dual areas stay the GCL ones */
    memcpy(f->xs, f->vol, nn * sizeof(double));
    aeroserv__flow_metrics(f, NULL, NULL, f->x, f->y);
    memcpy(f->vol, f->xs, nn * sizeof(double));
    memcpy(f->wall.sw, f->sw_now_wall, f->wall.n * sizeof(double));
    memcpy(f->far.sw, f->sw_now_far, f->far.n * sizeof(double));
    if (cc != 0) { /* BDF2: a S(n->n+1) - c S(n-1->n), the BDF2 derivative of V */
        for (size_t k = 0; k < f->ne; k++) f->se[k] = ca * f->se_now[k] - cc * f->se_prev[k];
        for (size_t k = 0; k < f->wall.n; k++) f->wall.sw[k] = ca * f->sw_now_wall[k] - cc * f->sw_prev_wall[k];
        for (size_t k = 0; k < f->far.n; k++) f->far.sw[k] = ca * f->sw_now_far[k] - cc * f->sw_prev_far[k];
    }
    return AEROSERV_OK;
}

/* Put back the flow of the step's start (w0, x0, y0, vol0, the metrics of that grid and the
 * moment and hinge points, which the motion callback moved: ref0): a step that failed, or
 * one that stopped at its cap and is to be redone (on_cap undo). The time levels were not
 * shifted yet. The swept areas and grid fluxes are left zero: the next step computes its
 * own. */
static void undo_step(aeroserv_flow *f, int moved_before, const double ref0[4])
{
    const size_t nn = f->nn;
    f->ref_x = ref0[0];
    f->ref_y = ref0[1];
    f->hinge_x = ref0[2];
    f->hinge_y = ref0[3];
    f->nu_hold = 0;
    aeroserv__flow_copy_state(f->w, f->w0, nn);
    memcpy(f->x, f->x0, nn * sizeof(double));
    memcpy(f->y, f->y0, nn * sizeof(double));
    aeroserv__flow_metrics(f, NULL, NULL, f->x, f->y);
    memcpy(f->vol, f->vol0, nn * sizeof(double));
    f->moving = moved_before;
}

/* R* = (a V w - b Vn wn + c Vm1 wm1)/dt + R - G/dt into f->res (moving: G in f->tmp). */
static void unsteady_residual(aeroserv_flow *f, double *const wv[AEROSERV__NV], double dt, double a, double b,
                              double c, int moving)
{
    const size_t nn = f->nn;
    const double idt = 1.0 / dt;
    const int nt = aeroserv__flow_threads(f);
    (void)nt;
    for (int q = 0; q < AEROSERV__NV; q++) {
        double *R = f->res[q];
        const double *w = wv[q], *wn = f->w0[q], *wm = f->wm1[q], *G = f->tmp[q];
        AEROSERV__OMP(omp parallel for num_threads(nt) schedule(static))
        for (size_t i = 0; i < nn; i++) {
            double tder = a * f->vol[i] * w[i] - b * f->vol0[i] * wn[i];
            if (c != 0) tder += c * f->volm1[i] * wm[i];
            R[i] += tder * idt;
            if (moving) R[i] -= G[i] * idt;
        }
    }
}

void aeroserv__flow_eval(aeroserv_flow *f, double *const w[AEROSERV__NV], const aeroserv__flow_sys *sys)
{
    aeroserv__flow_primitives(f, w);
    aeroserv__flow_residual_jst(f, w, sys->inv_tau);
    if (sys->dt > 0) unsteady_residual(f, w, sys->dt, sys->ca, sys->cb, sys->cc, sys->grid_terms);
}

aeroserv_status aeroserv_flow_step_dual(aeroserv_flow *f, double dt, aeroserv_flow_motion_fn motion, void *user,
                                        const aeroserv_flow_dual_opts *opts, aeroserv_flow_dual_report *rep)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    if (!(isfinite(dt) && dt > 0))
        return aeroserv__fail(&f->err, AEROSERV_ERR_INVALID_ARG, "dual step: dt = %g: must be > 0", dt);
    aeroserv_flow_dual_opts o;
    aeroserv_flow_dual_opts_init(&o);
    if (opts) {
        size_t n = opts->struct_size < sizeof o ? opts->struct_size : sizeof o;
        memcpy(&o, opts, n);
        o.struct_size = sizeof o;
    }
    if (o.max_inner < 1 || !(o.orders > 0) || !(o.cfl > 0) || !(o.omega >= 1 && o.omega <= 4) ||
        (o.scheme != AEROSERV_STEADY_LUSGS && o.scheme != AEROSERV_STEADY_RK5 && o.scheme != AEROSERV_STEADY_NEWTON) ||
        o.krylov_max < 1 || o.krylov_max > 200 || !(o.krylov_tol > 0 && o.krylov_tol < 1) || o.passes < 1 ||
        o.passes > 8 || o.mg_levels < 0 || o.mg_levels > 8 || o.mg_cycle < 1 || o.mg_cycle > 2 ||
        (o.start != AEROSERV_DUAL_START_PREVIOUS && o.start != AEROSERV_DUAL_START_EXTRAPOLATED) ||
        !(o.floor >= 0 && isfinite(o.floor)) || (o.on_cap != AEROSERV_DUAL_CAP_KEEP && o.on_cap != AEROSERV_DUAL_CAP_UNDO))
        return aeroserv__fail(&f->err, AEROSERV_ERR_OUT_OF_RANGE,
                              "dual step: options out of range (max_inner %d, orders %g, cfl %g, omega %g, scheme %d, "
                              "krylov_max %d, krylov_tol %g, passes %d, mg_levels %d, mg_cycle %d, start %d, floor %g, "
                              "on_cap %d)",
                              o.max_inner, o.orders, o.cfl, o.omega, o.scheme, o.krylov_max, o.krylov_tol, o.passes,
                              o.mg_levels, o.mg_cycle, o.start, o.floor, o.on_cap);
    if (o.mg_levels > 0 && o.scheme != AEROSERV_STEADY_RK5) {
        aeroserv_status ms = aeroserv__flow_mg_build(f, o.mg_levels);
        if (ms != AEROSERV_OK) return ms;
    }
    aeroserv_status st = AEROSERV_OK;
    const size_t nn = f->nn;
    /* BDF2, of variable step where the previous step had another size */
    double ca, cb, cc;
    const int bdf2 = aeroserv__bdf_coefficients(dt, f->dt_prev, &ca, &cb, &cc) == 2;
    const int moved_before = f->moving;
    const double ref0[4] = {f->ref_x, f->ref_y, f->hinge_x, f->hinge_y};
    if (!motion && f->moving) {
        /* a grid that moved before and stays now: static metrics of where it is */
        aeroserv__flow_metrics(f, NULL, NULL, f->x, f->y);
        f->moving = 0;
    }
    aeroserv__flow_copy_state(f->w0, f->w, nn);
    memcpy(f->x0, f->x, nn * sizeof(double));
    memcpy(f->y0, f->y, nn * sizeof(double));
    memcpy(f->vol0, f->vol, nn * sizeof(double));
    const int moving = motion != NULL;
    if (moving) {
        st = place_grid(f, motion, user, 0, f->time + dt, ca, cc);
        if (st == AEROSERV_ERR_BAD_MESH) goto restore;
        if (st != AEROSERV_OK) return st;
    } else {
        memset(f->se_now, 0, f->ne * sizeof(double));
        memset(f->sw_now_wall, 0, f->wall.n * sizeof(double));
        memset(f->sw_now_far, 0, f->far.n * sizeof(double));
    }
    if (f->jst_switch != AEROSERV_JST_SWITCH_CURRENT) {
        /* the switch of the extrapolation of w^n to t_{n+1} (held: or w^n's where larger),
         * held over the step's inner iterations (docs/theory.md §7.3) */
        aeroserv__flow_switch_held(f, f->w, f->wm1, f->dt_prev > 0 ? dt / f->dt_prev : 0.0,
                                   f->jst_switch == AEROSERV_JST_SWITCH_HELD);
        f->nu_hold = 1;
    }
    /* the round-off floor of the residual (docs/theory.md §7.6): no iteration gets below it */
    const double res_floor = aeroserv__flow_roundoff_floor(f, f->w, o.floor, (ca + cb + cc) / dt);
    /* If the previous step moved the grid but this one does not, the BDF2 grid term of the
     * previous interval is still owed: treat it as moving with zero new swept areas. */
    int grid_terms = moving;
    if (!moving && bdf2) {
        double any = 0;
        for (size_t k = 0; k < f->ne; k++) any += fabs(f->se_prev[k]);
        if (any > 0) {
            grid_terms = 1;
            for (size_t k = 0; k < f->ne; k++) f->se[k] = -cc * f->se_prev[k];
            for (size_t k = 0; k < f->wall.n; k++) f->wall.sw[k] = -cc * f->sw_prev_wall[k];
            for (size_t k = 0; k < f->far.n; k++) f->far.sw[k] = -cc * f->sw_prev_far[k];
        }
    }
    const double inv_tau = grid_terms ? 1.0 / dt : 0.0;
    const aeroserv__flow_sys sys = {dt, ca, cb, cc, grid_terms, inv_tau};
    int mg = o.mg_levels > 0 && o.scheme != AEROSERV_STEADY_RK5;
    if (mg) aeroserv__flow_mg_geometry(f);
    const aeroserv__nk_opts nko = {o.krylov_max, o.krylov_tol};
    aeroserv_flow_dual_report r = {0, 0, 0, bdf2 ? 2 : 1};
    /* A state that turns non-physical inside the inner iterations (a strong transient met
     * with the large pseudo-time steps) is not the end of the step: the iterations restart
     * from w^n with the pseudo-time CFL number ten times smaller, up to three times; a
     * Newton-Krylov step that still fails (or meets a singular ILU pivot) is done again by
     * LU-SGS, and only then the step fails, the state of its start kept. */
    double cfl_scale = 1.0;
    int spent = 0, pass = 0, fresh = 1; /* fresh: the first attempt (no restart, no fallback) */
    int entropy_redo = 0;               /* the step is being redone with the switch raised */
    double entropy_orders = 0;          /* the orders of its first, converged state */
    if (0) {
    by_lusgs: /* Newton-Krylov failed: the step again from w^n by LU-SGS */
        o.scheme = AEROSERV_STEADY_LUSGS;
        o.max_inner *= 20; /* LU-SGS needs some 50 times Newton-Krylov's iterations (theory.md §7.3) */
        f->nk_fallbacks++;
        cfl_scale = 1.0;
        aeroserv__flow_copy_state(f->w, f->w0, nn);
    }
retry:;
    double res0 = 0, res_prev = 0, nk_cfl = o.cfl, nk_floor = o.cfl, res_best = 0;
    int nk_bad = 0, predicted = 0;
    double max0 = 0;
    if (fresh && pass == 0 && o.start == AEROSERV_DUAL_START_EXTRAPOLATED && o.scheme != AEROSERV_STEADY_RK5) {
        /* the residual of w^n stays the reference of the orders; the iterations start from
         * the extrapolation where both its RMS and its largest density residual are below
         * those of w^n (docs/theory.md §7.4) */
        aeroserv__flow_eval(f, f->w, &sys);
        const double rn = aeroserv__flow_rms_density(f);
        res0 = rn > 0 ? rn : 1e-300;
        max0 = max_density_residual(f);
        predicted = extrapolate(f, dt);
    }
    fresh = 0;
    for (int it = 1; it <= o.max_inner; it++) {
        if (o.scheme != AEROSERV_STEADY_RK5) {
            aeroserv__flow_eval(f, f->w, &sys);
            double res = aeroserv__flow_rms_density(f);
            if (it == 1 && predicted && !(res < res0 && max_density_residual(f) < max0)) {
                /* no better than w^n: start there */
                aeroserv__flow_copy_state(f->w, f->w0, nn);
                aeroserv__flow_eval(f, f->w, &sys);
                res = res0;
                predicted = 0;
            }
            if (it == 1 && !predicted) res0 = res > 0 ? res : 1e-300;
            r.inner = it;
            r.orders = res > 0 ? log10(res0 / res) : 20.0;
            if (((it > 1 || predicted) && r.orders >= o.orders) || res <= res_floor) {
                r.converged = 1;
                r.inner = it - 1;
                break;
            }
            if (o.scheme == AEROSERV_STEADY_NEWTON) {
                aeroserv__nk_stats ns;
                if (it == 1 || res < res_best) { /* the iterate of least residual so far */
                    res_best = res;
                    st = aeroserv__flow_nk_keep(f, o.krylov_max);
                    if (st != AEROSERV_OK) goto restore;
                }
                /* switched evolution relaxation from the previous iteration: the CFL number
                 * follows the residual's fall (at most doubling) and falls back, never below
                 * the floor, when the residual grows; after an iteration whose GMRES stalled
                 * (linear residual above half its start) or whose update was cut below 10 %,
                 * the CFL number and the floor are divided by 4 (docs/theory.md §7.1) */
                if (it == 1) nk_cfl = nk_floor = o.cfl * cfl_scale;
                else if (nk_bad) {
                    nk_cfl /= 4;
                    if (nk_cfl < 1e-3 * o.cfl * cfl_scale) nk_cfl = 1e-3 * o.cfl * cfl_scale;
                    if (nk_cfl < nk_floor) nk_floor = nk_cfl;
                } else {
                    double ratio = res > 0 ? res_prev / res : 2.0;
                    nk_cfl *= ratio < 2.0 ? ratio : 2.0;
                    if (nk_cfl < nk_floor) nk_cfl = nk_floor;
                    if (nk_cfl > 1e4 * o.cfl) nk_cfl = 1e4 * o.cfl;
                }
                res_prev = res;
                st = aeroserv__flow_nk_iterate(f, &sys, nk_cfl, &nko, &ns);
                if (st == AEROSERV_ERR_NOT_CONVERGED) { /* a singular ILU pivot */
                    st = AEROSERV_OK;
                    spent += it;
                    goto by_lusgs;
                }
                if (st != AEROSERV_OK) goto restore;
                f->krylov_total += ns.krylov;
                nk_bad = ns.lin_drop > 0.5 || ns.update_scale < 0.1;
            } else {
                aeroserv__flow_lusgs_update(f, o.cfl * cfl_scale, o.omega, ca / dt);
                if (mg) aeroserv__flow_mg_correct(f, &sys, o.cfl * cfl_scale, o.omega, o.mg_cycle);
            }
        } else {
            /* RK5 in pseudo time, the physical time term treated point-implicitly */
            aeroserv__flow_copy_state(f->dw, f->w, nn); /* dw (unused by RK): w at the start of the inner step */
            int rk_done = 0;
            for (int k = 0; k < 5; k++) {
                aeroserv__flow_primitives(f, f->w);
                if (k < 2) aeroserv__flow_dissipation(f, f->w, inv_tau);
                if (k == 0)
                    for (size_t i = 0; i < nn; i++) f->dtl[i] = cfl_scale * f->cfl * f->vol[i] / f->lam[i];
                aeroserv__flow_residual(f, f->w, inv_tau);
                unsteady_residual(f, f->w, dt, ca, cb, cc, grid_terms);
                if (k == 0) {
                    double res = aeroserv__flow_rms_density(f);
                    if (it == 1) res0 = res > 0 ? res : 1e-300;
                    r.inner = it;
                    r.orders = res > 0 ? log10(res0 / res) : 20.0;
                    rk_done = (it > 1 && r.orders >= o.orders) || res <= res_floor;
                }
                if (rk_done) break;
                for (int q = 0; q < AEROSERV__NV; q++) {
                    double *w = f->w[q];
                    const double *ws = f->dw[q], *R = f->res[q];
                    for (size_t i = 0; i < nn; i++) {
                        double at = aeroserv__rk5_alpha[k] * f->dtl[i];
                        w[i] = ws[i] - at * R[i] / (f->vol[i] * (1.0 + at * ca / dt));
                    }
                }
            }
            if (rk_done) {
                r.converged = 1;
                r.inner = it - 1;
                aeroserv__flow_copy_state(f->w, f->dw, nn);
                break;
            }
        }
        long bad = aeroserv__flow_find_bad(f, f->w);
        if (bad >= 0) {
            if (cfl_scale > 0.002) {
                spent += it;
                cfl_scale *= 0.1;
                aeroserv__flow_copy_state(f->w, f->w0, nn);
                goto retry;
            }
            if (o.scheme == AEROSERV_STEADY_NEWTON) {
                spent += it;
                goto by_lusgs;
            }
            st = aeroserv__flow_breakdown(f, bad, f->w);
            goto restore;
        }
    }
    if (o.scheme == AEROSERV_STEADY_NEWTON && !r.converged && res_best > 0) {
        /* At the cap the step ends on its iterate of least residual, not on its last: the
         * Newton iterations are not monotone (docs/theory.md §7.1). The orders reported are
         * those of the state kept. */
        aeroserv__flow_eval(f, f->w, &sys);
        double res = aeroserv__flow_rms_density(f);
        if (!(res <= res_best)) {
            aeroserv__flow_nk_restore(f);
            aeroserv__flow_eval(f, f->w, &sys);
            res = res_best;
        }
        r.orders = res > 0 ? log10(res0 / res) : 20.0;
    }
    if (moving && pass + 1 < o.passes) {
        /* the next pass: the grid of t_{n+1} again, from this pass's flow (strong coupling) */
        pass++;
        spent += r.inner;
        r.converged = 0;
        st = place_grid(f, motion, user, pass, f->time + dt, ca, cc);
        if (st != AEROSERV_OK) goto restore;
        if (mg) aeroserv__flow_mg_geometry(f);
        goto retry;
    }
    if (entropy_redo && !r.converged) {
        /* the redo did not converge: the step keeps its first state, converged */
        aeroserv__flow_copy_state(f->w, f->w_lost, nn);
        aeroserv__flow_eval(f, f->w, &sys);
        r.converged = 1;
        r.orders = entropy_orders;
        spent += r.inner; /* the redo's iterations count */
        r.inner = 0;
    } else if (r.converged && f->nu_hold && !entropy_redo) {
        /* A converged state whose least entropy fell far below the freestream's and the step
         * start's is not a solution of the flow but an expansion shock (entropy cannot fall in
         * inviscid flow from a uniform state), which the held switch, blind to the iterate,
         * can let the inner iterations converge to at a strong expansion: the step is done
         * again from w^n with the held switch raised to that state's own switch where larger
         * (dissipation where its pressure jumps; the switch still held, so Newton-Krylov's
         * residual stays smooth). The redo is kept if it converges, the first state if it
         * does not. docs/theory.md §7.3. */
        const double smin = entropy_min(f, f->w, NULL);
        int lost = smin < AEROSERV__ENTROPY_FLOOR && smin < AEROSERV__ENTROPY_DROP * entropy_min(f, f->w0, NULL);
        if (!lost && f->entropy_fail_inject > 0) { /* fault injection of the tests */
            f->entropy_fail_inject--;
            lost = 1;
        }
        if (lost) {
            long at = 0;
            entropy_min(f, f->w, &at);
            aeroserv__log(&f->err, AEROSERV_LOG_DEBUG,
                          "dual step to t = %.6g: the state's entropy fell to %.3g of the freestream's at node %ld "
                          "(%.4f, %.4f), an expansion shock: redone with the switch raised to that state's",
                          f->time + dt, smin, at, f->x[at], f->y[at]);
            aeroserv__flow_copy_state(f->w_lost, f->w, nn);
            entropy_orders = r.orders;
            entropy_redo = 1;
            f->entropy_redos++;
            aeroserv__flow_switch_raise(f, f->w);
            if (f->entropy_redo_fail_inject > 0) { /* fault injection of the tests */
                f->entropy_redo_fail_inject--;
                o.max_inner = 1;
            }
            spent += r.inner;
            r.converged = 0;
            aeroserv__flow_copy_state(f->w, f->w0, nn);
            goto retry;
        }
    }
    r.inner += spent;
    if (!r.converged && o.on_cap == AEROSERV_DUAL_CAP_UNDO) {
        /* the caller redoes it (smaller steps): the flow of the step's start, nothing shifted */
        undo_step(f, moved_before, ref0);
        if (rep) *rep = r;
        return AEROSERV_ERR_NOT_CONVERGED;
    }
    /* shift the time levels */
    aeroserv__flow_copy_state(f->wm2, f->wm1, nn);
    f->dt_prev2 = f->dt_prev;
    aeroserv__flow_copy_state(f->wm1, f->w0, nn);
    memcpy(f->volm1, f->vol0, nn * sizeof(double));
    memcpy(f->se_prev, f->se_now, f->ne * sizeof(double));
    memcpy(f->sw_prev_wall, f->sw_now_wall, f->wall.n * sizeof(double));
    memcpy(f->sw_prev_far, f->sw_now_far, f->far.n * sizeof(double));
    f->dt_prev = dt;
    f->time += dt;
    f->nu_hold = 0;
    if (rep) *rep = r;
    return AEROSERV_OK;
restore:
    undo_step(f, moved_before, ref0);
    if (rep) *rep = r;
    return st;
}
