/* Internal layout of the coupled fluid-structure-mesh system. Never installed. */
#ifndef AEROSERV_COUPLED_INTERNAL_H
#define AEROSERV_COUPLED_INTERNAL_H

#include <stddef.h>

#include "../common/common_internal.h"
#include "aeroserv/coupled.h"

struct aeroserv_coupled {
    aeroserv__err err;
    aeroserv_flow *flow;
    aeroserv_structure *st;
    aeroserv_deformer *def;
    int scheme, n;
    double dt;
    double px, py, hx, hy;
    int dual_max_inner, dual_scheme;
    double dual_orders, dual_cfl;
    int dual_passes;                       /* coupling passes per dual step */
    int dual_start;                        /* enum aeroserv_dual_start */
    long unconverged;                      /* dual steps that stopped at the inner cap */
    long spring_unconverged;               /* grid moves whose flap-spring solve stopped at its cap */
    int last_unconverged;                  /* the last step did */
    aeroserv_step_convergence last_conv;   /* how the last step's inner iterations went */
    double xs[6], xs0[6], xsk[6], xsm1[6]; /* (q, q'): now, step start, stage, previous level */
    int prev_level;                        /* dual: 0 no x^{n-1} (BDF1); k >= 1: x^{n-1} lies dt / 2^(k-1)
                                              back (the last step was halved k - 1 times) */
    int dual_halvings;                     /* a capped step is redone as two halves, this deep at most */
    long halved;                           /* steps (or halves) redone as two halves */
    double sa, sb;                         /* dual: the (sub)step runs over [sa, sb] of the step */
    int broken;                            /* a step failed after halves of it were taken */
    double beta0, beta1;                   /* 2-DOF flap: start and end of the step */
    double sv0[2], sv1[2];                 /* servo reference (beta_a, beta_a'): now, end of the step */
    long nstep;
    aeroserv_coupled_report rep;
    size_t nn;
    double *gx, *gy;                       /* a grid of nn nodes (set_state), one allocation */
};

#endif
