#include "common_internal.h"

#ifdef AEROSERV_HAVE_OPENMP
#  include <omp.h>
#endif

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "aeroserv/version.h"

const double aeroserv__rk5_alpha[5] = {0.25, 1.0 / 6.0, 0.375, 0.5, 1.0};

int aeroserv__bdf_coefficients(double dt, double dt_prev, double *a, double *b, double *c)
{
    if (dt_prev > 0 && fabs(dt_prev - dt) <= 1e-12 * dt) {
        *a = 1.5, *b = 2.0, *c = 0.5;
        return 2;
    }
    const double r = dt_prev > 0 ? dt / dt_prev : 0.0;
    if (!(r > 0) || r > 1.0 + sqrt(2.0)) {
        *a = 1.0, *b = 1.0, *c = 0.0;
        return 1;
    }
    *a = (1.0 + 2.0 * r) / (1.0 + r);
    *b = 1.0 + r;
    *c = r * r / (1.0 + r);
    return 2;
}

const char *aeroserv_strerror(aeroserv_status status)
{
    switch (status) {
#define AEROSERV__STATUS_MSG(sym, val, msg) \
    case sym:                               \
        return msg;
        AEROSERV_STATUS_LIST(AEROSERV__STATUS_MSG)
#undef AEROSERV__STATUS_MSG
    }
    return "unknown status";
}

const char *aeroserv_status_name(aeroserv_status status)
{
    switch (status) {
#define AEROSERV__STATUS_NAME(sym, val, msg) \
    case sym:                                \
        return #sym;
        AEROSERV_STATUS_LIST(AEROSERV__STATUS_NAME)
#undef AEROSERV__STATUS_NAME
    }
    return "AEROSERV_UNKNOWN_STATUS";
}

unsigned aeroserv_version(void) { return AEROSERV_VERSION_NUMBER; }

const char *aeroserv_version_string(void) { return AEROSERV_VERSION_STRING; }

void aeroserv__err_init(aeroserv__err *e, aeroserv_log_fn log, void *user)
{
    e->status = AEROSERV_OK;
    e->text[0] = '\0';
    e->field = NULL;
    e->log = log;
    e->log_user = user;
}

void aeroserv__err_clear(aeroserv__err *e)
{
    e->status = AEROSERV_OK;
    e->text[0] = '\0';
    e->field = NULL;
}

aeroserv_status aeroserv__vfail(aeroserv__err *e, aeroserv_status st, const char *fmt, va_list ap)
{
    e->status = st;
    e->field = NULL;
    vsnprintf(e->text, sizeof e->text, fmt, ap);
    if (e->log) e->log(e->log_user, AEROSERV_LOG_ERROR, e->text);
    return st;
}

aeroserv_status aeroserv__fail(aeroserv__err *e, aeroserv_status st, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    aeroserv__vfail(e, st, fmt, ap);
    va_end(ap);
    return st;
}

aeroserv_status aeroserv__fail_field(aeroserv__err *e, aeroserv_status st, const char *field, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    e->status = st;
    vsnprintf(e->text, sizeof e->text, fmt, ap);
    va_end(ap);
    e->field = field;
    if (e->log) e->log(e->log_user, AEROSERV_LOG_ERROR, e->text);
    return st;
}

void aeroserv__log(const aeroserv__err *e, aeroserv_log_level level, const char *fmt, ...)
{
    if (!e || !e->log) return;
    char buf[AEROSERV_ERROR_TEXT_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    e->log(e->log_user, level, buf);
}

void aeroserv__export_error(const aeroserv__err *e, char *buf, size_t size)
{
    if (!buf || size == 0) return;
    snprintf(buf, size, "%s", e->text);
}

void *aeroserv__malloc_array(size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size) return NULL;
    size_t bytes = n * size;
    return malloc(bytes ? bytes : 1);
}

void *aeroserv__calloc_array(size_t n, size_t size)
{
    if (n == 0 || size == 0) return calloc(1, 1);
    return calloc(n, size);
}

void *aeroserv__realloc_array(void *p, size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size) return NULL;
    size_t bytes = n * size;
    return realloc(p, bytes ? bytes : 1);
}

aeroserv_status aeroserv__read_file(aeroserv__err *e, const char *path, char **buf, size_t *len)
{
    *buf = NULL;
    *len = 0;
    FILE *f = fopen(path, "rb");
    if (!f) return aeroserv__fail(e, AEROSERV_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    char *b = malloc(cap);
    if (!b) {
        fclose(f);
        return aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "%s: out of memory", path);
    }
    for (;;) {
        if (n + 1 >= cap) {
            char *nb = realloc(b, cap * 2);
            if (!nb) {
                free(b);
                fclose(f);
                return aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "%s: out of memory", path);
            }
            b = nb;
            cap *= 2;
        }
        size_t got = fread(b + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0) break;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(b);
        return aeroserv__fail(e, AEROSERV_ERR_IO, "%s: read error", path);
    }
    b[n] = '\0';
    *buf = b;
    *len = n;
    return AEROSERV_OK;
}

char *aeroserv__strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

aeroserv_status aeroserv__outfile_open(aeroserv__err *e, aeroserv__outfile *o, const char *path)
{
    o->f = NULL;
    o->path = aeroserv__strdup(path);
    size_t n = strlen(path) + 48;
    o->tmp = malloc(n);
    if (!o->path || !o->tmp) {
        aeroserv__outfile_abort(o);
        return aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "%s: out of memory", path);
    }
    snprintf(o->tmp, n, "%s.tmp.%ld", path, (long)getpid());
    o->f = fopen(o->tmp, "wb");
    if (!o->f) {
        aeroserv_status st =
            aeroserv__fail(e, AEROSERV_ERR_IO, "%s: cannot write: %s", path, strerror(errno));
        aeroserv__outfile_abort(o);
        return st;
    }
    return AEROSERV_OK;
}

void aeroserv__outfile_abort(aeroserv__outfile *o)
{
    if (o->f) {
        fclose(o->f);
        o->f = NULL;
        if (o->tmp) remove(o->tmp);
    }
    free(o->path);
    free(o->tmp);
    o->path = o->tmp = NULL;
}

aeroserv_status aeroserv__outfile_commit(aeroserv__err *e, aeroserv__outfile *o)
{
    int bad = ferror(o->f) || fflush(o->f) != 0;
    if (!bad) bad = fsync(fileno(o->f)) != 0 && errno != EINVAL;
    int err = errno;
    if (fclose(o->f) != 0) bad = 1;
    o->f = NULL;
    if (!bad && rename(o->tmp, o->path) != 0) {
        bad = 1;
        err = errno;
    }
    aeroserv_status st = AEROSERV_OK;
    if (bad) {
        remove(o->tmp);
        st = aeroserv__fail(e, AEROSERV_ERR_IO, "%s: write failed: %s", o->path, strerror(err));
    }
    free(o->path);
    free(o->tmp);
    o->path = o->tmp = NULL;
    return st;
}

static int only_blanks(const char *s)
{
    while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n') s++;
    return *s == '\0';
}

int aeroserv__parse_double(const char *s, double *out)
{
    if (!s) return -1;
    while (*s == ' ' || *s == '\t') s++;
    if (*s == '\0') return -1;
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || !only_blanks(end)) return -1;
    if (!isfinite(v)) return -1;
    if (errno == ERANGE && fabs(v) > 1.0) return -1;
    *out = v;
    return 0;
}

int aeroserv__parse_long(const char *s, long *out)
{
    if (!s) return -1;
    while (*s == ' ' || *s == '\t') s++;
    if (*s == '\0') return -1;
    char *end = NULL;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || !only_blanks(end) || errno == ERANGE) return -1;
    *out = v;
    return 0;
}

void aeroserv__lexer_init(aeroserv__lexer *lx, const char *buf, size_t len, const char *fname)
{
    lx->p = buf;
    lx->end = buf + len;
    lx->fname = fname ? fname : "<memory>";
    lx->line = 0;
}

int aeroserv__lexer_next_line(aeroserv__lexer *lx, char *out, size_t outsz)
{
    if (lx->p >= lx->end) return 0;
    lx->line++;
    const char *s = lx->p;
    const char *nl = memchr(s, '\n', (size_t)(lx->end - s));
    const char *e = nl ? nl : lx->end;
    lx->p = nl ? nl + 1 : lx->end;
    if (e > s && e[-1] == '\r') e--;
    size_t n = (size_t)(e - s);
    if (n + 1 > outsz || memchr(s, '\0', n)) {
        if (outsz) out[0] = '\0';
        return -1;
    }
    memcpy(out, s, n);
    out[n] = '\0';
    return 1;
}

int aeroserv__split_tokens(char *line, char **tok, int max)
{
    int n = 0;
    char *p = line;
    while (*p && n < max) {
        while (*p == ' ' || *p == '\t' || *p == '\r') p++;
        if (!*p) break;
        tok[n++] = p;
        while (*p && *p != ' ' && *p != '\t' && *p != '\r') p++;
        if (*p) *p++ = '\0';
    }
    return n;
}

int aeroserv__default_threads(void)
{
#ifdef AEROSERV_HAVE_OPENMP
    /* Threads are opt-in: a sweep that runs one case per core (MPI ranks, shards) would
     * otherwise oversubscribe the cores, and OpenMP barriers on oversubscribed cores are
     * ruinous (docs/performance.md). */
    if (!getenv("OMP_NUM_THREADS")) return 1;
    int t = omp_get_max_threads();
    return t < 1 ? 1 : t;
#else
    return 1;
#endif
}
