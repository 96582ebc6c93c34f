/* Unit tests of lib/flow: freestream preservation on moving grids (discrete GCL),
 * consistency of the moving-grid path, symmetry, breakdown handling, bad input. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "aeroserv/aeroserv.h"
#include "aeroserv/flow.h"
#include "aeroserv/deform.h"
#include "mesh/mesh_internal.h"
#include "flow/flow_internal.h"
#include "mesh_rig.h"

#define DEG (3.14159265358979323846 / 180.0)

static aeroserv_flow *make_flow_switch(const aeroserv_mesh *m, double mach, double alpha, int wall_as_far, int jst_switch)
{
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    if (jst_switch >= 0) fp.jst_switch = jst_switch;
    fp.mesh = m;
    fp.mach = mach;
    fp.alpha_deg = alpha;
    fp.wall_as_farfield = wall_as_far;
    char err[512] = "";
    fp.error_text = err;
    fp.error_text_size = sizeof err;
    aeroserv_flow *f = NULL;
    aeroserv_status st = aeroserv_flow_create(&fp, &f);
    if (st != AEROSERV_OK) print_error("%s\n", err);
    assert_int_equal(st, AEROSERV_OK);
    return f;
}

static aeroserv_flow *make_flow(const aeroserv_mesh *m, double mach, double alpha, int wall_as_far)
{
    return make_flow_switch(m, mach, alpha, wall_as_far, -1);
}

/* A smooth pitch/plunge/flap-like motion of the whole grid: rigid pitch about c/4 and
 * plunge blended to zero at the far field, plus a flap rotation about the hinge blended
 * by a smooth bump around the trailing edge. */
typedef struct motion {
    const aeroserv_mesh *m;
    double omega, a_amp, h_amp, b_amp;
    int calls;
} motion;

static aeroserv_status move(void *user, int stage, double t, const aeroserv_flow *f, double *x, double *y)
{
    (void)stage;
    (void)f;
    motion *mo = user;
    const aeroserv_mesh *m = mo->m;
    double al = mo->a_amp * sin(mo->omega * t), h = mo->h_amp * sin(mo->omega * t + 0.7),
           be = mo->b_amp * sin(mo->omega * t + 1.3);
    for (size_t i = 0; i < m->nn; i++) {
        double x0 = m->x[i], y0 = m->y[i];
        /* flap-like: rotation about (0.75, 0) weighted by a bump of radius 0.6 around x = 1 */
        double r2 = ((x0 - 1.0) * (x0 - 1.0) + y0 * y0) / 0.36;
        double wb = r2 < 1 ? (1 - r2) * (1 - r2) * (x0 > 0.75 ? 1.0 : exp(-(x0 - 0.75) * (x0 - 0.75) / 0.01)) : 0;
        double bb = -be * wb;
        double xf = 0.75 + (x0 - 0.75) * cos(bb) - y0 * sin(bb), yf = (x0 - 0.75) * sin(bb) + y0 * cos(bb);
        /* rigid pitch (nose up = clockwise) and plunge (down), blended with distance */
        double r = hypot(x0 - 0.5, y0);
        double fb = r < 1.0 ? 1.0 : (r > 24.0 ? 0.0 : (24.0 - r) / 23.0);
        double ca = cos(al), sa = sin(al);
        double xr = 0.25 + (xf - 0.25) * ca + yf * sa, yr = -(xf - 0.25) * sa + yf * ca - h;
        x[i] = xf + fb * (xr - xf);
        y[i] = yf + fb * (yr - yf);
    }
    mo->calls++;
    return AEROSERV_OK;
}

static void max_dev(const aeroserv_flow *f, size_t n, double mach, double *drho, double *du)
{
    double *r = malloc(n * sizeof *r), *u = malloc(n * sizeof *u), *v = malloc(n * sizeof *v);
    aeroserv_flow_get_field(f, AEROSERV_FIELD_DENSITY, r, n);
    aeroserv_flow_get_field(f, AEROSERV_FIELD_VELOCITY_X, u, n);
    aeroserv_flow_get_field(f, AEROSERV_FIELD_VELOCITY_Y, v, n);
    *drho = *du = 0;
    for (size_t i = 0; i < n; i++) {
        if (fabs(r[i] - 1.0) > *drho) *drho = fabs(r[i] - 1.0);
        if (fabs(u[i] - mach) > *du) *du = fabs(u[i] - mach);
        if (fabs(v[i]) > *du) *du = fabs(v[i]);
    }
    free(r);
    free(u);
    free(v);
}

static void test_freestream_preserved_on_moving_grid(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 0, 0);
    aeroserv_flow *f = make_flow(m, 0.8, 0.0, 1);
    double dt;
    assert_int_equal(aeroserv_flow_get_stable_dt(f, &dt), AEROSERV_OK);
    /* 10 deg pitch, 0.1 b plunge, 10 deg flap; about 4 cycles in 2000 steps */
    motion mo = {m, 2 * 3.14159265358979323846 / (500 * dt), 10 * DEG, 0.05, 10 * DEG, 0};
    for (int s = 0; s < 2000; s++) assert_int_equal(aeroserv_flow_step(f, dt, move, &mo), AEROSERV_OK);
    assert_int_equal(mo.calls, 10000);
    double drho, du;
    max_dev(f, m->nn, 0.8, &drho, &du);
    print_message("2000 steps on a moving grid: max |rho - 1| = %.3g, max |u - M|, |v| = %.3g\n", drho, du);
    assert_true(drho < 1e-12);
    assert_true(du < 1e-12);
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
}

/* The same with the library's deformer: pitch 10 deg, plunge 0.1 b, flap 10 deg. */
typedef struct dmotion {
    aeroserv_deformer *d;
    size_t n;
    double omega;
} dmotion;

static aeroserv_status dmove(void *user, int stage, double t, const aeroserv_flow *f, double *x, double *y)
{
    (void)stage;
    (void)f;
    dmotion *m = user;
    double s = sin(m->omega * t);
    return aeroserv_deformer_step(m->d, 10 * DEG * s, 0.1 * sin(m->omega * t + 0.7), 10 * DEG * sin(m->omega * t + 1.3),
                                  x, y, m->n);
}

static void test_freestream_preserved_with_deformer(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 0, 0);
    aeroserv_flow *f = make_flow(m, 0.8, 0.0, 1);
    aeroserv_deformer_params dp;
    aeroserv_deformer_params_init(&dp);
    dp.mesh = m;
    aeroserv_deformer *d = NULL;
    assert_int_equal(aeroserv_deformer_create(&dp, &d), AEROSERV_OK);
    double dt;
    assert_int_equal(aeroserv_flow_get_stable_dt(f, &dt), AEROSERV_OK);
    dmotion mo = {d, m->nn, 2 * 3.14159265358979323846 / (500 * dt)};
    /* the springs start converged at the initial flap angle; then one SOR sweep per stage */
    assert_int_equal(aeroserv_deformer_solve_springs(d, 10 * DEG * sin(1.3), 1e-12, 100000, NULL), AEROSERV_OK);
    for (int s = 0; s < 2000; s++) assert_int_equal(aeroserv_flow_step(f, dt, dmove, &mo), AEROSERV_OK);
    double drho, du, ratio;
    size_t wc;
    max_dev(f, m->nn, 0.8, &drho, &du);
    aeroserv_deformer_get_quality(d, &ratio, &wc);
    print_message("2000 steps, grid moved by the deformer (10 deg, 0.1 b, 10 deg): max |rho - 1| = %.3g, "
                  "max |u - M|, |v| = %.3g; worst cell-area ratio at the end %.3f\n",
                  drho, du, ratio);
    assert_true(drho < 1e-12);
    assert_true(du < 1e-12);
    aeroserv_deformer_destroy(d);
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
}

static aeroserv_status identity(void *user, int stage, double t, const aeroserv_flow *f, double *x, double *y)
{
    (void)stage;
    (void)t;
    (void)f;
    const aeroserv_mesh *m = user;
    memcpy(x, m->x, m->nn * sizeof *x);
    memcpy(y, m->y, m->nn * sizeof *y);
    return AEROSERV_OK;
}

/* Nothing moves when nothing should: a grid "moved" to where it is gives the same
 * solution as the fixed-grid path, with the wall condition on. */
static void test_zero_motion_matches_fixed_grid(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 64, 16);
    aeroserv_flow *a = make_flow(m, 0.7, 2.0, 0), *b = make_flow(m, 0.7, 2.0, 0);
    aeroserv_flow_steady_opts o;
    aeroserv_flow_steady_opts_init(&o);
    o.max_iter = 200;
    aeroserv_flow_solve_steady(a, &o, NULL);
    aeroserv_flow_solve_steady(b, &o, NULL);
    double dt;
    aeroserv_flow_get_stable_dt(a, &dt);
    for (int s = 0; s < 50; s++) {
        assert_int_equal(aeroserv_flow_step(a, dt, NULL, NULL), AEROSERV_OK);
        assert_int_equal(aeroserv_flow_step(b, dt, identity, m), AEROSERV_OK);
    }
    size_t n = m->nn;
    double *ra = malloc(n * sizeof *ra), *rb = malloc(n * sizeof *rb);
    aeroserv_flow_get_state(a, ra, NULL, NULL, NULL, n);
    aeroserv_flow_get_state(b, rb, NULL, NULL, NULL, n);
    double d = 0;
    for (size_t i = 0; i < n; i++) d = fmax(d, fabs(ra[i] - rb[i]));
    print_message("fixed grid vs zero motion: max |drho| = %.3g\n", d);
    assert_true(d < 1e-13);
    double *x = malloc(n * sizeof *x);
    aeroserv_flow_get_grid(b, x, NULL, n);
    for (size_t i = 0; i < n; i++) assert_true(x[i] == m->x[i]);
    assert_true(fabs(aeroserv_flow_get_time(a) - 50 * dt) < 1e-12 * 50 * dt);
    free(ra);
    free(rb);
    free(x);
    aeroserv_flow_destroy(a);
    aeroserv_flow_destroy(b);
    aeroserv_mesh_destroy(m);
}

static void test_symmetry(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 0, 0);
    aeroserv_flow *f = make_flow(m, 0.8, 0.0, 0);
    aeroserv_flow_steady_opts o;
    aeroserv_flow_steady_opts_init(&o);
    o.max_iter = 1500;
    o.orders = 3;
    aeroserv_flow_steady_report r;
    assert_int_equal(aeroserv_flow_solve_steady(f, &o, &r), AEROSERV_OK);
    aeroserv_flow_loads L;
    assert_int_equal(aeroserv_flow_get_loads(f, &L), AEROSERV_OK);
    print_message("NACA 0012, M = 0.8, alpha = 0, %d iterations (%.2f orders): Cl = %.3g, Cm = %.3g, Cd = %.5f\n",
                  r.iterations, r.orders, L.cl, L.cm, L.cd);
    assert_true(fabs(L.cl) < 1e-10);
    assert_true(fabs(L.cm) < 1e-10);
    assert_true(L.cd > 0);
    /* the views are the flow's own arrays: equal to the copies, the same pointers after a step */
    const double *v[6];
    size_t nv = 0;
    assert_int_equal(aeroserv_flow_get_views(f, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &nv), AEROSERV_OK);
    const size_t n = aeroserv_flow_get_n_nodes(f);
    assert_int_equal(nv, n);
    double *w = malloc(6 * n * sizeof *w);
    assert_non_null(w);
    assert_int_equal(aeroserv_flow_get_state(f, w, w + n, w + 2 * n, w + 3 * n, n), AEROSERV_OK);
    assert_int_equal(aeroserv_flow_get_grid(f, w + 4 * n, w + 5 * n, n), AEROSERV_OK);
    for (int c = 0; c < 6; c++) assert_memory_equal(v[c], w + (size_t)c * n, n * sizeof *w);
    assert_int_equal(aeroserv_flow_step(f, 1e-3, NULL, NULL), AEROSERV_OK);
    const double *r2 = NULL;
    assert_int_equal(aeroserv_flow_get_views(f, &r2, NULL, NULL, NULL, NULL, NULL, NULL), AEROSERV_OK);
    assert_ptr_equal(r2, v[0]);
    assert_int_equal(aeroserv_flow_get_views(NULL, &r2, NULL, NULL, NULL, NULL, NULL, NULL), AEROSERV_ERR_INVALID_ARG);
    free(w);
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
}

static void test_breakdown_keeps_last_good_state(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 32, 8);
    aeroserv_flow *f = make_flow(m, 0.8, 3.0, 0);
    double dt;
    aeroserv_flow_get_stable_dt(f, &dt);
    assert_int_equal(aeroserv_flow_step(f, dt, NULL, NULL), AEROSERV_OK);
    size_t n = m->nn;
    double *before = malloc(n * sizeof *before), *after = malloc(n * sizeof *after);
    aeroserv_flow_get_state(f, before, NULL, NULL, NULL, n);
    double t0 = aeroserv_flow_get_time(f);
    aeroserv_status st = AEROSERV_OK;
    for (int s = 0; s < 50 && st == AEROSERV_OK; s++) {
        aeroserv_flow_get_state(f, before, NULL, NULL, NULL, n);
        t0 = aeroserv_flow_get_time(f);
        st = aeroserv_flow_step(f, 200 * dt, NULL, NULL);
    }
    assert_int_equal(st, AEROSERV_ERR_NONPHYSICAL);
    const char *msg = aeroserv_flow_last_error(f);
    print_message("%s\n", msg);
    assert_non_null(strstr(msg, "flow breakdown at t = "));
    assert_non_null(strstr(msg, ": node "));
    assert_non_null(strstr(msg, "the last good state is kept"));
    aeroserv_flow_get_state(f, after, NULL, NULL, NULL, n);
    assert_memory_equal(before, after, n * sizeof *before);
    assert_true(aeroserv_flow_get_time(f) == t0);
    free(before);
    free(after);
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
}

static void test_bad_input(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 32, 8);
    aeroserv_flow_params fp;
    char err[512];
    aeroserv_flow *f = NULL;
    struct {
        const char *field;
        double value;
        aeroserv_status st;
        const char *msg;
    } cases[] = {
        {"mach", 0.0, AEROSERV_ERR_OUT_OF_RANGE, "flow: mach = 0: out of range (0, 5)"},
        {"mach", -0.5, AEROSERV_ERR_OUT_OF_RANGE, "flow: mach = -0.5: out of range (0, 5)"},
        {"mach", 5.0, AEROSERV_ERR_OUT_OF_RANGE, "flow: mach = 5: out of range (0, 5)"},
        {"mach", NAN, AEROSERV_ERR_OUT_OF_RANGE, "flow: mach = nan: out of range (0, 5)"},
        {"cfl", 0.0, AEROSERV_ERR_OUT_OF_RANGE, "flow: cfl = 0: out of range (0, 100]"},
        {"cfl", -1.0, AEROSERV_ERR_OUT_OF_RANGE, "flow: cfl = -1: out of range (0, 100]"},
        {"gamma", 1.0, AEROSERV_ERR_OUT_OF_RANGE, "flow: gamma = 1: out of range (1, 3]"},
        {"alpha", 95.0, AEROSERV_ERR_OUT_OF_RANGE, "flow: alpha_deg = 95: out of range (-90, 90)"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        aeroserv_flow_params_init(&fp);
        fp.mesh = m;
        fp.error_text = err;
        fp.error_text_size = sizeof err;
        if (!strcmp(cases[k].field, "mach")) fp.mach = cases[k].value;
        if (!strcmp(cases[k].field, "cfl")) fp.cfl = cases[k].value;
        if (!strcmp(cases[k].field, "gamma")) fp.gamma = cases[k].value;
        if (!strcmp(cases[k].field, "alpha")) fp.alpha_deg = cases[k].value;
        assert_int_equal(aeroserv_flow_create(&fp, &f), cases[k].st);
        assert_null(f);
        assert_string_equal(err, cases[k].msg);
    }
    aeroserv_flow_params_init(&fp);
    fp.error_text = err;
    fp.error_text_size = sizeof err;
    assert_int_equal(aeroserv_flow_create(&fp, &f), AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(err, "flow: no mesh given");
    /* a mesh whose only marker is the far field: no wall */
    aeroserv_mesh_read_params rp;
    aeroserv_mesh_read_params_init(&rp);
    char path[512];
    snprintf(path, sizeof path, "%s/mesh_NACA0012_inv.su2", AEROSERV_SHARED_DATA);
    rp.path = path;
    rp.wall_markers = "farfield";
    rp.farfield_markers = "airfoil";
    aeroserv_mesh *m2 = NULL;
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m2), AEROSERV_OK);
    /* both markers mapped: fine; now one unmapped */
    aeroserv_mesh_destroy(m2);
    rp.wall_markers = "farfield";
    rp.farfield_markers = "farfield_none";
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m2), AEROSERV_ERR_BAD_MESH);
    rp.farfield_markers = NULL;
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m2), AEROSERV_ERR_BAD_MESH); /* farfield both */
    rp.wall_markers = "none_such";
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m2), AEROSERV_ERR_BAD_MESH);
    /* unmapped marker: map only the far field, the airfoil marker is left unmapped */
    rp.wall_markers = "farfield";
    rp.farfield_markers = "farfield";
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m2), AEROSERV_ERR_BAD_MESH);
    aeroserv_flow_destroy(NULL);
    /* step with a bad dt */
    f = make_flow(m, 0.8, 0, 0);
    assert_int_equal(aeroserv_flow_step(f, 0.0, NULL, NULL), AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(aeroserv_flow_last_error(f), "step: dt = 0: must be > 0");
    double buf[3];
    assert_int_equal(aeroserv_flow_get_field(f, AEROSERV_FIELD_CP, buf, 3), AEROSERV_ERR_SIZE_MISMATCH);
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
}

/* Mesh markers that map to no condition, or no wall at all, are refused by the flow. */
static void test_unmapped_and_wallless_meshes(void **state)
{
    (void)state;
    char path[512], err[512];
    snprintf(path, sizeof path, "%s/mesh_NACA0012_inv.su2", AEROSERV_SHARED_DATA);
    aeroserv_mesh_read_params rp;
    aeroserv_mesh_read_params_init(&rp);
    rp.path = path;
    rp.wall_markers = "airfoil";
    rp.farfield_markers = "airfoil_x"; /* unknown: refused by the mesh */
    aeroserv_mesh *m = NULL;
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m), AEROSERV_ERR_BAD_MESH);
    /* far-field marker mapped to nothing: use a name list that matches neither */
    rp.wall_markers = "airfoil";
    rp.farfield_markers = NULL;
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m), AEROSERV_OK);
    /* strip the far field mapping by hand to emulate an unmapped marker */
    m->markers[1].bc = AEROSERV_BC_NONE;
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.error_text = err;
    fp.error_text_size = sizeof err;
    aeroserv_flow *f = NULL;
    assert_int_equal(aeroserv_flow_create(&fp, &f), AEROSERV_ERR_BAD_MESH);
    assert_string_equal(err, "flow: marker 'farfield' is mapped to no boundary condition (map it with "
                             "wall_markers or farfield_markers)");
    m->markers[1].bc = AEROSERV_BC_FARFIELD;
    m->markers[0].bc = AEROSERV_BC_FARFIELD;
    assert_int_equal(aeroserv_flow_create(&fp, &f), AEROSERV_ERR_BAD_MESH);
    assert_string_equal(err, "flow: the mesh has no wall marker");
    aeroserv_mesh_destroy(m);
}

/* Both steady schemes converge: LU-SGS 10 orders, RK5 a few orders, to the same loads. */
static void test_steady_schemes(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 64, 16);
    aeroserv_flow *a = make_flow(m, 0.5, 1.25, 0), *b = make_flow(m, 0.5, 1.25, 0);
    aeroserv_flow_steady_opts o;
    aeroserv_flow_steady_opts_init(&o);
    o.max_iter = 5000;
    aeroserv_flow_steady_report ra, rb;
    assert_int_equal(aeroserv_flow_solve_steady(a, &o, &ra), AEROSERV_OK);
    assert_true(ra.orders >= 10.0);
    o.scheme = AEROSERV_STEADY_RK5;
    o.orders = 6;
    o.max_iter = 20000;
    assert_int_equal(aeroserv_flow_solve_steady(b, &o, &rb), AEROSERV_OK);
    aeroserv_flow_loads la, lb;
    aeroserv_flow_get_loads(a, &la);
    aeroserv_flow_get_loads(b, &lb);
    print_message("LU-SGS: %d iterations to 10 orders, Cl %.6f; RK5: %d iterations to 6 orders, Cl %.6f\n",
                  ra.iterations, la.cl, rb.iterations, lb.cl);
    assert_true(fabs(la.cl - lb.cl) < 1e-4);
    assert_true(la.cl > 0.1 && la.cl < 0.25);
    /* converged state: the residual getter agrees with the solver */
    double rms;
    assert_int_equal(aeroserv_flow_get_residual(a, &rms), AEROSERV_OK);
    assert_true(rms <= 2e-10 * ra.residual0);
    /* an iteration limit is reported as such */
    aeroserv_flow_reset(a);
    o.scheme = AEROSERV_STEADY_LUSGS;
    o.max_iter = 5;
    o.orders = 10;
    assert_int_equal(aeroserv_flow_solve_steady(a, &o, &ra), AEROSERV_ERR_NOT_CONVERGED);
    assert_int_equal(ra.iterations, 5);
    assert_non_null(strstr(aeroserv_flow_last_error(a), "after 5 iterations (10 asked)"));
    aeroserv_flow_destroy(a);
    aeroserv_flow_destroy(b);
    aeroserv_mesh_destroy(m);
}

/* Dual time stepping keeps uniform flow uniform on a moving grid (BDF2 discrete GCL). */
/* Uniform flow through `steps` dual-time steps on the moving grid, each `ratio[s % n]` times
 * the one before (the first dt): it stays uniform to round-off, and the time order of every
 * step is the one of docs/theory.md §7.7 (1 for the first and after a jump of more than
 * 1 + sqrt 2, else 2). */
static void dual_freestream_run(const double *ratio, int n, int steps)
{
    aeroserv_mesh *m = gen_mesh("NACA0012", 64, 16);
    aeroserv_flow *f = make_flow(m, 0.8, 0.0, 1);
    double dt;
    aeroserv_flow_get_stable_dt(f, &dt);
    dt *= 50;
    motion mo = {m, 2 * 3.14159265358979323846 / (40 * dt), 10 * DEG, 0.05, 10 * DEG, 0};
    aeroserv_flow_dual_opts o;
    aeroserv_flow_dual_opts_init(&o);
    o.max_inner = 5;
    o.floor = 0; /* iterate on the round-off residual (with the floor no iteration would run) */
    aeroserv_flow_dual_report r;
    double h = dt;
    for (int s = 0; s < steps; s++) {
        const double q = s == 0 ? 1.0 : ratio[s % n];
        h *= q;
        assert_int_equal(aeroserv_flow_step_dual(f, h, move, &mo, &o, &r), AEROSERV_OK);
        assert_int_equal(r.order, s == 0 || q > 1 + sqrt(2.0) ? 1 : 2);
    }
    double drho, du;
    max_dev(f, m->nn, 0.8, &drho, &du);
    print_message("dual time, %d steps (%s) on a moving grid: max |rho - 1| = %.3g, max |u - M|, |v| = %.3g\n",
                  steps, n > 1 ? "of varying size" : "BDF2", drho, du);
    assert_true(drho < 1e-12);
    assert_true(du < 1e-12);
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
}

static void test_dual_freestream_moving(void **state)
{
    (void)state;
    const double one = 1.0;
    dual_freestream_run(&one, 1, 200);
}

/* Variable-step BDF2 (docs/theory.md §7.7): steps of dt, dt/2, dt/4, 2 dt ... keep the
 * freestream (the grid fluxes a S(n->n+1) - c S(n-1->n) are the BDF2 derivative of the dual
 * areas at any step ratio); a step 4 or 3 times its predecessor is BDF1. */
static void test_dual_variable_step_freestream(void **state)
{
    (void)state;
    static const double ratio[12] = {1, 0.5, 0.5, 2, 1, 0.25, 4, 2, 0.5, 1, 3, 1}; /* of the step before */
    dual_freestream_run(ratio, 12, 60);
}

/* A step refused at its cap (on_cap = AEROSERV_DUAL_CAP_UNDO) leaves no trace: state, grid,
 * time and loads as before it, and the steps that follow are bit-identical to those of a
 * flow that never tried it. */
static void test_dual_cap_undo(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 48, 12);
    aeroserv_flow *fa = make_flow(m, 0.75, 1.0, 0), *fb = make_flow(m, 0.75, 1.0, 0);
    double dt;
    aeroserv_flow_get_stable_dt(fa, &dt);
    dt *= 40;
    motion ma = {m, 2 * 3.14159265358979323846 / (30 * dt), 2 * DEG, 0.02, 2 * DEG, 0}, mb = ma;
    aeroserv_flow_dual_opts o, cap;
    aeroserv_flow_dual_opts_init(&o);
    o.scheme = AEROSERV_STEADY_NEWTON;
    o.max_inner = 30;
    o.orders = 3;
    cap = o;
    cap.max_inner = 1;
    cap.orders = 12;
    cap.on_cap = AEROSERV_DUAL_CAP_UNDO;
    const size_t n = m->nn;
    double *ra = malloc(4 * n * sizeof *ra), *rb = ra + n, *xa = ra + 2 * n, *xb = ra + 3 * n;
    aeroserv_flow_dual_report r;
    for (int s = 0; s < 8; s++) {
        if (s % 3 == 1) {
            aeroserv_flow_loads l0, l1;
            aeroserv_flow_get_loads(fa, &l0);
            aeroserv_flow_get_field(fa, AEROSERV_FIELD_DENSITY, ra, n);
            const double t0 = aeroserv_flow_get_time(fa);
            /* half the step: a variable-step attempt */
            assert_int_equal(aeroserv_flow_step_dual(fa, 0.5 * dt, move, &ma, &cap, &r), AEROSERV_ERR_NOT_CONVERGED);
            assert_int_equal(r.converged, 0);
            aeroserv_flow_get_loads(fa, &l1);
            aeroserv_flow_get_field(fa, AEROSERV_FIELD_DENSITY, rb, n);
            assert_memory_equal(ra, rb, n * sizeof *ra);
            assert_true(aeroserv_flow_get_time(fa) == t0);
            assert_true(l0.cl == l1.cl && l0.cm == l1.cm && l0.ch == l1.ch);
        }
        assert_int_equal(aeroserv_flow_step_dual(fa, dt, move, &ma, &o, &r), AEROSERV_OK);
        assert_int_equal(aeroserv_flow_step_dual(fb, dt, move, &mb, &o, &r), AEROSERV_OK);
    }
    aeroserv_flow_get_field(fa, AEROSERV_FIELD_PRESSURE, ra, n);
    aeroserv_flow_get_field(fb, AEROSERV_FIELD_PRESSURE, rb, n);
    assert_memory_equal(ra, rb, n * sizeof *ra);
    aeroserv_flow_get_grid(fa, xa, rb, n);
    aeroserv_flow_get_grid(fb, xb, ra, n);
    assert_memory_equal(xa, xb, n * sizeof *xa);
    aeroserv_flow_loads la, lb;
    aeroserv_flow_get_loads(fa, &la);
    aeroserv_flow_get_loads(fb, &lb);
    print_message("after 8 steps, 3 of them tried and undone before: C_l %.12f / %.12f\n", la.cl, lb.cl);
    assert_true(la.cl == lb.cl && la.cm == lb.cm);
    free(ra);
    aeroserv_flow_destroy(fa);
    aeroserv_flow_destroy(fb);
    aeroserv_mesh_destroy(m);
}

/* The round-off floor of the dual-time inner iterations (aeroserv_flow_dual_opts.floor,
 * docs/theory.md §7.6): a flow at rest, its steady residual 12 orders down, cannot lose 4
 * more orders (the residual's round-off stops it at 0.04-0.15 DBL_EPSILON S); without the
 * floor every step stops at the cap, with it every step converges in a few iterations, and
 * the two states agree to round-off. */
static void test_dual_roundoff_floor(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 64, 16);
    aeroserv_flow *a = make_flow(m, 0.5, 2.0, 0), *b = make_flow(m, 0.5, 2.0, 0);
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 12;
    so.mg_levels = 3;
    aeroserv_flow_steady_report sr;
    assert_int_equal(aeroserv_flow_solve_steady(a, &so, &sr), AEROSERV_OK);
    assert_true(sr.converged);
    const size_t nn = m->nn;
    double *q[4];
    for (int c = 0; c < 4; c++) q[c] = malloc(nn * sizeof(double));
    assert_int_equal(aeroserv_flow_get_state(a, q[0], q[1], q[2], q[3], nn), AEROSERV_OK);
    assert_int_equal(aeroserv_flow_set_state(b, q[0], q[1], q[2], q[3], nn), AEROSERV_OK);
    /* a second steady solve of the converged state: 12 more orders are below round-off */
    so.scheme = AEROSERV_STEADY_NEWTON;
    so.mg_levels = 0;
    so.max_iter = 200;
    assert_true(so.floor == 1.0);
    assert_int_equal(aeroserv_flow_solve_steady(b, &so, &sr), AEROSERV_OK);
    print_message("a converged steady state solved again: %d Newton-Krylov iterations to the floor (%.2f orders)\n",
                  sr.iterations, sr.orders);
    assert_true(sr.converged);
    assert_true(sr.iterations < 50); /* 18 on 2026-12-25: the CFL ramp from cfl_start */
    so.floor = 0;
    assert_int_equal(aeroserv_flow_solve_steady(b, &so, &sr), AEROSERV_ERR_NOT_CONVERGED);
    assert_int_equal(sr.iterations, 200);
    so.floor = -1;
    assert_int_equal(aeroserv_flow_solve_steady(b, &so, &sr), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_flow_set_state(b, q[0], q[1], q[2], q[3], nn), AEROSERV_OK);
    assert_int_equal(aeroserv_flow_set_state(a, q[0], q[1], q[2], q[3], nn), AEROSERV_OK);
    aeroserv_flow_dual_opts oa, ob;
    aeroserv_flow_dual_opts_init(&oa);
    assert_true(oa.floor == 1.0);
    oa.scheme = AEROSERV_STEADY_NEWTON;
    oa.orders = 4;
    oa.max_inner = 30;
    ob = oa;
    ob.floor = 0; /* the orders alone */
    const double dt = 0.2;
    for (int s = 0; s < 5; s++) {
        double res0;
        assert_int_equal(aeroserv_flow_get_residual(b, &res0), AEROSERV_OK);
        aeroserv_flow_dual_report ra, rb;
        assert_int_equal(aeroserv_flow_step_dual(a, dt, NULL, NULL, &oa, &ra), AEROSERV_OK);
        assert_int_equal(aeroserv_flow_step_dual(b, dt, NULL, NULL, &ob, &rb), AEROSERV_OK);
        const double S = aeroserv__flow_roundoff_scale(b, b->w, (s == 0 ? 2.0 : 4.0) / dt);
        const double best = res0 / pow(10.0, rb.orders); /* the least residual b reached */
        print_message("step %d: residual of w^n %.3g; with the floor %d iterations, %.2f orders, converged %d; "
                      "without: %d iterations, %.2f orders (%.3g = %.3f eps S), converged %d\n",
                      s, res0, ra.inner, ra.orders, ra.converged, rb.inner, rb.orders, best,
                      best / (DBL_EPSILON * S), rb.converged);
        assert_true(ra.converged);
        assert_true(ra.inner <= 4);
        assert_false(rb.converged);
        assert_int_equal(rb.inner, 30);
        /* the floor (1 eps S) lies above what the iterations reach, and within an order of it */
        assert_true(best < DBL_EPSILON * S);
        assert_true(best > 0.01 * DBL_EPSILON * S);
    }
    double d = 0;
    for (int c = 0; c < 4; c++)
        for (size_t i = 0; i < nn; i++) d = fmax(d, fabs(a->w[c][i] - b->w[c][i]));
    print_message("after 5 steps the states differ by %.3g at most\n", d);
    assert_true(d < 1e-12);
    ob.floor = -1;
    assert_int_equal(aeroserv_flow_step_dual(b, dt, NULL, NULL, &ob, NULL), AEROSERV_ERR_OUT_OF_RANGE);
    ob.floor = NAN;
    assert_int_equal(aeroserv_flow_step_dual(b, dt, NULL, NULL, &ob, NULL), AEROSERV_ERR_OUT_OF_RANGE);
    for (int c = 0; c < 4; c++) free(q[c]);
    aeroserv_flow_destroy(a);
    aeroserv_flow_destroy(b);
    aeroserv_mesh_destroy(m);
}

/* Agglomeration multigrid (multigrid.c): the levels coarsen, the converged answer is the
 * single grid's (the forcing makes the fine scheme's solution a fixed point), in fewer
 * iterations; on a moving grid in dual time uniform flow stays uniform (every level's
 * normals are sums of closed sets), and a pitching airfoil's dual steps reach the single
 * grid's state. */
static void test_multigrid(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 64, 16);
    aeroserv_flow *a = make_flow(m, 0.5, 1.25, 0), *b = make_flow(m, 0.5, 1.25, 0);
    aeroserv_flow_steady_opts o;
    aeroserv_flow_steady_opts_init(&o);
    o.max_iter = 8000;
    o.orders = 12; /* the loads of two solves 10 orders down still differ by 2e-8 */
    aeroserv_flow_steady_report ra, rb;
    assert_int_equal(aeroserv_flow_solve_steady(a, &o, &ra), AEROSERV_OK);
    o.mg_levels = 3;
    assert_int_equal(aeroserv_flow_solve_steady(b, &o, &rb), AEROSERV_OK);
    const int nlev = aeroserv__flow_mg_levels(b);
    print_message("multigrid: %d coarse levels of", nlev);
    for (int l = 0; l <= nlev; l++) print_message(" %zu", aeroserv__flow_mg_nodes(b, l));
    print_message(" nodes; steady M 0.5 to 12 orders: %d iterations single grid, %d V cycles\n", ra.iterations,
                  rb.iterations);
    assert_true(nlev >= 2);
    for (int l = 1; l <= nlev; l++) {
        assert_true(aeroserv__flow_mg_nodes(b, l) >= 32);
        assert_true(aeroserv__flow_mg_nodes(b, l) * 2 < aeroserv__flow_mg_nodes(b, l - 1));
    }
    assert_true(rb.orders >= 12.0);
    assert_true(2 * rb.iterations < ra.iterations);
    aeroserv_flow_loads la, lb;
    aeroserv_flow_get_loads(a, &la);
    aeroserv_flow_get_loads(b, &lb);
    print_message("  Cl %.10f / %.10f, Cd %.10f / %.10f, Cm %.10f / %.10f\n", la.cl, lb.cl, la.cd, lb.cd, la.cm, lb.cm);
    assert_true(fabs(la.cl - lb.cl) < 1e-9 && fabs(la.cd - lb.cd) < 1e-9 && fabs(la.cm - lb.cm) < 1e-9);
    o.mg_levels = 9;
    assert_int_equal(aeroserv_flow_solve_steady(b, &o, &rb), AEROSERV_ERR_OUT_OF_RANGE);
    o.mg_levels = 2;
    o.mg_cycle = 3;
    assert_int_equal(aeroserv_flow_solve_steady(b, &o, &rb), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(aeroserv_flow_last_error(b), "mg_cycle = 3"));
    aeroserv_flow_destroy(a);
    aeroserv_flow_destroy(b);

    /* uniform flow on a moving grid, dual time with W cycles */
    aeroserv_flow *f = make_flow(m, 0.8, 0.0, 1);
    double dt;
    aeroserv_flow_get_stable_dt(f, &dt);
    dt *= 50;
    motion mo = {m, 2 * 3.14159265358979323846 / (40 * dt), 10 * DEG, 0.05, 10 * DEG, 0};
    aeroserv_flow_dual_opts d;
    aeroserv_flow_dual_opts_init(&d);
    d.max_inner = 5;
    d.mg_levels = 3;
    d.mg_cycle = 2;
    d.floor = 0; /* iterate on the round-off residual (with the floor no iteration would run) */
    aeroserv_flow_dual_report r;
    for (int s = 0; s < 100; s++) assert_int_equal(aeroserv_flow_step_dual(f, dt, move, &mo, &d, &r), AEROSERV_OK);
    double drho, du;
    max_dev(f, m->nn, 0.8, &drho, &du);
    print_message("multigrid dual time, 100 steps on a moving grid: max |rho - 1| = %.3g, max |u - M|, |v| = %.3g\n",
                  drho, du);
    assert_true(drho < 1e-12 && du < 1e-12);
    aeroserv_flow_destroy(f);

    /* a pitching airfoil (M 0.5): 12 dual steps to 8 orders, single grid and V cycles */
    aeroserv_flow *g[2] = {make_flow(m, 0.5, 0.0, 0), make_flow(m, 0.5, 0.0, 0)};
    long inner[2] = {0, 0};
    for (int k = 0; k < 2; k++) {
        aeroserv_flow_steady_opts so;
        aeroserv_flow_steady_opts_init(&so);
        so.orders = 8;
        assert_int_equal(aeroserv_flow_solve_steady(g[k], &so, NULL), AEROSERV_OK);
        double dts;
        aeroserv_flow_get_stable_dt(g[k], &dts);
        motion mp = {m, 2 * 3.14159265358979323846 / (32 * 100 * dts), 2 * DEG, 0, 0, 0};
        aeroserv_flow_dual_opts_init(&d);
        d.max_inner = 2000;
        d.orders = 8;
        d.mg_levels = k ? 3 : 0;
        for (int s = 0; s < 12; s++) {
            assert_int_equal(aeroserv_flow_step_dual(g[k], 100 * dts, move, &mp, &d, &r), AEROSERV_OK);
            assert_int_equal(r.converged, 1);
            inner[k] += r.inner;
        }
    }
    aeroserv_flow_loads l0, l1;
    aeroserv_flow_get_loads(g[0], &l0);
    aeroserv_flow_get_loads(g[1], &l1);
    print_message("multigrid dual time, pitching M 0.5, 12 steps to 8 orders: %ld inner iterations single grid, %ld "
                  "V cycles; Cl %.9f / %.9f\n",
                  inner[0], inner[1], l0.cl, l1.cl);
    assert_true(inner[1] < inner[0]);
    assert_true(fabs(l0.cl - l1.cl) < 1e-6 && fabs(l0.cm - l1.cm) < 1e-6);
    aeroserv_flow_destroy(g[0]);
    aeroserv_flow_destroy(g[1]);
    aeroserv_mesh_destroy(m);
}

/* Dual time with 80 steps per cycle follows the explicit scheme (thousands of steps) on a
 * pitching airfoil; halving the dual step brings it closer (second order). */
static double pitch_cl(const aeroserv_mesh *m, int dual, int steps, int jst_switch, double *dt_used)
{
    aeroserv_flow *f = make_flow_switch(m, 0.5, 0.0, 0, jst_switch);
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 8;
    aeroserv_flow_solve_steady(f, &so, NULL);
    const double k = 0.2, omega = 2 * k * 0.5, period = 2 * 3.14159265358979323846 / omega;
    motion mo = {m, omega, 2 * DEG, 0.0, 0.0, 0};
    double dt = period / steps;
    aeroserv_flow_dual_opts o;
    aeroserv_flow_dual_opts_init(&o);
    o.orders = 7;
    o.max_inner = 400;
    for (int s = 0; s < steps / 4; s++) { /* a quarter cycle: alpha at its maximum */
        if (dual)
            assert_int_equal(aeroserv_flow_step_dual(f, dt, move, &mo, &o, NULL), AEROSERV_OK);
        else
            assert_int_equal(aeroserv_flow_step(f, dt, move, &mo), AEROSERV_OK);
    }
    aeroserv_flow_loads L;
    aeroserv_flow_get_loads(f, &L);
    *dt_used = dt;
    aeroserv_flow_destroy(f);
    return L.cl;
}

static void test_dual_matches_explicit(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 64, 16);
    aeroserv_flow *f = make_flow(m, 0.5, 0.0, 0);
    double dtx;
    aeroserv_flow_get_stable_dt(f, &dtx);
    aeroserv_flow_destroy(f);
    const double period = 2 * 3.14159265358979323846 / 0.2;
    int nx = 4 * (int)ceil(period / dtx / 4);
    double d1, d2, d3, d4;
    double cx = pitch_cl(m, 0, nx, -1, &d1);
    /* the JST switch of the iterate at every evaluation (the scheme of 0.1-0.2) */
    double c20 = pitch_cl(m, 1, 20, AEROSERV_JST_SWITCH_CURRENT, &d2), c40 = pitch_cl(m, 1, 40, AEROSERV_JST_SWITCH_CURRENT, &d3),
           c80 = pitch_cl(m, 1, 80, AEROSERV_JST_SWITCH_CURRENT, &d4);
    print_message("Cl at a quarter pitch cycle: explicit (%d steps/cycle) %.7f; dual 20, 40, 80 steps/cycle: "
                  "%.7f %.7f %.7f\n", nx, cx, c20, c40, c80);
    /* time-step convergence of the dual scheme against the explicit reference: second order
     * would give a ratio of 4 per halving; 20 steps per cycle (5 to the quarter) are not yet
     * asymptotic, so ask for better than order 1.3 there and agreement to 1e-4 at 80 */
    double e20 = fabs(c20 - cx), e40 = fabs(c40 - cx), e80 = fabs(c80 - cx);
    print_message("dual-time error vs explicit, current switch: %.3g, %.3g, %.3g (ratio 20/40: %.2f)\n", e20, e40, e80,
                  e20 / e40);
    assert_true(e20 / e40 > 2.5);
    assert_true(e80 < 1e-4 * fabs(cx));
    /* the default, the switch held over the step (max of t_n and the extrapolation to t_n+1):
     * first order where the switch falls, so a larger error (docs/theory.md 7.3); asked to
     * converge at better than order 1.5 from 40 to 80 steps and to agree to 1e-3 at 80, ten
     * times inside the 1 % of the open-loop time-step study (docs/validation.md) */
    c20 = pitch_cl(m, 1, 20, AEROSERV_JST_SWITCH_HELD, &d2);
    c40 = pitch_cl(m, 1, 40, AEROSERV_JST_SWITCH_HELD, &d3);
    c80 = pitch_cl(m, 1, 80, AEROSERV_JST_SWITCH_HELD, &d4);
    e20 = fabs(c20 - cx), e40 = fabs(c40 - cx), e80 = fabs(c80 - cx);
    print_message("dual-time error vs explicit, held switch: %.3g, %.3g, %.3g (ratio 40/80: %.2f)\n", e20, e40, e80,
                  e40 / e80);
    assert_true(e40 / e80 > 2.83);
    assert_true(e80 < 1e-3 * fabs(cx));
    aeroserv_mesh_destroy(m);
}

/* Transonic NACA 0012 (M 0.8, alpha 1.25 deg): a strong upper and a weak lower shock;
 * subsonic flow has none. */
static void test_shock_positions(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 0, 0);
    aeroserv_flow *f = make_flow(m, 0.8, 1.25, 0);
    aeroserv_flow_steady_opts o;
    aeroserv_flow_steady_opts_init(&o);
    o.orders = 6;
    assert_int_equal(aeroserv_flow_solve_steady(f, &o, NULL), AEROSERV_OK);
    double xu, xl, cps;
    assert_int_equal(aeroserv_flow_get_shocks(f, &xu, &xl, &cps), AEROSERV_OK);
    aeroserv_flow_loads L;
    aeroserv_flow_get_loads(f, &L);
    print_message("M 0.8, alpha 1.25: shocks at x = %.4f (upper), %.4f (lower), Cp* = %.4f; Cl %.4f Cd %.4f Cm %.4f\n",
                  xu, xl, cps, L.cl, L.cd, L.cm);
    assert_true(fabs(cps - (-0.4350)) < 1e-3);
    assert_true(xu > 0.5 && xu < 0.75);
    assert_true(xl > 0.2 && xl < 0.5);
    assert_true(xu > xl);
    aeroserv_flow_destroy(f);
    f = make_flow(m, 0.5, 1.25, 0);
    o.orders = 3;
    assert_int_equal(aeroserv_flow_solve_steady(f, &o, NULL), AEROSERV_OK);
    assert_int_equal(aeroserv_flow_get_shocks(f, &xu, &xl, NULL), AEROSERV_OK);
    assert_true(isnan(xu) && isnan(xl));
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
}


/* Threads: the loops follow a partition fixed by the mesh, so 1 and 2 threads (and the
 * build without OpenMP) give the same bits: steady LU-SGS iterations, explicit RK5 steps
 * and dual-time steps (LU-SGS and Newton-Krylov) on a moving grid, on a mesh of several
 * chunks. */
static void run_threads(const aeroserv_mesh *m, int threads, double *out, aeroserv_flow_loads *loads)
{
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.mach = 0.8;
    fp.alpha_deg = 1.25;
    fp.threads = threads;
    aeroserv_flow *f = NULL;
    assert_int_equal(aeroserv_flow_create(&fp, &f), AEROSERV_OK);
    assert_true(f->nchunk >= 4); /* several chunks: the phases are exercised */
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.max_iter = 40;
    so.orders = 12;
    aeroserv_flow_steady_report sr;
    aeroserv_status st = aeroserv_flow_solve_steady(f, &so, &sr);
    assert_true(st == AEROSERV_OK || st == AEROSERV_ERR_NOT_CONVERGED);
    double dt;
    assert_int_equal(aeroserv_flow_get_stable_dt(f, &dt), AEROSERV_OK);
    motion mo = {m, 2 * 3.14159265358979323846 / (400 * dt), 2 * DEG, 0, 0, 0}; /* pitch from rest */
    for (int s = 0; s < 5; s++) assert_int_equal(aeroserv_flow_step(f, dt, move, &mo), AEROSERV_OK);
    aeroserv_flow_dual_opts o;
    aeroserv_flow_dual_opts_init(&o);
    o.max_inner = 6;
    for (int s = 0; s < 3; s++) assert_int_equal(aeroserv_flow_step_dual(f, 20 * dt, move, &mo, &o, NULL), AEROSERV_OK);
    o.scheme = AEROSERV_STEADY_NEWTON; /* and the Newton-Krylov inner iterations */
    o.max_inner = 3;
    for (int s = 0; s < 2; s++) assert_int_equal(aeroserv_flow_step_dual(f, 20 * dt, move, &mo, &o, NULL), AEROSERV_OK);
    assert_true(aeroserv_flow_get_krylov_total(f) > 0);
    size_t n = m->nn;
    assert_int_equal(aeroserv_flow_get_state(f, out, out + n, out + 2 * n, out + 3 * n, n), AEROSERV_OK);
    assert_int_equal(aeroserv_flow_get_loads(f, loads), AEROSERV_OK);
    aeroserv_flow_destroy(f);
}

static void test_threads_bit_identical(void **state)
{
    (void)state;
    aeroserv_mesh *m = gen_mesh("NACA0012", 256, 40);
    size_t n = m->nn;
    double *a = malloc(4 * n * sizeof *a), *b = malloc(4 * n * sizeof *b);
    assert_non_null(a);
    assert_non_null(b);
    aeroserv_flow_loads la, lb;
    run_threads(m, 1, a, &la);
    run_threads(m, 2, b, &lb);
    assert_true(memcmp(a, b, 4 * n * sizeof *a) == 0);
    assert_true(memcmp(&la, &lb, sizeof la) == 0);
    print_message("1 and 2 threads: identical states (%zu nodes), C_l %.15g\n", n, la.cl);
    free(a);
    free(b);
    aeroserv_mesh_destroy(m);
}

/* A VTU series: the collection names the snapshots in time order, each written; bad names
 * and times refused; an unwritable snapshot leaves the collection as it was. */
static void test_vtu_series(void **state)
{
    (void)state;
    char dir[] = "/tmp/aeroserv_test_series_XXXXXX";
    assert_non_null(mkdtemp(dir));
    aeroserv_mesh *m = gen_mesh("NACA0012", 0, 0);
    aeroserv_flow *f = make_flow(m, 0.5, 0.0, 0);
    char err[256] = "";
    aeroserv_vtu_series *s = NULL;
    assert_int_equal(aeroserv_vtu_series_create(dir, "a/b", &s, err, sizeof err), AEROSERV_ERR_INVALID_ARG);
    assert_null(s);
    assert_non_null(strstr(err, "without '/'"));
    assert_int_equal(aeroserv_vtu_series_create(dir, "flow", &s, err, sizeof err), AEROSERV_OK);
    assert_int_equal(aeroserv_vtu_series_get_count(s), 0);
    assert_int_equal(aeroserv_vtu_series_add(s, f, 0.0), AEROSERV_OK);
    assert_int_equal(aeroserv_vtu_series_add(s, f, 0.5), AEROSERV_OK);
    assert_int_equal(aeroserv_vtu_series_add(s, f, 0.5), AEROSERV_ERR_INVALID_ARG); /* not after the last */
    assert_int_equal(aeroserv_vtu_series_add(s, f, NAN), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_vtu_series_get_count(s), 2);
    char path[512], buf[4096];
    snprintf(path, sizeof path, "%s/flow.pvd", dir);
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    size_t n = fread(buf, 1, sizeof buf - 1, fp);
    buf[n] = 0;
    fclose(fp);
    assert_non_null(strstr(buf, "<DataSet timestep=\"0\" group=\"\" part=\"0\" file=\"flow_000000.vtu\"/>"));
    assert_non_null(strstr(buf, "<DataSet timestep=\"0.5\" group=\"\" part=\"0\" file=\"flow_000001.vtu\"/>"));
    assert_null(strstr(buf, "flow_000002.vtu"));
    /* the next snapshot's path taken by a directory: refused, the collection unchanged */
    char blocker[512];
    snprintf(blocker, sizeof blocker, "%s/flow_000002.vtu", dir);
    assert_int_equal(mkdir(blocker, 0700), 0);
    assert_int_equal(aeroserv_vtu_series_add(s, f, 1.0), AEROSERV_ERR_IO);
    assert_non_null(strstr(aeroserv_vtu_series_last_error(s), "flow_000002.vtu"));
    assert_int_equal(aeroserv_vtu_series_get_count(s), 2);
    fp = fopen(path, "r");
    assert_non_null(fp);
    n = fread(buf, 1, sizeof buf - 1, fp);
    buf[n] = 0;
    fclose(fp);
    assert_null(strstr(buf, "flow_000002.vtu"));
    aeroserv_vtu_series_destroy(s);
    for (int k = 0; k < 2; k++) {
        snprintf(path, sizeof path, "%s/flow_%06d.vtu", dir, k);
        assert_int_equal(remove(path), 0); /* each snapshot was written */
    }
    snprintf(path, sizeof path, "%s/flow.pvd", dir);
    remove(path);
    rmdir(blocker);
    rmdir(dir);
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_freestream_preserved_on_moving_grid),
        cmocka_unit_test(test_freestream_preserved_with_deformer),
        cmocka_unit_test(test_zero_motion_matches_fixed_grid),
        cmocka_unit_test(test_symmetry),
        cmocka_unit_test(test_steady_schemes),
        cmocka_unit_test(test_multigrid),
        cmocka_unit_test(test_shock_positions),
        cmocka_unit_test(test_dual_freestream_moving),
        cmocka_unit_test(test_dual_variable_step_freestream),
        cmocka_unit_test(test_dual_cap_undo),
        cmocka_unit_test(test_dual_matches_explicit),
        cmocka_unit_test(test_breakdown_keeps_last_good_state),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_unmapped_and_wallless_meshes),
        cmocka_unit_test(test_threads_bit_identical),
        cmocka_unit_test(test_dual_roundoff_floor),
        cmocka_unit_test(test_vtu_series),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
