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
    assert_memory_equal(wa_, wb_, sizeof wa_);
    assert_int_equal(rb_res.inner_total, ra_res.inner_total);
    assert_int_equal(rb_res.unconverged, ra_res.unconverged);
    assert_memory_equal(&rb_res.envelope, &ra_res.envelope, sizeof ra_res.envelope);
    aeroserv_closedloop_destroy(b);
    rig_free(&rb);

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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_step_choice_and_refusals),
        cmocka_unit_test(test_restart),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
