/* flutter_boundary: the flutter speed of a typical section at one Mach number, from the
 * public API alone: the library's search (flutter.h) asks for a reduced velocity U, an
 * open-loop run (openloop.h) answers it, until the bracket is within the tolerance.
 *
 * The NACA 64A006 section of the paper's Fig. 7 (2 DOF, mu 10) on a small O-mesh, dual
 * time from the steady flow, the impulse dh/dt = -0.02 c omega_alpha.
 *
 *   flutter_boundary [mach [tolerance [periods]]]     (defaults 0.8, 0.05 and 3) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "aeroserv/aeroserv.h"

int main(int argc, char **argv)
{
    const double mach = argc > 1 ? atof(argv[1]) : 0.8, tol = argc > 2 ? atof(argv[2]) : 0.05;
    const double periods = argc > 3 ? atof(argv[3]) : 3, a = -0.2;
    aeroserv_airfoil_params ap;
    aeroserv_airfoil_params_init(&ap);
    ap.name = "NACA64A006";
    aeroserv_airfoil *af = NULL;
    aeroserv_mesh *mesh = NULL;
    aeroserv_flow *flow = NULL;
    aeroserv_deformer *def = NULL;
    aeroserv_flutter_search *search = NULL;
    aeroserv_mesh_gen_params gp;
    aeroserv_mesh_gen_params_init(&gp);
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    aeroserv_deformer_params dp;
    aeroserv_deformer_params_init(&dp);
    aeroserv_flutter_search_params sp;
    aeroserv_flutter_search_params_init(&sp);
    sp.u_low = 1.0, sp.u_high = 3.0, sp.tolerance = tol;
    gp.n_surface = 48, gp.n_layers = 12, gp.first_height = 0.02, fp.mach = mach, so.orders = 6;
    if (aeroserv_airfoil_create(&ap, &af) || (gp.airfoil = af, aeroserv_mesh_create_generated(&gp, &mesh)) ||
        (fp.mesh = mesh, aeroserv_flow_create(&fp, &flow)) || aeroserv_flow_solve_steady(flow, &so, NULL) < -5 ||
        (dp.mesh = mesh, dp.pivot_x = 0.5 * (1 + a), aeroserv_deformer_create(&dp, &def)) ||
        aeroserv_flutter_search_create(&sp, &search)) {
        fprintf(stderr, "flutter_boundary: set-up failed\n");
        return 1;
    }
    aeroserv_mesh_counts mc;
    aeroserv_mesh_get_counts(mesh, &mc);
    const size_t n = mc.n_nodes;
    double *w = malloc(4 * n * sizeof *w); /* the steady flow, the start of every run */
    if (!w) return 1;
    aeroserv_flow_get_state(flow, w, w + n, w + 2 * n, w + 3 * n, n);
    double u;
    while (aeroserv_flutter_search_next(search, &u)) {
        aeroserv_structure_params st;
        aeroserv_structure_params_init(&st);
        st.n_dof = 2, st.a = a, st.x_alpha = 0.2, st.r_alpha2 = 0.29, st.omega_h_ratio = 0.3434, st.mu = 10;
        st.mach = mach, st.u_reduced = u;
        aeroserv_structure *s = NULL;
        aeroserv_openloop *run = NULL;
        aeroserv_openloop_params op;
        aeroserv_openloop_params_init(&op);
        op.flow = flow, op.deformer = def, op.steps_per_period = 24, op.periods = periods;
        aeroserv_openloop_result res;
        res.struct_size = sizeof res;
        aeroserv_flutter_run fr = {u, -1, AEROSERV_RESPONSE_UNKNOWN, 0, 0}; /* -1: failed */
        aeroserv_flow_reset(flow); /* initial grid, time 0, then the steady state */
        aeroserv_flow_set_state(flow, w, w + n, w + 2 * n, w + 3 * n, n);
        aeroserv_deformer_reset(def);
        /* dh/dt = -0.02 c omega_alpha: d(h/b)/dt = -0.04 omega_alpha */
        if (aeroserv_structure_create(&st, &s) == AEROSERV_OK &&
            (op.structure = s, op.qdot0[0] = -0.04 * aeroserv_structure_get_omega_alpha(s), 1) &&
            aeroserv_openloop_create(&op, &run) == AEROSERV_OK && (aeroserv_openloop_run(run, NULL, NULL), 1) &&
            aeroserv_openloop_get_result(run, &res) == AEROSERV_OK) /* a breakdown: unstable if it grew, else -1 */
            fr = (aeroserv_flutter_run){u, res.unstable, res.verdict, res.verdict_zeta, res.verdict_omega};
        printf("U %-8.5f %-8s zeta %+.5f omega/omega_alpha %.4f\n", u, fr.unstable < 0 ? "failed" : fr.unstable ? "unstable" : "stable",
               fr.zeta, fr.omega);
        aeroserv_flutter_search_feed(search, &fr);
        aeroserv_openloop_destroy(run);
        aeroserv_structure_destroy(s);
    }
    aeroserv_flutter_result r;
    r.struct_size = sizeof r;
    aeroserv_flutter_search_get_result(search, &r);
    if (r.status == AEROSERV_FLUTTER_BRACKETED)
        printf("M %g: %s at U = %.4f (bracket %.4f to %.4f, %d runs), omega/omega_alpha %.3f\n", mach,
               r.static_divergence ? "divergence" : "flutter", r.u_flutter, r.u_stable, r.u_unstable, r.runs, r.omega);
    else
        printf("M %g: %s\n", mach, r.status == AEROSERV_FLUTTER_NONE_IN_RANGE ? "no boundary in [1, 3]" : "a run failed");
    free(w);
    aeroserv_flutter_search_destroy(search);
    aeroserv_deformer_destroy(def);
    aeroserv_flow_destroy(flow);
    aeroserv_mesh_destroy(mesh);
    aeroserv_airfoil_destroy(af);
    return r.status == AEROSERV_FLUTTER_FAILED;
}
