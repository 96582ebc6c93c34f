/* Internals of the geometry module (airfoil sections). Never installed. */
#ifndef AEROSERV_GEOMETRY_INTERNAL_H
#define AEROSERV_GEOMETRY_INTERNAL_H

#include <stddef.h>

#include "aeroserv/geometry.h"
#include "common/common_internal.h"

/* ---- cubic spline (Hermite form: values and slopes at the knots) ---------------- */

typedef enum aeroserv__spline_bc {
    AEROSERV__BC_NOT_A_KNOT = 0, /* third derivative continuous at the second knot */
    AEROSERV__BC_CLAMPED = 1,    /* first derivative given */
    AEROSERV__BC_NATURAL = 2     /* second derivative zero */
} aeroserv__spline_bc;

typedef struct aeroserv__spline {
    size_t n;      /* number of knots (>= 2) */
    double *u;     /* knots, strictly increasing */
    double *y;     /* values */
    double *s;     /* slopes dy/du */
    double *c2;    /* per interval: y = y_i + d (s_i + d (c2_i + d c3_i)), d = u - u_i */
    double *c3;
} aeroserv__spline;

/* Build the interpolating spline. not-a-knot falls back to natural for n < 4.
 * Return 0, -1 on allocation failure, -2 on bad data (n < 2, knots not increasing,
 * non-finite values or coefficients). On failure sp holds nothing to free. */
int aeroserv__spline_build(aeroserv__spline *sp, const double *u, const double *y, size_t n,
                           aeroserv__spline_bc bc0, double d0, aeroserv__spline_bc bc1, double d1);
void aeroserv__spline_free(aeroserv__spline *sp);
/* Index i of the interval [u_i, u_{i+1}) holding u (clamped to 0 .. n-2). */
size_t aeroserv__spline_interval(const aeroserv__spline *sp, double u);
/* Value at u (extrapolated from the end intervals); d1, d2 (may be NULL) get y', y''. */
double aeroserv__spline_eval(const aeroserv__spline *sp, double u, double *d1, double *d2);

/* ---- point sets in Selig order ------------------------------------------------------ */

typedef enum aeroserv__pts_check {
    AEROSERV__PTS_OK = 0,
    AEROSERV__PTS_FEW,        /* fewer than 5 points */
    AEROSERV__PTS_NONFINITE,  /* NaN or infinite coordinate (at *bad) */
    AEROSERV__PTS_TOO_LARGE,  /* |coordinate| > 1e100 (at *bad) */
    AEROSERV__PTS_DUPLICATE,  /* point *bad equals point *bad - 1 */
    AEROSERV__PTS_NO_LE       /* the point farthest from the trailing edge (*bad) is an end */
} aeroserv__pts_check;

#define AEROSERV__PTS_MIN 5
#define AEROSERV__COORD_MAX 1e100

/* The index of the point farthest from the trailing edge (the mean of the end points), the
 * first of equals in the given order; *d2 its squared distance (d2 may be NULL). */
size_t aeroserv__points_farthest(const double *x, const double *y, size_t n, double *d2);

/* Validate n points in Selig order; *bad gets the offending index (n for PTS_FEW). */
aeroserv__pts_check aeroserv__points_check(const double *x, const double *y, size_t n,
                                           size_t *bad);

/* ---- Selig (and Lednicer) coordinate files ----------------------------------------- */

typedef struct aeroserv__selig {
    char title[64]; /* first line, blanks trimmed ("" if the file has no title line) */
    size_t n;       /* number of points, Selig order (TE, upper, LE, lower, TE) */
    double *x, *y;  /* owned; free with aeroserv__selig_free */
    int lednicer;   /* 1 if the file was in Lednicer format (converted to Selig order) */
} aeroserv__selig;

/* Parse a Selig-format buffer (len bytes, need not be NUL-terminated). On failure
 * returns AEROSERV_ERR_PARSE (or _NO_MEMORY) with "<fname>:<line>: <what>: '<text>'"
 * in e, and out holds nothing to free. Points are validated with aeroserv__points_check. */
aeroserv_status aeroserv__selig_parse(aeroserv__err *e, const char *buf, size_t len,
                                      const char *fname, aeroserv__selig *out);
void aeroserv__selig_free(aeroserv__selig *s);

#endif
