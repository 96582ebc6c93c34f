/* A dual-time step that stops at the inner cap redone as two halves (docs/theory.md §7.7). */
#include "halving.h"

static aeroserv_status interval(aeroserv__halving *h, double sa, double sb, int depth, int keep)
{
    const int undo = !keep && depth < h->max_depth;
    const double t0 = aeroserv_flow_get_time(h->flow);
    int capped = 0;
    aeroserv_status st =
        h->step(h->user, sa, sb, depth, undo ? AEROSERV_DUAL_CAP_UNDO : AEROSERV_DUAL_CAP_KEEP, &capped);
    if (st == AEROSERV_ERR_NOT_CONVERGED && undo) {
        (*h->halved)++;
        if (h->log)
            aeroserv__log(h->log, AEROSERV_LOG_DEBUG, "%s: step %ld: [%g, %g] of the step stopped at the inner cap: "
                          "redone as two halves", h->who, h->step_number, sa, sb);
        const double mid = 0.5 * (sa + sb);
        st = interval(h, sa, mid, depth + 1, 0);
        if ((st == AEROSERV_ERR_NONPHYSICAL || st == AEROSERV_ERR_BAD_MESH) && aeroserv_flow_get_time(h->flow) == t0) {
            if (h->log)
                aeroserv__log(h->log, AEROSERV_LOG_WARNING, "%s: step %ld: the first half of [%g, %g] broke down "
                              "(%s): the interval kept at the cap as one step",
                              h->who, h->step_number, sa, sb, aeroserv_strerror(st));
            return interval(h, sa, sb, depth, 1);
        }
        return st == AEROSERV_OK ? interval(h, mid, sb, depth + 1, 0) : st;
    }
    if (st == AEROSERV_OK) h->capped += capped;
    return st;
}

aeroserv_status aeroserv__halving_step(aeroserv__halving *h)
{
    h->capped = 0;
    return interval(h, 0.0, 1.0, 0, 0);
}
