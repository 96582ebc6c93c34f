/* Unit tests of lib/coupling: rest stays at rest; the monolithic explicit scheme and dual
 * time stepping agree on a short impulse response; bad input. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "aeroserv/aeroserv.h"
#include "aeroserv/coupled.h"
#include "aeroserv/deform.h"

#define PI 3.14159265358979323846

typedef struct rig {
    aeroserv_airfoil *af;
    aeroserv_mesh *m;
    aeroserv_flow *f;
    aeroserv_structure *s;
    aeroserv_deformer *d;
    aeroserv_coupled *c;
    double wa;
} rig;

static void rig_make(rig *r, double mach, double u, int scheme, double dt_per_period)
{
    memset(r, 0, sizeof *r);
    aeroserv_airfoil_params ap;
    aeroserv_airfoil_params_init(&ap);
    ap.name = "NACA0012";
    assert_int_equal(aeroserv_airfoil_create(&ap, &r->af), AEROSERV_OK);
    aeroserv_mesh_gen_params gp;
    aeroserv_mesh_gen_params_init(&gp);
    gp.airfoil = r->af;
    gp.n_surface = 64;
    gp.n_layers = 16;
    gp.first_height = 0.008;
    assert_int_equal(aeroserv_mesh_create_generated(&gp, &r->m), AEROSERV_OK);
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = r->m;
    fp.mach = mach;
    fp.moment_x = 0.4;
    assert_int_equal(aeroserv_flow_create(&fp, &r->f), AEROSERV_OK);
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 9;
    assert_int_equal(aeroserv_flow_solve_steady(r->f, &so, NULL), AEROSERV_OK);
    aeroserv_structure_params sp;
    aeroserv_structure_params_init(&sp);
    sp.n_dof = 2;
    sp.mach = mach;
    sp.u_reduced = u;
    assert_int_equal(aeroserv_structure_create(&sp, &r->s), AEROSERV_OK);
    aeroserv_deformer_params dp;
    aeroserv_deformer_params_init(&dp);
    dp.mesh = r->m;
    dp.pivot_x = 0.4;
    assert_int_equal(aeroserv_deformer_create(&dp, &r->d), AEROSERV_OK);
    r->wa = aeroserv_structure_get_omega_alpha(r->s);
    double dt;
    if (dt_per_period > 0)
        dt = 2 * PI / r->wa / dt_per_period;
    else
        assert_int_equal(aeroserv_flow_get_stable_dt(r->f, &dt), AEROSERV_OK);
    aeroserv_coupled_params cp;
    aeroserv_coupled_params_init(&cp);
    cp.flow = r->f;
    cp.structure = r->s;
    cp.deformer = r->d;
    cp.scheme = scheme;
    cp.dt = dt;
    cp.pivot_x = 0.4;
    cp.dual_max_inner = 400;
    cp.dual_orders = 4;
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

static void test_rest_stays_at_rest(void **state)
{
    (void)state;
    for (int scheme = 0; scheme < 2; scheme++) {
        rig r;
        rig_make(&r, 0.5, 3.0, scheme, scheme ? 40 : 0);
        for (int k = 0; k < 30; k++) assert_int_equal(aeroserv_coupled_step(r.c), AEROSERV_OK);
        double q[2], qd[2];
        aeroserv_coupled_get_state(r.c, q, qd);
        print_message("scheme %d: after 30 steps q = (%.3g, %.3g), q' = (%.3g, %.3g)\n", scheme, q[0], q[1], qd[0],
                      qd[1]);
        assert_true(fabs(q[0]) < 1e-12 && fabs(q[1]) < 1e-12);
        rig_free(&r);
    }
}

/* plunge-velocity impulse -0.02 c omega_a (the paper's), a quarter of a pitch period */
static void impulse_response(int scheme, double steps_per_period, double *h, double *al, long *steps)
{
    rig r;
    rig_make(&r, 0.5, 3.0, scheme, steps_per_period);
    double dq[2] = {-0.02 * r.wa / 0.5, 0};
    assert_int_equal(aeroserv_coupled_add_velocity(r.c, dq), AEROSERV_OK);
    aeroserv_coupled_report rep;
    double tend = 0.25 * 2 * PI / r.wa;
    do {
        assert_int_equal(aeroserv_coupled_step(r.c), AEROSERV_OK);
        aeroserv_coupled_get_report(r.c, &rep);
    } while (rep.time < tend - 1e-9);
    double q[2];
    aeroserv_coupled_get_state(r.c, q, NULL);
    *h = q[0];
    *al = q[1];
    *steps = rep.step;
    rig_free(&r);
}

static void test_explicit_and_dual_agree(void **state)
{
    (void)state;
    double he, ae, hd, ad;
    long ne, nd;
    impulse_response(AEROSERV_COUPLED_EXPLICIT, 4 * 1000, &he, &ae, &ne);
    impulse_response(AEROSERV_COUPLED_DUAL, 4 * 20, &hd, &ad, &nd);
    print_message("quarter period after the impulse: explicit (%ld steps) h/b %.6f alpha %.5f deg; "
                  "dual (%ld steps) h/b %.6f alpha %.5f deg\n",
                  ne, he, ae * 180 / PI, nd, hd, ad * 180 / PI);
    assert_true(he < 0);
    assert_true(fabs(hd - he) < 0.01 * fabs(he));
    assert_true(fabs(ad - ae) < 0.02 * fabs(ae) + 1e-4);
}

static void test_bad_input(void **state)
{
    (void)state;
    aeroserv_coupled_params cp;
    aeroserv_coupled_params_init(&cp);
    char err[256];
    cp.error_text = err;
    cp.error_text_size = sizeof err;
    aeroserv_coupled *c = NULL;
    assert_int_equal(aeroserv_coupled_create(&cp, &c), AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(err, "coupled: flow, structure and deformer are all required");
    rig r;
    rig_make(&r, 0.5, 3.0, 0, 0);
    cp.flow = r.f;
    cp.structure = r.s;
    cp.deformer = r.d;
    cp.dt = 0;
    assert_int_equal(aeroserv_coupled_create(&cp, &c), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "coupled: dt = 0: must be > 0");
    double q[2] = {NAN, 0}, qd[2] = {0, 0};
    assert_int_equal(aeroserv_coupled_set_state(r.c, q, qd), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_coupled_last_error(r.c), "coupled: state component 0 not finite");
    rig_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rest_stays_at_rest),
        cmocka_unit_test(test_explicit_and_dual_agree),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
