/* Unit tests of lib/control/filter.c: sine- and tangent-Butterworth magnitude against the
 * analytic formulas, zeros and poles, impulse and step responses, reset, bad input. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "aeroserv/filter.h"

#define PI 3.14159265358979323846

static aeroserv_filter *make(aeroserv_filter_kind kind, int order, double dt, double wc)
{
    aeroserv_filter_params p;
    aeroserv_filter_params_init(&p);
    p.kind = kind;
    p.order = order;
    p.dt = dt;
    p.omega_c = wc;
    aeroserv_filter *f = NULL;
    assert_int_equal(aeroserv_filter_create(&p, &f), AEROSERV_OK);
    assert_non_null(f);
    return f;
}

/* |H|^2 from the defining formula */
static double formula2(aeroserv_filter_kind kind, int n, double th, double thc)
{
    double r = kind == AEROSERV_FILTER_SINE_BUTTERWORTH ? sin(0.5 * th) / sin(0.5 * thc)
                                                        : tan(0.5 * th) / tan(0.5 * thc);
    return 1.0 / (1.0 + pow(r, 2.0 * n));
}

static const int orders[] = {1, 2, 5, 10, 20};
static const double cases[][2] = {{1.0, 0.3 * PI}, {0.5, 2.0}, {0.05, 1.0}, {0.02, 0.7}, {1.0, 0.9 * PI}};

static void test_magnitude_matches_formula(void **state)
{
    (void)state;
    for (int kind = 0; kind < 2; kind++) {
        double worst = 0, worst_rel = 0;
        for (size_t io = 0; io < sizeof orders / sizeof orders[0]; io++)
            for (size_t ic = 0; ic < sizeof cases / sizeof cases[0]; ic++) {
                int n = orders[io];
                double dt = cases[ic][0], wc = cases[ic][1];
                aeroserv_filter *f = make((aeroserv_filter_kind)kind, n, dt, wc);
                assert_int_equal(aeroserv_filter_get_section_count(f), (n + 1) / 2);
                for (int j = 1; j <= 20; j++) {
                    double w = (PI / dt) * (double)j / 21.0, mag = -1, ph = 0;
                    assert_int_equal(aeroserv_filter_get_response(f, w, &mag, &ph), AEROSERV_OK);
                    double ref = sqrt(formula2((aeroserv_filter_kind)kind, n, w * dt, wc * dt));
                    double err = fabs(mag - ref);
                    if (err > worst) worst = err;
                    if (ref > 1e-3 && err / ref > worst_rel) worst_rel = err / ref;
                    assert_true(err <= 1e-10);
                }
                /* at the cutoff |H| = 1/sqrt(2) */
                double mc = 0;
                assert_int_equal(aeroserv_filter_get_response(f, wc, &mc, NULL), AEROSERV_OK);
                assert_true(fabs(mc - sqrt(0.5)) <= 1e-10);
                /* DC gain 1, phase 0 */
                double m0 = 0, p0 = 1;
                assert_int_equal(aeroserv_filter_get_response(f, 0.0, &m0, &p0), AEROSERV_OK);
                assert_true(fabs(m0 - 1.0) <= 1e-13 && fabs(p0) <= 1e-15);
                aeroserv_filter_destroy(f);
            }
        print_message("%s: worst |H| error %.3g (relative %.3g where |H| > 1e-3)\n",
                      kind == 0 ? "sine" : "tangent", worst, worst_rel);
    }
}

/* Impulse response h_k (first N samples) */
static void impulse(aeroserv_filter *f, double *h, int N)
{
    assert_int_equal(aeroserv_filter_reset(f), AEROSERV_OK);
    for (int k = 0; k < N; k++) assert_int_equal(aeroserv_filter_step(f, k == 0 ? 1.0 : 0.0, &h[k]), AEROSERV_OK);
}

#define NIMP 20000

static void test_zeros_poles_and_nyquist(void **state)
{
    (void)state;
    static double h[NIMP];
    for (size_t io = 0; io < sizeof orders / sizeof orders[0]; io++) {
        int n = orders[io];
        double dt = 1.0, wc = 0.3 * PI, thc = wc * dt;
        /* tangent: n zeros at z = -1, so H(-1) = sum (-1)^k h_k = 0 */
        aeroserv_filter *t = make(AEROSERV_FILTER_TANGENT_BUTTERWORTH, n, dt, wc);
        double sos[AEROSERV_FILTER_MAX_ORDER * AEROSERV_FILTER_SECTION_COEFFS];
        int ns = aeroserv_filter_get_section_count(t);
        assert_int_equal(aeroserv_filter_get_sections(t, sos, (size_t)ns + 1), AEROSERV_ERR_SIZE_MISMATCH);
        assert_int_equal(aeroserv_filter_get_sections(t, sos, (size_t)ns), AEROSERV_OK);
        for (int j = 0; j < ns; j++) {
            const double *r = sos + j * AEROSERV_FILTER_SECTION_COEFFS;
            assert_true(r[3] == 1.0);
            assert_true(fabs(r[0] - r[1] + r[2]) <= 1e-15);  /* numerator vanishes at z = -1 */
        }
        impulse(t, h, 2000);
        double alt = 0;
        for (int k = 0; k < 2000; k++) alt += (k % 2 ? -1.0 : 1.0) * h[k];
        double mn = 1;
        assert_int_equal(aeroserv_filter_get_response(t, PI / dt, &mn, NULL), AEROSERV_OK);
        print_message("tangent n = %2d: |H(-1)| from the impulse response %.3g, get_response %.3g\n", n, fabs(alt),
                      mn);
        assert_true(fabs(alt) < 1e-12 && mn < 1e-12);
        double pn = 0;
        assert_int_equal(aeroserv_filter_get_response(t, PI / dt, NULL, &pn), AEROSERV_OK);
        assert_true(fabs(pn + n * PI / 2) <= 1e-12 * n);
        /* poles: images of the analog Butterworth poles, s = (z - 1)/(z + 1), |s| = tan(thc/2) */
        double re[20], im[20];
        assert_int_equal(aeroserv_filter_get_poles(t, re, im, (size_t)n), AEROSERV_OK);
        for (int k = 0; k < n; k++) {
            double complex z = re[k] + I * im[k], s = (z - 1) / (z + 1);
            assert_true(cabs(z) < 1);
            assert_true(fabs(cabs(s) - tan(0.5 * thc)) <= 1e-13);
            assert_true(creal(s) < 0);
        }
        aeroserv_filter_destroy(t);

        /* sine: all-pole (numerator b0 only, n zeros at z = 0); poles solve 1 + u(z)^n = 0 */
        aeroserv_filter *sf = make(AEROSERV_FILTER_SINE_BUTTERWORTH, n, dt, wc);
        ns = aeroserv_filter_get_section_count(sf);
        assert_int_equal(aeroserv_filter_get_sections(sf, sos, (size_t)ns), AEROSERV_OK);
        double gain = 1;
        for (int j = 0; j < ns; j++) {
            const double *r = sos + j * AEROSERV_FILTER_SECTION_COEFFS;
            assert_true(r[1] == 0.0 && r[2] == 0.0 && r[0] > 0);
            gain *= r[0];
            /* unit DC gain per section */
            assert_true(fabs(r[0] / (1 + r[4] + r[5]) - 1) <= 1e-15);
        }
        assert_int_equal(aeroserv_filter_get_poles(sf, re, im, (size_t)n), AEROSERV_OK);
        double sc = sin(0.5 * thc), prod = 1, worst = 0;
        for (int k = 0; k < n; k++) {
            double complex z = re[k] + I * im[k];
            double complex u = -(z - 1) * (z - 1) / (4 * z * sc * sc);
            double complex res = 1 + cpow(u, n);
            if (cabs(res) > worst) worst = cabs(res);
            assert_true(cabs(z) < 1);
            prod *= cabs(1 - z);
        }
        assert_true(worst <= 1e-11);
        assert_true(fabs(gain - prod) <= 1e-13);  /* K = prod |1 - p_k| */
        /* sine: H(-1) = 1/sqrt(1 + s_c^-2n), phase 0 at Nyquist and DC */
        impulse(sf, h, 4000);
        alt = 0;
        for (int k = 0; k < 4000; k++) alt += (k % 2 ? -1.0 : 1.0) * h[k];
        double ref = 1 / sqrt(1 + pow(sc, -2.0 * n));
        assert_true(fabs(alt - ref) <= 1e-12);
        double ps = 1;
        assert_int_equal(aeroserv_filter_get_response(sf, PI / dt, &mn, &ps), AEROSERV_OK);
        assert_true(fabs(mn - ref) <= 1e-12 && fabs(ps) <= 1e-12);
        print_message("sine    n = %2d: poles solve 1 + u^n = 0 to %.2g; H(-1) = %.6g (formula %.6g)\n", n, worst,
                      alt, ref);
        /* first output sample is h_0 = K: no delay */
        assert_true(fabs(h[0] - gain) <= 1e-15);
        aeroserv_filter_destroy(sf);
    }
}

/* The impulse response's DFT at a few frequencies equals get_response (magnitude and phase):
 * the step function implements the sections that get_response evaluates. */
static void test_step_matches_response(void **state)
{
    (void)state;
    static double h[NIMP];
    for (int kind = 0; kind < 2; kind++)
        for (size_t io = 0; io < sizeof orders / sizeof orders[0]; io++) {
            int n = orders[io];
            double dt = 0.5, wc = 2.0;
            aeroserv_filter *f = make((aeroserv_filter_kind)kind, n, dt, wc);
            impulse(f, h, 3000);
            for (int j = 0; j <= 8; j++) {
                double w = (PI / dt) * (double)j / 8.0, th = w * dt;
                double complex H = 0;
                for (int k = 0; k < 3000; k++) H += h[k] * cexp(-I * th * k);
                double mag = 0, ph = 0;
                assert_int_equal(aeroserv_filter_get_response(f, w, &mag, &ph), AEROSERV_OK);
                double complex R = mag * cexp(I * ph);
                assert_true(cabs(H - R) <= 1e-11);
            }
            aeroserv_filter_destroy(f);
        }
}

/* Energy of the impulse response = (1/pi) int_0^pi |H|^2 dtheta (trapezoid rule, spectrally
 * accurate for this smooth periodic integrand); step response settles to 1. */
static void test_energy_and_step(void **state)
{
    (void)state;
    static double h[NIMP];
    for (int kind = 0; kind < 2; kind++)
        for (size_t io = 0; io < sizeof orders / sizeof orders[0]; io++) {
            int n = orders[io];
            double dt = 0.05, wc = 1.0, thc = wc * dt;
            aeroserv_filter *f = make((aeroserv_filter_kind)kind, n, dt, wc);
            impulse(f, h, NIMP);
            double e = 0;
            for (int k = 0; k < NIMP; k++) e += h[k] * h[k];
            const int M = 200000;
            double integral = 0;
            for (int j = 0; j < M; j++) integral += formula2((aeroserv_filter_kind)kind, n, 2 * PI * j / M, thc);
            integral /= M;
            assert_true(fabs(e - integral) <= 1e-10 * integral);
            /* step response */
            assert_int_equal(aeroserv_filter_reset(f), AEROSERV_OK);
            double y = 0, peak = 0;
            int settle = -1;
            for (int k = 0; k < NIMP; k++) {
                assert_int_equal(aeroserv_filter_step(f, 1.0, &y), AEROSERV_OK);
                if (y > peak) peak = y;
                if (fabs(y - 1) > 1e-6) settle = -1;
                else if (settle < 0) settle = k;
            }
            assert_true(fabs(y - 1) <= 1e-12);
            assert_true(settle > 0);
            if (n == 10 || n == 1)
                print_message("%s n = %2d, omega_c dt = %.2f: impulse energy %.12f (integral %.12f), step within "
                              "1e-6 of 1 from sample %d (t = %.2f), overshoot %.2f %%\n",
                              kind == 0 ? "sine   " : "tangent", n, thc, e, integral, settle, settle * dt,
                              100 * (peak - 1));
            aeroserv_filter_destroy(f);
        }
}

/* DC group delay sum Re(p/(1 - p)) samples for the paper-like setting, checked against
 * the numerical phase slope; printed for docs/control-filter-actuator.md. */
static void test_group_delay(void **state)
{
    (void)state;
    double wa = 2 * 0.85 / 3.0, Te = 0.4 * PI / wa, dt = Te / 100, wc = 0.5 * PI / Te;
    for (int kind = 0; kind < 2; kind++) {
        aeroserv_filter *f = make((aeroserv_filter_kind)kind, 10, dt, wc);
        double re[10], im[10];
        assert_int_equal(aeroserv_filter_get_poles(f, re, im, 10), AEROSERV_OK);
        double tau = 0;
        for (int k = 0; k < 10; k++) {
            double complex p = re[k] + I * im[k];
            tau += creal(p / (1 - p));
        }
        if (kind == 1) tau += 10 * 0.5;  /* (1 + z^-1)^n adds n/2 samples */
        double ph = 0, dw = 1e-6;
        assert_int_equal(aeroserv_filter_get_response(f, dw, NULL, &ph), AEROSERV_OK);
        double tau_num = -ph / dw / dt;
        print_message("%s n = 10, T_e = %.4f, dt = T_e/100, omega_c = pi/(2 T_e) = %.4f: DC group delay %.3f "
                      "samples = %.4f flow time = %.3f T_e (analog Butterworth 1/(omega_c sin(pi/2n)) = %.4f)\n",
                      kind == 0 ? "sine   " : "tangent", Te, wc, tau, tau * dt, tau * dt / Te,
                      1 / (wc * sin(PI / 20)));
        assert_true(fabs(tau_num - tau) <= 1e-4 * tau);
        aeroserv_filter_destroy(f);
    }
}

static void test_reset_repeats(void **state)
{
    (void)state;
    for (int kind = 0; kind < 2; kind++) {
        aeroserv_filter *f = make((aeroserv_filter_kind)kind, 7, 0.1, 3.0);
        double a[200], b[200];
        for (int k = 0; k < 200; k++) assert_int_equal(aeroserv_filter_step(f, sin(0.37 * k) + (k % 7 == 0), &a[k]), AEROSERV_OK);
        assert_int_equal(aeroserv_filter_reset(f), AEROSERV_OK);
        for (int k = 0; k < 200; k++) assert_int_equal(aeroserv_filter_step(f, sin(0.37 * k) + (k % 7 == 0), &b[k]), AEROSERV_OK);
        assert_memory_equal(a, b, sizeof a);
        /* a fresh filter gives the same sequence */
        aeroserv_filter *g = make((aeroserv_filter_kind)kind, 7, 0.1, 3.0);
        for (int k = 0; k < 200; k++) assert_int_equal(aeroserv_filter_step(g, sin(0.37 * k) + (k % 7 == 0), &b[k]), AEROSERV_OK);
        assert_memory_equal(a, b, sizeof a);
        /* a non-finite input is refused and leaves the state alone */
        double y = 0, y1 = 0, y2 = 0;
        assert_int_equal(aeroserv_filter_step(f, 0.5, &y1), AEROSERV_OK);
        assert_int_equal(aeroserv_filter_step(g, NAN, &y), AEROSERV_ERR_INVALID_ARG);
        assert_string_equal(aeroserv_filter_last_error(g), "filter: step: x = nan: not finite");
        assert_int_equal(aeroserv_filter_step(g, 0.5, &y2), AEROSERV_OK);
        assert_true(y1 == y2);
        aeroserv_filter_destroy(f);
        aeroserv_filter_destroy(g);
    }
}

static void expect_fail(aeroserv_filter_params *p, aeroserv_status st, const char *msg)
{
    char buf[AEROSERV_ERROR_TEXT_MAX];
    buf[0] = '\0';
    p->error_text = buf;
    p->error_text_size = sizeof buf;
    aeroserv_filter *f = (aeroserv_filter *)p;  /* any non-NULL: must be set to NULL */
    assert_int_equal(aeroserv_filter_create(p, &f), st);
    assert_null(f);
    assert_string_equal(buf, msg);
}

static void test_bad_input(void **state)
{
    (void)state;
    aeroserv_filter_params p;
    aeroserv_filter_params_init(&p);
    p.dt = 1.0;
    p.omega_c = 3.2;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "filter: omega_c = 3.2: out of range (0, pi/dt = 3.14159)");
    p.omega_c = PI;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "filter: omega_c = 3.14159: out of range (0, pi/dt = 3.14159)");
    p.omega_c = 0;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "filter: omega_c = 0: out of range (0, pi/dt = 3.14159)");
    p.omega_c = NAN;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "filter: omega_c = nan: out of range (0, pi/dt = 3.14159)");
    p.omega_c = 1;
    p.order = 0;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "filter: order = 0: out of range [1, 20]");
    p.order = 21;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "filter: order = 21: out of range [1, 20]");
    p.order = 10;
    p.dt = 0;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "filter: dt = 0: must be > 0");
    p.dt = -0.5;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "filter: dt = -0.5: must be > 0");
    p.dt = NAN;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE, "filter: dt = nan: must be > 0");
    p.dt = 0.05;
    p.kind = (aeroserv_filter_kind)7;
    expect_fail(&p, AEROSERV_ERR_OUT_OF_RANGE,
                "filter: kind = 7: unknown (0 = sine-Butterworth, 1 = tangent-Butterworth)");
    /* NULL arguments, short struct_size */
    aeroserv_filter *f = NULL;
    assert_int_equal(aeroserv_filter_create(NULL, &f), AEROSERV_ERR_INVALID_ARG);
    aeroserv_filter_params_init(&p);
    assert_int_equal(aeroserv_filter_create(&p, NULL), AEROSERV_ERR_INVALID_ARG);
    p.struct_size = 4;
    assert_int_equal(aeroserv_filter_create(&p, &f), AEROSERV_ERR_INVALID_ARG);
    assert_null(f);
    /* defaults create; getters refuse bad arguments */
    aeroserv_filter_params_init(&p);
    assert_int_equal(aeroserv_filter_create(&p, &f), AEROSERV_OK);
    double m, y;
    assert_int_equal(aeroserv_filter_get_response(f, -1.0, &m, NULL), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_filter_get_response(f, PI / p.dt * 1.001, &m, NULL), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_filter_get_response(f, NAN, &m, NULL), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_filter_get_response(NULL, 1.0, &m, NULL), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_filter_step(f, 1.0, NULL), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_filter_step(NULL, 1.0, &y), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_filter_reset(NULL), AEROSERV_ERR_INVALID_ARG);
    double re[10], im[10];
    assert_int_equal(aeroserv_filter_get_poles(f, re, im, 9), AEROSERV_ERR_SIZE_MISMATCH);
    assert_int_equal(aeroserv_filter_get_section_count(NULL), 0);
    assert_string_equal(aeroserv_filter_last_error(NULL), "");
    aeroserv_filter_destroy(f);
    aeroserv_filter_destroy(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_magnitude_matches_formula),
        cmocka_unit_test(test_zeros_poles_and_nyquist),
        cmocka_unit_test(test_step_matches_response),
        cmocka_unit_test(test_energy_and_step),
        cmocka_unit_test(test_group_delay),
        cmocka_unit_test(test_reset_repeats),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
