/* Integration test: the sampled-data loop does not change with the flow solver's time step
 * (docs/closed-loop.md §2). The whole adaptive loop (sensor, antialiasing filter, U-D
 * estimator, LQ controller, actuator) runs on a coarse mesh around the Fig. 12 section at
 * 8, 16 and 32 dual-time steps per sampling time T_e, for both filter models. Over the
 * 24 learning samples (identical flap commands by construction) the filtered sensor may
 * differ between the runs no more than the raw sensor does, each as a fraction of its
 * peak, plus 1 % of it; the first ten commands after the controller engages converge
 * as the step shrinks (16 against 32 steps differ at most half as much as 8 against 32).
 * Before issue 11 the filter ran at the flow step and its output at 8 and 16 steps per
 * sample differed by 8 times as much as the raw sensor. */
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

#include "../unit/coupled_rig.h"

#define PI 3.14159265358979323846

enum { LEARN = 24, AFTER = 10, NS = LEARN + AFTER, NRUN = 3 };

typedef struct run {
    double y[NS], yf[NS], u[NS];
    int phase[NS];
} run;

/* The Fig. 12 section (NACA 64A006, M 0.85, U 3, mu 50, 2 DOF, flap driven) on a 48 x 12
 * mesh, from the steady flow at rest, inner iterations converged well below the
 * differences measured (4 orders, at most 200). */
static void closed_loop(int steps_per_sample, aeroserv_adaptive_filter_model model, run *out)
{
    rig_spec p;
    rig_spec_fig12(&p, steps_per_sample);
    p.steady_orders = 6;
    p.dual_max_inner = 200;
    p.dual_orders = 4;
    rig r;
    rig_make_spec(&r, &p);
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_adaptive_params ap;
    aeroserv_adaptive_params_init(&ap);
    ap.coupled = r.c;
    ap.structure = r.s;
    ap.dt = r.dt;
    ap.filter_model = model;
    ap.max_samples = NS;
    ap.error_text = err;
    ap.error_text_size = sizeof err;
    aeroserv_adaptive *a = NULL;
    aeroserv_status st = aeroserv_adaptive_create(&ap, &a);
    if (st != AEROSERV_OK) print_error("%s\n", err);
    assert_int_equal(st, AEROSERV_OK);
    assert_int_equal(aeroserv_adaptive_get_steps_per_sample(a), steps_per_sample);
    const double tf = aeroserv_adaptive_get_filter_interval(a), te = aeroserv_adaptive_get_sampling_time(a);
    if (model == AEROSERV_ADAPTIVE_FILTER_DIGITAL)
        assert_true(fabs(tf - te / 8.0) <= 1e-12 * te);  /* its own rate, not the flow step's */
    else
        assert_true(fabs(tf - r.dt) <= 1e-15);
    for (long i = 0; i < (long)(NS - 1) * steps_per_sample + 1; i++) {
        st = aeroserv_adaptive_step(a);
        if (st != AEROSERV_OK) print_error("%s\n", aeroserv_adaptive_last_error(a));
        assert_int_equal(st, AEROSERV_OK);
    }
    assert_int_equal(aeroserv_adaptive_get_sample_count(a), NS);
    for (int k = 0; k < NS; k++) {
        aeroserv_adaptive_sample s;
        assert_int_equal(aeroserv_adaptive_get_sample(a, k, &s), AEROSERV_OK);
        out->y[k] = s.y;
        out->yf[k] = s.y_filtered;
        out->u[k] = s.command;
        out->phase[k] = s.phase;
    }
    aeroserv_adaptive_destroy(a);
    rig_free(&r);
}

/* max_k |a_k - b_k| over [k0, k1) as a fraction of max |b_k| there */
static double rel_diff(const double *a, const double *b, int k0, int k1)
{
    double d = 0, m = 0;
    for (int k = k0; k < k1; k++) d = fmax(d, fabs(a[k] - b[k])), m = fmax(m, fabs(b[k]));
    return m > 0 ? d / m : d;
}

static void check_model(aeroserv_adaptive_filter_model model, const char *name)
{
    static run runs[NRUN];
    const int nps[NRUN] = {8, 16, 32};
    for (int i = 0; i < NRUN; i++) closed_loop(nps[i], model, &runs[i]);
    const run *fine = &runs[NRUN - 1];
    for (int k = 0; k < LEARN; k++) /* the same excitation in every run */
        for (int i = 0; i < NRUN - 1; i++) assert_true(runs[i].u[k] == fine->u[k]);
    double dy[NRUN][NRUN], dyf[NRUN][NRUN], du[NRUN][NRUN];
    for (int i = 0; i < NRUN; i++)
        for (int j = i + 1; j < NRUN; j++) {
            dy[i][j] = rel_diff(runs[i].y, runs[j].y, 0, LEARN);
            dyf[i][j] = rel_diff(runs[i].yf, runs[j].yf, 0, LEARN);
            du[i][j] = rel_diff(runs[i].u, runs[j].u, LEARN, NS);
            print_message("%s filter, %2d against %2d steps per T_e: learning period raw sensor %.4f, filtered %.4f "
                          "of its peak; first %d commands after engagement %.4f of their peak\n",
                          name, nps[i], nps[j], dy[i][j], dyf[i][j], AFTER, du[i][j]);
        }
    for (int i = 0; i < NRUN; i++) {
        assert_int_equal(runs[i].phase[LEARN], AEROSERV_ADAPTIVE_ENGAGED);
        for (int j = i + 1; j < NRUN; j++) assert_true(dyf[i][j] <= dy[i][j] + 0.01);
    }
    /* The commands come from a model estimated from 24 samples of 8 coefficients, which
     * amplifies the raw sensor's differences (about 3 times here, for both filters): they
     * converge with the flow step rather than stay within the raw sensor's difference. */
    assert_true(du[1][2] <= 0.5 * du[0][2]);
}

static void test_digital_filter_loop(void **state)
{
    (void)state;
    check_model(AEROSERV_ADAPTIVE_FILTER_DIGITAL, "digital");
}

static void test_analog_filter_loop(void **state)
{
    (void)state;
    check_model(AEROSERV_ADAPTIVE_FILTER_ANALOG, "analog");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_digital_filter_loop),
        cmocka_unit_test(test_analog_filter_loop),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
