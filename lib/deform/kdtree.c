/* Static 2-D k-d tree for nearest-distance queries (wall and far-field distances of the
 * deformer's blending factor): O(n log n) build, O(log n) expected query. */
#include "deform_internal.h"

#include <math.h>
#include <stdlib.h>

/* Subtrees of at most this many points are scanned instead of descended. */
#define AEROSERV__KD_LEAF 16
/* Doubles per slot in the polar bounds. */
#define AEROSERV__KD_NPOLAR 6

static double coord(const double *x, const double *y, int id, int ax) { return ax ? y[id] : x[id]; }

static void swap_int(int *a, int *b)
{
    int t = *a;
    *a = *b;
    *b = t;
}

/* Reorder ids[lo, hi) so that ids[k] holds the k-th smallest along axis ax, smaller
 * ones before, larger ones after (Hoare selection, median-of-three pivot). */
static void select_kth(const double *x, const double *y, int *ids, size_t lo, size_t hi, size_t k, int ax)
{
    while (hi - lo > 2) {
        size_t last = hi - 1, mid = lo + (last - lo) / 2;
        /* median of three into ids[mid] */
        if (coord(x, y, ids[mid], ax) < coord(x, y, ids[lo], ax)) swap_int(&ids[mid], &ids[lo]);
        if (coord(x, y, ids[last], ax) < coord(x, y, ids[lo], ax)) swap_int(&ids[last], &ids[lo]);
        if (coord(x, y, ids[last], ax) < coord(x, y, ids[mid], ax)) swap_int(&ids[last], &ids[mid]);
        double pv = coord(x, y, ids[mid], ax);
        size_t i = lo, j = last;
        for (;;) {
            while (coord(x, y, ids[i], ax) < pv) i++;
            while (coord(x, y, ids[j], ax) > pv) j--;
            if (i >= j) break;
            swap_int(&ids[i], &ids[j]);
            i++;
            j--;
        }
        /* now ids[lo..j] <= pv <= ids[j+1..hi) */
        if (k <= j) hi = j + 1;
        else lo = j + 1;
    }
    if (hi - lo == 2 && coord(x, y, ids[lo + 1], ax) < coord(x, y, ids[lo], ax)) swap_int(&ids[lo], &ids[lo + 1]);
}

/* Polar bounds of a subtree about the tree's pole (cx, cy): radius range [rmin, rmax]
 * and an arc holding every point, as its centre direction (ux, uy) and the cosine and
 * sine of its half-width (cosine -2: no angular bound). */
static void polar_bounds(const aeroserv__kdtree *t, const double *x, const double *y, const int *ids, size_t lo,
                         size_t hi, double *out)
{
    double rmin = INFINITY, rmax = 0.0, sx = 0.0, sy = 0.0;
    int at_pole = 0;
    for (size_t k = lo; k < hi; k++) {
        double ex = x[ids[k]] - t->cx, ey = y[ids[k]] - t->cy, r = hypot(ex, ey);
        if (r < rmin) rmin = r;
        if (r > rmax) rmax = r;
        if (r > 0.0) {
            sx += ex / r;
            sy += ey / r;
        } else {
            at_pole = 1;
        }
    }
    double sl = hypot(sx, sy), ux = 1.0, uy = 0.0, cw = -2.0, sw = 0.0;
    if (!at_pole && sl > 1e-6 * (double)(hi - lo)) {
        ux = sx / sl;
        uy = sy / sl;
        double cmin = 1.0;
        for (size_t k = lo; k < hi; k++) {
            double ex = x[ids[k]] - t->cx, ey = y[ids[k]] - t->cy, r = hypot(ex, ey);
            double c = (ex * ux + ey * uy) / r;
            if (c < cmin) cmin = c;
        }
        double aw = acos(cmin > -1.0 ? cmin : -1.0) + 1e-9; /* slack for rounding */
        if (aw < 1.5) { /* narrower than a half-plane: worth bounding */
            cw = cos(aw);
            sw = sin(aw);
        }
    }
    out[0] = rmin;
    out[1] = rmax;
    out[2] = ux;
    out[3] = uy;
    out[4] = cw;
    out[5] = sw;
}

static void build(aeroserv__kdtree *t, const double *x, const double *y, int *ids, size_t lo, size_t hi)
{
    while (hi > lo) {
        double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
        for (size_t k = lo; k < hi; k++) {
            double a = x[ids[k]], b = y[ids[k]];
            if (a < xmin) xmin = a;
            if (a > xmax) xmax = a;
            if (b < ymin) ymin = b;
            if (b > ymax) ymax = b;
        }
        int ax = (ymax - ymin) > (xmax - xmin);
        size_t m = lo + (hi - lo) / 2;
        select_kth(x, y, ids, lo, hi, m, ax);
        t->axis[m] = (unsigned char)ax;
        t->box[4 * m] = xmin;
        t->box[4 * m + 1] = xmax;
        t->box[4 * m + 2] = ymin;
        t->box[4 * m + 3] = ymax;
        if (t->polar) polar_bounds(t, x, y, ids, lo, hi, t->polar + AEROSERV__KD_NPOLAR * m);
        t->px[m] = x[ids[m]];
        t->py[m] = y[ids[m]];
        build(t, x, y, ids, lo, m);
        lo = m + 1; /* right half by iteration */
    }
}

int aeroserv__kdtree_build(aeroserv__kdtree *t, const double *x, const double *y, const int *ids, size_t n,
                           int polar)
{
    t->n = 0;
    t->px = aeroserv__malloc_array(n, sizeof *t->px);
    t->py = aeroserv__malloc_array(n, sizeof *t->py);
    t->axis = aeroserv__malloc_array(n, 1);
    t->box = aeroserv__malloc_array(n, 4 * sizeof *t->box);
    t->polar = polar ? aeroserv__malloc_array(n, AEROSERV__KD_NPOLAR * sizeof *t->polar) : NULL;
    int *perm = aeroserv__malloc_array(n, sizeof *perm);
    if (!t->px || !t->py || !t->axis || !t->box || (polar && !t->polar) || !perm) {
        free(perm);
        return -1;
    }
    t->cx = t->cy = 0.0;
    for (size_t k = 0; k < n && polar; k++) {
        t->cx += x[ids[k]];
        t->cy += y[ids[k]];
    }
    if (polar) {
        t->cx /= (double)n;
        t->cy /= (double)n;
    }
    for (size_t k = 0; k < n; k++) perm[k] = ids[k];
    build(t, x, y, perm, 0, n);
    free(perm);
    t->n = n;
    return 0;
}

void aeroserv__kdtree_free(aeroserv__kdtree *t)
{
    if (!t) return;
    free(t->px);
    free(t->py);
    free(t->axis);
    free(t->box);
    free(t->polar);
    t->box = t->polar = NULL;
    t->px = t->py = NULL;
    t->axis = NULL;
    t->n = 0;
}

/* A query point with its distance r from the tree's pole and unit direction (ux, uy). */
typedef struct query {
    double x, y, r, ux, uy;
} query;

/* Lower bound of the squared distance from the query to the points of tree slot m's
 * subtree: the larger of the distance to its bounding box and, for trees with polar
 * bounds, the polar bound (radius range and arc; law of cosines), the latter with a
 * relative slack against rounding. The box bound alone hardly prunes for points on a
 * circle queried from near its centre (every point is a near tie there, as for a
 * far-field circle seen from the airfoil); the polar bound does. */
static double lower_bound2(const aeroserv__kdtree *t, size_t m, const query *q)
{
    const double *b = t->box + 4 * m;
    double ex = q->x < b[0] ? b[0] - q->x : (q->x > b[1] ? q->x - b[1] : 0.0);
    double ey = q->y < b[2] ? b[2] - q->y : (q->y > b[3] ? q->y - b[3] : 0.0);
    double box = ex * ex + ey * ey;
    if (!t->polar) return box;
    const double *p = t->polar + AEROSERV__KD_NPOLAR * m;
    double c = 1.0; /* cosine of the smallest angle between the query and the arc */
    if (p[4] > -1.5 && q->r > 0.0) {
        double cd = q->ux * p[2] + q->uy * p[3];       /* cos of the angle to the arc centre */
        if (cd < p[4]) {                               /* outside the arc */
            double sd = fabs(q->ux * p[3] - q->uy * p[2]); /* its sine */
            c = cd * p[4] + sd * p[5];                 /* cos(angle - half-width) */
        }
    }
    double r = q->r * c; /* radius of the closest point along that ray, clamped */
    if (r < p[0]) r = p[0];
    if (r > p[1]) r = p[1];
    double pol = q->r * q->r + r * r - 2.0 * q->r * r * c;
    pol = pol > 0.0 ? pol * (1.0 - 1e-9) : 0.0;
    return box > pol ? box : pol;
}

/* Depth-first search, near half first, pruning subtrees by lower_bound2. */
static void nearest(const aeroserv__kdtree *t, size_t lo, size_t hi, const query *q, double *best2, size_t *arg)
{
    const double qx = q->x, qy = q->y;
    while (hi > lo) {
        size_t m = lo + (hi - lo) / 2;
        if (lower_bound2(t, m, q) >= *best2) return;
        if (hi - lo <= AEROSERV__KD_LEAF) {
            /* small subtree: its points are contiguous in tree order, scan them */
            for (size_t k = lo; k < hi; k++) {
                double ex = qx - t->px[k], ey = qy - t->py[k];
                double d2 = ex * ex + ey * ey;
                if (d2 < *best2) {
                    *best2 = d2;
                    *arg = k;
                }
            }
            return;
        }
        double ex = qx - t->px[m], ey = qy - t->py[m];
        double d2 = ex * ex + ey * ey;
        if (d2 < *best2) {
            *best2 = d2;
            *arg = m;
        }
        double diff = t->axis[m] ? ey : ex;
        size_t nlo, nhi, flo, fhi; /* near and far halves */
        if (diff < 0) {
            nlo = lo, nhi = m, flo = m + 1, fhi = hi;
        } else {
            nlo = m + 1, nhi = hi, flo = lo, fhi = m;
        }
        nearest(t, nlo, nhi, q, best2, arg);
        lo = flo;
        hi = fhi;
    }
}

double aeroserv__kdtree_nearest(const aeroserv__kdtree *t, double qx, double qy, size_t *hint)
{
    double best2 = INFINITY;
    size_t arg = t->n;
    if (hint && *hint < t->n) {
        /* warm start: the previous query's nearest point bounds the search at once */
        double ex = qx - t->px[*hint], ey = qy - t->py[*hint];
        best2 = ex * ex + ey * ey;
        arg = *hint;
        /* the equality case is not pruned away: nudge the bound up by one ulp-scale amount */
        best2 = nextafter(best2, INFINITY);
    }
    query q;
    q.x = qx;
    q.y = qy;
    q.r = hypot(qx - t->cx, qy - t->cy);
    q.ux = q.r > 0.0 ? (qx - t->cx) / q.r : 1.0;
    q.uy = q.r > 0.0 ? (qy - t->cy) / q.r : 0.0;
    nearest(t, 0, t->n, &q, &best2, &arg);
    if (hint) *hint = arg;
    double ex = qx - t->px[arg], ey = qy - t->py[arg];
    return sqrt(ex * ex + ey * ey);
}
