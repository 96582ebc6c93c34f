/* The flutter-boundary search at one Mach number (include/aeroserv/flutter.h): false
 * position on the damping ratio, Illinois variant, else bisection; fed one run at a time. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/common_internal.h"
#include "aeroserv/flutter.h"

enum { PH_LOW, PH_HIGH, PH_REFINE, PH_DONE };

struct aeroserv_flutter_search {
    aeroserv__err err;
    aeroserv_flutter_search_params p;
    int phase;
    double next_u;
    aeroserv_flutter_run rs, ru; /* the runs at the stable and unstable ends */
    double us, uu, fs, fu;       /* the bracket and the (Illinois-scaled) damping at its ends */
    int last;                    /* +1: the stable end moved last, -1: the unstable end */
    int it, falsi;
    aeroserv_flutter_result res;
};

void aeroserv_flutter_search_params_init(aeroserv_flutter_search_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->u_low = 1.0;
    p->u_high = 5.0;
    p->tolerance = 0.01;
    p->max_refine = 60;
}

aeroserv_status aeroserv_flutter_search_create(const aeroserv_flutter_search_params *p, aeroserv_flutter_search **out)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    if (!p || p->struct_size < sizeof *p) return AEROSERV_ERR_INVALID_ARG;
    if (!(isfinite(p->u_low) && isfinite(p->u_high) && p->u_low > 0 && p->u_high > p->u_low) ||
        !(p->tolerance > 0 && isfinite(p->tolerance)) || p->max_refine < 0) {
        aeroserv_status st = aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE,
                                            "flutter search: u_low = %g, u_high = %g, tolerance = %g, max_refine = %d: "
                                            "out of range (0 < u_low < u_high, tolerance > 0, max_refine >= 0)",
                                            p->u_low, p->u_high, p->tolerance, p->max_refine);
        aeroserv__export_error(&e, p->error_text, p->error_text_size);
        return st;
    }
    aeroserv_flutter_search *s = calloc(1, sizeof *s);
    if (!s) return AEROSERV_ERR_NO_MEMORY;
    s->err = e;
    s->p = *p;
    s->phase = PH_LOW;
    s->next_u = p->u_low;
    s->res.status = AEROSERV_FLUTTER_SEARCHING;
    s->res.u_stable = s->res.u_unstable = s->res.u_flutter = s->res.omega = s->res.u_failed = NAN;
    s->res.kind = AEROSERV_RESPONSE_UNKNOWN;
    *out = s;
    return AEROSERV_OK;
}

void aeroserv_flutter_search_destroy(aeroserv_flutter_search *s) { free(s); }

const char *aeroserv_flutter_search_last_error(const aeroserv_flutter_search *s) { return s ? s->err.text : ""; }

int aeroserv_flutter_search_next(const aeroserv_flutter_search *s, double *u)
{
    if (!s || s->phase == PH_DONE) return 0;
    if (u) *u = s->next_u;
    return 1;
}

int aeroserv_flutter_search_is_refining(const aeroserv_flutter_search *s) { return s && s->phase >= PH_REFINE; }

/* A response the damping ratio describes: a damped, growing or neutral oscillation. */
static int oscillatory(const aeroserv_flutter_run *r)
{
    return (r->kind == AEROSERV_RESPONSE_DECAYING || r->kind == AEROSERV_RESPONSE_GROWING ||
            r->kind == AEROSERV_RESPONSE_NEUTRAL) &&
           isfinite(r->zeta) && r->zeta > -0.999 && r->omega > 0;
}

static void finish(aeroserv_flutter_search *s)
{
    s->phase = PH_DONE;
    s->res.status = AEROSERV_FLUTTER_BRACKETED;
    s->res.u_stable = s->us;
    s->res.u_unstable = s->uu;
    s->res.u_flutter = 0.5 * (s->us + s->uu);
    s->res.omega = s->ru.omega;
    s->res.kind = s->ru.kind;
    s->res.static_divergence = s->ru.zeta <= -0.999 || s->ru.omega == 0;
}

/* the next U of the refinement, or the end */
static void refine_next(aeroserv_flutter_search *s)
{
    if (s->it >= s->p.max_refine || !((s->uu - s->us) / s->us > s->p.tolerance)) {
        finish(s);
        return;
    }
    double um = 0.5 * (s->us + s->uu), w = s->uu - s->us;
    s->falsi = oscillatory(&s->rs) && oscillatory(&s->ru) && s->fs > 0 && s->fu < 0;
    if (s->falsi) {
        um = s->us + w * s->fs / (s->fs - s->fu);
        if (um < s->us + 0.05 * w) um = s->us + 0.05 * w;
        if (um > s->uu - 0.05 * w) um = s->uu - 0.05 * w;
    }
    s->next_u = um;
}

aeroserv_status aeroserv_flutter_search_feed(aeroserv_flutter_search *s, const aeroserv_flutter_run *r)
{
    if (!s || !r) return AEROSERV_ERR_INVALID_ARG;
    if (s->phase == PH_DONE) return aeroserv__fail(&s->err, AEROSERV_ERR_STATE, "flutter search: it is done");
    if (!(fabs(r->u - s->next_u) <= 1e-12 * fabs(s->next_u)))
        return aeroserv__fail(&s->err, AEROSERV_ERR_INVALID_ARG,
                              "flutter search: fed a run at U = %.17g, but the search asked for U = %.17g", r->u,
                              s->next_u);
    const double u = s->next_u;
    s->res.runs++;
    if (r->unstable < 0) {
        s->phase = PH_DONE;
        s->res.status = AEROSERV_FLUTTER_FAILED;
        s->res.u_failed = u;
        return AEROSERV_OK;
    }
    switch (s->phase) {
    case PH_LOW:
        s->rs = *r;
        if (r->unstable) {
            s->phase = PH_DONE;
            s->res.status = AEROSERV_FLUTTER_NONE_IN_RANGE;
            s->res.u_unstable = u;
            s->res.omega = r->omega;
            s->res.kind = r->kind;
            break;
        }
        s->phase = PH_HIGH;
        s->next_u = s->p.u_high;
        break;
    case PH_HIGH:
        if (!r->unstable) {
            s->phase = PH_DONE;
            s->res.status = AEROSERV_FLUTTER_NONE_IN_RANGE;
            s->res.u_stable = u;
            break;
        }
        s->ru = *r;
        s->us = s->p.u_low;
        s->uu = s->p.u_high;
        s->fs = s->rs.zeta;
        s->fu = s->ru.zeta;
        s->last = 0;
        s->it = 0;
        s->phase = PH_REFINE;
        refine_next(s);
        break;
    default: /* PH_REFINE */
        if (r->unstable) {
            s->uu = u;
            s->ru = *r;
            s->fu = r->zeta;
            if (s->falsi && s->last < 0) s->fs *= 0.5;
            s->last = -1;
        } else {
            s->us = u;
            s->rs = *r;
            s->fs = r->zeta;
            if (s->falsi && s->last > 0) s->fu *= 0.5;
            s->last = 1;
        }
        s->it++;
        refine_next(s);
        break;
    }
    if (s->phase == PH_REFINE) { /* the current bracket */
        s->res.u_stable = s->us;
        s->res.u_unstable = s->uu;
    }
    return AEROSERV_OK;
}

aeroserv_status aeroserv_flutter_search_get_result(const aeroserv_flutter_search *s, aeroserv_flutter_result *out)
{
    if (!s || !out || out->struct_size < offsetof(aeroserv_flutter_result, runs) + sizeof(int))
        return AEROSERV_ERR_INVALID_ARG;
    aeroserv_flutter_result r = s->res;
    r.struct_size = out->struct_size;
    memcpy(out, &r, out->struct_size < sizeof r ? out->struct_size : sizeof r);
    return AEROSERV_OK;
}
