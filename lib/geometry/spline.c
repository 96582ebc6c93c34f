/* Interpolating cubic splines in Hermite (slope) form. */
#include "geometry/geometry_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void aeroserv__spline_free(aeroserv__spline *sp)
{
    if (!sp) return;
    free(sp->u);
    memset(sp, 0, sizeof *sp);
}

int aeroserv__spline_build(aeroserv__spline *sp, const double *u, const double *y, size_t n,
                           aeroserv__spline_bc bc0, double d0, aeroserv__spline_bc bc1, double d1)
{
    memset(sp, 0, sizeof *sp);
    if (n < 2) return -2;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(u[i]) || !isfinite(y[i]) || (i > 0 && !(u[i] > u[i - 1]))) return -2;
    if (n < 4) {
        if (bc0 == AEROSERV__BC_NOT_A_KNOT) bc0 = AEROSERV__BC_NATURAL;
        if (bc1 == AEROSERV__BC_NOT_A_KNOT) bc1 = AEROSERV__BC_NATURAL;
    }
    double *mem = aeroserv__malloc_array(n, 5 * sizeof(double));
    double *tmp = aeroserv__malloc_array(n, 4 * sizeof(double));
    if (!mem || !tmp) {
        free(mem);
        free(tmp);
        return -1;
    }
    sp->n = n;
    sp->u = mem;
    sp->y = mem + n;
    sp->s = mem + 2 * n;
    sp->c2 = mem + 3 * n;
    sp->c3 = mem + 4 * n;
    memcpy(sp->u, u, n * sizeof(double));
    memcpy(sp->y, y, n * sizeof(double));
    double *a = tmp, *b = tmp + n, *c = tmp + 2 * n, *r = tmp + 3 * n;
    double *h = sp->c2, *dl = sp->c3; /* scratch: interval widths and divided differences */
    for (size_t i = 0; i + 1 < n; i++) {
        h[i] = u[i + 1] - u[i];
        dl[i] = (y[i + 1] - y[i]) / h[i];
    }
    if (n == 2 && bc0 != AEROSERV__BC_CLAMPED && bc1 != AEROSERV__BC_CLAMPED) {
        sp->s[0] = sp->s[1] = dl[0];
    } else {
        /* first row */
        a[0] = 0.0;
        if (bc0 == AEROSERV__BC_CLAMPED) {
            b[0] = 1.0, c[0] = 0.0, r[0] = d0;
        } else if (bc0 == AEROSERV__BC_NATURAL) {
            b[0] = 2.0, c[0] = 1.0, r[0] = 3.0 * dl[0];
        } else {
            double d = h[0] + h[1];
            b[0] = h[1];
            c[0] = d;
            r[0] = ((h[0] + 2.0 * d) * h[1] * dl[0] + h[0] * h[0] * dl[1]) / d;
        }
        for (size_t i = 1; i + 1 < n; i++) {
            a[i] = h[i];
            b[i] = 2.0 * (h[i - 1] + h[i]);
            c[i] = h[i - 1];
            r[i] = 3.0 * (h[i] * dl[i - 1] + h[i - 1] * dl[i]);
        }
        size_t l = n - 1;
        c[l] = 0.0;
        if (bc1 == AEROSERV__BC_CLAMPED) {
            a[l] = 0.0, b[l] = 1.0, r[l] = d1;
        } else if (bc1 == AEROSERV__BC_NATURAL) {
            a[l] = 1.0, b[l] = 2.0, r[l] = 3.0 * dl[l - 1];
        } else {
            double d = h[l - 2] + h[l - 1];
            a[l] = d;
            b[l] = h[l - 2];
            r[l] = (h[l - 1] * h[l - 1] * dl[l - 2] + (2.0 * d + h[l - 1]) * h[l - 2] * dl[l - 1]) / d;
        }
        for (size_t i = 1; i < n; i++) {
            double w = a[i] / b[i - 1];
            b[i] -= w * c[i - 1];
            r[i] -= w * r[i - 1];
        }
        sp->s[l] = r[l] / b[l];
        for (size_t i = l; i-- > 0;) sp->s[i] = (r[i] - c[i] * sp->s[i + 1]) / b[i];
    }
    int bad = 0;
    for (size_t i = 0; i + 1 < n; i++) {
        double hi = h[i], di = dl[i];
        sp->c2[i] = (3.0 * di - 2.0 * sp->s[i] - sp->s[i + 1]) / hi;
        sp->c3[i] = (sp->s[i] + sp->s[i + 1] - 2.0 * di) / (hi * hi);
        if (!isfinite(sp->c2[i]) || !isfinite(sp->c3[i]) || !isfinite(sp->s[i])) bad = 1;
    }
    sp->c2[n - 1] = sp->c3[n - 1] = 0.0;
    if (!isfinite(sp->s[n - 1])) bad = 1;
    free(tmp);
    if (bad) {
        aeroserv__spline_free(sp);
        return -2;
    }
    return 0;
}

size_t aeroserv__spline_interval(const aeroserv__spline *sp, double u)
{
    size_t lo = 0, hi = sp->n - 1; /* invariant: answer in [lo, hi-1] */
    if (!(u > sp->u[0])) return 0;
    if (u >= sp->u[hi]) return hi - 1;
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (sp->u[mid] <= u)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

double aeroserv__spline_eval(const aeroserv__spline *sp, double u, double *d1, double *d2)
{
    size_t i = aeroserv__spline_interval(sp, u);
    double d = u - sp->u[i];
    double s = sp->s[i], c2 = sp->c2[i], c3 = sp->c3[i];
    if (d1) *d1 = s + d * (2.0 * c2 + 3.0 * c3 * d);
    if (d2) *d2 = 2.0 * c2 + 6.0 * c3 * d;
    if (u == sp->u[sp->n - 1]) return sp->y[sp->n - 1]; /* the last knot exactly */
    return sp->y[i] + d * (s + d * (c2 + d * c3));
}
