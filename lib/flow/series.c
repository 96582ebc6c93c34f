/* A ParaView time series of flow fields: VTU snapshots and their .pvd collection (flow.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/common_internal.h"
#include "aeroserv/flow.h"

struct aeroserv_vtu_series {
    aeroserv__err err;
    char *dir, *name;
    double *times;
    long n, cap;
};

void aeroserv_vtu_series_destroy(aeroserv_vtu_series *s)
{
    if (!s) return;
    free(s->dir);
    free(s->name);
    free(s->times);
    free(s);
}

const char *aeroserv_vtu_series_last_error(const aeroserv_vtu_series *s) { return s ? s->err.text : ""; }

long aeroserv_vtu_series_get_count(const aeroserv_vtu_series *s) { return s ? s->n : 0; }

static char *dup_str(const char *t)
{
    size_t n = strlen(t) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, t, n);
    return d;
}

aeroserv_status aeroserv_vtu_series_create(const char *dir, const char *name, aeroserv_vtu_series **out,
                                           char *error_text, size_t error_text_size)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    aeroserv_status st = AEROSERV_OK;
    if (!dir || !name || !name[0] || strchr(name, '/')) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "vtu series: name '%s': must be a non-empty stem without '/'",
                            name ? name : "(null)");
        goto fail;
    }
    aeroserv_vtu_series *s = calloc(1, sizeof *s);
    if (!s || !(s->dir = dup_str(dir)) || !(s->name = dup_str(name))) {
        aeroserv_vtu_series_destroy(s);
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "vtu series: out of memory");
        goto fail;
    }
    s->err = e;
    *out = s;
    return AEROSERV_OK;
fail:
    aeroserv__export_error(&e, error_text, error_text_size);
    return st;
}

/* DIR/NAME_%06ld.vtu, or DIR/NAME.pvd for k < 0 (malloc'd). */
static char *path_of(const aeroserv_vtu_series *s, long k)
{
    const size_t n = strlen(s->dir) + strlen(s->name) + 32;
    char *p = malloc(n);
    if (!p) return NULL;
    if (k < 0)
        snprintf(p, n, "%s/%s.pvd", s->dir, s->name);
    else
        snprintf(p, n, "%s/%s_%06ld.vtu", s->dir, s->name, k);
    return p;
}

static aeroserv_status write_pvd(aeroserv_vtu_series *s)
{
    char *path = path_of(s, -1);
    if (!path) return aeroserv__fail(&s->err, AEROSERV_ERR_NO_MEMORY, "vtu series: out of memory");
    aeroserv__outfile o;
    aeroserv_status st = aeroserv__outfile_open(&s->err, &o, path);
    if (st == AEROSERV_OK) {
        fprintf(o.f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                     "  <Collection>\n");
        for (long k = 0; k < s->n; k++)
            fprintf(o.f, "    <DataSet timestep=\"%.17g\" group=\"\" part=\"0\" file=\"%s_%06ld.vtu\"/>\n", s->times[k],
                    s->name, k);
        fprintf(o.f, "  </Collection>\n</VTKFile>\n");
        st = aeroserv__outfile_commit(&s->err, &o);
    }
    free(path);
    return st;
}

aeroserv_status aeroserv_vtu_series_add(aeroserv_vtu_series *s, aeroserv_flow *flow, double time)
{
    if (!s) return AEROSERV_ERR_INVALID_ARG;
    if (!flow || !isfinite(time) || (s->n > 0 && !(time > s->times[s->n - 1])))
        return aeroserv__fail(&s->err, AEROSERV_ERR_INVALID_ARG,
                              "vtu series: snapshot %ld at time %g: a flow and a finite time after the last (%g) needed",
                              s->n, time, s->n > 0 ? s->times[s->n - 1] : -INFINITY);
    if (s->n == s->cap) {
        long cap = s->cap ? 2 * s->cap : 64;
        double *t = aeroserv__realloc_array(s->times, (size_t)cap, sizeof *t);
        if (!t) return aeroserv__fail(&s->err, AEROSERV_ERR_NO_MEMORY, "vtu series: out of memory");
        s->times = t;
        s->cap = cap;
    }
    char *path = path_of(s, s->n);
    if (!path) return aeroserv__fail(&s->err, AEROSERV_ERR_NO_MEMORY, "vtu series: out of memory");
    aeroserv_status st = aeroserv_flow_write_vtu(flow, path);
    if (st != AEROSERV_OK) {
        aeroserv__fail(&s->err, st, "vtu series: %s", aeroserv_flow_last_error(flow));
        free(path);
        return st;
    }
    free(path);
    s->times[s->n++] = time;
    st = write_pvd(s);
    if (st != AEROSERV_OK) s->n--; /* the snapshot is on disk; the collection names the earlier ones */
    return st;
}
