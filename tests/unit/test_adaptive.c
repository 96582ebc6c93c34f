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
#define DEG (PI / 180.0)

typedef struct rig {
    aeroserv_airfoil *af;
    aeroserv_mesh *m;
    aeroserv_flow *f;
    aeroserv_structure *s;
    aeroserv_deformer *d;
    aeroserv_coupled *c;
    double wa, dt;
} rig;

/* The Fig. 12 section (2 DOF, flap driven) at M 0.85, U 3, on a coarse mesh; dual time
 * with steps_per_sample steps per default sampling time 0.4 pi / omega_alpha. */
static void rig_make(rig *r, int steady, int n_dof, int steps_per_sample)
{
    memset(r, 0, sizeof *r);
    aeroserv_airfoil_params ap;
    aeroserv_airfoil_params_init(&ap);
    ap.name = "NACA64A006";
    assert_int_equal(aeroserv_airfoil_create(&ap, &r->af), AEROSERV_OK);
    aeroserv_mesh_gen_params gp;
    aeroserv_mesh_gen_params_init(&gp);
    gp.airfoil = r->af;
    gp.n_surface = 48;
    gp.n_layers = 12;
    gp.first_height = 0.02;
    assert_int_equal(aeroserv_mesh_create_generated(&gp, &r->m), AEROSERV_OK);
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = r->m;
    fp.mach = 0.85;
    fp.moment_x = 0.4;
    fp.hinge_x = 0.75;
    assert_int_equal(aeroserv_flow_create(&fp, &r->f), AEROSERV_OK);
    if (steady) {
        aeroserv_flow_steady_opts so;
        aeroserv_flow_steady_opts_init(&so);
        so.orders = 6;
        aeroserv_status st = aeroserv_flow_solve_steady(r->f, &so, NULL);
        assert_true(st == AEROSERV_OK || st == AEROSERV_ERR_NOT_CONVERGED);
    }
    aeroserv_structure_params sp;
    aeroserv_structure_params_init(&sp);
    sp.n_dof = n_dof;
    sp.a = -0.2;
    sp.x_alpha = 0.2;
    sp.r_alpha2 = 0.3025;
    sp.omega_h_ratio = 0.3;
    sp.mu = 50;
    sp.mach = 0.85;
    sp.u_reduced = 3.0;
    assert_int_equal(aeroserv_structure_create(&sp, &r->s), AEROSERV_OK);
    aeroserv_deformer_params dp;
    aeroserv_deformer_params_init(&dp);
    dp.mesh = r->m;
    dp.pivot_x = 0.4;
    dp.hinge_x = 0.75;
    assert_int_equal(aeroserv_deformer_create(&dp, &r->d), AEROSERV_OK);
    r->wa = aeroserv_structure_get_omega_alpha(r->s);
    r->dt = 0.4 * PI / r->wa / steps_per_sample;
    aeroserv_coupled_params cp;
    aeroserv_coupled_params_init(&cp);
    cp.flow = r->f;
    cp.structure = r->s;
    cp.deformer = r->d;
    cp.scheme = AEROSERV_COUPLED_DUAL;
    cp.dt = r->dt;
    cp.pivot_x = 0.4;
    cp.hinge_x = 0.75;
    cp.dual_max_inner = 40;
    cp.dual_orders = 2.5;
    assert_int_equal(aeroserv_coupled_create(&cp, &r->c), AEROSERV_OK);
}

static void rig_free(rig *r)
{
    aeroserv_coupled_destroy(r->c);
    aeroserv_deformer_destroy(r->d);
    aeroserv_structure_destroy(r->s);
    aeroserv_flow_destroy(r->f);
    aeroserv_mesh_destroy(r->m);
    aeroserv_airfoil_destroy(r->af);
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
