/* bench/roundoff_floor: where the inner iterations stop at rest, against the round-off
 * scale S of the density residual (docs/theory.md §7.6). Steady to 8 orders (LU-SGS, 4
 * multigrid levels), then dual-time steps of dt at rest by Newton-Krylov with the floor
 * off, 12 iterations each; prints, for steps 3-5, DBL_EPSILON S, the least residual reached
 * and their ratio (the default floor is 1 DBL_EPSILON S).
 *   roundoff_floor mesh.su2|NAME:ns:nl mach alpha_deg dt */
#include <math.h>

#include "bench_common.h"
#include "aeroserv/flow.h"
#include "flow/flow_internal.h" /* aeroserv__flow_roundoff_floor */

int main(int argc, char **argv)
{
    if (argc != 5) {
        fprintf(stderr, "usage: roundoff_floor mesh.su2|NAME:ns:nl mach alpha_deg dt\n");
        return 2;
    }
    const double mach = atof(argv[2]), alpha = atof(argv[3]), dt = atof(argv[4]);
    aeroserv_mesh *m = bench_mesh(argv[1]);
    if (!m) return 1;
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.mach = mach;
    fp.alpha_deg = alpha;
    aeroserv_flow *f = NULL;
    if (aeroserv_flow_create(&fp, &f) != AEROSERV_OK) return 1;
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 8;
    so.mg_levels = 4;
    aeroserv_flow_steady_report sr;
    if (aeroserv_flow_solve_steady(f, &so, &sr) != AEROSERV_OK) {
        fprintf(stderr, "roundoff_floor: %s\n", aeroserv_flow_last_error(f));
        return 1;
    }
    printf("%s, M %g, alpha %g, dt %g: %zu nodes; steady %d cycles to %.2f orders (residual %.3e)\n", argv[1], mach,
           alpha, dt, aeroserv_flow_get_n_nodes(f), sr.iterations, sr.orders, sr.residual);
    aeroserv_flow_dual_opts o;
    aeroserv_flow_dual_opts_init(&o);
    o.scheme = AEROSERV_STEADY_NEWTON;
    o.orders = 19;
    o.max_inner = 12;
    o.floor = 0;
    printf("step   eps S        least residual  ratio\n");
    for (int n = 0; n < 6; n++) {
        double r0;
        aeroserv_flow_get_residual(f, &r0);
        aeroserv_flow_dual_report r;
        if (aeroserv_flow_step_dual(f, dt, NULL, NULL, &o, &r) != AEROSERV_OK) {
            fprintf(stderr, "roundoff_floor: %s\n", aeroserv_flow_last_error(f));
            return 1;
        }
        const double best = r0 / pow(10.0, r.orders);
        const double es = aeroserv__flow_roundoff_floor(f, f->w, 1.0, (n == 0 ? 2.0 : 4.0) / dt); /* eps S */
        if (n >= 3) printf("%4d   %.3e    %.3e       %.3f\n", n, es, best, best / es);
    }
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
    return 0;
}
