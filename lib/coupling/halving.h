/* A dual-time step that stops at the inner cap redone as two halves (docs/theory.md §7.7):
 * the recursion shared by the coupled system and the forced-motion run. Never installed. */
#ifndef AEROSERV_HALVING_H
#define AEROSERV_HALVING_H

#include "../common/common_internal.h"
#include "aeroserv/flow.h"

/* One (sub)step over [sa, sb] (fractions of the run's step) at halving depth `depth`, with
 * `on_cap` (enum aeroserv_dual_on_cap) for the flow's step. Returns the flow's status
 * (AEROSERV_ERR_NOT_CONVERGED only with AEROSERV_DUAL_CAP_UNDO: nothing taken) or its own
 * failure; *capped = 1 where the (sub)step was taken at the cap. */
typedef aeroserv_status (*aeroserv__substep_fn)(void *user, double sa, double sb, int depth, int on_cap,
                                                int *capped);

typedef struct aeroserv__halving {
    aeroserv__substep_fn step;
    void *user;
    const aeroserv_flow *flow; /* its time tells whether a half was taken before a failure */
    int max_depth;             /* dual_halvings */
    long *halved;              /* the caller's count of (sub)steps redone as two halves */
    const aeroserv__err *log;  /* the halvings at DEBUG, a fallback at WARNING (NULL: none) */
    const char *who;           /* the log's prefix */
    long step_number;          /* the step, for the log */
    int capped;                /* out: (sub)steps taken at the cap */
} aeroserv__halving;

/* The step [0, 1]: a (sub)step that stops at the cap is not taken while its depth is below
 * max_depth but done as two halves, each likewise; should the first half break down (a
 * non-physical state, a folded cell) before anything was taken, the interval is done once
 * more as one step kept at the cap, as without the halving. */
aeroserv_status aeroserv__halving_step(aeroserv__halving *h);

#endif
