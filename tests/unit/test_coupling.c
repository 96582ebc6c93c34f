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
#include "coupled_rig.h"

#define PI 3.14159265358979323846


static void spec_of(rig_spec *p, double mach, double u, int scheme, double dt_per_period)
{
    rig_spec_init(p);
    p->first_height = 0.008;
    p->mach = mach;
    p->steady_orders = 9;
    p->steady_must_converge = 1;
    p->sp.u_reduced = u;
    p->scheme = scheme;
    p->steps_per_period = dt_per_period;
    p->dual_max_inner = 400;
    p->dual_orders = 4;
}

static void rig_make(rig *r, double mach, double u, int scheme, double dt_per_period)
{
    rig_spec p;
    spec_of(&p, mach, u, scheme, dt_per_period);
    rig_make_spec(r, &p);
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

/* Step r a quarter of a pitch period from now (servo: with the reference beta_a(t) =
 * 0.01 (1 - cos(omega_a t)) / 2 from now on); the displacements at the end into q, the
 * steps done returned. */
static long quarter_period(rig *r, int servo, double q[3])
{
    aeroserv_coupled_report rep;
    aeroserv_coupled_get_report(r->c, &rep);
    const double t0 = rep.time, tend = 0.25 * 2 * PI / r->wa;
    do {
        if (servo) {
            const double t = rep.time - t0, t1 = t + r->dt;
            const double now[2] = {0.005 * (1 - cos(r->wa * t)), 0.005 * r->wa * sin(r->wa * t)};
            const double next[2] = {0.005 * (1 - cos(r->wa * t1)), 0.005 * r->wa * sin(r->wa * t1)};
            assert_int_equal(aeroserv_coupled_set_servo(r->c, now, next), AEROSERV_OK);
        }
        assert_int_equal(aeroserv_coupled_step(r->c), AEROSERV_OK);
        aeroserv_coupled_get_report(r->c, &rep);
    } while (rep.time - t0 < tend - 1e-9);
    q[2] = 0;
    aeroserv_coupled_get_state(r->c, q, NULL);
    return rep.step;
}

/* plunge-velocity impulse -0.02 c omega_a (the paper's), a quarter of a pitch period */
static void impulse_response(int scheme, double steps_per_period, double *h, double *al, long *steps)
{
    rig r;
    rig_make(&r, 0.5, 3.0, scheme, steps_per_period);
    double dq[2] = {-0.02 * r.wa / 0.5, 0};
    assert_int_equal(aeroserv_coupled_add_velocity(r.c, dq), AEROSERV_OK);
    double q[3];
    *steps = quarter_period(&r, 0, q);
    *h = q[0];
    *al = q[1];
    rig_free(&r);
}

/* Strong coupling: the impulse response with 1, 2, 3 coupling passes per dual step (10
 * steps per quarter period): the passes converge (the third changes the answer far less than
 * the second), and every variant stays close to the explicit reference. */
static void test_dual_passes_converge(void **state)
{
    (void)state;
    double h[4], a[4];
    for (int k = 0; k < 4; k++) {
        rig_spec p;
        spec_of(&p, 0.5, 3.0, k == 0 ? AEROSERV_COUPLED_EXPLICIT : AEROSERV_COUPLED_DUAL, k == 0 ? 4 * 1000 : 4 * 10);
        p.dual_passes = k;
        rig r;
        rig_make_spec(&r, &p);
        double dq[2] = {-0.02 * r.wa / 0.5, 0}, q[3];
        assert_int_equal(aeroserv_coupled_add_velocity(r.c, dq), AEROSERV_OK);
        quarter_period(&r, 0, q);
        h[k] = q[0];
        a[k] = q[1];
        rig_free(&r);
    }
    print_message("quarter period after the impulse, 10 dual steps: h/b %.7f / %.7f / %.7f with 1 / 2 / 3 passes, "
                  "alpha %.6f / %.6f / %.6f deg; explicit h/b %.7f, alpha %.6f deg\n",
                  h[1], h[2], h[3], a[1] * 180 / PI, a[2] * 180 / PI, a[3] * 180 / PI, h[0], a[0] * 180 / PI);
    assert_true(fabs(h[3] - h[2]) < 0.2 * fabs(h[2] - h[1]));
    assert_true(fabs(a[3] - a[2]) < 0.2 * fabs(a[2] - a[1]));
    for (int k = 1; k < 4; k++) assert_true(fabs(h[k] - h[0]) < 0.02 * fabs(h[0]));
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

/* The flap on a servo of 3 omega_a, the smooth reference of quarter_period(): the flap and
 * the pitch after a quarter pitch period. */
static void servo_response(int scheme, double steps_per_period, double *beta, double *al)
{
    rig_spec p;
    spec_of(&p, 0.5, 3.0, scheme, steps_per_period);
    p.sp.n_dof = 3;
    p.sp.flap_servo = 1;
    p.sp.omega_beta_ratio = 3.0;
    p.sp.zeta_beta = 0.5;
    rig r;
    rig_make_spec(&r, &p);
    double q[3];
    quarter_period(&r, 1, q);
    *beta = q[2];
    *al = q[1];
    rig_free(&r);
}

/* Both coupled schemes carry the servo's flap equation: they agree on the flap's and the
 * section's response to the servo reference. */
static void test_servo_explicit_and_dual_agree(void **state)
{
    (void)state;
    double be, ae, bd, ad;
    servo_response(AEROSERV_COUPLED_EXPLICIT, 4 * 1000, &be, &ae);
    servo_response(AEROSERV_COUPLED_DUAL, 4 * 40, &bd, &ad);
    print_message("servo, a quarter period: explicit beta %.6f deg alpha %.6f deg; dual beta %.6f deg alpha %.6f deg\n",
                  be * 180 / PI, ae * 180 / PI, bd * 180 / PI, ad * 180 / PI);
    assert_true(be > 0.002 && fabs(ae) > 1e-5); /* the flap moved and moved the section */
    assert_true(fabs(bd - be) < 0.01 * fabs(be));
    assert_true(fabs(ad - ae) < 0.03 * fabs(ae));
}

/* A step that stops at the inner cap is redone as two halves (dual_halvings, docs/theory.md
 * §7.7). With a single inner iteration allowed, every step of A (dt, one halving) stops at
 * the cap, is undone and done as two halves that stop at the cap in their turn and are kept:
 * A must be, bit for bit, B (dt/2, no halving) after twice the steps, its flow put back
 * exactly after each refused attempt and its halves true half steps (the structure's
 * variable-step BDF2 at ratio 1/2 and back). With a flap ramp (flap = 1) the halves see the
 * flap at their ends, beta0 + (beta1 - beta0)/2 first: B is given the same values; the flap
 * springs' iterative solve, warm-started from the refused attempt's, leaves A within its
 * tolerance of B, not bit for bit. With two halvings (C) the quarters follow the same way,
 * and the counts are those of the tree. */
static void halved_run(int flap)
{
    rig a, b, c;
    for (int k = 0; k < 3; k++) {
        rig_spec p;
        spec_of(&p, 0.7, 3.0, AEROSERV_COUPLED_DUAL, k == 1 ? 80 : 40);
        p.hinge_x = 0.75;
        p.dual_max_inner = 1;
        p.dual_orders = 12;
        p.dual_halvings = k == 0 ? 1 : k == 1 ? -1 : 2;
        rig_make_spec(k == 0 ? &a : k == 1 ? &b : &c, &p);
    }
    const double dq[2] = {-0.02 * a.wa / 0.5, 0};
    assert_int_equal(aeroserv_coupled_add_velocity(a.c, dq), AEROSERV_OK);
    assert_int_equal(aeroserv_coupled_add_velocity(b.c, dq), AEROSERV_OK);
    assert_int_equal(aeroserv_coupled_add_velocity(c.c, dq), AEROSERV_OK);
    for (int s = 0; s < 6; s++) {
        const double b0 = flap ? 0.002 * s : 0.0, b1 = flap ? 0.002 * (s + 1) : 0.0;
        assert_int_equal(aeroserv_coupled_set_flap(a.c, b1), AEROSERV_OK);
        assert_int_equal(aeroserv_coupled_set_flap(c.c, b1), AEROSERV_OK);
        assert_int_equal(aeroserv_coupled_step(a.c), AEROSERV_OK);
        assert_int_equal(aeroserv_coupled_step(c.c), AEROSERV_OK);
        assert_int_equal(aeroserv_coupled_set_flap(b.c, b0 + 0.5 * (b1 - b0)), AEROSERV_OK);
        assert_int_equal(aeroserv_coupled_step(b.c), AEROSERV_OK);
        assert_int_equal(aeroserv_coupled_set_flap(b.c, b1), AEROSERV_OK);
        assert_int_equal(aeroserv_coupled_step(b.c), AEROSERV_OK);
        assert_int_equal(aeroserv_coupled_last_step_converged(a.c), 0);
        /* the step's record: refused (1 iteration), then two halves kept at the cap (1 each);
         * with two halvings: refused, each half refused, four quarters kept (at least those
         * iterations: an attempt restarted at a smaller pseudo-time step adds its own) */
        aeroserv_step_convergence ca = {.struct_size = sizeof ca}, cc = {.struct_size = sizeof cc};
        assert_int_equal(aeroserv_coupled_get_step_convergence(a.c, &ca), AEROSERV_OK);
        assert_int_equal(aeroserv_coupled_get_step_convergence(c.c, &cc), AEROSERV_OK);
        assert_true(ca.known == 1 && ca.at_cap == 1 && ca.halved == 1 && ca.inner >= 3);
        assert_true(cc.known == 1 && cc.at_cap == 1 && cc.halved == 3 && cc.inner >= 7);
    }
    double qa[2], qda[2], qb[2], qdb[2], qc[2];
    aeroserv_coupled_get_state(a.c, qa, qda);
    aeroserv_coupled_get_state(b.c, qb, qdb);
    aeroserv_coupled_get_state(c.c, qc, NULL);
    aeroserv_flow_loads la, lb;
    aeroserv_coupled_get_loads(a.c, &la);
    aeroserv_coupled_get_loads(b.c, &lb);
    aeroserv_coupled_report ra, rb;
    aeroserv_coupled_get_report(a.c, &ra);
    aeroserv_coupled_get_report(b.c, &rb);
    print_message("flap %d: 6 steps halved / 12 half steps: h/b %.12g / %.12g, alpha %.12g / %.12g, C_l %.12g / "
                  "%.12g, t %.15g / %.15g; halved %ld, unconverged %ld / %ld; two halvings: h/b %.12g, halved %ld\n",
                  flap, qa[0], qb[0], qa[1], qb[1], la.cl, lb.cl, ra.time, rb.time, aeroserv_coupled_get_halved(a.c),
                  aeroserv_coupled_get_unconverged(a.c), aeroserv_coupled_get_unconverged(b.c), qc[0],
                  aeroserv_coupled_get_halved(c.c));
    if (!flap) {
        assert_memory_equal(qa, qb, sizeof qa);
        assert_memory_equal(qda, qdb, sizeof qda);
        assert_true(la.cl == lb.cl && la.cm == lb.cm && la.ch == lb.ch);
    } else {
        assert_true(fabs(qa[0] - qb[0]) < 1e-6 * fabs(qb[0]) && fabs(qa[1] - qb[1]) < 1e-6 * fabs(qb[1]));
        assert_true(fabs(la.cl - lb.cl) < 1e-6 * fabs(lb.cl));
    }
    assert_true(ra.time == rb.time);
    assert_int_equal(ra.step, 6);
    assert_int_equal(rb.step, 12);
    assert_int_equal(aeroserv_coupled_get_halved(a.c), 6);
    assert_int_equal(aeroserv_coupled_get_halved(b.c), 0);
    assert_int_equal(aeroserv_coupled_get_unconverged(a.c), 6); /* steps, not halves */
    assert_int_equal(aeroserv_coupled_get_unconverged(b.c), 12);
    assert_int_equal(aeroserv_coupled_get_halved(c.c), 6 * 3); /* each step and both its halves */
    assert_true(fabs(qc[0] - qa[0]) < 0.05 * fabs(qa[0]));
    rig_free(&a);
    rig_free(&b);
    rig_free(&c);
}

static void test_capped_step_halved(void **state)
{
    (void)state;
    halved_run(0);
    halved_run(1);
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
    /* handles that disagree: refused, naming both values */
    cp.dt = 0.1;
    cp.pivot_x = 0.25;
    assert_int_equal(aeroserv_coupled_create(&cp, &c), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "coupled: pivot_x = 0.25, pivot_y = 0 (the elastic axis), but the deformer pivots about "
                             "(0.4, 0): give both the same point");
    cp.pivot_x = 0.4;
    cp.hinge_x = 0.8;
    assert_int_equal(aeroserv_coupled_create(&cp, &c), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "coupled: hinge_x = 0.8, hinge_y = 0, but the deformer's hinge is (0.75, 0): give both the "
                             "same point");
    cp.hinge_x = 0.75;
    {
        aeroserv_structure_params sp;
        aeroserv_structure_params_init(&sp);
        sp.n_dof = 2;
        sp.mach = 0.8;
        sp.u_reduced = 3.0;
        aeroserv_structure *s08 = NULL;
        assert_int_equal(aeroserv_structure_create(&sp, &s08), AEROSERV_OK);
        cp.structure = s08;
        assert_int_equal(aeroserv_coupled_create(&cp, &c), AEROSERV_ERR_OUT_OF_RANGE);
        assert_string_equal(err, "coupled: the flow is at mach = 0.5, the structure was made for mach = 0.8 (its "
                                 "omega_alpha = 2 M / U): give both the same Mach number");
        assert_null(c);
        aeroserv_structure_destroy(s08);
        cp.structure = r.s;
    }
    assert_int_equal(aeroserv_coupled_create(&cp, &c), AEROSERV_OK); /* agreeing: accepted */
    {
        /* a servo reference needs a servo */
        const double now[2] = {0, 0}, next[2] = {0.01, 0};
        assert_int_equal(aeroserv_coupled_set_servo(c, now, next), AEROSERV_ERR_STATE);
        assert_string_equal(aeroserv_coupled_last_error(c), "coupled: set_servo: the structure has no servo (flap_servo)");
    }
    aeroserv_coupled_destroy(c);
    c = NULL;
    {
        /* a stiff servo is beyond the explicit scheme's stages: refused, naming dt */
        aeroserv_structure_params sp;
        aeroserv_structure_params_init(&sp);
        sp.n_dof = 3;
        sp.flap_servo = 1;
        sp.omega_beta_ratio = 1000;
        sp.mach = 0.5;
        sp.u_reduced = 3.0;
        aeroserv_structure *sv = NULL;
        assert_int_equal(aeroserv_structure_create(&sp, &sv), AEROSERV_OK);
        cp.structure = sv;
        cp.scheme = AEROSERV_COUPLED_EXPLICIT;
        const char *field = NULL;
        cp.error_field = &field;
        assert_int_equal(aeroserv_coupled_create(&cp, &c), AEROSERV_ERR_OUT_OF_RANGE);
        assert_non_null(strstr(err, "beyond the explicit scheme's stability"));
        assert_string_equal(field, "dt");
        cp.error_field = NULL;
        /* the dual scheme takes it; the reference must be finite */
        cp.scheme = AEROSERV_COUPLED_DUAL;
        assert_int_equal(aeroserv_coupled_create(&cp, &c), AEROSERV_OK);
        const double now[2] = {0, 0}, bad[2] = {NAN, 0};
        assert_int_equal(aeroserv_coupled_set_servo(c, now, bad), AEROSERV_ERR_OUT_OF_RANGE);
        assert_int_equal(aeroserv_coupled_set_servo(c, now, now), AEROSERV_OK);
        aeroserv_coupled_destroy(c);
        c = NULL;
        aeroserv_structure_destroy(sv);
        cp.structure = r.s;
        cp.scheme = AEROSERV_COUPLED_DUAL;
    }
    /* a dual step stopped at its cap says so */
    cp.scheme = AEROSERV_COUPLED_DUAL;
    cp.dual_max_inner = 1;
    cp.dual_orders = 8;
    assert_int_equal(aeroserv_coupled_create(&cp, &c), AEROSERV_OK);
    assert_int_equal(aeroserv_coupled_last_step_converged(c), 1);
    assert_int_equal(aeroserv_coupled_step(c), AEROSERV_OK);
    assert_int_equal(aeroserv_coupled_last_step_converged(c), 0);
    assert_int_equal(aeroserv_coupled_get_unconverged(c), 1);
    aeroserv_coupled_destroy(c);
    c = NULL;
    double q[2] = {NAN, 0}, qd[2] = {0, 0};
    assert_int_equal(aeroserv_coupled_set_state(r.c, q, qd), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_coupled_last_error(r.c), "coupled: state component 0 not finite");
    /* the sensor kinematics: displacement of a chord station, positive up, in chords
     * (h/b = 0.1 down is 0.05 c down; 2 deg nose up lowers the trailing edge by (1 - 0.4) c sin) */
    q[0] = 0.1, q[1] = 2 * PI / 180;
    assert_int_equal(aeroserv_coupled_set_state(r.c, q, qd), AEROSERV_OK);
    double z = 0;
    assert_int_equal(aeroserv_coupled_get_displacement(r.c, 0.4, &z), AEROSERV_OK);
    assert_true(fabs(z + 0.05) <= 1e-15);
    assert_int_equal(aeroserv_coupled_get_displacement(r.c, 1.0, &z), AEROSERV_OK);
    assert_true(fabs(z - (-0.05 - 0.6 * q[1])) <= 1e-15);
    assert_int_equal(aeroserv_coupled_get_displacement(r.c, 1.0, NULL), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_coupled_get_displacement(NULL, 1.0, &z), AEROSERV_ERR_INVALID_ARG);
    rig_free(&r);
}

/* A flap-spring solve that stops at its cap is counted (and its last sweep used): a
 * deformer relaxed with omega = 1e-4 cannot reach 1e-10 in 100 000 sweeps. */
static void test_spring_cap_counted(void **state)
{
    (void)state;
    rig_spec p;
    rig_spec_init(&p);
    p.n_surface = 48;
    p.n_layers = 12;
    p.first_height = 0.02;
    p.scheme = AEROSERV_COUPLED_DUAL;
    p.dt = 0.5;
    p.dual_max_inner = 3;
    p.hinge_x = 0.75;
    p.sor_omega = 1e-4;
    rig r;
    rig_make_spec(&r, &p);
    assert_int_equal(aeroserv_coupled_get_spring_unconverged(r.c), 0);
    assert_int_equal(aeroserv_coupled_set_flap(r.c, 1.0 * PI / 180), AEROSERV_OK);
    assert_int_equal(aeroserv_coupled_step(r.c), AEROSERV_OK);
    const long n = aeroserv_coupled_get_spring_unconverged(r.c);
    print_message("grid moves with the spring solve at its cap: %ld\n", n);
    assert_true(n >= 1);
    assert_int_equal(aeroserv_coupled_get_spring_unconverged(NULL), 0);
    rig_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rest_stays_at_rest),
        cmocka_unit_test(test_explicit_and_dual_agree),
        cmocka_unit_test(test_dual_passes_converge),
        cmocka_unit_test(test_servo_explicit_and_dual_agree),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_spring_cap_counted),
        cmocka_unit_test(test_capped_step_halved),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
