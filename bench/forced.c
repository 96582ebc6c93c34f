/* bench/forced: NACA 0012 pitching about c/4 (M 0.755, 2.51 deg, k 0.0814: AGARD CT5) on
 * a moving, deforming grid: cost of explicit Runge-Kutta steps (flow + deformer at every
 * stage) and of dual-time steps.
 *   forced [NACA0012:ns:nl | mesh.su2] [explicit_steps=200] [dual_steps=16] */
#include <aeroserv/deform.h>
#include <math.h>

#include "bench_common.h"

typedef struct pitch {
    aeroserv_deformer *d;
    size_t n;
    double omega, amp;
    double t_deform;
} pitch;

static aeroserv_status move(void *user, int stage, double t, const aeroserv_flow *f, double *x, double *y)
{
    (void)stage;
    (void)f;
    pitch *p = user;
    double t0 = bench_now();
    aeroserv_status st = aeroserv_deformer_step(p->d, p->amp * sin(p->omega * t), 0.0, 0.0, x, y, p->n);
    p->t_deform += bench_now() - t0;
    return st;
}

int main(int argc, char **argv)
{
    const char *spec = argc > 1 ? argv[1] : "NACA0012:128:32";
    int nexp = argc > 2 ? atoi(argv[2]) : 200, ndual = argc > 3 ? atoi(argv[3]) : 16;
    aeroserv_mesh *m = bench_mesh(spec);
    aeroserv_mesh_counts n;
    aeroserv_mesh_get_counts(m, &n);
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.mach = 0.755;
    aeroserv_flow *f = NULL;
    if (aeroserv_flow_create(&fp, &f) != AEROSERV_OK) return 1;
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 8;
    aeroserv_flow_solve_steady(f, &so, NULL);
    aeroserv_deformer_params dp;
    aeroserv_deformer_params_init(&dp);
    dp.mesh = m;
    aeroserv_deformer *d = NULL;
    if (aeroserv_deformer_create(&dp, &d) != AEROSERV_OK) return 1;
    const double omega = 2 * 0.0814 * 0.755, period = 2 * 3.14159265358979323846 / omega;
    pitch p = {d, n.n_nodes, omega, 2.51 * 3.14159265358979323846 / 180.0, 0};
    double dt;
    aeroserv_flow_get_stable_dt(f, &dt);
    double t0 = bench_now();
    for (int s = 0; s < nexp; s++)
        if (aeroserv_flow_step(f, dt, move, &p) != AEROSERV_OK) {
            fprintf(stderr, "%s\n", aeroserv_flow_last_error(f));
            return 1;
        }
    double t_exp = bench_now() - t0, t_def = p.t_deform;
    double per_step = t_exp / nexp;
    printf("mesh              %s: %zu nodes, %zu edges\n", spec, n.n_nodes, n.n_edges);
    printf("explicit RK5      %d steps of dt %.4g: %.3f s, %.3f ms per step (deformer %.0f %%)\n", nexp, dt, t_exp,
           1e3 * per_step, 100 * t_def / t_exp);
    printf("                  %.1f ns per edge per Runge-Kutta stage (flow and grid metrics, deformer excluded)\n",
           1e9 * (t_exp - t_def) / nexp / 5.0 / (double)n.n_edges);
    printf("                  one CT5 period: %.0f steps, %.1f s\n", ceil(period / dt), ceil(period / dt) * per_step);
    /* dual time: 64 steps per period */
    aeroserv_flow_dual_opts o;
    aeroserv_flow_dual_opts_init(&o);
    aeroserv_flow_dual_report r;
    double dtd = period / 64;
    long inner = 0;
    p.t_deform = 0;
    t0 = bench_now();
    for (int s = 0; s < ndual; s++) {
        if (aeroserv_flow_step_dual(f, dtd, move, &p, &o, &r) != AEROSERV_OK) return 1;
        inner += r.inner;
    }
    double t_dual = bench_now() - t0;
    printf("dual time (BDF2)  %d steps of dt %.4g (64 per period): %.3f s, %.1f ms per step, %.1f inner iterations "
           "per step (%g orders)\n",
           ndual, dtd, t_dual, 1e3 * t_dual / ndual, (double)inner / ndual, o.orders);
    printf("                  one CT5 period: %.1f s, %.1fx faster than explicit\n", 64 * t_dual / ndual,
           ceil(period / dt) * per_step / (64 * t_dual / ndual));
    printf("peak memory       %.1f MiB (%.2f kB per node)\n", bench_peak_mib(),
           bench_peak_mib() * 1024.0 / (double)n.n_nodes);
    aeroserv_deformer_destroy(d);
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
    return 0;
}
