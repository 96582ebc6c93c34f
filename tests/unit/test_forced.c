/* The forced-motion run of the library (include/aeroserv/forced.h): the prescribed motion in
 * the history, the time step, the harmonic analysis per cycle, the quasi-steady lift of a
 * slow pitch oscillation, and the refusals. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "aeroserv/aeroserv.h"
#include "mesh_rig.h"

#define PI 3.14159265358979323846

typedef struct fixture {
    aeroserv_mesh *m;
    aeroserv_flow *f;
    aeroserv_deformer *d;
} fixture;

/* NACA 0012 on a 64 x 16 O-mesh at M 0.5, pivot at the quarter chord, no flap. */
static void make(fixture *x, double hinge_x_deformer)
{
    x->m = gen_mesh("NACA0012", 64, 16);
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = x->m;
    fp.mach = 0.5;
    fp.moment_x = 0.25;
    fp.hinge_x = 1.0;
    assert_int_equal(aeroserv_flow_create(&fp, &x->f), AEROSERV_OK);
    aeroserv_deformer_params dp;
    aeroserv_deformer_params_init(&dp);
    dp.mesh = x->m;
    dp.pivot_x = 0.25;
    dp.hinge_x = hinge_x_deformer;
    assert_int_equal(aeroserv_deformer_create(&dp, &x->d), AEROSERV_OK);
}

static void unmake(fixture *x)
{
    aeroserv_deformer_destroy(x->d);
    aeroserv_flow_destroy(x->f);
    aeroserv_mesh_destroy(x->m);
}

static void params(const fixture *x, aeroserv_forced_params *p, double k, double alpha1_deg)
{
    aeroserv_forced_params_init(p);
    p->flow = x->f;
    p->deformer = x->d;
    p->omega = 2.0 * k * 0.5;
    p->alpha1 = alpha1_deg * PI / 180.0;
    p->steps_per_cycle = 32;
    p->cycles = 2;
    p->dual_max_inner = 200;
    p->dual_orders = 3;
    p->dual_scheme = AEROSERV_STEADY_NEWTON; /* smooth subsonic flow: 3 orders in 3 iterations */
}

/* The steady lift at alpha = 1 deg on the fixture's mesh: its own quasi-steady slope. */
static double steady_cl_1deg(const fixture *x)
{
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = x->m;
    fp.mach = 0.5;
    fp.alpha_deg = 1.0;
    aeroserv_flow *f = NULL;
    assert_int_equal(aeroserv_flow_create(&fp, &f), AEROSERV_OK);
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 8;
    so.max_iter = 5000;
    assert_int_equal(aeroserv_flow_solve_steady(f, &so, NULL), AEROSERV_OK);
    aeroserv_flow_loads L;
    aeroserv_flow_get_loads(f, &L);
    aeroserv_flow_destroy(f);
    return L.cl;
}

/* A slow pitch oscillation (k = 0.01) of 1 deg about the quarter chord from the steady
 * flow: the motion is recorded exactly, and the lift is the quasi-steady lift of the mesh
 * (the steady C_l at 1 deg) reduced and delayed a little, as unsteady theory says: at
 * k = 0.01 Theodorsen's incompressible lift is 0.983 of the quasi-steady one, lagging by
 * 1.8 deg (compressibility at M 0.5 and the BDF2 step add lag; measured 0.991 and 3.2 deg,
 * 2.9 deg at 64 steps per cycle). */
static void test_slow_pitch(void **state)
{
    (void)state;
    fixture x;
    make(&x, 1.0);
    aeroserv_forced_params p;
    params(&x, &p, 0.01, 1.0);
    aeroserv_forced *r = NULL;
    assert_int_equal(aeroserv_forced_create(&p, &r), AEROSERV_OK);
    assert_int_equal(aeroserv_forced_get_total_steps(r), 0); /* the step is chosen at begin */
    /* start from the steady flow at the starting position, as the header says */
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 8;
    so.max_iter = 5000;
    assert_int_equal(aeroserv_flow_solve_steady(x.f, &so, NULL), AEROSERV_OK);
    aeroserv_forced_cycle cy;
    cy.struct_size = sizeof cy;
    assert_int_equal(aeroserv_forced_get_cycle(r, 0, &cy), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_forced_run(r, NULL, NULL), AEROSERV_OK);
    assert_int_equal(aeroserv_forced_get_steps_per_cycle(r), 32);
    assert_int_equal(aeroserv_forced_get_total_steps(r), 64);
    assert_int_equal(aeroserv_forced_get_step_count(r), 64);
    const double dt = aeroserv_forced_get_dt(r);
    assert_true(fabs(dt - 2 * PI / p.omega / 32) < 1e-12 * dt);
    printf("inner %ld, unconverged %ld\n", aeroserv_forced_get_inner_total(r), aeroserv_forced_get_unconverged(r));
    assert_int_equal(aeroserv_forced_get_unconverged(r), 0);
    for (long s = 1; s <= 64; s++) {
        aeroserv_forced_row row;
        assert_int_equal(aeroserv_forced_get_row(r, s, &row), AEROSERV_OK);
        assert_true(fabs(row.t - (double)s * dt) < 1e-12 * row.t);
        assert_true(fabs(row.alpha - p.alpha1 * sin(p.omega * row.t)) < 1e-15);
        assert_true(row.h == 0 && row.beta == 0);
    }
    aeroserv_forced_row row;
    assert_int_equal(aeroserv_forced_get_row(r, 0, &row), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_forced_get_row(r, 65, &row), AEROSERV_ERR_OUT_OF_RANGE);
    assert_int_equal(aeroserv_forced_get_cycle(r, 1, &cy), AEROSERV_OK);
    assert_int_equal(cy.reference, 0);
    const double slope = 2 * PI / sqrt(1 - 0.25), want = slope * p.alpha1;
    const double qs = steady_cl_1deg(&x);
    printf("slow pitch: Cl amplitude %.5f (steady Cl at 1 deg %.5f, Prandtl-Glauert %.5f), phase %.2f deg, mean %.2e\n",
           cy.cl.amplitude, qs, want, cy.cl.phase * 180 / PI, cy.cl.mean);
    assert_true(fabs(qs / want - 1) < 0.03); /* the mesh's slope: Prandtl-Glauert's */
    assert_true(cy.cl.amplitude < qs && cy.cl.amplitude > 0.95 * qs);
    assert_true(cy.cl.phase < 0 && cy.cl.phase > -6 * PI / 180);
    assert_true(fabs(cy.cl.mean) < 0.02 * cy.cl.amplitude); /* symmetric airfoil, zero mean pitch */
    /* the projection: the first harmonic reproduces the samples of the cycle to within the
     * higher harmonics, small for a 1-deg oscillation */
    double worst = 0;
    for (long s = 33; s <= 64; s++) {
        assert_int_equal(aeroserv_forced_get_row(r, s, &row), AEROSERV_OK);
        const double fit = cy.cl.mean + cy.cl.amplitude * sin(p.omega * row.t + cy.cl.phase);
        worst = fmax(worst, fabs(fit - row.cl));
    }
    assert_true(worst < 0.02 * cy.cl.amplitude);
    assert_int_equal(aeroserv_forced_step(r), AEROSERV_ERR_STATE); /* complete */
    assert_int_equal(aeroserv_forced_begin(r), AEROSERV_ERR_STATE);
    aeroserv_forced_destroy(r);
    unmake(&x);
}

/* Refusals name the member; an explicit step above the stable one is refused; a deformer
 * hinge other than the flow's is refused. */
/* A forced step that stops at the inner cap is redone as two halves (dual_halvings,
 * docs/theory.md §7.7): with one inner iteration allowed every step of A (16 per cycle, one
 * halving) stops at the cap and is done as two halves kept at the cap; A's history is, bit for
 * bit, every second row of B (32 per cycle, no halving). */
static void test_capped_step_halved(void **state)
{
    (void)state;
    fixture xa, xb;
    make(&xa, 1.0);
    make(&xb, 1.0);
    aeroserv_forced_params pa, pb;
    params(&xa, &pa, 0.1, 2.0);
    params(&xb, &pb, 0.1, 2.0);
    pa.cycles = pb.cycles = 1;
    pa.dual_max_inner = pb.dual_max_inner = 1;
    pa.dual_orders = pb.dual_orders = 12;
    pa.steps_per_cycle = 16;
    pa.dual_halvings = 1;
    pb.steps_per_cycle = 32;
    pb.dual_halvings = 0;
    aeroserv_forced *a = NULL, *b = NULL;
    assert_int_equal(aeroserv_forced_create(&pa, &a), AEROSERV_OK);
    assert_int_equal(aeroserv_forced_create(&pb, &b), AEROSERV_OK);
    assert_int_equal(aeroserv_forced_run(a, NULL, NULL), AEROSERV_OK);
    assert_int_equal(aeroserv_forced_run(b, NULL, NULL), AEROSERV_OK);
    for (long k = 1; k <= 16; k++) {
        aeroserv_forced_row ra, rb;
        assert_int_equal(aeroserv_forced_get_row(a, k, &ra), AEROSERV_OK);
        assert_int_equal(aeroserv_forced_get_row(b, 2 * k, &rb), AEROSERV_OK);
        if (k == 16)
            print_message("forced, 16 steps halved / 32 half steps: t %.15g / %.15g, C_l %.12g / %.12g; halved %ld, "
                          "unconverged %ld / %ld\n",
                          ra.t, rb.t, ra.cl, rb.cl, aeroserv_forced_get_halved(a), aeroserv_forced_get_unconverged(a),
                          aeroserv_forced_get_unconverged(b));
        assert_true(ra.t == rb.t && ra.alpha == rb.alpha);
        assert_true(ra.cl == rb.cl && ra.cm == rb.cm && ra.cd == rb.cd);
        /* each step's record: the refused attempt (1 iteration) and its two halves (1 each),
         * each half kept at the cap; the half steps of b each kept at the cap (1 iteration) */
        aeroserv_step_convergence ca = {.struct_size = sizeof ca}, cb = {.struct_size = sizeof cb};
        assert_int_equal(aeroserv_forced_get_step_convergence(a, k, &ca), AEROSERV_OK);
        assert_int_equal(aeroserv_forced_get_step_convergence(b, 2 * k, &cb), AEROSERV_OK);
        assert_true(ca.known == 1 && ca.at_cap == 1 && ca.halved == 1);
        assert_true(cb.known == 1 && cb.at_cap == 1 && cb.halved == 0);
        /* at least those; an attempt restarted at a smaller pseudo-time step adds its own */
        assert_true(ca.inner >= 3 && cb.inner >= 1);
        assert_true(isfinite(ca.orders) && ca.orders < 12 && isfinite(cb.orders) && cb.orders < 12);
    }
    long inner_sum = 0;
    for (long k = 1; k <= 16; k++) {
        aeroserv_step_convergence c = {.struct_size = sizeof c};
        aeroserv_forced_get_step_convergence(a, k, &c);
        inner_sum += c.inner;
    }
    assert_int_equal(inner_sum, aeroserv_forced_get_inner_total(a));
    {
        aeroserv_step_convergence c = {.struct_size = sizeof c};
        assert_int_equal(aeroserv_forced_get_step_convergence(a, 0, &c), AEROSERV_ERR_OUT_OF_RANGE);
        assert_int_equal(aeroserv_forced_get_step_convergence(a, 17, &c), AEROSERV_ERR_OUT_OF_RANGE);
        assert_int_equal(aeroserv_forced_get_step_convergence(a, 1, NULL), AEROSERV_ERR_INVALID_ARG);
        /* a caller's older, shorter struct: only the fields inside it are written */
        struct {
            aeroserv_step_convergence c;
            int guard;
        } shorter = {{.struct_size = offsetof(aeroserv_step_convergence, inner) + sizeof(int)}, 7};
        shorter.c.orders = -1;
        assert_int_equal(aeroserv_forced_get_step_convergence(a, 1, &shorter.c), AEROSERV_OK);
        assert_true(shorter.c.known == 1 && shorter.c.inner >= 3 && shorter.c.orders == -1 && shorter.guard == 7);
        c.struct_size = sizeof(size_t);
        assert_int_equal(aeroserv_forced_get_step_convergence(a, 1, &c), AEROSERV_ERR_INVALID_ARG);
    }
    assert_int_equal(aeroserv_forced_get_halved(a), 16);
    assert_int_equal(aeroserv_forced_get_halved(b), 0);
    assert_int_equal(aeroserv_forced_get_unconverged(a), 16); /* steps, not halves */
    assert_int_equal(aeroserv_forced_get_unconverged(b), 32);
    aeroserv_forced_destroy(a);
    aeroserv_forced_destroy(b);
    unmake(&xa);
    unmake(&xb);
}

static void test_refusals(void **state)
{
    (void)state;
    fixture x;
    make(&x, 1.0);
    aeroserv_forced_params p;
    char err[AEROSERV_ERROR_TEXT_MAX];
    const char *field = NULL;
    aeroserv_forced *r = (aeroserv_forced *)&p;
    params(&x, &p, 0.1, 1.0);
    p.omega = 0;
    p.error_text = err;
    p.error_text_size = sizeof err;
    p.error_field = &field;
    assert_int_equal(aeroserv_forced_create(&p, &r), AEROSERV_ERR_OUT_OF_RANGE);
    assert_null(r);
    assert_string_equal(field, "omega");
    params(&x, &p, 0.1, 1.0);
    p.cycles = 0;
    p.error_field = &field;
    assert_int_equal(aeroserv_forced_create(&p, &r), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(field, "cycles");
    params(&x, &p, 0.1, NAN);
    p.error_field = &field;
    assert_int_equal(aeroserv_forced_create(&p, &r), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(field, "alpha1");
    params(&x, &p, 0.1, 1.0);
    p.flow = NULL;
    assert_int_equal(aeroserv_forced_create(&p, &r), AEROSERV_ERR_INVALID_ARG);
    /* explicit, 16 steps per cycle at k = 0.1: far above the stable step */
    params(&x, &p, 0.1, 1.0);
    p.scheme = AEROSERV_COUPLED_EXPLICIT;
    assert_int_equal(aeroserv_forced_create(&p, &r), AEROSERV_OK);
    assert_int_equal(aeroserv_forced_begin(r), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(aeroserv_forced_last_error(r), "exceeds the explicit stability limit"));
    aeroserv_forced_destroy(r);
    unmake(&x);
    /* the deformer's hinge at 0.75, the flow's at 1 */
    make(&x, 0.75);
    params(&x, &p, 0.1, 1.0);
    p.error_text = err;
    p.error_text_size = sizeof err;
    assert_int_equal(aeroserv_forced_create(&p, &r), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(err, "give both the same point"));
    unmake(&x);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_slow_pitch),
        cmocka_unit_test(test_capped_step_halved),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
