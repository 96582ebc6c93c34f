/* O-mesh generator: clustered surface distribution, normal marching with smoothed
 * directions blended into a far-field circle, quads or split triangles. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "aeroserv/geometry.h"
#include "mesh_internal.h"

#define DENSE 4000 /* samples per surface for arc length and distribution */

void aeroserv_mesh_gen_params_init(aeroserv_mesh_gen_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->n_surface = 128;
    p->n_layers = 32;
    p->farfield_radius = 25.0;
    p->first_height = 0.004;
    p->le_density = 6.0;
    p->te_density = 3.0;
    p->hinge_density = 2.0;
    p->hinge_x = 0.75;
    p->cluster_width = 0.06;
    p->cells = AEROSERV_CELL_TRIANGLE;
    p->renumber = 1;
}

typedef struct curve {
    double x[DENSE + 1], y[DENSE + 1], s[DENSE + 1]; /* from TE (index 0) to LE */
} curve;

static aeroserv_status sample_surface(aeroserv__err *e, const aeroserv_airfoil *af, aeroserv_surface sf,
                                      curve *c)
{
    for (int k = 0; k <= DENSE; k++) {
        double t = 1.0 - (double)k / DENSE;
        aeroserv_status st = aeroserv_airfoil_get_surface_point(af, sf, t, &c->x[k], &c->y[k]);
        if (st != AEROSERV_OK)
            return aeroserv__fail(e, st, "mesh generator: airfoil evaluation failed: %s",
                                  aeroserv_airfoil_last_error(af));
    }
    c->s[0] = 0;
    for (int k = 1; k <= DENSE; k++) c->s[k] = c->s[k - 1] + hypot(c->x[k] - c->x[k - 1], c->y[k] - c->y[k - 1]);
    return AEROSERV_OK;
}

static double bump(double d, double w) { return exp(-(d / w) * (d / w)); }

/* Place n+1 nodes on a surface from TE (0) to LE (n) following the density. */
static void distribute(const curve *c, const aeroserv_mesh_gen_params *p, double hinge_s, int n, double *ox,
                       double *oy)
{
    double F[DENSE + 1], rho[DENSE + 1];
    double S = c->s[DENSE], w = p->cluster_width;
    for (int k = 0; k <= DENSE; k++) {
        double s = c->s[k];
        rho[k] = 1.0 + p->le_density * bump(S - s, w) + p->te_density * bump(s, w);
        if (hinge_s >= 0) rho[k] += p->hinge_density * bump(s - hinge_s, w);
    }
    F[0] = 0;
    for (int k = 1; k <= DENSE; k++) F[k] = F[k - 1] + 0.5 * (rho[k] + rho[k - 1]) * (c->s[k] - c->s[k - 1]);
    int k = 0;
    for (int i = 0; i <= n; i++) {
        double target = F[DENSE] * (double)i / n;
        if (i == 0) {
            ox[i] = c->x[0];
            oy[i] = c->y[0];
            continue;
        }
        if (i == n) {
            ox[i] = c->x[DENSE];
            oy[i] = c->y[DENSE];
            continue;
        }
        while (k < DENSE - 1 && F[k + 1] < target) k++;
        double f = (target - F[k]) / (F[k + 1] - F[k]);
        ox[i] = c->x[k] + f * (c->x[k + 1] - c->x[k]);
        oy[i] = c->y[k] + f * (c->y[k + 1] - c->y[k]);
    }
}

/* arc length from TE to the point of the curve at chord station xh (-1 if none) */
static double hinge_arc(const curve *c, double xh)
{
    if (xh <= 0 || xh >= 1) return -1;
    for (int k = 0; k < DENSE; k++) {
        if ((c->x[k] - xh) * (c->x[k + 1] - xh) <= 0 && c->x[k] != c->x[k + 1]) {
            double f = (xh - c->x[k]) / (c->x[k + 1] - c->x[k]);
            return c->s[k] + f * (c->s[k + 1] - c->s[k]);
        }
    }
    return -1;
}

/* Geometric growth ratio q with h (q^n - 1)/(q - 1) = D. */
static double growth_ratio(double h, int n, double D)
{
    double lo = 1.0 + 1e-12, hi = 10.0;
    for (int it = 0; it < 200; it++) {
        double q = 0.5 * (lo + hi);
        double sum = h * (pow(q, n) - 1.0) / (q - 1.0);
        if (sum > D) hi = q;
        else lo = q;
    }
    return 0.5 * (lo + hi);
}

#define RANGE(cond, field, fmt, val)                                                                \
    do {                                                                                            \
        if (!(cond)) {                                                                              \
            st = aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE, "mesh generator: " field " = " fmt   \
                                ": out of range",                                                    \
                                val);                                                                \
            goto done;                                                                              \
        }                                                                                           \
    } while (0)

aeroserv_status aeroserv_mesh_create_generated(const aeroserv_mesh_gen_params *p, aeroserv_mesh **out)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    if (!p || p->struct_size < offsetof(aeroserv_mesh_gen_params, error_text_size) + sizeof(size_t))
        return AEROSERV_ERR_INVALID_ARG;
    aeroserv__err_init(&e, p->log, p->log_user);
    aeroserv_status st = AEROSERV_OK;
    curve *up = NULL, *lo = NULL;
    double *wx = NULL, *wy = NULL, *px = NULL, *py = NULL, *nx = NULL, *ny = NULL, *tx = NULL, *ty = NULL;
    aeroserv__rawmesh raw;
    memset(&raw, 0, sizeof raw);
    if (!p->airfoil) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "mesh generator: no airfoil given");
        goto done;
    }
    RANGE(p->n_surface >= 16 && p->n_surface % 2 == 0 && p->n_surface <= 4000000, "n_surface", "%d (even, >= 16)",
          p->n_surface);
    RANGE(p->n_layers >= 4 && p->n_layers <= 4000000, "n_layers", "%d (>= 4)", p->n_layers);
    RANGE((double)p->n_surface * p->n_layers < 4.0e8, "n_surface*n_layers", "%g", (double)p->n_surface * p->n_layers);
    RANGE(isfinite(p->farfield_radius) && p->farfield_radius > 1.0 && p->farfield_radius <= 1e4, "farfield_radius",
          "%g (> 1 chord)", p->farfield_radius);
    RANGE(isfinite(p->first_height) && p->first_height > 0 &&
              p->first_height * (p->n_layers - 1) < p->farfield_radius - 0.5,
          "first_height", "%g (> 0 and below the uniform spacing to the far field)", p->first_height);
    RANGE(isfinite(p->le_density) && p->le_density >= 0, "le_density", "%g", p->le_density);
    RANGE(isfinite(p->te_density) && p->te_density >= 0, "te_density", "%g", p->te_density);
    RANGE(isfinite(p->hinge_density) && p->hinge_density >= 0, "hinge_density", "%g", p->hinge_density);
    RANGE(isfinite(p->hinge_x) && p->hinge_x <= 1.0, "hinge_x", "%g", p->hinge_x);
    RANGE(isfinite(p->cluster_width) && p->cluster_width > 0 && p->cluster_width <= 1, "cluster_width", "%g",
          p->cluster_width);
    RANGE(p->cells == AEROSERV_CELL_TRIANGLE || p->cells == AEROSERV_CELL_QUAD, "cells", "%d", (int)p->cells);

    aeroserv_airfoil_info info;
    if ((st = aeroserv_airfoil_get_info(p->airfoil, &info)) != AEROSERV_OK) {
        st = aeroserv__fail(&e, st, "mesh generator: %s", aeroserv_airfoil_last_error(p->airfoil));
        goto done;
    }
    int N = p->n_surface, L = p->n_layers;
    up = malloc(sizeof *up);
    lo = malloc(sizeof *lo);
    size_t nn = (size_t)N * (size_t)L;
    wx = aeroserv__malloc_array((size_t)N, sizeof *wx);
    wy = aeroserv__malloc_array((size_t)N, sizeof *wy);
    px = aeroserv__malloc_array(nn, sizeof *px);
    py = aeroserv__malloc_array(nn, sizeof *py);
    nx = aeroserv__malloc_array((size_t)N, sizeof *nx);
    ny = aeroserv__malloc_array((size_t)N, sizeof *ny);
    tx = aeroserv__malloc_array((size_t)N, sizeof *tx);
    ty = aeroserv__malloc_array((size_t)N, sizeof *ty);
    if (!up || !lo || !wx || !wy || !px || !py || !nx || !ny || !tx || !ty) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "mesh generator: out of memory");
        goto done;
    }
    if ((st = sample_surface(&e, p->airfoil, AEROSERV_SURFACE_UPPER, up)) != AEROSERV_OK) goto done;
    if ((st = sample_surface(&e, p->airfoil, AEROSERV_SURFACE_LOWER, lo)) != AEROSERV_OK) goto done;

    /* ---- wall nodes, counter-clockwise from the trailing edge ---- */
    int open = info.te_gap > 0 || fabs(up->y[0] - lo->y[0]) > 0 || up->x[0] != lo->x[0];
    int nb = 0; /* intervals on the blunt base */
    if (open) {
        double gap = hypot(up->x[0] - lo->x[0], up->y[0] - lo->y[0]);
        nb = 2 * (int)fmax(1.0, floor(gap / 0.02 + 0.5));
        if (nb > N / 4) nb = 2;
    }
    int nh = (N - nb) / 2; /* intervals per surface */
    double hs_u = hinge_arc(up, p->hinge_x), hs_l = hinge_arc(lo, p->hinge_x);
    double *ux = malloc(sizeof(double) * (size_t)(nh + 1)), *uy = malloc(sizeof(double) * (size_t)(nh + 1));
    double *lx = malloc(sizeof(double) * (size_t)(nh + 1)), *ly = malloc(sizeof(double) * (size_t)(nh + 1));
    if (!ux || !uy || !lx || !ly) {
        free(ux);
        free(uy);
        free(lx);
        free(ly);
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "mesh generator: out of memory");
        goto done;
    }
    distribute(up, p, hs_u, nh, ux, uy);
    distribute(lo, p, hs_l, nh, lx, ly);
    {
        int i = 0;
        int half_b = nb / 2;
        /* base, from its midpoint up to the upper trailing edge */
        for (int b = 0; b < half_b; b++, i++) {
            double f = 0.5 + 0.5 * (double)b / half_b;
            wx[i] = lo->x[0] + f * (up->x[0] - lo->x[0]);
            wy[i] = lo->y[0] + f * (up->y[0] - lo->y[0]);
        }
        for (int k = 0; k < nh; k++, i++) { /* upper surface, TE to LE (LE excluded) */
            wx[i] = ux[k];
            wy[i] = uy[k];
        }
        for (int k = nh; k > 0; k--, i++) { /* LE, then lower surface to the TE (excluded) */
            wx[i] = lx[k];
            wy[i] = ly[k];
        }
        if (open) {
            for (int b = 0; b < half_b; b++, i++) { /* lower TE corner, base up to the midpoint */
                double f = 0.5 * (double)b / half_b;
                wx[i] = lo->x[0] + f * (up->x[0] - lo->x[0]);
                wy[i] = lo->y[0] + f * (up->y[0] - lo->y[0]);
            }
        }
    }
    free(ux);
    free(uy);
    free(lx);
    free(ly);
    if (info.symmetric) {
        wy[0] = 0;
        wy[N / 2] = 0;
        for (int i = 1; i < N / 2; i++) {
            wx[N - i] = wx[i];
            wy[N - i] = -wy[i];
        }
    }
    /* ---- march rings outward ---- */
    const double R = p->farfield_radius, cx = 0.5, cy = 0.0;
    const double D = R - 0.5;
    const double q = growth_ratio(p->first_height, L - 1, D);
    for (int i = 0; i < N; i++) {
        px[i] = wx[i];
        py[i] = wy[i];
    }
    double d = 0, h = p->first_height;
    for (int k = 1; k < L; k++) {
        const double *rx = px + (size_t)(k - 1) * (size_t)N, *ry = py + (size_t)(k - 1) * (size_t)N;
        double *sx = px + (size_t)k * (size_t)N, *sy = py + (size_t)k * (size_t)N;
        /* outward unit normals of ring k-1 (counter-clockwise ring: right-hand normal) */
        for (int i = 0; i < N; i++) {
            int a = (i + N - 1) % N, b = (i + 1) % N;
            double ex = rx[b] - rx[a], ey = ry[b] - ry[a];
            double l = hypot(ex, ey);
            nx[i] = ey / l;
            ny[i] = -ex / l;
        }
        /* smooth the directions (more as the rings grow) and blend toward radial */
        double frac = d / D;
        int passes = 2 + (int)(20.0 * sqrt(frac));
        for (int it = 0; it < passes; it++) {
            for (int i = 0; i < N; i++) {
                int a = (i + N - 1) % N, b = (i + 1) % N;
                tx[i] = 0.5 * nx[i] + 0.25 * (nx[a] + nx[b]);
                ty[i] = 0.5 * ny[i] + 0.25 * (ny[a] + ny[b]);
            }
            for (int i = 0; i < N; i++) {
                double l = hypot(tx[i], ty[i]);
                nx[i] = tx[i] / l;
                ny[i] = ty[i] / l;
            }
        }
        double beta = fmin(1.0, frac * 1.5);
        for (int i = 0; i < N; i++) {
            double ox = rx[i] - cx, oy = ry[i] - cy, l = hypot(ox, oy);
            double bx = (1 - beta) * nx[i] + beta * ox / l, by = (1 - beta) * ny[i] + beta * oy / l;
            double lb = hypot(bx, by);
            sx[i] = rx[i] + h * bx / lb;
            sy[i] = ry[i] + h * by / lb;
        }
        d += h;
        h *= q;
    }
    /* ---- blend the rings into circles, the last one of radius R exactly ---- */
    {
        double *ang = tx;
        const double *ox = px + (size_t)(L - 1) * (size_t)N, *oy = py + (size_t)(L - 1) * (size_t)N;
        for (int i = 0; i < N; i++) ang[i] = atan2(oy[i] - cy, ox[i] - cx);
        /* make the angles monotone increasing from the TE */
        for (int i = 1; i < N; i++)
            while (ang[i] <= ang[i - 1]) ang[i] += 2 * 3.14159265358979323846;
        /* average them with uniform angles to relax the far-field clustering */
        double a0 = ang[0];
        for (int i = 0; i < N; i++) ang[i] = 0.5 * ang[i] + 0.5 * (a0 + 2 * 3.14159265358979323846 * i / N);
        double dk = 0, hk = p->first_height;
        for (int k = 1; k < L; k++) {
            dk += hk;
            hk *= q;
            double b = pow(dk / D, 2.0);
            if (k == L - 1) b = 1.0;
            double rad = 0.5 + dk;
            double *sx = px + (size_t)k * (size_t)N, *sy = py + (size_t)k * (size_t)N;
            for (int i = 0; i < N; i++) {
                double tgx = cx + rad * cos(ang[i]), tgy = cy + rad * sin(ang[i]);
                if (k == L - 1) {
                    tgx = cx + R * cos(ang[i]);
                    tgy = cy + R * sin(ang[i]);
                }
                sx[i] = (1 - b) * sx[i] + b * tgx;
                sy[i] = (1 - b) * sy[i] + b * tgy;
            }
        }
    }
    if (info.symmetric) {
        for (int k = 0; k < L; k++) {
            double *sx = px + (size_t)k * (size_t)N, *sy = py + (size_t)k * (size_t)N;
            sy[0] = 0;
            sy[N / 2] = 0;
            for (int i = 1; i < N / 2; i++) {
                sx[N - i] = sx[i];
                sy[N - i] = -sy[i];
            }
        }
    }
    /* ---- raw mesh ---- */
    int quads = p->cells == AEROSERV_CELL_QUAD;
    size_t nq = (size_t)N * (size_t)(L - 1);
    raw.nn = nn;
    raw.x = px;
    raw.y = py;
    px = py = NULL;
    raw.nc = quads ? nq : 2 * nq;
    raw.cell_type = aeroserv__malloc_array(raw.nc, sizeof(int));
    raw.cell_nodes = aeroserv__malloc_array(4 * raw.nc, sizeof(int));
    raw.nbf = 2 * (size_t)N;
    raw.bf_nodes = aeroserv__malloc_array(2 * raw.nbf, sizeof(int));
    raw.bf_marker = aeroserv__malloc_array(raw.nbf, sizeof(int));
    raw.nmark = 2;
    raw.marker_names = aeroserv__calloc_array(2, sizeof *raw.marker_names);
    if (!raw.cell_type || !raw.cell_nodes || !raw.bf_nodes || !raw.bf_marker || !raw.marker_names) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "mesh generator: out of memory");
        goto done;
    }
    strcpy(raw.marker_names[0], "airfoil");
    strcpy(raw.marker_names[1], "farfield");
    raw.fname = "generated mesh";
    size_t c = 0;
    for (int k = 0; k < L - 1; k++) {
        for (int i = 0; i < N; i++) {
            int i1 = (i + 1) % N;
            int a = k * N + i, b = (k + 1) * N + i, cc = (k + 1) * N + i1, dd = k * N + i1;
            int *cn = raw.cell_nodes + 4 * c;
            if (quads) {
                raw.cell_type[c++] = AEROSERV_CELL_QUAD;
                cn[0] = a; cn[1] = b; cn[2] = cc; cn[3] = dd;
            } else if (i < N / 2) { /* diagonal a-cc; mirrored below the chord */
                raw.cell_type[c] = AEROSERV_CELL_TRIANGLE;
                cn[0] = a; cn[1] = b; cn[2] = cc; cn[3] = -1;
                c++;
                cn += 4;
                raw.cell_type[c] = AEROSERV_CELL_TRIANGLE;
                cn[0] = a; cn[1] = cc; cn[2] = dd; cn[3] = -1;
                c++;
            } else { /* diagonal b-dd */
                raw.cell_type[c] = AEROSERV_CELL_TRIANGLE;
                cn[0] = a; cn[1] = b; cn[2] = dd; cn[3] = -1;
                c++;
                cn += 4;
                raw.cell_type[c] = AEROSERV_CELL_TRIANGLE;
                cn[0] = b; cn[1] = cc; cn[2] = dd; cn[3] = -1;
                c++;
            }
        }
    }
    for (int i = 0; i < N; i++) {
        int i1 = (i + 1) % N;
        raw.bf_nodes[4 * i] = i;
        raw.bf_nodes[4 * i + 1] = i1;
        raw.bf_marker[2 * i] = 0;
        raw.bf_nodes[4 * i + 2] = (L - 1) * N + i;
        raw.bf_nodes[4 * i + 3] = (L - 1) * N + i1;
        raw.bf_marker[2 * i + 1] = 1;
    }
    {
        aeroserv__build_opts o = {NULL, NULL, p->renumber};
        st = aeroserv__mesh_build(&e, &raw, &o, out);
        if (st != AEROSERV_OK) {
            char why[AEROSERV_ERROR_TEXT_MAX];
            snprintf(why, sizeof why, "%s", e.text);
            st = aeroserv__fail(&e, st, "mesh generator: cannot mesh this section with these parameters: %s", why);
        }
    }
done:
    if (st != AEROSERV_OK) aeroserv__export_error(&e, p ? p->error_text : NULL, p ? p->error_text_size : 0);
    aeroserv__rawmesh_free(&raw);
    free(up);
    free(lo);
    free(wx);
    free(wy);
    free(px);
    free(py);
    free(nx);
    free(ny);
    free(tx);
    free(ty);
    return st;
}
