/* Unit tests of the closed-loop run (lib/control/closedloop.c): the flow step it chooses,
 * its refusals, the counts it keeps, and a restart from its checkpoint, bit for bit. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "aeroserv/aeroserv.h"
#include "coupled_rig.h"

#define PI 3.14159265358979323846

/* The Fig. 12 section on the 48 x 12 mesh, flow at the freestream (rig.c unused). */
static void rig_of(rig *r)
{
    rig_spec p;
    rig_spec_fig12(&p, 4);
    p.dual_max_inner = 20;
    p.dual_orders = 2;
    rig_make_spec(r, &p);
}

static void params_of(aeroserv_closedloop_params *p, const rig *r, const aeroserv_adaptive_params *ap, char *err,
                      size_t size)
{
    aeroserv_closedloop_params_init(p);
    p->flow = r->f;
    p->structure = r->s;
    p->deformer = r->d;
    p->adaptive = ap;
    p->steps_per_sample = 4;
    p->dual_max_inner = 20;
    p->dual_orders = 2;
    p->error_text = err;
    p->error_text_size = size;
}

static void adaptive_of(aeroserv_adaptive_params *ap)
{
    aeroserv_adaptive_params_init(ap);
    ap->learning_samples = 8;
    ap->disturbance_sample = 12;
    ap->max_samples = 16;
}

static void test_step_choice_and_refusals(void **state)
{
    (void)state;
    rig r;
    rig_of(&r);
    aeroserv_adaptive_params ap;
    adaptive_of(&ap);
    aeroserv_closedloop_params p;
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    params_of(&p, &r, &ap, err, sizeof err);
    aeroserv_closedloop *cl = NULL;
    /* dual time, 0 steps per sample: 8 */
    p.steps_per_sample = 0;
    assert_int_equal(aeroserv_closedloop_create(&p, &cl), AEROSERV_OK);
    const double te = 0.4 * PI / r.wa;
    assert_int_equal(aeroserv_closedloop_get_steps_per_sample(cl), 8);
    assert_true(fabs(aeroserv_closedloop_get_dt(cl) - te / 8) <= 1e-15 * te);
    aeroserv_closedloop_result res = {.struct_size = sizeof res};
    assert_int_equal(aeroserv_closedloop_get_result(cl, &res), AEROSERV_OK);
    assert_int_equal(res.total_steps, 16 * 8);
    assert_int_equal(res.steps, 0);
    assert_int_equal(res.restart_step, -1);
    aeroserv_closedloop_destroy(cl);
    cl = NULL;
    long n = 0; /* the rule on its own, as the program uses it */
    assert_int_equal(aeroserv_closedloop_choose_steps(AEROSERV_COUPLED_DUAL, 0, te, 0.0, &n), AEROSERV_OK);
    assert_int_equal(n, 8);
    assert_int_equal(aeroserv_closedloop_choose_steps(AEROSERV_COUPLED_EXPLICIT, 0, te, te / 10.5, &n), AEROSERV_OK);
    assert_int_equal(n, 11);
    assert_int_equal(aeroserv_closedloop_choose_steps(AEROSERV_COUPLED_DUAL, -1, te, 0.0, &n), AEROSERV_ERR_INVALID_ARG);
    /* explicit: 0 steps per sample is the fewest within the stable step; 4 is refused */
    p.scheme = AEROSERV_COUPLED_EXPLICIT;
    assert_int_equal(aeroserv_closedloop_create(&p, &cl), AEROSERV_OK);
    const double dts = aeroserv_closedloop_get_stable_dt(cl);
    assert_true(aeroserv_closedloop_get_dt(cl) <= dts * (1 + 1e-9));
    assert_int_equal(aeroserv_closedloop_get_steps_per_sample(cl), (long)ceil(te / dts));
    aeroserv_closedloop_destroy(cl);
    cl = NULL;
    const char *field = NULL;
    p.error_field = &field;
    p.steps_per_sample = 4;
    assert_int_equal(aeroserv_closedloop_create(&p, &cl), AEROSERV_ERR_OUT_OF_RANGE);
    assert_null(cl);
    assert_string_equal(field, "steps_per_sample");
    assert_non_null(strstr(err, "exceeds the explicit stability limit"));
    /* the loop's refusal names the loop's member */
    p.scheme = AEROSERV_COUPLED_DUAL;
    ap.r_u = -1;
    assert_int_equal(aeroserv_closedloop_create(&p, &cl), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(field, "r_u");
    ap.r_u = 0.01;
    p.adaptive = NULL;
    assert_int_equal(aeroserv_closedloop_create(&p, &cl), AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(err, "closedloop: flow, structure, deformer and adaptive are all required");
    rig_free(&r);
}

static aeroserv_adaptive_step_record wa_[64], wb_[64];

/* The uninterrupted run against one continued from its checkpoint at step 30 in a fresh
 * system: the same records and counts; a loop checkpoint without the run's counts refused. */
static void test_restart(void **state)
{
    (void)state;
    char path[] = "/tmp/aeroserv_test_closedloop_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    aeroserv_adaptive_params ap;
    adaptive_of(&ap);
    char err[AEROSERV_ERROR_TEXT_MAX] = "";

    rig ra;
    rig_of(&ra);
    aeroserv_closedloop_params p;
    params_of(&p, &ra, &ap, err, sizeof err);
    p.checkpoint_path = path;
    p.checkpoint_every = 30;
    aeroserv_closedloop *a = NULL;
    assert_int_equal(aeroserv_closedloop_create(&p, &a), AEROSERV_OK);
    /* stop after 30 steps (the checkpoint is written then), look, go on */
    for (int i = 0; i < 30; i++) assert_int_equal(aeroserv_closedloop_step(a), AEROSERV_OK);
    char mid[sizeof path + 4];
    snprintf(mid, sizeof mid, "%s.mid", path);
    assert_int_equal(rename(path, mid), 0);
    assert_int_equal(aeroserv_closedloop_run(a, NULL, NULL), AEROSERV_OK);
    assert_int_equal(aeroserv_closedloop_step(a), AEROSERV_ERR_STATE); /* complete */
    aeroserv_closedloop_result ra_res = {.struct_size = sizeof ra_res};
    assert_int_equal(aeroserv_closedloop_get_result(a, &ra_res), AEROSERV_OK);
    assert_int_equal(ra_res.steps, 64);
    assert_int_equal(ra_res.samples, 16);
    assert_true(ra_res.inner_total > 0 && ra_res.inner_total <= 20 * 64);
    assert_true(ra_res.unconverged >= 0 && ra_res.unconverged <= 64);
    const aeroserv_adaptive *ada = aeroserv_closedloop_get_adaptive(a);
    for (long i = 0; i < 64; i++) assert_int_equal(aeroserv_adaptive_get_step_record(ada, i, &wa_[i]), AEROSERV_OK);
    /* the per-step convergence records add up to the run's counts */
    long inner_sum = 0, capped = 0, halved = 0;
    for (long i = 0; i < 64; i++) {
        aeroserv_step_convergence c = {.struct_size = sizeof c};
        assert_int_equal(aeroserv_adaptive_get_step_convergence(ada, i, &c), AEROSERV_OK);
        assert_int_equal(c.known, 1);
        inner_sum += c.inner;
        capped += c.at_cap;
        halved += c.halved;
    }
    assert_int_equal(inner_sum, ra_res.inner_total);
    assert_int_equal(capped, ra_res.unconverged);
    assert_int_equal(halved, ra_res.halved);

    rig rb;
    rig_of(&rb);
    params_of(&p, &rb, &ap, err, sizeof err);
    aeroserv_closedloop *b = NULL;
    assert_int_equal(aeroserv_closedloop_create(&p, &b), AEROSERV_OK);
    assert_int_equal(aeroserv_closedloop_checkpoint_read(b, mid), AEROSERV_OK);
    aeroserv_closedloop_result rb_res = {.struct_size = sizeof rb_res};
    assert_int_equal(aeroserv_closedloop_get_result(b, &rb_res), AEROSERV_OK);
    assert_int_equal(rb_res.restart_step, 30);
    assert_int_equal(aeroserv_closedloop_checkpoint_read(b, mid), AEROSERV_ERR_STATE); /* stepped already */
    assert_int_equal(aeroserv_closedloop_run(b, NULL, NULL), AEROSERV_OK);
    assert_int_equal(aeroserv_closedloop_get_result(b, &rb_res), AEROSERV_OK);
    const aeroserv_adaptive *adb = aeroserv_closedloop_get_adaptive(b);
    for (long i = 0; i < 64; i++) assert_int_equal(aeroserv_adaptive_get_step_record(adb, i, &wb_[i]), AEROSERV_OK);
    for (long i = 0; i < 64; i++) {
        aeroserv_step_convergence c = {.struct_size = sizeof c};
        assert_int_equal(aeroserv_adaptive_get_step_convergence(adb, i, &c), AEROSERV_OK);
        assert_int_equal(c.known, i >= 30); /* the restored steps' records are not in the checkpoint */
    }
    {
        aeroserv_step_convergence c = {.struct_size = sizeof c};
        assert_int_equal(aeroserv_adaptive_get_step_convergence(adb, 64, &c), AEROSERV_ERR_OUT_OF_RANGE);
    }
    assert_memory_equal(wa_, wb_, sizeof wa_);
    assert_int_equal(rb_res.inner_total, ra_res.inner_total);
    assert_int_equal(rb_res.unconverged, ra_res.unconverged);
    assert_memory_equal(&rb_res.envelope, &ra_res.envelope, sizeof ra_res.envelope);
    aeroserv_closedloop_destroy(b);
    rig_free(&rb);

    /* the envelope per pitch period: ceil(t_end / P) periods, each the max |alpha| of its records */
    const double P = 2 * PI / ra.wa;
    long np = -1;
    assert_int_equal(aeroserv_adaptive_get_period_envelope(ada, NULL, 0, &np), AEROSERV_OK);
    assert_int_equal(np, (long)ceil(wa_[63].t / P - 1e-9));
    assert_true(np >= 2);
    double per[64], want[64] = {0};
    long np2 = 0;
    assert_int_equal(aeroserv_adaptive_get_period_envelope(ada, per, 64, &np2), AEROSERV_OK);
    assert_int_equal(np2, np);
    for (long i = 0; i < 64; i++) {
        long k = (long)ceil(wa_[i].t / P - 1e-9) - 1;
        if (fabs(wa_[i].alpha) > want[k < 0 ? 0 : k]) want[k < 0 ? 0 : k] = fabs(wa_[i].alpha);
    }
    for (long k = 0; k < np; k++) assert_true(per[k] == want[k]);
    assert_true(per[np - 1] <= ra_res.envelope.last || per[np - 1] == 0); /* the last period lies within the last P */
    assert_int_equal(aeroserv_adaptive_get_period_envelope(ada, NULL, 3, &np2), AEROSERV_ERR_INVALID_ARG);
    /* the run as an ensemble member: its seed, counts and periods */
    aeroserv_closedloop_ensemble *ens = NULL;
    assert_int_equal(aeroserv_closedloop_ensemble_create(&ens), AEROSERV_OK);
    assert_int_equal(aeroserv_closedloop_ensemble_add_run(ens, a, 0, 1.5), AEROSERV_OK);
    aeroserv_closedloop_member m = {.struct_size = sizeof m};
    assert_int_equal(aeroserv_closedloop_ensemble_get_member(ens, 0, &m), AEROSERV_OK);
    assert_int_equal(m.seed, (long)ap.seed);
    assert_int_equal(m.steps, 64);
    assert_int_equal(m.inner_total, ra_res.inner_total);
    assert_int_equal(m.n_periods, np);
    assert_memory_equal(m.period_max, per, (size_t)np * sizeof *per);
    assert_memory_equal(&m.envelope, &ra_res.envelope, sizeof m.envelope);
    assert_int_equal(aeroserv_closedloop_ensemble_add_run(ens, a, 0, 1.5), AEROSERV_ERR_INVALID_ARG); /* seed twice */
    assert_non_null(strstr(aeroserv_closedloop_ensemble_last_error(ens), "added twice"));
    assert_int_equal(aeroserv_closedloop_ensemble_get_member_count(ens), 1);
    aeroserv_closedloop_ensemble_destroy(ens);

    /* a loop checkpoint written without the run's counts (another program's blob) */
    assert_int_equal(aeroserv_adaptive_checkpoint_write(aeroserv_closedloop_get_adaptive(a), path, "a longer blob of "
                                                        "another program", 33),
                     AEROSERV_OK);
    rig rc;
    rig_of(&rc);
    params_of(&p, &rc, &ap, err, sizeof err);
    aeroserv_closedloop *c = NULL;
    assert_int_equal(aeroserv_closedloop_create(&p, &c), AEROSERV_OK);
    assert_int_equal(aeroserv_closedloop_checkpoint_read(c, path), AEROSERV_ERR_PARSE);
    assert_non_null(strstr(aeroserv_closedloop_last_error(c), "not of a closed-loop run"));
    assert_int_equal(aeroserv_adaptive_get_step_count(aeroserv_closedloop_get_adaptive(c)), 0); /* unchanged */
    aeroserv_closedloop_destroy(c);
    rig_free(&rc);
    aeroserv_closedloop_destroy(a);
    rig_free(&ra);
    remove(path);
    remove(mid);
}

/* Members of known figures, added out of order: the seeds' order, the verdicts, the sample
 * statistics (failed runs out of the figures, in the periods up to their failure). */
static aeroserv_closedloop_member synthetic(long seed, int verdict, double before, double first, double last,
                                            double t_half, const double *per, long n_per)
{
    aeroserv_closedloop_member m;
    memset(&m, 0, sizeof m);
    m.struct_size = sizeof m;
    m.seed = seed;
    m.envelope.struct_size = sizeof m.envelope;
    m.envelope.verdict = verdict;
    m.envelope.before = before;
    m.envelope.first_after = first;
    m.envelope.last = last;
    m.envelope.t_half = t_half;
    m.steps = 100;
    m.inner_total = 1000 + seed;
    m.unconverged = seed;
    m.wall_s = 0.5;
    m.period_max = per;
    m.n_periods = n_per;
    return m;
}

static void test_ensemble_statistics(void **state)
{
    (void)state;
    aeroserv_closedloop_ensemble *e = NULL;
    assert_int_equal(aeroserv_closedloop_ensemble_create(&e), AEROSERV_OK);
    const double p1[3] = {1, 2, 3}, p2[3] = {3, 4, 5}, p3[2] = {5, 9}, p4[4] = {2, 2, 2, 2};
    aeroserv_closedloop_member a = synthetic(12, AEROSERV_ADAPTIVE_SUPPRESSED, 1.0, 2.0, 0.5, 3.0, p1, 3);
    aeroserv_closedloop_member b = synthetic(10, AEROSERV_ADAPTIVE_NOT_SUPPRESSED, 3.0, 4.0, 4.0, -1, p2, 3);
    aeroserv_closedloop_member c = synthetic(11, AEROSERV_ADAPTIVE_SUPPRESSED, 2.0, 6.0, 1.0, 5.0, p3, 2);
    aeroserv_closedloop_member d = synthetic(13, AEROSERV_ADAPTIVE_NOT_SUPPRESSED, 99, 99, 99, 1.0, p4, 4);
    d.failed = 1;
    assert_int_equal(aeroserv_closedloop_ensemble_add(e, &a), AEROSERV_OK);
    assert_int_equal(aeroserv_closedloop_ensemble_add(e, &b), AEROSERV_OK);
    assert_int_equal(aeroserv_closedloop_ensemble_add(e, &c), AEROSERV_OK);
    assert_int_equal(aeroserv_closedloop_ensemble_add(e, &d), AEROSERV_OK);
    /* refusals leave it as it was */
    aeroserv_closedloop_member bad = synthetic(14, 0, NAN, 1, 1, -1, p1, 3);
    assert_int_equal(aeroserv_closedloop_ensemble_add(e, &bad), AEROSERV_ERR_INVALID_ARG);
    bad = synthetic(14, 0, 1, 1, 1, -1, NULL, 3);
    assert_int_equal(aeroserv_closedloop_ensemble_add(e, &bad), AEROSERV_ERR_INVALID_ARG);
    bad = synthetic(11, 0, 1, 1, 1, -1, p1, 3);
    assert_int_equal(aeroserv_closedloop_ensemble_add(e, &bad), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_closedloop_ensemble_get_member_count(e), 4);
    aeroserv_closedloop_member m = {.struct_size = sizeof m};
    for (long i = 0; i < 4; i++) {
        assert_int_equal(aeroserv_closedloop_ensemble_get_member(e, i, &m), AEROSERV_OK);
        assert_int_equal(m.seed, 10 + i);
    }
    assert_int_equal(aeroserv_closedloop_ensemble_get_member(e, 4, &m), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_closedloop_ensemble_get_member(e, 1, &m), AEROSERV_OK);
    assert_true(m.period_max != p3 && m.period_max[1] == 9); /* copied */

    aeroserv_closedloop_ensemble_summary s = {.struct_size = sizeof s};
    assert_int_equal(aeroserv_closedloop_ensemble_get_summary(e, &s), AEROSERV_OK);
    assert_int_equal(s.members, 4);
    assert_int_equal(s.suppressed, 2);
    assert_int_equal(s.not_suppressed, 1);
    assert_int_equal(s.undecided, 0);
    assert_int_equal(s.failed, 1);
    assert_int_equal(s.steps, 400);
    assert_int_equal(s.inner_total, 4046);
    assert_int_equal(s.unconverged, 46);
    assert_true(fabs(s.wall_s - 2.0) < 1e-15);
    /* before: 3, 2, 1 (seeds 10, 11, 12): mean 2, sd 1, std error 1/sqrt 3 */
    assert_int_equal(s.before.n, 3);
    assert_true(fabs(s.before.mean - 2.0) < 1e-15 && fabs(s.before.sd - 1.0) < 1e-15);
    assert_true(fabs(s.before.std_error - 1.0 / sqrt(3.0)) < 1e-15);
    assert_true(s.before.min == 1.0 && s.before.max == 3.0);
    /* last / first after: 1, 1/6, 1/4 */
    assert_true(fabs(s.last_over_first.mean - (1.0 + 1.0 / 6 + 0.25) / 3) < 1e-15);
    /* t_half over the two that halved (not the failed one): 3 and 5 */
    assert_int_equal(s.t_half.n, 2);
    assert_true(fabs(s.t_half.mean - 4.0) < 1e-15 && fabs(s.t_half.sd - sqrt(2.0)) < 1e-15);
    /* periods: the longest member's 4; period 1 over 4 members (2, 4, 9, 2): mean 4.25;
     * period 3 over the failed run only (its record up to the failure) */
    assert_int_equal(aeroserv_closedloop_ensemble_get_period_count(e), 4);
    aeroserv_closedloop_stat ps;
    assert_int_equal(aeroserv_closedloop_ensemble_get_period_stat(e, 1, &ps), AEROSERV_OK);
    assert_int_equal(ps.n, 4);
    assert_true(fabs(ps.mean - 4.25) < 1e-15 && ps.min == 2 && ps.max == 9);
    assert_int_equal(aeroserv_closedloop_ensemble_get_period_stat(e, 3, &ps), AEROSERV_OK);
    assert_int_equal(ps.n, 1);
    assert_true(ps.mean == 2 && ps.sd == 0 && ps.std_error == 0);
    assert_int_equal(aeroserv_closedloop_ensemble_get_period_stat(e, 4, &ps), AEROSERV_ERR_INVALID_ARG);
    aeroserv_closedloop_ensemble_destroy(e);

    /* empty: zeros */
    assert_int_equal(aeroserv_closedloop_ensemble_create(&e), AEROSERV_OK);
    assert_int_equal(aeroserv_closedloop_ensemble_get_summary(e, &s), AEROSERV_OK);
    assert_int_equal(s.members, 0);
    assert_int_equal(s.last.n, 0);
    assert_true(s.last.mean == 0 && s.last.sd == 0);
    assert_int_equal(aeroserv_closedloop_ensemble_get_period_count(e), 0);
    aeroserv_closedloop_ensemble_destroy(e);
    assert_int_equal(aeroserv_closedloop_ensemble_create(NULL), AEROSERV_ERR_INVALID_ARG);
    aeroserv_closedloop_ensemble_destroy(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_step_choice_and_refusals),
        cmocka_unit_test(test_restart),
        cmocka_unit_test(test_ensemble_statistics),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
