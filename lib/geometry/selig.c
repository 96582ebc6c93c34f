/* Selig (and Lednicer) airfoil coordinate files. */
#include "geometry/geometry_internal.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SELIG_LINE_MAX 1024 /* longest accepted line, bytes */
#define SELIG_TEXT_MAX 80   /* longest excerpt of a line quoted in a message */

size_t aeroserv__points_farthest(const double *x, const double *y, size_t n, double *d2)
{
    const double tx = 0.5 * (x[0] + x[n - 1]), ty = 0.5 * (y[0] + y[n - 1]);
    size_t j = 0;
    double dmax = -1.0;
    for (size_t i = 0; i < n; i++) {
        double dx = x[i] - tx, dy = y[i] - ty, d = dx * dx + dy * dy;
        if (d > dmax) dmax = d, j = i;
    }
    if (d2) *d2 = dmax;
    return j;
}

aeroserv__pts_check aeroserv__points_check(const double *x, const double *y, size_t n,
                                           size_t *bad)
{
    *bad = n;
    if (n < AEROSERV__PTS_MIN) return AEROSERV__PTS_FEW;
    for (size_t i = 0; i < n; i++) {
        *bad = i;
        if (!isfinite(x[i]) || !isfinite(y[i])) return AEROSERV__PTS_NONFINITE;
        if (fabs(x[i]) > AEROSERV__COORD_MAX || fabs(y[i]) > AEROSERV__COORD_MAX)
            return AEROSERV__PTS_TOO_LARGE;
    }
    for (size_t i = 1; i < n; i++) {
        *bad = i;
        if (x[i] == x[i - 1] && y[i] == y[i - 1]) return AEROSERV__PTS_DUPLICATE;
    }
    double dmax;
    const size_t j = aeroserv__points_farthest(x, y, n, &dmax);
    *bad = j;
    if (j == 0 || j == n - 1 || !(dmax > 0.0)) return AEROSERV__PTS_NO_LE;
    *bad = 0;
    return AEROSERV__PTS_OK;
}

void aeroserv__selig_free(aeroserv__selig *s)
{
    if (!s) return;
    free(s->x);
    free(s->y);
    s->x = s->y = NULL;
    s->n = 0;
}

/* Growing arrays of points with the line each came from. */
typedef struct pts {
    size_t n, cap;
    double *x, *y;
    long *line;
    size_t *off; /* byte offset of that line in the buffer */
} pts;

static void pts_free(pts *p)
{
    free(p->x);
    free(p->y);
    free(p->line);
    free(p->off);
    memset(p, 0, sizeof *p);
}

static int pts_push(pts *p, double x, double y, long line, size_t off)
{
    if (p->n == p->cap) {
        size_t cap = p->cap ? 2 * p->cap : 256;
        double *nx = aeroserv__realloc_array(p->x, cap, sizeof(double));
        if (!nx) return -1;
        p->x = nx;
        double *ny = aeroserv__realloc_array(p->y, cap, sizeof(double));
        if (!ny) return -1;
        p->y = ny;
        long *nl = aeroserv__realloc_array(p->line, cap, sizeof(long));
        if (!nl) return -1;
        p->line = nl;
        size_t *no = aeroserv__realloc_array(p->off, cap, sizeof(size_t));
        if (!no) return -1;
        p->off = no;
        p->cap = cap;
    }
    p->x[p->n] = x;
    p->y[p->n] = y;
    p->line[p->n] = line;
    p->off[p->n] = off;
    p->n++;
    return 0;
}

/* Length of the line starting at buf + off, without "\n" / "\r\n", at most SELIG_TEXT_MAX. */
static int line_len(const char *buf, size_t len, size_t off)
{
    size_t k = off;
    while (k < len && buf[k] != '\n' && buf[k] != '\0') k++;
    if (k > off && buf[k - 1] == '\r') k--;
    size_t n = k - off;
    return (int)(n > SELIG_TEXT_MAX ? SELIG_TEXT_MAX : n);
}

static aeroserv_status fail_at(aeroserv__err *e, const char *fname, const char *buf, size_t len,
                               long line, size_t off, const char *what)
{
    return aeroserv__fail(e, AEROSERV_ERR_PARSE, "%s:%ld: %s: '%.*s'", fname, line, what,
                          line_len(buf, len, off), buf + off);
}

static int only_blanks(const char *s)
{
    while (*s == ' ' || *s == '\t' || *s == '\r') s++;
    return *s == '\0';
}

/* 0: number; 1: NaN or infinite; -1: malformed. */
static int classify_number(const char *tok, double *v)
{
    if (aeroserv__parse_double(tok, v) == 0) return 0;
    char *end = NULL;
    errno = 0;
    double w = strtod(tok, &end);
    if (end != tok && *end == '\0' && !isfinite(w)) return 1;
    return -1;
}

/* Lines are parsed as: 0 = two numbers, 1 = blank, <0 = error already recorded. */
static int parse_pair(aeroserv__err *e, const char *fname, long lineno, char *line, double *x,
                      double *y, int report)
{
    char *tok[16];
    if (only_blanks(line)) return 1;
    char copy[SELIG_LINE_MAX];
    memcpy(copy, line, strlen(line) + 1);
    int nt = aeroserv__split_tokens(line, tok, 16);
    double v[2] = {0.0, 0.0};
    for (int i = 0; i < nt; i++) {
        double w = 0.0;
        int c = classify_number(tok[i], &w);
        if (c != 0) {
            if (report)
                aeroserv__fail(e, AEROSERV_ERR_PARSE, "%s:%ld: %s: '%.*s'", fname, lineno,
                               c > 0 ? "NaN or infinite coordinate" : "malformed number",
                               SELIG_TEXT_MAX, tok[i]);
            return -1;
        }
        if (i < 2) v[i] = w;
    }
    if (nt != 2) {
        if (report)
            aeroserv__fail(e, AEROSERV_ERR_PARSE, "%s:%ld: expected 2 numbers, found %d: '%.*s'",
                           fname, lineno, nt, SELIG_TEXT_MAX, copy);
        return -1;
    }
    *x = v[0];
    *y = v[1];
    return 0;
}

static void trim_copy(char *dst, size_t dsz, const char *src)
{
    while (*src == ' ' || *src == '\t') src++;
    size_t n = strlen(src);
    while (n > 0 && (src[n - 1] == ' ' || src[n - 1] == '\t' || src[n - 1] == '\r')) n--;
    if (n >= dsz) n = dsz - 1;
    memcpy(dst, src, n);
    dst[n] = '\0';
}

/* Lednicer: first pair = (points on the upper surface, points on the lower surface), both
 * surfaces listed from the leading to the trailing edge. Reorder p into Selig order. */
static int lednicer_to_selig(pts *p, size_t nu, size_t nl)
{
    pts q;
    memset(&q, 0, sizeof q);
    for (size_t i = nu; i >= 1; i--)
        if (pts_push(&q, p->x[i], p->y[i], p->line[i], p->off[i])) goto nomem;
    for (size_t i = nu + 1; i <= nu + nl; i++) {
        if (i == nu + 1 && p->x[i] == p->x[1] && p->y[i] == p->y[1]) continue; /* shared LE */
        if (pts_push(&q, p->x[i], p->y[i], p->line[i], p->off[i])) goto nomem;
    }
    pts_free(p);
    *p = q;
    return 0;
nomem:
    pts_free(&q);
    return -1;
}

aeroserv_status aeroserv__selig_parse(aeroserv__err *e, const char *buf, size_t len,
                                      const char *fname, aeroserv__selig *out)
{
    memset(out, 0, sizeof *out);
    if (!fname) fname = "<memory>";
    if (!buf && len) return aeroserv__fail(e, AEROSERV_ERR_INVALID_ARG, "buf: NULL");
    if (!buf) buf = "";
    aeroserv__lexer lx;
    aeroserv__lexer_init(&lx, buf, len, fname);
    char line[SELIG_LINE_MAX];
    pts p;
    memset(&p, 0, sizeof p);
    int have_title = 0;
    long last_line = 0;
    size_t last_off = 0;
    aeroserv_status st = AEROSERV_OK;
    for (;;) {
        size_t off = (size_t)(lx.p - buf);
        int r = aeroserv__lexer_next_line(&lx, line, sizeof line);
        if (r == 0) break;
        if (r < 0) {
            st = fail_at(e, fname, buf, len, lx.line, off, "line too long or holds a NUL byte");
            goto done;
        }
        if (!have_title) {
            if (only_blanks(line)) continue;
            have_title = 1;
            last_line = lx.line;
            last_off = off;
            char tmp[SELIG_LINE_MAX];
            memcpy(tmp, line, strlen(line) + 1);
            double x, y;
            if (parse_pair(e, fname, lx.line, tmp, &x, &y, 0) == 0) {
                /* no title line: the file starts with coordinates */
                if (pts_push(&p, x, y, lx.line, off)) goto nomem;
            } else {
                trim_copy(out->title, sizeof out->title, line);
            }
            continue;
        }
        double x = 0.0, y = 0.0;
        int c = parse_pair(e, fname, lx.line, line, &x, &y, 1);
        if (c < 0) {
            st = AEROSERV_ERR_PARSE;
            goto done;
        }
        if (c == 1) continue;
        last_line = lx.line;
        last_off = off;
        if (pts_push(&p, x, y, lx.line, off)) goto nomem;
    }
    if (!have_title) {
        st = aeroserv__fail(e, AEROSERV_ERR_PARSE, "%s:%ld: empty file: ''", fname,
                            lx.line > 0 ? lx.line : 1);
        goto done;
    }
    /* Lednicer header: two integral counts >= 2 */
    if (p.n >= 1 && p.x[0] >= 2.0 && p.y[0] >= 2.0 && p.x[0] <= 1e7 && p.y[0] <= 1e7 &&
        p.x[0] == floor(p.x[0]) && p.y[0] == floor(p.y[0])) {
        size_t nu = (size_t)p.x[0], nl = (size_t)p.y[0];
        if (nu + nl != p.n - 1) {
            char what[160];
            snprintf(what, sizeof what, "Lednicer header announces %zu + %zu points, found %zu",
                     nu, nl, p.n - 1);
            st = fail_at(e, fname, buf, len, p.line[0], p.off[0], what);
            goto done;
        }
        if (lednicer_to_selig(&p, nu, nl)) goto nomem;
        out->lednicer = 1;
    }
    size_t bad = 0;
    switch (aeroserv__points_check(p.x, p.y, p.n, &bad)) {
    case AEROSERV__PTS_OK:
        break;
    case AEROSERV__PTS_FEW: {
        char what[64];
        snprintf(what, sizeof what, "fewer than %d points (found %zu)", AEROSERV__PTS_MIN, p.n);
        st = fail_at(e, fname, buf, len, last_line, last_off, what);
        goto done;
    }
    case AEROSERV__PTS_NONFINITE: /* refused while parsing; kept for completeness */
        st = fail_at(e, fname, buf, len, p.line[bad], p.off[bad], "NaN or infinite coordinate");
        goto done;
    case AEROSERV__PTS_TOO_LARGE:
        st = fail_at(e, fname, buf, len, p.line[bad], p.off[bad], "coordinate larger than 1e100");
        goto done;
    case AEROSERV__PTS_DUPLICATE:
        st = fail_at(e, fname, buf, len, p.line[bad], p.off[bad], "duplicate consecutive point");
        goto done;
    case AEROSERV__PTS_NO_LE:
        st = fail_at(e, fname, buf, len, p.line[bad], p.off[bad],
                     "no leading edge (the point farthest from the trailing edge is an end point)");
        goto done;
    }
    out->n = p.n;
    out->x = p.x;
    out->y = p.y;
    free(p.line);
    free(p.off);
    return AEROSERV_OK;
nomem:
    st = aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "%s: out of memory", fname);
done:
    pts_free(&p);
    memset(out, 0, sizeof *out);
    return st;
}
