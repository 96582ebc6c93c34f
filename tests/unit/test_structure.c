/* Unit tests of lib/structure: natural frequencies, free vibration with the coupled
 * solver's Runge-Kutta scheme (order, energy drift), generalised forces, bad input. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "aeroserv/structure.h"

#define PI 3.14159265358979323846

static aeroserv_structure *make(int ndof, double a, double xa, double ra2, double wh, double mu)
{
    aeroserv_structure_params p;
    aeroserv_structure_params_init(&p);
    p.n_dof = ndof;
    p.a = a;
    p.x_alpha = xa;
    p.r_alpha2 = ra2;
    p.omega_h_ratio = wh;
    p.mu = mu;
    aeroserv_structure *s = NULL;
    assert_int_equal(aeroserv_structure_create(&p, &s), AEROSERV_OK);
    return s;
}

/* 2-DOF closed form: lambda^2 (r^2 - x^2) - lambda r^2 (1 + s^2) + s^2 r^2 = 0, lambda = (w/wa)^2 */
static void test_frequencies_2dof_closed_form(void **state)
{
    (void)state;
    const double xa = 0.2, ra2 = 0.29, sg = 0.3434;
    aeroserv_structure *s = make(2, -0.2, xa, ra2, sg, 100);
    double w[2], modes[4];
    assert_int_equal(aeroserv_structure_get_frequencies(s, w, modes), AEROSERV_OK);
    double A = ra2 - xa * xa, B = -ra2 * (1 + sg * sg), C = sg * sg * ra2;
    double disc = sqrt(B * B - 4 * A * C);
    double l1 = (-B - disc) / (2 * A), l2 = (-B + disc) / (2 * A);
    print_message("2-DOF: omega/omega_alpha = %.15f, %.15f (closed form %.15f, %.15f)\n", w[0], w[1], sqrt(l1),
                  sqrt(l2));
    assert_true(fabs(w[0] - sqrt(l1)) <= 1e-12 * sqrt(l1));
    assert_true(fabs(w[1] - sqrt(l2)) <= 1e-12 * sqrt(l2));
    aeroserv_structure_destroy(s);
    /* 3-DOF: each frequency solves det(K - lambda M) = 0 */
    aeroserv_structure_params p;
    aeroserv_structure_params_init(&p);
    aeroserv_structure *s3 = NULL;
    assert_int_equal(aeroserv_structure_create(&p, &s3), AEROSERV_OK);
    double w3[3];
    assert_int_equal(aeroserv_structure_get_frequencies(s3, w3, NULL), AEROSERV_OK);
    double c12 = p.r_beta2 + p.x_beta * (p.c_beta - p.a);
    for (int k = 0; k < 3; k++) {
        double l = w3[k] * w3[k];
        double a11 = p.omega_h_ratio * p.omega_h_ratio - l, a12 = -l * p.x_alpha, a13 = -l * p.x_beta;
        double a22 = p.r_alpha2 - l * p.r_alpha2, a23 = -l * c12;
        double a33 = p.omega_beta_ratio * p.omega_beta_ratio * p.r_beta2 - l * p.r_beta2;
        double det = a11 * (a22 * a33 - a23 * a23) - a12 * (a12 * a33 - a23 * a13) + a13 * (a12 * a23 - a22 * a13);
        assert_true(fabs(det) < 1e-13);
    }
    print_message("3-DOF: omega/omega_alpha = %.6f, %.6f, %.6f\n", w3[0], w3[1], w3[2]);
    aeroserv_structure_destroy(s3);
}

/* Free vibration in one mode, integrated with the five-stage scheme: frequency from the
 * zero crossings, error order as dt is halved; energy drift over 100 periods. */
static void free_vibration(const aeroserv_structure *s, double dt, double *freq, double *drift)
{
    double w[3], modes[9];
    int n = aeroserv_structure_get_ndof(s);
    aeroserv_structure_get_frequencies(s, w, modes);
    double wa = aeroserv_structure_get_omega_alpha(s);
    double x[6] = {0};
    for (int i = 0; i < n; i++) x[i] = 0.01 * modes[i * n + 0]; /* lowest mode */
    double e0;
    aeroserv_structure_get_energy(s, x, &e0);
    double period = 2 * PI / (w[0] * wa);
    int steps = (int)ceil(100 * period / dt);
    double t = 0, prev = x[0], first = -1, last = -1;
    int crossings = 0;
    for (int k = 0; k < steps; k++) {
        aeroserv_structure_step(s, x, dt, NULL);
        t += dt;
        if (prev < 0 && x[0] >= 0) {
            double tc = t - dt * x[0] / (x[0] - prev);
            if (first < 0) first = tc;
            else crossings++;
            last = tc;
        }
        prev = x[0];
    }
    double e1;
    aeroserv_structure_get_energy(s, x, &e1);
    *freq = 2 * PI * crossings / (last - first) / wa;
    *drift = (e1 - e0) / e0;
}

static void test_free_vibration_order(void **state)
{
    (void)state;
    aeroserv_structure *s = make(2, -0.2, 0.2, 0.29, 0.3434, 100);
    double w[2];
    aeroserv_structure_get_frequencies(s, w, NULL);
    double period = 2 * PI / (w[0] * aeroserv_structure_get_omega_alpha(s));
    double err[3], drift[3];
    for (int l = 0; l < 3; l++) {
        double f;
        double dt = period / (40.0 * (1 << l));
        free_vibration(s, dt, &f, &drift[l]);
        err[l] = fabs(f - w[0]) / w[0];
        print_message("dt = T/%d: frequency error %.3e, energy drift over 100 periods %.3e\n", 40 << l, err[l],
                      drift[l]);
    }
    double p1 = log2(err[0] / err[1]), p2 = log2(err[1] / err[2]);
    double q1 = log2(fabs(drift[0] / drift[1])), q2 = log2(fabs(drift[1] / drift[2]));
    print_message("observed order: frequency %.2f, %.2f; energy drift %.2f, %.2f\n", p1, p2, q1, q2);
    /* the scheme is second order for the phase (z^3 coefficient 3/16, not 1/6) */
    assert_true(p1 > 1.9 && p1 < 2.1 && p2 > 1.9 && p2 < 2.1);
    /* amplitude error per step O(dt^4) (|P(i theta)|^2 = 1 - theta^4/16 + ...): drift order 3 over fixed time */
    assert_true(q2 > 2.8 && q2 < 3.2);
    /* the scheme damps (never amplifies) the free vibration */
    for (int l = 0; l < 3; l++) assert_true(drift[l] < 0);
    aeroserv_structure_destroy(s);
}

static void test_generalised_force(void **state)
{
    (void)state;
    aeroserv_structure_params p;
    aeroserv_structure_params_init(&p);
    p.mach = 0.85;
    p.mu = 50;
    p.eta = 0.75;
    aeroserv_structure *s = NULL;
    assert_int_equal(aeroserv_structure_create(&p, &s), AEROSERV_OK);
    aeroserv_structure_loads L = {0.3, -0.05, 0.01};
    double f[3];
    assert_int_equal(aeroserv_structure_get_force(s, &L, f), AEROSERV_OK);
    double c = 4 * 0.85 * 0.85 / (PI * 50);
    assert_true(fabs(f[0] - (-c * 0.3)) < 1e-15);
    assert_true(fabs(f[1] - (2 * c * -0.05)) < 1e-15);
    assert_true(fabs(f[2] - (2 * 0.75 * c * 0.01)) < 1e-15);
    assert_true(fabs(aeroserv_structure_get_omega_alpha(s) - 2 * 0.85 / 2.0) < 1e-15);
    /* at rest with a steady lift the section accelerates down (h positive down) */
    double x[6] = {0}, d[6];
    assert_int_equal(aeroserv_structure_get_derivative(s, x, &L, NULL, d), AEROSERV_OK);
    double Mx[3];
    /* M qdd = f: check by multiplying back */
    double c12 = p.r_beta2 + p.x_beta * (p.c_beta - p.a);
    Mx[0] = d[3] + p.x_alpha * d[4] + p.x_beta * d[5];
    Mx[1] = p.x_alpha * d[3] + p.r_alpha2 * d[4] + c12 * d[5];
    Mx[2] = p.x_beta * d[3] + c12 * d[4] + p.r_beta2 * d[5];
    for (int i = 0; i < 3; i++) assert_true(fabs(Mx[i] - f[i]) < 1e-14);
    aeroserv_structure_destroy(s);
}

static void test_bad_input(void **state)
{
    (void)state;
    aeroserv_structure_params p;
    char err[256];
    aeroserv_structure *s = NULL;
    struct {
        void (*set)(aeroserv_structure_params *);
        aeroserv_status st;
        const char *msg;
    } cases[4];
    (void)cases;
    aeroserv_structure_params_init(&p);
    p.error_text = err;
    p.error_text_size = sizeof err;
    p.mu = 0;
    assert_int_equal(aeroserv_structure_create(&p, &s), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "structure: mu = 0: must be > 0");
    assert_null(s);
    p.mu = 10;
    p.u_reduced = -1;
    assert_int_equal(aeroserv_structure_create(&p, &s), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "structure: u_reduced = -1: must be > 0");
    p.u_reduced = 2;
    p.n_dof = 2;
    p.x_alpha = 0.6;
    p.r_alpha2 = 0.3;
    assert_int_equal(aeroserv_structure_create(&p, &s), AEROSERV_ERR_NONPHYSICAL);
    assert_string_equal(err, "structure: mass matrix not positive definite (r_alpha2 = 0.3 <= x_alpha^2 = 0.36)");
    p.x_alpha = 0.2;
    p.eta = 1.5;
    assert_int_equal(aeroserv_structure_create(&p, &s), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "structure: eta = 1.5: out of range [0, 1]");
    p.eta = 1;
    p.n_dof = 4;
    assert_int_equal(aeroserv_structure_create(&p, &s), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "structure: n_dof = 4: must be 2 or 3");
    assert_int_equal(aeroserv_structure_create(NULL, &s), AEROSERV_ERR_INVALID_ARG);
    aeroserv_structure_destroy(NULL);
}

/* ---- the servo (docs/closed-loop.md §4.2) ----------------------------------------------- */

static aeroserv_structure *make_servo(double ws, double zs, int held, double xb, double rb2)
{
    aeroserv_structure_params p;
    aeroserv_structure_params_init(&p);
    p.n_dof = 3;
    p.flap_servo = 1;
    p.hold_section = held;
    p.omega_beta_ratio = ws;
    p.zeta_beta = zs;
    p.x_beta = xb;
    p.r_beta2 = rb2;
    aeroserv_structure *s = NULL;
    assert_int_equal(aeroserv_structure_create(&p, &s), AEROSERV_OK);
    return s;
}

/* Classical fourth-order Runge-Kutta (the test's own integrator, not the library's) of the
 * structure with the servo reference ref(t) = (beta_a, beta_a'), n_aug extra components
 * integrated alongside: w' = beta' C_T(t) (the servo's work on the flap). */
typedef void (*ref_fn)(double t, double r[2]);

static void servo_deriv(const aeroserv_structure *s, ref_fn ref, double t, const double *y, double *dy)
{
    double r[2];
    ref(t, r);
    assert_int_equal(aeroserv_structure_get_derivative(s, y, NULL, r, dy), AEROSERV_OK);
    double ct = 0;
    assert_int_equal(aeroserv_structure_get_servo_torque(s, y, r, &ct), AEROSERV_OK);
    dy[6] = y[5] * ct; /* power per 2 fscale: the work in units of C_T rad */
}

static void rk4(const aeroserv_structure *s, ref_fn ref, double t, double dt, double *y)
{
    double k1[7], k2[7], k3[7], k4[7], tmp[7];
    servo_deriv(s, ref, t, y, k1);
    for (int i = 0; i < 7; i++) tmp[i] = y[i] + 0.5 * dt * k1[i];
    servo_deriv(s, ref, t + 0.5 * dt, tmp, k2);
    for (int i = 0; i < 7; i++) tmp[i] = y[i] + 0.5 * dt * k2[i];
    servo_deriv(s, ref, t + 0.5 * dt, tmp, k3);
    for (int i = 0; i < 7; i++) tmp[i] = y[i] + dt * k3[i];
    servo_deriv(s, ref, t + dt, tmp, k4);
    for (int i = 0; i < 7; i++) y[i] += dt / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

static void step_ref(double t, double r[2])
{
    (void)t;
    r[0] = 0.01; /* a command step of 0.01 rad at t = 0, held */
    r[1] = 0.0;
}

/* The section held, no air: the flap's response to a step of its servo reference is the
 * analytical one of a damped oscillator of frequency omega_s and damping ratio zeta_s. */
static void test_servo_step_response(void **state)
{
    (void)state;
    const double ws = 5.0, zs = 0.3;
    aeroserv_structure *s = make_servo(ws, zs, 1, 0.008, 0.0036);
    assert_true(aeroserv_structure_has_servo(s));
    const double w = ws * aeroserv_structure_get_omega_alpha(s), wd = w * sqrt(1 - zs * zs);
    const double T = 2 * PI / w, dt = T / 4000;
    double y[7] = {0, 0, 0, 0, 0, 0, 0}, t = 0, err = 0;
    for (int n = 0; n < 12000; n++) { /* three periods */
        rk4(s, step_ref, t, dt, y);
        t += dt;
        const double exact = 0.01 * (1 - exp(-zs * w * t) * (cos(wd * t) + zs / sqrt(1 - zs * zs) * sin(wd * t)));
        err = fmax(err, fabs(y[2] - exact));
        /* h and alpha held exactly */
        assert_true(y[0] == 0 && y[1] == 0 && y[3] == 0 && y[4] == 0);
    }
    print_message("servo step response, section held: max error %.3g of the 0.01 rad step\n", err);
    assert_true(err < 1e-12);
    aeroserv_structure_destroy(s);
}

static void sine_ref(double t, double r[2])
{
    const double nu = 0.9; /* rad per flow time */
    r[0] = 0.02 * sin(nu * t);
    r[1] = 0.02 * nu * cos(nu * t);
}

/* The section free, no air, no structural damping: the servo is the only forcing, so the
 * section's energy (kinetic, and the plunge and pitch springs') changes by the work the servo's
 * torque does on the flap. Also: the servo's torque balances the spring and damper exactly. */
static void test_servo_energy_balance(void **state)
{
    (void)state;
    aeroserv_structure *s = make_servo(3.0, 0.2, 0, 0.008, 0.0036);
    aeroserv_structure_params p;
    aeroserv_structure_params_init(&p);
    const double wa = aeroserv_structure_get_omega_alpha(s);
    /* 2 fscale, the torque's unit: 8 M^2 / (pi mu) at the defaults */
    const double f2 = 8.0 * p.mach * p.mach / (PI * p.mu);
    const double M[9] = {1, p.x_alpha, 0.008, p.x_alpha, p.r_alpha2, 0.0036 + 0.008 * (p.c_beta - p.a),
                         0.008, 0.0036 + 0.008 * (p.c_beta - p.a), 0.0036};
    const double kh = p.omega_h_ratio * p.omega_h_ratio, ka = p.r_alpha2;
    double y[7] = {0.01, 0.02, 0, 0, 0, 0, 0}, t = 0;
    double e0 = 0, emax = 0, worst = 0;
    const double dt = 0.01;
    for (int n = 0; n <= 20000; n++) {
        double ke = 0;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) ke += 0.5 * y[3 + i] * M[i * 3 + j] * y[3 + j];
        const double e = ke + 0.5 * wa * wa * (kh * y[0] * y[0] + ka * y[1] * y[1]);
        if (n == 0) e0 = e;
        emax = fmax(emax, fabs(e - e0));
        worst = fmax(worst, fabs((e - e0) - f2 * y[6])); /* the servo's work, C_T in units of 2 fscale */
        if (n == 20000) break;
        rk4(s, sine_ref, t, dt, y);
        t += dt;
    }
    print_message("servo energy balance: |E - E0| up to %.3g, |E - E0 - W_servo| up to %.3g\n", emax, worst);
    assert_true(emax > 1e-6);          /* the servo does work: the test can fail */
    assert_true(worst < 1e-9 * emax);
    /* the torque is the servo's spring and damper force: C_T 2 fscale = w_a^2 K (b_a - b) + C (b_a' - b') */
    const double x[6] = {0, 0, 0.01, 0, 0, 0.2}, r[2] = {0.03, -0.1};
    double ct = 0;
    assert_int_equal(aeroserv_structure_get_servo_torque(s, x, r, &ct), AEROSERV_OK);
    const double K = 9.0 * 0.0036, C = 2 * 0.2 * 3.0 * 0.0036 * wa;
    assert_true(fabs(ct * f2 - (wa * wa * K * 0.02 + C * (-0.3))) < 1e-15);
    aeroserv_structure_destroy(s);
}

static void test_servo_refused(void **state)
{
    (void)state;
    aeroserv_structure_params p;
    aeroserv_structure_params_init(&p);
    p.n_dof = 2;
    p.flap_servo = 1;
    const char *field = NULL;
    char err[256] = "";
    p.error_field = &field;
    p.error_text = err;
    p.error_text_size = sizeof err;
    aeroserv_structure *s = NULL;
    assert_int_equal(aeroserv_structure_create(&p, &s), AEROSERV_ERR_OUT_OF_RANGE);
    assert_null(s);
    assert_string_equal(field, "flap_servo");
    assert_non_null(strstr(err, "need the flap as a degree of freedom (n_dof = 3)"));
    p.flap_servo = 0;
    p.hold_section = 1;
    assert_int_equal(aeroserv_structure_create(&p, &s), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(field, "hold_section");
    /* no servo: no torque */
    aeroserv_structure *f = make(3, -0.2, 0.2, 0.29, 0.3434, 100);
    const double x[6] = {0}, r[2] = {0};
    double ct = 1;
    assert_false(aeroserv_structure_has_servo(f));
    assert_int_equal(aeroserv_structure_get_servo_torque(f, x, r, &ct), AEROSERV_ERR_INVALID_ARG);
    /* without a servo the reference is not read: the 3-DOF flap spring acts toward zero */
    double d1[6], d2[6];
    const double xs[6] = {0, 0, 0.01, 0, 0, 0};
    assert_int_equal(aeroserv_structure_get_derivative(f, xs, NULL, r, d1), AEROSERV_OK);
    assert_int_equal(aeroserv_structure_get_derivative(f, xs, NULL, NULL, d2), AEROSERV_OK);
    assert_memory_equal(d1, d2, sizeof d1);
    aeroserv_structure_destroy(f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_frequencies_2dof_closed_form),
        cmocka_unit_test(test_free_vibration_order),
        cmocka_unit_test(test_generalised_force),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_servo_step_response),
        cmocka_unit_test(test_servo_energy_balance),
        cmocka_unit_test(test_servo_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
