/* A closed-loop run: the flow step, the coupled system, the adaptive loop, the counts and
 * the checkpoints (closedloop.h, docs/closed-loop.md). */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/bytes_internal.h"
#include "../common/common_internal.h"
#include "../coupling/coupled_setup.h"
#include "aeroserv/closedloop.h"
#include "aeroserv/flow.h"
#include "aeroserv/structure.h"

#define PI 3.14159265358979323846
/* steps of one run at most: the loop's record capacity */
#define MAX_STEPS 100000000L

/* The run's counts after the loop's own state in a checkpoint: a tag, the inner
 * iterations and the steps stopped at the inner cap, little-endian (the blob of
 * `aeroserv closedloop` since 0.2, so its checkpoints stay readable). */
#define CL_BLOB_SIZE 24
static const unsigned char CL_MAGIC[8] = {'A', 'S', 'C', 'L', 'R', 'U', 'N', '2'};

struct aeroserv_closedloop {
    aeroserv__err err;
    aeroserv_coupled *cpl;
    aeroserv_adaptive *ad;
    long nps, total, restart_step;
    double dt, dt_stable;
    long inner_total;
    long unconverged0;   /* steps at the inner cap before a restart (the coupled system counts the rest) */
    char *ck_path;       /* a copy of the params' checkpoint_path (NULL: none) */
    long ck_every;
};

void aeroserv_closedloop_params_init(aeroserv_closedloop_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->scheme = AEROSERV_COUPLED_DUAL;
    p->dual_max_inner = AEROSERV__DUAL_MAX_INNER;
    p->dual_orders = AEROSERV__DUAL_ORDERS;
    p->dual_scheme = AEROSERV__DUAL_SCHEME;
    p->dual_cfl = 1000.0;
    p->dual_passes = 1;
    p->dual_start = AEROSERV_DUAL_START_EXTRAPOLATED;
    p->dual_halvings = AEROSERV__DUAL_HALVINGS;
}

aeroserv_status aeroserv_closedloop_choose_steps(int scheme, long steps_per_sample, double t_e, double dt_stable,
                                                 long *nps)
{
    if (!nps || steps_per_sample < 0 || !(isfinite(t_e) && t_e > 0)) return AEROSERV_ERR_INVALID_ARG;
    *nps = steps_per_sample;
    if (*nps > 0) return AEROSERV_OK;
    if (scheme == AEROSERV_COUPLED_DUAL) {
        *nps = 8;
        return AEROSERV_OK;
    }
    const double q = ceil(t_e / dt_stable);
    if (!(q <= (double)MAX_STEPS)) return AEROSERV_ERR_OUT_OF_RANGE;
    *nps = q < 1 ? 1 : (long)q;
    return AEROSERV_OK;
}

void aeroserv_closedloop_destroy(aeroserv_closedloop *r)
{
    if (!r) return;
    aeroserv_adaptive_destroy(r->ad);
    aeroserv_coupled_destroy(r->cpl);
    free(r->ck_path);
    free(r);
}

const char *aeroserv_closedloop_last_error(const aeroserv_closedloop *r) { return r ? r->err.text : ""; }

#define REFUSE(fld, ...)                                                                  \
    do {                                                                                  \
        st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, fld, "closedloop: " __VA_ARGS__); \
        goto fail;                                                                        \
    } while (0)

aeroserv_status aeroserv_closedloop_create(const aeroserv_closedloop_params *p, aeroserv_closedloop **out)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    if (!p || p->struct_size < sizeof(aeroserv_closedloop_params)) return AEROSERV_ERR_INVALID_ARG;
    aeroserv__err_init(&e, p->log, p->log_user);
    aeroserv_status st;
    aeroserv_closedloop *r = NULL;
    if (!p->flow || !p->structure || !p->deformer || !p->adaptive) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG,
                            "closedloop: flow, structure, deformer and adaptive are all required");
        goto fail;
    }
    const int dual = p->scheme == AEROSERV_COUPLED_DUAL;
    if (p->scheme != AEROSERV_COUPLED_DUAL && p->scheme != AEROSERV_COUPLED_EXPLICIT)
        REFUSE("scheme", "scheme = %d: unknown", p->scheme);
    if (p->steps_per_sample < 0) REFUSE("steps_per_sample", "steps_per_sample = %ld: must be >= 0", p->steps_per_sample);
    if (p->checkpoint_every < 0) REFUSE("checkpoint_every", "checkpoint_every = %ld: must be >= 0", p->checkpoint_every);
    r = calloc(1, sizeof *r);
    if (!r) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "closedloop: out of memory");
        goto fail;
    }
    r->restart_step = -1;
    /* the sampling time: the loop's, 0.4 pi/omega_alpha by default (adaptive.h) */
    const double wa = aeroserv_structure_get_omega_alpha(p->structure);
    const double te = p->adaptive->t_e > 0 ? p->adaptive->t_e : 0.4 * PI / wa;
    if (!(isfinite(te) && te > 0)) REFUSE("adaptive", "sampling time %g: must be > 0", te);
    st = aeroserv_flow_get_stable_dt(p->flow, &r->dt_stable);
    if (st != AEROSERV_OK) {
        st = aeroserv__fail(&e, st, "closedloop: stable time step: %s", aeroserv_flow_last_error(p->flow));
        goto fail;
    }
    long nps = 0;
    if (aeroserv_closedloop_choose_steps(p->scheme, p->steps_per_sample, te, r->dt_stable, &nps) != AEROSERV_OK)
        REFUSE("steps_per_sample", "stable time step %g: %g steps per sampling time %g", r->dt_stable,
               ceil(te / r->dt_stable), te);
    r->nps = nps;
    r->dt = te / (double)nps;
    if (!dual && r->dt > r->dt_stable * (1.0 + 1e-9))
        REFUSE("steps_per_sample",
               "steps_per_sample = %ld: the time step T_e/%ld = %g exceeds the explicit stability limit %g of scheme = "
               "explicit: use steps_per_sample = 0 (automatic) or at least %.0f",
               nps, nps, r->dt, r->dt_stable, ceil(te / r->dt_stable));
    const long samples = p->adaptive->max_samples;
    if (samples < 1 || samples > MAX_STEPS / nps)
        REFUSE("adaptive", "%ld samples of %ld steps: out of range (1 sample to %ld steps)", samples, nps, MAX_STEPS);
    r->total = samples * nps;

    /* the coupled system about the deformer's pivot and hinge: one source of both */
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    const char *field = NULL;
    const aeroserv__coupled_run run = {p->scheme,   r->dt,          p->dual_max_inner, p->dual_orders, p->dual_scheme,
                                       p->dual_cfl, p->dual_passes, p->log,            p->log_user, p->dual_start,
                                       p->dual_halvings};
    st = aeroserv__coupled_create_about(p->flow, p->structure, p->deformer, &run, err, sizeof err, &field, &r->cpl);
    if (st != AEROSERV_OK) {
        st = aeroserv__fail_field(&e, st, field, "%s", err[0] ? err : aeroserv_strerror(st));
        goto fail;
    }
    aeroserv_adaptive_params ap = *p->adaptive;
    ap.struct_size = sizeof ap;
    ap.coupled = r->cpl;
    ap.structure = p->structure;
    ap.dt = r->dt;
    ap.t_e = te;
    ap.open_loop = p->open_loop;
    ap.log = p->log;
    ap.log_user = p->log_user;
    ap.error_text = err;
    ap.error_text_size = sizeof err;
    field = NULL;
    ap.error_field = &field;
    st = aeroserv_adaptive_create(&ap, &r->ad);
    if (st != AEROSERV_OK) {
        st = aeroserv__fail_field(&e, st, field, "%s", err[0] ? err : aeroserv_strerror(st));
        goto fail;
    }
    if (p->checkpoint_path && !(r->ck_path = aeroserv__strdup(p->checkpoint_path))) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "closedloop: out of memory");
        goto fail;
    }
    r->ck_every = p->checkpoint_path ? p->checkpoint_every : 0;
    r->err = e;
    *out = r;
    return AEROSERV_OK;
fail:
    aeroserv__export_error(&e, p ? p->error_text : NULL, p ? p->error_text_size : 0);
    if (p) aeroserv__export_field(&e, p->error_field);
    aeroserv_closedloop_destroy(r);
    return st;
}

#undef REFUSE

/* Steps of the whole run (with those before a restart) that stopped at the inner cap. */
static long unconverged_of(const aeroserv_closedloop *r)
{
    return r->unconverged0 + aeroserv_coupled_get_unconverged(r->cpl);
}

static void blob_put(const aeroserv_closedloop *r, unsigned char *b)
{
    memcpy(b, CL_MAGIC, sizeof CL_MAGIC);
    put_u64(b + 8, (uint64_t)r->inner_total);
    put_u64(b + 16, (uint64_t)unconverged_of(r));
}

aeroserv_status aeroserv_closedloop_checkpoint_write(aeroserv_closedloop *r, const char *path)
{
    if (!r) return AEROSERV_ERR_INVALID_ARG;
    unsigned char blob[CL_BLOB_SIZE];
    blob_put(r, blob);
    aeroserv_status st = aeroserv_adaptive_checkpoint_write(r->ad, path, blob, sizeof blob);
    if (st != AEROSERV_OK) return aeroserv__fail(&r->err, st, "closedloop: %s", aeroserv_adaptive_last_error(r->ad));
    return AEROSERV_OK;
}

aeroserv_status aeroserv_closedloop_checkpoint_read(aeroserv_closedloop *r, const char *path)
{
    if (!r) return AEROSERV_ERR_INVALID_ARG;
    if (aeroserv_adaptive_get_step_count(r->ad) > 0)
        return aeroserv__fail(&r->err, AEROSERV_ERR_STATE, "closedloop: %s: the run has stepped already",
                              path ? path : "(null)");
    unsigned char blob[CL_BLOB_SIZE];
    size_t got = 0; /* set by the loop only once everything else was accepted */
    aeroserv_status st = aeroserv_adaptive_checkpoint_read(r->ad, path, blob, sizeof blob, &got);
    if (st == AEROSERV_ERR_SIZE_MISMATCH && got > CL_BLOB_SIZE)
        return aeroserv__fail(&r->err, AEROSERV_ERR_PARSE,
                              "closedloop: %s: a loop checkpoint, but not of a closed-loop run (an application blob "
                              "of %zu bytes)",
                              path, got);
    if (st != AEROSERV_OK) return aeroserv__fail(&r->err, st, "closedloop: %s", aeroserv_adaptive_last_error(r->ad));
    const uint64_t v = got == CL_BLOB_SIZE ? get_u64(blob + 8) : 0, u = got == CL_BLOB_SIZE ? get_u64(blob + 16) : 0;
    if (got != CL_BLOB_SIZE || memcmp(blob, CL_MAGIC, sizeof CL_MAGIC) != 0 || v > (uint64_t)LONG_MAX ||
        u > (uint64_t)LONG_MAX)
        /* the loop took the state already: this handle cannot run on */
        return aeroserv__fail(&r->err, AEROSERV_ERR_PARSE,
                              "closedloop: %s: a loop checkpoint, but not of a closed-loop run (its counts are "
                              "missing); this run's loop now holds its state: destroy the run",
                              path);
    r->inner_total = (long)v;
    r->unconverged0 = (long)u;
    r->restart_step = aeroserv_adaptive_get_step_count(r->ad);
    aeroserv__err_clear(&r->err);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_closedloop_step(aeroserv_closedloop *r)
{
    if (!r) return AEROSERV_ERR_INVALID_ARG;
    const long i = aeroserv_adaptive_get_step_count(r->ad);
    if (i >= r->total) return aeroserv__fail(&r->err, AEROSERV_ERR_STATE, "closedloop: the run is complete (%ld steps)", r->total);
    aeroserv_status st = aeroserv_adaptive_step(r->ad);
    if (st != AEROSERV_OK) return aeroserv__fail(&r->err, st, "%s", aeroserv_adaptive_last_error(r->ad));
    aeroserv_coupled_report rep;
    aeroserv_coupled_get_report(r->cpl, &rep);
    r->inner_total += rep.inner;
    if (r->ck_every > 0 && ((i + 1) % r->ck_every == 0 || i + 1 == r->total)) {
        st = aeroserv_closedloop_checkpoint_write(r, r->ck_path);
        if (st != AEROSERV_OK)
            return aeroserv__fail(&r->err, st, "closedloop: checkpoint at step %ld: %s", i + 1,
                                  aeroserv_adaptive_last_error(r->ad));
    }
    return AEROSERV_OK;
}

aeroserv_status aeroserv_closedloop_run(aeroserv_closedloop *r, aeroserv_closedloop_step_fn fn, void *user)
{
    if (!r) return AEROSERV_ERR_INVALID_ARG;
    for (long i = aeroserv_adaptive_get_step_count(r->ad); i < r->total; i++) {
        aeroserv_status st = aeroserv_closedloop_step(r);
        if (st != AEROSERV_OK) return st;
        if (fn && fn(user, r, i + 1) != 0) break;
    }
    return AEROSERV_OK;
}

aeroserv_status aeroserv_closedloop_get_result(const aeroserv_closedloop *r, aeroserv_closedloop_result *res)
{
    if (!r || !res || res->struct_size < offsetof(aeroserv_closedloop_result, loads) + sizeof(res->loads))
        return AEROSERV_ERR_INVALID_ARG;
    aeroserv_closedloop_result x;
    memset(&x, 0, sizeof x);
    x.struct_size = res->struct_size;
    x.samples = aeroserv_adaptive_get_sample_count(r->ad);
    x.steps = aeroserv_adaptive_get_step_count(r->ad);
    x.total_steps = r->total;
    x.restart_step = r->restart_step;
    x.inner_total = r->inner_total;
    x.unconverged = unconverged_of(r);
    x.halved = aeroserv_coupled_get_halved(r->cpl); /* copied only where struct_size holds it */
    x.spring_unconverged = aeroserv_coupled_get_spring_unconverged(r->cpl);
    x.envelope.struct_size = sizeof x.envelope;
    aeroserv_adaptive_get_envelope(r->ad, &x.envelope);
    x.loads.struct_size = sizeof x.loads;
    aeroserv_adaptive_get_loads(r->ad, &x.loads);
    memcpy(res, &x, res->struct_size < sizeof x ? res->struct_size : sizeof x);
    return AEROSERV_OK;
}

long aeroserv_closedloop_get_steps_per_sample(const aeroserv_closedloop *r) { return r ? r->nps : 0; }

double aeroserv_closedloop_get_dt(const aeroserv_closedloop *r) { return r ? r->dt : 0.0; }

double aeroserv_closedloop_get_stable_dt(const aeroserv_closedloop *r) { return r ? r->dt_stable : 0.0; }

aeroserv_adaptive *aeroserv_closedloop_get_adaptive(const aeroserv_closedloop *r) { return r ? r->ad : NULL; }

aeroserv_coupled *aeroserv_closedloop_get_coupled(const aeroserv_closedloop *r) { return r ? r->cpl : NULL; }
