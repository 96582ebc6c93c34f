/* An open-loop run of the typical section (include/aeroserv/openloop.h): time step from the
 * pitch period, the coupled system about the deformer's pivot and hinge, the history, its
 * checkpoint (little-endian, in the coupled checkpoint's user blob) and the classification
 * of the pitch response. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "../common/bytes_internal.h"
#include "../common/common_internal.h"
#include "coupled_setup.h"
#include "stepconv.h"
#include "aeroserv/checkpoint.h"
#include "aeroserv/deform.h"
#include "aeroserv/openloop.h"
#include "aeroserv/structure.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define MAX_STEPS 100000000L
#define NCOL 7 /* t, h, alpha, beta, cl, cm, ch */

struct aeroserv_openloop {
    aeroserv__err err;
    aeroserv_coupled *cpl;
    aeroserv_structure *st;
    double omega_a, period, dt, dt_stable;
    long spp, total, nstep;
    long inner_total, unconverged, unconverged0;
    aeroserv_status failed; /* sticky: a step failed */
    double *hist;           /* (total + 1) rows of NCOL */
    aeroserv_step_convergence *conv; /* (total + 1): how each step's inner iterations went (not checkpointed) */
};

void aeroserv_openloop_params_init(aeroserv_openloop_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->scheme = AEROSERV_COUPLED_DUAL;
    p->periods = 15;
    p->dual_max_inner = AEROSERV__DUAL_MAX_INNER;
    p->dual_orders = AEROSERV__DUAL_ORDERS;
    p->dual_scheme = AEROSERV__DUAL_SCHEME;
    p->dual_cfl = 1000;
    p->dual_start = AEROSERV_DUAL_START_EXTRAPOLATED;
    p->dual_halvings = AEROSERV__DUAL_HALVINGS;
}

static void record(aeroserv_openloop *r, long step)
{
    double q[3] = {0, 0, 0}, beta = 0;
    aeroserv_coupled_get_state(r->cpl, q, NULL);
    aeroserv_coupled_get_flap(r->cpl, &beta);
    aeroserv_flow_loads L;
    memset(&L, 0, sizeof L);
    aeroserv_coupled_get_loads(r->cpl, &L);
    double *v = r->hist + (size_t)step * NCOL;
    v[0] = (double)step * r->dt;
    v[1] = q[0];
    v[2] = q[1];
    v[3] = beta;
    v[4] = L.cl;
    v[5] = L.cm;
    v[6] = L.ch;
}

aeroserv_status aeroserv_openloop_create(const aeroserv_openloop_params *p, aeroserv_openloop **out)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    if (!p || p->struct_size < sizeof(aeroserv_openloop_params)) return AEROSERV_ERR_INVALID_ARG;
    aeroserv__err_init(&e, p->log, p->log_user);
    aeroserv_status st;
    aeroserv_openloop *r = NULL;
    if (!p->flow || !p->structure || !p->deformer) {
        st = aeroserv__fail(&e, AEROSERV_ERR_INVALID_ARG, "openloop: flow, structure and deformer are all required");
        goto fail;
    }
    if (!(isfinite(p->periods) && p->periods > 0) || p->steps_per_period < 0) {
        st = aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE,
                            "openloop: periods = %g, steps_per_period = %ld: out of range (periods > 0, steps >= 0)",
                            p->periods, p->steps_per_period);
        goto fail;
    }
    for (int i = 0; i < 3; i++)
        if (!isfinite(p->q0[i]) || !isfinite(p->qdot0[i])) {
            st = aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE, "openloop: initial state component %d not finite", i);
            goto fail;
        }
    r = calloc(1, sizeof *r);
    if (!r) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "openloop: out of memory");
        goto fail;
    }
    r->err = e;
    r->st = p->structure;
    r->omega_a = aeroserv_structure_get_omega_alpha(p->structure);
    r->period = 2.0 * PI / r->omega_a;
    st = aeroserv_flow_get_stable_dt(p->flow, &r->dt_stable);
    if (st != AEROSERV_OK) {
        st = aeroserv__fail(&e, st, "openloop: stable time step: %s", aeroserv_flow_last_error(p->flow));
        goto fail;
    }
    const int dual = p->scheme == AEROSERV_COUPLED_DUAL;
    long spp = p->steps_per_period;
    if (spp == 0 && dual) spp = 64;
    if (spp == 0) {
        const double s = ceil(r->period / r->dt_stable);
        if (!(s <= (double)MAX_STEPS)) {
            st = aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE,
                                "openloop: stable time step %g: %g steps per pitch period of %g", r->dt_stable, s,
                                r->period);
            goto fail;
        }
        spp = s < 1 ? 1 : (long)s;
    }
    r->spp = spp;
    r->dt = r->period / (double)spp;
    if (!dual && r->dt > r->dt_stable * (1.0 + 1e-9)) {
        st = aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE,
                            "steps_per_period = %ld: the time step %g exceeds the explicit stability limit %g of scheme "
                            "= explicit (CFL of [flow]): use steps_per_period = 0 (automatic) or at least %.0f",
                            spp, r->dt, r->dt_stable, ceil(r->period / r->dt_stable));
        goto fail;
    }
    const double tot = floor(p->periods * (double)spp + 0.5);
    if (!(tot <= (double)MAX_STEPS)) {
        st = aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE, "openloop: %g periods of %ld steps: too many steps (at most %ld)",
                            p->periods, spp, MAX_STEPS);
        goto fail;
    }
    r->total = tot < 1 ? 1 : (long)tot;
    r->hist = malloc((size_t)(r->total + 1) * NCOL * sizeof *r->hist);
    r->conv = calloc((size_t)(r->total + 1), sizeof *r->conv);
    if (!r->hist || !r->conv) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "openloop: out of memory (%ld steps)", r->total);
        goto fail;
    }
    /* the coupled system about the deformer's pivot and hinge: one source of both */
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    const aeroserv__coupled_run run = {p->scheme,   r->dt,  p->dual_max_inner, p->dual_orders, p->dual_scheme,
                                       p->dual_cfl, 1,      p->log,            p->log_user, p->dual_start,
                                       p->dual_halvings};
    st = aeroserv__coupled_create_about(p->flow, p->structure, p->deformer, &run, err, sizeof err, NULL, &r->cpl);
    if (st != AEROSERV_OK) {
        st = aeroserv__fail(&e, st, "%s", err[0] ? err : aeroserv_strerror(st));
        goto fail;
    }
    const int n = aeroserv_structure_get_ndof(p->structure);
    double qd[3];
    for (int i = 0; i < 3; i++) qd[i] = p->qdot0[i]; /* per flow time, as the coupled system's */
    st = aeroserv_coupled_set_state(r->cpl, p->q0, qd);
    if (st != AEROSERV_OK) {
        st = aeroserv__fail(&e, st, "openloop: initial position (h/b %g, alpha %g deg%s): %s", p->q0[0],
                            p->q0[1] / DEG, n == 3 ? ", flap set" : "", aeroserv_coupled_last_error(r->cpl));
        goto fail;
    }
    record(r, 0);
    *out = r;
    return AEROSERV_OK;
fail:
    aeroserv__export_error(&e, p ? p->error_text : NULL, p ? p->error_text_size : 0);
    if (r) {
        aeroserv_coupled_destroy(r->cpl);
        free(r->hist);
        free(r->conv);
        free(r);
    }
    return st;
}

void aeroserv_openloop_destroy(aeroserv_openloop *r)
{
    if (!r) return;
    aeroserv_coupled_destroy(r->cpl);
    free(r->hist);
    free(r->conv);
    free(r);
}

const char *aeroserv_openloop_last_error(const aeroserv_openloop *r) { return r ? r->err.text : ""; }

aeroserv_status aeroserv_openloop_step(aeroserv_openloop *r)
{
    if (!r) return AEROSERV_ERR_INVALID_ARG;
    if (r->failed) return aeroserv__fail(&r->err, AEROSERV_ERR_STATE, "openloop: a step failed before");
    if (r->nstep >= r->total)
        return aeroserv__fail(&r->err, AEROSERV_ERR_STATE, "openloop: the run is complete (%ld steps)", r->total);
    const long s = r->nstep + 1;
    aeroserv_status st = aeroserv_coupled_step(r->cpl);
    if (st != AEROSERV_OK) {
        r->failed = st;
        return aeroserv__fail(&r->err, st, "step %ld (omega_alpha t/2pi = %.4f): %s", s,
                              (double)s * r->dt * r->omega_a / (2.0 * PI), aeroserv_coupled_last_error(r->cpl));
    }
    aeroserv_coupled_report rep;
    aeroserv_coupled_get_report(r->cpl, &rep);
    r->inner_total += rep.inner;
    r->unconverged = r->unconverged0 + aeroserv_coupled_get_unconverged(r->cpl);
    r->nstep = s;
    record(r, s);
    r->conv[s].struct_size = sizeof r->conv[s]; /* the copy's size: the whole record */
    aeroserv_coupled_get_step_convergence(r->cpl, &r->conv[s]);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_openloop_run(aeroserv_openloop *r, aeroserv_openloop_step_fn fn, void *user)
{
    if (!r) return AEROSERV_ERR_INVALID_ARG;
    while (r->nstep < r->total) {
        aeroserv_status st = aeroserv_openloop_step(r);
        if (st != AEROSERV_OK) return st;
        if (fn && fn(user, r, r->nstep)) break;
    }
    return AEROSERV_OK;
}

long aeroserv_openloop_get_steps_per_period(const aeroserv_openloop *r) { return r ? r->spp : 0; }
long aeroserv_openloop_get_total_steps(const aeroserv_openloop *r) { return r ? r->total : 0; }
long aeroserv_openloop_get_step_count(const aeroserv_openloop *r) { return r ? r->nstep : 0; }
double aeroserv_openloop_get_dt(const aeroserv_openloop *r) { return r ? r->dt : 0.0; }
double aeroserv_openloop_get_stable_dt(const aeroserv_openloop *r) { return r ? r->dt_stable : 0.0; }
double aeroserv_openloop_get_omega_alpha(const aeroserv_openloop *r) { return r ? r->omega_a : 0.0; }
aeroserv_coupled *aeroserv_openloop_get_coupled(const aeroserv_openloop *r) { return r ? r->cpl : NULL; }

aeroserv_status aeroserv_openloop_get_row(const aeroserv_openloop *r, long step, aeroserv_openloop_row *row)
{
    if (!r || !row) return AEROSERV_ERR_INVALID_ARG;
    if (step < 0 || step > r->nstep) return AEROSERV_ERR_OUT_OF_RANGE;
    const double *v = r->hist + (size_t)step * NCOL;
    row->t = v[0];
    row->h = v[1];
    row->alpha = v[2];
    row->beta = v[3];
    row->cl = v[4];
    row->cm = v[5];
    row->ch = v[6];
    return AEROSERV_OK;
}

aeroserv_status aeroserv_openloop_get_step_convergence(const aeroserv_openloop *r, long step,
                                                       aeroserv_step_convergence *sc)
{
    if (!r || !sc) return AEROSERV_ERR_INVALID_ARG;
    if (step < 0 || step > r->nstep) return AEROSERV_ERR_OUT_OF_RANGE;
    return aeroserv__stepconv_copy(&r->conv[step], sc);
}

/* Whether the record grew: the peak |h/b| or |alpha| over its last quarter at least five
 * times that over its first quarter (the start is an impulse from rest, so the first quarter
 * holds the initial swing), over at least half a pitch period. */
static int grew_fivefold(const aeroserv_openloop *r)
{
    const size_t rows = (size_t)r->nstep + 1;
    if (rows < 8 || (double)(rows - 1) < 0.5 * (double)r->spp) return 0;
    const size_t q = rows / 4;
    double first[2] = {0, 0}, last[2] = {0, 0};
    for (size_t i = 0; i < rows; i++)
        for (int j = 0; j < 2; j++) {
            const double a = fabs(r->hist[i * NCOL + 1 + (size_t)j]);
            if (i < q && a > first[j]) first[j] = a;
            if (i >= rows - q && a > last[j]) last[j] = a;
        }
    for (int j = 0; j < 2; j++)
        if (first[j] > 0 && last[j] >= 5.0 * first[j]) return 1;
    return 0;
}

aeroserv_status aeroserv_openloop_get_result(const aeroserv_openloop *r, aeroserv_openloop_result *out)
{
    if (!r || !out || out->struct_size < offsetof(aeroserv_openloop_result, unstable) + sizeof(int))
        return AEROSERV_ERR_INVALID_ARG;
    aeroserv_openloop_result res;
    memset(&res, 0, sizeof res);
    res.struct_size = out->struct_size;
    res.steps = r->nstep;
    res.inner_total = r->inner_total;
    res.unconverged = r->unconverged;
    res.halved = r->cpl ? aeroserv_coupled_get_halved(r->cpl) : 0;
    res.kind = AEROSERV_RESPONSE_UNKNOWN;
    const size_t rows = (size_t)r->nstep + 1;
    if (rows >= 8) {
        /* the identification wants some tens of samples per period: an explicit run's
         * thousands of steps per period are decimated (every stride-th step) */
        const size_t stride = r->spp > 128 ? (size_t)(r->spp / 64) : 1;
        const size_t n = (rows - 1) / stride + 1;
        double *y = malloc(n * sizeof *y);
        if (!y) return AEROSERV_ERR_NO_MEMORY;
        for (size_t k = 0; k < n; k++) y[k] = r->hist[k * stride * NCOL + 2] / DEG;
        /* time in units of 1/omega_alpha: the frequency comes out as omega/omega_alpha */
        double amp = 0;
        if (n >= 8 && aeroserv_identify_classify(y, n, (double)stride * r->dt * r->omega_a, &res.kind, &res.dominant,
                                                 &amp, NULL) == AEROSERV_OK) {
            res.classified = 1;
            res.lco_amplitude = amp * DEG;
        }
        /* every mode, from all coordinates */
        const int nd = aeroserv_structure_get_ndof(r->st);
        double w[3], phi[9];
        double *q = n >= 8 ? malloc(n * (size_t)nd * sizeof *q) : NULL;
        if (q && aeroserv_structure_get_frequencies(r->st, w, phi) == AEROSERV_OK) {
            for (size_t k = 0; k < n; k++)
                for (int j = 0; j < nd; j++) q[k * (size_t)nd + (size_t)j] = r->hist[k * stride * NCOL + 1 + (size_t)j];
            res.modal.struct_size = sizeof res.modal;
            if (aeroserv_identify_classify_modes(q, n, nd, (double)stride * r->dt * r->omega_a, w, phi, &res.modal,
                                                 NULL) == AEROSERV_OK)
                res.modal_classified = 1;
        }
        free(q);
        free(y);
    }
    /* the verdict: every mode when they could be told apart (a flap mode small in pitch is
     * seen in its own coordinate), else the pitch history (docs/identify.md, "Every mode") */
    res.verdict = res.kind;
    res.verdict_zeta = res.dominant.zeta;
    res.verdict_omega = res.dominant.omega;
    if (res.modal_classified &&
        aeroserv_identify_modal_verdict(&res.modal, &res.unstable, &res.verdict_zeta, &res.verdict_omega) ==
            AEROSERV_OK) {
        res.verdict_modal = 1;
        /* the verdict's word, consistent with it */
        if (res.unstable)
            res.verdict = res.modal.kind == AEROSERV_RESPONSE_DIVERGENCE    ? AEROSERV_RESPONSE_DIVERGENCE
                          : res.modal.kind == AEROSERV_RESPONSE_LIMIT_CYCLE ? AEROSERV_RESPONSE_LIMIT_CYCLE
                                                                            : AEROSERV_RESPONSE_GROWING;
        else
            res.verdict = fabs(res.verdict_zeta) <= 1e-3 ? AEROSERV_RESPONSE_NEUTRAL : AEROSERV_RESPONSE_DECAYING;
    } else {
        switch (res.kind) {
        case AEROSERV_RESPONSE_DECAYING: res.unstable = 0; break;
        case AEROSERV_RESPONSE_GROWING:
        case AEROSERV_RESPONSE_LIMIT_CYCLE: /* the pitch classifier's cycles come from growth */
        case AEROSERV_RESPONSE_DIVERGENCE: res.unstable = 1; break;
        default: res.unstable = res.dominant.zeta < 0 ? 1 : 0;
        }
    }
    if (r->failed) {
        /* a breakdown: unstable when the record was growing before it, else no verdict */
        res.breakdown = 1;
        res.breakdown_growing = res.classified &&
                                (res.verdict == AEROSERV_RESPONSE_GROWING || res.verdict == AEROSERV_RESPONSE_LIMIT_CYCLE ||
                                 res.verdict == AEROSERV_RESPONSE_DIVERGENCE);
        if (!res.breakdown_growing) res.breakdown_growing = grew_fivefold(r);
        res.unstable = res.breakdown_growing ? 1 : -1;
    }
    memcpy(out, &res, out->struct_size < sizeof res ? out->struct_size : sizeof res);
    return AEROSERV_OK;
}

/* The user blob of an open-loop checkpoint, little-endian: magic, step, steps per period,
 * columns, inner total, unconverged steps, dt (bits), then the rows 0 .. step (bits). */
#define OL_HEAD 56
static const unsigned char OL_MAGIC[8] = {'A', 'S', 'O', 'L', 'H', 'I', 'S', '3'};

aeroserv_status aeroserv_openloop_checkpoint_write(aeroserv_openloop *r, const char *path)
{
    if (!r || !path) return AEROSERV_ERR_INVALID_ARG;
    const size_t nv = (size_t)(r->nstep + 1) * NCOL, bytes = OL_HEAD + 8 * nv;
    unsigned char *b = malloc(bytes);
    aeroserv__err *e = &r->err;
    if (!b) return aeroserv__fail(e, AEROSERV_ERR_NO_MEMORY, "openloop: checkpoint: out of memory");
    memcpy(b, OL_MAGIC, 8);
    put_u64(b + 8, (uint64_t)r->nstep);
    put_u64(b + 16, (uint64_t)r->spp);
    put_u64(b + 24, NCOL);
    put_u64(b + 32, (uint64_t)r->inner_total);
    put_u64(b + 40, (uint64_t)r->unconverged);
    put_u64(b + 48, bits_of(r->dt));
    for (size_t k = 0; k < nv; k++) put_u64(b + OL_HEAD + 8 * k, bits_of(r->hist[k]));
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_status st = aeroserv_checkpoint_write(r->cpl, path, b, bytes, err, sizeof err);
    free(b);
    if (st != AEROSERV_OK)
        return aeroserv__fail(e, st, "checkpoint at step %ld: %s", r->nstep, err[0] ? err : aeroserv_strerror(st));
    return AEROSERV_OK;
}

aeroserv_status aeroserv_openloop_checkpoint_read(aeroserv_openloop *r, const char *path)
{
    if (!r || !path) return AEROSERV_ERR_INVALID_ARG;
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_checkpoint_info info;
    memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    aeroserv_status st = aeroserv_checkpoint_get_info(path, &info, err, sizeof err);
    if (st != AEROSERV_OK) return aeroserv__fail(&r->err, st, "%s", err[0] ? err : aeroserv_strerror(st));
    if (info.user_size < OL_HEAD || (info.user_size - OL_HEAD) % (8 * NCOL) != 0)
        return aeroserv__fail(&r->err, AEROSERV_ERR_PARSE, "%s: not an open-loop checkpoint (user blob of %zu bytes)", path,
                              info.user_size);
    if (info.user_size > OL_HEAD + (size_t)(r->total + 1) * NCOL * 8)
        return aeroserv__fail(&r->err, AEROSERV_ERR_SIZE_MISMATCH,
                              "%s: the checkpoint holds %zu history rows, this run has %ld steps (a longer run)", path,
                              (info.user_size - OL_HEAD) / (8 * NCOL), r->total);
    unsigned char *b = malloc(info.user_size);
    if (!b) return aeroserv__fail(&r->err, AEROSERV_ERR_NO_MEMORY, "openloop: restart: out of memory");
    size_t got = 0;
    /* aeroserv_checkpoint_read restores the coupled state only when the mesh, the step and
     * the scheme match (another steps per period is another dt: refused there) */
    st = aeroserv_checkpoint_read(r->cpl, path, b, info.user_size, &got, err, sizeof err);
    if (st != AEROSERV_OK) {
        free(b);
        return aeroserv__fail(&r->err, st, "%s", err[0] ? err : aeroserv_strerror(st));
    }
    const uint64_t step = get_u64(b + 8), spp = get_u64(b + 16), ncol = get_u64(b + 24);
    const double dt = double_of(get_u64(b + 48));
    if (memcmp(b, OL_MAGIC, 8) != 0 || ncol != NCOL || got != info.user_size ||
        got != OL_HEAD + 8 * (size_t)(step + 1) * NCOL) {
        free(b);
        return aeroserv__fail(&r->err, AEROSERV_ERR_PARSE, "%s: not an open-loop checkpoint", path);
    }
    if (spp != (uint64_t)r->spp || dt != r->dt || step > (uint64_t)r->total) {
        free(b);
        return aeroserv__fail(&r->err, AEROSERV_ERR_SIZE_MISMATCH,
                              "%s: written by another run (steps per period %llu, dt %.17g; this run %ld, %.17g)", path,
                              (unsigned long long)spp, dt, r->spp, r->dt);
    }
    const size_t nv = (size_t)(step + 1) * NCOL;
    for (size_t k = 0; k < nv; k++) r->hist[k] = double_of(get_u64(b + OL_HEAD + 8 * k));
    memset(r->conv, 0, (size_t)(r->total + 1) * sizeof *r->conv); /* not kept by the checkpoint */
    r->nstep = (long)step;
    r->inner_total = (long)get_u64(b + 32);
    r->unconverged = r->unconverged0 = (long)get_u64(b + 40);
    r->failed = AEROSERV_OK;
    free(b);
    return AEROSERV_OK;
}
