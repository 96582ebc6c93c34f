/* Unit tests of lib/control/adaptive.c: the schedule of the sampled-data loop (learning,
 * engagement, disturbance), reproducibility, the sampling-time rounding, bad input, and a
 * short closed-loop run on a coarse mesh that keeps the pitch bounded. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "aeroserv/adaptive.h"
#include "aeroserv/aeroserv.h"

#define PI 3.14159265358979323846
#include "coupled_rig.h"
#define DEG (PI / 180.0)


/* The Fig. 12 section (2 DOF, flap driven) at M 0.85, U 3, on a coarse mesh; dual time
 * with steps_per_sample steps per default sampling time 0.4 pi / omega_alpha. */
static void rig_make(rig *r, int steady, int n_dof, int steps_per_sample)
{
    rig_spec p;
    rig_spec_init(&p);
    p.airfoil = "NACA64A006";
    p.n_surface = 48;
    p.n_layers = 12;
    p.first_height = 0.02;
    p.mach = 0.85;
    p.steady_orders = steady ? 6 : 0;
    p.sp.n_dof = n_dof;
    p.sp.a = -0.2;
    p.sp.x_alpha = 0.2;
    p.sp.r_alpha2 = 0.3025;
    p.sp.omega_h_ratio = 0.3;
    p.sp.mu = 50;
    p.sp.u_reduced = 3.0;
    p.scheme = AEROSERV_COUPLED_DUAL;
    p.steps_per_period = 5.0 * steps_per_sample; /* T_e = 0.4 pi / omega_alpha = period / 5 */
    p.dual_max_inner = 40;
    p.dual_orders = 2.5;
    rig_make_spec(r, &p);
}


typedef struct logbuf {
    char text[2048];
    int warnings;
} logbuf;

static void log_cb(void *user, aeroserv_log_level level, const char *msg)
{
    logbuf *b = user;
    if (level == AEROSERV_LOG_WARNING) b->warnings++;
    size_t n = strlen(b->text);
    snprintf(b->text + n, sizeof b->text - n, "%s\n", msg);
}

static void base_params(aeroserv_adaptive_params *p, const rig *r, char *err, size_t size)
{
    aeroserv_adaptive_params_init(p);
    p->coupled = r->c;
    p->structure = r->s;
    p->dt = r->dt;
    p->error_text = err;
    p->error_text_size = size;
}

static void test_defaults(void **state)
{
    (void)state;
    aeroserv_adaptive_params p;
    aeroserv_adaptive_params_init(&p);
    assert_int_equal(p.struct_size, sizeof p);
    assert_int_equal(p.filter_order, 10);
    assert_int_equal(p.n_modes, 2);
    assert_int_equal(p.learning_samples, 24);
    assert_int_equal(p.disturbance_sample, 72);
    assert_int_equal(p.disturbance, AEROSERV_ADAPTIVE_DISTURB_HDOT);
    assert_true(fabs(p.beta_max - 4 * DEG) < 1e-15);
    assert_true(fabs(p.random_amplitude - 0.8 * DEG) < 1e-15);
    assert_true(fabs(p.r_u - 0.01) < 1e-15 && p.lambda == 1.0 && p.disturbance_size == -0.02);
    assert_true(fabs(p.rate_max - AEROSERV_ACTUATOR_PAPER_RATE) < 1e-15 && p.tau == 0 && p.sensor_x == 1.0);
}

static void test_bad_input(void **state)
{
    (void)state;
    char err[AEROSERV_ERROR_TEXT_MAX];
    aeroserv_adaptive *a = NULL;
    aeroserv_adaptive_params p;
    aeroserv_adaptive_params_init(&p);
    p.error_text = err;
    p.error_text_size = sizeof err;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_INVALID_ARG);
    assert_null(a);
    assert_string_equal(err, "adaptive: coupled and structure are both required");
    assert_int_equal(aeroserv_adaptive_create(NULL, &a), AEROSERV_ERR_INVALID_ARG);

    rig r;
    rig_make(&r, 0, 2, 4);
    base_params(&p, &r, err, sizeof err);
    p.n_modes = 0;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: n_modes = 0: must be >= 1");
    base_params(&p, &r, err, sizeof err);
    p.r_u = 0;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: r_u = 0: must be > 0 and finite");
    p.r_u = -1;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: r_u = -1: must be > 0 and finite");
    base_params(&p, &r, err, sizeof err);
    p.beta_max = 0;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: beta_max = 0: must be > 0");
    base_params(&p, &r, err, sizeof err);
    p.random_amplitude = 5 * DEG;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(err, "adaptive: random_amplitude = "));
    base_params(&p, &r, err, sizeof err);
    p.lambda = 1.5;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: lambda = 1.5: out of range (0, 1]");
    /* T_e 1.5 flow steps: 33 % away from a multiple */
    base_params(&p, &r, err, sizeof err);
    p.dt = 1.0;
    p.t_e = 1.5;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: t_e = 1.5: not within 1 % of a multiple of dt = 1 (nearest 2)");
    assert_null(a);

    /* a 3-DOF structure has its own flap */
    rig r3;
    rig_make(&r3, 0, 3, 4);
    base_params(&p, &r3, err, sizeof err);
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_STATE);
    assert_string_equal(err, "adaptive: the structure has 3 degrees of freedom: the actuator drives the flap of a "
                             "2-DOF structure");
    rig_free(&r3);

    /* rounding within 1 %: a warning through the log callback */
    logbuf lb;
    memset(&lb, 0, sizeof lb);
    base_params(&p, &r, err, sizeof err);
    p.t_e = 4.02 * r.dt;
    p.log = log_cb;
    p.log_user = &lb;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_OK);
    assert_int_equal(lb.warnings, 1);
    assert_non_null(strstr(lb.text, "rounded to 4 flow steps"));
    assert_int_equal(aeroserv_adaptive_get_steps_per_sample(a), 4);
    assert_true(fabs(aeroserv_adaptive_get_sampling_time(a) - 4 * r.dt) < 1e-12);
    assert_true(fabs(aeroserv_adaptive_get_cutoff(a) - PI / (8 * r.dt)) < 1e-12);
    aeroserv_adaptive_sample s;
    assert_int_equal(aeroserv_adaptive_get_sample(a, 0, &s), AEROSERV_ERR_OUT_OF_RANGE);
    aeroserv_adaptive_destroy(a);

    /* a wrong dt is found at the first step */
    base_params(&p, &r, err, sizeof err);
    p.dt = 2 * r.dt;
    p.t_e = 8 * r.dt;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_OK);
    assert_int_equal(aeroserv_adaptive_step(a), AEROSERV_ERR_STATE);
    assert_non_null(strstr(aeroserv_adaptive_last_error(a), "give the loop the coupled system's time step"));
    assert_int_equal(aeroserv_adaptive_step(a), AEROSERV_ERR_STATE);
    aeroserv_adaptive_destroy(a);
    rig_free(&r);
    aeroserv_adaptive_destroy(NULL);
    assert_string_equal(aeroserv_adaptive_last_error(NULL), "");
}

/* Run `samples` samples of the default schedule; the records go to s (samples) and w (steps). */
static void run_loop(int open_loop, long samples, aeroserv_adaptive_sample *s, aeroserv_adaptive_step_record *w,
                     long *n_steps)
{
    enum { SPS = 4 };
    rig r;
    rig_make(&r, 1, 2, SPS);
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_adaptive_params p;
    base_params(&p, &r, err, sizeof err);
    p.open_loop = open_loop;
    p.max_samples = samples;
    aeroserv_adaptive *a = NULL;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_OK);
    assert_int_equal(aeroserv_adaptive_get_steps_per_sample(a), SPS);
    for (long i = 0; i < samples * SPS; i++) {
        aeroserv_status st = aeroserv_adaptive_step(a);
        if (st != AEROSERV_OK) print_message("step %ld: %s\n", i, aeroserv_adaptive_last_error(a));
        assert_int_equal(st, AEROSERV_OK);
    }
    assert_int_equal(aeroserv_adaptive_step(a), AEROSERV_ERR_STATE); /* capacity used up */
    assert_int_equal(aeroserv_adaptive_get_sample_count(a), samples);
    *n_steps = aeroserv_adaptive_get_step_count(a);
    assert_int_equal(*n_steps, samples * SPS);
    for (long k = 0; k < samples; k++) assert_int_equal(aeroserv_adaptive_get_sample(a, k, &s[k]), AEROSERV_OK);
    for (long i = 0; i < *n_steps; i++) assert_int_equal(aeroserv_adaptive_get_step_record(a, i, &w[i]), AEROSERV_OK);
    assert_int_equal(aeroserv_adaptive_get_sample(a, samples, &s[0]), AEROSERV_ERR_OUT_OF_RANGE);
    aeroserv_adaptive_destroy(a);
    rig_free(&r);
}

#define NS 84
static aeroserv_adaptive_sample s1[NS], s2[NS];
static aeroserv_adaptive_step_record w1[NS * 4], w2[NS * 4];

static void test_schedule_reproducible_bounded(void **state)
{
    (void)state;
    long n1, n2;
    run_loop(0, NS, s1, w1, &n1);
    /* schedule: 24 learning samples within +-0.8 deg, engagement at 24, disturbance at 72 */
    for (long k = 0; k < NS; k++) {
        assert_int_equal(s1[k].k, k);
        assert_int_equal(s1[k].step, 4 * k);
        assert_true(fabs(s1[k].command) <= 4 * DEG + 1e-15);
        assert_true(fabs(s1[k].beta) <= 4 * DEG + 1e-15);
        assert_int_equal(s1[k].disturbed, k == 72);
        if (k < 24) {
            assert_int_equal(s1[k].phase, AEROSERV_ADAPTIVE_LEARNING);
            assert_true(fabs(s1[k].command) <= 0.8 * DEG);
            assert_true(s1[k].gain_norm == 0);
        }
    }
    int distinct = 0;
    for (long k = 1; k < 24; k++) distinct += s1[k].command != s1[k - 1].command;
    assert_true(distinct >= 20);
    assert_int_equal(s1[24].phase, AEROSERV_ADAPTIVE_ENGAGED);
    assert_true(s1[24].gain_norm > 0);
    long engaged = 0;
    for (long k = 24; k < NS; k++) engaged += s1[k].phase == AEROSERV_ADAPTIVE_ENGAGED;
    print_message("engaged at %ld of %d samples after learning; |K| at 24: %.4g; theta_1 %.4f\n", engaged, NS - 24,
                  s1[24].gain_norm, s1[24].theta[0]);
    assert_true(engaged >= (NS - 24) * 9 / 10);
    /* the disturbance: a plunge-velocity impulse, h grows negative right after sample 72 */
    assert_true(w1[72 * 4].h < s1[72].h);
    /* time and flap: the actuator's rate limit holds between steps */
    const double dt = w1[0].t, rate = AEROSERV_ACTUATOR_PAPER_RATE;
    double amax = 0;
    for (long i = 0; i < n1; i++) {
        assert_true(fabs(w1[i].t - (double)(i + 1) * dt) < 1e-9 * (double)(i + 1));
        double b0 = i ? w1[i - 1].beta : 0;
        assert_true(fabs(w1[i].beta - b0) <= rate * dt * (1 + 1e-12));
        amax = fmax(amax, fabs(w1[i].alpha));
    }
    /* bounded pitch on the coarse mesh (no claim about suppression here) */
    print_message("max |alpha| over %ld steps: %.4f deg\n", n1, amax / DEG);
    assert_true(amax < 10 * DEG);

    /* the same case and seed: the same records, bit for bit */
    run_loop(0, NS, s2, w2, &n2);
    assert_int_equal(n1, n2);
    assert_memory_equal(s1, s2, sizeof s1);
    assert_memory_equal(w1, w2, sizeof w1);
}

static void test_open_loop(void **state)
{
    (void)state;
    enum { NO = 76 };
    long n;
    run_loop(1, NO, s2, w2, &n);
    for (long k = 0; k < NO; k++) {
        assert_int_equal(s2[k].phase, AEROSERV_ADAPTIVE_OPEN_LOOP);
        assert_true(s2[k].command == 0 && s2[k].beta == 0);
        assert_int_equal(s2[k].disturbed, k == 72);
    }
    for (long i = 0; i < n; i++) assert_true(w2[i].beta == 0);
    /* before the disturbance the section stays at rest (steady symmetric flow) */
    assert_true(fabs(s2[72].alpha) < 1e-6 && fabs(s2[72].h) < 1e-6);
    assert_true(w2[72 * 4 + 3].h < -1e-4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_schedule_reproducible_bounded),
        cmocka_unit_test(test_open_loop),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
