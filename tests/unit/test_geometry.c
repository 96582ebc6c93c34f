/* Unit tests of the geometry module (lib/geometry): NACA 4-digit, NACA 64A, Selig files. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "aeroserv/geometry.h"
#include "geometry/airfoil_tables.h"
#include "geometry/geometry_internal.h"

#define DATA(f) AEROSERV_TEST_DATA "/" f

/* |a - b| <= tol in double precision (cmocka 1.1's float assertion rounds to float) */
#define assert_near(a, b, tol)                                                             \
    do {                                                                                   \
        double a_ = (a), b_ = (b), t_ = (tol);                                             \
        if (!(fabs(a_ - b_) <= t_)) {                                                      \
            print_error("%s = %.17g, %s = %.17g: |diff| %.3g > %.3g\n", #a, a_, #b, b_,      \
                        fabs(a_ - b_), t_);                                                \
            fail();                                                                        \
        }                                                                                  \
    } while (0)

/* ---- helpers ---------------------------------------------------------------------- */

static aeroserv_airfoil *make(const char *name, int open_te, double thickness)
{
    aeroserv_airfoil_params p;
    aeroserv_airfoil_params_init(&p);
    p.name = name;
    p.open_te = open_te;
    p.thickness = thickness;
    aeroserv_airfoil *af = NULL;
    aeroserv_status st = aeroserv_airfoil_create(&p, &af);
    assert_int_equal(st, AEROSERV_OK);
    assert_non_null(af);
    return af;
}

static aeroserv_airfoil *make_file(const char *file, double thickness)
{
    aeroserv_airfoil_params p;
    aeroserv_airfoil_params_init(&p);
    p.name = NULL;
    p.file = file;
    p.thickness = thickness;
    char msg[256] = "";
    p.error_text = msg;
    p.error_text_size = sizeof msg;
    aeroserv_airfoil *af = NULL;
    aeroserv_status st = aeroserv_airfoil_create(&p, &af);
    if (st != AEROSERV_OK) print_error("create(%s): %s\n", file, msg);
    assert_int_equal(st, AEROSERV_OK);
    return af;
}

/* Textbook NACA 4-digit half-thickness at x (Abbott & von Doenhoff). */
static double naca_yt(double tau, double x, double a4)
{
    return 5.0 * tau *
           (0.2969 * sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x - a4 * x * x * x * x);
}

/* Textbook cambered NACA 4-digit surface point at camber-line station xc. */
static void naca_point(double m, double p, double tau, double xc, int upper, double *x, double *y)
{
    double yt = naca_yt(tau, xc, 0.1036), yc, g;
    if (xc < p) {
        yc = m / (p * p) * (2 * p * xc - xc * xc);
        g = 2 * m / (p * p) * (p - xc);
    } else {
        yc = m / ((1 - p) * (1 - p)) * ((1 - 2 * p) + 2 * p * xc - xc * xc);
        g = 2 * m / ((1 - p) * (1 - p)) * (p - xc);
    }
    double th = atan(g), sgn = upper ? 1.0 : -1.0;
    *x = xc - sgn * yt * sin(th);
    *y = yc + sgn * yt * cos(th);
}

static void expect_create_fail(const aeroserv_airfoil_params *p, aeroserv_status want,
                               const char *want_msg)
{
    aeroserv_airfoil *af = (aeroserv_airfoil *)p; /* poison: must be reset to NULL */
    aeroserv_status st = aeroserv_airfoil_create(p, &af);
    assert_int_equal(st, want);
    assert_null(af);
    assert_string_equal(p->error_text, want_msg);
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void expect_file_fail(const char *path, const char *text, aeroserv_status want,
                             const char *want_msg)
{
    write_file(path, text);
    char msg[512] = "x";
    aeroserv_airfoil_params p;
    aeroserv_airfoil_params_init(&p);
    p.name = NULL;
    p.file = path;
    p.error_text = msg;
    p.error_text_size = sizeof msg;
    expect_create_fail(&p, want, want_msg);
    remove(path);
    /* the same through the internal parser */
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv__selig sg;
    aeroserv_status st = aeroserv__selig_parse(&e, text, strlen(text), path, &sg);
    assert_int_equal(st, want);
    assert_string_equal(e.text, want_msg);
    assert_null(sg.x);
}

/* ---- parameters ------------------------------------------------------------------- */

static void test_params_init(void **state)
{
    (void)state;
    aeroserv_airfoil_params p;
    memset(&p, 0x5a, sizeof p);
    aeroserv_airfoil_params_init(&p);
    assert_int_equal(p.struct_size, sizeof p);
    assert_string_equal(p.name, "NACA0012");
    assert_null(p.file);
    assert_int_equal(p.open_te, 0);
    assert_true(p.thickness == 0.0);
    assert_null(p.log);
    assert_null(p.error_text);
    assert_int_equal(p.error_text_size, 0);
    /* defaults give NACA 0012 */
    aeroserv_airfoil *af = NULL;
    assert_int_equal(aeroserv_airfoil_create(&p, &af), AEROSERV_OK);
    aeroserv_airfoil_info info;
    assert_int_equal(aeroserv_airfoil_get_info(af, &info), AEROSERV_OK);
    assert_string_equal(info.name, "NACA 0012");
    assert_string_equal(aeroserv_airfoil_last_error(af), "");
    aeroserv_airfoil_destroy(af);
    aeroserv_airfoil_destroy(NULL);
    assert_string_equal(aeroserv_airfoil_last_error(NULL), "");
}

static void test_struct_size_respected(void **state)
{
    (void)state;
    aeroserv_airfoil_params p;
    aeroserv_airfoil_params_init(&p);
    p.name = "2412";
    p.open_te = 1;
    p.thickness = 0.9; /* invalid, but outside the caller's struct_size: not read */
    p.struct_size = offsetof(aeroserv_airfoil_params, thickness);
    aeroserv_airfoil *af = NULL;
    assert_int_equal(aeroserv_airfoil_create(&p, &af), AEROSERV_OK);
    aeroserv_airfoil_info info;
    aeroserv_airfoil_get_info(af, &info);
    assert_string_equal(info.name, "NACA 2412");
    assert_true(info.te_gap > 0.002); /* open_te was read */
    aeroserv_airfoil_destroy(af);
    /* open_te outside too: closed edge */
    p.struct_size = offsetof(aeroserv_airfoil_params, open_te);
    assert_int_equal(aeroserv_airfoil_create(&p, &af), AEROSERV_OK);
    aeroserv_airfoil_get_info(af, &info);
    assert_true(info.te_gap == 0.0);
    aeroserv_airfoil_destroy(af);
    /* unusable struct_size */
    p.struct_size = 0;
    af = (aeroserv_airfoil *)&p;
    assert_int_equal(aeroserv_airfoil_create(&p, &af), AEROSERV_ERR_INVALID_ARG);
    assert_null(af);
    assert_int_equal(aeroserv_airfoil_create(NULL, &af), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_airfoil_create(&p, NULL), AEROSERV_ERR_INVALID_ARG);
}

/* ---- NACA 4-digit ----------------------------------------------------------------- */

static void check_0012(int open_te)
{
    aeroserv_airfoil *af = make("NACA0012", open_te, 0.0);
    double a4 = open_te ? 0.1015 : 0.1036;
    const double xs[] = {0.0, 0.0025, 0.0125, 0.05, 0.1, 0.2, 0.3, 0.4, 0.6, 0.8, 0.95, 1.0};
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
        double yu, yl, want = naca_yt(0.12, xs[i], a4);
        assert_int_equal(aeroserv_airfoil_get_y(af, xs[i], &yu, &yl), AEROSERV_OK);
        assert_near(yu, want, 1e-14);
        assert_true(yl == -yu);
        /* the same through the surface parameter, x = t^2 */
        double x, y;
        assert_int_equal(aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_UPPER,
                                                            sqrt(xs[i]), &x, &y),
                         AEROSERV_OK);
        assert_near(x, xs[i], 1e-15);
        assert_near(y, want, 1e-14);
    }
    aeroserv_airfoil_info info;
    assert_int_equal(aeroserv_airfoil_get_info(af, &info), AEROSERV_OK);
    assert_string_equal(info.name, "NACA 0012");
    assert_int_equal(info.symmetric, 1);
    assert_true(info.max_camber == 0.0);
    assert_near(info.max_thickness, 0.12, 1e-4);
    if (open_te)
        assert_near(info.te_gap, 2.0 * 0.00126, 1e-14); /* 2 * 5 * 0.12 * 0.0021 */
    else
        assert_true(info.te_gap == 0.0);
    /* location of the maximum thickness */
    double best = 0.0, xb = 0.0;
    for (int k = 0; k <= 1000; k++) {
        double x = k / 1000.0, yu, yl;
        aeroserv_airfoil_get_y(af, x, &yu, &yl);
        if (yu - yl > best) best = yu - yl, xb = x;
    }
    assert_near(xb, 0.30, 0.01);
    assert_near(best, info.max_thickness, 1e-6);
    assert_true(best <= info.max_thickness);
    aeroserv_airfoil_destroy(af);
}

static void test_naca0012_closed(void **state)
{
    (void)state;
    check_0012(0);
}

static void test_naca0012_open(void **state)
{
    (void)state;
    check_0012(1);
}

static void test_naca2412(void **state)
{
    (void)state;
    aeroserv_airfoil *af = make("naca 2412", 0, 0.0);
    aeroserv_airfoil_info info;
    aeroserv_airfoil_get_info(af, &info);
    assert_string_equal(info.name, "NACA 2412");
    assert_int_equal(info.symmetric, 0);
    assert_true(info.max_camber == 0.02);
    assert_near(info.max_thickness, 0.12, 1e-4);
    assert_true(info.te_gap < 1e-15);
    /* camber line (mean of the ordinates) peaks at 0.02 at x = 0.4 */
    double best = -1.0, xb = 0.0;
    for (int k = 1; k < 1000; k++) {
        double x = k / 1000.0, yu, yl;
        aeroserv_airfoil_get_y(af, x, &yu, &yl);
        if (0.5 * (yu + yl) > best) best = 0.5 * (yu + yl), xb = x;
    }
    assert_near(xb, 0.4, 5e-3);
    double yu, yl;
    aeroserv_airfoil_get_y(af, 0.4, &yu, &yl);
    assert_near(0.5 * (yu + yl), 0.02, 1e-13);
    assert_near(yu - yl, 2.0 * naca_yt(0.12, 0.4, 0.1036), 1e-13);
    /* surface points against the textbook formula, offset perpendicular to the camber line */
    for (int k = 0; k <= 50; k++) {
        double t = k / 50.0, x, y, wx, wy;
        for (int up = 0; up < 2; up++) {
            aeroserv_airfoil_get_surface_point(
                af, up ? AEROSERV_SURFACE_UPPER : AEROSERV_SURFACE_LOWER, t, &x, &y);
            naca_point(0.02, 0.4, 0.12, t * t, up, &wx, &wy);
            assert_near(x, wx, 1e-14);
            assert_near(y, wy, 1e-14);
        }
    }
    aeroserv_airfoil_destroy(af);
}

static void test_designations(void **state)
{
    (void)state;
    const char *names[][2] = {{"NACA0012", "NACA 0012"}, {"naca 2412", "NACA 2412"},
                              {"0012", "NACA 0012"},     {" n a C a 4 4 1 2 ", "NACA 4412"},
                              {"0006", "NACA 0006"},     {"6409", "NACA 6409"},
                              {"NACA64A006", "NACA 64A006"}, {"64a010", "NACA 64A010"},
                              {"naca 64A 008", "NACA 64A008"}};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        aeroserv_airfoil *af = make(names[i][0], 0, 0.0);
        aeroserv_airfoil_info info;
        aeroserv_airfoil_get_info(af, &info);
        assert_string_equal(info.name, names[i][1]);
        aeroserv_airfoil_destroy(af);
    }
    aeroserv_airfoil *af = make("4412", 0, 0.0);
    aeroserv_airfoil_info info;
    aeroserv_airfoil_get_info(af, &info);
    assert_true(info.max_camber == 0.04);
    aeroserv_airfoil_destroy(af);
    af = make("6409", 1, 0.0);
    aeroserv_airfoil_get_info(af, &info);
    assert_true(info.max_camber == 0.06);
    assert_near(info.max_thickness, 0.09, 1e-4);
    assert_near(info.te_gap, 2 * 5 * 0.09 * 0.0021, 1e-14);
    aeroserv_airfoil_destroy(af);
}

/* ---- NACA 64A ----------------------------------------------------------------------- */

static void check_table(const char *stem, const char *name, double thick)
{
    const aeroserv__airfoil_table *tb = NULL;
    for (const aeroserv__airfoil_table *t = aeroserv__airfoil_tables; t->name; t++)
        if (strcmp(t->name, stem) == 0) tb = t;
    assert_non_null(tb);
    assert_true(tb->n >= 20);
    aeroserv_airfoil *af = make(name, 0, 0.0);
    for (int i = 0; i < tb->n; i++) {
        double x = tb->x_percent[i] / 100.0, want = tb->y_percent[i] / 100.0, yu, yl;
        assert_int_equal(aeroserv_airfoil_get_y(af, x, &yu, &yl), AEROSERV_OK);
        assert_near(yu, want, 1e-12);
        assert_true(yl == -yu);
        double px, py;
        aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_LOWER, sqrt(x), &px, &py);
        assert_near(px, x, 1e-15);
        assert_near(py, -want, 1e-12);
    }
    aeroserv_airfoil_info info;
    aeroserv_airfoil_get_info(af, &info);
    assert_near(info.max_thickness, thick, 2e-4);
    assert_int_equal(info.symmetric, 1);
    assert_true(info.max_camber == 0.0);
    assert_true(info.te_gap == 0.0);
    /* leading edge: y ~ sqrt(2 r x) */
    double r = tb->le_radius_percent / 100.0, x, y;
    aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_UPPER, 1e-6, &x, &y);
    assert_near(y / 1e-6, sqrt(2.0 * r), 1e-5);
    aeroserv_airfoil_destroy(af);
}

static void test_64a006(void **state)
{
    (void)state;
    check_table("naca64a006", "NACA64A006", 0.06);
}

static void test_64a010(void **state)
{
    (void)state;
    check_table("naca64a010", "64A010", 0.10);
}

static void test_64a_scaled(void **state)
{
    (void)state;
    aeroserv_airfoil *a10 = make("64A010", 0, 0.0);
    aeroserv_airfoil *a08 = make("64A010", 0, 0.08);
    aeroserv_airfoil_info i10, i08;
    aeroserv_airfoil_get_info(a10, &i10);
    aeroserv_airfoil_get_info(a08, &i08);
    assert_near(i08.max_thickness, 0.08, 1e-14);
    assert_string_equal(i08.name, "NACA 64A010");
    double f = 0.08 / i10.max_thickness;
    for (int k = 0; k <= 40; k++) {
        double x = k / 40.0, y10, y08, l08;
        aeroserv_airfoil_get_y(a10, x, &y10, NULL);
        aeroserv_airfoil_get_y(a08, x, &y08, &l08);
        assert_near(y08, f * y10, 1e-15);
        assert_true(l08 == -y08);
    }
    /* a designation without a table: 64A008 scales the nominal thickness by 8/10 */
    aeroserv_airfoil *d08 = make("NACA 64A008", 0, 0.0);
    aeroserv_airfoil_info id;
    aeroserv_airfoil_get_info(d08, &id);
    assert_near(id.max_thickness, 0.8 * i10.max_thickness, 1e-14);
    assert_near(id.max_thickness, 0.08, 2e-4);
    double y, y10;
    aeroserv_airfoil_get_y(d08, 0.3, &y, NULL);
    aeroserv_airfoil_get_y(a10, 0.3, &y10, NULL);
    assert_near(y, 0.8 * y10, 1e-15);
    aeroserv_airfoil_destroy(a10);
    aeroserv_airfoil_destroy(a08);
    aeroserv_airfoil_destroy(d08);
}

static void test_thickness_scaling_naca(void **state)
{
    (void)state;
    aeroserv_airfoil *a = make("2412", 0, 0.15);
    aeroserv_airfoil_info info;
    aeroserv_airfoil_get_info(a, &info);
    assert_near(info.max_thickness, 0.15, 1e-14);
    assert_true(info.max_camber == 0.02);
    double yu, yl;
    aeroserv_airfoil_get_y(a, 0.4, &yu, &yl);
    assert_near(0.5 * (yu + yl), 0.02, 1e-13); /* camber not scaled */
    aeroserv_airfoil_destroy(a);
    a = make("0012", 1, 0.5);
    aeroserv_airfoil_get_info(a, &info);
    assert_near(info.max_thickness, 0.5, 1e-14);
    assert_int_equal(info.symmetric, 1);
    aeroserv_airfoil_destroy(a);
}

/* ---- properties of every section ----------------------------------------------------- */

static aeroserv_airfoil *make_any(int i)
{
    switch (i) {
    case 0: return make("0012", 0, 0.0);
    case 1: return make("0006", 1, 0.0);
    case 2: return make("2412", 0, 0.0);
    case 3: return make("6409", 1, 0.0);
    case 4: return make("64A006", 0, 0.0);
    case 5: return make("64A008", 0, 0.0);
    case 6: return make_file(DATA("naca0012_selig.dat"), 0.0);
    case 7: return make_file(DATA("naca2412.dat"), 0.0);
    default: return make_file(DATA("naca2412.dat"), 0.09);
    }
}
#define N_ANY 9

static void test_mirror_exact(void **state)
{
    (void)state;
    for (int i = 0; i < N_ANY; i++) {
        aeroserv_airfoil *af = make_any(i);
        aeroserv_airfoil_info info;
        aeroserv_airfoil_get_info(af, &info);
        int want = i == 0 || i == 1 || i == 4 || i == 5 || i == 6;
        assert_int_equal(info.symmetric, want);
        double xu, yu, xl, yl;
        aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_UPPER, 0.0, &xu, &yu);
        aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_LOWER, 0.0, &xl, &yl);
        assert_true(xu == xl && yu == yl); /* one leading-edge point */
        if (want) {
            for (int k = 0; k <= 997; k++) {
                double t = k / 997.0;
                aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_UPPER, t, &xu, &yu);
                aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_LOWER, t, &xl, &yl);
                assert_memory_equal(&xu, &xl, sizeof xu);
                assert_true(yl == -yu);
                aeroserv_airfoil_get_y(af, t * t, &yu, &yl);
                assert_true(yl == -yu);
            }
        }
        aeroserv_airfoil_destroy(af);
    }
}

/* The surface joined through the leading edge, tau in [-1, 1] (tau < 0: lower surface). */
static void joined(const aeroserv_airfoil *af, double tau, double *x, double *y)
{
    aeroserv_airfoil_get_surface_point(af, tau >= 0 ? AEROSERV_SURFACE_UPPER : AEROSERV_SURFACE_LOWER,
                                       fabs(tau), x, y);
}

static void test_smooth_leading_edge(void **state)
{
    (void)state;
    const double h = 1e-3;
    for (int i = 0; i < N_ANY; i++) {
        aeroserv_airfoil *af = make_any(i);
        double worst = 0.0, worst1 = 0.0;
        for (int k = -100; k <= 100; k++) {
            double tau = k * h, x0, y0, xm, ym, xp, yp;
            joined(af, tau - h, &xm, &ym);
            joined(af, tau, &x0, &y0);
            joined(af, tau + h, &xp, &yp);
            if (fabs(tau) + h > 1.0) continue;
            double d2 = hypot(xp - 2 * x0 + xm, yp - 2 * y0 + ym) / (h * h);
            if (d2 > worst) worst = d2;
            double d1 = hypot(xp - xm, yp - ym) / (2 * h);
            if (d1 > worst1) worst1 = d1;
        }
        /* bounded second differences: no kink at the LE (a kink gives ~1/h) */
        assert_true(worst < 10.0);
        assert_true(worst1 > 0.05);
        /* clustering: x close to t^2 */
        for (int k = 0; k <= 10; k++) {
            double t = k / 10.0, x, y;
            aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_UPPER, t, &x, &y);
            assert_near(x, t * t, 0.06);
            aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_LOWER, t, &x, &y);
            assert_near(x, t * t, 0.06);
        }
        aeroserv_airfoil_destroy(af);
    }
}

static void test_get_y_consistency(void **state)
{
    (void)state;
    for (int i = 0; i < N_ANY; i++) {
        aeroserv_airfoil *af = make_any(i);
        for (int k = 10; k <= 200; k++) {
            double t = k / 200.0;
            for (int up = 0; up < 2; up++) {
                double x, y, yu, yl;
                aeroserv_airfoil_get_surface_point(
                    af, up ? AEROSERV_SURFACE_UPPER : AEROSERV_SURFACE_LOWER, t, &x, &y);
                if (x < 0.0 || x > 1.0) continue;
                assert_int_equal(aeroserv_airfoil_get_y(af, x, &yu, &yl), AEROSERV_OK);
                assert_near(up ? yu : yl, y, 1e-12);
            }
        }
        double yu = 1, yl = 1;
        assert_int_equal(aeroserv_airfoil_get_y(af, 0.0, &yu, NULL), AEROSERV_OK);
        assert_int_equal(aeroserv_airfoil_get_y(af, 1.0, NULL, &yl), AEROSERV_OK);
        assert_true(fabs(yl) < 1e-3);
        aeroserv_airfoil_destroy(af);
    }
}

/* ---- Selig files ------------------------------------------------------------------------ */

static void compare_sections(const aeroserv_airfoil *a, const aeroserv_airfoil *b, double tol)
{
    for (int k = 1; k <= 400; k++) {
        double x = 0.002 + (1.0 - 0.002) * k / 400.0, au, al, bu, bl;
        assert_int_equal(aeroserv_airfoil_get_y(a, x, &au, &al), AEROSERV_OK);
        assert_int_equal(aeroserv_airfoil_get_y(b, x, &bu, &bl), AEROSERV_OK);
        assert_near(au, bu, tol);
        assert_near(al, bl, tol);
    }
}

static void test_selig_0012(void **state)
{
    (void)state;
    aeroserv_airfoil *s = make_file(DATA("naca0012_selig.dat"), 0.0);
    aeroserv_airfoil *a = make("0012", 0, 0.0);
    compare_sections(s, a, 1e-5);
    aeroserv_airfoil_info is, ia;
    aeroserv_airfoil_get_info(s, &is);
    aeroserv_airfoil_get_info(a, &ia);
    assert_string_equal(is.name, "NACA 0012 (closed TE, x_c = t^2, t = k/100, from the formula)");
    assert_int_equal(is.symmetric, 1);
    assert_near(is.max_thickness, ia.max_thickness, 1e-5);
    assert_true(is.max_camber == 0.0);
    assert_true(is.te_gap == 0.0);
    aeroserv_airfoil_destroy(s);
    aeroserv_airfoil_destroy(a);
}

static void test_selig_2412(void **state)
{
    (void)state;
    aeroserv_airfoil *s = make_file(DATA("naca2412.dat"), 0.0);
    aeroserv_airfoil *a = make("2412", 0, 0.0);
    compare_sections(s, a, 1e-5);
    aeroserv_airfoil_info is;
    aeroserv_airfoil_get_info(s, &is);
    assert_int_equal(is.symmetric, 0);
    assert_near(is.max_camber, 0.02, 1e-5);
    assert_near(is.max_thickness, 0.12, 1e-3);
    assert_true(is.te_gap == 0.0);
    double x, y;
    aeroserv_airfoil_get_surface_point(s, AEROSERV_SURFACE_UPPER, 0.0, &x, &y);
    assert_true(x == 0.0 && y == 0.0);
    aeroserv_airfoil_get_surface_point(s, AEROSERV_SURFACE_UPPER, 1.0, &x, &y);
    assert_true(x == 1.0 && y == 0.0);
    aeroserv_airfoil_destroy(s);
    /* thickness scaling of a file section */
    s = make_file(DATA("naca2412.dat"), 0.09);
    aeroserv_airfoil_get_info(s, &is);
    assert_near(is.max_thickness, 0.09, 1e-12);
    aeroserv_airfoil_destroy(s);
    aeroserv_airfoil_destroy(a);
}

/* Points from the formula, scaled, rotated and shifted: normalised back to unit chord. */
static void test_points_normalised(void **state)
{
    (void)state;
    enum { N = 81 };
    double x[2 * N - 1], y[2 * N - 1];
    double ang = 5.0 * 3.14159265358979323846 / 180.0, sc = 2.5;
    for (int i = 0; i < 2 * N - 1; i++) {
        int up = i < N;
        double t = up ? (double)(N - 1 - i) / (N - 1) : (double)(i - N + 1) / (N - 1);
        double px = t * t, py = (up ? 1 : -1) * naca_yt(0.12, px, 0.1036);
        if (i == 0 || i == 2 * N - 2) py = 0.0;
        x[i] = 3.0 + sc * (cos(ang) * px - sin(ang) * py);
        y[i] = -1.0 + sc * (sin(ang) * px + cos(ang) * py);
    }
    aeroserv_airfoil *s = NULL;
    assert_int_equal(aeroserv_airfoil_create_from_points(x, y, 2 * N - 1, NULL, &s), AEROSERV_OK);
    aeroserv_airfoil *a = make("0012", 0, 0.0);
    compare_sections(s, a, 2e-5);
    double px, py;
    aeroserv_airfoil_get_surface_point(s, AEROSERV_SURFACE_LOWER, 0.0, &px, &py);
    assert_true(px == 0.0 && py == 0.0);
    aeroserv_airfoil_get_surface_point(s, AEROSERV_SURFACE_LOWER, 1.0, &px, &py);
    assert_near(px, 1.0, 1e-14);
    assert_near(py, 0.0, 1e-14);
    aeroserv_airfoil_destroy(s);
    /* clockwise order is accepted (reversed) */
    double rx[2 * N - 1], ry[2 * N - 1];
    for (int i = 0; i < 2 * N - 1; i++) rx[i] = x[2 * N - 2 - i], ry[i] = y[2 * N - 2 - i];
    assert_int_equal(aeroserv_airfoil_create_from_points(rx, ry, 2 * N - 1, NULL, &s), AEROSERV_OK);
    compare_sections(s, a, 2e-5);
    aeroserv_airfoil_destroy(s);
    aeroserv_airfoil_destroy(a);
    /* too few points / duplicate */
    char msg[256];
    aeroserv_airfoil_params p;
    aeroserv_airfoil_params_init(&p);
    p.error_text = msg;
    p.error_text_size = sizeof msg;
    assert_int_equal(aeroserv_airfoil_create_from_points(x, y, 4, &p, &s), AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(msg, "points: fewer than 5 points (found 4)");
    x[3] = x[2], y[3] = y[2];
    assert_int_equal(aeroserv_airfoil_create_from_points(x, y, 9, &p, &s), AEROSERV_ERR_INVALID_ARG);
    assert_null(s);
    assert_true(strncmp(msg, "points: point 3: duplicate of the previous point", 48) == 0);
}

static void test_lednicer(void **state)
{
    (void)state;
    char buf[16384];
    size_t n = 0;
    enum { N = 61 };
    n += (size_t)snprintf(buf + n, sizeof buf - n, "NACA 0012 Lednicer\n%d. %d.\n\n", N, N);
    for (int s = 0; s < 2; s++) {
        for (int k = 0; k < N; k++) {
            double t = (double)k / (N - 1), x = t * t, yv = naca_yt(0.12, x, 0.1036);
            if (k == N - 1) yv = 0.0;
            n += (size_t)snprintf(buf + n, sizeof buf - n, "%.10f %.10f\n", x, s ? -yv : yv);
        }
        n += (size_t)snprintf(buf + n, sizeof buf - n, "\n");
    }
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv__selig sg;
    assert_int_equal(aeroserv__selig_parse(&e, buf, n, "led.dat", &sg), AEROSERV_OK);
    assert_int_equal(sg.lednicer, 1);
    assert_int_equal(sg.n, 2 * N - 1);
    assert_string_equal(sg.title, "NACA 0012 Lednicer");
    assert_true(sg.x[0] == 1.0 && sg.x[N - 1] == 0.0 && sg.y[N] < 0.0);
    aeroserv_airfoil *s = NULL, *a = make("0012", 0, 0.0);
    assert_int_equal(aeroserv_airfoil_create_from_points(sg.x, sg.y, sg.n, NULL, &s), AEROSERV_OK);
    compare_sections(s, a, 5e-5);
    aeroserv_airfoil_info info;
    aeroserv_airfoil_get_info(s, &info);
    assert_int_equal(info.symmetric, 1);
    aeroserv_airfoil_destroy(s);
    aeroserv_airfoil_destroy(a);
    aeroserv__selig_free(&sg);
}

/* ---- bad input: exact status and message -------------------------------------------- */

#define GOOD_HEAD "test section\n1.0 0.0\n0.5 0.06\n0.0 0.0\n"

static void test_bad_files(void **state)
{
    (void)state;
    expect_file_fail("geom_truncated.dat", GOOD_HEAD "0.5 -0.06\n0.9", AEROSERV_ERR_PARSE,
                     "geom_truncated.dat:6: expected 2 numbers, found 1: '0.9'");
    expect_file_fail("geom_few.dat", GOOD_HEAD "\n0.5 -0.06\n\n", AEROSERV_ERR_PARSE,
                     "geom_few.dat:6: fewer than 5 points (found 4): '0.5 -0.06'");
    expect_file_fail("geom_title_only.dat", "title only\n", AEROSERV_ERR_PARSE,
                     "geom_title_only.dat:1: fewer than 5 points (found 0): 'title only'");
    expect_file_fail("geom_empty.dat", "", AEROSERV_ERR_PARSE, "geom_empty.dat:1: empty file: ''");
    expect_file_fail("geom_nan.dat", GOOD_HEAD "0.5 nan\n1.0 0.0\n", AEROSERV_ERR_PARSE,
                     "geom_nan.dat:5: NaN or infinite coordinate: 'nan'");
    expect_file_fail("geom_inf.dat", GOOD_HEAD "-inf 0.1\n1.0 0.0\n", AEROSERV_ERR_PARSE,
                     "geom_inf.dat:5: NaN or infinite coordinate: '-inf'");
    expect_file_fail("geom_malformed.dat", GOOD_HEAD "0.5x -0.06\n1.0 0.0\n", AEROSERV_ERR_PARSE,
                     "geom_malformed.dat:5: malformed number: '0.5x'");
    expect_file_fail("geom_comma.dat", GOOD_HEAD "0.5,-0.06\n1.0 0.0\n", AEROSERV_ERR_PARSE,
                     "geom_comma.dat:5: malformed number: '0.5,-0.06'");
    expect_file_fail("geom_three.dat", GOOD_HEAD "0.5 -0.06 1\n1.0 0.0\n", AEROSERV_ERR_PARSE,
                     "geom_three.dat:5: expected 2 numbers, found 3: '0.5 -0.06 1'");
    expect_file_fail("geom_dup.dat", GOOD_HEAD "0.5 -0.06\n0.5 -0.06\n1.0 0.0\n",
                     AEROSERV_ERR_PARSE, "geom_dup.dat:6: duplicate consecutive point: '0.5 -0.06'");
    expect_file_fail("geom_nole.dat", "one surface\n1 0\n0.8 0.02\n0.6 0.03\n0.4 0.04\n0 0.05\n",
                     AEROSERV_ERR_PARSE,
                     "geom_nole.dat:2: no leading edge (the point farthest from the trailing "
                     "edge is an end point): '1 0'");
    expect_file_fail("geom_led.dat", "lednicer\n3. 3.\n0 0\n0.5 0.06\n1 0\n0 0\n0.5 -0.06\n",
                     AEROSERV_ERR_PARSE,
                     "geom_led.dat:2: Lednicer header announces 3 + 3 points, found 5: '3. 3.'");
    /* a missing file */
    char msg[512];
    aeroserv_airfoil_params p;
    aeroserv_airfoil_params_init(&p);
    p.name = NULL;
    p.file = "geom_no_such_file.dat";
    p.error_text = msg;
    p.error_text_size = sizeof msg;
    aeroserv_airfoil *af = NULL;
    assert_int_equal(aeroserv_airfoil_create(&p, &af), AEROSERV_ERR_IO);
    assert_null(af);
    assert_true(strncmp(msg, "geom_no_such_file.dat: cannot open", 34) == 0);
    /* the good head plus one more point parses */
    write_file("geom_ok.dat", GOOD_HEAD "\n0.5 -0.06\n\n1.0 0.0\n\n");
    p.file = "geom_ok.dat";
    assert_int_equal(aeroserv_airfoil_create(&p, &af), AEROSERV_OK);
    remove("geom_ok.dat");
    aeroserv_airfoil_info info;
    aeroserv_airfoil_get_info(af, &info);
    assert_string_equal(info.name, "test section");
    assert_int_equal(info.symmetric, 1);
    aeroserv_airfoil_destroy(af);
}

/* A fuzzer's input (fuzz.selig): the farthest point from the trailing edge is tied between
 * an interior point and an end point, and the clockwise list is reversed before the section
 * is built. The check accepts the interior one; the builder must take the same point, not
 * the end point: it read s[-1] there and refused the points as degenerate. */
static void test_farthest_point_tie(void **state)
{
    (void)state;
    const double x[] = {6.0, 0.0, 1.9962, 1.0, 0.0}, y[] = {0.1, 72.0, 0.0872, 0.1, 72.0};
    aeroserv_airfoil *af = NULL;
    aeroserv_status st = aeroserv_airfoil_create_from_points(x, y, 5, NULL, &af);
    assert_int_equal(st, AEROSERV_OK);
    aeroserv_airfoil_info info;
    assert_int_equal(aeroserv_airfoil_get_info(af, &info), AEROSERV_OK);
    assert_true(isfinite(info.max_thickness) && info.max_thickness > 0);
    aeroserv_airfoil_destroy(af);
}

static int g_log_calls;
static void count_log(void *user, aeroserv_log_level level, const char *message)
{
    (void)user;
    (void)message;
    if (level == AEROSERV_LOG_ERROR) g_log_calls++;
}

static void test_bad_params(void **state)
{
    (void)state;
    char msg[512];
    aeroserv_airfoil_params p;
    aeroserv_airfoil_params_init(&p);
    p.error_text = msg;
    p.error_text_size = sizeof msg;
    p.log = count_log;
    p.name = "NACA23012";
    expect_create_fail(&p, AEROSERV_ERR_INVALID_ARG, "name: unknown airfoil designation 'NACA23012'");
    assert_int_equal(g_log_calls, 1);
    p.name = "NACA 00x2";
    expect_create_fail(&p, AEROSERV_ERR_INVALID_ARG, "name: unknown airfoil designation 'NACA 00x2'");
    p.name = "";
    expect_create_fail(&p, AEROSERV_ERR_INVALID_ARG, "name: unknown airfoil designation ''");
    p.name = "0000";
    expect_create_fail(&p, AEROSERV_ERR_INVALID_ARG, "name: thickness 0% outside [1, 50] in '0000'");
    p.name = "2012";
    expect_create_fail(&p, AEROSERV_ERR_INVALID_ARG,
                       "name: camber 2% with camber position 00% in '2012'");
    p.name = "64A210";
    expect_create_fail(&p, AEROSERV_ERR_INVALID_ARG,
                       "name: cambered 64A sections are not supported: '64A210'");
    p.name = "0012";
    p.thickness = 0.6;
    expect_create_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "thickness: 0.6 outside (0, 0.5]");
    p.thickness = -0.1;
    expect_create_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "thickness: -0.1 outside (0, 0.5]");
    p.thickness = NAN;
    expect_create_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "thickness: nan outside (0, 0.5]");
    p.thickness = 0.0;
    p.name = NULL;
    expect_create_fail(&p, AEROSERV_ERR_INVALID_ARG, "name, file: both NULL");
    /* getters */
    aeroserv_airfoil *af = make("0012", 0, 0.0);
    double x, y;
    assert_int_equal(aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_UPPER, 1.5, &x, &y),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_UPPER, NAN, &x, &y),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_airfoil_get_surface_point(af, (aeroserv_surface)0, 0.5, &x, &y),
                     AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_airfoil_get_surface_point(NULL, AEROSERV_SURFACE_UPPER, 0.5, &x, &y),
                     AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_airfoil_get_y(af, -0.1, &x, &y), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_airfoil_get_y(af, 1.0000001, &x, &y), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_airfoil_get_info(af, NULL), AEROSERV_ERR_INVALID_ARG);
    aeroserv_airfoil_destroy(af);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_params_init),
        cmocka_unit_test(test_struct_size_respected),
        cmocka_unit_test(test_naca0012_closed),
        cmocka_unit_test(test_naca0012_open),
        cmocka_unit_test(test_naca2412),
        cmocka_unit_test(test_designations),
        cmocka_unit_test(test_64a006),
        cmocka_unit_test(test_64a010),
        cmocka_unit_test(test_64a_scaled),
        cmocka_unit_test(test_thickness_scaling_naca),
        cmocka_unit_test(test_mirror_exact),
        cmocka_unit_test(test_smooth_leading_edge),
        cmocka_unit_test(test_get_y_consistency),
        cmocka_unit_test(test_selig_0012),
        cmocka_unit_test(test_selig_2412),
        cmocka_unit_test(test_points_normalised),
        cmocka_unit_test(test_lednicer),
        cmocka_unit_test(test_bad_files),
        cmocka_unit_test(test_farthest_point_tie),
        cmocka_unit_test(test_bad_params),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
