/* bench/petsc_compare/dump_system: block systems of the Newton-Krylov solver (lib/flow/newton.c)
 * at two realistic moments, written for petsc_solve, and this library's own block ILU(0) +
 * GMRES timed on the same files.
 *   dump_system OUTDIR [REPS] [SU2_MESH]
 * (a) dual: the demo's mesh (cases/demo_suppression.ini: generated NACA 0012 O-mesh, 128 x 32)
 *     at M 0.85, the grid pitching 2 deg about c/4 (the rig of tests/unit/test_newton.c,
 *     omega 0.2, 32 steps a period), Newton-Krylov inner iterations at CFL 30; the system of
 *     the 4th inner iteration of the 5th BDF2 step, at CFL 240.
 * (b) steady: data/meshes/mesh_NACA0012_inv.su2, M 0.8, alpha 1.25 deg, Newton-Krylov from
 *     the freestream, the system of the first iteration whose CFL number (the solver's rule,
 *     cfl_start residual0 / residual) reaches 1e3.
 * For each: OUTDIR/<case>.sys, and one line
 *   case <name> nodes <n> blocks <nnz> cfl <cfl> ours_factor_ms <> ours_solve_ms <> ours_ilu_apply_ms <> ours_matvec_ms <>
 *   ours_iters <>
 *   ours_drop <> ours_relres <> eval_ms <> nk_iter_ms <> nk_krylov <>
 * (eval_ms: one residual evaluation, the cost of one matrix-free product in the solver;
 * nk_iter_ms / nk_krylov: one complete aeroserv__flow_nk_iterate from that state with its
 * matrix-free GMRES, for scale). Links the static library for the internal functions. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aeroserv/aeroserv.h"
#include "flow/flow_internal.h"
#include "sysfile.h"

/* measurement hooks of lib/flow/newton.c (not in flow_internal.h) */
extern aeroserv_status aeroserv__flow_nk_dump(aeroserv_flow *f, const aeroserv__flow_sys *sys, double cfl,
                                              const char *path);
extern aeroserv_status aeroserv__nk_bench_solve(size_t nn, const int *rs, const int *col, const double *a,
                                                const double *b, int m, double tol, int reps, double (*now)(void),
                                                double sec[4], double *x, int *iters, double *drop);

#define KRYLOV_MAX 30
#define KRYLOV_TOL 0.05
#define PI 3.14159265358979323846

static const char *g_out = ".";
static int g_reps = 200;

static void die(const char *what, aeroserv_status st)
{
    fprintf(stderr, "dump_system: %s: %s\n", what, aeroserv_strerror(st));
    exit(1);
}

/* Dump the system of f at the current state (f->res current), time ours on the file, time
 * the production pieces, print the line. */
static void measure(aeroserv_flow *f, const aeroserv__flow_sys *sys, double cfl, const char *name)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.sys", g_out, name);
    aeroserv_status st = aeroserv__flow_nk_dump(f, sys, cfl, path);
    if (st != AEROSERV_OK) die("dump", st);
    sysfile s;
    if (sysfile_read(path, &s)) die("read back", AEROSERV_ERR_IO);
    double *x = calloc(4 * s.n, sizeof(double)), sec[4], drop = 0;
    int iters = 0;
    st = aeroserv__nk_bench_solve(s.n, s.rs, s.col, s.a, s.b, KRYLOV_MAX, KRYLOV_TOL, g_reps, sysfile_now, sec, x,
                                  &iters, &drop);
    if (st != AEROSERV_OK) die("our ILU/GMRES", st);
    double relres = sysfile_relres(&s, x);
    /* the production pieces from this state: a residual evaluation, a whole NK iteration */
    const size_t nn = f->nn;
    double *w[AEROSERV__NV];
    for (int c = 0; c < AEROSERV__NV; c++) w[c] = malloc(nn * sizeof(double));
    aeroserv__flow_copy_state(w, f->w, nn);
    const int reps_nk = g_reps / 10 > 5 ? g_reps / 10 : 5;
    double t0 = sysfile_now();
    for (int r = 0; r < reps_nk; r++) aeroserv__flow_eval(f, f->w, sys);
    double t_eval = (sysfile_now() - t0) / reps_nk, t_nk = 0;
    const aeroserv__nk_opts o = {KRYLOV_MAX, KRYLOV_TOL};
    aeroserv__nk_stats ns = {0, 0, 0};
    for (int r = 0; r < reps_nk; r++) {
        aeroserv__flow_copy_state(f->w, w, nn);
        aeroserv__flow_eval(f, f->w, sys);
        t0 = sysfile_now();
        st = aeroserv__flow_nk_iterate(f, sys, cfl, &o, &ns);
        t_nk += sysfile_now() - t0;
        if (st != AEROSERV_OK) die("nk_iterate", st);
    }
    aeroserv__flow_copy_state(f->w, w, nn);
    aeroserv__flow_eval(f, f->w, sys);
    for (int c = 0; c < AEROSERV__NV; c++) free(w[c]);
    printf("case %s nodes %zu blocks %zu cfl %.4g ours_factor_ms %.4f ours_solve_ms %.4f ours_ilu_apply_ms %.4f ours_matvec_ms %.4f ours_iters %d ours_drop %.3e "
           "ours_relres %.3e eval_ms %.4f nk_iter_ms %.4f nk_krylov %d\n",
           name, s.n, s.nnz, cfl, 1e3 * sec[0], 1e3 * sec[1], 1e3 * sec[2], 1e3 * sec[3], iters, drop, relres, 1e3 * t_eval, 1e3 * t_nk / reps_nk,
           ns.krylov);
    fflush(stdout);
    free(x);
    sysfile_free(&s);
}

/* ---- (a) a dual-time inner iteration of a pitching airfoil ---- */
typedef struct pitch {
    double amp, omega, dt;
    const double *xi, *yi;
    int dump_step, step;
} pitch;

static aeroserv_status pitch_motion(void *user, int stage, double t, const aeroserv_flow *flow, double *x, double *y)
{
    pitch *p = user;
    aeroserv_flow *f = (aeroserv_flow *)flow; /* the bench owns the flow */
    if (stage == 1 && p->step == p->dump_step) {
        /* the second pass's grid request comes after the first pass's inner iterations:
         * f->w is the inner iterate, the step's grid, swept areas and time levels in place */
        const aeroserv__flow_sys sys = {p->dt, 1.5, 2.0, 0.5, 1, 1.0 / p->dt};
        aeroserv__flow_eval(f, f->w, &sys);
        measure(f, &sys, 240.0, "dual");
    }
    double a = p->amp * sin(p->omega * t), ca = cos(a), sa = sin(a);
    for (size_t i = 0; i < f->nn; i++) {
        double dx = p->xi[i] - 0.25, dy = p->yi[i];
        x[i] = 0.25 + ca * dx + sa * dy;
        y[i] = -sa * dx + ca * dy;
    }
    return AEROSERV_OK;
}

static void case_dual(void)
{
    aeroserv_airfoil_params ap;
    aeroserv_airfoil_params_init(&ap);
    ap.name = "NACA0012";
    aeroserv_airfoil *af = NULL;
    aeroserv_status st = aeroserv_airfoil_create(&ap, &af);
    if (st != AEROSERV_OK) die("airfoil", st);
    aeroserv_mesh_gen_params gp;
    aeroserv_mesh_gen_params_init(&gp);
    gp.airfoil = af;
    gp.n_surface = 128;
    gp.n_layers = 32;
    gp.hinge_x = 0.75;
    aeroserv_mesh *m = NULL;
    if ((st = aeroserv_mesh_create_generated(&gp, &m)) != AEROSERV_OK) die("mesh", st);
    aeroserv_airfoil_destroy(af);
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.mach = 0.85;
    fp.alpha_deg = 0.0;
    aeroserv_flow *f = NULL;
    if ((st = aeroserv_flow_create(&fp, &f)) != AEROSERV_OK) die("flow", st);
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 8;
    if ((st = aeroserv_flow_solve_steady(f, &so, NULL)) != AEROSERV_OK) die("steady (dual case)", st);
    pitch p = {2.0 * PI / 180.0, 0.2, 0, f->xi, f->yi, 4, 0};
    p.dt = 2.0 * PI / p.omega / 32.0;
    for (p.step = 0; p.step <= p.dump_step; p.step++) {
        aeroserv_flow_dual_opts o;
        aeroserv_flow_dual_opts_init(&o);
        o.scheme = AEROSERV_STEADY_NEWTON;
        o.cfl = 30;
        o.orders = 5;
        o.max_inner = p.step == p.dump_step ? 3 : 200;
        o.passes = p.step == p.dump_step ? 2 : 1;
        aeroserv_flow_dual_report r;
        if ((st = aeroserv_flow_step_dual(f, p.dt, pitch_motion, &p, &o, &r)) != AEROSERV_OK) die("dual step", st);
    }
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
}

/* ---- (b) a steady Newton iteration on the SU2 mesh ---- */
static void case_steady(const char *mesh_path)
{
    aeroserv_mesh_read_params rp;
    aeroserv_mesh_read_params_init(&rp);
    rp.path = mesh_path;
    aeroserv_mesh *m = NULL;
    aeroserv_status st = aeroserv_mesh_create_from_file(&rp, &m);
    if (st != AEROSERV_OK) die(mesh_path, st);
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.mach = 0.8;
    fp.alpha_deg = 1.25;
    const aeroserv__flow_sys sys = {0, 0, 0, 0, 0, 0.0};
    double cfl = 0;
    aeroserv_flow *f = NULL;
    /* the smallest iteration count after which the solver's CFL rule gives >= 1e3 */
    for (int it = 1; it <= 200 && cfl < 1e3; it++) {
        if (f) aeroserv_flow_destroy(f);
        if ((st = aeroserv_flow_create(&fp, &f)) != AEROSERV_OK) die("flow", st);
        aeroserv_flow_steady_opts o;
        aeroserv_flow_steady_opts_init(&o);
        o.scheme = AEROSERV_STEADY_NEWTON;
        o.max_iter = it;
        aeroserv_flow_steady_report r;
        st = aeroserv_flow_solve_steady(f, &o, &r);
        if (st != AEROSERV_OK && st != AEROSERV_ERR_NOT_CONVERGED) die("steady", st);
        aeroserv__flow_eval(f, f->w, &sys);
        double res = aeroserv__flow_rms_density(f);
        cfl = o.cfl_start * r.residual0 / (res > 0 ? res : 1e-300);
        if (cfl > o.newton_cfl_max) cfl = o.newton_cfl_max;
        if (cfl >= 1e3) fprintf(stderr, "steady: after %d Newton iterations, CFL %.4g\n", it, cfl);
    }
    measure(f, &sys, cfl, "steady");
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
}

int main(int argc, char **argv)
{
    if (argc > 1) g_out = argv[1];
    if (argc > 2) g_reps = atoi(argv[2]);
    if (g_reps < 1) g_reps = 1;
    case_dual();
    case_steady(argc > 3 ? argv[3] : "data/meshes/mesh_NACA0012_inv.su2");
    return 0;
}
