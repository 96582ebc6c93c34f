/* Response identification of sampled aeroelastic responses: log decrement, matrix pencil
 * (Hua & Sarkar) and classification. See include/aeroserv/identify.h, docs/identify.md. */
#include <complex.h>
#include <lapacke.h>
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "../common/common_internal.h"
#include "aeroserv/identify.h"

#define PI 3.14159265358979323846

#define IDF_MIN_SAMPLES 8      /* shortest record accepted */
#define IDF_MAX_MODES 64       /* capacity limit of the pencil's output */
#define IDF_AUTO_L_MAX 400     /* cap of the automatic pencil parameter L */
#define IDF_QR_BLOCK 256       /* Hankel rows per block of the row-blocked QR */
#define IDF_PENCIL_CONF 0.9    /* confidence needed to trust the pencil in classify */
#define IDF_CLASSIFY_MODES 4   /* modes the classifier asks the pencil for */
#define IDF_MIN_PERIOD_SAMPLES 6.0 /* an oscillation needs this many samples per period */
#define IDF_MODE_AMP_MAX 100.0 /* classify ignores pencil modes larger than this x max|y| */
#define IDF_PENCIL_MIN_SAMPLES 64 /* shortest record the classifier lets the pencil judge */
#define IDF_DIV_ACCEL 0.9      /* divergence: 2nd half of last quarter moves >= this x 1st */
#define IDF_DRIFT_RATE 0.25    /* weak divergence: final drift rate >= this x average */
#define IDF_AE_MODES 6          /* aeroelastic modes the multi-channel pencil is asked for */
#define IDF_AE_SHARE 1e-3       /* energy share at the end for an aeroelastic mode to count in the verdict */
#define IDF_STRIDE_DIV 32      /* parabola stride: about 1/32 of a period (phase step pi/16) */

/* ---- options ---------------------------------------------------------------------- */

void aeroserv_identify_params_init(aeroserv_identify_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->zeta_tol = 1e-3;
    p->lco_tol = 0.02;
    p->lco_cycles = 3;
    p->hysteresis = 0.05;
    p->sv_tol = 1e-3;
    p->pencil_l = 0;
}

#define HAS_FIELD(p, fld) \
    ((p)->struct_size >= offsetof(aeroserv_identify_params, fld) + sizeof((p)->fld))

/* Options over defaults; validates them. Returns the status (message in *e). */
static aeroserv_status read_params(aeroserv__err *e, const aeroserv_identify_params *p,
                                   aeroserv_identify_params *rp)
{
    aeroserv_identify_params_init(rp);
    aeroserv__err_init(e, NULL, NULL);
    if (!p) return AEROSERV_OK;
    if (p->struct_size < sizeof(size_t))
        return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "params: struct_size %zu too small",
                              p->struct_size);
    if (HAS_FIELD(p, zeta_tol)) rp->zeta_tol = p->zeta_tol;
    if (HAS_FIELD(p, lco_tol)) rp->lco_tol = p->lco_tol;
    if (HAS_FIELD(p, lco_cycles)) rp->lco_cycles = p->lco_cycles;
    if (HAS_FIELD(p, hysteresis)) rp->hysteresis = p->hysteresis;
    if (HAS_FIELD(p, sv_tol)) rp->sv_tol = p->sv_tol;
    if (HAS_FIELD(p, pencil_l)) rp->pencil_l = p->pencil_l;
    if (HAS_FIELD(p, log)) rp->log = p->log;
    if (HAS_FIELD(p, log_user)) rp->log_user = p->log_user;
    if (HAS_FIELD(p, error_text)) rp->error_text = p->error_text;
    if (HAS_FIELD(p, error_text_size)) rp->error_text_size = p->error_text_size;
    if (!rp->error_text) rp->error_text_size = 0;
    aeroserv__err_init(e, rp->log, rp->log_user);
    if (!(rp->zeta_tol >= 0.0 && rp->zeta_tol < 0.5))
        return aeroserv__fail(e, AEROSERV_ERR_OUT_OF_RANGE, "zeta_tol: %g outside [0, 0.5)",
                              rp->zeta_tol);
    if (!(rp->lco_tol > 0.0 && rp->lco_tol < 1.0))
        return aeroserv__fail(e, AEROSERV_ERR_OUT_OF_RANGE, "lco_tol: %g outside (0, 1)",
                              rp->lco_tol);
    if (rp->lco_cycles < 1 || rp->lco_cycles > 100)
        return aeroserv__fail(e, AEROSERV_ERR_OUT_OF_RANGE, "lco_cycles: %d outside 1..100",
                              rp->lco_cycles);
    if (!(rp->hysteresis > 0.0 && rp->hysteresis < 0.5))
        return aeroserv__fail(e, AEROSERV_ERR_OUT_OF_RANGE, "hysteresis: %g outside (0, 0.5)",
                              rp->hysteresis);
    if (!(rp->sv_tol > 0.0 && rp->sv_tol < 1.0))
        return aeroserv__fail(e, AEROSERV_ERR_OUT_OF_RANGE, "sv_tol: %g outside (0, 1)",
                              rp->sv_tol);
    if (rp->pencil_l < 0)
        return aeroserv__fail(e, AEROSERV_ERR_OUT_OF_RANGE, "pencil_l: %d is negative",
                              rp->pencil_l);
    return AEROSERV_OK;
}

static aeroserv_status check_signal(aeroserv__err *e, const double *y, size_t n, double dt)
{
    if (!y) return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "y: NULL signal");
    if (n < IDF_MIN_SAMPLES)
        return aeroserv__fail(e, AEROSERV_ERR_OUT_OF_RANGE, "n: %zu samples, need at least %d",
                              n, IDF_MIN_SAMPLES);
    if (!(dt > 0.0) || !isfinite(dt))
        return aeroserv__fail(e, AEROSERV_ERR_OUT_OF_RANGE,
                              "dt: %g, must be positive and finite", dt);
    for (size_t k = 0; k < n; k++)
        if (!isfinite(y[k]))
            return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "y[%zu]: non-finite sample (%g)",
                                  k, y[k]);
    return AEROSERV_OK;
}

/* Copy the message out (if any) and return st. */
static aeroserv_status finish(const aeroserv__err *e, const aeroserv_identify_params *rp,
                              aeroserv_status st)
{
    if (st != AEROSERV_OK) aeroserv__export_error(e, rp->error_text, rp->error_text_size);
    return st;
}

/* ---- extrema and cycles ---------------------------------------------------------- */

/* One refined extremum. */
typedef struct idf_ext {
    size_t k;   /* sample index of the extreme sample */
    int type;   /* +1 maximum, -1 minimum */
    double t;   /* interpolated time */
    double v;   /* interpolated value */
} idf_ext;

/* One cycle, centred on a peak: amplitude (half peak-to-valley, the valley being the
 * mean of the two neighbouring troughs) and mean (midpoint) at the peak's time. */
typedef struct idf_cycle {
    double t, amp, mean;
} idf_cycle;

/* Extrema with hysteresis h (zigzag): an extremum is confirmed once the signal has come
 * back from it by more than h. Boundary samples are never extrema; the last candidate
 * (not confirmed) is dropped. Types alternate. Returns the count written to ext (<= n). */
static size_t zigzag(const double *y, size_t n, double h, idf_ext *ext)
{
    size_t m = 0, ihi = 0, ilo = 0;
    double hi = y[0], lo = y[0];
    int mode = 0; /* 0 undecided, +1 looking for a maximum, -1 for a minimum */
    for (size_t k = 1; k < n; k++) {
        double v = y[k];
        if (mode >= 0 && v > hi) { hi = v; ihi = k; }
        if (mode <= 0 && v < lo) { lo = v; ilo = k; }
        if (mode >= 0 && hi - v > h) {
            if (ihi > 0) ext[m++] = (idf_ext){ ihi, +1, 0.0, hi };
            mode = -1; lo = v; ilo = k;
        } else if (mode <= 0 && v - lo > h) {
            if (ilo > 0) ext[m++] = (idf_ext){ ilo, -1, 0.0, lo };
            mode = +1; hi = v; ihi = k;
        }
    }
    return m;
}

/* Parabola through the samples k - s .. k + s (least squares; the three-point parabola
 * for s = 1): vertex time and value. Falls back to the sample when the parabola is
 * degenerate or its vertex lies outside the window. */
static void refine(const double *y, size_t n, double dt, size_t s, idf_ext *x)
{
    size_t k = x->k;
    if (s > k) s = k;
    if (k + s > n - 1) s = n - 1 - k;
    x->t = (double)k * dt;
    x->v = y[k];
    if (s == 0) return;
    double s0 = 0.0, s2 = 0.0, s4 = 0.0, sy = 0.0, siy = 0.0, si2y = 0.0;
    for (size_t j = 0; j <= 2 * s; j++) {
        double i = (double)j - (double)s, i2 = i * i, v = y[k - s + j];
        s0 += 1.0; s2 += i2; s4 += i2 * i2;
        sy += v; siy += i * v; si2y += i2 * v;
    }
    double det = s0 * s4 - s2 * s2;
    double b = siy / s2, c = (s0 * si2y - s2 * sy) / det, a = (s4 * sy - s2 * si2y) / det;
    if (c == 0.0) return;
    double d = -0.5 * b / c;
    if (!(fabs(d) <= (double)s)) return;
    x->t = ((double)k + d) * dt;
    x->v = a - 0.25 * b * b / c;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, z = *(const double *)b;
    return (x > z) - (x < z);
}

/* Locate and refine the extrema of y (mean removed) with hysteresis `hyst` (fraction of
 * the range) and build the cycles. *ext (n entries) and *cyc are allocated here.
 * Returns -1 on allocation failure, else 0; *next, *ncyc the counts, *period_out twice
 * the median spacing of successive extrema in samples (0 if fewer than 2). */
static int analyse_cycles(const double *y, size_t n, double dt, double hyst, idf_ext **ext_out,
                          size_t *next, idf_cycle **cyc_out, size_t *ncyc, double *period_out)
{
    *period_out = 0.0;
    *ext_out = NULL;
    *cyc_out = NULL;
    *next = *ncyc = 0;
    double *yc = aeroserv__malloc_array(n, sizeof *yc);
    idf_ext *ext = aeroserv__malloc_array(n, sizeof *ext);
    idf_cycle *cyc = aeroserv__malloc_array(n, sizeof *cyc);
    double *gap = aeroserv__malloc_array(n, sizeof *gap);
    if (!yc || !ext || !cyc || !gap) {
        free(yc); free(ext); free(cyc); free(gap);
        return -1;
    }
    double mean = 0.0, lo = y[0], hi = y[0];
    for (size_t k = 0; k < n; k++) {
        mean += y[k];
        if (y[k] < lo) lo = y[k];
        if (y[k] > hi) hi = y[k];
    }
    mean /= (double)n;
    for (size_t k = 0; k < n; k++) yc[k] = y[k] - mean;
    size_t m = zigzag(yc, n, hyst * (hi - lo), ext);

    /* stride of the parabola: about a 32nd of the period (2 x median extremum spacing),
     * so that the curvature it sees stands above sample noise; 1 for coarse sampling */
    size_t s = 1;
    if (m >= 2) {
        for (size_t i = 0; i + 1 < m; i++) gap[i] = (double)(ext[i + 1].k - ext[i].k);
        qsort(gap, m - 1, sizeof *gap, cmp_double);
        double period = 2.0 * gap[(m - 1) / 2];
        *period_out = period;
        double sd = floor(period / IDF_STRIDE_DIV + 0.5);
        if (sd > 1.0) s = (size_t)sd;
    }
    for (size_t i = 0; i < m; i++) {
        refine(yc, n, dt, s, &ext[i]);
        ext[i].v += mean;
    }
    size_t c = 0;
    for (size_t i = 1; i + 1 < m; i++) {
        if (ext[i].type != +1) continue;
        double valley = 0.5 * (ext[i - 1].v + ext[i + 1].v);
        cyc[c].t = ext[i].t;
        cyc[c].amp = 0.5 * (ext[i].v - valley);
        cyc[c].mean = 0.5 * (ext[i].v + valley);
        if (cyc[c].amp > 0.0) c++;
    }
    free(yc);
    free(gap);
    *ext_out = ext;
    *next = m;
    *cyc_out = cyc;
    *ncyc = c;
    return 0;
}

/* Least-squares line y = a + b x; returns 0, or -1 when x has no spread. */
static int line_fit(const double *x, const double *y, size_t m, double *a, double *b)
{
    double sx = 0.0, sy = 0.0;
    for (size_t i = 0; i < m; i++) { sx += x[i]; sy += y[i]; }
    double mx = sx / (double)m, my = sy / (double)m, sxx = 0.0, sxy = 0.0;
    for (size_t i = 0; i < m; i++) {
        sxx += (x[i] - mx) * (x[i] - mx);
        sxy += (x[i] - mx) * (y[i] - my);
    }
    if (!(sxx > 0.0)) return -1;
    *b = sxy / sxx;
    *a = my - *b * mx;
    return 0;
}

/* Log-decrement fit of cycles c[0..m-1] (m >= 2): exponential envelope and period.
 * Returns 0, or -1 if the times are degenerate or allocation fails. */
static int fit_cycles(const idf_cycle *c, size_t m, aeroserv_damping_estimate *est)
{
    double *x = aeroserv__malloc_array(m, sizeof *x);
    double *v = aeroserv__malloc_array(m, sizeof *v);
    if (!x || !v) { free(x); free(v); return -1; }
    /* cycle numbers from the median spacing (tolerates a missed peak) */
    for (size_t i = 0; i + 1 < m; i++) x[i] = c[i + 1].t - c[i].t;
    qsort(x, m - 1, sizeof *x, cmp_double);
    double tmed = x[(m - 2) / 2];
    int rc = -1;
    if (tmed > 0.0) {
        for (size_t i = 0; i < m; i++) {
            x[i] = floor((c[i].t - c[0].t) / tmed + 0.5);
            v[i] = c[i].t;
        }
        double t0, td, la, slope;
        if (line_fit(x, v, m, &t0, &td) == 0 && td > 0.0) {
            for (size_t i = 0; i < m; i++) {
                x[i] = c[i].t;
                v[i] = log(c[i].amp);
            }
            if (line_fit(x, v, m, &la, &slope) == 0) {
                double sigma = -slope, wd = 2.0 * PI / td;
                double omega = hypot(wd, sigma);
                double a0 = exp(la), res = 0.0, en = 0.0;
                for (size_t i = 0; i < m; i++) {
                    double f = a0 * exp(-sigma * c[i].t);
                    res += (c[i].amp - f) * (c[i].amp - f);
                    en += c[i].amp * c[i].amp;
                }
                est->zeta = sigma / omega;
                est->omega = omega;
                est->amplitude = a0;
                est->confidence = en > 0.0 ? fmax(0.0, fmin(1.0, 1.0 - res / en)) : 0.0;
                est->n_modes_used = 1;
                rc = 0;
            }
        }
    }
    free(x);
    free(v);
    return rc;
}

aeroserv_status aeroserv_identify_log_decrement(const double *y, size_t n, double dt,
                                                aeroserv_damping_estimate *out,
                                                const aeroserv_identify_params *p)
{
    aeroserv__err e;
    aeroserv_identify_params rp;
    aeroserv_status st = read_params(&e, p, &rp);
    if (st != AEROSERV_OK) return finish(&e, &rp, st);
    st = check_signal(&e, y, n, dt);
    if (st != AEROSERV_OK) return finish(&e, &rp, st);
    if (!out)
        return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "out: NULL"));
    idf_ext *ext;
    idf_cycle *cyc;
    size_t next, ncyc;
    double period;
    if (analyse_cycles(y, n, dt, rp.hysteresis, &ext, &next, &cyc, &ncyc, &period) != 0)
        return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "out of memory"));
    aeroserv_damping_estimate est = { 0 };
    if (ncyc < 3) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NOT_CONVERGED,
                            "log decrement: %zu peak(s) with a trough on each side, need at "
                            "least 3", ncyc);
    } else if (fit_cycles(cyc, ncyc, &est) != 0) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "out of memory");
    } else {
        *out = est;
    }
    free(ext);
    free(cyc);
    return finish(&e, &rp, st);
}

/* ---- matrix pencil ---------------------------------------------------------------- */

/* One mode of the pencil's model. */
typedef struct idf_mode {
    aeroserv_damping_estimate est;
    double amp_end;  /* amplitude at the last sample (all channels: the root sum of squares) */
    double amp_end_ch[AEROSERV_IDENTIFY_MAX_DOF]; /* per channel (pencil_mc) */
    int real;        /* 1 for a real pole */
    int constant;    /* 1 for z = 1 (a constant offset) */
} idf_mode;

static aeroserv_status pencil_mc(aeroserv__err *e, const double *y, size_t n, size_t nch, double dt, int max_modes,
                                 const aeroserv_identify_params *rp, idf_mode *modes, int *nm);

/* Matrix pencil of y with at most 2 max_modes + 1 poles. Writes up to *nm modes (capacity
 * 2 max_modes + 1) in amplitude order and the model's confidence. */
static aeroserv_status pencil(aeroserv__err *e, const double *y, size_t n, double dt,
                              int max_modes, const aeroserv_identify_params *rp, idf_mode *modes,
                              int *nm)
{
    return pencil_mc(e, y, n, 1, dt, max_modes, rp, modes, nm);
}

/* The same on nch channels at once (y: n x nch, row-major), poles common to all: the
 * Hankel matrices of the channels stacked (the multi-channel matrix pencil), the amplitudes
 * fitted per channel. */
static aeroserv_status pencil_mc(aeroserv__err *e, const double *y, size_t n, size_t nch, double dt, int max_modes,
                                 const aeroserv_identify_params *rp, idf_mode *modes, int *nm)
{
    *nm = 0;
    size_t L = rp->pencil_l > 0 ? (size_t)rp->pencil_l : n / 3;
    if (rp->pencil_l == 0 && L > IDF_AUTO_L_MAX) L = IDF_AUTO_L_MAX;
    if (L < 2 || L > n - 2)
        return aeroserv__fail(e, AEROSERV_ERR_OUT_OF_RANGE,
                              "pencil_l: %zu outside 2..%zu for %zu samples", L, n - 2, n);
    size_t C = L + 1, R = (n - L) * nch, B = IDF_QR_BLOCK, ld = C + B;
    aeroserv_status st = AEROSERV_OK;
    double *W = aeroserv__malloc_array(ld * C, sizeof *W);
    double *Rt = aeroserv__calloc_array(C * C, sizeof *Rt);
    double *tau = aeroserv__malloc_array(C, sizeof *tau);
    double *sv = aeroserv__malloc_array(C, sizeof *sv);
    double *vt = aeroserv__malloc_array(C * C, sizeof *vt);
    double *sup = aeroserv__malloc_array(C, sizeof *sup);
    double *V1 = NULL, *V2 = NULL, *X = NULL, *wr = NULL, *wi = NULL;
    double complex *Z = NULL, *rhs = NULL, *lz = NULL;
    if (!W || !Rt || !tau || !sv || !vt || !sup) {
        st = aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "out of memory");
        goto done;
    }
    /* R factor of the Hankel matrix Y (R x C, Y(i, j) = y[i + j]) by blocks of rows:
     * QR of [R_prev; next rows]; Y and R have the same singular values and right
     * singular vectors. */
    for (size_t r0 = 0; r0 < R; r0 += B) {
        size_t b = R - r0 < B ? R - r0 : B, m = C + b;
        for (size_t j = 0; j < C; j++) {
            for (size_t i = 0; i < C; i++) W[i + j * ld] = i <= j ? Rt[i + j * C] : 0.0;
            for (size_t i = 0; i < b; i++) { /* row g: channel g / (n - L), Hankel row g % (n - L) */
                const size_t g = r0 + i, ch = g / (n - L), row = g % (n - L);
                W[C + i + j * ld] = y[(row + j) * nch + ch];
            }
        }
        lapack_int info = LAPACKE_dgeqrf(LAPACK_COL_MAJOR, (lapack_int)m, (lapack_int)C, W,
                                         (lapack_int)ld, tau);
        if (info != 0) {
            st = aeroserv__fail(e, AEROSERV_ERR_LAPACK, "matrix pencil: dgeqrf info %d",
                                (int)info);
            goto done;
        }
        for (size_t j = 0; j < C; j++)
            for (size_t i = 0; i < C; i++) Rt[i + j * C] = i <= j ? W[i + j * ld] : 0.0;
    }
    lapack_int info = LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'N', 'S', (lapack_int)C, (lapack_int)C,
                                     Rt, (lapack_int)C, sv, NULL, 1, vt, (lapack_int)C, sup);
    if (info != 0) {
        st = aeroserv__fail(e, AEROSERV_ERR_LAPACK, "matrix pencil: dgesvd info %d", (int)info);
        goto done;
    }
    if (!(sv[0] > 0.0)) {
        st = aeroserv__fail(e, AEROSERV_ERR_NOT_CONVERGED,
                            "matrix pencil: the signal is identically zero");
        goto done;
    }
    size_t M = 0;
    while (M < C && sv[M] > rp->sv_tol * sv[0]) M++;
    size_t mcap = 2 * (size_t)max_modes + 1;
    if (M > mcap) M = mcap;
    if (M > L) M = L;
    if (M < 1) M = 1;

    /* V' = first M right singular vectors (C x M); V1 = V' without its last row, V2
     * without its first; the poles are the eigenvalues of pinv(V1) V2. */
    V1 = aeroserv__malloc_array(L * M, sizeof *V1);
    V2 = aeroserv__malloc_array(L * M, sizeof *V2);
    X = aeroserv__malloc_array(M * M, sizeof *X);
    wr = aeroserv__malloc_array(M, sizeof *wr);
    wi = aeroserv__malloc_array(M, sizeof *wi);
    Z = aeroserv__malloc_array(n * M, sizeof *Z);
    rhs = aeroserv__malloc_array(n * nch, sizeof *rhs);
    lz = aeroserv__malloc_array(M, sizeof *lz);
    if (!V1 || !V2 || !X || !wr || !wi || !Z || !rhs || !lz) {
        st = aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "out of memory");
        goto done;
    }
    for (size_t j = 0; j < M; j++)
        for (size_t i = 0; i < L; i++) {
            V1[i + j * L] = vt[j + i * C];
            V2[i + j * L] = vt[j + (i + 1) * C];
        }
    info = LAPACKE_dgels(LAPACK_COL_MAJOR, 'N', (lapack_int)L, (lapack_int)M, (lapack_int)M, V1,
                         (lapack_int)L, V2, (lapack_int)L);
    if (info != 0) {
        st = aeroserv__fail(e, AEROSERV_ERR_LAPACK, "matrix pencil: dgels info %d", (int)info);
        goto done;
    }
    for (size_t j = 0; j < M; j++)
        for (size_t i = 0; i < M; i++) X[i + j * M] = V2[i + j * L];
    info = LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', (lapack_int)M, X, (lapack_int)M, wr, wi,
                         NULL, 1, NULL, 1);
    if (info != 0) {
        st = aeroserv__fail(e, AEROSERV_ERR_LAPACK, "matrix pencil: dgeev info %d", (int)info);
        goto done;
    }

    /* amplitudes: min || V b - y || with V(k, j) = z_j^k, each column scaled by
     * max(1, |z_j|^(n-1))^-1 against overflow (z^k = exp(k ln z), accurate for large k) */
    double shift[IDF_MAX_MODES * 2 + 1];
    for (size_t j = 0; j < M; j++) {
        double complex z = wr[j] + wi[j] * I;
        if (cabs(z) < 1e-300) z = 1e-300;
        lz[j] = clog(z);
        shift[j] = fmax(0.0, (double)(n - 1) * creal(lz[j]));
        for (size_t k = 0; k < n; k++) Z[k + j * n] = cexp((double)k * lz[j] - shift[j]);
    }
    double en = 0.0;
    for (size_t c = 0; c < nch; c++)
        for (size_t k = 0; k < n; k++) {
            rhs[k + c * n] = y[k * nch + c];
            en += y[k * nch + c] * y[k * nch + c];
        }
    info = LAPACKE_zgels(LAPACK_COL_MAJOR, 'N', (lapack_int)n, (lapack_int)M, (lapack_int)nch, Z,
                         (lapack_int)n, rhs, (lapack_int)n);
    if (info != 0) {
        st = aeroserv__fail(e, AEROSERV_ERR_LAPACK, "matrix pencil: zgels info %d", (int)info);
        goto done;
    }
    double res = 0.0;
    for (size_t c = 0; c < nch; c++)
        for (size_t k = M; k < n; k++) res += creal(rhs[k + c * n] * conj(rhs[k + c * n]));
    double conf = fmax(0.0, fmin(1.0, 1.0 - res / en));

    int cnt = 0;
    for (size_t j = 0; j < M; j++) {
        if (wi[j] < 0.0) continue; /* the conjugate of the preceding pole */
        idf_mode md;
        memset(&md, 0, sizeof md);
        double complex s = lz[j] / dt;
        double ab2 = 0.0, ge = (double)(n - 1) * creal(lz[j]);
        for (size_t c = 0; c < nch; c++) {
            double ab = cabs(rhs[j + c * n]) * exp(-shift[j]); /* |b_j| at t = 0 */
            if (wi[j] != 0.0) ab *= 2.0;
            ab2 += ab * ab;
            if (c < AEROSERV_IDENTIFY_MAX_DOF) md.amp_end_ch[c] = ge > 700.0 ? DBL_MAX : ab * exp(ge);
        }
        md.real = wi[j] == 0.0 && wr[j] > 0.0;
        md.est.amplitude = sqrt(ab2);
        md.est.omega = cabs(s);
        if (md.est.omega > 0.0)
            md.est.zeta = -creal(s) / md.est.omega;
        /* a real pole that changes by less than 0.1 % over the record is an offset */
        md.constant = md.real && fabs(creal(lz[j])) * (double)(n - 1) < 1e-3;
        md.amp_end = ge > 700.0 ? DBL_MAX : md.est.amplitude * exp(ge);
        md.est.confidence = conf;
        modes[cnt++] = md;
    }
    for (int j = 0; j < cnt; j++) modes[j].est.n_modes_used = cnt;
    /* sort by amplitude, dominant first (insertion sort: a handful of modes) */
    for (int i = 1; i < cnt; i++) {
        idf_mode t = modes[i];
        int j = i - 1;
        while (j >= 0 && modes[j].est.amplitude < t.est.amplitude) {
            modes[j + 1] = modes[j];
            j--;
        }
        modes[j + 1] = t;
    }
    *nm = cnt;
done:
    free(W); free(Rt); free(tau); free(sv); free(vt); free(sup);
    free(V1); free(V2); free(X); free(wr); free(wi); free(Z); free(rhs); free(lz);
    return st;
}

aeroserv_status aeroserv_identify_matrix_pencil(const double *y, size_t n, double dt,
                                                int max_modes, aeroserv_damping_estimate *modes,
                                                int *n_modes, const aeroserv_identify_params *p)
{
    aeroserv__err e;
    aeroserv_identify_params rp;
    if (n_modes) *n_modes = 0;
    aeroserv_status st = read_params(&e, p, &rp);
    if (st != AEROSERV_OK) return finish(&e, &rp, st);
    st = check_signal(&e, y, n, dt);
    if (st != AEROSERV_OK) return finish(&e, &rp, st);
    if (!modes || !n_modes)
        return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "%s: NULL",
                                              !modes ? "modes" : "n_modes"));
    if (max_modes < 1 || max_modes > IDF_MAX_MODES)
        return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE,
                                              "max_modes: %d outside 1..%d", max_modes,
                                              IDF_MAX_MODES));
    idf_mode md[IDF_MAX_MODES * 2 + 1];
    int nm = 0;
    st = pencil(&e, y, n, dt, max_modes, &rp, md, &nm);
    if (st != AEROSERV_OK) return finish(&e, &rp, st);
    int w = nm < max_modes ? nm : max_modes;
    for (int i = 0; i < w; i++) modes[i] = md[i].est;
    *n_modes = w;
    return AEROSERV_OK;
}

/* ---- classification ---------------------------------------------------------------- */

/* The pencil's non-constant mode with the largest amplitude at the end of the record, if
 * the fit is trusted. Returns 1 and fills *dom, or 0 (also when the pencil fails: the
 * classification goes on without it); *oom is set when it failed for lack of memory. */
static int pencil_end_dominant(const double *y, size_t n, double dt,
                               const aeroserv_identify_params *rp, idf_mode *dom, int *oom)
{
    idf_mode md[IDF_CLASSIFY_MODES * 2 + 1];
    int nm = 0;
    aeroserv__err e2;
    aeroserv__err_init(&e2, NULL, NULL);
    aeroserv_status pst = pencil(&e2, y, n, dt, IDF_CLASSIFY_MODES, rp, md, &nm);
    if (pst == AEROSERV_ERR_NO_MEMORY) *oom = 1;
    if (pst != AEROSERV_OK) return 0;
    /* a mode far larger than the signal is half of an ill-conditioned cancelling pair
     * (e.g. two real poles near 1 standing in for a linear ramp): not a physical mode */
    double ymax = 0.0;
    for (size_t k = 0; k < n; k++) ymax = fmax(ymax, fabs(y[k]));
    int best = -1;
    for (int i = 0; i < nm; i++)
        if (!md[i].constant && md[i].est.amplitude <= IDF_MODE_AMP_MAX * ymax &&
            (best < 0 || md[i].amp_end > md[best].amp_end))
            best = i;
    if (best < 0 || md[best].est.confidence < IDF_PENCIL_CONF) return 0;
    *dom = md[best];
    return 1;
}

/* The record is long enough for the mode: one damped period of an oscillatory mode, or
 * a change by a factor e^0.5 of a real one. */
static int pencil_spans(const idf_mode *md, double tspan)
{
    double z = md->est.zeta, w = md->est.omega;
    if (md->real) return w * tspan >= 0.5;
    return w * sqrt(fmax(0.0, 1.0 - z * z)) * tspan >= 2.0 * PI;
}

static aeroserv_response_kind kind_from_zeta(double zeta, double tol)
{
    if (zeta > tol) return AEROSERV_RESPONSE_DECAYING;
    if (zeta < -tol) return AEROSERV_RESPONSE_GROWING;
    return AEROSERV_RESPONSE_NEUTRAL;
}

aeroserv_status aeroserv_identify_classify(const double *y, size_t n, double dt,
                                           aeroserv_response_kind *kind,
                                           aeroserv_damping_estimate *dominant,
                                           double *lco_amplitude,
                                           const aeroserv_identify_params *p)
{
    aeroserv__err e;
    aeroserv_identify_params rp;
    aeroserv_status st = read_params(&e, p, &rp);
    if (st != AEROSERV_OK) return finish(&e, &rp, st);
    st = check_signal(&e, y, n, dt);
    if (st != AEROSERV_OK) return finish(&e, &rp, st);
    if (!kind) return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "kind: NULL"));

    aeroserv_response_kind k = AEROSERV_RESPONSE_UNKNOWN;
    aeroserv_damping_estimate est = { 0 };
    double lco = 0.0;
    idf_mode dom;
    int oom = 0;

    double lo = y[0], hi = y[0];
    for (size_t i = 0; i < n; i++) {
        if (y[i] < lo) lo = y[i];
        if (y[i] > hi) hi = y[i];
    }
    if (hi == lo) { /* no motion at all */
        *kind = AEROSERV_RESPONSE_NEUTRAL;
        est.confidence = 1.0;
        if (dominant) *dominant = est;
        if (lco_amplitude) *lco_amplitude = 0.0;
        return AEROSERV_OK;
    }
    double h = rp.hysteresis * (hi - lo);
    idf_ext *ext;
    idf_cycle *cyc;
    size_t next, m;
    double period;
    if (analyse_cycles(y, n, dt, rp.hysteresis, &ext, &next, &cyc, &m, &period) != 0)
        return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "out of memory"));

    /* 2. non-oscillatory divergence over the last quarter */
    size_t k0 = n - n / 4, kmid = (k0 + n - 1) / 2;
    int ext_late = next > 0 && ext[next - 1].k >= k0;
    double d_last = y[n - 1] - y[k0], d1 = y[kmid] - y[k0], d2 = y[n - 1] - y[kmid];
    if (!ext_late && fabs(y[n - 1] - y[0]) > fabs(y[k0] - y[0]) && fabs(d_last) > h &&
        d_last * (y[n - 1] - y[0]) > 0.0 && d1 * d2 > 0.0 && fabs(d2) >= IDF_DIV_ACCEL * fabs(d1)) {
        k = AEROSERV_RESPONSE_DIVERGENCE;
        if (pencil_end_dominant(y, n, dt, &rp, &dom, &oom)) est = dom.est;
        goto out;
    }

    /* 3. too few cycles for the peak analysis (or "cycles" of fewer than 6 samples, which
     *    are noise, not a resolved oscillation): the pencil decides, if it fits */
    if (m < 3 || period < IDF_MIN_PERIOD_SAMPLES) {
        if (n >= IDF_PENCIL_MIN_SAMPLES && pencil_end_dominant(y, n, dt, &rp, &dom, &oom) &&
            pencil_spans(&dom, (double)(n - 1) * dt)) {
            est = dom.est;
            k = dom.real && est.zeta < 0.0 ? AEROSERV_RESPONSE_DIVERGENCE
                                            : kind_from_zeta(est.zeta, rp.zeta_tol);
        }
        goto out;
    }

    /* 4. weak divergence: the cycle mean drifts by more than the oscillation amplitude
     *    and is still moving at the end */
    {
        size_t nc = (size_t)rp.lco_cycles;
        size_t j = m - 1 > nc ? m - 1 - nc : 0;
        double drift = cyc[m - 1].mean - cyc[0].mean;
        double rate_avg = drift / (cyc[m - 1].t - cyc[0].t);
        double rate_end = (cyc[m - 1].mean - cyc[j].mean) / (cyc[m - 1].t - cyc[j].t);
        if (fabs(drift) > cyc[m - 1].amp && rate_end * (drift > 0.0 ? 1.0 : -1.0) >=
                                                IDF_DRIFT_RATE * fabs(rate_avg)) {
            k = AEROSERV_RESPONSE_DIVERGENCE;
            if (pencil_end_dominant(y, n, dt, &rp, &dom, &oom)) est = dom.est;
            goto out;
        }
    }

    /* 5., 6. oscillatory: whole-record log decrement and the last cycles */
    {
        aeroserv_damping_estimate g = { 0 }, loc = { 0 }, first = { 0 };
        if (fit_cycles(cyc, m, &g) != 0) {
            st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "out of memory");
            goto out;
        }
        size_t nc = (size_t)rp.lco_cycles;
        size_t nl = m >= nc + 1 ? nc + 1 : m; /* peaks spanning the last cycles */
        const idf_cycle *last = cyc + (m - nl);
        if (fit_cycles(last, nl, &loc) != 0 || fit_cycles(cyc, nl, &first) != 0) {
            st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "out of memory");
            goto out;
        }
        double amin = last[0].amp, amax = last[0].amp, amean = 0.0;
        for (size_t i = 0; i < nl; i++) {
            amin = fmin(amin, last[i].amp);
            amax = fmax(amax, last[i].amp);
            amean += last[i].amp;
        }
        amean /= (double)nl;
        int settled = m >= nc + 1 && (amax - amin) / amean < rp.lco_tol;
        est = g;
        if (settled) {
            /* a limit cycle was reached: the first cycles grew or decayed at a rate
             * that differs from the settled one (a linear mode keeps its rate) */
            if (fabs(first.zeta - loc.zeta) > rp.zeta_tol) {
                k = AEROSERV_RESPONSE_LIMIT_CYCLE;
                lco = amean;
                est = loc;
                est.amplitude = amean;
            } else {
                k = AEROSERV_RESPONSE_NEUTRAL;
            }
        } else if (g.zeta < -rp.zeta_tol && loc.zeta < 0.0) {
            k = AEROSERV_RESPONSE_GROWING;
        } else if (g.zeta > rp.zeta_tol && loc.zeta > 0.0) {
            k = AEROSERV_RESPONSE_DECAYING;
        } else if (fabs(g.zeta) <= rp.zeta_tol) {
            k = AEROSERV_RESPONSE_NEUTRAL;
        }
    }
out:
    free(ext);
    free(cyc);
    if (st == AEROSERV_OK && oom)
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "out of memory");
    if (st != AEROSERV_OK) return finish(&e, &rp, st);
    *kind = k;
    if (dominant) *dominant = est;
    if (lco_amplitude) *lco_amplitude = lco;
    return AEROSERV_OK;
}

/* ---- every mode ------------------------------------------------------------------ */

/* Log decrement of y[0..m) into zeta; 0 on success (at least 3 cycles found). */
static int part_zeta(const double *y, size_t m, double dt, const aeroserv_identify_params *rp, double *zeta)
{
    if (m < IDF_MIN_SAMPLES) return -1;
    aeroserv_damping_estimate est;
    aeroserv_identify_params q = *rp;
    q.log = NULL;
    q.error_text = NULL;
    q.error_text_size = 0;
    if (aeroserv_identify_log_decrement(y, m, dt, &est, &q) != AEROSERV_OK) return -1;
    *zeta = est.zeta;
    return 0;
}

static int is_unstable(aeroserv_response_kind k)
{
    return k == AEROSERV_RESPONSE_GROWING || k == AEROSERV_RESPONSE_LIMIT_CYCLE || k == AEROSERV_RESPONSE_DIVERGENCE;
}

/* Half peak-to-peak of x[k stride + off] over the samples [k0, n). */
static double half_range(const double *x, size_t n, size_t stride, size_t off, size_t k0)
{
    double lo = INFINITY, hi = -INFINITY;
    for (size_t k = k0; k < n; k++) {
        const double v = x[k * stride + off];
        lo = fmin(lo, v);
        hi = fmax(hi, v);
    }
    return hi > lo ? 0.5 * (hi - lo) : 0.0;
}

/* Is the pole (z, w) less stable than (z0, w0)? By the growth rate -zeta omega (a real
 * pole's is its rate), so that a slow real pole does not outrank a growing oscillation by
 * its zeta of -1; anything is less stable than no pole (z0 = INFINITY). */
static int less_stable(double z, double w, double z0, double w0)
{
    return !isfinite(z0) || -z * w > -z0 * w0;
}

/* The aeroelastic modes of the modal coordinates eta (n x nd): the multi-channel pencil,
 * each pole's energy at the end in the in-vacuo modal energy, which ones count. Returns
 * the number written to poles (0 when the fit failed), *conf its confidence, the least
 * stable significant pole in *zmin, *wmin when zmin is not NULL (unchanged when none; *zmin
 * starts at INFINITY), and *real_growth when it is not NULL. */
static int aeroelastic_poles(const double *eta, size_t n, size_t nd, double dt, const double *w,
                             const aeroserv_identify_params *rp, aeroserv_aeroelastic_mode *poles, int cap,
                             double *conf, double *zmin, double *wmin, int *real_growth)
{
    idf_mode md[IDF_AE_MODES * 2 + 1];
    int nm = 0;
    aeroserv__err e2;
    aeroserv__err_init(&e2, NULL, NULL);
    if (n < IDF_PENCIL_MIN_SAMPLES || pencil_mc(&e2, eta, n, nd, dt, IDF_AE_MODES, rp, md, &nm) != AEROSERV_OK)
        return 0;
    double emax = 0.0, esum = 0.0, en[IDF_AE_MODES * 2 + 1];
    for (size_t k = 0; k < n * nd; k++) emax = fmax(emax, fabs(eta[k]));
    for (int i = 0; i < nm; i++) {
        en[i] = 0.0;
        if (md[i].constant || md[i].est.amplitude > IDF_MODE_AMP_MAX * emax * sqrt((double)nd)) continue;
        for (size_t j = 0; j < nd; j++) en[i] += 0.5 * w[j] * w[j] * md[i].amp_end_ch[j] * md[i].amp_end_ch[j];
        esum += en[i];
    }
    const double tspan = (double)(n - 1) * dt;
    int cnt = 0;
    for (int i = 0; i < nm && esum > 0.0; i++) {
        if (en[i] <= 0.0) continue;
        aeroserv_aeroelastic_mode m;
        m.real = md[i].real || md[i].est.omega == 0.0;
        m.omega = md[i].est.omega;
        m.zeta = md[i].est.zeta;
        if (m.real) m.zeta = md[i].est.zeta >= 0.0 ? 1.0 : -1.0;
        m.energy_share = en[i] / esum;
        /* oscillatory poles only: a short record's fit soaks up nonlinearity and noise in
         * slow real poles, so a non-oscillatory departure is left to the divergence test */
        m.significant = !m.real && m.energy_share >= IDF_AE_SHARE && pencil_spans(&md[i], tspan) &&
                        md[i].est.confidence >= IDF_PENCIL_CONF;
        /* a growing real pole of weight that changes by e^0.5 over the record: what a
         * divergence looks like to the fit */
        if (real_growth && m.real && m.zeta < 0.0 && m.energy_share >= IDF_AE_SHARE && pencil_spans(&md[i], tspan))
            *real_growth = 1;
        if (zmin && m.significant && less_stable(m.zeta, m.omega, *zmin, *wmin)) {
            *zmin = m.zeta;
            *wmin = m.omega;
        }
        /* insert by energy share, largest first */
        int j = cnt < cap ? cnt++ : cap - 1;
        if (j == cap - 1 && cnt == cap && poles[j].energy_share >= m.energy_share) continue;
        while (j > 0 && poles[j - 1].energy_share < m.energy_share) {
            poles[j] = poles[j - 1];
            j--;
        }
        poles[j] = m;
    }
    *conf = nm > 0 ? md[0].est.confidence : 0.0;
    return cnt;
}

aeroserv_status aeroserv_identify_classify_modes(const double *q, size_t n, int n_dof, double dt,
                                                 const double *omega_modes, const double *shapes,
                                                 aeroserv_modal_response *out, const aeroserv_identify_params *p)
{
    aeroserv__err e;
    aeroserv_identify_params rp;
    aeroserv_status st = read_params(&e, p, &rp);
    if (st != AEROSERV_OK) return finish(&e, &rp, st);
    if (!q || !omega_modes || !shapes || !out ||
        out->struct_size < offsetof(aeroserv_modal_response, modes) + sizeof out->modes[0])
        return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "classify_modes: NULL argument or "
                                                                           "struct_size too small"));
    if (n_dof < 1 || n_dof > AEROSERV_IDENTIFY_MAX_DOF)
        return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE, "n_dof: %d outside 1..%d", n_dof,
                                              AEROSERV_IDENTIFY_MAX_DOF));
    if (n < IDF_MIN_SAMPLES || !(dt > 0.0) || !isfinite(dt))
        return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE,
                                              "classify_modes: %zu samples (at least %d) of dt %g (> 0)", n,
                                              IDF_MIN_SAMPLES, dt));
    const size_t nd = (size_t)n_dof;
    for (size_t k = 0; k < n * nd; k++)
        if (!isfinite(q[k]))
            return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "q[%zu]: non-finite sample (%g)",
                                                  k, q[k]));
    /* eta = Phi^-1 q for every sample: one LU of Phi, n right-hand sides */
    double *eta = aeroserv__malloc_array(n * nd, sizeof *eta);
    double lu[AEROSERV_IDENTIFY_MAX_DOF * AEROSERV_IDENTIFY_MAX_DOF];
    lapack_int ipiv[AEROSERV_IDENTIFY_MAX_DOF];
    if (!eta) return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "classify_modes: out of memory"));
    memcpy(lu, shapes, nd * nd * sizeof *lu);
    memcpy(eta, q, n * nd * sizeof *eta);
    /* the row-major n x nd samples are, column-major, an nd x n matrix whose columns are the
     * q_k; the row-major LU of Phi is the column-major LU of Phi^T, so the transposed solve
     * gives Phi X = [q_k], X = [eta_k], in place */
    lapack_int info = LAPACKE_dgetrf(LAPACK_ROW_MAJOR, n_dof, n_dof, lu, n_dof, ipiv);
    if (info == 0) {
        double rc = 0;
        double anorm = 0;
        for (size_t i = 0; i < nd; i++) {
            double r = 0;
            for (size_t j = 0; j < nd; j++) r += fabs(shapes[i * nd + j]);
            anorm = fmax(anorm, r);
        }
        if (LAPACKE_dgecon(LAPACK_ROW_MAJOR, 'I', n_dof, lu, n_dof, anorm, &rc) != 0 || !(rc > 1e-12)) info = 1;
    }
    if (info == 0)
        info = LAPACKE_dgetrs(LAPACK_COL_MAJOR, 'T', n_dof, (lapack_int)n, lu, n_dof, ipiv, eta, n_dof) == 0 ? 0 : 1;
    if (info != 0) {
        free(eta);
        return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_NONPHYSICAL, "classify_modes: singular mode shapes"));
    }
    aeroserv_modal_response res;
    memset(&res, 0, sizeof res);
    res.struct_size = out->struct_size;
    res.n_modes = n_dof;
    double *y = aeroserv__malloc_array(n, sizeof *y);
    if (!y) {
        free(eta);
        return finish(&e, &rp, aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "classify_modes: out of memory"));
    }
    double energy_sum = 0;
    size_t last_k0[AEROSERV_IDENTIFY_MAX_DOF];
    aeroserv_identify_params quiet = rp; /* the inner classifications report nothing */
    quiet.log = NULL;
    quiet.error_text = NULL;
    quiet.error_text_size = 0;
    for (size_t i = 0; i < nd; i++) {
        aeroserv_mode_response *m = &res.modes[i];
        for (size_t k = 0; k < n; k++) y[k] = eta[k * nd + i];
        aeroserv_damping_estimate dom;
        memset(&dom, 0, sizeof dom);
        double lco = 0;
        m->kind = AEROSERV_RESPONSE_UNKNOWN;
        if (aeroserv_identify_classify(y, n, dt, &m->kind, &dom, &lco, &quiet) != AEROSERV_OK)
            m->kind = AEROSERV_RESPONSE_UNKNOWN;
        m->omega = dom.omega;
        /* the first half, and the last lco_cycles + 1 cycles of the response frequency */
        m->transient = AEROSERV_RESPONSE_UNKNOWN;
        if (part_zeta(y, n / 2, dt, &rp, &m->zeta_transient) == 0)
            m->transient = kind_from_zeta(m->zeta_transient, rp.zeta_tol);
        else
            m->zeta_transient = 0;
        size_t k0 = n / 2, last_cycle0 = 0;
        if (dom.omega > 0) {
            const double period = 2 * 3.14159265358979323846 / dom.omega;
            const double span = (double)(rp.lco_cycles + 1) * period / dt;
            if (span < (double)n / 2) k0 = n - (size_t)ceil(span);
            const double one = period / dt;
            last_cycle0 = one < (double)n ? n - (size_t)ceil(one) : 0;
        }
        last_k0[i] = last_cycle0;
        m->end_state = AEROSERV_RESPONSE_UNKNOWN;
        if (m->kind == AEROSERV_RESPONSE_DIVERGENCE) {
            m->end_state = AEROSERV_RESPONSE_DIVERGENCE;
        } else if (m->kind == AEROSERV_RESPONSE_NEUTRAL && dom.omega == 0) {
            m->end_state = AEROSERV_RESPONSE_NEUTRAL; /* no motion */
        } else if (part_zeta(y + k0, n - k0, dt, &rp, &m->zeta_end) == 0) {
            const int moved = m->transient == AEROSERV_RESPONSE_GROWING || m->transient == AEROSERV_RESPONSE_DECAYING;
            if (moved && fabs(m->zeta_end) < 0.1 * fabs(m->zeta_transient))
                m->end_state = AEROSERV_RESPONSE_LIMIT_CYCLE;
            else
                m->end_state = kind_from_zeta(m->zeta_end, rp.zeta_tol);
        } else {
            m->zeta_end = 0;
        }
        m->end_amplitude = half_range(eta, n, nd, i, last_cycle0);
        const double w = omega_modes[i];
        m->energy_share = 0.5 * w * w * m->end_amplitude * m->end_amplitude;
        energy_sum += m->energy_share;
    }
    int dom_i = -1, best_i = 0;
    for (size_t i = 0; i < nd; i++) {
        aeroserv_mode_response *m = &res.modes[i];
        m->energy_share = energy_sum > 0 ? m->energy_share / energy_sum : 0;
        if (m->energy_share > res.modes[best_i].energy_share) best_i = (int)i;
        if ((is_unstable(m->kind) || is_unstable(m->end_state)) && m->energy_share >= 1e-6 &&
            (dom_i < 0 || m->energy_share > res.modes[dom_i].energy_share))
            dom_i = (int)i;
    }
    if (dom_i < 0) dom_i = best_i;
    const aeroserv_mode_response *d = &res.modes[dom_i];
    res.dominant = dom_i;
    res.kind = d->end_state == AEROSERV_RESPONSE_LIMIT_CYCLE ? AEROSERV_RESPONSE_LIMIT_CYCLE : d->kind;
    res.transient = d->transient;
    res.end_state = d->end_state;
    for (size_t j = 0; j < nd; j++) res.end_amplitude[j] = half_range(q, n, nd, j, last_k0[dom_i]);
    /* a departure without oscillation, judged in the record's own coordinates (an in-vacuo
     * coordinate mixes frequencies and can look like a drift) */
    for (size_t j = 0; j < nd && !res.divergence; j++) {
        for (size_t k = 0; k < n; k++) y[k] = q[k * nd + j];
        aeroserv_response_kind kj = AEROSERV_RESPONSE_UNKNOWN;
        if (aeroserv_identify_classify(y, n, dt, &kj, NULL, NULL, &quiet) == AEROSERV_OK &&
            kj == AEROSERV_RESPONSE_DIVERGENCE)
            res.divergence = 1;
    }
    /* the aeroelastic modes: the poles of all modal coordinates together, over the whole
     * record and over its first half (where a limit cycle still grows) */
    {
        double conf = 0.0; /* the whole record's least stable pole is the verdict's to pick */
        int real_growth = 0;
        res.n_poles = aeroelastic_poles(eta, n, nd, dt, omega_modes, &rp, res.poles, AEROSERV_IDENTIFY_MAX_POLES,
                                        &conf, NULL, NULL, &real_growth);
        res.pole_confidence = conf;
        aeroserv_aeroelastic_mode half[AEROSERV_IDENTIFY_MAX_POLES];
        double zh = INFINITY, wh = 0.0, ch = 0.0;
        if (aeroelastic_poles(eta, n / 2, nd, dt, omega_modes, &rp, half, AEROSERV_IDENTIFY_MAX_POLES, &ch, &zh,
                              &wh, NULL) > 0 &&
            isfinite(zh)) {
            res.first_half_fitted = 1;
            res.first_half_zeta = zh;
            res.first_half_omega = wh;
        }
        /* a coordinate's "divergence" stands when the fit agrees (a growing real pole) or
         * cannot explain the record; a record it fits as decaying oscillations only has a
         * residual drift, not a divergence */
        if (res.divergence && res.n_poles > 0 && conf >= IDF_PENCIL_CONF && !real_growth) res.divergence = 0;
    }
    free(y);
    free(eta);
    memcpy(out, &res, out->struct_size < sizeof res ? out->struct_size : sizeof res);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_identify_modal_verdict(const aeroserv_modal_response *m, int *unstable, double *zeta,
                                                double *omega)
{
    if (!m || !unstable || m->n_modes < 1 || m->n_modes > AEROSERV_IDENTIFY_MAX_DOF || m->dominant < 0 ||
        m->dominant >= m->n_modes)
        return AEROSERV_ERR_INVALID_ARG;
    const aeroserv_mode_response *d = &m->modes[m->dominant];
    const int fitted = d->transient == AEROSERV_RESPONSE_GROWING || d->transient == AEROSERV_RESPONSE_DECAYING ||
                       d->transient == AEROSERV_RESPONSE_NEUTRAL;
    /* the aeroelastic modes: the least stable significant one, whole record or first half */
    double zp = INFINITY, wp = 0.0; /* the largest growth rate -zeta omega decides */
    for (int i = 0; i < m->n_poles && i < AEROSERV_IDENTIFY_MAX_POLES; i++)
        if (m->poles[i].significant && less_stable(m->poles[i].zeta, m->poles[i].omega, zp, wp)) {
            zp = m->poles[i].zeta;
            wp = m->poles[i].omega;
        }
    /* the whole record decides; its first half only when it grew there and the whole record
     * shows no growth (a limit cycle reached by growth): a half-length fit is the noisier one */
    if (m->first_half_fitted && m->first_half_zeta < 0.0 && !(isfinite(zp) && zp < 0.0)) {
        zp = m->first_half_zeta;
        wp = m->first_half_omega;
    }
    if (m->divergence) { /* a coordinate departs: a growing oscillation's departure, or static divergence */
        const int flutter = isfinite(zp) && zp < 0.0;
        *unstable = 1;
        if (zeta) *zeta = flutter ? zp : -1.0;
        if (omega) *omega = flutter ? wp : 0.0;
        return AEROSERV_OK;
    }
    if (isfinite(zp)) {
        *unstable = zp < 0.0; /* the sign, so that a search brackets zeta = 0 itself */
        if (zeta) *zeta = zp;
        if (omega) *omega = wp;
        return AEROSERV_OK;
    }
    const double z = fitted ? d->zeta_transient : d->zeta_end;
    switch (m->kind) {
    case AEROSERV_RESPONSE_DECAYING: *unstable = 0; break;
    case AEROSERV_RESPONSE_GROWING:
    case AEROSERV_RESPONSE_DIVERGENCE: *unstable = 1; break;
    case AEROSERV_RESPONSE_LIMIT_CYCLE: /* reached by growth: flutter; by decay: a stable residual */
        *unstable = d->transient == AEROSERV_RESPONSE_GROWING ? 1 : d->transient == AEROSERV_RESPONSE_DECAYING ? 0 : z < 0;
        break;
    default: *unstable = z < 0;
    }
    if (zeta) *zeta = z;
    if (omega) *omega = d->omega;
    return AEROSERV_OK;
}
