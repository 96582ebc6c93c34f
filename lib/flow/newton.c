/* Newton-Krylov pseudo-time iterations (docs/theory.md §7.1): each iteration solves, for the
 * residual Rs of the system (steady, or a dual-time step with its BDF terms),
 *   (V/dtau + dRs/dw) dW = -Rs(w)
 * by GMRES, right-preconditioned with a block ILU(0) of the first-order linearisation
 * (Rusanov fluxes with frozen spectral radii, the wall pressure, a Rusanov far field), the
 * products with the full Jacobian (JST, characteristic far field, grid terms) taken
 * matrix-free as finite differences of the residual. Rs is the steady residual, or that of
 * a dual-time step with its BDF terms. The block-sparse pattern is the node graph plus the
 * diagonal, in the node numbering (reverse Cuthill-McKee, mesh.c), one 4x4 block per entry,
 * variables interleaved within a block (the solver's only array-of-structures data).
 *
 * Everything here runs in a fixed order on one thread except the residual evaluations,
 * whose results do not depend on the thread count, so the iterations are bit-identical for
 * any number of threads. */
#include <cblas.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flow_internal.h"

#define NB 4
#define BS 16

struct aeroserv__nk {
    size_t nn, nnz;
    int *rs, *col, *diag;   /* block CSR, columns sorted; diag[i]: position of (i, i) */
    int *epos;              /* per edge k = (i, j): positions of (i, j) and (j, i) */
    double *a;              /* blocks (16 per entry, row major), factored in place */
    double *dinv;           /* inverses of the factored diagonal blocks */
    int *mark;              /* column -> position in the row being factored (scratch) */
    int m;                  /* Krylov space size allocated */
    double *v;              /* (m + 1) basis vectors, 4 nn each */
    double *z, *r0, *rb;    /* preconditioned vector, product, base residual (4 nn) */
    double *h, *g, *cs, *sn, *y;
    double *ws[AEROSERV__NV]; /* perturbed state (structure of arrays) */
    double *ptd;            /* per node: V / dtau of the pseudo time */
    double *best[AEROSERV__NV]; /* the iterate of least residual of a dual-time step (structure of arrays) */
    double w_rms;           /* RMS of the base state (finite-difference step) */
};

void aeroserv__flow_nk_free(aeroserv_flow *f)
{
    aeroserv__nk *k = f->nk;
    if (!k) return;
    free(k->rs);
    free(k->col);
    free(k->diag);
    free(k->epos);
    free(k->a);
    free(k->dinv);
    free(k->mark);
    free(k->v);
    free(k->z);
    free(k->r0);
    free(k->rb);
    free(k->h);
    free(k->g);
    free(k->cs);
    free(k->sn);
    free(k->y);
    for (int c = 0; c < AEROSERV__NV; c++) {
        free(k->ws[c]);
        free(k->best[c]);
    }
    free(k->ptd);
    free(k);
    f->nk = NULL;
}

static aeroserv_status nk_alloc(aeroserv_flow *f, int m)
{
    if (f->nk && f->nk->m >= m) return AEROSERV_OK;
    aeroserv__flow_nk_free(f);
    if (aeroserv__flow_lusgs_alloc(f) != AEROSERV_OK) return f->err.status; /* the adjacency */
    aeroserv__nk *k = calloc(1, sizeof *k);
    if (!k) return aeroserv__fail(&f->err, AEROSERV_ERR_NO_MEMORY, "flow: out of memory (Newton-Krylov)");
    f->nk = k;
    const size_t nn = f->nn, nnz = nn + 2 * f->ne, n4 = NB * nn;
    k->nn = nn;
    k->nnz = nnz;
    k->m = m;
    k->rs = aeroserv__malloc_array(nn + 1, sizeof(int));
    k->col = aeroserv__malloc_array(nnz, sizeof(int));
    k->diag = aeroserv__malloc_array(nn, sizeof(int));
    k->epos = aeroserv__malloc_array(2 * f->ne, sizeof(int));
    k->a = aeroserv__malloc_array(nnz * BS, sizeof(double));
    k->dinv = aeroserv__malloc_array(nn * BS, sizeof(double));
    k->mark = aeroserv__malloc_array(nn, sizeof(int));
    k->v = aeroserv__malloc_array((size_t)(m + 1) * n4, sizeof(double));
    k->z = aeroserv__malloc_array(n4, sizeof(double));
    k->r0 = aeroserv__malloc_array(n4, sizeof(double));
    k->rb = aeroserv__malloc_array(n4, sizeof(double));
    k->h = aeroserv__calloc_array((size_t)(m + 1) * (size_t)m, sizeof(double));
    k->g = aeroserv__calloc_array((size_t)m + 1, sizeof(double));
    k->cs = aeroserv__calloc_array((size_t)m, sizeof(double));
    k->sn = aeroserv__calloc_array((size_t)m, sizeof(double));
    k->y = aeroserv__calloc_array((size_t)m, sizeof(double));
    k->ptd = aeroserv__malloc_array(nn, sizeof(double));
    int ok = k->rs && k->col && k->diag && k->epos && k->a && k->dinv && k->mark && k->v && k->z && k->r0 && k->rb &&
             k->h && k->g && k->cs && k->sn && k->y && k->ptd;
    for (int c = 0; c < AEROSERV__NV && ok; c++)
        ok = (k->ws[c] = aeroserv__malloc_array(nn, sizeof(double))) != NULL &&
             (k->best[c] = aeroserv__malloc_array(nn, sizeof(double))) != NULL;
    if (!ok) {
        aeroserv__flow_nk_free(f);
        return aeroserv__fail(&f->err, AEROSERV_ERR_NO_MEMORY, "flow: out of memory (Newton-Krylov)");
    }
    /* rows: the sorted neighbours with the node itself inserted in order */
    size_t pos = 0;
    for (size_t i = 0; i < nn; i++) {
        k->rs[i] = (int)pos;
        int placed = 0;
        for (int q = f->adj_start[i]; q < f->adj_start[i + 1]; q++) {
            int j = f->adj_node[q];
            if (!placed && j > (int)i) {
                k->diag[i] = (int)pos;
                k->col[pos++] = (int)i;
                placed = 1;
            }
            k->col[pos++] = j;
        }
        if (!placed) {
            k->diag[i] = (int)pos;
            k->col[pos++] = (int)i;
        }
    }
    k->rs[nn] = (int)pos;
    for (size_t i = 0; i < nn; i++) k->mark[i] = -1;
    for (size_t e = 0; e < f->ne; e++) {
        int i = f->edge[2 * e], j = f->edge[2 * e + 1];
        int pij = -1, pji = -1;
        for (int q = k->rs[i]; q < k->rs[i + 1]; q++)
            if (k->col[q] == j) pij = q;
        for (int q = k->rs[j]; q < k->rs[j + 1]; q++)
            if (k->col[q] == i) pji = q;
        k->epos[2 * e] = pij;
        k->epos[2 * e + 1] = pji;
    }
    return AEROSERV_OK;
}

/* d(F.n)/dw of the Euler flux at a state (row major), minus vg |n| I for a moving face. */
static void flux_jacobian(double g1, double r, double mx, double my, double e, double nx, double ny, double vgn,
                          double J[BS])
{
    double u = mx / r, v = my / r;
    double q2 = u * u + v * v, phi = 0.5 * g1 * q2;
    double p = g1 * (e - 0.5 * r * q2), H = (e + p) / r, un = u * nx + v * ny;
    J[0] = -vgn;
    J[1] = nx;
    J[2] = ny;
    J[3] = 0;
    J[4] = nx * phi - u * un;
    J[5] = un + u * nx - g1 * u * nx - vgn;
    J[6] = u * ny - g1 * v * nx;
    J[7] = g1 * nx;
    J[8] = ny * phi - v * un;
    J[9] = v * nx - g1 * u * ny;
    J[10] = un + v * ny - g1 * v * ny - vgn;
    J[11] = g1 * ny;
    J[12] = un * (phi - H);
    J[13] = H * nx - g1 * u * un;
    J[14] = H * ny - g1 * v * un;
    J[15] = (1.0 + g1) * un - vgn;
}

/* The preconditioner's dissipation over the direct-neighbour part of the JST flux
 * derivative. 1.5 compensates what the first-order matrix leaves out (the fourth
 * difference's second neighbours, the spectral radius's derivative): bench/openloop, 15
 * periods, 28.8 -> 11.2 GMRES iterations per step and 23.8-24.8 -> 12.3-13.7 s (docs/theory.md
 * §7.1, with the scan of a factor on each term: 2 on e2 gives 11.1, factors below 1 twice
 * as many or more). */
#define AEROSERV__NK_PC_DISSIPATION 1.5

/* Dissipation coefficient of edge e in the first-order linearisation: the direct-neighbour
 * part of the JST flux derivative, (e2 + e4 (n + 1)) lambda_e with n the larger neighbour
 * count of the two nodes (the 4th difference's coupling to second neighbours dropped),
 * times AEROSERV__NK_PC_DISSIPATION. */
static double edge_dissipation(const aeroserv_flow *f, size_t e)
{
    int i = f->edge[2 * e], j = f->edge[2 * e + 1];
    double e2, e4; /* the exact switches, also for a smoothed residual */
    aeroserv__jst_coeffs(f->k2, f->k4, 0.0, 0.0, f->snum[i], f->snum[j], &e2, &e4);
    int n = f->nnb[i] > f->nnb[j] ? f->nnb[i] : f->nnb[j];
    return AEROSERV__NK_PC_DISSIPATION * (e2 + e4 * (double)(n + 1)) * f->lame[e];
}

/* Spectral radius of far-field half-face q at the state wl (for the Rusanov far field). */
static double far_lambda(const aeroserv_flow *f, double *const wl[AEROSERV__NV], size_t q, double inv_tau)
{
    const int i = f->far.node[q];
    const double nx = f->far.nx[q], ny = f->far.ny[q], g1 = f->gamma - 1.0;
    const double vg = inv_tau > 0 ? f->far.sw[q] * inv_tau : 0.0;
    const double r = wl[0][i], u = wl[1][i] / r, v = wl[2][i] / r;
    const double p = g1 * (wl[3][i] - 0.5 * r * (u * u + v * v));
    return fabs(u * nx + v * ny - vg) + sqrt(fabs(f->gamma * p / r)) * sqrt(nx * nx + ny * ny);
}

/* Euler flux through (nx, ny) relative to a face moving at vg (times its length) of node n. */
static void rel_flux(double g1, double *const w[AEROSERV__NV], int n, double nx, double ny, double vg, double F[4])
{
    const double r = w[0][n], u = w[1][n] / r, v = w[2][n] / r;
    const double p = g1 * (w[3][n] - 0.5 * r * (u * u + v * v)), un = u * nx + v * ny;
    F[0] = r * un - vg * r;
    F[1] = w[1][n] * un + p * nx - vg * w[1][n];
    F[2] = w[2][n] * un + p * ny - vg * w[2][n];
    F[3] = (w[3][n] + p) * un - vg * w[3][n];
}

static inline void badd(double *dst, double s, const double *J, double d)
{
    for (int q = 0; q < BS; q++) dst[q] += s * J[q];
    dst[0] += d;
    dst[5] += d;
    dst[10] += d;
    dst[15] += d;
}

/* The first-order linearisation into k->a: Rusanov edges with the spectral radii of the
 * last dissipation pass (f->lame), the wall pressure, a Rusanov far field against the
 * freestream, grid terms at inv_tau, plus diag_extra[i] I on each diagonal block. */
static void assemble(aeroserv_flow *f, double inv_tau, double time_coef, const double *diag_extra)
{
    aeroserv__nk *k = f->nk;
    const double g1 = f->gamma - 1.0;
    double *const *w = f->w;
    memset(k->a, 0, k->nnz * BS * sizeof(double));
    double Ji[BS], Jj[BS];
    for (size_t e = 0; e < f->ne; e++) {
        int i = f->edge[2 * e], j = f->edge[2 * e + 1];
        double nx = f->enx[e], ny = f->eny[e], hl = edge_dissipation(f, e);
        double vg = inv_tau > 0 ? f->se[e] * inv_tau : 0.0;
        flux_jacobian(g1, w[0][i], w[1][i], w[2][i], w[3][i], nx, ny, vg, Ji);
        flux_jacobian(g1, w[0][j], w[1][j], w[2][j], w[3][j], nx, ny, vg, Jj);
        badd(k->a + (size_t)k->diag[i] * BS, 0.5, Ji, hl);
        badd(k->a + (size_t)k->epos[2 * e] * BS, 0.5, Jj, -hl);
        badd(k->a + (size_t)k->diag[j] * BS, -0.5, Jj, hl);
        badd(k->a + (size_t)k->epos[2 * e + 1] * BS, -0.5, Ji, -hl);
    }
    for (size_t q = 0; q < f->wall.n; q++) {
        int i = f->wall.node[q];
        double r = w[0][i], u = w[1][i] / r, v = w[2][i] / r;
        double dp[4] = {0.5 * g1 * (u * u + v * v), -g1 * u, -g1 * v, g1};
        double *B = k->a + (size_t)k->diag[i] * BS;
        double sw = inv_tau > 0 ? f->wall.sw[q] * inv_tau : 0.0;
        for (int c = 0; c < 4; c++) {
            B[4 + c] += f->wall.nx[q] * dp[c];
            B[8 + c] += f->wall.ny[q] * dp[c];
            B[12 + c] += sw * dp[c];
        }
    }
    for (size_t q = 0; q < f->far.n; q++) {
        int i = f->far.node[q];
        double nx = f->far.nx[q], ny = f->far.ny[q];
        double vg = inv_tau > 0 ? f->far.sw[q] * inv_tau : 0.0;
        double lm = far_lambda(f, w, q, inv_tau);
        flux_jacobian(g1, w[0][i], w[1][i], w[2][i], w[3][i], nx, ny, vg, Ji);
        badd(k->a + (size_t)k->diag[i] * BS, 0.5, Ji, 0.5 * lm);
    }
    for (size_t i = 0; i < f->nn; i++) {
        double d = diag_extra[i] + time_coef * f->vol[i];
        double *B = k->a + (size_t)k->diag[i] * BS;
        B[0] += d;
        B[5] += d;
        B[10] += d;
        B[15] += d;
    }
}

/* Inverse of a 4x4 block by Gauss-Jordan elimination with partial pivoting (inline: a
 * LAPACK call per block costs more than the elimination, docs/theory.md §7.1). */
static int inv4(const double *A, double *X)
{
    double M[4][8];
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            M[r][c] = A[4 * r + c];
            M[r][4 + c] = r == c ? 1.0 : 0.0;
        }
    for (int c = 0; c < 4; c++) {
        int piv = c;
        for (int r = c + 1; r < 4; r++)
            if (fabs(M[r][c]) > fabs(M[piv][c])) piv = r;
        if (!(fabs(M[piv][c]) > 0)) return -1;
        if (piv != c)
            for (int q = 0; q < 8; q++) {
                double t = M[c][q];
                M[c][q] = M[piv][q];
                M[piv][q] = t;
            }
        double id = 1.0 / M[c][c];
        for (int q = 0; q < 8; q++) M[c][q] *= id;
        for (int r = 0; r < 4; r++) {
            if (r == c) continue;
            double s = M[r][c];
            if (s != 0)
                for (int q = 0; q < 8; q++) M[r][q] -= s * M[c][q];
        }
    }
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) X[4 * r + c] = M[r][4 + c];
    return 0;
}

static inline void bmul(const double *A, const double *B, double *C) /* C = A B */
{
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            C[4 * r + c] = A[4 * r] * B[c] + A[4 * r + 1] * B[4 + c] + A[4 * r + 2] * B[8 + c] + A[4 * r + 3] * B[12 + c];
}

static inline void bmv_sub(const double *A, const double *x, double *y) /* y -= A x */
{
    for (int r = 0; r < 4; r++) y[r] -= A[4 * r] * x[0] + A[4 * r + 1] * x[1] + A[4 * r + 2] * x[2] + A[4 * r + 3] * x[3];
}

/* Block ILU(0) in place: lower blocks become L_ik (unit diagonal implied), upper blocks
 * U_ij, dinv the inverses of U_ii. Returns the first row with a singular pivot, or -1. */
static long ilu0(aeroserv__nk *k)
{
    double L[BS], T[BS];
    for (size_t i = 0; i < k->nn; i++) {
        for (int q = k->rs[i]; q < k->rs[i + 1]; q++) k->mark[k->col[q]] = q;
        for (int q = k->rs[i]; q < k->diag[i]; q++) {
            int c = k->col[q];
            double *Aik = k->a + (size_t)q * BS;
            bmul(Aik, k->dinv + (size_t)c * BS, L);
            memcpy(Aik, L, sizeof L);
            for (int p = k->diag[c] + 1; p < k->rs[c + 1]; p++) {
                int t = k->mark[k->col[p]];
                if (t < 0) continue;
                bmul(L, k->a + (size_t)p * BS, T);
                double *Ait = k->a + (size_t)t * BS;
                for (int s = 0; s < BS; s++) Ait[s] -= T[s];
            }
        }
        for (int q = k->rs[i]; q < k->rs[i + 1]; q++) k->mark[k->col[q]] = -1;
        if (inv4(k->a + (size_t)k->diag[i] * BS, k->dinv + i * BS)) return (long)i;
    }
    return -1;
}

/* t -= sum of the blocks q0 .. q1 - 1 of a row times x at their columns. The row's sum is
 * kept in locals: through x the block products would be serialised by possible aliasing
 * (ilu_solve 10-15 % faster, bench/README.md). */
static inline void row_sub(const aeroserv__nk *k, int q0, int q1, const double *x, double t[4])
{
    double t0 = t[0], t1 = t[1], t2 = t[2], t3 = t[3];
    for (int q = q0; q < q1; q++) {
        const double *A = k->a + (size_t)q * BS, *xc = x + NB * (size_t)k->col[q];
        const double x0 = xc[0], x1 = xc[1], x2 = xc[2], x3 = xc[3];
        t0 -= A[0] * x0 + A[1] * x1 + A[2] * x2 + A[3] * x3;
        t1 -= A[4] * x0 + A[5] * x1 + A[6] * x2 + A[7] * x3;
        t2 -= A[8] * x0 + A[9] * x1 + A[10] * x2 + A[11] * x3;
        t3 -= A[12] * x0 + A[13] * x1 + A[14] * x2 + A[15] * x3;
    }
    t[0] = t0;
    t[1] = t1;
    t[2] = t2;
    t[3] = t3;
}

/* x = (LU)^-1 b (x may be b). */
static void ilu_solve(const aeroserv__nk *k, const double *b, double *x)
{
    const size_t nn = k->nn;
    if (x != b) memcpy(x, b, NB * nn * sizeof(double));
    for (size_t i = 0; i < nn; i++) row_sub(k, k->rs[i], k->diag[i], x, x + NB * i);
    for (size_t i = nn; i-- > 0;) {
        double t[4];
        memcpy(t, x + NB * i, sizeof t);
        row_sub(k, k->diag[i] + 1, k->rs[i + 1], x, t);
        const double *D = k->dinv + i * BS;
        for (int r = 0; r < 4; r++) x[NB * i + r] = D[4 * r] * t[0] + D[4 * r + 1] * t[1] + D[4 * r + 2] * t[2] + D[4 * r + 3] * t[3];
    }
}

static double dot(const double *a, const double *b, size_t n) { return cblas_ddot((blasint)n, a, 1, b, 1); }

/* out = J z: the finite-difference directional derivative of R* at f->w (base residual
 * k->rb) plus the pseudo-time diagonal. */
static void jac_vec(aeroserv_flow *f, const aeroserv__flow_sys *sys, const double *z, double *out)
{
    aeroserv__nk *k = f->nk;
    const size_t nn = f->nn;
    double zn = sqrt(dot(z, z, NB * nn));
    if (!(zn > 0)) {
        memset(out, 0, NB * nn * sizeof(double));
        return;
    }
    double eps = 1e-7 * (1.0 + k->w_rms) / (zn / sqrt((double)nn));
    for (size_t i = 0; i < nn; i++)
        for (int c = 0; c < AEROSERV__NV; c++) k->ws[c][i] = f->w[c][i] + eps * z[NB * i + c];
    aeroserv__flow_eval(f, k->ws, sys);
    const double ie = 1.0 / eps;
    for (size_t i = 0; i < nn; i++)
        for (int c = 0; c < AEROSERV__NV; c++)
            out[NB * i + c] = (f->res[c][i] - k->rb[NB * i + c]) * ie + k->ptd[i] * z[NB * i + c];
}

/* GMRES column j: vn = V[j + 1] holds the operator applied to V[j]; orthogonalise it
 * against V[0..j] (modified Gram-Schmidt), normalise it, apply the earlier rotations to
 * column j of H (m columns, row major), make rotation j (k->cs, k->sn) and rotate k->g.
 * Returns the norm of vn before normalising (0: a breakdown, the space is exhausted). */
static double gmres_column(aeroserv__nk *k, double *V, double *H, size_t n4, int m, int j)
{
    double *vn = V + (size_t)(j + 1) * n4;
    for (int i = 0; i <= j; i++) { /* modified Gram-Schmidt */
        double hij = dot(vn, V + (size_t)i * n4, n4);
        H[(size_t)i * (size_t)m + (size_t)j] = hij;
        cblas_daxpy((blasint)n4, -hij, V + (size_t)i * n4, 1, vn, 1);
    }
    double hn = sqrt(dot(vn, vn, n4));
    H[(size_t)(j + 1) * (size_t)m + (size_t)j] = hn;
    if (hn > 0) cblas_dscal((blasint)n4, 1.0 / hn, vn, 1);
    for (int i = 0; i < j; i++) { /* earlier rotations */
        double a = H[(size_t)i * (size_t)m + (size_t)j], b = H[(size_t)(i + 1) * (size_t)m + (size_t)j];
        H[(size_t)i * (size_t)m + (size_t)j] = k->cs[i] * a + k->sn[i] * b;
        H[(size_t)(i + 1) * (size_t)m + (size_t)j] = -k->sn[i] * a + k->cs[i] * b;
    }
    double a = H[(size_t)j * (size_t)m + (size_t)j], b = H[(size_t)(j + 1) * (size_t)m + (size_t)j];
    double rr = hypot(a, b);
    k->cs[j] = rr > 0 ? a / rr : 1.0;
    k->sn[j] = rr > 0 ? b / rr : 0.0;
    H[(size_t)j * (size_t)m + (size_t)j] = rr;
    H[(size_t)(j + 1) * (size_t)m + (size_t)j] = 0;
    k->g[j + 1] = -k->sn[j] * k->g[j];
    k->g[j] = k->cs[j] * k->g[j];
    return hn;
}

/* y of the least-squares problem after j columns: back substitution in H (m columns). */
static void gmres_solve_y(aeroserv__nk *k, const double *H, int m, int j)
{
    for (int i = j - 1; i >= 0; i--) {
        double t = k->g[i];
        for (int q = i + 1; q < j; q++) t -= H[(size_t)i * (size_t)m + (size_t)q] * k->y[q];
        k->y[i] = t / H[(size_t)i * (size_t)m + (size_t)i];
    }
}

/* The pressure of w + s dW (dW interleaved, 4 per node); -1 where the density is not positive. */
static inline double pressure_at(double g1, double r, double mx, double my, double e, const double *z, double s)
{
    double r1 = r + s * z[0], mx1 = mx + s * z[1], my1 = my + s * z[2], e1 = e + s * z[3];
    return r1 > 0 ? g1 * (e1 - 0.5 * (mx1 * mx1 + my1 * my1) / r1) : -1.0;
}

aeroserv_status aeroserv__flow_nk_iterate(aeroserv_flow *f, const aeroserv__flow_sys *sys, double cfl,
                                          const aeroserv__nk_opts *o, aeroserv__nk_stats *st)
{
    const int m = o->krylov_max;
    aeroserv_status s = nk_alloc(f, m);
    if (s != AEROSERV_OK) return s;
    aeroserv__nk *k = f->nk;
    const size_t nn = f->nn, n4 = NB * nn;
    /* f->res, f->lame, f->lam hold Rs(w) and its spectral radii */
    double wn = 0;
    for (int c = 0; c < AEROSERV__NV; c++) wn += dot(f->w[c], f->w[c], nn);
    k->w_rms = sqrt(wn / (double)nn);
    for (size_t i = 0; i < nn; i++) {
        k->ptd[i] = f->lam[i] / cfl;
        for (int c = 0; c < AEROSERV__NV; c++) k->rb[NB * i + c] = f->res[c][i];
    }
    assemble(f, sys->inv_tau, sys->dt > 0 ? sys->ca / sys->dt : 0.0, k->ptd);
    long bad = ilu0(k);
    if (bad < 0 && f->nk_fail_inject > 0) { /* fault injection of the tests */
        f->nk_fail_inject--;
        bad = 0;
    }
    if (bad >= 0)
        return aeroserv__fail(&f->err, AEROSERV_ERR_NOT_CONVERGED, "Newton-Krylov: singular block ILU pivot at node %ld",
                              bad);
    /* GMRES(m), right preconditioned, from dW = 0: r0 = -R* */
    double *V = k->v, *H = k->h;
    /* GMRES works on the rows scaled by 1/V (the norm of the convergence test, R/V), with
     * the preconditioner scaled to match: the operator (J z)/V with z = M^-1 (V v) */
    for (size_t q = 0; q < n4; q++) V[q] = -k->rb[q] / f->vol[q / NB];
    double beta = sqrt(dot(V, V, n4));
    st->krylov = 0;
    st->lin_drop = 1.0;
    if (!(beta > 0)) {
        st->update_scale = 0;
        return AEROSERV_OK;
    }
    cblas_dscal((blasint)n4, 1.0 / beta, V, 1);
    memset(k->g, 0, (size_t)(m + 1) * sizeof(double));
    k->g[0] = beta;
    int j = 0;
    for (; j < m; j++) {
        double *vj = V + (size_t)j * n4, *vn = V + (size_t)(j + 1) * n4;
        for (size_t q = 0; q < n4; q++) k->r0[q] = vj[q] * f->vol[q / NB];
        ilu_solve(k, k->r0, k->z);
        jac_vec(f, sys, k->z, vn);
        for (size_t q = 0; q < n4; q++) vn[q] /= f->vol[q / NB];
        const double hn = gmres_column(k, V, H, n4, m, j);
        st->lin_drop = fabs(k->g[j + 1]) / beta;
        if (st->lin_drop <= o->krylov_tol || !(hn > 0)) {
            j++;
            break;
        }
    }
    st->krylov = j;
    gmres_solve_y(k, H, m, j);
    /* V y: the basis is column major, n4 x j */
    cblas_dgemv(CblasColMajor, CblasNoTrans, (blasint)n4, j, 1.0, V, (blasint)n4, k->y, 1, 0.0, k->r0, 1);
    for (size_t q = 0; q < n4; q++) k->r0[q] *= f->vol[q / NB];
    ilu_solve(k, k->r0, k->z); /* dW = M^-1 V y */
    /* limit the update so that no density or pressure falls by more than 20 % */
    const double g1 = f->gamma - 1.0;
    double scale = 1.0;
    for (size_t i = 0; i < nn; i++) {
        const double *z = k->z + NB * i;
        double r = f->w[0][i], dr = z[0];
        if (dr < -0.2 * r && -0.2 * r / dr < scale) scale = -0.2 * r / dr;
        double mx = f->w[1][i], my = f->w[2][i], e = f->w[3][i];
        double p = g1 * (e - 0.5 * (mx * mx + my * my) / r);
        if (pressure_at(g1, r, mx, my, e, z, 1.0) < 0.8 * p) {
            /* the largest fraction s that keeps p(w + s dW) >= 0.8 p, by bisection on the exact
             * pressure (a linear estimate is far too small where the update changes the
             * momentum much: the kinetic energy is quadratic in s) */
            double lo = 0.0, hi = 1.0;
            for (int b = 0; b < 30; b++) {
                double sf = 0.5 * (lo + hi);
                if (pressure_at(g1, r, mx, my, e, z, sf) >= 0.8 * p) lo = sf;
                else hi = sf;
            }
            if (lo < scale) scale = lo;
        }
    }
    if (!(scale > 0)) scale = 0;
    st->update_scale = scale;
    for (size_t i = 0; i < nn; i++)
        for (int c = 0; c < AEROSERV__NV; c++) f->w[c][i] += scale * k->z[NB * i + c];
    return AEROSERV_OK;
}

aeroserv_status aeroserv__flow_nk_keep(aeroserv_flow *f, int krylov_max)
{
    aeroserv_status s = nk_alloc(f, krylov_max);
    if (s != AEROSERV_OK) return s;
    aeroserv__flow_copy_state(f->nk->best, f->w, f->nn);
    return AEROSERV_OK;
}

void aeroserv__flow_nk_restore(aeroserv_flow *f)
{
    if (f->nk) aeroserv__flow_copy_state(f->w, f->nk->best, f->nn);
}

/* ---- internal checks (tests/unit/test_newton.c) ---- */

aeroserv_status aeroserv__flow_nk_assemble_check(aeroserv_flow *f, const aeroserv__flow_sys *sys, const double *x,
                                                 double *y, int factor)
{
    aeroserv_status s = nk_alloc(f, 2);
    if (s != AEROSERV_OK) return s;
    aeroserv__nk *k = f->nk;
    for (size_t i = 0; i < f->nn; i++) k->ptd[i] = 0;
    assemble(f, sys->inv_tau, sys->dt > 0 ? sys->ca / sys->dt : 0.0, k->ptd);
    if (!factor) { /* y = A x */
        for (size_t i = 0; i < f->nn; i++) {
            double t[4] = {0, 0, 0, 0};
            for (int q = k->rs[i]; q < k->rs[i + 1]; q++) bmv_sub(k->a + (size_t)q * BS, x + NB * (size_t)k->col[q], t);
            for (int c = 0; c < 4; c++) y[NB * i + c] = -t[c];
        }
        return AEROSERV_OK;
    }
    if (ilu0(k) >= 0) return AEROSERV_ERR_NOT_CONVERGED;
    ilu_solve(k, x, y);
    return AEROSERV_OK;
}

/* The first-order residual whose exact Jacobian assemble() builds (spectral radii frozen
 * at f->lame and the far-field ones of the state in f->w): into out (interleaved). */
void aeroserv__flow_first_order_residual(aeroserv_flow *f, const aeroserv__flow_sys *sys, double *const w[AEROSERV__NV],
                                         double *const wlam[AEROSERV__NV], double *out)
{
    const double g1 = f->gamma - 1.0;
    const size_t nn = f->nn;
    memset(out, 0, NB * nn * sizeof(double));
    const double inv_tau = sys->inv_tau;
    for (size_t e = 0; e < f->ne; e++) {
        int i = f->edge[2 * e], j = f->edge[2 * e + 1];
        double nx = f->enx[e], ny = f->eny[e], hl = edge_dissipation(f, e);
        double vg = inv_tau > 0 ? f->se[e] * inv_tau : 0.0;
        double Fi[4], Fj[4];
        rel_flux(g1, w, i, nx, ny, vg, Fi);
        rel_flux(g1, w, j, nx, ny, vg, Fj);
        for (int c = 0; c < 4; c++) {
            double fl = 0.5 * (Fi[c] + Fj[c]) - hl * (w[c][j] - w[c][i]);
            out[NB * (size_t)i + c] += fl;
            out[NB * (size_t)j + c] -= fl;
        }
    }
    for (size_t q = 0; q < f->wall.n; q++) {
        int i = f->wall.node[q];
        double r = w[0][i], u = w[1][i] / r, v = w[2][i] / r;
        double p = g1 * (w[3][i] - 0.5 * r * (u * u + v * v));
        out[NB * (size_t)i + 1] += p * f->wall.nx[q];
        out[NB * (size_t)i + 2] += p * f->wall.ny[q];
        if (inv_tau > 0) out[NB * (size_t)i + 3] += p * f->wall.sw[q] * inv_tau;
    }
    for (size_t q = 0; q < f->far.n; q++) {
        int i = f->far.node[q];
        double nx = f->far.nx[q], ny = f->far.ny[q];
        double vg = inv_tau > 0 ? f->far.sw[q] * inv_tau : 0.0;
        double lm = far_lambda(f, wlam, q, inv_tau), F[4];
        rel_flux(g1, w, i, nx, ny, vg, F);
        for (int c = 0; c < 4; c++) out[NB * (size_t)i + c] += 0.5 * F[c] - 0.5 * lm * (f->winf[c] - w[c][i]);
    }
    if (sys->dt > 0)
        for (size_t i = 0; i < nn; i++)
            for (int c = 0; c < 4; c++) out[NB * i + c] += sys->ca / sys->dt * f->vol[i] * w[c][i];
}

/* ---- measurement hooks (bench/petsc_compare: this solver against PETSc) ---- */

/* declared here, not in flow_internal.h: only bench/petsc_compare/dump_system.c uses them */
aeroserv_status aeroserv__flow_nk_dump(aeroserv_flow *f, const aeroserv__flow_sys *sys, double cfl, const char *path);
aeroserv_status aeroserv__nk_bench_solve(size_t nn, const int *rs, const int *col, const double *a, const double *b,
                                         int m, double tol, int reps, double (*now)(void), double sec[4], double *x,
                                         int *iters, double *drop);

/* Writes the block system of a Newton-Krylov iteration at f->w and pseudo-time CFL number
 * cfl as GMRES sees it: the first-order matrix A (pseudo-time and physical-time diagonals
 * included) and the right-hand side -R*, both rows scaled by 1/V_i. f->res and the spectral
 * radii must be those of f->w, as for aeroserv__flow_nk_iterate. Binary, native byte order:
 * int64 n (nodes), int64 nnz (blocks), int32 row_start[n + 1], int32 col[nnz] (sorted, the
 * node numbering), double blocks[16 nnz] (4x4, row major), double rhs[4 n] (interleaved). */
aeroserv_status aeroserv__flow_nk_dump(aeroserv_flow *f, const aeroserv__flow_sys *sys, double cfl, const char *path)
{
    aeroserv_status s = nk_alloc(f, f->nk ? f->nk->m : 2);
    if (s != AEROSERV_OK) return s;
    aeroserv__nk *k = f->nk;
    const size_t nn = f->nn;
    for (size_t i = 0; i < nn; i++) k->ptd[i] = f->lam[i] / cfl;
    assemble(f, sys->inv_tau, sys->dt > 0 ? sys->ca / sys->dt : 0.0, k->ptd);
    FILE *fp = fopen(path, "wb");
    if (!fp) return aeroserv__fail(&f->err, AEROSERV_ERR_IO, "Newton-Krylov dump: cannot open %s", path);
    int64_t hdr[2] = {(int64_t)nn, (int64_t)k->nnz};
    int ok = fwrite(hdr, sizeof hdr, 1, fp) == 1 && fwrite(k->rs, sizeof(int), nn + 1, fp) == nn + 1 &&
             fwrite(k->col, sizeof(int), k->nnz, fp) == k->nnz;
    double blk[BS], rhs[NB];
    for (size_t i = 0; i < nn && ok; i++)
        for (int q = k->rs[i]; q < k->rs[i + 1] && ok; q++) {
            for (int c = 0; c < BS; c++) blk[c] = k->a[(size_t)q * BS + (size_t)c] / f->vol[i];
            ok = fwrite(blk, sizeof blk, 1, fp) == 1;
        }
    for (size_t i = 0; i < nn && ok; i++) {
        for (int c = 0; c < NB; c++) rhs[c] = -f->res[c][i] / f->vol[i];
        ok = fwrite(rhs, sizeof rhs, 1, fp) == 1;
    }
    if (fclose(fp) != 0) ok = 0;
    return ok ? AEROSERV_OK : aeroserv__fail(&f->err, AEROSERV_ERR_IO, "Newton-Krylov dump: cannot write %s", path);
}

static void bench_matvec(size_t nn, const int *rs, const int *col, const double *a, const double *x, double *y)
{
    for (size_t i = 0; i < nn; i++) { /* y = A x */
        double t[4] = {0, 0, 0, 0};
        for (int q = rs[i]; q < rs[i + 1]; q++) bmv_sub(a + (size_t)q * BS, x + NB * (size_t)col[q], t);
        for (int c = 0; c < 4; c++) y[NB * i + c] = -t[c];
    }
}

/* This file's block ILU(0) and GMRES(m) on an explicit system A x = b as the dump above
 * writes it: GMRES as in aeroserv__flow_nk_iterate (right preconditioned, from x = 0, one
 * cycle of at most m iterations, modified Gram-Schmidt, stops at |r| <= tol |b|) with the
 * matrix-free product replaced by the product with A. reps factorisations (each from a copy
 * of A, the copy timed apart), reps solves, then reps applications of the ILU alone and
 * reps products with A alone, timed with now(): sec[0] seconds per factorisation, sec[1]
 * per solve, sec[2] per ILU application, sec[3] per product. x: the solution; *iters, *drop: GMRES iterations and
 * the residual drop GMRES reports. AEROSERV_ERR_NOT_CONVERGED on a singular pivot. */
aeroserv_status aeroserv__nk_bench_solve(size_t nn, const int *rs, const int *col, const double *a, const double *b,
                                         int m, double tol, int reps, double (*now)(void), double sec[4], double *x,
                                         int *iters, double *drop)
{
    aeroserv__nk k;
    memset(&k, 0, sizeof k);
    const size_t nnz = (size_t)rs[nn], n4 = NB * nn;
    k.nn = nn;
    k.nnz = nnz;
    k.rs = (int *)rs;
    k.col = (int *)col;
    k.diag = aeroserv__malloc_array(nn, sizeof(int));
    k.a = aeroserv__malloc_array(nnz * BS, sizeof(double));
    k.dinv = aeroserv__malloc_array(nn * BS, sizeof(double));
    k.mark = aeroserv__malloc_array(nn, sizeof(int));
    double *V = aeroserv__malloc_array((size_t)(m + 1) * n4, sizeof(double)), *z = aeroserv__malloc_array(n4, sizeof(double));
    double *H = aeroserv__calloc_array((size_t)(m + 1) * (size_t)m, sizeof(double));
    double *g = aeroserv__calloc_array((size_t)m + 1, sizeof(double)), *cs = aeroserv__calloc_array((size_t)m, sizeof(double));
    double *sn = aeroserv__calloc_array((size_t)m, sizeof(double)), *y = aeroserv__calloc_array((size_t)m, sizeof(double));
    k.g = g;
    k.cs = cs;
    k.sn = sn;
    k.y = y;
    aeroserv_status st = AEROSERV_ERR_NO_MEMORY;
    if (!k.diag || !k.a || !k.dinv || !k.mark || !V || !z || !H || !g || !cs || !sn || !y || reps < 1) goto out;
    st = AEROSERV_ERR_NOT_CONVERGED;
    for (size_t i = 0; i < nn; i++) {
        k.diag[i] = -1;
        k.mark[i] = -1;
        for (int q = rs[i]; q < rs[i + 1]; q++)
            if (col[q] == (int)i) k.diag[i] = q;
        if (k.diag[i] < 0) goto out;
    }
    double t0 = now();
    for (int r = 0; r < reps; r++) memcpy(k.a, a, nnz * BS * sizeof(double));
    double t1 = now();
    for (int r = 0; r < reps; r++) {
        memcpy(k.a, a, nnz * BS * sizeof(double));
        if (ilu0(&k) >= 0) goto out;
    }
    double t2 = now();
    sec[0] = ((t2 - t1) - (t1 - t0)) / reps;
    const double beta = sqrt(dot(b, b, n4));
    int j = 0;
    for (int r = 0; r < reps; r++) {
        memcpy(V, b, n4 * sizeof(double));
        cblas_dscal((blasint)n4, 1.0 / beta, V, 1);
        memset(g, 0, (size_t)(m + 1) * sizeof(double));
        g[0] = beta;
        *drop = 1.0;
        for (j = 0; j < m; j++) {
            double *vn = V + (size_t)(j + 1) * n4;
            ilu_solve(&k, V + (size_t)j * n4, z);
            bench_matvec(nn, rs, col, a, z, vn);
            const double hn = gmres_column(&k, V, H, n4, m, j);
            *drop = fabs(g[j + 1]) / beta;
            if (*drop <= tol || !(hn > 0)) {
                j++;
                break;
            }
        }
        gmres_solve_y(&k, H, m, j);
        cblas_dgemv(CblasColMajor, CblasNoTrans, (blasint)n4, j, 1.0, V, (blasint)n4, y, 1, 0.0, z, 1);
        ilu_solve(&k, z, x);
    }
    double t3 = now();
    sec[1] = (t3 - t2) / reps;
    for (int r = 0; r < reps; r++) ilu_solve(&k, b, z);
    double t4 = now();
    sec[2] = (t4 - t3) / reps;
    for (int r = 0; r < reps; r++) bench_matvec(nn, rs, col, a, b, z);
    sec[3] = (now() - t4) / reps;
    *iters = j;
    st = AEROSERV_OK;
out:
    free(k.diag);
    free(k.a);
    free(k.dinv);
    free(k.mark);
    free(V);
    free(z);
    free(H);
    free(g);
    free(cs);
    free(sn);
    free(y);
    return st;
}
