/* Unit tests of the adaptive LQ controller (lib/control/controller.c): the DARE by the
 * Schur method against the equation itself, the limit of the Riccati difference iteration
 * and closed-loop stability; unstabilisable models; bad parameters; saturation; the
 * observable canonical state from data. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aeroserv/controller.h"
#include "aeroserv/estimator.h"

#define NMAX 8

typedef struct lcg { uint64_t s; } lcg;
static double lcg_next(lcg *g)
{
    g->s = g->s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(g->s >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/* 1 - a_1 q^-1 - a_2 q^-2 = 1 - 2 r cos w q^-1 + r^2 q^-2 */
static void mode(double r, double w, double *p, double *q)
{
    *p = -2 * r * cos(w);
    *q = r * r;
}

/* a from the product of two second-order factors */
static void two_modes(double r1, double w1, double r2, double w2, double *a)
{
    double p1, q1, p2, q2;
    mode(r1, w1, &p1, &q1);
    mode(r2, w2, &p2, &q2);
    a[0] = -(p1 + p2);
    a[1] = -(q1 + q2 + p1 * p2);
    a[2] = -(p1 * q2 + p2 * q1);
    a[3] = -(q1 * q2);
}

typedef struct system {
    const char *name;
    int na, nb;
    double theta[2 * NMAX];
} system_t;

static void make_systems(system_t s[4])
{
    memset(s, 0, 4 * sizeof *s);
    /* 2nd order, lightly damped: poles 0.99 exp(+-0.4 i) (zeta 2.5 %) */
    s[0].name = "2nd-order lightly damped";
    s[0].na = s[0].nb = 2;
    double p, q;
    mode(0.99, 0.4, &p, &q);
    s[0].theta[0] = -p;
    s[0].theta[1] = -q;
    s[0].theta[2] = 0.3;
    s[0].theta[3] = 0.15;
    /* 4th order with an unstable mode: poles 1.05 exp(+-0.5 i), 0.9 exp(+-1.4 i) */
    s[1].name = "unstable 4th-order";
    s[1].na = s[1].nb = 4;
    two_modes(1.05, 0.5, 0.9, 1.4, s[1].theta);
    s[1].theta[4] = 0.2;
    s[1].theta[5] = -0.1;
    s[1].theta[6] = 0.05;
    s[1].theta[7] = 0.02;
    /* random 4th order from a fixed seed */
    s[2].name = "random 4th-order";
    s[2].na = s[2].nb = 4;
    lcg g = {31415};
    for (int i = 0; i < 8; i++) s[2].theta[i] = lcg_next(&g);
    /* n_a = 2 < n_b = 3: A singular (infinite eigenvalues in the pencil) */
    s[3].name = "n_a 2, n_b 3 (singular A)";
    s[3].na = 2;
    s[3].nb = 3;
    mode(1.02, 0.7, &p, &q);
    s[3].theta[0] = -p;
    s[3].theta[1] = -q;
    s[3].theta[2] = 0.5;
    s[3].theta[3] = -0.3;
    s[3].theta[4] = 0.1;
}

static aeroserv_controller *make(int na, int nb, double r_u, double beta_max)
{
    aeroserv_controller_params cp;
    aeroserv_controller_params_init(&cp);
    cp.n_a = na;
    cp.n_b = nb;
    cp.r_u = r_u;
    cp.beta_max = beta_max;
    aeroserv_controller *c = NULL;
    assert_int_equal(aeroserv_controller_create(&cp, &c), AEROSERV_OK);
    assert_non_null(c);
    return c;
}

/* RHS(P) = Q + A^T P A - A^T P B (r + B^T P B)^{-1} B^T P A with Q = I, in plain loops */
static void rhs(int n, const double *A, const double *B, double r, const double *P, double *out)
{
    double PA[NMAX * NMAX], PB[NMAX], w[NMAX], s = r;
    for (int i = 0; i < n; i++) {
        PB[i] = 0.0;
        for (int j = 0; j < n; j++) {
            PA[i * n + j] = 0.0;
            for (int m = 0; m < n; m++) PA[i * n + j] += P[i * n + m] * A[m * n + j];
            PB[i] += P[i * n + j] * B[j];
        }
    }
    for (int i = 0; i < n; i++) s += B[i] * PB[i];
    for (int j = 0; j < n; j++) {
        w[j] = 0.0;
        for (int i = 0; i < n; i++) w[j] += A[i * n + j] * PB[i];
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double v = (i == j) ? 1.0 : 0.0;
            for (int m = 0; m < n; m++) v += A[m * n + i] * PA[m * n + j];
            out[i * n + j] = v - w[i] * w[j] / s;
        }
}

static double rel_diff(int n, const double *X, const double *Y)
{
    double d = 0.0, y = 0.0;
    for (int i = 0; i < n * n; i++) {
        d += (X[i] - Y[i]) * (X[i] - Y[i]);
        y += Y[i] * Y[i];
    }
    return sqrt(d / y);
}

static double spectral_radius(int n, const double *M)
{
    double a[NMAX * NMAX], wr[NMAX], wi[NMAX], rho = 0.0;
    memcpy(a, M, (size_t)(n * n) * sizeof *a);
    assert_int_equal(LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', n, a, n, wr, wi, NULL, 1, NULL, 1), 0);
    for (int i = 0; i < n; i++)
        if (hypot(wr[i], wi[i]) > rho) rho = hypot(wr[i], wi[i]);
    return rho;
}

/* ---- DARE ------------------------------------------------------------------------------------ */

static void test_dare(void **state)
{
    (void)state;
    system_t sys[4];
    make_systems(sys);
    for (int t = 0; t < 4; t++) {
        const system_t *s = &sys[t];
        aeroserv_controller *c = make(s->na, s->nb, 0.01, HUGE_VAL);
        int n = aeroserv_controller_get_order(c);
        assert_int_equal(n, s->na > s->nb ? s->na : s->nb);
        assert_int_equal(aeroserv_controller_is_engaged(c), 0);
        assert_int_equal(aeroserv_controller_engage(c, s->theta), AEROSERV_OK);
        assert_int_equal(aeroserv_controller_is_engaged(c), 1);
        double P[NMAX * NMAX], R[NMAX * NMAX], A[NMAX * NMAX], B[NMAX], C[NMAX], K[NMAX];
        size_t nn = (size_t)n;
        assert_int_equal(aeroserv_controller_get_riccati(c, P, nn), AEROSERV_OK);
        assert_int_equal(aeroserv_controller_get_gain(c, K, nn), AEROSERV_OK);
        assert_int_equal(aeroserv_controller_get_model(c, A, B, C, nn), AEROSERV_OK);
        assert_int_equal(aeroserv_controller_get_riccati(c, P, nn + 1), AEROSERV_ERR_SIZE_MISMATCH);
        /* the realisation: first column a, superdiagonal ones, B = b, C = e1 */
        for (int i = 0; i < n; i++) {
            assert_true(A[i * n] == (i < s->na ? s->theta[i] : 0.0));
            assert_true(B[i] == (i < s->nb ? s->theta[s->na + i] : 0.0));
            assert_true(C[i] == (i == 0 ? 1.0 : 0.0));
            for (int j = 1; j < n; j++) assert_true(A[i * n + j] == (j == i + 1 ? 1.0 : 0.0));
        }
        /* the equation, checked independently */
        rhs(n, A, B, 0.01, P, R);
        double res = rel_diff(n, R, P);
        assert_true(res < 1e-10);
        assert_true(fabs(aeroserv_controller_get_dare_residual(c) - res) < 1e-12);
        /* gain K = (r + B'PB)^-1 B'PA */
        double s_ = 0.01, kerr = 0.0;
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) s_ += B[i] * P[i * n + j] * B[j];
        for (int j = 0; j < n; j++) {
            double v = 0.0;
            for (int i = 0; i < n; i++)
                for (int m = 0; m < n; m++) v += B[i] * P[i * n + m] * A[m * n + j];
            kerr = fmax(kerr, fabs(v / s_ - K[j]) / (fabs(K[j]) + 1e-300 + fabs(v / s_)));
        }
        assert_true(kerr < 1e-10);
        /* closed loop A - B K */
        double Acl[NMAX * NMAX];
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) Acl[i * n + j] = A[i * n + j] - B[i] * K[j];
        double rho_ol = spectral_radius(n, A), rho_cl = spectral_radius(n, Acl);
        assert_true(rho_cl < 1.0);
        /* limit of the Riccati difference iteration from P = Q = I, with the library's update */
        double Id[NMAX * NMAX] = {0}, Pit[NMAX * NMAX], Pold[NMAX * NMAX];
        for (int i = 0; i < n; i++) Id[i * n + i] = 1.0;
        assert_int_equal(aeroserv_controller_set_riccati(c, Id, nn), AEROSERV_OK);
        int it = 0;
        double step = 1.0;
        memcpy(Pold, Id, sizeof Id);
        while (it < 200000 && step > 1e-15) {
            assert_int_equal(aeroserv_controller_update(c, s->theta), AEROSERV_OK);
            assert_int_equal(aeroserv_controller_get_riccati(c, Pit, nn), AEROSERV_OK);
            step = rel_diff(n, Pold, Pit);
            memcpy(Pold, Pit, sizeof Pit);
            it++;
        }
        double dit = rel_diff(n, Pit, P);
        assert_true(dit < 1e-8);
        double pnorm = 0.0;
        for (int i = 0; i < n * n; i++) pnorm += P[i] * P[i];
        print_message("%-26s n %d: open-loop rho %.4f, DARE residual %.2e, ||P||_F %.4g, closed-loop rho %.4f, "
                      "Riccati iteration %d steps, ||P_it - P||/||P|| %.2e\n",
                      s->name, n, rho_ol, res, sqrt(pnorm), rho_cl, it, dit);
        aeroserv_controller_destroy(c);
    }
}

/* ---- unstabilisable models ----------------------------------------------------------------- */

static void test_not_stabilisable(void **state)
{
    (void)state;
    /* B = 0 with an unstable A */
    double th[8];
    two_modes(1.05, 0.5, 0.9, 1.4, th);
    for (int i = 4; i < 8; i++) th[i] = 0.0;
    aeroserv_controller *c = make(4, 4, 0.01, 0.1);
    assert_int_equal(aeroserv_controller_engage(c, th), AEROSERV_ERR_NOT_CONVERGED);
    assert_string_equal(aeroserv_controller_last_error(c),
                        "controller: engage: model not stabilisable: the stable deflating subspace has a singular "
                        "Z11 block (rcond < 1e-12)");
    assert_int_equal(aeroserv_controller_is_engaged(c), 0);
    double x[4] = {1, 0, 0, 0}, u = 0.0, P[16];
    assert_int_equal(aeroserv_controller_command(c, x, &u, NULL), AEROSERV_ERR_STATE);
    assert_int_equal(aeroserv_controller_get_riccati(c, P, 4), AEROSERV_ERR_STATE);
    assert_int_equal(aeroserv_controller_update(c, th), AEROSERV_ERR_STATE);
    assert_string_equal(aeroserv_controller_last_error(c), "controller: update: not engaged (call engage first)");

    /* B = 0 with a mode on the unit circle (1.0 exp(+-0.5 i)) */
    two_modes(1.0, 0.5, 0.9, 1.4, th);
    assert_int_equal(aeroserv_controller_engage(c, th), AEROSERV_ERR_NOT_CONVERGED);
    const char *msg = aeroserv_controller_last_error(c);
    print_message("unit-circle mode, B = 0: %s\n", msg);
    assert_true(strncmp(msg, "controller: engage: model not stabilisable: ", 44) == 0);

    /* uncontrollable unstable mode with B != 0: b cancels the unstable pair,
     * B(q) = (1 - 2 r cos w q^-1 + r^2 q^-2) (0.3 q^-1 + 0.1 q^-2) with r = 1.05 */
    double p, q;
    mode(1.05, 0.5, &p, &q);
    two_modes(1.05, 0.5, 0.9, 1.4, th);
    th[4] = 0.3;
    th[5] = 0.3 * p + 0.1;
    th[6] = 0.3 * q + 0.1 * p;
    th[7] = 0.1 * q;
    assert_int_equal(aeroserv_controller_engage(c, th), AEROSERV_ERR_NOT_CONVERGED);
    print_message("pole-zero cancellation at |z| = 1.05: %s\n", aeroserv_controller_last_error(c));
    aeroserv_controller_destroy(c);

    /* B = 0 with a stable A is fine: P solves the Stein equation, K = 0 */
    two_modes(0.9, 0.5, 0.8, 1.4, th);
    for (int i = 4; i < 8; i++) th[i] = 0.0;
    c = make(4, 4, 0.01, 0.1);
    assert_int_equal(aeroserv_controller_engage(c, th), AEROSERV_OK);
    double K[4];
    assert_int_equal(aeroserv_controller_get_gain(c, K, 4), AEROSERV_OK);
    for (int i = 0; i < 4; i++) assert_true(K[i] == 0.0);
    aeroserv_controller_destroy(c);
}

/* ---- parameters ------------------------------------------------------------------------------- */

static void expect_create_error(aeroserv_controller_params *cp, const char *msg)
{
    char buf[AEROSERV_ERROR_TEXT_MAX] = "x";
    cp->error_text = buf;
    cp->error_text_size = sizeof buf;
    aeroserv_controller *c = (aeroserv_controller *)cp;
    assert_int_equal(aeroserv_controller_create(cp, &c), AEROSERV_ERR_OUT_OF_RANGE);
    assert_null(c);
    assert_string_equal(buf, msg);
}

static void test_bad_params(void **state)
{
    (void)state;
    aeroserv_controller_params cp;
    aeroserv_controller_params_init(&cp);
    cp.r_u = 0.0;
    expect_create_error(&cp, "controller: r_u = 0: must be > 0 and finite");
    cp.r_u = -0.01;
    expect_create_error(&cp, "controller: r_u = -0.01: must be > 0 and finite");
    cp.r_u = NAN;
    expect_create_error(&cp, "controller: r_u = nan: must be > 0 and finite");
    aeroserv_controller_params_init(&cp);
    cp.beta_max = 0.0;
    expect_create_error(&cp, "controller: beta_max = 0: must be > 0");
    cp.beta_max = -0.1;
    expect_create_error(&cp, "controller: beta_max = -0.1: must be > 0");
    aeroserv_controller_params_init(&cp);
    cp.n_modes = 0;
    expect_create_error(&cp, "controller: n_modes = 0: must be >= 1");
    aeroserv_controller_params_init(&cp);
    double Q[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1};
    cp.Q = Q;
    expect_create_error(&cp, "controller: Q: smallest eigenvalue -1 < 0: must be positive semidefinite");
    Q[15] = 1.0;
    Q[1] = 0.5;
    expect_create_error(&cp, "controller: Q[0][1] = 0.5, Q[1][0] = 0: Q must be symmetric");

    /* bad theta on engage */
    aeroserv_controller *c = make(4, 4, 0.01, 0.1);
    double th[8] = {0.1, 0, 0, 0, 1, 0, 0, 0};
    th[5] = NAN;
    assert_int_equal(aeroserv_controller_engage(c, th), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_controller_last_error(c), "controller: engage: theta[5] = nan: must be finite");
    assert_int_equal(aeroserv_controller_engage(c, NULL), AEROSERV_ERR_INVALID_ARG);
    aeroserv_controller_destroy(c);
    aeroserv_controller_destroy(NULL);
}

/* A non-identity Q changes P (and still satisfies its own DARE) */
static void test_weight(void **state)
{
    (void)state;
    system_t sys[4];
    make_systems(sys);
    aeroserv_controller_params cp;
    aeroserv_controller_params_init(&cp);
    double Q[16] = {0};
    Q[0] = 1.0; /* weight on y_{k+1} only: x_{k+1}(1) = y_{k+1} */
    cp.Q = Q;
    aeroserv_controller *c = NULL;
    assert_int_equal(aeroserv_controller_create(&cp, &c), AEROSERV_OK);
    assert_int_equal(aeroserv_controller_engage(c, sys[1].theta), AEROSERV_OK);
    assert_true(aeroserv_controller_get_dare_residual(c) < 1e-10);
    double A[16], B[4], K[4], Acl[16];
    assert_int_equal(aeroserv_controller_get_model(c, A, B, NULL, 4), AEROSERV_OK);
    assert_int_equal(aeroserv_controller_get_gain(c, K, 4), AEROSERV_OK);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) Acl[i * 4 + j] = A[i * 4 + j] - B[i] * K[j];
    assert_true(spectral_radius(4, Acl) < 1.0);
    aeroserv_controller_destroy(c);
}

/* ---- command and saturation ------------------------------------------------------------------- */

static void test_saturation(void **state)
{
    (void)state;
    system_t sys[4];
    make_systems(sys);
    const double bmax = 4.0 * 3.14159265358979323846 / 180.0;
    aeroserv_controller *c = make(4, 4, 0.01, bmax);
    assert_int_equal(aeroserv_controller_engage(c, sys[1].theta), AEROSERV_OK);
    double K[4];
    assert_int_equal(aeroserv_controller_get_gain(c, K, 4), AEROSERV_OK);
    /* small state: linear */
    double x[4] = {1e-3, -2e-3, 5e-4, 1e-4}, u = 0.0, ref = 0.0;
    int sat = -1;
    for (int i = 0; i < 4; i++) ref -= K[i] * x[i];
    assert_int_equal(aeroserv_controller_command(c, x, &u, &sat), AEROSERV_OK);
    assert_true(fabs(u - ref) <= 1e-15 * fabs(ref) + 1e-300);
    assert_int_equal(sat, 0);
    assert_true(fabs(u) < bmax);
    /* large state both ways: clipped */
    for (int i = 0; i < 4; i++) x[i] = 1e3 * K[i];
    assert_int_equal(aeroserv_controller_command(c, x, &u, &sat), AEROSERV_OK);
    assert_true(u == -bmax);
    assert_int_equal(sat, 1);
    for (int i = 0; i < 4; i++) x[i] = -x[i];
    assert_int_equal(aeroserv_controller_command(c, x, &u, NULL), AEROSERV_OK);
    assert_true(u == bmax);
    x[2] = NAN;
    assert_int_equal(aeroserv_controller_command(c, x, &u, &sat), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_controller_last_error(c), "controller: command: state[2] = nan: must be finite");
    /* reset disengages */
    assert_int_equal(aeroserv_controller_reset(c), AEROSERV_OK);
    assert_int_equal(aeroserv_controller_is_engaged(c), 0);
    assert_int_equal(aeroserv_controller_command(c, x, &u, &sat), AEROSERV_ERR_STATE);
    aeroserv_controller_destroy(c);
}

/* ---- the state from data, and the closed loop --------------------------------------------------- */

static void test_state_and_loop(void **state)
{
    (void)state;
    system_t sys[4];
    make_systems(sys);
    for (int t = 1; t < 4; t += 2) { /* the unstable 4th order and the n_a != n_b model */
        const system_t *s = &sys[t];
        aeroserv_controller *c = make(s->na, s->nb, 0.01, HUGE_VAL);
        aeroserv_estimator_params ep;
        aeroserv_estimator_params_init(&ep);
        ep.n_a = s->na;
        ep.n_b = s->nb;
        aeroserv_estimator *e = NULL;
        assert_int_equal(aeroserv_estimator_create(&ep, &e), AEROSERV_OK);
        assert_int_equal(aeroserv_controller_engage(c, s->theta), AEROSERV_OK);
        int n = aeroserv_controller_get_order(c);
        double A[NMAX * NMAX], B[NMAX], x[NMAX] = {0}, xn[NMAX], xe[NMAX], phi[2 * NMAX];
        assert_int_equal(aeroserv_controller_get_model(c, A, B, NULL, (size_t)n), AEROSERV_OK);
        lcg g = {4242};
        double u = 0.0, worst = 0.0, y_end = 0.0, y_peak = 0.0;
        for (int k = 0; k < 300; k++) {
            double y = x[0];
            assert_int_equal(aeroserv_estimator_step(e, u, y, NULL), AEROSERV_OK);
            assert_int_equal(aeroserv_estimator_get_regressor(e, phi, (size_t)(s->na + s->nb)), AEROSERV_OK);
            assert_int_equal(aeroserv_controller_get_state(c, y, phi, xe), AEROSERV_OK);
            for (int i = 0; i < n; i++) worst = fmax(worst, fabs(xe[i] - x[i]));
            if (k < 24) {
                u = 0.014 * lcg_next(&g); /* learning: random within +-0.8 deg */
            } else {
                assert_int_equal(aeroserv_controller_update(c, s->theta), AEROSERV_OK);
                assert_int_equal(aeroserv_controller_command(c, xe, &u, NULL), AEROSERV_OK);
            }
            if (fabs(y) > y_peak) y_peak = fabs(y);
            y_end = fabs(y);
            for (int i = 0; i < n; i++) {
                xn[i] = B[i] * u;
                for (int j = 0; j < n; j++) xn[i] += A[i * n + j] * x[j];
            }
            memcpy(x, xn, sizeof xn);
        }
        print_message("%s: state from data max error %.2e; closed loop |y| peak %.3e, at k = 299 %.3e\n", s->name,
                      worst, y_peak, y_end);
        assert_true(worst < 1e-14);
        assert_true(y_end < 1e-10 * y_peak);
        aeroserv_estimator_destroy(e);
        aeroserv_controller_destroy(c);
    }
}

/* The adaptive chain on the unstable 4th-order plant: 24 learning samples with a random flap
 * within +-0.8 deg, then engage with the estimate and one Riccati step per sample with the
 * latest estimate (the schedule of docs/closed-loop.md §1), beta_max = 4 deg. */
static void test_adaptive_loop(void **state)
{
    (void)state;
    system_t sys[4];
    make_systems(sys);
    const double *th = sys[1].theta;
    aeroserv_estimator *e = NULL;
    aeroserv_estimator_params ep;
    aeroserv_estimator_params_init(&ep);
    assert_int_equal(aeroserv_estimator_create(&ep, &e), AEROSERV_OK);
    aeroserv_controller *c = make(4, 4, 0.01, 4.0 * 3.14159265358979323846 / 180.0);
    double yh[4] = {0}, uh[4] = {0}, u = 0.0, est[8], phi[8], x[4], y_peak = 0.0, y = 0.0;
    int nsat = 0;
    lcg g = {2718};
    for (int k = 0; k < 400; k++) {
        memmove(uh + 1, uh, 3 * sizeof(double));
        uh[0] = u;
        y = 0.0;
        for (int i = 0; i < 4; i++) y += th[i] * yh[i] + th[4 + i] * uh[i];
        if (k == 72) y += 0.01; /* disturbance 48 samples after engagement */
        memmove(yh + 1, yh, 3 * sizeof(double));
        yh[0] = y;
        assert_int_equal(aeroserv_estimator_step(e, u, y, NULL), AEROSERV_OK);
        assert_int_equal(aeroserv_estimator_get_theta(e, est, 8), AEROSERV_OK);
        if (k < 24) {
            u = 0.014 * lcg_next(&g);
            continue;
        }
        if (k == 24)
            assert_int_equal(aeroserv_controller_engage(c, est), AEROSERV_OK);
        else
            assert_int_equal(aeroserv_controller_update(c, est), AEROSERV_OK);
        assert_int_equal(aeroserv_estimator_get_regressor(e, phi, 8), AEROSERV_OK);
        assert_int_equal(aeroserv_controller_get_state(c, y, phi, x), AEROSERV_OK);
        int sat = 0;
        assert_int_equal(aeroserv_controller_command(c, x, &u, &sat), AEROSERV_OK);
        nsat += sat;
        if (fabs(y) > y_peak) y_peak = fabs(y);
    }
    double err = 0.0;
    for (int i = 0; i < 8; i++) err = fmax(err, fabs(est[i] - th[i]));
    print_message("adaptive loop: |y| peak %.3e, |y| at k = 399 %.3e, saturated samples %d, "
                  "|theta - true| %.2e\n", y_peak, fabs(y), nsat, err);
    /* closed-loop data carry little excitation, so theta drifts in directions the control
     * does not need; the loop still regulates y */
    assert_true(fabs(y) < 1e-4 * y_peak);
    aeroserv_estimator_destroy(e);
    aeroserv_controller_destroy(c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dare),
        cmocka_unit_test(test_not_stabilisable),
        cmocka_unit_test(test_bad_params),
        cmocka_unit_test(test_weight),
        cmocka_unit_test(test_saturation),
        cmocka_unit_test(test_state_and_loop),
        cmocka_unit_test(test_adaptive_loop),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
