/* closed_loop: adaptive flutter suppression from the public handles and the closed-loop run.
 *
 * The NACA 64A006 section of the paper's Fig. 13 (2 DOF, the flap driven by the
 * actuator, M 0.85, U 3.0, beta_max 2 deg) on a small O-mesh, dual time stepping:
 * 24 learning samples, engagement, a plunge-velocity impulse at sample 72.
 *
 *   closed_loop [samples [steps_per_sample [gain]]]     (defaults 120, 4, none)
 *
 * With a gain, the adaptive LQ controller is replaced after the learning period by a law of
 * this program's own, u = -gain y_filtered (aeroserv_control_law_fn).
 *
 * Prints one line per sample: phase, filtered sensor output, command, flap, pitch. */
#include <stdio.h>
#include <stdlib.h>

#include "aeroserv/adaptive.h"
#include "aeroserv/aeroserv.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

/* A fixed-gain law: the flap against the filtered sensor (the loop clamps it to beta_max). */
static aeroserv_status fixed_gain(void *user, const aeroserv_control_input *in, double *command)
{
    *command = -*(const double *)user * in->y_filtered;
    return AEROSERV_OK;
}

static int check(aeroserv_status st, const char *what, const char *msg)
{
    if (st == AEROSERV_OK) return 0;
    fprintf(stderr, "closed_loop: %s: %s\n", what, msg && msg[0] ? msg : aeroserv_strerror(st));
    return 1;
}

int main(int argc, char **argv)
{
    long samples = argc > 1 ? strtol(argv[1], NULL, 10) : 120;
    long sps = argc > 2 ? strtol(argv[2], NULL, 10) : 4;
    double gain = argc > 3 ? strtod(argv[3], NULL) : 0.0;
    if (samples < 1 || sps < 1) {
        fprintf(stderr, "usage: closed_loop [samples [steps_per_sample [gain]]]\n");
        return 2;
    }
    const double mach = 0.85, x_ea = 0.4, x_hinge = 0.75;
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    int rc = 1;
    aeroserv_airfoil *af = NULL;
    aeroserv_mesh *mesh = NULL;
    aeroserv_flow *flow = NULL;
    aeroserv_structure *st = NULL;
    aeroserv_deformer *def = NULL;
    aeroserv_closedloop *run = NULL;

    /* airfoil and mesh */
    aeroserv_airfoil_params ap;
    aeroserv_airfoil_params_init(&ap);
    ap.name = "NACA64A006";
    ap.error_text = err;
    ap.error_text_size = sizeof err;
    if (check(aeroserv_airfoil_create(&ap, &af), "airfoil", err)) goto out;
    aeroserv_mesh_gen_params gp;
    aeroserv_mesh_gen_params_init(&gp);
    gp.airfoil = af;
    gp.n_surface = 48;
    gp.n_layers = 12;
    gp.first_height = 0.02;
    gp.error_text = err;
    gp.error_text_size = sizeof err;
    if (check(aeroserv_mesh_create_generated(&gp, &mesh), "mesh", err)) goto out;

    /* steady flow about the section at rest: moments about the elastic axis */
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = mesh;
    fp.mach = mach;
    fp.moment_x = x_ea;
    fp.hinge_x = x_hinge;
    fp.error_text = err;
    fp.error_text_size = sizeof err;
    if (check(aeroserv_flow_create(&fp, &flow), "flow", err)) goto out;
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 5;
    aeroserv_status s = aeroserv_flow_solve_steady(flow, &so, NULL);
    if (s != AEROSERV_ERR_NOT_CONVERGED && check(s, "steady flow", aeroserv_flow_last_error(flow))) goto out;

    /* the 2-DOF typical section: the flap is moved by the actuator, its inertia neglected;
     * the deformer's pivot and hinge are the coupled system's */
    aeroserv_structure_params sp;
    aeroserv_structure_params_init(&sp);
    sp.n_dof = 2;
    sp.a = -0.2;
    sp.x_alpha = 0.2;
    sp.r_alpha2 = 0.3025;
    sp.omega_h_ratio = 0.3;
    sp.mu = 50;
    sp.mach = mach;
    sp.u_reduced = 3.0;
    sp.error_text = err;
    sp.error_text_size = sizeof err;
    if (check(aeroserv_structure_create(&sp, &st), "structure", err)) goto out;
    aeroserv_deformer_params dp;
    aeroserv_deformer_params_init(&dp);
    dp.mesh = mesh;
    dp.pivot_x = x_ea;
    dp.hinge_x = x_hinge;
    dp.error_text = err;
    dp.error_text_size = sizeof err;
    if (check(aeroserv_deformer_create(&dp, &def), "deformer", err)) goto out;

    /* the closed-loop run: the paper's loop (defaults, beta_max 2 deg) on the coupled system,
     * T_e = 0.4 pi / omega_alpha split into sps dual-time steps */
    aeroserv_adaptive_params lp;
    aeroserv_adaptive_params_init(&lp);
    lp.beta_max = 2 * DEG;
    lp.max_samples = samples;
    if (argc > 3) {
        lp.control_law = fixed_gain;
        lp.control_law_user = &gain;
    }
    aeroserv_closedloop_params cp;
    aeroserv_closedloop_params_init(&cp);
    cp.flow = flow;
    cp.structure = st;
    cp.deformer = def;
    cp.adaptive = &lp;
    cp.steps_per_sample = sps;
    cp.dual_max_inner = 20;
    cp.dual_orders = 2;
    cp.error_text = err;
    cp.error_text_size = sizeof err;
    if (check(aeroserv_closedloop_create(&cp, &run), "closed loop", err)) goto out;
    const aeroserv_adaptive *loop = aeroserv_closedloop_get_adaptive(run);

    static const char *phases[] = {"learning", "engaged", "open", "hold", "law"};
    printf("sample  phase      y_filtered   command_deg  beta_deg  alpha_deg\n");
    for (long k = 0; k < samples; k++) {
        for (long i = 0; i < sps; i++)
            if (check(aeroserv_closedloop_step(run), "step", aeroserv_closedloop_last_error(run))) goto out;
        aeroserv_adaptive_sample r;
        aeroserv_adaptive_get_sample(loop, k, &r);
        printf("sample %3ld  %-9s %+11.4e  %+10.4f  %+8.4f  %+9.4f%s\n", r.k, phases[r.phase], r.y_filtered,
               r.command / DEG, r.beta / DEG, r.alpha / DEG, r.disturbed ? "  <- disturbance" : "");
    }
    /* the library's verdict on the pitch envelope */
    aeroserv_closedloop_result res = {.struct_size = sizeof res};
    if (check(aeroserv_closedloop_get_result(run, &res), "result", aeroserv_closedloop_last_error(run))) goto out;
    const aeroserv_adaptive_envelope env = res.envelope;
    static const char *verdicts[] = {"suppressed", "not suppressed", "undecided (before the disturbance)",
                                     "undecided (too short after the disturbance)"};
    printf("pitch amplitude: %.4f deg before the disturbance, %.4f in the period after, %.4f in the last: %s\n",
           env.before / DEG, env.first_after / DEG, env.last / DEG, verdicts[env.verdict]);
    printf("inner iterations: %ld over %ld steps, %ld steps stopped at the cap\n", res.inner_total, res.steps,
           res.unconverged);
    rc = 0;
out:
    aeroserv_closedloop_destroy(run); /* dependants first */
    aeroserv_deformer_destroy(def);
    aeroserv_structure_destroy(st);
    aeroserv_flow_destroy(flow);
    aeroserv_mesh_destroy(mesh);
    aeroserv_airfoil_destroy(af);
    return rc;
}
