/* Unit tests of response identification (lib/flutter/identify.c): log decrement, matrix
 * pencil and classification on synthetic signals. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aeroserv/identify.h"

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

#define ZETA 0.02
#define OMEGA 1.3
#define DT 0.02
#define N 3000 /* 60 time units, 12.4 cycles */

/* ---- signals ---------------------------------------------------------------------- */

/* Fixed-seed LCG (Knuth's MMIX constants): uniform in [-1, 1). */
typedef struct lcg { uint64_t s; } lcg;
static double lcg_next(lcg *g)
{
    g->s = g->s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(g->s >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/* y += a exp(-zeta omega t) cos(omega sqrt(1 - zeta^2) t + phi) */
static void add_mode(double *y, size_t n, double dt, double zeta, double omega, double a,
                     double phi)
{
    double wd = omega * sqrt(1.0 - zeta * zeta);
    for (size_t k = 0; k < n; k++) {
        double t = (double)k * dt;
        y[k] += a * exp(-zeta * omega * t) * cos(wd * t + phi);
    }
}

/* y += level * uniform noise in [-level, level) */
static void add_noise(double *y, size_t n, double level, uint64_t seed)
{
    lcg g = { seed };
    for (size_t k = 0; k < n; k++) y[k] += level * lcg_next(&g);
}

static double *zeros(size_t n)
{
    double *y = calloc(n, sizeof *y);
    assert_non_null(y);
    return y;
}

/* Van der Pol x'' - mu (1 - x^2) x' + x = 0 by RK4, sampled every dt. */
static void van_der_pol(double *y, size_t n, double dt, double mu, double x0)
{
    double x = x0, v = 0.0;
    for (size_t k = 0; k < n; k++) {
        y[k] = x;
        double k1x = v, k1v = mu * (1 - x * x) * v - x;
        double x2 = x + 0.5 * dt * k1x, v2 = v + 0.5 * dt * k1v;
        double k2x = v2, k2v = mu * (1 - x2 * x2) * v2 - x2;
        double x3 = x + 0.5 * dt * k2x, v3 = v + 0.5 * dt * k2v;
        double k3x = v3, k3v = mu * (1 - x3 * x3) * v3 - x3;
        double x4 = x + dt * k3x, v4 = v + dt * k3v;
        double k4x = v4, k4v = mu * (1 - x4 * x4) * v4 - x4;
        x += dt / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
        v += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
}

static aeroserv_response_kind classify(const double *y, size_t n, double dt,
                                       aeroserv_damping_estimate *d, double *lco)
{
    aeroserv_response_kind kind = AEROSERV_RESPONSE_UNKNOWN;
    char msg[256] = "";
    aeroserv_identify_params p;
    aeroserv_identify_params_init(&p);
    p.error_text = msg;
    p.error_text_size = sizeof msg;
    aeroserv_status st = aeroserv_identify_classify(y, n, dt, &kind, d, lco, &p);
    if (st != AEROSERV_OK) print_error("classify: %s\n", msg);
    assert_int_equal(st, AEROSERV_OK);
    return kind;
}

/* ---- options ---------------------------------------------------------------------- */

static void test_params_init(void **state)
{
    (void)state;
    aeroserv_identify_params p;
    memset(&p, 0xff, sizeof p);
    aeroserv_identify_params_init(&p);
    assert_int_equal(p.struct_size, sizeof p);
    assert_near(p.zeta_tol, 1e-3, 0);
    assert_near(p.lco_tol, 0.02, 0);
    assert_int_equal(p.lco_cycles, 3);
    assert_near(p.hysteresis, 0.05, 0);
    assert_near(p.sv_tol, 1e-3, 0);
    assert_int_equal(p.pencil_l, 0);
    assert_null(p.log);
    assert_null(p.error_text);
    assert_int_equal(p.error_text_size, 0);
    aeroserv_identify_params_init(NULL); /* ignored */
}

/* ---- single damped mode --------------------------------------------------------- */

static void test_log_decrement_clean(void **state)
{
    (void)state;
    double *y = zeros(N);
    add_mode(y, N, DT, ZETA, OMEGA, 1.0, 0.0);
    aeroserv_damping_estimate d;
    assert_int_equal(aeroserv_identify_log_decrement(y, N, DT, &d, NULL), AEROSERV_OK);
    assert_near(d.zeta, ZETA, 1e-6);
    assert_near(d.omega, OMEGA, 1e-6);
    assert_near(d.amplitude, 1.0, 1e-2);
    assert_true(d.confidence > 0.999999);
    assert_int_equal(d.n_modes_used, 1);
    free(y);
}

static void test_log_decrement_offset(void **state)
{
    (void)state;
    /* an equilibrium offset does not bias the damping (half peak-to-valley amplitudes) */
    double *y = zeros(N);
    add_mode(y, N, DT, ZETA, OMEGA, 1.0, 0.4);
    for (size_t k = 0; k < N; k++) y[k] += 3.0;
    aeroserv_damping_estimate d;
    assert_int_equal(aeroserv_identify_log_decrement(y, N, DT, &d, NULL), AEROSERV_OK);
    assert_near(d.zeta, ZETA, 1e-6);
    assert_near(d.omega, OMEGA, 1e-6);
    free(y);
}

static void test_log_decrement_noise(void **state)
{
    (void)state;
    double *y = zeros(N);
    add_mode(y, N, DT, ZETA, OMEGA, 1.0, 0.0);
    add_noise(y, N, 0.01, 12345);
    aeroserv_damping_estimate d;
    assert_int_equal(aeroserv_identify_log_decrement(y, N, DT, &d, NULL), AEROSERV_OK);
    print_message("log decrement, 1 %% noise: zeta %.6f (err %.2e), omega %.6f (err %.2e)\n",
                  d.zeta, d.zeta - ZETA, d.omega, d.omega - OMEGA);
    /* relative 1e-2 on omega; 2e-2 on zeta (1e-2 absolute would be 50 % of zeta): this seed
     * gives 0.4 %, the worst of 50 seeds 1.1 % */
    assert_near(d.zeta, ZETA, 2e-2 * ZETA);
    assert_near(d.omega, OMEGA, 1e-2 * OMEGA);
    assert_true(d.confidence > 0.99);
    free(y);
}

static void test_pencil_clean(void **state)
{
    (void)state;
    double *y = zeros(N);
    add_mode(y, N, DT, ZETA, OMEGA, 1.0, 0.3);
    aeroserv_damping_estimate m[2];
    int nm = -1;
    assert_int_equal(aeroserv_identify_matrix_pencil(y, N, DT, 1, m, &nm, NULL), AEROSERV_OK);
    assert_int_equal(nm, 1);
    assert_near(m[0].zeta, ZETA, 1e-6);
    assert_near(m[0].omega, OMEGA, 1e-6);
    assert_near(m[0].amplitude, 1.0, 1e-6);
    assert_true(m[0].confidence > 1.0 - 1e-9);
    assert_int_equal(m[0].n_modes_used, 1);
    free(y);
}

static void test_pencil_noise(void **state)
{
    (void)state;
    double *y = zeros(N);
    add_mode(y, N, DT, ZETA, OMEGA, 1.0, 0.3);
    add_noise(y, N, 0.01, 777);
    aeroserv_damping_estimate m[2];
    int nm = -1;
    assert_int_equal(aeroserv_identify_matrix_pencil(y, N, DT, 2, m, &nm, NULL), AEROSERV_OK);
    assert_true(nm >= 1);
    print_message("pencil, 1 %% noise: zeta %.6f (err %.2e), omega %.6f (err %.2e), "
                  "conf %.6f, %d modes\n",
                  m[0].zeta, m[0].zeta - ZETA, m[0].omega, m[0].omega - OMEGA, m[0].confidence,
                  m[0].n_modes_used);
    assert_near(m[0].zeta, ZETA, 1e-2 * ZETA); /* relative; worst of 50 seeds 0.33 % */
    assert_near(m[0].omega, OMEGA, 1e-2 * OMEGA);
    assert_near(m[0].amplitude, 1.0, 1e-2);
    assert_true(m[0].confidence > 0.99);
    free(y);
}

static void test_pencil_two_modes(void **state)
{
    (void)state;
    /* pitch-like mode and a weaker, better damped plunge-like mode */
    double *y = zeros(N);
    add_mode(y, N, DT, ZETA, OMEGA, 1.0, 0.0);
    add_mode(y, N, DT, 0.05, 3.1, 0.4, 1.0);
    aeroserv_damping_estimate m[3];
    int nm = -1;
    assert_int_equal(aeroserv_identify_matrix_pencil(y, N, DT, 3, m, &nm, NULL), AEROSERV_OK);
    assert_int_equal(nm, 2);
    assert_near(m[0].zeta, ZETA, 1e-6);
    assert_near(m[0].omega, OMEGA, 1e-6);
    assert_near(m[0].amplitude, 1.0, 1e-6);
    assert_near(m[1].zeta, 0.05, 1e-6);
    assert_near(m[1].omega, 3.1, 1e-6);
    assert_near(m[1].amplitude, 0.4, 1e-6);
    assert_int_equal(m[0].n_modes_used, 2);
    free(y);
}

static void test_pencil_real_pole_and_offset(void **state)
{
    (void)state;
    /* growing real pole on a constant: two real modes; omega = growth rate, zeta = -1 */
    double *y = zeros(N);
    for (size_t k = 0; k < N; k++) y[k] = 0.5 + 0.01 * exp(0.05 * (double)k * DT);
    aeroserv_damping_estimate m[2];
    int nm = -1;
    assert_int_equal(aeroserv_identify_matrix_pencil(y, N, DT, 2, m, &nm, NULL), AEROSERV_OK);
    assert_int_equal(nm, 2);
    assert_near(m[0].amplitude, 0.5, 1e-8);
    assert_near(m[0].omega, 0.0, 1e-8);
    assert_near(m[1].amplitude, 0.01, 1e-8);
    assert_near(m[1].omega, 0.05, 1e-8);
    assert_near(m[1].zeta, -1.0, 1e-12);
    free(y);
}

/* ---- classification --------------------------------------------------------------- */

static void test_classify_decaying(void **state)
{
    (void)state;
    double *y = zeros(N);
    add_mode(y, N, DT, ZETA, OMEGA, 1.0, 0.0);
    aeroserv_damping_estimate d;
    double lco = -1.0;
    assert_int_equal(classify(y, N, DT, &d, &lco), AEROSERV_RESPONSE_DECAYING);
    assert_near(d.zeta, ZETA, 1e-6);
    assert_near(lco, 0.0, 0);
    add_noise(y, N, 0.01, 99);
    assert_int_equal(classify(y, N, DT, &d, NULL), AEROSERV_RESPONSE_DECAYING);
    free(y);
}

static void test_classify_growing(void **state)
{
    (void)state;
    size_t n = 5000; /* 100 time units, amplitude x 3.7 */
    double *y = zeros(n);
    add_mode(y, n, DT, -0.01, OMEGA, 0.1, 0.0);
    aeroserv_damping_estimate d;
    assert_int_equal(classify(y, n, DT, &d, NULL), AEROSERV_RESPONSE_GROWING);
    assert_near(d.zeta, -0.01, 1e-6);
    assert_near(d.omega, OMEGA, 1e-6);
    add_noise(y, n, 0.002, 5);
    assert_int_equal(classify(y, n, DT, NULL, NULL), AEROSERV_RESPONSE_GROWING);
    free(y);
}

static void test_classify_neutral(void **state)
{
    (void)state;
    double *y = zeros(N);
    add_mode(y, N, DT, 0.0, OMEGA, 0.5, 0.2);
    assert_int_equal(classify(y, N, DT, NULL, NULL), AEROSERV_RESPONSE_NEUTRAL);
    /* no motion at all */
    for (size_t k = 0; k < N; k++) y[k] = 0.25;
    aeroserv_damping_estimate d;
    assert_int_equal(classify(y, N, DT, &d, NULL), AEROSERV_RESPONSE_NEUTRAL);
    assert_near(d.amplitude, 0.0, 0);
    free(y);
}

static void test_classify_limit_cycle(void **state)
{
    (void)state;
    size_t n = 20000;
    double dt = 0.01; /* 200 time units: grows from 0.1 and settles after about 50 */
    double *y = zeros(n);
    van_der_pol(y, n, dt, 0.2, 0.1);
    aeroserv_damping_estimate d;
    double lco = 0.0;
    assert_int_equal(classify(y, n, dt, &d, &lco), AEROSERV_RESPONSE_LIMIT_CYCLE);
    print_message("van der Pol mu 0.2: LCO amplitude %.6f, omega %.6f, zeta %.2e\n", lco,
                  d.omega, d.zeta);
    assert_near(lco, 2.0, 0.02 * 2.0);
    assert_near(d.amplitude, lco, 0);
    assert_near(d.omega, 1.0, 0.02); /* period 2 pi (1 + O(mu^2)) */
    assert_true(fabs(d.zeta) < 1e-3);
    /* started outside the cycle: decays onto it */
    van_der_pol(y, n, dt, 0.2, 3.5);
    assert_int_equal(classify(y, n, dt, &d, &lco), AEROSERV_RESPONSE_LIMIT_CYCLE);
    assert_near(lco, 2.0, 0.02 * 2.0);
    free(y);
}

static void test_classify_divergence(void **state)
{
    (void)state;
    double *y = zeros(N);
    for (size_t k = 0; k < N; k++) y[k] = 0.01 * (exp(0.08 * (double)k * DT) - 1.0);
    aeroserv_damping_estimate d;
    assert_int_equal(classify(y, N, DT, &d, NULL), AEROSERV_RESPONSE_DIVERGENCE);
    assert_near(d.zeta, -1.0, 1e-9);
    assert_near(d.omega, 0.08, 1e-6);
    /* with noise, and downwards */
    for (size_t k = 0; k < N; k++) y[k] = -y[k];
    add_noise(y, N, 0.01, 4242);
    assert_int_equal(classify(y, N, DT, NULL, NULL), AEROSERV_RESPONSE_DIVERGENCE);
    /* an overdamped return to equilibrium is not a divergence */
    for (size_t k = 0; k < N; k++) y[k] = 1.0 - exp(-0.1 * (double)k * DT);
    assert_int_equal(classify(y, N, DT, &d, NULL), AEROSERV_RESPONSE_DECAYING);
    free(y);
}

static void test_classify_weak_divergence(void **state)
{
    (void)state;
    size_t n = 5000; /* 100 time units */
    double *y = zeros(n);
    for (size_t k = 0; k < n; k++) {
        double t = (double)k * DT;
        y[k] = 0.05 * (exp(0.02 * t) - 1.0); /* mean drifts by 0.32 */
    }
    add_mode(y, n, DT, 0.0, OMEGA, 0.1, 0.0); /* neutral oscillation of amplitude 0.1 */
    assert_int_equal(classify(y, n, DT, NULL, NULL), AEROSERV_RESPONSE_DIVERGENCE);
    /* a small drift (below the amplitude) on a decaying oscillation is no divergence */
    memset(y, 0, n * sizeof *y);
    for (size_t k = 0; k < n; k++) y[k] = 0.001 * (double)k * DT;
    add_mode(y, n, DT, ZETA, OMEGA, 1.0, 0.0);
    assert_int_equal(classify(y, n, DT, NULL, NULL), AEROSERV_RESPONSE_DECAYING);
    free(y);
}

/* ---- short records and bad input ---------------------------------------------------- */

static void test_too_short(void **state)
{
    (void)state;
    char msg[256] = "";
    aeroserv_identify_params p;
    aeroserv_identify_params_init(&p);
    p.error_text = msg;
    p.error_text_size = sizeof msg;
    double y[400] = { 0 };
    aeroserv_damping_estimate d = { 0 }, m[1];
    aeroserv_response_kind kind;
    int nm = 7;
    add_mode(y, 400, DT, ZETA, OMEGA, 1.0, 0.0);

    assert_int_equal(aeroserv_identify_log_decrement(y, 7, DT, &d, &p), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(msg, "n: 7 samples, need at least 8");
    assert_int_equal(aeroserv_identify_matrix_pencil(y, 5, DT, 1, m, &nm, &p),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(msg, "n: 5 samples, need at least 8");
    assert_int_equal(nm, 0);
    assert_int_equal(aeroserv_identify_classify(y, 0, DT, &kind, NULL, NULL, &p),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(msg, "n: 0 samples, need at least 8");

    /* 8 s = 1.65 cycles: only one peak with troughs on both sides */
    assert_int_equal(aeroserv_identify_log_decrement(y, 400, DT, &d, &p),
                     AEROSERV_ERR_NOT_CONVERGED);
    assert_string_equal(msg, "log decrement: 1 peak(s) with a trough on each side, need at least 3");
    assert_near(d.zeta, 0.0, 0); /* untouched */

    /* 1.65 cycles: too few peaks, the matrix pencil decides */
    aeroserv_damping_estimate dd;
    assert_int_equal(aeroserv_identify_classify(y, 400, DT, &kind, &dd, NULL, &p), AEROSERV_OK);
    assert_int_equal(kind, AEROSERV_RESPONSE_DECAYING);
    assert_near(dd.zeta, ZETA, 1e-6);
    assert_near(dd.omega, OMEGA, 1e-6);

    /* white noise, long or short: nothing to classify */
    double *w = zeros(1000);
    add_noise(w, 1000, 1.0, 8);
    assert_int_equal(aeroserv_identify_classify(w, 1000, DT, &kind, NULL, NULL, &p), AEROSERV_OK);
    assert_int_equal(kind, AEROSERV_RESPONSE_UNKNOWN);
    free(w);

    /* a dozen samples of noise: nothing to classify */
    double r[12];
    add_noise(memset(r, 0, sizeof r), 12, 1.0, 31);
    kind = AEROSERV_RESPONSE_DECAYING;
    assert_int_equal(aeroserv_identify_classify(r, 12, DT, &kind, &d, NULL, &p), AEROSERV_OK);
    assert_int_equal(kind, AEROSERV_RESPONSE_UNKNOWN);
}

static void logger(void *user, aeroserv_log_level level, const char *message)
{
    assert_int_equal(level, AEROSERV_LOG_ERROR);
    snprintf((char *)user, 256, "%s", message);
}

static void test_bad_input(void **state)
{
    (void)state;
    char msg[256] = "", logged[256] = "";
    aeroserv_identify_params p;
    aeroserv_identify_params_init(&p);
    p.error_text = msg;
    p.error_text_size = sizeof msg;
    p.log = logger;
    p.log_user = logged;
    double y[64] = { 0 };
    add_mode(y, 64, 0.1, ZETA, OMEGA, 1.0, 0.0);
    aeroserv_damping_estimate d, m[2];
    aeroserv_response_kind kind;
    int nm = 3;

    assert_int_equal(aeroserv_identify_log_decrement(NULL, 64, 0.1, &d, &p),
                     AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(msg, "y: NULL signal");
    assert_string_equal(logged, "y: NULL signal");
    assert_int_equal(aeroserv_identify_log_decrement(y, 64, 0.1, NULL, &p),
                     AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(msg, "out: NULL");
    assert_int_equal(aeroserv_identify_matrix_pencil(y, 64, 0.1, 2, NULL, &nm, &p),
                     AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(msg, "modes: NULL");
    assert_int_equal(aeroserv_identify_matrix_pencil(y, 64, 0.1, 2, m, NULL, &p),
                     AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(msg, "n_modes: NULL");
    assert_int_equal(aeroserv_identify_classify(y, 64, 0.1, NULL, &d, NULL, &p),
                     AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(msg, "kind: NULL");

    assert_int_equal(aeroserv_identify_log_decrement(y, 64, 0.0, &d, &p),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(msg, "dt: 0, must be positive and finite");
    assert_int_equal(aeroserv_identify_matrix_pencil(y, 64, -0.5, 2, m, &nm, &p),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(msg, "dt: -0.5, must be positive and finite");
    assert_int_equal(aeroserv_identify_classify(y, 64, NAN, &kind, NULL, NULL, &p),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(msg, "dt: nan, must be positive and finite");
    assert_int_equal(aeroserv_identify_classify(y, 64, INFINITY, &kind, NULL, NULL, &p),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(msg, "dt: inf, must be positive and finite");

    y[17] = NAN;
    assert_int_equal(aeroserv_identify_matrix_pencil(y, 64, 0.1, 2, m, &nm, &p),
                     AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(msg, "y[17]: non-finite sample (nan)");
    assert_int_equal(nm, 0);
    y[17] = -INFINITY;
    assert_int_equal(aeroserv_identify_classify(y, 64, 0.1, &kind, NULL, NULL, &p),
                     AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(msg, "y[17]: non-finite sample (-inf)");
    y[17] = 0.0;

    assert_int_equal(aeroserv_identify_matrix_pencil(y, 64, 0.1, 0, m, &nm, &p),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(msg, "max_modes: 0 outside 1..64");
    assert_int_equal(aeroserv_identify_matrix_pencil(y, 64, 0.1, 65, m, &nm, &p),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(msg, "max_modes: 65 outside 1..64");

    /* identically zero signal: nothing to identify */
    double z[16] = { 0 };
    assert_int_equal(aeroserv_identify_matrix_pencil(z, 16, 0.1, 2, m, &nm, &p),
                     AEROSERV_ERR_NOT_CONVERGED);
    assert_string_equal(msg, "matrix pencil: the signal is identically zero");

    /* options */
    aeroserv_identify_params q = p;
    q.lco_tol = 0.0;
    assert_int_equal(aeroserv_identify_classify(y, 64, 0.1, &kind, NULL, NULL, &q),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(msg, "lco_tol: 0 outside (0, 1)");
    q = p;
    q.zeta_tol = NAN;
    assert_int_equal(aeroserv_identify_log_decrement(y, 64, 0.1, &d, &q),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(msg, "zeta_tol: nan outside [0, 0.5)");
    q = p;
    q.pencil_l = 63;
    assert_int_equal(aeroserv_identify_matrix_pencil(y, 64, 0.1, 2, m, &nm, &q),
                     AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(msg, "pencil_l: 63 outside 2..62 for 64 samples");
    q = p;
    q.struct_size = 2;
    assert_int_equal(aeroserv_identify_classify(y, 64, 0.1, &kind, NULL, NULL, &q),
                     AEROSERV_ERR_INVALID_ARG);

    /* a struct_size that stops before the thresholds: defaults for the rest */
    q = p;
    q.struct_size = offsetof(aeroserv_identify_params, zeta_tol);
    q.lco_tol = 0.0; /* beyond struct_size: not read */
    assert_int_equal(aeroserv_identify_classify(y, 64, 0.1, &kind, NULL, NULL, &q), AEROSERV_OK);
}

/* ---- every mode (aeroserv_identify_classify_modes) ------------------------------------ */

#define MT_PI 3.14159265358979323846

/* Two modes, q = Phi eta: mode 0 decaying (zeta 0.02, omega 0.5), mode 1 growing (zeta
 * -0.01, omega 1.3) with a shape nearly absent from the second coordinate ("pitch"):
 * the pitch history alone decays, the modal classification finds the growing mode. */
static void test_modes_small_in_pitch(void **state)
{
    (void)state;
    const size_t n = 1000;
    const double dt = 0.15, w[2] = {0.5, 1.3}, z[2] = {0.02, -0.01}, amp[2] = {1.0, 0.1};
    const double phi[4] = {1.0, 1.0, 0.5, 0.01}; /* row-major, column j = mode j */
    double *q = malloc(2 * n * sizeof *q), *pitch = malloc(n * sizeof *pitch);
    assert_non_null(q);
    assert_non_null(pitch);
    for (size_t k = 0; k < n; k++) {
        const double t = (double)k * dt;
        double eta[2];
        for (int i = 0; i < 2; i++)
            eta[i] = amp[i] * exp(-z[i] * w[i] * t) * cos(w[i] * sqrt(1 - z[i] * z[i]) * t);
        q[2 * k] = phi[0] * eta[0] + phi[1] * eta[1];
        q[2 * k + 1] = phi[2] * eta[0] + phi[3] * eta[1];
        pitch[k] = q[2 * k + 1];
    }
    aeroserv_response_kind kp;
    assert_int_equal(aeroserv_identify_classify(pitch, n, dt, &kp, NULL, NULL, NULL), AEROSERV_OK);
    assert_int_equal(kp, AEROSERV_RESPONSE_DECAYING); /* what a pitch-only classifier says */
    aeroserv_modal_response r;
    r.struct_size = sizeof r;
    assert_int_equal(aeroserv_identify_classify_modes(q, n, 2, dt, w, phi, &r, NULL), AEROSERV_OK);
    printf("small in pitch: mode 0 %d zeta %.4f share %.3g; mode 1 %d zeta %.4f share %.3g; dominant %d\n",
           r.modes[0].kind, r.modes[0].zeta_transient, r.modes[0].energy_share, r.modes[1].kind,
           r.modes[1].zeta_transient, r.modes[1].energy_share, r.dominant);
    assert_int_equal(r.n_modes, 2);
    assert_int_equal(r.modes[0].kind, AEROSERV_RESPONSE_DECAYING);
    assert_int_equal(r.modes[1].kind, AEROSERV_RESPONSE_GROWING);
    assert_true(fabs(r.modes[0].zeta_transient - 0.02) < 2e-3);
    assert_true(fabs(r.modes[1].zeta_transient + 0.01) < 2e-3);
    assert_true(fabs(r.modes[1].omega - 1.3) < 0.01);
    assert_int_equal(r.dominant, 1);
    assert_int_equal(r.kind, AEROSERV_RESPONSE_GROWING);
    assert_int_equal(r.end_state, AEROSERV_RESPONSE_GROWING);
    assert_true(fabs(r.modes[0].energy_share + r.modes[1].energy_share - 1) < 1e-12);
    /* the verdict a flutter search gets: unstable, at the growing mode's rate and frequency */
    int unstable = -1;
    double vz = 0, vw = 0;
    assert_int_equal(aeroserv_identify_modal_verdict(&r, &unstable, &vz, &vw), AEROSERV_OK);
    assert_int_equal(unstable, 1);
    assert_true(fabs(vz + 0.01) < 2e-3 && fabs(vw - 1.3) < 0.01);
    /* the aeroelastic modes: both poles, each with its rate and frequency */
    assert_true(r.n_poles >= 2 && r.pole_confidence > 0.99);
    int seen = 0;
    for (int i = 0; i < r.n_poles; i++) {
        if (!r.poles[i].significant) continue;
        if (fabs(r.poles[i].omega - 0.5) < 1e-3 && fabs(r.poles[i].zeta - 0.02) < 1e-4) seen |= 1;
        if (fabs(r.poles[i].omega - 1.3) < 1e-3 && fabs(r.poles[i].zeta + 0.01) < 1e-4) seen |= 2;
    }
    assert_int_equal(seen, 3);
    /* the same signal with the modes listed the other way round: the same answer */
    const double phis[4] = {1.0, 1.0, 0.01, 0.5}, ws[2] = {1.3, 0.5};
    assert_int_equal(aeroserv_identify_classify_modes(q, n, 2, dt, ws, phis, &r, NULL), AEROSERV_OK);
    assert_int_equal(r.dominant, 0);
    assert_int_equal(r.kind, AEROSERV_RESPONSE_GROWING);
    free(q);
    free(pitch);
}

/* Two aeroelastic modes that each mix both in-vacuo coordinates (as a coupled flutter mode
 * does): a large one decaying (zeta 0.04, omega 0.35) and a small one at 1.5 % of its
 * amplitude, growing (zeta -0.01, omega 1.6), then the same with the small one decaying
 * (zeta +0.01). In-vacuo coordinates carry both frequencies; the poles of all coordinates
 * together tell them apart, and the verdict follows the small mode's sign; then a drift
 * added to one coordinate: a divergence. */
/* The modal classification of the 2-coordinate record q (n samples of dt; in-vacuo
 * frequencies 0.3 and 1.5, modes phi) and its verdict, both asserted to succeed. */
static void classify_and_judge(const double *q, size_t n, double dt, const double *phi, aeroserv_modal_response *r,
                               int *unstable, double *vz, double *vw)
{
    r->struct_size = sizeof *r;
    const double wv[2] = {0.3, 1.5};
    assert_int_equal(aeroserv_identify_classify_modes(q, n, 2, dt, wv, phi, r, NULL), AEROSERV_OK);
    assert_int_equal(aeroserv_identify_modal_verdict(r, unstable, vz, vw), AEROSERV_OK);
}

static void test_modes_mixed_aeroelastic(void **state)
{
    (void)state;
    const size_t n = 512;
    const double dt = 8 * 2 * MT_PI / 512.0, w[2] = {0.35, 1.6}, amp[2] = {1.0, 0.015};
    const double phi[4] = {1.0, 0.0, 0.0, 1.0}; /* in-vacuo coordinates = the record's */
    const double mix[2][2] = {{1.0, 0.6}, {0.7, 1.0}}; /* aeroelastic mode j in coordinate i: mix[i][j] */
    double *q = malloc(2 * n * sizeof *q);
    assert_non_null(q);
    for (int sign = -1; sign <= 1; sign += 2) {
        const double z[2] = {0.04, 0.01 * sign};
        for (size_t k = 0; k < n; k++) {
            const double t = (double)k * dt;
            for (int i = 0; i < 2; i++) {
                q[2 * k + (size_t)i] = 0;
                for (int j = 0; j < 2; j++)
                    q[2 * k + (size_t)i] += mix[i][j] * amp[j] * exp(-z[j] * w[j] * t) *
                                            cos(w[j] * sqrt(1 - z[j] * z[j]) * t + 0.3 * j);
            }
        }
        aeroserv_modal_response r;
        int unstable = -1;
        double vz = 0, vw = 0;
        classify_and_judge(q, n, dt, phi, &r, &unstable, &vz, &vw);
        printf("mixed modes, small one zeta %+.3f: %d poles (confidence %.4f), verdict %d at zeta %+.5f omega %.4f\n",
               z[1], r.n_poles, r.pole_confidence, unstable, vz, vw);
        for (int i = 0; i < r.n_poles; i++)
            printf("    pole omega %.4f zeta %+.5f share %.2e%s\n", r.poles[i].omega, r.poles[i].zeta,
                   r.poles[i].energy_share, r.poles[i].significant ? " (counts)" : "");
        assert_int_equal(unstable, sign < 0 ? 1 : 0);
        if (sign < 0) {
            assert_true(fabs(vz + 0.01) < 2e-4 && fabs(vw - 1.6) < 2e-3);
        } else {
            assert_true(fabs(vz - 0.01) < 2e-4 || fabs(vz - 0.04) < 2e-4);
        }
        assert_int_equal(r.divergence, 0);
    }
    /* a second coordinate that departs without oscillating (0.1 (e^{0.03 t} - 1) added to
     * the decaying record): a static divergence, unstable at zeta -1, omega 0 */
    for (size_t k = 0; k < n; k++) q[2 * k + 1] += 0.1 * (exp(0.03 * (double)k * dt) - 1.0);
    {
        aeroserv_modal_response r;
        int unstable = -1;
        double vz = 0, vw = 1;
        classify_and_judge(q, n, dt, phi, &r, &unstable, &vz, &vw);
        assert_int_equal(r.divergence, 1);
        assert_int_equal(unstable, 1);
        assert_true(vz == -1.0 && vw == 0.0);
    }
    free(q);
}

/* A single mode growing at zeta -0.05 into a limit cycle of amplitude 1 (a logistic
 * envelope), and one overshooting to 1.05 before settling slowly to 1 (Fig. 7's shape):
 * the transient is growing, the end state a limit cycle of amplitude 1; a linear decaying
 * mode keeps its rate and is decaying at the end too. */
static void test_modes_transient_and_end(void **state)
{
    (void)state;
    const size_t n = 3000;
    const double dt = 0.1, w = 1.0, sig = 0.05 * w, one = 1.0, shape = 1.0;
    double *y = malloc(n * sizeof *y);
    assert_non_null(y);
    aeroserv_modal_response r;
    r.struct_size = sizeof r;
    for (int overshoot = 0; overshoot < 2; overshoot++) {
        for (size_t k = 0; k < n; k++) {
            const double t = (double)k * dt, g = exp(sig * t), a0 = 0.01;
            double a = a0 * g / (1 + a0 * (g - 1));
            if (overshoot) a *= 1 + 0.05 * (1 - exp(-0.002 * t)) * exp(-0.01 * (t - 100) * (t > 100)) *
                                        (t > 100 ? 1 : t / 100);
            y[k] = a * cos(w * t);
        }
        assert_int_equal(aeroserv_identify_classify_modes(y, n, 1, dt, &w, &shape, &r, NULL), AEROSERV_OK);
        printf("limit cycle (overshoot %d): kind %d, transient %d (zeta %.4f), end %d (zeta %.5f), amplitude %.4f\n",
               overshoot, r.kind, r.transient, r.modes[0].zeta_transient, r.end_state, r.modes[0].zeta_end,
               r.end_amplitude[0]);
        assert_int_equal(r.transient, AEROSERV_RESPONSE_GROWING);
        assert_int_equal(r.end_state, AEROSERV_RESPONSE_LIMIT_CYCLE);
        assert_int_equal(r.kind, AEROSERV_RESPONSE_LIMIT_CYCLE);
        assert_true(fabs(r.end_amplitude[0] - 1) < 0.03);
        int unstable = -1;
        double vz = 0;
        assert_int_equal(aeroserv_identify_modal_verdict(&r, &unstable, &vz, NULL), AEROSERV_OK);
        assert_int_equal(unstable, 1); /* grown into a limit cycle: flutter */
        assert_true(vz < 0);
    }
    /* a mode decaying at zeta 0.05 into a small steady residual (a tenth of its start): the
     * end state is a limit cycle reached by decay; the residual, neutral, decides by its sign */
    for (size_t k = 0; k < n; k++) {
        const double t = (double)k * dt;
        y[k] = (0.1 + 0.9 * exp(-0.05 * t)) * cos(w * t);
    }
    assert_int_equal(aeroserv_identify_classify_modes(y, n, 1, dt, &w, &shape, &r, NULL), AEROSERV_OK);
    printf("decay to a residual: kind %d, transient %d (zeta %.4f), end %d\n", r.kind, r.transient,
           r.modes[0].zeta_transient, r.end_state);
    assert_int_equal(r.transient, AEROSERV_RESPONSE_DECAYING);
    {
        int unstable = -1;
        double vz = 0;
        assert_int_equal(aeroserv_identify_modal_verdict(&r, &unstable, &vz, NULL), AEROSERV_OK);
        assert_true(fabs(vz) < 1e-3); /* the residual decides: steady, neutral */
        assert_int_equal(unstable, vz < 0);
        r.dominant = 5; /* not a mode of the record */
        assert_int_equal(aeroserv_identify_modal_verdict(&r, &unstable, &vz, NULL), AEROSERV_ERR_INVALID_ARG);
        assert_int_equal(aeroserv_identify_modal_verdict(NULL, &unstable, &vz, NULL), AEROSERV_ERR_INVALID_ARG);
    }
    for (size_t k = 0; k < n; k++) y[k] = exp(-0.01 * (double)k * dt) * cos((double)k * dt);
    assert_int_equal(aeroserv_identify_classify_modes(y, n, 1, dt, &one, &shape, &r, NULL), AEROSERV_OK);
    assert_int_equal(r.transient, AEROSERV_RESPONSE_DECAYING);
    assert_int_equal(r.end_state, AEROSERV_RESPONSE_DECAYING);
    assert_int_equal(r.kind, AEROSERV_RESPONSE_DECAYING);
    assert_true(fabs(r.modes[0].zeta_end - 0.01) < 1e-3);
    /* refusals */
    const double sing[4] = {1, 2, 2, 4}, ws[2] = {1, 2};
    double q2[16] = {0};
    for (int k = 0; k < 8; k++) q2[2 * k] = sin(k);
    assert_int_equal(aeroserv_identify_classify_modes(q2, 8, 2, dt, ws, sing, &r, NULL), AEROSERV_ERR_NONPHYSICAL);
    assert_int_equal(aeroserv_identify_classify_modes(y, n, 0, dt, &one, &shape, &r, NULL), AEROSERV_ERR_OUT_OF_RANGE);
    r.struct_size = 4;
    assert_int_equal(aeroserv_identify_classify_modes(y, n, 1, dt, &one, &shape, &r, NULL), AEROSERV_ERR_INVALID_ARG);
    free(y);
    (void)MT_PI;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_params_init),
        cmocka_unit_test(test_log_decrement_clean),
        cmocka_unit_test(test_log_decrement_offset),
        cmocka_unit_test(test_log_decrement_noise),
        cmocka_unit_test(test_pencil_clean),
        cmocka_unit_test(test_pencil_noise),
        cmocka_unit_test(test_pencil_two_modes),
        cmocka_unit_test(test_pencil_real_pole_and_offset),
        cmocka_unit_test(test_classify_decaying),
        cmocka_unit_test(test_classify_growing),
        cmocka_unit_test(test_classify_neutral),
        cmocka_unit_test(test_classify_limit_cycle),
        cmocka_unit_test(test_classify_divergence),
        cmocka_unit_test(test_classify_weak_divergence),
        cmocka_unit_test(test_too_short),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_modes_small_in_pitch),
        cmocka_unit_test(test_modes_mixed_aeroelastic),
        cmocka_unit_test(test_modes_transient_and_end),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
