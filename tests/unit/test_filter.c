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
                "filter: kind = 7: unknown (0 = sine-Butterworth, 1 = tangent-Butterworth, 2 = analog Butterworth)");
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

/* ---- the analog kind and aeroserv_filter_feed() ------------------------------------- */

/* |H(i omega)| against 1/sqrt(1 + (omega/omega_c)^2n), phase -n pi/4 at the cutoff, poles on
 * the circle of radius omega_c in the left half-plane. */
static void test_analog_response(void **state)
{
    (void)state;
    for (size_t io = 0; io < sizeof orders / sizeof orders[0]; io++) {
        const int n = orders[io];
        const double wc = 0.955;
        aeroserv_filter *f = make(AEROSERV_FILTER_ANALOG_BUTTERWORTH, n, 0.37, wc);
        double worst = 0;
        for (int j = 0; j <= 60; j++) {
            double w = wc * 0.1 * (double)j, mag = -1, ph = 0;
            assert_int_equal(aeroserv_filter_get_response(f, w, &mag, &ph), AEROSERV_OK);
            double ref = 1.0 / sqrt(1.0 + pow(w / wc, 2.0 * n));
            if (fabs(mag - ref) > worst) worst = fabs(mag - ref);
        }
        assert_true(worst <= 1e-14);
        double mc = 0, pc = 0;
        assert_int_equal(aeroserv_filter_get_response(f, wc, &mc, &pc), AEROSERV_OK);
        assert_true(fabs(mc - sqrt(0.5)) <= 1e-14);
        assert_true(fabs(pc + n * PI / 4) <= 1e-12);  /* the phase is unwrapped */
        double re[20], im[20];
        assert_int_equal(aeroserv_filter_get_poles(f, re, im, (size_t)n), AEROSERV_OK);
        for (int k = 0; k < n; k++) {
            assert_true(re[k] < 0);
            assert_true(fabs(hypot(re[k], im[k]) - wc) <= 1e-14);
        }
        double sos[60];
        assert_int_equal(aeroserv_filter_get_sections(f, sos, (size_t)aeroserv_filter_get_section_count(f)),
                         AEROSERV_ERR_UNSUPPORTED);
        print_message("analog n = %2d: worst |H| error %.2g, phase at the cutoff %.6f (-n pi/4 = %.6f)\n", n, worst,
                      pc, -n * PI / 4);
        aeroserv_filter_destroy(f);
    }
}

/* A unit step is linear (constant) across every step, so the steps are exact at any dt:
 * order 1, 1 - e^{-wc t}; order 2 (zeta = 1/sqrt 2), 1 - e^{-zeta wc t}(cos wd t + zeta/sqrt(1-zeta^2) sin wd t). */
static void test_analog_step_exact(void **state)
{
    (void)state;
    const double wc = 0.8, dts[] = {0.01, 0.3, 2.0};
    for (size_t id = 0; id < 3; id++) {
        const double dt = dts[id];
        aeroserv_filter *f1 = make(AEROSERV_FILTER_ANALOG_BUTTERWORTH, 1, dt, wc);
        aeroserv_filter *f2 = make(AEROSERV_FILTER_ANALOG_BUTTERWORTH, 2, dt, wc);
        double worst = 0;
        for (int k = 0; k <= 400; k++) {
            double y1 = -1, y2 = -1, t = dt * (double)k;
            assert_int_equal(aeroserv_filter_step(f1, 1.0, &y1), AEROSERV_OK);
            assert_int_equal(aeroserv_filter_step(f2, 1.0, &y2), AEROSERV_OK);
            const double z = sqrt(0.5), wd = wc * sqrt(1 - z * z);
            double r1 = 1 - exp(-wc * t);
            double r2 = 1 - exp(-z * wc * t) * (cos(wd * t) + z / sqrt(1 - z * z) * sin(wd * t));
            worst = fmax(worst, fmax(fabs(y1 - r1), fabs(y2 - r2)));
        }
        print_message("analog step response, dt = %g: worst error %.2g (orders 1 and 2)\n", dt, worst);
        assert_true(worst <= 1e-13);
        aeroserv_filter_destroy(f1);
        aeroserv_filter_destroy(f2);
    }
}

/* A sine through the analog filter's steps has, after the transient, the amplitude and
 * phase of get_response (to the O(dt^2) of the input's linear interpolation). */
static void test_analog_sine(void **state)
{
    (void)state;
    const int n = 10;
    const double wc = 0.955, dt = 0.005;
    const double ws[] = {0.36, 0.955, 1.3};
    for (size_t iw = 0; iw < 3; iw++) {
        const double w = ws[iw];
        aeroserv_filter *f = make(AEROSERV_FILTER_ANALOG_BUTTERWORTH, n, dt, wc);
        /* least squares of y = A sin(w t) + B cos(w t) over t in [300, 400] */
        double ss = 0, cc = 0, sc = 0, ys = 0, yc = 0;
        for (long k = 0; (double)k * dt <= 400.0; k++) {
            double t = dt * (double)k, y = 0;
            assert_int_equal(aeroserv_filter_step(f, sin(w * t), &y), AEROSERV_OK);
            if (t < 300.0) continue;
            double sn = sin(w * t), cs = cos(w * t);
            ss += sn * sn, cc += cs * cs, sc += sn * cs, ys += y * sn, yc += y * cs;
        }
        double det = ss * cc - sc * sc, A = (ys * cc - yc * sc) / det, B = (yc * ss - ys * sc) / det;
        double mag = 0, ph = 0;
        assert_int_equal(aeroserv_filter_get_response(f, w, &mag, &ph), AEROSERV_OK);
        double mag_s = hypot(A, B), ph_s = atan2(B, A);
        double dph = remainder(ph_s - ph, 2 * PI);
        print_message("analog n = 10, omega = %.3f: |H| %.8f (response %.8f), phase %.6f (%.6f)\n", w, mag_s, mag,
                      ph_s, remainder(ph, 2 * PI));
        assert_true(fabs(mag_s - mag) <= 1e-5);
        assert_true(fabs(dph) <= 1e-5);
        aeroserv_filter_destroy(f);
    }
}

/* The input a filter sees in the closed loop: a continuous signal known at the flow steps. */
static double signal(double t)
{
    return sin(0.36 * t) + 0.5 * sin(1.2 * t + 0.4) + 0.3 * sin(2.5 * t + 1.0) + 0.2 * cos(5.0 * t);
}

/* Outputs at the sampling instants k T_e (k = 0..K-1) of a filter fed the signal at n steps
 * per T_e through aeroserv_filter_feed(). */
static void feed_run(aeroserv_filter *f, double te, long n, int K, double *out)
{
    const double h = te / (double)n;
    double y = 0;
    assert_int_equal(aeroserv_filter_feed(f, signal(0.0), h, &y), AEROSERV_OK);
    out[0] = y;
    for (int k = 1; k < K; k++)
        for (long i = 1; i <= n; i++) {
            assert_int_equal(aeroserv_filter_feed(f, signal(te * ((double)(k - 1) + (double)i / (double)n)), h, &y),
                             AEROSERV_OK);
            if (i == n) out[k] = y;
        }
}

static double max_rel_diff(const double *a, const double *b, int K)
{
    double d = 0, m = 0;
    for (int k = 0; k < K; k++) d = fmax(d, fabs(a[k] - b[k])), m = fmax(m, fabs(b[k]));
    return d / m;
}

/* The closed loop's filter does not change with the flow step (issue 11): its output at the
 * sampling instants for a given continuous input converges as the flow step shrinks, for
 * 8, 16, 32, 64 (and non-dividing 12, 20, 100) flow steps per T_e, to a fine reference.
 * Digital (sine-Butterworth at 8 samples per T_e): the reference is the filter stepped with
 * the exact input at its own instants; analog: 4096 steps per T_e. */
static void test_feed_converges_with_step(void **state)
{
    (void)state;
    enum { K = 60 };
    const double te = 2.96, wc = 0.9 * PI / te;
    const long ns[] = {8, 12, 16, 20, 32, 64, 100};
    double ref[K], out[K];
    /* digital */
    aeroserv_filter *f = make(AEROSERV_FILTER_SINE_BUTTERWORTH, 10, te / 8.0, wc);
    for (int j = 0; j <= 8 * (K - 1); j++) {
        double y = 0;
        assert_int_equal(aeroserv_filter_step(f, signal(te * (double)j / 8.0), &y), AEROSERV_OK);
        if (j % 8 == 0) ref[j / 8] = y;
    }
    double prev = INFINITY;
    for (size_t i = 0; i < sizeof ns / sizeof ns[0]; i++) {
        aeroserv_filter_reset(f);
        feed_run(f, te, ns[i], K, out);
        double e = max_rel_diff(out, ref, K);
        print_message("digital at 8 per T_e, %3ld flow steps per T_e: max difference %.3g of the peak\n", ns[i], e);
        if (ns[i] % 8 == 0) {
            assert_true(e <= 1e-13);  /* its instants fall on flow steps: the same inputs */
        } else {                      /* interpolated inputs: second order in the flow step */
            assert_true(e < prev);
            prev = e;
        }
    }
    assert_true(prev <= 1e-4);  /* at 100 steps per T_e */
    prev = INFINITY;
    aeroserv_filter_destroy(f);
    /* analog */
    aeroserv_filter *g = make(AEROSERV_FILTER_ANALOG_BUTTERWORTH, 10, te / 4096.0, wc);
    feed_run(g, te, 4096, K, ref);
    aeroserv_filter_destroy(g);
    const long na[] = {8, 16, 32, 64};
    for (size_t i = 0; i < 4; i++) {
        g = make(AEROSERV_FILTER_ANALOG_BUTTERWORTH, 10, te / (double)na[i], wc);
        feed_run(g, te, na[i], K, out);
        double e = max_rel_diff(out, ref, K);
        print_message("analog, %3ld flow steps per T_e: max difference %.3g of the peak\n", na[i], e);
        if (na[i] >= 16) assert_true(e <= 1e-3);
        assert_true(e < prev / 3.0);  /* second order: about 4 per halving */
        prev = e;
        aeroserv_filter_destroy(g);
    }
}

/* feed(): the first call is instant 0; a span that is not the analog filter's dt, a bad
 * span or input are refused and change nothing. */
static void test_feed_bad_input(void **state)
{
    (void)state;
    aeroserv_filter *g = make(AEROSERV_FILTER_ANALOG_BUTTERWORTH, 4, 0.1, 1.0);
    double y = 5;
    assert_int_equal(aeroserv_filter_feed(g, 1.0, 123.0, &y), AEROSERV_OK);  /* instant 0: span not read */
    assert_true(y == 0.0);
    assert_int_equal(aeroserv_filter_feed(g, 1.0, 0.2, &y), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(aeroserv_filter_last_error(g), "span = 0.2"));
    assert_int_equal(aeroserv_filter_feed(g, 1.0, 0.1, &y), AEROSERV_OK);
    assert_true(y > 0);
    aeroserv_filter_destroy(g);
    aeroserv_filter *f = make(AEROSERV_FILTER_SINE_BUTTERWORTH, 4, 0.1, 1.0);
    assert_int_equal(aeroserv_filter_feed(f, 1.0, 0.05, &y), AEROSERV_OK);
    double y1 = y;
    assert_int_equal(aeroserv_filter_feed(f, 1.0, 0.0, &y), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_filter_feed(f, NAN, 0.05, &y), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_filter_feed(f, 1.0, 0.05, NULL), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_filter_feed(NULL, 1.0, 0.05, &y), AEROSERV_ERR_INVALID_ARG);
    /* half an interval: no own instant yet, the output held */
    assert_int_equal(aeroserv_filter_feed(f, 1.0, 0.05, &y), AEROSERV_OK);
    assert_true(y == y1);
    assert_int_equal(aeroserv_filter_feed(f, 1.0, 0.05, &y), AEROSERV_OK);
    assert_true(y != y1);
    aeroserv_filter_destroy(f);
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
        cmocka_unit_test(test_analog_response),
        cmocka_unit_test(test_analog_step_exact),
        cmocka_unit_test(test_analog_sine),
        cmocka_unit_test(test_feed_converges_with_step),
        cmocka_unit_test(test_feed_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
