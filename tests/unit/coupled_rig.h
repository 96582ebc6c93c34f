/* Test helper: a coarse generated mesh, a flow (optionally converged), a typical section,
 * a deformer and their coupling, with the elastic axis at x = 0.4 c (a = -0.2).
 * Header-only, for the unit tests of the coupled modules. */
#ifndef AEROSERV_TEST_COUPLED_RIG_H
#define AEROSERV_TEST_COUPLED_RIG_H

#include <math.h>
#include <string.h>

#include "aeroserv/aeroserv.h"

typedef struct rig_spec {
    const char *airfoil;
    int n_surface, n_layers;
    double first_height;
    double mach;
    double steady_orders;       /* 0: the flow stays at the freestream */
    int steady_max_iter;        /* 0: the solver's default */
    int steady_must_converge;   /* assert AEROSERV_OK rather than also accept NOT_CONVERGED */
    aeroserv_structure_params sp; /* its mach is set to `mach` */
    int scheme;
    double dt;                  /* > 0: this step; else steps_per_period, else the stable step */
    double steps_per_period;    /* of the pitch period 2 pi / omega_alpha */
    int dual_max_inner;         /* 0: default */
    double dual_orders;         /* 0: default */
    int dual_scheme;            /* 0: default (Newton-Krylov since 0.3); AEROSERV_STEADY_NEWTON */
    int inner_0_2;              /* nonzero: the inner scheme of 0.1-0.2 (LU-SGS, the JST switch of the iterate, from w^n) */
    double hinge_x;             /* > 0: the flap hinge of flow, deformer and coupled system; 0: none */
    double sor_omega;           /* > 0: the deformer's SOR factor; 0: its default */
    int dual_passes;            /* > 0: coupling passes per dual step; 0: the default (1) */
    int dual_halvings;          /* > 0: this; < 0: none (a capped step is kept); 0: the default (1) */
} rig_spec;

typedef struct rig {
    aeroserv_airfoil *af;
    aeroserv_mesh *m;
    aeroserv_flow *f;
    aeroserv_structure *s;
    aeroserv_deformer *d;
    aeroserv_coupled *c;
    double wa, dt;
    size_t nn;
    int ndof;
} rig;

static inline void rig_spec_init(rig_spec *p)
{
    memset(p, 0, sizeof *p);
    p->airfoil = "NACA0012";
    p->n_surface = 64;
    p->n_layers = 16;
    p->first_height = 0.01;
    p->mach = 0.5;
    aeroserv_structure_params_init(&p->sp);
    p->sp.n_dof = 2;
    p->sp.u_reduced = 3.0;
    p->scheme = AEROSERV_COUPLED_EXPLICIT;
}

/* The paper's Fig. 12 section (NACA 64A006, M 0.85, U 3, mu 50, 2 DOF: a -0.2, x_alpha 0.2,
 * r_alpha^2 0.3025, omega_h/omega_alpha 0.3) on a 48 x 12 mesh, dual time with
 * steps_per_sample steps per default sampling time 0.4 pi / omega_alpha (a fifth of the
 * pitch period). The steady start and the inner iterations are the caller's. */
static inline void rig_spec_fig12(rig_spec *p, int steps_per_sample)
{
    rig_spec_init(p);
    p->airfoil = "NACA64A006";
    p->n_surface = 48;
    p->n_layers = 12;
    p->first_height = 0.02;
    p->mach = 0.85;
    p->sp.n_dof = 2;
    p->sp.a = -0.2;
    p->sp.x_alpha = 0.2;
    p->sp.r_alpha2 = 0.3025;
    p->sp.omega_h_ratio = 0.3;
    p->sp.mu = 50;
    p->sp.u_reduced = 3.0;
    p->scheme = AEROSERV_COUPLED_DUAL;
    p->steps_per_period = 5.0 * steps_per_sample;
}

static inline void rig_make_spec(rig *r, const rig_spec *p)
{
    memset(r, 0, sizeof *r);
    aeroserv_airfoil_params ap;
    aeroserv_airfoil_params_init(&ap);
    ap.name = p->airfoil;
    assert_int_equal(aeroserv_airfoil_create(&ap, &r->af), AEROSERV_OK);
    aeroserv_mesh_gen_params gp;
    aeroserv_mesh_gen_params_init(&gp);
    gp.airfoil = r->af;
    gp.n_surface = p->n_surface;
    gp.n_layers = p->n_layers;
    gp.first_height = p->first_height;
    assert_int_equal(aeroserv_mesh_create_generated(&gp, &r->m), AEROSERV_OK);
    aeroserv_mesh_counts mc;
    assert_int_equal(aeroserv_mesh_get_counts(r->m, &mc), AEROSERV_OK);
    r->nn = mc.n_nodes;
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = r->m;
    fp.mach = p->mach;
    fp.moment_x = 0.4;
    if (p->hinge_x > 0) fp.hinge_x = p->hinge_x;
    if (p->inner_0_2) fp.jst_switch = AEROSERV_JST_SWITCH_CURRENT;
    assert_int_equal(aeroserv_flow_create(&fp, &r->f), AEROSERV_OK);
    if (p->steady_orders > 0) {
        aeroserv_flow_steady_opts so;
        aeroserv_flow_steady_opts_init(&so);
        so.orders = p->steady_orders;
        if (p->steady_max_iter > 0) so.max_iter = p->steady_max_iter;
        aeroserv_status st = aeroserv_flow_solve_steady(r->f, &so, NULL);
        if (p->steady_must_converge)
            assert_int_equal(st, AEROSERV_OK);
        else
            assert_true(st == AEROSERV_OK || st == AEROSERV_ERR_NOT_CONVERGED);
    }
    aeroserv_structure_params sp = p->sp;
    sp.mach = p->mach;
    r->ndof = sp.n_dof;
    assert_int_equal(aeroserv_structure_create(&sp, &r->s), AEROSERV_OK);
    aeroserv_deformer_params dp;
    aeroserv_deformer_params_init(&dp);
    dp.mesh = r->m;
    dp.pivot_x = 0.4;
    if (p->hinge_x > 0) dp.hinge_x = p->hinge_x;
    if (p->sor_omega > 0) dp.sor_omega = p->sor_omega;
    assert_int_equal(aeroserv_deformer_create(&dp, &r->d), AEROSERV_OK);
    r->wa = aeroserv_structure_get_omega_alpha(r->s);
    if (p->dt > 0)
        r->dt = p->dt;
    else if (p->steps_per_period > 0)
        r->dt = 2 * 3.14159265358979323846 / r->wa / p->steps_per_period;
    else
        assert_int_equal(aeroserv_flow_get_stable_dt(r->f, &r->dt), AEROSERV_OK);
    aeroserv_coupled_params cp;
    aeroserv_coupled_params_init(&cp);
    cp.flow = r->f;
    cp.structure = r->s;
    cp.deformer = r->d;
    cp.scheme = p->scheme;
    cp.dt = r->dt;
    cp.pivot_x = 0.4;
    if (p->hinge_x > 0) cp.hinge_x = p->hinge_x;
    if (p->dual_max_inner > 0) cp.dual_max_inner = p->dual_max_inner;
    if (p->dual_orders > 0) cp.dual_orders = p->dual_orders;
    if (p->dual_scheme) cp.dual_scheme = p->dual_scheme;
    if (p->inner_0_2) {
        cp.dual_scheme = AEROSERV_STEADY_LUSGS;
        cp.dual_start = AEROSERV_DUAL_START_PREVIOUS;
        cp.dual_halvings = 0; /* 0.2 kept a step at the cap */
    }
    if (p->dual_passes > 0) cp.dual_passes = p->dual_passes;
    if (p->dual_halvings != 0) cp.dual_halvings = p->dual_halvings > 0 ? p->dual_halvings : 0;
    assert_int_equal(aeroserv_coupled_create(&cp, &r->c), AEROSERV_OK);
}

static inline void rig_free(rig *r)
{
    aeroserv_coupled_destroy(r->c);
    aeroserv_deformer_destroy(r->d);
    aeroserv_structure_destroy(r->s);
    aeroserv_flow_destroy(r->f);
    aeroserv_mesh_destroy(r->m);
    aeroserv_airfoil_destroy(r->af);
}

#endif
