/* A ParaView time series of flow fields: VTU snapshots and their .pvd collection (flow.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/common_internal.h"
#include "aeroserv/flow.h"

struct aeroserv_vtu_series {
    aeroserv__err err;
    char *name;    /* the files' stem */
    char *pvd;     /* DIR/NAME.pvd */
    char *vtu;     /* DIR/NAME_NNNNNN.vtu, rewritten for each snapshot */
    size_t vtu_size;
    double *times;
    long n, cap;
};

void aeroserv_vtu_series_destroy(aeroserv_vtu_series *s)
{
    if (!s) return;
    free(s->name);
    free(s->pvd);
    free(s->vtu);
    free(s->times);
    free(s);
}

const char *aeroserv_vtu_series_last_error(const aeroserv_vtu_series *s) { return s ? s->err.text : ""; }

long aeroserv_vtu_series_get_count(const aeroserv_vtu_series *s) { return s ? s->n : 0; }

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
    const size_t n = strlen(dir) + strlen(name) + 32; /* "/", "_", 20 digits, ".vtu" or ".pvd" */
    if (!s || !(s->name = aeroserv__strdup(name)) || !(s->pvd = malloc(n)) || !(s->vtu = malloc(n))) {
        aeroserv_vtu_series_destroy(s);
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "vtu series: out of memory");
        goto fail;
    }
    snprintf(s->pvd, n, "%s/%s.pvd", dir, name);
    s->vtu_size = n;
    s->err = e;
    *out = s;
    return AEROSERV_OK;
fail:
    aeroserv__export_error(&e, error_text, error_text_size);
    return st;
}

static aeroserv_status write_pvd(aeroserv_vtu_series *s)
{
    aeroserv__outfile o;
    aeroserv_status st = aeroserv__outfile_open(&s->err, &o, s->pvd);
    if (st != AEROSERV_OK) return st;
    fprintf(o.f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                 "  <Collection>\n");
    for (long k = 0; k < s->n; k++)
        fprintf(o.f, "    <DataSet timestep=\"%.17g\" group=\"\" part=\"0\" file=\"%s_%06ld.vtu\"/>\n", s->times[k],
                s->name, k);
    fprintf(o.f, "  </Collection>\n</VTKFile>\n");
    return aeroserv__outfile_commit(&s->err, &o);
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
    /* the directory part is the pvd's: DIR/NAME.pvd less its ".pvd" */
    snprintf(s->vtu, s->vtu_size, "%.*s_%06ld.vtu", (int)(strlen(s->pvd) - 4), s->pvd, s->n);
    aeroserv_status st = aeroserv_flow_write_vtu(flow, s->vtu);
    if (st != AEROSERV_OK) return aeroserv__fail(&s->err, st, "vtu series: %s", aeroserv_flow_last_error(flow));
    s->times[s->n++] = time;
    st = write_pvd(s);
    if (st != AEROSERV_OK) s->n--; /* the snapshot is on disk; the collection names the earlier ones */
    return st;
}
