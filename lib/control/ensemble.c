/* An ensemble of closed-loop runs: the verdicts and the statistics of the pitch envelope
 * over the learning-excitation seeds (closedloop.h, docs/closed-loop.md §4, "Ensembles"). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/common_internal.h"
#include "aeroserv/closedloop.h"

/* One member as kept: the caller's struct (its period_max pointing at our copy). */
typedef struct member {
    aeroserv_closedloop_member m;
    double *per;
} member;

struct aeroserv_closedloop_ensemble {
    aeroserv__err err;
    member *mem; /* in the order of the seeds */
    long n, cap;
    long n_periods; /* the longest member's */
};

aeroserv_status aeroserv_closedloop_ensemble_create(aeroserv_closedloop_ensemble **out)
{
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = calloc(1, sizeof **out);
    if (!*out) return AEROSERV_ERR_NO_MEMORY;
    aeroserv__err_init(&(*out)->err, NULL, NULL);
    return AEROSERV_OK;
}

void aeroserv_closedloop_ensemble_destroy(aeroserv_closedloop_ensemble *e)
{
    if (!e) return;
    for (long i = 0; i < e->n; i++) free(e->mem[i].per);
    free(e->mem);
    free(e);
}

const char *aeroserv_closedloop_ensemble_last_error(const aeroserv_closedloop_ensemble *e)
{
    return e ? e->err.text : "";
}

#define MEMBER_MIN_SIZE (offsetof(aeroserv_closedloop_member, period_max) + sizeof(const double *))

aeroserv_status aeroserv_closedloop_ensemble_add(aeroserv_closedloop_ensemble *e, const aeroserv_closedloop_member *m)
{
    if (!e) return AEROSERV_ERR_INVALID_ARG;
    aeroserv__err_clear(&e->err);
    if (!m || m->struct_size < MEMBER_MIN_SIZE)
        return aeroserv__fail(&e->err, AEROSERV_ERR_INVALID_ARG, "ensemble: no member, or its struct_size too small");
    if (m->n_periods < 0 || (m->n_periods > 0 && !m->period_max))
        return aeroserv__fail(&e->err, AEROSERV_ERR_INVALID_ARG, "ensemble: seed %ld: n_periods = %ld without its values",
                              m->seed, m->n_periods);
    const aeroserv_adaptive_envelope *v = &m->envelope;
    if (!(isfinite(v->before) && isfinite(v->first_after) && isfinite(v->last) && isfinite(v->t_half) &&
          isfinite(m->wall_s)))
        return aeroserv__fail(&e->err, AEROSERV_ERR_INVALID_ARG, "ensemble: seed %ld: a non-finite envelope figure",
                              m->seed);
    for (long p = 0; p < m->n_periods; p++)
        if (!isfinite(m->period_max[p]))
            return aeroserv__fail(&e->err, AEROSERV_ERR_INVALID_ARG,
                                  "ensemble: seed %ld: period %ld: a non-finite envelope", m->seed, p);
    /* the place by seed; a seed once */
    long at = e->n;
    for (long i = 0; i < e->n; i++) {
        if (e->mem[i].m.seed == m->seed)
            return aeroserv__fail(&e->err, AEROSERV_ERR_INVALID_ARG, "ensemble: seed %ld added twice", m->seed);
        if (e->mem[i].m.seed > m->seed && at == e->n) at = i;
    }
    if (e->n == e->cap) {
        const long cap = e->cap ? 2 * e->cap : 16;
        member *g = realloc(e->mem, (size_t)cap * sizeof *g);
        if (!g) return aeroserv__fail(&e->err, AEROSERV_ERR_NO_MEMORY, "ensemble: out of memory");
        e->mem = g;
        e->cap = cap;
    }
    double *per = aeroserv__malloc_array(m->n_periods > 0 ? (size_t)m->n_periods : 1, sizeof *per);
    if (!per) return aeroserv__fail(&e->err, AEROSERV_ERR_NO_MEMORY, "ensemble: out of memory");
    if (m->n_periods > 0) memcpy(per, m->period_max, (size_t)m->n_periods * sizeof *per);
    memmove(e->mem + at + 1, e->mem + at, (size_t)(e->n - at) * sizeof *e->mem);
    member *x = &e->mem[at];
    memset(x, 0, sizeof *x);
    memcpy(&x->m, m, m->struct_size < sizeof x->m ? m->struct_size : sizeof x->m);
    x->m.struct_size = sizeof x->m;
    x->m.envelope.struct_size = sizeof x->m.envelope;
    x->per = per;
    x->m.period_max = per;
    e->n++;
    if (m->n_periods > e->n_periods) e->n_periods = m->n_periods;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_closedloop_ensemble_add_run(aeroserv_closedloop_ensemble *e, const aeroserv_closedloop *run,
                                                     int failed, double wall_s)
{
    if (!e) return AEROSERV_ERR_INVALID_ARG;
    if (!run || !(wall_s >= 0))
        return aeroserv__fail(&e->err, AEROSERV_ERR_INVALID_ARG, "ensemble: no run, or wall_s = %g", wall_s);
    const aeroserv_adaptive *ad = aeroserv_closedloop_get_adaptive(run);
    aeroserv_closedloop_result res = {.struct_size = sizeof res};
    long np = 0;
    aeroserv_status s;
    if ((s = aeroserv_closedloop_get_result(run, &res)) != AEROSERV_OK ||
        (s = aeroserv_adaptive_get_period_envelope(ad, NULL, 0, &np)) != AEROSERV_OK)
        return aeroserv__fail(&e->err, s, "ensemble: the run's result: %s", aeroserv_strerror(s));
    double *per = aeroserv__malloc_array(np > 0 ? (size_t)np : 1, sizeof *per);
    if (!per) return aeroserv__fail(&e->err, AEROSERV_ERR_NO_MEMORY, "ensemble: out of memory");
    aeroserv_adaptive_get_period_envelope(ad, per, np, &np);
    aeroserv_closedloop_member m;
    memset(&m, 0, sizeof m);
    m.struct_size = sizeof m;
    m.seed = (long)aeroserv_adaptive_get_seed(ad);
    m.failed = failed != 0;
    m.envelope = res.envelope;
    m.steps = res.steps;
    m.inner_total = res.inner_total;
    m.unconverged = res.unconverged;
    m.halved = res.halved;
    m.wall_s = wall_s;
    m.n_periods = np;
    m.period_max = per;
    s = aeroserv_closedloop_ensemble_add(e, &m);
    free(per);
    return s;
}

long aeroserv_closedloop_ensemble_get_member_count(const aeroserv_closedloop_ensemble *e) { return e ? e->n : 0; }

aeroserv_status aeroserv_closedloop_ensemble_get_member(const aeroserv_closedloop_ensemble *e, long i,
                                                        aeroserv_closedloop_member *m)
{
    if (!e || !m || m->struct_size < MEMBER_MIN_SIZE || i < 0 || i >= e->n) return AEROSERV_ERR_INVALID_ARG;
    const size_t size = m->struct_size < sizeof *m ? m->struct_size : sizeof *m;
    memcpy(m, &e->mem[i].m, size);
    m->struct_size = size;
    return AEROSERV_OK;
}

/* Mean, sample standard deviation, its standard error, min and max of x[0..n-1]. */
static aeroserv_closedloop_stat stat_of(const double *x, long n)
{
    aeroserv_closedloop_stat s = {n, 0, 0, 0, 0, 0};
    if (n > 0) s.min = s.max = x[0];
    for (long i = 0; i < n; i++) {
        s.mean += x[i];
        s.min = fmin(s.min, x[i]);
        s.max = fmax(s.max, x[i]);
    }
    if (n) s.mean /= (double)n;
    for (long i = 0; i < n; i++) s.sd += (x[i] - s.mean) * (x[i] - s.mean);
    s.sd = n > 1 ? sqrt(s.sd / (double)(n - 1)) : 0;
    s.std_error = n > 1 ? s.sd / sqrt((double)n) : 0;
    return s;
}

aeroserv_status aeroserv_closedloop_ensemble_get_summary(const aeroserv_closedloop_ensemble *e,
                                                         aeroserv_closedloop_ensemble_summary *out)
{
    if (!e || !out || out->struct_size < offsetof(aeroserv_closedloop_ensemble_summary, t_half) +
                                             sizeof(aeroserv_closedloop_stat))
        return AEROSERV_ERR_INVALID_ARG;
    aeroserv_closedloop_ensemble_summary s;
    memset(&s, 0, sizeof s);
    s.struct_size = out->struct_size;
    double *v = aeroserv__malloc_array(5 * (size_t)(e->n > 0 ? e->n : 1), sizeof *v);
    if (!v) return AEROSERV_ERR_NO_MEMORY;
    double *before = v, *first = v + e->n, *last = v + 2 * e->n, *ratio = v + 3 * e->n, *half = v + 4 * e->n;
    long nok = 0, nh = 0;
    for (long i = 0; i < e->n; i++) {
        const aeroserv_closedloop_member *m = &e->mem[i].m;
        s.members++;
        s.steps += m->steps;
        s.inner_total += m->inner_total;
        s.unconverged += m->unconverged;
        s.halved += m->halved;
        s.wall_s += m->wall_s;
        if (m->failed) {
            s.failed++;
            continue;
        }
        const aeroserv_adaptive_envelope *ev = &m->envelope;
        if (ev->verdict == AEROSERV_ADAPTIVE_SUPPRESSED) s.suppressed++;
        else if (ev->verdict == AEROSERV_ADAPTIVE_NOT_SUPPRESSED) s.not_suppressed++;
        else s.undecided++;
        before[nok] = ev->before;
        first[nok] = ev->first_after;
        last[nok] = ev->last;
        ratio[nok] = ev->last / fmax(ev->first_after, 1e-300);
        nok++;
        if (ev->t_half >= 0) half[nh++] = ev->t_half;
    }
    s.before = stat_of(before, nok);
    s.first_after = stat_of(first, nok);
    s.last = stat_of(last, nok);
    s.last_over_first = stat_of(ratio, nok);
    s.t_half = stat_of(half, nh);
    free(v);
    memcpy(out, &s, out->struct_size < sizeof s ? out->struct_size : sizeof s);
    return AEROSERV_OK;
}

long aeroserv_closedloop_ensemble_get_period_count(const aeroserv_closedloop_ensemble *e)
{
    return e ? e->n_periods : 0;
}

aeroserv_status aeroserv_closedloop_ensemble_get_period_stat(const aeroserv_closedloop_ensemble *e, long p,
                                                             aeroserv_closedloop_stat *out)
{
    if (!e || !out || p < 0 || p >= e->n_periods) return AEROSERV_ERR_INVALID_ARG;
    double *x = aeroserv__malloc_array((size_t)e->n, sizeof *x);
    if (!x) return AEROSERV_ERR_NO_MEMORY;
    long m = 0;
    for (long i = 0; i < e->n; i++)
        if (p < e->mem[i].m.n_periods) x[m++] = e->mem[i].per[p];
    *out = stat_of(x, m);
    free(x);
    return AEROSERV_OK;
}
