/* A coupled system about a deformer's pivot and hinge, for the library's run drivers (the
 * open-loop and the closed-loop run): the one place where the elastic axis and the hinge
 * of a run are taken from the deformer. Functions on opaque handles only. Never installed. */
#ifndef AEROSERV_COUPLED_SETUP_H
#define AEROSERV_COUPLED_SETUP_H

#include <stddef.h>

#include "aeroserv/coupled.h"

/* The run's scheme and its settings (those of aeroserv_coupled_params). */
typedef struct aeroserv__coupled_run {
    int scheme;
    double dt;
    int dual_max_inner;
    double dual_orders;
    int dual_scheme;
    double dual_cfl;
    int dual_passes; /* 0: 1 */
    aeroserv_log_fn log;
    void *log_user;
    int dual_start; /* enum aeroserv_dual_start */
    int dual_halvings;
} aeroserv__coupled_run;

/* aeroserv_coupled_create() of flow, structure and deformer with pivot and hinge the
 * deformer's; on a refusal, err (size n) holds the message and *field (may be NULL) the
 * refused member of aeroserv_coupled_params. */
aeroserv_status aeroserv__coupled_create_about(aeroserv_flow *flow, aeroserv_structure *structure,
                                               aeroserv_deformer *deformer, const aeroserv__coupled_run *run,
                                               char *err, size_t n, const char **field, aeroserv_coupled **out);

#endif
