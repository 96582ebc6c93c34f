/* Agglomeration multigrid (full approximation storage) for the LU-SGS iterations of the
 * steady and the dual-time solves (docs/theory.md §7.2).
 *
 * Coarse levels agglomerate the dual cells of the level above: a seed node takes its
 * neighbours not yet taken (boundary nodes first, then the rest in node order); a node
 * left alone joins its neighbours' smallest agglomerate. A coarse edge joins two
 * agglomerates that a finer edge joins, with the sum of the finer edges' normals and
 * swept areas; a coarse cell's area and boundary normals are the sums of its finer ones,
 * so a closed set of normals stays closed and uniform flow stays exact on every level.
 *
 * The coarse operator is first order: central fluxes with a scalar (Rusanov) dissipation
 * of 1/2 lambda_IJ, the wall's pressure, a Rusanov far field against the freestream, the
 * grid terms and, in dual time, the physical time derivative a V w / dt (the rest of the
 * BDF terms are constants that the forcing absorbs). A cycle (V or W): restrict the state
 * (area-weighted) and the residual (summed) of the finer level, form the forcing
 * P = sum R_fine - R_coarse(w restricted), smooth R_coarse + P = 0 by LU-SGS, go down,
 * smooth again, and add the change of the coarse state to the finer nodes it holds. At a
 * solution of the fine level the forcing makes the coarse state a fixed point, so the
 * converged answer is that of the fine scheme alone. The coarse levels run serially; their
 * work is independent of the thread count of the fine level. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "flow_internal.h"

#define MG_MAX_LEVELS 8
#define MG_MIN_NODES 32 /* no level of fewer nodes */
#define MG_MAX_CHANGE 0.2 /* a correction changes a node's density and energy by at most this fraction */

typedef struct mg_bnd {
    size_t n;
    int *node;
    double *nx, *ny, *sw;
} mg_bnd;

typedef struct mg_level {
    size_t n, ne;
    int *edge;               /* 2 per edge, i < j */
    double *nx, *ny, *se;    /* sums of the finer edges' normals and swept areas (i -> j) */
    double *vol;
    mg_bnd wall, far;
    /* maps from the finer level */
    int *parent;             /* finer node -> node here */
    int *emap;               /* finer edge -> edge here, -1 inside an agglomerate */
    signed char *esign;      /* +1: the same direction, -1: reversed */
    int *wmap, *fmap;        /* finer wall / far slot -> slot here */
    size_t fine_n, fine_ne;  /* nodes and edges of the finer level */
    /* adjacency, sorted per node (LU-SGS) */
    int *adj_start, *adj_node, *adj_edge;
    /* state and work */
    double *w[AEROSERV__NV], *wr[AEROSERV__NV], *P[AEROSERV__NV], *R[AEROSERV__NV];
    double *dw[AEROSERV__NV], *dfx[AEROSERV__NV], *dfy[AEROSERV__NV], *fx0[AEROSERV__NV], *fy0[AEROSERV__NV];
    double *u, *v, *p, *a, *lam, *lame;
} mg_level;

struct aeroserv__mg {
    int asked;               /* coarse levels asked */
    int nlev;                /* coarse levels built */
    mg_level lev[MG_MAX_LEVELS];
};

/* ---- set-up --------------------------------------------------------------------------- */

static void level_free(mg_level *L)
{
    free(L->edge);
    free(L->nx);
    free(L->ny);
    free(L->se);
    free(L->vol);
    mg_bnd *b[2] = {&L->wall, &L->far};
    for (int s = 0; s < 2; s++) {
        free(b[s]->node);
        free(b[s]->nx);
        free(b[s]->ny);
        free(b[s]->sw);
    }
    free(L->parent);
    free(L->emap);
    free(L->esign);
    free(L->wmap);
    free(L->fmap);
    free(L->adj_start);
    free(L->adj_node);
    free(L->adj_edge);
    for (int c = 0; c < AEROSERV__NV; c++) {
        free(L->w[c]);
        free(L->wr[c]);
        free(L->P[c]);
        free(L->R[c]);
        free(L->dw[c]);
        free(L->dfx[c]);
        free(L->dfy[c]);
        free(L->fx0[c]);
        free(L->fy0[c]);
    }
    free(L->u);
    free(L->v);
    free(L->p);
    free(L->a);
    free(L->lam);
    free(L->lame);
    memset(L, 0, sizeof *L);
}

void aeroserv__flow_mg_free(aeroserv_flow *f)
{
    if (!f->mg) return;
    for (int l = 0; l < f->mg->nlev; l++) level_free(&f->mg->lev[l]);
    free(f->mg);
    f->mg = NULL;
}

/* What a level looks like from below: its topology (for the agglomeration). */
typedef struct topo {
    size_t n, ne;
    const int *edge;
    size_t nw, nf;
    const int *wnode, *fnode;
} topo;

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* Agglomerate the finer level t into L (topology and maps; geometry later). 0, or -1 when
 * out of memory. */
static int agglomerate(const topo *t, mg_level *L)
{
    const size_t n = t->n, ne = t->ne;
    int *start = calloc(n + 1, sizeof *start), *nb = malloc(2 * ne * sizeof *nb), *fill = calloc(n, sizeof *fill);
    int *order = malloc(n * sizeof *order), *size = NULL;
    char *isb = calloc(n, 1);
    L->parent = malloc(n * sizeof *L->parent);
    int ok = start && nb && fill && order && isb && L->parent;
    if (ok) {
        for (size_t k = 0; k < ne; k++) {
            start[t->edge[2 * k] + 1]++;
            start[t->edge[2 * k + 1] + 1]++;
        }
        for (size_t i = 0; i < n; i++) start[i + 1] += start[i];
        for (size_t k = 0; k < ne; k++) {
            int i = t->edge[2 * k], j = t->edge[2 * k + 1];
            nb[start[i] + fill[i]++] = j;
            nb[start[j] + fill[j]++] = i;
        }
        /* boundary nodes first (wall, far field), then the rest, each in node order */
        size_t m = 0;
        for (size_t q = 0; q < t->nw; q++)
            if (!isb[t->wnode[q]]) isb[t->wnode[q]] = 1, order[m++] = t->wnode[q];
        for (size_t q = 0; q < t->nf; q++)
            if (!isb[t->fnode[q]]) isb[t->fnode[q]] = 1, order[m++] = t->fnode[q];
        for (size_t i = 0; i < n; i++)
            if (!isb[i]) order[m++] = (int)i;
        for (size_t i = 0; i < n; i++) L->parent[i] = -1;
        size_t nc = 0;
        for (size_t q = 0; q < n; q++) {
            int s = order[q];
            if (L->parent[s] >= 0) continue;
            int took = 0;
            for (int r = start[s]; r < start[s + 1]; r++)
                if (L->parent[nb[r]] < 0 && (isb[nb[r]] || !isb[s])) took++;
            if (took == 0) continue; /* alone: joins a neighbour below */
            L->parent[s] = (int)nc;
            for (int r = start[s]; r < start[s + 1]; r++)
                if (L->parent[nb[r]] < 0 && (isb[nb[r]] || !isb[s])) L->parent[nb[r]] = (int)nc;
            nc++;
        }
        size = calloc(nc + 1, sizeof *size);
        ok = size != NULL;
        for (size_t i = 0; i < n && ok; i++)
            if (L->parent[i] >= 0) size[L->parent[i]]++;
        for (size_t i = 0; i < n && ok; i++) {
            if (L->parent[i] >= 0) continue;
            int best = -1;
            for (int r = start[i]; r < start[i + 1]; r++) {
                int pj = L->parent[nb[r]];
                if (pj >= 0 && (best < 0 || size[pj] < size[best])) best = pj;
            }
            if (best < 0) best = (int)nc++; /* an isolated node: a cell of its own */
            L->parent[i] = best;
            size[best]++;
        }
        L->n = nc;
        L->fine_n = n;
    }
    /* coarse edges: the distinct pairs of agglomerates that a finer edge joins */
    uint64_t *key = ok ? malloc((ne ? ne : 1) * sizeof *key) : NULL;
    L->emap = ok ? malloc((ne ? ne : 1) * sizeof *L->emap) : NULL;
    L->esign = ok ? malloc(ne ? ne : 1) : NULL;
    ok = ok && key && L->emap && L->esign;
    size_t nk = 0;
    if (ok) {
        for (size_t k = 0; k < ne; k++) {
            uint64_t I = (uint64_t)L->parent[t->edge[2 * k]], J = (uint64_t)L->parent[t->edge[2 * k + 1]];
            if (I == J) continue;
            key[nk++] = I < J ? I * L->n + J : J * L->n + I;
        }
        qsort(key, nk, sizeof *key, cmp_u64);
        size_t u = 0;
        for (size_t q = 0; q < nk; q++)
            if (q == 0 || key[q] != key[u - 1]) key[u++] = key[q];
        L->ne = u;
        L->fine_ne = ne;
        L->edge = malloc((u ? 2 * u : 1) * sizeof *L->edge);
        ok = L->edge != NULL;
        for (size_t q = 0; q < u && ok; q++) {
            L->edge[2 * q] = (int)(key[q] / L->n);
            L->edge[2 * q + 1] = (int)(key[q] % L->n);
        }
        for (size_t k = 0; k < ne && ok; k++) {
            int I = L->parent[t->edge[2 * k]], J = L->parent[t->edge[2 * k + 1]];
            if (I == J) {
                L->emap[k] = -1;
                L->esign[k] = 0;
                continue;
            }
            uint64_t kk = I < J ? (uint64_t)I * L->n + (uint64_t)J : (uint64_t)J * L->n + (uint64_t)I;
            size_t lo = 0, hi = u; /* binary search */
            while (lo + 1 < hi) {
                size_t mid = (lo + hi) / 2;
                if (key[mid] <= kk) lo = mid;
                else hi = mid;
            }
            L->emap[k] = (int)lo;
            L->esign[k] = I < J ? 1 : -1;
        }
    }
    /* boundary slots: one per agglomerate with boundary nodes of the kind */
    const size_t nbk[2] = {t->nw, t->nf};
    const int *bnode[2] = {t->wnode, t->fnode};
    mg_bnd *bl[2] = {&L->wall, &L->far};
    int **bmap[2] = {&L->wmap, &L->fmap};
    int *slot = ok ? malloc((L->n ? L->n : 1) * sizeof *slot) : NULL;
    ok = ok && slot;
    for (int s = 0; s < 2 && ok; s++) {
        for (size_t I = 0; I < L->n; I++) slot[I] = -1;
        *bmap[s] = malloc((nbk[s] ? nbk[s] : 1) * sizeof **bmap[s]);
        bl[s]->node = malloc((nbk[s] ? nbk[s] : 1) * sizeof *bl[s]->node);
        ok = *bmap[s] && bl[s]->node;
        size_t nb2 = 0;
        for (size_t q = 0; q < nbk[s] && ok; q++) {
            int I = L->parent[bnode[s][q]];
            if (slot[I] < 0) {
                slot[I] = (int)nb2;
                bl[s]->node[nb2++] = I;
            }
            (*bmap[s])[q] = slot[I];
        }
        bl[s]->n = nb2;
        bl[s]->nx = calloc(nb2 ? nb2 : 1, sizeof(double));
        bl[s]->ny = calloc(nb2 ? nb2 : 1, sizeof(double));
        bl[s]->sw = calloc(nb2 ? nb2 : 1, sizeof(double));
        ok = ok && bl[s]->nx && bl[s]->ny && bl[s]->sw;
    }
    free(slot);
    free(key);
    free(size);
    free(start);
    free(nb);
    free(fill);
    free(order);
    free(isb);
    return ok ? 0 : -1;
}

/* Arrays of the level's own: geometry, adjacency, state and work. */
static int level_alloc(mg_level *L)
{
    const size_t n = L->n ? L->n : 1, ne = L->ne ? L->ne : 1;
    L->nx = calloc(ne, sizeof(double));
    L->ny = calloc(ne, sizeof(double));
    L->se = calloc(ne, sizeof(double));
    L->lame = calloc(ne, sizeof(double));
    L->vol = calloc(n, sizeof(double));
    L->u = calloc(n, sizeof(double));
    L->v = calloc(n, sizeof(double));
    L->p = calloc(n, sizeof(double));
    L->a = calloc(n, sizeof(double));
    L->lam = calloc(n, sizeof(double));
    int ok = L->nx && L->ny && L->se && L->lame && L->vol && L->u && L->v && L->p && L->a && L->lam;
    for (int c = 0; c < AEROSERV__NV && ok; c++) {
        double **arr[9] = {&L->w[c], &L->wr[c], &L->P[c], &L->R[c], &L->dw[c], &L->dfx[c], &L->dfy[c], &L->fx0[c],
                           &L->fy0[c]};
        for (int q = 0; q < 9; q++) ok &= (*arr[q] = calloc(n, sizeof(double))) != NULL;
    }
    L->adj_start = calloc(n + 1, sizeof(int));
    L->adj_node = malloc(2 * ne * sizeof(int));
    L->adj_edge = malloc(2 * ne * sizeof(int));
    ok = ok && L->adj_start && L->adj_node && L->adj_edge;
    return ok && aeroserv__adjacency(L->n, L->ne, L->edge, L->adj_start, L->adj_node, L->adj_edge) == 0 ? 0 : -1;
}

aeroserv_status aeroserv__flow_mg_build(aeroserv_flow *f, int levels)
{
    if (f->mg && f->mg->asked == levels) return AEROSERV_OK;
    aeroserv__flow_mg_free(f);
    if (levels < 1) return AEROSERV_OK;
    if (levels > MG_MAX_LEVELS) levels = MG_MAX_LEVELS;
    aeroserv__mg *mg = calloc(1, sizeof *mg);
    if (!mg) return aeroserv__fail(&f->err, AEROSERV_ERR_NO_MEMORY, "flow: out of memory (multigrid)");
    f->mg = mg;
    mg->asked = levels;
    topo t = {f->nn, f->ne, f->edge, f->wall.n, f->far.n, f->wall.node, f->far.node};
    for (int l = 0; l < levels; l++) {
        mg_level *L = &mg->lev[l];
        mg->nlev = l + 1;
        if (agglomerate(&t, L) != 0 || level_alloc(L) != 0) {
            aeroserv__flow_mg_free(f);
            return aeroserv__fail(&f->err, AEROSERV_ERR_NO_MEMORY, "flow: out of memory (multigrid)");
        }
        if (L->n < MG_MIN_NODES || L->n * 10 > t.n * 9) { /* too coarse, or it hardly coarsens: stop above it */
            level_free(L);
            mg->nlev = l;
            break;
        }
        t = (topo){L->n, L->ne, L->edge, L->wall.n, L->far.n, L->wall.node, L->far.node};
    }
    return AEROSERV_OK;
}

int aeroserv__flow_mg_levels(const aeroserv_flow *f) { return f->mg ? f->mg->nlev : 0; }

size_t aeroserv__flow_mg_nodes(const aeroserv_flow *f, int level)
{
    if (level == 0) return f->nn;
    return f->mg && level <= f->mg->nlev ? f->mg->lev[level - 1].n : 0;
}

/* ---- geometry of the coarse levels from the fine one ------------------------------------ */

/* The sums into L of the finer level's normals, swept areas and areas. */
static void sum_geometry(mg_level *L, const double *fnx, const double *fny, const double *fse, const double *fvol,
                         const mg_bnd *fw, const mg_bnd *ff)
{
    memset(L->nx, 0, L->ne * sizeof(double));
    memset(L->ny, 0, L->ne * sizeof(double));
    memset(L->se, 0, L->ne * sizeof(double));
    memset(L->vol, 0, L->n * sizeof(double));
    for (size_t k = 0; k < L->fine_ne; k++) {
        int e = L->emap[k];
        if (e < 0) continue;
        double s = L->esign[k];
        L->nx[e] += s * fnx[k];
        L->ny[e] += s * fny[k];
        L->se[e] += s * fse[k];
    }
    for (size_t i = 0; i < L->fine_n; i++) L->vol[L->parent[i]] += fvol[i];
    mg_bnd *cb[2] = {&L->wall, &L->far};
    const mg_bnd *fb[2] = {fw, ff};
    const int *map[2] = {L->wmap, L->fmap};
    for (int s = 0; s < 2; s++) {
        memset(cb[s]->nx, 0, cb[s]->n * sizeof(double));
        memset(cb[s]->ny, 0, cb[s]->n * sizeof(double));
        memset(cb[s]->sw, 0, cb[s]->n * sizeof(double));
        for (size_t q = 0; q < fb[s]->n; q++) {
            int c = map[s][q];
            cb[s]->nx[c] += fb[s]->nx[q];
            cb[s]->ny[c] += fb[s]->ny[q];
            cb[s]->sw[c] += fb[s]->sw[q];
        }
    }
}

void aeroserv__flow_mg_geometry(aeroserv_flow *f)
{
    aeroserv__mg *mg = f->mg;
    if (!mg) return;
    const mg_bnd fw = {f->wall.n, f->wall.node, f->wall.nx, f->wall.ny, f->wall.sw};
    const mg_bnd ff = {f->far.n, f->far.node, f->far.nx, f->far.ny, f->far.sw};
    for (int l = 0; l < mg->nlev; l++) {
        mg_level *L = &mg->lev[l];
        if (l == 0) sum_geometry(L, f->enx, f->eny, f->se, f->vol, &fw, &ff);
        else {
            const mg_level *U = &mg->lev[l - 1];
            sum_geometry(L, U->nx, U->ny, U->se, U->vol, &U->wall, &U->far);
        }
    }
}

/* ---- the coarse operator ------------------------------------------------------------- */

/* R(w) + P of a coarse level into L->R, spectral radii into L->lam, L->lame. */
static void coarse_residual(const aeroserv_flow *f, mg_level *L, const aeroserv__flow_sys *sys)
{
    const size_t n = L->n;
    const double g = f->gamma, g1 = g - 1.0, it = sys->inv_tau;
    double *const *w = L->w;
    double *const *R = L->R;
    for (size_t i = 0; i < n; i++) {
        double ri = 1.0 / w[0][i];
        L->u[i] = w[1][i] * ri;
        L->v[i] = w[2][i] * ri;
        L->p[i] = g1 * (w[3][i] - 0.5 * (w[1][i] * L->u[i] + w[2][i] * L->v[i]));
        L->a[i] = sqrt(fabs(g * L->p[i] * ri));
        L->lam[i] = 0;
        for (int c = 0; c < AEROSERV__NV; c++) R[c][i] = 0;
    }
    const double *u = L->u, *v = L->v, *p = L->p, *a = L->a;
    for (size_t k = 0; k < L->ne; k++) {
        int i = L->edge[2 * k], j = L->edge[2 * k + 1];
        double nx = L->nx[k], ny = L->ny[k];
        double ui = u[i] * nx + v[i] * ny, uj = u[j] * nx + v[j] * ny;
        double un = 0.5 * (ui + uj) - L->se[k] * it;
        double lm = fabs(un) + 0.5 * (a[i] + a[j]) * sqrt(nx * nx + ny * ny);
        L->lame[k] = lm;
        L->lam[i] += lm;
        L->lam[j] += lm;
        double hi = w[3][i] + p[i], hj = w[3][j] + p[j];
        double s = 0.5 * L->se[k] * it, d = 0.5 * lm;
        double fl[4];
        fl[0] = 0.5 * (w[0][i] * ui + w[0][j] * uj) - s * (w[0][i] + w[0][j]) - d * (w[0][j] - w[0][i]);
        fl[1] = 0.5 * (w[1][i] * ui + w[1][j] * uj + (p[i] + p[j]) * nx) - s * (w[1][i] + w[1][j]) -
                d * (w[1][j] - w[1][i]);
        fl[2] = 0.5 * (w[2][i] * ui + w[2][j] * uj + (p[i] + p[j]) * ny) - s * (w[2][i] + w[2][j]) -
                d * (w[2][j] - w[2][i]);
        fl[3] = 0.5 * (hi * ui + hj * uj) - s * (w[3][i] + w[3][j]) - d * (hj - hi);
        for (int c = 0; c < 4; c++) {
            R[c][i] += fl[c];
            R[c][j] -= fl[c];
        }
    }
    for (size_t q = 0; q < L->wall.n; q++) {
        int i = L->wall.node[q];
        double nx = L->wall.nx[q], ny = L->wall.ny[q];
        R[1][i] += p[i] * nx;
        R[2][i] += p[i] * ny;
        R[3][i] += p[i] * L->wall.sw[q] * it;
        L->lam[i] += fabs(u[i] * nx + v[i] * ny - L->wall.sw[q] * it) + a[i] * sqrt(nx * nx + ny * ny);
    }
    /* far field: Rusanov flux between the state and the freestream */
    const double *wf = f->winf;
    const double pf = f->pinf, uf = f->uinf, vf = f->vinf;
    for (size_t q = 0; q < L->far.n; q++) {
        int i = L->far.node[q];
        double nx = L->far.nx[q], ny = L->far.ny[q], sw = L->far.sw[q] * it;
        double ui = u[i] * nx + v[i] * ny, unf = uf * nx + vf * ny;
        double lm = fmax(fabs(ui - sw) + a[i] * sqrt(nx * nx + ny * ny),
                         fabs(unf - sw) + f->ainf * sqrt(nx * nx + ny * ny));
        L->lam[i] += lm;
        double hi = w[3][i] + p[i], hf = wf[3] + pf;
        R[0][i] += 0.5 * (w[0][i] * (ui - sw) + wf[0] * (unf - sw)) - 0.5 * lm * (wf[0] - w[0][i]);
        R[1][i] += 0.5 * (w[1][i] * (ui - sw) + wf[1] * (unf - sw) + (p[i] + pf) * nx) - 0.5 * lm * (wf[1] - w[1][i]);
        R[2][i] += 0.5 * (w[2][i] * (ui - sw) + wf[2] * (unf - sw) + (p[i] + pf) * ny) - 0.5 * lm * (wf[2] - w[2][i]);
        R[3][i] += 0.5 * (hi * ui + hf * unf - (w[3][i] + wf[3]) * sw) - 0.5 * lm * (hf - hi);
    }
    if (sys->dt > 0) {
        const double c = sys->ca / sys->dt;
        for (int q = 0; q < AEROSERV__NV; q++)
            for (size_t i = 0; i < n; i++) R[q][i] += c * L->vol[i] * w[q][i];
    }
}

static void add_forcing(mg_level *L)
{
    for (int c = 0; c < AEROSERV__NV; c++)
        for (size_t i = 0; i < L->n; i++) L->R[c][i] += L->P[c][i];
}

/* One LU-SGS iteration on a coarse level (L->R current), as implicit.c's on the fine one. */
static void coarse_lusgs(const aeroserv_flow *f, mg_level *L, double cfl, double omega, double extra)
{
    const size_t n = L->n;
    const double g1 = f->gamma - 1.0, dfac = 1.0 / cfl + 0.5 * omega;
    double *const *w = L->w;
    for (size_t i = 0; i < n; i++) {
        double fx[4], fy[4];
        aeroserv__flux_xy(g1, w[0][i], w[1][i], w[2][i], w[3][i], fx, fy);
        for (int c = 0; c < 4; c++) {
            L->fx0[c][i] = fx[c];
            L->fy0[c][i] = fy[c];
            L->dw[c][i] = L->dfx[c][i] = L->dfy[c][i] = 0;
        }
    }
    for (int pass = 0; pass < 2; pass++) {
        for (size_t ii = 0; ii < n; ii++) {
            const size_t i = pass == 0 ? ii : n - 1 - ii;
            double acc[4] = {0, 0, 0, 0};
            for (int q = L->adj_start[i]; q < L->adj_start[i + 1]; q++) {
                int j = L->adj_node[q];
                if (pass == 0 ? (size_t)j >= i : (size_t)j <= i) continue;
                int k = L->adj_edge[q];
                double s = L->edge[2 * k] == (int)i ? 1.0 : -1.0;
                double nx = s * L->nx[k], ny = s * L->ny[k], ol = omega * L->lame[k];
                for (int c = 0; c < 4; c++) acc[c] += 0.5 * (L->dfx[c][j] * nx + L->dfy[c][j] * ny - ol * L->dw[c][j]);
            }
            double inv = 1.0 / (dfac * L->lam[i] + extra * L->vol[i]);
            for (int c = 0; c < 4; c++) {
                if (pass == 0) L->dw[c][i] = (-L->R[c][i] - acc[c]) * inv;
                else L->dw[c][i] -= acc[c] * inv;
            }
            double fx[4], fy[4];
            aeroserv__flux_xy(g1, w[0][i] + L->dw[0][i], w[1][i] + L->dw[1][i], w[2][i] + L->dw[2][i],
                              w[3][i] + L->dw[3][i], fx, fy);
            for (int c = 0; c < 4; c++) {
                L->dfx[c][i] = fx[c] - L->fx0[c][i];
                L->dfy[c][i] = fy[c] - L->fy0[c][i];
            }
        }
    }
    for (size_t i = 0; i < n; i++) {
        double r = w[0][i] + L->dw[0][i], mx = w[1][i] + L->dw[1][i], my = w[2][i] + L->dw[2][i];
        double e = w[3][i] + L->dw[3][i];
        if (!(r > 0) || !(g1 * (e - 0.5 * (mx * mx + my * my) / r) > 0)) continue; /* keep a physical state */
        for (int c = 0; c < 4; c++) w[c][i] += L->dw[c][i];
    }
}

/* Restrict the finer state wf (areas vf) and residual rf into L: w, wr, P. */
static void restrict_to(const aeroserv_flow *f, mg_level *L, double *const wf[AEROSERV__NV], const double *vf,
                        double *const rf[AEROSERV__NV], const aeroserv__flow_sys *sys)
{
    for (int c = 0; c < AEROSERV__NV; c++) {
        memset(L->w[c], 0, L->n * sizeof(double));
        memset(L->P[c], 0, L->n * sizeof(double));
        for (size_t i = 0; i < L->fine_n; i++) {
            int I = L->parent[i];
            L->w[c][I] += vf[i] * wf[c][i];
            L->P[c][I] += rf[c][i];
        }
        for (size_t I = 0; I < L->n; I++) L->w[c][I] /= L->vol[I];
        memcpy(L->wr[c], L->w[c], L->n * sizeof(double));
    }
    /* P = sum of the finer residuals - R(w restricted) */
    coarse_residual(f, L, sys);
    for (int c = 0; c < AEROSERV__NV; c++)
        for (size_t I = 0; I < L->n; I++) L->P[c][I] -= L->R[c][I];
}

/* Add the change of L's state to the finer state wf (per node, where it stays physical). */
static void prolong(const aeroserv_flow *f, const mg_level *L, double *const wf[AEROSERV__NV])
{
    const double g1 = f->gamma - 1.0;
    for (size_t i = 0; i < L->fine_n; i++) {
        int I = L->parent[i];
        double d[4], x[4];
        for (int c = 0; c < 4; c++) d[c] = L->w[c][I] - L->wr[c][I];
        double th = 1.0; /* at most MG_MAX_CHANGE of the density and the energy */
        if (fabs(d[0]) > MG_MAX_CHANGE * wf[0][i]) th = MG_MAX_CHANGE * wf[0][i] / fabs(d[0]);
        if (fabs(d[3]) * th > MG_MAX_CHANGE * wf[3][i]) th = MG_MAX_CHANGE * wf[3][i] / fabs(d[3]);
        for (int c = 0; c < 4; c++) x[c] = wf[c][i] + th * d[c];
        if (!(x[0] > 0) || !(g1 * (x[3] - 0.5 * (x[1] * x[1] + x[2] * x[2]) / x[0]) > 0)) continue;
        for (int c = 0; c < 4; c++) wf[c][i] = x[c];
    }
}

/* The cycle at level l, its state restricted and L->R = R(w restricted) (restrict_to):
 * smooth, go down (gamma times), smooth. */
static void cycle_at(const aeroserv_flow *f, aeroserv__mg *mg, int l, const aeroserv__flow_sys *sys, double cfl,
                     double omega, int gamma)
{
    mg_level *L = &mg->lev[l];
    const double extra = sys->dt > 0 ? sys->ca / sys->dt : 0.0;
    add_forcing(L); /* L->R held R(w restricted): with the forcing, the restricted residual */
    coarse_lusgs(f, L, cfl, omega, extra);
    if (l + 1 < mg->nlev) {
        for (int g = 0; g < gamma; g++) {
            coarse_residual(f, L, sys);
            add_forcing(L);
            restrict_to(f, &mg->lev[l + 1], L->w, L->vol, L->R, sys);
            cycle_at(f, mg, l + 1, sys, cfl, omega, gamma);
            prolong(f, &mg->lev[l + 1], L->w);
        }
    }
    coarse_residual(f, L, sys);
    add_forcing(L);
    coarse_lusgs(f, L, cfl, omega, extra);
}

void aeroserv__flow_mg_correct(aeroserv_flow *f, const aeroserv__flow_sys *sys, double cfl, double omega, int gamma)
{
    aeroserv__mg *mg = f->mg;
    if (!mg || mg->nlev < 1) return;
    aeroserv__flow_eval(f, f->w, sys); /* the residual of the smoothed fine state */
    restrict_to(f, &mg->lev[0], f->w, f->vol, f->res, sys);
    cycle_at(f, mg, 0, sys, cfl, omega, gamma);
    prolong(f, &mg->lev[0], f->w);
}
