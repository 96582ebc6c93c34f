/* Matrix-free LU-SGS implicit smoother for steady solves (after Jameson & Yoon, and Luo,
 * Baum & Loehner's edge-based form): the JST residual on the right, a first-order
 * Rusanov-type linearisation on the left,
 *   (D + L) D^-1 (D + U) dW = -R,   D_i = V_i/dt_i + omega/2 sum_j lambda_ij (+ c V_i/dt for
 *   the physical time derivative of dual time stepping),
 *   L, U: 1/2 (dF_j . n_ij - omega lambda_ij dW_j) over neighbours j < i, j > i,
 * with dF_j = F(w_j + dW_j) - F(w_j) evaluated exactly (no Jacobian is stored). The sweeps
 * follow the node numbering, which the reverse Cuthill-McKee renumbering makes local. */
#include <stdlib.h>
#include <string.h>

#include "flow_internal.h"

void aeroserv__flow_lusgs_free(aeroserv_flow *f)
{
    free(f->adj_start);
    free(f->adj_node);
    free(f->adj_edge);
    f->adj_start = f->adj_node = f->adj_edge = NULL;
    for (int c = 0; c < AEROSERV__NV; c++) {
        free(f->dw[c]);
        free(f->dfx[c]);
        free(f->dfy[c]);
        free(f->fx0[c]);
        free(f->fy0[c]);
        f->dw[c] = f->dfx[c] = f->dfy[c] = f->fx0[c] = f->fy0[c] = NULL;
    }
}

aeroserv_status aeroserv__flow_lusgs_alloc(aeroserv_flow *f)
{
    if (f->adj_start) return AEROSERV_OK;
    const size_t nn = f->nn, ne = f->ne;
    f->adj_start = aeroserv__calloc_array(nn + 1, sizeof(int));
    f->adj_node = aeroserv__malloc_array(2 * ne, sizeof(int));
    f->adj_edge = aeroserv__malloc_array(2 * ne, sizeof(int));
    int ok = f->adj_start && f->adj_node && f->adj_edge;
    for (int c = 0; c < AEROSERV__NV && ok; c++) {
        ok &= (f->dw[c] = aeroserv__calloc_array(nn, sizeof(double))) != NULL;
        ok &= (f->dfx[c] = aeroserv__calloc_array(nn, sizeof(double))) != NULL;
        ok &= (f->dfy[c] = aeroserv__calloc_array(nn, sizeof(double))) != NULL;
        ok &= (f->fx0[c] = aeroserv__calloc_array(nn, sizeof(double))) != NULL;
        ok &= (f->fy0[c] = aeroserv__calloc_array(nn, sizeof(double))) != NULL;
    }
    if (!ok) {
        aeroserv__flow_lusgs_free(f);
        return aeroserv__fail(&f->err, AEROSERV_ERR_NO_MEMORY, "flow: out of memory (implicit smoother)");
    }
    if (aeroserv__adjacency(nn, ne, f->edge, f->adj_start, f->adj_node, f->adj_edge) != 0) {
        aeroserv__flow_lusgs_free(f);
        return aeroserv__fail(&f->err, AEROSERV_ERR_NO_MEMORY, "flow: out of memory (implicit smoother)");
    }
    return AEROSERV_OK;
}

int aeroserv__adjacency(size_t nn, size_t ne, const int *edge, int *start, int *node, int *eid)
{
    int *fill = aeroserv__calloc_array(nn ? nn : 1, sizeof(int));
    if (!fill) return -1;
    memset(start, 0, (nn + 1) * sizeof *start);
    for (size_t k = 0; k < ne; k++) {
        start[edge[2 * k] + 1]++;
        start[edge[2 * k + 1] + 1]++;
    }
    for (size_t i = 0; i < nn; i++) start[i + 1] += start[i];
    for (size_t k = 0; k < ne; k++) {
        int i = edge[2 * k], j = edge[2 * k + 1];
        int pi = start[i] + fill[i]++, pj = start[j] + fill[j]++;
        node[pi] = j;
        eid[pi] = (int)k;
        node[pj] = i;
        eid[pj] = (int)k;
    }
    /* each node's list sorted by neighbour (insertion sort: a handful of entries) */
    for (size_t i = 0; i < nn; i++) {
        for (int q = start[i] + 1; q < start[i + 1]; q++) {
            int jn = node[q], ke = eid[q], t = q;
            while (t > start[i] && node[t - 1] > jn) {
                node[t] = node[t - 1];
                eid[t] = eid[t - 1];
                t--;
            }
            node[t] = jn;
            eid[t] = ke;
        }
    }
    free(fill);
    return 0;
}

/* Forward-sweep update of node i: dW*_i from the lower neighbours already swept. */
static inline void forward_node(aeroserv_flow *f, size_t i, double g1, double dfac, double omega, double extra)
{
    double *const *w = f->w;
    double rhs[4] = {-f->res[0][i], -f->res[1][i], -f->res[2][i], -f->res[3][i]};
    for (int q = f->adj_start[i]; q < f->adj_start[i + 1]; q++) {
        int j = f->adj_node[q];
        if ((size_t)j >= i) break; /* sorted: the rest are upper neighbours */
        int k = f->adj_edge[q];
        double s = f->edge[2 * k] == (int)i ? 1.0 : -1.0; /* n_ij = s n_k */
        double nx = s * f->enx[k], ny = s * f->eny[k], ol = omega * f->lame[k];
        for (int c = 0; c < 4; c++) rhs[c] -= 0.5 * (f->dfx[c][j] * nx + f->dfy[c][j] * ny - ol * f->dw[c][j]);
    }
    double inv = 1.0 / (dfac * f->lam[i] + extra * f->vol[i]);
    double fx[4], fy[4];
    for (int c = 0; c < 4; c++) f->dw[c][i] = rhs[c] * inv;
    aeroserv__flux_xy(g1, w[0][i] + f->dw[0][i], w[1][i] + f->dw[1][i], w[2][i] + f->dw[2][i], w[3][i] + f->dw[3][i], fx, fy);
    for (int c = 0; c < 4; c++) {
        f->dfx[c][i] = fx[c] - f->fx0[c][i];
        f->dfy[c][i] = fy[c] - f->fy0[c][i];
    }
}

/* Backward-sweep update of node i from its upper neighbours. */
static inline void backward_node(aeroserv_flow *f, size_t i, double g1, double dfac, double omega, double extra)
{
    double *const *w = f->w;
    double acc[4] = {0, 0, 0, 0};
    for (int q = f->adj_start[i + 1] - 1; q >= f->adj_start[i]; q--) {
        int j = f->adj_node[q];
        if ((size_t)j <= i) break;
        int k = f->adj_edge[q];
        double s = f->edge[2 * k] == (int)i ? 1.0 : -1.0;
        double nx = s * f->enx[k], ny = s * f->eny[k], ol = omega * f->lame[k];
        for (int c = 0; c < 4; c++) acc[c] += 0.5 * (f->dfx[c][j] * nx + f->dfy[c][j] * ny - ol * f->dw[c][j]);
    }
    double inv = 1.0 / (dfac * f->lam[i] + extra * f->vol[i]);
    double fx[4], fy[4];
    for (int c = 0; c < 4; c++) f->dw[c][i] -= acc[c] * inv;
    aeroserv__flux_xy(g1, w[0][i] + f->dw[0][i], w[1][i] + f->dw[1][i], w[2][i] + f->dw[2][i], w[3][i] + f->dw[3][i], fx, fy);
    for (int c = 0; c < 4; c++) {
        f->dfx[c][i] = fx[c] - f->fx0[c][i];
        f->dfy[c][i] = fy[c] - f->fy0[c][i];
    }
}

/* The sweeps follow the node chunks of the thread partition (partition.c): forward over
 * the even chunks, then the odd ones; backward over the odd chunks, then the even ones,
 * each chunk in node order (backward: reverse order). A neighbour in a chunk not yet swept
 * contributes its value so far (zero in the forward sweep, the forward value in the
 * backward sweep), so the chunks of a phase are independent and the result does not
 * depend on the thread count. One chunk is the plain symmetric Gauss-Seidel sweep. */
void aeroserv__flow_lusgs_update(aeroserv_flow *f, double cfl, double omega, double extra)
{
    const size_t nn = f->nn;
    const double g1 = f->gamma - 1.0;
    const double dfac = 1.0 / cfl + 0.5 * omega;
    double *const *w = f->w;
    const aeroserv__sched *ns = &f->nsched;
    const int nt = aeroserv__flow_threads(f);
    (void)nt;
    AEROSERV__OMP(omp parallel num_threads(nt))
    {
        AEROSERV__OMP(omp for schedule(static))
        for (size_t i = 0; i < nn; i++) {
            double fx[4], fy[4];
            aeroserv__flux_xy(g1, w[0][i], w[1][i], w[2][i], w[3][i], fx, fy);
            for (int c = 0; c < 4; c++) {
                f->fx0[c][i] = fx[c];
                f->fy0[c][i] = fy[c];
                f->dw[c][i] = f->dfx[c][i] = f->dfy[c][i] = 0;
            }
        }
        for (int ph = 0; ph < ns->nphase; ph++) {
            AEROSERV__PHASE_FOR(ns, ph, r, i) forward_node(f, i, g1, dfac, omega, extra);
        }
        for (int ph = ns->nphase - 1; ph >= 0; ph--) {
            AEROSERV__OMP(omp for schedule(static))
            for (int r = ns->first[ph]; r < ns->first[ph + 1]; r++)
                for (size_t ii = ns->hi[r]; ii-- > ns->lo[r];) backward_node(f, ii, g1, dfac, omega, extra);
        }
        AEROSERV__OMP(omp for schedule(static))
        for (size_t i = 0; i < nn; i++)
            for (int c = 0; c < 4; c++) w[c][i] += f->dw[c][i];
    }
}
