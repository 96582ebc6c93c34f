/* Unit tests of the U-D recursive least-squares ARMA estimator (lib/control/estimator.c):
 * convergence on noise-free data, equality with the conventional RLS update, long-run
 * positivity of D with forgetting, reset, bad input. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "aeroserv/estimator.h"

#define NA 4
#define NB 4
#define NT (NA + NB)

/* Fixed-seed LCG (Knuth's MMIX constants): uniform in [-1, 1). */
typedef struct lcg { uint64_t s; } lcg;
static double lcg_next(lcg *g)
{
    g->s = g->s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(g->s >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/* The test system: two lightly damped modes, poles 0.98 exp(+-0.5 i) and 0.95 exp(+-1.3 i),
 * i.e. damping ratios about 4 % and 4 %; denominator (1 - 2 r1 cos w1 q^-1 + r1^2 q^-2)
 * (1 - 2 r2 cos w2 q^-1 + r2^2 q^-2) = 1 - a_1 q^-1 - .. - a_4 q^-4. */
static void true_theta(double th[NT])
{
    double r1 = 0.98, w1 = 0.5, r2 = 0.95, w2 = 1.3;
    double p1 = -2 * r1 * cos(w1), q1 = r1 * r1, p2 = -2 * r2 * cos(w2), q2 = r2 * r2;
    double c1 = p1 + p2, c2 = q1 + q2 + p1 * p2, c3 = p1 * q2 + p2 * q1, c4 = q1 * q2;
    th[0] = -c1;
    th[1] = -c2;
    th[2] = -c3;
    th[3] = -c4;
    th[4] = 0.5;
    th[5] = -0.2;
    th[6] = 0.3;
    th[7] = 0.1;
}

/* ARMA plant with history: y_k from (y_{k-1..}, u_{k-1..}) plus optional noise. */
typedef struct plant {
    double th[NT];
    double yh[NA], uh[NB]; /* yh[0] = y_{k-1}, uh[0] = u_{k-1} */
} plant;

static void plant_init(plant *p)
{
    memset(p, 0, sizeof *p);
    true_theta(p->th);
}

/* Output y_k given u_{k-1} (shifted into the history first). */
static double plant_output(plant *p, double u_prev)
{
    memmove(p->uh + 1, p->uh, (NB - 1) * sizeof(double));
    p->uh[0] = u_prev;
    double y = 0.0;
    for (int i = 0; i < NA; i++) y += p->th[i] * p->yh[i];
    for (int i = 0; i < NB; i++) y += p->th[NA + i] * p->uh[i];
    memmove(p->yh + 1, p->yh, (NA - 1) * sizeof(double));
    p->yh[0] = y;
    return y;
}

static aeroserv_estimator *make(double lambda, double p0)
{
    aeroserv_estimator_params ep;
    aeroserv_estimator_params_init(&ep);
    ep.lambda = lambda;
    ep.p0 = p0;
    aeroserv_estimator *e = NULL;
    assert_int_equal(aeroserv_estimator_create(&ep, &e), AEROSERV_OK);
    assert_non_null(e);
    return e;
}

static double theta_error(const aeroserv_estimator *e, const double *ref)
{
    double th[NT], m = 0.0;
    assert_int_equal(aeroserv_estimator_get_theta(e, th, NT), AEROSERV_OK);
    for (int i = 0; i < NT; i++)
        if (fabs(th[i] - ref[i]) > m) m = fabs(th[i] - ref[i]);
    return m;
}

/* ---- (a) convergence on noise-free data -------------------------------------------------- */

/* Run up to nmax samples; return the first sample count at which the estimate is within tol. */
static int samples_to_converge(double lambda, double p0, int nmax, double tol, double *final_err)
{
    aeroserv_estimator *e = make(lambda, p0);
    plant pl;
    plant_init(&pl);
    lcg g = {12345};
    double u = 0.0;
    int hit = -1;
    for (int k = 0; k < nmax; k++) {
        double y = plant_output(&pl, u);
        assert_int_equal(aeroserv_estimator_step(e, u, y, NULL), AEROSERV_OK);
        u = lcg_next(&g);
        double err = theta_error(e, pl.th);
        if (err < tol && hit < 0) hit = k + 1;
        if (err >= tol) hit = -1; /* must stay converged */
    }
    *final_err = theta_error(e, pl.th);
    aeroserv_estimator_destroy(e);
    return hit;
}

static void test_convergence(void **state)
{
    (void)state;
    double err1, err2, err3;
    /* lambda = 1: the prior p0 I biases theta by about |theta| / (p0 N var(phi)): a large
     * p0 is needed for 1e-8 within 2000 samples. */
    int n1 = samples_to_converge(1.0, 1e10, 2000, 1e-8, &err1);
    /* lambda = 0.98: the prior is forgotten as 0.98^k, the default p0 = 1e4 suffices */
    int n2 = samples_to_converge(0.98, 1e4, 2000, 1e-8, &err2);
    /* lambda = 1 with the default p0 = 1e4: converging, but only as 1/N */
    int n3 = samples_to_converge(1.0, 1e4, 2000, 1e-8, &err3);
    print_message("convergence to 1e-8: lambda 1, p0 1e10: %d samples (err at 2000: %.2e); "
                  "lambda 0.98, p0 1e4: %d samples (err %.2e); lambda 1, p0 1e4: err at 2000 %.2e\n",
                  n1, err1, n2, err2, err3);
    assert_true(n1 > 0 && n1 <= 2000);
    assert_true(n2 > 0 && n2 <= 2000);
    assert_true(err1 < 1e-8 && err2 < 1e-8);
    assert_true(err3 < 1e-3);
    (void)n3;
}

/* n_a != n_b: y_k = 1.6 y_{k-1} - 0.8 y_{k-2} + 0.4 u_{k-1} + 0.2 u_{k-2} - 0.1 u_{k-3} */
static void test_separate_orders(void **state)
{
    (void)state;
    aeroserv_estimator_params ep;
    aeroserv_estimator_params_init(&ep);
    ep.n_a = 2;
    ep.n_b = 3;
    ep.lambda = 0.98;
    aeroserv_estimator *e = NULL;
    assert_int_equal(aeroserv_estimator_create(&ep, &e), AEROSERV_OK);
    int na = 0, nb = 0;
    assert_int_equal(aeroserv_estimator_get_orders(e, &na, &nb), AEROSERV_OK);
    assert_int_equal(na, 2);
    assert_int_equal(nb, 3);
    const double th[5] = {1.6, -0.8, 0.4, 0.2, -0.1};
    double yh[2] = {0, 0}, uh[3] = {0, 0, 0}, u = 0.0;
    lcg g = {99};
    for (int k = 0; k < 1000; k++) {
        uh[2] = uh[1];
        uh[1] = uh[0];
        uh[0] = u;
        double y = th[0] * yh[0] + th[1] * yh[1] + th[2] * uh[0] + th[3] * uh[1] + th[4] * uh[2];
        yh[1] = yh[0];
        yh[0] = y;
        assert_int_equal(aeroserv_estimator_step(e, u, y, NULL), AEROSERV_OK);
        u = lcg_next(&g);
    }
    double est[5], phi[5];
    assert_int_equal(aeroserv_estimator_get_theta(e, est, 4), AEROSERV_ERR_SIZE_MISMATCH);
    assert_int_equal(aeroserv_estimator_get_theta(e, est, 5), AEROSERV_OK);
    for (int i = 0; i < 5; i++) assert_true(fabs(est[i] - th[i]) < 1e-10);
    /* the regressor of the latest update: (y_{k-1}, y_{k-2}, u_{k-1}, u_{k-2}, u_{k-3}) */
    assert_int_equal(aeroserv_estimator_get_regressor(e, phi, 5), AEROSERV_OK);
    assert_true(phi[0] == yh[1] && phi[2] == uh[0] && phi[3] == uh[1] && phi[4] == uh[2]);
    aeroserv_estimator_destroy(e);
}

/* ---- (b) equality with the conventional RLS update -------------------------------------- */

static void conventional_rls(double lambda)
{
    const double p0 = 1e4;
    aeroserv_estimator *e = make(lambda, p0);
    double P[NT][NT] = {{0}}, th[NT] = {0}, phi[NT] = {0};
    for (int i = 0; i < NT; i++) P[i][i] = p0;
    plant pl;
    plant_init(&pl);
    lcg g = {777};
    double u = 0.0, y_last = 0.0, worst_th = 0.0, worst_p = 0.0, worst_e = 0.0;
    for (int k = 0; k < 500; k++) {
        double y = plant_output(&pl, u);
        double eps_ud = 0.0;
        assert_int_equal(aeroserv_estimator_step(e, u, y, &eps_ud), AEROSERV_OK);
        /* conventional: phi, e, K = P phi / (lambda + phi' P phi), theta += K e,
         * P = (P - K phi' P) / lambda, symmetrised */
        memmove(phi + 1, phi, (NA - 1) * sizeof(double));
        phi[0] = y_last;
        memmove(phi + NA + 1, phi + NA, (NB - 1) * sizeof(double));
        phi[NA] = u;
        double eps = y;
        for (int i = 0; i < NT; i++) eps -= phi[i] * th[i];
        double Pphi[NT], s = lambda;
        for (int i = 0; i < NT; i++) {
            Pphi[i] = 0.0;
            for (int j = 0; j < NT; j++) Pphi[i] += P[i][j] * phi[j];
            s += phi[i] * Pphi[i];
        }
        for (int i = 0; i < NT; i++) th[i] += Pphi[i] / s * eps;
        for (int i = 0; i < NT; i++)
            for (int j = 0; j < NT; j++) P[i][j] = (P[i][j] - Pphi[i] * Pphi[j] / s) / lambda;
        for (int i = 0; i < NT; i++)
            for (int j = i + 1; j < NT; j++) P[i][j] = P[j][i] = 0.5 * (P[i][j] + P[j][i]);
        y_last = y;
        u = lcg_next(&g);

        /* compare theta, the prediction error and P = U D U^T */
        double d_th = theta_error(e, th);
        if (d_th > worst_th) worst_th = d_th;
        if (fabs(eps - eps_ud) > worst_e) worst_e = fabs(eps - eps_ud);
        double U[NT * NT], D[NT], pn = 0.0, dn = 0.0;
        assert_int_equal(aeroserv_estimator_get_factors(e, U, D, NT), AEROSERV_OK);
        for (int i = 0; i < NT; i++)
            for (int j = 0; j < NT; j++) {
                double pij = 0.0;
                for (int m = 0; m < NT; m++) pij += U[i * NT + m] * D[m] * U[j * NT + m];
                dn += (pij - P[i][j]) * (pij - P[i][j]);
                pn += P[i][j] * P[i][j];
            }
        if (sqrt(dn / pn) > worst_p) worst_p = sqrt(dn / pn);
    }
    print_message("U-D vs conventional RLS, lambda %.2f, 500 samples: max |dtheta| %.2e, max |de| %.2e, "
                  "max ||dP||/||P|| %.2e\n",
                  lambda, worst_th, worst_e, worst_p);
    assert_true(worst_th < 1e-9);
    assert_true(worst_e < 1e-9);
    assert_true(worst_p < 1e-9);
    aeroserv_estimator_destroy(e);
}

static void test_conventional_lambda1(void **state)
{
    (void)state;
    conventional_rls(1.0);
}

static void test_conventional_lambda098(void **state)
{
    (void)state;
    conventional_rls(0.98);
}

/* ---- (c) 10^6 updates with forgetting ------------------------------------------------------ */

static void test_long_run(void **state)
{
    (void)state;
    aeroserv_estimator *e = make(0.98, 1e4);
    plant pl;
    plant_init(&pl);
    lcg g = {2024};
    double u = 0.0, dmin = INFINITY, dmax = 0.0, worst = 0.0;
    clock_t t0 = clock();
    for (long k = 0; k < 1000000; k++) {
        /* random excitation with equation noise of amplitude 1e-3 */
        double y = plant_output(&pl, u) + 1e-3 * lcg_next(&g);
        pl.yh[0] = y;
        if (aeroserv_estimator_step(e, u, y, NULL) != AEROSERV_OK) fail();
        u = lcg_next(&g);
        if ((k + 1) % 1000 == 0) {
            double D[NT];
            assert_int_equal(aeroserv_estimator_get_factors(e, NULL, D, NT), AEROSERV_OK);
            for (int i = 0; i < NT; i++) {
                if (!(D[i] > 0.0 && isfinite(D[i]))) fail_msg("D[%d] = %g at update %ld", i, D[i], k + 1);
                if (D[i] < dmin) dmin = D[i];
                if (D[i] > dmax) dmax = D[i];
            }
            double err = theta_error(e, pl.th);
            if (!(err < 0.05)) fail_msg("|theta - theta_true| = %g at update %ld", err, k + 1);
            if (k > 10000 && err > worst) worst = err;
        }
    }
    double secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
    assert_int_equal(aeroserv_estimator_get_count(e), 1000000);
    print_message("10^6 updates, lambda 0.98, noise 1e-3: D in [%.3e, %.3e], max |theta - true| %.2e "
                  "(after 10^4), %.2f s\n",
                  dmin, dmax, worst, secs);
    aeroserv_estimator_destroy(e);
}

/* ---- (d) reset --------------------------------------------------------------------------- */

static void run_samples(aeroserv_estimator *e, int n, uint64_t seed)
{
    plant pl;
    plant_init(&pl);
    lcg g = {seed};
    double u = 0.0;
    for (int k = 0; k < n; k++) {
        double y = plant_output(&pl, u);
        assert_int_equal(aeroserv_estimator_step(e, u, y, NULL), AEROSERV_OK);
        u = lcg_next(&g);
    }
}

static void test_reset(void **state)
{
    (void)state;
    aeroserv_estimator *e = make(1.0, 1e4), *f = make(1.0, 1e4);
    run_samples(e, 300, 5);
    double th_a[NT], th_b[NT], U[NT * NT], D[NT], phi[NT];
    assert_int_equal(aeroserv_estimator_get_theta(e, th_a, NT), AEROSERV_OK);

    /* covariance reset keeps theta and the regressor */
    assert_int_equal(aeroserv_estimator_get_regressor(e, phi, NT), AEROSERV_OK);
    assert_int_equal(aeroserv_estimator_reset_covariance(e, 50.0), AEROSERV_OK);
    assert_int_equal(aeroserv_estimator_get_theta(e, th_b, NT), AEROSERV_OK);
    assert_memory_equal(th_a, th_b, sizeof th_a);
    assert_int_equal(aeroserv_estimator_get_factors(e, U, D, NT), AEROSERV_OK);
    for (int i = 0; i < NT; i++) {
        assert_true(D[i] == 50.0);
        for (int j = 0; j < NT; j++) assert_true(U[i * NT + j] == (i == j ? 1.0 : 0.0));
    }
    assert_int_equal(aeroserv_estimator_reset_covariance(e, 0.0), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_estimator_last_error(e), "estimator: p0 = 0: must be > 0 and finite");
    assert_int_equal(aeroserv_estimator_reset_covariance(e, NAN), AEROSERV_ERR_OUT_OF_RANGE);

    /* full reset: the same data give bit-identical results as a fresh estimator */
    run_samples(e, 77, 6);
    assert_int_equal(aeroserv_estimator_reset(e), AEROSERV_OK);
    assert_int_equal(aeroserv_estimator_get_count(e), 0);
    assert_true(aeroserv_estimator_get_prediction_error(e) == 0.0);
    assert_int_equal(aeroserv_estimator_get_theta(e, th_b, NT), AEROSERV_OK);
    assert_int_equal(aeroserv_estimator_get_regressor(e, phi, NT), AEROSERV_OK);
    assert_int_equal(aeroserv_estimator_get_factors(e, U, D, NT), AEROSERV_OK);
    for (int i = 0; i < NT; i++) {
        assert_true(th_b[i] == 0.0 && phi[i] == 0.0 && D[i] == 1e4);
        for (int j = 0; j < NT; j++) assert_true(U[i * NT + j] == (i == j ? 1.0 : 0.0));
    }
    run_samples(e, 300, 5);
    run_samples(f, 300, 5);
    assert_int_equal(aeroserv_estimator_get_theta(e, th_a, NT), AEROSERV_OK);
    assert_int_equal(aeroserv_estimator_get_theta(f, th_b, NT), AEROSERV_OK);
    assert_memory_equal(th_a, th_b, sizeof th_a);
    assert_true(aeroserv_estimator_get_prediction_error(e) == aeroserv_estimator_get_prediction_error(f));

    /* set_theta and set_lambda */
    double bad[NT] = {0};
    bad[3] = NAN;
    assert_int_equal(aeroserv_estimator_set_theta(e, bad, NT), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_estimator_last_error(e), "estimator: theta[3] = nan: must be finite");
    assert_int_equal(aeroserv_estimator_set_theta(e, bad, NT - 1), AEROSERV_ERR_SIZE_MISMATCH);
    assert_int_equal(aeroserv_estimator_set_lambda(e, 0.0), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_estimator_set_lambda(e, 0.99), AEROSERV_OK);
    aeroserv_estimator_destroy(e);
    aeroserv_estimator_destroy(f);
}

/* theta0 is the starting point of create and reset */
static void test_theta0(void **state)
{
    (void)state;
    double th0[NT];
    true_theta(th0);
    aeroserv_estimator_params ep;
    aeroserv_estimator_params_init(&ep);
    ep.theta0 = th0;
    aeroserv_estimator *e = NULL;
    assert_int_equal(aeroserv_estimator_create(&ep, &e), AEROSERV_OK);
    th0[0] = 100.0; /* copied at create */
    true_theta(th0);
    run_samples(e, 50, 8); /* exact model: zero prediction errors, theta unchanged */
    assert_true(fabs(aeroserv_estimator_get_prediction_error(e)) < 1e-12);
    assert_true(theta_error(e, th0) < 1e-12);
    assert_int_equal(aeroserv_estimator_reset(e), AEROSERV_OK);
    assert_true(theta_error(e, th0) == 0.0);
    aeroserv_estimator_destroy(e);
}

/* ---- (e) bad input --------------------------------------------------------------------------- */

static void expect_create_error(aeroserv_estimator_params *ep, aeroserv_status st, const char *msg)
{
    char buf[AEROSERV_ERROR_TEXT_MAX];
    buf[0] = 'x';
    buf[1] = 0;
    ep->error_text = buf;
    ep->error_text_size = sizeof buf;
    aeroserv_estimator *e = (aeroserv_estimator *)ep; /* must be set to NULL */
    assert_int_equal(aeroserv_estimator_create(ep, &e), st);
    assert_null(e);
    assert_string_equal(buf, msg);
}

static void test_bad_input(void **state)
{
    (void)state;
    aeroserv_estimator_params ep;
    aeroserv_estimator_params_init(&ep);
    ep.n_modes = 0;
    expect_create_error(&ep, AEROSERV_ERR_OUT_OF_RANGE, "estimator: n_modes = 0: must be >= 1");
    aeroserv_estimator_params_init(&ep);
    ep.n_a = -1;
    expect_create_error(&ep, AEROSERV_ERR_OUT_OF_RANGE, "estimator: n_a = -1: out of range [0, 256] (0: 2 n_modes)");
    aeroserv_estimator_params_init(&ep);
    ep.lambda = 0.0;
    expect_create_error(&ep, AEROSERV_ERR_OUT_OF_RANGE, "estimator: lambda = 0: out of range (0, 1]");
    ep.lambda = 1.5;
    expect_create_error(&ep, AEROSERV_ERR_OUT_OF_RANGE, "estimator: lambda = 1.5: out of range (0, 1]");
    ep.lambda = NAN;
    expect_create_error(&ep, AEROSERV_ERR_OUT_OF_RANGE, "estimator: lambda = nan: out of range (0, 1]");
    aeroserv_estimator_params_init(&ep);
    ep.p0 = 0.0;
    expect_create_error(&ep, AEROSERV_ERR_OUT_OF_RANGE, "estimator: p0 = 0: must be > 0 and finite");
    ep.p0 = -3.0;
    expect_create_error(&ep, AEROSERV_ERR_OUT_OF_RANGE, "estimator: p0 = -3: must be > 0 and finite");
    ep.p0 = INFINITY;
    expect_create_error(&ep, AEROSERV_ERR_OUT_OF_RANGE, "estimator: p0 = inf: must be > 0 and finite");

    aeroserv_estimator *e = NULL;
    assert_int_equal(aeroserv_estimator_create(NULL, &e), AEROSERV_ERR_INVALID_ARG);
    aeroserv_estimator_params_init(&ep);
    assert_int_equal(aeroserv_estimator_create(&ep, NULL), AEROSERV_ERR_INVALID_ARG);

    /* NaN samples are refused and leave the estimator unchanged */
    e = make(1.0, 1e4);
    run_samples(e, 20, 3);
    double th_a[NT], th_b[NT], phi_a[NT], phi_b[NT], err = 7.0;
    assert_int_equal(aeroserv_estimator_get_theta(e, th_a, NT), AEROSERV_OK);
    assert_int_equal(aeroserv_estimator_get_regressor(e, phi_a, NT), AEROSERV_OK);
    assert_int_equal(aeroserv_estimator_step(e, 0.1, NAN, &err), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_estimator_last_error(e), "estimator: step: y = nan: sample must be finite");
    assert_int_equal(aeroserv_estimator_step(e, INFINITY, 0.2, &err), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_estimator_last_error(e), "estimator: step: u_prev = inf: sample must be finite");
    assert_true(err == 7.0);
    assert_int_equal(aeroserv_estimator_get_count(e), 20);
    assert_int_equal(aeroserv_estimator_get_theta(e, th_b, NT), AEROSERV_OK);
    assert_int_equal(aeroserv_estimator_get_regressor(e, phi_b, NT), AEROSERV_OK);
    assert_memory_equal(th_a, th_b, sizeof th_a);
    assert_memory_equal(phi_a, phi_b, sizeof phi_a);
    assert_int_equal(aeroserv_estimator_step(NULL, 0.0, 0.0, NULL), AEROSERV_ERR_INVALID_ARG);
    aeroserv_estimator_destroy(e);
    aeroserv_estimator_destroy(NULL);
    assert_string_equal(aeroserv_estimator_last_error(NULL), "");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_convergence),
        cmocka_unit_test(test_separate_orders),
        cmocka_unit_test(test_conventional_lambda1),
        cmocka_unit_test(test_conventional_lambda098),
        cmocka_unit_test(test_long_run),
        cmocka_unit_test(test_reset),
        cmocka_unit_test(test_theta0),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
