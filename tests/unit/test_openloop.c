/* The open-loop run of the library (include/aeroserv/openloop.h): the time step from the
 * pitch period, the history, the classification, the refusals, and a checkpoint that
 * continues the run bit for bit. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include <cmocka.h>

#include "aeroserv/aeroserv.h"

#define PI 3.14159265358979323846
#include "coupled_rig.h"

/* The Fig. 12 section at reduced velocity u on a 48 x 12 mesh, steady start, the rig's own
 * coupling removed. */
static void make_at_inner(rig *r, double u, int inner_0_2)
{
    rig_spec p;
    rig_spec_fig12(&p, 4);
    p.steady_orders = 5;
    p.steady_max_iter = 3000;
    p.sp.a = -0.2; /* elastic axis 0.4 c: the rig's deformer pivot */
    p.sp.u_reduced = u;
    p.inner_0_2 = inner_0_2;
    rig_make_spec(r, &p);
    aeroserv_coupled_destroy(r->c);
    r->c = NULL;
}

static void make_at(rig *r, double u) { make_at_inner(r, u, 0); }

static void make(rig *r) { make_at(r, 3.0); }

static void params(const rig *r, aeroserv_openloop_params *p, char *err, size_t n)
{
    aeroserv_openloop_params_init(p);
    p->flow = r->f;
    p->structure = r->s;
    p->deformer = r->d;
    p->steps_per_period = 16;
    p->periods = 2;
    p->dual_max_inner = 20;
    p->qdot0[0] = -0.04 * aeroserv_structure_get_omega_alpha(r->s); /* the paper's dh/dt = -0.02 c omega_alpha */
    p->error_text = err;
    p->error_text_size = n;
}

static void test_run(void **state)
{
    (void)state;
    rig r;
    make(&r);
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_openloop_params p;
    params(&r, &p, err, sizeof err);
    aeroserv_openloop *ol = NULL;
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_OK);
    const double wa = aeroserv_structure_get_omega_alpha(r.s);
    assert_int_equal(aeroserv_openloop_get_steps_per_period(ol), 16);
    assert_int_equal(aeroserv_openloop_get_total_steps(ol), 32);
    assert_int_equal(aeroserv_openloop_get_step_count(ol), 0);
    assert_true(fabs(aeroserv_openloop_get_dt(ol) - 2 * PI / wa / 16) < 1e-15);
    aeroserv_openloop_row row;
    assert_int_equal(aeroserv_openloop_get_row(ol, 0, &row), AEROSERV_OK);
    assert_true(row.t == 0 && row.h == 0 && row.alpha == 0);
    assert_int_equal(aeroserv_openloop_get_row(ol, 1, &row), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_openloop_run(ol, NULL, NULL), AEROSERV_OK);
    assert_int_equal(aeroserv_openloop_get_step_count(ol), 32);
    assert_int_equal(aeroserv_openloop_step(ol), AEROSERV_ERR_STATE);
    assert_string_equal(aeroserv_openloop_last_error(ol), "openloop: the run is complete (32 steps)");
    /* the impulse (h positive down) moved the section up first */
    assert_int_equal(aeroserv_openloop_get_row(ol, 2, &row), AEROSERV_OK);
    assert_true(row.h < -1e-4);
    aeroserv_openloop_result res;
    res.struct_size = sizeof res;
    assert_int_equal(aeroserv_openloop_get_result(ol, &res), AEROSERV_OK);
    assert_int_equal(res.steps, 32);
    assert_true(res.inner_total >= 32 && res.unconverged <= 32);
    assert_int_equal(res.unconverged, aeroserv_coupled_get_unconverged(aeroserv_openloop_get_coupled(ol)));
    /* the per-step records add up to the run's counts; step 0 has none */
    long inner_sum = 0, capped = 0;
    for (long k = 0; k <= 32; k++) {
        aeroserv_step_convergence c = {.struct_size = sizeof c};
        assert_int_equal(aeroserv_openloop_get_step_convergence(ol, k, &c), AEROSERV_OK);
        assert_int_equal(c.known, k > 0);
        inner_sum += c.inner;
        capped += c.at_cap;
        if (k > 0) assert_true(isfinite(c.orders) && c.halved >= 0);
    }
    assert_int_equal(inner_sum, res.inner_total);
    assert_int_equal(capped, res.unconverged);
    {
        aeroserv_step_convergence c = {.struct_size = sizeof c};
        assert_int_equal(aeroserv_openloop_get_step_convergence(ol, 33, &c), AEROSERV_ERR_OUT_OF_RANGE);
    }
    print_message("open loop, 2 periods of 16 steps: %s, zeta %.4f, omega/omega_alpha %.4f, %ld inner iterations, "
                  "%ld of 32 steps unconverged\n",
                  res.classified ? "classified" : "not classified", res.dominant.zeta, res.dominant.omega,
                  res.inner_total, res.unconverged);
    res.struct_size = 8;
    assert_int_equal(aeroserv_openloop_get_result(ol, &res), AEROSERV_ERR_INVALID_ARG);
    aeroserv_openloop_destroy(ol);
    rig_free(&r);
}

/* a callback that stops after step 5: the run continues where it stopped */
static int stop_at_5(void *user, const aeroserv_openloop *run, long step)
{
    (void)run;
    *(long *)user = step;
    return step == 5;
}

static void test_checkpoint(void **state)
{
    (void)state;
    char dir[] = "/tmp/aeroserv_test_openloop_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[128];
    snprintf(path, sizeof path, "%s/run.checkpoint", dir);
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    /* the reference: uninterrupted, checkpoint at step 12 */
    rig a;
    make(&a);
    aeroserv_openloop_params p;
    params(&a, &p, err, sizeof err);
    aeroserv_openloop *ol = NULL;
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_OK);
    long seen = 0;
    assert_int_equal(aeroserv_openloop_run(ol, stop_at_5, &seen), AEROSERV_OK);
    assert_int_equal(seen, 5);
    assert_int_equal(aeroserv_openloop_get_step_count(ol), 5);
    for (int s = 6; s <= 12; s++) assert_int_equal(aeroserv_openloop_step(ol), AEROSERV_OK);
    assert_int_equal(aeroserv_openloop_checkpoint_write(ol, path), AEROSERV_OK);
    assert_int_equal(aeroserv_openloop_run(ol, NULL, NULL), AEROSERV_OK);
    aeroserv_openloop_row ref[33];
    for (int s = 0; s <= 32; s++) assert_int_equal(aeroserv_openloop_get_row(ol, s, &ref[s]), AEROSERV_OK);
    aeroserv_openloop_result ra;
    ra.struct_size = sizeof ra;
    aeroserv_openloop_get_result(ol, &ra);
    aeroserv_openloop_destroy(ol);
    rig_free(&a);

    /* a fresh run of the same set-up continued from the checkpoint */
    rig b;
    make(&b);
    params(&b, &p, err, sizeof err);
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_OK);
    assert_int_equal(aeroserv_openloop_checkpoint_read(ol, path), AEROSERV_OK);
    assert_int_equal(aeroserv_openloop_get_step_count(ol), 12);
    assert_int_equal(aeroserv_openloop_run(ol, NULL, NULL), AEROSERV_OK);
    for (int s = 0; s <= 32; s++) {
        aeroserv_openloop_row w;
        assert_int_equal(aeroserv_openloop_get_row(ol, s, &w), AEROSERV_OK);
        assert_memory_equal(&w, &ref[s], sizeof w);
    }
    aeroserv_openloop_result rb;
    rb.struct_size = sizeof rb;
    aeroserv_openloop_get_result(ol, &rb);
    for (int s = 1; s <= 32; s++) {
        aeroserv_step_convergence c = {.struct_size = sizeof c};
        assert_int_equal(aeroserv_openloop_get_step_convergence(ol, s, &c), AEROSERV_OK);
        assert_int_equal(c.known, s > 12); /* a checkpoint does not keep them */
    }
    assert_int_equal(ra.inner_total, rb.inner_total);
    assert_int_equal(ra.unconverged, rb.unconverged);
    print_message("open loop restarted at step 12 of 32: every history row identical bit for bit\n");
    aeroserv_openloop_destroy(ol);

    /* refused: another time step (the coupled checkpoint's dt), a shorter run */
    params(&b, &p, err, sizeof err);
    p.steps_per_period = 20;
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_OK);
    assert_int_not_equal(aeroserv_openloop_checkpoint_read(ol, path), AEROSERV_OK);
    assert_int_equal(aeroserv_openloop_get_step_count(ol), 0);
    aeroserv_openloop_destroy(ol);
    params(&b, &p, err, sizeof err);
    p.periods = 0.5; /* 8 steps: the checkpoint's 12 do not fit */
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_OK);
    assert_int_equal(aeroserv_openloop_checkpoint_read(ol, path), AEROSERV_ERR_SIZE_MISMATCH);
    assert_non_null(strstr(aeroserv_openloop_last_error(ol), "this run has 8 steps (a longer run)"));
    aeroserv_openloop_destroy(ol);
    rig_free(&b);
    assert_int_equal(unlink(path), 0);
    assert_int_equal(rmdir(dir), 0);
}

static void test_refusals(void **state)
{
    (void)state;
    rig r;
    make(&r);
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_openloop_params p;
    aeroserv_openloop *ol = NULL;
    params(&r, &p, err, sizeof err);
    p.flow = NULL;
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(err, "openloop: flow, structure and deformer are all required");
    params(&r, &p, err, sizeof err);
    p.periods = 0;
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "openloop: periods = 0, steps_per_period = 16: out of range (periods > 0, steps >= 0)");
    params(&r, &p, err, sizeof err);
    p.q0[1] = NAN;
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "openloop: initial state component 1 not finite");
    /* the explicit scheme at 16 steps per period: far above the stable step, refused */
    params(&r, &p, err, sizeof err);
    p.scheme = AEROSERV_COUPLED_EXPLICIT;
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(err, "steps_per_period = 16: the time step "));
    assert_non_null(strstr(err, "exceeds the explicit stability limit"));
    assert_null(ol);
    /* automatic explicit step: accepted, at the stable step */
    p.steps_per_period = 0;
    p.periods = 0.01;
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_OK);
    assert_true(aeroserv_openloop_get_dt(ol) <= aeroserv_openloop_get_stable_dt(ol) * (1 + 1e-12));
    aeroserv_openloop_destroy(ol);
    rig_free(&r);
}

/* A run that breaks down. Far above the flutter speed (U 6 against about 2.6 on this mesh),
 * from ten times the paper's impulse, with the default inner iterations (Newton-Krylov with
 * the held JST switch, 4 orders, at most 30) about half of the steps of this violent motion
 * end at the cap (counted, printed), and whether the run completes its 20 periods or breaks
 * down in the last third is decided by round-off: with the dissipation summed apart from the
 * convective fluxes it completed (147 of 320 steps at the cap), with the two summed in one
 * pass over the edges it broke down after 201 steps (115 at the cap), with the start's
 * largest-residual test (docs/theory.md §7.4) it completes (122 at the cap). Either way the
 * verdict is unstable, which is what a flutter search needs of it. The inner scheme of 0.1-0.2 (20 LU-SGS sweeps to 2 orders, the switch of the
 * iterate) breaks down after 1.6 periods: the short record's classification is neutral, so
 * the fivefold growth of its peak decides, and the library's result counts it unstable, what
 * a flutter search needs from its unstable end. A pitch rate that breaks the run in its first
 * steps says nothing: unstable -1. */
static void breakdown_params(const rig *r, aeroserv_openloop_params *p, char *err, size_t n)
{
    params(r, p, err, n);
    p->dual_scheme = AEROSERV_STEADY_LUSGS;
    p->dual_orders = 2;
    p->dual_start = AEROSERV_DUAL_START_PREVIOUS; /* 0.2 started the inner iterations from w^n */
    /* 0.2 kept a step at the cap; its 20 sweeps reach about one of the two orders at any
     * step size, so that halving would only multiply the unconverged steps (docs/theory.md
     * §7.7) */
    p->dual_halvings = 0;
}

static void test_breakdown(void **state)
{
    (void)state;
    rig r;
    make_at(&r, 6.0);
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_openloop_params p;
    params(&r, &p, err, sizeof err);
    aeroserv_openloop_params dflt;
    aeroserv_openloop_params_init(&dflt);
    p.dual_max_inner = dflt.dual_max_inner;
    p.periods = 20;
    p.qdot0[0] *= 10;
    aeroserv_openloop *ol = NULL;
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_OK);
    aeroserv_status st = aeroserv_openloop_run(ol, NULL, NULL);
    aeroserv_openloop_result res;
    res.struct_size = sizeof res;
    assert_int_equal(aeroserv_openloop_get_result(ol, &res), AEROSERV_OK);
    print_message("U 6, defaults: %s after %ld of %ld steps; verdict %d, zeta %.4f, unstable %d, %ld of %ld steps at the cap\n",
                  aeroserv_strerror(st), res.steps, aeroserv_openloop_get_total_steps(ol), (int)res.verdict,
                  res.verdict_zeta, res.unstable, res.unconverged, res.steps);
    if (st != AEROSERV_OK) { /* a late breakdown of a growing record */
        assert_int_equal(st, AEROSERV_ERR_NONPHYSICAL);
        assert_int_equal(res.breakdown, 1);
        assert_int_equal(res.breakdown_growing, 1);
        assert_true(res.steps > aeroserv_openloop_get_total_steps(ol) / 2);
    } else {
        assert_int_equal(res.breakdown, 0);
    }
    assert_int_equal(res.unstable, 1);
    aeroserv_openloop_destroy(ol);
    rig_free(&r);

    make_at_inner(&r, 6.0, 1);
    breakdown_params(&r, &p, err, sizeof err);
    p.periods = 20;
    p.qdot0[0] *= 10;
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_OK);
    st = aeroserv_openloop_run(ol, NULL, NULL);
    assert_int_equal(aeroserv_openloop_get_result(ol, &res), AEROSERV_OK);
    print_message("U 6, inner scheme of 0.1-0.2: %s after %ld of %ld steps (%s); verdict %d, zeta %.4f, omega/omega_alpha %.4f; "
                  "breakdown %d, growing %d, unstable %d\n",
                  aeroserv_strerror(st), res.steps, aeroserv_openloop_get_total_steps(ol), aeroserv_openloop_last_error(ol),
                  (int)res.verdict, res.verdict_zeta, res.verdict_omega, res.breakdown, res.breakdown_growing,
                  res.unstable);
    assert_int_not_equal(st, AEROSERV_OK);
    assert_true(res.steps > 16 && res.steps < aeroserv_openloop_get_total_steps(ol));
    assert_int_equal(res.breakdown, 1);
    assert_int_equal(res.breakdown_growing, 1);
    assert_int_equal(res.unstable, 1);
    aeroserv_openloop_destroy(ol);
    /* folded in the first step: no record to judge */
    breakdown_params(&r, &p, err, sizeof err);
    aeroserv_flow_reset(r.f);
    aeroserv_deformer_reset(r.d);
    p.qdot0[1] = 20 * aeroserv_structure_get_omega_alpha(r.s);
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_OK);
    assert_int_not_equal(aeroserv_openloop_run(ol, NULL, NULL), AEROSERV_OK);
    assert_int_equal(aeroserv_openloop_get_result(ol, &res), AEROSERV_OK);
    assert_true(res.steps < 8);
    assert_int_equal(res.breakdown, 1);
    assert_int_equal(res.breakdown_growing, 0);
    assert_int_equal(res.unstable, -1);
    aeroserv_openloop_destroy(ol);
    /* a run that completes: no breakdown */
    breakdown_params(&r, &p, err, sizeof err);
    aeroserv_flow_reset(r.f);
    aeroserv_deformer_reset(r.d);
    p.periods = 0.5;
    assert_int_equal(aeroserv_openloop_create(&p, &ol), AEROSERV_OK);
    assert_int_equal(aeroserv_openloop_run(ol, NULL, NULL), AEROSERV_OK);
    assert_int_equal(aeroserv_openloop_get_result(ol, &res), AEROSERV_OK);
    assert_int_equal(res.breakdown, 0);
    assert_int_equal(res.breakdown_growing, 0);
    assert_true(res.unstable == 0 || res.unstable == 1);
    aeroserv_openloop_destroy(ol);
    rig_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_run),
        cmocka_unit_test(test_checkpoint),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_breakdown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
