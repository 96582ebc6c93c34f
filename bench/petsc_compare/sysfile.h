/* bench/petsc_compare: the block system file of aeroserv__flow_nk_dump (lib/flow/newton.c):
 * int64 n, int64 nnz, int32 row_start[n + 1], int32 col[nnz], double blocks[16 nnz]
 * (4x4, row major), double rhs[4 n]; native byte order. Header-only, shared by both programs. */
#ifndef PETSC_COMPARE_SYSFILE_H
#define PETSC_COMPARE_SYSFILE_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef struct sysfile {
    size_t n, nnz;
    int *rs, *col;
    double *a, *b;
} sysfile;

static inline int sysfile_read(const char *path, sysfile *s)
{
    FILE *fp = fopen(path, "rb");
    int64_t h[2];
    if (!fp) return -1;
    int ok = fread(h, sizeof h, 1, fp) == 1 && h[0] > 0 && h[1] >= h[0];
    if (ok) {
        s->n = (size_t)h[0];
        s->nnz = (size_t)h[1];
        s->rs = malloc((s->n + 1) * sizeof(int));
        s->col = malloc(s->nnz * sizeof(int));
        s->a = malloc(16 * s->nnz * sizeof(double));
        s->b = malloc(4 * s->n * sizeof(double));
        ok = s->rs && s->col && s->a && s->b && fread(s->rs, sizeof(int), s->n + 1, fp) == s->n + 1 &&
             fread(s->col, sizeof(int), s->nnz, fp) == s->nnz && fread(s->a, sizeof(double), 16 * s->nnz, fp) == 16 * s->nnz &&
             fread(s->b, sizeof(double), 4 * s->n, fp) == 4 * s->n && (size_t)s->rs[s->n] == s->nnz;
    }
    fclose(fp);
    return ok ? 0 : -1;
}

static inline void sysfile_free(sysfile *s)
{
    free(s->rs);
    free(s->col);
    free(s->a);
    free(s->b);
}

/* |b - A x| / |b| */
static inline double sysfile_relres(const sysfile *s, const double *x)
{
    double rr = 0, bb = 0;
    for (size_t i = 0; i < s->n; i++)
        for (int r = 0; r < 4; r++) {
            double t = s->b[4 * i + (size_t)r];
            for (int q = s->rs[i]; q < s->rs[i + 1]; q++)
                for (int c = 0; c < 4; c++) t -= s->a[16 * (size_t)q + 4 * (size_t)r + (size_t)c] * x[4 * (size_t)s->col[q] + (size_t)c];
            rr += t * t;
            bb += s->b[4 * i + (size_t)r] * s->b[4 * i + (size_t)r];
        }
    return sqrt(rr / bb);
}

static inline double sysfile_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
