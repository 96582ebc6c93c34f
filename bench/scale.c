/* bench/scale: cost of one mesh size, for the scaling table of bench/README.md.
 *
 *   scale <mesh> [threads [out.su2]]   mesh: a file or NACA0012:ns:nl (bench_common.h);
 *                                      out.su2: also write the mesh there (and time it)
 *
 * Each figure is the best of 5 timed blocks after one untimed unit (best_time). Prints one
 * line: nodes, edges, set-up times (mesh generation or reading with its
 * metrics and renumbering, flow set-up with its thread partition, deformer set-up), the
 * explicit Runge-Kutta cost per edge and stage (fixed grid), the LU-SGS iteration cost,
 * the cost of one moving-grid dual-time step (deformer, pitching without flap, + 5 LU-SGS
 * inner iterations), the cost of one SOR sweep of the deformer's spring sub-mesh (flap
 * deflected), and the peak memory per node. Run one size per process (the peak memory is the process's). */
#include <math.h>
#include <string.h>

#include "bench_common.h"

typedef struct pitch {
    aeroserv_deformer *def;
    double omega, amp;
    size_t n_nodes;
} pitch;

static aeroserv_status pitch_motion(void *user, int stage, double t, const aeroserv_flow *f, double *x, double *y)
{
    (void)stage;
    (void)f;
    pitch *p = user;
    /* the node count of x, y is the mesh's: the deformer checks it */
    return aeroserv_deformer_step(p->def, p->amp * sin(p->omega * t), 0.0, 0.0, x, y,
                                  p->n_nodes);
}

#define PI 3.14159265358979323846

/* The timed units: one RK5 step (fixed grid), one LU-SGS iteration, one moving-grid
 * dual-time step (deformer + 5 inner iterations), one SOR sweep of the spring sub-mesh
 * (flap 2 degrees, then back). */
typedef struct work {
    aeroserv_flow *f;
    aeroserv_deformer *def;
    double dt;
    pitch p;
    aeroserv_flow_steady_opts so;
    aeroserv_flow_dual_opts o;
    size_t nsub;
    int flap;
} work;

static int unit_rk5(work *w)
{
    if (aeroserv_flow_step(w->f, w->dt, NULL, NULL) == AEROSERV_OK) return 0;
    fprintf(stderr, "scale: %s\n", aeroserv_flow_last_error(w->f));
    return -1;
}

static int unit_lusgs(work *w)
{
    aeroserv_flow_steady_report sr;
    aeroserv_status st = aeroserv_flow_solve_steady(w->f, &w->so, &sr);
    if (st == AEROSERV_OK || st == AEROSERV_ERR_NOT_CONVERGED) return 0;
    fprintf(stderr, "scale: %s\n", aeroserv_flow_last_error(w->f));
    return -1;
}

static int unit_dual(work *w)
{
    if (aeroserv_flow_step_dual(w->f, 100.0 * w->dt, pitch_motion, &w->p, &w->o, NULL) == AEROSERV_OK) return 0;
    fprintf(stderr, "scale: %s\n", aeroserv_flow_last_error(w->f));
    return -1;
}

static int unit_sweep(work *w)
{
    w->flap = !w->flap;
    int done = 0;
    aeroserv_status st = aeroserv_deformer_solve_springs(w->def, (w->flap ? 2.0 : 0.0) * PI / 180.0, 1e-300, 1, &done);
    if (st == AEROSERV_OK || st == AEROSERV_ERR_NOT_CONVERGED) return 0;
    fprintf(stderr, "scale: %s\n", aeroserv_deformer_last_error(w->def));
    return -1;
}

/* Seconds per unit: one untimed unit first (the first touches its arrays: page faults and
 * set-up, not the cost of a unit), then the best of 5 blocks of at least 0.25 s each (the
 * best filters out what other processes and the machine take from the run). */
static int best_time(work *w, int (*unit)(work *), double *best)
{
    if (unit(w) != 0) return -1;
    *best = HUGE_VAL;
    for (int b = 0; b < 5; b++) {
        long n = 0;
        double t0 = bench_now(), el = 0;
        while (el < 0.25 || n < 1) {
            if (unit(w) != 0) return -1;
            n++;
            el = bench_now() - t0;
        }
        if (el / (double)n < *best) *best = el / (double)n;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: scale <mesh file | NACA0012:ns:nl> [threads [out.su2]]\n");
        return 2;
    }
    const int threads = argc > 2 ? atoi(argv[2]) : 1;
    double t0 = bench_now();
    aeroserv_mesh *m = bench_mesh(argv[1]);
    double t_mesh = bench_now() - t0;
    aeroserv_mesh_counts mc;
    aeroserv_mesh_get_counts(m, &mc);
    if (argc > 3) {
        double tw0 = bench_now();
        if (aeroserv_mesh_write_su2(m, argv[3]) != AEROSERV_OK) {
            fprintf(stderr, "scale: %s\n", aeroserv_mesh_last_error(m));
            return 1;
        }
        printf("wrote %s in %.3f s\n", argv[3], bench_now() - tw0);
    }

    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.mach = 0.8;
    fp.alpha_deg = 1.25;
    fp.hinge_x = 0.75;
    fp.threads = threads;
    fp.error_text = err;
    fp.error_text_size = sizeof err;
    aeroserv_flow *f = NULL;
    t0 = bench_now();
    if (aeroserv_flow_create(&fp, &f) != AEROSERV_OK) {
        fprintf(stderr, "scale: %s\n", err);
        return 1;
    }
    double t_flow = bench_now() - t0;

    aeroserv_deformer_params dp;
    aeroserv_deformer_params_init(&dp);
    dp.mesh = m;
    dp.pivot_x = 0.25;
    dp.hinge_x = 0.75;
    dp.error_text = err;
    dp.error_text_size = sizeof err;
    aeroserv_deformer *def = NULL;
    t0 = bench_now();
    if (aeroserv_deformer_create(&dp, &def) != AEROSERV_OK) {
        fprintf(stderr, "scale: %s\n", err);
        return 1;
    }
    double t_def = bench_now() - t0;

    double dt;
    aeroserv_flow_get_stable_dt(f, &dt);
    work wk;
    memset(&wk, 0, sizeof wk);
    wk.f = f;
    wk.def = def;
    wk.dt = dt;
    wk.p.def = def;
    wk.p.omega = 2.0 * PI / (64.0 * 20.0 * dt * 5.0);
    wk.p.amp = 2.0 * PI / 180.0;
    wk.p.n_nodes = mc.n_nodes;
    aeroserv_flow_steady_opts_init(&wk.so);
    wk.so.orders = 19;
    wk.so.max_iter = 1;
    aeroserv_flow_dual_opts_init(&wk.o);
    wk.o.max_inner = 5;
    wk.o.orders = 16;
    aeroserv_deformer_get_submesh_size(def, &wk.nsub);

    double t_rk5, t_lusgs, t_dual, t_sweep;
    if (best_time(&wk, unit_rk5, &t_rk5) != 0 || best_time(&wk, unit_lusgs, &t_lusgs) != 0 ||
        best_time(&wk, unit_dual, &t_dual) != 0 || best_time(&wk, unit_sweep, &t_sweep) != 0)
        return 1;
    double ns_edge_stage = t_rk5 / (5.0 * (double)mc.n_edges) * 1e9;
    double us_lusgs_node = t_lusgs / (double)mc.n_nodes * 1e6;
    double ms_dual = t_dual * 1e3;
    double ms_sweep = t_sweep * 1e3;
    size_t nsub = wk.nsub;
    double kb_node = bench_peak_mib() * 1024.0 / (double)mc.n_nodes;
    printf("%zu nodes %zu edges threads %d: setup %.3f s (mesh %.3f, flow %.3f, deformer %.3f); "
           "RK5 %.1f ns/edge/stage; LU-SGS %.3f us/node/iteration; dual step %.2f ms (%.3f us/node); "
           "SOR sweep %.3f ms (%zu sub-mesh nodes); peak %.2f kB/node\n",
           mc.n_nodes, mc.n_edges, threads, t_mesh + t_flow + t_def, t_mesh, t_flow, t_def, ns_edge_stage,
           us_lusgs_node, ms_dual, ms_dual * 1e3 / (double)mc.n_nodes, ms_sweep, nsub, kb_node);
    aeroserv_deformer_destroy(def);
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
    return 0;
}
