/* Internal layout of the flow solver. */
#ifndef AEROSERV_FLOW_INTERNAL_H
#define AEROSERV_FLOW_INTERNAL_H

#include <math.h>

#include "aeroserv/flow.h"
#include "aeroserv/mesh.h"
#include "../common/common_internal.h"
#include "../mesh/mesh_view.h"

#define AEROSERV__NV 4 /* conservative variables: rho, rho u, rho v, rho E */

/* Boundary nodes of one kind, with their summed half-face normals. */
typedef struct aeroserv__bnodes {
    size_t n;
    int *node;
    double *nx, *ny;  /* current (or stage-midpoint) normals */
    double *sw;       /* swept area of the node's half faces in the current stage */
} aeroserv__bnodes;

/* Ranges of items (edges, cell positions or nodes) in phases: the ranges of one phase touch
 * disjoint nodes and may run on different threads; phases follow each other. */
typedef struct aeroserv__sched {
    int nphase;
    int first[4];      /* ranges of phase p: first[p] .. first[p + 1] - 1 */
    size_t *lo, *hi;   /* range r: items lo[r] .. hi[r] - 1 */
} aeroserv__sched;

/* Inside a parallel region: the items of phase ph, ranges shared among the threads. */
#define AEROSERV__PHASE_FOR(S, ph, r_, k)                           \
    AEROSERV__OMP(omp for schedule(static))                         \
    for (int r_ = (S)->first[ph]; r_ < (S)->first[(ph) + 1]; r_++) \
        for (size_t k = (S)->lo[r_]; k < (S)->hi[r_]; k++)

struct aeroserv_flow {
    aeroserv__err err;
    const aeroserv_mesh *mesh;
    aeroserv__mesh_view mv;          /* its arrays (borrowed) */
    size_t nn, ne, nc, nbf;
    /* parameters */
    double mach, alpha, gamma, k2, k4, cfl, irs_eps;
    double jst_smooth;               /* width of the smoothed JST switches (0 = exact) */
    int jst_switch;                  /* aeroserv_jst_switch: in dual time, the switch of the current
                                        state, or the one held over the step (residual.c) */
    int irs_sweeps, wall_as_farfield;
    double ref_x, ref_y, hinge_x, hinge_y;
    double body_ref_x, body_ref_y, body_hinge_x, body_hinge_y; /* the points given at create */
    double winf[AEROSERV__NV], pinf, ainf, uinf, vinf;
    double time;
    /* state (structure of arrays) */
    double *w[AEROSERV__NV], *w0[AEROSERV__NV];
    double *res[AEROSERV__NV], *dis[AEROSERV__NV], *lap[AEROSERV__NV], *tmp[AEROSERV__NV];
    double *u, *v, *p, *a;           /* primitives of the latest state */
    double *snum, *sden, *lam, *dtl; /* pressure switch, spectral radii, local time step */
    double *nu_held;                 /* the switch held over a dual step (jst_switch held) */
    int nu_hold;                     /* the dissipation takes nu_held instead of the state's switch */
    int *nnb;                        /* neighbour count per node (residual smoothing) */
    double *lame;                    /* spectral radius per edge (last dissipation pass) */
    /* implicit smoother (LU-SGS): node adjacency in CSR form, flux increments */
    int *adj_start, *adj_node, *adj_edge; /* neighbours of node i: adj_start[i] .. [i+1]-1 */
    double *dw[AEROSERV__NV], *dfx[AEROSERV__NV], *dfy[AEROSERV__NV], *fx0[AEROSERV__NV], *fy0[AEROSERV__NV];
    /* topology */
    const int *edge;                 /* 2 per edge (mesh's) */
    const int *cell_nodes, *cell_type;
    const int *cell_edge;            /* 4 per cell: edge index of side v (v, v+1) (mesh's) */
    const int *bf_nodes;
    int *bf_kind;                    /* aeroserv_bc of each boundary face */
    int *bf_slot;                    /* 2 per face: index in the kind's bnodes list */
    /* geometry: initial, current, stage */
    double *xi, *yi;                 /* initial grid */
    double *x, *y;                   /* current grid (latest stage) */
    double *x0, *y0;                 /* grid at the start of the step */
    double *xs, *ys;                 /* scratch grid for the motion callback */
    double *enx, *eny;               /* edge normals used by the residual */
    double *se;                      /* swept area per edge in the current stage (i -> j) */
    double *vol, *vol0;              /* dual areas: current, step start */
    aeroserv__bnodes wall, far;
    int moving;                      /* grid differs from the initial one */
    /* dual time stepping: previous time level and the areas swept over the previous step */
    double *wm1[AEROSERV__NV];       /* w^{n-1} */
    double *wm2[AEROSERV__NV];       /* w^{n-2}: the start of the inner iterations (dual.c) */
    double dt_prev2;                 /* the step before dt_prev (0: none, or not dual time) */
    double *volm1;                   /* V^{n-1} */
    double *se_prev, *se_now;        /* per edge: S(n-1 -> n), S(n -> n+1) */
    double *sw_prev_wall, *sw_prev_far, *sw_now_wall, *sw_now_far;
    double dt_prev;                  /* previous dual-time step (0: none, next step is BDF1) */
    /* threads (partition.c): chunks of nodes and the phase schedules, fixed by the mesh */
    int threads;                     /* params: 0 = 1 unless OMP_NUM_THREADS is set */
    int nthreads;                    /* threads the loops use (1 with one chunk) */
    int nchunk;
    size_t bandwidth;
    size_t *chunk_off;               /* nchunk + 1 node offsets */
    double *chunk_sum;               /* nchunk partial sums of a reduction (scratch) */
    int *edge_own, *cell_edge_own;   /* edges in schedule order, and the cell-to-edge map */
    int *cell_order;                 /* cells in schedule order */
    aeroserv__sched esched, csched, nsched; /* edges, cells (positions in cell_order), nodes */
    /* loads */
    unsigned char *flap_face;        /* per boundary face: wall face aft of the hinge */
    /* Newton-Krylov inner solver (newton.c), allocated on first use */
    struct aeroserv__nk *nk;
    long krylov_total;               /* GMRES iterations since create */
    long nk_fallbacks;               /* dual steps whose Newton-Krylov solve failed and LU-SGS redid */
    long entropy_redos;              /* dual steps whose converged state lost entropy, redone with the
                                        switch raised (dual.c, docs/theory.md §7.3) */
    double *w_lost[AEROSERV__NV];    /* that state, kept while its step is redone */
    int entropy_fail_inject;         /* test hooks (tests/unit/test_newton.c): the next n checks of a
                                        converged dual step's entropy find it lost; */
    int entropy_redo_fail_inject;    /* the next n redos are allowed one iteration */
    int nk_fail_inject;              /* test hook (tests/unit/test_newton.c): the next n Newton-Krylov
                                        iterations meet a singular ILU pivot */
    /* agglomeration multigrid of the LU-SGS iterations (multigrid.c), built on first use */
    struct aeroserv__mg *mg;
};

/* Flux tensor (x and y fluxes) of a conservative state. */
static inline void aeroserv__flux_xy(double g1, double r, double mx, double my, double e, double fx[4], double fy[4])
{
    double u = mx / r, v = my / r;
    double p = g1 * (e - 0.5 * (mx * u + my * v));
    fx[0] = mx;
    fx[1] = mx * u + p;
    fx[2] = my * u;
    fx[3] = (e + p) * u;
    fy[0] = my;
    fy[1] = mx * v;
    fy[2] = my * v + p;
    fy[3] = (e + p) * v;
}

/* The JST coefficients of an edge from its nodes' switches ni, nj (docs/theory.md §7, §7.1):
 * eps2 = k2 max(ni, nj), eps4 = max(0, k4 - eps2), or with w > 0 the smoothed max and
 * cut-off; e4off = aeroserv__jst_e4_offset(k4, w) keeps eps4 = k4 where eps2 = 0. */
static inline double aeroserv__jst_e4_offset(double k4, double w)
{
    return 0.5 * (sqrt(k4 * k4 + w * w * k4 * k4) - k4);
}
static inline void aeroserv__jst_coeffs(double k2, double k4, double w, double e4off, double ni, double nj, double *e2,
                                        double *e4)
{
    double nu, c4;
    if (w > 0) {
        double dd = ni - nj, dn = w * k4 / k2, d4 = w * k4;
        nu = 0.5 * (ni + nj) + 0.5 * (sqrt(dd * dd + dn * dn) - dn);
        double x = k4 - k2 * nu;
        c4 = 0.5 * (x + sqrt(x * x + d4 * d4)) - e4off;
    } else {
        nu = ni > nj ? ni : nj;
        c4 = k4 - k2 * nu;
    }
    *e2 = k2 * nu;
    *e4 = c4 > 0 ? c4 : 0.0;
}

/* residual.c */
void aeroserv__flow_primitives(aeroserv_flow *f, double *const w[AEROSERV__NV]);
void aeroserv__flow_dissipation(aeroserv_flow *f, double *const w[AEROSERV__NV], double inv_tau);
/* The switch a dual step holds (jst_switch held or extrapolated) into f->nu_held: the pressure
 * switch of w + r (w - wm), the linear extrapolation to the new time level from w = w^n and
 * wm = w^{n-1} (where that state is not physical, w's own); with with_wn, at each node the
 * larger of that and the switch of w. */
void aeroserv__flow_switch_held(aeroserv_flow *f, double *const w[AEROSERV__NV], double *const wm[AEROSERV__NV],
                                double r, int with_wn);
/* f->nu_held raised at each node to the pressure switch of w where that is larger (a step
 * redone after its converged state lost entropy, dual.c). */
void aeroserv__flow_switch_raise(aeroserv_flow *f, double *const w[AEROSERV__NV]);
/* Convective residual minus dissipation into f->res (rate form); grid terms (area form)
 * into f->tmp when inv_tau > 0 (moving grid). */
void aeroserv__flow_residual(aeroserv_flow *f, double *const w[AEROSERV__NV], double inv_tau);
/* aeroserv__flow_dissipation and aeroserv__flow_residual in one pass over the edges (f->dis
 * not written; f->dis[0] used as scratch). */
void aeroserv__flow_residual_jst(aeroserv_flow *f, double *const w[AEROSERV__NV], double inv_tau);
/* Copy a state; RMS of the density residual f->res[0] / V. */
void aeroserv__flow_copy_state(double *const dst[AEROSERV__NV], double *const src[AEROSERV__NV], size_t n);
double aeroserv__flow_rms_density(const aeroserv_flow *f);
/* Check the state: 0 if physical, else the first bad node. */
long aeroserv__flow_find_bad(const aeroserv_flow *f, double *const w[AEROSERV__NV]);
/* The round-off scale S of the density residual of w on the current grid: the RMS over the
 * nodes of (sum over the node's edges of |m_ij| |n_ij| + wall/far-field face terms) / V_i +
 * bdf rho_i, with m_ij the mean momentum of the edge and bdf the sum of the magnitudes of the
 * BDF coefficients over dt (0 for a steady residual). Serial, in node order (the same bits for
 * any thread count); scratch in f->tmp[0..1]. docs/theory.md §7.6. */
double aeroserv__flow_roundoff_scale(aeroserv_flow *f, double *const w[AEROSERV__NV], double bdf);
/* The round-off floor of the convergence tests: factor * DBL_EPSILON * S (S as above, scratch
 * in f->tmp[0..1]); 0 where factor is 0 (the floor off). */
double aeroserv__flow_roundoff_floor(aeroserv_flow *f, double *const w[AEROSERV__NV], double factor, double bdf);
aeroserv_status aeroserv__flow_breakdown(aeroserv_flow *f, long node, double *const w[AEROSERV__NV]);

/* partition.c: the partition (sets edge, cell_edge to the schedule's order), threads to
 * use (1 when one chunk), and the RMS of the density residual summed chunk by chunk. */
aeroserv_status aeroserv__flow_partition(aeroserv_flow *f, const aeroserv__mesh_view *m);
void aeroserv__flow_partition_free(aeroserv_flow *f);
void aeroserv__sched_free(aeroserv__sched *s);
int aeroserv__flow_threads(const aeroserv_flow *f);

/* implicit.c: one LU-SGS iteration (local time steps at `cfl`, relaxation omega); the
 * residual and spectral radii of f->w must be current. Updates f->w. */
aeroserv_status aeroserv__flow_lusgs_alloc(aeroserv_flow *f);
void aeroserv__flow_lusgs_free(aeroserv_flow *f);
void aeroserv__flow_lusgs_update(aeroserv_flow *f, double cfl, double omega, double diag_extra_over_dt);
/* Node adjacency of an edge list in CSR form, each node's neighbours sorted: start (nn + 1),
 * node and eid (2 ne: neighbour and edge). 0, or -1 out of memory. */
int aeroserv__adjacency(size_t nn, size_t ne, const int *edge, int *start, int *node, int *eid);

/* The system an inner iteration solves: the steady residual (dt = 0) or the residual of a
 * dual-time step R* = (ca V w - cb Vn wn + cc Vm1 wm1)/dt + R - G/dt. */
typedef struct aeroserv__flow_sys {
    double dt, ca, cb, cc;
    int grid_terms;          /* moving-grid terms (G, swept areas) present */
    double inv_tau;          /* 1/dt with grid terms, else 0 */
} aeroserv__flow_sys;

/* dual.c: R*(w) into f->res (primitives, spectral radii and dissipation of w updated). */
void aeroserv__flow_eval(aeroserv_flow *f, double *const w[AEROSERV__NV], const aeroserv__flow_sys *sys);

/* newton.c: one Newton-Krylov iteration on f->w. f->res and the spectral radii must be
 * those of f->w (aeroserv__flow_eval). The update is scaled down where it would cut a
 * density or pressure by more than 20 % (stats->update_scale < 1). */
typedef struct aeroserv__nk aeroserv__nk;
typedef struct aeroserv__nk_opts {
    int krylov_max;          /* GMRES iterations (Krylov space size), at most */
    double krylov_tol;       /* relative drop of the linear residual asked */
} aeroserv__nk_opts;
typedef struct aeroserv__nk_stats {
    int krylov;              /* GMRES iterations done */
    double lin_drop;         /* linear residual reached / initial */
    double update_scale;     /* fraction of the Newton update applied */
} aeroserv__nk_stats;
aeroserv_status aeroserv__flow_nk_iterate(aeroserv_flow *f, const aeroserv__flow_sys *sys, double cfl,
                                          const aeroserv__nk_opts *o, aeroserv__nk_stats *st);
/* The Newton-Krylov iterations of a dual-time step are not monotone in the residual: keep
 * the current state as the step's best iterate (allocates the solver on first use), and
 * put the best back into f->w (docs/theory.md §7.1). */
aeroserv_status aeroserv__flow_nk_keep(aeroserv_flow *f, int krylov_max);
void aeroserv__flow_nk_restore(aeroserv_flow *f);
void aeroserv__flow_nk_free(aeroserv_flow *f);
/* For the unit tests: y = A x with the assembled first-order Jacobian of f->w (factor = 0),
 * or y = (ILU(0) of A)^-1 x (factor = 1); vectors interleaved, 4 per node. */
aeroserv_status aeroserv__flow_nk_assemble_check(aeroserv_flow *f, const aeroserv__flow_sys *sys, const double *x,
                                                 double *y, int factor);
/* The first-order residual of w whose Jacobian the assembly is (edge spectral radii frozen
 * at f->lame, the far field's taken from the state wlam), interleaved into out. */
void aeroserv__flow_first_order_residual(aeroserv_flow *f, const aeroserv__flow_sys *sys, double *const w[AEROSERV__NV],
                                         double *const wlam[AEROSERV__NV], double *out);

/* multigrid.c: the coarse levels (agglomerated once from the mesh: at most `levels`, fewer
 * when the mesh runs out of nodes), their geometry summed from the fine level's current one
 * (after every change of the fine metrics), and one coarse-grid correction of f->w after an
 * LU-SGS iteration (V cycle: gamma 1, W cycle: 2). */
typedef struct aeroserv__mg aeroserv__mg;
aeroserv_status aeroserv__flow_mg_build(aeroserv_flow *f, int levels);
void aeroserv__flow_mg_free(aeroserv_flow *f);
void aeroserv__flow_mg_geometry(aeroserv_flow *f);
void aeroserv__flow_mg_correct(aeroserv_flow *f, const aeroserv__flow_sys *sys, double cfl, double omega, int gamma);
int aeroserv__flow_mg_levels(const aeroserv_flow *f);
size_t aeroserv__flow_mg_nodes(const aeroserv_flow *f, int level); /* level 0: the fine mesh */

/* geometry.c */
/* Normals (and swept areas and GCL volumes when `from` is not NULL) at the midpoint of the
 * grids `from` and (x, y); without `from`, plain metrics of (x, y). */
void aeroserv__flow_metrics(aeroserv_flow *f, const double *fx, const double *fy, const double *x,
                            const double *y);

#endif
