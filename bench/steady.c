/* bench/steady: steady NACA 0012 (M 0.8, alpha 1.25 deg) to 10 orders with the LU-SGS
 * solver, with LU-SGS and agglomeration multigrid (4 coarse levels, V cycles), with
 * Newton-Krylov, and with multigrid to 4 orders then Newton-Krylov (newton_after = 4),
 * then 200 iterations of the explicit RK5 scheme to measure the cost per
 * edge and Runge-Kutta stage.
 *   steady [mesh.su2 | NACA0012:ns:nl] */
#include "bench_common.h"

typedef struct steady_run {
    aeroserv_status st;
    aeroserv_flow_steady_report r;
    aeroserv_flow_loads L;
    double t;
    long krylov;
} steady_run;

/* A flow from the freestream converged to 10 orders by one scheme. */
static aeroserv_flow *solve(const aeroserv_flow_params *fp, int scheme, int mg_levels, double newton_after, int max_iter,
                            steady_run *out)
{
    aeroserv_flow *f = NULL;
    if (aeroserv_flow_create(fp, &f) != AEROSERV_OK) return NULL;
    aeroserv_flow_steady_opts o;
    aeroserv_flow_steady_opts_init(&o);
    o.scheme = scheme;
    o.max_iter = max_iter;
    o.mg_levels = mg_levels;
    o.newton_after = newton_after;
    double t0 = bench_now();
    out->st = aeroserv_flow_solve_steady(f, &o, &out->r);
    out->t = bench_now() - t0;
    aeroserv_flow_get_loads(f, &out->L);
    out->krylov = aeroserv_flow_get_krylov_total(f);
    return f;
}

int main(int argc, char **argv)
{
    const char *spec = argc > 1 ? argv[1] : "NACA0012:128:32";
    double t0 = bench_now();
    aeroserv_mesh *m = bench_mesh(spec);
    double t_mesh = bench_now() - t0;
    aeroserv_mesh_counts n;
    aeroserv_mesh_get_counts(m, &n);
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.mach = 0.8;
    fp.alpha_deg = 1.25;
    steady_run lu, mg, nk, mn;
    aeroserv_flow *f = solve(&fp, AEROSERV_STEADY_LUSGS, 0, 0, 50000, &lu);
    aeroserv_flow *fm = solve(&fp, AEROSERV_STEADY_LUSGS, 4, 0, 50000, &mg);
    aeroserv_flow *fn = solve(&fp, AEROSERV_STEADY_NEWTON, 0, 0, 2000, &nk);
    aeroserv_flow *fmn = solve(&fp, AEROSERV_STEADY_LUSGS, 4, 4, 50000, &mn);
    if (!f || !fm || !fn || !fmn) return 1;
    aeroserv_flow_destroy(fm);
    aeroserv_flow_destroy(fn);
    aeroserv_flow_destroy(fmn);
    /* explicit RK5 cost: 200 iterations from the converged state */
    aeroserv_flow_steady_opts rk;
    aeroserv_flow_steady_opts_init(&rk);
    rk.scheme = AEROSERV_STEADY_RK5;
    rk.max_iter = 200;
    rk.orders = 19;
    aeroserv_flow_steady_report rr;
    t0 = bench_now();
    aeroserv_flow_solve_steady(f, &rk, &rr);
    double t_rk = bench_now() - t0;
    printf("mesh            %s\n", spec);
    printf("nodes           %zu\n", n.n_nodes);
    printf("edges           %zu\n", n.n_edges);
    printf("mesh set-up     %.3f s\n", t_mesh);
    printf("LU-SGS          %s: %d iterations, %.2f orders, %.3f s (%.1f ns per edge per iteration)\n",
           lu.st == AEROSERV_OK ? "converged" : "NOT converged", lu.r.iterations, lu.r.orders, lu.t,
           1e9 * lu.t / lu.r.iterations / (double)n.n_edges);
    printf("loads           Cl %.5f  Cd %.5f  Cm(c/4) %.5f\n", lu.L.cl, lu.L.cd, lu.L.cm);
    printf("LU-SGS + MG     %s: %d V cycles (multigrid = 4), %.2f orders, %.3f s (%.2f ms per cycle)\n",
           mg.st == AEROSERV_OK ? "converged" : "NOT converged", mg.r.iterations, mg.r.orders, mg.t,
           1e3 * mg.t / mg.r.iterations);
    printf("loads (MG)      Cl %.5f  Cd %.5f  Cm(c/4) %.5f\n", mg.L.cl, mg.L.cd, mg.L.cm);
    printf("Newton-Krylov   %s: %d iterations (%ld GMRES iterations), %.2f orders, %.3f s\n",
           nk.st == AEROSERV_OK ? "converged" : "NOT converged", nk.r.iterations, nk.krylov, nk.r.orders, nk.t);
    printf("loads (Newton)  Cl %.5f  Cd %.5f  Cm(c/4) %.5f\n", nk.L.cl, nk.L.cd, nk.L.cm);
    printf("MG, then Newton %s: %d cycles and iterations (newton_after = 4; %ld GMRES iterations), %.2f orders, "
           "%.3f s\n",
           mn.st == AEROSERV_OK ? "converged" : "NOT converged", mn.r.iterations, mn.krylov, mn.r.orders, mn.t);
    printf("loads (MG+NK)   Cl %.5f  Cd %.5f  Cm(c/4) %.5f\n", mn.L.cl, mn.L.cd, mn.L.cm);
    printf("RK5             %d iterations, %.3f s: %.1f ns per edge per Runge-Kutta stage\n", rr.iterations, t_rk,
           1e9 * t_rk / rr.iterations / 5.0 / (double)n.n_edges);
    printf("peak memory     %.1f MiB (%.2f kB per node)\n", bench_peak_mib(),
           bench_peak_mib() * 1024.0 / (double)n.n_nodes);
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
    return lu.st == AEROSERV_OK && mg.st == AEROSERV_OK && nk.st == AEROSERV_OK && mn.st == AEROSERV_OK ? 0 : 2;
}
