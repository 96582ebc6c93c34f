/* Unit tests of lib/control/actuator.c: the paper's 1.87 deg per sampling step, ramp
 * exactness, amplitude limit, first-order lag, lag plus rate limit against a brute-force
 * follower, reset, sensor scaling, bad input. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "aeroserv/actuator.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

static aeroserv_actuator *make(double rate, double tau, double bmax)
{
    aeroserv_actuator_params p;
    aeroserv_actuator_params_init(&p);
    p.rate_max = rate;
    p.tau = tau;
    p.beta_max = bmax;
    aeroserv_actuator *a = NULL;
    assert_int_equal(aeroserv_actuator_create(&p, &a), AEROSERV_OK);
    assert_non_null(a);
    return a;
}

/* Paper: M = 0.85, U = 3, T_e = 0.4 pi / omega_alpha, rate 1 deg per c sqrt(gamma)/a_inf:
 * "the maximum flap deflection angle variation ... during T_e is equal to 1.87 deg", and from
 * 4 deg toward a negative command the flap reaches 2.13 deg after one sample. */
static void test_paper_example(void **state)
{
    (void)state;
    aeroserv_actuator_params p;
    aeroserv_actuator_params_init(&p);
    assert_true(fabs(p.rate_max - DEG / sqrt(1.4)) <= 1e-17);
    assert_true(fabs(p.beta_max - 4 * DEG) <= 1e-17);
    aeroserv_actuator *a = NULL;
    assert_int_equal(aeroserv_actuator_create(&p, &a), AEROSERV_OK);
    double wa = 2 * 0.85 / 3.0, Te = 0.4 * PI / wa;
    double d = 0;
    assert_int_equal(aeroserv_actuator_get_max_change(a, Te, &d), AEROSERV_OK);
    double c = 10.0, ainf = 1100.0;  /* ft, ft/s */
    print_message("rate 1 deg per c sqrt(gamma)/a_inf = %.7f rad per flow time = %.3f deg/s (c = 10 ft, a = 1100 "
                  "ft/s); T_e = %.5f flow time = %.5f s; max change over T_e = %.4f deg (paper: 1.87 deg)\n",
                  p.rate_max, p.rate_max / DEG * ainf / c, Te, Te * c / ainf, d / DEG);
    assert_true(fabs(d - p.rate_max * Te) <= 1e-16);
    assert_true(fabs(d / DEG - 1.87) < 0.005);
    /* from 4 deg toward -4 deg: 4 - 1.87 = 2.13 deg */
    assert_int_equal(aeroserv_actuator_reset(a, 4 * DEG), AEROSERV_OK);
    double b = 0, bd = 0;
    assert_int_equal(aeroserv_actuator_step(a, -4 * DEG, Te, &b, &bd), AEROSERV_OK);
    print_message("from 4 deg toward -4 deg: %.4f deg after one T_e (paper: 2.13 deg)\n", b / DEG);
    assert_true(fabs(b / DEG - 2.13) < 0.005);
    assert_true(bd == -p.rate_max);
    /* with T_e doubled the flap can move 3.75 deg */
    assert_int_equal(aeroserv_actuator_get_max_change(a, 2 * Te, &d), AEROSERV_OK);
    assert_true(fabs(d / DEG - 3.7485) < 1e-3);
    aeroserv_actuator_destroy(a);
}

/* Rate-limited ramp: beta(t) = min(r t, c) exactly, whatever the step split. */
static void test_ramp_exact(void **state)
{
    (void)state;
    const double r = 0.02, cmd = 0.05;
    aeroserv_actuator *a = make(r, 0.0, 0.1);
    double b = 0, bd = 0, t = 0;
    for (int k = 0; k < 40; k++) {
        double dt = 0.1 + 0.01 * (k % 3);
        assert_int_equal(aeroserv_actuator_step(a, cmd, dt, &b, &bd), AEROSERV_OK);
        t += dt;
        double ref = fmin(r * t, cmd);
        assert_true(fabs(b - ref) <= 1e-16);
        assert_true(bd == (r * t < cmd ? r : 0.0));
    }
    assert_true(b == cmd);
    /* one long step lands on the command, rate 0 */
    assert_int_equal(aeroserv_actuator_reset(a, 0.0), AEROSERV_OK);
    assert_int_equal(aeroserv_actuator_step(a, -cmd, 100.0, &b, &bd), AEROSERV_OK);
    assert_true(b == -cmd && bd == 0.0);
    aeroserv_actuator_destroy(a);
}

/* Commands beyond beta_max saturate; the flap never exceeds it. */
static void test_saturation(void **state)
{
    (void)state;
    const double bm = 2 * DEG, r = 0.01;
    aeroserv_actuator *a = make(r, 0.0, bm);
    double b = 0, bd = 0, prev = 0;
    for (int k = 0; k < 20; k++) {
        assert_int_equal(aeroserv_actuator_step(a, 1.0, 0.5, &b, &bd), AEROSERV_OK);
        assert_true(b <= bm && b >= prev);
        prev = b;
    }
    assert_true(b == bm && bd == 0.0);
    assert_int_equal(aeroserv_actuator_step(a, -1e3, 1e3, &b, &bd), AEROSERV_OK);
    assert_true(b == -bm);
    aeroserv_actuator_destroy(a);
    /* no rate limit: the flap jumps to the clamped command */
    a = make(INFINITY, 0.0, bm);
    assert_int_equal(aeroserv_actuator_step(a, 0.5, 1e-3, &b, &bd), AEROSERV_OK);
    assert_true(b == bm);
    assert_int_equal(aeroserv_actuator_step(a, -0.01, 1e-3, &b, &bd), AEROSERV_OK);
    assert_true(b == -0.01);
    aeroserv_actuator_destroy(a);
    /* with a lag, saturated: the lag acts on the clamped command */
    a = make(INFINITY, 1.5, bm);
    assert_int_equal(aeroserv_actuator_step(a, 10.0, 3.0, &b, &bd), AEROSERV_OK);
    assert_true(fabs(b - bm * (1 - exp(-2.0))) <= 1e-16);
    aeroserv_actuator_destroy(a);
}

/* Lag without rate limit: beta = c (1 - exp(-t/tau)), beta' = (c/tau) exp(-t/tau). */
static void test_lag(void **state)
{
    (void)state;
    const double tau = 2.0, cmd = 0.03;
    aeroserv_actuator *a = make(INFINITY, tau, 0.1);
    double b = 0, bd = 0, t = 0, worst = 0;
    for (int k = 0; k < 100; k++) {
        double dt = 0.1 * (1 + k % 4);
        assert_int_equal(aeroserv_actuator_step(a, cmd, dt, &b, &bd), AEROSERV_OK);
        t += dt;
        double ref = cmd * (1 - exp(-t / tau)), refd = cmd / tau * exp(-t / tau);
        if (fabs(b - ref) > worst) worst = fabs(b - ref);
        assert_true(fabs(b - ref) <= 1e-15);
        assert_true(fabs(bd - refd) <= 1e-15);
    }
    print_message("lag tau = 2, no rate limit: worst |beta - c (1 - exp(-t/tau))| over t in (0, %.0f] = %.2g\n", t,
                  worst);
    /* a very large finite rate limit behaves the same */
    aeroserv_actuator *a2 = make(1e6, tau, 0.1);
    assert_int_equal(aeroserv_actuator_step(a2, cmd, 1.7, &b, &bd), AEROSERV_OK);
    assert_true(fabs(b - cmd * (1 - exp(-1.7 / tau))) <= 1e-16);
    aeroserv_actuator_destroy(a2);
    aeroserv_actuator_destroy(a);
}

/* Brute-force follower of the lagged command: substeps h, moves at most r h toward f. */
static double brute(double b, double f0, double c, double tau, double r, double T, long nsub)
{
    double h = T / (double)nsub;
    for (long k = 1; k <= nsub; k++) {
        double f = c + (f0 - c) * exp(-(double)k * h / tau);
        double d = f - b;
        b += fabs(d) <= r * h ? d : copysign(r * h, d);
    }
    return b;
}

/* Lag plus rate limit: the flap departs from the lagged command, catches it (first meeting
 * solved independently), and after a command reversal chases it through a crossing. */
static void test_lag_and_rate(void **state)
{
    (void)state;
    const double tau = 1.0, r = 0.01, cmd = 0.05;
    aeroserv_actuator *a = make(r, tau, INFINITY);
    double b = 0, bd = 0;
    /* meeting: cmd (1 - e^-t) = r t, t > 0 (Newton from t = 5) */
    double ts = 5;
    for (int it = 0; it < 50; it++) ts -= (cmd * (1 - exp(-ts)) - r * ts) / (cmd * exp(-ts) - r);
    assert_int_equal(aeroserv_actuator_step(a, cmd, 0.5 * ts, &b, &bd), AEROSERV_OK);
    assert_true(fabs(b - r * 0.5 * ts) <= 1e-17 && bd == r);
    assert_int_equal(aeroserv_actuator_step(a, cmd, 0.5 * ts + 1.0, &b, &bd), AEROSERV_OK);
    double ref = cmd * (1 - exp(-(ts + 1.0)));
    print_message("lag + rate: catch-up at t* = %.12f; beta(t* + 1) = %.15f (exact %.15f)\n", ts, b, ref);
    assert_true(fabs(b - ref) <= 1e-15);
    assert_true(fabs(bd - cmd * exp(-(ts + 1.0))) <= 1e-15);
    /* the same in one step, and split in many */
    aeroserv_actuator_reset(a, 0.0);
    assert_int_equal(aeroserv_actuator_step(a, cmd, ts + 1.0, &b, &bd), AEROSERV_OK);
    assert_true(fabs(b - ref) <= 1e-15);
    aeroserv_actuator_reset(a, 0.0);
    for (int k = 0; k < 1000; k++) assert_int_equal(aeroserv_actuator_step(a, cmd, (ts + 1.0) / 1000, &b, &bd), AEROSERV_OK);
    assert_true(fabs(b - ref) <= 1e-14);
    aeroserv_actuator_destroy(a);

    /* reversal: command 0.06 for 2, then -0.06 for 12: the lagged command crosses the flap
     * going down faster than r, the flap turns and chases it down, catches it near -0.06 */
    a = make(r, tau, INFINITY);
    double f = 0;
    assert_int_equal(aeroserv_actuator_step(a, 0.06, 2.0, &b, &bd), AEROSERV_OK);
    assert_int_equal(aeroserv_actuator_get_state(a, NULL, NULL, &f), AEROSERV_OK);
    assert_true(fabs(b - 0.02) <= 1e-17 && fabs(f - 0.06 * (1 - exp(-2.0))) <= 1e-16);
    double bb = b, ff = f, b3 = 0, bmulti = 0;
    for (int k = 1; k <= 12; k++) {
        assert_int_equal(aeroserv_actuator_step(a, -0.06, 1.0, &bmulti, &bd), AEROSERV_OK);
        if (k == 3) b3 = bmulti;
    }
    /* crossing instant: -0.06 + (ff + 0.06) e^-t = bb + r t */
    double tc = 0.3;
    for (int it = 0; it < 50; it++)
        tc -= (-0.06 + (ff + 0.06) * exp(-tc) - bb - r * tc) / (-(ff + 0.06) * exp(-tc) - r);
    double ref3 = bb + r * tc - r * (3.0 - tc);
    double bf3 = brute(bb, ff, -0.06, tau, r, 3.0, 1000000L);
    double bf12 = brute(bb, ff, -0.06, tau, r, 12.0, 4000000L);
    print_message("lag + rate, reversal: flap met by the falling lagged command at t = %.10f, turns; beta(3) = "
                  "%.15f (closed form %.15f, brute-force follower h = 3e-6: %.10f); beta(12) = %.12f (brute force "
                  "%.12f), following\n", tc, b3, ref3, bf3, bmulti, bf12);
    assert_true(fabs(b3 - ref3) <= 1e-15);
    assert_true(fabs(b3 - bf3) <= 1e-7 && fabs(bmulti - bf12) <= 1e-7);
    /* a single 12-long step gives the same */
    aeroserv_actuator_reset(a, 0.0);
    assert_int_equal(aeroserv_actuator_step(a, 0.06, 2.0, &b, &bd), AEROSERV_OK);
    double b12 = 0;
    assert_int_equal(aeroserv_actuator_step(a, -0.06, 12.0, &b12, &bd), AEROSERV_OK);
    assert_true(fabs(b12 - bmulti) <= 1e-14);
    aeroserv_actuator_destroy(a);
}

static void test_reset_and_sensor(void **state)
{
    (void)state;
    aeroserv_actuator *a = make(0.02, 0.5, 0.1);
    double seq1[50], seq2[50], b, bd, f;
    assert_int_equal(aeroserv_actuator_reset(a, 0.01), AEROSERV_OK);
    assert_int_equal(aeroserv_actuator_get_state(a, &b, &bd, &f), AEROSERV_OK);
    assert_true(b == 0.01 && bd == 0.0 && f == 0.01);
    for (int k = 0; k < 50; k++) assert_int_equal(aeroserv_actuator_step(a, 0.08 * sin(0.3 * k), 0.7, &seq1[k], NULL), AEROSERV_OK);
    assert_int_equal(aeroserv_actuator_reset(a, 0.01), AEROSERV_OK);
    for (int k = 0; k < 50; k++) assert_int_equal(aeroserv_actuator_step(a, 0.08 * sin(0.3 * k), 0.7, &seq2[k], NULL), AEROSERV_OK);
    assert_memory_equal(seq1, seq2, sizeof seq1);
    for (int k = 0; k < 50; k++) assert_true(fabs(seq1[k]) <= 0.1);
    aeroserv_actuator_destroy(a);
    double y = 0;
    assert_int_equal(aeroserv_sensor_scale_acceleration(-0.0123, &y), AEROSERV_OK);
    assert_true(y == 100.0 * -0.0123);
    assert_int_equal(aeroserv_sensor_scale_acceleration(1.0, NULL), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_sensor_scale_acceleration(NAN, &y), AEROSERV_ERR_INVALID_ARG);
}

static void expect_fail(aeroserv_actuator_params *p, aeroserv_status st, const char *msg)
{
    char buf[AEROSERV_ERROR_TEXT_MAX];
    buf[0] = '\0';
    p->error_text = buf;
    p->error_text_size = sizeof buf;
    aeroserv_actuator *a = (aeroserv_actuator *)p;
    assert_int_equal(aeroserv_actuator_create(p, &a), st);
    assert_null(a);
    assert_string_equal(buf, msg);
}

static void test_bad_input(void **state)
{
    (void)state;
    aeroserv_actuator_params p;
    aeroserv_actuator_params_init(&p);
    p.beta_max = 0;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "actuator: beta_max = 0: must be > 0");
    p.beta_max = -0.1;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "actuator: beta_max = -0.1: must be > 0");
    p.beta_max = NAN;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "actuator: beta_max = nan: must be > 0");
    p.beta_max = 0.05;
    p.rate_max = 0;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "actuator: rate_max = 0: must be > 0");
    p.rate_max = -2;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "actuator: rate_max = -2: must be > 0");
    p.rate_max = 0.01;
    p.tau = -1;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "actuator: tau = -1: must be >= 0 and finite");
    p.tau = INFINITY;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "actuator: tau = inf: must be >= 0 and finite");
    p.tau = 0;
    p.beta0 = 0.06;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE,
                "actuator: beta0 = 0.06: out of range [-beta_max, beta_max] = [-0.05, 0.05]");
    p.beta0 = 0;
    aeroserv_actuator *a = NULL;
    assert_int_equal(aeroserv_actuator_create(NULL, &a), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_actuator_create(&p, NULL), AEROSERV_ERR_INVALID_ARG);
    p.struct_size = 3;
    assert_int_equal(aeroserv_actuator_create(&p, &a), AEROSERV_ERR_INVALID_ARG);
    p.struct_size = sizeof p;
    assert_int_equal(aeroserv_actuator_create(&p, &a), AEROSERV_OK);
    double b = 7, bd = 7;
    assert_int_equal(aeroserv_actuator_step(a, 0.01, 0.0, &b, &bd), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_actuator_last_error(a), "actuator: dt = 0: must be > 0");
    assert_int_equal(aeroserv_actuator_step(a, 0.01, -1.0, &b, &bd), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_actuator_last_error(a), "actuator: dt = -1: must be > 0");
    assert_int_equal(aeroserv_actuator_step(a, 0.01, NAN, &b, &bd), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_actuator_last_error(a), "actuator: dt = nan: must be > 0");
    assert_int_equal(aeroserv_actuator_step(a, NAN, 0.1, &b, &bd), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_actuator_last_error(a), "actuator: command = nan: not finite");
    assert_true(b == 7 && bd == 7);
    assert_int_equal(aeroserv_actuator_reset(a, -0.07), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_actuator_last_error(a),
                        "actuator: beta0 = -0.07: out of range [-beta_max, beta_max] = [-0.05, 0.05]");
    assert_int_equal(aeroserv_actuator_get_state(a, &b, &bd, NULL), AEROSERV_OK);
    assert_true(b == 0 && bd == 0);  /* state unchanged */
    assert_int_equal(aeroserv_actuator_reset(a, 0.0), AEROSERV_OK);
    assert_string_equal(aeroserv_actuator_last_error(a), "");
    double d;
    assert_int_equal(aeroserv_actuator_get_max_change(a, 0.0, &d), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_actuator_get_max_change(a, 1.0, NULL), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_actuator_step(NULL, 0.0, 1.0, &b, &bd), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_actuator_reset(NULL, 0.0), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_actuator_get_state(NULL, &b, &bd, NULL), AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(aeroserv_actuator_last_error(NULL), "");
    aeroserv_actuator_destroy(a);
    aeroserv_actuator_destroy(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_paper_example),
        cmocka_unit_test(test_ramp_exact),
        cmocka_unit_test(test_saturation),
        cmocka_unit_test(test_lag),
        cmocka_unit_test(test_lag_and_rate),
        cmocka_unit_test(test_reset_and_sensor),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
