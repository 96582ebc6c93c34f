/* Internal helpers shared by every module. Never installed. */
#ifndef AEROSERV_COMMON_INTERNAL_H
#define AEROSERV_COMMON_INTERNAL_H

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include "aeroserv/common.h"

#if defined(__GNUC__) || defined(__clang__)
#  define AEROSERV__PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#  define AEROSERV__PRINTF(f, a)
#endif

/* OpenMP pragmas that vanish in a build without OpenMP: AEROSERV__OMP(omp for ...). */
#ifdef AEROSERV_HAVE_OPENMP
#  define AEROSERV__OMP(x) _Pragma(#x)
#else
#  define AEROSERV__OMP(x)
#endif

/* The dual-time inner iterations of the runs, one place for the closedloop, openloop, forced
 * and coupled params and their case-file sections (lib/io/case_schema.c, which spells the
 * numbers with AEROSERV__STR of aeroserv/version.h and the scheme as "newton"): Newton-Krylov to 4 orders, at most
 * 30 iterations (docs/theory.md §7; before 0.3 LU-SGS, 2 orders, at most 50). The scheme is
 * an aeroserv_steady_scheme of aeroserv/flow.h. */
#define AEROSERV__DUAL_MAX_INNER 30
#define AEROSERV__DUAL_ORDERS 4
#define AEROSERV__DUAL_SCHEME AEROSERV_STEADY_NEWTON
/* A step at the cap is redone as two halves, up to three times deep (docs/theory.md §7.7) */
#define AEROSERV__DUAL_HALVINGS 3
#define AEROSERV__MAX_HALVINGS 4 /* dual_halvings at most */
/* A dual-time step whose converged state's least entropy p/rho^gamma fell below this
 * fraction of the freestream's, and below AEROSERV__ENTROPY_DROP times the least of the
 * step's start, is not physical (an expansion shock that a held JST switch let through) and
 * is redone with the held switch raised to that state's (docs/theory.md §7.3) */
#define AEROSERV__ENTROPY_FLOOR 0.8
#define AEROSERV__ENTROPY_DROP 0.9

/* The BDF coefficients of a step dt after one of dt_prev, for the flow and the coupled
 * structure alike (docs/theory.md §7.7): with r = dt / dt_prev, a = (1 + 2r)/(1 + r),
 * b = 1 + r, c = r^2/(1 + r) in (a x^{n+1} - b x^n + c x^{n-1})/dt (an equal step: exactly
 * 3/2, 2, 1/2); BDF1 (1, 1, 0) where dt_prev <= 0 (no previous step) or r > 1 + sqrt 2,
 * beyond which variable-step BDF2 is not zero-stable. Returns the order, 1 or 2. */
int aeroserv__bdf_coefficients(double dt, double dt_prev, double *a, double *b, double *c);

/* Threads a handle uses when its parameters say 0: one, unless the environment variable
 * OMP_NUM_THREADS is set (then OpenMP's number). 1 in a build without OpenMP. */
int aeroserv__default_threads(void);

/* Coefficients of the five-stage Runge-Kutta scheme of the flow solver, the coupled solver
 * and the structure (the paper's Eq. 14): 1/4, 1/6, 3/8, 1/2, 1. */
extern const double aeroserv__rk5_alpha[5];

/* Error/log state embedded in every handle (and used on the stack by create calls). */
typedef struct aeroserv__err {
    aeroserv_status status;              /* status of the latest failure */
    char text[AEROSERV_ERROR_TEXT_MAX];  /* its message ("" when none) */
    const char *field;                   /* the parameter it refused (a static name), or NULL */
    aeroserv_log_fn log;                 /* optional callback */
    void *log_user;
} aeroserv__err;

void aeroserv__err_init(aeroserv__err *e, aeroserv_log_fn log, void *user);
void aeroserv__err_clear(aeroserv__err *e);

/* Record `st` with a printf-style message, send it to the log callback, return st.
 * Use as: return aeroserv__fail(&h->err, AEROSERV_ERR_X, "file:%ld: ...", line); */
aeroserv_status aeroserv__fail(aeroserv__err *e, aeroserv_status st, const char *fmt, ...)
    AEROSERV__PRINTF(3, 4);
aeroserv_status aeroserv__vfail(aeroserv__err *e, aeroserv_status st, const char *fmt, va_list ap);

/* As aeroserv__fail, naming the refused parameter `field` (a string literal: the member's
 * name in the public params struct, which the case binding maps to a case key). */
aeroserv_status aeroserv__fail_field(aeroserv__err *e, aeroserv_status st, const char *field, const char *fmt, ...)
    AEROSERV__PRINTF(4, 5);

/* Log a message at `level` through the callback, if any. */
void aeroserv__log(const aeroserv__err *e, aeroserv_log_level level, const char *fmt, ...)
    AEROSERV__PRINTF(3, 4);

/* Copy e->text into a caller buffer (params' error_text); NULL/0 accepted. */
void aeroserv__export_error(const aeroserv__err *e, char *buf, size_t size);

/* Two points the same to 1e-12 chords (a point given to two handles, checked once). */
static inline int aeroserv__same_point(double x1, double y1, double x2, double y2)
{
    return fabs(x1 - x2) <= 1e-12 && fabs(y1 - y2) <= 1e-12;
}

/* Whether a caller's params struct (its struct_size) holds `member`. */
#define AEROSERV__PARAMS_HAVE(p, type, member) \
    ((p)->struct_size >= offsetof(type, member) + sizeof(((type *)0)->member))

/* The refused field into a caller's params' error_field (NULL pointer accepted). */
static inline void aeroserv__export_field(const aeroserv__err *e, const char **out)
{
    if (out) *out = e->field;
}

/* Overflow-checked allocation; return NULL on overflow or failure. */
void *aeroserv__malloc_array(size_t n, size_t size);
void *aeroserv__calloc_array(size_t n, size_t size);
void *aeroserv__realloc_array(void *p, size_t n, size_t size);

/* A malloc'd copy of s (NULL when out of memory). */
char *aeroserv__strdup(const char *s);

/* Whole file into a NUL-terminated buffer (caller frees). */
aeroserv_status aeroserv__read_file(aeroserv__err *e, const char *path, char **buf, size_t *len);

/* Atomic file output: write to "<path>.tmp.<pid>" and rename on commit. */
typedef struct aeroserv__outfile {
    FILE *f;
    char *path;
    char *tmp;
} aeroserv__outfile;
aeroserv_status aeroserv__outfile_open(aeroserv__err *e, aeroserv__outfile *o, const char *path);
/* Flush, fsync, close and rename; on any earlier write error removes the temporary. */
aeroserv_status aeroserv__outfile_commit(aeroserv__err *e, aeroserv__outfile *o);
void aeroserv__outfile_abort(aeroserv__outfile *o);

/* Strict number parsing of a whole token: surrounding blanks allowed, nothing else.
 * parse_double refuses NaN and infinities. Return 0 on success, -1 otherwise. */
int aeroserv__parse_double(const char *s, double *out);
int aeroserv__parse_long(const char *s, long *out);

/* Line-oriented lexer over a memory buffer (not necessarily NUL-terminated). */
typedef struct aeroserv__lexer {
    const char *p, *end;
    const char *fname;  /* for messages */
    long line;          /* 1-based number of the line last returned by next_line */
} aeroserv__lexer;
void aeroserv__lexer_init(aeroserv__lexer *lx, const char *buf, size_t len, const char *fname);
/* Next line (without its '\n' or "\r\n") copied into `out` (size `outsz`, NUL-terminated).
 * Return 1 on a line, 0 at end of input, -1 if the line is longer than outsz-1 or holds a NUL. */
int aeroserv__lexer_next_line(aeroserv__lexer *lx, char *out, size_t outsz);

/* Split a line in place into blank-separated tokens; return their count (at most max). */
int aeroserv__split_tokens(char *line, char **tok, int max);

#endif
