/* Airfoil sections: NACA 4-digit (formula), NACA 64A symmetric (compiled-in tables),
 * Selig coordinate files / point sets (parametric spline). See docs/airfoils.md. */
#include "geometry/geometry_internal.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geometry/airfoil_tables.h"

enum { KIND_NACA4 = 1, KIND_TABLE = 2, KIND_POINTS = 3 };
enum { SURF_UPPER = 0, SURF_LOWER = 1 };

#define NACA4_BRACKETS 128 /* root-finding brackets in t for cambered NACA sections */

struct aeroserv_airfoil {
    aeroserv__err err;
    aeroserv_airfoil_info info;
    int kind;
    int mirror;      /* lower surface = mirror image of the upper one, bit for bit */
    int direct_sqrt; /* x(t) = t*t on both surfaces: get_y uses t = sqrt(x) */
    double f;        /* thickness scale factor */
    /* NACA 4-digit */
    double m, p, tau, a4;
    int closed;
    /* 64A: half-thickness spline in u = sqrt(x) */
    aeroserv__spline yt;
    /* point sets: X(s), Y(s) in cumulative chord length s, then the affine map below */
    aeroserv__spline sx, sy;
    double s_le, s_end, S[2], k;
    double lex, ley, dx, dy, c;
    /* brackets for get_y: t values (ascending, 0 .. 1) and x there, per surface */
    size_t nb[2];
    double *bt[2], *bx[2];
};

/* ------------------------------------------------------------------------------------ */
/* evaluation                                                                            */

static double naca4_yt(const aeroserv_airfoil *af, double t)
{
    if (af->closed && t == 1.0) return 0.0; /* sharp edge exactly */
    double t2 = t * t;
    return 5.0 * af->tau * af->f *
           (0.2969 * t + t2 * (-0.1260 + t2 * (-0.3516 + t2 * (0.2843 - af->a4 * t2))));
}

static void naca4_point(const aeroserv_airfoil *af, int surf, double t, double *x, double *y)
{
    double xc = t * t, yt = naca4_yt(af, t);
    if (af->m == 0.0) {
        *x = xc;
        *y = surf == SURF_UPPER ? yt : -yt;
        return;
    }
    double m = af->m, p = af->p, yc, g;
    if (xc < p) {
        yc = m / (p * p) * (2.0 * p * xc - xc * xc);
        g = 2.0 * m / (p * p) * (p - xc);
    } else {
        double q = 1.0 - p;
        yc = m / (q * q) * ((1.0 - 2.0 * p) + 2.0 * p * xc - xc * xc);
        g = 2.0 * m / (q * q) * (p - xc);
    }
    double r = sqrt(1.0 + g * g), st = g / r, ct = 1.0 / r;
    if (surf == SURF_UPPER) {
        *x = xc - yt * st;
        *y = yc + yt * ct;
    } else {
        *x = xc + yt * st;
        *y = yc - yt * ct;
    }
}

/* chord-length parameter of surface point t */
static double points_s(const aeroserv_airfoil *af, int surf, double t)
{
    if (t == 1.0) return surf == SURF_UPPER ? 0.0 : af->s_end;
    double S = af->S[surf], k = af->k;
    double sig = t * (k + (S - k) * t);
    double s = surf == SURF_UPPER ? af->s_le - sig : af->s_le + sig;
    if (s < 0.0) s = 0.0;
    if (s > af->s_end) s = af->s_end;
    return s;
}

static void points_xy(const aeroserv_airfoil *af, double s, double *x, double *y)
{
    double X = aeroserv__spline_eval(&af->sx, s, NULL, NULL);
    double Y = aeroserv__spline_eval(&af->sy, s, NULL, NULL);
    double vx = X - af->lex, vy = Y - af->ley;
    *x = (vx * af->dx + vy * af->dy) / af->c;
    *y = (vy * af->dx - vx * af->dy) / af->c * af->f;
}

static void eval_point(const aeroserv_airfoil *af, int surf, double t, double *x, double *y)
{
    int s = af->mirror ? SURF_UPPER : surf;
    switch (af->kind) {
    case KIND_NACA4:
        naca4_point(af, s, t, x, y);
        break;
    case KIND_TABLE:
        *x = t * t;
        *y = af->f * aeroserv__spline_eval(&af->yt, t, NULL, NULL);
        break;
    default:
        points_xy(af, points_s(af, s, t), x, y);
        break;
    }
    if (af->mirror && surf == SURF_LOWER) *y = -*y;
}

/* Largest-t solution of x(t) = x on one surface (the branch reached from the trailing
 * edge); the trailing-edge point if x is at or beyond it. */
static double solve_t(const aeroserv_airfoil *af, int surf, double x)
{
    if (af->direct_sqrt) return sqrt(x);
    size_t n = af->nb[surf];
    const double *bt = af->bt[surf], *bx = af->bx[surf];
    if (x >= bx[n - 1]) return 1.0;
    for (size_t i = n - 1; i > 0; i--) {
        double fa = bx[i - 1] - x, fb = bx[i] - x;
        if (!((fa <= 0.0 && fb >= 0.0) || (fa >= 0.0 && fb <= 0.0))) continue;
        double a = bt[i - 1], b = bt[i];
        if (fa == 0.0) return a;
        if (fb == 0.0) return b;
        for (int it = 0; it < 200; it++) {
            double mid = 0.5 * (a + b);
            if (!(mid > a && mid < b)) break;
            double xm, ym;
            eval_point(af, surf, mid, &xm, &ym);
            double fm = xm - x;
            if (fm == 0.0) return mid;
            if ((fm < 0.0) == (fa < 0.0))
                a = mid, fa = fm;
            else
                b = mid, fb = fm;
        }
        return fabs(fa) <= fabs(fb) ? a : b;
    }
    return 0.0;
}

static double y_at(const aeroserv_airfoil *af, int surf, double x)
{
    double xx, yy;
    eval_point(af, surf, solve_t(af, surf, x), &xx, &yy);
    return yy;
}

/* ------------------------------------------------------------------------------------ */
/* section summaries                                                                     */

typedef double (*scalar_fn)(const aeroserv_airfoil *af, double v);

/* Maximum of fn on [a, b]: sample, then golden-section search around the best sample. */
static double find_max(const aeroserv_airfoil *af, scalar_fn fn, double a, double b, int nsamp,
                       int sqrt_spacing, double *where)
{
    double best = -HUGE_VAL, vb = a;
    int kb = 0;
    for (int k = 0; k <= nsamp; k++) {
        double r = (double)k / nsamp, v = sqrt_spacing ? a + (b - a) * r * r : a + (b - a) * r;
        double fv = fn(af, v);
        if (fv > best) best = fv, vb = v, kb = k;
    }
    double lo = a, hi = b;
    if (kb > 0) {
        double r = (double)(kb - 1) / nsamp;
        lo = sqrt_spacing ? a + (b - a) * r * r : a + (b - a) * r;
    } else {
        lo = vb;
    }
    if (kb < nsamp) {
        double r = (double)(kb + 1) / nsamp;
        hi = sqrt_spacing ? a + (b - a) * r * r : a + (b - a) * r;
    } else {
        hi = vb;
    }
    const double g = 0.5 * (sqrt(5.0) - 1.0);
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = fn(af, x1), f2 = fn(af, x2);
    for (int it = 0; it < 80 && hi - lo > 1e-15; it++) {
        if (f1 < f2) {
            lo = x1, x1 = x2, f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = fn(af, x2);
        } else {
            hi = x2, x2 = x1, f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = fn(af, x1);
        }
    }
    if (f1 > best) best = f1, vb = x1;
    if (f2 > best) best = f2, vb = x2;
    if (where) *where = vb;
    return best;
}

static double naca4_thick_fn(const aeroserv_airfoil *af, double t) { return 2.0 * naca4_yt(af, t); }

static double table_thick_fn(const aeroserv_airfoil *af, double u)
{
    return 2.0 * af->f * aeroserv__spline_eval(&af->yt, u, NULL, NULL);
}

static double vert_thick_fn(const aeroserv_airfoil *af, double x)
{
    return y_at(af, SURF_UPPER, x) - y_at(af, SURF_LOWER, x);
}

static double camber_fn(const aeroserv_airfoil *af, double x)
{
    return 0.5 * (y_at(af, SURF_UPPER, x) + y_at(af, SURF_LOWER, x));
}

static double max_thickness(const aeroserv_airfoil *af)
{
    switch (af->kind) {
    case KIND_NACA4:
        return find_max(af, naca4_thick_fn, 0.0, 1.0, 200, 0, NULL);
    case KIND_TABLE:
        return find_max(af, table_thick_fn, 0.0, 1.0, 200, 0, NULL);
    default:
        return find_max(af, vert_thick_fn, 0.0, 1.0, 200, 1, NULL);
    }
}

static double te_gap(const aeroserv_airfoil *af)
{
    double xu, yu, xl, yl;
    eval_point(af, SURF_UPPER, 1.0, &xu, &yu);
    eval_point(af, SURF_LOWER, 1.0, &xl, &yl);
    return hypot(xu - xl, yu - yl);
}

/* Root-finding brackets at the given ascending t values (t[0] = 0, t[n-1] = 1). */
static aeroserv_status set_brackets(aeroserv_airfoil *af, int surf, const double *t, size_t n)
{
    af->bt[surf] = aeroserv__malloc_array(n, sizeof(double));
    af->bx[surf] = aeroserv__malloc_array(n, sizeof(double));
    if (!af->bt[surf] || !af->bx[surf])
        return aeroserv__fail(&af->err, AEROSERV_ERR_NO_MEMORY, "out of memory");
    af->nb[surf] = n;
    for (size_t i = 0; i < n; i++) {
        double y;
        af->bt[surf][i] = t[i];
        eval_point(af, surf, t[i], &af->bx[surf][i], &y);
    }
    return AEROSERV_OK;
}

/* ------------------------------------------------------------------------------------ */
/* parameters and handle                                                                 */

void aeroserv_airfoil_params_init(aeroserv_airfoil_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->name = "NACA0012";
    p->file = NULL;
    p->open_te = 0;
    p->thickness = 0.0;
}

#define HAS_FIELD(p, fld) \
    ((p)->struct_size >= offsetof(aeroserv_airfoil_params, fld) + sizeof((p)->fld))

/* Copy the fields within p->struct_size over defaults. -1 if struct_size is unusable. */
static int read_params(const aeroserv_airfoil_params *p, aeroserv_airfoil_params *rp)
{
    aeroserv_airfoil_params_init(rp);
    if (p->struct_size < sizeof(size_t)) return -1;
    if (HAS_FIELD(p, name)) rp->name = p->name;
    if (HAS_FIELD(p, file)) rp->file = p->file;
    if (HAS_FIELD(p, open_te)) rp->open_te = p->open_te;
    if (HAS_FIELD(p, thickness)) rp->thickness = p->thickness;
    if (HAS_FIELD(p, log)) rp->log = p->log;
    if (HAS_FIELD(p, log_user)) rp->log_user = p->log_user;
    if (HAS_FIELD(p, error_text)) rp->error_text = p->error_text;
    if (HAS_FIELD(p, error_text_size)) rp->error_text_size = p->error_text_size;
    if (!rp->error_text) rp->error_text_size = 0;
    return 0;
}

static aeroserv_status check_thickness(aeroserv__err *e, double t)
{
    if (t == 0.0) return AEROSERV_OK;
    if (!(t > 0.0 && t <= 0.5))
        return aeroserv__fail(e, AEROSERV_ERR_OUT_OF_RANGE, "thickness: %g outside (0, 0.5]", t);
    return AEROSERV_OK;
}

static aeroserv_airfoil *alloc_handle(const aeroserv_airfoil_params *rp)
{
    aeroserv_airfoil *af = calloc(1, sizeof *af);
    if (!af) return NULL;
    aeroserv__err_init(&af->err, rp->log, rp->log_user);
    af->f = 1.0;
    af->c = 1.0;
    af->dx = 1.0;
    return af;
}

void aeroserv_airfoil_destroy(aeroserv_airfoil *af)
{
    if (!af) return;
    aeroserv__spline_free(&af->yt);
    aeroserv__spline_free(&af->sx);
    aeroserv__spline_free(&af->sy);
    for (int s = 0; s < 2; s++) {
        free(af->bt[s]);
        free(af->bx[s]);
    }
    free(af);
}

/* Failed create: copy the message out, free the handle. */
static aeroserv_status create_failed(aeroserv_airfoil *af, const aeroserv__err *e,
                                     const aeroserv_airfoil_params *rp, aeroserv_status st)
{
    aeroserv__export_error(e, rp->error_text, rp->error_text_size);
    aeroserv_airfoil_destroy(af);
    return st;
}

/* ---- NACA 4-digit ------------------------------------------------------------------ */

static aeroserv_status build_naca4(aeroserv_airfoil *af, int M, int P, int XX, int open_te,
                                   double thickness)
{
    af->kind = KIND_NACA4;
    af->m = M / 100.0;
    af->p = P / 10.0;
    af->tau = XX / 100.0;
    af->closed = !open_te;
    af->a4 = open_te ? 0.1015 : 0.1036;
    af->mirror = af->direct_sqrt = M == 0;
    snprintf(af->info.name, sizeof af->info.name, "NACA %d%d%02d", M, P, XX);
    if (thickness > 0.0) af->f = thickness / max_thickness(af);
    af->info.max_thickness = max_thickness(af);
    af->info.max_camber = af->m;
    af->info.symmetric = af->mirror;
    if (!af->direct_sqrt) {
        double t[NACA4_BRACKETS + 1];
        for (int i = 0; i <= NACA4_BRACKETS; i++) t[i] = (double)i / NACA4_BRACKETS;
        t[NACA4_BRACKETS] = 1.0;
        for (int s = 0; s < 2; s++) {
            aeroserv_status st = set_brackets(af, s, t, NACA4_BRACKETS + 1);
            if (st != AEROSERV_OK) return st;
        }
    }
    af->info.te_gap = te_gap(af);
    return AEROSERV_OK;
}

/* ---- NACA 64A symmetric ------------------------------------------------------------ */

static int table_code(const char *name)
{
    if (!name || strncmp(name, "naca64a0", 8) != 0) return -1;
    if (!isdigit((unsigned char)name[8]) || !isdigit((unsigned char)name[9]) || name[10]) return -1;
    return (name[8] - '0') * 10 + (name[9] - '0');
}

static aeroserv_status build_64a(aeroserv_airfoil *af, int XX, double thickness)
{
    const aeroserv__airfoil_table *best = NULL;
    int bestcode = -1;
    for (const aeroserv__airfoil_table *t = aeroserv__airfoil_tables; t->name; t++) {
        int code = table_code(t->name);
        if (code <= 0) continue;
        int d = abs(code - XX), db = abs(bestcode - XX);
        if (!best || d < db || (d == db && code > bestcode)) best = t, bestcode = code;
    }
    if (!best)
        return aeroserv__fail(&af->err, AEROSERV_ERR_NOT_FOUND,
                              "name: no NACA 64A table compiled in for 'NACA 64A0%02d'", XX);
    size_t n = (size_t)best->n;
    double *u = aeroserv__malloc_array(n, sizeof(double));
    double *y = aeroserv__malloc_array(n, sizeof(double));
    if (!u || !y) {
        free(u);
        free(y);
        return aeroserv__fail(&af->err, AEROSERV_ERR_NO_MEMORY, "out of memory");
    }
    for (size_t i = 0; i < n; i++) {
        u[i] = sqrt(best->x_percent[i] / 100.0);
        y[i] = best->y_percent[i] / 100.0;
    }
    double r = best->le_radius_percent / 100.0;
    int rc = aeroserv__spline_build(&af->yt, u, y, n,
                                    r > 0.0 ? AEROSERV__BC_CLAMPED : AEROSERV__BC_NOT_A_KNOT,
                                    r > 0.0 ? sqrt(2.0 * r) : 0.0, AEROSERV__BC_NOT_A_KNOT, 0.0);
    free(u);
    free(y);
    if (rc == -1) return aeroserv__fail(&af->err, AEROSERV_ERR_NO_MEMORY, "out of memory");
    if (rc != 0 || n < 2 || af->yt.u[0] != 0.0 || af->yt.u[n - 1] != 1.0)
        return aeroserv__fail(&af->err, AEROSERV_ERR_BAD_MESH, "table %s: invalid stations",
                              best->name);
    af->kind = KIND_TABLE;
    af->mirror = af->direct_sqrt = 1;
    snprintf(af->info.name, sizeof af->info.name, "NACA 64A0%02d", XX);
    if (thickness > 0.0)
        af->f = thickness / max_thickness(af);
    else if (XX != bestcode)
        af->f = (double)XX / (double)bestcode;
    af->info.max_thickness = max_thickness(af);
    af->info.max_camber = 0.0;
    af->info.symmetric = 1;
    af->info.te_gap = te_gap(af);
    return AEROSERV_OK;
}

/* ---- designations ------------------------------------------------------------------- */

static aeroserv_status build_designation(aeroserv_airfoil *af, const char *name, int open_te,
                                         double thickness)
{
    char b[32];
    size_t n = 0;
    int too_long = 0;
    for (const char *q = name; *q; q++) {
        if (*q == ' ' || *q == '\t') continue;
        if (n + 1 >= sizeof b) {
            too_long = 1;
            break;
        }
        b[n++] = (char)toupper((unsigned char)*q);
    }
    b[n] = '\0';
    const char *s = b;
    if (strncmp(s, "NACA", 4) == 0) s += 4;
    size_t l = strlen(s);
    int digits = 1;
    if (!too_long && l == 4) {
        for (int i = 0; i < 4; i++) digits = digits && isdigit((unsigned char)s[i]);
        if (digits) {
            int M = s[0] - '0', P = s[1] - '0', XX = (s[2] - '0') * 10 + (s[3] - '0');
            if (XX == 0 || XX > 50)
                return aeroserv__fail(&af->err, AEROSERV_ERR_INVALID_ARG,
                                      "name: thickness %d%% outside [1, 50] in '%.64s'", XX, name);
            if ((M == 0) != (P == 0))
                return aeroserv__fail(&af->err, AEROSERV_ERR_INVALID_ARG,
                                      "name: camber %d%% with camber position %d0%% in '%.64s'", M,
                                      P, name);
            return build_naca4(af, M, P, XX, open_te, thickness);
        }
    }
    if (!too_long && l == 6 && s[0] == '6' && s[1] == '4' && s[2] == 'A' &&
        isdigit((unsigned char)s[3]) && isdigit((unsigned char)s[4]) &&
        isdigit((unsigned char)s[5])) {
        if (s[3] != '0')
            return aeroserv__fail(&af->err, AEROSERV_ERR_INVALID_ARG,
                                  "name: cambered 64A sections are not supported: '%.64s'", name);
        int XX = (s[4] - '0') * 10 + (s[5] - '0');
        if (XX == 0 || XX > 50)
            return aeroserv__fail(&af->err, AEROSERV_ERR_INVALID_ARG,
                                  "name: thickness %d%% outside [1, 50] in '%.64s'", XX, name);
        return build_64a(af, XX, thickness);
    }
    return aeroserv__fail(&af->err, AEROSERV_ERR_INVALID_ARG,
                          "name: unknown airfoil designation '%.64s'", name);
}

/* ---- point sets ---------------------------------------------------------------------- */

/* (P(s) - te) . P'(s): zero at the point farthest from te */
static double le_fn(const aeroserv_airfoil *af, double s, double tx, double ty)
{
    double dX, dY;
    double X = aeroserv__spline_eval(&af->sx, s, &dX, NULL);
    double Y = aeroserv__spline_eval(&af->sy, s, &dY, NULL);
    return (X - tx) * dX + (Y - ty) * dY;
}

static double inv_sigma(double sig, double S, double k)
{
    double q = S - k;
    if (q > 1e-300 * S) return 2.0 * sig / (k + sqrt(k * k + 4.0 * q * sig));
    return sig / k;
}

static aeroserv_status build_points(aeroserv_airfoil *af, const double *x0, const double *y0,
                                    size_t n, const char *src, double thickness)
{
    aeroserv__err *e = &af->err;
    size_t bad = 0;
    switch (aeroserv__points_check(x0, y0, n, &bad)) {
    case AEROSERV__PTS_OK:
        break;
    case AEROSERV__PTS_FEW:
        return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "%s: fewer than %d points (found %zu)",
                              src, AEROSERV__PTS_MIN, n);
    case AEROSERV__PTS_NONFINITE:
        return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "%s: point %zu: NaN or infinite", src,
                              bad);
    case AEROSERV__PTS_TOO_LARGE:
        return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "%s: point %zu: larger than 1e100",
                              src, bad);
    case AEROSERV__PTS_DUPLICATE:
        return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG,
                              "%s: point %zu: duplicate of the previous point (%.17g, %.17g)", src,
                              bad, x0[bad], y0[bad]);
    case AEROSERV__PTS_NO_LE:
        return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG,
                              "%s: no leading edge (point %zu, farthest from the trailing edge, "
                              "is an end point)",
                              src, bad);
    }
    aeroserv_status st = AEROSERV_OK;
    double *mem = aeroserv__malloc_array(n, 5 * sizeof(double));
    if (!mem) return aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "out of memory");
    double *x = mem, *y = mem + n, *X = mem + 2 * n, *Y = mem + 3 * n, *s = mem + 4 * n;
    /* counter-clockwise (Selig) order: reverse a clockwise list */
    double area = 0.0;
    for (size_t i = 0; i < n; i++) {
        size_t j = (i + 1) % n;
        area += x0[i] * y0[j] - x0[j] * y0[i];
    }
    for (size_t i = 0; i < n; i++) {
        size_t k = area < 0.0 ? n - 1 - i : i;
        x[i] = x0[k];
        y[i] = y0[k];
    }
    double tex = 0.5 * (x[0] + x[n - 1]), tey = 0.5 * (y[0] + y[n - 1]);
    /* the provisional leading edge is the farthest point the check accepted (an interior
     * one), found in the order the check saw: searched again in the reversed order, a tie
     * could pick an end point (a fuzzer's input, tests/unit/test_geometry.c) */
    const size_t j0 = aeroserv__points_farthest(x0, y0, n, NULL);
    const size_t jle = area < 0.0 ? n - 1 - j0 : j0;
    /* exact mirror symmetry of the data about y = 0 */
    int sym = (n % 2 == 1) && jle == n / 2 && y[jle] == 0.0;
    for (size_t i = 0; sym && i < n / 2; i++)
        sym = x[i] == x[n - 1 - i] && y[i] == -y[n - 1 - i];
    /* already in unit-chord form: a point at (0, 0), trailing edge at (1, 0) */
    size_t i0 = 0;
    int unit = 0;
    if (!sym && fabs(tex - 1.0) <= 1e-9 && fabs(tey) <= 1e-9) {
        size_t bestd = n;
        for (size_t i = 1; i + 1 < n; i++) {
            size_t d = i > jle ? i - jle : jle - i;
            if (x[i] == 0.0 && y[i] == 0.0 && d < bestd) bestd = d, i0 = i, unit = 1;
        }
    }
    if (unit) {
        memcpy(X, x, n * sizeof(double));
        memcpy(Y, y, n * sizeof(double));
    } else {
        /* translate, scale and derotate with the farthest data point as provisional LE */
        double lx = x[jle], ly = y[jle];
        double c0 = hypot(tex - lx, tey - ly), ux = (tex - lx) / c0, uy = (tey - ly) / c0;
        for (size_t i = 0; i < n; i++) {
            double vx = x[i] - lx, vy = y[i] - ly;
            X[i] = (vx * ux + vy * uy) / c0;
            Y[i] = (vy * ux - vx * uy) / c0;
        }
    }
    s[0] = 0.0;
    for (size_t i = 1; i < n; i++) {
        double h = hypot(X[i] - X[i - 1], Y[i] - Y[i - 1]);
        s[i] = s[i - 1] + h;
        if (!(s[i] > s[i - 1])) {
            st = aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG,
                                "%s: point %zu: too close to the previous point", src, i);
            goto done;
        }
    }
    int rc = aeroserv__spline_build(&af->sx, s, X, n, AEROSERV__BC_NOT_A_KNOT, 0.0,
                                    AEROSERV__BC_NOT_A_KNOT, 0.0);
    if (rc == 0)
        rc = aeroserv__spline_build(&af->sy, s, Y, n, AEROSERV__BC_NOT_A_KNOT, 0.0,
                                    AEROSERV__BC_NOT_A_KNOT, 0.0);
    if (rc != 0) {
        st = rc == -1 ? aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "out of memory")
                      : aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "%s: degenerate coordinates",
                                       src);
        goto done;
    }
    af->kind = KIND_POINTS;
    af->s_end = s[n - 1];
    if (sym || unit) {
        af->s_le = s[sym ? jle : i0];
        af->lex = af->ley = 0.0;
        af->dx = 1.0, af->dy = 0.0, af->c = 1.0;
        af->mirror = sym;
    } else {
        double ttx = 0.5 * (X[0] + X[n - 1]), tty = 0.5 * (Y[0] + Y[n - 1]);
        double a = s[jle - 1], b = s[jle + 1];
        double ga = le_fn(af, a, ttx, tty), gb = le_fn(af, b, ttx, tty);
        af->s_le = s[jle];
        if (ga > 0.0 && gb < 0.0) {
            for (int it = 0; it < 200; it++) {
                double mid = 0.5 * (a + b);
                if (!(mid > a && mid < b)) break;
                double gm = le_fn(af, mid, ttx, tty);
                if (gm > 0.0)
                    a = mid;
                else
                    b = mid;
            }
            af->s_le = 0.5 * (a + b);
        }
        af->lex = aeroserv__spline_eval(&af->sx, af->s_le, NULL, NULL);
        af->ley = aeroserv__spline_eval(&af->sy, af->s_le, NULL, NULL);
        af->c = hypot(ttx - af->lex, tty - af->ley);
        af->dx = (ttx - af->lex) / af->c;
        af->dy = (tty - af->ley) / af->c;
        if (!(af->c > 0.0) || !isfinite(af->c)) {
            st = aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "%s: degenerate coordinates", src);
            goto done;
        }
    }
    af->S[SURF_UPPER] = af->s_le;
    af->S[SURF_LOWER] = af->s_end - af->s_le;
    {
        /* t -> s: sigma = k t + (S - k) t^2, k from the leading-edge radius so that x ~ t^2 */
        double dX, dY, ddX, ddY;
        aeroserv__spline_eval(&af->sx, af->s_le, &dX, &ddX);
        aeroserv__spline_eval(&af->sy, af->s_le, &dY, &ddY);
        double sp = hypot(dX, dY), kap = fabs(dX * ddY - dY * ddX) / (sp * sp * sp);
        double smin = af->mirror ? af->S[SURF_UPPER]
                                 : fmin(af->S[SURF_UPPER], af->S[SURF_LOWER]);
        double k = kap > 0.0 && isfinite(kap) ? sqrt(2.0 * af->c / kap) : smin;
        if (!(k <= smin)) k = smin;
        if (!(k >= 0.01 * smin)) k = 0.01 * smin;
        af->k = k;
        if (!(smin > 0.0) || !isfinite(k)) {
            st = aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "%s: degenerate coordinates", src);
            goto done;
        }
    }
    /* brackets at the knots of each surface */
    {
        double *t = aeroserv__malloc_array(n + 2, sizeof(double));
        if (!t) {
            st = aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "out of memory");
            goto done;
        }
        for (int surf = 0; surf < 2 && st == AEROSERV_OK; surf++) {
            size_t m = 0;
            double S = af->S[surf];
            t[m++] = 0.0;
            if (surf == SURF_UPPER) {
                for (size_t i = n; i-- > 1;)
                    if (s[i] < af->s_le) {
                        double tt = inv_sigma(af->s_le - s[i], S, af->k);
                        if (tt > t[m - 1] && tt < 1.0) t[m++] = tt;
                    }
            } else {
                for (size_t i = 0; i + 1 < n; i++)
                    if (s[i] > af->s_le) {
                        double tt = inv_sigma(s[i] - af->s_le, S, af->k);
                        if (tt > t[m - 1] && tt < 1.0) t[m++] = tt;
                    }
            }
            t[m++] = 1.0;
            st = set_brackets(af, surf, t, m);
        }
        free(t);
        if (st != AEROSERV_OK) goto done;
    }
    {
        double th = max_thickness(af);
        if (thickness > 0.0) {
            if (!(th > 0.0)) {
                st = aeroserv__fail(e, AEROSERV_ERR_OUT_OF_RANGE,
                                    "thickness: %s has no positive thickness to scale", src);
                goto done;
            }
            af->f = thickness / th;
            th = max_thickness(af);
        }
        af->info.max_thickness = th;
        af->info.max_camber = af->mirror ? 0.0 : find_max(af, camber_fn, 0.0, 1.0, 200, 1, NULL);
        af->info.te_gap = te_gap(af);
        af->info.symmetric = af->mirror;
    }
done:
    free(mem);
    return st;
}

/* ------------------------------------------------------------------------------------ */
/* public API                                                                            */

static const char *base_name(const char *path)
{
    const char *b = strrchr(path, '/');
    return b ? b + 1 : path;
}

aeroserv_status aeroserv_airfoil_create(const aeroserv_airfoil_params *p, aeroserv_airfoil **out)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv_airfoil_params rp;
    aeroserv_airfoil_params_init(&rp);
    if (!out) {
        if (p && read_params(p, &rp) == 0) {
            aeroserv__err_init(&e, rp.log, rp.log_user);
            aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "out: NULL");
            aeroserv__export_error(&e, rp.error_text, rp.error_text_size);
        }
        return AEROSERV_ERR_INVALID_ARG;
    }
    *out = NULL;
    if (!p) return AEROSERV_ERR_INVALID_ARG;
    if (read_params(p, &rp) != 0) return AEROSERV_ERR_INVALID_ARG;
    aeroserv__err_init(&e, rp.log, rp.log_user);
    aeroserv_status st = check_thickness(&e, rp.thickness);
    if (st != AEROSERV_OK) return create_failed(NULL, &e, &rp, st);
    if (!rp.name && !rp.file) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "name, file: both NULL");
        return create_failed(NULL, &e, &rp, st);
    }
    aeroserv_airfoil *af = alloc_handle(&rp);
    if (!af) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "out of memory");
        return create_failed(NULL, &e, &rp, st);
    }
    if (rp.name) {
        st = build_designation(af, rp.name, rp.open_te, rp.thickness);
    } else {
        char *buf = NULL;
        size_t len = 0;
        st = aeroserv__read_file(&af->err, rp.file, &buf, &len);
        if (st == AEROSERV_OK) {
            aeroserv__selig sg;
            st = aeroserv__selig_parse(&af->err, buf, len, rp.file, &sg);
            free(buf);
            if (st == AEROSERV_OK) {
                st = build_points(af, sg.x, sg.y, sg.n, rp.file, rp.thickness);
                if (st == AEROSERV_OK) {
                    if (sg.title[0])
                        snprintf(af->info.name, sizeof af->info.name, "%s", sg.title);
                    else
                        snprintf(af->info.name, sizeof af->info.name, "%.63s", base_name(rp.file));
                }
                aeroserv__selig_free(&sg);
            }
        }
    }
    if (st != AEROSERV_OK) return create_failed(af, &af->err, &rp, st);
    aeroserv__err_clear(&af->err);
    *out = af;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_airfoil_create_from_points(const double *x, const double *y, size_t n,
                                                    const aeroserv_airfoil_params *p,
                                                    aeroserv_airfoil **out)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv_airfoil_params rp;
    aeroserv_airfoil_params_init(&rp);
    if (p && read_params(p, &rp) != 0) return AEROSERV_ERR_INVALID_ARG;
    aeroserv__err_init(&e, rp.log, rp.log_user);
    if (!out) {
        aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "out: NULL");
        return create_failed(NULL, &e, &rp, AEROSERV_ERR_INVALID_ARG);
    }
    *out = NULL;
    if (!x || !y) {
        aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "%s: NULL", !x ? "x" : "y");
        return create_failed(NULL, &e, &rp, AEROSERV_ERR_INVALID_ARG);
    }
    aeroserv_status st = check_thickness(&e, rp.thickness);
    if (st != AEROSERV_OK) return create_failed(NULL, &e, &rp, st);
    aeroserv_airfoil *af = alloc_handle(&rp);
    if (!af) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "out of memory");
        return create_failed(NULL, &e, &rp, st);
    }
    st = build_points(af, x, y, n, "points", rp.thickness);
    if (st != AEROSERV_OK) return create_failed(af, &af->err, &rp, st);
    snprintf(af->info.name, sizeof af->info.name, "points");
    aeroserv__err_clear(&af->err);
    *out = af;
    return AEROSERV_OK;
}

const char *aeroserv_airfoil_last_error(const aeroserv_airfoil *af)
{
    return af ? af->err.text : "";
}

aeroserv_status aeroserv_airfoil_get_info(const aeroserv_airfoil *af, aeroserv_airfoil_info *info)
{
    if (!af || !info) return AEROSERV_ERR_INVALID_ARG;
    *info = af->info;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_airfoil_get_surface_point(const aeroserv_airfoil *af,
                                                   aeroserv_surface surface, double t, double *x,
                                                   double *y)
{
    if (!af || !x || !y) return AEROSERV_ERR_INVALID_ARG;
    if (surface != AEROSERV_SURFACE_UPPER && surface != AEROSERV_SURFACE_LOWER)
        return AEROSERV_ERR_INVALID_ARG;
    if (!(t >= 0.0 && t <= 1.0)) return AEROSERV_ERR_OUT_OF_RANGE;
    eval_point(af, surface == AEROSERV_SURFACE_UPPER ? SURF_UPPER : SURF_LOWER, t, x, y);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_airfoil_get_y(const aeroserv_airfoil *af, double x, double *y_upper,
                                       double *y_lower)
{
    if (!af) return AEROSERV_ERR_INVALID_ARG;
    if (!(x >= 0.0 && x <= 1.0)) return AEROSERV_ERR_OUT_OF_RANGE;
    double yu = y_at(af, SURF_UPPER, x);
    double yl = af->mirror ? -yu : y_at(af, SURF_LOWER, x);
    if (y_upper) *y_upper = yu;
    if (y_lower) *y_lower = yl;
    return AEROSERV_OK;
}
