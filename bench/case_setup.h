/* The handles' parameters from a case file, as `aeroserv` reads them (apps/app.c and
 * apps/cmd_closedloop.c), for the benchmark and validation programs that rebuild a run
 * from the public API (bench/closedloop.c, validation/closedloop_shocks.c). A key that
 * cannot be read ends the program with the case's message. */
#ifndef AEROSERV_BENCH_CASE_SETUP_H
#define AEROSERV_BENCH_CASE_SETUP_H

#include <aeroserv/adaptive.h>
#include <aeroserv/aeroserv.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CS_PI 3.14159265358979323846
#define CS_DEG (CS_PI / 180.0)

static inline void cs_die(const aeroserv_case *c)
{
    fprintf(stderr, "%s\n", aeroserv_case_last_error(c));
    exit(1);
}

static inline double cs_real(const aeroserv_case *c, const char *s, const char *k)
{
    double v = 0;
    if (aeroserv_case_get_real(c, s, k, &v) != AEROSERV_OK) cs_die(c);
    return v;
}

static inline long cs_int(const aeroserv_case *c, const char *s, const char *k)
{
    long v = 0;
    if (aeroserv_case_get_int(c, s, k, &v) != AEROSERV_OK) cs_die(c);
    return v;
}

static inline const char *cs_string(const aeroserv_case *c, const char *s, const char *k)
{
    const char *v = "";
    if (aeroserv_case_get_string(c, s, k, &v) != AEROSERV_OK) cs_die(c);
    return v;
}

static inline int cs_bool(const aeroserv_case *c, const char *s, const char *k)
{
    int v = 0;
    if (aeroserv_case_get_bool(c, s, k, &v) != AEROSERV_OK) cs_die(c);
    return v;
}

/* [airfoil]; file: a buffer for the airfoil file's path (kept alive by the caller). */
static inline void cs_airfoil_params(const aeroserv_case *c, aeroserv_airfoil_params *ap, char *file, size_t size)
{
    aeroserv_airfoil_params_init(ap);
    file[0] = '\0';
    aeroserv_case_get_path(c, "airfoil", "file", file, size);
    ap->name = file[0] ? NULL : cs_string(c, "airfoil", "name");
    ap->file = file[0] ? file : NULL;
    ap->open_te = cs_bool(c, "airfoil", "open_te");
    ap->thickness = cs_real(c, "airfoil", "thickness");
}

/* [mesh] of a generated mesh around af. */
static inline void cs_mesh_gen_params(const aeroserv_case *c, const aeroserv_airfoil *af, aeroserv_mesh_gen_params *gp)
{
    aeroserv_mesh_gen_params_init(gp);
    gp->airfoil = af;
    gp->n_surface = (int)cs_int(c, "mesh", "n_surface");
    gp->n_layers = (int)cs_int(c, "mesh", "n_layers");
    gp->farfield_radius = cs_real(c, "mesh", "farfield_radius");
    gp->first_height = cs_real(c, "mesh", "first_height");
    gp->le_density = cs_real(c, "mesh", "le_density");
    gp->te_density = cs_real(c, "mesh", "te_density");
    gp->hinge_density = cs_real(c, "mesh", "hinge_density");
    gp->hinge_x = cs_real(c, "mesh", "hinge_x");
    gp->cluster_width = cs_real(c, "mesh", "cluster_width");
    gp->cells = strcmp(cs_string(c, "mesh", "cells"), "quad") == 0 ? AEROSERV_CELL_QUAD : AEROSERV_CELL_TRIANGLE;
    gp->renumber = cs_bool(c, "mesh", "renumber");
}

/* [structure] as the 2-DOF section of the closed loop (the flap driven by the actuator). */
static inline void cs_structure_params_2dof(const aeroserv_case *c, double mach, aeroserv_structure_params *sp)
{
    aeroserv_structure_params_init(sp);
    sp->n_dof = 2;
    sp->a = cs_real(c, "structure", "a");
    sp->x_alpha = cs_real(c, "structure", "x_alpha");
    sp->r_alpha2 = cs_real(c, "structure", "r_alpha2");
    sp->omega_h_ratio = cs_real(c, "structure", "omega_h_ratio");
    sp->mu = cs_real(c, "structure", "mu");
    sp->c_beta = cs_real(c, "structure", "c_beta");
    sp->x_beta = cs_real(c, "structure", "x_beta");
    sp->r_beta2 = cs_real(c, "structure", "r_beta2");
    sp->omega_beta_ratio = cs_real(c, "structure", "omega_beta_ratio");
    sp->eta = cs_real(c, "structure", "eta");
    sp->zeta_h = cs_real(c, "structure", "zeta_h");
    sp->zeta_alpha = cs_real(c, "structure", "zeta_alpha");
    sp->zeta_beta = cs_real(c, "structure", "zeta_beta");
    sp->u_reduced = cs_real(c, "structure", "u_reduced");
    sp->mach = mach;
}

/* [flow] with the moment point at the elastic axis and the hinge of [structure]. */
static inline void cs_flow_params(const aeroserv_case *c, const aeroserv_mesh *m, double mach, double x_ea,
                                  double x_hinge, aeroserv_flow_params *fp)
{
    aeroserv_flow_params_init(fp);
    fp->mesh = m;
    fp->mach = mach;
    fp->alpha_deg = cs_real(c, "flow", "alpha");
    fp->gamma = cs_real(c, "flow", "gamma");
    fp->k2 = cs_real(c, "flow", "k2");
    fp->k4 = cs_real(c, "flow", "k4");
    fp->jst_smoothing = cs_real(c, "flow", "jst_smoothing");
    fp->cfl = cs_real(c, "flow", "cfl");
    fp->irs_eps = cs_real(c, "steady", "irs_eps");
    fp->moment_x = x_ea;
    fp->hinge_x = x_hinge;
}

/* [steady]. */
static inline void cs_steady_opts(const aeroserv_case *c, aeroserv_flow_steady_opts *so)
{
    aeroserv_flow_steady_opts_init(so);
    so->orders = cs_real(c, "steady", "orders");
    so->max_iter = (int)cs_int(c, "steady", "max_iter");
    so->load_tol = cs_real(c, "steady", "load_tol");
    {
        const char *sch = cs_string(c, "steady", "scheme");
        so->scheme = strcmp(sch, "rk5") == 0      ? AEROSERV_STEADY_RK5
                     : strcmp(sch, "newton") == 0 ? AEROSERV_STEADY_NEWTON
                                                  : AEROSERV_STEADY_LUSGS;
    }
    so->cfl_start = cs_real(c, "steady", "cfl_start");
    so->cfl_max = cs_real(c, "steady", "cfl_max");
    so->cfl_growth = cs_real(c, "steady", "cfl_growth");
    so->omega = cs_real(c, "steady", "omega");
}

/* [deform] about the elastic axis and the hinge. */
static inline void cs_deformer_params(const aeroserv_case *c, const aeroserv_mesh *m, double x_ea, double x_hinge,
                                      aeroserv_deformer_params *dp)
{
    aeroserv_deformer_params_init(dp);
    dp->mesh = m;
    dp->pivot_x = x_ea;
    dp->hinge_x = x_hinge;
    dp->submesh_radius = cs_real(c, "deform", "submesh_radius");
    dp->sor_sweeps = (int)cs_int(c, "deform", "sor_sweeps");
    dp->sor_omega = cs_real(c, "deform", "sor_omega");
}

/* [control] for the adaptive loop with sampling time te (flow time); the handles, dt and
 * max_samples are the caller's. */
static inline void cs_adaptive_params(const aeroserv_case *c, double te, aeroserv_adaptive_params *lp)
{
    aeroserv_adaptive_params_init(lp);
    lp->t_e = te;
    lp->sensor_x = cs_real(c, "control", "sensor_x");
    lp->filter_order = (int)cs_int(c, "control", "filter_order");
    lp->filter_model = strcmp(cs_string(c, "control", "filter_model"), "analog") == 0 ? AEROSERV_ADAPTIVE_FILTER_ANALOG
                                                                                     : AEROSERV_ADAPTIVE_FILTER_DIGITAL;
    lp->filter_rate = (int)cs_int(c, "control", "filter_rate");
    lp->sensor = strcmp(cs_string(c, "control", "sensor"), "displacement") == 0 ? AEROSERV_ADAPTIVE_SENSOR_DISPLACEMENT
                                                                                : AEROSERV_ADAPTIVE_SENSOR_ACCELERATION;
    lp->cutoff = cs_real(c, "control", "cutoff_fraction") * CS_PI / te;
    lp->n_modes = (int)cs_int(c, "control", "modes");
    lp->lambda = cs_real(c, "control", "lambda");
    lp->r_u = cs_real(c, "control", "r_u");
    lp->beta_max = cs_real(c, "control", "beta_max") * CS_DEG;
    lp->rate_max = cs_real(c, "control", "rate_deg") * AEROSERV_ACTUATOR_PAPER_RATE;
    lp->tau = cs_real(c, "control", "tau");
    lp->learning_samples = (int)cs_int(c, "control", "learning");
    lp->random_amplitude = cs_real(c, "control", "learning_amplitude") * CS_DEG;
    lp->seed = (unsigned long)cs_int(c, "control", "seed");
    lp->disturbance_sample = cs_int(c, "control", "learning") + cs_int(c, "control", "disturb_after");
    const char *kind = cs_string(c, "control", "disturbance");
    const double size = cs_real(c, "control", "disturbance_size");
    lp->disturbance_size = size;
    lp->disturbance = AEROSERV_ADAPTIVE_DISTURB_NONE;
    if (strcmp(kind, "hdot") == 0) lp->disturbance = AEROSERV_ADAPTIVE_DISTURB_HDOT;
    if (strcmp(kind, "h") == 0) lp->disturbance = AEROSERV_ADAPTIVE_DISTURB_H;
    if (strcmp(kind, "alphadot") == 0) lp->disturbance = AEROSERV_ADAPTIVE_DISTURB_ALPHADOT;
    if (strcmp(kind, "alpha") == 0) lp->disturbance = AEROSERV_ADAPTIVE_DISTURB_ALPHA;
    if (strcmp(kind, "alphadot") == 0 || strcmp(kind, "alpha") == 0) lp->disturbance_size = size * CS_DEG;
}

#endif
