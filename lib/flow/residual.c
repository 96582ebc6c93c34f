/* Edge-based residual: central convective fluxes, JST dissipation, wall and
 * characteristic far-field boundaries, ALE grid terms. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "flow_internal.h"

void aeroserv__flow_primitives(aeroserv_flow *f, double *const w[AEROSERV__NV])
{
    const double g1 = f->gamma - 1.0, g = f->gamma;
    const double *r = w[0], *mx = w[1], *my = w[2], *e = w[3];
    double *u = f->u, *v = f->v, *p = f->p, *a = f->a;
    const size_t nn = f->nn;
    const int nt = aeroserv__flow_threads(f);
    (void)nt;
    AEROSERV__OMP(omp parallel for num_threads(nt) schedule(static))
    for (size_t i = 0; i < nn; i++) {
        double ri = 1.0 / r[i];
        u[i] = mx[i] * ri;
        v[i] = my[i] * ri;
        p[i] = g1 * (e[i] - 0.5 * (mx[i] * u[i] + my[i] * v[i]));
        a[i] = sqrt(fabs(g * p[i] * ri));
    }
}

/* One edge's share of the pressure switch sums: num_i = sum (p_j - p_i), den_i = sum (p_j + p_i). */
static inline void switch_edge(const double *p, int i, int j, double *num, double *den)
{
    double dp = p[j] - p[i], sp = p[j] + p[i];
    num[i] += dp;
    num[j] -= dp;
    den[i] += sp;
    den[j] += sp;
}

/* The JST edge data shared by the passes below (pointers into the flow, w and scratch). */
typedef struct jst_view {
    const int *ed;
    const double *p, *u, *v, *a, *nx, *ny, *se;
    const double *w0, *w1, *w2, *w3;
    double *h, *sn, *sd, *lam, *lame, *l0, *l1, *l2, *l3; /* h: rho H, written by jst_laplacians */
    double k2, k4, sw, e4off, inv_tau;
} jst_view;

static jst_view jst_view_of(aeroserv_flow *f, double *const w[AEROSERV__NV], double *h, double inv_tau)
{
    const double sw = f->k2 > 0 ? f->jst_smooth : 0.0;
    return (jst_view){.ed = f->edge, .p = f->p, .u = f->u, .v = f->v, .a = f->a, .nx = f->enx, .ny = f->eny,
                      .se = f->se, .w0 = w[0], .w1 = w[1], .w2 = w[2], .w3 = w[3], .h = h, .sn = f->snum,
                      .sd = f->sden, .lam = f->lam, .lame = f->lame, .l0 = f->lap[0], .l1 = f->lap[1],
                      .l2 = f->lap[2], .l3 = f->lap[3], .k2 = f->k2, .k4 = f->k4, .sw = sw,
                      .e4off = aeroserv__jst_e4_offset(f->k4, sw), .inv_tau = inv_tau};
}

/* First JST pass, inside a parallel region (orphaned work-sharing): rho H into h, the
 * undivided Laplacians, the pressure switch (the state's, or the held one) into sn, lam
 * cleared. */
static void jst_laplacians(aeroserv_flow *f, const jst_view *j)
{
    double *h = j->h;
    const size_t nn = f->nn;
    const int *ed = j->ed;
    const double *p = j->p, *w0 = j->w0, *w1 = j->w1, *w2 = j->w2, *w3 = j->w3;
    double *sn = j->sn, *sd = j->sd, *lam = j->lam, *l0 = j->l0, *l1 = j->l1, *l2 = j->l2, *l3 = j->l3;
    const double *nu_held = f->nu_held;
    const int hold = f->nu_hold;
    const aeroserv__sched *es = &f->esched;
    AEROSERV__OMP(omp for schedule(static))
    for (size_t i = 0; i < nn; i++) {
        sn[i] = sd[i] = lam[i] = 0;
        l0[i] = l1[i] = l2[i] = l3[i] = 0;
        h[i] = w3[i] + p[i];
    }
    for (int ph = 0; ph < es->nphase; ph++) {
        AEROSERV__PHASE_FOR(es, ph, r, k) {
            int i = ed[2 * k], jj = ed[2 * k + 1];
            if (!hold) switch_edge(p, i, jj, sn, sd); /* a held switch needs no sums */
            double d0 = w0[jj] - w0[i], d1 = w1[jj] - w1[i], d2 = w2[jj] - w2[i], d3 = h[jj] - h[i];
            l0[i] += d0; l0[jj] -= d0;
            l1[i] += d1; l1[jj] -= d1;
            l2[i] += d2; l2[jj] -= d2;
            l3[i] += d3; l3[jj] -= d3;
        }
    }
    AEROSERV__OMP(omp for schedule(static))
    for (size_t i = 0; i < nn; i++) sn[i] = hold ? nu_held[i] : fabs(sn[i]) / sd[i];
}

/* The JST dissipative flux d of edge k = (i, j) (blended 2nd/4th differences scaled by the
 * edge spectral radius, stored in lame[k] and summed into lam). */
static inline void jst_edge(const jst_view *j, size_t k, int i, int jj, double d[4])
{
    const double nx = j->nx[k], ny = j->ny[k];
    double un = 0.5 * ((j->u[i] + j->u[jj]) * nx + (j->v[i] + j->v[jj]) * ny);
    if (j->inv_tau > 0) un -= j->se[k] * j->inv_tau;
    double lm = fabs(un) + 0.5 * (j->a[i] + j->a[jj]) * sqrt(nx * nx + ny * ny);
    j->lam[i] += lm;
    j->lam[jj] += lm;
    j->lame[k] = lm;
    double e2, e4;
    aeroserv__jst_coeffs(j->k2, j->k4, j->sw, j->e4off, j->sn[i], j->sn[jj], &e2, &e4);
    e2 *= lm;
    e4 *= lm;
    d[0] = e2 * (j->w0[jj] - j->w0[i]) - e4 * (j->l0[jj] - j->l0[i]);
    d[1] = e2 * (j->w1[jj] - j->w1[i]) - e4 * (j->l1[jj] - j->l1[i]);
    d[2] = e2 * (j->w2[jj] - j->w2[i]) - e4 * (j->l2[jj] - j->l2[i]);
    d[3] = e2 * (j->h[jj] - j->h[i]) - e4 * (j->l3[jj] - j->l3[i]);
}

/* The boundary nodes' shares of the spectral-radius sums. */
static void boundary_lambda(aeroserv_flow *f, double inv_tau)
{
    const double *u = f->u, *v = f->v, *a = f->a;
    double *lam = f->lam;
    const aeroserv__bnodes *bl[2] = {&f->wall, &f->far};
    for (int s = 0; s < 2; s++) {
        const aeroserv__bnodes *b = bl[s];
        for (size_t q = 0; q < b->n; q++) {
            int i = b->node[q];
            double nx = b->nx[q], ny = b->ny[q];
            double un = u[i] * nx + v[i] * ny;
            if (inv_tau > 0) un -= b->sw[q] * inv_tau;
            lam[i] += fabs(un) + a[i] * sqrt(nx * nx + ny * ny);
        }
    }
}

/* JST: pressure switch, undivided Laplacians (energy as rho H), blended 2nd/4th
 * differences scaled by the edge spectral radius. Also the spectral-radius sums for the
 * local time step. Needs the primitives of w. */
void aeroserv__flow_dissipation(aeroserv_flow *f, double *const w[AEROSERV__NV], double inv_tau)
{
    const size_t nn = f->nn;
    const int *ed = f->edge;
    const jst_view j = jst_view_of(f, w, f->tmp[3], inv_tau); /* rho H into tmp[3] (scratch) */
    double *D0 = f->dis[0], *D1 = f->dis[1], *D2 = f->dis[2], *D3 = f->dis[3];
    const aeroserv__sched *es = &f->esched;
    const int nt = aeroserv__flow_threads(f);
    (void)nt;
    AEROSERV__OMP(omp parallel num_threads(nt))
    {
        jst_laplacians(f, &j);
        AEROSERV__OMP(omp for schedule(static))
        for (size_t i = 0; i < nn; i++) D0[i] = D1[i] = D2[i] = D3[i] = 0;
        for (int ph = 0; ph < es->nphase; ph++) {
            AEROSERV__PHASE_FOR(es, ph, r, k) {
                int i = ed[2 * k], jj = ed[2 * k + 1];
                double d[4];
                jst_edge(&j, k, i, jj, d);
                D0[i] += d[0]; D0[jj] -= d[0];
                D1[i] += d[1]; D1[jj] -= d[1];
                D2[i] += d[2]; D2[jj] -= d[2];
                D3[i] += d[3]; D3[jj] -= d[3];
            }
        }
    }
    boundary_lambda(f, inv_tau);
}

/* The held switch into f->nu_held (aeroserv__flow_switch_held), or with raise, f->nu_held
 * raised to it where it is larger. */
static void switch_of(aeroserv_flow *f, double *const w[AEROSERV__NV], double *const wm[AEROSERV__NV], double r,
                      int with_wn, int raise)
{
    const size_t nn = f->nn;
    const int *ed = f->edge;
    const double g1 = f->gamma - 1.0;
    /* scratch: the pressures of the extrapolated state and of w, their sums and differences */
    double *pe = f->tmp[0], *pn = f->tmp[1], *ne = f->snum, *de = f->tmp[2], *nw = f->sden, *dn = f->tmp[3];
    double *nu = f->nu_held;
    const aeroserv__sched *es = &f->esched;
    const int nt = aeroserv__flow_threads(f);
    (void)nt;
    AEROSERV__OMP(omp parallel num_threads(nt))
    {
        AEROSERV__OMP(omp for schedule(static))
        for (size_t i = 0; i < nn; i++) {
            double q[AEROSERV__NV];
            for (int c = 0; c < AEROSERV__NV; c++) q[c] = w[c][i] + r * (w[c][i] - wm[c][i]);
            double pw = g1 * (w[3][i] - 0.5 * (w[1][i] * w[1][i] + w[2][i] * w[2][i]) / w[0][i]);
            double pq = q[0] > 0 ? g1 * (q[3] - 0.5 * (q[1] * q[1] + q[2] * q[2]) / q[0]) : -1.0;
            pe[i] = pq > 0 ? pq : pw;
            pn[i] = pw;
            ne[i] = de[i] = nw[i] = dn[i] = 0;
        }
        for (int ph = 0; ph < es->nphase; ph++) {
            AEROSERV__PHASE_FOR(es, ph, rr, k) {
                int i = ed[2 * k], j = ed[2 * k + 1];
                switch_edge(pe, i, j, ne, de);
                switch_edge(pn, i, j, nw, dn);
            }
        }
        AEROSERV__OMP(omp for schedule(static))
        for (size_t i = 0; i < nn; i++) {
            double a = fabs(ne[i]) / de[i], b = fabs(nw[i]) / dn[i];
            const double v = with_wn && b > a ? b : a;
            nu[i] = raise && nu[i] > v ? nu[i] : v;
        }
    }
}

void aeroserv__flow_switch_held(aeroserv_flow *f, double *const w[AEROSERV__NV], double *const wm[AEROSERV__NV],
                                double r, int with_wn)
{
    switch_of(f, w, wm, r, with_wn, 0);
}

void aeroserv__flow_switch_raise(aeroserv_flow *f, double *const w[AEROSERV__NV])
{
    switch_of(f, w, w, 0.0, 0, 1);
}

/* Far-field state from Riemann invariants normal to the boundary (unit normal nxu, nyu,
 * grid normal velocity vg); entropy and tangential velocity from the upwind side. The
 * density and pressure follow isentropically from the upwind state, so that uniform flow
 * gives back exactly the freestream. */
static void farfield_state(const aeroserv_flow *f, double rho_i, double u_i, double v_i, double p_i, double a_i,
                           double nxu, double nyu, double vg, double *rb, double *ub, double *vb, double *pb)
{
    const double g = f->gamma, g1 = g - 1.0;
    const double uinf = f->uinf, vinf = f->vinf, ainf = f->ainf;
    double uni = u_i * nxu + v_i * nyu - vg;
    double unf = uinf * nxu + vinf * nyu - vg;
    if (unf <= -ainf) { /* supersonic inflow */
        *rb = 1.0;
        *ub = uinf;
        *vb = vinf;
        *pb = f->pinf;
        return;
    }
    if (unf >= ainf) { /* supersonic outflow */
        *rb = rho_i;
        *ub = u_i;
        *vb = v_i;
        *pb = p_i;
        return;
    }
    double unb = 0.5 * (uni + unf) + (a_i - ainf) / g1;
    double ab = 0.5 * (a_i + ainf) + 0.25 * g1 * (uni - unf);
    double rref, aref, pref;
    if (unb > 0) { /* outflow */
        rref = rho_i;
        aref = a_i;
        pref = p_i;
        *ub = u_i + (unb - uni) * nxu;
        *vb = v_i + (unb - uni) * nyu;
    } else {
        rref = 1.0;
        aref = ainf;
        pref = f->pinf;
        *ub = uinf + (unb - unf) * nxu;
        *vb = vinf + (unb - unf) * nyu;
    }
    double ratio = ab / aref;
    double r = rref * pow(ratio, 2.0 / g1);
    *rb = r;
    *pb = pref * pow(ratio, 2.0 * g / g1);
}

/* The central convective flux f of edge k = (i, j) and, on a moving grid (s = se_k / 2 != 0),
 * its grid term g = s (w_i + w_j). */
static inline void conv_edge(const double *u, const double *v, const double *p, const double *w0, const double *w1,
                             const double *w2, const double *w3, int i, int j, double nx, double ny, double fl[4])
{
    double ui = u[i] * nx + v[i] * ny, uj = u[j] * nx + v[j] * ny;
    double pi = p[i], pj = p[j];
    fl[0] = 0.5 * (w0[i] * ui + w0[j] * uj);
    fl[1] = 0.5 * (w1[i] * ui + w1[j] * uj + (pi + pj) * nx);
    fl[2] = 0.5 * (w2[i] * ui + w2[j] * uj + (pi + pj) * ny);
    fl[3] = 0.5 * ((w3[i] + pi) * ui + (w3[j] + pj) * uj);
}

/* Grid terms in area form, G = sum of w_face * swept area, into G0..G3 (edge k = (i, j)). */
static inline void grid_edge(double *const G[4], double s, const double *w0, const double *w1, const double *w2,
                             const double *w3, int i, int j)
{
    double g0 = s * (w0[i] + w0[j]), g1 = s * (w1[i] + w1[j]);
    double g2 = s * (w2[i] + w2[j]), g3 = s * (w3[i] + w3[j]);
    G[0][i] += g0; G[0][j] -= g0;
    G[1][i] += g1; G[1][j] -= g1;
    G[2][i] += g2; G[2][j] -= g2;
    G[3][i] += g3; G[3][j] -= g3;
}

/* Wall (flow tangency through the flux; -p swept for the energy grid term) and far field
 * (characteristic state, its flux and grid term) into R (and G when moving). */
static void boundary_terms(aeroserv_flow *f, double *const w[AEROSERV__NV], double inv_tau)
{
    const double *u = f->u, *v = f->v, *p = f->p, *w0 = w[0];
    double *R0 = f->res[0], *R1 = f->res[1], *R2 = f->res[2], *R3 = f->res[3];
    double *G0 = f->tmp[0], *G1 = f->tmp[1], *G2 = f->tmp[2], *G3 = f->tmp[3];
    const int moving = inv_tau > 0;
    for (size_t q = 0; q < f->wall.n; q++) {
        int i = f->wall.node[q];
        R1[i] += p[i] * f->wall.nx[q];
        R2[i] += p[i] * f->wall.ny[q];
        if (moving) G3[i] -= p[i] * f->wall.sw[q];
    }
    for (size_t q = 0; q < f->far.n; q++) {
        int i = f->far.node[q];
        double nx = f->far.nx[q], ny = f->far.ny[q];
        double len = sqrt(nx * nx + ny * ny);
        double vg = moving ? f->far.sw[q] * inv_tau / len : 0.0;
        double rb, ub, vb, pb;
        farfield_state(f, w0[i], u[i], v[i], p[i], f->a[i], nx / len, ny / len, vg, &rb, &ub, &vb, &pb);
        double un = ub * nx + vb * ny;
        double eb = pb / (f->gamma - 1.0) + 0.5 * rb * (ub * ub + vb * vb);
        R0[i] += rb * un;
        R1[i] += rb * ub * un + pb * nx;
        R2[i] += rb * vb * un + pb * ny;
        R3[i] += (eb + pb) * un;
        if (moving) {
            double s = f->far.sw[q];
            G0[i] += rb * s;
            G1[i] += rb * ub * s;
            G2[i] += rb * vb * s;
            G3[i] += eb * s;
        }
    }
}

/* The residual's pass over the edges: central fluxes (and grid terms), with the JST
 * dissipation of f->dis (jv NULL: aeroserv__flow_dissipation ran before) or computed in the
 * same pass (jv: its first pass, jst_laplacians, runs here first). One function for both
 * callers; the fused caller measured 249 us per evaluation on the 4 096-node mesh against
 * 240 us for a hand-specialised copy (bench/README.md), kept single for the one source. */
static inline void residual_pass(aeroserv_flow *f, double *const w[AEROSERV__NV], double inv_tau, const jst_view *jv)
{
    const size_t nn = f->nn;
    const int *ed = f->edge;
    const double *u = f->u, *v = f->v, *p = f->p;
    const double *w0 = w[0], *w1 = w[1], *w2 = w[2], *w3 = w[3];
    const double *nxv = f->enx, *nyv = f->eny, *se = f->se;
    double *R0 = f->res[0], *R1 = f->res[1], *R2 = f->res[2], *R3 = f->res[3];
    const int moving = inv_tau > 0;
    double *const G[4] = {f->tmp[0], f->tmp[1], f->tmp[2], f->tmp[3]};
    const double *D0 = f->dis[0], *D1 = f->dis[1], *D2 = f->dis[2], *D3 = f->dis[3];
    const aeroserv__sched *es = &f->esched;
    const int nt = aeroserv__flow_threads(f);
    (void)nt;
    AEROSERV__OMP(omp parallel num_threads(nt))
    {
        if (jv) jst_laplacians(f, jv);
        AEROSERV__OMP(omp for schedule(static))
        for (size_t i = 0; i < nn; i++) {
            if (jv) {
                R0[i] = R1[i] = R2[i] = R3[i] = 0;
            } else {
                R0[i] = -D0[i];
                R1[i] = -D1[i];
                R2[i] = -D2[i];
                R3[i] = -D3[i];
            }
            if (moving) G[0][i] = G[1][i] = G[2][i] = G[3][i] = 0;
        }
        for (int ph = 0; ph < es->nphase; ph++) {
            AEROSERV__PHASE_FOR(es, ph, r, k) {
                int i = ed[2 * k], j = ed[2 * k + 1];
                double fl[4];
                conv_edge(u, v, p, w0, w1, w2, w3, i, j, nxv[k], nyv[k], fl);
                if (jv) {
                    double d[4];
                    jst_edge(jv, k, i, j, d);
                    fl[0] -= d[0];
                    fl[1] -= d[1];
                    fl[2] -= d[2];
                    fl[3] -= d[3];
                }
                R0[i] += fl[0]; R0[j] -= fl[0];
                R1[i] += fl[1]; R1[j] -= fl[1];
                R2[i] += fl[2]; R2[j] -= fl[2];
                R3[i] += fl[3]; R3[j] -= fl[3];
                if (moving) grid_edge(G, 0.5 * se[k], w0, w1, w2, w3, i, j);
            }
        }
    }
    if (jv) boundary_lambda(f, inv_tau);
    boundary_terms(f, w, inv_tau);
}

void aeroserv__flow_residual(aeroserv_flow *f, double *const w[AEROSERV__NV], double inv_tau)
{
    residual_pass(f, w, inv_tau, NULL);
}

/* Dissipation and residual in one pass over the edges (what aeroserv__flow_dissipation then
 * aeroserv__flow_residual give, up to the order of the sums; f->dis is not written, and rho H
 * goes to f->dis[0] as scratch, since f->tmp holds the grid terms). */
void aeroserv__flow_residual_jst(aeroserv_flow *f, double *const w[AEROSERV__NV], double inv_tau)
{
    const jst_view j = jst_view_of(f, w, f->dis[0], inv_tau);
    residual_pass(f, w, inv_tau, &j);
}

long aeroserv__flow_find_bad(const aeroserv_flow *f, double *const w[AEROSERV__NV])
{
    const double g1 = f->gamma - 1.0;
    const long nn = (long)f->nn;
    long first = nn; /* the lowest bad node, whatever the thread count */
    const int nt = aeroserv__flow_threads(f);
    (void)nt;
    AEROSERV__OMP(omp parallel for num_threads(nt) schedule(static) reduction(min : first))
    for (long i = 0; i < nn; i++) {
        double r = w[0][i], mx = w[1][i], my = w[2][i], e = w[3][i];
        double p = g1 * (e - 0.5 * (mx * mx + my * my) / r);
        if ((!(r > 0) || !(p > 0) || !isfinite(r + mx + my + e)) && i < first) first = i;
    }
    return first < nn ? first : -1;
}

double aeroserv__flow_roundoff_scale(aeroserv_flow *f, double *const w[AEROSERV__NV], double bdf)
{
    const size_t nn = f->nn;
    const double *r = w[0], *mx = w[1], *my = w[2];
    double *s = f->tmp[0], *m = f->tmp[1]; /* the sums; |m_i| once per node */
    for (size_t i = 0; i < nn; i++) {
        s[i] = 0;
        m[i] = sqrt(mx[i] * mx[i] + my[i] * my[i]);
    }
    for (size_t k = 0; k < f->ne; k++) {
        const int i = f->edge[2 * k], j = f->edge[2 * k + 1];
        const double nx = f->enx[k], ny = f->eny[k];
        const double t = 0.5 * (m[i] + m[j]) * sqrt(nx * nx + ny * ny);
        s[i] += t;
        s[j] += t;
    }
    const aeroserv__bnodes *bl[2] = {&f->wall, &f->far};
    for (int b = 0; b < 2; b++)
        for (size_t q = 0; q < bl[b]->n; q++) {
            const int i = bl[b]->node[q];
            const double nx = bl[b]->nx[q], ny = bl[b]->ny[q];
            s[i] += m[i] * sqrt(nx * nx + ny * ny);
        }
    double sum = 0;
    for (size_t i = 0; i < nn; i++) {
        const double q = s[i] / f->vol[i] + bdf * fabs(r[i]);
        sum += q * q;
    }
    return sqrt(sum / (double)nn);
}

double aeroserv__flow_roundoff_floor(aeroserv_flow *f, double *const w[AEROSERV__NV], double factor, double bdf)
{
    return factor > 0 ? factor * DBL_EPSILON * aeroserv__flow_roundoff_scale(f, w, bdf) : 0.0;
}

aeroserv_status aeroserv__flow_breakdown(aeroserv_flow *f, long i, double *const w[AEROSERV__NV])
{
    double r = w[0][i], mx = w[1][i], my = w[2][i], e = w[3][i];
    double p = (f->gamma - 1.0) * (e - 0.5 * (mx * mx + my * my) / r);
    return aeroserv__fail(&f->err, AEROSERV_ERR_NONPHYSICAL,
                          "flow breakdown at t = %.6g: node %ld at (%.6g, %.6g): rho = %.6g, u = %.6g, v = %.6g, "
                          "p = %.6g; the last good state is kept",
                          f->time, i, f->x[i], f->y[i], r, mx / r, my / r, p);
}

void aeroserv__flow_copy_state(double *const dst[AEROSERV__NV], double *const src[AEROSERV__NV], size_t n)
{
    for (int c = 0; c < AEROSERV__NV; c++) memcpy(dst[c], src[c], n * sizeof(double));
}
