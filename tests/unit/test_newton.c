/* Unit tests of the Newton-Krylov inner solver (lib/flow/newton.c): the assembled
 * first-order Jacobian against central differences of the residual it linearises, the
 * block ILU(0) on a manufactured problem, Newton-Krylov steady and dual-time convergence on
 * a coarse mesh within a fixed number of iterations, agreement with LU-SGS, bad options. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aeroserv/aeroserv.h"
#include "aeroserv/flow.h"
#include "mesh/mesh_internal.h"
#include "flow/flow_internal.h"
#include "mesh_rig.h"

static aeroserv_flow *make_flow_w(const aeroserv_mesh *m, double mach, double alpha, double w)
{
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.mach = mach;
    fp.alpha_deg = alpha;
    fp.jst_smoothing = w;
    aeroserv_flow *f = NULL;
    assert_int_equal(aeroserv_flow_create(&fp, &f), AEROSERV_OK);
    return f;
}

static aeroserv_flow *make_flow(const aeroserv_mesh *m, double mach, double alpha)
{
    return make_flow_w(m, mach, alpha, 0.0);
}

/* deterministic pseudo-random numbers in [-1, 1] */
static double rnd(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 4503599627370496.0 - 1.0;
}

/* A non-uniform state: the freestream with smooth and random perturbations. */
static void perturb(aeroserv_flow *f, uint64_t *s)
{
    for (size_t i = 0; i < f->nn; i++) {
        double bump = 0.05 * sin(3.0 * f->x[i]) * cos(2.0 * f->y[i]);
        f->w[0][i] *= 1.0 + bump + 0.01 * rnd(s);
        f->w[1][i] += 0.05 * rnd(s);
        f->w[2][i] += 0.05 * rnd(s) + bump;
        f->w[3][i] *= 1.0 + 0.5 * bump + 0.01 * rnd(s);
    }
}

/* ---- the assembled first-order Jacobian against central differences ---- */
static void check_jacobian(int grid_terms)
{
    aeroserv_mesh *m = gen_mesh("NACA0012", 24, 6);
    aeroserv_flow *f = make_flow(m, 0.7, 2.0);
    uint64_t seed = 12345;
    perturb(f, &seed);
    const size_t nn = f->nn, n4 = 4 * nn;
    aeroserv__flow_sys sys = {0.2, 1.5, 2.0, 0.5, grid_terms, grid_terms ? 1.0 / 0.2 : 0.0};
    if (grid_terms) { /* swept areas of some grid motion */
        for (size_t k = 0; k < f->ne; k++) f->se[k] = 1e-3 * rnd(&seed) * sqrt(f->enx[k] * f->enx[k] + f->eny[k] * f->eny[k]);
        for (size_t q = 0; q < f->wall.n; q++) f->wall.sw[q] = 1e-3 * rnd(&seed);
        for (size_t q = 0; q < f->far.n; q++) f->far.sw[q] = 1e-3 * rnd(&seed);
    }
    /* spectral radii, pressure switch of the base state (the frozen coefficients) */
    aeroserv__flow_eval(f, f->w, &sys);
    double *x = malloc(n4 * sizeof(double)), *ax = malloc(n4 * sizeof(double));
    double *rp = malloc(n4 * sizeof(double)), *rm = malloc(n4 * sizeof(double));
    double *wb[4], *wp[4];
    for (int c = 0; c < 4; c++) {
        wb[c] = malloc(nn * sizeof(double));
        wp[c] = malloc(nn * sizeof(double));
        memcpy(wb[c], f->w[c], nn * sizeof(double));
    }
    for (size_t q = 0; q < n4; q++) x[q] = rnd(&seed) * (q % 4 == 3 ? 1.0 : 0.3);
    assert_int_equal(aeroserv__flow_nk_assemble_check(f, &sys, x, ax, 0), AEROSERV_OK);
    const double h = 1e-6;
    for (int sgn = 0; sgn < 2; sgn++) {
        for (size_t i = 0; i < nn; i++)
            for (int c = 0; c < 4; c++) wp[c][i] = wb[c][i] + (sgn ? -h : h) * x[4 * i + c];
        aeroserv__flow_first_order_residual(f, &sys, wp, wb, sgn ? rm : rp);
    }
    double en = 0, an = 0, emax = 0;
    for (size_t q = 0; q < n4; q++) {
        double fd = (rp[q] - rm[q]) / (2 * h);
        en += (fd - ax[q]) * (fd - ax[q]);
        an += ax[q] * ax[q];
        if (fabs(fd - ax[q]) > emax) emax = fabs(fd - ax[q]);
    }
    double rel = sqrt(en / an);
    print_message("first-order Jacobian (grid terms %d): |J x - FD| / |J x| = %.3e (largest entry error %.3e)\n",
                  grid_terms, rel, emax);
    assert_true(rel <= 1e-6);
    /* ---- block ILU(0) on the manufactured problem A x = b ---- */
    /* with a dominant physical-time term (dt small) ILU(0) of A is close to A^-1 */
    double e1 = 0, xn = 0;
    for (size_t q = 0; q < n4; q++) xn += x[q] * x[q];
    aeroserv__flow_sys small = sys;
    small.dt = 1e-4;
    assert_int_equal(aeroserv__flow_nk_assemble_check(f, &small, x, ax, 0), AEROSERV_OK);
    assert_int_equal(aeroserv__flow_nk_assemble_check(f, &small, ax, rp, 1), AEROSERV_OK);
    e1 = 0;
    for (size_t q = 0; q < n4; q++) e1 += (rp[q] - x[q]) * (rp[q] - x[q]);
    print_message("block ILU(0) on A x = b (dt 1e-4): |x - M^-1 b| / |x| = %.3e\n", sqrt(e1 / xn));
    assert_true(sqrt(e1 / xn) < 1e-3);
    for (int c = 0; c < 4; c++) {
        free(wb[c]);
        free(wp[c]);
    }
    free(x);
    free(ax);
    free(rp);
    free(rm);
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
}

static void jacobian_fixed(void **state)
{
    (void)state;
    check_jacobian(0);
}

static void jacobian_moving(void **state)
{
    (void)state;
    check_jacobian(1);
}

/* A steady solve from the freestream with options o: its status, report, loads and GMRES
 * iterations. */
static aeroserv_status solve_with(const aeroserv_mesh *m, double mach, double alpha, double w,
                                  const aeroserv_flow_steady_opts *o, aeroserv_flow_steady_report *r,
                                  aeroserv_flow_loads *L, long *krylov)
{
    aeroserv_flow *f = make_flow_w(m, mach, alpha, w);
    aeroserv_status st = aeroserv_flow_solve_steady(f, o, r);
    aeroserv_flow_get_loads(f, L);
    if (krylov) *krylov = aeroserv_flow_get_krylov_total(f);
    aeroserv_flow_destroy(f);
    return st;
}

/* The same by one scheme (max_iter 0: the default). */
static aeroserv_status solve_steady(const aeroserv_mesh *m, double mach, double alpha, double w, int scheme,
                                    double orders, int max_iter, aeroserv_flow_steady_report *r,
                                    aeroserv_flow_loads *L, long *krylov)
{
    aeroserv_flow_steady_opts o;
    aeroserv_flow_steady_opts_init(&o);
    o.scheme = scheme;
    o.orders = orders;
    if (max_iter > 0) o.max_iter = max_iter;
    return solve_with(m, mach, alpha, w, &o, r, L, krylov);
}

/* ---- steady convergence: subsonic lifting flow on a coarse mesh ---- */
static void steady_newton(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 48, 12);
    aeroserv_flow_steady_report rn, rl;
    aeroserv_flow_loads a, b;
    long kry = 0;
    assert_int_equal(solve_steady(m, 0.5, 2.0, 0.0, AEROSERV_STEADY_NEWTON, 10, 80, &rn, &a, &kry), AEROSERV_OK);
    assert_int_equal(solve_steady(m, 0.5, 2.0, 0.0, AEROSERV_STEADY_LUSGS, 10, 0, &rl, &b, NULL), AEROSERV_OK);
    print_message("steady M 0.5 alpha 2: Newton-Krylov %d iterations (%ld GMRES), LU-SGS %d; Cl %.8f / %.8f\n",
                  rn.iterations, kry, rl.iterations, a.cl, b.cl);
    assert_true(rn.converged && rn.orders >= 10);
    assert_true(fabs(a.cl - b.cl) < 1e-7 && fabs(a.cm - b.cm) < 1e-7 && fabs(a.cd - b.cd) < 1e-7);
    aeroserv_mesh_destroy(m);
}

/* A steady LU-SGS solve (multigrid levels mg) finished by Newton-Krylov after `after` orders,
 * at most nk_max Newton-Krylov iterations. */
static aeroserv_status solve_finish(const aeroserv_mesh *m, double mach, double alpha, int mg, double after, int nk_max,
                                    aeroserv_flow_steady_report *r, aeroserv_flow_loads *L, long *krylov)
{
    aeroserv_flow_steady_opts o;
    aeroserv_flow_steady_opts_init(&o);
    o.mg_levels = mg;
    o.newton_after = after;
    if (nk_max > 0) o.newton_max_iter = nk_max;
    return solve_with(m, mach, alpha, 0.0, &o, r, L, krylov);
}

/* ---- steady: LU-SGS (single grid and multigrid) finished by Newton-Krylov ---- */
static void steady_newton_finish(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 48, 12);
    aeroserv_flow_steady_report rl, rf, rm, rg;
    aeroserv_flow_loads a, b, c, d;
    long k0 = 0, kf = 0, km = 0, kg = 0;
    assert_int_equal(solve_finish(m, 0.5, 2.0, 0, 0.0, 0, &rl, &a, &k0), AEROSERV_OK);
    assert_int_equal(solve_finish(m, 0.5, 2.0, 0, 3.0, 0, &rf, &b, &kf), AEROSERV_OK);
    assert_int_equal(solve_finish(m, 0.5, 2.0, 2, 3.0, 0, &rm, &c, &km), AEROSERV_OK);
    /* Newton-Krylov given up after one iteration: LU-SGS goes on and converges */
    assert_int_equal(solve_finish(m, 0.5, 2.0, 0, 3.0, 1, &rg, &d, &kg), AEROSERV_OK);
    print_message("steady M 0.5 alpha 2, 10 orders: LU-SGS %d iterations; then Newton-Krylov after 3 orders %d "
                  "(%ld GMRES), with multigrid %d (%ld GMRES); Newton-Krylov given up after one: %d (%ld GMRES); Cl "
                  "%.9f / %.9f / %.9f / %.9f\n",
                  rl.iterations, rf.iterations, kf, rm.iterations, km, rg.iterations, kg, a.cl, b.cl, c.cl, d.cl);
    assert_int_equal(k0, 0);
    assert_true(rf.converged && rf.orders >= 10 && rm.converged && rm.orders >= 10 && rg.converged);
    assert_true(kf > 0 && km > 0 && kg > 0);
    /* Newton-Krylov converges the rest in far fewer iterations than LU-SGS */
    assert_true(rf.iterations < rl.iterations / 2 && rm.iterations < rl.iterations / 2);
    assert_true(rg.iterations > rf.iterations);
    const aeroserv_flow_loads *all[3] = {&b, &c, &d};
    for (int q = 0; q < 3; q++)
        assert_true(fabs(all[q]->cl - a.cl) < 1e-7 && fabs(all[q]->cd - a.cd) < 1e-7 && fabs(all[q]->cm - a.cm) < 1e-7);
    aeroserv_mesh_destroy(m);
}

/* ---- dual time: a step of a pitching grid converges within a fixed number of iterations ---- */
typedef struct pitch {
    double amp, omega;
    const double *xi, *yi;
} pitch;

static aeroserv_status pitch_motion(void *user, int stage, double t, const aeroserv_flow *flow, double *x, double *y)
{
    (void)stage;
    (void)flow;
    const pitch *p = user;
    size_t n = ((const aeroserv_flow *)flow)->nn;
    double a = p->amp * sin(p->omega * t), ca = cos(a), sa = sin(a);
    for (size_t i = 0; i < n; i++) {
        double dx = p->xi[i] - 0.25, dy = p->yi[i];
        x[i] = 0.25 + ca * dx + sa * dy;
        y[i] = -sa * dx + ca * dy;
    }
    return AEROSERV_OK;
}

static void dual_newton(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 48, 12);
    aeroserv_flow *f[2] = {make_flow(m, 0.5, 0.0), make_flow(m, 0.5, 0.0)};
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 8;
    for (int s = 0; s < 2; s++) assert_int_equal(aeroserv_flow_solve_steady(f[s], &so, NULL), AEROSERV_OK);
    pitch p = {2.0 * 3.14159265358979323846 / 180.0, 0.2, f[0]->xi, f[0]->yi};
    const double dt = 2.0 * 3.14159265358979323846 / p.omega / 32.0;
    int worst = 0, lusgs_total = 0, nk_total = 0;
    for (int n = 0; n < 8; n++) {
        for (int s = 0; s < 2; s++) {
            aeroserv_flow_dual_opts o;
            aeroserv_flow_dual_opts_init(&o);
            o.orders = 5;
            o.max_inner = 4000;
            if (s == 0) {
                o.scheme = AEROSERV_STEADY_NEWTON;
                o.cfl = 30;
            }
            aeroserv_flow_dual_report r;
            assert_int_equal(aeroserv_flow_step_dual(f[s], dt, pitch_motion, &p, &o, &r), AEROSERV_OK);
            if (!r.converged) print_error("step %d, %s: %d iterations, %.2f orders\n", n, s ? "LU-SGS" : "Newton", r.inner, r.orders);
            assert_true(r.converged);
            if (s == 0) {
                nk_total += r.inner;
                if (r.inner > worst) worst = r.inner;
            } else {
                lusgs_total += r.inner;
            }
        }
    }
    aeroserv_flow_loads a, b;
    aeroserv_flow_get_loads(f[0], &a);
    aeroserv_flow_get_loads(f[1], &b);
    print_message("dual time, 8 steps of a pitching grid to 5 orders: Newton-Krylov %d iterations (at most %d per "
                  "step), LU-SGS %d; Cl %.7f / %.7f\n",
                  nk_total, worst, lusgs_total, a.cl, b.cl);
    assert_true(worst <= 25);
    /* both solved the same equations to 5 orders */
    assert_true(fabs(a.cl - b.cl) < 1e-4 && fabs(a.cm - b.cm) < 1e-4);
    for (int s = 0; s < 2; s++) aeroserv_flow_destroy(f[s]);
    aeroserv_mesh_destroy(m);
}

/* ---- the inner iterations start from the extrapolated state ---- */
/* NACA 0012 at M 0.5 pitching 2 deg, 32 steps per period, 16 steps, each scheme started
 * from w^n and from the extrapolation (docs/theory.md §7.4): the first step (no history)
 * is the same bit for bit; the extrapolated start needs fewer iterations; at 10 orders
 * both starts end on the same discrete solution. */
static void extrapolated_start(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 48, 12);
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 10;
    so.max_iter = 20000;
    for (int scheme = 0; scheme < 2; scheme++) {
        aeroserv_flow *f[2] = {make_flow(m, 0.5, 0.0), make_flow(m, 0.5, 0.0)};
        for (int s = 0; s < 2; s++) assert_int_equal(aeroserv_flow_solve_steady(f[s], &so, NULL), AEROSERV_OK);
        pitch p = {2.0 * 3.14159265358979323846 / 180.0, 0.2, f[0]->xi, f[0]->yi};
        const double dt = 2.0 * 3.14159265358979323846 / p.omega / 32.0;
        int total[2] = {0, 0};
        for (int n = 0; n < 16; n++) {
            for (int s = 0; s < 2; s++) {
                aeroserv_flow_dual_opts o;
                aeroserv_flow_dual_opts_init(&o);
                o.orders = 10;
                o.max_inner = scheme ? 20000 : 60;
                o.scheme = scheme ? AEROSERV_STEADY_LUSGS : AEROSERV_STEADY_NEWTON;
                if (!scheme) o.cfl = 30;
                o.start = s ? AEROSERV_DUAL_START_EXTRAPOLATED : AEROSERV_DUAL_START_PREVIOUS;
                aeroserv_flow_dual_report r;
                assert_int_equal(aeroserv_flow_step_dual(f[s], dt, pitch_motion, &p, &o, &r), AEROSERV_OK);
                assert_true(r.converged);
                total[s] += r.inner;
            }
            if (n == 0)
                for (int c = 0; c < 4; c++) assert_memory_equal(f[0]->w[c], f[1]->w[c], f[0]->nn * sizeof(double));
        }
        aeroserv_flow_loads a, b;
        aeroserv_flow_get_loads(f[0], &a);
        aeroserv_flow_get_loads(f[1], &b);
        print_message("%s, 16 dual steps to 10 orders: from w^n %d iterations, extrapolated %d; Cl %.12f / %.12f\n",
                      scheme ? "LU-SGS" : "Newton-Krylov", total[0], total[1], a.cl, b.cl);
        assert_true(total[1] < total[0]);
        assert_true(fabs(a.cl - b.cl) < 1e-8 && fabs(a.cm - b.cm) < 1e-8);
        for (int s = 0; s < 2; s++) aeroserv_flow_destroy(f[s]);
    }
    aeroserv_mesh_destroy(m);
}

/* ---- a capped step ends on its iterate of least residual ---- */
/* NACA 64A006 at M 0.8 turned 8 deg at once, one dual-time step of 0.3 to 12 orders,
 * capped at k = 1..20 Newton-Krylov iterations from the same start. The iterates are not
 * monotone here: the last iterate's residual after 11, 12 and 13 iterations (2.34, 2.29,
 * 2.22 orders) is worse than after 10 (2.85). */
static void capped_keeps_best(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA64A006", 48, 12);
    enum { KMAX = 20 };
    double orders[KMAX + 1];
    int dips = 0;
    for (int k = 1; k <= KMAX; k++) {
        aeroserv_flow *f = make_flow(m, 0.8, 0.0);
        aeroserv_flow_steady_opts so;
        aeroserv_flow_steady_opts_init(&so);
        so.orders = 8;
        assert_int_equal(aeroserv_flow_solve_steady(f, &so, NULL), AEROSERV_OK);
        /* the pitch reaches 8 deg at the step's end, t = 0.3: an impulsive start */
        pitch p = {8.0 * 3.14159265358979323846 / 180.0, 0.5 * 3.14159265358979323846 / 0.3, f->xi, f->yi};
        aeroserv_flow_dual_opts o;
        aeroserv_flow_dual_opts_init(&o);
        o.scheme = AEROSERV_STEADY_NEWTON;
        o.orders = 12;
        o.max_inner = k;
        aeroserv_flow_dual_report r;
        assert_int_equal(aeroserv_flow_step_dual(f, 0.3, pitch_motion, &p, &o, &r), AEROSERV_OK);
        assert_false(r.converged);
        orders[k] = r.orders;
        print_message("impulsive 8 deg, at most %2d Newton-Krylov iterations: %.3f orders\n", k, r.orders);
        if (k > 1 && orders[k] < orders[k - 1]) dips++;
        aeroserv_flow_destroy(f);
    }
    /* the returned state is the best of the first k iterates: never worse with more */
    assert_int_equal(dips, 0);
    aeroserv_mesh_destroy(m);
}

/* ---- robustness: a failing Newton-Krylov step is redone by LU-SGS ---- */
static void fallback_lusgs(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 48, 12);
    aeroserv_flow *f[3] = {make_flow(m, 0.5, 0.0), make_flow(m, 0.5, 0.0), make_flow(m, 0.5, 0.0)};
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 8;
    for (int s = 0; s < 3; s++) assert_int_equal(aeroserv_flow_solve_steady(f[s], &so, NULL), AEROSERV_OK);
    pitch p = {2.0 * 3.14159265358979323846 / 180.0, 0.2, f[0]->xi, f[0]->yi};
    const double dt = 2.0 * 3.14159265358979323846 / p.omega / 32.0;
    /* f[0]: Newton-Krylov, its second step's first iteration meets an (injected) singular
     * pivot; f[1]: Newton-Krylov, unhindered; f[2]: LU-SGS throughout */
    aeroserv_flow_dual_report r[3][3];
    for (int n = 0; n < 3; n++) {
        for (int s = 0; s < 3; s++) {
            aeroserv_flow_dual_opts o;
            aeroserv_flow_dual_opts_init(&o);
            o.orders = 6; /* well below the differences asserted at the end */
            o.max_inner = 2000;
            o.cfl = 30;
            o.scheme = s == 2 ? AEROSERV_STEADY_LUSGS : AEROSERV_STEADY_NEWTON;
            /* the redone step starts from w^n: so do all three, to solve the same equations
             * from the same start */
            o.start = AEROSERV_DUAL_START_PREVIOUS;
            if (s == 0 && n == 1) f[0]->nk_fail_inject = 1;
            assert_int_equal(aeroserv_flow_step_dual(f[s], dt, pitch_motion, &p, &o, &r[s][n]), AEROSERV_OK);
            assert_true(r[s][n].converged);
        }
    }
    assert_int_equal(f[0]->nk_fail_inject, 0);
    assert_int_equal(aeroserv_flow_get_fallback_total(f[0]), 1);
    assert_int_equal(aeroserv_flow_get_fallback_total(f[1]), 0);
    assert_int_equal(aeroserv_flow_get_fallback_total(f[2]), 0);
    /* the redone step spent its one failed iteration, then the LU-SGS iterations of the
     * step from the same start */
    print_message("fallback: step 2 by Newton-Krylov %d iterations; injected failure, redone by LU-SGS: %d (LU-SGS "
                  "alone from the same state would need about %d)\n",
                  r[1][1].inner, r[0][1].inner, r[2][1].inner);
    assert_true(r[0][1].inner > r[1][1].inner);
    /* all three solved the same equations to 6 orders */
    aeroserv_flow_loads a, b, c;
    aeroserv_flow_get_loads(f[0], &a);
    aeroserv_flow_get_loads(f[1], &b);
    aeroserv_flow_get_loads(f[2], &c);
    assert_true(fabs(a.cl - b.cl) < 1e-4 && fabs(a.cl - c.cl) < 1e-4);
    for (int s = 0; s < 3; s++) aeroserv_flow_destroy(f[s]);
    aeroserv_mesh_destroy(m);
}

/* ---- transonic: the smoothed JST switches (jst_smoothing) make Newton-Krylov converge ---- */
static void transonic_smoothed(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 64, 16);
    int its[2], lits[2];
    aeroserv_flow_loads L[2], Ll[2];
    for (int s = 0; s < 2; s++) {
        aeroserv_flow_steady_report r;
        const double w = s ? 0.1 : 0.0;
        aeroserv_status st = solve_steady(m, 0.8, 1.25, w, AEROSERV_STEADY_NEWTON, 8, 600, &r, &L[s], NULL);
        its[s] = st == AEROSERV_OK ? r.iterations : -1;
        /* LU-SGS, exact and smoothed: the scheme and not the solver sets the answer */
        assert_int_equal(solve_steady(m, 0.8, 1.25, w, AEROSERV_STEADY_LUSGS, 8, 0, &r, &Ll[s], NULL), AEROSERV_OK);
        lits[s] = r.iterations;
    }
    print_message("steady M 0.8 alpha 1.25, 64 x 16, 8 orders: Newton-Krylov %s exact JST, %d iterations smoothed "
                  "(w 0.1); LU-SGS %d / %d; Cl exact %.5f, smoothed %.5f (Newton) %.5f (LU-SGS)\n",
                  its[0] < 0 ? "not converged in 600 iterations" : "converged", its[1], lits[0], lits[1], Ll[0].cl,
                  L[1].cl, Ll[1].cl);
    assert_true(its[1] > 0 && its[1] <= 150);
    assert_true(fabs(L[1].cl - Ll[1].cl) < 1e-6 && fabs(L[1].cm - Ll[1].cm) < 1e-6);
    /* a small change of the scheme at the shocks (docs/theory.md §7.1) */
    assert_true(fabs(Ll[1].cl - Ll[0].cl) < 0.01 * fabs(Ll[0].cl));
    aeroserv_mesh_destroy(m);
}

/* ---- transonic dual time: the held JST switch (jst_switch) makes Newton-Krylov converge ---- */
static aeroserv_flow *make_flow_switch(const aeroserv_mesh *m, int sw)
{
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.mach = 0.8;
    fp.alpha_deg = 1.25;
    fp.jst_switch = sw;
    aeroserv_flow *f = NULL;
    assert_int_equal(aeroserv_flow_create(&fp, &f), AEROSERV_OK);
    return f;
}

static void transonic_held_switch(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 64, 16);
    /* 0: current switch, Newton-Krylov; 1: held, Newton-Krylov; 2: held, LU-SGS;
     * 3: extrapolated, Newton-Krylov; 4: current switch, LU-SGS (the exact scheme) */
    enum { NF = 5 };
    const int sw[NF] = {AEROSERV_JST_SWITCH_CURRENT, AEROSERV_JST_SWITCH_HELD, AEROSERV_JST_SWITCH_HELD,
                        AEROSERV_JST_SWITCH_EXTRAPOLATED, AEROSERV_JST_SWITCH_CURRENT};
    const int nk[NF] = {1, 1, 0, 1, 0};
    aeroserv_flow *f[NF];
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 8;
    for (int s = 0; s < NF; s++) {
        f[s] = make_flow_switch(m, sw[s]);
        assert_int_equal(aeroserv_flow_solve_steady(f[s], &so, NULL), AEROSERV_OK);
    }
    pitch p = {3.0 * 3.14159265358979323846 / 180.0, 0.2, f[0]->xi, f[0]->yi};
    const double dt = 2.0 * 3.14159265358979323846 / p.omega / 32.0;
    int total[NF] = {0}, worst[NF] = {0}, capped[NF] = {0};
    double cl[NF];
    for (int n = 0; n < 12; n++) {
        for (int s = 0; s < NF; s++) {
            aeroserv_flow_dual_opts o;
            aeroserv_flow_dual_opts_init(&o);
            o.orders = 4;
            o.max_inner = nk[s] ? 30 : 4000;
            o.scheme = nk[s] ? AEROSERV_STEADY_NEWTON : AEROSERV_STEADY_LUSGS;
            aeroserv_flow_dual_report r;
            assert_int_equal(aeroserv_flow_step_dual(f[s], dt, pitch_motion, &p, &o, &r), AEROSERV_OK);
            total[s] += r.inner;
            if (r.inner > worst[s]) worst[s] = r.inner;
            capped[s] += !r.converged;
        }
    }
    for (int s = 0; s < NF; s++) {
        aeroserv_flow_loads L;
        aeroserv_flow_get_loads(f[s], &L);
        cl[s] = L.cl;
    }
    print_message("transonic pitching, 12 dual steps to 4 orders (iterations, worst step, steps at the cap; Cl):\n"
                  "  current switch: Newton-Krylov %d, %d, %d (%.6f); LU-SGS %d, %d, %d (%.6f)\n"
                  "  held switch:    Newton-Krylov %d, %d, %d (%.6f); LU-SGS %d, %d, %d (%.6f)\n"
                  "  extrapolated:   Newton-Krylov %d, %d, %d (%.6f)\n",
                  total[0], worst[0], capped[0], cl[0], total[4], worst[4], capped[4], cl[4], total[1], worst[1],
                  capped[1], cl[1], total[2], worst[2], capped[2], cl[2], total[3], worst[3], capped[3], cl[3]);
    /* held: every step converges in a handful of Newton-Krylov iterations */
    assert_int_equal(capped[1], 0);
    assert_true(worst[1] <= 10);
    assert_int_equal(capped[3], 0);
    assert_true(worst[3] <= 10);
    assert_int_equal(capped[2], 0);
    assert_int_equal(capped[4], 0);
    /* the held scheme's answer is the solver's: LU-SGS on it agrees with Newton-Krylov */
    assert_true(fabs(cl[1] - cl[2]) < 1e-4);
    /* and it is a small change of the scheme: within 1 % of the exact scheme's Cl */
    assert_true(fabs(cl[1] - cl[4]) < 0.01 * fabs(cl[4]));
    assert_true(fabs(cl[3] - cl[4]) < 0.01 * fabs(cl[4]));
    /* a physical flow: no step lost entropy, none redone for it */
    for (int s = 0; s < NF; s++) assert_int_equal(aeroserv_flow_get_entropy_redo_total(f[s]), 0);
    for (int s = 0; s < NF; s++) aeroserv_flow_destroy(f[s]);
    aeroserv_mesh_destroy(m);
}

/* ---- a converged step that lost entropy is redone with the held switch raised ---- */
static void entropy_redo(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 64, 16);
    /* 0: its step's entropy check made to fail (a test hook): the step redone; 1: unhindered;
     * 2: the check made to fail and the redo allowed one iteration (a second hook): it does
     * not converge, and the step keeps its first state. All three the held switch. */
    aeroserv_flow *f[3];
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 8;
    for (int s = 0; s < 3; s++) {
        f[s] = make_flow_switch(m, AEROSERV_JST_SWITCH_HELD);
        assert_int_equal(aeroserv_flow_solve_steady(f[s], &so, NULL), AEROSERV_OK);
    }
    pitch p = {3.0 * 3.14159265358979323846 / 180.0, 0.2, f[0]->xi, f[0]->yi};
    const double dt = 2.0 * 3.14159265358979323846 / p.omega / 32.0;
    aeroserv_flow_dual_report r[3];
    f[0]->entropy_fail_inject = 1;
    f[2]->entropy_fail_inject = 1;
    f[2]->entropy_redo_fail_inject = 1;
    aeroserv_flow_loads L[3];
    for (int s = 0; s < 3; s++) {
        aeroserv_flow_dual_opts o;
        aeroserv_flow_dual_opts_init(&o);
        o.orders = 4;
        o.max_inner = 200;
        o.scheme = AEROSERV_STEADY_NEWTON;
        o.start = AEROSERV_DUAL_START_PREVIOUS; /* the redone step starts from w^n: so do all three */
        assert_int_equal(aeroserv_flow_step_dual(f[s], dt, pitch_motion, &p, &o, &r[s]), AEROSERV_OK);
        assert_true(r[s].converged);
        aeroserv_flow_get_loads(f[s], &L[s]);
    }
    print_message("entropy redo: held %d iterations (C_l %.8f); redone with the switch raised %d in all (C_l %.8f); "
                  "redo cut to 1 iteration, first state kept: %d (C_l %.8f)\n",
                  r[1].inner, L[1].cl, r[0].inner, L[0].cl, r[2].inner, L[2].cl);
    assert_int_equal(f[0]->entropy_fail_inject, 0);
    assert_int_equal(f[2]->entropy_redo_fail_inject, 0);
    assert_int_equal(aeroserv_flow_get_entropy_redo_total(f[0]), 1);
    assert_int_equal(aeroserv_flow_get_entropy_redo_total(f[1]), 0);
    assert_int_equal(aeroserv_flow_get_entropy_redo_total(f[2]), 1);
    /* the redo: the first attempt's iterations and its own; the raised switch changes the scheme a
     * little where the pressure varies */
    assert_true(r[0].inner > r[1].inner);
    const size_t nn = f[0]->nn;
    int same0 = 1;
    for (int c = 0; c < AEROSERV__NV; c++) same0 &= memcmp(f[0]->w[c], f[1]->w[c], nn * sizeof(double)) == 0;
    assert_false(same0);
    assert_true(fabs(L[0].cl - L[1].cl) < 0.01 * fabs(L[1].cl));
    /* the redo that did not converge: the first state, bit for bit the unhindered step's, and the
     * redo's one iteration counted */
    assert_int_equal(r[2].inner, r[1].inner + 1);
    assert_true(fabs(r[2].orders - r[1].orders) == 0);
    for (int c = 0; c < AEROSERV__NV; c++) assert_memory_equal(f[2]->w[c], f[1]->w[c], nn * sizeof(double));
    /* the next step is held as before, converged, no redo */
    aeroserv_flow_dual_opts o;
    aeroserv_flow_dual_opts_init(&o);
    o.scheme = AEROSERV_STEADY_NEWTON;
    o.orders = 4;
    assert_int_equal(aeroserv_flow_step_dual(f[0], dt, pitch_motion, &p, &o, &r[0]), AEROSERV_OK);
    assert_true(r[0].converged);
    assert_int_equal(aeroserv_flow_get_entropy_redo_total(f[0]), 1);
    for (int s = 0; s < 3; s++) aeroserv_flow_destroy(f[s]);
    aeroserv_mesh_destroy(m);
}

static void bad_options(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 24, 6);
    aeroserv_flow *f = make_flow(m, 0.5, 0.0);
    aeroserv_flow_dual_opts o;
    aeroserv_flow_dual_opts_init(&o);
    o.scheme = AEROSERV_STEADY_NEWTON;
    o.krylov_max = 0;
    assert_int_equal(aeroserv_flow_step_dual(f, 0.1, NULL, NULL, &o, NULL), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(aeroserv_flow_last_error(f), "krylov_max 0"));
    aeroserv_flow_dual_opts_init(&o);
    o.scheme = AEROSERV_STEADY_NEWTON;
    o.krylov_tol = 1.5;
    assert_int_equal(aeroserv_flow_step_dual(f, 0.1, NULL, NULL, &o, NULL), AEROSERV_ERR_OUT_OF_RANGE);
    o.scheme = 7;
    o.krylov_tol = 0.1;
    assert_int_equal(aeroserv_flow_step_dual(f, 0.1, NULL, NULL, &o, NULL), AEROSERV_ERR_OUT_OF_RANGE);
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.scheme = AEROSERV_STEADY_NEWTON;
    so.newton_cfl_max = 1;
    assert_int_equal(aeroserv_flow_solve_steady(f, &so, NULL), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(aeroserv_flow_last_error(f), "newton_cfl_max"));
    aeroserv_flow_steady_opts_init(&so);
    so.newton_after = -1;
    assert_int_equal(aeroserv_flow_solve_steady(f, &so, NULL), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(aeroserv_flow_last_error(f), "newton_after = -1"));
    so.newton_after = 4;
    so.newton_max_iter = 0;
    assert_int_equal(aeroserv_flow_solve_steady(f, &so, NULL), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(aeroserv_flow_last_error(f), "newton_max_iter"));
    aeroserv_flow_destroy(f);
    /* an unknown jst_switch is refused at create, naming the member */
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.jst_switch = 3;
    const char *field = NULL;
    fp.error_field = &field;
    aeroserv_flow *g = NULL;
    assert_int_equal(aeroserv_flow_create(&fp, &g), AEROSERV_ERR_OUT_OF_RANGE);
    assert_null(g);
    assert_non_null(field);
    assert_string_equal(field, "jst_switch");
    aeroserv_mesh_destroy(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(jacobian_fixed), cmocka_unit_test(jacobian_moving), cmocka_unit_test(steady_newton),
        cmocka_unit_test(dual_newton),    cmocka_unit_test(transonic_smoothed), cmocka_unit_test(transonic_held_switch),
        cmocka_unit_test(fallback_lusgs), cmocka_unit_test(entropy_redo), cmocka_unit_test(extrapolated_start), cmocka_unit_test(capped_keeps_best),
        cmocka_unit_test(bad_options),    cmocka_unit_test(steady_newton_finish),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
